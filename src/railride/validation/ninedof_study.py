"""The seed's Section 4 on the 9-DOF model: four schemes, LQG and H-infinity, SF sweeps.

:func:`run_study` reproduces, at one speed (120 km/h by default):

* ten scaling-factor levels per controller (LQG ``SF_LQG`` 0.1-10 on Q, H-infinity
  ``SF_Hinf`` 0.3-3 on W_acc, geometric) for active-secondary, semi-active-secondary,
  active-primary and semi-active-primary (Figs. 10-14): Wk RMS and 8.5-9.5 Hz band RMS at
  front and centre, PSDs, peak device force;
* the response-time table (Table 2): T_r = 5..30 ms at H-infinity SF = 1, each T_r with
  its own design (``redesign_for_tr=False`` keeps the 10 ms controller and changes only the
  device).

Calibration (documented in :mod:`railride.control.weights`): the H-infinity force weight's
in-band level defaults to ``w0 = 1.6e-5 /N``, at which both full-active designs at
SF_Hinf = 1 change the Wk RMS by the seed's Table 2 ratios
(:mod:`railride.validation.weight_calibration`); ``--actuator-weight force`` (4e-5 /N)
puts the active-secondary peak force near 10 kN instead (seed Fig. 14 at level 6). The
seed's SF ranges are kept for both controllers.

The study is a configuration of the studies engine (:mod:`railride.validation.engine`):
every case (the passive car, each SF case, each response-time case) is a frozen
:class:`~railride.validation.engine.Case` carrying the vehicle, the scheme, the study's
settings and the key of its controller design, and
:class:`~railride.validation._study_work.StudyRunner` designs and simulates them through :func:`railride.validation.runner.run_cases`. Every
finished case is stored at once in ``<out>/cases`` under a hash of all its inputs, so an
interrupted study resumes and a repeated one recomputes nothing. Designs run first (chained
along SF, so each gamma bisection starts next to its answer), then the simulations: the
semi-active cases of a stage in one batched nonlinear loop, the full-active ones as linear
modal runs. With ``jobs > 1`` both phases use the engine's process pool.
"""

from __future__ import annotations

import hashlib
import os
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..control import ActuatorWeight, HinfSettings, HinfWeights, track_weights_from_inputs
from ..control.lqg import track_fitted_settings
from ..control.semi_active_design import check_semi_active_design, semi_active_design_of
from ..errors import InputError
from ..results import package_versions
from ..schemes import LEAD_IN_S, PASSIVE, scheme as scheme_of
from ..track import Irregularity, wheel_inputs
from ..vehicle import Vehicle
from . import _study_work as work
from ._study_report import summary_json  # noqa: F401 (the --json summary, imported from here)
from .engine import Case, CaseStore, DesignKey, make_options
from .lqg_noise import lqg_noise_by_rule
from .runner import run_cases

STUDY_TAG = "railride-ninedof-study-v5"
#: Quadrant order of the seed's Figs. 10-11: top left, top right, bottom left, bottom right.
SCHEMES = ("semi-active-secondary", "active-secondary", "semi-active-primary",
           "active-primary")
CONTROLLERS = ("lqg", "hinf")


@dataclass(frozen=True)
class StudyConfig:
    """Settings of the study (SI; the CLI converts km/h).

    Attributes
    ----------
    speed_kmh : running speed [km/h]
    duration_s : analysed duration [s]; ``lead_in_s`` [s] is simulated before it
    fs_hz : simulation and controller rate [Hz]
    lqg_sf, hinf_sf : (lowest, highest) scaling factor of each controller [-]
    n_levels : scaling-factor levels per controller
    response_times_ms : T_r of the response-time table [ms]; must include 10
    response_time_sf : SF_Hinf of the response-time table [-]
    redesign_for_tr : ``True`` (default): each T_r gets its own design, as the lag sits
        inside the generalised plant of the seed's Fig. 8 (with one 10 ms design at the
        Table 2 force-weight level the 30 ms full-active primary case lost 46 % at the
        centre against the seed's 21 %); ``False``: the response-time cases keep the 10 ms
        design and only the device changes
    actuator_weight : H-infinity force weight (calibrated level, see module docstring)
    hinf : H-infinity synthesis settings (gamma rule, order)
    measurement_noise : LQG accelerometer noise intensity [(m/s^2)^2/Hz]; ``None``
        (default): the noise rule's on the study's car body, the lowest decade at which
        the most schemes' LQG designs keep a disk margin of 0.5
        (:mod:`railride.validation.lqg_noise`; 1e-8 on the built-in car's beam model)
    semi_active_lag : ``"coefficient"`` (default: the valve lags, ``F = c v_rel`` never
        pushes) or ``"force"`` (the seed's Eq. 9 read literally: the clipped force lags and
        can push briefly; for reproducing Table 2), see
        :class:`railride.control.actuators.SemiActiveLaw`
    carbody : car body of the simplified model, ``"beam"`` (the seed's) or ``"fe"`` (the
        FE-matched model, :func:`railride.ninedof.parameters_from_vehicle`)
    semi_active_design : how a semi-active scheme gets its controller: ``"clipped-active"``
        (default here: the seed's rule, which this study reproduces) or ``"about-passive"``
        (the 3-D validation's default), :mod:`railride.control.semi_active_design`
    jobs : worker processes (1: all in this process)
    """

    speed_kmh: float = 120.0
    duration_s: float = 100.0
    lead_in_s: float = LEAD_IN_S
    fs_hz: float = 1000.0
    lqg_sf: tuple[float, float] = (0.1, 10.0)
    hinf_sf: tuple[float, float] = (0.3, 3.0)
    n_levels: int = 10
    response_times_ms: tuple[float, ...] = (5.0, 10.0, 15.0, 20.0, 25.0, 30.0)
    response_time_sf: float = 1.0
    redesign_for_tr: bool = True
    actuator_weight: ActuatorWeight = field(default_factory=ActuatorWeight)
    hinf: HinfSettings = field(default_factory=HinfSettings)
    measurement_noise: float | None = None
    semi_active_lag: str = "coefficient"
    carbody: str = "beam"
    semi_active_design: str = "clipped-active"
    jobs: int = 1

    def __post_init__(self) -> None:
        if 10.0 not in [float(t) for t in self.response_times_ms]:
            raise InputError(f"response times {self.response_times_ms} ms: expected them to "
                             "include the 10 ms reference")
        if self.carbody not in ("beam", "fe"):
            raise InputError(f"car body {self.carbody!r}: expected beam or fe")
        check_semi_active_design(self.semi_active_design)
        noise = self.measurement_noise
        if noise is not None and not (isinstance(noise, (int, float)) and np.isfinite(noise)
                                      and noise > 0):
            raise InputError(f"LQG measurement noise {noise!r}: expected a positive number "
                             "[(m/s^2)^2/Hz] or None (the noise rule's)")
        if self.semi_active_design == "about-passive" and self.semi_active_lag == "force":
            raise InputError("semi-active design about-passive needs the valve device "
                             "(semi-active lag coefficient): with the force lag the nominal "
                             "damper's force would be sampled and lagged too")
        if self.semi_active_lag not in ("coefficient", "force"):
            raise InputError(f"semi-active lag {self.semi_active_lag!r}: expected coefficient "
                             "or force")
        if not (isinstance(self.n_levels, int) and self.n_levels >= 2):
            raise InputError(f"n_levels = {self.n_levels!r}: expected an integer >= 2")
        for name in ("speed_kmh", "duration_s", "fs_hz", "response_time_sf"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"study {name} = {v!r}: expected a positive number")

    def levels(self, controller: str) -> list[float]:
        lo, hi = self.lqg_sf if controller == "lqg" else self.hinf_sf
        return work.sf_levels(lo, hi, self.n_levels)


def _fingerprint(irr: Irregularity) -> str:
    h = hashlib.sha256()
    for a in (irr.distance_m, irr.vertical_m):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:20]


def _cases(vehicle: Vehicle, cfg: StudyConfig, setup: work.StudySetup) -> list[Case]:
    """The study's cases: SF sweeps, then response times (the passive car apart)."""
    def case(kind: str, scheme: str, controller: str, sf: float, tr_s: float,
             design_tr_s: float, sf_level: int | None) -> Case:
        sch = scheme_of(scheme)
        key = DesignKey(vehicle, sch.stage, controller, sf, design_tr_s, cfg.fs_hz,
                        setup.design, semi_active_design_of(scheme, cfg.semi_active_design))
        return Case(STUDY_TAG, kind, vehicle, sch, setup, controller=controller, sf=sf,
                    speed_kmh=cfg.speed_kmh, tr_s=tr_s, design=key,
                    options=make_options(sf_level=sf_level))

    out = []
    for controller in CONTROLLERS:
        for level, sf in enumerate(cfg.levels(controller), start=1):
            for scheme in SCHEMES:
                out.append(case("sf", scheme, controller, work.round_key(sf), 0.010, 0.010,
                                level))
    for tr in work.tr_list_s(cfg.response_times_ms):
        for scheme in SCHEMES:
            tr_s = work.round_key(tr)
            out.append(case("tr", scheme, "hinf", work.round_key(cfg.response_time_sf), tr_s,
                            work.round_key(tr if cfg.redesign_for_tr else 0.010), None))
    return out


def run_study(vehicle: Vehicle, irregularity: Irregularity, config: StudyConfig,
              out_dir: str | Path, track_spec: dict | None = None,
              progress: bool = True, figures: bool = True) -> dict[str, Any]:
    """Run (or resume) the study; returns the full record (also in ``<out>/study.json``).

    Parameters
    ----------
    vehicle
        Vehicle description.
    irregularity
        Track (long enough for ``speed * (lead_in + duration)`` plus the axle spread).
    config
        Study settings.
    out_dir
        Folder for the case store (``cases/``), tables and figures.
    track_spec
        How the track was made (recorded in the metadata).
    progress
        Show tqdm progress bars.
    figures
        Render the PNG figures (the tables, summary and study.json are always written).

    Returns
    -------
    dict
        ``passive``, ``cases`` (one record per SF case), ``response_time`` (one per scheme
        and T_r, with the change relative to 10 ms), ``weights``, ``metadata``.
    """
    t_start = time.perf_counter()
    out = Path(out_dir)
    cfg = config
    v = cfg.speed_kmh / 3.6
    t = np.arange(int(round((cfg.lead_in_s + cfg.duration_s) * cfg.fs_hz)) + 1) / cfg.fs_hz
    wi = wheel_inputs(irregularity, v, t, vehicle.axle_x)
    w = np.vstack([wi.displacement, wi.velocity])
    track_w = track_weights_from_inputs(wi.displacement, wi.velocity, cfg.fs_hz, v)
    weights = HinfWeights(track_w, cfg.actuator_weight)
    lqg, lqg_rule = track_fitted_settings(track_w), None
    noise = cfg.measurement_noise
    if noise is None:            # the noise rule on the study's own design model
        choice = lqg_noise_by_rule(vehicle, cfg.carbody, cfg.fs_hz, lqg,
                                   cfg.semi_active_design)
        noise, lqg_rule = choice.noise, choice.to_dict()
    lqg = replace(lqg, measurement_noise=float(noise))
    setup = work.StudySetup(_fingerprint(irregularity), cfg.speed_kmh, cfg.duration_s,
                            cfg.lead_in_s, cfg.fs_hz, cfg.semi_active_lag,
                            work.StudyDesign(lqg, cfg.hinf, weights, cfg.carbody,
                                             cfg.semi_active_design))
    store = CaseStore(out / "cases")
    passive_case = Case(STUDY_TAG, "passive", vehicle, PASSIVE, setup,
                        speed_kmh=cfg.speed_kmh)
    specs = _cases(vehicle, cfg, setup)
    passive_stored = store.get(passive_case) is not None
    stats: dict[str, Any] = {}
    passive, *records = run_cases([passive_case] + specs, work.StudyRunner(vehicle, w), store,
                                  workers=cfg.jobs, progress=progress, desc="cases",
                                  stats=stats)
    n_computed = stats["cases_computed"] - (0 if passive_stored else 1)
    timing = {"design_s": stats["design_s"], "compute_s": stats["compute_s"],
              "simulation_s": stats["compute_s"] - stats["design_s"]}
    result = _assemble(specs, records, passive, cfg, weights)
    result["track_input_psd"] = _input_psd(wi.displacement, wi.velocity, cfg.fs_hz)
    result["metadata"] = {
        "study": STUDY_TAG, "vehicle": vehicle.name, "vehicle_source": vehicle.source,
        "track": track_spec or {"source": irregularity.source},
        "track_fingerprint": setup.track, "config": _jsonable(asdict(cfg)),
        "lqg": asdict(lqg), "lqg_noise_rule": lqg_rule, "cases_computed": n_computed, "cases_total": len(specs),
        "wall_time_s": time.perf_counter() - t_start, **timing,
        "versions": package_versions(),
    }
    from ._study_report import write_outputs

    write_outputs(result, out, jobs=cfg.jobs, figures=figures)
    return result


def _input_psd(zd: np.ndarray, zv: np.ndarray, fs: float) -> dict[str, list]:
    """Welch PSDs of the wheelset inputs (mean over wheels), 0.05-50 Hz, for the figures."""
    from ..comfort.spectrum import psd_welch

    f, pd = psd_welch(zd, fs, window_s=10.0)
    _, pv = psd_welch(zv, fs, window_s=10.0)
    sel = (f >= 0.05) & (f <= 50.0)
    return {"f_hz": f[sel].tolist(), "displacement": pd.mean(axis=0)[sel].tolist(),
            "velocity": pv.mean(axis=0)[sel].tolist()}


def _jsonable(d: Any) -> Any:
    if isinstance(d, dict):
        return {k: _jsonable(v) for k, v in d.items()}
    if isinstance(d, (list, tuple)):
        return [_jsonable(v) for v in d]
    return d


def _assemble(specs: list[Case], records: list, passive: dict, cfg: StudyConfig,
              weights: HinfWeights) -> dict[str, Any]:
    cases, tr_rows = [], []
    ref: dict[str, dict] = {}
    for s, r in zip(specs, records):
        row = {"scheme": s.scheme.name, "controller": s.controller, "sf": s.sf,
               "sf_level": s.option("sf_level"), "tr_ms": round(1000 * s.tr_s, 6), **r}
        if s.kind == "sf":
            cases.append(row)
        else:
            tr_rows.append(row)
            if abs(s.tr_s - 0.010) < 1e-12:
                ref[s.scheme.name] = r["rms_wk"]
    for row in tr_rows:
        base = ref.get(row["scheme"])
        row["change_vs_10ms"] = ({p: row["rms_wk"][p] / base[p] - 1.0 for p in base}
                                 if base else None)
    return {"passive": passive, "cases": cases, "response_time": tr_rows,
            "levels": {c: cfg.levels(c) for c in CONTROLLERS},
            "weights": weights.to_dict()}


def default_jobs() -> int:
    """Worker processes by default: up to 2 (the project machine's cores)."""
    return max(1, min(2, os.cpu_count() or 1))
