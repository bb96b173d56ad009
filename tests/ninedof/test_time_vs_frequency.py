"""The time-domain and frequency-domain Wk RMS of the 9-DOF model agree (within 3 %)."""

from __future__ import annotations

import numpy as np
import pytest

from railride.comfort import weighting
from railride.comfort.ride import ride_metrics
from railride.ninedof import NineDofModel, parameters_from_vehicle, track_response
from railride.ninedof.run import simulate_passive
from railride.track import Irregularity, get_spectrum, temporal_psd, wheel_inputs
from railride.vehicle import load_vehicle

SPEED = 120 / 3.6
BAND_M = (1.0, 150.0)


@pytest.fixture(scope="module")
def run():
    vehicle = load_vehicle()
    fs, lead_in, duration = 500.0, 5.0, 200.0
    t = np.arange(int((lead_in + duration) * fs) + 1) / fs
    track = Irregularity.from_spectrum("fra5", length_m=SPEED * t[-1] + 30.0,
                                       wavelength_min_m=BAND_M[0], wavelength_max_m=BAND_M[1],
                                       seed_or_rng=7)
    w = wheel_inputs(track, SPEED, t, vehicle.axle_x)
    return vehicle, simulate_passive(vehicle, w.displacement, w.velocity, fs, lead_in_s=lead_in)


def test_weighted_rms_time_vs_frequency_domain(run):
    vehicle, result = run
    metrics = ride_metrics(result)
    sys = NineDofModel.from_parameters(parameters_from_vehicle(vehicle)).state_space()
    f = np.linspace(SPEED / BAND_M[1], SPEED / BAND_M[0], 40000)
    H = track_response(sys, f, vehicle.axle_x, SPEED)
    s_track = temporal_psd(get_spectrum("fra5").vertical, f, SPEED)       # m^2/Hz
    wk = np.abs(weighting("wk").gain(f)) ** 2
    for pos, name in (("front", "acc_front"), ("centre", "acc_centre"), ("rear", "acc_rear")):
        k = sys.output_names.index(name)
        rms_freq = np.sqrt(np.trapezoid(np.abs(H[:, k]) ** 2 * wk * s_track, f))
        assert metrics.rms_wk[pos] == pytest.approx(rms_freq, rel=0.03), pos


def test_perfect_track_gives_no_response():
    vehicle = load_vehicle()
    zeros = np.zeros((4, 2001))
    result = simulate_passive(vehicle, zeros, zeros, 1000.0)
    assert max(np.abs(v).max() for v in result.signals.values()) == 0.0
