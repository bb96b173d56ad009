"""``railride simulate``: run of the 3-D (Exudyn) vehicle on a track, passive or controlled."""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
import warnings

from ..comfort.ride import carbody_comfort, ride_metrics
from ..errors import InputError, SolverError
from ..results import write_json_atomic
from ..schemes import SCHEME_NAMES as SCHEMES
from ..vehicle import load_vehicle
from .common import (LEAD_IN_S, actuator_level, add_actuator_weight_arg,
                     add_formulation_args, add_hinf_noise_arg, add_track_args,
                     add_vehicle_args, hinf_noise,
                     add_semi_active_design_arg, add_vehicle_formulation_arg,
                     build_track, positive_arg,
                     print_comfort_table, speed_ms, track_metadata)

DEFAULT_DURATION_S = 30.0
CHANNELS = ("vertical", "alignment", "cross_level", "gauge")
CONTROLLED_STEP_S = 1.0e-3
"""Solver step of controlled runs unless ``--step-s`` is given [s] (as the validation)."""


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="run of the 3-D multibody vehicle (Exudyn), passive or "
                                        "with a mechatronic scheme")
    add_vehicle_args(p)
    add_track_args(p, default_duration_s=DEFAULT_DURATION_S)
    p.add_argument("--lead-in-s", type=float, default=LEAD_IN_S,
                   help=f"simulated time before the analysed record [s] (default {LEAD_IN_S:g}; "
                        "the track is faded in over its first 40 %%)")
    p.add_argument("--rigid", action="store_true",
                   help="rigid car body instead of the flexible FE body (FFRF)")
    p.add_argument("--vertical-only", action="store_true",
                   help="apply only the vertical profile (as the 9-DOF model)")
    p.add_argument("--step-s", type=float, default=None,
                   help="solver step [s] (default 0.002, controlled runs 0.001; output at the "
                        "same rate)")
    p.add_argument("--scheme", choices=SCHEMES, default="passive",
                   help="suspension scheme; a mechatronic one gets its controller designed as "
                        "`railride validate` designs it (default passive)")
    p.add_argument("--controller", choices=("hinf", "lqg"), default="hinf",
                   help="controller of a mechatronic scheme (default hinf)")
    p.add_argument("--sf", type=float, default=1.0, help="controller scaling factor SF")
    p.add_argument("--design-model", choices=("matched", "beam", "fe", "rigid", "3d"),
                   default="matched",
                   help="car body of the controller's design model: the simplified model of "
                        "the same vehicle as the 3-D one (matched: fe, or rigid with --rigid; "
                        "default, as railride validate), the seed's Euler beam (beam), "
                        "fe / rigid, or the linearised 3-D vehicle reduced by balanced "
                        "truncation (3d)")
    add_actuator_weight_arg(p)
    add_hinf_noise_arg(p)
    add_formulation_args(p)
    add_vehicle_formulation_arg(p)
    add_semi_active_design_arg(p)
    p.add_argument("--controller-hz", type=float, default=1000.0,
                   help="controller rate [Hz] (a whole number of solver steps per sample)")
    p.add_argument("--sensor", metavar="X,Y", action="append", default=[],
                   help="extra floor acceleration sensor at x, y [m] in the car-body frame "
                        "(x forward from the centre, y left), at floor height; repeatable; "
                        "negative x as --sensor=-3,0.5")
    p.add_argument("--json", metavar="OUT", help="write the results as JSON")
    p.add_argument("--out", metavar="RUN.npz",
                   help="write every signal (names, units) and the run's metadata (.npz)")
    p.add_argument("--csv", metavar="RUN.csv", help="write every signal as a CSV table")
    p.add_argument("--comfort-map", metavar="DIR",
                   help="write the Wk/Wd RMS map of the floor (comfort_map.json, .png) into DIR")
    p.add_argument("--plot", metavar="DIR", help="write PSD plots (PNG) into DIR")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def parse_sensor(text: str) -> tuple[float, float]:
    """``"X,Y"`` [m] -> (x, y); one-line :class:`InputError` otherwise."""
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        x, y = float(parts[0]), float(parts[1])
    except ValueError:
        raise InputError(f"--sensor {text!r}: expected X,Y in metres in the car-body frame, "
                         "e.g. --sensor 5.0,0.8") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InputError(f"--sensor {text!r}: expected finite coordinates [m]")
    return x, y


@contextlib.contextmanager
def one_line_warnings():
    """Warnings printed as one line each (``railride: warning: ...``) on stderr."""
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"railride: warning: {message}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.showwarning = show
        yield


def _design(args: argparse.Namespace, vehicle, hinf_noise_factor: float):
    from ..validation import design_scheme_controller

    track = ({"file": args.track_file} if args.track_file else
             {"psd": args.track_psd or "fra5", "seed": args.seed,
              "band_m": [args.wavelength_min_m, args.wavelength_max_m]})
    return design_scheme_controller(
        vehicle, args.scheme, args.controller, positive_arg(args.sf, "--sf", "-"), track,
        design_speed_kmh=args.speed_kmh, fs_hz=positive_arg(args.controller_hz,
                                                            "--controller-hz", "Hz"),
        design_model=_design_carbody(args),
        actuator_level_per_n=actuator_level(args.actuator_weight),
        hinf_noise_factor=hinf_noise_factor,
        flexible=not args.rigid, carbody_formulation=args.carbody_formulation,
        semi_active_design=args.semi_active_design)


def _stability(args: argparse.Namespace, vehicle, design, speed: float, settings) -> dict:
    """Stability evidence of the designed controller (3-D poles, design-model margin)."""
    from ..carbody_fe import modal_basis
    from ..validation import stability_evidence

    flexible = False if args.rigid else modal_basis(vehicle)
    return stability_evidence(vehicle, flexible, design.matrices, args.scheme, speed,
                              _design_carbody(args), settings).to_dict()


def _unstable_text(stability: dict) -> str:
    bounds = [k for k, b in stability["device_bounds"].items() if not b["stable"]]
    if bounds:
        return "devices as dampers at " + ", ".join(bounds)
    p = stability["three_d"]["unstable"][0]
    return f"{p['f_hz']:.1f} Hz, {p['label']}, growth {p['growth_rate_per_s']:.2g} 1/s"


def _design_carbody(args: argparse.Namespace) -> str:
    from ..validation import design_carbody

    return design_carbody(args.design_model, flexible=not args.rigid)


def _settings(args: argparse.Namespace, controlled: bool):
    from ..fmbs import SolverSettings

    step = args.step_s if args.step_s is not None else (
        CONTROLLED_STEP_S if controlled else SolverSettings().step_s)
    settings = SolverSettings(step_s=positive_arg(step, "--step-s", "s"),
                              carbody_formulation=args.carbody_formulation,
                              suspension_formulation=args.suspension_formulation,
                              vehicle_formulation=args.vehicle_formulation)
    if controlled:
        ratio = 1.0 / (args.controller_hz * settings.step_s)
        if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise InputError(f"--step-s {settings.step_s:g} s and --controller-hz "
                             f"{args.controller_hz:g}: expected the controller period to be a "
                             "whole number of solver steps")
    return settings


def run(args: argparse.Namespace) -> int:
    with one_line_warnings():
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from ..fmbs import simulate_track
    from ..fmbs.sensors import device_force_summary, floor_points

    vehicle = load_vehicle(args.vehicle)
    v = speed_ms(args)
    duration = positive_arg(args.duration_s, "--duration-s", "s")
    lead_in = positive_arg(args.lead_in_s, "--lead-in-s", "s")
    noise_factor = hinf_noise(args.hinf_noise)      # a bad value fails before any work
    sensors = [parse_sensor(s) for s in args.sensor]
    floor_points(vehicle, sensors)          # off-floor points fail before any work
    controlled = args.scheme != "passive"
    settings = _settings(args, controlled)
    run_time = lead_in + duration
    # a synthetic track at least as long as its longest wavelength (short runs)
    track = build_track(args, vehicle, max(run_time, args.wavelength_max_m / v))
    channels = ("vertical",) if args.vertical_only else CHANNELS
    design = _design(args, vehicle, noise_factor) if controlled else None
    meta = {"speed_kmh": args.speed_kmh, "scheme": args.scheme, **track_metadata(args)}
    stability = None
    if design is not None:
        meta["controller"] = design.to_dict()
        stability = _stability(args, vehicle, design, v, settings)
        if not stability["stable"]:
            warnings.warn(f"the controller's loop with the linearised 3-D vehicle is unstable "
                          f"({_unstable_text(stability)}); the run may diverge")
    try:
        result = simulate_track(vehicle, track, v, duration, lead_in_s=lead_in,
                                channels=channels, flexible=not args.rigid, settings=settings,
                                actuators=None if design is None else design.actuators,
                                progress=not args.no_progress, metadata=meta,
                                floor_sensors=sensors)
    except SolverError:
        raise
    except RuntimeError as exc:
        raise SolverError(f"3-D simulation failed: {exc}") from None
    metrics = ride_metrics(result)
    m, d = result.metadata, result.diagnostics     # model description, run diagnostics
    lat = d.lateral
    body = "rigid" if args.rigid else f"flexible ({m['n_flexible_modes']} modes)"
    what = "passive" if design is None else (
        f"{args.scheme} ({args.controller} SF {args.sf:g}, {_design_carbody(args)} design model)")
    print(f"3-D run, {what}: {vehicle.name}, {body} car body, {args.speed_kmh:g} km/h, "
          f"{duration:g} s, track {track.source}")
    print_comfort_table(metrics)
    loads = d.static_wheel_loads_n
    print("static wheel loads [kN]: " + "  ".join(f"{k} {val / 1e3:.2f}" for k, val in
                                                   loads.items()))
    print(f"min wheel load {d.min_wheel_load_n / 1e3:.2f} kN; realtime factor "
          f"{d.realtime_factor:.2f} ({d.steps_per_s:.0f} steps/s)")
    print(f"lateral: max excursion {lat.max_lateral_excursion_m * 1e3:.1f} mm, flange contact "
          f"{100 * lat.flange_contact_share:.1f} % of the time (any wheel), max Y/Q "
          f"{lat.y_over_q_max:.2f} (Nadal limit {lat.validity.nadal_limit:.2f})")
    forces = device_force_summary(result)
    if forces:
        print("device forces [kN]: " + "  ".join(
            f"{d} peak {forces['peak_n'][d] / 1e3:.2f} RMS {forces['rms_n'][d] / 1e3:.2f}"
            for d in forces["peak_n"]))
    comfort_map = _comfort_map(args, vehicle, result, what) if args.comfort_map else None
    if args.json:
        out = {"speed_kmh": args.speed_kmh, **metrics.to_dict(),
               "comfort": carbody_comfort(result).to_dict(),
               "wheel_loads_n": loads,
               "vehicle_mass_kg": m["vehicle_mass_kg"],
               "realtime_factor": d.realtime_factor,
               "n_flexible_modes": m["n_flexible_modes"],
               "min_wheel_load_n": d.min_wheel_load_n,
               "contact_lost": d.contact.to_dict(),
               **lat.to_dict(),
               "duration_s": duration, "lead_in_s": LEAD_IN_S, "channels": list(channels),
               "seed": None if args.track_file else args.seed, **track_metadata(args),
               "carbody": {k: val for k, val in m["carbody"].items() if k != "modes"},
               "contact_model": m["contact_model"],
               "solver": {**m["solver"], **d.timing(),
                          "linear_suspension": m.get("linear_suspension"),
                          "linearised": m.get("linearised")},
               "versions": m["versions"]}
        out.update({"lead_in_s": lead_in, "scheme": args.scheme,
                    "floor_sensors": d.floor_sensors,
                    "controller": None if design is None else design.to_dict(),
                    "stability": stability,
                    "device_forces": forces or None, "actuators": m["actuators"]})
        if comfort_map is not None:
            out["comfort_map"] = {"worst": comfort_map.worst, "sensors": comfort_map.sensors}
        write_json_atomic(args.json, out)
    if args.out:
        result.save(args.out)
        print(f"wrote {args.out} ({len(result.signals)} signals, {len(result.time_s)} samples)")
    if args.csv:
        result.save_csv(args.csv)
        print(f"wrote {args.csv}")
    if args.plot:
        from ..plotting.psd import plot_acceleration_psds

        for path in plot_acceleration_psds(result, args.plot, title=f"3-D {what} ({body}), "
                                           f"{args.speed_kmh:g} km/h"):
            print(f"wrote {path}")
    return 0


def _comfort_map(args: argparse.Namespace, vehicle, result, what: str):
    """Compute, write (JSON + PNG) and print the floor comfort map."""
    from pathlib import Path

    from ..fmbs.floor_map import floor_comfort_map, floor_geometry
    from ..plotting.comfort_map import plot_comfort_map

    cmap = floor_comfort_map(result, floor_geometry(vehicle, result))
    out = Path(args.comfort_map)
    data = cmap.to_dict()
    data["run"] = {k: result.metadata.get(k) for k in ("scheme", "speed_kmh", "track",
                                                       "vehicle", "n_flexible_modes")}
    write_json_atomic(out / "comfort_map.json", data)
    png = plot_comfort_map(data, out / "comfort_map.png",
                           title=f"{what}, {args.speed_kmh:g} km/h")
    w = cmap.worst["vertical"]
    print(f"comfort map: worst Wk RMS {w['rms_m_s2']:.3f} m/s^2 at x = {w['x_m']:.2f} m, "
          f"y = {w['y_m']:.2f} m; wrote {out / 'comfort_map.json'}, {png}")
    return cmap
