"""The compiled loop of the linearised run with a controller in it (railride.fmbs.
linear_kernels.controller_chunk) against the same controller stepped from Python.

A :class:`railride.control.Controller` is compiled into the loop (its matrices, its
semi-active law and the valve's lag); any other object with the controller interface is
called through ``step`` at its samples. A subclass that changes nothing takes the Python
path, so the two runs must agree to round-off: a semi-active valve (LQG, whose observer
sees the clipped command), the seed's force-lag semi-active device, and a full-active
controller sampled every second step (not fused into the plant).
"""

from __future__ import annotations

import numpy as np
import pytest

from railride.control import ControlPlant, Controller, design_lqg
from railride.control.actuators import SemiActiveLaw
from railride.fmbs import ActuatorInput, SolverSettings, simulate_track

STEP = 1e-3


class _SteppedInPython(Controller):
    """The same controller, called through ``step`` by the run (not compiled)."""


def _run(vehicle, track, speed, controller, stage):
    settings = SolverSettings(step_s=STEP, vehicle_formulation="linearised")
    return simulate_track(vehicle, track, speed, duration_s=1.0, lead_in_s=0.5, flexible=False,
                          actuators=ActuatorInput(controller, stage), settings=settings)


@pytest.mark.parametrize("case", ["valve", "force-lag", "active-every-2"])
def test_compiled_controller_loop_equals_the_controller_stepped_in_python(vehicle, track, speed,
                                                                          case):
    scheme = "active-secondary" if case.startswith("active") else "semi-active-secondary"
    plant = ControlPlant.from_vehicle(vehicle, scheme)
    fs = 500.0 if case == "active-every-2" else 1.0 / STEP
    ctrl = design_lqg(plant, 1.0, fs)
    if case == "force-lag":
        law = ctrl.semi_active
        ctrl = ctrl.with_semi_active(SemiActiveLaw(law.d_min, law.d_max, lag="force"))
    runs = {kind: _run(vehicle, track, speed, kind(ctrl), "secondary")
            for kind in (Controller, _SteppedInPython)}
    fast, ref = runs[Controller], runs[_SteppedInPython]
    names = [k for k in ref.signals if k.startswith(("acc_", "force_", "cmd_", "damping_"))]
    assert any(k.startswith("force_") for k in names)
    for name in names:
        a, b = fast[name], ref[name]
        assert np.abs(b).max() > 0.0, name
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9 * np.abs(b).max(), err_msg=name)
    if case == "valve":
        f, v = fast["force_s1"], fast["vrel_s1"]
        assert np.all(f * v >= 0.0) and np.max(np.abs(f)) > 100.0      # never pushes


def test_a_run_after_the_warm_up_compiles_nothing(vehicle, track, speed):
    # the loops are loaded before a run's clock starts: the run's timing is its stepping
    from railride.fmbs import linear_kernels as lk

    lk.warm_up()
    kernels = (lk.modal_chunk, lk.dense_chunk, lk.controller_chunk)
    before = [len(k.signatures) for k in kernels]
    plant = ControlPlant.from_vehicle(vehicle, "semi-active-secondary")
    ctrl = design_lqg(plant, 1.0, 1.0 / STEP)
    _run(vehicle, track, speed, Controller(ctrl), "secondary")                      # valve
    _run(vehicle, track, speed, Controller(ctrl.with_semi_active(None)), "secondary")  # fused
    settings = SolverSettings(step_s=STEP, vehicle_formulation="linearised")
    simulate_track(vehicle, track, speed, duration_s=0.5, lead_in_s=0.2, flexible=False,
                   settings=settings)                                                  # passive
    assert [len(k.signatures) for k in kernels] == before


def test_a_controller_for_other_devices_is_a_clear_error(vehicle, track, speed):
    from railride.errors import InputError

    ctrl = design_lqg(ControlPlant.from_vehicle(vehicle, "semi-active-secondary"), 1.0,
                      1.0 / STEP)
    law = ctrl.semi_active
    forced = ctrl.with_semi_active(SemiActiveLaw(law.d_min, law.d_max, lag="force"))
    with pytest.raises(InputError, match="controller commands 2 devices .*the stage has 4"):
        _run(vehicle, track, speed, Controller(forced), "primary")
