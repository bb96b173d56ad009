"""The level of the H-infinity force weight, anchored to the seed's Table 2.

The seed gives the shape of its force weight W_act (pass band 0.1-10 Hz) but not its level
(its Eq. 19 is missing), and that level sets how far every H-infinity design goes. Its most
quantitative result fixes it: Table 2 lists the Wk RMS of both full-active schemes at
SF_Hinf = 1 and T_r = 10 ms on the 9-DOF model (active secondary 0.060 / 0.027 m/s^2,
active primary 0.178 / 0.133 m/s^2, front / centre), and its Section 5 the 9-DOF passive
vehicle's (0.30 / 0.33 m/s^2 at 120 km/h). Their ratios, the change a design makes, do not
depend on the track's absolute level, so the calibration matches them: it finds the
in-band level ``w0`` [1/N] that minimises

    sum over (scheme, position) of ln( (rms / rms_passive) / seed ratio )^2

for the two full-active schemes at SF 1 on the seed's beam model (a bounded scalar search
in ``ln w0``). One level results and serves all four schemes (the semi-active ones use the
full-active design with their clipping law, as in the seed) and both design models; it is
a property of the design rule, argued from the seed's own model, never from the 3-D runs.
The record lists each ratio beside the seed's and the peak force the level costs.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from ..comfort.ride import ride_metrics
from ..control import (ActuatorWeight, ClosedLoopCase, ControlPlant, HinfWeights, design_hinf,
                       iter_closed_loop, track_weights_from_inputs)
from ..errors import InputError
from ..ninedof.run import simulate_passive
from ..results import package_versions
from ..schemes import LEAD_IN_S, REPORT_POSITIONS as POSITIONS
from ..track import Irregularity, wheel_inputs
from ..vehicle import Vehicle

SEED_PASSIVE_9DOF = {"front": 0.30, "centre": 0.33}
"""Wk RMS of the seed's passive 9-DOF vehicle at 120 km/h [m/s^2] (its Section 5)."""
SEED_TABLE2 = {("active-secondary", "front"): 0.060, ("active-secondary", "centre"): 0.027,
               ("active-primary", "front"): 0.178, ("active-primary", "centre"): 0.133}
"""Wk RMS at SF_Hinf = 1, T_r = 10 ms (seed Table 2) [m/s^2]."""


@dataclass(frozen=True)
class LevelCalibration:
    """Result of :func:`calibrate_actuator_level`.

    Attributes
    ----------
    level_per_n : calibrated in-band level w0 [1/N]
    ratios : Wk RMS / passive per scheme and position at that level [-]
    seed_ratios : the seed's ratios [-]
    peak_force_n : largest device force per scheme at that level [N]
    objective : sum of squared log ratio errors at that level [-]
    evaluations : (w0, objective) of every design pair evaluated
    metadata : track, speed, duration, rate, bounds, versions, wall time
    """

    level_per_n: float
    ratios: dict[str, dict[str, float]]
    seed_ratios: dict[str, dict[str, float]]
    peak_force_n: dict[str, float]
    objective: float
    evaluations: tuple[tuple[float, float], ...]
    metadata: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["evaluations"] = [list(e) for e in self.evaluations]
        return d


def _seed_ratios() -> dict[str, dict[str, float]]:
    out: dict[str, dict[str, float]] = {}
    for (scheme, pos), value in SEED_TABLE2.items():
        out.setdefault(scheme, {})[pos] = value / SEED_PASSIVE_9DOF[pos]
    return out


def calibrate_actuator_level(vehicle: Vehicle, irregularity: Irregularity,
                             speed_ms: float = 120 / 3.6, duration_s: float = 100.0,
                             lead_in_s: float = LEAD_IN_S, fs_hz: float = 1000.0,
                             bounds_per_n: tuple[float, float] = (3e-6, 1.5e-4),
                             rtol: float = 0.02) -> LevelCalibration:
    """Find the force-weight level that reproduces the seed's Table 2 ratios.

    Parameters
    ----------
    vehicle
        Vehicle (its beam 9-DOF model is the design and evaluation model, as the seed's).
    irregularity
        Track (the study's).
    speed_ms, duration_s, lead_in_s, fs_hz
        Speed [m/s], analysed duration and lead-in [s], controller rate [Hz].
    bounds_per_n
        Search interval of w0 [1/N].
    rtol
        Relative accuracy of w0 [-].
    """
    lo, hi = bounds_per_n
    if not (0 < lo < hi and math.isfinite(hi)):
        raise InputError(f"level bounds {bounds_per_n!r}: expected 0 < low < high [1/N]")
    t0 = time.perf_counter()
    t = np.arange(int(round((lead_in_s + duration_s) * fs_hz)) + 1) / fs_hz
    wi = wheel_inputs(irregularity, speed_ms, t, vehicle.axle_x)
    track_w = track_weights_from_inputs(wi.displacement, wi.velocity, fs_hz, speed_ms)
    passive = ride_metrics(simulate_passive(vehicle, wi.displacement, wi.velocity, fs_hz,
                                            lead_in_s)).rms_wk
    seed = _seed_ratios()
    plants = {s: ControlPlant.from_vehicle(vehicle, s) for s in seed}
    cache: dict[float, tuple[float, dict, dict]] = {}

    def evaluate(log_w0: float) -> float:
        w0 = float(math.exp(log_w0))
        if w0 in cache:
            return cache[w0][0]
        weights = HinfWeights(track_w, ActuatorWeight(level=w0))
        ratios, peaks, err = {}, {}, 0.0
        for scheme, plant in plants.items():
            ctrl = design_hinf(plant, 1.0, fs_hz, weights)
            res = next(iter_closed_loop([ClosedLoopCase(plant, ctrl)], wi.displacement,
                                        wi.velocity, fs_hz, lead_in_s,
                                        outputs=["acc_front", "acc_centre", "acc_rear",
                                                 *plant.force_names]))
            wk = ride_metrics(res).rms_wk
            ratios[scheme] = {p: wk[p] / passive[p] for p in POSITIONS}
            keep = res.time_s >= lead_in_s - 1e-12
            peaks[scheme] = float(max(np.max(np.abs(res[f][keep])) for f in plant.force_names))
            err += sum(math.log(ratios[scheme][p] / seed[scheme][p]) ** 2 for p in POSITIONS)
        cache[w0] = (err, ratios, peaks)
        return err

    opt = minimize_scalar(evaluate, bounds=(math.log(lo), math.log(hi)), method="bounded",
                          options={"xatol": rtol})
    w0 = float(math.exp(opt.x))
    evaluate(opt.x)                           # cached: the optimum is normally evaluated
    err, ratios, peaks = cache[w0]
    evaluations = tuple(sorted((w, e[0]) for w, e in cache.items()))
    meta = {"speed_ms": speed_ms, "duration_s": duration_s, "lead_in_s": lead_in_s,
            "fs_hz": fs_hz, "bounds_per_n": list(bounds_per_n), "rtol": rtol,
            "passive_rms_wk": {p: passive[p] for p in POSITIONS},
            "track": irregularity.source, "vehicle": vehicle.name,
            "actuator_weight_shape": {k: v for k, v in asdict(ActuatorWeight()).items()
                                      if k != "level"},
            "wall_time_s": time.perf_counter() - t0, "versions": package_versions()}
    return LevelCalibration(w0, ratios, seed, peaks, float(err), evaluations, meta)
