"""Benchmark: the stability evidence of one controlled case on one and on two BLAS threads.

The validation's workers leave BLAS at its default (as many threads as cores), so two
workers on two cores run four threads. This times
:func:`railride.validation.stability_evidence` (caches cleared before every call, so each
is computed whole) for an LQG design of a semi-active scheme on the FE-matched design model
at 120 km/h, with the flexible 3-D vehicle, under ``threadpool_limits(n)`` for each ``n``
of ``--threads``, and lists the numbers of the record that differ between the thread
counts (``tools/compare_results.py`` at rtol 1e-9).

Usage: ``python benchmarks/stability_threads.py [--scheme semi-active-primary]
[--threads 1 2] [--repeats 2]``. Prints JSON.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

from _timing import median_time
from threadpoolctl import threadpool_limits

from railride.carbody_fe import modal_basis
from railride.fmbs import SolverSettings
from railride.validation import design_scheme_controller, stability_evidence
from railride.vehicle import load_vehicle

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from compare_results import differences  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", default="semi-active-primary")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args()
    vehicle = load_vehicle()
    basis = modal_basis(vehicle)
    ctrl = design_scheme_controller(vehicle, args.scheme, "lqg", 1.0,
                                    design_model="fe").matrices
    settings = SolverSettings(step_s=1e-3, vehicle_formulation="linearised")
    se = importlib.import_module("railride.validation.stability_evidence")

    def fresh() -> dict:
        for name in ("VEHICLES", "LOOPS"):
            if hasattr(se, name):
                getattr(se, name).clear()
        return stability_evidence(vehicle, basis, ctrl, args.scheme, 120 / 3.6, "fe",
                                  settings).to_dict()

    out, records = {}, {}
    for n in args.threads:
        with threadpool_limits(n):
            t, records[n] = median_time(fresh, args.repeats)
        out[f"{n}_threads_s"] = t
    first = args.threads[0]
    for n in args.threads[1:]:
        out[f"differences_{first}_vs_{n}"] = list(differences(records[first], records[n]))
    out.update(scheme=args.scheme, repeats=args.repeats)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
