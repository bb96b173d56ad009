"""The reduced linearised 3-D vehicle as a design model ("3d")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railride.carbody_fe import modal_basis
from railride.errors import DesignError
from railride.fmbs import ActuatorInput, FmbsVehicle
from railride.fmbs.design_plant import (BAND_HZ, ReducedPlant3D, io_scales, reduce_plant,
                                        reduced_plant_of, track_input_matrices, vehicle_plant)
from railride.fmbs.linear_plant import linear_vehicle
from railride.ninedof.model import LinearSystem
from railride.validation._fmbs_cases import zero_force

SPEED = 120 / 3.6


def _response(A, B, C, D, f_hz):
    n = A.shape[0]
    return np.array([C @ np.linalg.solve(2j * math.pi * f * np.eye(n) - A, B) + D
                     for f in f_hz])


@pytest.fixture(scope="module")
def flexible_case(vehicle):
    """The flexible vehicle of the validation, its full plant and the design model."""
    fm = FmbsVehicle(vehicle, SPEED, modal_basis(vehicle),
                     actuators=ActuatorInput(zero_force(2, 1e-3), "secondary"))
    lin = linear_vehicle(fm)
    full = vehicle_plant(fm, "secondary", lin)
    plant = reduced_plant_of(fm, "active-secondary", lin)
    return fm, lin, full, plant


def test_rail_lift_lifts_the_vehicle_rigidly(vehicle):
    """A rail lift of every wheel is a rigid heave of the vehicle: the stiffness force of a
    unit heave equals the track input force of a unit lift at all four wheelsets, and the
    same for the damping (exact for the linear contact, up to Exudyn's differentiation;
    rigid car body, whose coordinates are the independent ones)."""
    fm = FmbsVehicle(vehicle, SPEED, False,
                     actuators=ActuatorInput(zero_force(2, 1e-3), "secondary"))
    lin = linear_vehicle(fm)
    assert np.allclose(lin.basis, np.eye(lin.n))
    bz, bdz = track_input_matrices(fm, lin)
    heave = np.array([1.0 if motion == "bounce" else 0.0 for _, motion in lin.coordinate_names])
    ones = np.ones(4)
    f_z = bz @ ones
    assert np.linalg.norm(lin.K @ heave - f_z) < 1e-6 * np.linalg.norm(f_z)
    f_dz = bdz @ ones
    assert np.linalg.norm(lin.D @ heave - f_dz) < 1e-6 * np.linalg.norm(f_dz)
    # the total lift force: k_n per wheel, eight wheels
    kn = sum(c.normal_stiffness for c in fm.model.contacts.values())
    assert f_z @ heave == pytest.approx(kn, rel=1e-9)


@pytest.mark.slow   # ~100 s: linearisation, reduction and the full plant's response
def test_reduced_plant_follows_the_full_one_in_band(flexible_case):
    """Below 15 Hz the reduced plant (48 states against 264) has the full plant's response
    from the track (consistent pair z, dz = s z) and from the device forces to the car-body
    accelerations within 10 % of each channel's in-band peak (measured: 6 %), and its error
    in scaled units stays below the balanced-truncation bound."""
    _, _, full, plant = flexible_case
    red = plant.reduction
    assert red.order == 48 and red.slow_order > 0 and red.slow_share < 1e-6
    f = np.geomspace(BAND_HZ[0], 15.0, 120)
    mech = slice(0, red.order)
    s = plant.system
    nw = 8
    # the reduced mechanical plant: the lag states are the last two, their input the force
    Ar, Br = s.A[mech, mech], np.hstack([s.B[mech, :nw], s.A[mech, red.order:]])
    rows = list(range(len(full.output_names)))
    Cr = s.C[rows][:, mech]
    Dr = np.hstack([s.D[rows, :nw], s.C[rows][:, red.order:]])
    hf = _response(full.A, full.B, full.C, full.D, f)
    hr = _response(Ar, Br, Cr, Dr, f)
    jw = 2j * math.pi * f[:, None, None]
    track_f = hf[:, :, :4] + jw * hf[:, :, 4:8]
    track_r = hr[:, :, :4] + jw * hr[:, :, 4:8]
    for a, b in ((track_f, track_r), (hf[:, :, 8:], hr[:, :, 8:])):
        rel = np.abs(a - b)[:, :3].max(axis=0) / np.abs(a)[:, :3].max(axis=0)
        assert rel.max() < 0.10
    su, sy = io_scales(full)
    err = np.linalg.norm((hf - hr) * su / sy[:, None], 2, axis=(1, 2))
    assert err.max() < red.error_bound
    # the ControlPlant interface: the 9-DOF plant's names
    assert isinstance(plant, ReducedPlant3D)
    assert s.output_names[:3] == ("acc_front", "acc_centre", "acc_rear")
    assert s.input_names[-2:] == ("cmd_s1", "cmd_s2")


def test_hankel_singular_value_of_a_first_order_system():
    """One first-order mode ``b c / (s + a)`` has the Hankel singular value
    ``|b c| / (2 a)`` (in the scaled units); a second, slow, mode that no output sees is
    dropped, and a fast one goes into the feed-through by its static gain."""
    a, b, c = 2 * math.pi * 2.0, 3.0, 0.5
    A = np.diag([-a, -2 * math.pi * 0.01, -2 * math.pi * 1000.0])
    B = np.array([[b], [1.0], [1.0]])
    C = np.array([[c, 0.0, 2.0]])
    sys = LinearSystem(A, B, C, np.zeros((1, 1)), ("x", "s", "h"), ("u_s1",), ("acc_front",))
    reduced, rec = reduce_plant(sys, 1)
    su, sy = io_scales(sys)
    assert rec.slow_order == 1 and rec.residual_order == 1 and rec.order == 1
    assert rec.hankel_singular_values[0] == pytest.approx(abs(b * c) * su[0] / sy[0] / (2 * a),
                                                          rel=1e-10)
    assert rec.error_bound == pytest.approx(0.0, abs=1e-12)
    assert reduced.D[0, 0] == pytest.approx(2.0 / (2 * math.pi * 1000.0), rel=1e-10)


def test_a_slow_mode_that_matters_is_refused():
    """A slow mode seen at the output cannot be dropped: the reduction is refused."""
    A = np.diag([-2 * math.pi * 2.0, -2 * math.pi * 0.01])
    B = np.array([[1.0], [1.0]])
    C = np.array([[1.0, 1.0]])
    sys = LinearSystem(A, B, C, np.zeros((1, 1)), ("x", "s"), ("u_s1",), ("acc_front",))
    with pytest.raises(DesignError, match="slow part"):
        reduce_plant(sys, 1)


@pytest.mark.slow   # 1-4 min: reduced plant, H-infinity synthesis, 3-D stability evidence
def test_hinf_design_on_the_3d_model_is_stable_in_the_linearised_3d_loop(vehicle):
    """An active-secondary H-infinity design on the reduced 3-D plant is stable with the
    full linearised 3-D vehicle and on its own design model."""
    from railride.fmbs import SolverSettings
    from railride.validation import design_scheme_controller, stability_evidence

    sc = design_scheme_controller(vehicle, "active-secondary", "hinf", 1.0, design_model="3d")
    assert sc.record["design"]["plant_reduction"]["order"] == 48
    ev = stability_evidence(vehicle, modal_basis(vehicle), sc.matrices, "active-secondary",
                            SPEED, "3d", SolverSettings(step_s=1e-3))
    assert ev.stable and ev.three_d.stable and ev.design_model.stable


def test_design_model_3d_is_an_option_of_the_validation():
    """``design_model="3d"`` is accepted; its 9-DOF runs use the matched 9-DOF model."""
    from railride.errors import InputError
    from railride.validation import TrackSpec, ValidationConfig, ValidationSetup

    assert ValidationConfig(design_model="3d").design_carbody == "3d"
    track = TrackSpec("fra5", 1, (1.0, 150.0))
    assert ValidationSetup(track, design_model="3d", flexible=True).ninedof_carbody == "fe"
    assert ValidationSetup(track, design_model="3d", flexible=False).ninedof_carbody == "rigid"
    assert ValidationSetup(track, design_model="beam").ninedof_carbody == "beam"
    with pytest.raises(InputError, match="design model"):
        ValidationConfig(design_model="4d")
