"""Every notebook under notebooks/ runs top to bottom without error (nbclient)."""

import os
from pathlib import Path

import nbformat
import pytest

from conftest import REPO

NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))


def test_there_are_notebooks():
    names = {p.name for p in NOTEBOOKS}
    assert {"01_suspension_dynamic_stiffness.ipynb", "02_vehicle_response.ipynb",
            "03_carbody_models.ipynb"} <= names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_and_is_stored_without_outputs(path, monkeypatch):
    from nbclient import NotebookClient
    nb = nbformat.read(path, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), \
        f"{path.name} is stored with outputs; clear them"
    monkeypatch.setenv("JUPYTER_PLATFORM_DIRS", "1")
    monkeypatch.setenv("PYTHONPATH", str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    client = NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(Path(path).parent)}})
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors


def test_notebooks_are_in_step_with_their_generator(tmp_path):
    import shutil
    import subprocess

    from conftest import PYTHON, subprocess_env
    script = REPO / "notebooks" / "make_notebooks.py"
    r = subprocess.run([PYTHON, str(script), "--check"], capture_output=True, text=True,
                       env=subprocess_env(), timeout=120)
    assert r.returncode == 0, r.stderr
    # the check fails for a notebook edited by hand (in a copy of the folder)
    copy = tmp_path / "notebooks"
    shutil.copytree(REPO / "notebooks", copy)
    edited = nbformat.read(copy / "02_vehicle_response.ipynb", as_version=4)
    edited.cells[0].source += "\nedited by hand"
    nbformat.write(edited, copy / "02_vehicle_response.ipynb")
    r = subprocess.run([PYTHON, str(copy / "make_notebooks.py"), "--check"], capture_output=True,
                       text=True, env=subprocess_env(), timeout=120)
    assert r.returncode == 1 and "02_vehicle_response.ipynb" in r.stderr
