"""Tests of railride.comfort.weighting: ISO 2631-1 Wk/Wd, EN 12299 Wb, discrete filters."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from railride.comfort import (
    WEIGHTING_NAMES,
    WeightingParameters,
    apply_weighting,
    weighting,
    weighting_sos,
)
from railride.errors import InputError

# ISO 2631-1:1997, Table 3 ("Principal frequency weightings in one-third octaves"): weighting
# factors x 1000 at the nominal one-third-octave centre frequencies 0.5 ... 80 Hz, printed to
# three significant figures. The table is evaluated at the nominal frequencies (0.63, 1.25,
# 3.15 ... Hz): the analog formula at those frequencies reproduces it within 0.3 %, at the
# exact centres 10^(n/10) Hz only within 1.4 %. Tolerance: one unit in the last printed digit.
ISO2631_TABLE3_F_HZ = [0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0,
                       10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0]
ISO2631_TABLE3_WK = [418, 459, 477, 482, 484, 494, 531, 631, 804, 967, 1039, 1054, 1036,
                     988, 902, 768, 636, 513, 405, 314, 246, 186, 132]
ISO2631_TABLE3_WD = [853, 944, 992, 1011, 1008, 968, 890, 776, 642, 512, 409, 323, 253,
                     212, 161, 125, 100, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1]
# Table 3 prints Wd = 212 at 10 Hz, which breaks the table's own 1/f trend (253 at 8 Hz
# -> 202 at 10 Hz) and disagrees with the ISO 8041-1:2017 Annex B design-goal value 0.2017
# (Table B.3, band n = 10, f = 10 Hz exactly): a misprint, checked separately below.
WD_MISPRINT_HZ = 10.0


def _last_digit_unit(value_x1000: float) -> float:
    """One unit in the last of three significant figures, for a value printed x 1000."""
    return 10.0 ** (np.floor(np.log10(value_x1000)) - 2) / 1000.0


@pytest.mark.parametrize("name, table", [("wk", ISO2631_TABLE3_WK), ("wd", ISO2631_TABLE3_WD)])
def test_iso2631_table3(name, table):
    w = weighting(name)
    for f, v in zip(ISO2631_TABLE3_F_HZ, table):
        if name == "wd" and f == WD_MISPRINT_HZ:
            continue
        got = float(w.magnitude(f))
        assert abs(got - v / 1000.0) <= _last_digit_unit(v), (name, f, got, v)


def test_wd_10hz_table3_misprint():
    wd = weighting("wd")
    # ISO 8041-1:2017 Table B.3 (4 significant figures): 0.2017 at 10 Hz.
    assert float(wd.magnitude(10.0)) == pytest.approx(0.2017, abs=0.5e-4)
    # ... and the printed 0.212 of ISO 2631-1 Table 3 is 5 % off.
    assert abs(float(wd.magnitude(10.0)) / 0.212 - 1.0) > 0.04


# ISO 8041-1:2017 Annex B design-goal factors (4 significant figures) at the exact band
# centres 10^(n/10) Hz: Table B.8 (Wk) and Table B.3 (Wd). Tolerance: half a unit in the
# fourth significant figure.
ISO8041_ANNEX_B = {
    "wk": {-10: 0.03121, -3: 0.4188, 0: 0.4825, 4: 0.6335, 8: 1.054, 12: 0.7743, 16: 0.316,
           20: 0.08873},
    "wd": {-10: 0.06242, -3: 0.854, 0: 1.011, 4: 0.7733, 8: 0.3226, 12: 0.1266, 20: 0.01414},
}


@pytest.mark.parametrize("name", ["wk", "wd"])
def test_iso8041_annex_b(name):
    w = weighting(name)
    for n, v in ISO8041_ANNEX_B[name].items():
        got = float(w.magnitude(10.0 ** (n / 10.0)))
        half_unit = 0.5 * 10.0 ** (np.floor(np.log10(v)) - 3)
        assert abs(got - v) <= half_unit * (1 + 1e-9), (n, got, v)


def test_notes_values():
    # ISO 2631-1 Wk from its Hh Hl Ht Hs definition: |Wk| = 0.482 at 1 Hz, 1.036 at 8 Hz, 0.769 at 16 Hz.
    wk = weighting("wk")
    np.testing.assert_allclose(wk.magnitude([1.0, 8.0, 16.0]), [0.482, 1.036, 0.769], atol=5e-4)


def _wb_en12299_reference(f_hz):
    """EN 12299 Wb written term by term in the standard's notation (independent of the module)."""
    s = 2j * np.pi * np.asarray(f_hz, float)
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * f for f in (0.4, 100.0, 16.0, 16.0, 2.5, 4.0))
    q4, q5, q6, k = 0.63, 0.8, 0.8, 0.4
    hh = 1.0 / (1.0 + np.sqrt(2) * w1 / s + (w1 / s) ** 2)
    hl = 1.0 / (1.0 + np.sqrt(2) * s / w2 + (s / w2) ** 2)
    ht = (1.0 + s / w3) / (1.0 + s / (q4 * w4) + (s / w4) ** 2)
    hs = k * (1.0 + s / (q5 * w5) + (s / w5) ** 2) / (1.0 + s / (q6 * w6) + (s / w6) ** 2)
    return hh * hl * ht * hs


def test_wb_en12299_formula_and_k():
    wb = weighting("wb")
    f = np.array([0.5, 1.0, 2.0, 4.0, 6.3, 8.0, 16.0, 31.5, 80.0])
    np.testing.assert_allclose(wb.gain(f), _wb_en12299_reference(f), rtol=1e-12)
    # K = 0.4 is the upward step's gain at 0 Hz; at high frequency it tends to K (f6/f5)² =
    # 1.024, the overall gain K that ISO 8041 tabulates for Wb with a unit-HF-gain step.
    step = [sec for sec in wb.sections if sec.kind == "step"][0]
    assert abs(step.gain(1e-6)) == pytest.approx(0.4, rel=1e-9)
    assert abs(step.gain(1e6)) == pytest.approx(1.024, rel=1e-6)


def test_wb_against_iso8041():
    # ISO 8041-1:2017 Table B.1 (Wb of ISO 2631-4 / ISO 8041, Q4 = 0.55, Q5 = 0.9, Q6 = 0.95,
    # K = 1.024). Where the quality factors do not matter (0.1 Hz, 100 Hz) EN 12299 Wb agrees
    # within 1 %; near 16 Hz the EN 12299 Q values give about 13 % more (module docstring).
    wb = weighting("wb")
    assert float(wb.magnitude(0.1)) == pytest.approx(0.02494, rel=1e-2)
    assert float(wb.magnitude(100.0)) == pytest.approx(0.1154, rel=1.5e-2)
    ratio_16 = float(wb.magnitude(10 ** 1.2)) / 0.8144
    assert 1.10 < ratio_16 < 1.16


@pytest.mark.parametrize("name, n_num, n_den", [("wk", 5, 8), ("wd", 3, 6), ("wb", 5, 8)])
def test_transfer_function_forms_agree(name, n_num, n_den):
    w = weighting(name)
    assert len(w.num) - 1 == n_num and len(w.den) - 1 == n_den
    f = np.geomspace(0.05, 500.0, 60)
    s = 2j * np.pi * f
    ref = w.gain(f)
    np.testing.assert_allclose(np.polyval(w.num, s) / np.polyval(w.den, s), ref, rtol=1e-9)
    _, h_lti = signal.freqresp(w.lti, w=2 * np.pi * f)
    np.testing.assert_allclose(h_lti, ref, rtol=1e-9)
    tf = w.as_control_tf()
    np.testing.assert_allclose(tf(s), ref, rtol=1e-9)


# Documented worst-case relative magnitude error of the discrete filter (table in the module
# docstring of railride.comfort.weighting), over 0.5-30 Hz and (0.5-10 Hz), in percent, as
# printed there.
DOCUMENTED_ERROR_PCT = {
    "wk": {200: ("3.4", "0.9"), 250: ("2.1", "0.6"), 400: ("0.80", "0.23"),
           500: ("0.51", "0.15"), 1000: ("0.13", "0.04")},
    "wd": {200: ("3.9", "3.7"), 250: ("2.5", "2.4"), 400: ("0.94", "0.90"),
           500: ("0.60", "0.58"), 1000: ("0.15", "0.14")},
    "wb": {200: ("2.8", "0.34"), 250: ("1.7", "0.23"), 400: ("0.66", "0.09"),
           500: ("0.42", "0.06"), 1000: ("0.10", "0.015")},
}


def _bound_pct(printed: str) -> float:
    """Printed value plus half a unit of its last digit (the table rounds)."""
    decimals = len(printed.split(".")[1])
    return float(printed) + 0.5 * 10.0**-decimals


@pytest.mark.parametrize("name", WEIGHTING_NAMES)
def test_discrete_accuracy_as_documented(name):
    w = weighting(name)
    for fs, (e30, e10) in DOCUMENTED_ERROR_PCT[name].items():
        for f_top, printed in ((30.0, e30), (10.0, e10)):
            f = np.geomspace(0.5, f_top, 300)
            _, h = signal.sosfreqz(weighting_sos(name, fs), worN=f, fs=fs)
            err_pct = 100.0 * np.max(np.abs(np.abs(h) / w.magnitude(f) - 1.0))
            assert err_pct <= _bound_pct(printed), (name, fs, f_top, err_pct)
            # and the table is not needlessly pessimistic
            assert err_pct >= float(printed) - 0.5 * 10.0 ** -len(printed.split(".")[1]) - 1e-9


def _sine_amplitude(y, t, f):
    """Least-squares amplitude of the f-Hz component of y(t)."""
    a = np.column_stack([np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t)])
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    return float(np.hypot(*coef))


@pytest.mark.parametrize("name", WEIGHTING_NAMES)
def test_time_domain_gain_on_sines(name):
    fs = 1000.0
    freqs = [0.5, 1.0, 2.0, 4.0, 6.3, 8.0, 12.5, 16.0, 20.0, 30.0]
    t = np.arange(0.0, 30.0, 1.0 / fs)
    x = np.sin(2 * np.pi * np.outer(freqs, t))  # one sine per row, amplitude 1
    y = apply_weighting(x, fs, name)
    keep = t >= 10.0  # let the 0.4 Hz high-pass settle
    w = weighting(name)
    for i, f in enumerate(freqs):
        amp = _sine_amplitude(y[i, keep], t[keep], f)
        assert amp == pytest.approx(float(w.magnitude(f)), rel=1e-2), (name, f)


def test_apply_weighting_axis():
    rng = np.random.default_rng(1)
    x = rng.standard_normal((3, 2000))
    y_last = apply_weighting(x, 500.0, "wk")
    y_first = apply_weighting(x.T, 500.0, "wk", axis=0)
    np.testing.assert_allclose(y_first.T, y_last)
    np.testing.assert_allclose(y_last[1], apply_weighting(x[1], 500.0, "wk"))


def test_names_case_insensitive_and_pass_through():
    assert weighting("Wk") is weighting("wk")
    wb = weighting("wb")
    assert weighting(wb) is wb


def test_unknown_name():
    with pytest.raises(InputError, match="'wz'.*wk, wd, wb"):
        weighting("wz")
    with pytest.raises(InputError):
        apply_weighting(np.zeros(100), 1000.0, "wc")


def test_bad_inputs():
    with pytest.raises(InputError, match="fs_hz"):
        apply_weighting(np.zeros(100), 0.0)
    with pytest.raises(InputError, match="scalar"):
        apply_weighting(1.0, 1000.0)
    with pytest.raises(InputError, match="NaN"):
        apply_weighting(np.array([0.0, np.nan, 1.0]), 1000.0)
    with pytest.raises(InputError, match="upward step"):
        WeightingParameters(0.4, 100.0, 12.5, 12.5, 0.63, f5_hz=2.37)
    with pytest.raises(InputError, match="q4"):
        WeightingParameters(0.4, 100.0, 12.5, 12.5, -0.63)
