"""Code generation: a model's symbolic matrices -> a numpy module in ``generated/``.

The generated module needs numpy alone (python-control only inside ``to_ss``
and ``to_frd``).  Its interface (a contract for other tools)::

    MODEL, DOFS, STATES, INPUTS, OUTPUTS        names (tuples of str)
    INPUT_POSITIONS                             input name -> x [m] along the vehicle or None
    INPUT_UNITS                                 input name -> "m" (displacement) or "N" (force)
    OUTPUT_UNITS                                output name -> SI unit (per input unit)
    PARAMETERS  name -> default [SI];  UNITS, DESCRIPTIONS  name -> str
    mck(**params)          -> {"M", "C", "K", "Mu", "Cu", "Ku"} arrays
    output_maps(**params)  -> (Y0, Y1, Y2)
    abcd(**params)         -> A, B, C, D
    frf(f_hz, **params)    -> complex (*batch, n_outputs, n_inputs, n_f)
    to_ss(**params)        -> control.StateSpace
    to_frd(f_hz, **params) -> control.FrequencyResponseData

Output is deterministic (the same model gives the same bytes) and carries a
header with the generator versions, the model's fingerprint, the hash of the
model's source files and the hash of the module body (checked at import).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
import types
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from . import __version__

__all__ = ["generate_source", "write_module", "load_model", "build", "model_sources",
           "BODY_MARK"]

BODY_MARK = "# ---- body ----\n"
_RESERVED = {"np", "pi", "sqrt", "exp", "log", "sin", "cos",   # names the generated code
             "method", "outputs", "f_hz"}                   # imports, and its keywords


def _engine_source() -> str:
    return (Path(__file__).with_name("_engine.py")).read_text(encoding="utf-8")


def _local_function(params, layout):
    """Source of ``_local_raw(shape, *params)``: every component's local M, C, K (CSE)."""
    entries = [expr for _, _, _, expr in layout]
    repl, reduced = sp.cse(entries, symbols=sp.numbered_symbols("_x"), order="canonical")
    printer = NumPyPrinter({"fully_qualified_modules": False})
    lines = [f"def _local_raw({', '.join(['_shape', *params])}):",
             '    """Local mass, damping and stiffness entries of every component (generated)."""']
    lines += [f"    {sym} = {printer.doprint(expr)}" for sym, expr in repl]
    lines += [f"    _H{k} = np.zeros(_shape + (_N_LOCAL, _N_LOCAL))" for k in "MCK"]
    for (key, i, j, _), expr in zip(layout, reduced):
        lines.append(f"    _H{key}[..., {i}, {j}] = {printer.doprint(expr)}")
    lines.append("    return _HM, _HC, _HK")
    return lines, printer.module_imports


def _coo(name, shape, triples):
    """Source building a constant dense array from (row, col, value) triples."""
    rows = ", ".join(str(r) for r, _, _ in triples)
    cols = ", ".join(str(c) for _, c, _ in triples)
    vals = ", ".join(repr(float(v)) for _, _, v in triples)
    lines = [f"{name} = np.zeros({shape!r})"]
    if triples:
        lines.append(f"{name}[[{rows}], [{cols}]] = [{vals}]")
    return lines


def _tuple(names):
    return "(" + "".join(f"{n!r}, " for n in names) + ")"


def model_sources(module) -> list:
    """Files a model module declares it was built from: itself and its ``DATA_FILES``."""
    base = Path(module.__file__).resolve()
    return [base] + [(base.parent / f).resolve() for f in getattr(module, "DATA_FILES", ())]


def _sources_sha(files) -> str:
    h = hashlib.sha256()
    for f in files:
        h.update(Path(f).name.encode() + b"\0" + Path(f).read_bytes() + b"\0")
    return h.hexdigest()


def _layout(asm):
    """Local coordinates, their map to the model's, local entries and output maps."""
    from .outputs import Force, _Kinematic
    offsets, L, layout, n_local = {}, [], [], 0
    for loc in asm.locals:
        offsets[loc.component.name] = n_local
        for a, m in enumerate(loc.maps):
            L += [(n_local + a, g, c) for g, c in sorted(m.items())]
        for key in "MCK":
            mat = loc.matrices[key]
            layout += [(key, n_local + i, n_local + j, mat[i, j])
                       for i in range(mat.rows) for j in range(mat.cols) if mat[i, j] != 0]
        n_local += len(loc.keys)
    model = asm.model
    YC, P = [[], [], []], []
    by_name = {loc.component.name: loc for loc in asm.locals}
    for row, o in enumerate(model.outputs):
        if isinstance(o, _Kinematic):
            YC[o.order] += [(row, asm.index[k], c) for k, c in sorted(model.resolve(o.at).items())]
        elif isinstance(o, Force):
            for name in o.elements:
                loc = by_name[name]
                P.append((row, offsets[name] + loc.terminal_index(o.on), 1.0))
    return n_local, L, layout, YC, P


def _structure(asm, layout):
    """Inertial, damped massless and undamped massless dofs (structural zero pattern)."""
    n = len(asm.dofs)
    maps = {}
    off = 0
    for loc in asm.locals:
        for a, m in enumerate(loc.maps):
            maps[off + a] = set(m)
        off += len(loc.keys)
    touched = {k: set() for k in "MCK"}
    for key, i, j, _ in layout:
        touched[key] |= maps[i] | maps[j]
    R = [i for i in range(n) if i in touched["M"]]
    DD = [i for i in range(n) if i not in touched["M"] and i in touched["C"]]
    SS = [i for i in range(n) if i not in touched["M"] and i not in touched["C"]]
    return R, DD, SS


def generate_source(model, source: str = "", source_files=()) -> str:
    """Text of the generated module for ``model`` (``source``: path shown in the header).

    The module evaluates each component's local M, C, K from CSE'd sympy
    expressions and assembles them numerically (``L^T H L``); its state space is
    the numeric twin of :func:`symrail.statespace.state_space`.
    """
    from .derive import assembly
    asm = assembly(model)
    params = list(model.parameters())
    clash = sorted(set(params) & _RESERVED)
    if clash:
        raise ValueError(f"{model.name}: parameter names {clash} clash with names used in "
                         f"generated code; rename them")
    if not model.outputs:
        raise ValueError(f"{model.name}: the model has no outputs; add Displacement, "
                         f"Velocity, Acceleration or Force outputs before generating")
    n_local, L, layout, YC, P = _layout(asm)
    R, DD, SS = _structure(asm, layout)
    orders = tuple(k for k in range(3) if YC[k] or (P and k < 2))
    local_lines, imports = _local_function(params, layout)
    funcs = sorted(imports.get("numpy", set()))
    states = ([asm.dofs[i] for i in R] + [f"{asm.dofs[i]}_dot" for i in R]
              + [asm.dofs[i] for i in DD])
    N, no = len(asm.index), len(model.outputs)
    Pm = model.parameters()
    x_in, u_in = model.input_positions, model.input_units
    body = [
        f'"""{model.name}: {model.description or "generated symrail model"}',
        "",
        f"Generated by symrail from {source or 'a model'}; do not edit.",
        f"{len(asm.dofs)} dofs, {len(states)} states, inputs {', '.join(asm.inputs)}; "
        f"outputs {', '.join(f'{o.name} [{o.unit}]' for o in model.outputs)}, "
        + ("per metre of input displacement." if set(u_in.values()) <= {"m"} else
           "per unit input (INPUT_UNITS: m of displacement, N of actuator force)."),
        "Sign convention: positive up; see symrail.conventions.",
        "",
        "Needs numpy alone (python-control for to_ss / to_frd). Interface: PARAMETERS",
        "(read-only defaults [SI]), UNITS, DESCRIPTIONS, OUTPUT_UNITS, DOFS, STATES, INPUTS,",
        "OUTPUTS, INPUT_POSITIONS (x [m] where each input meets the track, or None),",
        "INPUT_UNITS;",
        "frf(f_hz, **params) -> complex (*batch, n_outputs, n_inputs, n_f);",
        "mck, output_maps, abcd (states named after dofs, shifted by the inputs where",
        "damping joins a dof to an input: see abcd); to_ss, to_frd (python-control).",
        '"""',
        "import types as _types",
        "",
        "import numpy as np",
        *([f"from numpy import {', '.join(funcs)}"] if funcs else []),
        "",
        "__all__ = ['MODEL', 'DOFS', 'STATES', 'INPUTS', 'INPUT_POSITIONS', 'INPUT_UNITS', "
        "'OUTPUTS', 'OUTPUT_UNITS', 'PARAMETERS', 'UNITS',",
        "           'DESCRIPTIONS', 'mck', 'output_maps', 'abcd', 'state_shift', 'frf', 'to_ss',",
        "           'to_frd']",
        "",
        f"MODEL = {model.name!r}",
        f"DOFS = {_tuple(asm.dofs)}",
        f"STATES = {_tuple(states)}",
        f"INPUTS = {_tuple(asm.inputs)}",
        "INPUT_POSITIONS = {",
        *[f"    {u!r}: {x_in[u]!r}," for u in asm.inputs],
        "}",
        "INPUT_UNITS = {",
        *[f"    {u!r}: {u_in[u]!r}," for u in asm.inputs],
        "}",
        f"OUTPUTS = {_tuple(model.output_names)}",
        "OUTPUT_UNITS = {",
        *[f"    {o.name!r}: {o.unit!r}," for o in model.outputs],
        "}",
        "PARAMETERS = _types.MappingProxyType({",
        *[f"    {n!r}: {Pm[n].default!r}," for n in params],
        "})",
        "UNITS = {",
        *[f"    {n!r}: {Pm[n].unit!r}," for n in params],
        "}",
        "DESCRIPTIONS = {",
        *[f"    {n!r}: {Pm[n].description!r}," for n in params],
        "}",
        f"_NONNEGATIVE = frozenset({sorted(n for n in params if Pm[n].nonnegative)!r})",
        f"_ORDERS = {orders!r}",
        f"_N_LOCAL = {n_local}",
        f"_R = np.array({R!r}, dtype=int)",
        f"_DD = np.array({DD!r}, dtype=int)",
        f"_SS = np.array({SS!r}, dtype=int)",
        *_coo("_L", (n_local, N), L),
        *_coo("_P", (no, n_local), P),
        *[line for k in range(3) for line in _coo(f"_YC{k}", (no, N), YC[k])],
        "_YC = (_YC0, _YC1, _YC2)",
        "",
        "",
        *local_lines,
        "",
        "",
        _engine_source().rstrip("\n"),
        "",
        "",
        _INTEGRITY,
    ]
    body_text = "\n".join(body) + "\n"
    files_sha = _sources_sha(source_files) if source_files else ""
    header = [
        f"# Generated by symrail {__version__} (sympy {sp.__version__}) from {source}.",
        f"# DO NOT EDIT: regenerate with `symrail generate {source}`.",
        f"# model-sha256: {model.fingerprint()}",
        f"# sources: {' '.join(Path(f).name for f in source_files)}",
        f"# sources-sha256: {files_sha}",
        f"# body-sha256: {hashlib.sha256(body_text.encode()).hexdigest()}",
    ]
    return "\n".join(header) + "\n" + BODY_MARK + body_text


_INTEGRITY = '''def _check_integrity():
    """Warn when this file was edited by hand or its model's sources changed."""
    import hashlib
    import os
    import warnings
    try:
        with open(__file__, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, TypeError):
        return
    head, _, body = text.partition("\\n# ---- body ----\\n")
    fields = dict(line[2:].split(": ", 1) for line in head.splitlines()
                  if line.startswith("# ") and ": " in line)
    if hashlib.sha256(body.encode()).hexdigest() != fields.get("body-sha256"):
        warnings.warn(f"{__file__} was edited after generation (body hash differs); "
                      f"regenerate it with symrail generate", RuntimeWarning, stacklevel=3)
        return
    models = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "models")
    names = fields.get("sources", "").split()
    paths = [os.path.join(models, n) for n in names]
    if names and all(os.path.exists(p) for p in paths):
        h = hashlib.sha256()
        for n, p in zip(names, paths):
            with open(p, "rb") as fh:
                h.update(n.encode() + b"\\0" + fh.read() + b"\\0")
        if h.hexdigest() != fields.get("sources-sha256"):
            warnings.warn(f"{__file__}: its model sources ({', '.join(names)}) changed since "
                          f"generation; regenerate it with symrail generate",
                          RuntimeWarning, stacklevel=3)


_check_integrity()'''


def write_module(text: str, path) -> Path:
    """Write ``text`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)   # mkstemp's 0600 would survive the rename
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def load_model(path, **options):
    """Import ``models/NAME.py`` (by path) and return ``(build(**options), module)``."""
    from .loader import find_model
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"model file {str(path)!r} is a folder, not a file (models/NAME.py)")
    if not path.is_file():
        path = find_model(path)     # a bare name or a checkout path, from any folder
    if path.suffix != ".py":
        raise ValueError(f"model file {str(path)!r} is not a Python file (models/NAME.py with "
                         f"a build(**options) function)")
    name = f"symrail_model_{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except SyntaxError as err:
        raise ValueError(f"model file {str(path)!r}: syntax error at line {err.lineno}: "
                         f"{err.msg}") from None
    if not callable(getattr(module, "build", None)):
        raise ValueError(f"model file {str(path)!r} has no build(**options) function")
    try:
        model = module.build(**options)
    except (TypeError, ValueError) as exc:
        if (type(exc) not in (TypeError, ValueError)      # e.g. ModalFileError: as it is
                or not any(repr(k) in str(exc) for k in options)):  # not about an option name
            raise
        import inspect                 # a wrong option: say which options build() takes
        raise type(exc)(f"{exc} [model file {str(path)!r}: build{inspect.signature(module.build)}"
                        f"]") from exc
    from .model import Model
    if not isinstance(model, Model):
        raise TypeError(f"model file {str(path)!r}: build() must return a symrail Model, "
                        f"got {type(model).__name__}")
    return model, module


def _exec(model, text) -> types.ModuleType:
    module = types.ModuleType(f"symrail_built_{model.name}")
    module.__file__ = None
    exec(compile(text, f"<symrail generated {model.name}>", "exec"), module.__dict__)
    return module


def build(model) -> types.ModuleType:
    """The generated module of ``model`` compiled in memory (no file is written)."""
    from .model import Model
    if not isinstance(model, Model):
        hint = (" (load_model returns (model, module): use load_model(...)[0])"
                if isinstance(model, tuple) else "")
        raise TypeError(f"build: expected a symrail Model, got {type(model).__name__}{hint}")
    return _exec(model, generate_source(model, source=f"<{model.name}>"))
