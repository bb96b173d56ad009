"""Work units of the 3-D validation: controller designs, one 3-D run, 9-DOF runs.

The functions a process pool runs are top-level and take JSON-like case dicts, so finished
cases can be stored by :mod:`railride.validation.sweep` and an interrupted sweep resumes.
Each worker rebuilds the vehicle, the track (same spec and seed, same profile) and the
controller designs it needs (kept in a per-process cache: an H-infinity design takes ~1 s).
"""

from __future__ import annotations

import dataclasses
import math
import time
from functools import lru_cache
from typing import Any

import numpy as np

from ..comfort.ride import (POSITIONS, SIGNAL_OF_POSITION, acceleration_psds, carbody_comfort,
                            ride_metrics)
from ..control import (ActuatorWeight, ClosedLoopCase, ControlPlant, Controller,
                       ControllerMatrices, HinfWeights, LqgSettings, design_hinf, design_lqg,
                       iter_closed_loop, track_weights_from_inputs)
from ..control.actuators import non_dissipative_fraction
from ..control.plant import stage_of
from ..control.weights import TABLE2_LEVEL
from ..control.controller import DesignError
from ..ninedof.run import simulate_passive
from ..results import SimulationResult
from ..schemes import MECHATRONIC, SCHEME_NAMES
from ..track import Irregularity, load_track_csv, wheel_inputs
from ..vehicle import Vehicle, vehicle_from_dict

SCHEMES = SCHEME_NAMES
PSD_MAX_HZ = 30.0
HISTORY_FS_HZ = 200.0      # stored time histories (figures) are decimated to this rate
DESIGN_RECORD_S = 100.0    # track record the H-inf track weights are fitted to (as the study)


def build_track(spec: dict[str, Any], length_m: float) -> Irregularity:
    """The track of a case spec: ``{"file": path}`` or ``{"psd", "seed", "band_m"}``."""
    if "file" in spec:
        return load_track_csv(spec["file"])
    lo, hi = spec["band_m"]
    return Irregularity.from_spectrum(spec["psd"], length_m=length_m, wavelength_min_m=lo,
                                      wavelength_max_m=hi, seed_or_rng=spec["seed"])


def vehicle_variant(vehicle: Vehicle, carbody_mass: float = 1.0,
                    suspension: float = 1.0) -> Vehicle:
    """The vehicle with every part of the car body's mass (shell density, distributed
    masses, equipment, payload; hence its inertias) scaled by ``carbody_mass`` and every
    primary/secondary stiffness and damping coefficient scaled by ``suspension``."""
    cb = vehicle.carbody
    f = carbody_mass

    def heavier(items: tuple) -> tuple:
        return tuple(dataclasses.replace(it, mass=it.mass * f) for it in items)

    cb = dataclasses.replace(
        cb, shell=dataclasses.replace(cb.shell, density=cb.shell.density * f),
        distributed=heavier(cb.distributed), equipment=heavier(cb.equipment),
        payload=dataclasses.replace(cb.payload, mass=cb.payload.mass * f),
        **{k: getattr(cb, k) * f for k in ("mass", "inertia_xx", "inertia_yy", "inertia_zz")
           if getattr(cb, k) is not None})

    def scaled(part: Any) -> Any:
        keys = [f.name for f in dataclasses.fields(part)
                if any(w in f.name for w in ("stiffness", "damping", "coefficient"))]
        return dataclasses.replace(part, **{k: getattr(part, k) * suspension for k in keys})

    return dataclasses.replace(vehicle, carbody=cb, primary=scaled(vehicle.primary),
                               secondary=scaled(vehicle.secondary))


def _inputs(common: dict[str, Any], speed_kmh: float, vehicle: Vehicle, fs_hz: float):
    v = speed_kmh / 3.6
    run_s = common["lead_in_s"] + common["duration_s"]
    t = np.arange(int(round(run_s * fs_hz)) + 1) / fs_hz
    span = max(vehicle.axle_x) - min(vehicle.axle_x)
    track = build_track(common["track"], v * run_s + span + 10.0)
    return wheel_inputs(track, v, t, vehicle.axle_x), track


@lru_cache(maxsize=64)
def _design_cached(vehicle_json: str, scheme: str, controller: str, sf: float, fs_hz: float,
                   design_key: str) -> ControllerMatrices:
    import json

    common = {**json.loads(design_key), "duration_s": DESIGN_RECORD_S}
    vehicle = vehicle_from_dict(json.loads(vehicle_json), "<validation>")
    wi, _ = _inputs(common, common["design_speed_kmh"], vehicle, fs_hz)
    v = common["design_speed_kmh"] / 3.6
    track_w = track_weights_from_inputs(wi.displacement, wi.velocity, fs_hz, v)
    # Full-active plant of the stage: the semi-active scheme uses the same design with its
    # clipping law attached (as in the 9-DOF study).
    stage = stage_of(scheme)
    plant = design_plant(vehicle, f"active-{stage}", common, common["design_speed_kmh"] / 3.6)
    if controller == "hinf":
        act = ActuatorWeight(f_high_hz=common["actuator_f_high_hz"],
                             level=common.get("actuator_level_per_n") or TABLE2_LEVEL)
        ctrl = design_hinf(plant, sf, fs_hz, HinfWeights(track_w, act))
    elif controller == "lqg":
        qz, qv = track_w.psd_at(1.0)
        ctrl = design_lqg(plant, sf, fs_hz, LqgSettings(process_noise_z=qz, process_noise_v=qv))
    else:
        raise ValueError(f"unknown controller {controller!r}")
    reduction = getattr(plant, "reduction", None)
    if reduction is not None:   # the 3-D design model: its reduction goes with the record
        ctrl = dataclasses.replace(ctrl, info={**ctrl.info,
                                               "plant_reduction": reduction.to_dict()})
    semi = ControlPlant.from_vehicle(vehicle, scheme).semi_active
    return ctrl.with_semi_active(semi)


def design_plant(vehicle: Vehicle, scheme: str, common: dict[str, Any], speed_ms: float,
                 flexible: Any = None) -> ControlPlant:
    """The design model of a case: the 9-DOF plant with the car body named by
    ``common["design_model"]``, or for ``"3d"`` the reduced linearised 3-D vehicle
    (:func:`railride.fmbs.design_plant.reduced_plant_3d`) at ``speed_ms`` [m/s] with the
    case's car body (``flexible``: its modal basis or ``False``; default from
    ``common["flexible"]``) and car-body formulation."""
    model = common.get("design_model", "beam")
    if model != "3d":
        return ControlPlant.from_vehicle(vehicle, scheme, carbody=model)
    from ..fmbs.design_plant import reduced_plant_3d

    if flexible is None:
        flexible = common.get("flexible", True)
        if flexible:
            from ..carbody_fe import modal_basis

            flexible = modal_basis(vehicle)
    return reduced_plant_3d(vehicle, scheme, speed_ms, flexible, _settings(common))


def ninedof_carbody(common: dict[str, Any]) -> str:
    """Car body of the 9-DOF model that stands for the design model in the 9-DOF runs: the
    design model's, or for ``"3d"`` the matched one (``"fe"``, or ``"rigid"``)."""
    model = common.get("design_model", "beam")
    if model != "3d":
        return model
    return "fe" if common.get("flexible", True) else "rigid"


def design(common: dict[str, Any], scheme: str, controller: str, sf: float) -> ControllerMatrices:
    """Controller of a scheme designed on its design model (9-DOF, or the reduced 3-D
    vehicle) of the nominal vehicle at the design speed."""
    import json

    keys = ["track", "lead_in_s", "design_speed_kmh", "actuator_f_high_hz",
            "actuator_level_per_n", "design_model"]
    if common.get("design_model") == "3d":   # the 3-D design model depends on these too
        keys += ["flexible", "carbody_formulation"]
    key = json.dumps({k: common.get(k) for k in keys}, sort_keys=True)
    return _design_cached(json.dumps(common["vehicle"], sort_keys=True), scheme, controller,
                          float(sf), float(common["fs_hz"]), key)


class ZeroForce:
    """A controller that commands no force: the scheme's residual-damping baseline."""

    def __init__(self, n_devices: int, dt_s: float) -> None:
        self.dt_s, self.n = dt_s, n_devices
        self.measurement_names = ("acc_front", "acc_centre", "acc_rear")

    def step(self, measurements: np.ndarray) -> np.ndarray:
        return np.zeros(self.n)


def summarise(result: SimulationResult, devices: tuple[str, ...], history: bool) -> dict[str, Any]:
    """Comfort figures, PSDs, peak forces and (optionally) decimated time histories."""
    m = ride_metrics(result).to_dict()
    f, psds = acceleration_psds(result)
    sel = f <= PSD_MAX_HZ
    out: dict[str, Any] = {k: {p: m[k][p] for p in POSITIONS} for k in m}
    out["psd"] = {"f_hz": f[sel].tolist(), **{p: psds[p][sel].tolist() for p in POSITIONS}}
    keep = result.time_s >= float(result.metadata.get("analysis_start_s", 0.0)) - 1e-12
    forces = [result[f"force_{d}"][keep] for d in devices if f"force_{d}" in result.signals]
    if forces:
        out["peak_force_n"] = float(np.max(np.abs(forces)))
        out["rms_force_n"] = float(np.max(np.sqrt(np.mean(np.square(forces), axis=1))))
        vrel = [result[f"vrel_{d}"][keep] for d in devices if f"vrel_{d}" in result.signals]
        if len(vrel) == len(forces):   # share of samples where a device pushes (F v < 0)
            out["non_dissipative_fraction"] = non_dissipative_fraction(np.vstack(forces),
                                                                       np.vstack(vrel))
    finite = all(np.all(np.isfinite(result[SIGNAL_OF_POSITION[p]])) for p in POSITIONS)
    out["finite"] = bool(finite)
    if history:
        step = max(1, int(round(result.fs_hz / HISTORY_FS_HZ)))
        idx = np.flatnonzero(keep)[::step]
        out["history"] = {"time_s": result.time_s[idx].tolist(),
                          "acc_centre": result["acc_centre"][idx].tolist(),
                          **{f"force_{d}": result[f"force_{d}"][idx].tolist()
                             for d in devices if f"force_{d}" in result.signals}}
    return out


def floor_map_record(vehicle: Vehicle, result: SimulationResult) -> dict[str, Any]:
    """The floor comfort map of a 3-D run (:mod:`railride.fmbs.floor_map`): vertical Wk and
    lateral Wd RMS on the floor grid (5 decimals), the worst points and the sensor check."""
    from ..fmbs.floor_map import floor_comfort_map, floor_geometry

    data = floor_comfort_map(result, floor_geometry(vehicle, result)).to_dict()
    data["rms_m_s2"] = {k: np.round(np.asarray(data["rms_m_s2"][k]), 5).tolist()
                        for k in ("vertical", "lateral")}
    return data


def run_fmbs_case(case: dict[str, Any]) -> dict[str, Any]:
    """One 3-D run (passive or controlled); JSON-serialisable record."""
    from ..carbody_fe import modal_basis
    from ..fmbs import ActuatorInput, simulate_inputs

    common = case["common"]
    nominal = vehicle_from_dict(common["vehicle"], "<validation>")
    variant = case.get("variant", {})
    vehicle = vehicle_variant(nominal, **variant) if variant else nominal
    settings = _settings(common)
    wi, track = _inputs(common, case["speed_kmh"], vehicle, 1.0 / settings.step_s)
    flexible = modal_basis(vehicle) if common["flexible"] else False
    actuators, devices, extra = None, (), {}
    if case.get("controller") == "zero":
        stage = stage_of(case["scheme"])
        devices = ControlPlant.from_vehicle(nominal, case["scheme"]).devices
        actuators = ActuatorInput(ZeroForce(len(devices), 1.0 / common["fs_hz"]), stage)
    elif case["scheme"] != "passive":
        try:
            ctrl = design(common, case["scheme"], case["controller"], case["sf"])
        except (DesignError, ValueError, np.linalg.LinAlgError) as exc:
            # a synthesis that fails on this design model: recorded, the sweep goes on
            return {"failed": f"design: {type(exc).__name__}: {exc}".splitlines()[0]}
        stage = stage_of(case["scheme"])
        actuators = ActuatorInput(Controller(ctrl), stage)
        devices = ControlPlant.from_vehicle(nominal, case["scheme"]).devices
        # Poles of the design with the linearised 3-D vehicle and on its design model,
        # disk margin (for this vehicle: nominal or the robustness variant)
        extra["stability"] = _stability(vehicle, flexible, common, ctrl, case)
        if variant:
            extra["ninedof_rms_wk"] = _ninedof_closed_loop_wk(common, case, vehicle, ctrl)
        extra["design"] = {k: ctrl.info[k] for k in ("gamma_opt", "gamma", "order",
                                                     "plant_reduction") if k in ctrl.info}
    t0 = time.perf_counter()
    try:
        result = simulate_inputs(vehicle, wi, common["lead_in_s"], flexible, actuators,
                                 settings, metadata={"track": track.source})
    except Exception as exc:  # a diverging controlled run: record it, do not lose the sweep
        if case["scheme"] == "passive":
            raise
        return {"failed": f"{type(exc).__name__}: {exc}".splitlines()[0], **extra}
    rec = summarise(result, devices, case.get("history", False))
    rec["comfort"] = carbody_comfort(result).to_dict()   # lateral and overall (EN 12299)
    if case.get("history", False):   # the design-speed cases: where on the floor it is worst
        rec["comfort_map"] = floor_map_record(vehicle, result)
    rec.update(extra)
    rec["wall_time_s"] = time.perf_counter() - t0
    d = result.diagnostics
    lat = d.lateral     # the lateral figures kept per case (:mod:`railride.fmbs.flange`)
    rec["realtime_factor"] = d.realtime_factor
    rec["wheel_loads_n"] = dict(d.static_wheel_loads_n)
    rec["min_wheel_load_n"] = d.min_wheel_load_n
    rec["lateral"] = {"max_lateral_excursion_m": lat.max_lateral_excursion_m,
                      "flange_contact_share": lat.flange_contact_share,
                      "y_over_q_max": lat.y_over_q_max,
                      "max_flange_deflection_m": lat.max_flange_deflection_m,
                      "validity": lat.validity.to_dict()}
    return rec


def _settings(common: dict[str, Any]):
    """The 3-D solver settings of a case (step, car-body, suspension and vehicle
    formulation)."""
    from ..fmbs import SolverSettings

    default = SolverSettings()
    return SolverSettings(step_s=common.get("fmbs_step_s", default.step_s),
                          carbody_formulation=common.get("carbody_formulation",
                                                         default.carbody_formulation),
                          suspension_formulation=common.get("suspension_formulation",
                                                            default.suspension_formulation),
                          vehicle_formulation=common.get("vehicle_formulation",
                                                         default.vehicle_formulation))


def _stability(vehicle: Vehicle, flexible: Any, common: dict[str, Any],
               ctrl: ControllerMatrices, case: dict[str, Any]) -> dict[str, Any]:
    """Stability evidence of a case's design (``{"failed": ...}`` if it cannot be computed);
    ``flexible`` is the case's modal basis or ``False``."""
    from .stability_evidence import stability_evidence

    try:
        ev = stability_evidence(vehicle, flexible, ctrl, case["scheme"], case["speed_kmh"] / 3.6,
                                common.get("design_model", "beam"), _settings(common))
    except (np.linalg.LinAlgError, ValueError, RuntimeError) as exc:
        return {"stable": None, "failed": f"{type(exc).__name__}: {exc}".splitlines()[0]}
    return ev.to_dict()


def _ninedof_closed_loop_wk(common: dict[str, Any], case: dict[str, Any], vehicle: Vehicle,
                            ctrl: ControllerMatrices) -> dict[str, float] | None:
    """Wk RMS front/centre of a controller on a (perturbed) design-model vehicle, or None if
    the loop is unstable or diverges."""
    fs = float(common["fs_hz"])
    wi, _ = _inputs(common, case["speed_kmh"], vehicle, fs)
    run = ClosedLoopCase(ControlPlant.from_vehicle(vehicle, case["scheme"],
                                                   carbody=ninedof_carbody(common)), ctrl)
    try:
        res = next(iter_closed_loop([run], wi.displacement, wi.velocity, fs,
                                    common["lead_in_s"],
                                    outputs=["acc_front", "acc_centre", "acc_rear"],
                                    strict=False))
    except DesignError:
        return None
    wk = ride_metrics(res).rms_wk
    return {p: wk[p] for p in POSITIONS} if all(math.isfinite(v) for v in wk.values()) else None


def run_ninedof_cases(common: dict[str, Any], speed_kmh: float, schemes: tuple[str, ...],
                      controller: str, sf: float, history: bool,
                      carbody: str = "beam") -> dict[str, dict[str, Any]]:
    """The simplified model on the same (vertical) track: passive and controlled schemes.

    ``carbody`` selects the seed's Euler-beam car body or the FE-matched one; the controllers
    are the same designs in both (made on the beam model, as the 3-D runs use).
    """
    vehicle = vehicle_from_dict(common["vehicle"], "<validation>")
    fs = float(common["fs_hz"])
    wi, _ = _inputs(common, speed_kmh, vehicle, fs)
    out: dict[str, dict[str, Any]] = {}
    if "passive" in schemes:
        res = simulate_passive(vehicle, wi.displacement, wi.velocity, fs, common["lead_in_s"],
                               carbody=carbody)
        out["passive"] = summarise(res, (), history)
    cases = [ClosedLoopCase(ControlPlant.from_vehicle(vehicle, s, carbody=carbody),
                            design(common, s, controller, sf),
                            {"scheme": s}) for s in schemes if s != "passive"]
    names = ["acc_front", "acc_centre", "acc_rear"] + [f"force_{d}" for d in
                                                      ("s1", "s2", "p1", "p2", "p3", "p4")]
    for case in cases:   # one at a time: a design unstable on this model is recorded, not fatal
        try:
            res = next(iter_closed_loop([case], wi.displacement, wi.velocity, fs,
                                        common["lead_in_s"], outputs=names, strict=False))
        except DesignError as exc:
            out[case.labels["scheme"]] = {"rms_wk": None, "failed": str(exc)}
            continue
        out[case.labels["scheme"]] = summarise(res, case.plant.devices, history)
    return out


def reduction(value: float, passive: float) -> float:
    """Change relative to passive [%] (negative = better)."""
    return 100.0 * (value / passive - 1.0) if passive > 0 and math.isfinite(value) else math.nan
