"""``railride study ninedof``: the seed's Section 4 on the 9-DOF model (four schemes, LQG and
H-infinity, ten SF levels each, response-time table), figures, tables and JSON."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..errors import InputError
from ..results import write_json_atomic
from ..vehicle import load_vehicle
from . import load_robustness_cmd
from .common import (LEAD_IN_S, actuator_level, add_actuator_weight_arg, add_carbody_args,
                     add_lqg_noise_arg, add_semi_active_design_arg, add_track_args,
                     add_vehicle_args, build_track, lqg_noise, positive_arg, speed_ms,
                     track_metadata)

DEFAULT_OUT = "study_ninedof"


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``study`` (with its ``ninedof`` action) to the top-level subcommands."""
    p = sub.add_parser("study", help="parameter studies (seed Section 4 on the 9-DOF model)")
    ssub = p.add_subparsers(dest="study_command", metavar="STUDY")
    ssub.required = True
    q = ssub.add_parser(
        "ninedof", help="four mechatronic schemes x LQG/H-infinity x 10 SF levels, "
                        "response-time table; PNG, CSV, Markdown, JSON",
        description="Reproduce the seed's Section 4 on the 9-DOF model. Finished cases are "
                    "kept in OUT/cases; an interrupted run resumes, a repeated one recomputes "
                    "nothing.")
    add_vehicle_args(q)
    add_track_args(q, default_duration_s=100.0)
    q.add_argument("--fs-hz", type=float, default=1000.0,
                   help="simulation and controller rate [Hz]")
    q.add_argument("--out", metavar="DIR", default=DEFAULT_OUT,
                   help=f"folder for figures, tables and the case store (default {DEFAULT_OUT})")
    q.add_argument("--json", metavar="OUT", help="write the summary JSON (passive, cases, "
                                                 "response_time)")
    q.add_argument("--jobs", type=int, default=None,
                   help="worker processes (default: up to 2)")
    add_actuator_weight_arg(q)
    add_lqg_noise_arg(q)
    q.add_argument("--gamma-factor", type=float, default=1.5,
                   help="H-infinity design gamma / optimal gamma (default 1.5)")
    q.add_argument("--hinf-order", type=int, default=30,
                   help="H-infinity controller order after balanced truncation (0: full)")
    q.add_argument("--keep-10ms-design", action="store_true",
                   help="response-time table: keep the 10 ms controller and change only the "
                        "device (default: each T_r with its own design, the lag inside the "
                        "design plant)")
    q.add_argument("--semi-active-lag", choices=("coefficient", "force"), default="coefficient",
                   help="semi-active damper: the valve's coefficient lags and F = c v_rel never "
                        "pushes (coefficient, default) or the seed's Eq. 9 read literally, the "
                        "clipped force lags (force; for reproducing Table 2)")
    add_semi_active_design_arg(q, default="clipped-active")   # the seed's rule
    add_carbody_args(q, with_fmax=False)   # FE modes up to 30 Hz, as the 3-D model
    q.add_argument("--no-progress", action="store_true", help="no progress bars")
    q.set_defaults(run=run)
    c = ssub.add_parser(
        "calibrate-weight", help="level of the H-infinity force weight that reproduces the "
                                 "seed's Table 2 (both full-active schemes, SF 1)",
        description="Find the in-band level w0 of the H-infinity force weight W_act whose "
                    "full-active designs at SF 1 on the beam 9-DOF model change the Wk RMS by "
                    "the seed's Table 2 ratios (railride.validation.weight_calibration).")
    add_vehicle_args(c)
    add_track_args(c, default_duration_s=100.0)
    c.add_argument("--fs-hz", type=float, default=1000.0, help="controller rate [Hz]")
    c.add_argument("--json", metavar="OUT", help="write the calibration record")
    c.set_defaults(run=run_calibration)
    load_robustness_cmd.add_parser(ssub)


def run(args: argparse.Namespace) -> int:
    """Run the study; print the main figures and the files written; exit status."""
    from ..control import ActuatorWeight, HinfSettings
    from ..validation import StudyConfig, default_jobs, run_study, summary_json

    vehicle = load_vehicle(args.vehicle)
    speed_ms(args)
    fs = positive_arg(args.fs_hz, "--fs-hz", "Hz")
    if fs < 200:
        raise InputError(f"--fs-hz = {fs:g}: expected at least 200 Hz (the controllers run at "
                         "the simulation rate; 1000 Hz is the default)")
    duration = positive_arg(args.duration_s, "--duration-s", "s")
    if duration < 10:
        raise InputError(f"--duration-s = {duration:g}: expected at least 10 s (two 5 s PSD "
                         "windows)")
    jobs = default_jobs() if args.jobs is None else args.jobs
    if jobs < 1:
        raise InputError(f"--jobs = {jobs}: expected at least 1")
    if not (math.isfinite(args.gamma_factor) and args.gamma_factor >= 1):
        raise InputError(f"--gamma-factor = {args.gamma_factor}: expected a number >= 1")
    if args.hinf_order < 0:
        raise InputError(f"--hinf-order = {args.hinf_order}: expected >= 0 (0: full order)")
    aw = ActuatorWeight(level=actuator_level(args.actuator_weight))
    cfg = StudyConfig(speed_kmh=args.speed_kmh, duration_s=duration, lead_in_s=LEAD_IN_S,
                      fs_hz=fs, actuator_weight=aw, jobs=jobs,
                      redesign_for_tr=not args.keep_10ms_design,
                      semi_active_lag=args.semi_active_lag, carbody=args.carbody,
                      semi_active_design=args.semi_active_design,
                      measurement_noise=lqg_noise(args.lqg_noise),
                      hinf=HinfSettings(gamma_factor=args.gamma_factor,
                                        order=args.hinf_order or None))
    track = build_track(args, vehicle, LEAD_IN_S + duration)
    out = Path(args.out)
    result = run_study(vehicle, track, cfg, out, track_metadata(args),
                       progress=not args.no_progress)
    _print_summary(result)
    if args.json:
        write_json_atomic(args.json, summary_json(result))
        print(f"wrote {args.json}")
    print(f"wrote figures, cases.csv, response_time.csv and summary.md to {out}/")
    return 0


def run_calibration(args: argparse.Namespace) -> int:
    """Calibrate the force-weight level; print it with the ratios and peak forces."""
    from ..validation import calibrate_actuator_level

    vehicle = load_vehicle(args.vehicle)
    v = speed_ms(args)
    fs = positive_arg(args.fs_hz, "--fs-hz", "Hz")
    duration = positive_arg(args.duration_s, "--duration-s", "s")
    track = build_track(args, vehicle, LEAD_IN_S + duration)
    cal = calibrate_actuator_level(vehicle, track, v, duration, LEAD_IN_S, fs)
    print(f"force-weight level w0 = {cal.level_per_n:.3g} /N (objective {cal.objective:.3g}, "
          f"{len(cal.evaluations)} design pairs, {cal.metadata['wall_time_s']:.0f} s)")
    for scheme, r in cal.ratios.items():
        sd = cal.seed_ratios[scheme]
        print(f"  {scheme:<18} Wk/passive front {r['front']:.3f} (seed {sd['front']:.3f})  "
              f"centre {r['centre']:.3f} (seed {sd['centre']:.3f})  peak force "
              f"{cal.peak_force_n[scheme] / 1e3:.1f} kN")
    if args.json:
        write_json_atomic(args.json, {**cal.to_dict(), **track_metadata(args)})
        print(f"wrote {args.json}")
    return 0


def _print_summary(result: dict) -> None:
    pas = result["passive"]
    meta = result["metadata"]
    print(f"9-DOF study: {meta['vehicle']}, {meta['config']['speed_kmh']:g} km/h, "
          f"{meta['config']['duration_s']:g} s; {meta['cases_computed']} of "
          f"{meta['cases_total']} cases computed in {meta['wall_time_s']:.1f} s")
    print(f"{'scheme':<24}{'ctrl':<6}{'SF':>7}{'Wk front':>10}{'Wk centre':>11}"
          f"{'peak kN':>9}   [m/s^2]")
    print(f"{'passive':<24}{'':<6}{'':>7}{pas['rms_wk']['front']:10.4f}"
          f"{pas['rms_wk']['centre']:11.4f}")
    for c in result["cases"]:
        if c["sf_level"] in (1, 6, 10):
            print(f"{c['scheme']:<24}{c['controller']:<6}{c['sf']:7.3g}"
                  f"{c['rms_wk']['front']:10.4f}{c['rms_wk']['centre']:11.4f}"
                  f"{c['peak_force_n'] / 1e3:9.1f}")
    print("response time (H-infinity, SF 1): change of Wk RMS front/centre vs 10 ms")
    for r in sorted(result["response_time"], key=lambda r: (r["scheme"], r["tr_ms"])):
        ch = r.get("change_vs_10ms") or {"front": float("nan"), "centre": float("nan")}
        print(f"  {r['scheme']:<24}{r['tr_ms']:5.0f} ms  {100 * ch['front']:+7.2f} %"
              f"  {100 * ch['centre']:+7.2f} %")
