"""Tests of chassiskit.ride.iso2631: ISO 2631-1 weightings, their discretisation, a_w, VDV, crest factor."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, signal

from chassiskit.errors import InputError
from chassiskit.ride import iso2631
from chassiskit.ride.iso2631 import (
    WEIGHTINGS,
    crest_factor,
    vdv,
    weight_signal,
    weighted_rms,
    weighting_parameters,
    weighting_response,
    weighting_tf,
    weighting_zpk,
)


@pytest.fixture
def rng():
    return np.random.default_rng(26311997)


# --------------------------------------------------------------------------------------------
# Independent re-statement of ISO 2631-1:1997 Annex A, written in the standard's own
# p-form (1 + p/(Q w) + (p/w)^2) rather than the library's factored zpk, with the parameter
# table typed in again from the Larson Davis HVM200 Reference Manual, Table 3.1 ("source:
# ISO 8041"), https://manualshive.com/en/manual/larson-davis/hvm200/3698114?page=33 .
# Columns: f1, f2, f3, f4, Q4, f5, Q5, f6, Q6, K (Q1 = Q2 = 1/sqrt(2)); None is "infinite".
# --------------------------------------------------------------------------------------------
ANNEX_A = {
    "Wb": (0.4, 100, 16, 16, 0.55, 2.5, 0.9, 4, 0.95, 1.024),
    "Wc": (0.4, 100, 8, 8, 0.63, None, 1, None, 1, 1),
    "Wd": (0.4, 100, 2, 2, 0.63, None, 1, None, 1, 1),
    "We": (0.4, 100, 1, 1, 0.63, None, 1, None, 1, 1),
    "Wf": (0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1),
    "Wj": (0.4, 100, None, None, 1, 3.75, 0.91, 5.32, 0.91, 1),
    "Wk": (0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1),
}


def annex_a_response(name, f_hz):
    """W(j 2 pi f) from the Annex A formulas, term by term."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6, k = ANNEX_A[name]
    p = 2j * np.pi * np.asarray(f_hz, dtype=float)
    w = lambda f: 2 * np.pi * f  # noqa: E731
    h_h = 1 / (1 + math.sqrt(2) * w(f1) / p + (w(f1) / p) ** 2)
    h_l = 1 / (1 + math.sqrt(2) * p / w(f2) + (p / w(f2)) ** 2)
    num_t = 1 if f3 is None else 1 + p / w(f3)
    h_t = num_t if f4 is None else num_t / (1 + p / (q4 * w(f4)) + (p / w(f4)) ** 2)
    if f5 is None:
        h_s = 1
    else:
        h_s = (1 + p / (q5 * w(f5)) + (p / w(f5)) ** 2) / (1 + p / (q6 * w(f6)) + (p / w(f6)) ** 2) * (f5 / f6) ** 2
    return k * h_h * h_l * h_t * h_s


def test_parameter_table_matches_iso8041_table3():
    # Source: ISO 8041 Table 3 as reproduced in the HVM200 manual (see ANNEX_A above).
    assert set(WEIGHTINGS) == set(ANNEX_A)
    for name, (f1, f2, f3, f4, q4, f5, q5, f6, q6, k) in ANNEX_A.items():
        par = weighting_parameters(name)
        inf = lambda v: math.inf if v is None else v  # noqa: E731
        got = (par.f1_hz, par.f2_hz, par.f3_hz, par.f4_hz, par.f5_hz, par.f6_hz, par.gain)
        assert got == (f1, f2, inf(f3), inf(f4), inf(f5), inf(f6), k), name
        if f4 is not None:
            assert par.q4 == q4, name
        if f5 is not None:
            assert (par.q5, par.q6) == (q5, q6), name


@pytest.mark.parametrize("name", sorted(ANNEX_A))
def test_response_matches_annex_a_formula(name):
    # The factored zpk of the library against the standard's formulas; only rounding differs.
    f = np.geomspace(0.01, 1000.0, 400)
    np.testing.assert_allclose(weighting_response(name, f), annex_a_response(name, f), rtol=1e-10, atol=0)


@pytest.mark.parametrize("name", sorted(ANNEX_A))
def test_tf_and_zpk_are_the_same_filter(name):
    num, den = weighting_tf(name)
    z, p, k = weighting_zpk(name)
    assert np.all(p.real < 0)  # stable
    f = np.geomspace(0.05, 400.0, 200)
    _, h_tf = signal.freqs(num, den, worN=2 * np.pi * f)
    # the expanded polynomials lose a few digits (coefficients span ~1e-0 .. 1e+13)
    np.testing.assert_allclose(h_tf, weighting_response(name, f), rtol=1e-7, atol=1e-12)


# --------------------------------------------------------------------------------------------
# (1) ISO 2631-1:1997 Table 3, one-third-octave weighting factors (x 1000) at the nominal
# band frequencies. The standard is not public; these are its values as transcribed
# identically in two independent public code bases found by content search of public
# repositories (a Python a_w script listing Wk and Wd for 0.1-400 Hz, and the C#
# "RideComfortUC" TimeHisResult.cs listing Wk, Wd and Wc for 0.5-80 Hz). The strings keep the
# printed precision: the tolerance is one unit in the last printed digit, since the table
# is the Annex A curve at the nominal frequency rounded to 3 significant figures (the two
# worst entries, Wk at 1.25 Hz and 16 Hz, sit 0.55 and 0.70 of a unit away).
# --------------------------------------------------------------------------------------------
NOMINAL_HZ = [
    0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5,
    6.3, 8, 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200, 250, 315, 400,
]
TABLE3 = {
    "Wk": "31.2 48.6 79.0 121 182 263 352 418 459 477 482 484 494 531 631 804 967 1039 1054 1036 "
          "988 902 768 636 513 405 314 246 186 132 88.7 54.0 28.5 15.2 7.90 3.98 1.95",
    "Wd": "62.4 97.3 158 243 365 530 713 853 944 992 1011 1008 968 890 776 642 512 409 323 253 "
          "212 161 125 100 80.0 63.2 49.4 38.8 29.5 21.1 14.1 8.63 4.55 2.43 1.26 0.64 0.31",
    # Wc only 0.5-80 Hz in its source.
    "Wc": "843 929 972 991 1000 1007 1012 1017 1022 1024 1013 974 891 776 647 512 409 325 256 199 "
          "156 118 84.4",
}
# Wd at 10 Hz: both transcriptions print 212, but the normative Annex A curve gives 201.7 at
# 10 Hz (also the exact band centre, 10^(10/10) Hz) while every neighbour (253 at 8 Hz, 161 at
# 12.5 Hz, ...) reproduces to the last digit: taken as a misprint of Table 3, and pinned to the
# formula instead (test_wd_10hz_table_entry_is_a_misprint).
KNOWN_MISPRINTS = {("Wd", 10)}


def _table_rows():
    for name, text in TABLE3.items():
        values = text.split()
        freqs = NOMINAL_HZ if len(values) == len(NOMINAL_HZ) else NOMINAL_HZ[7:30]
        assert len(values) == len(freqs), name
        for f, v in zip(freqs, values):
            if (name, f) not in KNOWN_MISPRINTS:
                yield name, f, v


@pytest.mark.parametrize(("name", "f_hz", "printed"), list(_table_rows()))
def test_magnitude_against_iso2631_table3(name, f_hz, printed):
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    unit = 10.0**-decimals / 1000.0  # one unit of the last printed digit, as a factor
    assert abs(abs(weighting_response(name, f_hz)) - float(printed) / 1000.0) <= unit


def test_table3_spot_values_from_the_brief():
    # Wk 1 Hz 0.482, 2 Hz 0.531, Wd 1 Hz 1.011, 2 Hz 0.890, 4 Hz 0.512 (Table 3). Note Table 3
    # has Wk(4 Hz) = 0.967 and Wk(8 Hz) = 1.036 (1.054 at 6.3 Hz is the peak), not 1.036/1.056.
    got = [abs(weighting_response("Wk", f)) for f in (1, 2, 4, 8)]
    np.testing.assert_allclose(got, [0.482, 0.531, 0.967, 1.036], atol=1e-3, rtol=0)
    got = [abs(weighting_response("Wd", f)) for f in (1, 2, 4)]
    np.testing.assert_allclose(got, [1.011, 0.890, 0.512], atol=1e-3, rtol=0)


def test_wd_10hz_table_entry_is_a_misprint():
    assert KNOWN_MISPRINTS == {("Wd", 10)}  # nothing else is excused
    w10 = abs(weighting_response("Wd", 10.0))
    assert abs(w10 - 0.2017) < 1e-4  # Annex A (test_response_matches_annex_a_formula)
    assert abs(w10 - 0.212) > 0.01  # the printed 212 is 5 % off the curve that fits every neighbour


# ISO 8041 Table 1, weighting factor at the reference frequency: 100 rad/s (15.915 Hz) for Wb,
# Wc, Wd, We, Wj as listed by ZETLAB, "Frequency weighting functions",
# https://zetlab.com/en/shop/virtual-devices/frequency-weighting-functions ; Wf at 2.5 rad/s:
# 0.3888 as quoted from ISO 8041-1:2017 Table 1 in jmrplens/phonometry pull request #750.
REFERENCE_FACTORS = [
    ("Wb", 100.0, "0.8126"),
    ("Wc", 100.0, "0.5145"),
    ("Wd", 100.0, "0.1261"),
    ("We", 100.0, "0.06287"),
    ("Wj", 100.0, "1.019"),
    ("Wf", 2.5, "0.3888"),
]


@pytest.mark.parametrize(("name", "omega", "printed"), REFERENCE_FACTORS)
def test_reference_frequency_factor_iso8041_table1(name, omega, printed):
    half_unit = 0.5 * 10.0 ** -len(printed.split(".")[1])
    assert abs(abs(weighting_response(name, omega / (2 * np.pi))) - float(printed)) <= half_unit


def test_response_shapes_and_scalar():
    assert isinstance(weighting_response("Wk", 4.0), complex)
    assert weighting_response("Wk", np.ones((2, 3))).shape == (2, 3)
    assert weighting_response("Wk", 0.0) == 0  # the high-pass blocks DC


# --------------------------------------------------------------------------------------------
# (2) Discretisation: a sine of amplitude A at f gives RMS A/sqrt(2) |W(f)|.
# RMS over a 20 s window of whole periods, starting 20 s in (the slowest Wk/Wd pole, of the
# 0.4 Hz high-pass, decays as e^(-1.78 t): e^-36 by then) and ending 2 s before the record.
# --------------------------------------------------------------------------------------------
def _sine_gain(name, fs, f, amplitude=2.5, settle_s=20.0, window_s=20.0, tail_s=2.0):
    t = np.arange(int(round((settle_s + window_s + tail_s) * fs))) / fs
    y = weight_signal(amplitude * np.sin(2 * np.pi * f * t + 0.3), fs, name)
    i0 = int(round(settle_s * fs))
    seg = y[i0 : i0 + int(round(window_s * fs))]
    return np.sqrt(np.mean(seg**2)) / (amplitude / math.sqrt(2) * abs(weighting_response(name, f)))


@pytest.mark.parametrize("name", ["Wk", "Wd"])
@pytest.mark.parametrize("f_hz", [0.5, 1.0, 2.5, 4.0, 6.3, 8.0, 16.0, 31.5, 52.4, 80.0])
def test_sine_rms_at_1000hz(name, f_hz):
    # measured < 2e-11; the FFT weighting is the analog curve itself at every frequency
    assert abs(_sine_gain(name, 1000.0, f_hz) - 1) < 1e-8


@pytest.mark.parametrize("name", ["Wk", "Wd"])
@pytest.mark.parametrize(("f_hz", "rtol"), [(0.5, 1e-6), (4.0, 1e-6), (12.5, 1e-5), (20.0, 1e-4), (24.0, 1e-3)])
def test_sine_rms_at_50hz_up_to_nyquist(name, f_hz, rtol):
    # fs = 50 Hz (0.02 s road step): exact up to Nyquist but for the end effect of the band
    # limit at 25 Hz, measured 8e-6 at 20 Hz and 1.4e-4 at 24 Hz with 2 s to the record end.
    assert abs(_sine_gain(name, 50.0, f_hz) - 1) < rtol


def test_weighting_equals_causal_analog_filter_from_rest():
    # A smooth pulse (Gaussian, 50 ms) through the analog Wk simulated by scipy.signal.lsim:
    # the FFT weighting is the causal analog filter started from rest, phase included. lsim
    # holds the input linear between samples where the FFT takes it band-limited; for this
    # pulse the two inputs differ by about (dt/sigma)^2/12 = 3e-5 of the peak.
    fs = 1000.0
    t = np.arange(int(8 * fs)) / fs
    x = 9.81 * np.exp(-0.5 * ((t - 1.0) / 0.05) ** 2)
    _, y_ref, _ = signal.lsim(signal.ZerosPolesGain(*weighting_zpk("Wk")), x, t)
    y = weight_signal(x, fs, "Wk")
    np.testing.assert_allclose(y, y_ref, rtol=0, atol=1e-4 * np.max(np.abs(y_ref)))
    # nothing before the pulse (its input is below 1e-14 of the peak for t < 0.6 s)
    assert np.max(np.abs(y[: int(0.6 * fs)])) < 1e-6 * np.max(np.abs(y))


def test_weight_signal_along_an_axis():
    fs = 200.0
    rng = np.random.default_rng(1)
    x = rng.standard_normal((3, 1000))
    y = weight_signal(x.T, fs, "Wd", axis=0)
    for i in range(3):
        np.testing.assert_allclose(y[:, i], weight_signal(x[i], fs, "Wd"), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(weighted_rms(x, fs, "Wd"), [weighted_rms(r, fs, "Wd") for r in x], rtol=1e-12)
    assert isinstance(weighted_rms(x[0], fs, "Wd"), float)


# --------------------------------------------------------------------------------------------
# (3) VDV of a stationary sine of amplitude a over T: (integral a^4 sin^4 dt)^(1/4)
# = (3 a^4 T / 8)^(1/4) (mean of sin^4 is 3/8).
# --------------------------------------------------------------------------------------------
def test_vdv_closed_form_of_weighted_sine():
    fs, duration, a = 1000.0, 12.0, 1.7
    t = np.arange(int(duration * fs)) / fs
    got = vdv(a * np.sin(2 * np.pi * 2.0 * t), fs, None)
    # the rectangle rule is exact for sin^4 over whole periods sampled more than 4 times a period
    assert got == pytest.approx((3 * a**4 * duration / 8) ** 0.25, rel=1e-12)


@pytest.mark.parametrize(("name", "f_hz"), [("Wk", 1.0), ("Wk", 5.0), ("Wk", 16.0), ("Wd", 1.0), ("Wd", 4.0)])
def test_vdv_of_sine_through_weighting(name, f_hz):
    fs, duration, amplitude = 500.0, 60.0, 1.3
    t = np.arange(int(duration * fs)) / fs
    a = amplitude * abs(weighting_response(name, f_hz))
    expected = (3 * a**4 * duration / 8) ** 0.25
    # the switch-on transient of the 0.4 Hz high-pass (about 2 s) is the only departure;
    # measured 2e-5 to 1.2e-3 for these cases
    assert vdv(amplitude * np.sin(2 * np.pi * f_hz * t), fs, name) == pytest.approx(expected, rel=3e-3)


def test_vdv_grows_with_fourth_root_of_time():
    fs = 100.0
    x = np.sin(2 * np.pi * 1.0 * np.arange(int(100 * fs)) / fs)
    assert vdv(np.tile(x, 16), fs, None) == pytest.approx(2 * vdv(x, fs, None), rel=1e-12)


# --------------------------------------------------------------------------------------------
# (4) White noise: a_w^2 = integral_0^{fs/2} |W(f)|^2 G(f) df with the one-sided PSD
# G = 2 sigma^2 / fs of discrete white noise, |W| from the Annex A re-statement above.
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("name", "fs"), [("Wk", 1000.0), ("Wd", 1000.0), ("Wk", 50.0)])
def test_weighted_rms_of_white_noise(rng, name, fs):
    sigma = 0.8
    x = sigma * rng.standard_normal(2**19 if fs > 100 else 2**16)
    psd = 2 * sigma**2 / fs
    breaks = [0.1, 0.4, 1, 2, 4, 8, 16, 100]
    integral, _ = integrate.quad(lambda f: abs(annex_a_response(name, f)) ** 2, 0.0, fs / 2,
                                 points=[b for b in breaks if b < fs / 2], limit=200)
    expected = math.sqrt(psd * integral)
    # Sampling scatter (1 sigma) of an RMS estimate from T seconds of Gaussian noise:
    # sqrt(integral G_w^2 df / T) / (2 integral G_w df) = 0.38 % (Wk), 0.89 % (Wd) at 1000 Hz,
    # 0.31 % (Wk, 50 Hz); 3 % is more than 3 sigma. Measured with this seed: below 1 %.
    assert weighted_rms(x, fs, name) == pytest.approx(expected, rel=0.03)


def test_crest_factor_of_sine_is_sqrt2():
    fs = 1000.0
    x = 3.0 * np.sin(2 * np.pi * 1.0 * np.arange(int(10 * fs)) / fs)
    assert crest_factor(x, fs, None) == pytest.approx(math.sqrt(2), rel=1e-12)
    assert weighted_rms(x, fs, None) == pytest.approx(3.0 / math.sqrt(2), rel=1e-12)


def test_crest_factor_of_a_shock_exceeds_9():
    fs = 500.0
    x = np.zeros(int(60 * fs))
    x[int(30 * fs)] = 200.0  # one hammer blow in a minute of calm
    assert crest_factor(x, fs, "Wk") > 9


# --------------------------------------------------------------------------------------------
# (5) Bad input raises InputError naming the argument.
# --------------------------------------------------------------------------------------------
GOOD = np.sin(np.arange(1000) * 0.1)


@pytest.mark.parametrize("fn", [weight_signal, weighted_rms, vdv, crest_factor])
@pytest.mark.parametrize(
    ("x", "fs", "name", "match"),
    [
        (np.r_[GOOD[:10], np.nan, GOOD[11:]], 100.0, "Wk", r"argument 'x'.*non-finite.*index 10"),
        (np.r_[GOOD[:5], np.inf], 100.0, "Wk", r"argument 'x'.*non-finite.*index 5"),
        (np.array([[1.0, -np.inf], [0.0, 1.0]]), 100.0, "Wk", r"argument 'x'.*index \(0, 1\)"),
        (np.array([]), 100.0, "Wk", r"argument 'x'.*no samples"),
        (GOOD + 0j, 100.0, "Wk", r"argument 'x'.*complex"),
        (["a", "b"], 100.0, "Wk", r"argument 'x'"),
        (1.0, 100.0, "Wk", r"argument 'x'.*scalar"),
        (GOOD, 0.0, "Wk", r"argument 'fs_hz'.*> 0"),
        (GOOD, -100.0, "Wk", r"argument 'fs_hz'.*> 0"),
        (GOOD, math.nan, "Wk", r"argument 'fs_hz'"),
        (GOOD, math.inf, "Wk", r"argument 'fs_hz'"),
        (GOOD, "1000", "Wk", r"argument 'fs_hz'"),
        (GOOD, True, "Wk", r"argument 'fs_hz'"),
        (GOOD, 100.0, "Wkk", r"argument 'name'.*'Wkk'.*did you mean 'Wk'"),
        (GOOD, 100.0, "W_d", r"argument 'name'.*did you mean 'Wd'"),
        (GOOD, 100.0, "vertical", r"argument 'name'.*valid: Wk, Wd"),
    ],
)
def test_bad_input_raises_input_error(fn, x, fs, name, match):
    with pytest.raises(InputError, match=match):
        fn(x, fs, name)


def test_bad_name_and_frequency_in_analog_functions():
    for fn in (weighting_tf, weighting_zpk, weighting_parameters):
        with pytest.raises(InputError, match=r"argument 'name'.*did you mean 'Wk'"):
            fn("wk2")
    with pytest.raises(InputError, match="argument 'name'"):
        weight_signal(GOOD, 100.0, None)  # only the metrics take None (already weighted)
    with pytest.raises(InputError, match=r"argument 'f_hz'.*finite"):
        weighting_response("Wk", [1.0, np.nan])
    with pytest.raises(InputError, match="argument 'axis'"):
        weight_signal(GOOD, 100.0, "Wk", axis=1)
    with pytest.raises(InputError, match=r"argument 'x'.*zero everywhere"):
        crest_factor(np.zeros(100), 100.0, None)


def test_names_are_case_insensitive():
    assert weighting_parameters(" wk ").name == "Wk"
    np.testing.assert_array_equal(weight_signal(GOOD, 100.0, "WD"), weight_signal(GOOD, 100.0, "Wd"))


def test_input_error_is_a_value_error():
    # callers that catch ValueError keep working
    with pytest.raises(ValueError):
        iso2631.weighting_parameters("Wz")


def test_sampled_response_cache_follows_the_parameters(monkeypatch):
    from dataclasses import replace

    from chassiskit.ride import iso2631 as iso

    fs, n = 1000.0, 4096
    x = np.sin(2 * np.pi * 4.0 * np.arange(n) / fs)
    first = iso.weight_signal(x, fs, "Wk")
    assert np.array_equal(iso.weight_signal(x, fs, "Wk"), first)  # served from the cache: the same numbers
    h = iso._sampled_response("Wk", 8192, fs)
    f = np.fft.rfftfreq(8192, 1.0 / fs)
    assert np.allclose(h, iso.weighting_response("Wk", f), rtol=1e-14, atol=0)
    # a changed entry is not answered from the cache: twice the gain, twice the output
    monkeypatch.setitem(iso.WEIGHTINGS, "Wk", replace(iso.WEIGHTINGS["Wk"], gain=2 * iso.WEIGHTINGS["Wk"].gain))
    assert np.allclose(iso.weight_signal(x, fs, "Wk"), 2 * first, rtol=1e-12, atol=1e-15)


def test_response_is_freqs_zpk_bit_for_bit():
    from chassiskit.ride import iso2631 as iso

    f = np.concatenate([np.linspace(0.0, 500.0, 20_001), np.logspace(-3, 4, 701)])
    for name in iso.WEIGHTINGS:
        z, p, k = iso.weighting_zpk(name)
        _, h = signal.freqs_zpk(z, p, k, worN=2 * np.pi * f)
        assert np.array_equal(iso.weighting_response(name, f), h), name


def test_long_records_response_not_cached(monkeypatch):
    from chassiskit.ride import iso2631 as iso

    fs, x = 1000.0, np.sin(2 * np.pi * 3.0 * np.arange(3000) / 1000.0)
    cached = iso.weight_signal(x, fs, "Wd")
    before = iso._sampled_response_of.cache_info().currsize
    monkeypatch.setattr(iso, "CACHED_FFT_MAX", 16)  # every FFT here is longer: evaluated afresh, not kept
    iso._sampled_response_of.cache_clear()
    assert np.array_equal(iso.weight_signal(x, fs, "Wd"), cached)
    assert iso._sampled_response_of.cache_info().currsize == 0 and before >= 1
