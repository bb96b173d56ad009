"""The main job: the 3-D model against the 9-DOF model, passive and with the four schemes.

``run_validation`` (and ``railride validate``) reproduces the seed's Section 5 on the
built-in vehicle and default track:

1. passive 3-D (flexible FFRF car body) vs the simplified model at the design speed, with
   both of its car bodies: the seed's Euler beam (``ninedof``) and the FE-matched one
   (``ninedof_fe``: the same build-up's mass and pitch inertia and the FE body's modes up to
   30 Hz, the like-for-like partner of the 3-D model; with ``--rigid`` it has no flexible
   modes). PSDs at front and centre (seed Fig. 5), one-third-octave agreement below 15 Hz
   (:mod:`railride.validation.agreement`), Wk RMS of the models, and a table of what
   differs between them (``model_differences``);
2. the four schemes with H-infinity at SF = 1, designed on the 9-DOF model and run in the
   3-D model's step callback (seed Figs. 15-17) and in the 9-DOF model;
3. the speed sweep of Wk RMS at front and centre (seed Fig. 18); the controllers keep
   their design-speed tuning at every speed (one controller per scheme, as fitted);
4. robustness: H-infinity and LQG designs on the nominal 9-DOF model, run in the 3-D model
   with the car-body mass and the suspension stiffness/damping off by +-20 %.

All 3-D cases run in a process pool (or on a Dask cluster) through
:func:`railride.validation.sweep.run_cases`; each finished case is stored under
``<out>/cases`` so an interrupted run resumes.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..control import ControlPlant, Controller
from ..control.controller import spectral_radius
from ..control.plant import stage_of
from ..control.weights import TABLE2_LEVEL
from ..errors import InputError
from ..results import package_versions, write_json_atomic
from ..schemes import LEAD_IN_S, REPORT_POSITIONS as POSITIONS, SUSPENSION_FORMULATIONS
from ..vehicle import Vehicle
from . import _fmbs_cases as work
from .agreement import compare_spectra
from .model_match import add_matched, model_differences
from .sweep import CaseStore, run_cases

VALIDATION_TAG = "fmbs-validation-v5"
DESIGN_MODELS = ("matched", "beam", "fe", "rigid", "3d")
"""Names of the design models (``"3d"``: the reduced linearised 3-D vehicle)."""


@dataclass(frozen=True)
class ValidationConfig:
    """Settings of the validation run (SI except the km/h speeds).

    Attributes
    ----------
    speed_kmh : design and comparison speed [km/h]
    duration_s : analysed duration per run [s]; ``lead_in_s`` is simulated before it
    speeds_kmh : speeds of the sweep [km/h]
    hinf_sf, lqg_sf : scaling factors of the controllers [-] (seed: SF_Hinf = 1)
    fs_hz : controller rate [Hz] (the 3-D solver step is a whole fraction of it)
    fmbs_step_s : 3-D solver step [s]
    actuator_f_high_hz : upper edge of the H-inf force weight's pass band [Hz], one value
        for every scheme (seed Section 3.2: 0.1-10 Hz; the same weights for all four schemes).
    actuator_level_per_n : in-band level of that weight [1/N], the same for all schemes
        (default the level that reproduces the seed's Table 2 on its 9-DOF model,
        :data:`railride.control.weights.TABLE2_LEVEL`).
    design_model : car body of the design model: ``"matched"`` (default: the simplified
        model of the same vehicle as the 3-D one, ``"fe"`` for the flexible car body with its
        FE modes up to 30 Hz and the longitudinal traction-link coupling, so spillover into
        the FE modes is designed against; ``"rigid"`` with ``flexible=False``), ``"beam"``
        (the seed's 9-DOF model), or ``"fe"`` / ``"rigid"`` explicitly. The beam design
        of the secondary stage is unstable with the flexible 3-D vehicle (a bogie bounce
        near 36 Hz the beam model does not have; the robustness table's poles show it).
        ``"3d"``: the linearised 3-D vehicle itself (the same car body), reduced by balanced
        truncation (:mod:`railride.fmbs.design_plant`); its 9-DOF runs use the matched
        9-DOF model.
    robustness : variants (name, car-body mass factor, suspension factor)
    robustness_schemes : schemes of the robustness table
    flexible : FFRF car body (``False``: rigid, for a quick look)
    carbody_formulation : ``"constant-mass"`` (small rotations, constant mass matrix; the
        default) or ``"ffrf"`` (Exudyn's ``ObjectFFRFreducedOrder``, the reference)
    suspension_formulation : ``"linear"`` (one linear element about the static state) or
        ``"connectors"`` (the reference), :class:`railride.fmbs.SolverSettings`
    workers : processes (default: CPUs); ``scheduler``: Dask address or None
    """

    speed_kmh: float = 120.0
    duration_s: float = 60.0
    lead_in_s: float = LEAD_IN_S
    speeds_kmh: tuple[float, ...] = (80.0, 100.0, 120.0, 140.0)
    hinf_sf: float = 1.0
    lqg_sf: float = 1.0
    fs_hz: float = 1000.0
    fmbs_step_s: float = 1.0e-3
    actuator_f_high_hz: float = 10.0
    actuator_level_per_n: float = TABLE2_LEVEL
    design_model: str = "matched"
    carbody_formulation: str = "constant-mass"
    suspension_formulation: str = SUSPENSION_FORMULATIONS[0]
    robustness: tuple[tuple[str, float, float], ...] = (
        ("car-body mass -20 %", 0.8, 1.0), ("car-body mass +20 %", 1.2, 1.0),
        ("suspension -20 %", 1.0, 0.8), ("suspension +20 %", 1.0, 1.2))
    robustness_schemes: tuple[str, ...] = work.MECHATRONIC
    flexible: bool = True
    workers: int | None = None
    scheduler: str | None = None

    def __post_init__(self) -> None:
        from ..fmbs import SolverSettings   # checks step and formulations

        SolverSettings(step_s=self.fmbs_step_s, carbody_formulation=self.carbody_formulation,
                       suspension_formulation=self.suspension_formulation)
        if self.design_model not in DESIGN_MODELS:
            raise InputError(f"design model {self.design_model!r}: expected "
                             f"{', '.join(DESIGN_MODELS)}")
        for name in ("speed_kmh", "duration_s", "fs_hz", "fmbs_step_s",
                     "actuator_level_per_n"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"validation {name} = {v!r}: expected a positive number")
        ratio = 1.0 / (self.fs_hz * self.fmbs_step_s)
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise InputError(f"controller rate {self.fs_hz:g} Hz and 3-D step "
                             f"{self.fmbs_step_s:g} s: expected the controller period to be a "
                             "whole number of steps")

    @property
    def design_carbody(self) -> str:
        """The design model's car body (``"matched"`` resolved)."""
        return design_carbody(self.design_model, self.flexible)

    @classmethod
    def quick(cls, **overrides: Any) -> "ValidationConfig":
        """A run of a few minutes: short records, three speeds, two robustness schemes."""
        base = dict(duration_s=15.0, speeds_kmh=(100.0, 120.0, 140.0),
                    robustness=(("car-body mass +20 %", 1.2, 1.0),
                                ("suspension -20 %", 1.0, 0.8)),
                    robustness_schemes=("active-secondary", "semi-active-primary"))
        base.update(overrides)
        return cls(**base)


@dataclass(frozen=True)
class SchemeController:
    """A mechatronic scheme's controller designed as the validation designs it.

    Attributes
    ----------
    scheme : ``active-secondary``, ``semi-active-secondary``, ``active-primary`` or
        ``semi-active-primary``
    matrices : the discrete controller (with the scheme's semi-active law, if any)
    actuators : its force input for the 3-D model (:class:`railride.fmbs.ActuatorInput`)
    record : design settings and figures (controller, SF, design model and speed, rate,
        track, gamma, order, spectral radius on the design-model plant)
    """

    scheme: str
    matrices: Any
    actuators: Any
    record: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        return {"scheme": self.scheme, **self.record}


def design_scheme_controller(vehicle: Vehicle, scheme: str, controller: str = "hinf",
                             sf: float = 1.0, track_spec: dict[str, Any] | None = None,
                             design_speed_kmh: float = ValidationConfig.speed_kmh,
                             fs_hz: float = ValidationConfig.fs_hz,
                             design_model: str = "fe",
                             actuator_f_high_hz: float = ValidationConfig.actuator_f_high_hz,
                             lead_in_s: float = ValidationConfig.lead_in_s,
                             actuator_level_per_n: float = TABLE2_LEVEL,
                             flexible: bool = True,
                             carbody_formulation: str = "constant-mass"
                             ) -> SchemeController:
    """Design a scheme's H-infinity or LQG controller exactly as :func:`run_validation` does.

    The design runs on the simplified model (``design_model`` ``"fe"``, the FE-matched one
    and the validation's choice for the flexible car; ``"rigid"``; or ``"beam"``) or on the
    reduced linearised 3-D vehicle (``"3d"``, with the car body ``flexible`` and the
    ``carbody_formulation`` of the run) at ``design_speed_kmh``; H-infinity's track weights are fitted to the wheel inputs of a
    100 s record of ``track_spec`` (``{"psd", "seed", "band_m"}`` or ``{"file"}``, default
    the validation's FRA 5, seed 1, 1-150 m), LQG's process noise to the same. Designs are
    cached per process.

    Raises
    ------
    InputError
        Unknown scheme, controller or design model; a design that fails
        (:class:`railride.control.controller.DesignError`).
    """
    from ..fmbs import ActuatorInput

    if scheme not in work.MECHATRONIC:
        raise InputError(f"scheme {scheme!r}: expected one of {', '.join(work.MECHATRONIC)}")
    if controller not in ("hinf", "lqg"):
        raise InputError(f"controller {controller!r}: expected hinf or lqg")
    if design_model not in ("beam", "fe", "rigid", "3d"):
        raise InputError(f"design model {design_model!r}: expected beam, fe, rigid or 3d")
    if not (np.isfinite(sf) and sf > 0):
        raise InputError(f"scaling factor SF = {sf!r}: expected a positive number")
    track = track_spec or {"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]}
    common = {"vehicle": vehicle.to_dict(), "track": track, "lead_in_s": float(lead_in_s),
              "fs_hz": float(fs_hz), "design_speed_kmh": float(design_speed_kmh),
              "actuator_f_high_hz": float(actuator_f_high_hz),
              "actuator_level_per_n": float(actuator_level_per_n), "design_model": design_model,
              "flexible": bool(flexible), "carbody_formulation": carbody_formulation}
    try:
        ctrl = work.design(common, scheme, controller, float(sf))
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise InputError(f"{controller} design of {scheme}: {exc}".splitlines()[0]) from None
    record = {"controller": controller, "sf": float(sf), "design_model": design_model,
              "design_speed_kmh": float(design_speed_kmh), "fs_hz": float(fs_hz),
              "track": track, "design_record_s": work.DESIGN_RECORD_S,
              "actuator_f_high_hz": float(actuator_f_high_hz),
              "actuator_level_per_n": float(actuator_level_per_n),
              "devices": list(ctrl.devices), "measurements": list(ctrl.measurement_names),
              "design": {k: ctrl.info[k] for k in ("gamma_opt", "gamma", "order",
                                                   "plant_reduction") if k in ctrl.info},
              "ninedof_spectral_radius": _design_model_spectral_radius(vehicle, scheme,
                                                                       common, ctrl)}
    return SchemeController(scheme, ctrl, ActuatorInput(Controller(ctrl), stage_of(scheme)),
                            record)


def _design_model_spectral_radius(vehicle: Vehicle, scheme: str, common: dict[str, Any],
                                  ctrl: Any) -> float:
    """Largest |eigenvalue| of the sampled loop of ``ctrl`` on the 9-DOF model of its
    design model (the matched one for ``"3d"``; < 1: stable)."""
    plant = ControlPlant.from_vehicle(vehicle, f"active-{stage_of(scheme)}",
                                      carbody=work.ninedof_carbody(common))
    return float(spectral_radius(plant.discretise(ctrl.dt_s), ctrl))


def design_carbody(design_model: str, flexible: bool) -> str:
    """Car body of the design model: ``"matched"`` is the simplified model of the same
    vehicle as the 3-D one (``"fe"`` for the flexible car body, ``"rigid"`` for the rigid
    one); any other name stands for itself."""
    if design_model == "matched":
        return "fe" if flexible else "rigid"
    return design_model


def _cases(cfg: ValidationConfig, common: dict) -> list[dict[str, Any]]:
    out = []
    for speed in sorted(set(cfg.speeds_kmh) | {cfg.speed_kmh}):
        for scheme in work.SCHEMES:
            out.append({"common": common, "kind": "speed", "scheme": scheme,
                        "controller": "hinf", "sf": cfg.hinf_sf, "speed_kmh": speed,
                        "history": speed == cfg.speed_kmh})
    for scheme in ("active-secondary", "active-primary"):   # controller off: residual damping
        out.append({"common": common, "kind": "baseline", "scheme": scheme,
                    "controller": "zero", "sf": None, "speed_kmh": cfg.speed_kmh})
    for name, mass, susp in cfg.robustness:
        for controller, sf in (("hinf", cfg.hinf_sf), ("lqg", cfg.lqg_sf)):
            for scheme in cfg.robustness_schemes:
                out.append({"common": common, "kind": "robustness", "variant_name": name,
                            "variant": {"carbody_mass": mass, "suspension": susp},
                            "scheme": scheme, "controller": controller, "sf": sf,
                            "speed_kmh": cfg.speed_kmh})
        out.append({"common": common, "kind": "robustness", "variant_name": name,
                    "variant": {"carbody_mass": mass, "suspension": susp},
                    "scheme": "passive", "controller": None, "sf": None,
                    "speed_kmh": cfg.speed_kmh})
    for controller, sf in (("lqg", cfg.lqg_sf),):   # nominal LQG row of the robustness table
        for scheme in cfg.robustness_schemes:
            out.append({"common": common, "kind": "robustness", "variant_name": "nominal",
                        "variant": {}, "scheme": scheme, "controller": controller, "sf": sf,
                        "speed_kmh": cfg.speed_kmh})
    return out


def run_validation(vehicle: Vehicle, track_spec: dict[str, Any], config: ValidationConfig,
                   out_dir: str | Path, progress: bool = True, figures: bool = True
                   ) -> dict[str, Any]:
    """Run (or resume) the validation; returns the record, also written as files.

    Parameters
    ----------
    vehicle
        Vehicle description.
    track_spec
        ``{"psd": name, "seed": n, "band_m": [lo, hi]}`` or ``{"file": csv}``.
    config
        Settings.
    out_dir
        Report folder: ``index.md``, PNG figures, ``validation.json``, ``cases/``.
    """
    t_start = time.perf_counter()
    out = Path(out_dir)
    cfg = config
    common = {"vehicle": vehicle.to_dict(), "track": track_spec, "lead_in_s": cfg.lead_in_s,
              "duration_s": cfg.duration_s, "fs_hz": cfg.fs_hz, "fmbs_step_s": cfg.fmbs_step_s,
              "flexible": cfg.flexible, "design_speed_kmh": cfg.speed_kmh,
              "actuator_f_high_hz": cfg.actuator_f_high_hz,
              "actuator_level_per_n": cfg.actuator_level_per_n,
              "design_model": cfg.design_carbody,
              "carbody_formulation": cfg.carbody_formulation,
              "suspension_formulation": cfg.suspension_formulation}
    if cfg.flexible:   # build (or load) the FE modes once here, not in every worker
        from ..carbody_fe import modal_basis

        modal_basis(vehicle)
        for _, mass, susp in cfg.robustness:
            modal_basis(work.vehicle_variant(vehicle, mass, susp))
    cases = _cases(cfg, common)
    store = CaseStore(out / "cases", VALIDATION_TAG)
    n_todo = sum(store.get(c) is None for c in cases)
    records = run_cases(work.run_fmbs_case, cases, store, workers=cfg.workers,
                        scheduler=cfg.scheduler, progress=progress, desc="3-D runs")
    ninedof = {}
    for speed in sorted(set(cfg.speeds_kmh) | {cfg.speed_kmh}):
        ninedof[speed] = work.run_ninedof_cases(common, speed, work.SCHEMES, "hinf",
                                                cfg.hinf_sf, speed == cfg.speed_kmh)
    matched = "fe" if cfg.flexible else "rigid"
    ninedof_fe = work.run_ninedof_cases(common, cfg.speed_kmh, work.SCHEMES, "hinf",
                                        cfg.hinf_sf, False, carbody=matched)
    result = _assemble(cfg, cases, records, ninedof)
    add_matched(result, ninedof_fe, matched)
    result["model_differences"] = model_differences(vehicle, cfg.flexible)
    result["metadata"] = {
        "validation": VALIDATION_TAG, "vehicle": vehicle.name, "vehicle_source": vehicle.source,
        "track": track_spec, "config": asdict(cfg), "cases_total": len(cases),
        "cases_computed": n_todo,
        "wall_time_s": time.perf_counter() - t_start, "versions": package_versions()}
    from ._fmbs_report import write_report

    write_report(result, out, figures=figures)
    write_json_atomic(out / "validation.json", result)
    return result


def _assemble(cfg: ValidationConfig, cases: list[dict], records: list[dict],
              ninedof: dict[float, dict[str, dict]]) -> dict[str, Any]:
    speed = cfg.speed_kmh
    fmbs_at = {c["scheme"]: r for c, r in zip(cases, records)
               if c["kind"] == "speed" and c["speed_kmh"] == speed}
    nd_at = ninedof[speed]
    agreement = {}
    pf, pn = fmbs_at["passive"]["psd"], nd_at["passive"]["psd"]
    for pos in POSITIONS:
        f = np.asarray(pf["f_hz"])
        agreement[pos] = compare_spectra(f, np.asarray(pf[pos]), np.interp(
            f, pn["f_hz"], pn[pos])).to_dict()
    sweep = []
    for c, r in zip(cases, records):
        if c["kind"] == "speed":
            nd = ninedof[c["speed_kmh"]][c["scheme"]]
            sweep.append({"speed_kmh": c["speed_kmh"], "scheme": c["scheme"],
                          "fmbs_rms_wk": r.get("rms_wk"), "ninedof_rms_wk": nd["rms_wk"],
                          "failed": r.get("failed"), "lateral": r.get("lateral")})
    robust = [{"variant": c["variant_name"], "scheme": c["scheme"],
               "controller": c["controller"], "rms_wk": r.get("rms_wk"),
               "failed": r.get("failed"),
               "stability": r.get("stability"),
               "ninedof_rms_wk": r.get("ninedof_rms_wk"),
               "finite": r.get("finite"), "lateral": r.get("lateral")}
              for c, r in zip(cases, records) if c["kind"] == "robustness"]
    robust += [{"variant": "nominal", "scheme": s, "controller": "hinf",
                "rms_wk": fmbs_at[s].get("rms_wk"), "failed": fmbs_at[s].get("failed"),
                "stability": fmbs_at[s].get("stability"),
                "finite": fmbs_at[s].get("finite")}
               for s in cfg.robustness_schemes]
    robust += [{"variant": "nominal", "scheme": "passive", "controller": None,
                "rms_wk": fmbs_at["passive"]["rms_wk"], "failed": None,
                "stability": None, "finite": True}]

    def pick(rec: dict) -> dict:
        if not rec.get("rms_wk"):
            return {"rms_wk": None, "failed": rec.get("failed")}
        out = {"rms_wk": {p: rec["rms_wk"][p] for p in POSITIONS}}
        for k in ("peak_force_n", "rms_force_n", "non_dissipative_fraction", "design"):
            if k in rec:
                out[k] = rec[k]
        return out

    baseline = {stage_of(c["scheme"]): {"rms_wk": r.get("rms_wk"), "failed": r.get("failed")}
                for c, r in zip(cases, records) if c["kind"] == "baseline"}
    return {
        "speed_kmh": speed,
        "controllers": {"design_model": cfg.design_carbody,
                        "hinf_weights": {"actuator_f_high_hz": cfg.actuator_f_high_hz,
                                         "actuator_level_per_n": cfg.actuator_level_per_n,
                                         "same_for_all_schemes": True},
                        "hinf_sf": cfg.hinf_sf, "lqg_sf": cfg.lqg_sf},
        "residual_damping_baseline": baseline,
        "ninedof": {s: pick(nd_at[s]) for s in work.SCHEMES},
        "fmbs": {s: pick(fmbs_at[s]) for s in work.SCHEMES},
        "agreement_below_15hz": {p: agreement[p]["rms_db"] for p in POSITIONS},
        "agreement": agreement,
        "at_design_speed": {"fmbs": fmbs_at, "ninedof": nd_at},
        "speed_sweep": sweep,
        "robustness": robust,
    }
