"""Benchmark: speed of the 3-D Exudyn vehicle - car-body formulations, passive and controlled.

One run measures, at the validation's solver step (1 ms) and on its track (FRA class 5,
seed 1, 1-150 m, 120 km/h, all four irregularity channels):

* variants: rigid car body, flexible car body as Exudyn's ``ObjectFFRFreducedOrder``
  (``ffrf``, the reference) and as the constant-mass small-rotation body
  (``constant-mass``), and the rigid and constant-mass ones with the suspension as one
  linear element (``+linear-suspension``, railride.fmbs.linear_suspension), and the rigid
  and constant-mass vehicles linearised about their static state and run as a linear
  system (``+linearised``, railride.fmbs.linear_run; its real-time factor is that of the
  stepping loop, the linearisation and discretisation are ``setup_time_s``), each passive
  and with the validation's H-infinity active-secondary
  controller at 1 kHz in the step callback (designed as ``railride validate`` designs it:
  design model ``matched``, i.e. the FE-matched simplified model for the flexible car and
  the rigid one for the rigid car; ``--design-model`` for another);
* per variant (medians over ``--repeats`` runs, variants interleaved so that a change of the
  machine's load hits all of them alike): real-time factor (simulated time / wall time of
  the time integration, and / its process CPU time), the Python callback's share, Newton
  iterations per step, Jacobian updates, Wk RMS front / centre / rear;
* ratios in the same process: speed-up of each variant against ``ffrf`` (passive and
  controlled) and against the variant it simplifies (``REFERENCES``), flexible / rigid
  time, Wk RMS deviation of each formulation from ``ffrf`` and from that variant;
* one extra run per variant with Exudyn's timers on: where the step goes (shares of the
  solver's time: right-hand side, mass matrix, Newton update, Python callback, sensor
  output, ...);
* ``--exudyn-modules``: the controlled flexible variants once more in child processes with
  Exudyn's range-checked and its fast module (``RAILRIDE_EXUDYN``, railride._exudyn),
  alternating, and the ratio of their real-time factors (module chosen at import, so
  both run in children of this one benchmark run);
* ``--semi-active``: the flexible variants also with the validation's H-inf semi-active
  secondary and primary designs (valve devices, designed about the passive dampers):
  the loop the validation's semi-active cases run;
* ``--scaling``: the FFRF body alone (on six springs at its interface nodes, gravity) with
  all shell nodes or only the interface and sensor nodes, and 10 / 20 / 30 modes: the
  object's cost per step against its node and mode count, both formulations.

Prints JSON. Usage::

    python benchmarks/fmbs.py [--duration-s 10] [--lead-in-s 2] [--repeats 3] [--scaling]
        [--semi-active] [--variants constant-mass,constant-mass+linearised] [--no-profile]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time
import warnings

import numpy as np

from railride.carbody_fe import modal_basis
from railride.comfort.ride import ride_metrics
from railride.control import Controller
from railride.fmbs import ActuatorInput, SolverSettings, simulate_inputs
from railride.track import wheel_inputs
from railride.validation import (ValidationConfig, build_track, design_carbody,
                                 design_scheme_controller)
from railride.vehicle import load_vehicle

TRACK = {"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]}   # the validation's default
VARIANTS = (("rigid", False, "ffrf", "connectors", "multibody"),
            ("ffrf", True, "ffrf", "connectors", "multibody"),
            ("constant-mass", True, "constant-mass", "connectors", "multibody"),
            ("rigid+linear-suspension", False, "ffrf", "linear", "multibody"),
            ("constant-mass+linear-suspension", True, "constant-mass", "linear", "multibody"),
            ("rigid+linearised", False, "ffrf", "connectors", "linearised"),
            ("constant-mass+linearised", True, "constant-mass", "connectors", "linearised"))
"""(name, flexible car body, car-body formulation, suspension formulation, vehicle
formulation)."""
REFERENCES = {"rigid+linear-suspension": "rigid", "constant-mass": "ffrf",
              "constant-mass+linear-suspension": "constant-mass",
              "rigid+linearised": "rigid", "constant-mass+linearised": "constant-mass"}
"""Each faster variant against the one it simplifies (same process)."""
SEMI_ACTIVE = (("semi-active-secondary", "secondary"), ("semi-active-primary", "primary"))
"""``--semi-active``: (scheme, stage) of the extra controlled cases."""
TIMED = ("realtime_factor", "realtime_factor_cpu", "callback_share",
         "newton_iterations_per_step")


def hinf_design(vehicle, cfg: ValidationConfig, flexible: bool,
                scheme: str = "active-secondary"):
    """The validation's H-inf design of ``scheme`` (same track weights, weights, level,
    rate, semi-active design rule; design model resolved for the rigid or flexible car as
    the validation does)."""
    return design_scheme_controller(
        vehicle, scheme, "hinf", cfg.hinf_sf, TRACK,
        design_speed_kmh=cfg.speed_kmh, fs_hz=cfg.fs_hz,
        design_model=design_carbody(cfg.design_model, flexible),
        actuator_f_high_hz=cfg.actuator_f_high_hz, lead_in_s=cfg.lead_in_s,
        actuator_level_per_n=cfg.actuator_level_per_n, flexible=flexible,
        semi_active_design=cfg.semi_active_design).matrices


def run_once(vehicle, wi, lead_in, flexible, settings, ctrl, stage="secondary"):
    actuators = None if ctrl is None else ActuatorInput(Controller(ctrl), stage)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        r = simulate_inputs(vehicle, wi, lead_in, flexible, actuators, settings)
    m = r.metadata
    st = m["solver_statistics"]
    sim_time = m["steps"] * settings.step_s
    out = {"realtime_factor": m["realtime_factor"],
           "realtime_factor_cpu": sim_time / st["cpu_time_s"],
           "callback_share": m["callback_share"],
           "newton_iterations_per_step": st["newton_iterations_per_step"],
           "jacobian_updates": st["jacobian_updates"],
           "rms_wk": {p: float(v) for p, v in ride_metrics(r).rms_wk.items()},
           "setup_time_s": st.get("setup_time_s", 0.0),
           "warnings": sorted({str(w.message)[:80] for w in caught})}
    if "timers_s" in st:
        t = st["timers_s"]
        out["timer_share"] = {k: v / t["total"] for k, v in t.items() if k != "total"}
        out["timer_total_s"] = t["total"]
    for dev in ("s1", "p1"):
        if f"force_{dev}" in r.signals:
            keep = r.time_s >= lead_in
            out[f"rms_force_{dev}_n"] = float(np.sqrt(np.mean(r[f"force_{dev}"][keep] ** 2)))
    return out


def scaling(vehicle, basis, n_steps: int, repeats: int) -> dict:
    """Cost per step of the FFRF body alone against its node and mode count."""
    import exudyn as exu
    from exudyn.itemInterface import (MarkerBodyPosition, MarkerSuperElementPosition,
                                      ObjectConnectorCartesianSpringDamper, ObjectGround)

    from railride.carbody_fe.ffrf import add_ffrf_body
    from railride.fmbs.flexible import truncated_basis

    full = truncated_basis(basis, 30.0)
    x = np.asarray(full.nodes)
    floor = np.flatnonzero(np.abs(x[:, 2] - vehicle.carbody.shell.floor_height_above_rail)
                           < 1e-3)
    lt, ys = vehicle.bogie.semi_base, vehicle.secondary.air_spring_semi_spacing
    targets = [(sx * lt, sy * ys) for sx in (1, -1) for sy in (1, -1)] + [(0.0, 0.0),
                                                                          (lt, 0.0)]
    anchors = [int(floor[np.argmin(np.hypot(x[floor, 0] - px, x[floor, 1] - py))])
               for px, py in targets]
    interface = sorted({i for _, idx in full.interfaces for i in idx} | set(anchors))

    def subset(b, nodes, n_modes):
        nodes = np.asarray(nodes)
        return dataclasses.replace(
            b, nodes=np.asarray(b.nodes)[nodes], nodal_mass=np.asarray(b.nodal_mass)[nodes],
            modes=np.asarray(b.modes)[nodes][:, :, :n_modes], triangles=np.array([[0, 1, 2]]),
            modal_mass=np.asarray(b.modal_mass)[:n_modes],
            modal_stiffness=np.asarray(b.modal_stiffness)[:n_modes],
            frequencies=np.asarray(b.frequencies)[:n_modes],
            damping=np.asarray(b.damping)[:n_modes], labels=b.labels[:n_modes],
            key="")   # not the full basis: no reuse of its prepared interface

    def time_body(b, anchor_idx, formulation):
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        out = add_ffrf_body(mbs, b, gravity=(0.0, 0.0, -9.81), formulation=formulation)
        ground = mbs.AddObject(ObjectGround())
        weight = float(np.sum(b.nodal_mass)) * 9.81
        for i in anchor_idx:
            mg = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground,
                                                  localPosition=list(np.asarray(b.nodes)[i])))
            mb = mbs.AddMarker(MarkerSuperElementPosition(
                bodyNumber=out["oFFRFreducedOrder"], meshNodeNumbers=[int(i)],
                weightingFactors=[1.0]))
            k = 1e6
            mbs.AddObject(ObjectConnectorCartesianSpringDamper(
                markerNumbers=[mg, mb], stiffness=[k] * 3, damping=[1e4] * 3,
                offset=[0.0, 0.0, weight / len(anchor_idx) / k]))
        mbs.Assemble()
        sim = SolverSettings(step_s=1e-3).simulation_settings(n_steps)
        times = []
        for _ in range(repeats):
            t0 = time.process_time()   # each solve starts from the initial values
            mbs.SolveDynamic(sim)
            times.append(time.process_time() - t0)
        return statistics.median(times) / n_steps

    res = {"n_steps": n_steps, "nodes_all": int(x.shape[0]), "nodes_reduced": len(interface),
           "cpu_time_per_step_us": {}}
    for formulation in ("ffrf", "constant-mass"):
        rows = {}
        for n_modes in (10, 20, 30):
            for label, nodes in (("all", np.arange(x.shape[0])), ("reduced", interface)):
                b = subset(full, nodes, n_modes)
                pos = {int(n): k for k, n in enumerate(np.asarray(nodes))}
                rows[f"{label}_nodes_{n_modes}_modes"] = 1e6 * time_body(
                    b, [pos[a] for a in anchors], formulation)
        res["cpu_time_per_step_us"][formulation] = rows
        r = rows
        dn = res["nodes_all"] - res["nodes_reduced"]
        res.setdefault("per_node_us", {})[formulation] = (
            (r["all_nodes_30_modes"] - r["reduced_nodes_30_modes"]) / dn)
        res.setdefault("per_mode_us", {})[formulation] = (
            (r["reduced_nodes_30_modes"] - r["reduced_nodes_10_modes"]) / 20)
    return res


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=10.0, help="analysed duration [s]")
    ap.add_argument("--lead-in-s", type=float, default=2.0)
    ap.add_argument("--speed-kmh", type=float, default=120.0)
    ap.add_argument("--step-s", type=float, default=1.0e-3)
    ap.add_argument("--repeats", type=int, default=3, help="runs per variant (medians)")
    ap.add_argument("--scaling", action="store_true",
                    help="also the FFRF body's cost against node and mode count")
    ap.add_argument("--exudyn-modules", action="store_true",
                    help="also compare Exudyn's checked and fast modules (child processes)")
    ap.add_argument("--module-repeats", type=int, default=2,
                    help="child runs per module and case (medians)")
    ap.add_argument("--no-profile", action="store_true", help="skip the timer runs")
    ap.add_argument("--design-model", choices=("matched", "beam", "fe", "rigid"),
                    default="matched",
                    help="design model of the H-inf controller (validate --design-model); "
                         "default matched: fe for the flexible car, rigid for the rigid one")
    ap.add_argument("--semi-active", action="store_true",
                    help="also the validation's H-inf semi-active secondary and primary "
                         "designs (valve devices), flexible car body variants only")
    ap.add_argument("--variants", help="comma-separated subset of the variants (names as in "
                    "the output without _passive/_controlled; ffrf is always run)")
    ap.add_argument("--child", help=argparse.SUPPRESS)   # one run of one case, JSON line
    return ap.parse_args(argv)


def setup(args):
    """Vehicle, modal basis, controller design, wheel inputs and the case list."""
    vehicle = load_vehicle()
    cfg = ValidationConfig(design_model=args.design_model)
    basis = modal_basis(vehicle)
    ctrls = {flex: hinf_design(vehicle, cfg, flex) for flex in (False, True)}
    v = args.speed_kmh / 3.6
    run_s = args.lead_in_s + args.duration_s
    fs = 1.0 / args.step_s
    t = np.arange(int(round(run_s * fs)) + 1) / fs
    span = max(vehicle.axle_x) - min(vehicle.axle_x)
    track = build_track(TRACK, max(v * run_s + span + 10.0, TRACK["band_m"][1]))
    wi = wheel_inputs(track, v, t, vehicle.axle_x)
    keep = None if not args.variants else set(args.variants.split(",")) | {"ffrf"}
    cases = {f"{name}_{mode}": (flex, form, susp, vform,
                                ctrls[flex] if mode == "controlled" else None, "secondary")
             for mode in ("passive", "controlled") for name, flex, form, susp, vform in VARIANTS
             if keep is None or name in keep}
    for mode, stage in (SEMI_ACTIVE if args.semi_active else ()):
        ctrl = hinf_design(vehicle, cfg, True, mode)
        cases.update({f"{name}_{mode}": (flex, form, susp, vform, ctrl, stage)
                      for name, flex, form, susp, vform in VARIANTS
                      if flex and (keep is None or name in keep)})
    return vehicle, cfg, basis, ctrls[True], track, wi, cases


def run_case(args, vehicle, basis, wi, case, timers=False):
    flex, form, susp, vform, c, stage = case
    st = SolverSettings(step_s=args.step_s, carbody_formulation=form,
                        suspension_formulation=susp, timers=timers, vehicle_formulation=vform)
    return run_once(vehicle, wi, args.lead_in_s, basis if flex else False, st, c, stage)


def module_comparison(args) -> dict:
    """Controlled flexible runs in child processes, checked vs fast Exudyn module."""
    names = ("constant-mass_controlled", "ffrf_controlled")
    base = [sys.executable, os.path.abspath(__file__), "--duration-s", str(args.duration_s),
            "--lead-in-s", str(args.lead_in_s), "--speed-kmh", str(args.speed_kmh),
            "--step-s", str(args.step_s), "--design-model", args.design_model]
    got: dict = {n: {"checked": [], "fast": []} for n in names}
    for _ in range(max(1, args.module_repeats)):
        for name in names:
            for module in ("checked", "fast"):
                env = {**os.environ, "RAILRIDE_EXUDYN": module}
                out = subprocess.run(base + ["--child", name], env=env, check=True,
                                     capture_output=True, text=True).stdout
                got[name][module].append(json.loads(out.strip().splitlines()[-1]))
    res = {}
    for name, by in got.items():
        med = {m: float(np.median([r["realtime_factor_cpu"] for r in rs]))
               for m, rs in by.items()}
        res[name] = {
            "realtime_factor_cpu": med, "fast_over_checked": med["fast"] / med["checked"],
            "modules": {m: rs[0]["exudyn_module"] for m, rs in by.items()},
            "rms_wk_deviation_fast_vs_checked": {
                p: by["fast"][0]["rms_wk"][p] / by["checked"][0]["rms_wk"][p] - 1.0
                for p in by["checked"][0]["rms_wk"]}}
    return res


def main() -> None:
    args = parse_args()
    vehicle, cfg, basis, ctrl, track, wi, cases = setup(args)
    if args.child:
        from railride._exudyn import loaded_module_name

        r = run_case(args, vehicle, basis, wi, cases[args.child])
        print(json.dumps({**r, "exudyn_module": loaded_module_name()}))
        return
    out = {"speed_kmh": args.speed_kmh, "track": track.source, "step_s": args.step_s,
           "duration_s": args.duration_s, "lead_in_s": args.lead_in_s,
           "repeats": args.repeats, "controller": {
               "scheme": "active-secondary", "design": "hinf", "fs_hz": cfg.fs_hz,
               "design_model": cfg.design_model, "order": int(ctrl.order)}}
    runs: dict[str, list] = {name: [] for name in cases}
    for _ in range(max(1, args.repeats)):
        for name, case in cases.items():
            runs[name].append(run_case(args, vehicle, basis, wi, case))
    res = {}
    for name, rs in runs.items():
        res[name] = {**{k: float(np.median([r[k] for r in rs])) for k in TIMED},
                     "jacobian_updates": rs[0]["jacobian_updates"], "rms_wk": rs[0]["rms_wk"],
                     "setup_time_s": float(np.median([r["setup_time_s"] for r in rs])),
                     "warnings": rs[0]["warnings"],
                     "realtime_factor_all": [r["realtime_factor"] for r in rs]}
        res[name].update({k: v for k, v in rs[0].items() if k.startswith("rms_force_")})
    if not args.no_profile:
        for name, case in cases.items():
            if case[3] != "multibody":      # no Exudyn timers in the linearised loop
                continue
            p = run_case(args, vehicle, basis, wi, case, timers=True)
            res[name]["timer_share"] = p.get("timer_share")
            res[name]["timer_realtime_factor"] = p["realtime_factor"]
    out["variants"] = res
    ratios: dict[str, dict] = {}
    for mode in ("passive", "controlled") + tuple(m for m, _ in SEMI_ACTIVE):
        if f"ffrf_{mode}" not in res:
            continue
        ref = res[f"ffrf_{mode}"]
        for name, *_ in VARIANTS:
            if f"{name}_{mode}" not in res:
                continue
            r = res[f"{name}_{mode}"]
            ratios.setdefault("speedup_vs_ffrf", {})[f"{name}_{mode}"] = {
                "wall": r["realtime_factor"] / ref["realtime_factor"],
                "cpu": r["realtime_factor_cpu"] / ref["realtime_factor_cpu"]}
            ratios.setdefault("rms_wk_deviation_vs_ffrf", {})[f"{name}_{mode}"] = {
                p: r["rms_wk"][p] / ref["rms_wk"][p] - 1.0 for p in ref["rms_wk"]}
            if name in REFERENCES and f"{REFERENCES[name]}_{mode}" in res:
                base = res[f"{REFERENCES[name]}_{mode}"]
                key = f"{name}_{mode} vs {REFERENCES[name]}"
                ratios.setdefault("speedup_vs_reference", {})[key] = {
                    "wall": r["realtime_factor"] / base["realtime_factor"],
                    "cpu": r["realtime_factor_cpu"] / base["realtime_factor_cpu"]}
                ratios.setdefault("rms_wk_deviation_vs_reference", {})[key] = {
                    p: r["rms_wk"][p] / base["rms_wk"][p] - 1.0 for p in base["rms_wk"]}
        pairs = (("rigid", "ffrf"), ("rigid", "constant-mass"),
                 ("rigid", "constant-mass+linear-suspension"),
                 ("rigid+linearised", "constant-mass+linearised"))
        ratios.setdefault("flexible_over_rigid_time", {})[mode] = {
            name: {k: res[f"{rig}_{mode}"][k] / res[f"{name}_{mode}"][k]
                   for k in ("realtime_factor", "realtime_factor_cpu")}
            for rig, name in pairs if f"{rig}_{mode}" in res and f"{name}_{mode}" in res}
    out["ratios"] = ratios
    if args.scaling:
        out["ffrf_body_scaling"] = scaling(vehicle, basis, 2000, max(1, args.repeats))
    if args.exudyn_modules:
        out["exudyn_modules"] = module_comparison(args)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
