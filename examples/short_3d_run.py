"""A short run of the 3-D vehicle (rigid car body, vertical track only) beside the 9-DOF
model on the same track.

Run: ``python examples/short_3d_run.py``. Prints the Wk RMS of both models at the front,
centre and rear [m/s^2]; ``flexible=True`` in :func:`main` runs the FE car body instead.
"""

from __future__ import annotations

from railride.comfort.ride import ride_metrics
from railride.fmbs import simulate_track
from railride.track import Irregularity
from railride.vehicle import load_vehicle


def main(duration_s: float = 10.0, lead_in_s: float = 3.0, flexible: bool = False
         ) -> dict[str, float]:
    """Wk RMS of the 3-D car at front, centre and rear [m/s^2]."""
    vehicle = load_vehicle()
    v = 120 / 3.6
    track = Irregularity.from_spectrum("fra5", length_m=v * (lead_in_s + duration_s) + 170.0,
                                       seed_or_rng=1, wavelength_min_m=1.0,
                                       wavelength_max_m=150.0)
    result = simulate_track(vehicle, track, v, duration_s, lead_in_s=lead_in_s,
                            channels=("vertical",), flexible=flexible)
    return ride_metrics(result).rms_wk


if __name__ == "__main__":
    for position, value in main().items():
        print(f"3-D Wk RMS {position}: {value:.3f} m/s^2")
