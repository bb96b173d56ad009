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


def _design(vehicle, design_model, scheme):
    """The validation's H-infinity design at SF 1 (FRA 5 seed 1, 120 km/h, 1 kHz)."""
    return design_scheme_controller(vehicle, scheme, "hinf", 1.0,
                                    design_model=design_model).matrices


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


@pytest.mark.parametrize("scheme", MECHATRONIC)
def test_fe_designs_are_stable_in_3d(vehicle, scheme):
    ctrl = _design(vehicle, "fe", scheme)
    ev = stability_evidence(vehicle, modal_basis(vehicle), ctrl, scheme, 120 / 3.6, "fe")
    assert ev.stable and ev.three_d.stable
    # disk margins measured: 0.24 for the secondary stage (its design model has bogie pitch
    # and the design goes further than the pitch-blind one, which had 0.57), 0.40 primary
    assert ev.design_model.stable and ev.disk_margin.alpha > 0.2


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
    design model stands a +-20 % car-body mass or suspension change is what its loop with
    the linearised flexible 3-D vehicle of that variant does (measured: 8 of 8 rows; the
    active-secondary design is lost at -20 % mass in both)."""
    from railride.control.plant import stage_of
    from railride.validation import vehicle_variant
    from railride.validation.load_robustness import stable_range

    ctrl = design_scheme_controller(vehicle, scheme, "hinf", 1.0, design_model="fe",
                                    actuator_level_per_n=8e-5).matrices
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
    assert all(p == s for _, _, p, s in outcomes), outcomes
    lost = [(p, f) for p, f, _, s in outcomes if not s]
    assert lost == ([("carbody_mass", 0.8)] if scheme == "active-secondary" else []), lost
