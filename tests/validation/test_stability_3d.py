"""Closed-loop poles with the linearised flexible 3-D vehicle decide what the time runs show.

Slow (FE designs of both stages and a dozen flexible linearisations, ~2-3 min): run with
``python -m pytest -m slow``.
"""

from __future__ import annotations

import pytest

from railride.carbody_fe import modal_basis
from railride.schemes import MECHATRONIC
from railride.validation import design_scheme_controller, stability_evidence
from railride.vehicle import load_vehicle

pytestmark = pytest.mark.slow


def _design(vehicle, design_model, scheme, factor=1.0):
    """The validation's H-infinity design at SF 1 (FRA 5 seed 1, 120 km/h, 1 kHz), at the
    seed's noise weight unless ``factor`` says otherwise (the findings of the tests below
    but the last are that level's)."""
    return design_scheme_controller(vehicle, scheme, "hinf", 1.0, design_model=design_model,
                                    hinf_noise_factor=factor).matrices


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


@pytest.mark.parametrize("scheme", [s for s in MECHATRONIC if s != "active-primary"])
def test_fe_designs_are_stable_in_3d(vehicle, scheme):
    ctrl = _design(vehicle, "fe", scheme)
    ev = stability_evidence(vehicle, modal_basis(vehicle), ctrl, scheme, 120 / 3.6, "fe")
    assert ev.stable and ev.three_d.stable
    # disk margins measured: 0.23 for active secondary (its design model has bogie pitch
    # and goes further than the pitch-blind one, which had 0.57), 0.53-0.57 semi-active
    assert ev.design_model.stable and ev.disk_margin.alpha > 0.2


def test_active_primary_fe_design_fails_in_3d_where_its_design_model_is_near_failing(vehicle):
    """The active-primary design leaves a bogie mode near 20 Hz (the 17.8 Hz bogie-
    longitudinal mode, moved up) with 0.41 % damping on its own design model; the 3-D car
    takes that away (it grows at 0.11 1/s). The design model sees the mode at the same
    frequency: the failure is the design's thin margin there, not a mode it lacks."""
    ctrl = _design(vehicle, "fe", "active-primary")
    ev = stability_evidence(vehicle, modal_basis(vehicle), ctrl, "active-primary",
                            120 / 3.6, "fe")
    assert ev.design_model.stable and ev.disk_margin.alpha > 0.2
    assert not ev.three_d.stable
    grows, twin = ev.three_d.unstable[0], ev.design_counterparts[0]
    assert 18.0 < grows.f_hz < 22.0 and "bogie" in grows.label
    assert abs(twin.f_hz - grows.f_hz) < 0.1 and 0.0 < twin.damping_ratio < 0.005


def test_beam_design_of_the_secondary_stage_is_unstable_in_3d(vehicle):
    """The beam design model does not see the 3-D bogie's bounce near 36 Hz: the loop
    pumps it (the flexible 3-D time run diverges), while on its own design model the same
    controller is stable with a disk margin above 0.3."""
    ctrl = _design(vehicle, "beam", "active-secondary")
    ev = stability_evidence(vehicle, modal_basis(vehicle), ctrl, "active-secondary",
                            120 / 3.6, "beam")
    assert not ev.stable
    assert ev.design_model.stable and ev.disk_margin.alpha > 0.3
    worst = max(ev.three_d.unstable, key=lambda p: p.growth_rate_per_s)
    assert "bogie" in worst.label and 25.0 < worst.f_hz < 45.0


@pytest.mark.parametrize("scheme", ["active-secondary", "active-primary"])
def test_design_model_ranges_predict_the_3d_robustness_rows(vehicle, scheme):
    """At a force-weight level of 8e-5 /N, whether a full-active design's loop on its
    design model stands a +-20 % car-body mass or suspension change is, but in one row,
    what its loop with the linearised flexible 3-D vehicle of that variant does (measured:
    7 of 8 rows; the active-secondary design is lost at -20 % mass in both and at +20 %
    suspension only on the design model; the active-primary design at all four in both)."""
    from railride.control.plant import stage_of
    from railride.validation import vehicle_variant
    from railride.validation.load_robustness import stable_range

    ctrl = design_scheme_controller(vehicle, scheme, "hinf", 1.0, design_model="fe",
                                    actuator_level_per_n=8e-5, hinf_noise_factor=1.0).matrices
    stage = stage_of(scheme)
    outcomes = []
    for parameter in ("carbody_mass", "suspension"):
        r = stable_range(vehicle, stage, ctrl, "fe", parameter, step=0.2, reach=0.2)
        for factor, predicted in ((0.8, r.lower <= 0.8), (1.2, r.upper >= 1.2)):
            kw = {parameter: factor}
            variant = vehicle_variant(vehicle, **kw)
            ev = stability_evidence(variant, modal_basis(variant), ctrl, scheme, 120 / 3.6,
                                    "fe")
            outcomes.append((parameter, factor, predicted, ev.three_d.stable))
    differ = [(p, f) for p, f, pr, s in outcomes if pr != s]
    # where they differ, the design model is the more cautious one
    assert all(not pr and s for _, _, pr, s in outcomes if pr != s), outcomes
    lost = [(p, f) for p, f, _, s in outcomes if not s]
    if scheme == "active-secondary":
        assert differ == [("suspension", 1.2)] and lost == [("carbody_mass", 0.8)], outcomes
    else:
        assert differ == [] and len(lost) == 4, outcomes


@pytest.mark.parametrize("scheme", ["active-secondary", "active-primary"])
def test_a_5_percent_lighter_car_loses_the_active_designs_in_both_models(vehicle, scheme):
    """At the Table-2 level both full-active designs lose a car body 5 % lighter through a
    mode near 20 Hz (a bogie's bounce or pitch, where the car body's 3rd vertical bending
    rises to meet the bogies' modes), in 3-D as on the design model of that variant, and
    keep a car 5 % heavier in both."""
    from railride.validation import vehicle_variant

    ctrl = _design(vehicle, "fe", scheme)
    for factor, stable in ((0.95, False), (1.05, True)):
        variant = vehicle_variant(vehicle, carbody_mass=factor)
        ev = stability_evidence(variant, modal_basis(variant), ctrl, scheme, 120 / 3.6, "fe")
        assert ev.three_d.stable is stable and ev.design_model.stable is stable, factor
        if not stable:
            grows = max(ev.three_d.unstable, key=lambda p: p.growth_rate_per_s)
            assert 19.0 < grows.f_hz < 21.0 and "bogie" in grows.label


@pytest.mark.parametrize("scheme", MECHATRONIC)
def test_designs_at_the_noise_rule_stand_a_lighter_car_in_3d(vehicle, scheme):
    """At the validation's noise level every scheme's design is stable with the flexible
    3-D vehicle, nominal and with a car body 20 % lighter, as on its design model (the
    rule's argument, tests/validation/test_load_robustness.py)."""
    from railride.control.weights import HINF_NOISE_FACTOR
    from railride.validation import vehicle_variant

    ctrl = _design(vehicle, "fe", scheme, factor=HINF_NOISE_FACTOR)
    for factor in (1.0, 0.8):
        variant = vehicle_variant(vehicle, carbody_mass=factor)
        ev = stability_evidence(variant, modal_basis(variant), ctrl, scheme, 120 / 3.6, "fe")
        assert ev.three_d.stable and ev.design_model.stable, (factor, ev.three_d.unstable)
