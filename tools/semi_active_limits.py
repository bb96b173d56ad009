"""What the semi-active device costs each semi-active design, on its 9-DOF design model.

For every semi-active scheme, controller, design rule and SF level (at one level of the
H-infinity force weight, ``--actuator-weight``), runs the design five
ways (:mod:`railride.validation.semi_active_limits`: its own linear loop, the valve, the
valve with three times ``d_max``, without ``d_min``, with both) over an FRA 5 record at
120 km/h, 1 kHz, and prints the Wk RMS change at front / centre and the centre's
8.5-9.5 Hz band change against the passive car, with the shares of the linear loop's
device power that push and that exceed ``d_max``, and the share of the passive centre's
weighted variance in the bending band. The designs are made as the validation makes them
(their own 100 s design record, FRA 5 seed 1); the evaluation record is another one
(``--seed``, default 2).

Run: ``python tools/semi_active_limits.py [--carbody fe|beam] [--sf 0.3,1,3]
[--controllers hinf,lqg] [--rules about-passive,clipped-active] [--duration-s 60]
[--seed 2] [--actuator-weight table2|force|PER_N] [--hinf-noise rule|seed|X] [--json OUT]``
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from railride.cli.common import actuator_level, add_hinf_noise_arg, hinf_noise
from railride.control._threads import blas_threads
from railride.errors import InputError, RailrideError
from railride.results import package_versions, write_json_atomic
from railride.track import Irregularity, wheel_inputs
from railride.validation.semi_active_limits import (RELAXED_D_MAX, RELAXED_D_MIN, RUNS,
                                                    device_cost, passive_ride)
from railride.vehicle import load_vehicle

FS_HZ = 1000.0
SPEED_KMH = 120.0
LEAD_IN_S = 3.0
LONGEST_WAVELENGTH_M = 150.0    # the synthetic track's default band ends here
SCHEMES = ("semi-active-secondary", "semi-active-primary")
PROG = "semi_active_limits"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:     # one line, no usage block
        print(f"{PROG}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _list(text: str, name: str, allowed: tuple[str, ...] | None = None) -> list[str]:
    items = [s.strip() for s in text.split(",") if s.strip()]
    if not items or (allowed and any(s not in allowed for s in items)):
        raise InputError(f"{name} {text!r}: expected a comma-separated list"
                         + (f" of {', '.join(allowed)}" if allowed else ""))
    return items


def _sf_levels(text: str) -> list[float]:
    try:
        sfs = [float(s) for s in _list(text, "--sf")]
    except ValueError as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"--sf {text!r}: expected comma-separated numbers") from None
    if not all(math.isfinite(s) and s > 0 for s in sfs):
        raise InputError(f"--sf {text!r}: expected positive numbers")
    return sfs


def _check(args: argparse.Namespace) -> tuple[list[float], list[str], list[str]]:
    sfs = _sf_levels(args.sf)
    controllers = _list(args.controllers, "--controllers", ("hinf", "lqg"))
    rules = _list(args.rules, "--rules", ("about-passive", "clipped-active"))
    shortest = LONGEST_WAVELENGTH_M / (SPEED_KMH / 3.6)
    if not (math.isfinite(args.duration_s) and args.duration_s >= shortest):
        raise InputError(f"--duration-s {args.duration_s!r}: expected at least "
                         f"{shortest:.1f} s (the track's longest wavelength at "
                         f"{SPEED_KMH:g} km/h)")
    if args.seed < 0:
        raise InputError(f"--seed {args.seed}: expected a number >= 0")
    if args.json and not Path(args.json).resolve().parent.is_dir():
        raise InputError(f"--json {args.json}: its folder does not exist")
    args.level_per_n = actuator_level(args.actuator_weight)
    args.noise_factor = hinf_noise(args.hinf_noise)
    return sfs, controllers, rules


def _cells(c) -> list[str]:
    return [c.failures[r] if f is None else
            f"{100 * f.change_wk['front']:+6.1f}/{100 * f.change_wk['centre']:+6.1f}/"
            f"{100 * f.change_band['centre']:+6.1f}" for r, f in c.runs.items()]


def _share(x: float) -> str:
    return f"{100 * x:4.0f}%" if math.isfinite(x) else "   - "


def _sweep(args, sfs, controllers, rules) -> dict:
    vehicle = load_vehicle()
    v = SPEED_KMH / 3.6
    t = np.arange(int(round((LEAD_IN_S + args.duration_s) * FS_HZ)) + 1) / FS_HZ
    irr = Irregularity.from_spectrum("fra5", length_m=v * t[-1] + 40.0, seed_or_rng=args.seed)
    inputs = wheel_inputs(irr, v, t, vehicle.axle_x)
    records = []
    t0 = time.perf_counter()
    print(f"{'scheme':22s} {'ctrl':5s} {'rule':15s} {'SF':>4s}  push  >max  "
          + "  ".join(f"{r:>22s}" for r in RUNS))
    print(" " * 63 + "  ".join(f"{'front/centre/band %':>22s}" for _ in RUNS))
    with blas_threads(1):
        passive = passive_ride(vehicle, args.carbody, inputs, FS_HZ, LEAD_IN_S)
        for scheme in SCHEMES:
            for controller in controllers:
                for rule in rules:
                    for sf in sfs:
                        c = device_cost(vehicle, scheme, controller, sf, rule, args.carbody,
                                        inputs, FS_HZ, LEAD_IN_S, passive, args.level_per_n,
                                        args.noise_factor)
                        records.append(c.to_dict())
                        print(f"{scheme:22s} {controller:5s} {rule:15s} {sf:4g} "
                              f"{_share(c.pushing_power_share)} "
                              f"{_share(c.over_d_max_power_share)}  "
                              + "  ".join(f"{x:>22s}" for x in _cells(c)), flush=True)
    for r in records:
        d = r["design"]
        if r["failures"] and d.get("controller_unstable_poles"):
            print(f"{r['scheme']} {r['controller']} {r['rule']} SF {r['sf']:g}: "
                  f"{', '.join(sorted(set(r['failures'].values())))}; its controller is "
                  f"unstable on its own ({d['controller_unstable_poles']} poles, growing "
                  f"at up to {d['controller_growth_per_s']:.3g} 1/s)")
    c = records[0]
    print(f"passive car: Wk {c['passive_rms_wk']['front']:.3f} / "
          f"{c['passive_rms_wk']['centre']:.3f} m/s^2 (front / centre), centre's 8.5-9.5 Hz "
          f"band {c['passive_rms_band']['centre']:.3f} m/s^2: "
          f"{100 * c['band_share_centre']:.0f} % of its weighted variance")
    return {"command": [PROG] + list(sys.argv[1:]), "vehicle": vehicle.name,
            "model": f"9-DOF, car body {args.carbody}",
            "track": {"psd": "fra5", "seed": args.seed, "duration_s": args.duration_s,
                      "lead_in_s": LEAD_IN_S},
            "speed_kmh": SPEED_KMH, "fs_hz": FS_HZ, "runs": list(RUNS),
            "actuator_level_per_n": args.level_per_n, "hinf_noise_factor": args.noise_factor,
            "relaxed": {"d_max_factor": RELAXED_D_MAX, "d_min_ns_per_m": RELAXED_D_MIN},
            "versions": package_versions(), "wall_time_s": time.perf_counter() - t0,
            "records": records}


def main(argv: list[str] | None = None) -> int:
    """Run the sweep (module docstring); exit status 0, or a railride error's status."""
    ap = _Parser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("--carbody", choices=("fe", "beam"), default="fe")
    ap.add_argument("--sf", default="0.3,1,3", help="SF levels, comma-separated")
    ap.add_argument("--controllers", default="hinf,lqg")
    ap.add_argument("--rules", default="about-passive,clipped-active")
    ap.add_argument("--duration-s", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--actuator-weight", default="table2",
                    help="level of the H-infinity force weight: table2, force or [1/N]")
    add_hinf_noise_arg(ap)
    ap.add_argument("--json", default=None, help="write the records as JSON")
    args = ap.parse_args(argv)
    try:
        out = _sweep(args, *_check(args))
        if args.json:
            write_json_atomic(args.json, out)
            print(f"wrote {args.json}")
    except RailrideError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return exc.exit_status
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
