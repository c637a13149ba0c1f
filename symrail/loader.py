"""Find model files (``models/NAME.py``) and import generated modules
(``generated/NAME.py``) by path, without sympy.

A bare name is looked up in ``./models`` (``./generated``) first, then in the folder of
the same name in the symrail checkout the package runs from (an editable install), then
in the copies a wheel carries (``symrail/_models``, ``symrail/_generated``), so a user's
own folder of models does not hide the reference vehicle's.
"""

from __future__ import annotations

import functools
import importlib.util
import sys
from pathlib import Path

__all__ = ["checkout", "generated_dir", "generated_for", "import_generated", "is_packaged",
           "search_folders", "models_dir", "find_model", "find_generated",
           "vehicle_models_dir"]

VEHICLE_TOML = "reference-vehicle.toml"


def checkout() -> Path | None:
    """The source checkout symrail runs from (an editable install), or None (a wheel)."""
    root = Path(__file__).resolve().parent.parent
    if (root / "pyproject.toml").is_file() and (root / "models").is_dir():
        return root
    return None


_PACKAGED = Path(__file__).resolve().parent           # symrail/_models, symrail/_generated


def search_folders(kind: str, directory=None) -> list:
    """Where ``kind`` ("models" or "generated") files are looked up, in order."""
    if directory is not None:
        return [Path(directory)]
    out = [Path.cwd() / kind]
    root = checkout()
    if root is not None and (root / kind).resolve() != out[0].resolve():
        out.append(root / kind)
    elif root is None and (_PACKAGED / f"_{kind}").is_dir():
        out.append(_PACKAGED / f"_{kind}")              # a wheel's copies
    return out


def is_packaged(folder) -> bool:
    """True for a wheel's read-only copies (``symrail/_models``, ``symrail/_generated``)."""
    f = Path(folder).resolve()
    return f.parent == _PACKAGED and f.name in ("_models", "_generated")


def generated_for(models_folder) -> Path:
    """The generated modules of a models folder: ``generated/`` beside it (a checkout or a
    project), or ``_generated/`` beside a wheel's ``_models/``."""
    folder = Path(models_folder).resolve()
    if folder.name == "_models" and (folder.parent / "_generated").is_dir():
        return folder.parent / "_generated"
    return folder.parent / "generated"


def generated_dir(directory=None) -> Path:
    """The folder of generated modules: ``directory``, else ``./generated``, else the
    checkout's ``generated/``, else a wheel's ``symrail/_generated``."""
    folders = search_folders("generated", directory)
    return next((p for p in folders if p.is_dir()), folders[-1])


def models_dir(directory=None) -> Path:
    """The folder of model files: ``directory``, else ``./models``, else the checkout's
    ``models/``, else a wheel's ``symrail/_models``, so that the command line works from
    any folder.

    Raises
    ------
    FileNotFoundError
        When ``directory`` is not given and neither folder exists.
    """
    folders = search_folders("models", directory)
    found = next((p for p in folders if p.is_dir()), None)
    if directory is not None:
        return Path(directory)
    if found is None:
        raise FileNotFoundError(f"no models/ folder in {str(Path.cwd())!r} and none beside the "
                                f"symrail package; run from a symrail checkout or pass "
                                f"--models-dir")
    return found


def vehicle_models_dir(directory=None) -> Path:
    """The models folder holding ``reference-vehicle.toml``: ``directory``, else the first
    of ``./models``, the checkout's ``models/`` and a wheel's ``symrail/_models`` that has
    it."""
    folders = search_folders("models", directory)
    for folder in folders:
        if (folder / VEHICLE_TOML).is_file():
            return folder
    where = " or ".join(repr(str(p)) for p in folders)
    raise FileNotFoundError(f"no {VEHICLE_TOML} in {where} (pass --models-dir, the folder "
                            f"holding it)")


def _generate_hint(stem, text, directory) -> str:
    """How to write the missing generated module ``stem`` where it is looked up: a
    ``symrail generate`` command that works from here, or what to write first."""
    import shlex
    path = Path(text)
    where = None                         # the folder the lookup would find it in
    if len(path.parts) > 1 or "/" in text or "\\" in text:   # a path: that very file
        if directory is not None or path.is_absolute() or path.parts[0] != "generated":
            where = path.parent          # (a relative generated/X.py: the default folders)
    elif directory is not None:
        where = Path(directory)
    model = None
    if where is not None and where.name == "generated" and \
            (where.parent / "models" / f"{stem}.py").is_file():
        model = where.parent / "models" / f"{stem}.py"      # a project's models/ beside it
    if model is None:
        try:
            model = find_model(stem)
        except (FileNotFoundError, OSError, ValueError):
            model = None
    out = f" --out {shlex.quote(str(where))}" if where is not None else ""
    if model is None:
        folders = " or ".join(repr(str(f)) for f in search_folders("models") if f.is_dir())
        return (f" (no model file {stem}.py either{' in ' + folders if folders else ''}: "
                f"write models/{stem}.py with a build() function, then run "
                f"`symrail generate models/{stem}.py{out}`)")
    if where is None:
        arg = stem if model.parent.resolve() in {f.resolve() for f in search_folders("models")
                                                 if f.is_dir()} else str(model)
        if is_packaged(model.parent):
            out = " --out generated"             # a wheel's copies are not rewritten
        return f" (write it with `symrail generate {shlex.quote(arg)}{out}`)"
    return f" (write it with `symrail generate {shlex.quote(str(model))}{out}`)"


def _find(kind: str, name, directory=None) -> Path:
    text = str(name)
    path = Path(text)
    folders = search_folders(kind, directory)
    stem = text[:-3] if text.endswith(".py") else text      # "my.v2" is a name, not a path
    if len(path.parts) > 1 or "/" in text or "\\" in text:   # a path (also "./x.py")
        if path.is_file():
            return path
        if directory is None and not path.is_absolute() and path.parts[0] == kind:
            for folder in folders[1:]:                      # "models/x.py" of the checkout
                if (folder / Path(*path.parts[1:])).is_file():   # or of a wheel's copies
                    return folder / Path(*path.parts[1:])
        stem = path.name[:-3] if path.name.endswith(".py") else path.name
    else:                                                    # a name, or NAME.py
        for folder in folders:
            if (folder / f"{stem}.py").is_file():
                return folder / f"{stem}.py"
        if directory is None and text.endswith(".py") and path.is_file():
            return path                                      # a file of the current folder
    known = sorted({p.stem for f in folders if f.is_dir() for p in f.glob("*.py")
                    if not p.name.startswith("_")})
    import difflib
    close = difflib.get_close_matches(stem, known, n=1)
    label = "model file" if kind == "models" else "generated module"
    raise FileNotFoundError(
        f"{label} {text!r} does not exist"
        + (f"; did you mean {close[0]!r}?" if close else "")
        + (f"; {kind} in {' and '.join(repr(str(f)) for f in folders if f.is_dir())}: "
           f"{', '.join(known)}" if known else "")
        + (_generate_hint(stem, text, directory) if kind == "generated" else ""))


def find_model(name, directory=None) -> Path:
    """The model file for ``name``: a path (``models/X.py`` also in the checkout or a
    wheel), or a name (or ``NAME.py``) looked up in ``./models``, then the checkout's
    ``models/`` or a wheel's ``symrail/_models`` (or in ``directory`` alone)."""
    return _find("models", name, directory)


def find_generated(name, directory=None) -> Path:
    """The generated module for ``name``: a path (``generated/X.py`` also in the checkout
    or a wheel), or a name (or ``NAME.py``) looked up in ``./generated``, then the
    checkout's ``generated/`` or a wheel's ``symrail/_generated`` (or in ``directory``
    alone)."""
    return _find("generated", name, directory)


def import_generated(name: str, directory=None):
    """Import a generated module by name (see :func:`find_generated`) or path, cached per
    path, modification time and size, so a regenerated file is imported afresh.

    The file's text is verified before it runs (:func:`symrail.verify.verify_source`): a
    module that holds anything but what symrail's generator writes is not run.  What runs
    is what was verified: the syntax tree of the generated part that was checked, compiled,
    and the fixed part the text was found to end with, byte for byte, as this
    installation's own ``_engine.py`` and ``_integrity.py`` compile (see
    :func:`_fixed_code`); the engine's functions therefore name ``symrail/_engine.py``
    (and its line numbers) in tracebacks, not the generated file.

    Raises
    ------
    symrail.verify.UnverifiedModuleError
        The text is not generator output (edited by hand, or written by another symrail
        release); the message names the first offending line.
    """
    from .verify import verified_head
    path = find_generated(name, directory)
    stat = path.stat()   # a regenerated file (new mtime or size) is imported afresh
    key = (f"symrail_generated_{path.stem}_"
           f"{abs(hash((str(path.resolve()), stat.st_mtime_ns, stat.st_size)))}")
    if key in sys.modules:
        return sys.modules[key]
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise ValueError(f"{str(path)!r} is not a generated module (not UTF-8 text: "
                         f"{err.reason} at byte {err.start})") from None
    head = verified_head(text, repr(str(path)))      # the checked tree, not a re-read
    spec = importlib.util.spec_from_file_location(key, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[key] = module
    try:
        for code in _compiled(head, str(path)):
            exec(code, module.__dict__)
    except BaseException:
        del sys.modules[key]
        raise
    return module


def _compiled(head, filename):
    """The code a verified module runs, in order: its generated part (the syntax tree
    :func:`symrail.verify.verified_head` checked) and the fixed part (:func:`_fixed_code`).
    Run one after the other in one namespace they do what the module's whole text does:
    the generated part has no ``from __future__`` import (verify admits none) and ends
    with a complete statement, and the fixed part sets no ``__doc__`` (tests check)."""
    return (_compile(head, filename), *_fixed_code())


def _compile(source, filename):
    """``source`` (verified text or syntax tree) compiled as a module file is, with no
    ``from __future__`` flag of this file."""
    return compile(source, filename, "exec", dont_inherit=True)


@functools.lru_cache(maxsize=1)
def _fixed_code() -> tuple:
    """The code of the fixed part, once per process: for ``_engine.py``, then
    ``_integrity.py``, the code Python's import system gives for this installation's file
    (its ``.pyc`` when one is valid, as for every module of symrail) when the file still
    holds the text :func:`symrail.verify.fixed_pieces` read, else that text compiled.

    No cache of symrail's own is written or read: a ``.pyc`` is trusted exactly as
    Python trusts the ``.pyc`` of ``symrail/verify.py`` itself (same folder, same
    validation against its source), so it opens no way around the verification that a
    forged ``verify`` bytecode would not open first."""
    from importlib.machinery import SourceFileLoader

    from .verify import FIXED_FILES, fixed_pieces
    codes = []
    for file, piece in zip(FIXED_FILES, fixed_pieces()):
        path = str(file)
        loader = SourceFileLoader(f"symrail.{file.stem}", path)
        code = loader.get_code(loader.name)
        if loader.get_source(loader.name).rstrip("\n") != piece:   # changed since it was read
            code = _compile(piece, path)
        codes.append(code)
    return tuple(codes)
