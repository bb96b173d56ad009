"""Passive 3-D model against the simplified models: one-third-octave agreement below 15 Hz.

Runs the passive 3-D vehicle (rigid and FFRF car body) and the simplified vertical model
with the seed's beam car body, the FE-matched one and the rigid one on the same vertical
track, and prints the RMS band difference [dB] (0.5-15 Hz, front and centre) and Wk RMS
of every pair as JSON. Options: ``--duration-s``, ``--speed-kmh``, ``--vehicle FILE``,
``--rigid-only``, ``--variant KEY=VALUE`` (e.g. ``secondary.traction_link_bushing_stiffness=1``
to see what one element does; dotted keys of the vehicle file, numbers, or ``none`` to
drop an optional check such as ``carbody.mass``).

    python benchmarks/agreement.py --duration-s 30
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np

from railride.schemes import PASSIVE
from railride.validation import Case, TrackSpec, ValidationSetup, compare_spectra, make_options
from railride.validation._fmbs_cases import run_fmbs_case, run_ninedof_case
from railride.vehicle import load_vehicle, vehicle_from_dict


def _with(vehicle, assignments):
    d = vehicle.to_dict()
    for a in assignments:
        key, value = a.split("=", 1)
        *path, last = key.split(".")
        t = d
        for p in path:
            t = t[p]
        t[last] = None if value == "none" else int(value) if value.lstrip("-").isdigit() \
            else float(value)
    return vehicle_from_dict(d, "<variant>")


def _db(rec_a: dict, rec_b: dict) -> dict:
    pa, pb = rec_a["psd"], rec_b["psd"]
    f = np.asarray(pa["f_hz"])
    return {p: round(compare_spectra(f, np.asarray(pa[p]),
                                     np.interp(f, pb["f_hz"], pb[p])).rms_db, 3)
            for p in ("front", "centre")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=30.0)
    ap.add_argument("--speed-kmh", type=float, default=120.0)
    ap.add_argument("--vehicle", default=None)
    ap.add_argument("--rigid-only", action="store_true")
    ap.add_argument("--variant", action="append", default=[])
    args = ap.parse_args()
    vehicle = _with(load_vehicle(args.vehicle), args.variant)
    def setup(flexible: bool = True) -> ValidationSetup:
        return ValidationSetup(TrackSpec("fra5", 1, (1.0, 150.0)), lead_in_s=5.0,
                               duration_s=args.duration_s, fs_hz=1000.0, fmbs_step_s=1e-3,
                               flexible=flexible, design_speed_kmh=args.speed_kmh)

    out = {"duration_s": args.duration_s, "speed_kmh": args.speed_kmh,
           "variant": args.variant, "pairs": {}}
    simplified = {c: run_ninedof_case(Case("benchmark", "ninedof", vehicle, PASSIVE, setup(),
                                           speed_kmh=args.speed_kmh,
                                           options=make_options(carbody=c)))
                  for c in ("beam", "fe", "rigid")}
    for flexible in ((False,) if args.rigid_only else (False, True)):
        t0 = time.perf_counter()
        rec = run_fmbs_case(Case("benchmark", "speed", vehicle, PASSIVE, setup(flexible),
                                 speed_kmh=args.speed_kmh))
        name = "fmbs_flexible" if flexible else "fmbs_rigid"
        out[name] = {"rms_wk": rec["rms_wk"], "wall_s": round(time.perf_counter() - t0, 1)}
        partners = ("fe", "beam") if flexible else ("rigid",)
        for c in partners:
            out["pairs"][f"{name} vs {c}"] = _db(rec, simplified[c])
    out["simplified_rms_wk"] = {c: r["rms_wk"] for c, r in simplified.items()}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
