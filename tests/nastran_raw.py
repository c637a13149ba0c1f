"""An independent reader of the eigenvector records of a Nastran OP2 file, for the tests.

Written from the OP2 record layout, not from pyNastran: the file is a sequence of
Fortran unformatted records (int32 length, payload, int32 length, little-endian); a
table starts with an 8-character name record; in an OUGV1 table each mode is a
146-word header record (word 2 = table code 7 for eigenvectors, word 5 = mode number,
word 6 = eigenvalue as float32) followed by a data record of 8 words per grid
(10 * grid id + device code, grid type, t1, t2, t3, r1, r2, r3 as float32).  Only the
first OUGV1 table (the first superelement) is read.
"""

import struct
from pathlib import Path

import numpy as np


def records(path):
    """The payloads of the Fortran records of ``path``."""
    for _, payload in _with_offsets(Path(path).read_bytes()):
        yield payload


def eigenvectors(path):
    """``(modes, eigenvalues, grids, data[mode, grid, t1..r3])`` of the first OUGV1 table."""
    modes, eigns, grids, data = [], [], None, []
    inside, header = False, None
    for rec in records(path):
        if len(rec) == 8 and rec[:1].isalpha():            # a table name
            if inside and modes and rec != b"OUGV1   ":
                break
            inside = rec == b"OUGV1   "
            continue
        if not inside or len(rec) <= 4:                    # markers and keys
            continue
        words = np.frombuffer(rec, "<i4")
        if len(rec) == 584 and words[1] % 1000 == 7:       # the 146-word header of a mode
            header = int(words[4]), float(np.frombuffer(rec[20:24], "<f4")[0])
        elif header is not None and len(rec) % 32 == 0:    # 8 words per grid
            modes.append(header[0])
            eigns.append(header[1])
            grids = words.reshape(-1, 8)[:, 0] // 10
            data.append(np.frombuffer(rec, "<f4").reshape(-1, 8)[:, 2:].astype(float))
            header = None
    return np.array(modes), np.array(eigns), grids, np.array(data)


def f06_eigenvalues(path):
    """Rows of a printed REAL EIGENVALUES table: ``(mode, eigenvalue, cycles, gen. mass)``."""
    rows = [line.split() for line in Path(path).read_text().splitlines()
            if not line.startswith("$")]
    table = np.array([[float(v) for v in row] for row in rows if row])
    return table[:, 0].astype(int), table[:, 2], table[:, 4], table[:, 5]


def _with_offsets(data):
    """``(offset, payload)`` of every record of the bytes ``data``."""
    i = 0
    while i < len(data):
        (n,) = struct.unpack("<i", data[i:i + 4])
        (end,) = struct.unpack("<i", data[i + 4 + n:i + 8 + n])
        assert end == n, f"record at byte {i}: length {n} then {end}"
        yield i + 4, data[i + 4:i + 4 + n]
        i += 8 + n


def rewrite_modes(template, out, eigenvalues, t3, generalized_mass):
    """Write ``out``: the OP2 file ``template`` with its real modes replaced, in place.

    Every LAMA data record (7 words per mode: mode, order, eigenvalue, radians, cycles,
    generalised mass, generalised stiffness) and every eigenvector (table code 7) OUGV1
    header and data record get ``eigenvalues`` [(rad/s)^2], ``generalized_mass`` and the
    vertical translation ``t3[mode, grid]``; record lengths and everything else stay.
    """
    data = bytearray(Path(template).read_bytes())
    lam = np.asarray(eigenvalues, dtype="<f4")
    n_modes = len(lam)
    table, header = None, None
    for off, rec in _with_offsets(bytes(data)):
        if len(rec) == 8 and rec[:1].isalpha():
            table = rec
            continue
        if len(rec) <= 4:
            continue
        if table == b"LAMA    " and len(rec) == 28 * n_modes:
            rows = np.frombuffer(rec, "<f4").reshape(n_modes, 7).copy()
            omega = np.sqrt(np.abs(lam))
            rows[:, 2], rows[:, 3], rows[:, 4] = lam, omega, omega / (2 * np.pi)
            rows[:, 5], rows[:, 6] = generalized_mass, generalized_mass * lam
            data[off:off + len(rec)] = rows.tobytes()
        elif table == b"OUGV1   " and len(rec) == 584:
            words = np.frombuffer(rec, "<i4")
            header = int(words[4]) if words[1] % 1000 == 7 else None
            if header is not None:
                data[off + 20:off + 24] = lam[header - 1].tobytes()
        elif table == b"OUGV1   " and header is not None and len(rec) % 32 == 0:
            rows = np.frombuffer(rec, "<f4").reshape(-1, 8).copy()
            rows[:, 4] = t3[header - 1]
            data[off:off + len(rec)] = rows.tobytes()
            header = None
    Path(out).write_bytes(bytes(data))
