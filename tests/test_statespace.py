"""Tests of symrail.statespace: the proper first-order realisation of M, C, K.

Independent references
- [direct] a direct solve, written here with numpy, of the second-order dynamic stiffness
  (K - w^2 M + j w C) X = -(Ku + j w Cu - w^2 Mu), outputs y = (Y0 + j w Y1 - w^2 Y2) [X; I].
- [closed] transfer functions of small mechanisms written by hand (impedances in
  parallel add, in series add as compliances).
- [pencil] the finite generalized eigenvalues of [[0, I], [-K, -C]] vs [[I, 0], [0, M]]
  (scipy.linalg.eig; the infinite ones of massless dofs are discarded).
- [control] python-control's own frequency response of the to_ss() system.
  Tolerance: python-control's path loses digits for acceleration outputs at low
  frequency (ARCHITECTURE.md, "Accuracy note"), so f >= 0.5 Hz and rtol 1e-6 relative
  to each output's largest magnitude.
"""

from dataclasses import dataclass

import control
import numpy as np
import pytest
import scipy.linalg
import sympy as sp
from scipy.optimize import linear_sum_assignment

from conftest import direct_frf, scaled_parameters
from symrail.codegen import build
from symrail.components import (Component, Dashpot, HydraulicDamper, Input, KelvinVoigt, Mass,
                                Spring)
from symrail.model import Model, ModelError
from symrail.outputs import Acceleration, Displacement, Force, Velocity
from symrail.params import Parameter
from symrail.statespace import state_space

s = sp.Symbol("s")


@dataclass(frozen=True)
class Node(Component):
    """A massless, undamped node (test-only component): one dof ``<name>.z``, no energy."""

    def dofs(self):
        return ("z",)

    def energies(self, z, v):
        return sp.S.Zero, sp.S.Zero, sp.S.Zero


def _rational_zero(expr, trials=3):
    """Exact test that a rational function of s and the parameters is identically zero:
    evaluated in exact rational arithmetic at seeded random rational points (a nonzero
    rational function vanishes at a random point with probability ~0, Schwartz-Zippel)."""
    gen = np.random.default_rng(7)
    syms = sorted(expr.free_symbols, key=str)
    for _ in range(trials):
        point = {x: sp.Rational(int(gen.integers(1, 10 ** 6)), int(gen.integers(1, 10 ** 3)))
                 for x in syms}
        value = expr.xreplace(point)
        assert value.is_Rational, value
        if value != 0:
            return False
    return True


def pencil_eigenvalues(M, C, K):
    """[pencil] finite eigenvalues of the second-order pencil (infinite ones dropped)."""
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    (alpha, beta), _ = scipy.linalg.eig(A, B, homogeneous_eigvals=True)
    finite = np.abs(beta) > 1e-12 * np.abs(alpha)
    return alpha[finite] / beta[finite]


def assert_same_set(a, b, rtol):
    """Every eigenvalue of ``a`` matches one of ``b`` (optimal one-to-one matching)."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    cost = np.abs(a[:, None] - b[None, :])
    i, j = linear_sum_assignment(cost)
    np.testing.assert_allclose(a[i], b[j], rtol=rtol, atol=rtol * np.abs(b).max())


def _mats(system, **values):
    subs = system.values(**values)
    out = {k: np.array(getattr(system, k).subs(subs), dtype=float)
           for k in ("M", "C", "K", "Mu", "Cu", "Ku")}
    return out, [np.array(y.subs(subs), dtype=float) for y in system.Y]


# -- massless damper nodes and dashpots attached to inputs ------------------------------------
def _mixed_model():
    P = {n: Parameter(n, v) for n, v in (("m", 50.0), ("k", 2e4), ("c", 40.0), ("cd", 200.0),
                                         ("ch", 500.0), ("kb", 4e5))}
    model = Model("mixed")
    model.add(Input("u"), Mass("mass", m=P["m"]),
              KelvinVoigt("kv", a="mass", b="u", k=P["k"], c=P["c"]),
              HydraulicDamper("hd", a="mass", b="u", c=P["ch"], kb=P["kb"]),
              Dashpot("dp", a="mass", b="u", c=P["cd"]),
              Displacement("x_mass", at="mass"), Velocity("v_mass", at="mass"),
              Displacement("x_node", at="hd.node"),
              Force("f_hd_on_u", elements=["hd"], on="u"),
              Force("f_hd_on_mass", elements=["hd"], on="mass"))
    return model


def _mixed_closed_form():
    m, k, c, cd, ch, kb = sp.symbols("m k c cd ch kb", positive=True)
    Zh = s * ch * kb / (kb + s * ch)             # [closed] bushing in series with dashpot
    Z = k + (c + cd) * s + Zh                    # [closed] elements in parallel
    x = Z / (m * s ** 2 + Z)                     # mass displacement per input
    # damper node: kb (x - n) = ch s (n - u)  ->  n = (kb x + ch s u) / (kb + ch s)
    node = (kb * x + ch * s) / (kb + ch * s)
    f_on_u = Zh * (x - 1)                        # damper tension, pulls u up when stretched
    return [x, s * x, node, f_on_u, -f_on_u], (m, k, c, cd, ch, kb)


def test_mixed_model_is_proper_and_matches_closed_form_and_direct_solve(rng):
    model = _mixed_model()
    system = model.derive()
    ss = state_space(system)
    assert system.massless == ("hd.node",)
    assert ss.states == ("mass", "mass_dot", "hd.node")
    # symbolic: C (sI - A)^-1 B + D equals the closed forms
    Hs = ss.C * (s * sp.eye(3) - ss.A).LUsolve(ss.B) + ss.D
    refs, syms = _mixed_closed_form()
    assert not _rational_zero(refs[0] - refs[2])        # the exact test can fail
    for o, ref in enumerate(refs):
        assert _rational_zero(Hs[o, 0] - ref), system.outputs[o]
    # numeric: generated module vs direct solve vs python-control, random parameters
    module = build(model)
    defaults = dict(module.PARAMETERS)
    f = np.array([0.0, 0.3, 1.0, 4.0, 11.0, 30.0, 200.0])
    for _ in range(3):
        p = scaled_parameters(defaults, rng)
        A, B, C, D = module.abcd(**p)
        assert np.all(np.isfinite(D)) and np.all(np.isfinite(A))
        sys_ = module.to_ss(**p)
        assert isinstance(sys_, control.StateSpace) and sys_.nstates == 3
        mats, Y = _mats(system, **p)
        ref = direct_frf(f, mats, Y)
        H = module.frf(f, **p)
        scale = np.abs(ref).max(axis=-1, keepdims=True)
        np.testing.assert_allclose(H, ref, rtol=0, atol=1e-9 * scale.max())
        for o in range(len(refs)):
            np.testing.assert_allclose(H[o], ref[o], rtol=1e-9, atol=1e-12 * scale[o].max())
        resp = control.frequency_response(sys_, 2 * np.pi * f[1:])
        np.testing.assert_allclose(resp.frdata, ref[..., 1:], rtol=0, atol=1e-8 * scale.max())
        closed = [sp.lambdify(s, r.subs({sym: p[sym.name] for sym in syms}), "numpy")
                  for r in refs]
        for o, fn in enumerate(closed):
            np.testing.assert_allclose(H[o, 0], fn(2j * np.pi * f), rtol=1e-9,
                                       atol=1e-12 * scale[o].max())


@pytest.mark.parametrize("output", [
    Velocity("v_u", at="u"), Acceleration("a_u", at="u"),
    Force("f_dp", elements=["dp"], on="ground"),
    Acceleration("a_mass", at="mass"),   # a dashpot to the input: s * c s u / m, improper
])
def test_output_needing_an_input_derivative_has_no_state_space_but_an_frf(output):
    model = Model("improper")
    model.add(Input("u"), Mass("mass", m=10.0), Spring("k1", a="mass", b="u", k=1e3),
              Dashpot("dp", a="ground" if isinstance(output, Force) else "mass", b="u",
                      c=10.0),
              Displacement("x", at="mass"), output)
    system = model.derive()
    with pytest.raises(ModelError) as err:
        state_space(system)
    assert repr(output.name) in str(err.value) and "'u'" in str(err.value)
    assert "not proper" in str(err.value)
    # the generated module still gives the frequency response (second-order form); only a
    # proper state space is impossible: abcd / to_ss say so
    module = build(model)
    with pytest.raises(ValueError, match=output.name):
        module.to_ss()
    with pytest.raises(ValueError, match="not proper"):
        module.abcd()
    f = np.array([0.5, 3.0, 12.0])
    w = 2 * np.pi * f
    x = (1e3 + (1j * w * 10.0 if output.name != "f_dp" else 0)) / (
        1e3 + (1j * w * 10.0 if output.name != "f_dp" else 0) - w ** 2 * 10.0)  # [closed] x/u
    y = {"v_u": 1j * w, "a_u": -w ** 2, "f_dp": 10.0 * 1j * w,            # dashpot ground-u
         "a_mass": -w ** 2 * x}[output.name]
    np.testing.assert_allclose(module.frf(f)[1, 0], y, rtol=1e-9)


def test_displacement_of_the_input_is_a_feedthrough():
    model = Model("feedthrough")
    model.add(Input("u"), Mass("mass", m=10.0), Spring("k1", a="mass", b="u", k=1e3),
              Displacement("x_u", at="u"))
    ss = state_space(model.derive())
    assert ss.C == sp.zeros(1, 2) and ss.D == sp.Matrix([[1]])


# -- massless, undamped nodes: exact condensation ---------------------------------------------
def test_series_springs_condense_exactly(rng):
    k1, k2, m = sp.symbols("k1 k2 m", positive=True)
    P = {n: Parameter(n, v) for n, v in (("k1", 3e4), ("k2", 5e4), ("m", 20.0))}
    model = Model("series")
    model.add(Input("u"), Mass("mass", m=P["m"]), Node("n"),
              Spring("s1", a="mass", b="n.z", k=P["k1"]),
              Spring("s2", a="n.z", b="u", k=P["k2"]),
              Displacement("x_mass", at="mass"), Displacement("x_node", at="n.z"),
              Force("f_on_u", elements=["s2"], on="u"))
    system = model.derive()
    ss = state_space(system)
    assert system.massless == ("n.z",) and ss.states == ("mass", "mass_dot")
    keq = k1 * k2 / (k1 + k2)                       # [closed] springs in series
    x = keq / (m * s ** 2 + keq)
    refs = [x, (k1 * x + k2) / (k1 + k2), keq * (x - 1)]
    Hs = ss.C * (s * sp.eye(2) - ss.A).LUsolve(ss.B) + ss.D
    for o, ref in enumerate(refs):
        assert _rational_zero(Hs[o, 0] - ref), system.outputs[o]
    module = build(model)
    f = np.array([0.0, 1.0, 3.0, 10.0, 40.0])
    for _ in range(3):
        p = scaled_parameters(dict(module.PARAMETERS), rng)
        sval = 2j * np.pi * f
        ke = p["k1"] * p["k2"] / (p["k1"] + p["k2"])
        xr = ke / (p["m"] * sval ** 2 + ke)
        H = module.frf(f, **p)
        np.testing.assert_allclose(H[0, 0], xr, rtol=1e-9)
        np.testing.assert_allclose(H[1, 0], (p["k1"] * xr + p["k2"]) / (p["k1"] + p["k2"]),
                                   rtol=1e-9)
        np.testing.assert_allclose(H[2, 0], ke * (xr - 1), rtol=1e-9,
                                   atol=1e-12 * np.abs(H[2, 0]).max())


def test_spring_chain_without_inertial_dofs():
    # ground --k1-- node --k2-- u: no states at all, a pure static transfer k1 k2 / (k1 + k2)
    k1, k2 = sp.symbols("k1 k2", positive=True)
    model = Model("static_chain")
    model.add(Input("u"), Node("n"), Spring("s1", a="ground", b="n.z", k=Parameter("k1", 2.0)),
              Spring("s2", a="n.z", b="u", k=Parameter("k2", 3.0)),
              Force("f_ground", elements=["s1"], on="ground"))
    ss = state_space(model.derive())
    assert ss.states == () and ss.A.shape == (0, 0)
    assert sp.simplify(ss.D[0, 0] - k1 * k2 / (k1 + k2)) == 0      # [closed]


def test_massless_node_held_by_nothing_is_rejected():
    # n1 -- n2 joined to each other only: their stiffness K_ss is singular
    model = Model("loose")
    model.add(Input("u"), Mass("mass", m=1.0), Node("n1"), Node("n2"),
              Spring("s0", a="mass", b="u", k=1.0), Spring("s1", a="n1.z", b="n2.z", k=1.0),
              Displacement("x", at="mass"))
    with pytest.raises(ModelError, match="cannot be condensed") as err:
        state_space(model.derive())
    assert "'n1.z'" in str(err.value) and "'n2.z'" in str(err.value)


def test_dangling_massless_node_condenses():
    # mass -- n1 -- n2: n2 hangs from n1 and simply follows it (statically determined)
    model = Model("dangling")
    model.add(Input("u"), Mass("mass", m=Parameter("m", 2.0)), Node("n1"), Node("n2"),
              Spring("s0", a="mass", b="u", k=Parameter("k0", 3.0)),
              Spring("s2", a="mass", b="n1.z", k=Parameter("k2", 5.0)),
              Spring("s1", a="n1.z", b="n2.z", k=Parameter("k1", 7.0)),
              Displacement("x", at="mass"), Displacement("x_n2", at="n2.z"))
    ss = state_space(model.derive())
    m, k0 = sp.symbols("m k0", positive=True)
    Hs = ss.C * (s * sp.eye(2) - ss.A).LUsolve(ss.B) + ss.D
    ref = k0 / (m * s ** 2 + k0)                # [closed] the dangling springs carry no load
    assert _rational_zero(Hs[0, 0] - ref) and _rational_zero(Hs[1, 0] - ref)


# -- the paper's models: poles and python-control ------------------------------------------------
@pytest.mark.parametrize("which", ["paper", "suspension"])
def test_poles_are_the_finite_pencil_eigenvalues(which, paper_generated, suspension_generated,
                                                 rng):
    module = paper_generated if which == "paper" else suspension_generated
    for _ in range(3):
        p = scaled_parameters(dict(module.PARAMETERS), rng)
        mats = module.mck(**p)
        lam = pencil_eigenvalues(mats["M"], mats["C"], mats["K"])
        poles = module.to_ss(**p).poles()
        assert poles.size == len(module.STATES)
        assert_same_set(poles, lam, rtol=1e-8)
        assert np.all(poles.real < 0)          # every dof is damped


@pytest.mark.parametrize("which", ["paper", "suspension"])
def test_python_control_frequency_response_matches_frf(which, paper_generated,
                                                       suspension_generated, rng):
    module = paper_generated if which == "paper" else suspension_generated
    f = np.concatenate([np.linspace(0.5, 30.0, 120), [45.0, 80.0]])
    for _ in range(2):
        p = scaled_parameters(dict(module.PARAMETERS), rng)
        sys_ = module.to_ss(**p)
        assert sys_.input_labels == list(module.INPUTS)
        assert sys_.output_labels == list(module.OUTPUTS)
        assert sys_.state_labels == list(module.STATES)
        resp = control.frequency_response(sys_, 2 * np.pi * f)
        H = module.frf(f, **p)
        assert resp.frdata.shape == H.shape
        scale = np.abs(H).max(axis=-1, keepdims=True)
        np.testing.assert_array_less(np.abs(resp.frdata - H),
                                     np.broadcast_to(1e-6 * scale, H.shape))
        frd = module.to_frd(f, **p)
        np.testing.assert_allclose(frd.frdata, H, rtol=1e-14)
        np.testing.assert_allclose(frd.omega, 2 * np.pi * f, rtol=1e-14)


def test_two_bushing_damper_state_space():
    # [closed] blocked force of kb -- c -- kb in series: s c kb / (kb + 2 s c)
    c, kb = 3.8e4, 9.5e6                 # [paper] Table 1
    model = Model("damper2")
    model.add(Input("u"), HydraulicDamper("d", a="ground", b="u", c=c, kb=kb, bushings=2),
              Force("f", elements=["d"], on="ground"))
    module = build(model)
    f = np.array([0.0, 1.0, 10.0, 30.0])
    sv = 2j * np.pi * f
    np.testing.assert_allclose(module.frf(f)[0, 0], sv * c * kb / (kb + 2 * sv * c),
                               rtol=1e-9, atol=1e-6)
    assert len(module.STATES) == 1       # one dashpot: one first-order state


def test_frf_of_a_model_without_states():
    model = Model("static_chain")
    model.add(Input("u"), Node("n"), Spring("s1", a="ground", b="n.z", k=Parameter("k1", 2.0)),
              Spring("s2", a="n.z", b="u", k=Parameter("k2", 3.0)),
              Force("f_ground", elements=["s1"], on="ground"))
    H = build(model).frf([0.0, 5.0])
    np.testing.assert_allclose(H[0, 0], 2.0 * 3.0 / (2.0 + 3.0), rtol=1e-12)   # [closed]


def test_state_shift_g1_is_exposed_and_matches_the_output_maps():
    # m q'' = -k (q - u) - c (q' - u') - (force of the damper); the dashpot on the input
    # puts (c/m) u' into q'', so the velocity state is q' - (c/m) u [hand derivation]; the
    # damper node's dashpot c_hd is on the input too, so its state is node - u
    from symrail.components import Dashpot, HydraulicDamper, Input, Mass, Spring
    from symrail.outputs import Displacement, Velocity
    m = Model("shifted")
    m.add(Input("zb"), Mass("body", m=1000.0), Spring("k", a="body", b="zb", k=4e4),
          Dashpot("dp", a="body", b="zb", c=2e3),
          HydraulicDamper("hd", a="body", b="zb", c=1e3, kb=1e6),
          Displacement("x_body", at="body"), Velocity("v_body", at="body"),
          Displacement("x_node", at="hd.node"))
    ss = state_space(m.derive())
    assert ss.states == ("body", "body_dot", "hd.node")
    c_dp, m_body = sp.Symbol("c_dp", positive=True), sp.Symbol("m_body", positive=True)
    got = {str(s): v for s, v in zip(ss.states, ss.G1)}
    assert got["body"] == 0 and got["hd.node"] == 1
    assert sp.simplify(got["body_dot"].subs({sym: sp.Symbol(sym.name, positive=True)
                                             for sym in got["body_dot"].free_symbols})
                       - c_dp / m_body) == 0
    # physical = z + G1 u: each output that reads one state directly has D = that G1 entry
    for row, state in enumerate(("body", "body_dot", "hd.node")):
        assert list(ss.C.row(row)) == [1 if s == state else 0 for s in ss.states]
        assert sp.simplify(ss.D[row, 0] - ss.G1[ss.states.index(state), 0]) == 0
