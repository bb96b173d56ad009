"""Passive 9-DOF run of the built-in trailer car on an FRA class 5 track at 120 km/h.

Run: ``python examples/ninedof_passive.py``. Prints the Wk-weighted RMS of the car-body
vertical acceleration over the front bogie, at the centre and over the rear bogie [m/s^2].
"""

from __future__ import annotations

import numpy as np

from railride.comfort.ride import ride_metrics
from railride.ninedof.run import simulate_passive
from railride.schemes import LEAD_IN_S
from railride.track import Irregularity, wheel_inputs
from railride.vehicle import load_vehicle


def main(duration_s: float = 60.0, speed_kmh: float = 120.0, seed: int = 1) -> dict[str, float]:
    """Wk RMS at front, centre and rear [m/s^2] of a passive run of ``duration_s`` [s]."""
    vehicle = load_vehicle()
    v, fs = speed_kmh / 3.6, 1000.0
    t = np.arange(int((LEAD_IN_S + duration_s) * fs) + 1) / fs
    track = Irregularity.from_spectrum("fra5", length_m=v * t[-1] + 40.0, seed_or_rng=seed,
                                       wavelength_min_m=1.0, wavelength_max_m=150.0)
    wi = wheel_inputs(track, v, t, vehicle.axle_x)
    result = simulate_passive(vehicle, wi.displacement, wi.velocity, fs, LEAD_IN_S)
    return ride_metrics(result).rms_wk


if __name__ == "__main__":
    for position, value in main().items():
        print(f"Wk RMS {position}: {value:.3f} m/s^2")
