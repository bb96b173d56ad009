"""Benchmark: the resolved disk margin against grid readings, on the LQG designs.

For each mechatronic scheme's LQG design on the FE-matched model (the validation's design,
:func:`railride.validation.scheme_controller.design_scheme_controller`, at the filter
noise levels ``--noise``), computes the balanced multi-loop disk margin of the loop as
designed three ways, in one process:

* ``resolved``: :func:`railride.control.stability.design_disk_margin` (200 log-spaced
  points, points around the lightly damped closed-loop poles, refinement of the smallest
  minima, mu evaluated only where the sigma_max bound can lower the result);
* ``grid200``: python-control's ``disk_margins`` on the 200 log-spaced points alone (what
  the stability evidence read before);
* ``dense``: ``disk_margins`` on ``--dense`` log-spaced points (default 20 000), the
  reference.

Prints one JSON record per design (margins, the frequency of the dense minimum, times [s])
and the medians of the times and of the time ratio dense / resolved.

Run: ``python benchmarks/disk_margin_resolution.py [--noise 1e-8,1e-2] [--dense 20000]``
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time

import control as ct
import numpy as np

from railride.control.semi_active_design import designed_loop
from railride.control.stability import design_disk_margin
from railride.schemes import MECHATRONIC, stage_of
from railride.validation.scheme_controller import design_scheme_controller
from railride.vehicle import load_vehicle


def _loop(sampled, ctrl):
    ca, _ = sampled.rows(ctrl.sensor_names)
    n_u = sampled.Bu.shape[1]
    plant = ct.ss(sampled.Ad, sampled.Bu, ca, np.zeros((ca.shape[0], n_u)), sampled.dt_s)
    ak, bk, ck, dk = ctrl.linear_loop()
    return -ct.ss(ak, bk, ck, dk, sampled.dt_s) * plant


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--noise", default="1e-8,1e-2")
    ap.add_argument("--dense", type=int, default=20000)
    args = ap.parse_args()
    vehicle = load_vehicle()
    rows, ratio = [], []
    for noise in (float(x) for x in args.noise.split(",")):
        for scheme in MECHATRONIC:
            ctrl = design_scheme_controller(vehicle, scheme, "lqg",
                                            lqg_measurement_noise=noise).matrices
            plant, loop_ctrl = designed_loop(vehicle, stage_of(scheme), ctrl, "fe")
            sampled = plant.discretise(loop_ctrl.dt_s)
            hi = 0.9 * 0.5 / loop_ctrl.dt_s
            L = _loop(sampled, loop_ctrl)
            t0 = time.perf_counter()
            resolved = design_disk_margin(sampled, loop_ctrl).alpha
            t1 = time.perf_counter()
            grid = np.logspace(math.log10(0.05), math.log10(hi), 200)
            grid200 = float(ct.disk_margins(L, 2 * math.pi * grid)[0])
            t2 = time.perf_counter()
            dense_f = np.logspace(math.log10(0.05), math.log10(hi), args.dense)
            dm = ct.disk_margins(L, 2 * math.pi * dense_f, returnall=True)[0]
            t3 = time.perf_counter()
            rec = {"scheme": scheme, "noise": noise, "resolved": round(resolved, 4),
                   "grid200": round(grid200, 4), "dense": round(float(dm.min()), 4),
                   "dense_min_at_hz": round(float(dense_f[int(np.argmin(dm))]), 3),
                   "time_resolved_s": round(t1 - t0, 3), "time_grid200_s": round(t2 - t1, 3),
                   "time_dense_s": round(t3 - t2, 3)}
            rows.append(rec)
            ratio.append((t3 - t2) / (t1 - t0))
            print(json.dumps(rec), flush=True)
    print(json.dumps({
        "designs": len(rows),
        "median_time_resolved_s": round(statistics.median(r["time_resolved_s"] for r in rows), 3),
        "median_time_grid200_s": round(statistics.median(r["time_grid200_s"] for r in rows), 3),
        "median_time_dense_s": round(statistics.median(r["time_dense_s"] for r in rows), 3),
        "median_ratio_dense_over_resolved": round(statistics.median(ratio), 1),
        "largest_resolved_minus_dense": round(max(r["resolved"] - r["dense"] for r in rows), 4),
        "largest_grid200_minus_dense": round(max(r["grid200"] - r["dense"] for r in rows), 4),
    }))


if __name__ == "__main__":
    main()
