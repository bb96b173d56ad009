"""Benchmark: where the time of the 3-D validation job goes (designs, linearisations,
stability evidence, time runs, 9-DOF runs) and how busy the workers are.

Runs the job's designs and cases one after the other in this process (one core), exactly
as a worker does (``ValidationRunner.design`` / ``.simulate``), with timers wrapped around
the steps inside (nested: a timer's time includes the timers below it):

* designs: each design's total, its H-infinity synthesis (``synthesize``: the gamma
  bisection with its sb10ad calls), the LQG Riccati design, the design-model checks
  (``check_stable`` of the sampled loop), the track weights;
* 3-D cases: the Exudyn build, the static equilibrium, the linearisation of the run
  (``linearised_vehicle``), the time run's stepping loop (its ``wall_time_s``), the
  signals and the summary; the stability evidence
  (its Exudyn build, linearisation, plant rows, loop poles, disk margin and, for
  semi-active schemes, the vehicle with the devices as dampers);
* 9-DOF cases and the 9-DOF closed loops of the robustness cases.

Then the job's schedule on ``--workers`` processes is replayed with the measured task
times (the runner's own scheduler, :func:`railride.validation.runner._schedule`, on a
simulated clock): the makespan, the workers' idle time, and when the last design is known.
The runs' stepping is scaled from ``--duration-s`` to the job's 60 s for that replay
(their cost is linear in the number of steps); everything else is per case.

Usage: ``python benchmarks/validation_job.py [--duration-s 5] [--quick] [--workers 2]
[--json OUT]``. Prints a table (medians where a step repeats) and, with ``--json``, writes
every figure.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import statistics
import time
from collections import defaultdict
from typing import Any, Callable

from railride.validation import ValidationConfig
from railride.validation import _fmbs_cases as work
from railride.validation.engine import Case, DesignCache
from railride.validation.fmbs_validation import _cases
from railride.validation.runner import _schedule
from railride.vehicle import load_vehicle

#: (module, attribute, label) of the timed steps; a class attribute as "Class.method".
TIMED = (
    ("railride.validation._fmbs_setup", "make_design", "design"),
    ("railride.validation._fmbs_setup", "track_weights_from_inputs", "track weights"),
    ("railride.validation._fmbs_setup", "design_hinf", "hinf"),
    ("railride.control.hinf", "synthesize", "gamma bisection (sb10ad)"),
    ("railride.control.hinf", "check_stable", "sampled-loop check"),
    ("railride.control.hinf", "_reduce", "balanced truncation"),
    ("railride.validation._fmbs_setup", "design_lqg", "lqg"),
    ("railride.control.lqg", "check_stable", "sampled-loop check"),
    ("railride.validation._fmbs_cases", "run_fmbs_case", "3-D case"),
    ("railride.validation._fmbs_cases", "run_ninedof_case", "9-DOF case"),
    ("railride.validation._fmbs_cases", "_inputs", "wheel inputs"),
    ("railride.validation._fmbs_cases", "_stability", "stability evidence"),
    ("railride.validation._fmbs_cases", "_ninedof_closed_loop_wk", "9-DOF closed loop"),
    ("railride.validation._fmbs_cases", "summarise", "summary"),
    ("railride.validation._fmbs_cases", "carbody_comfort", "summary"),
    ("railride.validation._fmbs_cases", "floor_map_record", "summary"),
    ("railride.fmbs.simulate", "FmbsVehicle.__init__", "exudyn build"),
    ("railride.fmbs.simulate", "FmbsVehicle.static_equilibrium", "static equilibrium"),
    ("railride.fmbs.linear_run", "_run", "linearised run"),
    ("railride.fmbs.linear_run", "linearised_vehicle", "linearisation (run)"),
    ("railride.fmbs.linear_run", "corrections", "flange/rod terms"),
    ("railride.fmbs.linear_run", "discretise_foh_zoh", "discretisation"),
    ("railride.fmbs.linear_run", "modal_form", "modal form"),
    ("railride.fmbs.linear_run", "_result", "signals"),
    ("railride.fmbs.linear_plant", "linear_vehicle", "linearisation (poles)"),
    ("railride.fmbs.linear_plant", "linear_plant", "plant rows"),
    ("railride.fmbs.linear_plant", "sampled", "sampled plant"),
    ("railride.fmbs.linear_plant", "stage_extension_rates", "damper rows"),
    ("railride.fmbs.linear_plant", "damped_vehicle", "devices as dampers"),
    ("railride.validation.stability_evidence", "loop_stability", "loop poles"),
    ("railride.validation.stability_evidence", "disk_margin", "disk margin"),
    ("railride.validation.stability_evidence", "continuous_stability", "damper poles"),
)


class Timers:
    """Nested wall-clock timers: each call is recorded under its path of active labels."""

    def __init__(self) -> None:
        self.stack: list[str] = []
        self.calls: dict[tuple[str, ...], list[float]] = defaultdict(list)

    def wrap(self, fn: Callable, label: str) -> Callable:
        def timed(*args: Any, **kwargs: Any) -> Any:
            self.stack.append(label)
            path = tuple(self.stack)
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.calls[path].append(time.perf_counter() - t0)
                self.stack.pop()
        timed.__wrapped__ = fn
        return timed

    @contextlib.contextmanager
    def installed(self):
        undo = []
        for mod_name, attr, label in TIMED:
            owner: Any = importlib.import_module(mod_name)
            name = attr
            if "." in attr:
                cls, name = attr.split(".")
                owner = getattr(owner, cls)
            fn = getattr(owner, name)
            undo.append((owner, name, fn))
            timed = self.wrap(fn, label)
            setattr(owner, name, _capture_loop(timed) if name == "_result" else timed)
        try:
            yield self
        finally:
            for owner, name, fn in reversed(undo):
                setattr(owner, name, fn)

    def take(self) -> dict[tuple[str, ...], list[float]]:
        out, self.calls = dict(self.calls), defaultdict(list)
        return out


def case_label(c: Case) -> str:
    """Group of a case in the tables: kind, scheme, controller, nominal or variant."""
    var = "variant" if c.variant else "nominal"
    return f"{c.kind} {c.scheme.name} {c.controller or '-'} {var}"


LOOPS_S: list[float] = []
"""Wall time of each linearised run's stepping loop [s] (``_result``'s ``wall``: the fused
stepping, or the per-step loop of a valve or a controller called at its samples)."""


def _capture_loop(fn: Callable) -> Callable:
    def result(*args: Any, **kwargs: Any) -> Any:
        LOOPS_S.append(float(args[14]))
        return fn(*args, **kwargs)
    return result


def stepping_s() -> float:
    out = sum(LOOPS_S)
    LOOPS_S.clear()
    return out


def replay(cases: list[Case], runner: work.ValidationRunner, design_s: dict, case_s: dict,
           slots: int) -> dict[str, float]:
    """The runner's schedule on ``slots`` workers with the measured task times (a
    simulated clock): makespan, idle worker time, time the last design is known [s]."""
    cache = DesignCache()
    chains = cache.chains((c.design for c in cases if c.design is not None), runner)
    groups: dict[Any, list[int]] = {}
    singles = []
    for i, c in enumerate(cases):
        b = runner.batch(c)
        (singles.append([i]) if b is None else groups.setdefault(b, []).append(i))
    batches = list(groups.values()) + singles
    clock = {"now": 0.0, "busy": 0.0, "designs_known": 0.0}
    ends: dict[int, float] = {}
    payload: dict[int, Any] = {}

    def submit(kind: str, *args: Any) -> int:
        if kind == "design":
            dur = sum(design_s[k] for k in args[0])
            payload[len(ends)] = [None] * len(args[0])
        else:
            dur = sum(case_s[c.key()] for c in args[0])
            payload[len(ends)] = [{}] * len(args[0])
        clock["busy"] += dur
        fut = len(ends)
        ends[fut] = clock["now"] + dur
        return fut

    def wait_first(futs: list[int]) -> list[int]:
        t = min(ends[f] for f in futs)
        clock["now"] = t
        return [f for f in futs if ends[f] == t]

    class Done:
        def __init__(self, fut: int) -> None:
            self.fut = fut

        def result(self) -> Any:
            return payload[self.fut]

    def register(keys, made):
        cache.add(keys, made)
        clock["designs_known"] = clock["now"]

    done = set()
    _schedule(lambda kind, *a: Done(submit(kind, *a)),
              lambda fs: [f for f in fs if f.fut in wait_first([g.fut for g in fs])],
              slots, chains, batches, register,
              lambda idx: all(cases[i].design is None or cases[i].design in cache
                              for i in idx),
              lambda idx: ([cases[i] for i in idx], [None] * len(idx)),
              lambda idx, recs: done.update(idx),
              cost=lambda idx: sum(runner.cost(cases[i]) for i in idx))
    span = clock["now"]
    return {"makespan_s": span, "busy_s": clock["busy"], "idle_s": slots * span - clock["busy"],
            "last_design_known_s": clock["designs_known"], "cases_done": len(done)}


def fmt_tree(calls: dict[tuple[str, ...], list[float]], n_groups: int | None = None) -> list[str]:
    """Lines ``path: calls, total, median`` sorted as a tree."""
    lines = []
    for path in sorted(calls):
        v = calls[path]
        lines.append(f"{'  ' * (len(path) - 1)}{path[-1]:<{44 - 2 * len(path)}} "
                     f"{len(v):5d} {sum(v):9.2f} {statistics.median(v):9.3f}")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=5.0,
                    help="analysed record of every run [s] (the job's: 60)")
    ap.add_argument("--job-duration-s", type=float, default=60.0,
                    help="record the schedule replay scales the stepping to [s]")
    ap.add_argument("--quick", action="store_true", help="the --quick case list")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None, help="write every figure here")
    args = ap.parse_args()
    over = dict(vehicle_formulation="linearised", duration_s=args.duration_s, workers=1)
    cfg = ValidationConfig.quick(**over) if args.quick else ValidationConfig(**over)
    vehicle = load_vehicle()
    setup = cfg.setup({"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]})
    from railride.carbody_fe import modal_basis

    t0 = time.perf_counter()
    modal_basis(vehicle)     # as run_validation: the FE modes before the pool
    for _, mass, susp in cfg.robustness:
        modal_basis(work.vehicle_variant(vehicle, mass, susp))
    modes_s = time.perf_counter() - t0
    cases = _cases(cfg, vehicle, setup)
    runner = work.ValidationRunner()
    timers = Timers()
    design_s: dict = {}
    case_s: dict[str, float] = {}
    by_design: dict[str, Any] = {}
    by_case: dict[str, list[tuple[float, float]]] = defaultdict(list)
    all_calls: dict[tuple[str, ...], list[float]] = defaultdict(list)
    designs: dict = {}
    def scale(c: Case) -> float:
        """Stepping of ``c`` in the job against here: its record there (the formulation
        check's own, at most the job's) over its record here."""
        here = c.option("duration_s", cfg.duration_s)
        there = (min(cfg.formulation_check_s, args.job_duration_s) if c.kind == "formulation"
                 else args.job_duration_s)
        return (cfg.lead_in_s + there) / (cfg.lead_in_s + here)

    with timers.installed():
        keys = list(dict.fromkeys(c.design for c in cases if c.design is not None))
        for k in keys:
            t = time.perf_counter()
            designs[k] = runner.design([k])[0]
            design_s[k] = time.perf_counter() - t
            calls = timers.take()
            for p, v in calls.items():
                all_calls[("designs",) + p].extend(v)
            info = getattr(designs[k], "info", {})
            by_design[f"{k.controller} {k.stage}"] = {
                "wall_s": design_s[k], "sb10ad_calls": info.get("sb10ad_calls"),
                "failed": getattr(designs[k], "message", None),
                "steps": {" > ".join(p): sum(v) for p, v in calls.items()}}
        for c in cases:
            t = time.perf_counter()
            runner.simulate([c], [designs.get(c.design)])
            wall = time.perf_counter() - t
            calls = timers.take()
            step = stepping_s()
            case_s[c.key()] = wall + (scale(c) - 1.0) * step
            by_case[case_label(c)].append((wall, step))
            for p, v in calls.items():
                all_calls[("cases",) + p].extend(v)
    sched = replay(cases, runner, design_s, case_s, args.workers)
    total_design = sum(design_s.values())
    total_case = sum(w for v in by_case.values() for w, _ in v)
    total_step = sum(s for v in by_case.values() for _, s in v)
    print(f"validation job breakdown: {len(cases)} cases, {len(design_s)} designs, records "
          f"{cfg.duration_s:g} s (+{cfg.lead_in_s:g} s lead-in); FE modes {modes_s:.1f} s")
    print(f"\n{'design':<24} {'wall s':>8} {'sb10ad':>7}")
    for name, d in by_design.items():
        print(f"{name:<24} {d['wall_s']:8.2f} {d['sb10ad_calls'] or '-':>7}")
    print(f"\n{'case group':<48} {'n':>3} {'median s':>9} {'stepping s':>11}")
    for name in sorted(by_case):
        v = by_case[name]
        print(f"{name:<48} {len(v):3d} {statistics.median(w for w, _ in v):9.2f} "
              f"{statistics.median(s for _, s in v):11.3f}")
    print(f"\n{'step (nested)':<42} {'calls':>5} {'total s':>9} {'median s':>9}")
    print("\n".join(fmt_tree(all_calls)))
    se = importlib.import_module("railride.validation.stability_evidence")
    try:
        run_cache = importlib.import_module("railride.fmbs.linear_cache").LINEARISED
    except ImportError:     # a version without the caches (a "before" measurement)
        run_cache = None
    caches = {name: {"hits": c.hits, "misses": c.misses}
              for name, c in (("run linearisations", run_cache),
                              ("stability vehicles", getattr(se, "VEHICLES", None)),
                              ("stability loops", getattr(se, "LOOPS", None))) if c is not None}
    print("\ncaches (one process): " + ", ".join(f"{k} {v['hits']} hits / {v['misses']} misses"
                                                 for k, v in caches.items()))
    print(f"\ntotals: designs {total_design:.1f} s, cases {total_case:.1f} s (stepping "
          f"{total_step:.1f} s at {cfg.duration_s:g} s records)")
    print(f"replay on {args.workers} workers with {args.job_duration_s:g} s records: "
          f"makespan {sched['makespan_s']:.1f} s, busy {sched['busy_s']:.1f} s, idle "
          f"{sched['idle_s']:.1f} s, last design known at {sched['last_design_known_s']:.1f} s")
    if args.json:
        out = {"config": {"duration_s": cfg.duration_s, "quick": args.quick,
                          "cases": len(cases), "workers": args.workers},
               "fe_modes_s": modes_s, "designs": by_design,
               "case_groups": {k: {"n": len(v), "median_s": statistics.median(w for w, _ in v),
                                   "median_stepping_s": statistics.median(s for _, s in v)}
                               for k, v in by_case.items()},
               "steps": {" > ".join(p): {"calls": len(v), "total_s": sum(v),
                                         "median_s": statistics.median(v)}
                         for p, v in all_calls.items()},
               "replay": sched, "caches": caches}
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
