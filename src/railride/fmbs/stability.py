"""Linear lateral stability of the 3-D vehicle: damping of the lateral modes against speed.

For each speed the vehicle is built (the creep damping ``f / v`` and the gyroscopic terms
depend on it), settled and linearised about its static equilibrium on a perfect track
(:func:`railride.fmbs.eigen.eigenmodes_3d`). The flange stops are inactive there (the
wheelsets sit inside the clearance), so this is the linear vehicle on its tread contact.

Lateral modes: oscillatory modes below ``f_max_hz`` whose kinetic energy lies mostly
(``LATERAL_SHARE_MIN``) in lateral coordinates (sway/lateral, roll, yaw of the bodies). The
least damping ratio of them against speed gives the linear critical speed where it
crosses zero (linear interpolation between the two speeds around the first crossing;
``None`` if none in the range): the hunting of a bogie or of the car body.

Kinematic mode (low-speed check): at low speed the creep forces (``~ f / v``) dominate and
the wheelsets roll kinematically. A free wheelset then oscillates with Klingel's
wavelength ``2 pi sqrt(r0 e / lambda)``; wheelsets held in a rigid bogie of semi-wheelbase
``a`` with ``2 pi sqrt(r0 e / lambda (1 + a^2 / e^2))`` (Wickens 2003, Ch. 4). Kinematic
modes are those whose frequency is proportional to speed: the lateral modes at
``KINEMATIC_SPEEDS_KMH`` whose frequency doubles (within 2 %) with the speed. Their
wavelengths ``v / f`` are reported against both; the least damped of them is "the"
kinematic mode.

Time-domain check (:func:`disturbance_run`, :func:`growth_rate`): a run on a perfect
track that starts from the static state with a lateral velocity of the wheelsets; the
envelope of the wheelsets' lateral motion decays below the critical speed and grows above
it (until the flange stops it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import exudyn as exu
import numpy as np

from ..vehicle import Vehicle
from .contact import klingel_wavelength
from .eigen import Mode3D, eigenmodes_3d
from .inputs import RailInputs
from .settings import SolverSettings
from .simulate import FmbsVehicle

LATERAL_SHARE_MIN = 0.5
"""Kinetic-energy share of lateral coordinates that makes a mode lateral [-]."""
F_MAX_HZ = 15.0
"""Highest frequency of the lateral modes considered [Hz] (hunting lies at 1-10 Hz)."""
KINEMATIC_SPEEDS_KMH = (10.0, 20.0)
"""Two low speeds of the kinematic-mode check [km/h] (the second twice the first)."""


@dataclass(frozen=True)
class StabilitySweep:
    """Least damping ratio of the lateral modes against speed.

    Attributes
    ----------
    speeds_kmh : speeds [km/h]
    min_damping_ratio : least damping ratio of the lateral modes at each speed [-]
    least_damped : the mode behind each value (``f_hz``, ``zeta``, ``label``)
    critical_speed_kmh : interpolated zero crossing, or None
    kinematic : low-speed kinematic mode against Klingel's and the rigid bogie's wavelength
    carbody : "rigid" or "flexible"
    """

    speeds_kmh: tuple[float, ...]
    min_damping_ratio: tuple[float, ...]
    least_damped: tuple[dict, ...]
    critical_speed_kmh: float | None
    kinematic: dict
    carbody: str
    vehicle: str = ""
    parameters: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"speeds_kmh": list(self.speeds_kmh),
                "min_damping_ratio": list(self.min_damping_ratio),
                "least_damped_modes": list(self.least_damped),
                "critical_speed_kmh": self.critical_speed_kmh,
                "kinematic_mode": self.kinematic, "carbody": self.carbody,
                "vehicle": self.vehicle, "parameters": self.parameters,
                "lateral_share_min": LATERAL_SHARE_MIN}


def lateral_modes(fm: FmbsVehicle, f_max_hz: float = F_MAX_HZ) -> list[Mode3D]:
    """Oscillatory lateral modes of the linearised vehicle (see the module docstring)."""
    return [m for m in eigenmodes_3d(fm, f_max_hz=f_max_hz, zeta_max=1.0)
            if m.lateral_share >= LATERAL_SHARE_MIN]


def critical_speed(speeds: np.ndarray, zetas: np.ndarray) -> float | None:
    """First speed where ``zetas`` crosses from positive to non-positive (linear
    interpolation), or None."""
    s, z = np.asarray(speeds, float), np.asarray(zetas, float)
    for k in range(1, s.size):
        if z[k - 1] > 0.0 >= z[k]:
            return float(s[k - 1] + z[k - 1] * (s[k] - s[k - 1]) / (z[k - 1] - z[k]))
    return None


def stability_sweep(vehicle: Vehicle, speeds_kmh, flexible: Any = False,
                    f_max_hz: float = F_MAX_HZ, progress: bool = False) -> StabilitySweep:
    """Least damping ratio of the lateral modes at each speed [km/h] and the critical speed."""
    speeds = [float(s) for s in speeds_kmh]
    zetas, worst = [], []
    it = speeds
    if progress:
        from tqdm import tqdm

        it = tqdm(speeds, unit="speed", desc="eigen sweep", leave=False)
    for kmh in it:
        fm = FmbsVehicle(vehicle, kmh / 3.6, flexible=flexible)
        modes = lateral_modes(fm, f_max_hz)
        m = min(modes, key=lambda mo: mo.zeta)
        zetas.append(m.zeta)
        worst.append({"f_hz": m.f_hz, "zeta": m.zeta, "label": m.label})
    ws = vehicle.wheelset
    kin = kinematic_check(vehicle, flexible)
    return StabilitySweep(tuple(speeds), tuple(zetas), tuple(worst),
                          critical_speed(np.array(speeds), np.array(zetas)), kin,
                          "rigid" if flexible is False else "flexible", vehicle.name,
                          {"equivalent_conicity": ws.equivalent_conicity,
                           "contact_angle_parameter": ws.contact_angle_parameter,
                           "roll_angle_parameter": ws.roll_angle_parameter,
                           "f_max_hz": f_max_hz})


def kinematic_check(vehicle: Vehicle, flexible: Any = False) -> dict:
    """Kinematic modes at ``KINEMATIC_SPEEDS_KMH`` against the kinematic wavelengths of a
    free wheelset (Klingel) and of a rigid bogie (see the module docstring)."""
    ws = vehicle.wheelset
    klingel = klingel_wavelength(ws.wheel_radius, ws.contact_semi_distance,
                                 ws.equivalent_conicity)
    bogie = klingel * math.sqrt(1.0 + (ws.semi_wheelbase / ws.contact_semi_distance) ** 2)
    v1, v2 = (s / 3.6 for s in KINEMATIC_SPEEDS_KMH)
    low, high = (lateral_modes(FmbsVehicle(vehicle, v, flexible=flexible)) for v in (v1, v2))
    kinematic = []
    for m in low:
        f2 = min((h.f_hz for h in high), key=lambda f: abs(f - m.f_hz * v2 / v1))
        if abs(f2 / (m.f_hz * v2 / v1) - 1.0) < 0.02:
            kinematic.append({"f_hz": m.f_hz, "zeta": m.zeta, "label": m.label,
                              "wavelength_m": v1 / m.f_hz,
                              "wavelength_over_klingel": v1 / m.f_hz / klingel})
    out = {"speed_kmh": KINEMATIC_SPEEDS_KMH[0], "klingel_wavelength_m": klingel,
           "rigid_bogie_wavelength_m": bogie, "speed_proportional_modes": kinematic}
    if kinematic:
        out.update(min(kinematic, key=lambda k: k["zeta"]))
    return out


def disturbance_run(vehicle: Vehicle, speed_ms: float, duration_s: float = 10.0,
                    lateral_velocity_ms: float = 0.01, flexible: Any = False,
                    settings: SolverSettings = SolverSettings()
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Run on a perfect track from the static state with the wheelsets' lateral velocity
    ``lateral_velocity_ms`` [m/s] (all four in the same sense) at t = 0.

    Returns
    -------
    t, y : time [s] and the four wheelsets' lateral displacements, shape (n, 4) [m]
    """
    fm = FmbsVehicle(vehicle, speed_ms, flexible=flexible, settings=settings)
    n = int(round(duration_s / settings.step_s))

    def kick(fm_: FmbsVehicle) -> None:
        sd = fm_.mbs.systemData
        initial = exu.ConfigurationType.Initial
        v = np.array(sd.GetODE2Coordinates_t(configuration=initial))
        for node in fm_.model.wheelset_nodes:
            v[fm_.mbs.GetNodeODE2Index(node) + 1] += lateral_velocity_ms
        sd.SetODE2Coordinates_t(v.tolist(), configuration=initial)

    side = np.array([c.normal_slope * (1 if t.endswith("L") else -1)
                     for t, c in fm.model.contacts.items()])
    r = fm.run(RailInputs.zeros(n, settings.step_s, side), lead_in_s=0.0, perturb=kick)
    return r.time_s, np.column_stack([r[f"y_wheelset{i + 1}"] for i in range(4)])


def growth_rate(t: np.ndarray, y: np.ndarray, window_s: float = 1.0,
                skip_s: float = 2.0) -> float:
    """Exponential growth rate [1/s] of the envelope of ``y`` (n, k): slope of the log of
    the RMS over successive windows after ``skip_s`` (transients of other modes);
    negative: decay."""
    t = np.asarray(t)
    y = np.asarray(y).reshape(t.size, -1)
    edges = np.arange(skip_s, t[-1] - window_s + 1e-9, window_s)
    mid, logs = [], []
    for a in edges:
        sel = (t >= a) & (t < a + window_s)
        rms = float(np.sqrt(np.mean(np.square(y[sel] - y[sel].mean(axis=0)))))
        if rms > 0:
            mid.append(a + 0.5 * window_s)
            logs.append(math.log(rms))
    if len(mid) < 2:
        raise ValueError("record too short for an envelope fit")
    return float(np.polyfit(mid, logs, 1)[0])
