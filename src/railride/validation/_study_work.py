"""Work units of the 9-DOF study: designs, batched simulations, metrics of one case.

Kept apart from :mod:`railride.validation.ninedof_study` (orchestration, files) so that the
functions a process pool runs are small, top-level and picklable. A worker gets the
wheelset inputs once (pool initializer) and builds its plants from the vehicle dict.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..comfort.ride import acceleration_psds, ride_metrics
from ..control import (ClosedLoopCase, ControlPlant, ControllerMatrices, HinfSettings,
                       HinfWeights, LqgSettings, design_hinf, design_lqg, iter_closed_loop)
from ..control.actuators import SemiActiveLaw, non_dissipative_fraction
from ..control.hinf import generalised_plant
from ..results import SimulationResult
from ..schemes import REPORT_POSITIONS as POSITIONS
from ..vehicle import Vehicle, vehicle_from_dict

BAND_HZ = (8.5, 9.5)
PSD_WINDOW_S = 5.0          # seed Section 2.3.1: Hann, 5 s windows, 50 % overlap
PSD_MAX_HZ = 30.0


@dataclass(frozen=True)
class DesignJob:
    """Designs of one chain: one stage and controller, several (SF, T_r) in order."""

    stage: str
    controller: str                       # "lqg" or "hinf"
    points: tuple[tuple[float, float], ...]   # (sf, tr_s)
    fs_hz: float
    lqg: LqgSettings
    hinf: HinfSettings
    weights: HinfWeights


_STATE: dict[str, Any] = {}


def init_worker(vehicle_dict: dict, w: np.ndarray | None, carbody: str = "beam") -> None:
    """Pool initializer: the vehicle, the wheelset inputs (8, n) and the simplified model's
    car body (``beam`` or ``fe``) for this process."""
    from ..control._threads import set_blas_threads

    set_blas_threads(1)
    _STATE["vehicle"] = vehicle_from_dict(vehicle_dict, "<study>")
    _STATE["w"] = w
    _STATE["carbody"] = carbody


def _vehicle() -> Vehicle:
    return _STATE["vehicle"]


def active_scheme(stage: str) -> str:
    return f"active-{stage}"


def run_design_job(job: DesignJob) -> list[tuple[tuple[float, float], ControllerMatrices]]:
    """Design every point of a chain (gamma guesses chained along SF); full-active plant.

    The semi-active scheme of the same stage has the same plant (residual damping) and uses
    the same controller with its clipping law attached.
    """
    v = _vehicle()
    out = []
    guess, prev_sf = 0.1, None          # near the optimum of the default weights at SF 0.3
    bases: dict[float, Any] = {}
    for sf, tr in job.points:
        plant = ControlPlant.from_vehicle(v, active_scheme(job.stage), tr,
                                          carbody=_STATE.get("carbody", "beam"))
        t0 = time.perf_counter()
        if job.controller == "lqg":
            c = design_lqg(plant, sf, job.fs_hz, job.lqg)
        else:
            if tr not in bases:
                bases[tr] = generalised_plant(plant, 1.0, job.weights)
            if prev_sf is not None:
                guess *= (sf / prev_sf) ** 0.4
            c = design_hinf(plant, sf, job.fs_hz, job.weights, job.hinf, guess, bases[tr])
            guess, prev_sf = c.info["gamma_opt"], sf
        c = replace(c, info={**c.info, "design_time_s": time.perf_counter() - t0})
        out.append(((sf, tr), c))
    return out


def metrics(result: SimulationResult, devices: tuple[str, ...]) -> dict[str, Any]:
    """Wk RMS, 8.5-9.5 Hz band RMS, RMS and PSD at front/centre; peak device force.

    As :func:`railride.comfort.ride.ride_metrics`: filters run over the whole record, the
    lead-in (``metadata["analysis_start_s"]``) is dropped afterwards.
    """
    keep = result.time_s >= float(result.metadata.get("analysis_start_s", 0.0)) - 1e-12
    ride = ride_metrics(result, band_hz=BAND_HZ)
    f, psd = acceleration_psds(result, window_s=PSD_WINDOW_S)
    sel = f <= PSD_MAX_HZ
    out: dict[str, Any] = {"rms_wk": {p: ride.rms_wk[p] for p in POSITIONS},
                           "rms_band": {p: ride.rms_band[p] for p in POSITIONS},
                           "rms": {p: ride.rms[p] for p in POSITIONS}}
    out["psd"] = {"f_hz": f[sel].tolist(), **{p: psd[p][sel].tolist() for p in POSITIONS}}
    if devices:
        forces = np.vstack([result[f"force_{d}"][keep] for d in devices])
        out["peak_force_n"] = float(np.abs(forces).max())
        out["rms_force_n"] = float(np.sqrt(np.mean(forces ** 2, axis=1)).max())
        powers = [result[f"force_{d}"][keep] * result[f"vrel_{d}"][keep] for d in devices]
        out["mean_power_w"] = float(np.mean([p.mean() for p in powers]))
        out["non_dissipative_fraction"] = non_dissipative_fraction(
            forces, np.vstack([result[f"vrel_{d}"][keep] for d in devices]))
    return out


def run_sim_group(cases: list[dict[str, Any]],
                  controllers: list[ControllerMatrices]) -> list[dict[str, Any]]:
    """Simulate cases (one batch) and return their metric records, in order.

    Each case dict has ``scheme``, ``controller``, ``sf``, ``tr_s``, ``fs_hz``,
    ``lead_in_s``; ``controllers`` holds the matching designs (semi-active law attached).
    """
    v, w = _vehicle(), _STATE["w"]
    runs = []
    plants: dict[tuple, ControlPlant] = {}
    for case, ctrl in zip(cases, controllers):
        key = (case["scheme"], case["tr_s"])
        if key not in plants:
            plants[key] = ControlPlant.from_vehicle(v, case["scheme"], case["tr_s"],
                                                    carbody=_STATE.get("carbody", "beam"))
        plant = plants[key]
        law = (SemiActiveLaw.from_mechatronic(v.mechatronic, case.get("semi_active_lag",
                                                                      "coefficient"))
               if plant.semi_active is not None else None)
        runs.append(ClosedLoopCase(plant, ctrl.with_semi_active(law)))
    out = []
    fs, lead = cases[0]["fs_hz"], cases[0]["lead_in_s"]
    names = ["acc_front", "acc_centre", "acc_rear"]
    for d in ("s1", "s2", "p1", "p2", "p3", "p4"):
        names += [f"force_{d}", f"vrel_{d}"]
    for case, run, res in zip(cases, runs, iter_closed_loop(runs, w[:4], w[4:], fs, lead,
                                                            outputs=names, strict=False)):
        rec = metrics(res, run.plant.devices)
        info = run.controller.info
        rec["design"] = {k: info[k] for k in (
            "gamma_opt", "gamma", "peak", "order", "full_order", "controller_stable",
            "spectral_radius", "riccati_residual_lqr", "riccati_residual_kf", "design_time_s",
            "sb10ad_calls") if k in info}
        rec["wall_time_s"] = float(res.metadata["wall_time_s"])
        out.append(rec)
    return out


def passive_record(w: np.ndarray, fs_hz: float, lead_in_s: float) -> dict[str, Any]:
    """Metrics of the passive car on the same inputs."""
    from ..ninedof.run import simulate_passive

    res = simulate_passive(_vehicle(), w[:4], w[4:], fs_hz, lead_in_s,
                           carbody=_STATE.get("carbody", "beam"))
    return metrics(res, ())


def sf_levels(lo: float, hi: float, n: int = 10) -> list[float]:
    """n geometric levels from lo to hi (seed: ratio (hi/lo)^(1/(n-1)))."""
    return [float(lo * (hi / lo) ** (k / (n - 1))) for k in range(n)]


def tr_list_s(tr_ms: tuple[float, ...]) -> list[float]:
    return [float(t) / 1000.0 for t in tr_ms]


def round_key(x: float) -> float:
    """Stable float for dict keys / hashes (12 significant digits)."""
    return float(f"{x:.12g}") if math.isfinite(x) else x


def with_info(c: ControllerMatrices, **extra: Any) -> ControllerMatrices:
    return replace(c, info={**c.info, **extra})
