"""The semi-active design rule "about-passive": the device at its nominal coefficient is the
passive damper it replaces, the controller adds a correction (railride.control.semi_active_design)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railride.control import (ClosedLoopCase, ControlPlant, Controller, ControllerMatrices,
                              iter_closed_loop)
from railride.control.semi_active_design import (about_nominal_damper, nominal_damping,
                                                 nominal_design_vehicle, semi_active_design_of,
                                                 without_nominal_damper)
from railride.errors import InputError
from railride.ninedof.run import simulate_passive

from ctl_helpers import FS, LEAD_IN, SPEED, wk_rms

ACC = ("acc_front", "acc_centre", "acc_rear")


def _zero_controller(devices: tuple[str, ...], law) -> ControllerMatrices:
    """A controller that asks for nothing (order 1, every matrix zero)."""
    nd = len(devices)
    return ControllerMatrices(np.zeros((1, 1)), np.zeros((1, 3)), np.zeros((1, nd)),
                              np.zeros((nd, 1)), np.zeros((nd, 3)), 1.0 / FS, ACC, devices,
                              law)


def test_nominal_damping_is_the_passive_dampers_the_device_replaces(vehicle):
    sec, pri = vehicle.secondary, vehicle.primary
    mech = vehicle.mechatronic
    # passive per bogie: two dampers and two air springs; the scheme keeps the residual
    c_sec = 2 * (sec.vertical_damper_coefficient + sec.air_spring_damping_z) \
        - mech.residual_damping_secondary
    c_pri = 2 * pri.damper_coefficient - mech.residual_damping_primary
    assert nominal_damping(vehicle, "secondary") == pytest.approx(c_sec, rel=1e-12)
    assert nominal_damping(vehicle, "primary") == pytest.approx(c_pri, rel=1e-12)
    for c in (c_sec, c_pri):   # the built-in car's nominal coefficients lie in the valve range
        assert mech.semi_active_damping_min < c < mech.semi_active_damping_max
    # the design vehicle's stage damping is the passive vehicle's
    for stage, per in (("secondary", "per_bogie"), ("primary", "per_wheelset")):
        design = nominal_design_vehicle(vehicle, stage).vertical_damping(stage)
        assert getattr(design, per) == pytest.approx(
            getattr(vehicle.vertical_damping("passive"), per), rel=1e-12)


def test_nominal_damping_clips_to_the_valve_range(vehicle):
    strong = dataclasses.replace(vehicle, secondary=dataclasses.replace(
        vehicle.secondary, vertical_damper_coefficient=1e6))
    assert nominal_damping(strong, "secondary") == vehicle.mechatronic.semi_active_damping_max


def test_only_semi_active_schemes_get_their_own_design_under_the_rule():
    assert semi_active_design_of("semi-active-secondary", "about-passive") == "semi-active"
    assert semi_active_design_of("semi-active-primary", "clipped-active") == "active"
    assert semi_active_design_of("active-primary", "about-passive") == "active"
    with pytest.raises(InputError, match="semi-active design 'x'"):
        semi_active_design_of("semi-active-primary", "x")


def test_observer_is_fed_the_correction_only():
    """LQG (Bu != 0): without clipping, the observer's input is the design's own command."""
    rng = np.random.default_rng(3)
    K = ControllerMatrices(rng.normal(size=(4, 4)), rng.normal(size=(4, 3)),
                           rng.normal(size=(4, 2)), rng.normal(size=(2, 4)),
                           rng.normal(size=(2, 3)), 1e-3, ACC, ("s1", "s2"))
    K2 = about_nominal_damper(K, 5e4)
    A, B, C, D = K2.linear_loop()
    A0, B0, C0, D0 = K.linear_loop()
    np.testing.assert_allclose(A, A0, atol=1e-12)
    np.testing.assert_allclose(B[:, :3], B0, atol=1e-12)
    np.testing.assert_allclose(B[:, 3:], 0.0, atol=1e-9)        # v enters only through u
    np.testing.assert_allclose(D[:, 3:], 5e4 * np.eye(2))
    assert K2.info["nominal_damping_ns_per_m"] == 5e4
    with pytest.raises(InputError, match="twice"):
        about_nominal_damper(K2, 5e4)


def test_controller_reads_each_velocity_once(plants):
    law = plants["semi-active-secondary"].semi_active
    K = about_nominal_damper(_zero_controller(("s1", "s2"), law), 9e4)
    assert K.measurement_names == ACC + ("vrel_s1", "vrel_s2")
    ctrl = Controller(K)
    u = ctrl.step(np.array([0.3, -0.2, 0.1, 0.02, -0.01]))
    np.testing.assert_allclose(u, [9e4 * 0.02, 9e4 * -0.01])       # the nominal damper
    np.testing.assert_allclose(ctrl.demanded_coefficient, [9e4, 9e4])


@pytest.mark.parametrize("stage", ["secondary", "primary"])
def test_zero_correction_is_the_passive_vehicle(vehicle, inputs, stage):
    """With no correction the valve holds c0 and F = c0 v_rel: the passive 9-DOF vehicle
    (exactly sampled with its dampers), to the valve loop's sampling of the force (linear
    between samples; the convergence test below)."""
    scheme = f"semi-active-{stage}"
    plant = ControlPlant.from_vehicle(vehicle, scheme)
    c0 = nominal_damping(vehicle, stage)
    K = about_nominal_damper(_zero_controller(plant.devices, plant.semi_active), c0)
    res = next(iter_closed_loop([ClosedLoopCase(plant, K)], inputs.displacement,
                                inputs.velocity, FS, LEAD_IN, outputs=list(ACC)))
    passive = simulate_passive(vehicle, inputs.displacement, inputs.velocity, FS, LEAD_IN)
    for name in ACC:
        assert wk_rms(res, name) == pytest.approx(wk_rms(passive, name), rel=1e-3)
    # and the residual plant alone (the device at d_min) is far from it
    res_min = next(iter_closed_loop([ClosedLoopCase(plant, _zero_controller(
        plant.devices, plant.semi_active))], inputs.displacement, inputs.velocity, FS,
        LEAD_IN, outputs=list(ACC)))
    assert abs(wk_rms(res_min, "acc_front") / wk_rms(passive, "acc_front") - 1) > 0.05


def test_nominal_damper_comes_off_again():
    rng = np.random.default_rng(5)
    K = ControllerMatrices(rng.normal(size=(3, 3)), rng.normal(size=(3, 3)),
                           rng.normal(size=(3, 2)), rng.normal(size=(2, 3)),
                           rng.normal(size=(2, 3)), 1e-3, ACC, ("s1", "s2"),
                           info={"gamma": 0.2})
    back = without_nominal_damper(about_nominal_damper(K, 4e4))
    for name in ("A", "By", "Bu", "C", "Dy"):
        np.testing.assert_array_equal(getattr(back, name), getattr(K, name))
    assert back.sensor_names == K.sensor_names and back.info == K.info
    assert without_nominal_damper(K) is K


def _valve_run(vehicle, stage: str, fs: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time [s] and front acceleration [m/s^2] of the valve loop holding c0 (no
    correction) on one 10 s track record sampled at ``fs`` [Hz], and the same of the
    exactly sampled passive car."""
    from railride.track import Irregularity, wheel_inputs

    t = np.arange(int(10.0 * fs) + 1) / fs
    irr = Irregularity.from_spectrum("fra5", length_m=SPEED * 10.0 + 40.0, seed_or_rng=3)
    inp = wheel_inputs(irr, SPEED, t, vehicle.axle_x)
    plant = ControlPlant.from_vehicle(vehicle, f"semi-active-{stage}")
    nd = plant.n_devices
    zero = ControllerMatrices(np.zeros((1, 1)), np.zeros((1, 3)), np.zeros((1, nd)),
                              np.zeros((nd, 1)), np.zeros((nd, 3)), 1.0 / fs, ACC,
                              plant.devices, plant.semi_active)
    K = about_nominal_damper(zero, nominal_damping(vehicle, stage))
    res = next(iter_closed_loop([ClosedLoopCase(plant, K)], inp.displacement, inp.velocity,
                                fs, 2.0, outputs=["acc_front"]))
    passive = simulate_passive(vehicle, inp.displacement, inp.velocity, fs, 2.0)
    return res.time_s, res["acc_front"], passive["acc_front"]


@pytest.mark.parametrize("stage", ["secondary", "primary"])
def test_valve_loop_converges_at_second_order(vehicle, stage):
    # The valve loop's force is c v_rel at the samples and linear in between, its end
    # solved implicitly: halving the interval cuts the deviation from the loop at 4 kHz
    # about four times, at the 2 s to 10 s samples of a 250 Hz grid (a force held from
    # the interval's start, as the loop did before, or taken at its end would halve it:
    # first order). The valve's coefficient, settled at c0 here, lags exactly.
    runs = {fs: _valve_run(vehicle, stage, fs) for fs in (250.0, 500.0, 1000.0, 4000.0)}
    t_ref, a_ref, _ = runs[4000.0]
    grid = np.arange(500, 2501) / 250.0                   # 2 s to 10 s

    def at(fs, signal=1):
        t, *sig = runs[fs]
        return sig[signal - 1][np.searchsorted(t, grid - 1e-9)]

    ref = at(4000.0)
    scale = np.abs(ref).max()
    e = [np.abs(at(fs) - ref).max() / scale for fs in (250.0, 500.0, 1000.0)]
    assert e[0] / e[1] > 3.0 and e[1] / e[2] > 3.0, e
    assert e[2] < 3e-4
    # and the loop is the passive car: within 0.03 % of the exactly sampled one at 4 kHz
    # (what is left, at every rate, is not the force's sampling)
    assert np.abs(at(4000.0, 2) - ref).max() / scale < 3e-4
