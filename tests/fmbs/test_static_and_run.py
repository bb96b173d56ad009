"""Rigid 3-D vehicle: statics, perfect track, harmonic track input against the 9-DOF model."""

from __future__ import annotations

import numpy as np
import pytest

from railride.comfort.ride import ride_metrics
from railride.fmbs import FmbsVehicle, RailInputs, RunDiagnostics, SolverSettings, simulate_inputs
from railride.schemes import GRAVITY
from railride.ninedof import NineDofModel, frequency_response, parameters_from_vehicle
from railride.results import SimulationResult

from fmbs_helpers import (centreline_vehicle, harmonic_inputs, lever_rule_wheelset_loads,
                          roll_moments, sine_fit)


@pytest.fixture(scope="module")
def settled(vehicle, speed):
    fm = FmbsVehicle(vehicle, speed)
    loads = fm.static_equilibrium()
    return fm, loads


def test_wheel_loads_equal_weight_share(settled, vehicle):
    # The built-up car body's centre of gravity is off-centre (x and y): each wheelset
    # carries its lever-rule share (closed form, from the build-up's mass and CoG), the
    # left/right split balances the weights' moment about the track centreline.
    from railride.carbody_fe.buildup import carbody_mass_properties

    fm, loads = settled
    props = carbody_mass_properties(vehicle)
    assert len(loads) == 8
    expected = lever_rule_wheelset_loads(vehicle, props.mass, props.cog[0])
    assert expected[0] < expected[3]   # CoG behind mid-length: the rear wheelsets carry more
    for i in range(4):
        pair = loads[f"{i + 1}L"] + loads[f"{i + 1}R"]
        assert pair == pytest.approx(expected[i], rel=1e-4), i + 1
        for side in "LR":                # each wheel near half its wheelset's load
            assert loads[f"{i + 1}{side}"] == pytest.approx(expected[i] / 2, rel=0.02)
    assert sum(loads.values()) == pytest.approx(vehicle.total_mass * GRAVITY, rel=1e-9)
    # the built-in car is balanced left/right to 0.15 mm; whatever offset there is, the
    # wheel loads' moment about the centreline balances the weights' within 0.2 % of the
    # full-scale moment (total weight x contact semi-distance)
    of_loads, of_weights = roll_moments(fm, loads)
    scale = vehicle.total_mass * GRAVITY * vehicle.wheelset.contact_semi_distance
    assert abs(of_loads - of_weights) < 2e-3 * scale


def test_preloads_put_equilibrium_at_nominal_geometry(settled):
    # air-spring, primary-spring and contact preloads carry the weight at the nominal
    # geometry; what remains is the stiff bearings' deflection (~ load / 1e9 N/m)
    fm, _ = settled
    assert fm.static_displacement() < 1e-4


def test_preloads_carry_an_off_centre_cog_x(vehicle, speed):
    # The same car with its CoG on the centreline (x still off-centre, -0.24 m): the
    # lever-rule preloads put the equilibrium at the nominal geometry.
    from railride.carbody_fe.buildup import carbody_mass_properties

    sym = centreline_vehicle(vehicle)
    cog = carbody_mass_properties(sym).cog
    assert abs(cog[1]) < 1e-9 and abs(cog[0]) > 0.1
    fm = FmbsVehicle(sym, speed)
    fm.static_equilibrium()
    assert fm.static_displacement() < 1e-4


def test_perfect_track_gives_no_dynamic_response(settled, vehicle, speed):
    # track-following frame: nothing but the nominal motion, so nothing moves
    fm = FmbsVehicle(vehicle, speed)
    n = 250
    rails = RailInputs.zeros(n, fm.settings.step_s)
    res = fm.run(rails, lead_in_s=0.0)
    for name in ("acc_front", "acc_centre", "acc_rear", "acc_bogie1", "acc_lat_centre",
                 "vrel_s1", "vrel_p3"):
        assert np.max(np.abs(res[name])) < 1e-6, name
    # the wheel load stays at its static value (lever-rule share: see the test above)
    static = settled[1]["2R"]
    assert static == pytest.approx(lever_rule_wheelset_loads(
        vehicle, fm.carbody.mass, fm.carbody.cog[0])[1] / 2, rel=0.02)
    assert np.max(np.abs(res["wheel_load_2R"] - static)) < 1e-3 * static
    assert res.metadata["contact"]["lost"] is False


@pytest.fixture(scope="module")
def bounce_run(vehicle, speed):
    # all four axles move together, f = 0.8 Hz (near the bounce mode), 2 mm amplitude
    st = SolverSettings()
    wi = harmonic_inputs(vehicle, speed, 0.8, 2e-3, duration_s=9.0, step_s=st.step_s)
    return simulate_inputs(vehicle, wi, lead_in_s=4.0, settings=st)


def test_result_signals_and_metadata(bounce_run):
    r = bounce_run
    assert isinstance(r, SimulationResult)
    for name in ("acc_front", "acc_centre", "acc_rear", "acc_bogie1", "acc_bogie2", "vrel_s1",
                 "vrel_s2", "vrel_p1", "vrel_p4", "stroke_s1", "stroke_p2", "wheel_load_1L",
                 "wheel_load_4R", "lateral_force_3L", "vrel_sd1L", "vrel_pd2R", "y_wheelset1"):
        assert name in r.signals and np.all(np.isfinite(r[name]))
    assert r.units["acc_front"] == "m/s^2" and r.units["wheel_load_1L"] == "N"
    m = r.metadata
    assert m["model"] == "fmbs" and m["analysis_start_s"] == 4.0
    assert m["n_flexible_modes"] == 0 and m["realtime_factor"] > 0
    assert r.fs_hz == pytest.approx(500.0)
    metrics = ride_metrics(r)
    assert metrics.rms_wk["front"] > 0


def test_run_diagnostics_are_the_metadata(bounce_run, vehicle):
    # The typed diagnostics and the metadata are one record: every entry of to_dict() is in
    # the metadata with the same value, and the figures agree with the signals.
    r = bounce_run
    d = r.diagnostics
    assert isinstance(d, RunDiagnostics)
    for key, value in d.to_dict().items():
        assert r.metadata[key] == value, key
    assert d.analysis_start_s == 4.0 and d.duration_s == pytest.approx(5.0)
    assert d.steps == round(9.0 / SolverSettings().step_s)
    assert d.min_wheel_load_n == pytest.approx(
        min(float(np.min(r[f"wheel_load_{w}"])) for w in d.static_wheel_loads_n))
    assert 0 < d.min_wheel_load_n < min(d.static_wheel_loads_n.values())
    # 2 mm in-phase vertical bounce at 0.8 Hz: no wheel lifts, no lateral excursion
    assert not d.contact.lost and d.valid and not d.flange_clearance_exceeded
    assert d.lateral.max_lateral_excursion_m < vehicle.wheelset.flange_clearance
    assert d.lateral.flange_contact_share == 0.0
    assert r.window(5.0).diagnostics is d


def test_bounce_response_matches_ninedof(bounce_run, vehicle):
    # Quasi-rigid in-phase bounce: below the bending modes the 3-D car body's response equals
    # the 9-DOF model's (same masses, same summed suspension; seed Sec. 2.3.2: agreement
    # below 15 Hz). Reference: the 9-DOF frequency response at 0.8 Hz, inputs z_w and dz_w.
    r = bounce_run
    keep = r.time_s >= 6.0
    t = r.time_s[keep]
    sys = NineDofModel.from_parameters(parameters_from_vehicle(vehicle)).state_space()
    f = 0.8
    h = frequency_response(sys, np.array([f]))[0]
    jw = 2j * np.pi * f
    for name in ("acc_centre", "acc_bogie1"):
        row = sys.output_names.index(name)
        expected = abs(h[row, :4].sum() + jw * h[row, 4:8].sum()) * 2e-3
        amp, _ = sine_fit(t, r[name][keep], f)
        assert amp == pytest.approx(expected, rel=0.03), name


def test_symmetric_input_on_a_symmetric_car_stays_vertical(vehicle, speed):
    # The default build-up's CoG is 7 mm left of the centreline, which couples bounce into
    # roll and sway; on the same car with its CoG on the centreline, a symmetric (in-phase,
    # left = right) input gives no lateral motion and equal left/right wheel loads.
    st = SolverSettings()
    sym = centreline_vehicle(vehicle)
    wi = harmonic_inputs(sym, speed, 0.8, 2e-3, duration_s=9.0, step_s=st.step_s)
    r = simulate_inputs(sym, wi, lead_in_s=4.0, settings=st)
    keep = r.time_s >= 6.0
    assert np.max(np.abs(r["acc_centre"][keep])) > 0.02        # it does bounce
    assert np.max(np.abs(r["acc_lat_centre"][keep])) < 1e-3 * np.max(np.abs(r["acc_centre"]))
    np.testing.assert_allclose(r["wheel_load_1L"], r["wheel_load_1R"], rtol=1e-4)
