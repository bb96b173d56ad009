"""Runs of the 3-D vehicle over wheel inputs or a track (the entry points of :mod:`railride.fmbs`).

Typical use::

    from railride.fmbs import simulate_track
    result = simulate_track(load_vehicle(), irregularity, speed_ms=120 / 3.6, duration_s=20)
    ride_metrics(result).rms_wk

Each builds one :class:`~railride.fmbs.simulate.FmbsVehicle`, fades the track in over the
first part of the lead-in and runs it; the result's metadata describe the model and the run
(:class:`~railride.fmbs.diagnostics.RunDiagnostics`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..results import SimulationResult
from ..schemes import LEAD_IN_S
from ..track import Irregularity, WheelInputs, wheel_inputs
from ..vehicle import Vehicle
from .control_hook import ActuatorInput
from .inputs import RailInputs
from .settings import SolverSettings
from .simulate import FmbsVehicle

__all__ = ["RAMP_FRACTION", "simulate_inputs", "simulate_track", "only_channels"]

RAMP_FRACTION = 0.4
"""The track input is faded in over this fraction of the lead-in (2 s of the default 5 s);
the slowest body modes (~1 Hz, 10-20 % damped) then settle within the rest of it."""


def simulate_inputs(vehicle: Vehicle, inputs: WheelInputs, lead_in_s: float = LEAD_IN_S,
                    flexible: Any = False, actuators: ActuatorInput | None = None,
                    settings: SolverSettings = SolverSettings(), progress: bool = False,
                    metadata: dict | None = None, ramp_s: float | None = None,
                    floor_sensors: Any = ()) -> SimulationResult:
    """Run the 3-D vehicle over given wheel inputs (sampled at the solver step).

    The inputs are faded in over ``ramp_s`` (default: ``RAMP_FRACTION`` of the lead-in) so
    that the vehicle, settled on a perfect track, starts without an impact.
    """
    fm = FmbsVehicle(vehicle, inputs.speed_ms, flexible, actuators, settings,
                     floor_sensors=floor_sensors)
    ramp = RAMP_FRACTION * lead_in_s if ramp_s is None else float(ramp_s)
    if ramp > lead_in_s + 1e-12:
        raise InputError(f"input ramp {ramp:g} s is longer than the lead-in {lead_in_s:g} s")
    rails = RailInputs.from_wheel_inputs(inputs, fm.model, settings.step_s).with_ramp(ramp)
    meta = {"input_ramp_s": ramp, **(metadata or {})}
    return fm.run(rails, lead_in_s, progress, meta)


def simulate_track(vehicle: Vehicle, track: Irregularity, speed_ms: float, duration_s: float,
                   lead_in_s: float = LEAD_IN_S, channels: tuple[str, ...] | None = None,
                   flexible: Any = False, actuators: ActuatorInput | None = None,
                   settings: SolverSettings = SolverSettings(), progress: bool = False,
                   metadata: dict | None = None, floor_sensors: Any = ()) -> SimulationResult:
    """Run the 3-D vehicle over a track at constant speed.

    Parameters
    ----------
    track : Irregularity
    speed_ms : forward speed [m/s]
    duration_s : analysed duration [s]; ``lead_in_s`` more is simulated before it
    channels : irregularity channels to apply (default all four: vertical, alignment,
        cross_level, gauge); e.g. ``("vertical",)`` for a vertical-only run as in the 9-DOF model
    actuators : ActuatorInput, optional
        A controller (any object with ``step`` and ``dt_s``, :mod:`railride.fmbs.control_hook`)
        and the stage it drives.
    floor_sensors : sequence of (x, y)
        Extra floor acceleration sensors [m] (:class:`FmbsVehicle`).
    """
    h = settings.step_s
    n = int(round((lead_in_s + duration_s) / h))
    if n < 1:
        raise InputError(f"duration {duration_s!r} s; expected a positive duration")
    t = np.arange(n + 1) * h
    wi = wheel_inputs(track, speed_ms, t, vehicle.axle_x)
    if channels is not None:
        wi = only_channels(wi, channels)
    meta = {"track_source": track.source, "channels": list(channels or
                                                           ("vertical", "alignment",
                                                            "cross_level", "gauge")),
            **(metadata or {})}
    return simulate_inputs(vehicle, wi, lead_in_s, flexible, actuators, settings, progress, meta,
                           floor_sensors=floor_sensors)


def only_channels(wi: WheelInputs, channels: tuple[str, ...]) -> WheelInputs:
    """The same wheel inputs with every channel not in ``channels`` set to zero."""
    from dataclasses import replace

    known = {"vertical": ("displacement", "velocity"), "alignment": ("alignment",
             "alignment_velocity"), "cross_level": ("cross_level", "cross_level_velocity"),
             "gauge": ("gauge", "gauge_velocity")}
    bad = [c for c in channels if c not in known]
    if bad:
        raise InputError(f"unknown track channel {bad[0]!r}; expected {', '.join(known)}")
    zero = {f: np.zeros_like(getattr(wi, f)) for c, fs in known.items() if c not in channels
            for f in fs}
    return replace(wi, **zero)
