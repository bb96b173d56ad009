"""What the semi-active device costs each semi-active design, on its 9-DOF design model.

For every semi-active scheme, controller, design rule and SF level, runs the design four
ways (:mod:`railride.validation.semi_active_limits`: its own linear loop, the valve, the
valve without ``d_max``, without ``d_min``) over an FRA 5 record at 120 km/h, 1 kHz, and
prints the Wk RMS change at front / centre and the centre's 8.5-9.5 Hz band change
against the passive car, with the share of the linear loop's device power that pushes,
and the share of the passive centre's weighted variance in the bending band.
The designs are made as the validation makes them (their own 100 s design record, FRA 5
seed 1); the evaluation record is another one (``--seed``, default 2).

Run: ``python tools/semi_active_limits.py [--carbody fe|beam] [--sf 0.3,1,3]
[--controllers hinf,lqg] [--rules about-passive,clipped-active] [--duration-s 60]
[--seed 2] [--json OUT]``
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from railride.control._threads import blas_threads
from railride.errors import InputError
from railride.results import package_versions, write_json_atomic
from railride.track import Irregularity, wheel_inputs
from railride.validation.semi_active_limits import RUNS, device_cost
from railride.vehicle import load_vehicle

FS_HZ = 1000.0
SPEED_KMH = 120.0
LEAD_IN_S = 3.0
SCHEMES = ("semi-active-secondary", "semi-active-primary")


def _list(text: str, name: str, allowed: tuple[str, ...] | None = None) -> list[str]:
    items = [s.strip() for s in text.split(",") if s.strip()]
    if not items or (allowed and any(s not in allowed for s in items)):
        raise InputError(f"{name} {text!r}: expected a comma-separated list"
                         + (f" of {', '.join(allowed)}" if allowed else ""))
    return items


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--carbody", choices=("fe", "beam"), default="fe")
    ap.add_argument("--sf", default="0.3,1,3", help="SF levels, comma-separated")
    ap.add_argument("--controllers", default="hinf,lqg")
    ap.add_argument("--rules", default="about-passive,clipped-active")
    ap.add_argument("--duration-s", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--json", default=None, help="write the records as JSON")
    args = ap.parse_args(argv)
    try:
        sfs = [float(s) for s in _list(args.sf, "--sf")]
        if not all(np.isfinite(s) and s > 0 for s in sfs):
            raise InputError(f"--sf {args.sf!r}: expected positive numbers")
        controllers = _list(args.controllers, "--controllers", ("hinf", "lqg"))
        rules = _list(args.rules, "--rules", ("about-passive", "clipped-active"))
        if not (np.isfinite(args.duration_s) and args.duration_s > 0):
            raise InputError(f"--duration-s {args.duration_s!r}: expected a positive number")
    except (InputError, ValueError) as exc:
        print(f"semi_active_limits: error: {exc}", file=sys.stderr)
        return 2
    vehicle = load_vehicle()
    v = SPEED_KMH / 3.6
    t = np.arange(int(round((LEAD_IN_S + args.duration_s) * FS_HZ)) + 1) / FS_HZ
    irr = Irregularity.from_spectrum("fra5", length_m=v * t[-1] + 40.0, seed_or_rng=args.seed)
    inputs = wheel_inputs(irr, v, t, vehicle.axle_x)
    records = []
    t0 = time.perf_counter()
    print(f"{'scheme':22s} {'ctrl':5s} {'rule':15s} {'SF':>4s}  push  "
          + "  ".join(f"{r:>22s}" for r in RUNS))
    print(" " * 57 + "  ".join(f"{'front/centre/band %':>22s}" for _ in RUNS))
    with blas_threads(1):
        for scheme in SCHEMES:
            for controller in controllers:
                for rule in rules:
                    for sf in sfs:
                        c = device_cost(vehicle, scheme, controller, sf, rule, args.carbody,
                                        inputs, FS_HZ, LEAD_IN_S)
                        records.append(c.to_dict())
                        cells = [c.failures[r] if f is None else
                                 f"{100 * f.change_wk['front']:+6.1f}/"
                                 f"{100 * f.change_wk['centre']:+6.1f}/"
                                 f"{100 * f.change_band['centre']:+6.1f}"
                                 for r, f in c.runs.items()]
                        print(f"{scheme:22s} {controller:5s} {rule:15s} {sf:4g} "
                              f"{100 * c.pushing_power_share:4.0f}%  "
                              + "  ".join(f"{x:>22s}" for x in cells), flush=True)
    if records:
        c = records[0]
        print(f"passive car: Wk {c['passive_rms_wk']['front']:.3f} / "
              f"{c['passive_rms_wk']['centre']:.3f} m/s^2 (front / centre), centre's "
              f"8.5-9.5 Hz band {c['passive_rms_band']['centre']:.3f} m/s^2: "
              f"{100 * c['band_share_centre']:.0f} % of its weighted variance")
    out = {"model": f"9-DOF, car body {args.carbody}",
           "track": {"psd": "fra5", "seed": args.seed, "duration_s": args.duration_s,
                     "lead_in_s": LEAD_IN_S},
           "speed_kmh": SPEED_KMH, "fs_hz": FS_HZ, "runs": list(RUNS),
           "versions": package_versions(), "wall_time_s": time.perf_counter() - t0,
           "records": records}
    if args.json:
        write_json_atomic(args.json, out)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
