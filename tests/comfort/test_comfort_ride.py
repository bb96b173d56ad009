"""ride_metrics on sinusoidal floor accelerations: closed-form RMS values and the JSON form."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from railride.comfort.ride import RideMetrics, ride_metrics
from railride.comfort.weighting import weighting
from railride.results import SimulationResult

FS = 500.0
AMPLITUDE = {"front": 0.3, "centre": 0.5, "rear": 0.2}      # m/s^2


def _result(f_hz: float) -> SimulationResult:
    t = np.arange(int(40 * FS) + 1) / FS
    sig = {f"acc_{p}": a * np.sin(2 * np.pi * f_hz * t) + 0.1 for p, a in AMPLITUDE.items()}
    return SimulationResult(t, sig, {k: "m/s^2" for k in sig}, {"analysis_start_s": 10.0})


def test_sine_rms_closed_forms():
    # A sine of amplitude A has RMS A / sqrt(2) about its mean; through a weighting its
    # steady-state RMS is |W(f)| A / sqrt(2); a 9 Hz sine lies inside the 8.5-9.5 Hz band.
    f = 9.0
    m = ride_metrics(_result(f))
    gain = float(np.abs(weighting("wk").gain(np.array([f])))[0])
    for pos, a in AMPLITUDE.items():
        assert m.rms[pos] == pytest.approx(a / np.sqrt(2), rel=1e-3)
        assert m.rms_wk[pos] == pytest.approx(gain * a / np.sqrt(2), rel=2e-2)
        assert 0.8 * a / np.sqrt(2) < m.rms_band[pos] < 1.02 * a / np.sqrt(2)
    # a 2 Hz sine is far outside the band: almost nothing passes
    assert ride_metrics(_result(2.0)).rms_band["centre"] < 0.02 * AMPLITUDE["centre"]


def test_to_dict_is_the_json_form_and_result_is_frozen():
    m = ride_metrics(_result(9.0))
    d = m.to_dict()
    assert list(d) == ["rms_wk", "rms", "rms_band"]
    assert all(list(d[k]) == ["front", "centre", "rear"] for k in d)
    assert d["rms"]["centre"] == m.rms["centre"]
    assert json.loads(json.dumps(d)) == d
    assert isinstance(m, RideMetrics) and m.weighting == "wk" and m.band_hz == (8.5, 9.5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.rms = {}  # type: ignore[misc]
