"""``railride validate``: the main job, 3-D model against the 9-DOF model, with the report."""

from __future__ import annotations

import argparse
import math

from ..errors import InputError
from ..results import write_json_atomic
from ..track import get_spectrum
from ..validation import ValidationConfig, build_track, run_validation, summary_table
from ..vehicle import load_vehicle
from .common import (DEFAULT_TRACK_PSD, actuator_level, add_actuator_weight_arg,
                     add_formulation_args, add_hinf_noise_arg, add_lqg_noise_arg,
                     add_vehicle_args, hinf_noise,
                     add_semi_active_design_arg, add_vehicle_formulation_arg,
                     check_seed, lqg_noise, positive_arg,
                     speed_ms)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="main job: 3-D FMBS vs 9-DOF, four schemes, speed "
                                        "sweep, robustness; writes report/index.md")
    add_vehicle_args(p)
    p.add_argument("--speed-kmh", type=float, default=120.0, help="design speed [km/h]")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--track-file", metavar="CSV", help="measured track CSV")
    src.add_argument("--track-psd", metavar="NAME", help=f"PSD (default {DEFAULT_TRACK_PSD})")
    p.add_argument("--seed", type=int, default=1, help="random seed of the synthetic track")
    p.add_argument("--duration-s", type=float, default=None,
                   help="analysed duration per run [s] (default 60, --quick 15)")
    p.add_argument("--quick", action="store_true", help="a run of a few minutes")
    p.add_argument("--rigid", action="store_true", help="rigid car body (no FE modes)")
    p.add_argument("--design-model", choices=("matched", "beam", "fe", "rigid", "3d"),
                   default="matched",
                   help="car body of the controllers' design model: the simplified model of "
                        "the same vehicle as the 3-D one (matched: fe, or rigid with "
                        "--rigid; default), the seed's Euler beam (beam), fe / rigid, or "
                        "the linearised 3-D vehicle reduced by balanced truncation (3d)")
    add_actuator_weight_arg(p)
    add_hinf_noise_arg(p)
    add_lqg_noise_arg(p)
    add_formulation_args(p)
    add_vehicle_formulation_arg(p, default="linearised")
    p.add_argument("--formulation-check-s", type=float, default=None, metavar="S",
                   help="a linearised job also runs the passive car and two schemes with "
                        "both formulations on this record length after the lead-in and "
                        "reports the deviation (default 10 s, at most --duration-s; 0: no "
                        "check)")
    add_semi_active_design_arg(p)
    p.add_argument("--out", metavar="DIR", default="report", help="report folder")
    p.add_argument("--json", metavar="OUT", help="write the summary JSON")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: CPUs)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    vehicle = load_vehicle(args.vehicle)
    speed_ms(args)
    track = ({"file": args.track_file} if args.track_file else
             {"psd": args.track_psd or DEFAULT_TRACK_PSD, "seed": args.seed,
              "band_m": [1.0, 150.0]})
    over = {"speed_kmh": args.speed_kmh, "flexible": not args.rigid, "workers": args.jobs,
            "scheduler": args.scheduler, "design_model": args.design_model,
            "actuator_level_per_n": actuator_level(args.actuator_weight),
            "lqg_measurement_noise": lqg_noise(args.lqg_noise),
            "hinf_noise_factor": hinf_noise(args.hinf_noise),
            "carbody_formulation": args.carbody_formulation,
            "suspension_formulation": args.suspension_formulation,
            "vehicle_formulation": args.vehicle_formulation,
            "semi_active_design": args.semi_active_design}
    if args.duration_s is not None:
        over["duration_s"] = positive_arg(args.duration_s, "--duration-s", "s")
    if args.formulation_check_s is not None:
        if not (math.isfinite(args.formulation_check_s) and args.formulation_check_s >= 0):
            raise InputError(f"--formulation-check-s = {args.formulation_check_s:g}: expected "
                             "a record length >= 0 [s] (0: no check)")
        if args.vehicle_formulation == "multibody" and args.formulation_check_s > 0:
            raise InputError("--formulation-check-s checks the linearised formulation; with "
                             "--vehicle-formulation multibody there is nothing to check "
                             "(omit it, or give 0)")
        over["formulation_check_s"] = args.formulation_check_s
    cfg = ValidationConfig.quick(**over) if args.quick else ValidationConfig(**over)
    if args.jobs is not None and args.jobs < 1:
        raise InputError(f"--jobs = {args.jobs}: expected at least 1 worker process")
    check_seed(args.seed)
    # Check the track up front: one clear error before any model is built.
    if args.track_file:
        build_track(track, 0.0)
    else:
        get_spectrum(track["psd"])
    result = run_validation(vehicle, track, cfg, args.out)
    print(summary_table(result))
    for name, key in (("beam model", "agreement_below_15hz"),
                      ("FE-matched model", "agreement_below_15hz_fe")):
        print(f"agreement below 15 Hz with the {name} [dB]: front {result[key]['front']:.2f}, "
              f"centre {result[key]['centre']:.2f}")
    print(f"report: {args.out}/index.md")
    if args.json:
        write_json_atomic(args.json, {k: result[k] for k in (
            "speed_kmh", "ninedof", "fmbs", "agreement_below_15hz", "ninedof_fe",
            "agreement_below_15hz_fe", "model_differences", "controllers",
            "formulation_check")} | {
            "metadata": result["metadata"]})
    return 0
