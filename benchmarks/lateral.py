"""Benchmark: lateral behaviour of the 3-D vehicle with the profile geometry and flange.

In one process, on the rigid car body (the lateral figures and the contact's effect on the
vertical comfort are what is measured; the rigid body keeps the 16 runs to minutes):

1. excursion: FRA 5 and ORE high (all four irregularity channels, seed 1) at 80-140 km/h:
   the largest lateral excursion of the wheelsets (at their lowest points) against the
   flange clearance plus the flange deflection at Nadal's limit, flange-contact share,
   Y/Q, the validity verdict; the same runs with the contact of earlier versions (pure
   cone, no flange, :func:`railride.fmbs.flange.pure_cone_vehicle`) and the change of the
   vertical Wk RMS (front/centre/rear) between the two;
2. stability: the linear critical speed (rigid body, ``railride eigen --speeds``' sweep)
   and disturbance runs on a perfect track at 0.95 and 1.05 times it (envelope growth
   rate of the wheelsets' lateral motion: negative = decay);
3. timing: steps per second with and without the flange (medians of interleaved runs);
4. conicity: the critical speed of copies of the vehicle file with equivalent conicity
   0.05, 0.15 and 0.30 (written to a temporary folder and read back with load_vehicle).

``--baseline-only`` runs part 1 with the installed package's own contact only (for the
same script on an earlier version of the code: its numbers are those of the pure cone).

Usage: ``python benchmarks/lateral.py [--duration-s 10] [--speeds 80,100,120,140]
[--flexible --excursion-only --tracks fra5 --speeds 120]``
Prints JSON.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from railride.comfort.ride import ride_metrics
from railride.fmbs import simulate_track
from railride.results import package_versions
from railride.track import Irregularity
from railride.vehicle import default_vehicle_text, load_vehicle

POSITIONS = ("front", "centre", "rear")
LATERAL = ("max_lateral_excursion_m", "max_axle_lateral_excursion_m", "flange_contact_share",
           "y_over_q_max", "max_flange_deflection_m")


def run(vehicle, track, speed_kmh, duration, lead_in, flexible=False):
    v = speed_kmh / 3.6
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        r = simulate_track(vehicle, track, v, duration, lead_in_s=lead_in, flexible=flexible)
    m = r.metadata
    out = {"rms_wk": {p: ride_metrics(r).rms_wk[p] for p in POSITIONS},
           "wall_time_s": time.perf_counter() - t0, "steps_per_s": m["steps_per_s"],
           "contact_lost": m["contact"]["lost"],
           "warnings": [str(w.message)[:200] for w in caught]}
    for k in LATERAL:
        if k in m:
            out[k] = m[k]
    if "max_lateral_excursion_m" not in m:      # an earlier version: axle centre only
        out["max_axle_lateral_excursion_m"] = m["max_lateral_wheelset_displacement_m"]
    if "validity" in m:
        out["validity"] = {k: m["validity"][k] for k in ("valid", "reasons",
                                                          "excursion_limit_m",
                                                          "flange_deflection_limit_m",
                                                          "nadal_limit")}
    return out


def excursion_part(args, vehicle, cone):
    rows = []
    for name in args.tracks.split(","):
        for kmh in (float(s) for s in args.speeds.split(",")):
            v = kmh / 3.6
            span = max(vehicle.axle_x) - min(vehicle.axle_x)
            track = Irregularity.from_spectrum(name, length_m=v * (args.lead_in_s + args.duration_s)
                                               + span + 10.0, seed_or_rng=args.seed)
            row = {"track": name, "speed_kmh": kmh,
                   "new": run(vehicle, track, kmh, args.duration_s, args.lead_in_s,
                              args.flexible)}
            if cone is not None:
                row["pure_cone"] = run(cone, track, kmh, args.duration_s, args.lead_in_s,
                                       args.flexible)
                row["wk_change_pct"] = {p: 100 * (row["new"]["rms_wk"][p]
                                                  / row["pure_cone"]["rms_wk"][p] - 1)
                                        for p in POSITIONS}
            rows.append(row)
            print(f"done: {name} {kmh:g} km/h", file=sys.stderr, flush=True)
    return rows


def timing_part(vehicle, cone, repeats, duration=5.0, lead_in=2.0):
    """Steps per second of the same run with and without the flange (interleaved, medians)."""
    v = 120.0 / 3.6
    track = Irregularity.from_spectrum("fra5", length_m=v * (duration + lead_in) + 40.0,
                                       seed_or_rng=1)
    rates = {"new": [], "pure_cone": []}
    for _ in range(repeats):
        for key, veh in (("new", vehicle), ("pure_cone", cone)):
            rates[key].append(run(veh, track, 120.0, duration, lead_in)["steps_per_s"])
    med = {k: float(np.median(x)) for k, x in rates.items()}
    return {"case": "fra5, 120 km/h, 7 s, rigid", "repeats": repeats, "steps_per_s": rates,
            "median_steps_per_s": med, "ratio_new_over_pure_cone": med["new"] / med["pure_cone"]}


def stability_part(vehicle, duration):
    from railride.fmbs.stability import disturbance_run, growth_rate, stability_sweep

    sweep = stability_sweep(vehicle, np.arange(40.0, 301.0, 10.0))
    vc = sweep.critical_speed_kmh
    checks = {}
    for factor in (0.95, 1.05):
        t, y = disturbance_run(vehicle, factor * vc / 3.6, duration_s=duration)
        checks[f"{factor:.2f}"] = {"speed_kmh": factor * vc, "growth_rate_per_s": growth_rate(t, y),
                                   "max_lateral_m": float(np.max(np.abs(y)))}
    return {"sweep": sweep.to_dict(), "time_runs": checks,
            "confirmed": (checks["0.95"]["growth_rate_per_s"] < 0
                          < checks["1.05"]["growth_rate_per_s"])}


def conicity_part():
    from railride.fmbs.stability import stability_sweep

    text = default_vehicle_text()
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for lam in (0.05, 0.15, 0.30):
            copy = re.sub(r"(?m)^equivalent_conicity = [0-9.]+", f"equivalent_conicity = {lam}",
                          text)
            path = Path(tmp) / f"vehicle_conicity_{lam}.toml"
            path.write_text(copy)
            sweep = stability_sweep(load_vehicle(path), np.arange(40.0, 601.0, 10.0))
            out[f"{lam}"] = {"critical_speed_kmh": sweep.critical_speed_kmh,
                             "kinematic_wavelength_m": sweep.kinematic.get("wavelength_m"),
                             "klingel_wavelength_m": sweep.kinematic["klingel_wavelength_m"]}
    vals = [out[k]["critical_speed_kmh"] for k in ("0.05", "0.15", "0.3")]
    return {"critical_speed_kmh_by_conicity": out,
            "falls_with_conicity": all(v is not None for v in vals) and vals[0] > vals[1] > vals[2]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=10.0)
    ap.add_argument("--lead-in-s", type=float, default=5.0)
    ap.add_argument("--speeds", default="80,100,120,140")
    ap.add_argument("--tracks", default="fra5,ore-high")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--stability-duration-s", type=float, default=10.0)
    ap.add_argument("--baseline-only", action="store_true")
    ap.add_argument("--flexible", action="store_true",
                    help="part 1 with the FE car body (slower) instead of the rigid one")
    ap.add_argument("--excursion-only", action="store_true", help="part 1 only")
    ap.add_argument("--timing-repeats", type=int, default=3,
                    help="runs per variant for the speed comparison (0: skip)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    vehicle = load_vehicle()
    out = {"carbody": "flexible" if args.flexible else "rigid", "duration_s": args.duration_s,
           "lead_in_s": args.lead_in_s,
           "seed": args.seed, "channels": "vertical, alignment, cross_level, gauge"}
    if args.baseline_only:
        out["excursion"] = excursion_part(args, vehicle, None)
    else:
        from railride.fmbs.flange import pure_cone_vehicle

        rows = excursion_part(args, vehicle, pure_cone_vehicle(vehicle))
        out["excursion"] = rows
        out["summary"] = {
            "all_within_clearance_plus_flange_deflection": all(
                r["new"]["max_lateral_excursion_m"] <= r["new"]["validity"]["excursion_limit_m"]
                for r in rows),
            "all_valid": all(r["new"]["validity"]["valid"] for r in rows),
            "max_excursion_m": max(r["new"]["max_lateral_excursion_m"] for r in rows),
            "excursion_limit_m": rows[0]["new"]["validity"]["excursion_limit_m"],
            "max_abs_wk_change_pct": max(abs(x) for r in rows for x in r["wk_change_pct"].values()),
            "pure_cone_max_axle_excursion_m": max(r["pure_cone"]["max_axle_lateral_excursion_m"]
                                                  for r in rows)}
        if not args.excursion_only:
            if args.timing_repeats > 0:
                out["timing"] = timing_part(vehicle, pure_cone_vehicle(vehicle),
                                            args.timing_repeats)
            out["stability"] = stability_part(vehicle, args.stability_duration_s)
            out["conicity"] = conicity_part()
    out["wall_time_s"] = time.perf_counter() - t0
    out["versions"] = package_versions()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
