"""Tests of symrail.weightings and symrail.comfort.

Reference values and their sources:

- ISO 8041-1:2017 Annex B, Tables B.1 (Wb, the BS 6841 / ISO 2631-4 form),
  B.3 (Wd) and B.8 (Wk): design-goal weighting factor (4 significant
  figures) and phase at the true one-third-octave centres 10^(n/10) Hz,
  n = -10 ... 26 (as transcribed in the open project jmrplens/phonometry,
  tests/reference_data/vibration.py).
- ISO 8041-1:2017 Table 1: Wb 0.8126 and Wd 0.1261 at 100 rad/s (as quoted
  by ZETLAB's description of its weighting filters).
- ISO 2631-1:1997 Table 3: Wk factors x 1000 at the nominal band centres
  1-80 Hz.
- Sperling's sinusoid formula Wz = 0.896 (a^3 F(f) / f)^0.1, a [cm/s^2]
  peak, with the piecewise correction factor F(f) (vertical: 0.325 f^2 for
  0.5-5.9 Hz, 400/f^2 for 5.9-20 Hz, 1 above; lateral: 0.8 f^2 for
  0.5-5.4 Hz, 650/f^2 for 5.4-26 Hz, 1 above): V. K. Garg and
  R. V. Dukkipati, *Dynamics of railway vehicle systems*, 1984, ch. 11.
- Closed forms: filter asymptotes, trapezoid exactness, the Wilson-Hilferty
  chi-square quantile, the linear-interpolation percentile.
"""

import control
import numpy as np
import pytest
import scipy.integrate

from symrail import comfort, weightings
from symrail.comfort import (en12299_comfort, percentile95, running_rms, sperling,
                             stationary_p95, weight_time_history, weighted_rms,
                             weighting, weighting_tf)

NAMES = ("Wk", "Wd", "Wb", "Wb-bs6841")

# ISO 8041-1:2017 Annex B, band numbers n = -10 ... 26 (f = 10^(n/10) Hz).
ANNEX_B_N = np.arange(-10, 27)
ANNEX_B_FACTOR = {
    "Wk": [0.03121, 0.04931, 0.07756, 0.1207, 0.1832, 0.2644, 0.3504, 0.4188, 0.4588,
           0.4767, 0.4825, 0.4846, 0.4935, 0.5308, 0.6335, 0.8071, 0.9648, 1.039, 1.054,
           1.037, 0.9884, 0.8989, 0.7743, 0.6373, 0.5103, 0.4031, 0.316, 0.2451, 0.1857,
           0.1339, 0.08873, 0.05311, 0.02922, 0.01528, 0.007795, 0.003935, 0.001978],
    "Wd": [0.06242, 0.09867, 0.1553, 0.242, 0.3682, 0.533, 0.7097, 0.854, 0.9443, 0.9914,
           1.011, 1.007, 0.9707, 0.8913, 0.7733, 0.6398, 0.5143, 0.4081, 0.3226, 0.255,
           0.2017, 0.1597, 0.1266, 0.1004, 0.07958, 0.06299, 0.04965, 0.03872, 0.02946,
           0.0213, 0.01414, 0.008478, 0.004668, 0.002442, 0.001246, 0.0006293, 0.0003164],
    "Wb-bs6841": [0.02494, 0.03941, 0.06198, 0.09645, 0.1464, 0.2113, 0.28, 0.3347, 0.3666,
                  0.3808, 0.3853, 0.3864, 0.3916, 0.4168, 0.496, 0.6653, 0.885, 1.026,
                  1.054, 1.026, 0.9745, 0.9042, 0.8144, 0.7088, 0.5973, 0.4906, 0.395,
                  0.3118, 0.2389, 0.1734, 0.1154, 0.06929, 0.03818, 0.01999, 0.0102,
                  0.005154, 0.002591],
}
# ISO 8041-1:2017 Table B.8 (Wk), phase [deg] (180 deg added, one branch).
ANNEX_B_WK_PHASE = [159.8, 154.3, 147.1, 137.7, 125.4, 109.9, 92.2, 74.54, 59.44, 47.96,
                    40.06, 35.55, 34.48, 36.45, 37.98, 32.73, 20.35, 6.309, -6.841, -19.73,
                    -33.3, -47.62, -61.84, -75.03, -87.02, -98.35, -109.9, -122.7, -137.6,
                    -155.2, -174.8, -194.1, -210.7, -224.0, -234.2, -241.9, -247.9]
# ISO 2631-1:1997 Table 3, Wk x 1000 at nominal frequencies [Hz].
ISO2631_F_NOMINAL = [1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5,
                     40, 50, 63, 80]
ISO2631_WK_X1000 = [482, 484, 494, 531, 631, 804, 967, 1039, 1054, 1036, 988, 902, 768, 636,
                    513, 405, 314, 246, 186, 132]


def _half_unit_4_sig(values):
    """Half a unit in the 4th significant figure (print rounding of Annex B)."""
    v = np.asarray(values)
    return 0.5 * 10.0 ** (np.floor(np.log10(v)) - 3)


# ------------------------------------------------------------------ weightings
@pytest.mark.parametrize("name", sorted(ANNEX_B_FACTOR))
def test_magnitude_matches_iso8041_annex_b(name):
    f = 10.0 ** (ANNEX_B_N / 10.0)
    table = np.array(ANNEX_B_FACTOR[name])
    got = np.abs(weighting(name, f))
    assert np.all(np.abs(got - table) <= _half_unit_4_sig(table) * 1.001)


def test_wk_phase_matches_iso8041_table_b8():
    f = 10.0 ** (ANNEX_B_N / 10.0)
    got = np.degrees(np.angle(weighting("Wk", f)))
    diff = (got - np.array(ANNEX_B_WK_PHASE) + 180.0) % 360.0 - 180.0
    np.testing.assert_allclose(diff, 0.0, atol=0.06)  # 4 significant figures printed


def test_wk_matches_iso2631_table3():
    got = 1000.0 * np.abs(weighting("Wk", np.array(ISO2631_F_NOMINAL, dtype=float)))
    # the table prints integers at nominal frequencies: within one unit
    np.testing.assert_allclose(got, ISO2631_WK_X1000, atol=1.0)


def test_reference_frequency_values_iso8041_table1():
    f_ref = 100.0 / (2 * np.pi)  # 100 rad/s
    np.testing.assert_allclose(abs(weighting("Wb-bs6841", f_ref)), 0.8126, atol=5e-5)
    np.testing.assert_allclose(abs(weighting("Wd", f_ref)), 0.1261, atol=5e-5)


@pytest.mark.parametrize("name", NAMES)
def test_closed_form_equals_transfer_function(name):
    f = np.logspace(-2, 3, 400)
    tf = weighting_tf(name)
    assert isinstance(tf, control.TransferFunction)
    np.testing.assert_allclose(weighting(name, f), tf(2j * np.pi * f), rtol=1e-10)
    for sec in weightings.sections(name):  # section by section, too
        np.testing.assert_allclose(sec.response(f), sec.tf(2j * np.pi * f), rtol=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_asymptotes(name):
    p = weightings.parameters(name)
    step_dc = (p.f5 / p.f6) ** 2 if p.f5 is not None else 1.0
    # f << f1: high-pass ~ (f/f1)^2, everything else at its DC gain
    f_lo = np.array([1e-5, 1e-4])
    np.testing.assert_allclose(np.abs(weighting(name, f_lo)),
                               p.gain * step_dc * (f_lo / p.f1) ** 2, rtol=1e-3)
    # f >> f2: low-pass ~ (f2/f)^2, transition ~ f4^2/(f3 f), step -> 1
    f_hi = np.array([1e6, 1e7])
    np.testing.assert_allclose(np.abs(weighting(name, f_hi)),
                               p.gain * (p.f2 / f_hi) ** 2 * p.f4 ** 2 / (p.f3 * f_hi),
                               rtol=1e-3)
    assert weighting(name, 0.0) == 0.0
    # slopes: +40 dB/decade at low f, -60 dB/decade at high f
    slope = np.diff(np.log10(np.abs(weighting(name, np.array([1e-4, 1e-3, 1e6, 1e7])))))
    np.testing.assert_allclose(slope[[0, 2]], [2.0, -3.0], atol=1e-3)


def test_en12299_wb_low_frequency_gain_is_0_4():
    # EN 12299 writes the step with DC gain K = 0.4: K_hf (f5/f6)^2 = 0.4
    f = 1e-4
    np.testing.assert_allclose(abs(weighting("Wb", f)) / (f / 0.4) ** 2, 0.4, rtol=1e-3)


# ---------------------------------------------------------------- weighted rms
def _line_psd(f0, amplitude, df=0.01, f_max=200.0):
    """One-sided PSD of a sinusoid: one grid line of area A^2/2 (trapezoid-exact)."""
    f = np.arange(0.0, f_max + df / 2, df)
    psd = np.zeros_like(f)
    k = int(round(f0 / df))
    psd[k] = amplitude ** 2 / 2.0 / df
    return f, psd, f[k]


@pytest.mark.parametrize("name", NAMES + (None, "none"))
@pytest.mark.parametrize("f0", [0.7, 3.15, 6.3, 12.5, 40.0])
def test_weighted_rms_of_sinusoid(name, f0):
    amp = 0.3
    f, psd, f0 = _line_psd(f0, amp)
    w = 1.0 if name in (None, "none") else abs(weighting(name, f0))
    np.testing.assert_allclose(weighted_rms(f, psd, name), w * amp / np.sqrt(2), rtol=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_weighted_rms_white_noise_against_quad(name):
    s0 = 0.02
    f = np.linspace(0.013, 199.9, 15000)  # band edges 0.5, 80 fall between nodes
    psd = np.full_like(f, s0)
    ref, _ = scipy.integrate.quad(lambda x: abs(weighting(name, x)) ** 2 * s0, 0.5, 80.0,
                                  limit=200, points=[1, 2, 5, 10, 20])
    np.testing.assert_allclose(weighted_rms(f, psd, name, band=(0.5, 80.0)), np.sqrt(ref),
                               rtol=1e-5)


def test_band_edges_interpolated_and_clipped():
    f = np.linspace(0.0, 10.0, 11)  # coarse grid, 1 Hz steps
    psd = 0.1 * f  # linear: edge interpolation and trapezoid are exact
    lo, hi = 2.3, 7.6
    np.testing.assert_allclose(weighted_rms(f, psd, None, band=(lo, hi)) ** 2,
                               0.05 * (hi ** 2 - lo ** 2), rtol=1e-12)
    # a band wider than the grid integrates the grid only, and says so
    with pytest.warns(UserWarning, match=r"band 0.5-80 Hz reaches beyond .*covers 0.5-10 Hz"):
        wide = weighted_rms(f, psd, None, band=(0.5, 80.0))
    np.testing.assert_allclose(wide ** 2, 0.05 * (10.0 ** 2 - 0.5 ** 2), rtol=1e-12)
    with pytest.warns(UserWarning, match="weighted_rms: band 0.5-80 Hz"):   # the default
        weighted_rms(f, psd, "Wb")
    np.testing.assert_allclose(weighted_rms(f, psd, None, band=None) ** 2, 5.0, rtol=1e-12)


# ------------------------------------------------------------------- Sperling
def _sperling_classical(a_cm, f, direction):
    if direction == "vertical":
        corr = 0.325 * f ** 2 if f < 5.9 else (400.0 / f ** 2 if f < 20 else 1.0)
    else:
        corr = 0.8 * f ** 2 if f < 5.4 else (650.0 / f ** 2 if f < 26 else 1.0)
    return 0.896 * (a_cm ** 3 * corr / f) ** 0.1


@pytest.mark.parametrize("direction", ["vertical", "lateral"])
@pytest.mark.parametrize("f0", [0.8, 1.0, 2.0, 3.0, 4.0, 5.3, 5.5, 5.8, 6.0, 7.0, 8.0, 10.0])
def test_sperling_b_curve_against_classical_formula(direction, f0):
    # the smooth B-curve is a fit of Sperling's piecewise F(f): within 3.3 % of his sinusoid
    # formula on 0.8-10 Hz, the largest errors next to F's breaks at 5.4 / 5.9 Hz
    amp = 0.5  # [m/s^2] peak = 50 cm/s^2
    f, psd, f0 = _line_psd(f0, amp, f_max=40.0)
    np.testing.assert_allclose(sperling(f, psd, direction),
                               _sperling_classical(100 * amp, f0, direction), rtol=0.033)


@pytest.mark.parametrize("direction, f0, low", [("vertical", 0.5, 0.035), ("lateral", 0.5, 0.057),
                                                ("vertical", 30.0, 0.135),
                                                ("lateral", 30.0, 0.076)])
def test_sperling_b_curve_deviation_at_the_band_ends(direction, f0, low):
    # the deviations the docstrings and README state, against the sinusoid formula
    amp = 0.5
    f, psd, f0 = _line_psd(f0, amp, f_max=40.0)
    # band=None: a line on the default band edge (0.5 or 30 Hz) would count half
    ratio = sperling(f, psd, direction, band=None) / _sperling_classical(100 * amp, f0, direction)
    assert ratio == pytest.approx(1.0 - low, abs=0.001)


@pytest.mark.parametrize("direction", ["vertical", "lateral"])
@pytest.mark.parametrize("f0", [0.6, 1.0, 3.0, 5.0, 5.3, 5.5, 5.8, 6.0, 7.0, 12.0, 18.0, 19.9,
                                20.1, 22.0, 25.9, 26.1, 27.0, 29.5])
def test_sperling_classical_form_matches_the_sinusoid_formula_over_0_5_30_hz(direction, f0):
    # the spectral (PSD) form with Sperling's piecewise F(f) reproduces his sinusoid formula
    # (written independently in _sperling_classical) at every frequency of 0.5-30 Hz, next
    # to the breaks of F included; exact but for rounding (Wz ~ F^0.1, so a loose
    # tolerance would hide a 20 % error in F)
    amp = 0.5
    f, psd, f0 = _line_psd(f0, amp, f_max=40.0)
    np.testing.assert_allclose(sperling(f, psd, direction, form="classical"),
                               _sperling_classical(100 * amp, f0, direction), rtol=1e-9)


def test_sperling_scales_with_amplitude_power_0_3():
    f, psd, _ = _line_psd(4.0, 0.2, f_max=40.0)
    np.testing.assert_allclose(sperling(f, 4.0 * psd) / sperling(f, psd), 2.0 ** 0.3,
                               rtol=1e-12)
    np.testing.assert_allclose(sperling(f, psd, "lateral") / sperling(f, psd), 1.25 ** 0.3,
                               rtol=1e-12)


# ------------------------------------------------------------------ EN 12299
def _wilson_hilferty_chi2_95(nu):
    z = 1.6448536269514722  # standard normal 95 % quantile
    return nu * (1.0 - 2.0 / (9.0 * nu) + z * np.sqrt(2.0 / (9.0 * nu))) ** 3


def test_stationary_p95_closed_form_band_limited_white():
    s0, fa, fb, window = 0.01, 1.0, 9.0, 5.0
    f = np.linspace(fa, fb, 801)
    psd = np.full_like(f, s0)
    sigma = np.sqrt(s0 * (fb - fa))
    nu = 2.0 * (fb - fa) * window  # statistical bandwidth of an ideal band = its width
    np.testing.assert_allclose(stationary_p95(f, psd, None, window=window),
                               sigma * np.sqrt(_wilson_hilferty_chi2_95(nu) / nu), rtol=1e-3)
    np.testing.assert_allclose(stationary_p95(f, psd, None, method="rms"), sigma, rtol=1e-12)
    np.testing.assert_allclose(en12299_comfort(f, psd, method="rms"),
                               6.0 * weighted_rms(f, psd, "Wb", band=None), rtol=1e-12)


@pytest.mark.parametrize("fa, fb", [(1.0, 20.0), (0.8, 3.0)])
def test_en12299_frequency_domain_against_time_domain(fa, fb):
    # Gaussian stationary signal with one-sided PSD s0 on [fa, fb]
    rng = np.random.default_rng(20240611)
    fs, duration, s0 = 128.0, 2000.0, 0.01
    n = int(fs * duration)
    t = np.arange(n) / fs
    fk = np.fft.rfftfreq(n, 1.0 / fs)
    g = np.where((fk >= fa) & (fk <= fb), s0, 0.0)
    coef = (rng.standard_normal(fk.size) + 1j * rng.standard_normal(fk.size))
    a = np.fft.irfft(coef * np.sqrt(g * fk[1] / 4.0) * n, n=n)
    blocks = running_rms(t, weight_time_history(t, a, "Wb"), window=5.0)
    n_mv_time = 6.0 * percentile95(blocks)

    f = np.linspace(0.0, fs / 2, 20001)
    psd = np.where((f >= fa) & (f <= fb), s0, 0.0)
    np.testing.assert_allclose(np.sqrt(np.mean(blocks ** 2)),
                               weighted_rms(f, psd, "Wb", band=None), rtol=0.02)
    n_mv_chi2 = en12299_comfort(f, psd)
    n_mv_rms = en12299_comfort(f, psd, method="rms")
    np.testing.assert_allclose(n_mv_chi2, n_mv_time, rtol=0.03)
    assert abs(n_mv_rms / n_mv_time - 1.0) > 0.05  # the rms alone misses the spread


# --------------------------------------------------------------- time domain
@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("f0", [1.0, 6.3, 16.0])
def test_time_filter_sinusoid(name, f0):
    fs, amp = 2000.0, 0.7
    t = np.arange(0.0, 30.0, 1.0 / fs)
    y = weight_time_history(t, amp * np.sin(2 * np.pi * f0 * t), name)
    steady = t >= 15.0  # after the start-up transient; 15 s holds whole periods
    rms = np.sqrt(np.mean(y[steady] ** 2))
    # physical: |W(f0)| A / sqrt(2) up to the bilinear warping (2e-4 at 16 Hz)
    w = weighting(name, f0)
    np.testing.assert_allclose(rms, abs(w) * amp / np.sqrt(2), rtol=5e-4)
    expected = abs(w) * amp * np.sin(2 * np.pi * f0 * t[steady] + np.angle(w))
    np.testing.assert_allclose(y[steady], expected, atol=2e-3 * abs(w) * amp)
    # exact: the bilinear filter at f0 is the analog one at tan(pi f0/fs) fs/pi
    w_warped = weighting(name, np.tan(np.pi * f0 / fs) * fs / np.pi)
    np.testing.assert_allclose(rms, abs(w_warped) * amp / np.sqrt(2), rtol=1e-6)


def test_time_filter_against_python_control_simulation():
    fs = 1000.0
    t = np.arange(0.0, 10.0, 1.0 / fs)
    rng = np.random.default_rng(7)
    freqs, phases = [0.8, 2.9, 7.3, 13.1], rng.uniform(0, 2 * np.pi, 4)
    ramp = np.sin(0.5 * np.pi * np.minimum(t, 1.0)) ** 2  # smooth start from rest
    a = ramp * sum(np.sin(2 * np.pi * fk * t + pk) for fk, pk in zip(freqs, phases))
    # python-control: continuous-time simulation, input linear between samples
    ref = control.forced_response(weighting_tf("Wk"), T=t, U=a).outputs
    got = weight_time_history(t, a, "Wk")
    np.testing.assert_allclose(got, ref, atol=1e-3 * np.max(np.abs(ref)))
    np.testing.assert_array_equal(weight_time_history(t, a, None), a)


def test_running_rms_and_percentile():
    fs = 100.0
    t = np.arange(0.0, 12.0, 1.0 / fs)  # 2 full 5-s windows, the last 2 s dropped
    a = np.where(t < 5.0, 3.0, 2.0 * np.sin(2 * np.pi * 2.0 * t))
    np.testing.assert_allclose(running_rms(t, a), [3.0, np.sqrt(2.0)], rtol=1e-12)
    np.testing.assert_allclose(running_rms(t, a, window=1.0)[:5], 3.0, rtol=1e-12)
    # linear interpolation: rank 0.95 (N - 1) = 94.05 -> 95 + 0.05 * (96 - 95)
    assert percentile95(np.arange(1.0, 101.0)) == pytest.approx(95.05, rel=1e-12)


# ---------------------------------------------------------------- validation
F = np.linspace(0.0, 50.0, 101)
PSD = np.full_like(F, 0.01)
T = np.arange(0.0, 12.0, 0.01)


@pytest.mark.parametrize("call, match", [
    (lambda: weighting("Wx", 1.0), "name='Wx'.*Wk"),
    (lambda: weighting_tf("W"), "name='W'"),
    (lambda: weighting("Wk", -1.0), "f_hz"),
    (lambda: weighting("Wk", [1.0, np.nan]), "f_hz"),
    (lambda: weighting("Wk", []), "f_hz"),
    (lambda: weighted_rms(F, -PSD, "Wk"), "psd"),
    (lambda: weighted_rms(F, PSD[:-1], "Wk"), "psd"),
    (lambda: weighted_rms(F[::-1], PSD, "Wk"), "f_hz"),
    (lambda: weighted_rms(np.where(F > 3, np.inf, F), PSD, "Wk"), "f_hz"),
    (lambda: weighted_rms(F, np.where(F > 3, np.nan, PSD), "Wk"), "psd"),
    (lambda: weighted_rms(F, PSD, "Wq"), "name='Wq'"),
    (lambda: weighted_rms(F, PSD, "Wk", band=(80.0, 0.5)), "band"),
    (lambda: weighted_rms(F, PSD, "Wk", band=(5.0, 5.0)), "band"),
    (lambda: weighted_rms(F, PSD, "Wk", band=(60.0, 80.0)), "band"),
    (lambda: weighted_rms(F, PSD, "Wk", band=(0.5, np.nan)), "band"),
    (lambda: sperling(F, PSD, direction="up"), "direction"),
    (lambda: sperling(F, -PSD), "psd"),
    (lambda: stationary_p95(F, PSD, method="p99"), "method"),
    (lambda: stationary_p95(F, PSD, window=0.0), "window"),
    (lambda: en12299_comfort(F, PSD[:5]), "psd"),
    (lambda: running_rms(T ** 2, T), "t"),
    (lambda: running_rms(T, T[:-1]), "a"),
    (lambda: running_rms(T, T, window=20.0), "window"),
    (lambda: weight_time_history(T, np.where(T > 1, np.nan, T), "Wk"), "a"),
    (lambda: weight_time_history(T, T, "Wz"), "name='Wz'"),
    (lambda: percentile95([]), "values"),
    (lambda: percentile95([1.0, np.inf]), "values"),
    (lambda: weightings.highpass(0.0), "f1"),
    (lambda: weightings.upward_step(2.5, 0.8, 4.0, -1.0), "q6"),
])
def test_invalid_inputs_raise_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("call", [
    lambda: weighting("Wk", "1 Hz"),
    lambda: weightings.highpass("a"),
    lambda: running_rms(T, T, window="5 s"),
    lambda: weighted_rms("f", PSD, "Wk"),
])
def test_wrong_types_raise_type_error(call):
    with pytest.raises(TypeError):
        call()


def test_public_names():
    assert set(comfort.known_weightings()) == set(NAMES)
    assert weighting is weightings.weighting
