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
    sensitivity(f_hz, wrt, **params) -> complex (len(wrt), *batch, n_outputs, n_inputs, n_f)
    to_ss(**params)        -> control.StateSpace
    to_frd(f_hz, **params) -> control.FrequencyResponseData

Output is deterministic (the same model gives the same bytes) and carries a
header with the generator versions, the model's fingerprint, the hash of the
model's source files and the hash of the whole file but that hash's own line
(checked at import).

Nothing a user wrote becomes code: every string from the model (names,
description, units, file names and paths) enters the module as a literal made
with ``repr`` (or a triple-quoted docstring checked to read back exactly), in
comments as JSON, and every identifier is an ASCII name checked against the
names the module defines or imports.  The generated text must pass
:func:`symrail.verify.verify_source`, the check that ``import_generated`` and
``generate --check`` apply to committed modules before running them.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import json
import keyword
import os
import shlex
import unicodedata
import sys
import types
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from . import __version__
from .verify import (BODY_MARK, GENERATED_PREFIX, HASH_FIELD, VERSION, engine_names,
                     file_hash, fixed_tail, is_generated_text, verify_source)

__all__ = ["generate_source", "write_module", "load_model", "build", "model_sources",
           "replaceable", "is_generated_text", "ModelFileError", "BODY_MARK",
           "GENERATED_PREFIX"]

_RESERVED = {"np", "pi", "sqrt", "exp", "log", "sin", "cos", "_types"}  # names the code
# imports; the engine's own names and keywords come from verify.engine_names()


def _check_identifiers(model, params, imported):
    """Refuse parameter names that Python would read as another name of the module."""
    seen = {}
    for name in params:
        folded = unicodedata.normalize("NFKC", name)
        if not name.isascii() or not name.isidentifier() or keyword.iskeyword(name):
            raise ValueError(f"{model.name}: parameter name {name!r} is not an ASCII Python "
                             f"identifier (Python reads it as {folded!r})")
        if folded in seen:
            raise ValueError(f"{model.name}: parameter names {seen[folded]!r} and {name!r} "
                             f"are the same identifier to Python")
        seen[folded] = name
    defined = _RESERVED | set(imported) | engine_names() | _INTERFACE_NAMES
    clash = sorted(set(seen) & defined)
    if clash:
        raise ValueError(f"{model.name}: parameter names {clash} clash with names used in "
                         f"generated code; rename them")


_INTERFACE_NAMES = {"MODEL", "DOFS", "STATES", "INPUTS", "INPUT_POSITIONS", "INPUT_UNITS",
                    "OUTPUTS", "OUTPUT_UNITS", "PARAMETERS", "UNITS", "DESCRIPTIONS",
                    "__all__", "_local_raw", "_shape", "_HM", "_HC", "_HK", "_local_sens",
                    "_dH", "_N_SENS", "_SENS_P", "_SENS_H", "_SENS_I", "_SENS_J", "_TQ"}


def _docstring(text: str) -> str:
    """``text`` as a Python string literal: triple-quoted when that reads back exactly
    (printable, no backslash, no triple quote), else ``repr``."""
    plain = (all(ch == "\n" or ch.isprintable() for ch in text) and "\\" not in text
             and '"""' not in text and not text.endswith('"'))
    literal = f'"""{text}"""' if plain else repr(text)
    node = ast.parse(literal).body[0].value         # read back (parsed, never evaluated)
    if not (isinstance(node, ast.Constant) and node.value == text):
        literal = repr(text)                         # the guarantee, whatever the text
    return literal


def _comment(value) -> str:
    """A value for a ``# key: value`` header line: JSON, ASCII, on one line."""
    return json.dumps(value, ensure_ascii=True)


def _version(text: str) -> str:
    """A version string as the header's first line may hold it (digits, letters, . + -)."""
    if not VERSION.fullmatch(text):
        raise ValueError(f"version {text!r} is not of the form {VERSION.pattern}")
    return text


def _command(source: str) -> str:
    """The regenerate command for the header, when ``source`` is plain printable ASCII."""
    if source and source.isascii() and source.isprintable():
        return f"symrail generate {shlex.quote(source)}"
    return "symrail generate, on the model file named in the source field"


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


_KIND = {"M": 0, "C": 1, "K": 2}


def _sens_function(params, layout, symbols):
    """Source of ``_local_sens(shape, *params)`` and its constant maps: the derivative of
    every local M, C, K entry with respect to every parameter it holds (CSE'd), entry ``e``
    being d(local ``H[_SENS_H[e]]`` [_SENS_I[e], _SENS_J[e]]) / d(parameter
    ``_SENS_P[e]``), with ``_SENS_H`` 0 for M, 1 for C, 2 for K."""
    rows, derivs = [], []
    for k, name in enumerate(params):
        sym = symbols[name]
        for key, i, j, expr in layout:
            if sym in expr.free_symbols:
                d = sp.diff(expr, sym)
                if d != 0:
                    rows.append((k, _KIND[key], i, j))
                    derivs.append(d)
    repl, reduced = sp.cse(derivs, symbols=sp.numbered_symbols("_y"), order="canonical")
    printer = NumPyPrinter({"fully_qualified_modules": False})
    consts = [f"_N_SENS = {len(rows)}"]
    for col, name in enumerate(("_SENS_P", "_SENS_H", "_SENS_I", "_SENS_J")):
        consts.append(f"{name} = np.array({[r[col] for r in rows]!r}, dtype=int)")
    lines = [f"def _local_sens({', '.join(['_shape', *params])}):",
             '    """Derivatives of the local M, C, K entries by the parameters (generated)."""']
    lines += [f"    {sym} = {printer.doprint(expr)}" for sym, expr in repl]
    lines.append("    _dH = np.zeros(_shape + (_N_SENS,))")
    for e, expr in enumerate(reduced):
        lines.append(f"    _dH[..., {e}] = {printer.doprint(expr)}")
    lines.append("    return _dH")
    return consts, lines, printer.module_imports


def _coo(name, shape, triples):
    """Source building a constant dense array from (row, col, value) triples."""
    rows = ", ".join(str(r) for r, _, _ in triples)
    cols = ", ".join(str(c) for _, c, _ in triples)
    vals = ", ".join(repr(float(v)) for _, _, v in triples)
    lines = [f"{name} = np.zeros({shape!r})"]
    if triples:
        lines.append(f"{name}[[{rows}], [{cols}]] = [{vals}]")
    return lines


def _exact(value):
    """``value`` with every str (also a subclass's, whose repr could be anything) an exact
    str, every float an exact float: what ``repr`` may safely be trusted with."""
    if isinstance(value, str):
        return str.__str__(value)
    if value is None:
        return None
    if isinstance(value, float):
        return float.__float__(value)
    if isinstance(value, int) and not isinstance(value, bool):
        return int.__int__(value)
    if isinstance(value, tuple):
        return tuple(_exact(v) for v in value)
    if isinstance(value, list):
        return [_exact(v) for v in value]
    raise TypeError(f"generate_source: cannot write {type(value).__name__} {value!r} as a "
                    f"literal")


def _lit(value) -> str:
    """``value`` (str, number, None, or a list/tuple of them) as a Python literal."""
    return repr(_exact(value))


def _tuple(names):
    return "(" + "".join(f"{_lit(n)}, " for n in names) + ")"


def model_sources(module) -> list:
    """Files a model module declares it was built from: itself and its ``DATA_FILES``."""
    base = Path(module.__file__).resolve()
    return [base] + [(base.parent / f).resolve() for f in getattr(module, "DATA_FILES", ())]


def _sources_sha(files) -> str:
    h = hashlib.sha256()
    for f in files:
        # a file name that is not UTF-8 arrives with surrogate escapes (os.fsdecode)
        h.update(Path(f).name.encode("utf-8", "surrogateescape") + b"\0" + Path(f).read_bytes()
                 + b"\0")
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
            YC[o.order] += [(row, asm.index[k], c) for k, c in sorted(model.motion(o).items())]
        elif isinstance(o, Force):
            for name in o.elements:
                loc = by_name[name]
                P.append((row, offsets[name] + loc.terminal_index(o.on), 1.0))
    return n_local, L, layout, YC, P


def _structure(asm, layout):
    """The reduction's coordinates: ``q = T y`` with the mass matrix ``diag(M_II, 0)`` in
    ``y`` (:func:`symrail.statespace.mass_coordinates`, exact, from the components' local
    mass matrices); the inertial coordinates ``R``, and the massless ones split into those
    with a first-order state ``DD`` and the condensed ones ``SS``
    (:func:`symrail.statespace.split_massless`, decided on the massless block of ``T^T C
    T`` and ``T^T K T`` at generic parameter values).

    Returns ``R, DD, SS, T`` (None when ``y = q``) and the coordinates' names.
    """
    import numpy as np

    from .statespace import generic_values, mass_coordinates, split_massless
    n = len(asm.dofs)
    maps = {}
    off = 0
    for loc in asm.locals:
        for a, m in enumerate(loc.maps):
            maps[off + a] = m
        off += len(loc.keys)
    inertial = set()
    for key, i, j, _ in layout:
        if key == "M":
            inertial |= set(maps[i]) | set(maps[j])
    coupled = sorted(g - n for g in inertial if g >= n)
    if coupled:                 # an inerter on an input: Mu != 0, no proper state space
        from .model import ModelError
        names = [asm.inputs[k] for k in coupled]
        raise ModelError(f"{asm.model.name}: input(s) {names} carry inertia (Mu != 0: an "
                         f"Inerter joined to an Input puts the input's acceleration into the "
                         f"equations), which a proper state space does not have; join the "
                         f"inerter through a spring or damper, or use an AirSpring's m_pipe")
    blocks = [(f"{type(loc.component).__name__} {loc.component.name!r}", loc.matrices["M"],
               loc.maps) for loc in asm.locals]
    coords = mass_coordinates(blocks, n, asm.dofs, asm.model.parameters(), asm.model.name)
    R, massless = list(coords.inertial), list(coords.massless)
    T = None if coords.T is None else np.array(coords.T.tolist(), dtype=float)
    # the massless block of T^T C T, T^T K T: the entries on the dofs the massless
    # coordinates move (themselves, and the inertial dofs T joins to them)
    moved = sorted({g for j in massless for g in ([j] if T is None else np.nonzero(T[:, j])[0])})
    pos = {g: k for k, g in enumerate(moved)}
    values = generic_values(asm.model.parameters())
    block = {key: np.zeros((len(moved), len(moved))) for key in "CK"}
    for key, i, j, expr in layout:
        if key == "M":
            continue
        rows = [(pos[g], c) for g, c in maps[i].items() if g in pos]
        cols = [(pos[g], c) for g, c in maps[j].items() if g in pos]
        if rows and cols:
            v = float(expr.xreplace(values))
            for a, ca in rows:
                for b, cb in cols:
                    block[key][a, b] += v * ca * cb
    Tm = (np.eye(n) if T is None else T)[np.ix_(moved, massless)]
    C, K = (Tm.T @ block[key] @ Tm for key in "CK")
    states, condensed = split_massless(C, K, [asm.dofs[i] for i in massless], asm.model.name)
    return (R, [massless[k] for k in states], [massless[k] for k in condensed], T,
            coords.names)


def generate_source(model, source: str = "", source_files=()) -> str:
    """Text of the generated module for ``model`` (``source``: path shown in the header).

    The module evaluates each component's local M, C, K from CSE'd sympy
    expressions and assembles them numerically (``L^T H L``); its state space is
    the numeric twin of :func:`symrail.statespace.state_space`.
    """
    from .derive import assembly
    asm = assembly(model)
    params = list(model.parameters())
    if not model.outputs:
        raise ValueError(f"{model.name}: the model has no outputs; add Displacement, "
                         f"Velocity, Acceleration or Force outputs before generating")
    n_local, L, layout, YC, P = _layout(asm)
    R, DD, SS, T, coords = _structure(asm, layout)
    orders = tuple(k for k in range(3) if YC[k] or (P and k < 2))
    local_lines, imports = _local_function(params, layout)
    sens_consts, sens_lines, sens_imports = _sens_function(
        params, layout, {n: p.symbol for n, p in model.parameters().items()})
    funcs = sorted(imports.get("numpy", set()) | sens_imports.get("numpy", set()))
    _check_identifiers(model, params, funcs)
    if not isinstance(source, str):
        raise TypeError(f"generate_source: source must be a str, got {type(source).__name__}")
    states = ([coords[i] for i in R] + [f"{coords[i]}_dot" for i in R]
              + [coords[i] for i in DD])
    N, no = len(asm.index), len(model.outputs)
    Pm = model.parameters()
    x_in, u_in = model.input_positions, model.input_units
    doc = [
        f'{_exact(model.name)}: {_exact(model.description) or "generated symrail model"}',
        "",
        f"Generated by symrail from {_exact(source) or 'a model'}; do not edit.",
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
        "sensitivity(f_hz, wrt, **params) -> d frf / d params, (len(wrt), *batch, ...);",
        "mck, output_maps, abcd (states named after dofs, shifted by the inputs where",
        "damping joins a dof to an input: see abcd); to_ss, to_frd (python-control).",
    ]
    body = [
        _docstring("\n".join(doc) + "\n"),
        "import types as _types",
        "",
        "import numpy as np",
        *([f"from numpy import {', '.join(funcs)}"] if funcs else []),
        "",
        "__all__ = ['MODEL', 'DOFS', 'STATES', 'INPUTS', 'INPUT_POSITIONS', 'INPUT_UNITS', "
        "'OUTPUTS', 'OUTPUT_UNITS', 'PARAMETERS', 'UNITS',",
        "           'DESCRIPTIONS', 'mck', 'output_maps', 'abcd', 'state_shift', 'frf',",
        "           'sensitivity', 'to_ss', 'to_frd']",
        "",
        f"MODEL = {_lit(model.name)}",
        f"DOFS = {_tuple(asm.dofs)}",
        f"STATES = {_tuple(states)}",
        f"INPUTS = {_tuple(asm.inputs)}",
        "INPUT_POSITIONS = _types.MappingProxyType({",
        *[f"    {_lit(u)}: {_lit(x_in[u])}," for u in asm.inputs],
        "})",
        "INPUT_UNITS = {",
        *[f"    {_lit(u)}: {_lit(u_in[u])}," for u in asm.inputs],
        "}",
        f"OUTPUTS = {_tuple(model.output_names)}",
        "OUTPUT_UNITS = {",
        *[f"    {_lit(o.name)}: {_lit(o.unit)}," for o in model.outputs],
        "}",
        "PARAMETERS = _types.MappingProxyType({",
        *[f"    {_lit(n)}: {_lit(Pm[n].default)}," for n in params],
        "})",
        "UNITS = {",
        *[f"    {_lit(n)}: {_lit(Pm[n].unit)}," for n in params],
        "}",
        "DESCRIPTIONS = {",
        *[f"    {_lit(n)}: {_lit(Pm[n].description)}," for n in params],
        "}",
        f"_NONNEGATIVE = frozenset({_lit(sorted(n for n in params if Pm[n].nonnegative))})",
        f"_ORDERS = {orders!r}",
        f"_N_LOCAL = {n_local}",
        f"_R = np.array({R!r}, dtype=int)",
        f"_DD = np.array({DD!r}, dtype=int)",
        f"_SS = np.array({SS!r}, dtype=int)",
        *_coo("_L", (n_local, N), L),
        *_coo("_P", (no, n_local), P),
        *[line for k in range(3) for line in _coo(f"_YC{k}", (no, N), YC[k])],
        "_YC = (_YC0, _YC1, _YC2)",
        *_coo("_TQ", (0, 0) if T is None else T.shape,
              [] if T is None else [(i, j, T[i, j]) for i in range(T.shape[0])
                                    for j in range(T.shape[1]) if T[i, j] != 0]),
        *sens_consts,
        "",
        "",
        *local_lines,
        "",
        "",
        *sens_lines,
    ]
    body_text = "\n".join(body) + fixed_tail()
    files_sha = _sources_sha(source_files) if source_files else ""
    # the first two lines hold no text of the model's: Python reads an encoding declaration
    # ("coding: ...") there when it imports the file directly
    header = [
        f"# Generated by symrail {_version(__version__)} (sympy {_version(sp.__version__)}).",
        "# DO NOT EDIT: a symrail-generated module; its source and hashes follow.",
        f"# source: {_comment(source)}",
        f"# regenerate: {_command(source)}",
        f"# model-sha256: {model.fingerprint()}",
        f"# sources: {_comment([Path(f).name for f in source_files])}",
        f"# sources-sha256: {files_sha}",
    ]
    text = "\n".join(header) + "\n" + BODY_MARK + body_text
    text = text.replace(BODY_MARK, f"{HASH_FIELD}{file_hash(text)}\n" + BODY_MARK, 1)
    verify_source(text, f"the module generated from {model.name}")   # never fails silently
    return text


def replaceable(path) -> str | None:
    """Why ``write_module`` will not replace ``path``, or None when it may (``path`` does not
    exist, or is a file that is itself a generated module)."""
    path = Path(path)
    if not (path.exists() or path.is_symlink()):
        return None
    if not path.is_file():
        return f"{str(path)!r} exists and is not a file"
    try:
        with open(path, "rb") as fh:
            head = fh.read(len(GENERATED_PREFIX))
    except OSError as err:
        return f"{str(path)!r} cannot be read ({err.strerror or err})"
    if not is_generated_text(head):
        return (f"{str(path)!r} exists and is not a symrail-generated module (its first line "
                f"does not start with {GENERATED_PREFIX.strip()!r})")
    return None


def write_module(text: str, path) -> Path:
    """Write ``text`` to ``path`` atomically (a temporary ``.NAME.<random>.tmp`` in the same
    folder, renamed over ``path``; removed on any exception).

    Raises
    ------
    ValueError
        ``path`` exists and is not itself a symrail-generated module (a model file, a file
        of the user's, a folder): it is never replaced.
    """
    from ._files import atomic_write
    path = Path(path)
    why = replaceable(path)
    if why:
        raise ValueError(f"write_module: {why}; symrail only replaces generated modules")

    def fill(tmp):
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
    return atomic_write(path, fill)


class ModelFileError(ValueError):
    """An exception raised inside a model file, at its import or in its ``build()``
    (``RuntimeError``, ``NameError``, ``RecursionError``, ``sys.exit()``, ...), told in one
    line naming the file and the line of the model file where it happened; the original
    exception is its ``__cause__``."""


_PACKAGE_DIR = str(Path(__file__).resolve().parent)
_SYMRAIL_ERRORS = (ValueError, TypeError, KeyError, OSError, ImportError, Warning)
"""The kinds of symrail's own one-line errors (and warnings turned errors by -W error):
raised by symrail's code on what a model file asked of it, they keep their type and text."""


def _frames(exc):
    tb, out = exc.__traceback__, []
    while tb is not None:
        out.append((tb.tb_frame.f_code.co_filename, tb.tb_lineno))
        tb = tb.tb_next
    return out


def _symrail_error(exc) -> bool:
    """True for one of symrail's own clear errors: raised in symrail's package code
    (symrail/*.py, not a model in symrail/_models) and of the kinds the CLI prints."""
    frames = _frames(exc)
    return (isinstance(exc, _SYMRAIL_ERRORS) and not isinstance(exc, ModelFileError)
            and bool(frames)
            and os.path.dirname(os.path.abspath(frames[-1][0])) == _PACKAGE_DIR)


def _lines_in(path, frames):
    mine = {str(path), os.path.abspath(path), str(Path(path).resolve())}
    return mine, [line for file, line in frames if file in mine]


def _note_line(path, exc):
    """Add to symrail's own error the model file's line that led to it (the CLI prints
    notes on the error's line)."""
    _, lines = _lines_in(path, _frames(exc))
    if lines and str(path) not in str(exc):
        exc.add_note(f"model file {str(path)!r}, line {lines[-1]}")


def _shown(value, how) -> str:
    """``how(value)``, or a stand-in when that itself fails (a broken ``__str__``)."""
    try:
        return how(value)
    except Exception:                          # noqa: BLE001 -- any failure: a stand-in
        return f"<{type(value).__name__} that cannot be printed>"


def _raised_in(path, exc, when) -> str:
    """One line: the model file, the line of it where ``exc`` happened, and ``exc``."""
    frames = _frames(exc)
    mine, lines = _lines_in(path, frames)
    at = f", line {lines[-1]}" if lines else ""
    if frames and frames[-1][0] not in mine:
        file, line = frames[-1]
        origin = f" (raised in {file!r}, line {line})"
    else:
        origin = ""
    if isinstance(exc, SystemExit):
        return (f"model file {str(path)!r}{at}: {when}, it called "
                f"sys.exit({_shown(exc.code, repr)}) (SystemExit); a model file must define "
                f"build() returning a symrail Model, not exit{origin}")
    text = " ".join(_shown(exc, str).split())
    if len(text) > 300:
        text = text[:297] + "..."
    return (f"model file {str(path)!r}{at}: {type(exc).__name__} {when}"
            + (f": {text}" if text else "") + origin)


class model_file_errors:
    """``with model_file_errors(path, "while generating it"):`` -- an exception raised by
    the model file's own code while symrail works on its model (a method of a component
    class the file defines, say) becomes a :class:`ModelFileError` naming the file's line;
    symrail's own errors get that line as a note; anything else passes as it is."""

    def __init__(self, path, when):
        self.path, self.when = Path(path), when

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        if not isinstance(exc, (Exception, SystemExit)) or isinstance(exc, ModelFileError):
            return False
        if not _lines_in(self.path, _frames(exc))[1]:
            return False                       # the model file's code is not involved
        if _symrail_error(exc):
            _note_line(self.path, exc)
            return False
        raise ModelFileError(_raised_in(self.path, exc, self.when)) from exc


def load_model(path, **options):
    """Import ``models/NAME.py`` (by path) and return ``(build(**options), module)``.

    Raises
    ------
    ModelFileError
        An exception raised inside the model file, at its import or in ``build()``
        (``sys.exit()`` included), naming the file and the line; symrail's own errors
        (``ValueError``, ``TypeError`` ... raised by symrail on what the file asked of it)
        keep their type.  ``KeyboardInterrupt`` is not caught.
    """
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
        sys.modules.pop(name, None)
        where = ("" if err.filename in (None, str(path)) or Path(err.filename) == path
                 else f" (in {str(err.filename)!r}, which it imports)")
        raise ModelFileError(f"model file {str(path)!r}: syntax error at line {err.lineno}"
                             f"{where}: {err.msg}") from None
    except (Exception, SystemExit) as exc:       # KeyboardInterrupt still interrupts
        sys.modules.pop(name, None)
        if _symrail_error(exc):
            _note_line(path, exc)
            raise
        raise ModelFileError(_raised_in(path, exc, "importing it")) from exc
    if not callable(getattr(module, "build", None)):
        raise ValueError(f"model file {str(path)!r} has no build(**options) function (a "
                         f"helper file that models import is not a model: name it "
                         f"_{path.name} and symrail generate skips it)")
    try:
        model = module.build(**options)
    except (Exception, SystemExit) as exc:
        if sys.modules.get(name) is module:         # no half-made model left importable
            del sys.modules[name]
        if (type(exc) in (TypeError, ValueError)      # e.g. ModalFileError: as it is
                and any(repr(k) in str(exc) for k in options)):   # about an option name
            import inspect             # a wrong option: say which options build() takes
            raise type(exc)(f"{exc} [model file {str(path)!r}: "
                            f"build{inspect.signature(module.build)}]") from exc
        if _symrail_error(exc):
            _note_line(path, exc)
            raise
        raise ModelFileError(_raised_in(path, exc, "in build()")) from exc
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
