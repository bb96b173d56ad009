"""Open-loop (passive) time runs of the 9-DOF model on a track."""

from __future__ import annotations

import time as _time

import numpy as np

from ..results import SimulationResult, package_versions
from ..vehicle import Vehicle
from .model import ACCELERATION_OUTPUTS, OUTPUTS, STROKE_OUTPUTS, NineDofModel
from .parameters import DEFAULT_FMAX_HZ, parameters_from_vehicle

UNITS = {name: "m/s^2" for name in ACCELERATION_OUTPUTS}
UNITS.update({name: "m" for name in STROKE_OUTPUTS})
UNITS.update({name: "m/s" for name in OUTPUTS if name.startswith("vrel")})


def simulate_passive(vehicle: Vehicle, wheel_displacement: np.ndarray,
                     wheel_velocity: np.ndarray, fs_hz: float, lead_in_s: float = 0.0,
                     metadata: dict | None = None, carbody: str = "beam",
                     fmax_hz: float = DEFAULT_FMAX_HZ) -> SimulationResult:
    """Simulate the passive 9-DOF model under given wheelset inputs.

    Parameters
    ----------
    vehicle
        Vehicle description.
    wheel_displacement, wheel_velocity
        Vertical track input at wheelsets 1-4 (front first), shape (4, n) [m, m/s],
        sampled at ``fs_hz``.
    fs_hz
        Sample rate [Hz].
    lead_in_s
        Initial part excluded from the analysis [s] (the model starts at rest; its slowest
        mode decays within a few seconds). Recorded as ``metadata["analysis_start_s"]``;
        the signals keep it so that filters can settle on it.
    metadata
        Extra metadata to record (track, seed, speed).
    carbody, fmax_hz
        Car-body model, ``"beam"`` (seed) or ``"fe"`` (FE-matched, modes up to ``fmax_hz``
        [Hz]); see :func:`railride.ninedof.parameters_from_vehicle`.

    Returns
    -------
    SimulationResult
        All :data:`railride.ninedof.model.OUTPUTS` signals.
    """
    from .simulate import simulate_linear

    params = parameters_from_vehicle(vehicle, "passive", carbody, fmax_hz)
    sys = NineDofModel.from_parameters(params).state_space()
    u = np.vstack([wheel_displacement, wheel_velocity])
    dt = 1.0 / fs_hz
    t0 = _time.perf_counter()
    y = simulate_linear(sys, u, dt)
    wall = _time.perf_counter() - t0
    t = np.arange(u.shape[1]) * dt
    meta = {
        "model": "ninedof",
        "scheme": "passive",
        "parameters": params.to_dict(),
        "vehicle": vehicle.name,
        "vehicle_source": vehicle.source,
        "solver": {"method": "exact discretisation, first-order hold, modal recursion",
                   "fs_hz": fs_hz, "lead_in_s": lead_in_s},
        "analysis_start_s": lead_in_s,
        "wall_time_s": wall,
        "versions": package_versions(),
        **(metadata or {}),
    }
    return SimulationResult(t, {name: y[i] for i, name in enumerate(sys.output_names)}, UNITS, meta)
