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

from railride.validation import _fmbs_cases as work
from railride.validation.agreement import compare_spectra
from railride.vehicle import load_vehicle

POSITIONS = ("front", "centre")


@pytest.fixture(scope="module")
def common():
    return {"vehicle": load_vehicle().to_dict(),
            "track": {"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]},
            "lead_in_s": 5.0, "duration_s": 10.0, "fs_hz": 1000.0, "fmbs_step_s": 1e-3,
            "design_speed_kmh": 120.0,
            "actuator_f_high_hz": 10.0}


def _fmbs(common, flexible):
    return work.run_fmbs_case({"common": {**common, "flexible": flexible},
                               "scheme": "passive", "speed_kmh": 120.0})


def _simplified(common, carbody):
    return work.run_ninedof_cases(common, 120.0, ("passive",), "hinf", 1.0, False,
                                  carbody=carbody)["passive"]


def _db(a, b):
    f = np.asarray(a["psd"]["f_hz"])
    return {p: compare_spectra(f, np.asarray(a["psd"][p]),
                               np.interp(f, b["psd"]["f_hz"], b["psd"][p])).rms_db
            for p in POSITIONS}


def test_rigid_3d_car_and_rigid_simplified_model_agree(common):
    db = _db(_fmbs(common, False), _simplified(common, "rigid"))
    assert db["front"] < 1.0 and db["centre"] < 1.0, db


@pytest.fixture(scope="module")
def flexible_run(common):
    return _fmbs(common, True)


def test_flexible_3d_car_and_fe_matched_model_agree(common, flexible_run):
    fe = _simplified(common, "fe")
    db = _db(flexible_run, fe)
    assert db["front"] < 1.5 and db["centre"] < 1.5, db
    for p in POSITIONS:
        assert fe["rms_wk"][p] == pytest.approx(flexible_run["rms_wk"][p], rel=0.10)


def test_beam_model_is_further_from_the_3d_car_than_the_matched_one(common, flexible_run):
    beam = _db(flexible_run, _simplified(common, "beam"))
    fe = _db(flexible_run, _simplified(common, "fe"))
    assert beam["front"] > fe["front"] + 1.0, (beam, fe)
