"""The schemes in the flexible 3-D vehicle, designed as ``railride validate`` designs them
(FE-matched design model, the Table 2 force-weight level, the noise weight at the rule's
level, SF 1, semi-active schemes designed about the passive dampers they replace): the
three that act on the car body's own modes cut the centre Wk RMS against passive;
full-active secondary is the best at both points (the seed's Fig. 15); the active-primary
design, which stands the load range on its design model only at a noise level where it
gives the car body little, is the worst at the centre (the seed finds it slightly better
than semi-active primary).

Slow (four FE-matched H-infinity designs and five flexible 3-D runs of 8 s, a few
minutes): ``python -m pytest -m slow``.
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
ALL = SCHEMES + ("active-primary",)


@pytest.fixture(scope="module")
def wk():
    vehicle = load_vehicle()
    track = Irregularity.from_spectrum("fra5", length_m=SPEED * (LEAD_IN_S + RECORD_S) + 170,
                                       seed_or_rng=1, wavelength_min_m=1.0,
                                       wavelength_max_m=150.0)
    basis = modal_basis(vehicle)
    settings = SolverSettings(step_s=1e-3)
    out: dict[str, dict[str, float]] = {}
    for scheme in ("passive",) + ALL:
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
    """The validation's semi-active rule (``about-passive``): a tenth off at the centre and
    better than passive at the front too (the seed's rule gave +19 % / -1 %, measured at
    the seed's noise level)."""
    assert wk["semi-active-secondary"]["centre"] < 0.9 * wk["passive"]["centre"]
    assert wk["semi-active-secondary"]["front"] < wk["passive"]["front"]


def test_full_active_secondary_is_best_at_both_points(wk):
    for position in ("front", "centre"):
        others = [wk[s][position] for s in ALL if s != "active-secondary"]
        assert wk["active-secondary"][position] < min(others)


def test_active_primary_is_last_at_the_centre(wk):
    # the full job (60 s) has it at +0 % at the centre, semi-active primary at -14 %
    others = [wk[s]["centre"] for s in SCHEMES]
    assert wk["active-primary"]["centre"] > max(others)
    assert wk["active-primary"]["centre"] < 1.1 * wk["passive"]["centre"]
