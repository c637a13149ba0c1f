"""Tests of symrail.derive: M, C, K of the second-order form.

Independent references
- [Lagrange] sympy.physics.mechanics.LagrangesMethod applied to a Lagrangian and a
  Rayleigh dissipation function written by hand in this file (dynamicsymbols), damping
  forces -dD/dq' passed through forcelist; M is its mass matrix, C, K, Cu, Ku, Mu the
  (negated) linear coefficients of its forcing vector.
- [energy] a Lagrangian system with positive parameters has symmetric M, C, K and
  positive semi-definite M, K (T, V >= 0 quadratic forms); checked by numeric
  eigenvalues at seeded random parameter sets.
- [Hessian] M, C, K are the Hessians of T, D, V in the velocities / displacements
  (the energies re-differentiated here with sympy.hessian).
"""

import numpy as np
import pytest
import sympy as sp
from sympy.physics.mechanics import LagrangesMethod, Point, ReferenceFrame, dynamicsymbols

from conftest import scaled_parameters
from symrail.components import Dashpot, HydraulicDamper, Input, KelvinVoigt, Mass, Spring
from symrail.model import Model
from symrail.outputs import Displacement, Force
from symrail.params import Parameter


def _numeric_mck(system):
    """values -> (M, C, K) arrays by sympy.lambdify of the symbolic matrices."""
    syms = list(system.values())
    f = sp.lambdify(syms, [system.M, system.C, system.K], "numpy")

    def evaluate(values):
        mats = f(*system.values(**values).values())
        return {k: np.array(m, dtype=float) for k, m in zip("MCK", mats)}
    return evaluate


@pytest.mark.parametrize("which", ["paper", "suspension"])
def test_matrices_symmetric_and_semidefinite(which, paper_system, suspension_system, rng):
    system = paper_system if which == "paper" else suspension_system
    n = len(system.dofs)
    for key in ("M", "C", "K"):
        mat = getattr(system, key)
        assert mat.shape == (n, n)
        # [energy] symmetric, symbolically
        assert (mat - mat.T).applyfunc(sp.expand) == sp.zeros(n, n), key
    defaults = {k: p.default for k, p in system.parameters.items()}
    evaluate = _numeric_mck(system)
    for _ in range(4):
        mats = evaluate(scaled_parameters(defaults, rng))
        for key in ("M", "C", "K"):
            A = mats[key]
            np.testing.assert_array_equal(A, A.T)
            lam = np.linalg.eigvalsh(A)
            # [energy] positive semi-definite (round-off allowed relative to the largest)
            assert lam.min() >= -1e-12 * np.abs(lam).max(), (key, lam.min())
        # the paper's models: K is positive definite (every dof is held by a spring)
        assert np.linalg.eigvalsh(mats["K"]).min() > 0
    # massless dofs: the damper nodes (one per damper, bushings=1)
    assert system.massless == tuple(d for d in system.dofs if d.startswith("damper_"))


# -- LagrangesMethod cross-check ------------------------------------------------------------
def _small_model():
    # parameter names differ from the mass names: a dof and a parameter may not share a symbol
    P = {name: Parameter(name, val) for name, val in
         (("M1", 100.0), ("M2", 50.0), ("k1", 1e4), ("k2", 2e4), ("k3", 5e3), ("c1", 30.0),
          ("c2", 20.0), ("cd", 300.0), ("kbd", 1e5))}
    P["m1"], P["m2"] = P["M1"], P["M2"]
    model = Model("three_dofs")
    model.add(Input("u"), Mass("m1", m=P["m1"]), Mass("m2", m=P["m2"]),
              KelvinVoigt("kv1", a="m1", b="u", k=P["k1"], c=P["c1"]),
              Spring("s2", a="m2", b="m1", k=P["k2"]),
              Dashpot("d2", a="m2", b="ground", c=P["c2"]),
              HydraulicDamper("hd", a="m2", b="u", c=P["cd"], kb=P["kbd"]),
              Spring("s3", a="hd.node", b="ground", k=P["k3"]),
              Displacement("y1", at="m1"), Force("f_hd", elements=["hd"], on="u"))
    return model


def test_matrices_match_lagranges_method():
    system = _small_model().derive()
    assert system.dofs == ("m1", "m2", "hd.node") and system.inputs == ("u",)
    m1, m2, k1, k2, k3, c1, c2, cd, kbd = sp.symbols("M1 M2 k1 k2 k3 c1 c2 cd kbd",
                                                     positive=True)
    q1, q2, qn, u = dynamicsymbols("q1 q2 qn u")
    q1d, q2d, qnd, ud = (x.diff() for x in (q1, q2, qn, u))
    # [Lagrange] energies of the same mechanism, written by hand
    T = (m1 * q1d ** 2 + m2 * q2d ** 2) / 2
    V = (k1 * (q1 - u) ** 2 + k2 * (q2 - q1) ** 2 + kbd * (q2 - qn) ** 2 + k3 * qn ** 2) / 2
    D = (c1 * (q1d - ud) ** 2 + c2 * q2d ** 2 + cd * (qnd - ud) ** 2) / 2
    N = ReferenceFrame("N")
    points = []
    for name, q in (("P1", q1), ("P2", q2), ("Pn", qn)):
        P = Point(name)
        P.set_vel(N, q.diff() * N.z)
        points.append(P)
    forces = [(P, -D.diff(q.diff()) * N.z) for P, q in zip(points, (q1, q2, qn))]
    lm = LagrangesMethod(T - V, [q1, q2, qn], forcelist=forces, frame=N)
    lm.form_lagranges_equations()
    Mref = lm.mass_matrix
    forcing = lm.forcing
    qs, qds = [q1, q2, qn], [q1d, q2d, qnd]
    Cref = -forcing.jacobian(qds)
    Kref = -forcing.jacobian(qs)
    udd = ud.diff()
    Curef, Kuref, Muref = (-forcing.jacobian([x]) for x in (ud, u, udd))
    # everything in the forcing vector is linear in (q, q', u, u', u'')
    rest = (forcing + Cref * sp.Matrix(qds) + Kref * sp.Matrix(qs) + Kuref * u + Curef * ud
            + Muref * udd)
    assert rest.applyfunc(sp.expand) == sp.zeros(3, 1)
    for mine, ref in ((system.M, Mref), (system.C, Cref), (system.K, Kref),
                      (system.Mu, Muref), (system.Cu, Curef), (system.Ku, Kuref)):
        assert (sp.Matrix(mine) - ref).applyfunc(sp.simplify) == sp.zeros(*ref.shape), (mine, ref)
    # the damper node is massless: zero row in M, one damped massless dof
    assert system.massless == ("hd.node",)


# -- energies --------------------------------------------------------------------------------
def test_energies_rederived_give_matrices(suspension_system):
    system = suspension_system
    T, V, D = system.energies()
    x = [*system.q, *system.u]
    xd = [sp.Symbol(f"{s.name}_dot", real=True) for s in x]
    assert T.free_symbols & set(x) == set() and V.free_symbols & set(xd) == set()
    n = len(system.dofs)
    # [Hessian] of the energies over x = [q; u]
    for energy, coords, (Mq, Mu, Muu) in (
            (T, xd, (system.M, system.Mu, system.Muu)),
            (D, xd, (system.C, system.Cu, system.Cuu)),
            (V, x, (system.K, system.Ku, system.Kuu))):
        H = sp.hessian(energy, coords)
        assert (H[:n, :n] - Mq).applyfunc(sp.expand) == sp.zeros(n, n)
        assert (H[:n, n:] - Mu).applyfunc(sp.expand) == sp.zeros(*Mu.shape)
        assert (H[n:, n:] - Muu).applyfunc(sp.expand) == sp.zeros(*Muu.shape)
    # the energies are quadratic forms: T = x'^T M x' / 2 [energy]
    Xd = sp.Matrix(xd)
    Mfull = sp.hessian(T, xd)
    assert sp.expand(T - (Xd.T * Mfull * Xd)[0] / 2) == 0


def _polarized(energy, coords, subs):
    """[energy] the matrix H of a quadratic form E = x^T H x / 2, by polarization:
    H_ij = E(e_i + e_j) - E(e_i) - E(e_j) (i != j), H_ii = 2 E(e_i)."""
    f = sp.lambdify(coords, energy.xreplace(subs), "numpy")
    n = len(coords)
    eye = np.eye(n)
    Ei = np.array([f(*row) for row in eye], dtype=float)
    H = np.diag(2 * Ei)
    for i in range(n):
        for j in range(i + 1, n):
            H[i, j] = H[j, i] = f(*(eye[i] + eye[j])) - Ei[i] - Ei[j]
    return H


def test_energies_of_the_paper_vehicle(paper_system, rng):
    # shape values are floats, so the energies and the assembled matrices agree to
    # round-off (sums of the same products in another order): compare numerically
    system = paper_system
    T, V, D = system.energies()
    x = [*system.q, *system.u]
    xd = [sp.Symbol(f"{s.name}_dot", real=True) for s in x]
    n = len(system.dofs)
    defaults = {k: p.default for k, p in system.parameters.items()}
    subs = system.values(**scaled_parameters(defaults, rng))
    lam = {k: sp.lambdify(list(subs), getattr(system, k), "numpy") for k in
           ("M", "Mu", "C", "Cu", "K", "Ku")}
    num = {k: np.array(f(*subs.values()), dtype=float) for k, f in lam.items()}
    for energy, coords, (a, b) in ((T, xd, ("M", "Mu")), (D, xd, ("C", "Cu")),
                                   (V, x, ("K", "Ku"))):
        H = _polarized(energy, coords, subs)
        ref = np.hstack([num[a], num[b]])
        np.testing.assert_allclose(H[:n, :], ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_equations_latex_and_repr(suspension_system):
    model = Model("one_mass")
    model.add(Input("u"), Mass("m1", m=Parameter("m", 2.0)),
              KelvinVoigt("kv", a="m1", b="u", k=Parameter("k", 3.0), c=Parameter("c", 4.0)),
              Displacement("y", at="m1"))
    system = model.derive()
    eqs = system.equations()
    t = sp.Symbol("t", real=True)
    m, k, c = sp.symbols("m k c", positive=True)
    z, u = sp.Function("m1")(t), sp.Function("u")(t)
    # Newton, by hand: m z'' = -k (z - u) - c (z' - u')
    ref = m * z.diff(t, 2) + k * (z - u) + c * (z.diff(t) - u.diff(t))
    assert eqs.shape == (1, 1)
    assert sp.expand(eqs[0] - ref) == 0
    text = system.latex()
    assert text.startswith("\\begin{aligned}") and text.endswith("\\end{aligned}")
    # the same Newton equation, dofs on the left and the input forcing on the right
    assert text == ("\\begin{aligned}c \\dot{z}_{\\mathrm{m1}} + k z_{\\mathrm{m1}} + m "
                    "\\ddot{z}_{\\mathrm{m1}} &= c \\dot{u}_{\\mathrm{u}} + k u_{\\mathrm{u}}"
                    "\\end{aligned}")
    rep = system._repr_latex_()
    assert isinstance(rep, str) and rep.startswith("$$") and rep.endswith("$$")
    # the suspension: one equation (one LaTeX row) per dof
    assert suspension_system.equations().shape == (len(suspension_system.dofs), 1)
    assert suspension_system.latex().count("&= ") == len(suspension_system.dofs)


def test_values_checks(suspension_system):
    vals = suspension_system.values(c=1.0)
    assert vals[sp.Symbol("c", positive=True)] == 1.0
    assert vals[sp.Symbol("kb", positive=True)] == 9.5e6      # [paper] Table 1
    with pytest.raises(ValueError, match="unknown parameter.*'bogus'"):
        suspension_system.values(bogus=1.0)
    with pytest.raises(ValueError, match="c.*-2"):
        suspension_system.values(c=-2.0)


def test_outputs_of_small_model():
    system = _small_model().derive()
    k, cd, kbd = sp.symbols("k1 cd kbd", positive=True)
    # y1 = q1 (x = [q1, q2, qn, u])
    assert list(system.Y[0].row(0)) == [1, 0, 0, 0]
    # [conventions] force on u from the damper's dashpot (node -> u): c (qn' - u')
    assert list(system.Y[1].row(1)) == [0, 0, cd, -cd]
    assert list(system.Y[0].row(1)) == [0, 0, 0, 0]
    assert system.Y[2] == sp.zeros(2, 4)


def test_rigid_modal_body_equals_point_mass():
    # second formulation: a ModalBody with one rigid bounce mode (phi = 1, modal mass m)
    # is a point mass m; same elements, same matrices
    from symrail.components import ModalBody
    from symrail.modaltable import ModalTable
    P = {n: Parameter(n, v) for n, v in (("k", 1e4), ("c", 30.0))}
    table = ModalTable(("bounce",), [0.0], [0.0], [250.0], ("p",), [[1.0]])
    systems = []
    for body, terminal in ((Mass("body", m=250.0), "body"),
                           (ModalBody("body", table=table), "body.p")):
        model = Model("rigid")
        model.add(Input("u"), body, KelvinVoigt("kv", a=terminal, b="u", k=P["k"], c=P["c"]),
                  Displacement("y", at=terminal))
        systems.append(model.derive())
    point, modal = systems
    m_modal = sp.Symbol("m_body_bounce", positive=True)
    m_point = sp.Symbol("m_body", positive=True)
    for key in ("M", "C", "K", "Mu", "Cu", "Ku"):
        assert getattr(modal, key).subs(m_modal, m_point) == getattr(point, key), key
    for y_modal, y_point in zip(modal.Y, point.Y):
        assert y_modal == y_point


def test_cancellation_round_off_is_dropped_but_small_terms_are_kept():
    # an antisymmetric mode at two symmetric points: its coupling to bounce is
    # 0.3 k - 0.3 k = 0 exactly in theory, a round-off residue in floats; a point whose
    # shape is 5e-14 is small but real, and its output row must keep it (closed forms)
    from symrail.components import Input, ModalBody, Spring
    from symrail.modaltable import ModalTable
    from symrail.model import Model
    from symrail.outputs import Displacement
    from symrail.params import Parameter
    k = Parameter("k", 1e3, "N/m")
    table = ModalTable(("bounce", "twist"), [0.0, 5.0], [0.0, 0.0], [100.0, 10.0],
                       ("left", "right", "tiny"), [[1.0, 0.1 + 0.2], [1.0, -0.3], [1.0, 5e-14]])
    model = Model("cancel")
    model.add(ModalBody("b", table=table), Input("u"),
              Spring("kl", a="b.left", b="u", k=k), Spring("kr", a="b.right", b="u", k=k),
              Displacement("x_tiny", at="b.tiny"))
    system = model.derive()
    assert system.K[0, 1] == 0 and system.K[1, 0] == 0          # (0.1 + 0.2) - 0.3 cancelled
    assert float(system.Y[0][0, 1]) == 5e-14                    # kept: not a cancellation


def test_a_stiff_output_does_not_hide_another_outputs_input_derivative():
    # a_m1 of a mass with a dashpot to the input needs u' (closed form: (c/m) s u); a second,
    # 1e12 N/m force output in the same model must not mask it (review finding)
    from symrail.codegen import build
    from symrail.components import Dashpot, Input, Mass, Spring
    from symrail.model import Model
    from symrail.outputs import Acceleration, Force
    model = Model("mixed")
    model.add(Input("u"), Mass("m1", m=1000.0), Spring("k1", a="m1", b="u", k=1e4),
              Dashpot("d1", a="m1", b="u", c=100.0), Mass("m2", m=1.0),
              Spring("k2", a="m2", b="u", k=1e12), Acceleration("a_m1", at="m1"),
              Force("f2", elements=["k2"], on="m2"))
    module = build(model)
    with pytest.raises(ValueError, match="'a_m1' depends on derivative 1"):
        module.to_ss()
