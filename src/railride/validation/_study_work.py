"""The 9-DOF study's configuration of the studies engine: settings, runner, metrics.

:class:`StudyRunner` is the study's :class:`railride.validation.engine.Runner`: designs in
chains along SF (one chain per stage and controller, so each gamma bisection starts next to
its neighbour's optimum), the semi-active cases of a stage simulated in one batched
nonlinear loop, the full-active ones one by one (linear, modal). It holds the vehicle and
the wheelset inputs, which the engine sends once to every worker process.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace
from typing import Any, Hashable, Sequence

import numpy as np

from ..comfort.ride import acceleration_psds, ride_metrics
from ..control import (ClosedLoopCase, ControlPlant, ControllerMatrices, HinfSettings,
                       HinfWeights, LqgSettings, design_hinf, design_lqg, iter_closed_loop)
from ..control.actuators import SemiActiveLaw, non_dissipative_fraction
from ..control.hinf import generalised_plant
from ..control.semi_active_design import (about_nominal_damper, nominal_damping,
                                          nominal_design_vehicle)
from ..results import SimulationResult
from ..schemes import REPORT_POSITIONS as POSITIONS
from ..vehicle import Vehicle
from .engine import Case, DesignKey, Runner

BAND_HZ = (8.5, 9.5)
PSD_WINDOW_S = 5.0          # seed Section 2.3.1: Hann, 5 s windows, 50 % overlap
PSD_MAX_HZ = 30.0


@dataclass(frozen=True)
class StudyDesign:
    """Design settings of the study's controllers (the ``setup`` of its design keys).

    Attributes
    ----------
    lqg : LQG noise intensities
    hinf : H-infinity synthesis settings
    weights : H-infinity weights (track weights fitted to the study's track)
    carbody : car body of the design model (``"beam"`` or ``"fe"``)
    semi_active_design : the semi-active schemes' design rule
        (:mod:`railride.control.semi_active_design`)
    """

    lqg: LqgSettings
    hinf: HinfSettings
    weights: HinfWeights
    carbody: str
    semi_active_design: str = "clipped-active"

    def to_dict(self) -> dict[str, Any]:
        return {"lqg": asdict(self.lqg), "hinf": asdict(self.hinf),
                "weights": self.weights.to_dict(), "carbody": self.carbody,
                "semi_active_design": self.semi_active_design}


@dataclass(frozen=True)
class StudySetup:
    """What every case of the study shares (the ``setup`` of its cases).

    Attributes
    ----------
    track : fingerprint of the track profile
    speed_kmh : running speed [km/h]
    duration_s, lead_in_s : analysed record and the lead-in before it [s]
    fs_hz : simulation and controller rate [Hz]
    semi_active_lag : ``"coefficient"`` or ``"force"``
    design : the controllers' design settings
    """

    track: str
    speed_kmh: float
    duration_s: float
    lead_in_s: float
    fs_hz: float
    semi_active_lag: str
    design: StudyDesign

    def to_dict(self) -> dict[str, Any]:
        return {"track": self.track, "speed_kmh": self.speed_kmh,
                "duration_s": self.duration_s, "lead_in_s": self.lead_in_s,
                "fs_hz": self.fs_hz, "semi_active_lag": self.semi_active_lag,
                "design": self.design.to_dict()}


def active_scheme(stage: str) -> str:
    return f"active-{stage}"


class StudyRunner(Runner):
    """Designs and simulations of the study's cases on one set of wheelset inputs.

    Parameters
    ----------
    vehicle
        The vehicle.
    w
        Wheelset displacements and velocities, shape (8, n) [m, m/s], at the setup's rate.
    """

    blas_threads = 1      # 20-120 state matrices: threaded BLAS only adds overhead

    def __init__(self, vehicle: Vehicle, w: np.ndarray) -> None:
        self.vehicle, self.w = vehicle, w

    def chain(self, key: DesignKey) -> Hashable:
        return (key.stage, key.controller, key.device)

    def chain_order(self, key: DesignKey) -> Any:
        return (key.tr_s, key.sf)

    def chain_rank(self, chain: Hashable) -> Any:
        stage, controller, _ = chain     # H-infinity and the primary stage take longest
        return (controller != "hinf", stage != "primary")

    def design(self, keys: Sequence[DesignKey]) -> list[ControllerMatrices]:
        """Design every key of a chain (gamma guesses chained along SF); full-active plant.

        Under the ``"clipped-active"`` rule the semi-active scheme of the same stage has the
        same plant (residual damping) and uses the same controller with its clipping law
        attached; under ``"about-passive"`` it has its own designs (key ``device``), made
        with the passive damping and returned with the nominal damper's feedback.
        """
        out = []
        guess, prev_sf = 0.1, None      # near the optimum of the default weights at SF 0.3
        bases: dict[float, Any] = {}
        for k in keys:
            ds: StudyDesign = k.setup
            sf, tr = k.sf, k.tr_s
            about_passive = k.device == "semi-active"
            design_vehicle = (nominal_design_vehicle(k.vehicle, k.stage) if about_passive
                              else k.vehicle)
            plant = ControlPlant.from_vehicle(design_vehicle, active_scheme(k.stage), tr,
                                              carbody=ds.carbody)
            t0 = time.perf_counter()
            if k.controller == "lqg":
                c = design_lqg(plant, sf, k.fs_hz, ds.lqg)
            else:
                if tr not in bases:
                    bases[tr] = generalised_plant(plant, 1.0, ds.weights)
                if prev_sf is not None:
                    guess *= (sf / prev_sf) ** 0.4
                c = design_hinf(plant, sf, k.fs_hz, ds.weights, ds.hinf, guess, bases[tr])
                guess, prev_sf = c.info["gamma_opt"], sf
            if about_passive:
                c = about_nominal_damper(c, nominal_damping(k.vehicle, k.stage))
            out.append(replace(c, info={**c.info, "design_time_s": time.perf_counter() - t0}))
        return out

    def batch(self, case: Case) -> Hashable | None:
        # one batched nonlinear loop per stage: the per-step cost is paid once for the batch
        return ("semi-active", case.scheme.stage) if case.scheme.semi_active else None

    def simulate(self, cases: Sequence[Case], designs: Sequence[Any]) -> list[dict[str, Any]]:
        if len(cases) == 1 and cases[0].kind == "passive":
            return [self.passive_record(cases[0].setup)]
        return self.run_sim_group(cases, designs)

    def run_sim_group(self, cases: Sequence[Case],
                      controllers: Sequence[ControllerMatrices]) -> list[dict[str, Any]]:
        """Simulate cases (one batch) and return their metric records, in order."""
        v, w = self.vehicle, self.w
        setup: StudySetup = cases[0].setup
        carbody = setup.design.carbody
        runs = []
        plants: dict[tuple, ControlPlant] = {}
        for case, ctrl in zip(cases, controllers):
            key = (case.scheme.name, case.tr_s)
            if key not in plants:
                plants[key] = ControlPlant.from_vehicle(v, case.scheme.name, case.tr_s,
                                                        carbody=carbody)
            plant = plants[key]
            law = (SemiActiveLaw.from_mechatronic(v.mechatronic, setup.semi_active_lag)
                   if plant.semi_active is not None else None)
            runs.append(ClosedLoopCase(plant, ctrl.with_semi_active(law)))
        out = []
        names = ["acc_front", "acc_centre", "acc_rear"]
        for d in ("s1", "s2", "p1", "p2", "p3", "p4"):
            names += [f"force_{d}", f"vrel_{d}"]
        for run, res in zip(runs, iter_closed_loop(runs, w[:4], w[4:], setup.fs_hz,
                                                   setup.lead_in_s, outputs=names,
                                                   strict=False)):
            rec = metrics(res, run.plant.devices)
            info = run.controller.info
            rec["design"] = {k: info[k] for k in (
                "gamma_opt", "gamma", "peak", "order", "full_order", "controller_stable",
                "spectral_radius", "riccati_residual_lqr", "riccati_residual_kf",
                "design_time_s", "sb10ad_calls", "nominal_damping_ns_per_m") if k in info}
            rec["wall_time_s"] = float(res.metadata["wall_time_s"])
            out.append(rec)
        return out

    def passive_record(self, setup: StudySetup) -> dict[str, Any]:
        """Metrics of the passive car on the same inputs."""
        from ..ninedof.run import simulate_passive

        res = simulate_passive(self.vehicle, self.w[:4], self.w[4:], setup.fs_hz,
                               setup.lead_in_s, carbody=setup.design.carbody)
        return metrics(res, ())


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
