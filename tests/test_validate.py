"""Tests of symrail.model.Model.validate(): every error path raises ModelError whose
message names the component (or output), the argument and the value received.

Each model here is the smallest valid model (one mass on a spring driven by an input)
with exactly one fault added, so each error comes from the check under test; the valid
base model itself is checked to pass.
"""

import numpy as np
import pytest

from symrail.components import Dashpot, HydraulicDamper, Input, Mass, ModalBody, Spring
from symrail.model import Model, ModelError
from symrail.modaltable import ModalTable
from symrail.outputs import Acceleration, Displacement, Force, Velocity
from symrail.params import Parameter


def _base(name="base"):
    model = Model(name)
    model.add(Input("u"), Mass("m1", m=100.0), Spring("k1", a="m1", b="u", k=1e4),
              Displacement("y", at="m1"))
    return model


def _body_table(points=("p_front", "p_rear", "p_centre"), x=(1.0, -1.0, 0.0)):
    # bounce (phi = 1), pitch (phi = x) and one flexible mode
    shapes = np.column_stack([np.ones(len(x)), np.asarray(x), [0.5, 0.5, -1.0][:len(x)]])
    return ModalTable(("bounce", "pitch", "bend"), [0.0, 0.0, 10.0], [0.0, 0.0, 0.02],
                      [1000.0, 500.0, 1000.0], points, shapes)


def _fails(model, *parts):
    with pytest.raises(ModelError) as err:
        model.validate()
    msg = str(err.value)
    for part in parts:
        assert part in msg, f"{part!r} not in message {msg!r}"
    return msg


def test_valid_base_models_pass():
    assert _base().validate() is not None
    model = Model("body_ok")
    model.add(ModalBody("body", table=_body_table()), Input("u1"), Input("u2"),
              Spring("s1", a="body.p_front", b="u1", k=1e4),
              Spring("s2", a="body.p_rear", b="u2", k=1e4),
              Acceleration("a_centre", at="body.p_centre"))
    model.validate()
    assert len(model.derive().dofs) == 3


def test_unknown_terminal():
    model = _base()
    model.add(Spring("k2", a="m1", b="nowhere", k=1.0))
    _fails(model, "Spring 'k2'", "b='nowhere'", "'m1'", "'ground'")


def test_unknown_body_point():
    model = Model("body_bad_point")
    model.add(ModalBody("body", table=_body_table()), Input("u"),
              Spring("s1", a="body.p_front", b="u", k=1e4),
              Spring("s2", a="body.p_nose", b="u", k=1e4))
    _fails(model, "Spring 's2'", "a='body.p_nose'", "not a point of ModalBody 'body'",
           "'p_front', 'p_rear', 'p_centre'")


def test_modal_coordinate_is_not_a_terminal():
    # an element on a modal coordinate would be N/m acting on a rotation or a modal amplitude
    name = _body_table().names[0]
    model = Model("body_on_a_mode")
    model.add(ModalBody("body", table=_body_table()), Input("u"),
              Spring("s1", a="body.p_front", b="u", k=1e4),
              Spring("s2", a=f"body.{name}", b="u", k=1e4))
    _fails(model, "Spring 's2'", f"a='body.{name}'", "a modal coordinate, not a point")


def test_unknown_internal_dof_terminal():
    model = _base()
    model.add(HydraulicDamper("d1", a="m1", b="u", c=1.0, kb=1.0),
              Spring("k2", a="d1.node_a", b="ground", k=1.0))
    _fails(model, "Spring 'k2'", "a='d1.node_a'", "'d1.node'")


@pytest.mark.parametrize("dup", [Mass("m1", m=5.0), Input("m1"),
                                 Spring("m1", a="u", b="ground", k=1.0),
                                 Velocity("m1", at="m1")])
def test_duplicate_names(dup):
    model = _base()
    model.add(dup)
    _fails(model, "duplicate name 'm1'", type(dup).__name__)


def test_duplicate_output_names():
    model = _base()
    model.add(Velocity("y", at="m1"))
    _fails(model, "duplicate name 'y'", "Displacement", "Velocity")


def test_mass_not_attached():
    model = _base()
    model.add(Mass("m2", m=3.0))
    _fails(model, "Mass 'm2'", "not connected")


def test_input_not_connected():
    model = _base()
    model.add(Input("u2"))
    _fails(model, "input 'u2'", "not connected")


def test_modal_body_with_nothing_attached():
    model = _base()
    model.add(ModalBody("body", table=_body_table()))
    _fails(model, "ModalBody 'body'", "not connected", "'p_front'")


def test_rigid_mode_free_floating():
    # attached only at the centre, where the pitch shape is 0: pitch is held by nothing
    model = Model("floating_pitch")
    model.add(ModalBody("body", table=_body_table()), Input("u"),
              Spring("s1", a="body.p_centre", b="u", k=1e4))
    _fails(model, "ModalBody 'body'", "rigid mode 'pitch'", "'p_centre'")


def test_output_at_unknown_terminal():
    for out in (Displacement("y2", at="nowhere"), Velocity("y2", at="m1.z"),
                Acceleration("y2", at="")):
        model = _base()
        model.add(out)
        _fails(model, f"{type(out).__name__} output 'y2'", f"at={out.at!r}")


def test_force_with_unknown_element():
    model = _base()
    model.add(Force("f", elements=["k1", "k9"], on="m1"))
    _fails(model, "Force output 'f'", "'k9'", "'k1'")


def test_force_of_a_mass_is_not_an_element():
    model = _base()
    model.add(Force("f", elements=["m1"], on="m1"))
    _fails(model, "Force output 'f'", "'m1'", "not an element")


def test_force_on_a_terminal_not_of_that_element():
    model = _base()
    model.add(Dashpot("c1", a="m1", b="ground", c=10.0), Force("f", elements=["k1", "c1"], on="u"))
    _fails(model, "Force output 'f'", "on='u'", "'c1'", "('m1', 'ground')")


def test_two_parameters_share_a_name():
    model = _base()
    model.add(Spring("k2", a="m1", b="ground", k=Parameter("k_k1", 2.0)))
    _fails(model, "parameter name 'k_k1'", "'k2'")


def test_shared_parameter_is_not_a_clash():
    p = Parameter("k", 2.0, "N/m")
    model = _base()
    model.add(Spring("k2", a="m1", b="ground", k=p), Spring("k3", a="m1", b="u", k=p))
    model.validate()
    assert list(model.parameters()) == ["m_m1", "k_k1", "k"]


def test_model_with_only_inputs():
    model = Model("only_inputs")
    model.add(Input("u"))
    _fails(model, "'only_inputs'", "no components besides inputs")


def test_static_model_without_dofs_is_valid():
    # a spring between an input and ground has no dofs: a static map, not an error; its
    # force on the ground is k u (closed form) at every frequency
    from symrail.codegen import build
    from symrail.outputs import Force
    model = Model("static")
    model.add(Input("u"), Spring("k1", a="ground", b="u", k=2.5e3),
              Force("f", elements=["k1"], on="ground"))
    assert model.validate().dofs == ()
    np.testing.assert_allclose(build(model).frf([0.0, 7.0])[0, 0], [2.5e3, 2.5e3], rtol=1e-12)


def test_model_and_add_argument_errors():
    with pytest.raises(ModelError, match="identifier.*'bad name'"):
        Model("bad name")
    with pytest.raises(TypeError, match="add\\(\\) takes components and outputs.*42"):
        Model("m").add(42)
    with pytest.raises(ValueError, match="Force 'f': elements is empty"):
        Force("f", elements=[], on="m1")
    with pytest.raises(ModelError, match="no component 'zzz'"):
        _base().component("zzz")


def test_derive_validates_first():
    model = _base()
    model.add(Mass("m2", m=3.0))
    with pytest.raises(ModelError, match="Mass 'm2'"):
        model.derive()


def test_masses_joined_only_to_each_other_are_free_floating():
    model = _base()
    model.add(Mass("m2", m=1.0), Mass("m3", m=1.0), Spring("k23", a="m2", b="m3", k=1.0))
    _fails(model, "Mass 'm2'", "Mass 'm3'", "free-floating")


def test_rigid_modes_free_in_combination():
    # bounce and pitch both move the single attached point x = 2: the combination
    # q_bounce = -2 q_pitch leaves it still, so nothing holds that motion
    table = ModalTable(("bounce", "pitch"), [0.0, 0.0], [0.0, 0.0], [100.0, 50.0], ("p",),
                       [[1.0, 2.0]])
    model = Model("one_point")
    model.add(ModalBody("body", table=table), Input("u"), Spring("s", a="body.p", b="u", k=1e3),
              Displacement("x", at="body.p"))
    with pytest.raises(ModelError, match="pitch"):
        model.validate()


def test_parameter_without_a_value_is_an_error_only_when_numbers_are_asked_for():
    # symbolic work needs no value; numbers do, and the error names the parameter
    from symrail.codegen import build
    model = Model("needs_k")
    k = Parameter("k", None, "N/m", "spring stiffness")
    model.add(Input("u"), Mass("m1", m=10.0), Spring("s1", a="m1", b="u", k=k),
              Displacement("x", at="m1"))
    system = model.derive()
    assert system.K[0, 0] == k.symbol
    with pytest.raises(ValueError, match=r"parameter 'k' \[N/m\] has no value; pass k="):
        system.values()
    module = build(model)
    assert module.PARAMETERS["k"] is None
    with pytest.raises(ValueError, match=r"parameter 'k' \[N/m\] has no default; pass k="):
        module.frf([1.0])
    # with the value: x/u = k / (k - w^2 m) (closed form, undamped)
    w = 2 * np.pi * 1.0
    np.testing.assert_allclose(module.frf([1.0], k=1e4)[0, 0, 0], 1e4 / (1e4 - w ** 2 * 10.0),
                               rtol=1e-10)
