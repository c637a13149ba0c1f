"""Nastran OP2 modal data through pyNastran (optional extra ``symrail[nastran]``).

The eigenvectors of one subcase (``op2.eigenvectors[subcase]``, a real
eigenvector table: ``data[mode, node, t1..r3]``) give the shapes; the
``direction`` translation (t3 for z) is the vertical shape at each grid,
named after its id (``"101"``).  The eigenvalue table (LAMA,
``op2.eigenvalues``) whose mode numbers and eigenvalues match the
eigenvectors gives the generalised masses (1 for Nastran's default mass
normalisation); without such a table ``modal_mass=`` must be given.  The
frequency is ``f = sqrt(lambda) / (2 pi)`` [Hz] from the eigenvalue lambda
[(rad/s)^2].  Nastran's rigid-body modes come out with eigenvalues of
round-off size and either sign (e.g. -1.7e-8 and 4.7e-9); every
``|lambda| < (2 pi 0.1 Hz)^2`` is taken as a rigid-body mode, f = 0 exactly,
and a more negative eigenvalue is an error.
OP2 files have no modal damping: ``damping=`` applies to every elastic mode;
rigid-body modes (f = 0) get none, as :class:`symrail.components.ModalBody` requires.
Modes are named ``mode_<Nastran mode number>``.

Before pyNastran sees the file, :func:`check_records` walks its Fortran record
markers, so a truncated or damaged file is reported with the record and byte
where it goes wrong.  Tested on files written by NX Nastran
(``tests/data/nastran``) and on copies of them with the tests' own modes.
"""

from __future__ import annotations

import math
import os
import struct

import numpy as np

from symrail.modal import ModalFileError, _build, _default_damping, _mode_values
from symrail.modal_uff import component

__all__ = ["read_op2", "check_records", "table_from_op2"]

_RIGID_LAMBDA = (2 * math.pi * 0.1) ** 2   # [(rad/s)^2] tolerance for a rigid-body mode


def _byte_order(first):
    """``">"`` or ``"<"``: the order in which the opening record of an OP2 file, 4 or 8 bytes
    long (pyNastran's rule), has equal length markers on both sides; else None."""
    for order in "><":
        if len(first) < 4:
            return None
        (n,) = struct.unpack(order + "i", first[:4])
        if n in (4, 8) and len(first) >= n + 8 and first[n + 4:n + 8] == first[:4]:
            return order
    return None


def check_records(path):
    """Check that ``path`` is a sequence of Fortran records, as every OP2 file is.

    Each record is a 4-byte length, the payload and the same length again, in one byte
    order for the whole file.  pyNastran's own messages for a damaged file do not say
    where it is damaged; this check names the record and the byte.

    Raises
    ------
    ModalFileError
        Naming the first record whose length markers are wrong.
    """
    size = os.path.getsize(path)
    with open(path, "rb") as fh:
        order = _byte_order(fh.read(16))
        if order is None:
            raise ModalFileError(path, "record 1 (byte 0)", "not a binary OP2 file (it does "
                                 "not open with a 4- or 8-byte Fortran record)")
        offset, number = 0, 1
        while offset < size:
            fh.seek(offset)
            marker = fh.read(4)
            where = f"record {number} (byte {offset})"
            if len(marker) < 4:
                raise ModalFileError(path, where, f"file ends inside a length marker "
                                     f"({size} bytes)")
            (n,) = struct.unpack(order + "i", marker)
            if n < 0:
                raise ModalFileError(path, where, f"negative record length {n}: the file is "
                                     f"damaged")
            if offset + 8 + n > size:
                raise ModalFileError(path, where, f"length {n} runs past the end of the file "
                                     f"({size} bytes): the file is truncated or damaged")
            fh.seek(offset + 4 + n)
            (end,) = struct.unpack(order + "i", fh.read(4))
            if end != n:
                raise ModalFileError(path, where, f"length markers differ ({n} before the "
                                     f"payload, {end} after): the file is damaged")
            offset, number = offset + 8 + n, number + 1


def _load(path):
    try:
        from pyNastran.op2.op2 import read_op2 as _pynastran_read_op2
    except ImportError as exc:
        raise ImportError("reading Nastran OP2 files needs the optional dependency pyNastran: "
                          f"pip install symrail[nastran]  (import failed: {exc})") from exc
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no such OP2 file: {path}")
    check_records(path)
    try:
        return _pynastran_read_op2(str(path), build_dataframe=False, debug=None, log=None)
    except Exception as exc:  # pyNastran raises many types for a malformed file
        raise ModalFileError(path, "file", f"pyNastran cannot read it: {exc}") from None


def read_op2(path, *, damping, modal_mass, direction, subcase=None):
    """Modal table (file units) from the OP2 file ``path``; see the module docstring."""
    return table_from_op2(_load(path), path, damping=damping, modal_mass=modal_mass,
                          direction=direction, subcase=subcase)


def _generalized_masses(op2, modes, eigns):
    """Generalised masses of ``modes`` from the matching eigenvalue table, or None."""
    for table in getattr(op2, "eigenvalues", {}).values():
        if not hasattr(table, "generalized_mass"):
            continue
        numbers = [int(n) for n in np.asarray(table.mode)]
        if not set(modes) <= set(numbers):
            continue
        idx = [numbers.index(n) for n in modes]
        lam = np.asarray(table.eigenvalues, dtype=float)[idx]
        if np.allclose(lam, eigns, rtol=1e-5, atol=1e-6 * max(1.0, np.max(np.abs(eigns)))):
            return np.asarray(table.generalized_mass, dtype=float)[idx], lam
    return None


def table_from_op2(op2, path, *, damping, modal_mass, direction, subcase=None):
    """Modal table (file units) from a loaded pyNastran ``OP2`` object.

    Parameters
    ----------
    op2 : pyNastran.op2.op2.OP2
        Loaded results (or an object with the same ``eigenvectors`` and
        ``eigenvalues`` attributes).
    path : str or os.PathLike
        The file name, for messages and the table's source.
    damping : float
        [-] modal damping ratio of every mode.
    modal_mass : float or None
        Generalised mass (file units) when the file has no matching eigenvalue table.
    direction : str or int
        The vertical translation component (see :func:`symrail.modal_uff.component`).
    subcase : int, optional
        Key of ``op2.eigenvectors``; needed when there are several.
    """
    axis, sign = component(direction)
    vectors = getattr(op2, "eigenvectors", {})
    if not vectors:
        raise ModalFileError(path, "eigenvectors", "no eigenvector results (SOL 103 with "
                                                   "DISPLACEMENT(PLOT) output?)")
    if subcase is None:
        if len(vectors) > 1:
            raise ModalFileError(path, "eigenvectors", f"several subcases {list(vectors)}; "
                                                       "pass subcase=")
        subcase = next(iter(vectors))
    if subcase not in vectors:
        raise ValueError(f"subcase={subcase!r} is not in the file; subcases: {list(vectors)}")
    where = f"eigenvectors[{subcase!r}]"
    vec = vectors[subcase]
    data = np.asarray(vec.data)
    if np.iscomplexobj(data):
        raise ModalFileError(path, where, "complex eigenvectors are not supported")
    modes = [int(n) for n in np.asarray(vec.modes)]
    eigns = np.asarray(vec.eigns, dtype=float)
    nodes = [int(n) for n in np.asarray(vec.node_gridtype)[:, 0]]
    if data.ndim != 3 or data.shape[:2] != (len(modes), len(nodes)) or data.shape[2] < 3:
        raise ModalFileError(path, where, f"data has shape {data.shape}, expected "
                                          f"({len(modes)} modes, {len(nodes)} nodes, 6)")
    if len(set(modes)) != len(modes) or len(set(nodes)) != len(nodes):
        raise ModalFileError(path, where, "repeated mode or node numbers")
    shapes = sign * data[:, :, axis].astype(float).T
    found = _generalized_masses(op2, modes, eigns)
    if found is None:
        if modal_mass is None:
            raise ModalFileError(path, "eigenvalues", "no eigenvalue table (LAMA) matching the "
                                 "eigenvectors; pass modal_mass=1.0 if the modes are "
                                 "mass-normalised")
        masses = np.full(len(modes), modal_mass)
    else:
        masses, eigns = found
    if not (np.all(np.isfinite(shapes)) and np.all(np.isfinite(eigns))
            and np.all(np.isfinite(masses))):
        raise ModalFileError(path, where, "non-finite shapes, eigenvalues or masses")
    freq = []
    for n, lam, m in zip(modes, eigns, masses):
        if lam < -_RIGID_LAMBDA:
            raise ModalFileError(path, f"{where} mode {n}", f"eigenvalue {lam} (rad/s)^2 is "
                                 "negative beyond a rigid-body mode's round-off")
        freq.append(0.0 if abs(lam) < _RIGID_LAMBDA else math.sqrt(lam) / (2 * math.pi))
        _mode_values(path, f"{where} mode {n}", freq[-1], damping, m)
    return _build(path, [f"mode_{n}" for n in modes], freq,
                  [_default_damping(fi, damping) for fi in freq],
                  list(masses), [str(n) for n in nodes], shapes)
