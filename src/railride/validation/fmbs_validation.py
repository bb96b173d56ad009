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

The validation is a configuration of the studies engine (:mod:`railride.validation.engine`):
every 3-D run and every 9-DOF run is a frozen :class:`~railride.validation.engine.Case`
(vehicle, scheme, :class:`~railride.validation._fmbs_setup.ValidationSetup`, the key of its
controller design), :class:`~railride.validation._fmbs_cases.ValidationRunner` designs and
simulates them through :func:`railride.validation.runner.run_cases`, in a process pool or
on a Dask cluster; the designs are made once (the process's
:data:`~railride.validation.engine.DESIGNS` cache) before the runs that need them, and each
finished case is stored under ``<out>/cases`` so an interrupted run resumes.
"""

from __future__ import annotations


import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..control.semi_active_design import SEMI_ACTIVE_DESIGNS, check_semi_active_design
from ..control.weights import HINF_NOISE_FACTOR, TABLE2_LEVEL
from ..errors import InputError
from ..results import package_versions, write_json_atomic
from ..schemes import (LEAD_IN_S, REPORT_POSITIONS as POSITIONS, SUSPENSION_FORMULATIONS,
                       scheme as scheme_of)
from ..vehicle import Vehicle
from . import _fmbs_cases as work
from .agreement import compare_spectra
from .engine import DESIGNS, Case, CaseStore, Variant, make_options
from .formulation_check import CHECK_SCHEMES, check_cases, check_record
from .model_match import add_matched, model_differences, record_summary
from ._fmbs_setup import design_carbody
from .runner import run_cases

VALIDATION_TAG = "fmbs-validation-v15"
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
    lqg_measurement_noise : accelerometer noise intensity of the LQG Kalman filter
        [(m/s^2)^2/Hz], the same for all schemes; ``None`` (default): the noise rule's, the
        lowest decade at which the most schemes' LQG designs keep a disk margin of 0.5 on
        the design model (for ``"3d"``: on the matched 9-DOF model;
        :mod:`railride.validation.lqg_noise`)
    hinf_noise_factor : factor on the seed's level of the H-infinity noise weight W_n, the
        same for all schemes (default :data:`railride.control.weights.HINF_NOISE_FACTOR`,
        the level at which every design stands +-20 % car-body mass and suspension on the
        FE-matched design model; 1: the seed's)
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
    vehicle_formulation : ``"linearised"`` (the default: the 3-D vehicle as a linear system
        about its static state, 23-34 times faster; its accuracy in docs/speed.md, checked
        in every job, ``formulation_check_s``) or ``"multibody"`` (Exudyn's time
        integration of the nonlinear vehicle, the reference)
    formulation_check_s : record length [s] (after the lead-in, at most ``duration_s``) on
        which a linearised job also runs the passive car and the schemes of
        ``formulation_check_schemes`` (default all) with both formulations and reports
        the deviation (:mod:`railride.validation.formulation_check`); 0: no check
    semi_active_design : how a semi-active scheme gets its controller: ``"about-passive"``
        (default: its own design, made on the stage plant with the passive vehicle's damping,
        the device at that nominal coefficient plus the design's correction) or
        ``"clipped-active"`` (the seed's rule: the stage's full-active design, clipped);
        :mod:`railride.control.semi_active_design`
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
    lqg_measurement_noise: float | None = None
    hinf_noise_factor: float = HINF_NOISE_FACTOR
    design_model: str = "matched"
    carbody_formulation: str = "constant-mass"
    suspension_formulation: str = SUSPENSION_FORMULATIONS[0]
    vehicle_formulation: str = "linearised"
    formulation_check_s: float = 10.0
    formulation_check_schemes: tuple[str, ...] = CHECK_SCHEMES
    semi_active_design: str = SEMI_ACTIVE_DESIGNS[0]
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
                       suspension_formulation=self.suspension_formulation,
                       vehicle_formulation=self.vehicle_formulation)
        check_semi_active_design(self.semi_active_design)
        if self.design_model not in DESIGN_MODELS:
            raise InputError(f"design model {self.design_model!r}: expected "
                             f"{', '.join(DESIGN_MODELS)}")
        names = ("speed_kmh", "duration_s", "fs_hz", "fmbs_step_s", "actuator_level_per_n",
                 "hinf_noise_factor")
        for name in names + (("lqg_measurement_noise",)
                             if self.lqg_measurement_noise is not None else ()):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"validation {name} = {v!r}: expected a positive number")
        if not (np.isfinite(self.formulation_check_s) and self.formulation_check_s >= 0):
            raise InputError(f"validation formulation_check_s = {self.formulation_check_s!r}: "
                             "expected a number >= 0 [s] (0: no check)")
        for name in self.formulation_check_schemes:
            scheme_of(name)      # an unknown scheme is an InputError naming it
        ratio = 1.0 / (self.fs_hz * self.fmbs_step_s)
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise InputError(f"controller rate {self.fs_hz:g} Hz and 3-D step "
                             f"{self.fmbs_step_s:g} s: expected the controller period to be a "
                             "whole number of steps")

    @property
    def design_carbody(self) -> str:
        """The design model's car body (``"matched"`` resolved)."""
        return design_carbody(self.design_model, self.flexible)

    def setup(self, track_spec: dict[str, Any]) -> "work.ValidationSetup":
        """What every case of a validation with this configuration shares, on the track of
        ``track_spec`` (``{"file": path}`` or ``{"psd", "seed", "band_m"}``)."""
        return work.ValidationSetup(
            work.TrackSpec.from_dict(track_spec), lead_in_s=self.lead_in_s,
            duration_s=self.duration_s, fs_hz=self.fs_hz, fmbs_step_s=self.fmbs_step_s,
            flexible=self.flexible, design_speed_kmh=self.speed_kmh,
            actuator_f_high_hz=self.actuator_f_high_hz,
            actuator_level_per_n=self.actuator_level_per_n, design_model=self.design_carbody,
            carbody_formulation=self.carbody_formulation,
            suspension_formulation=self.suspension_formulation,
            vehicle_formulation=self.vehicle_formulation,
            semi_active_design=self.semi_active_design,
            lqg_measurement_noise=self.lqg_measurement_noise,
            hinf_noise_factor=self.hinf_noise_factor)

    @classmethod
    def quick(cls, **overrides: Any) -> "ValidationConfig":
        """A run of a few minutes: short records, three speeds, two robustness schemes."""
        base = dict(duration_s=15.0, speeds_kmh=(100.0, 120.0, 140.0),
                    robustness=(("car-body mass +20 %", 1.2, 1.0),
                                ("suspension -20 %", 1.0, 0.8)),
                    robustness_schemes=("active-secondary", "semi-active-primary"))
        base.update(overrides)
        return cls(**base)


def _cases(cfg: ValidationConfig, vehicle: Vehicle,
           setup: work.ValidationSetup) -> list[Case]:
    """The validation's cases: 3-D runs (speed sweep, controller off, robustness), then the
    9-DOF runs (beam model at every speed, the FE-matched one at the design speed)."""
    design = setup.design()

    def case(kind: str, scheme: str, controller: str | None, sf: float | None,
             speed: float, variant: Variant | None = None, **options: Any) -> Case:
        controlled = controller in ("hinf", "lqg") and scheme != "passive"
        key = (work.design_key(vehicle, design, scheme, controller, sf, cfg.fs_hz)
               if controlled else None)
        # a run depends on a controller's noise setting only when it runs that controller
        shared = work.for_controller(setup, controller if controlled or controller == "lqg"
                                     else None)
        return Case(VALIDATION_TAG, kind, vehicle, scheme_of(scheme), shared, controller, sf,
                    speed, variant=variant, design=key, options=make_options(**options))

    speeds = sorted(set(cfg.speeds_kmh) | {cfg.speed_kmh})
    out = []
    for speed in speeds:
        for scheme in work.SCHEMES:
            out.append(case("speed", scheme, "hinf", cfg.hinf_sf, speed,
                            history=speed == cfg.speed_kmh))
    for scheme in ("active-secondary", "active-primary"):   # controller off: residual damping
        out.append(case("baseline", scheme, "zero", None, cfg.speed_kmh))
    for name, mass, susp in cfg.robustness:
        variant = Variant(name, mass, susp)
        for controller, sf in (("hinf", cfg.hinf_sf), ("lqg", cfg.lqg_sf)):
            for scheme in cfg.robustness_schemes:
                out.append(case("robustness", scheme, controller, sf, cfg.speed_kmh, variant))
        out.append(case("robustness", "passive", None, None, cfg.speed_kmh, variant))
    for scheme in cfg.robustness_schemes:   # nominal LQG row of the robustness table
        out.append(case("robustness", scheme, "lqg", cfg.lqg_sf, cfg.speed_kmh))
    matched = "fe" if cfg.flexible else "rigid"
    for carbody, at in [("beam", s) for s in speeds] + [(matched, cfg.speed_kmh)]:
        for scheme in work.SCHEMES:
            history = carbody == "beam" and at == cfg.speed_kmh
            out.append(case("ninedof", scheme, "hinf", cfg.hinf_sf, at, carbody=carbody,
                            history=history))
    if cfg.vehicle_formulation == "linearised" and cfg.formulation_check_s > 0:
        out += check_cases(case, cfg.formulation_check_schemes, cfg.hinf_sf, cfg.speed_kmh,
                           min(cfg.formulation_check_s, cfg.duration_s))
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
    setup, lqg_rule = work.with_lqg_noise(vehicle, cfg.setup(track_spec))
    if cfg.flexible:   # build (or load) the FE modes once here, not in every worker
        from ..carbody_fe import modal_basis

        modal_basis(vehicle)
        for _, mass, susp in cfg.robustness:
            modal_basis(work.vehicle_variant(vehicle, mass, susp))
    cases = _cases(cfg, vehicle, setup)
    stats: dict[str, Any] = {}
    records = run_cases(cases, work.ValidationRunner(), CaseStore(out / "cases"),
                        workers=cfg.workers, scheduler=cfg.scheduler, designs=DESIGNS,
                        progress=progress, desc="runs", stats=stats)
    matched = "fe" if cfg.flexible else "rigid"
    ninedof: dict[float, dict[str, dict]] = {}
    ninedof_fe: dict[str, dict] = {}
    for c, r in zip(cases, records):
        if c.kind == "ninedof":
            if c.option("carbody") == "beam":
                ninedof.setdefault(c.speed_kmh, {})[c.scheme.name] = r
            else:
                ninedof_fe[c.scheme.name] = r
    result = _assemble(cfg, cases, records, ninedof)
    result["controllers"]["lqg_measurement_noise"] = setup.lqg_measurement_noise
    result["controllers"]["lqg_noise_rule"] = lqg_rule
    add_matched(result, ninedof_fe, matched)
    result["model_differences"] = model_differences(vehicle, cfg.flexible)
    result["formulation_check"] = check_record(cases, records)
    result["metadata"] = {
        "validation": VALIDATION_TAG, "vehicle": vehicle.name, "vehicle_source": vehicle.source,
        "track": track_spec, "config": asdict(cfg), "cases_total": len(cases),
        "cases_computed": stats["cases_computed"],
        "wall_time_s": time.perf_counter() - t_start, "versions": package_versions()}
    from ._fmbs_report import write_report

    write_report(result, out, figures=figures)
    write_json_atomic(out / "validation.json", result)
    return result


def _assemble(cfg: ValidationConfig, cases: list[Case], records: list[dict],
              ninedof: dict[float, dict[str, dict]]) -> dict[str, Any]:
    speed = cfg.speed_kmh
    fmbs_at = {c.scheme.name: r for c, r in zip(cases, records)
               if c.kind == "speed" and c.speed_kmh == speed}
    nd_at = ninedof[speed]
    agreement = {}
    pf, pn = fmbs_at["passive"]["psd"], nd_at["passive"]["psd"]
    for pos in POSITIONS:
        f = np.asarray(pf["f_hz"])
        agreement[pos] = compare_spectra(f, np.asarray(pf[pos]), np.interp(
            f, pn["f_hz"], pn[pos])).to_dict()
    sweep = []
    for c, r in zip(cases, records):
        if c.kind == "speed":
            nd = ninedof[c.speed_kmh][c.scheme.name]
            sweep.append({"speed_kmh": c.speed_kmh, "scheme": c.scheme.name,
                          "fmbs_rms_wk": r.get("rms_wk"), "ninedof_rms_wk": nd["rms_wk"],
                          "failed": r.get("failed"), "lateral": r.get("lateral")})
    robust = [{"variant": c.variant.name if c.variant else "nominal",
               "scheme": c.scheme.name, "controller": c.controller, "rms_wk": r.get("rms_wk"),
               "failed": r.get("failed"),
               "stability": r.get("stability"),
               "ninedof_rms_wk": r.get("ninedof_rms_wk"),
               "finite": r.get("finite"), "lateral": r.get("lateral")}
              for c, r in zip(cases, records) if c.kind == "robustness"]
    robust += [{"variant": "nominal", "scheme": s, "controller": "hinf",
                "rms_wk": fmbs_at[s].get("rms_wk"), "failed": fmbs_at[s].get("failed"),
                "stability": fmbs_at[s].get("stability"),
                "finite": fmbs_at[s].get("finite")}
               for s in cfg.robustness_schemes]
    robust += [{"variant": "nominal", "scheme": "passive", "controller": None,
                "rms_wk": fmbs_at["passive"]["rms_wk"], "failed": None,
                "stability": None, "finite": True}]

    def pick(rec: dict) -> dict:
        return record_summary(rec, ("design",))

    baseline = {c.scheme.stage: {"rms_wk": r.get("rms_wk"), "failed": r.get("failed")}
                for c, r in zip(cases, records) if c.kind == "baseline"}
    return {
        "speed_kmh": speed,
        "controllers": {"design_model": cfg.design_carbody,
                        "hinf_weights": {"actuator_f_high_hz": cfg.actuator_f_high_hz,
                                         "actuator_level_per_n": cfg.actuator_level_per_n,
                                         "noise_factor": cfg.hinf_noise_factor,
                                         "same_for_all_schemes": True},
                        "hinf_sf": cfg.hinf_sf, "lqg_sf": cfg.lqg_sf,
                        "semi_active_design": cfg.semi_active_design},
        "residual_damping_baseline": baseline,
        "ninedof": {s: pick(nd_at[s]) for s in work.SCHEMES},
        "fmbs": {s: pick(fmbs_at[s]) for s in work.SCHEMES},
        "agreement_below_15hz": {p: agreement[p]["rms_db"] for p in POSITIONS},
        "agreement": agreement,
        "at_design_speed": {"fmbs": fmbs_at, "ninedof": nd_at},
        "speed_sweep": sweep,
        "robustness": robust,
    }
