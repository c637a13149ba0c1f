"""Tests of symrail.modal (modal data import/export: TOML, CSV, JSON, UFF, OP2)."""

import json
import math
import os
import sys
import tomllib
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import pyuff
import scipy.linalg

from symrail import modal_op2
from symrail.modal import ModalFileError, read_modal_table, write_modal_table
from symrail.modaltable import ModalTable

REFERENCE = Path(__file__).resolve().parents[1] / "models" / "reference-vehicle.toml"
PWNED = Path("/tmp/pwned_symrail")
HOSTILE = ["__import__('os').system('touch /tmp/pwned_symrail')", "().__class__.__bases__[0]",
           "lambda: 0", "9**9**9**9", "1e999"]


def random_table(seed=1, n_modes=4, points=("a", "b", "c")):
    rng = np.random.default_rng(seed)
    return ModalTable(tuple(f"m{i}" for i in range(n_modes)),
                      np.abs(rng.normal(10, 5, n_modes)), rng.uniform(0, 0.1, n_modes),
                      rng.uniform(1, 1e4, n_modes), points,
                      rng.normal(size=(len(points), n_modes)) / 3, "random")


def chain_system(mass_factor, stiffness_factor):
    """3-mass chain (free end, grounded at mass 1): masses [kg] 1000, 800, 600, springs [N/m]
    1e6, 5e5, 2e5 (test's own data), expressed in other units by the given factors."""
    m = np.diag([1000.0, 800.0, 600.0]) * mass_factor
    k1, k2, k3 = np.array([1e6, 5e5, 2e5]) * stiffness_factor
    k = np.array([[k1 + k2, -k2, 0], [-k2, k2 + k3, -k3], [0, -k3, k3]])
    return m, k


def eigh_csv(path, m, k):
    """Write scipy's mass-normalised modes of (k, m) as a CSV modal table (modal mass 1)."""
    lam, phi = scipy.linalg.eigh(k, m)
    rows = ["mode,f_hz,zeta,modal_mass,n1,n2,n3"]
    rows += [",".join([f"q{i}", repr(math.sqrt(lam[i]) / (2 * math.pi)), "0.0", "1.0"]
                      + [repr(float(v)) for v in phi[:, i]]) for i in range(3)]
    path.write_text("\n".join(rows) + "\n")
    return lam, phi


def receptance(table, omega, p, r):
    """x_p / F_r [m/N] at omega [rad/s] from an undamped modal table."""
    w = 2 * np.pi * table.frequencies
    return float(np.sum(table.phi(p) * table.phi(r) / (table.modal_masses * (w**2 - omega**2))))


# --- readers ------------------------------------------------------------------------------

def test_reference_toml_matches_tomllib():
    table = read_modal_table(REFERENCE)
    with open(REFERENCE, "rb") as fh:   # independent parse of the same file
        modes = tomllib.load(fh)["carbody"]["modes"]
    assert table.n_modes == 8 == len(modes)
    assert table.names == tuple(m["name"] for m in modes)
    # values printed in models/reference-vehicle.toml
    assert table.names[0] == "bounce" and table.frequencies[0] == 0.0
    assert table.names[-1] == "floor_15" and table.frequencies[-1] == 27.14
    np.testing.assert_array_equal(table.frequencies, [m["f"] for m in modes])
    np.testing.assert_array_equal(table.damping, [m["zeta"] for m in modes])
    np.testing.assert_array_equal(table.modal_masses, [m["modal_mass"] for m in modes])
    for point in table.points:
        np.testing.assert_array_equal(table.phi(point), [m["phi"][point] for m in modes])
    assert table.phi("floor_centre")[2] == -1.215644   # bending_1 at floor_centre, the TOML


def test_csv_reader(tmp_path):
    path = tmp_path / "modes.csv"
    path.write_text("# a comment\n\nmode,f_hz,modal_mass,p1,p2\n"
                    "bounce, 0.0, 4e4, 1.0, 1.0\n# between\nbend,10.5,6000,-0.5,0.25\n")
    table = read_modal_table(path, damping=0.03)
    assert table.names == ("bounce", "bend") and table.points == ("p1", "p2")
    np.testing.assert_array_equal(table.frequencies, [0.0, 10.5])
    np.testing.assert_array_equal(table.damping, [0.0, 0.03])      # no zeta column; rigid: 0
    np.testing.assert_array_equal(table.modal_masses, [4e4, 6000.0])
    np.testing.assert_array_equal(table.shapes, [[1.0, -0.5], [1.0, 0.25]])


def test_excel_csv_with_byte_order_mark_and_a_semicolon_hint(tmp_path):
    # Excel's "CSV UTF-8" starts with the byte-order mark EF BB BF
    text = "mode,f_hz,zeta,modal_mass,p1\nbounce,0,0,40000,1\n"
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbf" + text.encode())
    table = read_modal_table(tmp_path / "bom.csv")
    assert table.names == ("bounce",) and table.points == ("p1",)
    doc = '{"modes": [{"name": "b", "f": 1.5, "modal_mass": 2.0, "phi": {"p": 1.0}}]}'
    (tmp_path / "bom.json").write_bytes(b"\xef\xbb\xbf" + doc.encode())
    assert read_modal_table(tmp_path / "bom.json", damping=0.0).frequencies[0] == 1.5
    toml = '[[modes]]\nname = "b"\nf = 2.5\nmodal_mass = 2.0\nphi = { p = 1.0 }\n'
    (tmp_path / "bom.toml").write_bytes(b"\xef\xbb\xbf" + toml.encode())
    assert read_modal_table(tmp_path / "bom.toml", damping=0.0).frequencies[0] == 2.5
    (tmp_path / "semi.csv").write_text(text.replace(",", ";"))
    with pytest.raises(ModalFileError, match=r"semi\.csv: line 1 \(header\): .*semicolon-sep"):
        read_modal_table(tmp_path / "semi.csv")


def test_damping_option_leaves_rigid_modes_undamped(tmp_path):
    # a free-free export: the option damps the elastic mode only, so ModalBody accepts it
    from symrail.components import ModalBody
    (tmp_path / "ff.csv").write_text("mode,f_hz,modal_mass,p\nbounce,0,2.0,1.0\nb1,9.0,2.0,1.0\n")
    (tmp_path / "ff.toml").write_text(
        '[[modes]]\nname = "bounce"\nf = 0.0\nmodal_mass = 2.0\nphi = { p = 1.0 }\n'
        '[[modes]]\nname = "b1"\nf = 9.0\nmodal_mass = 2.0\nphi = { p = 1.0 }\n')
    for name in ("ff.csv", "ff.toml"):
        table = read_modal_table(tmp_path / name, damping=0.02)
        np.testing.assert_array_equal(table.damping, [0.0, 0.02])
        assert ModalBody("body", table=table).table is table
    # a damping ratio written in the file for a rigid mode stays an error of ModalBody
    (tmp_path / "z.csv").write_text("mode,f_hz,zeta,modal_mass,p\nbounce,0,0.02,2.0,1.0\n")
    with pytest.raises(ValueError, match="rigid mode 'bounce'"):
        ModalBody("body", table=read_modal_table(tmp_path / "z.csv"))


def test_toml_decoding_error_names_the_file_offset(tmp_path):
    data = b"\xef\xbb\xbf" + b'[[modes]]\nname = "\xff"\n'      # 0xff at file byte 21
    assert data.index(b"\xff") == 21
    (tmp_path / "bad.toml").write_bytes(data)
    with pytest.raises(ModalFileError, match=r"bad\.toml: byte 21: not UTF-8"):
        read_modal_table(tmp_path / "bad.toml")


def test_json_and_toml_readers(tmp_path):
    doc = {"carbody": {"mass": 1.0, "modes": [
        {"name": "b1", "f": 3.5, "modal_mass": 2.0, "phi": {"x": 0.5, "y": -1.0}},
        {"f": 7.0, "zeta": 0.1, "modal_mass": 3.0, "phi": {"y": 2.0, "x": 1.5}}]}}
    (tmp_path / "m.json").write_text(json.dumps(doc))
    (tmp_path / "m.toml").write_text(
        '[[modes]]\nname = "b1"\nf = 3.5\nmodal_mass = 2.0\nphi = { x = 0.5, y = -1.0 }\n'
        '[[modes]]\nf = 7\nzeta = 0.1\nmodal_mass = 3.0\nphi = { y = 2.0, x = 1.5 }\n')
    for name in ("m.json", "m.toml"):
        table = read_modal_table(tmp_path / name, damping=0.01)
        assert table.names == ("b1", "mode_2") and table.points == ("x", "y")
        np.testing.assert_array_equal(table.frequencies, [3.5, 7.0])
        np.testing.assert_array_equal(table.damping, [0.01, 0.1])
        np.testing.assert_array_equal(table.shapes, [[0.5, 1.5], [-1.0, 2.0]])


def write_uff_file(path, extra_node=None):
    nodes = np.array([101, 102, 103])
    known = nodes if extra_node is None else nodes[:-1]
    ints = np.zeros(len(known), dtype=int)
    sets = [pyuff.prepare_2411(node_nums=known, def_cs=ints, disp_cs=ints, color=ints + 1,
                               x=np.arange(len(known), dtype=float), y=ints * 0.0, z=ints * 0.0)]
    for n, (f, mass, zeta) in enumerate([(4.25, 12.5, 0.02), (9.5, 7.0, 0.0)], start=1):
        sets.append(pyuff.prepare_55(
            id1="test", id2="NONE", id3="NONE", id4="NONE", id5="NONE", model_type=1,
            analysis_type=2, data_ch=2, spec_data_type=8, data_type=2, n_data_per_node=3,
            r1=np.array([1.0, 2.0, 3.0]) * n, r2=np.array([4.0, 5.0, 6.0]) * n,
            r3=np.array([7.0, 8.0, 9.0]) * n, load_case=1, mode_n=n, freq=f, modal_m=mass,
            modal_damp_vis=zeta, modal_damp_his=0.0, node_nums=nodes))
    pyuff.UFF(str(path)).write_sets(sets, mode="overwrite")


def test_uff_reader(tmp_path):
    path = tmp_path / "modes.unv"
    write_uff_file(path)
    table = read_modal_table(path, damping=0.05)
    assert table.points == ("101", "102", "103") and table.names == ("mode_1", "mode_2")
    np.testing.assert_allclose(table.frequencies, [4.25, 9.5], rtol=1e-12)
    np.testing.assert_allclose(table.modal_masses, [12.5, 7.0], rtol=1e-12)
    np.testing.assert_allclose(table.damping, [0.02, 0.05], rtol=1e-12)   # 0 in file = none
    np.testing.assert_allclose(table.shapes, [[7, 14], [8, 16], [9, 18]], rtol=1e-12)  # r3
    side = read_modal_table(path, direction="-y", points={102: "mid"}, modes=[1],
                            damping=0.05)
    np.testing.assert_allclose(side.shapes, [[-10.0]], rtol=1e-12)            # -r2, mode 2
    assert side.points == ("mid",) and side.names == ("mode_2",)


# --- round trips --------------------------------------------------------------------------

@pytest.mark.parametrize("suffix", ["csv", "json", "toml"])
def test_round_trip_exact(tmp_path, suffix):
    for table in (random_table(), read_modal_table(REFERENCE)):
        write_modal_table(table, tmp_path / f"t.{suffix}")
        assert read_modal_table(tmp_path / f"t.{suffix}") == table


def test_round_trip_uff(tmp_path):
    table = random_table(seed=7, points=("11", "12", "13"))
    write_modal_table(table, tmp_path / "t.uff")
    back = read_modal_table(tmp_path / "t.uff")
    assert back.names == table.names and back.points == table.points
    # dataset 55 stores E13.5: 6 significant digits, relative error <= 5e-6
    assert back.allclose(table, rtol=1e-5)
    named = random_table(seed=8)
    write_modal_table(named, tmp_path / "n.uff", node_ids={"a": 5, "b": 6, "c": 7}, direction=2)
    back = read_modal_table(tmp_path / "n.uff", direction="y", points={5: "a", 6: "b", 7: "c"})
    assert back.allclose(named, rtol=1e-5)
    with pytest.raises(ValueError, match="node_ids"):
        write_modal_table(named, tmp_path / "x.uff")


# --- units --------------------------------------------------------------------------------

def test_units_mm_tonne_equals_si(tmp_path):
    si = read_modal_table(REFERENCE)
    # the same modes in mm and t: phi [mm/q] = 1000 phi [m/q]; m [t mm^2/q^2] = m [kg] * 1e6/1e3
    mm = ModalTable(si.names, si.frequencies, si.damping, si.modal_masses * 1e3, si.points,
                    si.shapes * 1e3)
    write_modal_table(mm, tmp_path / "mm.csv")
    for options in ({"units": "mm-t-s"}, {"length_unit": "mm", "mass_unit": "t"}):
        assert read_modal_table(tmp_path / "mm.csv", **options).allclose(si, rtol=1e-12)
    inch = read_modal_table(tmp_path / "mm.csv", length_unit="in")   # 1 in = 0.0254 m exactly
    np.testing.assert_allclose(inch.shapes, mm.shapes * 0.0254, rtol=1e-15)
    np.testing.assert_allclose(inch.modal_masses, mm.modal_masses * 0.0254**2, rtol=1e-15)


def test_units_mass_normalised_modes_keep_physics(tmp_path):
    m_si, k_si = chain_system(1.0, 1.0)
    m_mm, k_mm = chain_system(1e-3, 1e-3)      # t and N/mm (= t/s^2)
    eigh_csv(tmp_path / "si.csv", m_si, k_si)
    lam_mm, phi_mm = eigh_csv(tmp_path / "mm.csv", m_mm, k_mm)
    si = read_modal_table(tmp_path / "si.csv")
    mm = read_modal_table(tmp_path / "mm.csv", units="mm-t-s")
    np.testing.assert_allclose(mm.frequencies, si.frequencies, rtol=1e-12)
    np.testing.assert_allclose(mm.shapes, phi_mm / 1000, rtol=1e-15)      # shapes scale 1/1000
    np.testing.assert_allclose(mm.modal_masses, 1e-3, rtol=1e-15)         # 1 t mm^2 in kg m^2
    omega = 2 * np.pi * 3.3
    direct = np.linalg.inv(k_si - omega**2 * m_si)     # receptance [m/N] without modes
    for p, r in ((0, 0), (0, 2), (2, 1)):
        np.testing.assert_allclose(receptance(mm, omega, f"n{p + 1}", f"n{r + 1}"), direct[p, r],
                                   rtol=1e-9)
        np.testing.assert_allclose(receptance(si, omega, f"n{p + 1}", f"n{r + 1}"), direct[p, r],
                                   rtol=1e-9)


# --- OP2 ----------------------------------------------------------------------------------

def op2_object(m, k, nodes=(11, 12, 13), with_lama=True):
    """A pyNastran results object in memory (pyNastran's own result classes)."""
    pytest.importorskip("pyNastran")
    from pyNastran.op2.tables.lama_eigenvalues.lama_objects import RealEigenvalues
    from pyNastran.op2.tables.oug.oug_eigenvectors import RealEigenvectorArray
    lam, phi = scipy.linalg.eigh(k, m)
    data = np.zeros((3, len(nodes), 6), dtype="float32")
    data[:, :, 2] = phi.T                           # t3 = vertical
    data[:, :, 0] = 99.0                            # t1 must be ignored
    modes = np.arange(1, 4, dtype="int32")
    grid = np.column_stack([nodes, np.ones(len(nodes))]).astype("int32")
    vec = RealEigenvectorArray.add_modal_case("OUGV1", grid, data, 1, modes,
                                              lam.astype("float32"),
                                              (np.sqrt(lam) / (2 * np.pi)).astype("float32"))
    eig = RealEigenvalues("title", "LAMA", nmodes=3)
    eig.mode[:] = modes
    eig.eigenvalues[:] = lam
    eig.generalized_mass[:] = 1.0
    return SimpleNamespace(eigenvectors={1: vec}, eigenvalues={"title": eig} if with_lama else {})


def test_op2_mass_normalised_mm_tonne(monkeypatch):
    m_mm, k_mm = chain_system(1e-3, 1e-3)
    monkeypatch.setattr(modal_op2, "_load", lambda path: op2_object(m_mm, k_mm))
    table = read_modal_table("model.op2", units="mm-t-s", damping=0.02)
    assert table.names == ("mode_1", "mode_2", "mode_3") and table.points == ("11", "12", "13")
    np.testing.assert_allclose(table.damping, 0.02)
    m_si, k_si = chain_system(1.0, 1.0)
    omega = 2 * np.pi * 5.1
    direct = np.linalg.inv(k_si - omega**2 * m_si)
    np.testing.assert_allclose(receptance(table, omega, "11", "13"), direct[0, 2], rtol=1e-5)
    lam = scipy.linalg.eigh(k_si, m_si, eigvals_only=True)
    np.testing.assert_allclose(table.frequencies, np.sqrt(lam) / (2 * np.pi), rtol=1e-6)
    monkeypatch.setattr(modal_op2, "_load", lambda path: op2_object(m_mm, k_mm, with_lama=False))
    with pytest.raises(ModalFileError, match=r"model\.op2: eigenvalues: .*modal_mass=1.0"):
        read_modal_table("model.op2")
    again = read_modal_table("model.op2", units="mm-t-s", modal_mass=1.0, modes=["mode_3"],
                             damping=0.02)
    np.testing.assert_allclose(again.shapes[:, 0], table.shapes[:, 2], rtol=1e-6)


def test_op2_missing_pynastran_message(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyNastran.op2.op2", None)
    with pytest.raises(ImportError, match=r"pip install symrail\[nastran\]"):
        read_modal_table("model.op2")


# --- security and errors ------------------------------------------------------------------

def hostile_files(text):
    """(suffix, content, role): CSV, JSON and TOML files with ``text`` as a value or a name."""
    q = json.dumps(text)
    mode = '{{"modes": [{{"name": {}, "f": {}, "modal_mass": 1, "phi": {{"p": {}}}}}]}}'
    toml = '[[modes]]\nname = "m"\nf = {}\nmodal_mass = {}\nphi = {{ {} = 1.0 }}\n'
    yield "csv", f"mode,f_hz,modal_mass,p\nm1,{text},1.0,1.0\n", "value"
    yield "csv", f"mode,f_hz,modal_mass,p\nm1,1.0,1.0,\"{text}\"\n", "value"
    yield "csv", f"mode,f_hz,modal_mass,\"{text}\"\nm1,1.0,1.0,1.0\n", "name"
    yield "json", mode.format('"m"', q, 1), "value"
    yield "json", mode.format('"m"', 1, text), "value"
    yield "json", mode.format(q, 1, 1), "name"
    yield "toml", toml.format(q, 1.0, "p"), "value"
    yield "toml", toml.format(1.0, text, "p"), "value"
    yield "toml", toml.format(1.0, 1.0, q), "name"


@pytest.mark.parametrize("text", HOSTILE)
def test_hostile_values_and_names_rejected(tmp_path, text):
    if PWNED.exists():
        PWNED.unlink()
    for i, (suffix, content, role) in enumerate(hostile_files(text)):
        path = tmp_path / f"h{i}.{suffix}"
        path.write_text(content)
        if role == "name" and text == "1e999":
            # a plain identifier-like name is harmless text: kept verbatim, never a number
            table = read_modal_table(path, damping=0.0)
            assert "1e999" in table.names + table.points
            continue
        expected = r"(non-numeric|non-finite|invalid name|TOML syntax|line \d+ column)"
        with pytest.raises(ValueError, match=rf"h{i}\.{suffix}: .*{expected}"):
            read_modal_table(path)
    assert not PWNED.exists()
    assert not os.path.exists("/tmp/pwned_symrail")


@pytest.mark.parametrize("suffix, content, where", [
    ("csv", "mode,f_hz,modal_mass,a\nm1,1,1,1\nm2,2,1\n", r"line 3: 3 values, expected 4"),
    ("csv", "mode,f_hz,modal_mass,a\nm1,1,1,1\n\nm2,-2,1,1\n", r"line 4 \('m2'\): frequency"),
    ("csv", "mode,f_hz,a\nm1,1,1\n", r"line 2 \('m1'\): no modal mass"),
    ("json", '{"modes": [{"name": "m1", "f": 1, "modal_mass": 1, "phi": {"a": 1, "b": 2}},'
             ' {"name": "m2", "f": 1, "modal_mass": 1, "phi": {"a": 1, "b": "x"}}]}',
     r"modes\[1\] \('m2'\)\.phi\.b: non-numeric"),
    ("json", '{"modes": [{"name": "m1", "f": 1, "f": 2}]}', r"JSON content: duplicate keys \['f'\]"),
    ("json", '{"modes": [{"name": "m1", "f": NaN}]}', r"modes\[0\] \('m1'\)\.f: non-finite value nan"),
    ("toml", '[carbody]\nmass = 1.0\n[carbody.points]\na = 0.0\nb = 1.0\n[[carbody.modes]]\n'
             'name = "m1"\nf = 1.0\nmodal_mass = 0.0\nphi = { a = 1.0, b = 1.0 }\n',
     r"carbody\.modes\[0\] \('m1'\): modal mass 0\.0 is not positive"),
    ("toml", '[[modes]]\nname = "m1"\nf = 1.0\nmodal_mass = 1.0\nphi = { a = 1.0 }\n'
             '[[modes]]\nname = "m2"\nf = 1.0\nmodal_mass = 1.0\nphi = { b = 1.0 }\n',
     r"modes\[1\] \('m2'\)\.phi: points \['b'\] differ"),
    ("toml", '[[modes]]\nname = "m1"\nfreq = 1.0\n', r"modes\[0\] \('m1'\): unknown keys"),
])
def test_malformed_text_files_name_the_record(tmp_path, suffix, content, where):
    path = tmp_path / f"bad.{suffix}"
    path.write_text(content)
    with pytest.raises(ModalFileError, match=rf"bad\.{suffix}: {where}"):
        read_modal_table(path)


def test_malformed_uff_names_the_dataset(tmp_path):
    path = tmp_path / "bad.unv"
    write_uff_file(path)
    lines = path.read_text().splitlines()
    lines[lines.index("       102") + 1] = "  garbage!!  not a number at all      "
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ModalFileError, match=r"bad\.unv: dataset 55 \(set index 1\)"):
        read_modal_table(path)
    write_uff_file(path, extra_node=True)           # node 103 missing from dataset 2411
    with pytest.raises(ModalFileError, match=r"dataset 55 .*nodes \[103\] are not in"):
        read_modal_table(path)


def test_invalid_options(tmp_path):
    path = tmp_path / "t.csv"
    write_modal_table(random_table(), path)
    bad = [({"units": "furlong"}, "units='furlong'"),
           ({"units": "SI", "length_unit": "mm"}, "together"),
           ({"mass_unit": "stone"}, "mass_unit='stone'"),
           ({"points": {"zz": "a"}}, "unknown node or point 'zz'"),
           ({"points": {"a": "bad name"}}, "name 'bad name'"),
           ({"modes": [7]}, "modes: 7"), ({"modes": ["m0", "m0"]}, "repeats"),
           ({"damping": -0.1}, "damping=-0.1"), ({"modal_mass": 0.0}, "modal_mass=0.0"),
           ({"direction": "z"}, "UFF and OP2 files only"), ({"format": "xls"}, "format='xls'")]
    for options, message in bad:
        with pytest.raises(ValueError, match=message.replace("[", r"\[")):
            read_modal_table(path, **options)
    with pytest.raises(ValueError, match="unknown suffix"):
        read_modal_table(tmp_path / "t.txt")
    selected = read_modal_table(path, modes=[2, "m0"], points={"c": "rear", "a": "front"})
    ref = random_table()
    assert selected.names == ("m2", "m0") and selected.points == ("rear", "front")
    np.testing.assert_array_equal(selected.shapes, ref.shapes[[2, 0]][:, [2, 0]])


def test_rotation_modes_get_kg_m2_where_the_table_knows():
    # the reference TOML gives the points' x [m]; its pitch mode's shape is x (a rotation
    # [rad], modal mass J [kg m^2], TOML header), every other mode's coordinate is a length
    from symrail.carbody import beam_modal_table
    from symrail.components import ModalBody
    from symrail.fe import merge_tables
    ref = read_modal_table(REFERENCE)
    assert ref.rotations == ("pitch",)
    body = ModalBody("carbody", table=ref)
    units = {k: p.unit for k, p in body.parameters().items() if k.startswith("m_")}
    assert units["m_pitch"] == "kg m^2" and units["m_bounce"] == "kg"
    assert set(units.values()) == {"kg", "kg m^2"}
    assert ref.select(["bounce", "bending_1"]).rotations == ()
    beam = beam_modal_table(L=25.0, mass=4e4, f1=10.0, points={"a": 1.0})
    assert beam.rotations == ("pitch",)
    # a table that cannot tell says so in the unit
    plain = ModalTable(("m1",), (0.0,), (0.0,), (1.0,), ("p",), [[2.0]])
    assert plain.rotations is None and "if the shape is a rotation" in plain.mass_unit("m1")
    assert merge_tables(plain.with_points({"p": "a"}), beam.select(["bending_1"])).rotations \
        is None
    with pytest.raises(ValueError, match="not modes"):
        ModalTable(("m1",), (0.0,), (0.0,), (1.0,), ("p",), [[2.0]], rotations=("pitch",))


def test_rotation_detection_is_sign_free_and_refuses_a_mix(tmp_path):
    # pitch stored as -x is still a rotation; a rigid mode mixing bounce and pitch
    # (1 + x) cannot be told, so the units stay unknown rather than wrongly "kg"
    text = REFERENCE.read_text()
    doc = tomllib.loads(text)
    x = doc["carbody"]["points"]
    for mode in doc["carbody"]["modes"]:
        if mode["name"] == "pitch":
            mode["phi"] = {p: -v for p, v in x.items()}
    path = tmp_path / "flipped.json"
    path.write_text(json.dumps(doc))
    assert read_modal_table(path).rotations == ("pitch",)
    for mode in doc["carbody"]["modes"]:
        if mode["name"] == "pitch":
            mode["phi"] = {p: 1.0 + v for p, v in x.items()}
    path.write_text(json.dumps(doc))
    assert read_modal_table(path).rotations is None


def test_elastic_modes_without_damping_in_the_file_warn_unless_damping_is_given(tmp_path):
    path = tmp_path / "nozeta.csv"
    path.write_text("mode,f_hz,modal_mass,p1\nbounce,0,40000,1\nbend,10,40000,0.5\n")
    with pytest.warns(UserWarning, match=r"nozeta\.csv: 1 elastic mode\(s\) .*undamped"):
        table = read_modal_table(path)
    assert list(table.damping) == [0.0, 0.0]
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert list(read_modal_table(path, damping=0.0).damping) == [0.0, 0.0]
        assert list(read_modal_table(path, damping=0.02).damping) == [0.0, 0.02]
        read_modal_table(REFERENCE)                  # every mode has its zeta: silent
