"""Benchmark: time of one case of the full ``railride validate`` job, and what the job takes.

Runs one 3-D case exactly as the validation's workers do (``run_fmbs_case``, the default
configuration: 60 s analysed + 5 s lead-in at 1 ms, H-inf at 1 kHz, the default car-body
formulation unless ``--formulation``), measures its wall time (build + run + summary) and
extrapolates the full job: number of 3-D cases of the default configuration x case time /
workers (the 9-DOF runs, designs and report are not included). Prints JSON.

Usage: ``python benchmarks/validation_time.py [--scheme passive] [--duration-s 60]
[--formulation constant-mass] [--workers 2]``
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

from railride.fmbs import SolverSettings
from railride.schemes import SCHEME_NAMES
from railride.validation import DESIGNS, TrackSpec, ValidationConfig, ValidationSetup
from railride.validation._fmbs_cases import ValidationRunner, run_fmbs_case
from railride.validation.fmbs_validation import _cases
from railride.vehicle import load_vehicle


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", default="passive", choices=SCHEME_NAMES)
    ap.add_argument("--duration-s", type=float, default=None, help="default: the job's (60)")
    ap.add_argument("--formulation", default=None, help="car-body formulation (default: "
                    "SolverSettings' default)")
    ap.add_argument("--design-model", choices=("beam", "fe"), default="beam")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    over = {"design_model": args.design_model}
    if args.duration_s is not None:
        over["duration_s"] = args.duration_s
    cfg = ValidationConfig(**over)
    vehicle = load_vehicle()
    formulation = args.formulation or SolverSettings().carbody_formulation
    setup = ValidationSetup(TrackSpec("fra5", 1, (1.0, 150.0)), lead_in_s=cfg.lead_in_s,
                            duration_s=cfg.duration_s, fs_hz=cfg.fs_hz,
                            fmbs_step_s=cfg.fmbs_step_s, flexible=cfg.flexible,
                            design_speed_kmh=cfg.speed_kmh,
                            actuator_f_high_hz=cfg.actuator_f_high_hz,
                            actuator_level_per_n=cfg.actuator_level_per_n,
                            design_model=cfg.design_carbody, carbody_formulation=formulation)
    cases = _cases(cfg, vehicle, setup)
    n_cases = sum(c.kind != "ninedof" for c in cases)
    case = next(c for c in cases if c.kind == "speed" and c.scheme.name == args.scheme
                and c.speed_kmh == cfg.speed_kmh)
    # design outside the timed case (the job designs before the runs)
    design = None if case.design is None else DESIGNS.build(case.design, ValidationRunner())
    t0 = time.perf_counter()
    rec = run_fmbs_case(case, design)
    wall = time.perf_counter() - t0
    simulated = cfg.lead_in_s + cfg.duration_s
    print(json.dumps({
        "scheme": args.scheme, "formulation": formulation,
        "duration_s": cfg.duration_s, "lead_in_s": cfg.lead_in_s, "step_s": cfg.fmbs_step_s,
        "case_wall_time_s": wall, "case_realtime_factor": simulated / wall,
        "solver_realtime_factor": rec.get("realtime_factor"), "failed": rec.get("failed"),
        "n_3d_cases": n_cases, "workers": args.workers,
        "estimated_3d_job_s": n_cases * wall / args.workers,
        "config": {k: v for k, v in dataclasses.asdict(cfg).items()
                   if k in ("duration_s", "fs_hz", "fmbs_step_s", "design_model")}},
        indent=2))


if __name__ == "__main__":
    main()
