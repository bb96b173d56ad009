"""``railride eigen``: modes of the linearised 3-D vehicle beside its simplified model's
(the FE-matched one by default, the seed's beam with ``--partner beam``; ``--scheme``: a
mechatronic stage with its controller off in both), or
(``--speeds START:STOP:STEP``) its linear lateral stability against speed."""

from __future__ import annotations

import argparse
import math

from ..errors import InputError, SolverError
from ..schemes import SCHEME_NAMES
from ..results import package_versions, write_json_atomic
from ..vehicle import load_vehicle
from .common import add_vehicle_args, positive_arg, speed_ms


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("eigen", help="eigenmodes of the 3-D vehicle (Exudyn) beside its "
                                     "simplified model's")
    add_vehicle_args(p)
    p.add_argument("--speed-kmh", type=float, default=120.0,
                   help="running speed [km/h] (the creep forces depend on it)")
    p.add_argument("--rigid", action="store_true", help="rigid car body instead of the FE body")
    p.add_argument("--f-max-hz", type=float, default=None,
                   help="highest frequency listed [Hz] (default 30; with --speeds 15)")
    p.add_argument("--speeds", metavar="START:STOP:STEP", default=None,
                   help="sweep the speed [km/h]: least damping ratio of the lateral modes "
                        "and the linear critical speed (rigid car body unless --flexible)")
    p.add_argument("--flexible", action="store_true",
                   help="with --speeds: the FE car body (slower) instead of the rigid one")
    p.add_argument("--plot", metavar="PNG", help="with --speeds: write the damping plot")
    p.add_argument("--json", metavar="OUT", help="write the modes as JSON")
    p.add_argument("--scheme", default="passive", choices=SCHEME_NAMES,
                   help="passive, or a mechatronic scheme with its controller off: the "
                        "stage keeps only its residual damping in both models (the plant its "
                        "controller is designed on)")
    p.add_argument("--partner", default="matched", choices=("matched", "beam"),
                   help="simplified model beside the 3-D one: the FE-matched one (rigid with "
                        "--rigid; default) or the seed's Euler beam")
    p.set_defaults(run=run)


def parse_speeds(text: str) -> list[float]:
    """``START:STOP:STEP`` [km/h] -> speeds from START to STOP inclusive."""
    parts = text.split(":")
    try:
        start, stop, step = (float(x) for x in parts)
    except ValueError:
        raise InputError(f"--speeds = {text!r}: expected START:STOP:STEP in km/h, "
                         "e.g. 40:300:10") from None
    if not all(math.isfinite(x) for x in (start, stop, step)) or not (
            0 < start <= stop <= 600 and step > 0):
        raise InputError(f"--speeds = {text!r}: expected 0 < START <= STOP <= 600 km/h "
                         "and STEP > 0")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > 500:
        raise InputError(f"--speeds = {text!r}: {n} speeds; expected at most 500")
    return [start + k * step for k in range(n)]


def run_sweep(args: argparse.Namespace) -> int:
    from ..fmbs.stability import stability_sweep

    speeds = parse_speeds(args.speeds)
    vehicle = load_vehicle(args.vehicle)
    f_max = 15.0 if args.f_max_hz is None else positive_arg(args.f_max_hz, "--f-max-hz", "Hz")
    try:
        sweep = stability_sweep(vehicle, speeds, flexible=bool(args.flexible), f_max_hz=f_max)
    except SolverError:
        raise
    except RuntimeError as exc:
        raise SolverError(f"linearisation of the 3-D vehicle failed: {exc}") from None
    body = "flexible" if args.flexible else "rigid"
    print(f"Linear lateral stability of the 3-D vehicle ({body} car body)")
    print(f"{'v [km/h]':>9} {'zeta min':>9} {'f [Hz]':>7}  least-damped lateral mode")
    for v, z, m in zip(sweep.speeds_kmh, sweep.min_damping_ratio, sweep.least_damped):
        print(f"{v:9.1f} {z:9.4f} {m['f_hz']:7.2f}  {m['label']}")
    vc = sweep.critical_speed_kmh
    print("linear critical speed: " + ("none in the range" if vc is None else
                                       f"{vc:.1f} km/h"))
    k = sweep.kinematic
    if "f_hz" in k:
        print(f"kinematic mode at {k['speed_kmh']:g} km/h: {k['f_hz']:.3f} Hz, wavelength "
              f"{k['wavelength_m']:.2f} m (Klingel {k['klingel_wavelength_m']:.2f} m, rigid "
              f"bogie {k['rigid_bogie_wavelength_m']:.2f} m)")
    out = sweep.to_dict()
    if args.plot:
        from ..plotting.stability import plot_stability_sweep

        print(f"wrote {plot_stability_sweep(out, args.plot)}")
    if args.json:
        write_json_atomic(args.json, {**out, "versions": package_versions()})
    return 0


def run(args: argparse.Namespace) -> int:
    from ..validation.model_match import mode_comparison

    if args.speeds is not None:
        if args.scheme != "passive" or args.partner != "matched":
            raise InputError("--scheme and --partner go without --speeds (the sweep is of "
                             "the passive car's lateral modes)")
        return run_sweep(args)
    if args.flexible or args.plot:
        raise InputError("--flexible and --plot go with --speeds")
    vehicle = load_vehicle(args.vehicle)
    f_max = positive_arg(30.0 if args.f_max_hz is None else args.f_max_hz, "--f-max-hz", "Hz")
    partner = "beam" if args.partner == "beam" else ("rigid" if args.rigid else "fe")
    cmp = mode_comparison(vehicle, args.scheme, partner, speed_ms(args),
                          flexible=not args.rigid, f_max_hz=f_max)
    body = "rigid" if args.rigid else f"flexible, {cmp.n_flexible_modes} FE modes"
    off = "" if args.scheme == "passive" else f", {args.scheme} with its controller off"
    print(f"Eigenmodes of the 3-D vehicle ({body}{off}) at {args.speed_kmh:g} km/h, "
          "linearised about the static equilibrium")
    print(f"{'f [Hz]':>8} {'zeta':>6}  mode")
    for m in cmp.modes_3d:
        print(f"{m.f_hz:8.3f} {m.zeta:6.3f}  {m.label}")
    name = {"beam": "seed's beam", "fe": "FE-matched", "rigid": "rigid"}[partner]
    print(f"\nbeside the simplified model ({name}; 3-D modes of the same kind, lateral ones "
          "left out):")
    print(f"{'mode':<44}{'f simpl.':>9}{'f 3-D':>9}{'diff':>8}{'zeta s.':>8}{'zeta 3D':>8}")
    for pr in cmp.pairs:
        has = math.isfinite(pr.f_3d_hz)
        f3 = f"{pr.f_3d_hz:9.3f}" if has else f"{'-':>9}"
        df = f"{100 * pr.frequency_error:+7.1f}%" if has else f"{'-':>8}"
        z3 = f"{pr.zeta_3d:8.3f}" if has else f"{'-':>8}"
        print(f"{pr.kind:<44}{pr.f_simplified_hz:9.3f}{f3}{df}{pr.zeta_simplified:8.3f}{z3}")
    if args.json:
        write_json_atomic(args.json, {
            "speed_kmh": args.speed_kmh, "carbody": "rigid" if args.rigid else "flexible",
            "n_flexible_modes": cmp.n_flexible_modes,
            "static_wheel_loads_n": cmp.static_wheel_loads_n,
            "modes_3d": [dict(m.to_dict(), body_shares={b: s for b, s in m.body_shares.items()
                                                         if s >= 0.01 and math.isfinite(s)})
                         for m in cmp.modes_3d],
            "scheme": args.scheme, "partner": partner,
            "modes_ninedof": [m.to_dict() for m in cmp.modes_simplified],
            "comparison": [pr.to_dict() for pr in cmp.pairs],
            "f_max_hz": f_max, "versions": package_versions()})
    return 0
