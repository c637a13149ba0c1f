"""The carbody of the reference vehicle, from its file and through file round trips, gives the
vehicle's FRFs (issue 6): the committed generated/paper_vehicle.py is the reference."""

import tomllib

import numpy as np
import pytest

from conftest import MODELS, _generated

F = np.linspace(0.1, 30.0, 400)


def _table_by_hand():
    """The [carbody] modes of the TOML, parsed here with tomllib (independent of symrail.modal)."""
    from symrail.modaltable import ModalTable
    ref = tomllib.loads((MODELS / "reference-vehicle.toml").read_text())["carbody"]
    points = tuple(ref["points"])
    modes = ref["modes"]
    return ModalTable([m["name"] for m in modes], [m["f"] for m in modes],
                      [m["zeta"] for m in modes], [m["modal_mass"] for m in modes], points,
                      [[m["phi"][p] for m in modes] for p in points])


def _vehicle_frf(table):
    from symrail.codegen import build, load_model
    return build(load_model(MODELS / "paper_vehicle.py", carbody=table)[0]).frf(F)


def test_table_parsed_by_hand_gives_the_generated_vehicle():
    np.testing.assert_allclose(_vehicle_frf(_table_by_hand()), _generated("paper_vehicle").frf(F),
                               rtol=1e-10)


def test_uff_round_trip_gives_the_same_vehicle(tmp_path):
    # pyuff writes 6 significant digits (%13.5e), so the FRFs agree to ~1e-5, not to 1e-10
    from symrail.modal import read_modal_table, write_modal_table
    table = _table_by_hand()
    ids = {p: 1 + i for i, p in enumerate(table.points)}
    write_modal_table(table, tmp_path / "carbody.unv", node_ids=ids)
    back = read_modal_table(tmp_path / "carbody.unv", points={i: p for p, i in ids.items()})
    ref = _generated("paper_vehicle").frf(F)
    got = _vehicle_frf(back)
    assert np.max(np.abs(got - ref)) / np.max(np.abs(ref)) < 5e-5


def test_csv_round_trip_is_exact(tmp_path):
    from symrail.modal import read_modal_table, write_modal_table
    table = _table_by_hand()
    write_modal_table(table, tmp_path / "carbody.csv")
    back = read_modal_table(tmp_path / "carbody.csv")
    assert back == table
    np.testing.assert_allclose(_vehicle_frf(back), _generated("paper_vehicle").frf(F), rtol=1e-10)


def test_a_longer_carbody_carries_its_own_suspension_positions():
    # a carbody whose suspension points sit at x = +-9.5 m (analytic beam, pitch shape x):
    # the inputs' positions follow it, and the centre's bogie-spacing nulls move to
    # (2k+1) V / (2 d) with d = 19 m (closed form of tests/test_paper.py)
    import numpy as np

    from symrail.carbody import beam_modal_table
    from symrail.codegen import build, load_model
    from symrail.response import track_response
    pts = {"susp_front": 9.5, "susp_rear": -9.5, "floor_front": 9.5, "floor_centre": 0.0,
           "floor_rear": -9.5}
    table = beam_modal_table(L=27.0, mass=4.2e4, f1=9.0, points=pts)
    model, _ = load_model(MODELS / "paper_vehicle.py", carbody=table)
    mod = build(model)
    assert mod.INPUT_POSITIONS == {"z_front": 9.5, "z_rear": -9.5}
    V = 300 / 3.6
    fk = (2 * np.arange(3) + 1) * V / (2 * 19.0)
    H = mod.frf(fk)
    G = track_response(H, fk, mod.INPUT_POSITIONS, V)
    assert np.all(np.abs(G[1]) < 1e-9 * np.abs(H[1, 0]))
    bogies, _ = load_model(MODELS / "bogie_vehicle.py", carbody=table)
    assert build(bogies).INPUT_POSITIONS == pytest.approx(
        {"z_w1": 10.75, "z_w2": 8.25, "z_w3": -8.25, "z_w4": -10.75})
