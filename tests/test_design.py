"""Tests of symrail.design (comfort index, optimiser, ``symrail optimize``).

Reference values and their sources: independent computations written here
from the generated module's scalar ``frf`` calls, the exact delay factor
exp(-j 2 pi f d / V) (eq. (1) of the paper), symrail.track.temporal_psd and
symrail.comfort.weighted_rms (ISO 2631-1 / EN 12299 weighted rms); a brute
force grid over the bounds.
"""

import csv
from types import SimpleNamespace

import numpy as np
import pytest

from symrail import design
from symrail.comfort import weighted_rms
from symrail.design import comfort_index, optimize, optimize_cli
from symrail.track import temporal_psd

SPEED = 300.0 / 3.6     # [m/s] reference-vehicle.toml [run]
PITCH = 17.5            # [m] reference-vehicle.toml [geometry]
F = np.linspace(0.1, 30.0, 600)
BOUNDS = {"c": (5.0e3, 8.0e4), "kb": (2.0e6, 5.0e7)}


def _independent(module, band=(0.5, 30.0), **params):
    """Worst floor point Wb rms, and per-point band rms, from one scalar frf call."""
    H = module.frf(F, **params)
    G = H[:, 0, :] + H[:, 1, :] * np.exp(-2j * np.pi * F * PITCH / SPEED)
    S = np.abs(G) ** 2 * temporal_psd("erri-low", F, SPEED)
    return np.array([weighted_rms(F, S[o], "Wb", band=band) for o in range(S.shape[0])])


def test_index_at_nominal_and_batched_grid(paper_generated):
    nominal = comfort_index(paper_generated, F, SPEED, "erri-low", PITCH)
    np.testing.assert_allclose(nominal, _independent(paper_generated).max(), rtol=1e-12)
    c = np.array([1.0e4, 3.8e4, 7.0e4])[:, None]
    kb = np.array([3.0e6, 2.0e7])[None, :]
    grid = comfort_index(paper_generated, F, SPEED, "erri-low", PITCH, c=c, kb=kb)
    assert grid.shape == (3, 2)
    for i in range(3):
        for j in range(2):
            want = _independent(paper_generated, c=c[i, 0], kb=kb[0, j]).max()
            np.testing.assert_allclose(grid[i, j], want, rtol=1e-10)
    points = comfort_index(paper_generated, F, SPEED, "erri-low", PITCH, per_point=True)
    np.testing.assert_allclose(points, _independent(paper_generated), rtol=1e-12)


@pytest.fixture(scope="module")
def result(paper_generated):
    return optimize(paper_generated, BOUNDS, F, SPEED, "erri-low", PITCH, n_grid=5, maxfev=120)


def test_optimum_no_worse_than_a_coarse_grid(paper_generated, result):
    # an independent 6 x 6 grid, linearly spaced (the optimiser's grid is log-spaced)
    grid = [_independent(paper_generated, c=c, kb=kb).max()
            for c in np.linspace(*BOUNDS["c"], 6) for kb in np.linspace(*BOUNDS["kb"], 6)]
    assert result.index_optimum <= min(grid) * (1 + 1e-9)
    # the reported index is the index of the reported parameters
    np.testing.assert_allclose(result.index_optimum,
                               _independent(paper_generated, **result.optimum).max(), rtol=1e-10)
    for name, (lo, hi) in BOUNDS.items():
        assert lo * (1 - 1e-12) <= result.optimum[name] <= hi * (1 + 1e-12)
    np.testing.assert_allclose(result.index_nominal, _independent(paper_generated).max(),
                               rtol=1e-12)
    assert result.nominal == {"c": paper_generated.PARAMETERS["c"],
                              "kb": paper_generated.PARAMETERS["kb"]}
    np.testing.assert_allclose(result.improvement,
                               1 - result.index_optimum / result.index_nominal, rtol=1e-12)
    assert result.bounds == BOUNDS


def test_at_bound_flags_an_optimum_on_the_range_end(paper_generated):
    # kb only between 0.1x and 0.3x nominal: the softer end is better here (the independent
    # index: 0.46 against 0.63 m/s^2), so the optimum ends on the lower end of the range
    kb0 = paper_generated.PARAMETERS["kb"]
    soft, stiff = (_independent(paper_generated, kb=k * kb0).max() for k in (0.1, 0.3))
    assert soft < stiff
    res = optimize(paper_generated, {"c": (3.0e4, 4.0e4), "kb": (0.1 * kb0, 0.3 * kb0)}, F,
                   SPEED, "erri-low", PITCH, n_grid=3, maxfev=40)
    assert res.at_bound.get("kb") == "lower"
    assert res.optimum["kb"] == pytest.approx(0.1 * kb0, rel=1e-3)


def test_tradeoff_table(paper_generated, result):
    t = result.tradeoff
    assert len(t["c"]) == 25 and result.grid_index.shape == (5, 5)
    k = 7                                               # one row, checked independently
    params = {"c": t["c"][k], "kb": t["kb"][k]}
    low = _independent(paper_generated, band=design.LOW_BAND, **params)
    high = _independent(paper_generated, band=design.HIGH_BAND, **params)
    total = _independent(paper_generated, **params)
    for o, p in enumerate(paper_generated.OUTPUTS):
        np.testing.assert_allclose(t[f"low_rms_{p}"][k], low[o], rtol=1e-10)
        np.testing.assert_allclose(t[f"high_rms_{p}"][k], high[o], rtol=1e-10)
        assert low[o] ** 2 + high[o] ** 2 <= total[o] ** 2     # disjoint parts of 0.5-30 Hz
    np.testing.assert_allclose(t["index"][k], total.max(), rtol=1e-10)


def test_surge_and_validation(paper_generated):
    with pytest.raises(ValueError, match="bounds"):
        optimize(paper_generated, BOUNDS, F, SPEED, "erri-low", PITCH, surge=True)
    with pytest.raises(ValueError, match="bounds"):
        optimize(paper_generated, {"c": (2.0, 1.0), "kb": (1e6, 1e7)}, F, SPEED, "erri-low",
                 PITCH)
    with pytest.raises(ValueError, match="index"):
        comfort_index(paper_generated, F, SPEED, "erri-low", PITCH, index="nope")
    with pytest.raises(ValueError, match="both"):
        optimize(paper_generated, BOUNDS, F, SPEED, "erri-low", PITCH, c=1e4)
    res = optimize(paper_generated, {**BOUNDS, "ms": (10.0, 40.0)}, np.linspace(0.1, 30.0, 200),
                   SPEED, "erri-low", PITCH, surge=True, n_grid=3, maxfev=30, index="Wz")
    assert set(res.optimum) == {"c", "kb", "ms"} and res.grid_index.shape == (3, 3, 3)
    assert res.index_optimum <= res.grid_index.min()


def test_optimize_cli_writes_outputs(repo_root, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(design, "_CLI_FREQUENCIES", 300)
    args = SimpleNamespace(out=str(tmp_path), index="Wb_rms", surge=False,
                           models_dir=str(repo_root / "models"))
    assert optimize_cli(args) == 0
    with (tmp_path / "optimize.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:3] == ["c", "kb", "index"] and len(rows) == 1 + 81
    assert (tmp_path / "optimize.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out = capsys.readouterr().out
    assert "optimum: c =" in out and "improvement" in out
    index = np.array([float(r[2]) for r in rows[1:]])
    best = float(out.split("at optimum: ")[1].split()[0])
    assert best <= index.min() * (1 + 1e-3)           # printed to 4 digits


def test_comfort_index_of_the_bogie_vehicle_from_its_input_positions():
    # pivot_pitch=None: the four wheelsets at INPUT_POSITIONS; reference written here with
    # the delays 0, a/V, d/V, (d + a)/V (d = 17.5 m, a = 2.5 m: models/*.toml)
    from conftest import _generated
    bogies = _generated("bogie_vehicle")
    H = bogies.frf(F, kp=4.5e6)
    tau = np.array([0.0, 2.5, 17.5, 20.0]) / SPEED
    G = np.einsum("oif,if->of", H, np.exp(-2j * np.pi * tau[:, None] * F))
    S = np.abs(G) ** 2 * temporal_psd("erri-low", F, SPEED)
    want = max(weighted_rms(F, s, "Wb", band=(0.5, 30.0)) for s in S)
    got = comfort_index(bogies, F, SPEED, "erri-low", None, kp=4.5e6)
    assert got == pytest.approx(want, rel=1e-12)
    with pytest.raises(ValueError, match="INPUT_POSITIONS"):
        comfort_index(object(), F, SPEED, "erri-low", None)


def test_a_ratio_warning_through_comfort_index_points_at_the_callers_line(paper_generated):
    import warnings
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        comfort_index(paper_generated, F, SPEED, "erri-low", PITCH, zeta_carbody_bending_1=2.0)
    assert [w.filename for w in seen if "damping ratio" in str(w.message)] == [__file__]


def test_optimize_the_primary_suspension_of_the_bogie_vehicle():
    # any module parameters may be searched: kp and cp of the bogie vehicle (wheelsets at
    # INPUT_POSITIONS); no worse than an independent 4 x 4 linear grid evaluated here with
    # the delayed sum written in the test (delays 0, a/V, d/V, (d + a)/V)
    from conftest import _generated
    from symrail.design import figure
    bogies = _generated("bogie_vehicle")
    bounds = {"kp": (2e6, 3e7), "cp": (2e3, 5e4)}
    res = optimize(bogies, bounds, F, SPEED, "erri-low", None, n_grid=4, maxfev=60)
    assert set(res.optimum) == {"kp", "cp"} and res.grid_index.shape == (4, 4)
    tau = np.array([0.0, 2.5, 17.5, 20.0]) / SPEED
    S_z = temporal_psd("erri-low", F, SPEED)

    def worst(**p):
        G = np.einsum("oif,if->of", bogies.frf(F, **p), np.exp(-2j * np.pi * tau[:, None] * F))
        return max(weighted_rms(F, s, "Wb", band=(0.5, 30.0)) for s in np.abs(G) ** 2 * S_z)
    grid = [worst(kp=kp, cp=cp) for kp in np.linspace(*bounds["kp"], 4)
            for cp in np.linspace(*bounds["cp"], 4)]
    assert res.index_optimum <= min(grid) * (1 + 1e-9)
    assert res.index_optimum == pytest.approx(worst(**res.optimum), rel=1e-9)
    with pytest.raises(ValueError, match="figure draws"):
        figure(res)
    with pytest.raises(ValueError, match="no parameter"):
        optimize(bogies, {"k_nope": (1.0, 2.0)}, F, SPEED, "erri-low", None)
