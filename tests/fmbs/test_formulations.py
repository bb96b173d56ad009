"""The constant-mass car-body formulation against Exudyn's ObjectFFRFreducedOrder (reference).

The constant-mass body drops what is second order in the car body's small rotations (frame
rotations of a few mrad in the track-following frame): the state dependence of the FFRF mass
matrix and the quadratic velocity terms (railride.carbody_fe.ffrf). The acceptance bounds are
those the formulation was introduced with: Wk RMS at front / centre / rear within 0.5 % of
the reference on a passive and on a controlled run, eigenfrequencies of the linearised
vehicle within 0.5 %.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmbs_helpers import short_run_wk

from railride.control import ControlPlant, Controller, design_lqg
from railride.errors import InputError
from railride.fmbs import ActuatorInput, FmbsVehicle, SolverSettings
from railride.fmbs.eigen import eigenmodes_3d

pytest.importorskip("railride.carbody_fe.basis")

FORMULATIONS = ("ffrf", "constant-mass")
STEP = 2e-3


def _wk(vehicle, basis, track, speed, formulation, actuators=None):
    wk, r = short_run_wk(vehicle, basis, track, speed,
                         SolverSettings(step_s=STEP, carbody_formulation=formulation), actuators)
    assert r.metadata["carbody"]["formulation"] == formulation
    return wk, r


def test_passive_wk_rms_equals_the_ffrf_reference(vehicle, basis, track, speed):
    ref, r_ref = _wk(vehicle, basis, track, speed, "ffrf")
    new, r = _wk(vehicle, basis, track, speed, "constant-mass")
    for p in ("front", "centre", "rear"):
        assert new[p] == pytest.approx(ref[p], rel=5e-3), p
    # the constant mass matrix keeps the modified Newton's Jacobian right: about one
    # iteration per step against ~1.3-1.5 of the reference
    its = [x.metadata["solver_statistics"]["newton_iterations_per_step"] for x in (r, r_ref)]
    assert its[0] < 1.1 < its[1]


def test_controlled_wk_rms_equals_the_ffrf_reference(vehicle, basis, track, speed):
    plant = ControlPlant.from_vehicle(vehicle, "active-secondary")
    ctrl = design_lqg(plant, 1.0, 1.0 / STEP)
    out = {}
    for formulation in FORMULATIONS:
        act = ActuatorInput(Controller(ctrl), "secondary")
        out[formulation], r = _wk(vehicle, basis, track, speed, formulation, act)
        assert np.max(np.abs(r["force_s1"])) > 100.0        # the controller does act
    for p in ("front", "centre", "rear"):
        assert out["constant-mass"][p] == pytest.approx(out["ffrf"][p], rel=5e-3), p


def test_linearised_vehicle_frequencies_equal_the_ffrf_reference(vehicle, basis, speed):
    freqs = {}
    for formulation in FORMULATIONS:
        fm = FmbsVehicle(vehicle, speed, flexible=basis,
                         settings=SolverSettings(carbody_formulation=formulation))
        freqs[formulation] = np.array([m.f_hz for m in eigenmodes_3d(fm, f_max_hz=25.0)])
    ref, new = freqs["ffrf"], freqs["constant-mass"]
    assert ref.size > 20 and new.size == ref.size
    np.testing.assert_allclose(new, ref, rtol=5e-3)


def test_unknown_formulation_is_refused():
    with pytest.raises(InputError, match="formulation"):
        SolverSettings(carbody_formulation="modal")
