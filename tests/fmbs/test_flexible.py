"""Flexible (FFRF) car body from railride.carbody_fe in the 3-D vehicle."""

from __future__ import annotations

import numpy as np
import pytest

from railride.comfort.ride import ride_metrics
from railride.fmbs import FmbsVehicle, simulate_inputs
from railride.schemes import GRAVITY
from railride.fmbs.eigen import eigenmodes_3d

from fmbs_helpers import harmonic_inputs, lever_rule_wheelset_loads, roll_moments

carbody_basis = pytest.importorskip("railride.carbody_fe.basis")


@pytest.fixture(scope="module")
def flexible(vehicle, speed):
    fm = FmbsVehicle(vehicle, speed, flexible=True)
    loads = fm.static_equilibrium()
    return fm, loads


def test_flexible_statics(flexible):
    fm, loads = flexible
    weight = fm.metadata()["vehicle_mass_kg"] * GRAVITY
    assert sum(loads.values()) == pytest.approx(weight, rel=1e-9)
    # The FE body carries the build-up's mass at its CoG (off-centre in x and y); each
    # wheelset its lever-rule share (the bolsters sit over the bogie centres), the left/right
    # split balances the weights' moment about the track centreline.
    from railride.carbody_fe.buildup import carbody_mass_properties

    props = carbody_mass_properties(fm.vehicle)
    assert fm.carbody.fe_mass == pytest.approx(props.mass, rel=1e-9)
    np.testing.assert_allclose(fm.carbody.cog, props.cog, atol=1e-6)
    expected = lever_rule_wheelset_loads(fm.vehicle, fm.carbody.fe_mass, fm.carbody.cog[0],
                                         mass_at_bogies=fm.vehicle.carbody.bolster.mass)
    for i in range(4):
        pair = loads[f"{i + 1}L"] + loads[f"{i + 1}R"]
        assert pair == pytest.approx(expected[i], rel=1e-3), i + 1
        for side in "LR":
            assert loads[f"{i + 1}{side}"] == pytest.approx(expected[i] / 2, rel=0.02)
    of_loads, of_weights = roll_moments(fm, loads)
    scale = weight * fm.vehicle.wheelset.contact_semi_distance   # full-scale moment
    assert abs(of_loads - of_weights) < 1e-3 * scale
    assert 0 < fm.carbody.n_flexible_modes <= 30
    assert np.all(fm.carbody.basis.frequencies <= 30.0)


def test_first_bending_mode_in_the_vehicle(flexible, vehicle):
    # The FE basis's first vertical bending mode, carried by the suspension, stays close to
    # its free-free frequency (the vehicle file's 9 Hz target, seed Sec. 2.1).
    fm, _ = flexible
    modes = eigenmodes_3d(fm, f_max_hz=12.0)
    bending = [m for m in modes if "1st vertical bending" in m.label]
    assert bending
    free = fm.carbody.basis.frequencies[list(fm.carbody.basis.labels).index(
        "1st vertical bending")]
    assert bending[0].f_hz == pytest.approx(free, rel=0.03)
    assert bending[0].f_hz == pytest.approx(vehicle.carbody.first_bending_frequency, rel=0.05)
    assert all(m.zeta > 0 for m in modes)


def test_bending_shows_at_the_centre(vehicle, speed):
    # At the first bending frequency, in-phase wheel input: the centre moves more than the
    # floor over the bogies, in anti-phase with it (seed Fig. 2, Y1 = -1.216 vs 0.761).
    f = 9.1
    wi = harmonic_inputs(vehicle, speed, f, 0.3e-3, duration_s=3.0, step_s=2e-3)
    r = simulate_inputs(vehicle, wi, lead_in_s=1.5, flexible=True)
    keep = r.time_s >= 2.0
    c, fr = r["acc_centre"][keep], r["acc_front"][keep]
    assert np.std(c) > 1.2 * np.std(fr)
    assert np.corrcoef(c, fr)[0, 1] < -0.5
    assert r.metadata["n_flexible_modes"] > 0 and ride_metrics(r).rms_wk["centre"] > 0
