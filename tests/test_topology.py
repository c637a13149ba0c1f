"""Topologies (issue 13, section 5): massless networks joined by dashpots, what an Actuator
holds, improper outputs named all together, and which names are terminals.

Independent references
- [closed] transfer functions written by hand: impedances in parallel add, in series add as
  compliances (the chain kb1 - c - kb2 has dynamic stiffness 1 / (1/kb1 + 1/(c s) + 1/kb2));
  a force is the same through every element of a series chain.
- [direct] the second-order equations assembled HERE from the network's description (each
  spring k and dashpot c between terminals adds k g g^T, c g g^T with g = e_a - e_b) and
  solved at every frequency with numpy: (K + s C + s^2 M) X = -(Ku + s Cu) u.
- [pencil] the finite generalized eigenvalues of that second-order pencil (scipy.linalg.eig
  of [[0, I], [-K, -C]] vs [[I, 0], [0, M]]; infinite ones of massless dofs discarded).
- [control] python-control's frequency response of ``to_ss()``.
- [hd2] a ``HydraulicDamper(bushings=2)``, which is reduced in its own (node_a, stroke)
  coordinates, against the same damper built by hand from two ``Node`` s.
Random networks are drawn by hypothesis with ``derandomize=True`` (the same examples every
run); random parameter sets by the seeded ``rng`` fixture.
"""

from dataclasses import dataclass

import control
import numpy as np
import pytest
import scipy.linalg
import sympy as sp
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

from conftest import scaled_parameters
from symrail.codegen import build, generate_source
from symrail.components import (Actuator, Component, Dashpot, Element, HydraulicDamper, Input,
                                KelvinVoigt, Mass, ModalBody, Node, RigidBeam, Spring)
from symrail.model import Model, ModelError
from symrail.modaltable import ModalTable
from symrail.outputs import Displacement, Force, Velocity
from symrail.params import Parameter
from symrail.statespace import split_massless, state_space

s = sp.Symbol("s")


def _rational_zero(expr, trials=3):
    """Exact test that a rational function of s and the parameters is identically zero:
    evaluated in exact rational arithmetic at seeded random rational points (a nonzero
    rational function vanishes at a random point with probability ~0, Schwartz-Zippel)."""
    gen = np.random.default_rng(11)
    syms = sorted(expr.free_symbols, key=str)
    for _ in range(trials):
        point = {x: sp.Rational(int(gen.integers(1, 10 ** 6)), int(gen.integers(1, 10 ** 3)))
                 for x in syms}
        value = sp.nsimplify(expr.xreplace(point))
        assert value.is_Rational, value
        if value != 0:
            return False
    return True


def _tf(ss):
    """[symbolic] ``C (sI - A)^-1 B + D`` of a SymbolicStateSpace."""
    n = ss.A.shape[0]
    return ss.C * (s * sp.eye(n) - ss.A).LUsolve(ss.B) + ss.D if n else sp.Matrix(ss.D)


def _abcd_response(A, B, C, D, f):
    """``C (j w I - A)^-1 B + D`` at each frequency, (outputs, inputs, f)."""
    n = A.shape[0]
    return np.stack([C @ np.linalg.solve(2j * np.pi * fk * np.eye(n) - A, B) + D for fk in f],
                    axis=-1)


def pencil_eigenvalues(M, C, K):
    """[pencil] finite eigenvalues of the second-order pencil (infinite ones dropped)."""
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    (alpha, beta), _ = scipy.linalg.eig(A, B, homogeneous_eigvals=True)
    finite = np.abs(beta) > 1e-9 * np.abs(alpha)
    return alpha[finite] / beta[finite]


def assert_same_set(a, b, rtol):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (a, b)
    cost = np.abs(a[:, None] - b[None, :])
    i, j = linear_sum_assignment(cost)
    np.testing.assert_allclose(a[i], b[j], rtol=rtol, atol=rtol * np.abs(b).max(initial=1.0))


def _close(H, ref, rtol):
    """Entry-wise, relative to each (output, input) entry's largest magnitude over f (an
    entry that is zero: relative to 1e-6 of the largest of all; pass outputs of one kind)."""
    H, ref = np.asarray(H), np.asarray(ref)
    assert H.shape == ref.shape, (H.shape, ref.shape)
    scale = np.maximum(np.abs(ref).max(axis=-1, keepdims=True), 1e-6 * np.abs(ref).max())
    err = np.abs(H - ref) / scale
    assert np.all(err < rtol), f"max error {err.max():.3g} (rtol {rtol})"


# -- (a) bushing - dashpot - bushing built by hand from two Nodes -----------------------------
def _bdb(kb1=2e6, kb2=5e6, c=2e4, ks=4e5, m=500.0):
    P = {n: Parameter(n, v) for n, v in (("kb1", kb1), ("kb2", kb2), ("c", c), ("ks", ks),
                                         ("m", m))}
    model = Model("bdb")
    model.add(Input("u"), Mass("body", m=P["m"]), Node("n1"), Node("n2"),
              Spring("b1", a="body", b="n1", k=P["kb1"]), Dashpot("d", a="n1", b="n2", c=P["c"]),
              Spring("b2", a="n2", b="u", k=P["kb2"]), Spring("s", a="body", b="u", k=P["ks"]),
              Displacement("x", at="body"), Displacement("x1", at="n1"),
              Displacement("x2", at="n2"), Force("f_d", elements=["d"], on="n1"))
    return model


def _bdb_closed(kb1, kb2, c, ks, m, sv):
    """[closed] body, node and dashpot-force responses per unit input displacement."""
    Z = 1 / (1 / kb1 + 1 / (c * sv) + 1 / kb2)    # series chain kb1 - c - kb2
    x = (Z + ks) / (m * sv ** 2 + Z + ks)
    F = Z * (x - 1)                               # chain tension (same in every element)
    return [x, x - F / kb1, 1 + F / kb2, -F]      # the dashpot pulls n1 down when stretched


def test_bushing_dashpot_bushing_symbolic_is_the_closed_form():
    system = _bdb().derive()
    ss = state_space(system)
    assert system.massless == ("n1", "n2")
    assert ss.states == ("body", "body_dot", "n1")     # rank of the nodes' damping: 1
    kb1, kb2, c, ks, m = sp.symbols("kb1 kb2 c ks m", positive=True)
    H = _tf(ss)
    refs = _bdb_closed(kb1, kb2, c, ks, m, s)
    assert not _rational_zero(refs[1] - refs[2])          # the exact test can fail
    for o, ref in enumerate(refs):
        assert _rational_zero(sp.together(H[o, 0] - ref)), system.outputs[o]


def test_bushing_dashpot_bushing_numeric_all_routes(rng):
    module = build(_bdb())
    assert module.STATES == ("body", "body_dot", "n1")
    f = np.array([0.05, 0.5, 1.0, 2.0, 7.0, 30.0, 200.0])
    sv = 2j * np.pi * f
    for _ in range(4):
        p = scaled_parameters(dict(module.PARAMETERS), rng)
        ref = np.array(_bdb_closed(p["kb1"], p["kb2"], p["c"], p["ks"], p["m"], sv))[:, None, :]
        for method in ("auto", "residue", "direct"):
            _close(module.frf(f, method=method, **p), ref, 1e-9)
        _close(_abcd_response(*module.abcd(**p), f), ref, 1e-9)
        resp = control.frequency_response(module.to_ss(**p), 2 * np.pi * f)
        _close(resp.frdata, ref, 1e-7)


def test_equal_bushings_by_hand_equal_the_two_bushing_damper(rng):
    # [hd2]: HydraulicDamper(bushings=2) is reduced in (node_a, stroke); the hand-built
    # chain in (n1, n2) through the rank split: the same responses, node_b = n2
    kb, c, ks, m = 3e6, 1.5e4, 3e5, 400.0
    hand = build(_bdb(kb1=kb, kb2=kb, c=c, ks=ks, m=m))
    model = Model("hd2")
    model.add(Input("u"), Mass("body", m=m),
              HydraulicDamper("hd", a="body", b="u", c=c, kb=kb, bushings=2),
              Spring("s", a="body", b="u", k=ks), Displacement("x", at="body"),
              Displacement("x1", at="hd.node_a"), Displacement("x2", at="hd.node_b"))
    hd2 = build(model)
    f = np.linspace(0.1, 40.0, 50)
    _close(hand.frf(f, method="direct")[:3], hd2.frf(f, method="direct"), 1e-11)
    _close(hand.frf(f)[:3], hd2.frf(f), 1e-9)


def _dashpot_node(with_spring=False):
    model = Model("dashpot_node")
    model.add(Input("u"), Mass("body", m=Parameter("m", 100.0)), Node("n"),
              Dashpot("c1", a="body", b="n", c=Parameter("c1", 1e3)),
              Dashpot("c2", a="n", b="u", c=Parameter("c2", 3e3)),
              Spring("ks", a="body", b="u", k=Parameter("ks", 1e4)),
              Displacement("x", at="body"), Displacement("xn", at="n"))
    if with_spring:
        model.add(Spring("kn", a="n", b="ground", k=Parameter("kn", 2e3)))
    return model


def test_node_held_only_by_dashpots_is_proper():
    # decided: a node joined to others only by dashpots is proper: one first-order state,
    # whose position drifts with the dashpots (an eigenvalue 0 the input cannot excite);
    # its response at f > 0 is the closed form; at f = 0 its static position is undefined
    # (like a mass held only by dashpots) and frf says so
    m, c1, c2, ks = sp.symbols("m c1 c2 ks", positive=True)
    ceq = c1 * c2 / (c1 + c2)                        # [closed] dashpots in series
    x = (ks + ceq * s) / (m * s ** 2 + ceq * s + ks)
    xn = (c1 * x + c2) / (c1 + c2)                   # [closed] force balance on the node
    ss = state_space(_dashpot_node().derive())
    assert ss.states == ("body", "body_dot", "n")
    H = _tf(ss)
    assert _rational_zero(sp.together(H[0, 0] - x)) and _rational_zero(sp.together(H[1, 0] - xn))
    module = build(_dashpot_node())
    A = module.abcd()[0]
    lam = np.linalg.eigvals(A)
    assert np.sum(np.abs(lam) < 1e-12 * np.abs(lam).max()) == 1      # the drift
    f = np.array([0.01, 0.3, 1.0, 5.0])
    vals = {m: 100.0, c1: 1e3, c2: 3e3, ks: 1e4}
    ref = np.array([[complex(e.subs(vals).subs(s, 2j * np.pi * fk)) for fk in f]
                    for e in (x, xn)])[:, None, :]
    for method in ("auto", "residue", "direct"):
        _close(module.frf(f, method=method), ref, 1e-9)
    _close(control.frequency_response(module.to_ss(), 2 * np.pi * f).frdata, ref, 1e-7)
    with pytest.raises(ValueError, match="singular at f = 0 Hz"):
        module.frf([0.0, 1.0])
    # a spring to the node removes the drift: no zero eigenvalue, f = 0 is fine
    held = build(_dashpot_node(with_spring=True))
    assert held.STATES == ("body", "body_dot", "n")
    assert np.all(np.linalg.eigvals(held.abcd()[0]).real < 0)
    _close(held.frf([0.0, 1.0, 3.0]), held.frf([0.0, 1.0, 3.0], method="direct"), 1e-9)


def test_three_nodes_joined_by_dashpots():
    # kb1 - n1 -c1- n2 -c2- n3 - kb3: n2 only has dashpots, the nodes' damping has rank 2
    P = {n: Parameter(n, v) for n, v in (("kb1", 2e6), ("c1", 1e4), ("c2", 3e4),
                                         ("kb3", 4e6), ("ks", 2e5), ("m", 300.0))}
    model = Model("three")
    model.add(Input("u"), Mass("body", m=P["m"]), Node("n1"), Node("n2"), Node("n3"),
              Spring("b1", a="body", b="n1", k=P["kb1"]), Dashpot("d1", a="n1", b="n2", c=P["c1"]),
              Dashpot("d2", a="n2", b="n3", c=P["c2"]), Spring("b3", a="n3", b="u", k=P["kb3"]),
              Spring("s", a="body", b="u", k=P["ks"]), Displacement("x", at="body"),
              Displacement("x2", at="n2"))
    ss = state_space(model.derive())
    assert ss.states == ("body", "body_dot", "n1", "n2")
    kb1, c1, c2, kb3, ks, m = sp.symbols("kb1 c1 c2 kb3 ks m", positive=True)
    Z = 1 / (1 / kb1 + 1 / (c1 * s) + 1 / (c2 * s) + 1 / kb3)      # [closed] series chain
    x = (Z + ks) / (m * s ** 2 + Z + ks)
    x2 = 1 + Z * (x - 1) * (1 / kb3 + 1 / (c2 * s))                 # [closed] from the input
    H = _tf(ss)
    assert _rational_zero(sp.together(H[0, 0] - x)) and _rational_zero(sp.together(H[1, 0] - x2))
    module = build(model)
    assert module.STATES == ss.states
    f = np.array([0.1, 1.0, 4.0, 20.0])
    _close(module.frf(f, method="residue"), module.frf(f, method="direct"), 1e-9)


def test_dangling_dashpot_node_keeps_the_free_end_as_its_state():
    # body -k1- n1 -c- n2 (n2 free): the static combination of the nodes' rows fixes n1,
    # not n2, so n2 carries the state; the dashpot carries no force, n2 follows n1 = body
    model = Model("dangling")
    model.add(Input("u"), Mass("body", m=Parameter("m", 10.0)), Node("n1"), Node("n2"),
              Spring("k0", a="body", b="u", k=Parameter("k0", 1e4)),
              Spring("k1", a="body", b="n1", k=Parameter("k1", 1e5)),
              Dashpot("c", a="n1", b="n2", c=Parameter("c", 1e3)),
              Displacement("x", at="body"), Displacement("x2", at="n2"))
    ss = state_space(model.derive())
    assert ss.states == ("body", "body_dot", "n2")
    m, k0 = sp.symbols("m k0", positive=True)
    ref = k0 / (m * s ** 2 + k0)                     # [closed] the dangling chain is unloaded
    H = _tf(ss)
    assert _rational_zero(sp.together(H[0, 0] - ref)) and _rational_zero(sp.together(H[1, 0] - ref))
    module = build(model)
    assert module.STATES == ss.states
    f = np.array([0.2, 1.0, 5.0])
    _close(module.frf(f, method="residue"), module.frf(f, method="direct"), 1e-9)


def test_inerter_between_massless_nodes_gets_a_state_space_in_the_relative_coordinate():
    # kb1 - inerter b - kb2: the inertia belongs to the relative coordinate n1 - n2, which
    # carries the state (n2 is condensed); the closed form holds in frf, abcd, to_ss and the
    # symbolic state space (tests/test_ss_rank.py: random networks with inerters)
    from symrail.components import Inerter
    P = dict(m=100.0, kb1=1e5, b=10.0, kb2=2e5, ks=1e4, cs=1e3)
    model = Model("bib")
    model.add(Input("u"), Mass("body", m=P["m"]), Node("n1"), Node("n2"),
              Spring("kb1", a="body", b="n1", k=P["kb1"]),
              Inerter("b", a="n1", b="n2", inertance=P["b"]),
              Spring("kb2", a="n2", b="u", k=P["kb2"]), Spring("ks", a="body", b="u", k=P["ks"]),
              Dashpot("cs", a="body", b="u", c=P["cs"]), Displacement("y", at="body"))
    module = build(model)
    f = np.array([0.3, 1.0, 4.0, 20.0])
    sv = 2j * np.pi * f
    Z = 1 / (1 / P["kb1"] + 1 / (P["b"] * sv ** 2) + 1 / P["kb2"])   # [closed] series chain
    Zs = Z + P["ks"] + P["cs"] * sv
    ref = (Zs / (P["m"] * sv ** 2 + Zs))[None, None, :]
    _close(module.frf(f), ref, 1e-9)
    _close(module.frf(f, method="direct"), ref, 1e-9)
    assert module.STATES == ("body", "(n1-n2)", "body_dot", "(n1-n2)_dot")
    _close(_abcd_response(*module.abcd(), f), ref, 1e-9)
    _close(control.frequency_response(module.to_ss(), 2 * np.pi * f).frdata, ref, 1e-7)
    ss = state_space(model.derive())
    assert ss.states == module.STATES
    num = [np.array(mat.subs(model.derive().values()), dtype=float)
           for mat in (ss.A, ss.B, ss.C, ss.D)]
    _close(_abcd_response(*num, f), ref, 1e-9)


@dataclass(frozen=True)
class _Pair(Component):
    """Test-only: two massless internal dofs ``p``, ``q`` joined only by a dashpot."""

    c: float = 1.0

    def dofs(self):
        return ("p", "q")

    def energies(self, z, v):
        return sp.S.Zero, sp.S.Zero, sp.Rational(1, 2) * self.c * (v["p"] - v["q"]) ** 2


def _free_pair_model():
    model = Model("free_pair")
    model.add(Input("u"), Mass("body", m=1.0), Spring("k", a="body", b="u", k=1.0),
              _Pair("pair"), Spring("kp", a="body", b="pair.p", k=1.0),
              Displacement("x", at="body"))
    return model


def test_massless_motion_held_by_nothing_is_refused_in_both_routes():
    # pair.p and pair.q: the spring kp holds p; q hangs on p by the dashpot -> fine.
    fine = _free_pair_model()
    assert build(fine).STATES == ("body", "body_dot", "pair.q")
    # without kp, p and q move together stretching nothing: no state space, and the
    # second-order dynamic stiffness is singular at every s [direct]
    loose = Model("loose_pair")
    loose.add(Input("u"), Mass("body", m=1.0), Spring("k", a="body", b="u", k=1.0),
              _Pair("pair"), Displacement("x", at="body"))
    system = loose.derive()
    Kn, Cn, Mn = (np.array(mat.subs(system.values()), dtype=float)
                  for mat in (system.K, system.C, system.M))
    for sv in (0.3j, 2.0 + 1j):
        assert abs(np.linalg.det(Kn + sv * Cn + sv ** 2 * Mn)) < 1e-12
    for call in (lambda: state_space(system), lambda: generate_source(loose)):
        with pytest.raises(ModelError, match="cannot be condensed") as err:
            call()
        assert "'pair.p'" in str(err.value) and "'pair.q'" in str(err.value)


def test_split_massless_rank_and_choice():
    # [closed] the structural rank of dashpot networks and which dofs keep states
    c = np.array([[1.0, -1.0], [-1.0, 1.0]])                      # n1 -c- n2
    assert split_massless(c, np.diag([1.0, 1.0]), ["n1", "n2"]) == ([0], [1])
    assert split_massless(c, np.diag([1.0, 0.0]), ["n1", "n2"]) == ([1], [0])
    assert split_massless(np.zeros((2, 2)), np.eye(2), ["a", "b"]) == ([], [0, 1])
    assert split_massless(np.diag([2.0, 0.0]), np.eye(2), ["a", "b"]) == ([0], [1])
    with pytest.raises(ModelError, match="'a'.*'b'.*cannot be condensed"):
        split_massless(c, np.zeros((2, 2)), ["a", "b"], "m")


# -- (a) random massless networks (hypothesis) against [direct] and [pencil] ------------------
_NO_SHRINK = (Phase.explicit, Phase.reuse, Phase.generate)   # a failure reports its example
@st.composite
def networks(draw, max_nodes=4, max_extra=5):
    """A connected network: 1-2 masses, 1-4 massless nodes, springs / dashpots / both;
    every dof is joined to the input by a chain (a spanning tree grown from ``u``)."""
    masses = [f"m{i}" for i in range(draw(st.integers(1, 2)))]
    nodes = [f"n{i}" for i in range(draw(st.integers(1, max_nodes)))]
    order = draw(st.permutations(masses + nodes))
    kinds = st.sampled_from(["k", "c", "kc"])
    elements, placed = [], ["u"]
    for name in order:                         # a spanning tree: every dof joined, in order
        elements.append((draw(kinds), name, draw(st.sampled_from(placed))))
        placed.append(name)
    placed.append("ground")
    for _ in range(draw(st.integers(0, max_extra))):   # extra elements anywhere
        a, b = draw(st.lists(st.sampled_from(placed), min_size=2, max_size=2, unique=True))
        if {a, b} != {"ground", "u"}:
            elements.append((draw(kinds), a, b))
    exps = st.integers(0, 20)
    values = [(10 ** (3 + draw(exps) / 10), 10 ** (2 + draw(exps) / 10)) for _ in elements]
    mvals = [10 ** (1 + draw(exps) / 10) for _ in masses]
    return masses, nodes, [e + v for e, v in zip(elements, values)], mvals


def _network_model(masses, nodes, elements, mvals):
    model = Model("net")
    model.add(Input("u"), *[Mass(n, m=v) for n, v in zip(masses, mvals)],
              *[Node(n) for n in nodes])
    for i, (kind, a, b, k, c) in enumerate(elements):
        cls = {"k": Spring, "c": Dashpot, "kc": KelvinVoigt}[kind]
        kw = {"k": {"k": k}, "c": {"c": c}, "kc": {"k": k, "c": c}}[kind]
        model.add(cls(f"e{i}", a=a, b=b, **kw))
    model.add(*[Displacement(f"x_{n}", at=n) for n in masses + nodes],
              *[Force(f"f_e{i}", elements=[f"e{i}"], on=e[1]) for i, e in enumerate(elements)])
    return model


def _network_reference(masses, nodes, elements, mvals, f):
    """[direct] assembled and solved here: displacements of every dof, then element forces."""
    dofs = masses + nodes
    idx = {n: i for i, n in enumerate(dofs)}
    idx["u"] = len(dofs)
    N = len(dofs) + 1
    Kf, Cf = np.zeros((N, N)), np.zeros((N, N))
    for kind, a, b, k, c in elements:
        g = np.zeros(N)
        for t, sign in ((a, 1.0), (b, -1.0)):
            if t != "ground":
                g[idx[t]] += sign
        if "k" in kind:
            Kf += k * np.outer(g, g)
        if "c" in kind:
            Cf += c * np.outer(g, g)
    n = len(dofs)
    M = np.diag(mvals + [0.0] * len(nodes))
    K, C, Ku, Cu = Kf[:n, :n], Cf[:n, :n], Kf[:n, n:], Cf[:n, n:]
    out = []
    for fk in f:
        sv = 2j * np.pi * fk
        X = np.linalg.solve(K + sv * C + sv ** 2 * M, -(Ku + sv * Cu))[:, 0]
        z = {**{d: X[i] for i, d in enumerate(dofs)}, "u": 1.0, "ground": 0.0}
        forces = [-(("k" in kind) * k + ("c" in kind) * c * sv) * (z[a] - z[b])
                  for kind, a, b, k, c in elements]
        out.append(np.concatenate([X, forces]))
    return np.array(out).T[:, None, :], (M, C, K)


@settings(max_examples=30, derandomize=True, deadline=None, phases=_NO_SHRINK,
          suppress_health_check=[HealthCheck.too_slow])
@given(networks())
def test_random_massless_networks_match_the_direct_solve(net):
    masses, nodes, elements, mvals = net
    model = _network_model(*net)
    module = build(model)
    f = np.array([0.05, 0.5, 2.0, 9.0, 40.0])
    ref, (M, C, K) = _network_reference(*net, f)
    # states: 2 per mass and one per rank of the nodes' damping [pencil]
    nm = len(nodes)
    rank = np.linalg.matrix_rank(C[-nm:, -nm:], tol=1e-9 * max(np.abs(C).max(), 1.0))
    assert len(module.STATES) == 2 * len(masses) + rank
    nd = len(masses) + len(nodes)                   # displacement outputs are proper
    sys_ = module.to_ss(outputs=[f"x_{n}" for n in masses + nodes])
    A, B, Cs, Ds = sys_.A, sys_.B, sys_.C, sys_.D
    assert_same_set(np.linalg.eigvals(A), pencil_eigenvalues(M, C, K), rtol=1e-6)
    for method in ("auto", "direct"):         # (the state space itself: abcd, to_ss below)
        H = module.frf(f, method=method)
        _close(H[:nd], ref[:nd], 1e-8)
        _close(H[nd:], ref[nd:], 1e-8)
    _close(_abcd_response(A, B, Cs, Ds, f), ref[:nd], 1e-8)
    _close(control.frequency_response(sys_, 2 * np.pi * f).frdata, ref[:nd], 1e-7)


@settings(max_examples=8, derandomize=True, deadline=None, phases=_NO_SHRINK,
          suppress_health_check=[HealthCheck.too_slow])
@given(networks(max_nodes=3, max_extra=3))
def test_random_networks_symbolic_twin_agrees(net):
    model = _network_model(*net)
    model.outputs = [o for o in model.outputs if isinstance(o, Displacement)]
    system = model.derive()
    ss = state_space(system)
    module = build(model)
    assert ss.states == module.STATES
    values = system.values()
    num = [np.array(mat.subs(values), dtype=float) for mat in (ss.A, ss.B, ss.C, ss.D)]
    f = np.array([0.3, 3.0, 30.0])
    _close(_abcd_response(*num, f), module.frf(f, method="direct"), 1e-8)
    _close(_abcd_response(*module.abcd(), f), _abcd_response(*num, f), 1e-8)


# -- (b) an Actuator holds nothing -------------------------------------------------------------
def test_element_holds():
    assert Actuator.holds is False
    for cls in (Spring, Dashpot, KelvinVoigt, HydraulicDamper):
        assert issubclass(cls, Element) and cls.holds is True


def _beam(*extra):
    model = Model("beam")
    model.add(Input("u"), RigidBeam("b", m=1.0, J=1.0, points_x={"f": 1.0, "r": -1.0}),
              Spring("kf", a="b.f", b="u", k=1.0), *extra, Displacement("y", at="b.f"))
    return model


def test_actuator_does_not_hold_a_rigid_beam_as_it_does_not_hold_a_mass():
    with pytest.raises(ModelError, match=r"held at only 1 point.*'f'.*Actuator holds nothing"):
        _beam(Actuator("act", a="b.r")).validate()
    with pytest.raises(ModelError, match="'m1'.*free-floating.*Actuator holds nothing"):
        model = Model("mass")
        model.add(Input("u"), Mass("m1", m=1.0), Actuator("act", a="m1", b="u"),
                  Displacement("y", at="m1"))
        model.validate()
    # held at both points (the actuator beside a spring) it is fine, and the force acts
    ok = _beam(Spring("kr", a="b.r", b="u", k=1.0), Actuator("act", a="b.r"),
               Displacement("yr", at="b.r"))
    module = build(ok)
    assert module.INPUTS == ("u", "act") and module.OUTPUTS == ("yr", "y")
    H = module.frf([0.0], method="direct")
    # [closed] statics: a unit force up at x = -1 on unit springs at x = +-1 gives bounce
    # 1/2 and pitch -1/2: the front point stays, the rear one rises by 1
    np.testing.assert_allclose(H[:, 1, 0].real, [1.0, 0.0], atol=1e-12)


def test_modal_body_rigid_mode_not_held_through_an_actuator():
    table = ModalTable(names=("bounce", "bend"), frequencies=[0.0, 10.0], damping=[0.0, 0.02],
                       modal_masses=[1.0, 1.0], points=("p1", "p2"),
                       shapes=[[0.0, 0.5], [1.0, -0.5]])
    model = Model("body")
    model.add(Input("u"), ModalBody("body", table=table),
              Spring("s1", a="body.p1", b="u", k=1.0), Actuator("act", a="body.p2"))
    with pytest.raises(ModelError, match="rigid mode 'bounce'.*'p2' is only pushed"):
        model.validate()


# -- (c) every improper output is named ---------------------------------------------------------
def _improper():
    model = Model("improper")
    model.add(Input("u"), Mass("m1", m=1.0), Spring("k1", a="m1", b="u", k=1.0),
              Dashpot("d1", a="m1", b="u", c=1.0),
              Displacement("x", at="m1"), Velocity("v_u", at="u"),
              Force("f_d1", elements=["d1"], on="u"), Displacement("x_u", at="u"))
    return model


def test_every_improper_output_is_named():
    module = build(_improper())
    for call in (module.to_ss, module.abcd):
        with pytest.raises(ValueError) as err:
            call()
        msg = str(err.value)
        assert "2 output(s) ['v_u', 'f_d1']" in msg, msg
        assert "'v_u' depends on derivative 1 of input 'u'" in msg
        assert "'f_d1' depends on derivative 1 of input 'u'" in msg
        assert "outputs=['x', 'x_u']" in msg
    assert module.to_ss(outputs=["x", "x_u"]).noutputs == 2
    with pytest.raises(ValueError, match=r"1 output\(s\) \['f_d1'\].*outputs=\['x'\]"):
        module.to_ss(outputs=["x", "f_d1"])
    with pytest.raises(ModelError, match=r"2 output\(s\) \['v_u', 'f_d1'\]"):
        state_space(_improper().derive())


# -- (d) terminals are places, never a relative or modal coordinate ----------------------------
def _all_components():
    table = ModalTable(names=("bounce", "bend"), frequencies=[0.0, 10.0], damping=[0.0, 0.02],
                       modal_masses=[1.0, 1.0], points=("p1", "p2"),
                       shapes=[[1.0, 0.5], [1.0, -0.5]])
    from symrail.components import CoilSpring
    return [Input("u"), Mass("m1", m=1.0), Node("n1"),
            Spring("k1", a="m1", b="u", k=1.0), Spring("k2", a="n1", b="u", k=1.0),
            Dashpot("c1", a="m1", b="n1", c=1.0), KelvinVoigt("kv", a="m1", b="u", k=1.0, c=1.0),
            HydraulicDamper("hd1", a="m1", b="u", c=1.0, kb=1.0),
            HydraulicDamper("hd2", a="m1", b="u", c=1.0, kb=1.0, bushings=2),
            CoilSpring("cs", a="m1", b="u", ks=1.0, cs=1.0, ms=1.0),
            ModalBody("body", table=table), Spring("s1", a="body.p1", b="u", k=1.0),
            Spring("s2", a="body.p2", b="u", k=1.0),
            RigidBeam("beam", m=1.0, J=1.0, points_x={"f": 1.0, "r": -1.0}),
            Spring("s3", a="beam.f", b="u", k=1.0), Spring("s4", a="beam.r", b="u", k=1.0),
            Actuator("act", a="m1")]


def test_terminals_are_exactly_the_places():
    model = Model("all")
    model.add(*_all_components())
    model.validate()
    valid = set(model.terminal_names())
    assert valid == {"ground", "u", "m1", "n1", "hd1.node", "hd2.node_a", "hd2.node_b",
                     "cs.surge", "body.p1", "body.p2", "beam.f", "beam.r"}
    # every other name a component suggests: its coordinates, its name, its parameters
    candidates = set()
    for c in model.components:
        candidates.add(c.name)
        candidates |= {f"{c.name}.{d}" for d in (*c.dofs(), "z", "a", "b", "f", "x")}
    for name in sorted(candidates - valid):
        for role in ("a", "b"):
            bad = Model("all")
            bad.add(*_all_components(), Spring("probe", **{role: name,
                                                          ("b" if role == "a" else "a"): "m1"},
                                               k=1.0))
            with pytest.raises(ModelError) as err:
                bad.validate()
            msg = str(err.value)
            assert f"{role}={name!r}" in msg and "terminal" in msg, msg
        out = Model("all")
        out.add(*_all_components(), Displacement("probe", at=name))
        with pytest.raises(ModelError, match="probe"):
            out.validate()


def test_stroke_refused_with_the_valid_terminals_and_node_b_is_a_point():
    model = Model("stroke")
    model.add(Input("u"), Mass("m1", m=1.0),
              HydraulicDamper("hd", a="m1", b="u", c=1.0, kb=1.0, bushings=2),
              Spring("k", a="hd.stroke", b="ground", k=1.0))
    with pytest.raises(ModelError) as err:
        model.validate()
    msg = str(err.value)
    for part in ("a='hd.stroke'", "not a point", "'hd.node_a', 'hd.node_b'", "'ground'"):
        assert part in msg, msg
    # node_b = node_a - stroke: a spring there equals one at the hand-built second node [hd2]
    P = dict(c=2e4, kb=3e6, m=200.0, k=5e5, kg=1e6)
    hd = Model("hd_nb")
    hd.add(Input("u"), Mass("m1", m=P["m"]),
           HydraulicDamper("hd", a="m1", b="u", c=P["c"], kb=P["kb"], bushings=2),
           Spring("k", a="m1", b="u", k=P["k"]), Spring("kg", a="hd.node_b", b="ground",
                                                       k=P["kg"]),
           Displacement("x", at="m1"), Displacement("xb", at="hd.node_b"))
    hand = Model("hand_nb")
    hand.add(Input("u"), Mass("m1", m=P["m"]), Node("na"), Node("nb"),
             Spring("b1", a="m1", b="na", k=P["kb"]), Dashpot("d", a="na", b="nb", c=P["c"]),
             Spring("b2", a="nb", b="u", k=P["kb"]), Spring("k", a="m1", b="u", k=P["k"]),
             Spring("kg", a="nb", b="ground", k=P["kg"]),
             Displacement("x", at="m1"), Displacement("xb", at="nb"))
    f = np.array([0.0, 0.7, 3.0, 15.0])
    _close(build(hd).frf(f, method="direct"), build(hand).frf(f, method="direct"), 1e-11)
    _close(build(hd).frf(f), build(hand).frf(f), 1e-9)
