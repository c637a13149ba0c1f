"""Bad-input cases (issue 13): topologies and messages.

Collected by ``tests/bad_inputs.py`` into its table (``docs/bad-inputs.md``).
"""

import functools
from dataclasses import dataclass

import sympy as sp

from bad_inputs import Case, CliExit, cli  # noqa: F401
from symrail.codegen import build, generate_source
from symrail.components import (Actuator, Component, Dashpot, HydraulicDamper, Input,
                                Mass, ModalBody, Node, RigidBeam, Spring)
from symrail.model import Model, ModelError
from symrail.modaltable import ModalTable
from symrail.outputs import Displacement, Force, Velocity
from symrail.statespace import state_space


def _model(*items, name="topology"):
    model = Model(name)
    model.add(*items)
    return model


def _hd2(*extra):
    return _model(Input("u"), Mass("m1", m=1.0),
                  HydraulicDamper("hd", a="m1", b="u", c=1.0, kb=1.0, bushings=2),
                  Spring("k", a="m1", b="u", k=1.0), *extra)


def _beam(*extra):
    return _model(Input("u"), RigidBeam("beam", m=1.0, J=1.0, points_x={"f": 1.0, "r": -1.0}),
                  Spring("kf", a="beam.f", b="u", k=1.0), *extra)


def _improper():
    return _model(Input("u"), Mass("m1", m=1.0), Spring("k1", a="m1", b="u", k=1.0),
                  Dashpot("d1", a="m1", b="u", c=1.0), Displacement("x", at="m1"),
                  Velocity("v_u", at="u"), Force("f_d1", elements=["d1"], on="u"),
                  name="improper")


@functools.lru_cache(maxsize=None)
def _improper_module():
    return build(_improper())


@dataclass(frozen=True)
class _Pair(Component):
    """Two massless internal dofs joined only by a dashpot between them."""

    def dofs(self):
        return ("p", "q")

    def energies(self, z, v):
        return sp.S.Zero, sp.S.Zero, sp.Rational(1, 2) * (v["p"] - v["q"]) ** 2


def _free_pair():
    return _model(Input("u"), Mass("m1", m=1.0), Spring("k", a="m1", b="u", k=1.0),
                  _Pair("pair"), Displacement("x", at="m1"), name="free_pair")


@dataclass(frozen=True)
class _Lever(Component):
    """Test-only: two massless internal dofs ``p``, ``q`` with kinetic energy
    ``m (p' - r q')^2 / 2``: an inertia whose direction moves with the parameter ``r``."""

    def dofs(self):
        return ("p", "q")

    def parameters(self):
        from symrail.params import Parameter
        return {"m": Parameter("m_lever", 2.0, "kg"), "r": Parameter("r_lever", 0.5, "-")}

    def energies(self, z, v):
        m, r = self.sym("m"), self.sym("r")
        return sp.Rational(1, 2) * m * (v["p"] - r * v["q"]) ** 2, sp.S.Zero, sp.S.Zero


def _lever():
    return _model(Input("u"), Mass("m1", m=1.0), Spring("k", a="m1", b="u", k=1.0),
                  _Lever("lever"), Spring("kp", a="lever.p", b="u", k=1.0),
                  Spring("kq", a="lever.q", b="m1", k=1.0), Displacement("x", at="m1"),
                  name="lever")


def _table():
    return ModalTable(names=("bounce", "bend"), frequencies=[0.0, 10.0], damping=[0.0, 0.02],
                      modal_masses=[1.0, 1.0], points=("p1", "p2"),
                      shapes=[[0.0, 0.5], [1.0, -0.5]])


CASES = [
    # terminals: only places, never a relative, modal or component coordinate
    Case("model.Model.validate", "a damper's stroke (a relative coordinate) as a spring's terminal",
         lambda: _hd2(Spring("k2", a="hd.stroke", b="ground", k=1.0)).validate(), ModelError,
         ("Spring 'k2'", "a='hd.stroke'", "not a point", "'hd.node_a', 'hd.node_b'")),
    Case("model.Model.validate", "a damper's stroke as an output's point",
         lambda: _hd2(Displacement("x", at="hd.stroke")).validate(), ModelError,
         ("Displacement output 'x'", "at='hd.stroke'", "'hd.node_a', 'hd.node_b'")),
    Case("model.Model.validate", "a mass's own coordinate name as a terminal",
         lambda: _hd2(Spring("k2", a="m1.z", b="ground", k=1.0)).validate(), ModelError,
         ("a='m1.z'", "not a point of Mass 'm1'", "terminals of Mass 'm1' are 'm1'")),
    Case("model.Model.validate", "an actuator's name as a terminal",
         lambda: _hd2(Actuator("act", a="m1"), Spring("k2", a="act", b="ground", k=1.0)
                      ).validate(), ModelError,
         ("a='act'", "not a terminal", "Actuator", "'m1', 'ground'")),
    Case("model.Model.validate", "an element's name as a terminal",
         lambda: _hd2(Spring("k2", a="k", b="ground", k=1.0)).validate(), ModelError,
         ("a='k'", "not a terminal", "a Spring", "'m1', 'u'")),
    Case("model.Model.validate", "a coordinate a damper does not have",
         lambda: _hd2(Spring("k2", a="hd.node", b="ground", k=1.0)).validate(), ModelError,
         ("a='hd.node'", "not a point of HydraulicDamper 'hd'", "'hd.node_a', 'hd.node_b'")),
    # an Actuator holds nothing
    Case("model.Model.validate", "a rigid beam held by a spring at one point, pushed at the other",
         lambda: _beam(Actuator("act", a="beam.r")).validate(), ModelError,
         ("RigidBeam 'beam'", "held at only 1 point", "'f'", "Actuator holds nothing",
          "'r' is only pushed")),
    Case("model.Model.validate", "a body's rigid mode reached only through an actuator",
         lambda: _model(Input("u"), ModalBody("body", table=_table()),
                        Spring("s1", a="body.p1", b="u", k=1.0),
                        Actuator("act", a="body.p2")).validate(), ModelError,
         ("ModalBody 'body'", "rigid mode 'bounce'", "'p2' is only pushed")),
    Case("model.Model.validate", "a mass held only by an actuator",
         lambda: _model(Input("u"), Mass("m1", m=1.0), Actuator("act", a="m1", b="u"),
                        Displacement("x", at="m1")).validate(), ModelError,
         ("Mass 'm1'", "free-floating", "Actuator holds nothing")),
    # improper outputs: every one named
    Case("generated.to_ss", "two outputs need an input derivative",
         lambda: _improper_module().to_ss(), ValueError,
         ("2 output(s) ['v_u', 'f_d1']", "'v_u' depends on derivative 1 of input 'u'",
          "'f_d1' depends on derivative 1 of input 'u'", "to_ss(outputs=['x'])")),
    Case("generated.abcd", "two outputs need an input derivative",
         lambda: _improper_module().abcd(), ValueError,
         ("['v_u', 'f_d1']", "'f_d1' depends on derivative 1")),
    Case("statespace.state_space", "two outputs need an input derivative",
         lambda: state_space(_improper().derive()), ModelError,
         ("improper", "2 output(s) ['v_u', 'f_d1']", "'v_u' depends on derivative 1")),
    # massless networks that no state space holds
    Case("codegen.generate_source", "two massless dofs joined only to each other by a dashpot",
         lambda: generate_source(_free_pair()), ModelError,
         ("free_pair", "'pair.p'", "'pair.q'", "stretching any spring or dashpot",
          "cannot be condensed")),
    Case("statespace.state_space", "two massless dofs joined only to each other by a dashpot",
         lambda: state_space(_free_pair().derive()), ModelError,
         ("'pair.p'", "'pair.q'", "cannot be condensed")),
    Case("codegen.generate_source", "an inertia whose direction depends on a parameter "
         "(kinetic energy m (p' - r q')^2 / 2)",
         lambda: generate_source(_lever()), ModelError,
         ("lever", "_Lever 'lever'", "directions that depend on its parameter values",
          "rank 1 of 2", "Inerter or Mass elements")),
    Case("statespace.state_space", "an inertia whose direction depends on a parameter",
         lambda: state_space(_lever().derive()), ModelError,
         ("_Lever 'lever'", "directions that depend on its parameter values")),
]
