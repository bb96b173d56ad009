"""Exudyn sensors of the 3-D vehicle and their conversion into named result signals.

Signal names follow the 9-DOF model where they mean the same thing:

``acc_front, acc_centre, acc_rear`` [m/s^2]
    car-body vertical acceleration on the centreline at floor level over the front bogie,
    at the centre and over the rear bogie (``acc_lat_*``: lateral, positive left;
    ``acc_long_*``: longitudinal, positive forward);
``acc_<name>, acc_lat_<name>, acc_long_<name>`` [m/s^2]
    the same at user floor points (:func:`floor_points`; names ``p1``, ``p2`` ... from the
    command line), at floor height; on the FE car body at the floor node nearest the point
    (its position is in the result metadata, ``floor_sensors``);
``acc_bogie1, acc_bogie2`` [m/s^2]
    bogie-frame vertical acceleration at the frame's centre of gravity (``acc_lat_bogie*``);
``x_bogie1, y_bogie1, z_bogie1, roll_bogie1, pitch_bogie1, yaw_bogie1`` ... [m, rad]
    bogie-frame displacement and (small) rotation about x, y, z from the static state;
``z_wheelset1, roll_wheelset1, yaw_wheelset1`` ... [m, rad]
    wheelset vertical displacement, roll and yaw from the static state;
``carbody_acc_x, carbody_acc_y, carbody_acc_z`` [m/s^2], ``carbody_ang_acc_x`` ... [rad/s^2]
    acceleration and angular acceleration of the car body's reference frame (rigid body:
    its centre of gravity; FE body: the floating frame's origin, ``carbody_reference_m``);
``modal_acc_01`` ... [m/s^2 kg^0.5]
    second derivative of the FE body's modal coordinates (mode shapes of unit modal mass,
    so ``Psi q''`` is in m/s^2); with the frame motion they give the acceleration of every
    point of the body (:mod:`railride.fmbs.floor_map`);
``vrel_s1, vrel_s2, vrel_p1 .. vrel_p4`` [m/s]
    mean relative velocity of the two secondary vertical dampers of a bogie / the two
    primary dampers of a wheelset, lower end minus upper end (compression positive, the
    9-DOF and controller convention); per damper ``vrel_sd1L`` ... ``vrel_pd4R``, and the
    lateral dampers ``vrel_lat1, vrel_lat2`` (shortening positive);
``stroke_s1, stroke_s2, stroke_p1 .. stroke_p4`` [m]
    mean compression of the air springs of a bogie / the primary springs of a wheelset
    (lower end minus upper end displacement, from the static position);
``wheel_load_1L`` ... ``wheel_load_4R`` [N]
    normal wheel-rail forces (static load included; zero while a wheel is off the rail);
``lateral_force_1L`` ... [N]
    lateral creep + normal-force-tilt force of the rail on the wheel (positive left);
``y_wheelset1`` ... [m]
    wheelset lateral displacement; ``y_rel_wheelset1`` ...: relative to the track centre
    line (mean lateral position of its two rails; added by the simulation).

Controlled runs add the device records of :mod:`railride.fmbs.control_hook` (``cmd_<d>``,
``force_<d>`` [N], ``damping_<d>`` [N s/m]).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.itemInterface import SensorBody, SensorNode, SensorObject

from ..errors import InputError
from .assembly import VehicleModel
from .geometry import SIDE_NAMES, SIDES

OVT = exu.OutputVariableType


@dataclass
class SensorSet:
    """Sensor numbers by signal family (filled by :func:`add_sensors`)."""

    carbody: dict[str, int] = field(default_factory=dict)
    bogie: list[int] = field(default_factory=list)
    damper: dict[str, int] = field(default_factory=dict)
    spring: dict[str, int] = field(default_factory=dict)
    contact: dict[str, tuple[int, int]] = field(default_factory=dict)
    wheelset: list[int] = field(default_factory=list)
    bogie_coordinates: list[int] = field(default_factory=list)
    floor_positions: dict[str, list[float]] = field(default_factory=dict)
    reference: tuple[int, int] | None = None
    modal: int | None = None
    reference_point: list[float] = field(default_factory=list)


def floor_points(vehicle, points) -> dict[str, np.ndarray]:
    """User floor points ``[(x, y), ...]`` [m, car-body frame] as named sensor points.

    Returns ``{"p1": [x, y, z_floor], ...}``. Raises :class:`InputError` for a point off the
    floor (outside ``carbody.length`` x ``carbody.shell.width``) or not finite.
    """
    cb = vehicle.carbody
    half_l, half_w = cb.length / 2, cb.shell.width / 2
    out = {}
    for k, point in enumerate(points or ()):
        try:
            x, y = (float(c) for c in point)
        except (TypeError, ValueError):
            raise InputError(f"floor sensor {point!r}: expected two numbers X,Y [m]") from None
        if not (np.isfinite(x) and np.isfinite(y)) or abs(x) > half_l or abs(y) > half_w:
            raise InputError(f"floor sensor at x = {x:g}, y = {y:g} m is off the floor: expected "
                             f"|x| <= {half_l:g} m (carbody.length / 2) and |y| <= {half_w:g} m "
                             "(carbody.shell.width / 2)")
        out[f"p{k + 1}"] = np.array([x, y, cb.shell.floor_height_above_rail])
    return out


def _sensor_position(carbody, point: np.ndarray) -> np.ndarray:
    """Where the car body's acceleration sensor for ``point`` sits (FE body: nearest floor
    node, as :meth:`FlexibleCarbody.acceleration_sensor` picks it)."""
    floor = getattr(carbody, "floor", None)
    if floor is None:
        return np.asarray(point, dtype=float)
    p = carbody.nodes[floor]
    return np.asarray(p[np.argmin(np.linalg.norm(p - point, axis=1))], dtype=float)


def add_sensors(mbs, model: VehicleModel, extra_points: dict[str, np.ndarray] | None = None
                ) -> SensorSet:
    """Add all result sensors (stored internally, written at the output period).

    ``extra_points`` adds floor acceleration sensors (name -> point [m], see
    :func:`floor_points`).
    """
    s = SensorSet()
    points = {**model.geometry.sensor_points(), **(extra_points or {})}
    for pos, point in points.items():
        s.carbody[pos] = model.carbody.acceleration_sensor(point)
        s.floor_positions[pos] = _sensor_position(model.carbody, point).tolist()
    for body in model.bogie_bodies:
        s.bogie.append(mbs.AddSensor(SensorBody(bodyNumber=body, localPosition=[0, 0, 0],
                                                outputVariableType=OVT.Acceleration,
                                                storeInternal=True)))
    for node in model.bogie_nodes:
        s.bogie_coordinates.append(mbs.AddSensor(SensorNode(
            nodeNumber=node, storeInternal=True, outputVariableType=OVT.Coordinates)))
    for name, obj in model.elements.items():
        if name.startswith(("pd", "sd", "lat")):
            s.damper[name] = mbs.AddSensor(SensorObject(objectNumber=obj, storeInternal=True,
                                                        outputVariableType=OVT.Velocity))
        elif name.startswith(("as", "ps")):
            s.spring[name] = mbs.AddSensor(SensorObject(objectNumber=obj, storeInternal=True,
                                                        outputVariableType=OVT.Displacement))
    for tag, (rbsd, lsd) in model.contact.items():
        s.contact[tag] = (
            mbs.AddSensor(SensorObject(objectNumber=rbsd, storeInternal=True,
                                       outputVariableType=OVT.ForceLocal)),
            mbs.AddSensor(SensorObject(objectNumber=lsd, storeInternal=True,
                                       outputVariableType=OVT.ForceLocal)))
    for node in model.wheelset_nodes:
        s.wheelset.append(mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True,
                                                   outputVariableType=OVT.Coordinates)))
    # the car body's frame motion (and modal accelerations): the whole body's motion
    cb = model.carbody
    ref = cb.node_numbers[0]
    s.reference = tuple(mbs.AddSensor(SensorNode(nodeNumber=ref, storeInternal=True,
                                                 outputVariableType=o))
                        for o in (OVT.Acceleration, OVT.AngularAcceleration))
    # the frame origin: the rigid body's centre of gravity, the FFRF body's frame position
    s.reference_point = [float(c) for c in mbs.GetNode(ref)["referenceCoordinates"][:3]]
    if cb.n_flexible_modes:
        s.modal = mbs.AddSensor(SensorNode(nodeNumber=cb.node_numbers[1], storeInternal=True,
                                           outputVariableType=OVT.Coordinates_tt))
    return s


def damper_vrel(model: VehicleModel, name: str, velocity: np.ndarray) -> np.ndarray:
    """Shortening rate of damper ``name`` from its relative velocity (m1 minus m0) [m/s]."""
    return -(np.asarray(velocity) @ model.element_axis[name])


def device_dampers(scheme: str) -> dict[str, tuple[str, str]]:
    """The two dampers behind each mechatronic device label (``s1``, ``p3``, ...)."""
    if scheme == "secondary":
        return {f"s{b}": (f"sd{b}L", f"sd{b}R") for b in (1, 2)}
    if scheme == "primary":
        return {f"p{i}": (f"pd{i}L", f"pd{i}R") for i in (1, 2, 3, 4)}
    raise ValueError(f"unknown scheme {scheme!r}")


def add_relative_lateral(sig: dict[str, np.ndarray], units: dict[str, str],
                         rails_y: np.ndarray, every: int) -> np.ndarray:
    """Add ``y_rel_wheelset1..4``: each wheelset's lateral displacement relative to the
    track centre line (mean of its two rails' lateral positions ``rails_y``, (n_steps + 1,
    8) [m], left/right per wheelset, subsampled by ``every``) [m].

    Returns the centre line under each wheelset, (n_out, 4) [m]."""
    centre = 0.5 * (rails_y[::every, 0::2] + rails_y[::every, 1::2])
    for i in range(4):
        sig[f"y_rel_wheelset{i + 1}"] = sig[f"y_wheelset{i + 1}"] - centre[:, i]
        units[f"y_rel_wheelset{i + 1}"] = "m"
    return centre


def collect_signals(mbs, model: VehicleModel, sensors: SensorSet,
                    active: np.ndarray | None = None
                    ) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, str]]:
    """Read the stored sensor data into (time, signals, units).

    ``active`` (n_samples, 8) marks samples at which each wheel was in contact; the wheel
    load is set to zero elsewhere.
    """
    def data(sensor):
        return np.asarray(mbs.GetSensorStoredData(sensor))

    first = data(sensors.carbody["centre"])
    t = first[:, 0]
    sig: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}

    def put(name, values, unit):
        sig[name] = np.ascontiguousarray(values, dtype=float)
        units[name] = unit

    for pos, sensor in sensors.carbody.items():
        d = data(sensor)
        put(f"acc_{pos}", d[:, 3], "m/s^2")
        put(f"acc_lat_{pos}", d[:, 2], "m/s^2")
        put(f"acc_long_{pos}", d[:, 1], "m/s^2")
    for j, sensor in enumerate(sensors.bogie):
        d = data(sensor)
        put(f"acc_bogie{j + 1}", d[:, 3], "m/s^2")
        put(f"acc_lat_bogie{j + 1}", d[:, 2], "m/s^2")
    for j, sensor in enumerate(sensors.bogie_coordinates):
        d = data(sensor)[:, 1:7]
        d = d - d[0]                  # from the static state at t = 0
        for c, (name, unit) in enumerate(_RIGID_COORDINATES):
            put(f"{name}_bogie{j + 1}", d[:, c], unit)
    if sensors.reference is not None:
        for sensor, name, unit in zip(sensors.reference, ("acc", "ang_acc"),
                                      ("m/s^2", "rad/s^2")):
            d = data(sensor)
            for c, axis in enumerate("xyz"):
                put(f"carbody_{name}_{axis}", d[:, 1 + c], unit)
    if sensors.modal is not None:
        d = data(sensors.modal)
        for k in range(d.shape[1] - 1):
            put(f"modal_acc_{k + 1:02d}", d[:, 1 + k], "m/s^2 kg^0.5")
    for name, sensor in sensors.damper.items():
        put(f"vrel_{name}", damper_vrel(model, name, data(sensor)[:, 1:4]), "m/s")
    for scheme in ("secondary", "primary"):
        for dev, (left, right) in device_dampers(scheme).items():
            put(f"vrel_{dev}", 0.5 * (sig[f"vrel_{left}"] + sig[f"vrel_{right}"]), "m/s")
    for name, sensor in sensors.spring.items():
        d = data(sensor)[:, 3]       # spring deflection (relative displacement - offset)
        put(f"stroke_{name}", -(d - d[0]), "m")   # from the static state at t = 0
    for b in (1, 2):
        put(f"stroke_s{b}", 0.5 * (sig[f"stroke_as{b}L"] + sig[f"stroke_as{b}R"]), "m")
    for i in (1, 2, 3, 4):
        put(f"stroke_p{i}", 0.5 * (sig[f"stroke_ps{i}L"] + sig[f"stroke_ps{i}R"]), "m")
    for k, (tag, (s_rbsd, s_lsd)) in enumerate(sensors.contact.items()):
        fr, fl = data(s_rbsd), data(s_lsd)
        # RBSD force in its axle frame (x, y = -z_track, z = y_track); connector force on
        # the wheel is minus it
        load = fr[:, 2] - fl[:, 1]
        lat = -fr[:, 3]
        if active is not None:
            load = np.where(active[:, k], load, 0.0)
            lat = np.where(active[:, k], lat, 0.0)
        put(f"wheel_load_{tag}", load, "N")
        put(f"lateral_force_{tag}", lat, "N")
    for i, sensor in enumerate(sensors.wheelset):
        d = data(sensor)
        put(f"y_wheelset{i + 1}", d[:, 2], "m")
        put(f"z_wheelset{i + 1}", d[:, 3] - d[0, 3], "m")
        # wheelset frame: x forward, y down, z along the axle (fmbs.assembly): the
        # perturbation angles are roll, -yaw and the spin
        put(f"roll_wheelset{i + 1}", d[:, 4] - d[0, 4], "rad")
        put(f"yaw_wheelset{i + 1}", -(d[:, 5] - d[0, 5]), "rad")
    return t, sig, units


_RIGID_COORDINATES = (("x", "m"), ("y", "m"), ("z", "m"), ("roll", "rad"), ("pitch", "rad"),
                      ("yaw", "rad"))


def wheel_tags() -> list[str]:
    """Wheel names in contact order: 1L, 1R, 2L, ... 4R."""
    return [f"{i}{SIDE_NAMES[s]}" for i in (1, 2, 3, 4) for s in SIDES]


def device_force_summary(result) -> dict:
    """Peak and RMS force of every controlled device over the analysed part of a run.

    Returns ``{"peak_n": {d: ...}, "rms_n": {d: ...}, "peak_max_n", "rms_max_n",
    "mean_power_w": {d: mean F v_rel}, "non_dissipative_fraction"}`` (empty for a passive
    run). ``mean_power_w`` is the mean power the device absorbs (``F v_rel``, positive for
    a damper); ``non_dissipative_fraction`` the largest share of samples, over the devices,
    at which a device pushes (``F v_rel < 0``; 0 for a semi-active damper).
    """
    from ..control.actuators import non_dissipative_fraction

    devices = [k[len("force_"):] for k in result.signals if k.startswith("force_")]
    if not devices:
        return {}
    keep = result.time_s >= float(result.metadata.get("analysis_start_s", 0.0)) - 1e-12
    f = {d: np.asarray(result[f"force_{d}"])[keep] for d in devices}
    v = {d: np.asarray(result[f"vrel_{d}"])[keep] for d in devices}
    peak = {d: float(np.max(np.abs(x))) for d, x in f.items()}
    rms = {d: float(np.sqrt(np.mean(x ** 2))) for d, x in f.items()}
    return {"peak_n": peak, "rms_n": rms, "peak_max_n": max(peak.values()),
            "rms_max_n": max(rms.values()),
            "mean_power_w": {d: float(np.mean(f[d] * v[d])) for d in devices},
            "non_dissipative_fraction": non_dissipative_fraction(
                np.vstack([f[d] for d in devices]), np.vstack([v[d] for d in devices]))}
