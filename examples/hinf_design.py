"""One H-infinity design: the active secondary suspension on the seed's 9-DOF model.

Run: ``python examples/hinf_design.py``. Designs the controller at SF_Hinf = 1 with the
weights of the seed's Section 3.2 (track weights fitted to the wheelset inputs of the
track it then runs on), closes the loop on the 9-DOF model and prints the Wk RMS against
the passive car and the peak actuator force.
"""

from __future__ import annotations

import numpy as np

from railride.comfort.ride import ride_metrics
from railride.control import (ClosedLoopCase, ControlPlant, HinfWeights, design_hinf,
                              iter_closed_loop, track_weights_from_inputs)
from railride.ninedof.run import simulate_passive
from railride.schemes import LEAD_IN_S, REPORT_POSITIONS
from railride.track import Irregularity, wheel_inputs
from railride.vehicle import load_vehicle


def main(duration_s: float = 60.0, sf: float = 1.0) -> dict[str, object]:
    """Wk RMS passive and controlled [m/s^2], peak force [N] and the design record."""
    vehicle = load_vehicle()
    v, fs = 120 / 3.6, 1000.0
    t = np.arange(int((LEAD_IN_S + duration_s) * fs) + 1) / fs
    track = Irregularity.from_spectrum("fra5", length_m=v * t[-1] + 40.0, seed_or_rng=1,
                                       wavelength_min_m=1.0, wavelength_max_m=150.0)
    wi = wheel_inputs(track, v, t, vehicle.axle_x)
    plant = ControlPlant.from_vehicle(vehicle, "active-secondary")
    weights = HinfWeights(track_weights_from_inputs(wi.displacement, wi.velocity, fs, v))
    ctrl = design_hinf(plant, sf, fs, weights)
    passive = ride_metrics(simulate_passive(vehicle, wi.displacement, wi.velocity, fs,
                                            LEAD_IN_S)).rms_wk
    res = next(iter_closed_loop([ClosedLoopCase(plant, ctrl)], wi.displacement, wi.velocity,
                                fs, LEAD_IN_S, outputs=["acc_front", "acc_centre", "acc_rear",
                                                        *plant.force_names]))
    active = ride_metrics(res).rms_wk
    keep = res.time_s >= LEAD_IN_S
    peak = max(float(np.abs(res[f][keep]).max()) for f in plant.force_names)
    return {"passive": {p: passive[p] for p in REPORT_POSITIONS},
            "active": {p: active[p] for p in REPORT_POSITIONS}, "peak_force_n": peak,
            "gamma": ctrl.info["gamma"], "order": ctrl.info["order"]}


if __name__ == "__main__":
    r = main()
    for p in REPORT_POSITIONS:
        print(f"Wk RMS {p}: passive {r['passive'][p]:.3f}, active {r['active'][p]:.3f} m/s^2")
    print(f"peak force {r['peak_force_n'] / 1e3:.1f} kN; gamma {r['gamma']:.3g}, "
          f"order {r['order']}")
