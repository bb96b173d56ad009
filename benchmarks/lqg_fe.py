"""Benchmark: LQG at SF = 1 on the simplified model, against the passive car.

For ``active-secondary`` and ``active-primary``, designs the LQG controller exactly as the
3-D validation does (:func:`railride.validation.scheme_controller.design_scheme_controller`,
design model ``--carbody``, default ``fe``: process noise from the FRA 5 record, seed 1,
120 km/h, 1 kHz), runs it in closed loop on the same 9-DOF plant (FE-matched or the seed's
beam) over an FRA 5 record at 120 km/h
(``--seed``, ``--duration-s`` after a 3 s lead-in) and prints JSON: the Wk-weighted RMS
acceleration at the car-body front and centre, passive and controlled [m/s^2], their
ratio, the RMS device force [N], the design's Riccati residuals, the sampled loop's
spectral radius and the balanced disk margin at the device commands on the design model
(:func:`railride.control.stability.disk_margin`). The filter's accelerometer noise is the
validation's, the noise rule's level (:mod:`railride.validation.lqg_noise`);
``--measurement-noise`` redesigns with that intensity [(m/s^2)^2/Hz] instead (``1e-8``: the
seed's W_n level, the figures of docs/controllers.md's design-rule notes). A refused design is recorded with its reason.

Run: ``python benchmarks/lqg_fe.py [--sf 1] [--seed 1] [--duration-s 100] [--carbody fe]
[--measurement-noise X]``
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from railride.comfort.weighting import apply_weighting
from railride.control import ClosedLoopCase, ControlPlant, simulate_closed_loop
from railride.control.stability import disk_margin
from railride.errors import DesignError, InputError
from railride.ninedof.run import simulate_passive
from railride.track import Irregularity, wheel_inputs
from railride.validation.scheme_controller import design_scheme_controller
from railride.vehicle import load_vehicle

FS = 1000.0
SPEED_KMH = 120.0
LEAD_IN_S = 3.0
POSITIONS = ("acc_front", "acc_centre")


def _wk_rms(result, name: str) -> float:
    x = apply_weighting(result[name], result.fs_hz, "wk")
    return float(np.sqrt(np.mean(x[result.time_s >= LEAD_IN_S] ** 2)))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sf", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--duration-s", type=float, default=100.0)
    ap.add_argument("--carbody", choices=("fe", "beam"), default="fe")
    ap.add_argument("--measurement-noise", type=float, default=None)
    args = ap.parse_args()
    vehicle = load_vehicle()
    v = SPEED_KMH / 3.6
    t = np.arange(int(round((LEAD_IN_S + args.duration_s) * FS)) + 1) / FS
    irr = Irregularity.from_spectrum("fra5", length_m=v * t[-1] + 40.0, seed_or_rng=args.seed)
    wi = wheel_inputs(irr, v, t, vehicle.axle_x)
    passive = simulate_passive(vehicle, wi.displacement, wi.velocity, FS, LEAD_IN_S,
                               carbody=args.carbody)
    out: dict = {"sf": args.sf, "track": {"psd": "fra5", "seed": args.seed,
                                          "duration_s": args.duration_s},
                 "speed_kmh": SPEED_KMH, "model": f"9-DOF, car body {args.carbody}",
                 "passive": {p: _wk_rms(passive, p) for p in POSITIONS}}
    for scheme in ("active-secondary", "active-primary"):
        plant = ControlPlant.from_vehicle(vehicle, scheme, carbody=args.carbody)
        try:
            ctrl = design_scheme_controller(vehicle, scheme, controller="lqg", sf=args.sf,
                                            design_model=args.carbody,
                                            lqg_measurement_noise=args.measurement_noise
                                            ).matrices
        except (InputError, DesignError) as exc:
            out[scheme] = {"refused": str(exc)}
            continue
        res = simulate_closed_loop([ClosedLoopCase(plant, ctrl)], wi.displacement,
                                   wi.velocity, FS, LEAD_IN_S,
                                   outputs=list(POSITIONS) + list(plant.force_names))[0]
        keep = res.time_s >= LEAD_IN_S
        rec = {p: _wk_rms(res, p) for p in POSITIONS}
        rec.update({f"{p}_ratio": rec[p] / out["passive"][p] for p in POSITIONS})
        rec["force_rms_n"] = {f: float(np.sqrt(np.mean(res[f][keep] ** 2)))
                              for f in plant.force_names}
        rec.update({k: ctrl.info[k] for k in ("riccati_residual_lqr", "riccati_residual_kf",
                                              "spectral_radius")})
        rec["measurement_noise"] = ctrl.info["settings"]["measurement_noise"]
        rec["disk_margin"] = disk_margin(plant.discretise(ctrl.dt_s), ctrl).to_dict()
        out[scheme] = rec
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
