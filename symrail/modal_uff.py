"""Universal file (UFF/UNV) modal data through ``pyuff``.

Reading uses the node datasets 15 or 2411 (optional: when present, every
node of the mode shapes must be one of them) and every dataset 55 with
analysis type 2 (normal mode), real data, data characteristic 2 (3 DOF
translation) or 3 (6 DOF): record 8 gives the frequency [Hz], the modal mass
and the modal viscous damping ratio; records 9/10 the nodal values, of which
the ``direction`` component (r3 for z) is the vertical shape.  Points are
named after the node numbers (``"101"``).  A modal mass of 0 means "not
given" (the ``modal_mass=`` option then applies) and a damping ratio of 0
means "none" (``damping=`` applies).  Modes are named after ID line 4 (the
load case name, where :func:`write_uff` puts the mode name) when every mode
has a distinct valid name there, otherwise ``mode_<mode number>``.

Dataset 164 (units) is not interpreted: the units are stated in the call of
:func:`symrail.modal.read_modal_table`.  Dataset 55 stores numbers as
``E13.5`` (6 significant digits), so a written table reads back to ~5e-6.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyuff

from symrail.modal import ModalFileError, _build, _default_damping, _mode_values, _NAME

__all__ = ["read_uff", "write_uff", "component"]

_AXES = {"x": 1, "y": 2, "z": 3}


def component(direction):
    """(0-based translation index, sign) of ``direction`` ("z", "-y", 3, -2, ...)."""
    value = direction
    if isinstance(direction, str):
        sign = -1 if direction.startswith("-") else 1
        value = sign * _AXES.get(direction.lstrip("+-").lower(), 0)
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
            or abs(int(value)) not in (1, 2, 3):
        raise ValueError(f"direction={direction!r}: expected 'x', 'y', 'z' (optionally with a "
                         "sign, e.g. '-y') or a translation dof 1, 2, 3 (or -1, -2, -3)")
    return abs(int(value)) - 1, (1 if value > 0 else -1)


def _datasets(uff, path):
    """Datasets (index, type, dict) of the file, each read separately."""
    sets = []
    for i, kind in enumerate(uff.get_set_types()):
        if int(kind) not in (15, 2411, 55):
            continue
        try:
            sets.append((i, int(kind), uff.read_sets(i)))
        except Exception as exc:  # pyuff raises bare Exception for malformed records
            raise ModalFileError(path, f"dataset {int(kind)} (set index {i})",
                                 f"cannot be read by pyuff: {exc}") from None
    return sets


def read_uff(path, *, damping, modal_mass, direction):
    """Modal table (file units) from the universal file ``path``; see the module docstring."""
    axis, sign = component(direction)
    if not Path(path).is_file():
        raise FileNotFoundError(f"path={str(path)!r}: no such file")
    try:
        uff = pyuff.UFF(str(path))
    except Exception as exc:  # pyuff raises bare Exception for unreadable files
        raise ModalFileError(path, "file", f"not a universal file: {exc}") from None
    sets = _datasets(uff, path)
    known = set()
    for _, kind, dset in sets:
        if kind in (15, 2411):
            known.update(int(n) for n in np.atleast_1d(dset["node_nums"]))
    records = []
    for i, kind, dset in sets:
        if kind != 55 or int(dset.get("analysis_type", 0)) != 2:
            continue
        where = f"dataset 55 (set index {i}, mode {dset.get('mode_n')})"
        if int(dset["data_type"]) != 2:
            raise ModalFileError(path, where, "complex mode shapes are not supported")
        if int(dset["data_ch"]) not in (2, 3):
            raise ModalFileError(path, where, f"data characteristic {dset['data_ch']}, expected "
                                              "2 (3 DOF translation) or 3 (6 DOF)")
        nodes = [int(n) for n in np.atleast_1d(dset["node_nums"])]
        if len(set(nodes)) != len(nodes):
            raise ModalFileError(path, where, "repeated node numbers")
        if known and not set(nodes) <= known:
            missing = sorted(set(nodes) - known)[:10]
            raise ModalFileError(path, where, f"nodes {missing} are not in the node "
                                              "datasets 15/2411")
        values = sign * np.asarray(dset[f"r{axis + 1}"], dtype=float)
        numbers = [float(dset[k]) for k in ("freq", "modal_m", "modal_damp_vis")]
        if not np.all(np.isfinite(values)) or not np.all(np.isfinite(numbers)):
            raise ModalFileError(path, where, "non-finite values")
        f, m, z = numbers
        m = m if m != 0 else modal_mass
        z = z if z != 0 else _default_damping(f, damping)
        _mode_values(path, where, f, z, m)
        records.append((where, dset, dict(zip(nodes, values)), f, z, m))
    if not records:
        raise ModalFileError(path, "datasets", "no dataset 55 with analysis type 2 (normal mode)")
    points = list(records[0][2])
    for where, _, shape, *_ in records[1:]:
        if set(shape) != set(points):
            raise ModalFileError(path, where, "its nodes differ from those of the first mode")
    labels = [str(rec[1].get("id4", "")).strip() for rec in records]
    if len(set(labels)) != len(labels) or not all(_NAME.fullmatch(s) for s in labels):
        labels = [f"mode_{rec[1].get('mode_n', k + 1)}" for k, rec in enumerate(records)]
        if len(set(labels)) != len(labels):
            labels = [f"mode_{k + 1}" for k in range(len(records))]
    shapes = np.array([[rec[2][p] for rec in records] for p in points])
    return _build(path, labels, [r[3] for r in records], [r[4] for r in records],
                  [r[5] for r in records], [str(p) for p in points], shapes)


def write_uff(table, path, *, node_ids=None, direction="z"):
    """Write ``table`` as datasets 55 (normal mode, 3 DOF displacement) to ``path``.

    Parameters
    ----------
    table : ModalTable
        The table (values written as held, normally SI).
    path : str or os.PathLike
        Output file (replaced if it exists).
    node_ids : dict, optional
        ``{point: node id}``; default: the point names, which must then be integers.
    direction : str or int
        The translation component that holds the shape (others are written 0).
    """
    axis, sign = component(direction)
    if node_ids is None:
        if not all(p.isdigit() for p in table.points):
            raise ValueError("node_ids: UFF identifies points by integer node numbers; pass "
                             f"node_ids={{point: id}} for the points {table.points}")
        node_ids = {p: int(p) for p in table.points}
    if not isinstance(node_ids, dict) or set(node_ids) != set(table.points):
        raise ValueError(f"node_ids={node_ids!r}: expected a dict with every point of the table "
                         f"{table.points}")
    nodes = [node_ids[p] for p in table.points]
    if any(isinstance(n, bool) or not isinstance(n, int) or n <= 0 for n in nodes) \
            or len(set(nodes)) != len(nodes):
        raise ValueError(f"node_ids={node_ids!r}: expected distinct positive integers")
    sets = []
    for i, name in enumerate(table.names):
        r = [np.zeros(len(nodes)) for _ in range(3)]
        r[axis] = sign * table.shapes[:, i]
        sets.append(pyuff.prepare_55(
            id1="symrail modal table", id2=str(table.source)[:80] or "NONE", id3="NONE",
            id4=name, id5="NONE", model_type=1, analysis_type=2, data_ch=2,
            spec_data_type=8, data_type=2, n_data_per_node=3, r1=r[0], r2=r[1], r3=r[2],
            load_case=1, mode_n=i + 1, freq=float(table.frequencies[i]),
            modal_m=float(table.modal_masses[i]), modal_damp_vis=float(table.damping[i]),
            modal_damp_his=0.0, node_nums=np.array(nodes)))
    pyuff.UFF(str(path)).write_sets(sets, mode="overwrite")
