"""The linearised 3-D vehicle as a control plant, checked against Exudyn's own objects."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest

from railride.fmbs import ActuatorInput, FmbsVehicle
from railride.fmbs.eigen import linearise
from railride.fmbs.linear_plant import (damped_vehicle, linear_plant, linear_vehicle, sampled,
                                        _extension_rates, _pairs)
from railride.validation._fmbs_cases import zero_force
from railride.vehicle import load_vehicle

SPEED = 120 / 3.6


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def _controlled(vehicle, stage):
    n = 2 if stage == "secondary" else 4
    return FmbsVehicle(vehicle, SPEED, False, actuators=ActuatorInput(zero_force(n, 1e-3), stage))


@pytest.mark.parametrize("stage", ["secondary", "primary"])
def test_devices_as_dampers_equal_exudyn_dampers(vehicle, stage):
    """The vehicle whose devices are dampers of c (built from the plant's input/output
    matrices) has the eigenvalues of the Exudyn vehicle with those damper coefficients."""
    c = 30e3
    fm = _controlled(vehicle, stage)
    a = damped_vehicle(fm, stage, c)
    residual = fm.actuators.residual_damping(vehicle)     # per element, kept by the valve
    ref = FmbsVehicle(vehicle, SPEED, False, damper_coefficients={stage: 0.5 * c + residual},
                      stage_damping=vehicle.vertical_damping(f"active-{stage}"))
    m, k, d, _ = linearise(ref)
    n = m.shape[0]
    a_ref = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(m, k), -np.linalg.solve(m, d)]])
    lam = np.sort_complex(np.linalg.eigvals(a))
    lam_ref = np.sort_complex(np.linalg.eigvals(a_ref))
    moving = np.abs(lam_ref) > 2 * np.pi * 0.1
    err = np.abs(lam[moving] - lam_ref[moving]) / np.abs(lam_ref[moving])
    assert err.max() < 1e-6
    # and the damping did something: not the residual-only vehicle
    lam0 = np.sort_complex(np.linalg.eigvals(damped_vehicle(fm, stage, 0.0)))
    assert np.max(np.abs(lam0[moving] - lam_ref[moving])) > 1.0


def test_static_device_force_matches_exudyn_statics(vehicle):
    """K^-1 B F predicts the damper extension Exudyn's static solver finds under a 10 kN
    device force (the internal force loads no support: 0.1 % agreement)."""
    fm = _controlled(vehicle, "secondary")
    lin = linear_vehicle(fm)
    plant = linear_plant(fm, "secondary", None, lin)
    n = lin.n
    force = np.array([10e3, 0.0])
    b_force = lin.M @ plant.A[n:2 * n, 2 * n:]           # generalised force per newton
    dq = np.linalg.solve(lin.K, b_force @ force)
    ext = _extension_rates(fm, lin, _pairs("secondary"))
    dist = exu.OutputVariableType.Distance
    mbs, el = fm.mbs, fm.model.elements
    before = {e: mbs.GetObjectOutput(el[e], dist) for e in ("sd1L", "sd1R")}
    for e in ("sd1L", "sd1R"):
        mbs.SetObjectParameter(el[e], "force", -0.5 * force[0])   # tension positive
    fm.static_equilibrium()
    for e in ("sd1L", "sd1R"):
        measured = mbs.GetObjectOutput(el[e], dist) - before[e]
        assert measured > 0.01                              # pushing apart extends it
        assert float(ext[e] @ dq) == pytest.approx(measured, rel=1e-3)


def test_device_power_sign_and_outputs(vehicle):
    """Input column = minus the vrel row (power -F v_rel); accelerations of a device force
    at rest: the car body goes up, the bogie down."""
    fm = _controlled(vehicle, "secondary")
    plant = linear_plant(fm, "secondary", None)
    n = (plant.A.shape[0] - 2) // 2
    lin = linear_vehicle(fm)
    b_force = lin.M @ plant.A[n:2 * n, 2 * n:]
    c_vrel = plant.C[plant.output_index(["vrel_s1", "vrel_s2"])][:, n:2 * n]
    np.testing.assert_allclose(b_force, -c_vrel.T, atol=1e-12)
    acc = plant.C[plant.output_index(["acc_front", "acc_bogie1"])]
    x = np.zeros(plant.A.shape[0])
    x[2 * n] = 1.0                                          # 1 N on s1 (front bogie)
    up_body, up_bogie = acc @ x
    assert up_body > 0 > up_bogie
    mass_body = vehicle.carbody_mass
    assert up_body > 1.0 / mass_body                        # front point: bounce + pitch


def test_sampled_plant_keeps_the_passive_poles(vehicle):
    """Sampling (ZOH) maps the continuous poles to exp(s dt)."""
    fm = _controlled(vehicle, "primary")
    plant = linear_plant(fm, "primary", None)
    d = sampled(plant, 1e-3)
    lam_c = np.linalg.eigvals(plant.A)
    lam_c = lam_c[np.abs(lam_c) < 2 * np.pi * 200]          # not the 1 us "no lag" poles
    lam_d = np.linalg.eigvals(d.Ad)
    for s in lam_c[::7]:
        assert np.min(np.abs(lam_d - np.exp(s * 1e-3))) < 1e-8


@pytest.mark.parametrize("stage", ["secondary", "primary"])
def test_parallel_damper_is_the_damped_vehicle(vehicle, stage):
    """A nominal damper in parallel with each device: the plant's vehicle poles are those
    of the vehicle with its devices as dampers of that coefficient (plus the lag poles)."""
    fm = _controlled(vehicle, stage)
    lin = linear_vehicle(fm)
    c = 40e3
    plant = linear_plant(fm, stage, None, lin, parallel_damping=c)
    n2 = 2 * lin.n
    lam = np.sort_complex(np.linalg.eigvals(plant.A[:n2, :n2]))
    lam_ref = np.sort_complex(np.linalg.eigvals(damped_vehicle(fm, stage, c, lin)))
    moving = np.abs(lam_ref) > 2 * np.pi * 0.1
    np.testing.assert_allclose(lam[moving], lam_ref[moving], rtol=1e-9)
    assert not np.allclose(plant.A, linear_plant(fm, stage, None, lin).A)
