"""``railride study load-robustness``: each scheme's design over levels of the H-infinity
force weight and of the LQG filter's accelerometer noise, on its design model: what it does
there and over which car-body mass and suspension factors its loop stays stable
(:mod:`railride.validation.load_robustness`)."""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

import numpy as np

from ..control.weights import HINF_NOISE_FACTOR
from ..errors import InputError
from ..results import package_versions, write_json_atomic
from ..schemes import MECHATRONIC
from ..track import wheel_inputs
from ..vehicle import load_vehicle
from .common import (LEAD_IN_S, actuator_level, add_carbody_args, add_track_args,
                     add_vehicle_args, build_track, hinf_noise, lqg_noise, positive_arg,
                     speed_ms, track_metadata)

DEFAULT_LEVELS = "table2,force,8e-5,1.6e-4"
REQUIRED_CHANGE = 0.2
"""The load and suspension change every design should stand (the robustness rows') [-]."""


def add_parser(ssub: argparse._SubParsersAction) -> None:
    """Add ``load-robustness`` to the ``study`` actions."""
    q = ssub.add_parser(
        "load-robustness",
        help="each scheme's design over H-infinity force-weight levels on its design model: "
             "ride, disk margin, car-body mass and suspension ranges it stays stable over",
        description="Design each scheme as the validation does, at each level of the "
                    "H-infinity force weight W_act and each LQG accelerometer noise "
                    "intensity, and measure on the design "
                    "model: the Wk RMS change against the passive car on an evaluation "
                    "record (default seed 2: the designs' own record is FRA 5 seed 1, so "
                    "--seed 1 evaluates them on it), the peak device force, "
                    "the disk margin, and the car-body mass and suspension factors (5 %% "
                    "grid, up to +-30 %%) over which the loop stays stable. With LQG it "
                    "also prints the noise rule's level: the lowest decade at which the "
                    "most schemes' LQG designs have a disk margin of at least 0.5. With "
                    "--json, an interrupted run resumes from the file.")
    add_vehicle_args(q)
    add_track_args(q, default_duration_s=60.0)
    q.set_defaults(seed=2)
    q.add_argument("--levels", default=DEFAULT_LEVELS,
                   help="W_act levels, comma-separated: table2, force or numbers [1/N] "
                        f"(default {DEFAULT_LEVELS})")
    q.add_argument("--hinf-noise", default="rule",
                   help="factors on the seed's level of the H-infinity noise weight W_n, "
                        "comma-separated: rule (the default, the validation's "
                        f"{HINF_NOISE_FACTOR:g}), seed (1) or positive numbers")
    q.add_argument("--lqg-noise", default="rule",
                   help="LQG accelerometer noise intensities, comma-separated: rule (the "
                        "default: the noise rule's level on the design model) or numbers "
                        "[(m/s^2)^2/Hz]")
    q.add_argument("--schemes", default=",".join(MECHATRONIC),
                   help="mechatronic schemes, comma-separated (default all four)")
    q.add_argument("--controllers", default="hinf,lqg", help="hinf, lqg or both")
    q.add_argument("--sf", type=float, default=1.0, help="scaling factor SF (default 1)")
    q.add_argument("--fs-hz", type=float, default=1000.0, help="controller rate [Hz]")
    add_carbody_args(q, default="fe", with_fmax=False)
    q.add_argument("--json", metavar="OUT", help="write (and resume from) the records")
    q.set_defaults(run=run)


def _items(text: str, flag: str, allowed: tuple[str, ...]) -> list[str]:
    items = [s.strip() for s in text.split(",") if s.strip()]
    bad = [s for s in items if s not in allowed]
    if not items or bad:
        raise InputError(f"{flag} = {text!r}: expected a comma-separated list of "
                         f"{', '.join(allowed)}")
    return items


def _parsed_list(text: str, parse, flag: str, expected: str) -> list:
    """Each comma-separated item of ``text`` parsed by ``parse``; one error naming the
    whole list."""
    items = [s.strip() for s in text.split(",") if s.strip()]
    try:
        if items:
            return [parse(s) for s in items]
    except InputError:
        pass
    raise InputError(f"{flag} = {text!r}: expected a comma-separated list of {expected}")


def _levels(text: str) -> list[float]:
    return _parsed_list(text, actuator_level, "--levels",
                        "table2, force or positive numbers [1/N]")


def _factors(text: str) -> list[float]:
    return _parsed_list(text, hinf_noise, "--hinf-noise", "rule, seed or positive numbers")


def _noises(text: str) -> list[float | None]:
    return _parsed_list(text, lqg_noise, "--lqg-noise",
                        "rule or positive numbers [(m/s^2)^2/Hz]")


def _config(args, vehicle) -> dict:
    """What every record of one file shares (the designs' and evaluation's setup); the
    schemes, controllers and levels may grow from run to run."""
    from ..ninedof.parameters import MATCHED_MODEL_VERSION
    from ..validation.engine import vehicle_id

    from ..validation import load_robustness as lr

    return {"vehicle": vehicle.name, "vehicle_id": vehicle_id(vehicle),
            "carbody": args.carbody, "sf": args.sf, "grid_step": lr.STEP,
            "grid_reach": lr.REACH, "semi_active_design": "about-passive",
            "design_track": {"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]},
            "speed_kmh": args.speed_kmh, "fs_hz": args.fs_hz, "duration_s": args.duration_s,
            "lead_in_s": LEAD_IN_S, "disk_margin": "resolved (railride.control.stability)",
            "matched_model_version": MATCHED_MODEL_VERSION,
            **track_metadata(args)}


def _resumed(path: str | None, config: dict) -> list[dict]:
    if not path or not Path(path).exists():
        return []
    try:
        old = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"--json {path}: cannot resume from it ({exc}); remove it or "
                         "choose another file") from None
    stored = old.get("config") if isinstance(old, dict) else None
    wanted = json.loads(json.dumps(config))
    if not isinstance(stored, dict) or stored != wanted:
        differ = sorted(k for k in set(wanted) | set(stored or {})
                        if (stored or {}).get(k) != wanted.get(k))
        raise InputError(f"--json {path}: holds records of another setup ({', '.join(differ)} "
                         "differ); remove it or choose another file")
    records = old.get("records", [])
    try:                                # each record must read as this command wrote it
        if not isinstance(records, list):
            raise TypeError("records is not a list")
        for r in records:
            _row(r), _covers(r, REQUIRED_CHANGE), hash(_key(r))
    except (KeyError, TypeError, ValueError, AttributeError, IndexError):
        raise InputError(f"--json {path}: its records are not those of this command; remove "
                         "it or choose another file") from None
    return records


def _key(rec: dict) -> tuple:
    from ..validation.load_robustness import sweep_key

    return sweep_key(rec)


def _range_text(r: dict) -> str:
    if r["unstable_below"] == 1.0:
        return f"unstable at 1 ({r['pole_below']['f_hz']:.1f} Hz {r['pole_below']['label']})"
    text = f"{r['lower']:.2f}-{r['upper']:.2f}"
    worst = [p for p in (r["pole_below"], r["pole_above"]) if p]
    if worst:
        text += " (" + ", ".join(f"{p['f_hz']:.1f} Hz {p['label']}" for p in worst) + ")"
    return text


def _row(rec: dict) -> str:
    hinf = rec["controller"] == "hinf"
    weight = rec["level_per_n"] if hinf else rec.get("lqg_measurement_noise")
    level = "-" if weight is None else f"{weight:.2g}"
    if hinf and rec.get("hinf_noise_factor") is not None:
        level += f" x{rec['hinf_noise_factor']:g}"
    head = f"{rec['scheme']:<22}{rec['controller']:<6}{level:>14}  "
    if rec.get("error"):
        return head + f"design failed: {rec['error']}"
    ride = rec["ride"]
    cut = (f"not run: {rec.get('ride_failure') or 'no figures'}" if ride is None else
           f"{100 * ride['change_wk']['front']:+5.0f}/{100 * ride['change_wk']['centre']:+5.0f}"
           f"/{100 * ride['change_band']['centre']:+5.0f}")
    peak = "-" if ride is None else f"{ride['peak_force_n'] / 1e3:5.1f}"
    dm = rec["disk_margin"]
    alpha = "-" if dm is None else f"{dm['alpha']:.2f}"
    n = rec.get("controller_unstable_poles")
    own = "-" if n is None else ("stable" if n == 0 else f"{n} unst.")
    return (head + f"{cut:>17}  {peak:>6}  "
            f"{alpha:>5}  {own:>8}  {_range_text(rec['ranges']['carbody_mass']):<44} "
            f"{_range_text(rec['ranges']['suspension'])}")


def run(args: argparse.Namespace) -> int:
    """Run the sweep, print a row per design and which levels stand +-20 %; exit status."""
    from ..control._threads import blas_threads
    from ..validation.load_robustness import load_robustness_sweep, sweep_key
    from ..validation.scheme_controller import lqg_rule_noise
    from ..validation.semi_active_limits import passive_ride

    vehicle = load_vehicle(args.vehicle)
    v = speed_ms(args)
    fs = positive_arg(args.fs_hz, "--fs-hz", "Hz")
    duration = positive_arg(args.duration_s, "--duration-s", "s")
    if not (math.isfinite(args.sf) and args.sf > 0):
        raise InputError(f"--sf = {args.sf}: expected a positive number")
    levels = _levels(args.levels)
    factors = _factors(args.hinf_noise)
    noises = _noises(args.lqg_noise)
    schemes = _items(args.schemes, "--schemes", MECHATRONIC)
    controllers = _items(args.controllers, "--controllers", ("hinf", "lqg"))
    if args.json:
        folder = Path(args.json).resolve().parent
        if not folder.is_dir():
            raise InputError(f"--json {args.json}: its folder does not exist")
        if not os.access(folder, os.W_OK):
            raise InputError(f"--json {args.json}: its folder is not writable")
    config = _config(args, vehicle)
    done = _resumed(args.json, config)
    t = np.arange(int(round((LEAD_IN_S + duration) * fs)) + 1) / fs
    inputs = wheel_inputs(build_track(args, vehicle, t[-1]), v, t, vehicle.axle_x)
    t0 = time.perf_counter()
    print("level: W_act [1/N] and x the factor on the seed's W_n for hinf, the filter's "
          "accelerometer noise [(m/s^2)^2/Hz] for lqg")
    print(f"{'scheme':<22}{'ctrl':<6}{'level':>14}  {'front/centre/band':>17}  {'peak':>6}  "
          f"{'disk':>5}  {'its own':>8}  {'stable car-body mass factors':<44} "
          "stable suspension factors")
    print(f"{'':<42}  {'change % (design model)':>17}  {'kN':>6}  {'alpha':>5}  "
          f"{'poles':>8}")
    shown = [0]

    def keep(records: list[dict]) -> None:
        for rec in records[shown[0]:]:
            print(_row(rec), flush=True)
        shown[0] = len(records)
        if args.json:       # the earlier records this run does not ask for are kept too
            asked = {sweep_key(r) for r in records}
            write_json_atomic(args.json, {
                "command": "railride study load-robustness", "config": config,
                "versions": package_versions(),   # this run's; each record keeps its own
                "records": records + [r for r in done if sweep_key(r) not in asked]})

    with blas_threads(1):
        passive = passive_ride(vehicle, args.carbody, inputs, fs, LEAD_IN_S)
        records = load_robustness_sweep(vehicle, schemes, controllers, levels, args.carbody,
                                        inputs, fs, LEAD_IN_S, passive, args.sf,
                                        args.speed_kmh, done, keep, lqg_noises=tuple(noises),
                                        hinf_noise_factors=tuple(factors))
    groups = [(f"W_act {level:.2g} /N, W_n x{factor:g}: ", "H-infinity",
               [r for r in records if r["controller"] == "hinf" and r["level_per_n"] == level
                and r.get("hinf_noise_factor") == factor])
              for factor in dict.fromkeys(factors) for level in dict.fromkeys(levels)
              if "hinf" in controllers]
    groups += [(f"LQG noise {noise:.2g} (m/s^2)^2/Hz: ", "LQG",
                [r for r in records if r["controller"] == "lqg"
                 and r.get("lqg_measurement_noise") == noise])
               for noise in dict.fromkeys(r.get("lqg_measurement_noise") for r in records
                                          if r["controller"] == "lqg")]
    for head, name, at in groups:
        ok = [r for r in at if _covers(r, REQUIRED_CHANGE)]
        print(f"{head}{len(ok)} of {len(at)} {name} designs stable on their design model "
              f"over +-{100 * REQUIRED_CHANGE:.0f} % car-body mass and suspension")
    if "lqg" in controllers:
        noise, rule = lqg_rule_noise(vehicle, args.carbody, fs, args.speed_kmh)
        at = rule["margins"].get(f"{noise:g}") if rule else None
        print(f"LQG noise rule on the {args.carbody} design model: {noise:.2g} (m/s^2)^2/Hz"
              + ("" if not at else " (disk margins there " + ", ".join(
                  f"{s} {a:.2f}" for s, a in at.items()) + ")"))
    computed = len({sweep_key(r) for r in records} - {sweep_key(r) for r in done})
    print(f"{computed} designs computed in {time.perf_counter() - t0:.0f} s"
          + (f"; wrote {args.json}" if args.json else ""))
    return 0


def _covers(rec: dict, change: float) -> bool:
    from ..validation.load_robustness import record_covers

    return record_covers(rec, change)
