"""Modal data import: read (and write) a :class:`~symrail.modaltable.ModalTable` from files.

:func:`read_modal_table` picks the reader from the file suffix (or ``format=``):

``.toml``
    The ``[carbody]`` layout of ``models/reference-vehicle.toml``: a list
    ``[[carbody.modes]]`` (or a top-level ``[[modes]]``) of tables with keys
    ``name`` (str), ``f`` [Hz], ``zeta`` [-] (optional), ``modal_mass``
    (optional when ``modal_mass=`` is given) and ``phi = {point = value}``.
    If ``[carbody.points]`` (or ``points``) is present, every mode must give a
    value at exactly those points.  Parsed with :mod:`tomllib`.
``.json``
    The same content as an object: ``{"modes": [{"name": ..., "f": ...,
    "zeta": ..., "modal_mass": ..., "phi": {"p": ...}}, ...]}`` (or the list
    under ``{"carbody": {"modes": [...]}}``).  Values must be JSON numbers.
``.csv``
    One row per mode, comment lines start with ``#``::

        # f_hz [Hz], zeta [-], modal_mass [kg or kg m^2], points [m per unit q]
        mode,f_hz,zeta,modal_mass,susp_front,susp_rear
        bounce,0.0,0.0,40000.0,1.0,1.0
        pitch,0.0,0.0,2083333.3,8.75,-8.75

    ``mode`` must be the first column and ``f_hz`` is required; ``zeta`` and
    ``modal_mass`` are optional; every other column is a point.  Numbers are
    parsed with :func:`float` only.
``.uff`` / ``.unv``
    Universal file, see :mod:`symrail.modal_uff` (through ``pyuff``).
``.op2``
    Nastran OP2, see :mod:`symrail.modal_op2` (optional ``pyNastran``).

Security: file contents are data.  Numbers are converted with :func:`float`
(never ``eval`` or a sympy parser); non-numeric and non-finite values are
rejected, and mode and point names must match ``[A-Za-z0-9_]{1,64}`` so that
they are safe wherever they later become symbol or variable names.

Units: the call states the file's units (``length_unit``, ``mass_unit`` or a
``units`` system; time is always seconds, so frequencies stay in Hz).  The
modal coordinate ``q`` keeps the unit it has in the file, so that
``shape = phi * L`` [m per unit q] and ``modal_mass = m * M * L**2``, where
``L`` [m] and ``M`` [kg] are the file's length and mass units.  This keeps the
physics invariant: the displacement ``phi q``, the kinetic energy
``m qdot**2 / 2`` and the receptance residue ``phi_p phi_r / m`` [1/kg]
are the same in every unit system, and the apparent mass of a mode at a
point ``m / phi**2`` only changes by ``M``.  For mass-normalised modes
(generalised mass 1 in the file's units, e.g. Nastran in mm-t-s) the shapes
therefore scale by 1/1000 and the modal mass becomes 1 t mm^2 = 1e-3 kg m^2;
the SI table is then no longer normalised to 1, which is fine because the
table always carries its modal masses.  A bounce mode written as ``phi = 1``
with ``modal_mass = 40`` in mm-t-s becomes ``phi = 1e-3`` and
``modal_mass = 0.04`` (q still in mm): the same physics.
"""

from __future__ import annotations

import codecs
import contextvars
import csv
import json
import math
import re
import tomllib
from pathlib import Path

import numpy as np

from symrail.modaltable import ModalTable

__all__ = ["ModalFileError", "read_modal_table", "write_modal_table",
           "LENGTH_UNITS", "MASS_UNITS", "UNIT_SYSTEMS"]

#: [m] per file length unit (inch and foot: international yard 1959, exact)
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254, "ft": 0.3048}
_LB, _GN = 0.45359237, 9.80665   # [kg] international pound; [m/s^2] standard gravity
#: [kg] per file mass unit (slinch = lbf s^2/in, slug = lbf s^2/ft)
MASS_UNITS = {"kg": 1.0, "t": 1000.0, "g": 1e-3, "lb": _LB,
              "slinch": _LB * _GN / 0.0254, "slug": _LB * _GN / 0.3048}
#: consistent unit systems (all with time in seconds): (length unit, mass unit)
UNIT_SYSTEMS = {"SI": ("m", "kg"), "m-kg-s": ("m", "kg"), "mm-t-s": ("mm", "t"),
                "mm-kg-s": ("mm", "kg"), "cm-g-s": ("cm", "g"),
                "in-lbf-s": ("in", "slinch"), "ft-lbf-s": ("ft", "slug")}
_FORMATS = {".toml": "toml", ".json": "json", ".csv": "csv", ".uff": "uff",
            ".unv": "uff", ".op2": "op2"}
_NAME = re.compile(r"[A-Za-z0-9_]{1,64}")
_MODE_KEYS = {"name", "f", "zeta", "modal_mass", "phi"}
_CSV_FIXED = ("mode", "f_hz", "zeta", "modal_mass")


class ModalFileError(ValueError):
    """A malformed modal file; the message names the file, the record and the fault."""

    def __init__(self, path, location, problem):
        self.path, self.location, self.problem = str(path), str(location), str(problem)
        super().__init__(f"{self.path}: {self.location}: {self.problem}")


def _short(value, limit=60):
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "...'"


def _number(value, path, where, *, allow_str=False):
    """``value`` as a finite float, or a ModalFileError naming ``where``."""
    if isinstance(value, bool) or not (isinstance(value, (int, float))
                                       or (allow_str and isinstance(value, str))):
        raise ModalFileError(path, where, f"non-numeric value {_short(value)}, expected a number")
    try:
        num = float(value.strip() if isinstance(value, str) else value)
    except (ValueError, OverflowError):
        raise ModalFileError(path, where, f"non-numeric value {_short(value)}, "
                                          "expected a number") from None
    if not math.isfinite(num):
        raise ModalFileError(path, where, f"non-finite value {_short(value)}, "
                                          "expected a finite number")
    return num


def _name(value, path, where):
    if not isinstance(value, str) or not _NAME.fullmatch(value):
        raise ModalFileError(path, where, f"invalid name {_short(value)}, expected 1-64 "
                                          "characters from [A-Za-z0-9_]")
    return value


_DEFAULTED = contextvars.ContextVar("symrail_modal_defaulted", default=None)


def _default_damping(f, damping):
    """The ``damping=`` option for a mode whose file gives none: elastic modes only, since a
    rigid-body mode (f = 0) has no damping ratio (:class:`~symrail.components.ModalBody`).
    Elastic modes left at the unset default are counted, so the reader can say so."""
    if f > 0:
        seen = _DEFAULTED.get()
        if seen is not None:
            seen.append(f)
        return damping
    return 0.0


def _mode_values(path, where, f, zeta, mass):
    """Check the physical ranges of one mode's numbers."""
    if f < 0:
        raise ModalFileError(path, where, f"frequency {f} Hz is negative, expected >= 0")
    if zeta < 0:
        raise ModalFileError(path, where, f"damping ratio {zeta} is negative, expected >= 0")
    if mass is None:
        raise ModalFileError(path, where, "no modal mass in the file; pass modal_mass=")
    if mass <= 0:
        raise ModalFileError(path, where, f"modal mass {mass} is not positive, expected > 0")


def _build(path, names, freq, zeta, mass, points, shapes):
    return ModalTable(tuple(names), np.array(freq), np.array(zeta), np.array(mass),
                      tuple(points), np.array(shapes, dtype=float).reshape(len(points), -1),
                      source=str(path))


def _table_from_doc(doc, path, damping, modal_mass):
    """Table from the parsed TOML/JSON document ``doc`` (file units)."""
    if isinstance(doc.get("modes"), list):
        prefix, owner = "modes", doc
    elif isinstance(doc.get("carbody"), dict) and "modes" in doc["carbody"]:
        prefix, owner = "carbody.modes", doc["carbody"]
    else:
        raise ModalFileError(path, "modes", "no list of modes: expected [[carbody.modes]] "
                                            "or a top-level [[modes]] / \"modes\" list")
    modes = owner["modes"]
    if not isinstance(modes, list) or not modes:
        raise ModalFileError(path, prefix, "expected a non-empty list of modes")
    declared = owner.get("points")
    if declared is not None:
        if not isinstance(declared, (dict, list)):
            raise ModalFileError(path, prefix[:-5] + "points", "expected a table or list of names")
        declared = [_name(p, path, f"{prefix[:-5]}points") for p in declared]
    names, freq, zeta, mass, columns = [], [], [], [], []
    points = declared
    for i, mode in enumerate(modes):
        where = f"{prefix}[{i}]"
        if not isinstance(mode, dict):
            raise ModalFileError(path, where, f"expected a table of mode data, got {_short(mode)}")
        name = _name(mode.get("name", f"mode_{i + 1}"), path, f"{where}.name")
        where = f"{where} ({name!r})"
        unknown = sorted(set(mode) - _MODE_KEYS)
        if unknown:
            raise ModalFileError(path, where, f"unknown keys {unknown}, "
                                              f"expected {sorted(_MODE_KEYS)}")
        if name in names:
            raise ModalFileError(path, where, "duplicate mode name")
        if "f" not in mode:
            raise ModalFileError(path, where, "missing frequency 'f' [Hz]")
        f = _number(mode["f"], path, f"{where}.f")
        z = (_number(mode["zeta"], path, f"{where}.zeta") if "zeta" in mode
             else _default_damping(f, damping))
        m = (_number(mode["modal_mass"], path, f"{where}.modal_mass")
             if "modal_mass" in mode else modal_mass)
        _mode_values(path, where, f, z, m)
        phi = mode.get("phi")
        if not isinstance(phi, dict) or not phi:
            raise ModalFileError(path, f"{where}.phi", "expected a non-empty table {point = value}")
        for p in phi:
            _name(p, path, f"{where}.phi key")
        if points is None:
            points = list(phi)
        if set(phi) != set(points):
            raise ModalFileError(path, f"{where}.phi", f"points {sorted(phi)} differ from the "
                                                       f"expected points {sorted(points)}")
        columns.append([_number(phi[p], path, f"{where}.phi.{p}") for p in points])
        names.append(name), freq.append(f), zeta.append(z), mass.append(m)
    table = _build(path, names, freq, zeta, mass, points, np.array(columns).T)
    x = owner.get("points")
    if isinstance(x, dict) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                   and math.isfinite(v) for v in x.values()):
        table = _with_rotations(table, np.array([float(x[p]) for p in table.points]))
    return table


def _read_toml(path, damping, modal_mass):
    try:
        data = Path(path).read_bytes()
        bom = len(codecs.BOM_UTF8) if data.startswith(codecs.BOM_UTF8) else 0  # allowed
        doc = tomllib.loads(data[bom:].decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ModalFileError(path, f"byte {exc.start + bom}", "not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise ModalFileError(path, "TOML syntax", str(exc)) from None
    return _table_from_doc(doc, path, damping, modal_mass)


def _with_rotations(table, xs):
    """The points' x [m] are known: a rigid mode whose shape is proportional to x is a
    rotation (pitch, modal mass [kg m^2]), a constant one a translation; elastic modes'
    coordinates are lengths (the vehicle TOML's convention).  A rigid mode that is neither
    (a mix) leaves the units unknown (``rotations=None``)."""
    rot = []
    for name, f, col in zip(table.names, table.frequencies, table.shapes.T):
        if f > 0:
            continue
        scale = max(float(np.abs(col).max()), 1e-300)
        if np.allclose(col, col[0], rtol=0, atol=1e-9 * scale):
            continue                                      # bounce: a translation
        c = float(col @ xs) / float(xs @ xs) if np.any(xs) else 0.0
        if c != 0.0 and np.allclose(col, c * xs, rtol=0, atol=1e-9 * scale):
            rot.append(name)                              # pitch: proportional to x
        else:
            return table                                  # a mix: cannot tell
    return ModalTable(table.names, table.frequencies, table.damping, table.modal_masses,
                      table.points, table.shapes, table.source, tuple(rot))


def _no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise ValueError(f"duplicate keys {dup}")
    return dict(pairs)


def _read_json(path, damping, modal_mass):
    try:
        with open(path, encoding="utf-8-sig") as fh:
            doc = json.load(fh, object_pairs_hook=_no_duplicates)   # NaN: rejected below
    except json.JSONDecodeError as exc:
        raise ModalFileError(path, f"line {exc.lineno} column {exc.colno}", exc.msg) from None
    except ValueError as exc:
        raise ModalFileError(path, "JSON content", str(exc)) from None
    if not isinstance(doc, dict):
        raise ModalFileError(path, "top level", f"expected an object, got {type(doc).__name__}")
    return _table_from_doc(doc, path, damping, modal_mass)


def _read_csv(path, damping, modal_mass):
    with open(path, newline="", encoding="utf-8-sig") as fh:   # -sig: Excel's "CSV UTF-8"
        reader = csv.reader(fh)
        header, rows = None, []
        for row in reader:
            if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
                continue
            cells = [c.strip() for c in row]
            if header is None:
                header, header_line = cells, reader.line_num
            else:
                rows.append((reader.line_num, cells))
    if header is None:
        raise ModalFileError(path, "header", "no header line (expected 'mode,f_hz,...')")
    where = f"line {header_line} (header)"
    if header[0] != "mode" or "f_hz" not in header:
        hint = next((f"; the file looks {name}-separated, symrail reads comma-separated "
                     f"values" for sep, name in ((";", "semicolon"), ("\t", "tab"))
                     if len(header) == 1 and sep in header[0]), "")
        raise ModalFileError(path, where, f"columns {header[:4]}...: expected 'mode' first "
                                          f"and an 'f_hz' column{hint}")
    if len(set(header)) != len(header):
        raise ModalFileError(path, where, f"duplicate column names in {header}")
    points = [_name(c, path, where) for c in header if c not in _CSV_FIXED]
    if not points:
        raise ModalFileError(path, where, "no point columns")
    if not rows:
        raise ModalFileError(path, "data", "no mode rows")
    col = {c: i for i, c in enumerate(header)}
    names, freq, zeta, mass, shapes = [], [], [], [], []
    for line, cells in rows:
        where = f"line {line}"
        if len(cells) != len(header):
            raise ModalFileError(path, where, f"{len(cells)} values, expected {len(header)}")
        name = _name(cells[0], path, f"{where} column 'mode'")
        if name in names:
            raise ModalFileError(path, where, f"duplicate mode name {name!r}")
        num = {c: _number(cells[col[c]], path, f"{where} column {c!r}", allow_str=True)
               for c in header[1:]}
        f, m = num["f_hz"], num.get("modal_mass", modal_mass)
        z = num["zeta"] if "zeta" in num else _default_damping(f, damping)
        _mode_values(path, f"{where} ({name!r})", f, z, m)
        names.append(name), freq.append(f), zeta.append(z), mass.append(m)
        shapes.append([num[p] for p in points])
    return _build(path, names, freq, zeta, mass, points, np.array(shapes).T)


def _unit_factors(units, length_unit, mass_unit):
    """([m] per file length unit, [kg] per file mass unit)."""
    if units is not None:
        if length_unit is not None or mass_unit is not None:
            raise ValueError(f"units={units!r} was given together with length_unit/mass_unit; "
                             "give either a unit system or the separate units")
        if units not in UNIT_SYSTEMS:
            raise ValueError(f"units={units!r} is unknown, expected one of {list(UNIT_SYSTEMS)}")
        length_unit, mass_unit = UNIT_SYSTEMS[units]
    length_unit = "m" if length_unit is None else length_unit
    mass_unit = "kg" if mass_unit is None else mass_unit
    if length_unit not in LENGTH_UNITS:
        raise ValueError(f"length_unit={length_unit!r} is unknown, expected one of "
                         f"{list(LENGTH_UNITS)}")
    if mass_unit not in MASS_UNITS:
        raise ValueError(f"mass_unit={mass_unit!r} is unknown, expected one of {list(MASS_UNITS)}")
    return LENGTH_UNITS[length_unit], MASS_UNITS[mass_unit]


def _format(path, format):
    if format is None:
        fmt = _FORMATS.get(Path(path).suffix.lower())
        if fmt is None:
            raise ValueError(f"path={str(path)!r}: unknown suffix {Path(path).suffix!r}, expected "
                             f"one of {sorted(_FORMATS)} or format=")
        return fmt
    fmt = _FORMATS.get("." + str(format).lower())
    if fmt is None:
        raise ValueError(f"format={format!r} is unknown, expected one of "
                         f"{sorted({k[1:] for k in _FORMATS})}")
    return fmt


def _select_modes(table, modes):
    if isinstance(modes, (str, int)):
        modes = [modes]
    chosen = []
    for m in modes:
        if isinstance(m, str) and m in table.names:
            chosen.append(m)
        elif isinstance(m, int) and not isinstance(m, bool) and 0 <= m < table.n_modes:
            chosen.append(table.names[m])
        else:
            raise ValueError(f"modes: {m!r} is neither a mode name nor a 0-based index < "
                             f"{table.n_modes}; modes in the file: {', '.join(table.names)}")
    if not chosen or len(set(chosen)) != len(chosen):
        raise ValueError(f"modes={modes!r}: expected a non-empty selection without repeats")
    return table.select(chosen)


def _map_points(table, points):
    if not isinstance(points, dict) or not points:
        raise ValueError(f"points={points!r}: expected a non-empty dict {{node_id_or_name: name}}")
    mapping = {}
    for key, new in points.items():
        if isinstance(key, bool) or not isinstance(key, (int, str)) or str(key) not in table.points:
            known = ", ".join(table.points[:20]) + (" ..." if len(table.points) > 20 else "")
            raise ValueError(f"points: unknown node or point {key!r}; the file has {known}")
        if not isinstance(new, str) or not _NAME.fullmatch(new):
            raise ValueError(f"points: name {new!r} for {key!r} is invalid, expected 1-64 "
                             "characters from [A-Za-z0-9_]")
        mapping[str(key)] = new
    if len(set(mapping.values())) != len(mapping):
        raise ValueError(f"points: point names {list(mapping.values())} repeat")
    return table.with_points(mapping)


def _option_number(name, value, allow_zero):
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        raise ValueError(f"{name}={value!r}: expected a finite number "
                         f"{'>= 0' if allow_zero else '> 0'}")
    return float(value)


def read_modal_table(path, *, format=None, points=None, modes=None, units=None,
                     length_unit=None, mass_unit=None, damping=None, modal_mass=None,
                     direction=None, subcase=None) -> ModalTable:
    """Read a modal table (frequencies [Hz], damping, modal masses, shapes) from a file.

    Parameters
    ----------
    path : str or os.PathLike
        The file; its suffix picks the reader (see the module docstring).
    format : {"toml", "json", "csv", "uff", "unv", "op2"}, optional
        Overrides the suffix.
    points : dict, optional
        ``{node_id_or_name: point_name}``: keeps only these points, renamed, in
        this order.  Without it, points are named after the file's point names
        or node ids (as strings, e.g. ``"101"``).
    modes : sequence of str or int, optional
        Modes to keep, by name or 0-based position in the file, in this order.
    units : str, optional
        A unit system of the file, one of :data:`UNIT_SYSTEMS` (e.g. ``"SI"``,
        ``"mm-t-s"``); excludes ``length_unit`` and ``mass_unit``.
    length_unit : {"m", "mm", "cm", "in", "ft"}, optional
        Length unit of the file's shapes (default m).
    mass_unit : {"kg", "t", "g", "lb", "slinch", "slug"}, optional
        Mass unit of the file's modal masses (default kg).
    damping : float, optional
        [-] modal damping ratio for elastic modes whose file gives none (UFF: 0 = none);
        rigid-body modes (f = 0) get 0, as :class:`~symrail.components.ModalBody` needs.
        Not given: such modes are left undamped and a warning says how many.
    modal_mass : float, optional
        Modal mass (file units) for modes whose file gives none (e.g. ``1.0`` for
        mass-normalised shapes); without it such modes are an error.
    direction : {"x", "y", "z", "-x", "-y", "-z", 1, 2, 3, -1, -2, -3}, optional
        UFF and OP2 only: the vertical (positive up) translation component of
        the nodal shapes; default ``"z"`` (dof 3).
    subcase : int, optional
        OP2 only: the subcase with the eigenvectors (needed if there are several).

    Returns
    -------
    ModalTable
        In SI units: shapes [m per unit q], modal masses [kg] (or [kg m^2]).

    Raises
    ------
    ModalFileError
        (a ValueError) for a malformed file; names the file and the record.
    ValueError
        For an invalid argument.
    ImportError
        For an OP2 file when pyNastran is missing (``pip install symrail[nastran]``).
    """
    fmt = _format(path, format)
    length, mass = _unit_factors(units, length_unit, mass_unit)
    unset = damping is None
    damping = 0.0 if unset else _option_number("damping", damping, allow_zero=True)
    token = _DEFAULTED.set([] if unset else None)
    try:
        table = _read(path, fmt, damping, modal_mass, direction, subcase, modes, points,
                      length, mass)
    finally:
        defaulted = _DEFAULTED.get()
        _DEFAULTED.reset(token)
    if defaulted:
        import warnings
        from ._checks import _entry
        entry, level = _entry("read_modal_table")
        warnings.warn(f"{entry}: {path}: {len(defaulted)} elastic mode(s) have no damping "
                      f"ratio in the file and are left undamped (zeta = 0); pass damping=0.02 "
                      f"(say) to give them one, or damping=0.0 to say undamped is meant",
                      UserWarning, stacklevel=level)
    return table


def _read(path, fmt, damping, modal_mass, direction, subcase, modes, points, length, mass):
    if modal_mass is not None:
        modal_mass = _option_number("modal_mass", modal_mass, allow_zero=False)
    if fmt in ("uff", "op2"):
        from symrail import modal_op2, modal_uff
        reader = modal_uff.read_uff if fmt == "uff" else modal_op2.read_op2
        extra = {"direction": "z" if direction is None else direction}
        if fmt == "op2":
            extra["subcase"] = subcase
        elif subcase is not None:
            raise ValueError(f"subcase={subcase!r} applies to OP2 files only")
        table = reader(path, damping=damping, modal_mass=modal_mass, **extra)
    else:
        if direction is not None or subcase is not None:
            raise ValueError(f"direction={direction!r}/subcase={subcase!r} apply to UFF and OP2 "
                             f"files only; a {fmt.upper()} table holds vertical values already")
        reader = {"toml": _read_toml, "json": _read_json, "csv": _read_csv}[fmt]
        table = reader(path, damping, modal_mass)
    if modes is not None:
        table = _select_modes(table, modes)
    if points is not None:
        table = _map_points(table, points)
    return ModalTable(table.names, table.frequencies, table.damping,
                      table.modal_masses * (mass * length ** 2), table.points,
                      table.shapes * length, table.source, table.rotations)


def _mode_records(table):
    return [{"name": n, "f": float(f), "zeta": float(z), "modal_mass": float(m),
             "phi": {p: float(v) for p, v in zip(table.points, table.shapes[:, i])}}
            for i, (n, f, z, m) in enumerate(zip(table.names, table.frequencies,
                                                 table.damping, table.modal_masses))]


def write_modal_table(table, path, *, format=None, node_ids=None, direction="z") -> None:
    """Write ``table`` (SI values as held) to CSV, JSON, TOML or UFF for a later read.

    Parameters
    ----------
    table : ModalTable
        The table; its mode and point names must match ``[A-Za-z0-9_]{1,64}``.
    path : str or os.PathLike
        Output file; the suffix picks the format unless ``format`` is given.
    format : {"toml", "json", "csv", "uff", "unv"}, optional
        Overrides the suffix.
    node_ids : dict, optional
        UFF only: ``{point: node id (int)}``; needed unless every point name is
        a node number such as ``"101"``.
    direction : str or int
        UFF only: the component that receives the vertical shape (default z).

    Floats are written with ``repr`` (exact round trip) except in UFF, whose
    dataset 55 holds 6 significant digits.
    """
    if not isinstance(table, ModalTable):
        raise TypeError(f"table: expected a ModalTable, got {type(table).__name__}")
    for kind, names in (("mode", table.names), ("point", table.points)):
        bad = [n for n in names if not _NAME.fullmatch(n)]
        if bad:
            raise ValueError(f"table: {kind} names {bad} cannot be written, expected "
                             "[A-Za-z0-9_]{1,64}")
    fmt = _format(path, format)
    if fmt == "op2":
        raise ValueError("format='op2': writing Nastran OP2 files is not supported")
    if fmt == "uff":
        from symrail import modal_uff
        modal_uff.write_uff(table, path, node_ids=node_ids, direction=direction)
        return
    if node_ids is not None:
        raise ValueError(f"node_ids applies to UFF files only, not {fmt.upper()}")
    if fmt == "json":
        text = json.dumps({"source": table.source, "modes": _mode_records(table)}, indent=1)
    elif fmt == "toml":
        lines = ["# symrail modal table: f [Hz], zeta [-], modal_mass [kg or kg m^2], "
                 "phi [m per unit q]"]
        for rec in _mode_records(table):
            phi = ", ".join(f"{p} = {v!r}" for p, v in rec["phi"].items())
            lines += ["", "[[modes]]", f'name = "{rec["name"]}"', f"f = {rec['f']!r}",
                      f"zeta = {rec['zeta']!r}", f"modal_mass = {rec['modal_mass']!r}",
                      f"phi = {{ {phi} }}"]
        text = "\n".join(lines)
    else:
        clash = sorted(set(table.points) & set(_CSV_FIXED))
        if clash:
            raise ValueError(f"table: point names {clash} clash with the CSV columns {_CSV_FIXED}")
        rows = ["# symrail modal table: f_hz [Hz], zeta [-], modal_mass [kg or kg m^2], "
                "point columns [m per unit q]", ",".join(_CSV_FIXED + table.points)]
        for i, name in enumerate(table.names):
            values = (table.frequencies[i], table.damping[i], table.modal_masses[i],
                      *table.shapes[:, i])
            rows.append(",".join([name] + [repr(float(v)) for v in values]))
        text = "\n".join(rows)
    Path(path).write_text(text + "\n", encoding="utf-8")
