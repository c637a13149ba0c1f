"""The benchmark harness keeps working (``benchmarks/run.py --smoke``); no timing asserts."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from scaled import scaled_carbody  # noqa: E402

from symrail.carbody import mode_shape  # noqa: E402


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "smoke.json"
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run.py"), "--smoke",
                           "--output", str(out)], capture_output=True, text=True, timeout=120,
                          cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    return json.loads(out.read_text()), proc.stdout


def test_smoke_json_keys(smoke):
    res, stdout = smoke
    assert {"meta", "control", "frf", "sweep", "floor", "memory", "import", "derivation",
            "targets", "table"} <= set(res)
    assert {"frf_s", "control_s", "control_no_slycot_s", "numpy_loop_s", "control_ratio",
            "numpy_loop_ratio"} <= set(res["frf"])
    assert {"frf_s", "control_loop_s", "control_ratio", "n_sets"} <= set(res["sweep"])
    assert {"residue_s", "write_s", "frf_over_residue"} <= set(res["floor"]["sweep"])
    assert {"sweep_peak_mib", "output_mib"} <= set(res["memory"])
    assert {"module_s", "numpy_s"} <= set(res["import"])
    case = res["derivation"]["cases"][0]
    assert case["status"] == "ok", case
    assert {"load_model", "derive", "generate", "write", "total", "n_states"} <= set(case)
    assert [t["target"] for t in res["targets"]][0] == "frf vs python-control, one set"
    assert all(t["status"] in {"PASS", "MISS", "n/a"} for t in res["targets"])
    assert res["table"] in stdout


def test_smoke_comparators_agree(smoke):
    # The comparators compute the same response independently (python-control's
    # tb05ad / solve loop, a numpy second-order solve, the residue floor): they must
    # agree with frf, else the timings compare different work.
    res, _ = smoke
    for key in ("control_rel_diff", "control_no_slycot_rel_diff", "numpy_loop_rel_diff"):
        assert res["frf"][key] < 1e-6, (key, res["frf"][key])
    assert res["sweep"]["control_rel_diff"] < 1e-6
    assert res["floor"]["sweep"]["residue_rel_diff"] < 1e-6
    # 2c times frf's condensed path and its residue sum: both must be the same response
    c = res["condensed"]["module"]
    assert c["condensed_rel_diff"] < 1e-9 and c["residue_rel_diff"] < 1e-9, c
    # 36 states: 8 carbody modes x 2 + 8 surge masses x 2 + 4 damper nodes
    # (models/reference-vehicle.toml header: 20 free dofs, 4 of them damper nodes)
    assert res["frf"]["n_states"] == 36


def test_scaled_carbody():
    table = scaled_carbody(12)
    assert table.n_modes == 12
    assert table.names[:6] == ("bounce", "pitch", "bending_1", "bending_2", "bending_3",
                               "bending_4")
    # floor law against the reference vehicle's floor modes (models/reference-vehicle.toml:
    # floor_3 7.5 Hz, floor_5 8.96 Hz, floor_7 11.14 Hz); floor_3..floor_8 are here
    freq = dict(zip(table.names, table.frequencies))
    np.testing.assert_allclose([freq["floor_3"], freq["floor_5"], freq["floor_7"]],
                               [7.5, 8.96, 11.14], rtol=5e-3)
    # bending shapes are the beam's (symrail.carbody.mode_shape, a second evaluation)
    x = np.array([8.75, -8.75, 8.75, 0.0, -8.75])
    np.testing.assert_allclose(table.shapes[:, 3], mode_shape(x, 25.0, 2), rtol=1e-12)
    # floor modes move 0.1 x their floor amplitude at the suspension points (TOML header)
    k = table.names.index("floor_4")
    np.testing.assert_allclose(table.phi("susp_front")[k], 0.1 * table.phi("floor_front")[k])
    with pytest.raises(ValueError, match="n_modes"):
        scaled_carbody(2)


def test_readme_table_is_written_between_its_markers_only(tmp_path):
    """`run.py --readme` replaces exactly the marked block (the README's own markers are
    there once each) and refuses a README without them, leaving it unchanged."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import run
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert text.count(run.README_START) == 1 and text.count(run.README_END) == 1
    readme = tmp_path / "README.md"
    readme.write_text(f"before\n{run.README_START}\nold\n{run.README_END}\nafter\n",
                      encoding="utf-8")
    run.write_readme(readme, "TABLE")
    assert readme.read_text(encoding="utf-8") == (
        f"before\n{run.README_START}\n```\nTABLE\n```\n{run.README_END}\nafter\n")
    bare = tmp_path / "bare.md"
    bare.write_text("no markers\n", encoding="utf-8")
    with pytest.raises(SystemExit, match="needs the markers"):
        run.write_readme(bare, "TABLE")
    assert bare.read_text(encoding="utf-8") == "no markers\n"
