"""Flange contact: zero inside the clearance, never pulling, linear beyond; a short run's
lateral figures stay within the model's validity."""

from __future__ import annotations

import warnings

import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import NodeRigidBodyRxyz, ObjectRigidBody, SensorNode

from railride.fmbs import SolverSettings, simulate_track
from railride.fmbs import flange
from railride.fmbs.flange import add_flanges, pure_cone_vehicle
from railride.track import Irregularity


def _bounce(vehicle, v0):
    """A free wheelset-like body (no gravity, no tread contact) sliding laterally at v0
    [m/s] into its flanges; returns time, lowest-point lateral position and stop force."""
    ws = vehicle.wheelset
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    node = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0, 0.0, ws.wheel_radius,
                                                               -0.5 * np.pi, 0.0, 0.0],
                                         initialVelocities=[0.0, v0, 0.0, 0.0, 0.0, 0.0]))
    mbs.AddObject(ObjectRigidBody(mass=ws.mass, inertia=[ws.inertia_xx, ws.inertia_zz,
                                                         ws.inertia_yy, 0, 0, 0],
                                  nodeNumber=node))
    flanges = add_flanges(mbs, [node], vehicle)
    sensor = mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True,
                                      outputVariableType=exu.OutputVariableType.Coordinates))
    speed = mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True,
                                     outputVariableType=exu.OutputVariableType.Coordinates_t))
    mbs.Assemble()
    st = SolverSettings(step_s=2e-4)
    n = int(round(2 * ws.flange_clearance / abs(v0) / st.step_s))   # one bounce
    mbs.SolveDynamic(st.simulation_settings(n))
    q = np.asarray(mbs.GetSensorStoredData(sensor))
    y_c = q[:, 2] + ws.wheel_radius * q[:, 4]     # y + r0 roll
    v = np.asarray(mbs.GetSensorStoredData(speed))
    return q[:, 0], y_c, flanges.forces(mbs)[:, 0], v


@pytest.mark.parametrize("v0", [0.05, -0.05])
def test_flange_force_zero_inside_clearance_never_pulls(vehicle, v0):
    ws = vehicle.wheelset
    t, y_c, f, v = _bounce(vehicle, v0)
    c, k = ws.flange_clearance, ws.flange_stiffness
    assert np.max(np.abs(y_c)) > c + 1e-4                       # it reached the flange
    inside = np.abs(y_c) < c - 1e-7
    assert np.all(f[inside] == 0.0)                             # zero inside the clearance
    assert np.all(f * np.sign(y_c) >= 0.0)                      # pushes back, never pulls
    beyond = np.abs(y_c) > c + 1e-6
    np.testing.assert_allclose(np.abs(f[beyond]), k * (np.abs(y_c[beyond]) - c), rtol=1e-6)
    # the elastic flange returns its kinetic energy (translation and the roll the force at
    # rail level gives it; generalized-alpha with rho_inf = 0.8 dissipates a little) and
    # sends it back
    def energy(row):
        return 0.5 * ws.mass * v[row, 2] ** 2 + 0.5 * ws.inertia_xx * v[row, 4] ** 2
    assert energy(-1) == pytest.approx(energy(0), rel=0.05)
    assert v[-1, 2] * v0 < 0


def test_flange_off_for_the_pure_cone(vehicle):
    mbs = exu.SystemContainer().AddSystem()
    assert not add_flanges(mbs, [0], pure_cone_vehicle(vehicle)).enabled


def test_short_run_stays_within_clearance_plus_flange_deflection(vehicle):
    # FRA 5 (all channels), 140 km/h, rigid car body, 3 s analysed after the 5 s lead-in:
    # with the profile geometry and flange no wheelset goes beyond the flange clearance
    # plus the flange deflection at Nadal's limit (at its lowest points, where the flange
    # meets the rail); the flange never pulls
    speed = 140 / 3.6
    track = Irregularity.from_spectrum("fra5", length_m=speed * 8 + 30, seed_or_rng=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        r = simulate_track(vehicle, track, speed, 3.0)
    m = r.metadata
    lim = m["validity"]
    assert m["max_lateral_excursion_m"] < lim["excursion_limit_m"]
    assert m["max_flange_deflection_m"] <= lim["flange_deflection_limit_m"]
    assert lim["valid"] and not lim["reasons"]
    assert 0.0 <= m["flange_contact_share"] <= 1.0
    assert 0.0 < m["y_over_q_max"] < lim["nadal_limit"]
    for i in range(4):
        f = r[f"flange_force_wheelset{i + 1}"]
        y = r[f"y_rel_contact_wheelset{i + 1}"]
        # the flange force on the wheelset points back to the track centre
        assert np.all(f * y <= 1e-9)


def test_stops_skipped_far_from_the_flange_give_the_same_run(vehicle, monkeypatch):
    # the stops of a wheelset far inside its clearance are left where they are (no Python
    # call into Exudyn); the run must equal the one with every stop set at every step
    speed = 140 / 3.6
    track = Irregularity.from_spectrum("fra5", length_m=speed * 5 + 30, seed_or_rng=1)
    followers = []
    original = flange.Flanges.follower

    def spy(self, mbs, nodes, margin_m=None):
        followers.append(original(self, mbs, nodes, margin_m))
        return followers[-1]

    monkeypatch.setattr(flange.Flanges, "follower", spy)
    runs = []
    for margin in (flange.FOLLOW_MARGIN_M, np.inf):    # inf: every stop at every step
        monkeypatch.setattr(flange, "FOLLOW_MARGIN_M", margin)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            runs.append(simulate_track(vehicle, track, speed, 2.0, lead_in_s=2.0))
    n_steps = runs[0].metadata["steps"]
    assert followers[1].updates == 4 * n_steps
    assert followers[0].updates < 0.5 * followers[1].updates     # most calls skipped
    assert runs[0].metadata["flange_contact_share"] > 0.0        # and the flanges did act
    for name in ("acc_front", "acc_lat_centre", "flange_force_wheelset1", "y_wheelset1"):
        np.testing.assert_allclose(runs[0][name], runs[1][name], rtol=1e-9, atol=1e-12)
