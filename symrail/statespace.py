"""Reduce the second-order form to a proper first-order state space, symbolically.

From ``M q'' + C q' + K q = -(Cu u' + Ku u)`` the reduction works in coordinates ``y``
(``q = T y``, :func:`mass_coordinates`) where ``M`` is ``diag(M_rr, 0)``: the range of
``M`` and its structural null space (``T = I``, ``y = q``, unless inertia joins dofs that
have no mass of their own, e.g. an Inerter between two massless nodes, whose relative
coordinate ``(n1-n2)`` then carries the inertia).  The coordinates are split into

- ``r``: inertial coordinates: position and velocity states;
- ``d``: massless coordinates that get one first-order state each (their position);
- ``s``: massless coordinates condensed out exactly.

The damping among the massless dofs, ``C_mm``, decides how many first-order states
they need: its rank (the number of independent dashpot strokes among them).  Two
massless nodes joined only by a dashpot (bushing - dashpot - bushing) have damping
``c [[1, -1], [-1, 1]]`` of rank 1: one state, not two.  :func:`split_massless`
chooses, once per model and independently of the parameter values, ``d``: as many
massless dofs as that rank whose rows of ``C_mm`` are independent (``C_dd`` is then
invertible), and ``s``: the others.  With ``Lam = C_sd C_dd^-1``, the combinations
``rows_s - Lam rows_d`` of the massless equations carry no damping at all (``C`` is
positive semi-definite, so a null vector of ``C_mm`` is one of the whole ``C``): they
are static and give ``q_s = S [q_r; q_d] + Su u`` exactly (and ``q_s' = S [q_r'; q_d']
+ Su u'``); a massless dof with no damping (``C_sd = 0``) is the plain case
``q_s = -K_ss^-1 (K_sx q_x + Ku_s u)``.  A massless motion that stretches no spring
and no dashpot (nothing holds it) is refused.

Substituting ``q_s`` and eliminating ``q_d'`` gives ``w' = F w + G0 u + G1 u'`` with
``w = [q_r, q_r', q_d]``; the standard change of state variables
``z = w - G1 u`` removes the input derivative:
``z' = F z + (G0 + F G1) u``.  So a dashpot attached to a moving bogie gives
a proper system; velocity states and damper-node states are shifted by
``G1 u`` (zero when no damping is attached to an input).  A massless node is
never approximated by a small mass.

Outputs ``y = sum_k Y[k] x^(k)`` become ``C z + D u``; an output that needs an
input derivative (e.g. the force through a dashpot between ground and an
input) is not proper and is rejected.  For frequency responses the
displacement form ``y(s) = sum_p s^p (Cp[p] z(s) + Dp[p] u(s))`` is kept too
(acceleration outputs as ``s^2`` times a displacement response lose no digits
at low frequency).
"""

from __future__ import annotations

import hashlib
import itertools
from dataclasses import dataclass, replace

import numpy as np
import sympy as sp

from .model import ModelError

__all__ = ["SymbolicStateSpace", "state_space", "split_massless", "generic_values",
           "mass_coordinates", "MassCoordinates"]


@dataclass(frozen=True)
class SymbolicStateSpace:
    """``z' = A z + B u``, ``y = C z + D u``; and ``y(s) = sum_p s^p (Cp[p] z + Dp[p] u)``.

    Attributes
    ----------
    states, inputs, outputs : tuple of str
        Names; a position state is its dof's name, a velocity state ``<dof>_dot``, a damped
        massless node's state its dof's name.  A state is *shifted* by the inputs where
        damping joins its dof to an input: ``z = w - G1 u`` with ``w`` the physical
        displacements and velocities (e.g. a damper node on a moving input is stored as
        ``node - u``, the velocity of a mass with a dashpot c to an input as
        ``q' - (c/m) u``).  Outputs ``C z + D u`` are always physical.
    A, B, C, D : sympy.ImmutableMatrix
    Cp, Dp : tuple of 3 sympy.ImmutableMatrix
        Displacement-form output maps for derivative orders 0, 1, 2.
    G1 : sympy.ImmutableMatrix
        The state shift (n_states x n_inputs): physical ``w = z + G1 u``; zero rows for
        unshifted states.  Use it to set physical initial conditions, ``z0 = w0 - G1 u0``.
    """

    states: tuple
    inputs: tuple
    outputs: tuple
    A: sp.ImmutableMatrix
    B: sp.ImmutableMatrix
    C: sp.ImmutableMatrix
    D: sp.ImmutableMatrix
    Cp: tuple
    Dp: tuple
    G1: sp.ImmutableMatrix = None


_RANK_TOL = 1e-9
"""Relative singular-value threshold of the structural rank decisions of
:func:`split_massless` (made on matrices of order one: generic parameter values)."""


def generic_values(parameters) -> dict:
    """Symbol -> a generic value in [0.5, 1.5) for every parameter, fixed by its name.

    The massless split (:func:`split_massless`) is structural: it is decided once per
    model on the matrices at these values (a hash of each parameter's name, so the
    symbolic and the generated routes decide alike), not at the caller's values.
    """
    out = {}
    for name, p in parameters.items():
        h = int.from_bytes(hashlib.sha256(name.encode()).digest()[:8], "big")
        out[p.symbol] = sp.Float(0.5 + h / 2.0 ** 64)
    return out


def _full_rank(mat):
    """True when ``mat`` (entries of order one or less) has full rank (either side)."""
    if 0 in mat.shape:
        return True
    sv = np.linalg.svd(mat, compute_uv=False)
    return bool(sv[-1] > _RANK_TOL * max(1.0, sv[0]))


def split_massless(C, K, names, system="model"):
    """Which massless dofs get a first-order state and which are condensed.

    Parameters
    ----------
    C, K : array_like
        Damping and stiffness among the massless dofs (``n x n``), evaluated at generic
        parameter values (:func:`generic_values`).
    names : sequence of str
        The massless dofs' names (for messages).
    system : str
        Model name (for messages).

    Returns
    -------
    states, condensed : list of int
        Positions (into ``names``) of the dofs with a first-order state (as many as the
        rank of ``C``; their block of ``C`` is invertible) and of the condensed ones
        (the static combinations of the equations fix them: the block ``N^T K_ms``, with
        ``N`` the null space of ``C``, is invertible).  Undamped dofs are condensed
        first, then damped ones from the last; the earliest damped dofs keep states.

    Raises
    ------
    ModelError
        When a motion of massless dofs stretches no spring and no dashpot (nothing
        holds it), or no such choice exists.
    """
    C, K = np.asarray(C, dtype=float), np.asarray(K, dtype=float)
    n = len(names)
    if n == 0:
        return [], []
    C = C / max(np.abs(C).max(initial=0.0), 1e-300)
    K = K / max(np.abs(K).max(initial=0.0), 1e-300)
    _, sv, Vt = np.linalg.svd(C)
    rank = int(np.sum(sv > _RANK_TOL * max(sv[0], 1e-300))) if sv[0] > 0 else 0
    N = Vt[rank:].T                                     # null space of C (n x nb)
    nb = n - rank
    if nb == 0:
        return list(range(n)), []
    KN = K @ N
    _, kv, Wt = np.linalg.svd(N.T @ KN)
    if not kv[-1] > _RANK_TOL * max(1.0, kv[0]):
        motion = N @ Wt[-1]
        free = [names[i] for i in range(n) if abs(motion[i]) > 1e-6 * np.abs(motion).max()]
        raise ModelError(f"{system}: the massless dofs {free} can move together without "
                         f"stretching any spring or dashpot (nothing holds that motion), so "
                         f"they cannot be condensed (a massless node held by no stiffness and "
                         f"no damping); join them to a mass, an input or ground")
    undamped = [i for i in range(n) if C[i, i] <= _RANK_TOL]
    order = undamped + [i for i in reversed(range(n)) if i not in undamped]

    def valid(b):
        return _full_rank(N[b, :]) and _full_rank(N.T @ K[:, b])

    chosen = []
    for j in order:
        if valid(chosen + [j]):
            chosen.append(j)
        if len(chosen) == nb:
            break
    if len(chosen) < nb:                      # greedy missed: try every choice (small n)
        candidates = itertools.islice(itertools.combinations(order, nb), 100000)
        chosen = next((list(b) for b in candidates if valid(list(b))), None)
        if chosen is None:
            raise ModelError(f"{system}: no {nb} of the massless dofs {list(names)} can be "
                             f"condensed with the others kept as first-order states (the "
                             f"damping among them has rank {rank}); give one of them a mass "
                             f"or join it to a mass, an input or ground by a spring")
    condensed = sorted(chosen)
    return [i for i in range(n) if i not in condensed], condensed


@dataclass(frozen=True)
class MassCoordinates:
    """Coordinates ``y`` (``q = T y``) in which the mass matrix is ``diag(M_II, 0)``.

    Attributes
    ----------
    inertial, massless : tuple of int
        Dof indices ``I`` and ``J``: ``y_j = q_j`` for ``j`` in ``J`` (the massless
        coordinates) and ``y_i = q_i + sum_j G[i, j] q_j`` for ``i`` in ``I`` (a dof's own
        coordinate, or relative to massless dofs where inertia joins it to them).
    T : sympy.ImmutableMatrix or None
        ``q = T y`` (exact numbers), None when ``y = q``.  Its columns for ``I`` are unit
        vectors, so ``(T^T M T)_II = M_II``; its columns for ``J`` span the null space of
        ``M``.
    names : tuple of str
        Each coordinate's name: the dof's, or ``(n1-n2)`` for ``n1 - n2``.
    """

    inertial: tuple
    massless: tuple
    T: object
    names: tuple


def _term(coef, name):
    c = float(coef)
    sign = "-" if c < 0 else "+"
    return sign + (name if abs(c) == 1.0 else f"{abs(c):.12g}*{name}")


def _row_space(H, values, owner, system):
    """Exact rows spanning the row space of a local mass matrix ``H`` (sympy), decided at
    generic values; a ModelError when that space depends on the parameter values."""
    num = np.array(H.xreplace(values), dtype=float)
    n = num.shape[0]
    sv = np.linalg.svd(num, compute_uv=False)
    rank = int(np.sum(sv > _RANK_TOL * max(sv[0], 1e-300))) if sv[0] > 0 else 0
    if rank == n:
        return sp.eye(n)
    ref = sp.Matrix(H).rref(simplify=True)[0]
    rows = [ref.row(i) for i in range(ref.rows) if any(x != 0 for x in ref.row(i))]
    if len(rows) != rank or any(x.free_symbols for r in rows for x in r):
        raise ModelError(f"{system}: the inertia of {owner} acts along directions that depend "
                         f"on its parameter values (its local mass matrix has rank {rank} of "
                         f"{n} and a null space that moves with them), which a state space "
                         f"cannot follow; declare that inertia as Inerter or Mass elements "
                         f"between fixed points, whose directions the topology fixes")
    return sp.Matrix.vstack(*rows)


def mass_coordinates(blocks, n, names, parameters, system="model") -> MassCoordinates:
    """Split the dofs' mass matrix into its range and its (structural) null space.

    ``M = sum_e L_e^T H_e L_e`` over the components' local mass matrices ``H_e``, each
    positive semi-definite, so ``null(M)`` is the intersection of the ``null(R_e L_e)``,
    ``R_e`` rows spanning the row space of ``H_e``: a property of the topology (the maps
    ``L_e``) alone for every positive value of the masses and inertances (symrail's mass
    parameters are > 0; only damping ratios may be 0).  It is computed exactly (sympy
    ``rref`` on the stacked rows, their numbers exact), after removing the dofs that a row
    of one entry pins (a Mass, a body's modal mass).  Where the null space is spanned by
    dofs no mass touches, ``T`` is None (the coordinates are the dofs); an Inerter between
    two massless nodes gives the relative coordinate ``(n1-n2)`` an inertia and leaves
    ``n2`` massless.

    Parameters
    ----------
    blocks : sequence of (owner, H, maps)
        A component's name (for messages), its local mass matrix (sympy) and its local
        coordinates' maps ``{model coordinate index: coefficient}`` (indices >= ``n`` are
        inputs and are left out: an inertia on an input is refused before).
    n : int
        Number of dofs.
    names : sequence of str
        The dofs' names.
    parameters : dict
        The model's parameters (for :func:`generic_values`).
    system : str
        Model name (for messages).
    """
    from .derive import _number
    values = generic_values(parameters)
    rows = []
    for owner, H, maps in blocks:
        if all(x == 0 for x in H):
            continue
        R = _row_space(sp.Matrix(H), values, owner, system)
        for a in range(R.rows):
            row = {}
            for loc, coef in enumerate(R.row(a)):
                if coef == 0:
                    continue
                for g, c in maps[loc].items():
                    if g < n:
                        row[g] = row.get(g, 0) + coef * _number(c)
            row = {g: v for g, v in row.items() if v != 0}
            if row:
                rows.append(row)
    pinned, rest = set(), [dict(r) for r in rows]
    changed = True
    while changed:                      # a row of one entry pins its dof (null vector 0 there)
        changed = False
        for r in rest:
            live = {g: v for g, v in r.items() if g not in pinned}
            if len(live) == 1:
                pinned |= set(live)
                changed = True
        rest = [{g: v for g, v in r.items() if g not in pinned} for r in rest]
        rest = [r for r in rest if r]
    cols = sorted({g for r in rest for g in r})
    G = {}
    pivots = []
    if cols:
        ref, piv = sp.Matrix([[r.get(g, 0) for g in cols] for r in rest]).rref()
        pivots = [cols[k] for k in piv]
        for row, k in enumerate(piv):
            G[cols[k]] = {cols[j]: ref[row, j] for j in range(len(cols))
                          if j not in piv and ref[row, j] != 0}
    inertial = sorted(pinned | set(pivots))
    massless = [i for i in range(n) if i not in inertial]
    coupled = any(G.values())
    if not coupled:
        return MassCoordinates(tuple(inertial), tuple(massless), None, tuple(names))
    T = sp.eye(n)
    shown = list(names)
    for i, terms in G.items():
        for j, c in terms.items():
            T[i, j] = -c                  # q_i = y_i - sum_j G[i, j] y_j
        if terms:
            shown[i] = "(" + names[i] + "".join(_term(c, names[j]) for j, c in
                                                sorted(terms.items())) + ")"
    return MassCoordinates(tuple(inertial), tuple(massless), sp.ImmutableMatrix(T),
                           tuple(shown))


def system_mass_coordinates(system) -> MassCoordinates:
    """:func:`mass_coordinates` of a :class:`~symrail.derive.SecondOrderSystem` (from its
    components' local mass matrices; from ``M`` itself when it has none)."""
    n = len(system.dofs)
    if system._locals is not None:
        blocks = [(f"{type(loc.component).__name__} {loc.component.name!r}",
                   loc.matrices["M"], loc.maps) for loc in system._locals]
    else:
        blocks = [("the mass matrix", system.M, [{i: 1.0} for i in range(n)])]
    return mass_coordinates(blocks, n, system.dofs, system.parameters, system.name)


def _massless_split(system, massless):
    """``split_massless`` of a symbolic system's massless dofs (at generic values)."""
    values = generic_values(system.parameters)
    block = [[[float(mat[i, j].xreplace(values)) for j in massless]
              for i in massless] for mat in (system.C, system.K)]
    states, condensed = split_massless(*block, [system.dofs[i] for i in massless],
                                       system.name)
    return [massless[i] for i in states], [massless[i] for i in condensed]


def _inverse(mat, what, system):
    if mat.rows == 0:
        return mat
    if mat.is_diagonal():
        diag = [mat[i, i] for i in range(mat.rows)]
        if any(x == 0 for x in diag):
            raise ModelError(f"{system}: {what} is singular")
        return sp.diag(*[1 / x for x in diag])
    det = mat.det(method="berkowitz")
    if sp.simplify(det) == 0:
        raise ModelError(f"{system}: {what} is singular")
    return mat.inv(method="LU")


def _is_zero(expr):
    return expr == 0 or sp.expand(expr) == 0 or sp.cancel(sp.together(expr)) == 0


def state_space(system) -> SymbolicStateSpace:
    """The proper first-order state space of a :class:`~symrail.derive.SecondOrderSystem`.

    States are named after their dofs and may be shifted by the inputs (see
    :class:`SymbolicStateSpace`, attribute ``G1``).
    """
    M, C, K = sp.Matrix(system.M), sp.Matrix(system.C), sp.Matrix(system.K)
    Cu, Ku = sp.Matrix(system.Cu), sp.Matrix(system.Ku)
    n, m = len(system.dofs), len(system.inputs)
    if any(x != 0 for x in system.Mu):
        raise ModelError(f"{system.name}: a mass is coupled to an input (Mu != 0); inputs are "
                         f"massless prescribed-motion terminals")
    coords = system_mass_coordinates(system)
    if coords.T is not None:       # in y (q = T y): M = diag(M_II, 0), M_II unchanged
        T = sp.Matrix(coords.T)
        C, K = ((T.T * X * T).applyfunc(sp.expand) for X in (C, K))
        Cu, Ku = ((T.T * X).applyfunc(sp.expand) for X in (Cu, Ku))
        Y = tuple(sp.ImmutableMatrix((sp.Matrix(y[:, :n]) * T).applyfunc(sp.expand)
                                     .row_join(sp.Matrix(y[:, n:]))) for y in system.Y)
        system = replace(system, C=sp.ImmutableMatrix(C), K=sp.ImmutableMatrix(K),
                         Cu=sp.ImmutableMatrix(Cu), Ku=sp.ImmutableMatrix(Ku), Y=Y,
                         dofs=coords.names)
    massless = list(coords.massless)
    r = list(coords.inertial)
    dd, ss = _massless_split(system, massless)
    name = lambda idx: [system.dofs[i] for i in idx]  # noqa: E731
    x, allq, allu = r + dd, list(range(n)), list(range(m))
    # -- condense the massless dofs ss through the undamped combinations of their rows -----
    if ss:
        Kst, Kust = K.extract(ss, allq), Ku.extract(ss, allu)
        if dd and any(v != 0 for v in C.extract(ss, dd)):
            Lam = (C.extract(ss, dd) * _inverse(C.extract(dd, dd), f"the damping between "
                                                f"massless dofs {name(dd)}", system.name)
                   ).applyfunc(sp.cancel)
            rest = (C.extract(ss, allq) - Lam * C.extract(dd, allq)).row_join(
                Cu.extract(ss, allu) - Lam * Cu.extract(dd, allu))
            if any(sp.cancel(v) != 0 for v in rest):
                raise ModelError(f"{system.name}: the damping among the massless dofs "
                                 f"{name(dd + ss)} changes rank with the parameter values; "
                                 f"symrail needs its null space to be fixed by the topology "
                                 f"(declare the component's damping as dashpots between its "
                                 f"coordinates)")
            Kst = (Kst - Lam * K.extract(dd, allq)).applyfunc(sp.expand)
            Kust = (Kust - Lam * Ku.extract(dd, allu)).applyfunc(sp.expand)
        try:
            Kss_inv = _inverse(Kst.extract(list(range(len(ss))), ss),
                               f"the stiffness between massless, undamped dofs {name(ss)}"
                               if Kst == K.extract(ss, allq) else
                               f"the stiffness that fixes the condensed massless dofs "
                               f"{name(ss)}", system.name)
        except ModelError as err:
            raise ModelError(f"{err}: they cannot be condensed (a massless node held by no "
                             f"stiffness and no damping)") from None
        S = -Kss_inv * Kst.extract(list(range(len(ss))), x)
        Su = -Kss_inv * Kust
        if Kst != K.extract(ss, allq):          # combined rows: rational, keep them tidy
            S, Su = S.applyfunc(sp.cancel), Su.applyfunc(sp.cancel)
        Kx = K.extract(x, x) + K.extract(x, ss) * S
        Kux = Ku.extract(x, allu) + K.extract(x, ss) * Su
        Cx = C.extract(x, x) + C.extract(x, ss) * S
        Cux = Cu.extract(x, allu) + C.extract(x, ss) * Su
    else:
        S, Su = sp.zeros(0, len(x)), sp.zeros(0, m)
        Kx, Kux = K.extract(x, x), Ku.extract(x, allu)
        Cx, Cux = C.extract(x, x), Cu.extract(x, allu)
    nr, nd = len(r), len(dd)
    R, Dd = list(range(nr)), list(range(nr, nr + nd))
    # M_II is invertible: its null vectors would be null vectors of M with no part in J
    Mi = _inverse(M.extract(r, r), f"the mass matrix of the inertial coordinates {name(r)}",
                  system.name)
    X = _inverse(Cx.extract(Dd, Dd), f"the damping between massless dofs {name(dd)}",
                 system.name)
    Krr, Krd, Kdr, Kdd = (Kx.extract(a, b) for a in (R, Dd) for b in (R, Dd))
    Crr, Crd, Cdr, Cdd = (Cx.extract(a, b) for a in (R, Dd) for b in (R, Dd))
    Kur, Kud, Cur, Cud = Kux.extract(R, list(range(m))), Kux.extract(Dd, list(range(m))), \
        Cux.extract(R, list(range(m))), Cux.extract(Dd, list(range(m)))
    CX = Crd * X
    F = sp.zeros(2 * nr + nd, 2 * nr + nd)
    G0, G1 = sp.zeros(2 * nr + nd, m), sp.zeros(2 * nr + nd, m)
    F[:nr, nr:2 * nr] = sp.eye(nr)
    F[nr:2 * nr, :nr] = -Mi * (Krr - CX * Kdr)
    F[nr:2 * nr, nr:2 * nr] = -Mi * (Crr - CX * Cdr)
    F[nr:2 * nr, 2 * nr:] = -Mi * (Krd - CX * Kdd)
    G0[nr:2 * nr, :] = -Mi * (Kur - CX * Kud)
    G1[nr:2 * nr, :] = -Mi * (Cur - CX * Cud)
    F[2 * nr:, :nr] = -X * Kdr
    F[2 * nr:, nr:2 * nr] = -X * Cdr
    F[2 * nr:, 2 * nr:] = -X * Kdd
    G0[2 * nr:, :] = -X * Kud
    G1[2 * nr:, :] = -X * Cud
    F, G0, G1 = (mat.applyfunc(sp.expand) for mat in (F, G0, G1))
    A, B = F, (G0 + F * G1).applyfunc(sp.expand)
    states = ([system.dofs[i] for i in r] + [f"{system.dofs[i]}_dot" for i in r]
              + [system.dofs[i] for i in dd])
    kin = _Kinematics(system, r, dd, ss, S, Su, A, B, G1)
    Cz, Du = _outputs(system, kin)
    Cp, Dp = _displacement_form(system, kin)
    return SymbolicStateSpace(tuple(states), system.inputs, system.outputs,
                              sp.ImmutableMatrix(A), sp.ImmutableMatrix(B),
                              sp.ImmutableMatrix(Cz), sp.ImmutableMatrix(Du), Cp, Dp,
                              sp.ImmutableMatrix(G1))


class _Kinematics:
    """Dof displacements and their derivatives as ``T z + sum_j U[j] u^(j)``."""

    def __init__(self, system, r, dd, ss, S, Su, A, B, G1):
        self.n, self.m = len(system.dofs), len(system.inputs)
        self.r, self.dd, self.ss, self.S, self.Su = r, dd, ss, S, Su
        self.A, self.B, self.G1 = A, B, G1
        self.nr, self.ns = len(r), A.rows
        self._cache = {}

    def _w(self, k, rows):
        """Rows of ``w^(k)`` (``w = z + G1 u``) as (T, [U0..U3])."""
        A, B, G1, m = self.A, self.B, self.G1, self.m
        pick = lambda mat: mat.extract(rows, list(range(mat.cols)))  # noqa: E731
        U = [sp.zeros(len(rows), m) for _ in range(4)]
        if k == 0:
            T, U[0] = pick(sp.eye(self.ns)), pick(G1)
        elif k == 1:
            T, U[0], U[1] = pick(A), pick(B), pick(G1)
        else:
            T, U[0], U[1], U[2] = pick(A) * A, pick(A) * B, pick(B), pick(G1)
        return T, U

    def level(self, k):
        """(T, [U0, U1, U2, U3]) of the k-th time derivative of every dof."""
        if k in self._cache:
            return self._cache[k]
        n, m, nr, ns = self.n, self.m, self.nr, self.ns
        T, U = sp.zeros(n, ns), [sp.zeros(n, m) for _ in range(4)]
        parts = []
        if self.r:  # q_r = w rows 0..nr; q_r^(k) = (velocity rows of w)^(k-1)
            rows = list(range(nr)) if k == 0 else list(range(nr, 2 * nr))
            parts.append((self.r, self._w(max(k - 1, 0), rows)))
        if self.dd:
            parts.append((self.dd, self._w(k, list(range(2 * nr, ns)))))
        for dofs, (Tp, Up) in parts:
            for a, i in enumerate(dofs):
                T[i, :] = Tp[a, :]
                for j in range(4):
                    U[j][i, :] = Up[j][a, :]
        if self.ss:
            x = self.r + self.dd
            Tx, Ux = T.extract(x, list(range(ns))), [u.extract(x, list(range(m))) for u in U]
            for a, i in enumerate(self.ss):
                T[i, :] = self.S[a, :] * Tx
                for j in range(4):
                    U[j][i, :] = self.S[a, :] * Ux[j] + (self.Su[a, :] if j == k
                                                         else sp.zeros(1, m))
        self._cache[k] = (T, U)
        return T, U


def _outputs(system, kin):
    n, m, no = kin.n, kin.m, len(system.outputs)
    Cz, Du = sp.zeros(no, kin.ns), [sp.zeros(no, m) for _ in range(4)]
    for k in range(3):
        Yq, Yu = system.Y[k][:, :n], system.Y[k][:, n:]
        if all(v == 0 for v in Yq) and all(v == 0 for v in Yu):
            continue
        if any(v != 0 for v in Yq):
            T, U = kin.level(k)
            Cz += Yq * T
            for j in range(4):
                Du[j] += Yq * U[j]
        Du[k] += Yu
    needs = {}
    for j in (1, 2, 3):
        for o in range(no):
            for i in range(m):
                if not _is_zero(Du[j][o, i]):
                    needs.setdefault(o, []).append(
                        f"derivative {j} of input {system.inputs[i]!r}")
    if needs:
        improper = [system.outputs[o] for o in sorted(needs)]
        what = "; ".join(f"{system.outputs[o]!r} depends on {' and '.join(needs[o])}"
                         for o in sorted(needs))
        raise ModelError(
            f"{system.name}: {len(improper)} output(s) {improper} need input derivatives: "
            f"{what}; so the state space is not proper (e.g. a velocity/acceleration of an "
            f"input terminal, or the force of a dashpot attached to an input); use a "
            f"displacement or a force on a node instead, or leave them out of the model's "
            f"outputs (the generated module's to_ss(outputs=[...]) can)")
    return Cz.applyfunc(sp.expand), Du[0].applyfunc(sp.expand)


def _displacement_form(system, kin):
    n = kin.n
    T, U = kin.level(0)
    Cp, Dp = [], []
    for k in range(3):
        Yq, Yu = system.Y[k][:, :n], system.Y[k][:, n:]
        Cp.append(sp.ImmutableMatrix((Yq * T).applyfunc(sp.expand)))
        Dp.append(sp.ImmutableMatrix((Yq * U[0] + Yu).applyfunc(sp.expand)))
    return tuple(Cp), tuple(Dp)
