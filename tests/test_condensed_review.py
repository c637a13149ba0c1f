"""Review of the condensed frequency-response path (symrail/_engine.py ``_structure_of`` ..
``_condensed_checked``): defects, each shown by a test that fails on the reviewed engine.

References, each independent of the condensed path:

- the closed form of a single-dof Kelvin-Voigt oscillator driven at its base,
  y/u = (k + jwc) / (k + jwc - w^2 m);
- the same suspension written with symrail.components.HydraulicDamper (spring kb in series
  with a dashpot c through a massless node), which the condensed path accepts, against
  the one built from a Node, a Spring and a Dashpot: the same energies, so the same
  equations (checked here on the module's own mck, not assumed);
- conftest.direct_frf (a per-frequency numpy solve written in the tests).
"""

import numpy as np
import pytest

from conftest import direct_frf
from symrail.codegen import build
from symrail.components import (Dashpot, HydraulicDamper, Input, KelvinVoigt, Mass, Node,
                                RigidBeam, Spring)
from symrail.model import Model
from symrail.outputs import Acceleration, Displacement, Force


def _beam(with_nodes):
    """A rigid beam on two suspensions, each a bushing kb in series with a dashpot c
    (through a massless node) beside a spring: from Node + Spring + Dashpot, or from the
    equivalent HydraulicDamper (its node is ``<name>.node``)."""
    model = Model("beam_nodes" if with_nodes else "beam_dampers")
    model.add(Input("u1"), Input("u2"),
              RigidBeam("beam", m=900.0, J=400.0, points_x={"f": 1.5, "r": -1.3}),
              Spring("s1", a="beam.f", b="u1", k=4e5), Spring("s2", a="beam.r", b="u2", k=4e5))
    if with_nodes:
        model.add(Node("n1"), Node("n2"),
                  Spring("k1", a="beam.f", b="n1", k=3e6), Dashpot("d1", a="n1", b="u1", c=2e4),
                  Spring("k2", a="beam.r", b="n2", k=3e6), Dashpot("d2", a="n2", b="u2", c=2e4),
                  Acceleration("af", at="beam.f"), Displacement("zn", at="n1"))
    else:
        model.add(HydraulicDamper("h1", a="beam.f", b="u1", c=2e4, kb=3e6),
                  HydraulicDamper("h2", a="beam.r", b="u2", c=2e4, kb=3e6),
                  Acceleration("af", at="beam.f"), Displacement("zn", at="h1.node"))
    return build(model)


def test_a_node_joined_by_two_elements_is_condensed_like_a_dampers_node():
    """Regression (a defect the review found, fixed): a Node (massless, zero local matrices) passes _structure_of's body test (its
    one local coordinate has an empty, hence "diagonal", pattern and an L row e_node), so
    it becomes a *body* dof with D = 0 and an attachment coordinate of its own instead of
    an internal dof.  Two nodes plus the beam's two points make r = 4 > _MAX_ATTACH, so
    method="condensed" refuses this model, while the same suspension written with
    HydraulicDamper (same equations, checked below) is condensed with r = 2.  Reference:
    the HydraulicDamper twin and conftest.direct_frf."""
    nodes, dampers = _beam(True), _beam(False)
    mn, md = nodes.mck(), dampers.mck()
    for key in ("M", "C", "K", "Mu", "Cu", "Ku"):      # the same equations, dof for dof
        assert np.array_equal(mn[key], md[key]), key
    pd, shape = dampers._values({})
    assert dampers._structure(dampers._local_raw(shape, *pd))["r"] == 2
    f = np.linspace(0.1, 30.0, 100)
    ref = direct_frf(f, mn, nodes.output_maps())
    H = nodes.frf(f, method="condensed")           # ValueError on the reviewed engine
    assert np.max(np.abs(H - ref) / np.abs(ref).max(axis=-1, keepdims=True)) < 1e-12


def test_a_node_does_not_make_every_frequency_fall_back_to_the_direct_solve():
    """DEFECT (cost, not accuracy): with one Node (r = 2, accepted), the node is a body dof
    with D = 0, so 1/D is 0/0 = nan and the condensed error bound is nan at *every*
    frequency: _condensed_checked then solves every frequency directly, after doing the
    condensed work.  The twin with a HydraulicDamper (same equations) has a finite bound
    below _BOUND at every frequency of this well-damped grid; so must this one."""
    model = Model("mass_node")
    model.add(Input("u"), Mass("m", m=100.0), Node("n"), Spring("k1", a="n", b="u", k=1e6),
              Dashpot("c1", a="m", b="n", c=900.0), Spring("k2", a="m", b="u", k=1e5),
              Displacement("y", at="m"), Displacement("yn", at="n"))
    mod = build(model)
    p, shape = mod._values({})
    local = mod._local_raw(shape, *p)
    f = np.linspace(0.1, 30.0, 100)
    with np.errstate(all="ignore"):                 # as inside frf
        H, err = mod._condensed(2j * np.pi * f, local, mod._mck(shape, p, local)[6],
                                mod._structure(local))
    assert np.all(err <= mod._BOUND), np.mean(np.isnan(err))   # nan everywhere on review
    ref = direct_frf(f, mod.mck(), mod.output_maps())
    assert np.max(np.abs(H - ref) / np.abs(ref).max(axis=-1, keepdims=True)) < 1e-12


def test_a_huge_body_mass_is_not_returned_as_zero():
    """DEFECT (silent wrong number): _inv forms 1/|D|^2; for a body with |D| > 1.3e154
    (here m = 1e200 kg, any f > 0) |D|^2 overflows, 1/|D|^2 is 0, so 1/D is exactly 0, the
    body's response is returned as 0 and the bound's term |terms| / |D|^2 is 0 too: not
    flagged.  The probe check does not catch it either, as its scale has a floor of 1e-12
    of the set's largest entry (the input's own displacement, 1 m/m).  frf accepts the
    set without a warning.  Reference: the closed form (k + jwc) / (k + jwc - w^2 m),
    which double precision holds here (about 1e-194, normal numbers), and the direct solve."""
    m_, k_, c_ = 1e200, 1e6, 900.0
    model = Model("huge_mass")
    model.add(Input("u"), Mass("m", m=1.0), KelvinVoigt("kv", a="m", b="u", k=k_, c=c_),
              Displacement("y", at="m"), Displacement("yu", at="u"))
    mod = build(model)
    f = np.linspace(0.1, 30.0, 100)
    jw = 2j * np.pi * f
    closed = (k_ + jw * c_) / (k_ + jw * c_ + jw * jw * m_)
    direct = mod.frf(f, method="direct", m_m=m_)[0, 0]
    assert np.max(np.abs(direct - closed)) <= 1e-14 * np.abs(closed).max()
    H = mod.frf(f, method="condensed", m_m=m_)[0, 0]      # all zeros on the reviewed engine
    assert np.max(np.abs(H - closed)) <= 1e-10 * np.abs(closed).max()


def test_a_model_without_dofs_is_answered_or_refused_not_a_zero_division():
    """Regression (a defect the review found, fixed): a model with no dofs (a spring between two inputs, its force an output: the
    response is the static k (u1 - u2) at every frequency) passes _structure_of (one
    component, r = 0, no internal dofs), and _condensed sizes its chunks by
    ``2 ** 15 // (nsets * height)`` with height 0: ZeroDivisionError, neither an answer nor
    frf's ValueError.  Reference: the closed form F = k (z_u1 - z_u2) on u2 (the spring's
    tension, positive up on its lower end b = u2: symrail.conventions), and the direct solve."""
    k_ = 1e5
    model = Model("static_spring")
    model.add(Input("u1"), Input("u2"), Spring("k", a="u1", b="u2", k=k_),
              Displacement("z1", at="u1"))
    model.add(Force("F", elements=("k",), on="u2"))
    mod = build(model)
    f = np.linspace(0.0, 30.0, 50)
    direct = mod.frf(f, method="direct")
    closed = np.array([[1.0, 0.0], [k_, -k_]])[:, :, None] * np.ones(f.size)
    assert np.allclose(direct, closed, rtol=1e-15, atol=0.0)
    # (was a ZeroDivisionError) refused with frf's ValueError: nothing to condense; auto
    # answers it (a static model: D u at every frequency)
    with pytest.raises(ValueError, match="here it has no dofs"):
        mod.frf(f, method="condensed")
    assert np.allclose(mod.frf(f), closed, rtol=1e-15, atol=0.0)
