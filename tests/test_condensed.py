"""The condensed frequency-response path (``frf(method="condensed")``, symrail/_engine.py).

Bodies with diagonal matrices keep their dofs, each component's internal dofs are
condensed elementwise and the bodies are solved through their attachment coordinates
(Woodbury).  References, each independent of that path:

- conftest.direct_frf: a per-frequency numpy solve of the second-order equations written
  in the tests from the module's own ``mck``/``output_maps``;
- tests/test_vehicle_by_hand.py (method "condensed" there): a hand assembly from the TOML
  file's element energies, not symrail's derivation;
- the closed form of a single-dof Kelvin-Voigt oscillator y/u = (k + jwc)/(k + jwc - w^2 m).
"""

import warnings

import numpy as np
import pytest

from conftest import _built, _generated, direct_frf
from symrail.codegen import build
from symrail.components import Input, KelvinVoigt, Mass
from symrail.model import Model
from symrail.outputs import Displacement

F = np.linspace(0.1, 30.0, 400)            # [Hz] > 24 points: the main path, not probes
CONDENSABLE = ("paper_vehicle", "airspring_vehicle", "secondary_suspension", "damper")


def peak_error(H, ref):
    """|H - ref| relative to each (output, input) entry's peak over frequency."""
    return np.abs(H - ref) / np.abs(ref).max(axis=-1, keepdims=True)


@pytest.mark.parametrize("name", CONDENSABLE)
def test_condensed_equals_an_independent_direct_solve(name):
    mod = _generated(name)
    H = mod.frf(F, method="condensed")
    ref = direct_frf(F, mod.mck(), mod.output_maps())
    assert H.shape == ref.shape
    assert peak_error(H, ref).max() < 1e-12


def test_condensed_batch_matches_set_by_set():
    """A batch (suspension parameters varied, bodies shared) equals its sets one by one
    and the independent direct solve."""
    mod = _generated("paper_vehicle")
    rng = np.random.default_rng(11)
    params = {k: mod.PARAMETERS[k] * rng.uniform(0.3, 3.0, 5) for k in ("c", "kb", "ms")}
    params["m_carbody_bounce"] = mod.PARAMETERS["m_carbody_bounce"] * rng.uniform(0.8, 1.2, 5)
    H = mod.frf(F, method="condensed", **params)
    ref = direct_frf(F, mod.mck(**params), mod.output_maps(**params))
    assert peak_error(H, ref).max() < 1e-12
    one = mod.frf(F, method="condensed", **{k: v[3] for k, v in params.items()})
    assert np.abs(one - H[3]).max() <= 1e-13 * np.abs(one).max()


def test_condensed_over_nine_decades_of_kb_and_seven_of_c():
    """The numerical-range case of tests/test_numerical_range.py (kb 1e3-1e12 N/m, c 1-1e7
    N s/m, 1e-3-100 Hz, rigid modes present) to the frf contract, 1e-9 of each peak."""
    mod = _built("paper_vehicle", strokes=False)
    f = np.geomspace(1e-3, 100.0, 28)
    kb, c = np.geomspace(1e3, 1e12, 10)[:, None], np.geomspace(1.0, 1e7, 8)[None, :]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")    # frf's precision warning at the stiffest sets
        H = mod.frf(f, method="condensed", kb=kb, c=c)
    ref = direct_frf(f, mod.mck(kb=kb, c=c), mod.output_maps(kb=kb, c=c))
    assert peak_error(H, ref).max() < 1e-9


def test_undamped_body_mode_at_its_resonance_falls_back_to_the_direct_solve():
    """zeta = 0 on the first bending mode and a grid through its natural frequency: there
    the body's own stiffness D is zero (1/D infinite), the bound flags the frequency and
    the direct solve gives it; the rest stays condensed."""
    mod = _generated("paper_vehicle")
    fb = mod.PARAMETERS["f_carbody_bending_1"]
    f = np.sort(np.append(np.linspace(0.5, 30.0, 99), fb))
    H = mod.frf(f, method="condensed", zeta_carbody_bending_1=0.0)
    mats = mod.mck(zeta_carbody_bending_1=0.0)
    ref = direct_frf(f, mats, mod.output_maps(zeta_carbody_bending_1=0.0))
    assert np.all(np.isfinite(H))
    assert peak_error(H, ref).max() < 1e-12
    p, shape = mod._values({"zeta_carbody_bending_1": 0.0})
    local = mod._local_raw(shape, *p)
    with np.errstate(all="ignore"):         # 0/0 at the resonance, as inside frf
        _, err = mod._condensed(2j * np.pi * f, local, mod._mck(shape, p, local)[6],
                                mod._structure(local))
    at = int(np.flatnonzero(f == fb)[0])
    assert not err[at] <= mod._BOUND            # flagged (inf or nan): solved directly
    assert np.all(np.delete(err, at) <= mod._BOUND)


def test_condensed_is_refused_where_bodies_are_coupled_by_their_own_matrices():
    """The bogie vehicle's internal dofs are fine but its attachments span more than
    _MAX_ATTACH coordinates: "condensed" says so; "auto" still answers (residue sum)."""
    mod = _generated("bogie_vehicle")
    with pytest.raises(ValueError, match="method='condensed' needs bodies"):
        mod.frf(F, method="condensed")
    ref = direct_frf(F, mod.mck(), mod.output_maps())
    assert peak_error(mod.frf(F), ref).max() < 1e-9


@pytest.mark.parametrize("c_", [900.0, 2e4])        # light; exactly critical (2 sqrt(k m))
def test_single_dof_kelvin_voigt_matches_its_closed_form(c_):
    """A mass on a Kelvin-Voigt element driven at its base (r = 1 attachment, no internal
    dof), from 0 Hz (where 1/D is infinite: solved directly) to 1 kHz; at critical damping
    the state matrix is defective, which the condensed path never forms."""
    m_, k_ = 100.0, 1e6
    model = Model("kv_condensed")
    model.add(Input("u"), Mass("m", m=m_), KelvinVoigt("kv", a="m", b="u", k=k_, c=c_),
              Displacement("y", at="m"))
    mod = build(model)
    f = np.concatenate([[0.0], np.geomspace(1e-3, 1e3, 61)])
    jw = 2j * np.pi * f
    closed = (k_ + jw * c_) / (k_ + jw * c_ + jw * jw * m_)
    H = mod.frf(f, method="condensed")[0, 0]
    assert np.max(np.abs(H - closed) / np.abs(closed)) < 1e-13


def test_condensed_to_the_contract_over_random_parameter_sets():
    """20 seeded sets, six parameters each scaled by 10^U(-2, 2) (damping ratios beyond
    critical, bodies 100x lighter or heavier, suspensions 100x softer or stiffer): every
    set that frf accepts is within 1e-10 of each entry's peak of the direct solve."""
    mod = _generated("paper_vehicle")
    rng = np.random.default_rng(3)
    f = np.geomspace(0.01, 100.0, 200)
    names = sorted(mod.PARAMETERS)
    checked = 0
    for _ in range(20):
        params = {str(k): mod.PARAMETERS[k] * 10 ** rng.uniform(-2, 2)
                  for k in rng.choice(names, 6, replace=False)}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")          # damping ratios > 1 are warned of
            try:
                H = mod.frf(f, method="condensed", **params)
            except ValueError:                       # an undamped resonance on the grid
                continue
            ref = direct_frf(f, mod.mck(**params), mod.output_maps(**params))
        assert peak_error(H, ref).max() < 1e-10, params
        checked += 1
    assert checked >= 15


def _three_point_beam():
    """A rigid beam on three different supports at three points: three attachment rows
    [1, x] over its two dofs (r = 3 > the bodies' 2 dofs: the r x r solve of numpy),
    a damper node and a surge mass condensed, outputs on the body and on internal dofs."""
    from symrail.components import CoilSpring, HydraulicDamper, RigidBeam
    from symrail.outputs import Acceleration, Force
    model = Model("beam_three")
    model.add(Input("u1"), Input("u2"), Input("u3"),
              RigidBeam("beam", m=900.0, J=400.0, points_x={"f": 1.5, "c": 0.2, "r": -1.3}),
              HydraulicDamper("damper", a="beam.f", b="u1", c=2.0e4, kb=3.0e6),
              KelvinVoigt("mount", a="beam.c", b="u2", k=2.0e5, c=800.0),
              CoilSpring("spring", a="beam.r", b="u3", ks=4.0e5, cs=300.0, ms=20.0),
              Acceleration("a_front", at="beam.f"), Displacement("node", at="damper.node"),
              Force("f_damper", elements=("damper",), on="beam.f"))
    return build(model)


def test_three_attachments_and_outputs_on_internal_dofs():
    mod = _three_point_beam()
    p, shape = mod._values({})
    st = mod._structure(mod._local_raw(shape, *p))
    assert st is not None and st["r"] == 3 and st["B"].size == 2
    f = np.linspace(0.05, 40.0, 300)
    ref = direct_frf(f, mod.mck(), mod.output_maps())
    H = mod.frf(f, method="condensed")
    assert peak_error(H, ref).max() < 1e-12
    batch = {"c_damper": np.array([5e3, 2e4, 8e4]), "ms_spring": np.array([5.0, 20.0, 60.0])}
    Hb = mod.frf(f, method="condensed", **batch)
    assert peak_error(Hb, direct_frf(f, mod.mck(**batch), mod.output_maps(**batch))).max() < 1e-12


def test_coupled_internal_dofs_are_not_condensed():
    """Two bushings per damper: its two massless internal dofs are coupled by the dashpot,
    so the elementwise condensation does not apply and "condensed" says so."""
    mod = _built("secondary_suspension", bushings=2)
    with pytest.raises(ValueError, match="internal dofs are not coupled"):
        mod.frf(F, method="condensed")


# a set of a seeded random search (parameters scaled by 10^U(-4, 4)) where the residue sum
# was off by 2e-8 of the peak between the probes, silently, at an eigenvector condition of
# 1e6 (accepted then up to 1e9); the direct solve and the condensed path agree to 1e-12
HARD_SET = {"f_carbody_floor_15": 12.5, "f_carbody_floor_7": 0.00787, "m_carbody_floor_5": 1.2,
            "zeta_carbody_floor_10": 0.462, "c": 134.0, "f_carbody_bending_1": 4.48e4,
            "f_carbody_floor_3": 24.8, "zeta_carbody_floor_5": 0.0818}


def test_an_ill_conditioned_residue_sum_is_not_used(monkeypatch):
    mod = _generated("paper_vehicle")
    f = np.linspace(0.1, 30.0, 500)
    ref = direct_frf(f, mod.mck(**HARD_SET), mod.output_maps(**HARD_SET))
    assert peak_error(mod.frf(f, method="condensed", **HARD_SET), ref).max() < 1e-11
    assert peak_error(mod.frf(f, **HARD_SET), ref).max() < 1e-10       # auto: not residue
    with pytest.raises(ValueError, match="eigenvector condition"):
        mod.frf(f, method="residue", **HARD_SET)
    # in a batch beside the defaults, only the hard set leaves the residue sum
    batch = {k: np.array([v, mod.PARAMETERS[k]]) for k, v in HARD_SET.items()}
    Hb = mod.frf(f, **batch)
    assert peak_error(Hb, direct_frf(f, mod.mck(**batch), mod.output_maps(**batch))).max() < 1e-10
    assert np.array_equal(Hb[1], mod.frf(f))
    monkeypatch.setattr(mod, "_COND_MAX", 1e9)        # the former acceptance: wrong here
    assert peak_error(mod.frf(f, **HARD_SET), ref).max() > 1e-9


def test_residue_names_an_undamped_resonance_between_the_probes():
    """10 Hz (k = 4 pi^2 100 N/m on 1 kg) lies on the grid but not on a probe: the residue
    sum is infinite there, and method='residue' says so as every method does."""
    from symrail.components import Spring
    model = Model("undamped")
    model.add(Input("u"), Mass("body", m=1.0), Spring("k", a="body", b="u", k=4e2 * np.pi ** 2),
              Displacement("x", at="body"))
    mod = build(model)
    f = np.linspace(0.0, 30.0, 301)
    assert 10.0 in f and 10.0 not in f[mod._probe_index(f)]
    for method in ("residue", "auto", "direct"):
        with pytest.raises(ValueError, match="singular at f = 10 Hz"):
            mod.frf(f, method=method)


@pytest.mark.parametrize("name, options, why", [
    ("bogie_vehicle", {}, "more than 3 distinct attachment coordinates"),
    ("secondary_suspension", {"bushings": 2}, "are coupled to each other")])
def test_a_refused_condensation_says_why(name, options, why):
    mod = _built(name, **options) if options else _generated(name)
    with pytest.raises(ValueError, match=why):
        mod.frf(F, method="condensed")
