"""Tests of symrail.components and symrail.transfer: element dynamic stiffness, surge mode,
static stiffness of the paper's suspension, and the components' input checks.

Reference sources
- [series] impedances in series add as compliances: 1/K = 1/kb + 1/(s c) (closed form,
  written here by hand); two bushings: 1/K = 2/kb + 1/(s c).
- [hand] condensation of the coil spring's surge dof by hand: with z = ks + cs s,
  (ms s^2 + 2 z) x = z (z_a + z_b), so K11 = z (z + ms s^2) / (2 z + ms s^2),
  K12 = -z^2 / (2 z + ms s^2).
- [paper] Tables 1 and 2 (c = 3.8e4 N s/m, kb = 9.5e6 N/m, ks = 5.5e5 N/m, cs = 1e2 N s/m,
  ms = 19.4 kg); Section 2: "a static stiffness value of 1.1e6 N/m" per bogie; Section 2
  and the TOML header: first surge mode 37.9 Hz (paper text: "38 Hz").
- [TOML] models/reference-vehicle.toml [sweeps] ms_27Hz = 38.2213 kg (surge at 27 Hz, ks kept).
"""

import math

import numpy as np
import pytest
import scipy.linalg
import sympy as sp

from symrail.codegen import build
from symrail.components import (CoilSpring, Dashpot, HydraulicDamper, Input, KelvinVoigt, Mass,
                                ModalBody, RigidBeam, Spring, surge_frequency, surge_mass_for)
from symrail.model import Model, ModelError
from symrail.modaltable import ModalTable
from symrail.outputs import Displacement
from symrail.params import Parameter
from symrail.transfer import blocked_transfer_stiffness, dynamic_stiffness, s

# [paper] Tables 1 and 2
C_PAPER, KB_PAPER, KS_PAPER, CS_PAPER, MS_PAPER = 3.8e4, 9.5e6, 5.5e5, 1.0e2, 19.4

c, kb, ks, cs, ms = sp.symbols("c kb ks cs ms", positive=True)


def _shared():
    return {"c": Parameter("c", C_PAPER), "kb": Parameter("kb", KB_PAPER),
            "ks": Parameter("ks", KS_PAPER), "cs": Parameter("cs", CS_PAPER),
            "ms": Parameter("ms", MS_PAPER)}


def _is_zero(expr):
    return sp.simplify(sp.together(expr)) == 0


# -- hydraulic damper ------------------------------------------------------------------
@pytest.mark.parametrize("bushings", [1, 2])
def test_damper_dynamic_stiffness_is_series_impedance(bushings):
    p = _shared()
    damper = HydraulicDamper("damper", a="a", b="b", c=p["c"], kb=p["kb"], bushings=bushings)
    K = dynamic_stiffness([damper], "a", "b")
    # [series] 1/K = bushings/kb + 1/(s c)
    ref = s * c * kb / (kb + bushings * s * c)
    assert _is_zero(K[0, 0] - ref)
    assert _is_zero(K[1, 1] - ref)
    assert _is_zero(K[0, 1] + ref)
    assert _is_zero(K[1, 0] + ref)
    assert _is_zero(blocked_transfer_stiffness([damper], "a", "b") - ref)
    # second formulation of [series]: the reciprocal of the summed compliances
    assert _is_zero(1 / K[0, 0] - (bushings / kb + 1 / (s * c)))


def _element_cases():
    k, cc = sp.symbols("k_e c_e", positive=True)
    pk, pc = Parameter("k_e", 1.0), Parameter("c_e", 1.0)
    return ((Spring("e", a="a", b="b", k=pk), k),
            (Dashpot("e", a="a", b="b", c=pc), cc * s),
            (KelvinVoigt("e", a="a", b="b", k=pk, c=pc), k + cc * s))


def test_elements_in_parallel_with_a_damper_add_their_impedance():
    p = _shared()
    damper = HydraulicDamper("damper", a="a", b="b", c=p["c"], kb=p["kb"])
    ref_damper = s * c * kb / (kb + s * c)          # [series]
    for comp, ref in _element_cases():
        K = dynamic_stiffness([damper, comp], "a", "b")
        # closed form: impedances in parallel add; an element of impedance Z has
        # K = Z [[1, -1], [-1, 1]]
        assert _is_zero(K[0, 0] - ref - ref_damper), comp
        assert _is_zero(K[0, 1] + ref + ref_damper), comp


def test_dynamic_stiffness_of_elements_without_internal_dofs():
    for comp, ref in _element_cases():
        K = dynamic_stiffness([comp], "a", "b")
        # closed form: K = Z [[1, -1], [-1, 1]]
        assert _is_zero(K[0, 0] - ref) and _is_zero(K[0, 1] + ref), comp


# -- coil spring -----------------------------------------------------------------------
def test_coil_spring_dynamic_stiffness_closed_form():
    p = _shared()
    spring = CoilSpring("spring", a="a", b="b", ks=p["ks"], cs=p["cs"], ms=p["ms"])
    K = dynamic_stiffness([spring], "a", "b")
    z = ks + cs * s
    # [hand]
    k11 = z * (z + ms * s ** 2) / (2 * z + ms * s ** 2)
    k12 = -z ** 2 / (2 * z + ms * s ** 2)
    assert _is_zero(K[0, 0] - k11)
    assert _is_zero(K[1, 1] - k11)
    assert _is_zero(K[0, 1] - k12)
    assert _is_zero(K[1, 0] - k12)
    # static stiffness: two halves in series, ks / 2 [hand]
    assert _is_zero(K[0, 0].subs(s, 0) - ks / 2)


def test_surge_frequency_paper_value_and_eigenproblem():
    # [paper]/[TOML]: first surge mode 37.9 Hz with ks = 5.5e5 N/m, ms = 19.4 kg
    f = surge_frequency(KS_PAPER, MS_PAPER)
    assert f == pytest.approx(37.9, abs=0.05)
    # second way: the blocked coil spring's undamped M, K (both ends held by inputs)
    model = Model("blocked_spring")
    model.add(Input("top"), Input("bottom"),
              CoilSpring("spring", a="top", b="bottom", ks=KS_PAPER, cs=CS_PAPER, ms=MS_PAPER))
    system = model.derive()
    vals = system.values()
    M = np.array(system.M.subs(vals), dtype=float)
    K = np.array(system.K.subs(vals), dtype=float)
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), np.zeros((n, n))]])
    lam = np.linalg.eigvals(A)
    f_eig = np.max(np.abs(lam.imag)) / (2 * math.pi)
    np.testing.assert_allclose(np.sqrt(w2[0]) / (2 * math.pi), f, rtol=1e-12)
    np.testing.assert_allclose(f_eig, f, rtol=1e-12)
    # closed form sqrt(2 ks / ms) / (2 pi) [hand: surge mass between two springs ks]
    np.testing.assert_allclose(f, math.sqrt(2 * KS_PAPER / MS_PAPER) / (2 * math.pi), rtol=1e-14)


def test_surge_mass_for_27_hz():
    ms27 = surge_mass_for(KS_PAPER, 27.0)
    # [TOML] [sweeps] ms_27Hz = 38.2213 kg (printed to 6 significant digits)
    assert ms27 == pytest.approx(38.2213, abs=5e-5)
    # inverse of surge_frequency, and the closed form 2 ks / (2 pi f)^2
    assert surge_frequency(KS_PAPER, ms27) == pytest.approx(27.0, rel=1e-13)
    assert ms27 == pytest.approx(2 * KS_PAPER / (2 * math.pi * 27.0) ** 2, rel=1e-14)


# -- static stiffness of one bogie's suspension ------------------------------------------
def test_static_stiffness_of_bogie_suspension(suspension_model, suspension_system,
                                              suspension_generated):
    # [paper] Section 2: "a static stiffness value of 1.1e6 N/m"; [TOML]: 4 ks / 2
    ref = 1.1e6
    k = blocked_transfer_stiffness(suspension_model.components, "ground", "z_bogie")
    k0 = float(k.subs(s, 0).subs(suspension_system.values()))
    assert k0 == pytest.approx(ref, rel=1e-12)
    H = suspension_generated.frf([0.0])
    assert H.shape == (1, 1, 1)
    np.testing.assert_allclose(H[0, 0, 0], ref, rtol=1e-9)
    # the symbolic stiffness and the generated FRF agree away from 0 Hz too
    f = np.array([1.0, 12.0, 30.0])
    kf = sp.lambdify(s, k.subs(suspension_system.values()), "numpy")(2j * np.pi * f)
    np.testing.assert_allclose(suspension_generated.frf(f)[0, 0], kf, rtol=1e-9)


# -- component input checks ----------------------------------------------------------------
@pytest.mark.parametrize("value, exc, text", [
    (-1.0, ValueError, "-1.0"), (0.0, ValueError, "0.0"), (float("nan"), ValueError, "nan"),
    (float("inf"), ValueError, "inf"), (True, TypeError, "True"), ("3", TypeError, "'3'"),
    (None, TypeError, "None"),
])
def test_component_values_rejected(value, exc, text):
    with pytest.raises(exc) as err:
        HydraulicDamper("damper1", a="m", b="ground", c=value, kb=1e6)
    msg = str(err.value)
    assert "c_damper1" in msg and text in msg
    with pytest.raises(exc) as err:
        Mass("body", m=value)
    assert "m_body" in str(err.value) and text in str(err.value)
    with pytest.raises(exc) as err:
        CoilSpring("spring1", a="m", b="ground", ks=1.0, cs=1.0, ms=value)
    assert "ms_spring1" in str(err.value) and text in str(err.value)


def test_component_structure_rejected():
    with pytest.raises(ValueError) as err:
        HydraulicDamper("damper1", a="m", b="ground", c=1.0, kb=1.0, bushings=3)
    assert "damper1" in str(err.value) and "bushings" in str(err.value) and "3" in str(err.value)
    with pytest.raises(ValueError) as err:
        Spring("spring1", a="m", b="m", k=1.0)
    assert "spring1" in str(err.value) and "'m'" in str(err.value)
    with pytest.raises(ValueError, match="identifier"):
        Spring("not a name", a="m", b="ground", k=1.0)
    with pytest.raises(TypeError, match="spring1.*a must be a terminal"):
        Spring("spring1", a=3, b="ground", k=1.0)
    with pytest.raises(TypeError, match="ModalTable"):
        ModalBody("body", table={"bounce": 1})
    with pytest.raises(TypeError, match="Parameter"):
        Spring("spring1", a="m", b="ground", k=sp.Symbol("k"))


def test_rigid_mode_with_damping_rejected():
    table = ModalTable(("bounce",), [0.0], [0.1], [100.0], ("p",), [[1.0]])
    with pytest.raises(ValueError, match="rigid mode 'bounce'.*0.1"):
        ModalBody("body", table=table)


def test_numbers_become_named_parameters_and_shared_parameters_stay():
    d = HydraulicDamper("damper_x", a="m", b="ground", c=3.0, kb=4.0)
    assert d.parameters()["c"].name == "c_damper_x" and d.parameters()["c"].default == 3.0
    assert d.parameters()["kb"].name == "kb_damper_x" and d.parameters()["kb"].unit == "N/m"
    shared = Parameter("c", 5.0, "N s/m")
    d1 = Dashpot("d1", a="m", b="ground", c=shared)
    d2 = Dashpot("d2", a="m", b="ground", c=shared)
    assert d1.parameters()["c"] is shared and d2.parameters()["c"] is shared


def test_transfer_function_equals_blocked_transfer_stiffness(suspension_model,
                                                             suspension_system):
    from symrail.transfer import transfer_function
    H = transfer_function(suspension_system, "z_bogie", "force_carbody")
    k = blocked_transfer_stiffness(suspension_model.components, "ground", "z_bogie")
    # two formulations: the model's Force output vs the condensed 2x2 dynamic stiffness
    vals = suspension_system.values()
    f = sp.lambdify(s, (H - k).subs(vals), "numpy")
    sv = 2j * np.pi * np.array([0.0, 0.5, 3.0, 17.0, 38.0])
    ref = sp.lambdify(s, k.subs(vals), "numpy")(sv)
    np.testing.assert_allclose(f(sv), 0, atol=1e-12 * np.abs(ref).max())


def test_surge_helpers_validate_inputs():
    for call, arg in ((lambda: surge_frequency(5.5e5, 0.0), "ms"),
                      (lambda: surge_frequency(-5.5e5, 19.4), "ks"),
                      (lambda: surge_mass_for(5.5e5, 0.0), "f_hz")):
        with pytest.raises(ValueError, match=arg):
            call()


def test_node_joins_elements_in_series():
    # closed forms: springs in series k1 k2 / (k1 + k2); a spring in series with a dashpot
    # (a Maxwell element) s c k / (k + s c)
    from symrail.components import Node
    s_ = s
    k1, k2, cd = sp.symbols("k_k1 k_k2 c_d", positive=True)
    K = dynamic_stiffness([Node("n"), Spring("k1", a="n", b="u", k=1e5),
                           Spring("k2", a="top", b="n", k=3e5)], "top", "u")
    assert sp.simplify(K[0, 0].subs({x: sp.Symbol(x.name, positive=True)
                                     for x in K[0, 0].free_symbols if x != s_})
                       - k1 * k2 / (k1 + k2)) == 0
    K = dynamic_stiffness([Node("n"), Spring("k1", a="top", b="n", k=1e5),
                           Dashpot("d", a="n", b="u", c=2e3)], "top", "u")
    sub = {x: sp.Symbol(x.name, positive=True) for x in K[0, 0].free_symbols if x != s_}
    assert sp.simplify(K[0, 0].subs(sub) - s_ * cd * k1 / (k1 + s_ * cd)) == 0
    with pytest.raises(TypeError, match="massless"):
        Node("n", m=1.0)
    model = Model("loose_node")
    model.add(Input("u"), Mass("body", m=1.0), Spring("k", a="body", b="u", k=1.0), Node("n"))
    with pytest.raises(ModelError, match="Node 'n' .* not connected"):
        model.validate()


def test_rigid_beam_matrices_equal_the_hand_written_ones():
    # a rigid beam (bounce z, pitch theta) on springs k1 at x1 and k2 at x2 (x2 < 0):
    # V = k1 (z + x1 theta)^2 / 2 + k2 (z + x2 theta)^2 / 2, T = m z'^2 / 2 + J theta'^2 / 2
    m, J, k1, k2, x1, x2 = 2000.0, 1500.0, 1.0e6, 3.0e6, 2.0, -1.0
    mass = Parameter("m_frame", m, "kg")
    model = Model("beam")
    model.add(Input("u1"), Input("u2"),
              RigidBeam("frame", m=mass, J=J, points_x={"p1": x1, "p2": x2, "mid": 0.5}),
              Spring("s1", a="frame.p1", b="u1", k=k1), Spring("s2", a="frame.p2", b="u2", k=k2),
              Displacement("z_mid", at="frame.mid"))
    mod = build(model)
    assert mod.DOFS == ("frame.bounce", "frame.pitch")
    assert set(mod.PARAMETERS) == {"m_frame", "J_frame", "k_s1", "k_s2"}
    mats = mod.mck()
    np.testing.assert_allclose(mats["M"], [[m, 0.0], [0.0, J]], rtol=1e-14)
    np.testing.assert_allclose(mats["K"], [[k1 + k2, k1 * x1 + k2 * x2],
                                           [k1 * x1 + k2 * x2, k1 * x1 ** 2 + k2 * x2 ** 2]],
                               rtol=1e-14)
    np.testing.assert_allclose(mats["Ku"], [[-k1, -k2], [-k1 * x1, -k2 * x2]], rtol=1e-14)
    # static: u1 = u2 = 1 lifts the beam rigidly; the point at x = 0.5 moves 1 m
    H0 = mod.frf([0.0])[0, :, 0]
    assert H0.sum().real == pytest.approx(1.0, rel=1e-12)
    # u1 alone, static: Cramer's rule on the 2x2 K above with the force (k1, k1 x1)
    det = (k1 + k2) * (k1 * x1 ** 2 + k2 * x2 ** 2) - (k1 * x1 + k2 * x2) ** 2
    z = k1 * (k1 * x1 ** 2 + k2 * x2 ** 2 - x1 * (k1 * x1 + k2 * x2)) / det
    th = k1 * ((k1 + k2) * x1 - (k1 * x1 + k2 * x2)) / det
    assert H0[0].real == pytest.approx(z + 0.5 * th, rel=1e-12)


def test_actuator_force_input_closed_form_and_a_skyhook_loop_by_signal_names():
    # quarter car: m z'' + c (z' - u') + k (z - u) = F (actuator on the body, +F up):
    # z/F = 1 / (m s^2 + c s + k); the actuator's force on the body is +F; with skyhook
    # F = -c_sky z', z/u = (c s + k) / (m s^2 + (c + c_sky) s + k) (Newton, by hand)
    import control

    from symrail.components import Actuator, Dashpot
    from symrail.outputs import Force, Velocity
    m_, k_, c_, c_sky = 100.0, 1e4, 200.0, 3e3
    model = Model("qact")
    model.add(Input("u"), Mass("body", m=m_), Spring("k", a="body", b="u", k=k_),
              Dashpot("c", a="body", b="u", c=c_), Actuator("act", a="body"),
              Displacement("z", at="body"), Velocity("v", at="body"),
              Force("f_act", elements=["act"], on="body"))
    mod = build(model)
    assert mod.INPUTS == ("u", "act") and mod.INPUT_UNITS == {"u": "m", "act": "N"}
    f = np.array([0.3, 1.59, 4.0, 12.0])
    s = 2j * np.pi * f
    H = mod.frf(f)
    np.testing.assert_allclose(H[0, 1], 1 / (m_ * s ** 2 + c_ * s + k_), rtol=1e-12)
    np.testing.assert_allclose(H[2, 1], 1.0, rtol=1e-12)
    plant = mod.to_ss()
    sky = control.ss([], [], [], [[-c_sky]], inputs=["v"], outputs=["act"], name="sky")
    loop = control.interconnect([plant, sky], inplist=["u"], outlist=["z"],
                                check_unused=False)          # f_act: not fed back
    got = np.squeeze(control.frequency_response(loop, 2 * np.pi * f).complex)
    np.testing.assert_allclose(got, (c_ * s + k_) / (m_ * s ** 2 + (c_ + c_sky) * s + k_),
                               rtol=1e-9)


def test_an_actuator_holds_nothing_and_is_not_a_terminal():
    from symrail.components import Actuator
    loose = Model("loose")
    loose.add(Input("u"), Mass("m1", m=1.0), Spring("k1", a="u", b="ground", k=1.0),
              Actuator("act", a="m1"), Displacement("z", at="m1"))
    with pytest.raises(ModelError, match="free-floating"):
        loose.validate()
    bad = Model("bad")
    bad.add(Input("u"), Mass("m1", m=1.0), Spring("k1", a="m1", b="u", k=1.0),
            Actuator("act", a="m1"), Spring("k2", a="act", b="ground", k=1.0))
    with pytest.raises(ModelError, match="'act' is not a terminal"):
        bad.validate()
