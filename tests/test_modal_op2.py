"""Nastran OP2 files written by Nastran itself (issue 6), read through pyNastran.

The files in tests/data/nastran come from pyyeti's test data (BSD-3-Clause, see
LICENSE-pyyeti.txt and README.md there): NX Nastran runs of 2016, in-lbf-s units.
Reference values come from two places independent of pyNastran and of symrail:
the eigenvalue tables Nastran printed in its .out listing (the *.f06 excerpts) and
the eigenvector records read straight from the binary file by tests/nastran_raw.py.
The pyNastran tests skip where the optional extra is not installed (pyNastran 1.4
needs numpy < 2); .ci/run runs this file in a second environment that has it.
"""

import os
import struct
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nastran_raw
from symrail.modal import ModalFileError, read_modal_table

DATA = Path(__file__).resolve().parent / "data" / "nastran"
ASSEMBLE = DATA / "assemble.op2"       # SEMFREQ system modes: 54 modes, 35 grids, 6 rigid
INBOARD = DATA / "inboard.op2"         # SOL 103: 3 modes at grids 4 and 16, no LAMA table
SLINCH = 0.45359237 * 9.80665 / 0.0254  # [kg] 1 lbf s^2/in (international pound, standard g)
INCH = 0.0254                           # [m]
N_RIGID = 6


def needs_pynastran():
    """Skip without a working pyNastran (1.3.x installs beside numpy 2 but fails to import)."""
    try:
        import pyNastran.op2.op2  # noqa: F401
    except ImportError as exc:
        if os.environ.get("SYMRAIL_REQUIRE_NASTRAN"):    # set by .ci/run's Nastran leg
            raise
        pytest.skip(f"optional extra symrail[nastran] not usable here: {exc}")


def test_test_data_binary_records_agree_with_the_printed_eigenvalues():
    # the two independent references agree with each other (no pyNastran involved)
    for op2, f06 in ((ASSEMBLE, "assemble_eigenvalues.f06"), (INBOARD, "inboard_eigenvalues.f06")):
        modes, eigns, grids, data = nastran_raw.eigenvectors(op2)
        n, lam, cycles, gen_mass = nastran_raw.f06_eigenvalues(DATA / f06)
        np.testing.assert_array_equal(modes, n)
        big = np.abs(lam) > 1.0
        np.testing.assert_allclose(eigns[big], lam[big], rtol=1e-6)        # f06 prints 7 digits
        np.testing.assert_allclose(eigns[~big], lam[~big], atol=1e-12)
        assert data.shape == (len(n), len(grids), 6) and np.all(gen_mass == 1.0)
    assert np.sum(np.abs(nastran_raw.f06_eigenvalues(DATA / "assemble_eigenvalues.f06")[1])
                  < 1e-6) == N_RIGID


def test_real_op2_frequencies_masses_and_units():
    needs_pynastran()
    table = read_modal_table(ASSEMBLE, units="in-lbf-s", damping=0.01)
    n, lam, cycles, gen_mass = nastran_raw.f06_eigenvalues(DATA / "assemble_eigenvalues.f06")
    assert table.names == tuple(f"mode_{i}" for i in n) and table.n_modes == 54
    np.testing.assert_array_equal(table.frequencies[:N_RIGID], 0.0)   # rigid round-off -> 0
    np.testing.assert_allclose(table.frequencies[N_RIGID:], cycles[N_RIGID:], rtol=1e-6)
    assert table.frequencies[N_RIGID] == pytest.approx(1.698800, rel=1e-6)
    np.testing.assert_allclose(table.modal_masses, gen_mass * SLINCH * INCH**2, rtol=1e-12)
    np.testing.assert_array_equal(table.damping[:N_RIGID], 0.0)      # rigid: no damping
    np.testing.assert_allclose(table.damping[N_RIGID:], 0.01)
    from symrail.components import ModalBody
    assert ModalBody("structure", table=table).table is table        # usable as it comes


def test_real_op2_shapes_match_the_binary_records():
    needs_pynastran()
    modes, eigns, grids, data = nastran_raw.eigenvectors(ASSEMBLE)
    table = read_modal_table(ASSEMBLE, units="in-lbf-s", damping=0.0)
    assert table.points == tuple(str(g) for g in grids) and len(grids) == 35
    np.testing.assert_allclose(table.shapes, data[:, :, 2].T * INCH, rtol=1e-6, atol=0)
    down = read_modal_table(ASSEMBLE, units="in-lbf-s", direction="-z", damping=0.0)
    np.testing.assert_array_equal(down.shapes, -table.shapes)
    side = read_modal_table(ASSEMBLE, direction="x", damping=0.0)     # file units, t1
    np.testing.assert_allclose(side.shapes, data[:, :, 0].T, rtol=1e-6, atol=0)
    # the receptance residue phi_p phi_r / m [1/kg] does not depend on the unit system
    in_file = data[:, 0, 2] * data[:, 5, 2] / 1.0 * INCH**2 / SLINCH
    si = table.phi(table.points[0]) * table.phi(table.points[5]) / table.modal_masses
    np.testing.assert_allclose(si, in_file, rtol=1e-6)


def test_real_op2_point_and_mode_selection():
    needs_pynastran()
    modes, eigns, grids, data = nastran_raw.eigenvectors(ASSEMBLE)
    table = read_modal_table(ASSEMBLE, units="in-lbf-s", points={27: "rear", 3: "front"},
                             modes=["mode_7", "mode_9"], damping=0.0)
    assert table.points == ("rear", "front") and table.names == ("mode_7", "mode_9")
    col = {g: i for i, g in enumerate(grids)}
    np.testing.assert_allclose(table.phi("front"), data[[6, 8], col[3], 2] * INCH, rtol=1e-6)
    np.testing.assert_allclose(table.phi("rear"), data[[6, 8], col[27], 2] * INCH, rtol=1e-6)
    with pytest.raises(ValueError, match="999"):
        read_modal_table(ASSEMBLE, points={999: "nowhere"})


def test_real_op2_without_eigenvalue_table_needs_modal_mass():
    needs_pynastran()
    with pytest.raises(ModalFileError, match=r"inboard\.op2: eigenvalues: .*modal_mass=1\.0"):
        read_modal_table(INBOARD)
    table = read_modal_table(INBOARD, units="in-lbf-s", modal_mass=1.0, damping=0.0)
    n, lam, cycles, gen_mass = nastran_raw.f06_eigenvalues(DATA / "inboard_eigenvalues.f06")
    np.testing.assert_allclose(table.frequencies, cycles, rtol=1e-6)
    assert table.points == ("4", "16")


def test_real_op2_carbody_in_a_model_matches_a_modal_solve_in_file_units():
    """Transmissibility x_r / z of the Nastran structure on one spring: symrail in SI against
    a direct solve in the file's own units (in, lbf, s) from the binary records."""
    needs_pynastran()
    from symrail.codegen import build
    from symrail.components import Input, ModalBody, Spring
    from symrail.model import Model
    from symrail.outputs import Displacement
    keep = list(range(N_RIGID, N_RIGID + 6))                       # six elastic modes
    table = read_modal_table(ASSEMBLE, units="in-lbf-s", points={3: "p", 27: "r"},
                             modes=keep, damping=0.0)
    k_si = 2.0e5                                                    # [N/m], the test's choice
    model = Model("nastran_on_spring")
    model.add(ModalBody("structure", table=table), Input("z"),
              Spring("mount", a="structure.p", b="z", k=k_si),
              Displacement("x_r", at="structure.r"))
    f = np.linspace(0.5, 30.0, 60)
    got = build(model).frf(f)[0, 0]
    modes, eigns, grids, data = nastran_raw.eigenvectors(ASSEMBLE)
    col = {g: i for i, g in enumerate(grids)}
    phi_p, phi_r = data[keep, col[3], 2], data[keep, col[27], 2]
    k_file = k_si * INCH / (0.45359237 * 9.80665)                    # [lbf/in]
    omega2 = eigns[keep]
    want = []
    for w in 2 * np.pi * f:                                         # unit generalised masses
        a = np.diag(omega2 - w**2) + k_file * np.outer(phi_p, phi_p)
        want.append(phi_r @ np.linalg.solve(a, k_file * phi_p))
    np.testing.assert_allclose(got, want, rtol=1e-5)


# --- OP2 files the tests write, and damaged files ---------------------------------------

def test_op2_the_test_writes_gives_its_own_modes(tmp_path):
    needs_pynastran()
    rng = np.random.default_rng(20261213)
    f = np.sort(rng.uniform(1.0, 60.0, 54 - N_RIGID))                      # [Hz], test's data
    lam = np.r_[0.0, -3e-7, 2e-8, 0.0, 1e-9, 0.0, (2 * np.pi * f) ** 2]
    t3 = rng.normal(size=(54, 35))
    path = tmp_path / "written.op2"
    nastran_raw.rewrite_modes(ASSEMBLE, path, lam, t3, generalized_mass=2.5)
    table = read_modal_table(path, damping=0.03)
    np.testing.assert_array_equal(table.frequencies[:N_RIGID], 0.0)
    np.testing.assert_allclose(table.frequencies[N_RIGID:], f, rtol=1e-6)  # float32 in the file
    np.testing.assert_allclose(table.modal_masses, 2.5)                     # from LAMA, not 1
    np.testing.assert_allclose(table.shapes, t3.T, rtol=1e-6, atol=1e-7)
    lam[8] = -50.0                                                         # not a rigid mode
    nastran_raw.rewrite_modes(ASSEMBLE, path, lam, t3, generalized_mass=2.5)
    with pytest.raises(ModalFileError, match=r"written\.op2: eigenvectors\[1\] mode 9: "
                                             r"eigenvalue -50\.0 .*negative"):
        read_modal_table(path)


def damaged_files(tmp_path):
    """(file, the record the message must name, what it must say); the record numbers and
    byte offsets come from the independent record walk of tests/nastran_raw.py."""
    good = ASSEMBLE.read_bytes()
    starts = [off - 4 for off, _ in nastran_raw._with_offsets(good)]   # 4-byte markers
    k = next(i for i, start in enumerate(starts) if start > 60000) - 1  # record cut at 60000
    cut = f"record {k + 1} \\(byte {starts[k]}\\)"
    second = f"record 2 \\(byte {starts[1]}\\)"
    n2 = starts[2] - starts[1] - 8                                   # record 2's length
    end2 = starts[2] - 4                                             # its closing marker
    cases = {"truncated.op2": (good[:60000], cut, "past the end"),
             "cut.op2": (good[:starts[k] + 2], cut, "inside a length"),
             "text.op2": (b"GRID, 1, , 0.0, 0.0, 0.0\n", r"record 1 \(byte 0\)", "not a binary"),
             "empty.op2": (b"", r"record 1 \(byte 0\)", "not a binary"),
             "marker.op2": (good[:end2] + b"\x05" + good[end2 + 1:], second,
                            rf"markers differ \({n2} .* 5 after\)")}
    for name, (data, where, what) in cases.items():
        (tmp_path / name).write_bytes(data)
        yield tmp_path / name, where, what


def test_damaged_op2_files_name_the_record(tmp_path):
    from symrail.modal_op2 import check_records
    check_records(ASSEMBLE)                                                # a sound file passes
    for path, where, what in damaged_files(tmp_path):
        with pytest.raises(ModalFileError, match=rf"{path.name}: {where}: .*{what}"):
            check_records(path)


def test_damaged_op2_files_through_read_modal_table(tmp_path):
    needs_pynastran()
    for path, where, what in damaged_files(tmp_path):
        with pytest.raises(ModalFileError, match=rf"{path.name}: {where}: .*{what}"):
            read_modal_table(path)
    with pytest.raises(FileNotFoundError, match="nothere.op2"):
        read_modal_table(tmp_path / "nothere.op2")


def test_big_endian_record_markers(tmp_path):
    # the same records with big-endian markers; a file over 64 MiB whose opening marker
    # 00 00 00 04 would also read as a plausible little-endian length (67108864)
    from symrail.modal_op2 import check_records
    good = ASSEMBLE.read_bytes()
    big = b"".join(struct.pack(">i", len(rec)) + rec + struct.pack(">i", len(rec))
                   for _, rec in nastran_raw._with_offsets(good))
    (tmp_path / "big_endian.op2").write_bytes(big)
    check_records(tmp_path / "big_endian.op2")
    starts = [off - 4 for off, _ in nastran_raw._with_offsets(good)]
    end = starts[3] - 4                                    # record 3's closing marker
    damaged = big[:end] + struct.pack(">i", 5) + big[end + 4:]
    (tmp_path / "damaged.op2").write_bytes(damaged)
    with pytest.raises(ModalFileError, match=rf"damaged\.op2: record 3 \(byte {starts[2]}\): "
                                             r"length markers differ .* 5 after"):
        check_records(tmp_path / "damaged.op2")
    n = 70 * 2**20
    huge = (struct.pack(">i", 4) + b"\0\0\0\3" + struct.pack(">i", 4)
            + struct.pack(">i", n) + bytes(n) + struct.pack(">i", n))
    (tmp_path / "huge.op2").write_bytes(huge)
    check_records(tmp_path / "huge.op2")


@settings(derandomize=True, max_examples=150, deadline=None)
@given(lengths=st.lists(st.integers(0, 40), min_size=1, max_size=12),
       order=st.sampled_from("<>"), cut=st.floats(0.0, 1.0, exclude_max=True))
def test_record_check_property(lengths, order, cut):
    """Any sequence of Fortran records (the first 4 bytes long) passes; the file cut at any
    byte passes at a record boundary and otherwise names the record the cut falls in."""
    import tempfile

    from symrail.modal_op2 import check_records
    payloads = [b"\0\0\0\3"] + [bytes(range(n)) for n in lengths]
    recs = [struct.pack(order + "i", len(p)) + p + struct.pack(order + "i", len(p))
            for p in payloads]
    starts = np.cumsum([0] + [len(r) for r in recs])            # record k starts at starts[k]
    data = b"".join(recs)
    n = max(int(cut * len(data)), 12)                          # keep the opening record
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "records.op2"
        path.write_bytes(data)
        check_records(path)
        path.write_bytes(data[:n])
        if n in starts:
            check_records(path)
        else:
            k = int(np.searchsorted(starts, n, side="right")) - 1
            with pytest.raises(ModalFileError, match=rf"record {k + 1} \(byte {starts[k]}\)"):
                check_records(path)
