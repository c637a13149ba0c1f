"""Import generated modules (``generated/NAME.py``) by path, without sympy."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

__all__ = ["generated_dir", "import_generated", "models_dir"]


def generated_dir(directory=None) -> Path:
    """The folder of generated modules: ``directory``, else ``./generated``, else the
    ``generated/`` folder beside the symrail package (a source checkout)."""
    if directory is not None:
        return Path(directory)
    here = Path.cwd() / "generated"
    if here.is_dir():
        return here
    return Path(__file__).resolve().parent.parent / "generated"


def models_dir(directory=None) -> Path:
    """The folder of model files: ``directory``, else ``./models``, else the ``models/``
    folder beside the symrail package (a source checkout), so that the command line works
    from any folder.

    Raises
    ------
    FileNotFoundError
        When ``directory`` is not given and neither folder exists.
    """
    if directory is not None:
        return Path(directory)
    here = Path.cwd() / "models"
    if here.is_dir():
        return here
    checkout = Path(__file__).resolve().parent.parent     # a source checkout, not site-packages
    if (checkout / "models").is_dir() and (checkout / "pyproject.toml").is_file():
        return checkout / "models"
    raise FileNotFoundError(f"no models/ folder in {str(Path.cwd())!r} and none beside the "
                            f"symrail package; run from a symrail checkout or pass "
                            f"--models-dir")


def import_generated(name: str, directory=None):
    """Import ``<directory>/<name>.py`` (cached per path, modification time and size, so
    a regenerated file is imported afresh)."""
    path = generated_dir(directory) / f"{name}.py"
    if not path.is_file():
        raise FileNotFoundError(f"generated module {str(path)!r} does not exist; run "
                                f"`symrail generate models/{name}.py`")
    stat = path.stat()   # a regenerated file (new mtime or size) is imported afresh
    key = (f"symrail_generated_{name}_"
           f"{abs(hash((str(path.resolve()), stat.st_mtime_ns, stat.st_size)))}")
    if key in sys.modules:
        return sys.modules[key]
    spec = importlib.util.spec_from_file_location(key, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    sys.modules[key] = module
    return module
