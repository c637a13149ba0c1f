"""Reduce the second-order form to a proper first-order state space, symbolically.

From ``M q'' + C q' + K q = -(Cu u' + Ku u)`` the dofs are split into

- ``r``: inertial dofs (a row in ``M``): position and velocity states;
- ``d``: massless dofs with damping (a damper's internal node): one
  first-order state each (its position);
- ``s``: massless, undamped dofs: condensed out exactly,
  ``q_s = -K_ss^-1 (K_sr q_r + K_sd q_d + Ku_s u)``.

Eliminating ``q_d'`` gives ``w' = F w + G0 u + G1 u'`` with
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

from dataclasses import dataclass

import sympy as sp

from .model import ModelError

__all__ = ["SymbolicStateSpace", "state_space"]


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


def _zero_rows(mat, rows):
    return [i for i in rows if all(x == 0 for x in mat.row(i))]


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
    return expr == 0 or sp.expand(expr) == 0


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
    massless = _zero_rows(M, range(n))
    r = [i for i in range(n) if i not in massless]
    dd = [i for i in massless if any(x != 0 for x in C.row(i)) or any(x != 0 for x in Cu.row(i))]
    ss = [i for i in massless if i not in dd]
    name = lambda idx: [system.dofs[i] for i in idx]  # noqa: E731
    # -- condense massless, undamped dofs --------------------------------------
    x = r + dd
    Kss = K.extract(ss, ss)
    if ss:
        try:
            Kss_inv = _inverse(Kss, f"the stiffness between massless, undamped dofs "
                               f"{name(ss)}", system.name)
        except ModelError as err:
            raise ModelError(f"{err}: they cannot be condensed (a massless node held by no "
                             f"stiffness and no damping)") from None
        S = -Kss_inv * K.extract(ss, x)
        Su = -Kss_inv * Ku.extract(ss, list(range(m)))
        Kx = K.extract(x, x) + K.extract(x, ss) * S
        Kux = Ku.extract(x, list(range(m))) + K.extract(x, ss) * Su
    else:
        S, Su = sp.zeros(0, len(x)), sp.zeros(0, m)
        Kx, Kux = K.extract(x, x), Ku.extract(x, list(range(m)))
    Cx, Cux = C.extract(x, x), Cu.extract(x, list(range(m)))
    nr, nd = len(r), len(dd)
    R, Dd = list(range(nr)), list(range(nr, nr + nd))
    Mi = _inverse(M.extract(r, r), "the mass matrix of the inertial dofs", system.name)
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
    for j in (1, 2, 3):
        for o in range(no):
            for i in range(m):
                if not _is_zero(Du[j][o, i]):
                    raise ModelError(
                        f"{system.name}: output {system.outputs[o]!r} depends on derivative "
                        f"{j} of input {system.inputs[i]!r}, so the state space is not proper "
                        f"(e.g. a velocity/acceleration of an input terminal, or the force of a "
                        f"dashpot attached to an input); use a displacement or a force on a "
                        f"node instead")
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
