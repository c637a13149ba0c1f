"""State spaces where the mass matrix of the dofs that carry inertia is rank-deficient
(issue 13, section 5), and the precision of abcd / to_ss (issue 13, section 4).

Independent references
- [direct] the second-order equations assembled HERE from each network's description (a
  spring k, dashpot c or inerter b between terminals adds k g g^T, c g g^T or b g g^T with
  g = e_a - e_b) and solved at every frequency with numpy: (K + s C + s^2 M) X = -(Ku + s Cu).
- [rank] the number of states from that M and C alone: 2 rank(M) plus the rank of the
  damping on the null space of M (scipy.linalg.null_space N, rank of N^T C N).
- [pencil] the finite eigenvalues of that second-order pencil (tests/test_topology.py).
- [closed] the series chain kb1 - inerter b - kb2: dynamic stiffness
  1 / (1/kb1 + 1/(b s^2) + 1/kb2).
- [mp] the paper vehicle's matrices derived symbolically (symrail.derive) with the parameters
  substituted exactly and solved with mpmath at 60 digits; and the double-precision state
  matrices that abcd returns evaluated with mpmath at 60 digits (what the matrices themselves
  hold, without the rounding of a solve in double).
Random networks are drawn by hypothesis with ``derandomize=True`` (the same examples every
run).
"""

import warnings

import control
import mpmath as mp
import numpy as np
import pytest
import scipy.linalg
import sympy as sp
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from conftest import _built
from symrail.codegen import build
from symrail.components import (Dashpot, Inerter, Input, KelvinVoigt, Mass, Node, Spring)
from symrail.model import Model
from symrail.outputs import Displacement
from symrail.params import Parameter
from symrail.statespace import state_space
from test_topology import assert_same_set, pencil_eigenvalues

_NO_SHRINK = (Phase.explicit, Phase.reuse, Phase.generate)


def _response(A, B, C, D, f):
    """``C (j w I - A)^-1 B + D`` at each frequency (numpy), (outputs, inputs, f)."""
    n = A.shape[0]
    return np.stack([C @ np.linalg.solve(2j * np.pi * fk * np.eye(n) - A, B) + D for fk in f],
                    axis=-1)


def _rel(H, ref):
    """Largest error relative to each entry's peak over f (1e-6 of all entries' peak for an
    entry that is zero)."""
    scale = np.maximum(np.abs(ref).max(axis=-1, keepdims=True), 1e-6 * np.abs(ref).max())
    return float(np.max(np.abs(H - ref) / scale))


# -- (a) random networks with inerters --------------------------------------------------------
@st.composite
def networks(draw, max_nodes=4, max_extra=4, max_masses=2, max_inerters=3):
    """A connected network of 0-2 masses and 1-4 massless nodes: a spanning tree of springs,
    dashpots or both grown from the input ``u`` (every dof held), then 1-3 inerters between
    dofs or a dof and ground (never the input: that would put its acceleration into the
    equations), then extra springs / dashpots anywhere."""
    masses = [f"m{i}" for i in range(draw(st.integers(0, max_masses)))]
    nodes = [f"n{i}" for i in range(draw(st.integers(1, max_nodes)))]
    order = draw(st.permutations(masses + nodes))
    kinds = st.sampled_from(["k", "c", "kc"])
    elements, placed = [], ["u"]
    for name in order:
        elements.append((draw(kinds), name, draw(st.sampled_from(placed))))
        placed.append(name)
    dofs = masses + nodes
    for _ in range(draw(st.integers(1, max_inerters))):
        a, b = draw(st.lists(st.sampled_from(dofs + ["ground"]), min_size=2, max_size=2,
                             unique=True))
        elements.append(("b", a, b))
    placed.append("ground")
    for _ in range(draw(st.integers(0, max_extra))):
        a, b = draw(st.lists(st.sampled_from(placed), min_size=2, max_size=2, unique=True))
        if {a, b} != {"ground", "u"}:
            elements.append((draw(kinds), a, b))
    exps = st.integers(0, 20)
    values = [10 ** (3 + draw(exps) / 10) if kind != "b" else 10 ** (0.5 + draw(exps) / 10)
              for kind, _, _ in elements]
    cvals = [10 ** (2 + draw(exps) / 10) for _ in elements]
    mvals = [10 ** (1 + draw(exps) / 10) for _ in masses]
    return masses, nodes, [e + (v, c) for e, v, c in zip(elements, values, cvals)], mvals


def _network_model(masses, nodes, elements, mvals):
    model = Model("inet")
    model.add(Input("u"), *[Mass(n, m=v) for n, v in zip(masses, mvals)],
              *[Node(n) for n in nodes])
    for i, (kind, a, b, v, c) in enumerate(elements):
        if kind == "b":
            model.add(Inerter(f"e{i}", a=a, b=b, inertance=v))
        else:
            cls = {"k": Spring, "c": Dashpot, "kc": KelvinVoigt}[kind]
            kw = {"k": {"k": v}, "c": {"c": c}, "kc": {"k": v, "c": c}}[kind]
            model.add(cls(f"e{i}", a=a, b=b, **kw))
    model.add(*[Displacement(f"x_{n}", at=n) for n in masses + nodes])
    return model


def _network_reference(masses, nodes, elements, mvals, f):
    """[direct] every dof's displacement per unit input, and (M, C, K), assembled here."""
    dofs = masses + nodes
    idx = {n: i for i, n in enumerate(dofs)}
    idx["u"] = len(dofs)
    N = len(dofs) + 1
    mats = {key: np.zeros((N, N)) for key in "MCK"}
    for kind, a, b, v, c in elements:
        g = np.zeros(N)
        for t, sign in ((a, 1.0), (b, -1.0)):
            if t != "ground":
                g[idx[t]] += sign
        if kind == "b":
            mats["M"] += v * np.outer(g, g)
        if "k" in kind:
            mats["K"] += v * np.outer(g, g)
        if "c" in kind:
            mats["C"] += c * np.outer(g, g)
    n = len(dofs)
    mats["M"][:len(masses), :len(masses)] += np.diag(mvals)
    M, C, K = (mats[key][:n, :n] for key in "MCK")
    Cu, Ku = mats["C"][:n, n:], mats["K"][:n, n:]
    assert not np.any(mats["M"][:n, n:])                  # no inerter on the input
    X = np.stack([np.linalg.solve(K + sv * C + sv ** 2 * M, -(Ku + sv * Cu))[:, 0]
                  for sv in 2j * np.pi * f], axis=-1)
    return X[:, None, :], (M, C, K)


def _expected_states(M, C):
    """[rank] 2 rank(M) + rank(N^T C N), N the null space of M."""
    scale = max(np.abs(M).max(), 1.0)
    r = np.linalg.matrix_rank(M, tol=1e-9 * scale)
    N = scipy.linalg.null_space(M, rcond=1e-9)
    CN = N.T @ C @ N
    rc = np.linalg.matrix_rank(CN, tol=1e-9 * max(np.abs(C).max(), 1.0)) if N.size else 0
    return 2 * r + rc, r


F = np.array([0.05, 0.5, 2.0, 9.0, 40.0])


@settings(max_examples=30, derandomize=True, deadline=None, phases=_NO_SHRINK,
          suppress_health_check=[HealthCheck.too_slow])
@given(networks())
def test_random_inerter_networks_match_the_direct_solve(net):
    masses, nodes, elements, mvals = net
    module = build(_network_model(*net))
    ref, (M, C, K) = _network_reference(*net, F)
    states, rank_m = _expected_states(M, C)
    assert len(module.STATES) == states
    # every inertial coordinate has a position and a velocity state, named after it
    pos = module.STATES[:rank_m]
    assert module.STATES[rank_m:2 * rank_m] == tuple(f"{x}_dot" for x in pos)
    A, B, Cs, Ds = module.abcd()
    assert_same_set(np.linalg.eigvals(A), pencil_eigenvalues(M, C, K), rtol=1e-6)
    assert _rel(_response(A, B, Cs, Ds, F), ref) < 1e-9
    assert _rel(module.frf(F, method="direct"), ref) < 1e-9
    assert _rel(module.frf(F), ref) < 1e-9
    sys_ = module.to_ss()
    assert list(sys_.state_labels) == list(module.STATES)
    assert _rel(control.frequency_response(sys_, 2 * np.pi * F).frdata, ref) < 1e-8


@settings(max_examples=8, derandomize=True, deadline=None, phases=_NO_SHRINK,
          suppress_health_check=[HealthCheck.too_slow])
@given(networks(max_nodes=2, max_extra=2, max_masses=1, max_inerters=2))
def test_random_inerter_networks_symbolic_twin_agrees(net):
    # (small networks: the symbolic inverse of a dense inertial block grows fast)
    model = _network_model(*net)
    system = model.derive()
    ss = state_space(system)
    module = build(model)
    assert ss.states == module.STATES
    values = system.values()
    num = [np.array(mat.subs(values), dtype=float) for mat in (ss.A, ss.B, ss.C, ss.D)]
    ref, _ = _network_reference(*net, F)
    assert _rel(_response(*num, F), ref) < 1e-9


def test_chain_states_are_named_after_the_relative_coordinate():
    # [closed] kb1 - b - kb2 between a body and the input; a three-node inerter chain
    model = Model("chain")
    P = dict(m=100.0, kb1=1e5, b1=10.0, b2=4.0, kb2=2e5, ks=1e4)
    model.add(Input("u"), Mass("body", m=P["m"]), Node("n1"), Node("n2"), Node("n3"),
              Spring("kb1", a="body", b="n1", k=P["kb1"]),
              Inerter("b1", a="n1", b="n2", inertance=P["b1"]),
              Inerter("b2", a="n2", b="n3", inertance=P["b2"]),
              Spring("kb2", a="n3", b="u", k=P["kb2"]), Spring("ks", a="body", b="u", k=P["ks"]),
              Displacement("y", at="body"))
    module = build(model)
    assert module.STATES == ("body", "(n1-n3)", "(n2-n3)", "body_dot", "(n1-n3)_dot",
                             "(n2-n3)_dot")
    f = np.array([0.3, 1.3, 4.0, 20.0])
    sv = 2j * np.pi * f
    Z = 1 / (1 / P["kb1"] + 1 / (P["b1"] * sv ** 2) + 1 / (P["b2"] * sv ** 2) + 1 / P["kb2"])
    ref = ((Z + P["ks"]) / (P["m"] * sv ** 2 + Z + P["ks"]))[None, None, :]
    assert _rel(_response(*module.abcd(), f), ref) < 1e-9
    assert state_space(model.derive()).states == module.STATES


def test_reference_models_keep_their_coordinates():
    # the paper's models have no inertia on a relative coordinate: y = q, states unchanged
    for name in ("paper_vehicle", "bogie_vehicle", "airspring_vehicle", "damper"):
        module = _built(name)
        assert module._TQ.size == 0, name
        assert not any("(" in x for x in module.STATES), name
        nr = len(module._R)
        assert module.STATES[:nr] == tuple(module.DOFS[i] for i in module._R)
        assert module.STATES[nr:2 * nr] == tuple(f"{module.DOFS[i]}_dot" for i in module._R)


def test_inertia_parameters_that_may_be_zero():
    # the null space of M is structural while masses and inertances are > 0.  An inertance
    # may not be a Parameter that allows 0; a Mass may: at m = 0 its dof's inertia vanishes
    # and the structural split no longer holds, so abcd refuses it by name (frf's direct
    # solve still gives the response [closed]: body massless, the springs in series)
    with pytest.raises(ValueError, match="allows 0"):
        Inerter("b", a="n1", b="n2", inertance=Parameter("b", 1.0, nonnegative=True))
    model = Model("zero_mass")
    model.add(Input("u"), Mass("body", m=Parameter("m", 1.0, nonnegative=True)),
              Spring("k1", a="body", b="u", k=2.0), Spring("k2", a="body", b="ground", k=3.0),
              Dashpot("c1", a="body", b="u", c=0.5), Displacement("y", at="body"))
    module = build(model)
    with pytest.raises(ValueError, match=r"inertial coordinates \['body'\] is singular.*"
                                         r"mass or inertance of 0"):
        module.abcd(m=0.0)
    f = np.array([0.5, 2.0])
    sv = 2j * np.pi * f
    np.testing.assert_allclose(module.frf(f, method="direct", m=0.0)[0, 0],
                               (2.0 + 0.5 * sv) / (5.0 + 0.5 * sv), rtol=1e-12)


def test_inertia_at_extreme_values_is_refused_by_the_state_space_not_silently_wrong():
    # an inertance 1e-280 of a body's 1e20: the inertial block's condition is beyond double
    model = Model("extreme")
    model.add(Input("u"), Mass("body", m=Parameter("m", 100.0)), Node("n1"), Node("n2"),
              Spring("kb1", a="body", b="n1", k=1e5),
              Inerter("b", a="n1", b="n2", inertance=Parameter("b", 10.0)),
              Spring("kb2", a="n2", b="u", k=2e5), Spring("ks", a="body", b="u", k=1e4),
              Displacement("y", at="body"))
    module = build(model)
    with pytest.raises(ValueError, match="double precision"):
        module.abcd(b=1e-280, m=1e20)


# -- (b) the precision of abcd / to_ss on the paper vehicle -----------------------------------
@pytest.fixture(scope="module")
def paper():
    return _built("paper_vehicle")


@pytest.fixture(scope="module")
def exact(paper_system):
    """[mp] the paper vehicle's response at ``f`` for parameter overrides (60 digits)."""
    def response(f, **over):
        vals = {k: sp.Float(repr(v), 30) for k, v in paper_system.values(**over).items()}
        mp.mp.dps = 60

        def num(mat):
            mat = mat.xreplace(vals)
            return mp.matrix([[mp.mpf(str(sp.N(e, 60))) for e in mat.row(i)]
                              for i in range(mat.rows)])

        M, C, K, Cu, Ku = (num(getattr(paper_system, k)) for k in ("M", "C", "K", "Cu", "Ku"))
        Y = [num(y) for y in paper_system.Y]
        n, m = M.rows, Ku.cols
        out = np.empty((Y[0].rows, m, len(f)), complex)
        for j, fx in enumerate(f):
            s = 2j * mp.pi * mp.mpf(fx)
            Z, R = K + s * C + s * s * M, -(Ku + s * Cu)
            for col in range(m):
                x = mp.lu_solve(Z, R.column(col))
                full = mp.matrix([x[i] for i in range(n)] + [int(i == col) for i in range(m)])
                h = Y[0] * full + s * (Y[1] * full) + s * s * (Y[2] * full)
                out[:, col, j] = [complex(h[i]) for i in range(h.rows)]
        return out
    return response


def _mp_state_space(A, B, C, D, f):
    """[mp] ``C (sI - A)^-1 B + D`` of the double matrices, evaluated at 60 digits."""
    mp.mp.dps = 60
    Am, Bm, Cm = (mp.matrix(X.tolist()) for X in (A, B, C))
    out = np.empty((C.shape[0], B.shape[1], len(f)), complex)
    for j, fx in enumerate(f):
        Z = 2j * mp.pi * mp.mpf(fx) * mp.eye(A.shape[0]) - Am
        for i in range(B.shape[1]):
            h = Cm * mp.lu_solve(Z, Bm.column(i))
            out[:, i, j] = [complex(h[o]) + D[o, i] for o in range(C.shape[0])]
    return out


def _unit_error(paper, H, ref):
    """Largest error relative to the largest |ref| among the outputs of each unit."""
    errs = []
    for unit in set(paper.OUTPUT_UNITS.values()):
        rows = [i for i, o in enumerate(paper.OUTPUTS) if paper.OUTPUT_UNITS[o] == unit]
        errs.append(np.abs(H[rows] - ref[rows]).max() / np.abs(ref[rows]).max())
    return float(max(errs))


FP = np.array([0.5, 2.0, 8.0, 25.0])


def test_paper_state_space_is_silent_and_accurate_where_it_can_be(paper, exact):
    # defaults, a damper of 1e-30 or 1e20 N s/m (a pole at -kb/c far from the others: the
    # matrices hold it, only a plain solve in double does not): no warning, and the
    # matrices' response is the exact one to 1e-12 of each unit's largest
    for over in ({}, {"c": 1e-30}, {"c": 1e20}):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            A, B, C, D = paper.abcd(**over)
            paper.to_ss(**over)
        assert _unit_error(paper, _mp_state_space(A, B, C, D, FP), exact(FP, **over)) < 1e-12


def test_paper_stiff_bushing_warns_with_a_bound_then_refuses_naming_kb(paper, exact):
    for kb in (1e15, 1e17):
        with pytest.warns(UserWarning, match=r"state space's response is accurate only to "
                                             r"about .*'kb' = 1e\+1[57]") as record:
            A, B, C, D = paper.abcd(kb=kb)
        stated = float(str(record[0].message).split("about ")[1].split(" ")[0])
        err = _unit_error(paper, _mp_state_space(A, B, C, D, FP), exact(FP, kb=kb))
        assert 1e-9 < err <= stated, (kb, err, stated)
    for kb in (1e20, 1e25):
        for call in (paper.abcd, paper.to_ss):
            with pytest.raises(ValueError, match=r"state space cannot be computed in double "
                                                 r"precision.*'kb' = 1e\+(20|25)"):
                call(kb=kb)
    # what the refusal prevents: the matrices made anyway are that wrong [mp]
    with np.errstate(all="ignore"):
        mck = paper._mck_raw((), *paper._values({"kb": 1e20})[0])
        A, B, C, D = paper._ss_raw((), *paper._values({"kb": 1e20})[0], mck=mck)[:4]
    assert _unit_error(paper, _mp_state_space(A, B, C, D, FP), exact(FP, kb=1e20)) > 1e-2
    with pytest.raises(ValueError, match=r"batch index \(1,\).*'kb' = 1e\+20"):
        paper.abcd(kb=[9.5e6, 1e20])


def test_to_ss_checks_only_the_outputs_it_keeps(paper):
    # the strokes and the floor accelerations are judged in their own units; keeping a
    # subset checks that subset (both refuse kb 1e20: the bushing spoils every output)
    for outs in (["floor_front"], ["stroke_front", "stroke_rear"]):
        with pytest.raises(ValueError, match=r"'kb' = 1e\+20"):
            paper.to_ss(outputs=outs, kb=1e20)
        assert paper.to_ss(outputs=outs).noutputs == len(outs)
