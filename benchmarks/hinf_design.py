"""Benchmark: H-infinity design time per scheme, with the synthesis record of each design.

For each design model (the seed's beam car body and the FE-matched one) and each stage
(the semi-active scheme of a stage uses the full-active design of that stage), designs the
controller at SF = 0.3, 1 and 3 on track weights fitted to FRA 5 (seed 1, 120 km/h, 100 s,
1 kHz) and prints JSON: the median wall time of ``--repeats`` designs, gamma_opt, the
number of sb10ad calls (and failed ones, where recorded) and the conditioning of the
generalised plant's control blocks. ``--noise-scale`` multiplies the level of W_n.

Run: ``python benchmarks/hinf_design.py [--repeats 3] [--noise-scale 1]``
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import numpy as np

from railride.control import ControlPlant, HinfWeights, design_hinf, generalised_plant
from railride.control._threads import blas_threads
try:
    from railride.control.hinf_plant import _parts
except ImportError:          # before the split of railride.control.hinf
    from railride.control.hinf import _parts
from railride.track import Irregularity, wheel_inputs
from railride.vehicle import load_vehicle

from _timing import median_time  # benchmarks/_timing.py (script directory)


def _track_weights(vehicle, speed_ms: float, fs_hz: float, duration_s: float):
    from railride.control import track_weights_from_inputs

    t = np.arange(int(round((3.0 + duration_s) * fs_hz)) + 1) / fs_hz
    irr = Irregularity.from_spectrum("fra5", length_m=speed_ms * t[-1] + 40.0, seed_or_rng=1)
    wi = wheel_inputs(irr, speed_ms, t, vehicle.axle_x)
    return track_weights_from_inputs(wi.displacement, wi.velocity, fs_hz, speed_ms)


def _conditioning(gp) -> dict:
    try:
        from railride.control.hinf_plant import conditioning
    except ImportError:        # before the force-unit change: the same figures by hand
        A, B1, B2, C1, C2, D11, D12, D21, _ = _parts(gp)
        sv = np.linalg.svd(D12, compute_uv=False)
        return {"norm_B2": float(np.linalg.norm(B2, 2)),
                "norm_C1": float(np.linalg.norm(C1, 2)), "norm_D12": float(sv.max()),
                "cond_D12": float(sv.max() / sv.min()),
                "norm_B2_D12pinv": float(np.linalg.norm(B2 @ np.linalg.pinv(D12), 2)),
                "norm_A": float(np.linalg.norm(A, 1)),
                "norm_B": float(np.linalg.norm(gp.P.B, 1)),
                "norm_C": float(np.linalg.norm(gp.P.C, 1))}
    return conditioning(gp)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--noise-scale", type=float, default=1.0)
    ap.add_argument("--sf", type=float, nargs="+", default=[0.3, 1.0, 3.0])
    ap.add_argument("--carbody", nargs="+", default=["beam", "fe"])
    args = ap.parse_args()
    vehicle = load_vehicle()
    fs, v = 1000.0, 120.0 / 3.6
    base = HinfWeights(_track_weights(vehicle, v, fs, 100.0))
    noise = dataclasses.replace(base.noise, gain=base.noise.gain * args.noise_scale)
    weights = dataclasses.replace(base, noise=noise)
    out = {"noise_scale": args.noise_scale, "repeats": args.repeats, "designs": []}
    with blas_threads(1):
        for carbody in args.carbody:
            for scheme in ("active-secondary", "active-primary"):
                plant = ControlPlant.from_vehicle(vehicle, scheme, carbody=carbody)
                gp = generalised_plant(plant, 1.0, weights)
                for sf in args.sf:
                    rec = {"carbody": carbody, "scheme": scheme, "sf": sf}
                    try:
                        t, c = median_time(lambda: design_hinf(plant, sf, fs, weights),
                                           args.repeats)
                    except Exception as exc:  # noqa: BLE001 - report, do not stop
                        rec["error"] = f"{type(exc).__name__}: {exc}"
                    else:
                        rec.update({"design_s": t, **{k: c.info.get(k) for k in (
                            "gamma_opt", "gamma", "peak", "order", "reduced",
                            "sb10ad_calls", "sb10ad_failures", "sb10ad_infeasible", "gamma_lower",
                            "gamma_lower_verified", "synthesis_time_s")}})
                    rec["conditioning"] = _conditioning(gp)
                    out["designs"].append(rec)
                    print(json.dumps(rec), flush=True)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
