"""``railride ninedof``: passive 9-DOF run on a track, comfort table and eigenfrequencies."""

from __future__ import annotations

import argparse

import numpy as np

from ..comfort.ride import ride_metrics
from ..ninedof import NineDofModel, eigenmodes, parameters_from_vehicle
from ..ninedof.parameters import PARAMETER_UNITS
from ..ninedof.run import simulate_passive
from ..errors import InputError
from ..results import write_json_atomic
from ..track import wheel_inputs
from ..vehicle import load_vehicle
from .common import (LEAD_IN_S, add_carbody_args, add_track_args, add_vehicle_args,
                     build_track, carbody_choice, positive_arg, print_comfort_table, speed_ms,
                     track_metadata)


MIN_FS_HZ = 100.0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ninedof", help="passive run of the simplified 9-DOF vertical model")
    add_vehicle_args(p)
    add_track_args(p, default_duration_s=100.0)
    p.add_argument("--fs-hz", type=float, default=1000.0, help="sample rate [Hz]")
    add_carbody_args(p)
    p.add_argument("--json", metavar="OUT", help="write the results as JSON")
    p.add_argument("--plot", metavar="DIR", help="write PSD plots (PNG) into DIR")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    vehicle = load_vehicle(args.vehicle)
    v = speed_ms(args)
    fs = positive_arg(args.fs_hz, "--fs-hz", "Hz")
    if fs < MIN_FS_HZ:
        raise InputError(f"--fs-hz = {fs:g}: expected at least {MIN_FS_HZ:g} Hz (the comfort "
                         f"weightings and PSDs are evaluated up to 30 Hz)")
    duration = positive_arg(args.duration_s, "--duration-s", "s")
    run_time = LEAD_IN_S + duration
    track = build_track(args, vehicle, run_time)
    t = np.arange(int(round(run_time * fs)) + 1) / fs
    inputs = wheel_inputs(track, v, t, vehicle.axle_x)
    meta = {"speed_kmh": args.speed_kmh, **track_metadata(args)}
    carbody, fmax = carbody_choice(args)
    result = simulate_passive(vehicle, inputs.displacement, inputs.velocity, fs,
                              lead_in_s=LEAD_IN_S, metadata=meta, carbody=carbody,
                              fmax_hz=fmax)
    metrics = ride_metrics(result)
    params = parameters_from_vehicle(vehicle, "passive", carbody, fmax)
    modes = eigenmodes(NineDofModel.from_parameters(params))

    print(f"9-DOF passive run ({carbody} car body, {params.n_bending} flexible modes): "
          f"{vehicle.name}, {args.speed_kmh:g} km/h, {duration:g} s, track {track.source}")
    print_comfort_table(metrics)
    print("eigenmodes:")
    for m in modes:
        print(f"  {m.f_hz:8.3f} Hz  zeta {m.zeta:6.3f}  {m.label}")

    if args.json:
        out = {"speed_kmh": args.speed_kmh, **metrics.to_dict(),
               "eigen": [m.to_dict() for m in modes],
               "carbody": carbody,
               "carbody_modes": [m.to_dict() for m in params.modes],
               "parameters": result.metadata["parameters"],
               "parameter_units": PARAMETER_UNITS,
               "duration_s": duration, "fs_hz": fs,
               "seed": None if args.track_file else args.seed,
               **track_metadata(args),
               "solver": result.metadata["solver"],
               "versions": result.metadata["versions"]}
        write_json_atomic(args.json, out)
    if args.plot:
        from ..plotting.psd import plot_acceleration_psds

        for path in plot_acceleration_psds(result, args.plot, title=f"9-DOF passive, "
                                           f"{args.speed_kmh:g} km/h"):
            print(f"wrote {path}")
    return 0
