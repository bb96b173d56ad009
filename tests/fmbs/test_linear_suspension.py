"""The suspension as one linear element against its Exudyn connectors (the reference).

The linear element (railride.fmbs.linear_suspension) keeps the suspension's preload,
tangent stiffness and damping at the static state and drops what is second order in the
bodies' small rotations. Checks: at the static state it gives the connectors' forces and
tangent exactly (first-order exact by construction); its damping dissipates; on a passive
and on a controlled run (semi-active valve dampers, which stay connectors) the Wk RMS at
front / centre / rear stays within 0.5 % of the connectors' - the bound the constant-mass
car body was accepted with.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmbs_helpers import short_run_wk

from railride.comfort.ride import ride_metrics
from railride.control import ControlPlant, Controller, design_lqg
from railride.errors import InputError
from railride.fmbs import ActuatorInput, FmbsVehicle, RailInputs, SolverSettings
from railride.fmbs.linear_suspension import system_tangent

pytest.importorskip("railride.carbody_fe.basis")

STEP = 2e-3


def test_linear_element_reproduces_forces_and_tangent_at_the_static_state(vehicle, basis,
                                                                          speed):
    fm = FmbsVehicle(vehicle, speed, flexible=basis, settings=SolverSettings(step_s=STEP))
    fm.static_equilibrium()
    f0, k0, d0 = system_tangent(fm.mbs)
    lin = fm.linearise_suspension()
    f1, k1, d1 = system_tangent(fm.mbs)
    rods = [n for n in fm.model.elements if n.startswith(("tr", "tl"))]
    assert sorted(lin.kept_names) == sorted(rods) and len(rods) == 10
    mounts = list(fm.carbody.linear_connectors)
    assert len(mounts) == 6 and set(mounts) <= set(lin.element_names)
    assert len(lin.element_names) == len(fm.model.elements) - 10 + 6
    # static equilibrium kept: residual as small as the connectors' (N against ~1e5 N loads)
    assert np.abs(f1).max() < 1e-3 * lin.preload_norm_n
    # the whole system's tangent is the connectors' one
    assert np.abs(k1 - k0).max() < 1e-6 * np.abs(k0).max()
    assert np.abs(d1 - d0).max() < 1e-6 * np.abs(d0).max()
    # its damping dissipates (symmetric part positive semidefinite) and holds the dampers
    d_s = lin.damping_matrix
    eig = np.linalg.eigvalsh(0.5 * (d_s + d_s.T))
    assert eig.min() > -1e-6 * eig.max()
    assert eig.max() > 1e4     # N s/m
    # stiffness: symmetric up to the preloads' small rotation-coordinate terms
    k_s = lin.stiffness_matrix
    assert np.abs(k_s - k_s.T).max() < 1e-3 * np.abs(k_s).max()


def _wk(vehicle, basis, track, speed, suspension, actuators=None):
    wk, r = short_run_wk(vehicle, basis, track, speed,
                         SolverSettings(step_s=STEP, suspension_formulation=suspension), actuators)
    assert r.metadata["solver"]["suspension_formulation"] == suspension
    return wk, r


def test_passive_wk_rms_equals_the_connectors(vehicle, basis, track, speed):
    ref, _ = _wk(vehicle, basis, track, speed, "connectors")
    new, r = _wk(vehicle, basis, track, speed, "linear")
    assert r.metadata["linear_suspension"]["replaced_connectors"] > 30
    for p in ("front", "centre", "rear"):
        assert new[p] == pytest.approx(ref[p], rel=5e-3), p


def test_semi_active_valve_dampers_stay_connectors(vehicle, basis, track, speed):
    plant = ControlPlant.from_vehicle(vehicle, "semi-active-secondary")
    ctrl = design_lqg(plant, 1.0, 1.0 / STEP)
    out = {}
    for suspension in ("connectors", "linear"):
        act = ActuatorInput(Controller(ctrl), "secondary")
        out[suspension], r = _wk(vehicle, basis, track, speed, suspension, act)
        f, v = r["force_s1"], r["vrel_s1"]
        assert np.max(np.abs(f)) > 100.0                  # the valves do act
        assert np.all(f * v >= -1e-9)                     # and never push
    kept = r.metadata["linear_suspension"]["kept_connectors"]
    assert {"sd1L", "sd1R", "sd2L", "sd2R"} <= set(kept)
    for p in ("front", "centre", "rear"):
        assert out["linear"][p] == pytest.approx(out["connectors"][p], rel=5e-3), p


def test_unknown_suspension_formulation_is_refused():
    with pytest.raises(InputError, match="suspension formulation"):
        SolverSettings(suspension_formulation="modal")


@pytest.mark.slow
def test_rods_kept_as_connectors_is_what_keeps_the_bound(vehicle, basis, track, speed):
    # the traction rods and links are the geometrically nonlinear part of the suspension
    # (length change s^2 / 2L on a stroke s): linearised too, the run moves further from
    # the connectors' than with them kept, and beyond the 0.5 % bound
    from railride.fmbs.run import RAMP_FRACTION
    from railride.track import wheel_inputs

    lead, duration = 1.0, 2.0
    t = np.arange(int(round((lead + duration) / STEP)) + 1) * STEP
    wi = wheel_inputs(track, speed, t, vehicle.axle_x)
    ref, _ = _wk(vehicle, basis, track, speed, "connectors")
    dev = {}
    for keep_rods in (True, False):
        fm = FmbsVehicle(vehicle, speed, flexible=basis, settings=SolverSettings(
            step_s=STEP, suspension_formulation="linear"))
        rails = RailInputs.from_wheel_inputs(wi, fm.model, STEP).with_ramp(RAMP_FRACTION * lead)
        fm.static_equilibrium(rails)
        fm.linearise_suspension(keep_rods=keep_rods)
        w = ride_metrics(fm.run(rails, lead)).rms_wk
        dev[keep_rods] = max(abs(w[p] / ref[p] - 1.0) for p in ("front", "centre", "rear"))
    assert dev[True] < 5e-3 < dev[False]
