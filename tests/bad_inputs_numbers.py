"""Bad-input cases (issue 13): no silent wrong numbers.

Collected by ``tests/bad_inputs.py`` into its table (``docs/bad-inputs.md``).  The generated
modules are built in memory from ``models/`` with this symrail (so the cases follow the
engine, whatever the committed ``generated/`` holds).
"""

import functools

import numpy as np

from bad_inputs import MODELS, Case, build, generated, load_model
from symrail import comfort
from symrail.components import Dashpot, Input, Mass
from symrail.model import Model
from symrail.outputs import Displacement


@functools.lru_cache(maxsize=None)
def _module(name):
    """models/<name>.py built in memory (its generated module, not written)."""
    return build(load_model(MODELS / f"{name}.py")[0])


def _pv(*args, **params):
    return _module("paper_vehicle").frf(*args, **params)


def _dmp(*args, **params):
    return _module("damper").frf(*args, **params)


F3 = np.array([0.5, 2.0, 8.0])


@functools.lru_cache(maxsize=None)
def _held_by_a_dashpot():
    """A 1 kg mass held only through a 1 N s/m dashpot to its input: no static position."""
    model = Model("dashpot_only")
    model.add(Input("u"), Mass("m1", m=1.0), Dashpot("d1", a="m1", b="u", c=1.0),
              Displacement("y", at="m1"))
    return build(model)


CASES = [
    # (a) a spread of scales beyond double precision
    Case("generated frf", "bushing stiffness kb = 1e20 N/m (its rounding swamps the damper)",
         lambda: _pv(F3, kb=1e20), ValueError,
         ("double precision", "'kb' = 1e+20", "[N/m]", "default 9.5e+06")),
    Case("generated frf", "one set of a batch with kb = 1e25 N/m",
         lambda: _pv(F3, kb=[9.5e6, 2e7, 1e25]), ValueError,
         ("batch index (2,)", "'kb' = 1e+25", "double precision")),
    Case("generated frf", "kb = 1e20 N/m with method='direct' (the same formulation)",
         lambda: _pv(F3, method="direct", kb=1e20), ValueError,
         ("double precision", "'kb' = 1e+20")),
    # (b) what is not a number
    Case("generated frf", "complex damping array (the imaginary part would be dropped)",
         lambda: _dmp(F3, c=np.array([3.8e4 + 1e3j])), TypeError,
         ("'c'", "complex", "real number")),
    Case("generated frf", "damping given as a numpy datetime64",
         lambda: _dmp(F3, c=np.datetime64("2024-01-01")), TypeError,
         ("'c'", "datetime64", "real number")),
    Case("generated frf", "damping given as a timedelta64",
         lambda: _dmp(F3, c=np.timedelta64(38000, "s")), TypeError,
         ("'c'", "timedelta64", "SI units")),
    Case("generated frf", "damping as a masked array",
         lambda: _dmp(F3, c=np.ma.array([3.8e4, -1.0], mask=[False, True])), TypeError,
         ("'c'", "masked array", "filled")),
    Case("generated frf", "damping as a list of booleans",
         lambda: _dmp(F3, c=[True, False]), TypeError, ("'c'", "True", "bool")),
    Case("generated frf", "stiffness as a tuple holding a bool among floats",
         lambda: _dmp(F3, kb=(9.5e6, True)), TypeError, ("'kb'", "True", "index (1,)")),
    Case("generated mck", "object array holding None",
         lambda: _module("damper").mck(c=np.array([3.8e4, None], dtype=object)), TypeError,
         ("'c'", "None", "index (1,)")),
    Case("generated frf", "complex frequencies",
         lambda: _dmp(np.array([1.0 + 0.5j])), TypeError, ("f_hz", "complex", "real number")),
    Case("generated frf", "frequencies as datetime64",
         lambda: _dmp(np.array(["2024-01-01"], dtype="datetime64[D]")), TypeError,
         ("f_hz", "datetime64")),
    Case("generated to_frd", "frequencies as a masked array",
         lambda: _module("damper").to_frd(np.ma.array([1.0, 2.0], mask=[0, 1])), TypeError,
         ("f_hz", "masked array")),
    Case("comfort.weighted_rms", "complex PSD",
         lambda: comfort.weighted_rms(F3, np.array([1e-3, 1e-3, 1e-3 + 1e-4j]), "Wb"),
         TypeError, ("weighted_rms", "psd", "complex")),
    # (c) extreme values: one ValueError naming the parameter (and the set)
    Case("generated frf", "damping 10**400 (an int beyond double precision)",
         lambda: _dmp(F3, c=10 ** 400), ValueError, ("'c'", "401 digits", "double precision")),
    Case("generated frf", "modal mass 1e-320 kg (a subnormal double)",
         lambda: _pv(F3, m_carbody_bending_1=1e-320), ValueError,
         ("'m_carbody_bending_1'", "1e-320", "subnormal", ">= 2.225e-308")),
    Case("generated frf", "NaN in the third set of a damping array",
         lambda: _dmp(F3, c=[3.8e4, 4e4, float("nan")]), ValueError,
         ("'c'", "nan", "finite", "index (2,)")),
    Case("generated frf", "a frequency of 1e154 Hz ((2 pi f)^2 overflows)",
         lambda: _dmp([1.0, 1e154]), ValueError, ("f_hz", "1e+154", "index (1,)", "2.1e+153")),
    Case("generated frf", "modal mass 1e300 kg at 1e10 Hz in a batch (its stiffness overflows)",
         lambda: _pv(F3, m_carbody_bending_1=[4e4, 1e300], f_carbody_bending_1=1e10),
         ValueError, ("overflow", "batch index (1,)", "'m_carbody_bending_1' = 1e+300")),
    Case("generated mck", "a product of parameters beyond 1.8e308",
         lambda: _module("paper_vehicle").mck(m_carbody_floor_3=1e300, f_carbody_floor_3=1e10),
         ValueError, ("overflow", "'m_carbody_floor_3'", "'f_carbody_floor_3'")),
    Case("generated frf", "modal frequency 1e200 Hz (its square, a Python float, overflows)",
         lambda: _pv(F3, f_carbody_bending_1=1e200), ValueError,
         ("overflow", "'f_carbody_bending_1' = 1e+200", "default 10")),
    Case("generated frf", "damping 1e308 N s/m (2 pi f c overflows)",
         lambda: _pv(F3, c=1e308), ValueError, ("overflows", "f = ", "'c' = 1e+308")),
    Case("generated frf", "1e152 Hz: the response overflows though (2 pi f)^2 does not",
         lambda: _pv([1.0, 1e152]), ValueError, ("overflows", "f = 1e+152 Hz", "lower")),
    # (d) f = 0 and the unchecked residue sum
    Case("generated frf", "0 Hz where a mass is held only through a dashpot",
         lambda: _held_by_a_dashpot().frf([0.0, 1.0]), ValueError,
         ("singular", "f = 0 Hz", "static position", "above 0")),
    Case("generated frf", "0 Hz with method='residue' (a pole at the origin)",
         lambda: _held_by_a_dashpot().frf([0.0, 1.0], method="residue"), ValueError,
         ("singular", "f = 0 Hz")),
    Case("generated frf", "method='residue' at 1e80 Hz (its terms cancel beyond double precision)",
         lambda: _pv([1.0, 1e80], method="residue"), ValueError,
         ("method='residue'", "not accurate", "'auto'")),
    Case("generated to_ss", "damping so small that the state matrices overflow",
         lambda: generated("paper_vehicle").to_ss(c=1e-305), ValueError,
         ("paper_vehicle", "overflow", "'c'", "1e-305")),
    # abcd / to_ss: the state space's own precision (tests/test_ss_rank.py)
    Case("generated abcd", "bushing stiffness kb = 1e20 N/m (the reduction's kb - c (1/c) kb "
         "cancels to 1e6 of 1e20)",
         lambda: _module("paper_vehicle").abcd(kb=1e20), ValueError,
         ("state space cannot be computed in double precision", "'kb' = 1e+20", "[N/m]",
          "refused above 0.01")),
    Case("generated to_ss", "bushing stiffness kb = 1e25 N/m",
         lambda: _module("paper_vehicle").to_ss(kb=1e25), ValueError,
         ("state space cannot be computed in double precision", "'kb' = 1e+25")),
    Case("generated abcd", "one set of a batch with kb = 1e20 N/m",
         lambda: _module("paper_vehicle").abcd(kb=[9.5e6, 1e20]), ValueError,
         ("batch index (1,)", "'kb' = 1e+20")),
    Case("params.Parameter", "a subnormal default (few digits left)",
         lambda: __import__("symrail.params", fromlist=["x"]).Parameter("k", 1e-320), ValueError,
         ("k", "1e-320", ">= 2.23e-308")),
]
