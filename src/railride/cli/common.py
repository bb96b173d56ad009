"""Arguments shared by several subcommands (vehicle, track, speed, output)."""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING

from ..errors import InputError
from ..schemes import LEAD_IN_S  # noqa: F401 (the commands import it from here)
from ..schemes import SUSPENSION_FORMULATIONS
from ..track import Irregularity, load_track_csv
from ..vehicle import Vehicle

if TYPE_CHECKING:
    from ..comfort.ride import RideMetrics

# Default track: FRA class 5 vertical profile, wavelengths 1-150 m. With it the passive
# 9-DOF car reaches Wk RMS of the order of the seed's 0.30 m/s^2 (front) and 0.33 m/s^2
# (centre) at 120 km/h; see the README for the figures.
DEFAULT_TRACK_PSD = "fra5"
DEFAULT_SEED = 1


def add_vehicle_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--vehicle", metavar="FILE", default=None,
                   help="vehicle TOML file (default: the built-in seed-study car; "
                        "see `railride vehicle show`)")


def add_track_args(p: argparse.ArgumentParser, default_duration_s: float) -> None:
    p.add_argument("--speed-kmh", type=float, default=120.0, help="running speed [km/h]")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--track-file", metavar="CSV",
                     help="measured track: CSV with distance_m, vertical_m "
                          "[, alignment_m, cross_level_m, gauge_m]")
    src.add_argument("--track-psd", metavar="NAME",
                     help=f"synthetic track from a PSD: fra1..fra6, ore-low, ore-high "
                          f"(default {DEFAULT_TRACK_PSD})")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED,
                   help="random seed of the synthetic track")
    p.add_argument("--wavelength-min-m", type=float, default=1.0,
                   help="shortest track wavelength synthesised [m]")
    p.add_argument("--wavelength-max-m", type=float, default=150.0,
                   help="longest track wavelength synthesised [m]")
    p.add_argument("--duration-s", type=float, default=default_duration_s,
                   help="analysed duration [s] (a lead-in of 5 s is simulated before it)")


def speed_ms(args: argparse.Namespace) -> float:
    v = args.speed_kmh
    if not (math.isfinite(v) and 0 < v <= 600):
        raise InputError(f"--speed-kmh = {v}: expected a speed in (0, 600] km/h")
    return v / 3.6


def check_seed(seed: int) -> int:
    if seed < 0:
        raise InputError(f"--seed = {seed}: expected a non-negative integer")
    return seed


def positive_arg(value: float, flag: str, unit: str) -> float:
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{flag} = {value}: expected a positive number [{unit}]")
    return value


def build_track(args: argparse.Namespace, vehicle: Vehicle, run_time_s: float) -> Irregularity:
    """The track irregularity asked for on the command line, long enough for the run."""
    if args.track_file:
        return load_track_csv(args.track_file)
    check_seed(args.seed)
    span = max(vehicle.axle_x) - min(vehicle.axle_x)
    length = speed_ms(args) * run_time_s + span + 10.0
    name = args.track_psd or DEFAULT_TRACK_PSD
    return Irregularity.from_spectrum(
        name, length_m=length, wavelength_min_m=positive_arg(args.wavelength_min_m,
                                                             "--wavelength-min-m", "m"),
        wavelength_max_m=positive_arg(args.wavelength_max_m, "--wavelength-max-m", "m"),
        seed_or_rng=args.seed)


def track_metadata(args: argparse.Namespace) -> dict:
    if args.track_file:
        return {"track": {"file": args.track_file}}
    return {"track": {"psd": args.track_psd or DEFAULT_TRACK_PSD, "seed": args.seed,
                      "wavelength_band_m": [args.wavelength_min_m, args.wavelength_max_m]}}


def print_comfort_table(metrics: RideMetrics) -> None:
    """The Wk / unweighted / 8.5-9.5 Hz band RMS table of ``ride_metrics`` output."""
    print(f"{'position':<10}{'Wk RMS':>12}{'RMS':>12}{'8.5-9.5 Hz':>12}   [m/s^2]")
    for pos in metrics.rms_wk:
        print(f"{pos:<10}{metrics.rms_wk[pos]:12.4f}{metrics.rms[pos]:12.4f}"
              f"{metrics.rms_band[pos]:12.4f}")


def add_carbody_args(p: argparse.ArgumentParser, default: str = "beam",
                     with_fmax: bool = True) -> None:
    """``--carbody beam|fe`` (and ``--carbody-fmax-hz``) of the simplified model."""
    p.add_argument("--carbody", choices=("beam", "fe"), default=default,
                   help="car body of the simplified model: the seed's Euler beam (beam) or the "
                        f"FE body's modes, mass and inertia (fe); default {default}")
    if with_fmax:
        p.add_argument("--carbody-fmax-hz", type=float, default=30.0,
                       help="highest FE mode of --carbody fe [Hz]")


def carbody_choice(args: argparse.Namespace) -> tuple[str, float]:
    """(car-body model, highest FE mode [Hz]) from the command line."""
    return args.carbody, positive_arg(args.carbody_fmax_hz, "--carbody-fmax-hz", "Hz")


def add_actuator_weight_arg(p: argparse.ArgumentParser) -> None:
    """``--actuator-weight``: level of the H-infinity force weight, a name or [1/N]."""
    p.add_argument("--actuator-weight", default="table2", metavar="LEVEL",
                   help="in-band level of the H-infinity force weight W_act: table2 (default, "
                        "1.6e-5 /N: reproduces the seed's Table 2), force (4e-5 /N: the seed's "
                        "Fig. 14 force levels) or a number [1/N]")


def actuator_level(text: str) -> float:
    """The force-weight level [1/N] of an ``--actuator-weight`` value."""
    from ..control.weights import ACTUATOR_LEVELS

    if text in ACTUATOR_LEVELS:
        return ACTUATOR_LEVELS[text]
    value = _positive_number(text)
    if value is None:
        raise InputError(f"--actuator-weight = {text!r}: expected "
                         f"{' or '.join(ACTUATOR_LEVELS)} or a positive number [1/N]")
    return value


def _positive_number(text: str) -> float | None:
    """``text`` as a finite positive number, else ``None``."""
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) and value > 0 else None


def add_lqg_noise_arg(p: argparse.ArgumentParser) -> None:
    """``--lqg-noise``: the LQG Kalman filter's accelerometer noise intensity."""
    p.add_argument("--lqg-noise", default="rule", metavar="INTENSITY",
                   help="accelerometer noise intensity the LQG Kalman filter is designed for: "
                        "rule (default: the lowest decade from 1e-8 up at which the most "
                        "schemes' LQG designs keep a disk margin of 0.5 on the design model) "
                        "or a number [(m/s^2)^2/Hz]")


def lqg_noise(text: str, flag: str = "--lqg-noise") -> float | None:
    """The noise intensity [(m/s^2)^2/Hz] of an ``--lqg-noise`` value (``None``: the rule)."""
    if text.strip() == "rule":
        return None
    value = _positive_number(text)
    if value is None:
        raise InputError(f"{flag} = {text!r}: expected rule or a positive number "
                         "[(m/s^2)^2/Hz]")
    return value


def add_hinf_noise_arg(p: argparse.ArgumentParser) -> None:
    """``--hinf-noise``: factor on the seed's level of the H-infinity noise weight W_n."""
    from ..control.weights import HINF_NOISE_FACTOR

    p.add_argument("--hinf-noise", default="rule", metavar="FACTOR",
                   help="factor on the seed's level of the H-infinity noise weight W_n, the "
                        f"same for all schemes: rule (default, {HINF_NOISE_FACTOR:g}: every "
                        "design stands +-20 %% car-body mass and suspension on the FE-matched "
                        "design model), seed (1) or a positive number")


def hinf_noise(text: str, flag: str = "--hinf-noise") -> float:
    """The W_n factor of an ``--hinf-noise`` value."""
    from ..control.weights import HINF_NOISE_FACTOR

    named = {"rule": HINF_NOISE_FACTOR, "seed": 1.0}
    if text.strip() in named:
        return named[text.strip()]
    value = _positive_number(text)
    if value is None:
        raise InputError(f"{flag} = {text!r}: expected rule, seed or a positive number")
    return value


def add_semi_active_design_arg(p: argparse.ArgumentParser,
                               default: str = "about-passive") -> None:
    """``--semi-active-design``: how a semi-active scheme gets its controller."""
    from ..control.semi_active_design import SEMI_ACTIVE_DESIGNS

    p.add_argument("--semi-active-design", choices=SEMI_ACTIVE_DESIGNS, default=default,
                   help="about-passive: the scheme's own design, made with the passive "
                        "vehicle's damping in the stage, the device at that coefficient plus "
                        "the design's correction; clipped-active: the stage's full-active "
                        f"design, clipped (the seed's rule); default {default} "
                        "(docs/controllers.md)")


def add_vehicle_formulation_arg(p: argparse.ArgumentParser, default: str = "multibody") -> None:
    """``--vehicle-formulation``: the 3-D run as Exudyn's multibody integration or as the
    vehicle linearised about its static state (``default``: which one a command runs
    without the option)."""
    from ..fmbs.settings import VEHICLE_FORMULATIONS

    p.add_argument("--vehicle-formulation", choices=VEHICLE_FORMULATIONS, default=default,
                   help="multibody: Exudyn's time integration of the nonlinear vehicle (the "
                        "reference); linearised: the vehicle linearised about its "
                        "static state, stepped as a linear system with the track and the "
                        f"controller in the loop (no loss of contact); default {default} "
                        "(docs/speed.md)")


def add_formulation_args(p: argparse.ArgumentParser) -> None:
    """``--carbody-formulation`` and ``--suspension-formulation``: the equations of the
    flexible car body and of the suspension in the 3-D model."""
    p.add_argument("--carbody-formulation", choices=("constant-mass", "ffrf"),
                   default="constant-mass",
                   help="flexible car body: constant mass matrix, small rotations (default) or "
                        "Exudyn's ObjectFFRFreducedOrder (the reference; docs/speed.md)")
    p.add_argument("--suspension-formulation", choices=SUSPENSION_FORMULATIONS,
                   default=SUSPENSION_FORMULATIONS[0],
                   help="suspension: its Exudyn connectors (connectors, the reference) or one "
                        "linear element about the static state (linear: passive runs "
                        "within 0.2 %% Wk RMS at 1.3x the speed); default "
                        f"{SUSPENSION_FORMULATIONS[0]} (docs/speed.md)")
