"""The schemes in the flexible 3-D vehicle: each that runs on a stable loop cuts the centre
Wk RMS against passive; full-active beats semi-active secondary at the front, and
full-active secondary is the best at both points (the seed's Fig. 15).

The active-primary design is left out: its 3-D loop is unstable (a 20.1 Hz bogie mode
grows at 0.11 1/s, ``tests/validation/test_stability_3d.py``), so whatever a short run of it
shows is that of a growing run, not a ranking.

Slow (three FE-matched H-infinity designs and four flexible 3-D runs of 8 s, a few
minutes): ``python -m pytest -m slow``. The controllers are designed exactly as
``railride validate`` designs them (FE-matched design model, the Table 2 force-weight
level, SF 1, semi-active schemes designed about the passive dampers they replace).
"""

from __future__ import annotations

import pytest

from railride.carbody_fe import modal_basis
from railride.comfort.ride import ride_metrics
from railride.fmbs import SolverSettings, simulate_track
from railride.track import Irregularity
from railride.validation import design_scheme_controller
from railride.vehicle import load_vehicle

pytestmark = pytest.mark.slow

SPEED = 120 / 3.6
LEAD_IN_S, RECORD_S = 3.0, 8.0
SCHEMES = ("active-secondary", "semi-active-secondary", "semi-active-primary")


@pytest.fixture(scope="module")
def wk():
    vehicle = load_vehicle()
    track = Irregularity.from_spectrum("fra5", length_m=SPEED * (LEAD_IN_S + RECORD_S) + 170,
                                       seed_or_rng=1, wavelength_min_m=1.0,
                                       wavelength_max_m=150.0)
    basis = modal_basis(vehicle)
    settings = SolverSettings(step_s=1e-3)
    out: dict[str, dict[str, float]] = {}
    for scheme in ("passive",) + SCHEMES:
        act = (None if scheme == "passive" else
               design_scheme_controller(vehicle, scheme, "hinf", 1.0, design_model="fe").actuators)
        res = simulate_track(vehicle, track, SPEED, RECORD_S, lead_in_s=LEAD_IN_S,
                             channels=("vertical",), flexible=basis, actuators=act,
                             settings=settings)
        out[scheme] = ride_metrics(res).rms_wk
    return out


@pytest.mark.parametrize("scheme", SCHEMES)
def test_every_scheme_cuts_the_centre_vibration(wk, scheme):
    assert wk[scheme]["centre"] < wk["passive"]["centre"]


def test_full_active_beats_semi_active_secondary(wk):
    assert wk["active-secondary"]["front"] < wk["semi-active-secondary"]["front"]
    assert wk["active-secondary"]["centre"] < wk["semi-active-secondary"]["centre"]


def test_semi_active_secondary_designed_about_the_passive_damper_helps(wk):
    """The validation's semi-active rule (``about-passive``): a quarter off at the centre
    and better than passive at the front too (the seed's rule gave +19 % / -1 %)."""
    assert wk["semi-active-secondary"]["centre"] < 0.75 * wk["passive"]["centre"]
    assert wk["semi-active-secondary"]["front"] < wk["passive"]["front"]


def test_full_active_secondary_is_best_at_both_points(wk):
    for position in ("front", "centre"):
        others = [wk[s][position] for s in SCHEMES if s != "active-secondary"]
        assert wk["active-secondary"][position] < min(others)
