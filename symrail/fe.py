"""Simplified finite-element carbody (scikit-fem): beam tube plus floor plate.

Tube: a free-free Euler-Bernoulli beam on ``x`` in ``[-L/2, L/2]`` [m] (``x``
from the carbody centre, positive to the front), cubic Hermite elements
(:class:`skfem.ElementLineHermite`), bending stiffness ``EI(x)`` [N m^2] and mass
per length ``m(x)`` [kg/m], uniform or not.  The weak forms are
``int EI w'' v'' dx`` and ``int m w v dx``; the lowest modes come from
:func:`scipy.sparse.linalg.eigsh` in shift-invert mode with a small negative
shift, so the two rigid modes (eigenvalue 0) are found too.  The rigid subspace
is rotated to the standard ``bounce`` (shape 1, modal mass M) and ``pitch``
(shape ``x - x_cg``, modal mass J about the centre of mass ``x_cg``, which is 0
for a symmetric mass distribution).  Bending modes are scaled to modal mass M
(as :mod:`symrail.carbody`) with the front end ``x = +L/2`` positive.

Floor: a rectangular Kirchhoff plate (Morley elements,
:class:`skfem.ElementTriMorley`) of length ``a`` (along ``x``) and width ``b``
(``y`` [m] lateral from the floor centreline), simply supported along its two
long edges ``y = +-b/2`` (the side sills; short ends free), or on all four
edges.  Simplification, as documented in the reference vehicle TOML: the floor
is a separate modal subsystem, uncoupled from the tube; its modes are appended
to the tube's table (:func:`merge_tables`), and a suspension attachment point
next to a side sill moves ``attachment_fraction`` times the floor-centreline
amplitude at the same ``x``.  Floor modes are scaled to a maximum displacement
of 1 over the plate; their modal mass is ``int rho h w^2 dA`` [kg].  A mode with
``n`` longitudinal and ``k`` lateral half-waves is named ``floor_<n>`` when
``k = 1``, else ``floor_<n>_<k>``.
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np
from scipy.sparse.linalg import eigsh
from skfem import (Basis, BilinearForm, ElementLineHermite, ElementTriMorley, MeshLine,
                   MeshTri)
from skfem.helpers import dd, ddot, trace

from symrail._checks import positive
from symrail.carbody import _count, _damping, _points, beam_roots
from symrail.modaltable import ModalTable

__all__ = ["fe_beam_modes", "fe_plate_modes", "merge_tables"]


@BilinearForm
def _beam_stiffness(u, v, w):
    return w["ei"] * dd(u)[0, 0] * dd(v)[0, 0]


@BilinearForm
def _mass(u, v, w):
    return w["rho"] * u * v


def _field(name, value, basis, n_elements, unit):
    """Coefficient ``value`` (float, callable of x [m], or per-element array) at quad points."""
    xq = np.asarray(basis.global_coordinates())[0]
    if callable(value):
        vals = np.asarray(value(xq), dtype=float)
        vals = np.broadcast_to(vals, xq.shape) if vals.ndim == 0 else vals
        if vals.shape != xq.shape:
            raise ValueError(f"{name}(x) must return an array shaped like x {xq.shape}, "
                             f"got shape {vals.shape}")
    elif np.ndim(value) == 0:
        vals = np.full(xq.shape, positive("fe_beam_modes", name, value, unit))
    else:
        arr = np.asarray(value, dtype=float)
        if arr.shape != (n_elements,):
            raise ValueError(f"{name} array must hold one value per element, shape "
                             f"({n_elements},), got shape {arr.shape}")
        vals = np.repeat(arr[:, None], xq.shape[1], axis=1)
    if not np.all(np.isfinite(vals)) or np.any(vals <= 0):
        raise ValueError(f"{name} must be finite and > 0 [{unit}] everywhere, got min "
                         f"{np.min(vals)!r}")
    return vals


def fe_beam_modes(L: float, mass: float | None, EI, *, mass_per_length=None,
                  n_elements: int = 40, n_modes: int = 3, points: dict | None = None,
                  damping=0.02) -> ModalTable:
    """Free-free modes of an FE Euler-Bernoulli beam carbody (Hermite elements).

    Parameters
    ----------
    L : float
        [m] beam length; the mesh spans ``x`` in ``[-L/2, L/2]``.
    mass : float or None
        [kg] total mass, uniformly distributed.  ``None`` when
        ``mass_per_length`` is given (exactly one of the two).
    EI : float, callable or array_like
        [N m^2] bending stiffness: a constant, a function of ``x`` [m] from the
        centre (vectorised), or one value per element (shape ``(n_elements,)``).
    mass_per_length : float, callable or array_like, optional
        [kg/m] mass per length, in the same forms as ``EI``.
    n_elements : int
        Number of equal elements, >= 2.
    n_modes : int
        Number of bending modes, >= 1.
    points : dict, optional
        ``{name: x}``, ``x`` [m] from the centre, positive to the front.
    damping : float or sequence of float
        [-] viscous modal damping ratio of the bending modes; rigid modes get 0.

    Returns
    -------
    ModalTable
        Modes ``bounce``, ``pitch``, ``bending_1`` ... ``bending_<n_modes>``.
    """
    L = positive("fe_beam_modes", "L", L, "m")
    n_elements, n_modes = _count("n_elements", n_elements, 2), _count("n_modes", n_modes)
    if (mass is None) == (mass_per_length is None):
        raise ValueError(f"give exactly one of mass and mass_per_length, got mass={mass!r}, "
                         f"mass_per_length={mass_per_length!r}")
    rho_l = (positive("fe_beam_modes", "mass", mass, "kg") / L if mass is not None
             else mass_per_length)
    names, xp = _points(points, L)
    zeta = _damping(damping, n_modes)

    mesh = MeshLine(np.linspace(-L / 2, L / 2, n_elements + 1))
    basis = Basis(mesh, ElementLineHermite())
    ei_q = _field("EI", EI, basis, n_elements, "N m^2")
    rho_q = _field("mass_per_length", rho_l, basis, n_elements, "kg/m")
    K = _beam_stiffness.assemble(basis, ei=ei_q)
    M = _mass.assemble(basis, rho=rho_q)
    if n_modes + 2 >= basis.N:
        raise ValueError(f"n_modes={n_modes} too large for {n_elements} elements: "
                         f"expected n_modes <= {basis.N - 3}")

    # exact rigid fields in the Hermite space: w = 1 and w = x (u_x = 1)
    u_dofs, ux_dofs = basis.nodal_dofs
    r1, r2 = np.zeros(basis.N), np.zeros(basis.N)
    r1[u_dofs] = 1.0
    r2[u_dofs], r2[ux_dofs] = mesh.p[0], 1.0
    m_total = r1 @ M @ r1
    x_cg = (r1 @ M @ r2) / m_total
    pitch = r2 - x_cg * r1

    # shift: 1 % of the first bending eigenvalue of the equivalent uniform beam
    lam_est = beam_roots(1)[0] ** 4 * ei_q.mean() / (rho_q.mean() * L ** 4)
    lam, V = eigsh(K.tocsc(), k=n_modes + 2, M=M.tocsc(), sigma=-0.01 * lam_est, which="LM")
    order = np.argsort(lam)
    lam, V = lam[order], V[:, order]
    R = V[:, :2]                       # eigsh returns M-orthonormal vectors
    rigid = []
    for target in (r1, pitch):
        proj = R @ (R.T @ (M @ target))
        err = math.sqrt(abs((proj - target) @ M @ (proj - target)) / (target @ M @ target))
        if err > 1e-5 or abs(lam[1]) > 1e-3 * lam[2]:
            raise RuntimeError(f"fe_beam_modes: rigid subspace not identified (relative error "
                               f"{err:.2e}, eigenvalues {lam[:3]})")
        rigid.append(proj)
    flex = V[:, 2:] * math.sqrt(m_total)          # modal mass M
    flex *= np.sign(flex[u_dofs[np.argmax(mesh.p[0])]])  # front end positive
    vecs = np.column_stack(rigid + [flex])
    shapes = basis.probes(xp[None, :]) @ vecs if names else np.zeros((0, n_modes + 2))
    return ModalTable(
        names=("bounce", "pitch") + tuple(f"bending_{k}" for k in range(1, n_modes + 1)),
        frequencies=np.concatenate([[0.0, 0.0], np.sqrt(lam[2:]) / (2 * math.pi)]),
        damping=np.concatenate([[0.0, 0.0], zeta]),
        modal_masses=np.einsum("ij,ij->j", vecs, M @ vecs),
        points=names, shapes=shapes,
        source=f"FE Hermite beam: L={L} m, {n_elements} elements, x_cg={x_cg:.3g} m",
        rotations=("pitch",),
    )


@BilinearForm
def _plate_stiffness(u, v, w):
    return w["D"] * ((1 - w["nu"]) * ddot(dd(u), dd(v)) + w["nu"] * trace(dd(u)) * trace(dd(v)))


def _half_waves(samples, threshold=1e-3):
    """Number of half-waves along a sampled line: sign changes of significant values + 1."""
    s = np.sign(samples[np.abs(samples) > threshold * np.max(np.abs(samples))])
    return int(np.count_nonzero(s[1:] != s[:-1])) + 1


def _plate_points(points, length, width):
    """Validate ``{name: x or (x, y)}`` on the plate; returns (names, (n, 2) array)."""
    points = {} if points is None else points
    if not isinstance(points, dict):
        raise TypeError(f"points must be a dict {{name: x or (x, y)}}, "
                        f"got {type(points).__name__}")
    xy = []
    for name, v in points.items():
        arr = np.asarray(v, dtype=float)
        arr = np.array([arr, 0.0]) if arr.ndim == 0 else arr
        if (arr.shape != (2,) or not np.all(np.isfinite(arr))
                or abs(arr[0]) > length / 2 or abs(arr[1]) > width / 2):
            raise ValueError(f"points[{name!r}] must be x or (x, y) [m] on the plate, |x| <= "
                             f"{length / 2}, |y| <= {width / 2}; got {v!r}")
        xy.append(arr)
    return tuple(str(n) for n in points), np.array(xy, dtype=float).reshape(-1, 2)


def fe_plate_modes(length: float, width: float, thickness: float, E: float, rho: float, *,
                   nu: float = 0.3, support: str = "long_edges", n_modes: int = 4,
                   n_x: int | None = None, n_y: int = 12, points: dict | None = None,
                   attachment_points: dict | None = None, attachment_fraction: float = 0.1,
                   damping=0.02) -> ModalTable:
    """Modes of a rectangular Kirchhoff floor plate (Morley elements, scikit-fem).

    Parameters
    ----------
    length, width : float
        [m] plate size along ``x`` (longitudinal) and ``y`` (lateral); the
        plate spans ``[-length/2, length/2] x [-width/2, width/2]``.
    thickness : float
        [m] plate thickness ``h``.
    E : float
        [Pa] Young's modulus.
    rho : float
        [kg/m^3] density.
    nu : float
        [-] Poisson's ratio, in ``[0, 0.5)``.
    support : {"long_edges", "all_edges"}
        Simply supported along the long edges ``y = +-width/2`` only (short
        ends free), or along all four edges.
    n_modes : int
        Number of modes, >= 1.
    n_x, n_y : int, optional
        Mesh divisions along ``x`` and ``y`` (two triangles per cell);
        default ``n_x`` keeps the cells about square.
    points : dict, optional
        ``{name: x}`` (on the centreline ``y = 0``) or ``{name: (x, y)}`` [m].
    attachment_points : dict, optional
        ``{name: x}`` [m]: points next to a side sill that move
        ``attachment_fraction`` times the centreline displacement at ``x``.
    attachment_fraction : float
        [-] ratio of attachment to centreline amplitude (reference TOML: 0.1).
    damping : float or sequence of float
        [-] viscous modal damping ratio, one value or one per mode.

    Returns
    -------
    ModalTable
        Modes ``floor_<n>`` (or ``floor_<n>_<k>``) in increasing frequency,
        scaled to a maximum displacement of 1, modal masses in [kg].
    """
    fn = "fe_plate_modes"
    length, width = positive(fn, "length", length, "m"), positive(fn, "width", width, "m")
    h, E = positive(fn, "thickness", thickness, "m"), positive(fn, "E", E, "Pa")
    rho = positive(fn, "rho", rho, "kg/m^3")
    if isinstance(nu, bool) or not (isinstance(nu, Real) and 0 <= nu < 0.5):
        raise ValueError(f"nu must be a real number in [0, 0.5), got {nu!r}")
    if support not in ("long_edges", "all_edges"):
        raise ValueError(f"support must be 'long_edges' or 'all_edges', got {support!r}")
    n_modes, n_y = _count("n_modes", n_modes), _count("n_y", n_y, 2)
    n_x = max(2, round(n_y * length / width)) if n_x is None else _count("n_x", n_x, 2)
    frac = float(attachment_fraction)
    if not (math.isfinite(frac) and frac >= 0):
        raise ValueError(f"attachment_fraction must be finite and >= 0, "
                         f"got {attachment_fraction!r}")
    zeta = _damping(damping, n_modes)
    names_xy, xy = _plate_points(points, length, width)
    att_names, x_att = _points(attachment_points, length, "attachment_points")
    if set(names_xy) & set(att_names):
        raise ValueError(f"names in both points and attachment_points: "
                         f"{sorted(set(names_xy) & set(att_names))}")

    mesh = MeshTri.init_tensor(np.linspace(-length / 2, length / 2, n_x + 1),
                               np.linspace(-width / 2, width / 2, n_y + 1))
    basis = Basis(mesh, ElementTriMorley())
    D = E * h ** 3 / (12 * (1 - nu ** 2))
    K = _plate_stiffness.assemble(basis, D=D, nu=float(nu))
    M = _mass.assemble(basis, rho=rho * h)
    if support == "all_edges":
        facets = mesh.boundary_facets()
    else:
        facets = mesh.facets_satisfying(lambda p: np.isclose(np.abs(p[1]), width / 2))
    free = basis.complement_dofs(basis.get_dofs(facets).nodal["u"])
    if n_modes >= free.size:
        raise ValueError(f"n_modes={n_modes} too large for the mesh: expected < {free.size}")
    lam_est = (math.pi / width) ** 4 * D / (rho * h)   # strip mode, one lateral half-wave
    lam, V_free = eigsh(K[free][:, free].tocsc(), k=n_modes, M=M[free][:, free].tocsc(),
                        sigma=-0.01 * lam_est, which="LM")
    order = np.argsort(lam)
    lam, V = lam[order], np.zeros((basis.N, n_modes))
    V[free] = V_free[:, order]

    u_dofs = basis.nodal_dofs[0]
    gx = np.linspace(-length / 2, length / 2, 8 * n_x + 1)
    gy = np.linspace(-width / 2, width / 2, 8 * n_y + 1)

    def line(j, x=None, y=None):   # mode j sampled along y = const (x=None) or x = const
        pts = np.vstack([gx, np.full_like(gx, y)]) if x is None else \
            np.vstack([np.full_like(gy, x), gy])
        return basis.probes(pts) @ V[:, j]

    names = []
    for j in range(n_modes):
        x0 = mesh.p[0, np.argmax(np.abs(V[u_dofs, j]))]   # vertex of largest motion
        y_max = gy[np.argmax(np.abs(line(j, x=x0)))]
        along = line(j, y=y_max)
        peak = np.max(np.abs(along))
        front = np.flatnonzero(np.abs(along) > 0.5 * peak)[-1]
        V[:, j] *= np.sign(along[front]) / peak   # max 1, front-most antinode positive
        n, k = _half_waves(along), _half_waves(line(j, x=gx[np.argmax(np.abs(along))]))
        name = f"floor_{n}" if k == 1 else f"floor_{n}_{k}"
        base, extra = name, 2
        while name in names:
            name, extra = f"{base}_{chr(ord('a') + extra - 2)}", extra + 1
        names.append(name)
    pts = np.vstack([xy, np.column_stack([x_att, np.zeros_like(x_att)])])
    shapes = basis.probes(pts.T) @ V if len(pts) else np.zeros((0, n_modes))
    shapes[len(xy):] *= frac
    return ModalTable(
        names=tuple(names), frequencies=np.sqrt(lam) / (2 * math.pi), damping=zeta,
        modal_masses=np.einsum("ij,ij->j", V, M @ V),
        points=names_xy + att_names, shapes=shapes,
        source=f"FE Kirchhoff floor plate (Morley): {length} x {width} x {h} m, "
               f"supported on {support}, {n_x} x {n_y} cells",
        rotations=(),
    )


def merge_tables(*tables: ModalTable) -> ModalTable:
    """One table holding the modes of several uncoupled subsystems (tube, floor).

    Every table must define the same point names; the point order of the first
    table is kept.  Mode names must be unique across the tables.
    """
    if not tables or not all(isinstance(t, ModalTable) for t in tables):
        raise TypeError(f"merge_tables expects one or more ModalTable, got {tables!r}")
    points = tables[0].points
    for t in tables[1:]:
        if set(t.points) != set(points):
            raise ValueError(f"merge_tables: point names differ: {points} vs {t.points}")
    shapes = [t.shapes[[t.points.index(p) for p in points]] for t in tables]
    return ModalTable(
        names=sum((t.names for t in tables), ()),
        frequencies=np.concatenate([t.frequencies for t in tables]),
        damping=np.concatenate([t.damping for t in tables]),
        modal_masses=np.concatenate([t.modal_masses for t in tables]),
        points=points, shapes=np.hstack(shapes),
        source=" + ".join(t.source for t in tables),
        rotations=(None if any(t.rotations is None for t in tables)
                   else sum((t.rotations for t in tables), ())),
    )
