"""Accuracy of the linearised run formulation against the multibody run (railride.fmbs.linear_run).

Short runs on the formulation tests' track (FRA class 5, 200 m, seed 3, 120 km/h, 2 s
analysed after a 1 s lead-in, 1 ms step) and, with ``--validation``, on the validation's
track with its H-infinity active-secondary design (as benchmarks/fmbs.py, 5 s after 2 s):

* Wk RMS deviation (front / centre / rear) of the linearised run from the multibody run
  (constant-mass FE car body or rigid): passive vertical-only and four-channel, with the
  stiff rods' force beyond its linear part (the default) and with the rods linear
  (``linear_rod_terms=False``, ``+rods-linear``), LQG active secondary, semi-active
  valve (LQG, valve mode), and the RMS device force of the controlled runs;
* the semi-active valve's non-dissipative fraction and coefficient range;
* ``--validation``: the same deviation for the H-infinity design (also with the rods
  linear at 1 ms), and both formulations
  at half the step (0.5 ms, the controller still at 1 kHz): how much of the deviation is
  the step (the linearised run is exact in the step; the multibody run is not).

Prints JSON. Usage::

    python benchmarks/linear_run.py [--validation] [--no-short]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings

import numpy as np

from railride.comfort.ride import ride_metrics
from railride.control import ControlPlant, Controller, design_lqg
from railride.fmbs import ActuatorInput, SolverSettings, simulate_inputs, simulate_track
from railride.fmbs.sensors import device_force_summary
from railride.track import Irregularity
from railride.vehicle import load_vehicle

POSITIONS = ("front", "centre", "rear")


def _run(vehicle, track, flexible, settings, actuators=None, channels=None):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        r = simulate_track(vehicle, track, 120 / 3.6, duration_s=2.0, lead_in_s=1.0,
                           flexible=flexible, actuators=actuators, channels=channels,
                           settings=settings)
    return r


def _summary(r) -> dict:
    out = {"rms_wk": {p: float(v) for p, v in ride_metrics(r).rms_wk.items()}}
    forces = device_force_summary(r)
    if forces:
        out["rms_force_n"] = forces["rms_n"]
        out["non_dissipative_fraction"] = forces["non_dissipative_fraction"]
    st = r.metadata["solver_statistics"]
    out["realtime_factor_cpu"] = r.metadata["steps"] * r.metadata["solver"]["step_s"] / max(
        st["cpu_time_s"], 1e-12)
    out["flange_contact_share"] = r.metadata["flange_contact_share"]
    return out


def _deviation(new: dict, ref: dict) -> dict:
    return {p: new["rms_wk"][p] / ref["rms_wk"][p] - 1.0 for p in POSITIONS}


def short_runs(vehicle, basis) -> dict:
    track = Irregularity.from_spectrum("fra5", length_m=200.0, seed_or_rng=3)
    mb = SolverSettings(step_s=1e-3)
    lin = SolverSettings(step_s=1e-3, vehicle_formulation="linearised")
    rods = SolverSettings(step_s=1e-3, vehicle_formulation="linearised", linear_rod_terms=False)
    out: dict = {}
    cases = {"passive_vertical": (None, ("vertical",)), "passive_four_channels": (None, None)}
    lqg = design_lqg(ControlPlant.from_vehicle(vehicle, "active-secondary"), 1.0, 1000.0)
    semi = design_lqg(ControlPlant.from_vehicle(vehicle, "semi-active-secondary"), 1.0, 1000.0)
    cases["lqg_active_secondary_four_channels"] = (lqg, None)
    cases["lqg_active_secondary_vertical"] = (lqg, ("vertical",))
    cases["semi_active_valve_four_channels"] = (semi, None)
    for body_name, body in (("rigid", False), ("flexible", basis)):
        for name, (ctrl, channels) in cases.items():
            res = {}
            for form, st in (("multibody", mb), ("linearised", lin),
                             ("linearised+rods-linear", rods)):
                act = None if ctrl is None else ActuatorInput(Controller(ctrl), "secondary")
                res[form] = _summary(_run(vehicle, track, body, st, act, channels))
            entry = {"multibody": res["multibody"], "linearised": res["linearised"],
                     "linearised+rods-linear": res["linearised+rods-linear"],
                     "rms_wk_deviation": _deviation(res["linearised"], res["multibody"]),
                     "rms_wk_deviation_rods_linear": _deviation(res["linearised+rods-linear"],
                                                         res["multibody"])}
            if "rms_force_n" in res["multibody"]:
                entry["rms_force_deviation"] = {
                    d: res["linearised"]["rms_force_n"][d] / f - 1.0
                    for d, f in res["multibody"]["rms_force_n"].items()}
                entry["rms_force_deviation_rods_linear"] = {
                    d: res["linearised+rods-linear"]["rms_force_n"][d] / f - 1.0
                    for d, f in res["multibody"]["rms_force_n"].items()}
            out[f"{body_name}_{name}"] = entry
            print(f"{body_name}_{name}", json.dumps(entry["rms_wk_deviation"]), file=sys.stderr)
    return out


def validation_case() -> dict:
    """The validation track and H-inf design (benchmarks/fmbs.py), 1 ms and 0.5 ms."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import fmbs as bench

    out: dict = {}
    ref = None
    for step in (1e-3, 5e-4):
        args = bench.parse_args(["--duration-s", "5", "--lead-in-s", "2", "--step-s", str(step),
                                 "--variants", "constant-mass"])
        vehicle, cfg, basis, ctrl, track, wi, cases = bench.setup(args)
        forms = [("multibody", {}), ("linearised", {})]
        if step == 1e-3:
            forms.append(("linearised+rods-linear", {"linear_rod_terms": False}))
        for form, extra in forms:
            st = SolverSettings(step_s=step, vehicle_formulation=form.split("+")[0], **extra)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                r = simulate_inputs(vehicle, wi, 2.0, basis,
                                    ActuatorInput(Controller(ctrl), "secondary"), st)
            s = _summary(r)
            ref = ref or s
            out[f"{form}_{step * 1e3:g}ms"] = {**s, "rms_wk_deviation_vs_multibody_1ms":
                                               _deviation(s, ref)}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--validation", action="store_true",
                    help="also the validation track with its H-inf design, 1 ms and 0.5 ms")
    ap.add_argument("--no-short", action="store_true", help="skip the short runs")
    args = ap.parse_args()
    from railride.carbody_fe import modal_basis

    vehicle = load_vehicle()
    out = {} if args.no_short else {"short_runs": short_runs(vehicle, modal_basis(vehicle))}
    if args.validation:
        out["validation_hinf_active_secondary"] = validation_case()
    print(json.dumps(out, indent=2, default=lambda x: float(x) if np.isscalar(x) else str(x)))


if __name__ == "__main__":
    main()
