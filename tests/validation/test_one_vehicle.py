"""One vehicle, two models: the 3-D car against the simplified model built from the same body.

Headline bounds (passive, FRA 5, 120 km/h, one-third-octave bands 0.5-15 Hz): the rigid 3-D
car against the rigid simplified model within 1 dB; the FFRF car body against the FE-matched
simplified model within 1.5 dB and its Wk RMS within 10 %; the seed's Euler-beam model,
which lacks the FE body's modes and the longitudinal coupling, further off than the matched
one. Short records (10 s) keep the test fast; `benchmarks/agreement.py` runs longer ones.
"""

from __future__ import annotations

import numpy as np
import pytest

from railride.schemes import PASSIVE
from railride.validation import Case, TrackSpec, ValidationSetup, compare_spectra, make_options
from railride.validation._fmbs_cases import run_fmbs_case, run_ninedof_case
from railride.vehicle import load_vehicle

POSITIONS = ("front", "centre")


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def _setup(flexible=True):
    return ValidationSetup(TrackSpec("fra5", 1, (1.0, 150.0)), lead_in_s=5.0, duration_s=10.0,
                           fs_hz=1000.0, fmbs_step_s=1e-3, flexible=flexible)


def _fmbs(vehicle, flexible):
    case = Case("test", "speed", vehicle, PASSIVE, _setup(flexible), speed_kmh=120.0)
    return run_fmbs_case(case)


def _simplified(vehicle, carbody):
    case = Case("test", "ninedof", vehicle, PASSIVE, _setup(), speed_kmh=120.0,
                options=make_options(carbody=carbody))
    return run_ninedof_case(case)


def _db(a, b):
    f = np.asarray(a["psd"]["f_hz"])
    return {p: compare_spectra(f, np.asarray(a["psd"][p]),
                               np.interp(f, b["psd"]["f_hz"], b["psd"][p])).rms_db
            for p in POSITIONS}


def test_rigid_3d_car_and_rigid_simplified_model_agree(vehicle):
    db = _db(_fmbs(vehicle, False), _simplified(vehicle, "rigid"))
    assert db["front"] < 1.0 and db["centre"] < 1.0, db


@pytest.fixture(scope="module")
def flexible_run(vehicle):
    return _fmbs(vehicle, True)


def test_flexible_3d_car_and_fe_matched_model_agree(vehicle, flexible_run):
    fe = _simplified(vehicle, "fe")
    db = _db(flexible_run, fe)
    assert db["front"] < 1.5 and db["centre"] < 1.5, db
    for p in POSITIONS:
        assert fe["rms_wk"][p] == pytest.approx(flexible_run["rms_wk"][p], rel=0.10)


def test_beam_model_is_further_from_the_3d_car_than_the_matched_one(vehicle, flexible_run):
    beam = _db(flexible_run, _simplified(vehicle, "beam"))
    fe = _db(flexible_run, _simplified(vehicle, "fe"))
    assert beam["front"] > fe["front"] + 1.0, (beam, fe)


@pytest.mark.parametrize("scheme", ["passive", "active-primary", "active-secondary"])
def test_matched_model_has_the_3d_cars_pitch_plane_modes(vehicle, scheme):
    # Same modes, with each scheme's controller off (the plant its controller is designed
    # on): every mode of the FE-matched model up to 30 Hz has a 3-D mode of its kind within
    # 2.5 % in frequency. Among them the bogie-longitudinal pairs near 18 and 28.5 Hz,
    # which the axle-boxes' pitch about the axle (held by the primary springs' shear)
    # splits from one near 24 Hz; the active-primary loops go unstable in 3-D through
    # these bogie modes.
    from railride.validation.model_match import mode_comparison

    pairs = mode_comparison(vehicle, scheme, "fe").pairs
    assert all(np.isfinite(p.f_3d_hz) for p in pairs), [p for p in pairs if not p.f_3d_hz > 0]
    worst = max(pairs, key=lambda p: abs(p.frequency_error))
    assert abs(worst.frequency_error) < 0.025, worst
    bogie_lon = sorted(p.f_simplified_hz for p in pairs if p.kind == "bogie longitudinal")
    assert len(bogie_lon) >= 4 and 27.5 < bogie_lon[-1] < 29.5 and 17.0 < bogie_lon[-3] < 19.0
    assert any(p.kind == "axle-box pitch" for p in pairs)
