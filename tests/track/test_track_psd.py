"""Track PSD formulas against hand-computed values and a published table."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railride.errors import InputError
from railride.track import (
    CHANNELS,
    SPECTRUM_NAMES,
    TrackSpectrum,
    band_variance,
    get_spectrum,
    temporal_psd,
)

# Hand-computed from the formulas in the psd.py docstring, written
# out term by term so each number can be checked with a pocket calculator:
#   FRA: k = 0.25, Oc = 0.8245 (Oc^2 = 0.67980), A in cm^2 * 1e-4 -> m^2.
#   ORE: Oc = 0.8246, Or = 0.0206, Os = 0.4380, b = 0.75.
HAND_VALUES = [
    # FRA class 4 at O = 1 rad/m: vertical 0.25*0.5376e-4*0.6798/(1*(1+0.6798)),
    # alignment with Aa = 0.3027, cross level 4*0.25*0.5376e-4*0.6798/((1+0.6798)(1+1.1312^2)).
    ("fra4", "vertical", 1.0, 5.439048696e-06),
    ("fra4", "alignment", 1.0, 3.062500075e-06),
    ("fra4", "cross_level", 1.0, 9.543808790e-06),
    # FRA class 6 at O = 0.2 rad/m (Av = Aa = 0.0339, Os = 0.4380).
    ("fra6", "vertical", 0.2, 2.001009002e-05),
    ("fra6", "alignment", 0.2, 2.001009002e-05),
    ("fra6", "cross_level", 0.2, 1.380934768e-05),
    # FRA class 1 at O = 2 rad/m (Av = 1.2107, Aa = 3.3634, Os = 0.6046).
    ("fra1", "vertical", 2.0, 1.099184419e-06),
    ("fra1", "alignment", 2.0, 3.053602770e-06),
    ("fra1", "cross_level", 2.0, 4.028584327e-06),
    ("fra1", "gauge", 2.0, 0.0),  # FRA has no gauge PSD: documented as zero
    # ORE low at O = 0.5: Av = 4.032e-7, Aa = 2.119e-7, Ag = 5.32e-8;
    # cross level as height difference = 4 b^2 * (Av/b^2) Oc^2 O^2 / (...).
    ("ore-low", "vertical", 0.5, 1.177237081e-06),
    ("ore-low", "alignment", 0.5, 6.186918093e-07),
    ("ore-low", "cross_level", 0.5, 2.664372677e-06),
    ("ore-low", "gauge", 0.5, 8.788729318e-08),
    # ORE high at O = 2: Av = 1.080e-6, Aa = 6.125e-7, Ag = 1.032e-7.
    ("ore-high", "vertical", 2.0, 3.922488990e-08),
    ("ore-high", "alignment", 2.0, 2.224559728e-08),
    ("ore-high", "cross_level", 2.0, 1.497188918e-07),
    ("ore-high", "gauge", 2.0, 3.576617972e-09),
]


@pytest.mark.parametrize(("name", "channel", "omega", "expected"), HAND_VALUES)
def test_formula_values_match_hand_computation(name, channel, omega, expected):
    value = get_spectrum(name).channel(channel)(np.array([omega]))[0]
    assert value == pytest.approx(expected, rel=1e-8, abs=1e-30)


def test_ore_high_matches_gensys_table():
    # GENSYS TRC_IPSD manual (http://www.gensys.se/doc_html/trc_ipsd.html), "ORE B176 high
    # level" in m^2/(1/m) at n = 0.1 1/m: PSD_VERT 1.0863E-05, PSD_LAT 6.1608E-06 (5 digits).
    # S(n) [m^2/(1/m)] = 2 pi S(Omega = 2 pi n).
    spec = get_spectrum("ore-high")
    omega = 2.0 * math.pi * 0.1
    assert 2.0 * math.pi * spec.vertical(omega) == pytest.approx(1.0863e-05, rel=1e-4)
    assert 2.0 * math.pi * spec.alignment(omega) == pytest.approx(6.1608e-06, rel=1e-4)


def test_cross_level_angle_is_height_difference_over_rail_spacing():
    spec = get_spectrum("ore-high")
    omega = np.array([0.05, 0.3, 1.0, 4.0])
    b = spec.semi_spacing_m
    assert b == 0.75
    oc, orr, os_ = 0.8246, 0.0206, 0.4380
    angle = (1.080e-6 / b**2) * oc**2 * omega**2 / (
        (omega**2 + orr**2) * (omega**2 + oc**2) * (omega**2 + os_**2)
    )
    np.testing.assert_allclose(spec.cross_level_angle(omega), angle, rtol=1e-12)
    np.testing.assert_allclose(spec.cross_level(omega), 4.0 * b**2 * angle, rtol=1e-12)


def test_fra_vertical_class_ordering_and_units():
    # Class 6 is the best track: its PSD is the lowest at every frequency; the level falls
    # with class number for all six (Av decreasing), and cm^2 -> m^2 is applied (1e-4).
    omega = np.array([0.1, 1.0])
    levels = [get_spectrum(f"fra{i}").vertical(omega) for i in range(1, 7)]
    for a, b in zip(levels, levels[1:]):
        assert np.all(a > b)
    assert get_spectrum("fra1").a_vertical == pytest.approx(1.2107e-4)


def test_get_spectrum_names():
    assert SPECTRUM_NAMES == ("fra1", "fra2", "fra3", "fra4", "fra5", "fra6", "ore-low", "ore-high")
    assert get_spectrum(" ORE-High ") is get_spectrum("ore-high")
    assert isinstance(get_spectrum("FRA3"), TrackSpectrum)
    with pytest.raises(InputError) as err:
        get_spectrum("fra7")
    message = str(err.value)
    assert "'fra7'" in message and "ore-low" in message and "fra6" in message and "\n" not in message


def test_unknown_channel():
    with pytest.raises(InputError, match="unknown irregularity channel 'roll'"):
        get_spectrum("fra4").channel("roll")
    assert CHANNELS == ("vertical", "alignment", "cross_level", "gauge")


def test_zero_frequency_gives_no_warning():
    # pytest turns RuntimeWarnings from railride into errors (pyproject filterwarnings).
    assert np.isinf(get_spectrum("fra4").vertical(0.0))
    assert get_spectrum("ore-low").gauge(0.0) == 0.0


def test_temporal_psd_conversion():
    spec = get_spectrum("fra5")
    v = 120.0 / 3.6
    f = np.array([0.5, 2.0, 9.0])
    expected = spec.vertical(2.0 * np.pi * f / v) * 2.0 * np.pi / v
    np.testing.assert_allclose(temporal_psd(spec.vertical, f, v), expected, rtol=1e-14)
    # Same variance in both domains: band 1-150 m at v is f = v/150 .. v/1 Hz.
    f_grid = np.geomspace(v / 150.0, v / 1.0, 20001)
    s_t = temporal_psd(spec.vertical, f_grid, v)
    var_t = float(np.sum(0.5 * (s_t[1:] + s_t[:-1]) * np.diff(f_grid)))
    assert var_t == pytest.approx(band_variance(spec.vertical, 1.0, 150.0), rel=1e-4)
    with pytest.raises(InputError, match="speed_ms"):
        temporal_psd(spec.vertical, f, 0.0)
