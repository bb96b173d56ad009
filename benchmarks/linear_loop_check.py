"""Where the linearised run's controlled deviation comes from: loop timing or plant.

Rigid car body, 120 km/h, 1 ms step, the formulation tests' track (FRA class 5, 200 m,
seed 3) where a track is used, LQG active secondary at 1 kHz (railride.fmbs.linear_run
against the multibody run, railride.fmbs.control_hook):

* ``replay``: the multibody controlled run's command history played back open-loop (a
  controller that ignores its measurements) in the multibody run - equal Wk RMS means the
  step callback's timing (measurement of the state at ``t_k``, command acting from
  ``t_k``) is what the replay assumes, the convention the linearised loop follows - and in
  the linearised run (its open-loop deviation, which the closed loop reduces);
* ``transfer``: a multisine force on the front device on a perfect track, amplitude
  ratio and phase of the floor accelerations, linearised / multibody, per frequency (the
  plant and the force's timing at small strokes);
* ``amplitude``: prescribed device forces at full and at a tenth of the amplitude
  (secondary strokes ~18 mm and ~2 mm): relative error of the signals (std of the
  difference / std of the multibody signal) with the stiff rods linear and with their
  force beyond its linear part kept - an error that drops 100x for a 10x smaller
  amplitude is second order, the geometric nonlinearity, not timing;
* ``controlled``: Wk RMS deviation of the LQG-controlled run, rods kept and linear.

Prints JSON. Usage::

    python benchmarks/linear_loop_check.py
"""

from __future__ import annotations

import json
import warnings

import numpy as np

from railride.comfort.ride import ride_metrics
from railride.control import ControlPlant, Controller, design_lqg
from railride.fmbs import ActuatorInput, SolverSettings, simulate_inputs
from railride.track import Irregularity, WheelInputs, wheel_inputs
from railride.vehicle import load_vehicle

STEP = 1e-3
SPEED = 120.0 / 3.6
LEAD_S, RUN_S = 1.0, 3.0
POSITIONS = ("front", "centre", "rear")
MULTISINE_HZ = np.array([0.7, 1.3, 2.1, 4.3, 7.7, 11.3, 17.9, 29.3, 47.0])
PRESCRIBED_HZ = np.array([0.8, 1.3, 2.2, 3.7, 6.1])


class Table:
    """Commands from a table, one row per sample, whatever is measured."""

    dt_s = STEP

    def __init__(self, rows: np.ndarray) -> None:
        self.rows, self.k = rows, 0

    def reset(self) -> None:
        self.k = 0

    def step(self, measurements: np.ndarray) -> np.ndarray:
        u = self.rows[min(self.k, len(self.rows) - 1)]
        self.k += 1
        return u.copy()


def _settings(form: str, **kw) -> SolverSettings:
    return SolverSettings(step_s=STEP, vehicle_formulation=form, **kw)


def _run(vehicle, wi, ctrl, form: str, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return simulate_inputs(vehicle, wi, LEAD_S, False, ActuatorInput(ctrl, "secondary"),
                               _settings(form, **kw))


def _still(wi: WheelInputs) -> WheelInputs:
    zero = {f: 0.0 * getattr(wi, f) for f in (
        "displacement", "velocity", "alignment", "alignment_velocity", "cross_level",
        "cross_level_velocity", "gauge", "gauge_velocity")}
    return WheelInputs(time_s=wi.time_s, speed_ms=wi.speed_ms, axle_x_m=wi.axle_x_m,
                       track_distance_m=wi.track_distance_m, source="perfect track", **zero)


def _dev(new, ref) -> dict:
    a, b = ride_metrics(new).rms_wk, ride_metrics(ref).rms_wk
    return {p: a[p] / b[p] - 1.0 for p in POSITIONS}


def _rel_err(new, ref, names) -> dict:
    keep = ref.time_s >= LEAD_S
    return {k: float(np.std(new[k][keep] - ref[k][keep]) / np.std(ref[k][keep]))
            for k in names}


def main() -> None:
    vehicle = load_vehicle()
    track = Irregularity.from_spectrum("fra5", length_m=200.0, seed_or_rng=3)
    t = np.arange(int(round((LEAD_S + RUN_S) / STEP)) + 1) * STEP
    wi = wheel_inputs(track, SPEED, t, vehicle.axle_x)
    lqg = design_lqg(ControlPlant.from_vehicle(vehicle, "active-secondary"), 1.0, 1.0 / STEP)
    out: dict = {"step_s": STEP, "speed_kmh": 120.0, "lead_in_s": LEAD_S,
                 "analysed_s": RUN_S}

    # replay: the multibody run's own commands, open-loop
    ref = _run(vehicle, wi, Controller(lqg), "multibody")
    table = np.column_stack([ref["cmd_s1"], ref["cmd_s2"]])[1:]   # sample k: row k + 1
    again = _run(vehicle, wi, Table(table), "multibody")
    lin_open = _run(vehicle, wi, Table(table), "linearised")
    out["replay"] = {"multibody_replay_vs_controlled": _dev(again, ref),
                     "linearised_open_loop_vs_multibody": _dev(lin_open, ref)}

    # transfer: multisine on the front device, perfect track
    still = _still(wi)
    k = np.arange(len(t))[:, None]
    sine = 2000.0 * np.sum(np.sin(2 * np.pi * MULTISINE_HZ * k * STEP + MULTISINE_HZ), axis=1)
    rows = np.column_stack([sine, np.zeros_like(sine)])
    runs = {f: _run(vehicle, still, Table(rows), f) for f in ("multibody", "linearised")}
    keep = runs["multibody"].time_s >= LEAD_S
    tt = runs["multibody"].time_s[keep]
    basis = np.column_stack([g(2 * np.pi * f * tt) for f in MULTISINE_HZ
                             for g in (np.sin, np.cos)] + [np.ones(tt.size)])
    transfer = {}
    for name in ("acc_front", "acc_centre", "acc_rear"):
        z = {}
        for f, r in runs.items():
            c = np.linalg.lstsq(basis, r[name][keep], rcond=None)[0]
            z[f] = c[0:-1:2] + 1j * c[1::2]
        q = z["linearised"] / z["multibody"]
        transfer[name] = {"amplitude_ratio_minus_1": (np.abs(q) - 1.0).round(5).tolist(),
                          "phase_deg": np.degrees(np.angle(q)).round(3).tolist()}
    out["transfer"] = {"frequencies_hz": MULTISINE_HZ.tolist(), **transfer}

    # amplitude: prescribed forces, full and a tenth
    signals = ("acc_front", "acc_centre", "acc_rear", "carbody_acc_x", "pitch_bogie1")
    mix = np.array([1, -1, 1, -1, 1])
    amp = {}
    for scale in (1.0, 0.1):
        u = scale * 3000.0 * np.sin(2 * np.pi * PRESCRIBED_HZ * k * STEP + PRESCRIBED_HZ)
        rows = np.column_stack([u.sum(axis=1), (u * mix).sum(axis=1)])
        mb = _run(vehicle, still, Table(rows), "multibody")
        amp[f"scale_{scale:g}"] = {
            "stroke_s1_std_m": float(np.std(mb["stroke_s1"][mb.time_s >= LEAD_S])),
            "rods_kept": _rel_err(_run(vehicle, still, Table(rows), "linearised"), mb,
                                  signals),
            "rods_linear": _rel_err(_run(vehicle, still, Table(rows), "linearised",
                                         linear_rod_terms=False), mb, signals)}
    out["amplitude"] = amp

    # controlled
    out["controlled"] = {
        "rods_kept": _dev(_run(vehicle, wi, Controller(lqg), "linearised"), ref),
        "rods_linear": _dev(_run(vehicle, wi, Controller(lqg), "linearised",
                                 linear_rod_terms=False), ref)}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
