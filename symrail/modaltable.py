"""Modal table: the numeric description of a flexible body by its modes.

A :class:`ModalTable` is what every carbody source produces (the analytic
beam of :mod:`symrail.carbody`, the FE carbody of :mod:`symrail.fe`, the file
readers of :mod:`symrail.modal`) and what :class:`symrail.components.ModalBody`
accepts.  It holds numbers only; it is never evaluated as code.

Convention: the vertical displacement [m] of point ``p`` is
``sum_i shapes[p_index, i] * q_i``; mode ``i`` has modal mass
``modal_masses[i]`` [kg] (or [kg m^2] for a pitch mode whose shape is x [m]),
natural frequency ``frequencies[i]`` [Hz] (0 for a rigid mode) and viscous
modal damping ratio ``damping[i]`` [-].
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["ModalTable"]


def _finite_array(name, value, shape=None):
    arr = np.asarray(value, dtype=float)
    if shape is not None and arr.shape != shape:
        raise ValueError(f"ModalTable: {name} has shape {arr.shape}, expected {shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"ModalTable: {name} contains non-finite values: {arr!r}")
    return arr


@dataclass(frozen=True)
class ModalTable:
    """Modes of a body: frequencies, damping, modal masses and point shapes.

    Parameters
    ----------
    names : sequence of str
        One name per mode (e.g. ``"bounce"``, ``"bending_1"``).
    frequencies : array_like
        [Hz] natural frequency of each mode, 0 for rigid modes.
    damping : array_like
        [-] modal viscous damping ratio of each mode.
    modal_masses : array_like
        [kg] (or [kg m^2]) modal mass of each mode, consistent with the shapes.
    points : sequence of str
        Names of the points at which shape values are known.
    shapes : array_like
        [m/unit of q] shape values, shape ``(n_points, n_modes)``.
    source : str
        Where the table came from (file name, "analytic beam", ...).
    rotations : tuple of str or None
        Modes whose coordinate is a rotation [rad] (modal mass [kg m^2], e.g. a pitch
        mode with shape x); the others' modal masses are [kg].  None: not known (a
        file without point positions), and the unit says so.
    """

    names: tuple
    frequencies: np.ndarray
    damping: np.ndarray
    modal_masses: np.ndarray
    points: tuple
    shapes: np.ndarray
    source: str = field(default="")
    rotations: tuple | None = None

    def __post_init__(self):
        names = tuple(str(n) for n in self.names)
        points = tuple(str(p) for p in self.points)
        n = len(names)
        if n == 0:
            raise ValueError("ModalTable: names is empty, expected at least one mode")
        if len(set(names)) != n:
            raise ValueError(f"ModalTable: duplicate mode names in {names}")
        if len(set(points)) != len(points):
            raise ValueError(f"ModalTable: duplicate point names in {points}")
        freq = _finite_array("frequencies", self.frequencies, (n,))
        zeta = _finite_array("damping", self.damping, (n,))
        mass = _finite_array("modal_masses", self.modal_masses, (n,))
        shapes = _finite_array("shapes", self.shapes, (len(points), n))
        if np.any(freq < 0):
            raise ValueError(f"ModalTable: frequencies must be >= 0 Hz, got {freq}")
        if np.any(zeta < 0):
            raise ValueError(f"ModalTable: damping ratios must be >= 0, got {zeta}")
        if np.any(zeta > 1):
            import warnings
            from ._checks import _entry
            entry, level = _entry("ModalTable")
            over = {m: float(z) for m, z in zip(names, zeta) if z > 1}
            warnings.warn(f"{entry}: damping ratio(s) {over} > 1 (more than critical); "
                          f"percentages? 2 % is 0.02", UserWarning, stacklevel=level)
        if np.any(mass <= 0):
            raise ValueError(f"ModalTable: modal_masses must be > 0, got {mass}")
        if self.rotations is not None:
            rot = tuple(str(r) for r in self.rotations)
            unknown = sorted(set(rot) - set(names))
            if unknown:
                raise ValueError(f"ModalTable: rotations {unknown} are not modes of {names}")
            object.__setattr__(self, "rotations", rot)
        for attr, val in (("names", names), ("points", points), ("frequencies", freq),
                          ("damping", zeta), ("modal_masses", mass), ("shapes", shapes)):
            if isinstance(val, np.ndarray):
                val.setflags(write=False)
            object.__setattr__(self, attr, val)

    @property
    def n_modes(self) -> int:
        """Number of modes."""
        return len(self.names)

    def phi(self, point: str) -> np.ndarray:
        """Shape values of every mode at ``point`` [m/unit q]."""
        try:
            return self.shapes[self.points.index(point)]
        except ValueError:
            raise KeyError(f"ModalTable: unknown point {point!r}; known points: "
                           f"{', '.join(self.points)}") from None

    def with_points(self, mapping: dict) -> "ModalTable":
        """A table with points renamed (``{old: new}``) and restricted to ``mapping``."""
        idx = [self.points.index(old) for old in mapping]
        return ModalTable(self.names, self.frequencies, self.damping, self.modal_masses,
                          tuple(mapping.values()), self.shapes[idx], self.source,
                          self.rotations)

    def select(self, names) -> "ModalTable":
        """A table with only the modes ``names`` (in that order)."""
        idx = [self.names.index(n) for n in names]
        rot = None if self.rotations is None else tuple(r for r in self.rotations if r in names)
        return ModalTable(tuple(names), self.frequencies[idx], self.damping[idx],
                          self.modal_masses[idx], self.points, self.shapes[:, idx], self.source,
                          rot)

    def mass_unit(self, mode: str) -> str:
        """SI unit of ``mode``'s modal mass: "kg", "kg m^2" (a rotation), or a note when the
        table does not know."""
        if self.rotations is None:
            return "kg (kg m^2 if the shape is a rotation)"
        return "kg m^2" if mode in self.rotations else "kg"

    def __eq__(self, other):
        if not isinstance(other, ModalTable):
            return NotImplemented
        return (self.names == other.names and self.points == other.points
                and np.array_equal(self.frequencies, other.frequencies)
                and np.array_equal(self.damping, other.damping)
                and np.array_equal(self.modal_masses, other.modal_masses)
                and np.array_equal(self.shapes, other.shapes))   # the numbers; not the
                                                                  # rotations' unit note

    __hash__ = None

    def allclose(self, other: "ModalTable", rtol: float = 1e-9, atol: float = 0.0) -> bool:
        """True when both tables hold the same modes and points to ``rtol``."""
        return (self.names == other.names and self.points == other.points
                and all(np.allclose(getattr(self, a), getattr(other, a), rtol=rtol, atol=atol)
                        for a in ("frequencies", "damping", "modal_masses", "shapes")))

    def __repr__(self):
        modes = ", ".join(f"{n} {f:.3g} Hz" for n, f in zip(self.names, self.frequencies))
        return f"ModalTable({self.n_modes} modes: {modes}; points: {', '.join(self.points)})"

