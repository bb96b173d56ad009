"""Benchmark: cost of the Python calls in the 3-D model's step callback, per step.

On the built-in vehicle (rigid car body, built and assembled, not run) it times what the
step callback of :meth:`railride.fmbs.FmbsVehicle.run` does per solver step:

* ``rail_offsets``: the eight contact connectors' rail offsets (``SetObjectParameter``);
* ``flange_stops_all``: the eight flange stops set at every step (as before the stop
  follower);
* ``flange_stops_follower``: :class:`railride.fmbs.flange.StopFollower` with the wheelsets
  inside their clearance (nothing to set, the common case);
* ``state_read``: coordinates and velocities read once;
* ``contact_check``: the eight normal forces from that state
  (:meth:`railride.fmbs.inputs.ContactMonitor.normal_forces`).

Medians over ``--repeats`` blocks of ``--calls`` calls, in microseconds per step, and the
ratio of the stop follower's cost to setting every stop. Prints JSON. Usage::

    python benchmarks/callback.py [--calls 5000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from railride.fmbs import FmbsVehicle, SolverSettings
from railride.vehicle import load_vehicle


def per_call_us(fn, calls: int, repeats: int) -> float:
    """Median time of one call of ``fn`` [us] over ``repeats`` blocks of ``calls``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        times.append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    vehicle = load_vehicle()
    fm = FmbsVehicle(vehicle, 120.0 / 3.6, False, settings=SolverSettings(step_s=1e-3))
    mbs, sd = fm.mbs, fm.mbs.systemData
    set_par = mbs.SetObjectParameter
    rbsds = [pair[0] for pair in fm.model.contact.values()]
    offset = [0.0] * 6
    stops = fm.flanges.connectors
    follower = fm.flanges.follower(mbs, fm.model.wheelset_nodes)
    c = fm.flanges.clearance
    upper, lower = np.full(4, c), np.full(4, -c)
    q, q_t = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t()
    rail_force = np.zeros(8)

    def set_all_stops():
        for obj in stops:
            set_par(obj, "limitStopsUpper", c)
            set_par(obj, "limitStopsLower", -c)

    cases = {
        "rail_offsets": lambda: [set_par(o, "offset", offset) for o in rbsds],
        "flange_stops_all": set_all_stops,
        "flange_stops_follower": lambda: follower(q, upper, lower),
        "state_read": lambda: (sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t()),
        "contact_check": lambda: fm.monitor.normal_forces(rail_force, q, q_t),
    }
    out = {name: per_call_us(fn, args.calls, args.repeats) for name, fn in cases.items()}
    assert follower.updates == 0          # the wheelsets stayed inside the clearance
    print(json.dumps({"us_per_step": out, "calls": args.calls, "repeats": args.repeats,
                      "follower_over_all_stops": out["flange_stops_follower"]
                      / out["flange_stops_all"]}, indent=2))


if __name__ == "__main__":
    main()
