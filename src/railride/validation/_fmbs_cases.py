"""The 3-D validation's runner: one 3-D run, one 9-DOF run, the figures of each.

:class:`ValidationRunner` is the validation's :class:`railride.validation.engine.Runner`:
each design alone (H-infinity or LQG on the design model, :func:`make_design`; a design
that fails is recorded as a :class:`~railride.validation.engine.DesignFailure` and the
cases that need it report it); ``kind`` ``"ninedof"`` in the simplified model, the others
(``speed``, ``baseline``, ``robustness``) in the 3-D model, the controlled 3-D cases of one
vehicle, speed and stage in one task (:meth:`ValidationRunner.batch`), the others alone.
Cases carry the typed vehicle, scheme and :class:`ValidationSetup`; a worker rebuilds only
the track (same spec and seed, same profile).
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any, Hashable, Sequence

import numpy as np

from ..comfort.ride import (POSITIONS, SIGNAL_OF_POSITION, acceleration_psds, carbody_comfort,
                            ride_metrics)
from ..control import ClosedLoopCase, ControlPlant, Controller, ControllerMatrices
from ..control.actuators import non_dissipative_fraction
from ..control.controller import DesignError
from ..ninedof.run import simulate_passive
from ..results import SimulationResult
from ..schemes import MECHATRONIC, SCHEME_NAMES
from ..vehicle import Vehicle
from ._fmbs_setup import (DESIGN_RECORD_S, TrackSpec, ValidationDesign, ValidationSetup,
                          build_track, design_key, design_plant, for_controller, for_scheme,
                          make_design,
                          ninedof_carbody, run_inputs, vehicle_variant, with_lqg_noise)
from .engine import (Case, DesignFailure, DesignKey, Runner, kept_user_warnings,
                     labelled_warnings)

__all__ = ["DESIGN_RECORD_S", "MECHATRONIC", "SCHEMES", "TrackSpec", "ValidationDesign",
           "ValidationRunner", "ValidationSetup", "build_track", "design_key",
           "design_plant", "for_controller", "for_scheme", "make_design", "ninedof_carbody", "run_fmbs_case",
           "with_lqg_noise",
           "run_ninedof_case", "summarise", "vehicle_variant", "zero_force"]

SCHEMES = SCHEME_NAMES
PSD_MAX_HZ = 30.0
HISTORY_FS_HZ = 200.0      # stored time histories (figures) are decimated to this rate


class ValidationRunner(Runner):
    """Designs and runs of the validation's cases (no state: each case says everything).

    One BLAS thread per worker: the matrices are a few hundred rows, and two workers with
    two threads each on two cores made one case's stability evidence 6 times slower
    (``benchmarks/stability_threads.py``: 2.4 s against 14.7 s); the results differ at
    round-off only (the growth rate of the marginal rolling poles, about 1e-7 1/s).
    """

    blas_threads = 1

    def design(self, keys: Sequence[DesignKey]) -> list[Any]:
        out: list[Any] = []
        for k in keys:
            try:
                out.append(make_design(k))
            except (DesignError, ValueError, np.linalg.LinAlgError) as exc:
                # a synthesis that fails on this design model: recorded, the sweep goes on
                out.append(DesignFailure(f"{type(exc).__name__}: {exc}".splitlines()[0]))
        return out

    def batch(self, case: Case) -> Hashable | None:
        """The controlled 3-D cases of one vehicle (nominal or variant), speed and stage run
        in one task: they share the process's linearisations of that vehicle (its run and
        its stability evidence) and, for the active and semi-active scheme of one design,
        the poles and margins (:mod:`railride.validation.stability_evidence`)."""
        if (case.kind in ("ninedof", "formulation") or not case.scheme.mechatronic
                or case.controller not in ("hinf", "lqg")):
            return None
        return (case.variant, case.speed_kmh, case.scheme.stage)

    def cost(self, case: Case) -> float:
        """Simulated time against the job's records, 20 times more for a multibody run
        among linearised ones (the formulation check: about 1x against 20-30x real
        time), so that those start first."""
        s: ValidationSetup = case.setup
        length = s.lead_in_s + case.option("duration_s", s.duration_s)
        multibody = (case.option("formulation", s.vehicle_formulation) == "multibody"
                     and s.vehicle_formulation != "multibody")
        return (20.0 if multibody else 1.0) * length / (s.lead_in_s + s.duration_s)

    def simulate(self, cases: Sequence[Case], designs: Sequence[Any]) -> list[dict[str, Any]]:
        return [labelled_warnings(c, run_ninedof_case if c.kind == "ninedof"
                                  else run_fmbs_case, d)
                for c, d in zip(cases, designs)]


def _inputs(case: Case, vehicle: Vehicle, fs_hz: float):
    """Wheel inputs and track of a case: the setup's record, or the case's own
    ``duration_s`` option (the formulation check's short record)."""
    s: ValidationSetup = case.setup
    speed = s.design_speed_kmh if case.speed_kmh is None else case.speed_kmh
    duration = case.option("duration_s", s.duration_s)
    return run_inputs(s.track, speed, s.lead_in_s + duration, vehicle, fs_hz)


def zero_force(n_devices: int, dt_s: float) -> Controller:
    """A controller that commands no force (the scheme's residual-damping baseline): a
    :class:`railride.control.Controller` without states and with zero gains, so that the
    runs step it as any linear controller (the linearised run fuses it into the plant)."""
    sensors = ("acc_front", "acc_centre", "acc_rear")
    n = int(n_devices)
    return Controller(ControllerMatrices(
        np.zeros((0, 0)), np.zeros((0, len(sensors))), np.zeros((0, n)), np.zeros((n, 0)),
        np.zeros((n, len(sensors))), float(dt_s), sensors,
        tuple(f"device{i + 1}" for i in range(n)), info={"controller": "zero"}))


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


def run_fmbs_case(case: Case, design: Any = None) -> dict[str, Any]:
    """One 3-D run (passive, controller off, or controlled by ``design``, the stage's
    design of the case's key); JSON-serialisable record. A formulation-check case
    (:mod:`railride.validation.formulation_check`) runs with its own ``formulation`` and
    record length and only the comfort figures (no stability evidence)."""
    from ..carbody_fe import modal_basis
    from ..fmbs import ActuatorInput, simulate_inputs

    setup: ValidationSetup = case.setup
    nominal, scheme = case.vehicle, case.scheme.name
    variant = case.variant
    vehicle = (vehicle_variant(nominal, variant.carbody_mass, variant.suspension)
               if variant else nominal)
    settings = setup.settings()
    check = case.kind == "formulation"
    if check:
        settings = dataclasses.replace(settings,
                                       vehicle_formulation=case.option("formulation"))
    wi, track = _inputs(case, vehicle, 1.0 / settings.step_s)
    flexible = modal_basis(vehicle) if setup.flexible else False
    actuators, devices, extra = None, (), {}
    if case.controller == "zero":
        devices = ControlPlant.from_vehicle(nominal, scheme).devices
        actuators = ActuatorInput(zero_force(len(devices), 1.0 / setup.fs_hz),
                                  case.scheme.stage)
    elif case.scheme.mechatronic:
        if isinstance(design, DesignFailure):
            return {"failed": f"design: {design.message}"}
        ctrl = for_scheme(design, nominal, scheme)
        actuators = ActuatorInput(Controller(ctrl), case.scheme.stage)
        devices = ControlPlant.from_vehicle(nominal, scheme).devices
    if case.scheme.mechatronic and case.controller in ("hinf", "lqg") and not check:
        # Poles of the design with the linearised 3-D vehicle and on its design model,
        # disk margin (for this vehicle: nominal or the robustness variant)
        extra["stability"] = _stability(vehicle, flexible, setup, ctrl, case)
        if variant:
            extra["ninedof_rms_wk"] = _ninedof_closed_loop_wk(case, vehicle, ctrl)
        extra["design"] = {k: ctrl.info[k] for k in ("gamma_opt", "gamma", "order",
                                                     "plant_reduction",
                                                     "nominal_damping_ns_per_m")
                           if k in ctrl.info}
    t0 = time.perf_counter()
    failure = None
    # a check run's user warnings go into its record; the check says them in one line
    with kept_user_warnings(check) as said:
        try:
            result = simulate_inputs(vehicle, wi, setup.lead_in_s, flexible, actuators,
                                     settings, metadata={"track": track.source})
        except Exception as exc:  # a diverging controlled run: record it, keep the sweep
            if not case.scheme.mechatronic:
                raise
            failure = f"{type(exc).__name__}: {exc}".splitlines()[0]
    kept = {"warnings": said} if check else {}
    if failure is not None:
        return {"failed": failure, **extra, **kept}
    history = bool(case.option("history", False))
    rec = summarise(result, devices, history)
    if check:
        return {**rec, "realtime_factor": result.diagnostics.realtime_factor,
                "formulation": settings.vehicle_formulation, **kept}
    rec["comfort"] = carbody_comfort(result).to_dict()   # lateral and overall (EN 12299)
    if history:   # the design-speed cases: where on the floor it is worst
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


def _stability(vehicle: Vehicle, flexible: Any, setup: ValidationSetup,
               ctrl: ControllerMatrices, case: Case) -> dict[str, Any]:
    """Stability evidence of a case's design (``{"failed": ...}`` if it cannot be computed);
    ``flexible`` is the case's modal basis or ``False``."""
    from .stability_evidence import stability_evidence

    try:
        ev = stability_evidence(vehicle, flexible, ctrl, case.scheme.name,
                                case.speed_kmh / 3.6, setup.design_model, setup.settings())
    except (np.linalg.LinAlgError, ValueError, RuntimeError) as exc:
        return {"stable": None, "failed": f"{type(exc).__name__}: {exc}".splitlines()[0]}
    return ev.to_dict()


def _ninedof_closed_loop_wk(case: Case, vehicle: Vehicle,
                            ctrl: ControllerMatrices) -> dict[str, float] | None:
    """Wk RMS front/centre of a controller on a (perturbed) design-model vehicle, or None if
    the loop is unstable or diverges."""
    setup: ValidationSetup = case.setup
    fs = float(setup.fs_hz)
    wi, _ = _inputs(case, vehicle, fs)
    run = ClosedLoopCase(ControlPlant.from_vehicle(vehicle, case.scheme.name,
                                                   carbody=setup.ninedof_carbody), ctrl)
    try:
        res = next(iter_closed_loop_one(run, wi, fs, setup.lead_in_s,
                                        ["acc_front", "acc_centre", "acc_rear"]))
    except DesignError:
        return None
    wk = ride_metrics(res).rms_wk
    return {p: wk[p] for p in POSITIONS} if all(math.isfinite(v) for v in wk.values()) else None


def iter_closed_loop_one(run: ClosedLoopCase, wi: Any, fs: float, lead_in_s: float,
                         outputs: list[str]):
    from ..control import iter_closed_loop

    return iter_closed_loop([run], wi.displacement, wi.velocity, fs, lead_in_s,
                            outputs=outputs, strict=False)


def run_ninedof_case(case: Case, design: Any = None) -> dict[str, Any]:
    """The simplified model (car body ``case.option("carbody")``: the seed's Euler beam, the
    FE-matched or the rigid one) on the same vertical track: passive, or controlled by the
    same stage design the 3-D runs use."""
    setup: ValidationSetup = case.setup
    vehicle, scheme = case.vehicle, case.scheme.name
    carbody = case.option("carbody", "beam")
    history = bool(case.option("history", False))
    fs = float(setup.fs_hz)
    wi, _ = _inputs(case, vehicle, fs)
    if not case.scheme.mechatronic:
        res = simulate_passive(vehicle, wi.displacement, wi.velocity, fs, setup.lead_in_s,
                               carbody=carbody)
        return summarise(res, (), history)
    if isinstance(design, DesignFailure):
        return {"rms_wk": None, "failed": f"design: {design.message}"}
    run = ClosedLoopCase(ControlPlant.from_vehicle(vehicle, scheme, carbody=carbody),
                         for_scheme(design, vehicle, scheme), {"scheme": scheme})
    names = ["acc_front", "acc_centre", "acc_rear", *run.plant.force_names,
             *run.plant.vrel_names]
    try:   # a design unstable on this model is recorded, not fatal
        res = next(iter_closed_loop_one(run, wi, fs, setup.lead_in_s, names))
    except DesignError as exc:
        return {"rms_wk": None, "failed": str(exc)}
    return summarise(res, run.plant.devices, history)


def reduction(value: float, passive: float) -> float:
    """Change relative to passive [%] (negative = better)."""
    return 100.0 * (value / passive - 1.0) if passive > 0 and math.isfinite(value) else math.nan
