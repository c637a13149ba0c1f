"""Analytic carbody: rigid modes plus the free-free uniform Euler-Bernoulli beam.

The carbody tube is a uniform beam of length ``L`` [m], total mass ``M`` [kg]
(mass per length ``M / L`` [kg/m]) and bending stiffness ``EI`` [N m^2], free
at both ends.  Its vertical modes are

* ``bounce``: shape 1, modal mass ``M``, 0 Hz;
* ``pitch``: shape ``x`` [m], modal mass ``J`` [kg m^2] (``M L^2 / 12``), 0 Hz;
* ``bending_n``: ``f_n = (beta_n L)^2 / (2 pi L^2) * sqrt(EI L / M)`` [Hz], where
  ``beta_n L`` is the n-th non-zero root of ``cos(x) cosh(x) = 1``.

Coordinates: ``x`` [m] is measured from the beam centre, positive towards the
front end (the project's convention, see the reference vehicle TOML).  With
``b = beta_n`` the bending shapes are, in a numerically stable centred form,

* odd ``n`` (symmetric):      ``phi(x) = cos(b x) / cos(b L/2) + cosh(b x) / cosh(b L/2)``
* even ``n`` (antisymmetric): ``phi(x) = sin(b x) / sin(b L/2) + sinh(b x) / sinh(b L/2)``

so that ``phi(+L/2) = 2`` (front end positive; both ends positive for odd
``n``).  For free-free beams this scaling gives ``(1/L) int phi^2 dx = 1``, so
the modal mass of every bending mode equals the total mass ``M``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from symrail._checks import positive
from symrail.modaltable import ModalTable

__all__ = ["beam_roots", "bending_frequencies", "ei_for_frequency", "mode_shape",
           "beam_modal_table"]


def _count(name, value, minimum=1):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, got {value!r} ({type(value).__name__})")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def _points(points, length, arg="points"):
    """Validate ``{name: x}`` with |x| <= L/2; returns (names, x array)."""
    if points is None:
        points = {}
    if not isinstance(points, dict):
        raise TypeError(f"{arg} must be a dict {{name: x [m]}}, got {type(points).__name__}")
    names = tuple(points)
    for name in names:
        if not isinstance(name, str):
            raise TypeError(f"{arg}: point names must be str, got {name!r}")
    try:
        x = np.array([float(points[n]) for n in names], dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{arg}: every x must be a real number [m], got {points!r}") from None
    half = length / 2 * (1 + 1e-12)
    bad = [n for n, xi in zip(names, x) if not np.isfinite(xi) or abs(xi) > half]
    if bad:
        raise ValueError(f"{arg}: x of {bad} must be finite and within the body, "
                         f"|x| <= L/2 = {length / 2} m; got {[points[n] for n in bad]}")
    return names, x


def _damping(damping, n):
    """Modal damping ratios [-]: one value for all ``n`` modes, or ``n`` values."""
    try:
        zeta = np.asarray(damping, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"damping must be a real ratio or a sequence of them, "
                        f"got {damping!r}") from None
    zeta = np.full(n, float(zeta)) if zeta.ndim == 0 else zeta
    if zeta.shape != (n,) or not np.all(np.isfinite(zeta)) or np.any(zeta < 0):
        raise ValueError(f"damping must be one finite ratio >= 0 or {n} of them, got {damping!r}")
    return zeta


def beam_roots(n: int) -> np.ndarray:
    """First ``n`` non-zero roots ``beta_n L`` [-] of ``cos(x) cosh(x) = 1``.

    The n-th root lies in ``(n pi, (n+1) pi)``; it is found by
    :func:`scipy.optimize.brentq` on the well-scaled ``cos(x) - 1/cosh(x)``.

    Parameters
    ----------
    n : int
        Number of roots, >= 1.

    Returns
    -------
    numpy.ndarray
        [-] shape ``(n,)``: 4.730040745, 7.853204624, 10.99560784, ...
    """
    n = _count("n", n)

    def f(x):
        return math.cos(x) - 1.0 / math.cosh(x)

    return np.array([brentq(f, k * math.pi, (k + 1) * math.pi, xtol=1e-14, rtol=1e-15)
                     for k in range(1, n + 1)])


def bending_frequencies(L: float, mass: float, EI: float, n: int) -> np.ndarray:
    """Natural frequencies [Hz] of the first ``n`` free-free bending modes.

    Parameters
    ----------
    L : float
        [m] beam length.
    mass : float
        [kg] total mass (uniform, mass per length ``mass / L``).
    EI : float
        [N m^2] bending stiffness.
    n : int
        Number of bending modes, >= 1.

    Returns
    -------
    numpy.ndarray
        [Hz] ``(beta_n L)^2 / (2 pi L^2) * sqrt(EI L / M)``, shape ``(n,)``.
    """
    fn = "bending_frequencies"
    L, mass = positive(fn, "L", L, "m"), positive(fn, "mass", mass, "kg")
    EI = positive(fn, "EI", EI, "N m^2")
    return beam_roots(n) ** 2 / (2 * math.pi * L ** 2) * math.sqrt(EI * L / mass)


def ei_for_frequency(L: float, mass: float, f1: float) -> float:
    """Bending stiffness EI [N m^2] giving the first bending frequency ``f1`` [Hz].

    Inverse of :func:`bending_frequencies` for the first mode:
    ``EI = (2 pi f1 L^2 / (beta_1 L)^2)^2 M / L``.
    """
    fn = "ei_for_frequency"
    L, mass = positive(fn, "L", L, "m"), positive(fn, "mass", mass, "kg")
    f1 = positive(fn, "f1", f1, "Hz")
    return (2 * math.pi * f1 * L ** 2 / beam_roots(1)[0] ** 2) ** 2 * mass / L


def mode_shape(x, L: float, n: int) -> np.ndarray:
    """Shape of free-free bending mode ``n`` at ``x`` [m] from the beam centre.

    Normalised so that ``(1/L) int_{-L/2}^{L/2} phi^2 dx = 1`` (modal mass =
    total mass) with the front end ``x = +L/2`` positive (``phi(L/2) = 2``).

    Parameters
    ----------
    x : float or array_like
        [m] positions from the centre, positive to the front, ``|x| <= L/2``.
    L : float
        [m] beam length.
    n : int
        Bending mode number, >= 1.

    Returns
    -------
    numpy.ndarray
        [-] shape values, same shape as ``x``.
    """
    L, n = positive("mode_shape", "L", L, "m"), _count("n", n)
    x = np.asarray(x, dtype=float)
    if x.size and (not np.all(np.isfinite(x)) or np.max(np.abs(x)) > L / 2 * (1 + 1e-12)):
        raise ValueError(f"x must be finite with |x| <= L/2 = {L / 2} m, got {x!r}")
    b = beam_roots(n)[-1] / L
    h = b * L / 2
    if n % 2:
        return np.cos(b * x) / math.cos(h) + np.cosh(b * x) / math.cosh(h)
    return np.sin(b * x) / math.sin(h) + np.sinh(b * x) / math.sinh(h)


def beam_modal_table(L: float, mass: float, EI: float | None = None, f1: float | None = None,
                     n_bending: int = 1, points: dict | None = None, damping=0.02,
                     pitch_inertia: float | None = None) -> ModalTable:
    """Modal table of a uniform free-free beam carbody: bounce, pitch, bending.

    Parameters
    ----------
    L : float
        [m] carbody length.
    mass : float
        [kg] total mass.
    EI : float, optional
        [N m^2] bending stiffness.  Give exactly one of ``EI`` and ``f1``.
    f1 : float, optional
        [Hz] first bending frequency (``EI`` from :func:`ei_for_frequency`).
    n_bending : int
        Number of bending modes, >= 0.
    points : dict, optional
        ``{name: x}`` with ``x`` [m] from the centre, positive to the front.
    damping : float or sequence of float
        [-] viscous modal damping ratio of the bending modes (one value, or
        one per bending mode); rigid modes get 0.
    pitch_inertia : float, optional
        [kg m^2] pitch modal mass; default ``M L^2 / 12``.

    Returns
    -------
    ModalTable
        Modes ``bounce``, ``pitch``, ``bending_1`` ... ``bending_<n_bending>``.
    """
    fn = "beam_modal_table"
    L, mass = positive(fn, "L", L, "m"), positive(fn, "mass", mass, "kg")
    if (EI is None) == (f1 is None):
        raise ValueError(f"give exactly one of EI and f1, got EI={EI!r}, f1={f1!r}")
    EI = ei_for_frequency(L, mass, f1) if EI is None else positive(fn, "EI", EI, "N m^2")
    n_bending = _count("n_bending", n_bending, minimum=0)
    J = (mass * L ** 2 / 12 if pitch_inertia is None
         else positive(fn, "pitch_inertia", pitch_inertia, "kg m^2"))
    names, x = _points(points, L)
    zeta = _damping(damping, n_bending)
    freqs = bending_frequencies(L, mass, EI, n_bending) if n_bending else np.zeros(0)
    shapes = [np.ones_like(x), x] + [mode_shape(x, L, k) for k in range(1, n_bending + 1)]
    return ModalTable(
        names=("bounce", "pitch") + tuple(f"bending_{k}" for k in range(1, n_bending + 1)),
        frequencies=np.concatenate([[0.0, 0.0], freqs]),
        damping=np.concatenate([[0.0, 0.0], zeta]),
        modal_masses=np.concatenate([[mass, J], np.full(n_bending, mass)]),
        points=names,
        shapes=np.column_stack(shapes) if names else np.zeros((0, 2 + n_bending)),
        source=f"analytic free-free beam: L={L} m, M={mass} kg, EI={EI:.6g} N m^2",
        rotations=("pitch",),
    )
