"""The semi-active design rule on its design model: the FE-matched simplified model.

A semi-active secondary damper designed about the passive damper it replaces
("about-passive") cuts the car-centre Wk RMS by about a third on the design model (35 % here), where the
clipped full-active design (the seed's rule) gives almost nothing: that design counts on
forces near the 1 Hz rigid modes a damper cannot give. Evaluated on another track
realisation than the design record (FRA 5 seed 1), 120 km/h, H-infinity SF 1, at the
seed's noise weight W_n, the level at which the rule was argued (the validation's designs
now use the noise rule's level, docs/controllers.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from railride.comfort.ride import ride_metrics
from railride.control import ClosedLoopCase, ControlPlant, iter_closed_loop
from railride.control.actuators import non_dissipative_fraction
from railride.ninedof.run import simulate_passive
from railride.track import Irregularity, wheel_inputs
from railride.validation import design_scheme_controller
from railride.vehicle import load_vehicle

FS, LEAD_IN, DURATION, SPEED = 1000.0, 5.0, 40.0, 120 / 3.6


@pytest.fixture(scope="module")
def runs():
    vehicle = load_vehicle()
    t = np.arange(int((LEAD_IN + DURATION) * FS) + 1) / FS
    irr = Irregularity.from_spectrum("fra5", length_m=SPEED * t[-1] + 40.0,
                                     wavelength_min_m=1.0, wavelength_max_m=150.0,
                                     seed_or_rng=2)
    wi = wheel_inputs(irr, SPEED, t, vehicle.axle_x)
    passive = ride_metrics(simulate_passive(vehicle, wi.displacement, wi.velocity, FS,
                                            LEAD_IN, carbody="fe")).rms_wk
    out = {}
    for rule in ("about-passive", "clipped-active"):
        sc = design_scheme_controller(vehicle, "semi-active-secondary", "hinf", 1.0,
                                      design_model="fe", semi_active_design=rule,
                                      hinf_noise_factor=1.0)
        plant = ControlPlant.from_vehicle(vehicle, "semi-active-secondary", carbody="fe")
        res = next(iter_closed_loop([ClosedLoopCase(plant, sc.matrices)], wi.displacement,
                                    wi.velocity, FS, LEAD_IN,
                                    outputs=["acc_front", "acc_centre", "acc_rear",
                                             "force_s1", "force_s2", "vrel_s1", "vrel_s2"]))
        wk = ride_metrics(res).rms_wk
        out[rule] = ({p: wk[p] / passive[p] - 1 for p in ("front", "centre")},
                     non_dissipative_fraction(np.vstack([res["force_s1"], res["force_s2"]]),
                                              np.vstack([res["vrel_s1"], res["vrel_s2"]])),
                     sc.record)
    return out


def test_about_passive_cuts_the_centre_by_a_third(runs):
    change, pushing, record = runs["about-passive"]
    print({rule: r[0] for rule, r in runs.items()})   # shown with pytest -rP
    # measured (seed 2): -21 % front, -35 % centre
    assert change["centre"] < -0.30
    assert change["front"] < -0.12
    assert pushing == 0.0
    assert record["design"]["nominal_damping_ns_per_m"] == pytest.approx(90e3)


def test_about_passive_beats_the_clipped_active_design(runs):
    ours, clipped = runs["about-passive"][0], runs["clipped-active"][0]
    # measured (seed 2): clipped-active +25 % front, +0 % centre
    assert clipped["centre"] > ours["centre"] + 0.2
    assert clipped["front"] > ours["front"] + 0.2
    assert "nominal_damping_ns_per_m" not in runs["clipped-active"][2]["design"]


def test_stability_evidence_sees_the_design_as_it_was_made():
    """The semi-active secondary design about its nominal damper: its loops on the design
    model and with the linearised flexible 3-D vehicle are evaluated with that damper in
    the plant (the valve holding c0 is a damper without lag), and are stable (measured:
    least damping ratio 0.2 % at 24.6 Hz in 3-D, 0.5 % at 24.2 Hz on the design model)."""
    from railride.carbody_fe import modal_basis
    from railride.validation import stability_evidence

    vehicle = load_vehicle()
    sc = design_scheme_controller(vehicle, "semi-active-secondary", "hinf", 1.0,
                                  design_model="fe", semi_active_design="about-passive")
    ev = stability_evidence(vehicle, modal_basis(vehicle), sc.matrices,
                            "semi-active-secondary", SPEED, "fe")
    rec = ev.to_dict()
    assert "nominal damper 90000" in rec["design_model"]["model"]
    assert "nominal damper 90000" in rec["three_d"]["model"]
    assert rec["design_model"]["stable"] and rec["three_d"]["stable"]
    assert all(b["stable"] for b in rec["device_bounds"].values())
    assert rec["disk_margin"]["alpha"] > 0.3      # measured 0.46 (4.1 dB / 26 deg)
