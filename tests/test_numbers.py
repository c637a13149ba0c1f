"""No silent wrong numbers from a generated module (issue 13, section 4).

References, each independent of the generated code:

- [closed] closed forms evaluated with mpmath at 60 digits from the exact parameter values:
  the damper's dynamic stiffness ``c kb s / (kb + c s)`` (a bushing ``kb`` in series with a
  dashpot ``c``) and a 2-dof chain: a mass ``m`` on a spring ``k`` and on such a damper to
  the input, ``y/u = (k + Zd) / (k + Zd + m s^2)``, ``Zd = c kb s / (kb + c s)``.
- [mp] the paper vehicle's matrices derived symbolically (symrail.derive, sympy) with the
  parameters substituted exactly and solved with mpmath at 40 digits.
- [raw] what the double-precision formulation gives when nothing checks it: the direct solve
  written in tests/conftest.py (``direct_frf``) from ``mck`` / ``output_maps``.

What the tests show: where double precision stops holding the model (a very stiff bushing),
that values inside the threshold are right to the closed form and values beyond it warn (with
an accuracy that bounds the actual error) or are refused naming the parameter; that
parameters and frequencies that are not real numbers are refused (TypeError naming them);
that extreme values give one clear ValueError naming the parameter and the batch set; and
that f = 0 gives the right value or the clear error with no stray numpy warning.
"""

import decimal
import fractions
import math
import re
import warnings

import mpmath as mp
import numpy as np
import pytest

from conftest import _built, direct_frf
from symrail import _checks, comfort, response
from symrail.codegen import build
from symrail.components import Dashpot, HydraulicDamper, Input, Mass, Spring
from symrail.model import Model
from symrail.outputs import Displacement

EPS = np.finfo(float).eps
F = np.geomspace(0.1, 10.0, 40)                    # [Hz]
CHAIN = dict(m=100.0, k=1e4, c=1e3, kb=1e6)        # [kg], [N/m], [N s/m], [N/m]


def _chain_model():
    model = Model("chain")
    model.add(Input("u"), Mass("m1", m=CHAIN["m"]), Spring("k1", a="m1", b="u", k=CHAIN["k"]),
              HydraulicDamper("hd", a="m1", b="u", c=CHAIN["c"], kb=CHAIN["kb"]),
              Displacement("y", at="m1"))
    return model


_CACHE = {}


def chain():
    """Generated module of the 2-dof chain (built in memory with this engine)."""
    if "chain" not in _CACHE:
        _CACHE["chain"] = build(_chain_model())
    return _CACHE["chain"]


def chain_closed(kb, f=F, m=CHAIN["m"], k=CHAIN["k"], c=CHAIN["c"]):
    """[closed] y/u of the chain at 60 digits."""
    mp.mp.dps = 60
    out = []
    for fx in f:
        s = 2j * mp.pi * mp.mpf(fx)
        zd = mp.mpf(c) * mp.mpf(kb) * s / (mp.mpf(kb) + mp.mpf(c) * s)
        out.append(complex((mp.mpf(k) + zd) / (mp.mpf(k) + zd + mp.mpf(m) * s * s)))
    return np.array(out)


def damper_closed(c, kb, f):
    """[closed] the damper's dynamic stiffness c kb s / (kb + c s) [N/m] at 60 digits."""
    mp.mp.dps = 60
    out = []
    for fx in f:
        s = 2j * mp.pi * mp.mpf(fx)
        out.append(complex(mp.mpf(c) * mp.mpf(kb) * s / (mp.mpf(kb) + mp.mpf(c) * s)))
    return np.array(out)


def relative(H, ref):
    """Largest error relative to the largest |ref| (one output, one input: the response)."""
    return float(np.max(np.abs(H - ref)) / np.max(np.abs(ref)))


def stated(record):
    """The accuracy a precision warning states ("accurate only to about 1e-06 ...")."""
    (w,) = [w for w in record if "accurate only to about" in str(w.message)]
    return float(re.search(r"accurate only to about ([0-9.e+-]+)", str(w.message)).group(1))


def run(fn):
    """``fn()`` with every warning recorded: (value or exception, warnings)."""
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        try:
            return fn(), record
        except ValueError as exc:
            return exc, record


# -- (a) conditioning: the threshold on closed forms ------------------------------------------
def test_stiff_bushing_threshold_on_the_chain():
    """Sweep kb over 19 decades: silent values are right to 1e-8, warned values are within
    the accuracy the warning states, refused values are ones the formulation gets wrong."""
    mod = chain()
    regime = {}
    for e in range(6, 25):
        kb = 10.0 ** e
        ref = chain_closed(kb)
        raw = relative(direct_frf(F, mod.mck(kb_hd=kb), mod.output_maps(kb_hd=kb))[0, 0], ref)
        out, record = run(lambda: mod.frf(F, kb_hd=kb))
        if isinstance(out, ValueError):
            regime[e] = "refused"
            msg = str(out)
            assert "double precision" in msg and "'kb_hd'" in msg and "1e+" in msg, msg
            assert raw > 1e-4, (e, raw)          # what would have been returned is wrong
            continue
        err = relative(out[0, 0], ref)
        assert abs(err - raw) <= 1e-6 + 10 * raw   # the same formulation, checked
        if record:
            regime[e] = "warned"
            assert "'kb_hd'" in str(record[0].message) and record[0].category is UserWarning
            assert err <= stated(record), (e, err, stated(record))
        else:
            regime[e] = "silent"
            assert err <= 1e-8, (e, err)
    kinds = [regime[e] for e in sorted(regime)]
    # one threshold each way, in this order: silent, then warned, then refused
    assert kinds == sorted(kinds, key=["silent", "warned", "refused"].index), regime
    assert {"silent", "warned", "refused"} <= set(kinds)
    # where it lies: rounding of kb against the damper's c w at the lowest frequency, the
    # chain's condition number ~ kb / (c 2 pi f_min); the warning starts where eps times
    # reaches 1e-8 and the refusal where it reaches 1e-2 (each within a decade: the
    # estimate is a bound of the actual error, not that condition number itself)
    first_warned = min(e for e in regime if regime[e] == "warned")
    first_refused = min(e for e in regime if regime[e] == "refused")
    cond = lambda e: 10.0 ** e / (CHAIN["c"] * 2 * np.pi * F[0])   # noqa: E731
    assert 1e-9 <= EPS * cond(first_warned) <= 1e-7, first_warned
    assert 1e-3 <= EPS * cond(first_refused) <= 1e-1, first_refused


def test_the_damper_module_is_exact_with_a_rigid_bushing_or_a_tiny_damping():
    """The damper alone (carbody blocked) loses nothing to a stiff bushing: no warning, and
    the closed form to 1e-12 from kb = 1e25 down, c = 1e-30 included."""
    mod = _built("damper")
    f = np.array([0.0, 0.1, 1.0, 10.0, 100.0])
    for c, kb in [(3.8e4, 1e20), (3.8e4, 1e25), (3.8e4, 1e300), (1e-30, 9.5e6),
                  (1e-300, 9.5e6), (1e30, 9.5e6)]:
        ref = damper_closed(c, kb, f)
        for method in ("auto", "direct"):
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                H = mod.frf(f, method=method, c=c, kb=kb)[0, 0]
            np.testing.assert_allclose(H, ref, rtol=1e-12, atol=0, err_msg=f"{c}, {kb}")


@pytest.fixture(scope="module")
def paper():
    return _built("paper_vehicle")


@pytest.fixture(scope="module")
def paper_exact(paper_system):
    """[mp] the paper vehicle's response at ``f`` for parameter overrides, 40 digits."""
    import sympy as sp

    def exact(f, dps=40, **over):
        vals = {k: sp.Float(repr(v), 30) for k, v in paper_system.values(**over).items()}
        mp.mp.dps = dps

        def num(mat):
            mat = mat.xreplace(vals)
            return mp.matrix([[mp.mpf(str(sp.N(e, dps))) for e in mat.row(i)]
                              for i in range(mat.rows)])

        M, C, K, Mu, Cu, Ku = (num(getattr(paper_system, k))
                               for k in ("M", "C", "K", "Mu", "Cu", "Ku"))
        Y = [num(y) for y in paper_system.Y]
        n, m = M.rows, Mu.cols
        out = np.empty((Y[0].rows, m, len(f)), complex)
        for j, fx in enumerate(f):
            s = 2j * mp.pi * mp.mpf(fx)
            Z, R = K + s * C + s * s * M, -(Ku + s * Cu + s * s * Mu)
            for col in range(m):
                x = mp.lu_solve(Z, R.column(col))
                full = mp.matrix([x[i] for i in range(n)] + [int(i == col) for i in range(m)])
                h = Y[0] * full + s * (Y[1] * full) + s * s * (Y[2] * full)
                out[:, col, j] = [complex(h[i]) for i in range(h.rows)]
        return out

    return exact


def _block_error(H, ref):
    """Error relative to the largest |ref| of all entries (one unit block: m/s^2 per m)."""
    return float(np.max(np.abs(H - ref)) / np.max(np.abs(ref)))


def test_paper_vehicle_stiff_bushing_warns_then_refuses_naming_kb(paper, paper_exact):
    f = np.array([0.5, 2.0, 8.0, 25.0])
    # default: silent and right
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        H = paper.frf(f)
    assert _block_error(H, paper_exact(f)) < 1e-12
    # kb = 1e15 N/m: a warning naming kb whose stated accuracy bounds the actual error
    out, record = run(lambda: paper.frf(f, kb=1e15))
    assert not isinstance(out, Exception) and "'kb' = 1e+15" in str(record[0].message)
    err = _block_error(out, paper_exact(f, kb=1e15))
    assert 1e-9 < err <= stated(record), (err, stated(record))
    # kb = 1e20 and 1e25 N/m (the 0.6 % and 277 %): refused, auto and direct alike,
    # naming kb; the unchecked formulation is indeed that wrong
    for kb in (1e20, 1e25):
        for method in ("auto", "direct", "residue"):
            with pytest.raises(ValueError, match=r"double precision.*'kb' = 1e\+(20|25)"):
                paper.frf(f, method=method, kb=kb)
        raw = direct_frf(f, paper.mck(kb=kb), paper.output_maps(kb=kb))
        assert _block_error(raw, paper_exact(f, kb=kb)) > 1e-3
    # in a batch: the set is named by its index, the parameter by its value
    with pytest.raises(ValueError, match=r"batch index \(2,\).*'kb' = 1e\+20"):
        paper.frf(f, kb=[9.5e6, 1e14, 1e20])
    out, record = run(lambda: paper.frf(f, kb=[9.5e6, 1e15, 1e14]))
    msg = str(record[0].message)
    assert len(record) == 1 and "2 of 3 parameter sets" in msg and "batch index (1,)" in msg


def test_paper_vehicle_tiny_damping_is_right(paper, paper_exact):
    """c = 1e-30 N s/m: the residue sum's eigenvectors are singular (poles at -kb/c), the
    direct solve is well conditioned: auto falls back and is right, with no warning."""
    f = np.geomspace(0.5, 8.0, 30)          # > 24 frequencies: the residue path, checked
    some = [0, 15, 29]
    for c in (1e-30, 1e-300):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            H = paper.frf(f, c=c)
            Hb = paper.frf(f, c=[3.8e4, c])
        assert _block_error(H[..., some], paper_exact(f[some], c=c)) < 1e-10
        np.testing.assert_array_equal(Hb[1], H)
    # a short grid is solved directly at each frequency: the same numbers
    np.testing.assert_allclose(paper.frf(f[some], c=1e-30), H[..., some], rtol=1e-12)


def test_paper_vehicle_huge_damping_and_stiff_springs_are_right_and_silent(paper, paper_exact):
    """A 1e15-1e20 N s/m damper (its node rides on the bogie) is well conditioned: right to
    1e-12 of each unit's largest response with no warning, by the direct solve (rows
    equilibrated; unscaled partial pivoting gave 2e-7 at 1e15) and the residue path.  A
    1e14 N/m coil spring makes the strokes tiny differences of the dofs: the bound keeps
    that cancellation and stays silent where the answer is right to 1e-8."""
    f = np.geomspace(0.3, 20.0, 30)
    some = [0, 10, 20, 29]
    for over, tol in ((dict(c=1e15), 1e-12), (dict(c=1e20), 1e-12), (dict(ks=1e14), 1e-8)):
        ref = paper_exact(f[some], **over)
        for method, grid in (("auto", f), ("direct", f[some]), ("auto", f[some])):
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                H = paper.frf(grid, method=method, **over)
            H = H[..., some] if grid is f else H
            for unit in set(paper.OUTPUT_UNITS.values()):   # each unit's outputs apart
                rows = [i for i, o in enumerate(paper.OUTPUTS) if paper.OUTPUT_UNITS[o] == unit]
                err = _block_error(H[rows], ref[rows])
                assert err < tol, (over, method, grid.size, unit, err)


def test_warning_and_error_name_the_parameter_that_drives_it():
    mod = chain()
    # two parameters off their defaults, one of them harmless: only kb is named
    with pytest.warns(UserWarning, match=r"'kb_hd' = 1e\+13") as record:
        mod.frf(F, kb_hd=1e13, m_m1=120.0)
    assert "m_m1" not in str(record[0].message)
    # at the defaults nothing is wrong; a model whose default is itself extreme says so
    model = _chain_model()
    model.components[-1] = HydraulicDamper("hd", a="m1", b="u", c=CHAIN["c"], kb=1e20)
    with pytest.raises(ValueError, match="at \\(or near\\) the default values"):
        build(model).frf(F)


# -- (b) what is a number ---------------------------------------------------------------------
class _ArrayLike:
    """An array-like (as pandas or xarray objects are): numpy reads it through __array__."""

    def __init__(self, values):
        self.values = np.asarray(values, dtype=float)

    def __array__(self, dtype=None, copy=None):
        return self.values if dtype is None else self.values.astype(dtype)


NOT_NUMBERS = {
    "complex array": np.array([1e3 + 1e2j]),
    "numpy complex scalar": np.complex128(1e3),
    "Python complex": 1e3 + 0j,
    "datetime64": np.datetime64("2024-01-01"),
    "timedelta64": np.timedelta64(1000, "s"),
    "masked array": np.ma.array([1e3, -1.0], mask=[False, True]),
    "masked array, nothing masked": np.ma.array([1e3, 2e3]),
    "list of booleans": [True, False],
    "tuple with a boolean": (1e3, True),
    "numpy bool": np.bool_(True),
    "object array with None": np.array([1e3, None], dtype=object),
    "object array with a bool": np.array([1e3, True], dtype=object),
    "string array": np.array(["1e3"]),
    "bytes": b"1000",
}


@pytest.mark.parametrize("name", sorted(NOT_NUMBERS))
def test_a_parameter_that_is_not_real_numbers_is_a_type_error(name):
    with pytest.raises(TypeError, match=r"chain: parameter 'c_hd' \[N s/m\] must be a real"):
        chain().frf(F, c_hd=NOT_NUMBERS[name])
    with pytest.raises(TypeError, match="'c_hd'"):
        chain().mck(c_hd=NOT_NUMBERS[name])


@pytest.mark.parametrize("name", sorted(NOT_NUMBERS))
def test_frequencies_that_are_not_real_numbers_are_a_type_error(name):
    value = NOT_NUMBERS[name]
    with pytest.raises(TypeError, match=r"chain: f_hz \(frequencies \[Hz\]\) must be a real"):
        chain().frf(value)
    with pytest.raises(TypeError, match="f_hz"):
        chain().to_frd(value)
    with pytest.raises(TypeError, match=r"weighted_rms: f_hz must be a real"):
        comfort.weighted_rms(value, np.ones(np.size(value)), "Wb")


def test_real_numbers_of_every_kind_are_taken_as_the_float():
    mod = chain()
    ref = mod.frf(F, c_hd=1500.0)
    for value in (fractions.Fraction(3000, 2), decimal.Decimal("1500"), np.float32(1500.0),
                  np.int64(1500), 1500, np.array(1500.0), _ArrayLike(1500.0)):
        np.testing.assert_array_equal(mod.frf(F, c_hd=value), ref, err_msg=repr(value))
    batch = mod.frf(F, c_hd=np.array([1500.0, 2000.0]))
    for value in ([1500, 2000], (fractions.Fraction(1500), 2000.0), _ArrayLike([1500, 2000]),
                  np.array([decimal.Decimal(1500), 2000], dtype=object)):
        np.testing.assert_array_equal(mod.frf(F, c_hd=value), batch, err_msg=repr(value))
    np.testing.assert_array_equal(mod.frf(_ArrayLike(F)), mod.frf(F))
    np.testing.assert_array_equal(mod.frf(list(F)), mod.frf(F))


def test_shared_validator_has_the_same_rules():
    for name, value in NOT_NUMBERS.items():
        with pytest.raises(TypeError, match="band_rms: psd"):
            response.band_rms(F, value, (0.5, 5.0))
        with pytest.raises(TypeError, match="input_delays: positions"):
            response.input_delays(value, 80.0)
    for H in (np.ones((1, 2, F.size), bool), np.ma.ones((1, 2, F.size)),
              np.full((1, 2, F.size), np.datetime64("2024-01-01"))):
        with pytest.raises(TypeError, match="track_response: H must be a complex array"):
            response.track_response(H, F, [8.75, -8.75], 80.0)
    with pytest.raises(TypeError, match="weighted_rms: band"):
        comfort.weighted_rms(F, np.ones(F.size), "Wb", band=(True, 5.0))
    with pytest.raises(TypeError, match="speed"):
        _checks.positive("f", "speed", np.complex128(80.0))
    assert _checks.positive("f", "speed", fractions.Fraction(160, 2)) == 80.0
    np.testing.assert_array_equal(_checks.frequencies("f", _ArrayLike([1, 2])), [1.0, 2.0])


# -- (c) extreme values: one clear ValueError naming the parameter and the set ----------------
@pytest.mark.parametrize("value, words", [
    (10 ** 400, ("'c_hd'", "401 digits", "double precision")),
    (1e-320, ("'c_hd'", "1e-320", "subnormal")),
    (math.nan, ("'c_hd'", "nan", "finite")),
    (-math.inf, ("'c_hd'", "-inf", "finite")),
    (0.0, ("'c_hd'", "0.0", "> 0")),
])
def test_an_out_of_range_parameter_is_a_value_error(value, words):
    for call in (lambda: chain().frf(F, c_hd=value), lambda: chain().abcd(c_hd=value),
                 lambda: chain().mck(c_hd=[1e3, value])):
        with pytest.raises(ValueError) as err:
            call()
        assert all(w in str(err.value) for w in words), str(err.value)
    with pytest.raises(ValueError, match=r"'c_hd'.*at index \(1,\)"):
        chain().frf(F, c_hd=[1e3, value])


@pytest.mark.parametrize("f, words", [
    ([1.0, 1e154], ("f_hz", "1e+154", "index (1,)", "2.1e+153")),
    ([1.0, 10 ** 400], ("f_hz", "401 digits")),
    ([math.nan], ("f_hz", "nan", "finite")),
    ([1.0, -2.0], ("f_hz", "-2.0", ">= 0", "index (1,)")),
])
def test_an_out_of_range_frequency_is_a_value_error(f, words):
    for method in ("auto", "direct", "residue"):
        with pytest.raises(ValueError) as err:
            chain().frf(f, method=method)
        assert all(w in str(err.value) for w in words), str(err.value)


def test_overflow_in_products_or_response_names_the_set(paper):
    # a modal mass of 1e300 kg at 1e10 Hz: 4 pi^2 f^2 m overflows
    big = dict(m_carbody_bending_1=[4e4, 1e300], f_carbody_bending_1=1e10)
    for call in (lambda: paper.frf(F, **big), lambda: paper.mck(**big),
                 lambda: paper.abcd(**big), lambda: paper.frf(F, method="direct", **big)):
        with pytest.raises(ValueError, match=r"overflow.*batch index \(1,\).*"
                                             r"'m_carbody_bending_1' = 1e\+300"):
            call()
    # a scalar modal frequency of 1e200 Hz: 4 pi^2 f^2 m in Python floats raises
    # OverflowError (numpy would give inf); the same clear error
    for call in (lambda: paper.frf(F, f_carbody_bending_1=1e200),
                 lambda: paper.mck(f_carbody_bending_1=1e200),
                 lambda: paper.abcd(f_carbody_bending_1=1e200)):
        with pytest.raises(ValueError, match=r"overflow.*'f_carbody_bending_1' = 1e\+200"):
            call()
    # a damping of 1e308 N s/m: 2 pi f c overflows at the frequencies above 0.28 Hz
    with pytest.raises(ValueError, match=r"overflows double precision at f = .*'c' = 1e\+308"):
        paper.frf(F, c=1e308)
    # the response itself overflows at 1e152 Hz ((2 pi f)^2 x 1e4 kg > 1.8e308)
    with pytest.raises(ValueError, match=r"overflows double precision at f = 1e\+152 Hz"):
        paper.frf([1.0, 1e152])
    # 1e100 Hz is far but fine: the masses alone act; the response is -Mu/M-like, finite
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.all(np.isfinite(paper.frf([1.0, 1e100])))


def test_batch_errors_name_the_global_index_when_split_over_threads():
    """24 sets are split over threads (one per core, 8+ sets each): the index named is the
    set's place in the whole batch, in two dimensions as well."""
    mod = chain()
    kb = np.full(24, 1e6)
    kb[19] = 1e20
    with pytest.raises(ValueError, match=r"batch index \(19,\).*'kb_hd' = 1e\+20"):
        mod.frf(F, kb_hd=kb)
    with pytest.raises(ValueError, match=r"batch index \(4, 3\).*'kb_hd' = 1e\+20"):
        mod.frf(F, kb_hd=kb.reshape(6, 4))
    m = np.full((4, 6), 100.0)
    m[2, 5] = 1e300
    with pytest.raises(ValueError, match=r"overflow.*batch index \(2, 5\)"):
        mod.frf([1e5], m_m1=m)


# -- (d) f = 0: the right value or the clear error, no stray numpy warning ---------------------
def _free_models():
    dashpot_only = Model("dashpot_only")     # a mass held only through a dashpot
    dashpot_only.add(Input("u"), Mass("m1", m=1.0), Dashpot("d1", a="m1", b="u", c=1.0),
                     Displacement("y", at="m1"))
    free_damper = Model("free_damper")       # ... through a bushing and a dashpot in series
    free_damper.add(Input("u"), Mass("m1", m=1.0),
                    HydraulicDamper("hd", a="m1", b="u", c=1.0, kb=100.0),
                    Displacement("y", at="m1"))
    return [build(dashpot_only), build(free_damper)]


CALLS = {
    "frf auto": lambda mod, f: mod.frf(f),
    "frf direct": lambda mod, f: mod.frf(f, method="direct"),
    "frf residue": lambda mod, f: mod.frf(f, method="residue"),
    "to_frd": lambda mod, f: mod.to_frd(f).frdata,
}


@pytest.mark.parametrize("call", sorted(CALLS))
def test_zero_hz_where_nothing_holds_a_mass_statically_is_the_clear_error(call):
    for mod in _free_models():
        with warnings.catch_warnings():
            warnings.simplefilter("error")          # a numpy RuntimeWarning would raise
            with pytest.raises(ValueError, match=r"singular at f = 0 Hz.*static position"):
                CALLS[call](mod, [0.0, 1.0])
            mod.abcd()                              # the state space exists (no division)


@pytest.mark.parametrize("call", sorted(CALLS))
def test_zero_hz_is_the_static_value(call, paper):
    """The chain at 0 Hz follows its input (y/u = 1, [closed] at s = 0); the paper vehicle's
    accelerations are 0 there (s^2 times a finite displacement) and any other output is
    finite."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        H = CALLS[call](chain(), [0.0, 1.0])
        np.testing.assert_allclose(np.asarray(H)[0, 0], chain_closed(1e6, [0.0, 1.0]),
                                   rtol=1e-12)
        Hp = np.asarray(CALLS[call](paper, [0.0, 1.0]))
    accel = [i for i, o in enumerate(paper.OUTPUTS) if paper.OUTPUT_UNITS[o] == "m/s^2"]
    assert accel and np.all(Hp[accel, :, 0] == 0) and np.all(np.isfinite(Hp))


def test_residue_method_raises_where_it_would_be_wrong(paper, paper_exact):
    """method='residue' is checked like auto but raises instead of falling back: at 1e80 Hz
    the accelerations, which tend to a constant there, are s^2 times pole terms of order
    1/w, whose cancellation double precision cannot hold (the error is many times the
    value); auto falls back to the direct solve and is right."""
    f = np.array([1.0, 1e80])
    with pytest.raises(ValueError, match="method='residue' is not accurate.*'auto'"):
        paper.frf(f, method="residue")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        H = paper.frf(f)
    # (120 digits: mpmath's LU needs each row above its norm x 10^-dps, and at 1e80 Hz the
    # masses' rows are 1e83 times the dampers' nodes')
    assert _block_error(H, paper_exact(f, dps=120)) < 1e-12


def test_a_very_stiff_damper_is_solved_to_the_contract(paper, paper_exact):
    """c = 1e20 N s/m: each damper node's row carries j w c ~ 3e21 beside the carbody's
    ~1e6.  LU with partial pivoting is backward stable only normwise, and alone it lost
    4e-3 of the floor response against mpmath here, silently (the precision bound assumes
    a componentwise backward-stable solve); the refined solve (Skeel's one step of
    iterative refinement) restores that, and every method agrees with the 40-digit
    reference of the symbolic matrices to 1e-12."""
    f = np.array([0.7, 4.76, 9.29, 17.0, 25.0])
    acc = [i for i, o in enumerate(paper.OUTPUTS) if paper.OUTPUT_UNITS[o] == "m/s^2"]
    ref = paper_exact(f, c=1e20)[acc]
    # the case is hard for plain LU: without refinement the floor response is wrong
    mats, Y = paper.mck(c=1e20), paper.output_maps(c=1e20)
    plain = []
    for fx in f:
        w = 2 * np.pi * fx
        Z = mats["K"] - w ** 2 * mats["M"] + 1j * w * mats["C"]
        R = -(mats["Ku"] + 1j * w * mats["Cu"] - w ** 2 * mats["Mu"])
        X = np.concatenate([np.linalg.solve(Z, R), np.eye(2)])
        plain.append((Y[0] + 1j * w * Y[1] - w ** 2 * Y[2]) @ X)
    plain = np.moveaxis(np.array(plain), 0, -1)[acc]
    assert _block_error(plain, ref) > 1e-4
    grid = np.concatenate([f, np.linspace(0.1, 30.0, 40)])      # > 24: the main path too
    for method in ("auto", "direct", "residue", "condensed"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            H = paper.frf(grid, method=method, c=1e20)[acc][..., :f.size]
        assert _block_error(H, ref) < 1e-12, method
