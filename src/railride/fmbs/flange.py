"""Flange contact of the 3-D vehicle and the lateral figures of a run (excursion, Y/Q).

Flange contact (Cooperrider's dead-band model; "The hunting behavior of conventional railway
trucks", ASME J. Eng. Ind. 94, 1972)
    When the lowest point of a wheel (``y_c = y_w + r0 phi``, the tread's material contact
    point) has moved more than the flange clearance ``c`` towards its rail, i.e.
    ``y_c - y_rail,L > c`` (left flange) or ``y_c - y_rail,R < -c`` (right flange), the
    rail pushes it back with the lateral force ``k_f (|y_c - y_rail| - c)``, the lateral
    stiffness of flange contact and rail together. Inside the clearance the force is zero;
    it never pulls. One Exudyn ``ObjectConnectorCoordinateSpringDamperExt`` per wheelset
    does this with its built-in limit stops (C++, no Python per evaluation; the active set
    of each stop is switched in Exudyn's discontinuous iteration, so at every converged
    step the force is zero inside the clearance): its coordinate is
    ``factor1 q1 - factor0 q0 = y_w + r0 phi`` (marker 1 the wheelset's lateral, marker 0
    its roll coordinate, ``factor0 = -r0``), the upper stop the left flange at
    ``y_rail,L + c``, the lower the right flange at ``y_rail,R - c``. The stops follow the
    rails' lateral inputs (alignment and gauge) once per step where they can matter
    (:class:`StopFollower`). The force acts on the
    lateral coordinate and, through the lever ``r0``, on the roll: the virtual work of a
    lateral force at rail level.

    The flange angle ``g`` and the friction coefficient ``mu`` enter Nadal's limit
    ``(tan g - mu) / (1 + mu tan g)`` of the wheel's Y/Q (:func:`railride.fmbs.contact.
    nadal_limit`); the vertical component of the flange force is not modelled (the tread
    carries the wheel load), which is why a run whose flange force approaches Nadal's
    limit is flagged as outside the model's validity.

Lateral figures of a run (:func:`lateral_summary`)
    ``max_lateral_excursion_m``: the largest lateral displacement of any wheelset's lowest
    points (``y_w + r0 phi``, where tread and flange meet the rail) from the track centre
    line (mean of its two rails) over the whole run (the axle centre's in
    ``max_axle_lateral_excursion_m``);
    ``flange_contact_share``: fraction of the analysed time in which *any* wheel is in
    flange contact (per wheel in ``flange_contact_share_by_wheel``); ``y_over_q_max``:
    the largest Nadal ratio ``Y / Q`` of any wheel in the analysed time, with ``Y`` the
    lateral force of the rail on the wheel towards the track centre (creep, tilted normal
    force including its static part, flange) and ``Q`` the wheel load (samples of a
    lifted wheel excluded). ``validity`` flags wheel lift, a flange deflection beyond
    Nadal's limit (``nadal N0 / k_f``: the excursion past clearance plus flange
    deflection) and ``Y/Q`` beyond Nadal's limit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (MarkerNodeCoordinate, NodeGenericData,
                                  ObjectConnectorCoordinateSpringDamperExt, SensorNode,
                                  SensorObject)

from ..vehicle import Vehicle
from .contact import nadal_limit
from .diagnostics import ContactValidity, LateralSummary

LATERAL, ROLL = 1, 3
"""Coordinates of a wheelset node (``NodeRigidBodyRxyz``): lateral y and the roll angle."""


@dataclass
class Flanges:
    """Flange connectors (one per wheelset, two stops) and their force sensors."""

    clearance: float
    stiffness: float
    wheel_radius: float
    connectors: list[int] = field(default_factory=list)
    sensors: list[int] = field(default_factory=list)
    coordinate_sensors: list[int] = field(default_factory=list)

    @property
    def enabled(self) -> bool:
        return bool(self.connectors)

    def stop_positions(self, rail_y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Upper (left flange) and lower (right flange) stops for rail lateral positions
        ``rail_y`` of shape (n, 8) (wheels 1L, 1R, 2L, ...): ``(n, 4)`` each [m]."""
        return rail_y[:, 0::2] + self.clearance, rail_y[:, 1::2] - self.clearance

    def follower(self, mbs, wheelset_nodes: list[int], margin_m: float | None = None
                 ) -> "StopFollower":
        """Per-step stop updates that skip the wheelsets far from both flanges
        (:class:`StopFollower`, default margin :data:`FOLLOW_MARGIN_M`); the system must
        be assembled."""
        lat = np.array([mbs.GetNodeODE2Index(n) + LATERAL for n in wheelset_nodes])
        roll = np.array([mbs.GetNodeODE2Index(n) + ROLL for n in wheelset_nodes])
        return StopFollower(mbs, list(self.connectors), lat, roll, self.wheel_radius,
                            FOLLOW_MARGIN_M if margin_m is None else margin_m)


    def contact_point_lateral(self, mbs) -> np.ndarray:
        """Stored lateral displacement of each wheelset's lowest points, ``y_w + r0 phi``,
        (n_samples, 4) [m]."""
        q = [np.asarray(mbs.GetSensorStoredData(s)) for s in self.coordinate_sensors]
        return np.column_stack([d[:, 1 + LATERAL] + self.wheel_radius * d[:, 1 + ROLL]
                                for d in q])

    def forces(self, mbs) -> np.ndarray:
        """Stored stop forces, (n_samples, 4) [N]: positive on the left flange (the rail
        pushes the wheelset to the right with this force), negative on the right."""
        return np.column_stack([np.asarray(mbs.GetSensorStoredData(s))[:, 1]
                                for s in self.sensors])


FOLLOW_MARGIN_M = 1.0e-3
"""Gap to a flange [m] below which a wheelset's stops are set at every step: some ten
steps of lateral motion (wheelset ~0.1 m/s, rail inputs ~0.03 m/s at 120 km/h)."""


class StopFollower:
    """Moves the flange stops with the rails, but only where it can matter.

    Setting a stop costs a Python call into Exudyn (about 10 us; eight per step were the
    largest part of the step callback). A stop's position has no effect while the wheel
    is inside the clearance - the force is zero either way - so a wheelset whose contact
    point ``y_w + r0 phi`` (at the start of the step) is more than ``margin_m`` inside both
    the stops in force and this step's true stops keeps its stops; any other wheelset gets
    the true stops. The run is the same as with the stops set at every step.
    """

    def __init__(self, mbs, connectors: list[int], lateral_index: np.ndarray,
                 roll_index: np.ndarray, wheel_radius: float, margin_m: float) -> None:
        self.mbs, self.connectors = mbs, connectors
        # plain Python numbers: for four wheelsets scalar arithmetic costs less than the
        # per-call overhead of a dozen small numpy operations
        self.lateral_index = [int(i) for i in lateral_index]
        self.roll_index = [int(i) for i in roll_index]
        self.r0, self.margin = float(wheel_radius), float(margin_m)
        self.upper = [float(mbs.GetObjectParameter(o, "limitStopsUpper")) for o in connectors]
        self.lower = [float(mbs.GetObjectParameter(o, "limitStopsLower")) for o in connectors]
        self.updates = 0

    def __call__(self, q: np.ndarray, upper: np.ndarray, lower: np.ndarray) -> None:
        """Stops for this step (``upper``, ``lower``, shape (4,)) with the state ``q``."""
        r0, m = self.r0, self.margin
        up_now, low_now = upper.tolist(), lower.tolist()
        for k, (i_lat, i_roll) in enumerate(zip(self.lateral_index, self.roll_index)):
            yc = float(q[i_lat]) + r0 * float(q[i_roll])
            up, low = up_now[k], low_now[k]
            if (min(self.upper[k], up) - yc > m) and (yc - max(self.lower[k], low) > m):
                continue
            self.mbs.SetObjectParameter(self.connectors[k], "limitStopsUpper", up)
            self.mbs.SetObjectParameter(self.connectors[k], "limitStopsLower", low)
            self.upper[k], self.lower[k] = up, low
            self.updates += 1


def add_flanges(mbs, wheelset_nodes: list[int], vehicle: Vehicle) -> Flanges:
    """Add the flange contacts of the four wheelsets (before ``Assemble``).

    No connectors are added for ``flange_stiffness = 0`` (used only to reproduce the pure
    cone without flange, :func:`pure_cone_vehicle`).
    """
    ws = vehicle.wheelset
    out = Flanges(ws.flange_clearance, ws.flange_stiffness, ws.wheel_radius)
    for node in wheelset_nodes:
        out.coordinate_sensors.append(mbs.AddSensor(SensorNode(
            nodeNumber=node, storeInternal=True,
            outputVariableType=exu.OutputVariableType.Coordinates)))
    if not ws.flange_stiffness > 0:
        return out
    for node in wheelset_nodes:
        m_roll = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=ROLL))
        m_lat = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=LATERAL))
        data = mbs.AddNode(NodeGenericData(initialCoordinates=[0.0, 0.0, 0.0],
                                           numberOfDataCoordinates=3))
        obj = mbs.AddObject(ObjectConnectorCoordinateSpringDamperExt(
            markerNumbers=[m_roll, m_lat], nodeNumber=data, factor0=-ws.wheel_radius,
            factor1=1.0, stiffness=0.0, damping=0.0, useLimitStops=True,
            limitStopsUpper=ws.flange_clearance, limitStopsLower=-ws.flange_clearance,
            limitStopsStiffness=ws.flange_stiffness, limitStopsDamping=0.0))
        out.connectors.append(obj)
        out.sensors.append(mbs.AddSensor(SensorObject(
            objectNumber=obj, storeInternal=True, outputVariableType=exu.OutputVariableType.Force)))
    return out


def pure_cone_vehicle(vehicle: Vehicle) -> Vehicle:
    """The vehicle with the contact of earlier versions: a pure cone on knife-edge rails
    (contact-angle and roll parameter of the cone) and no flange. For comparisons only."""
    import dataclasses

    from .contact import cone_roll_parameter

    ws = vehicle.wheelset
    cone = cone_roll_parameter(ws.equivalent_conicity, ws.wheel_radius,
                               ws.contact_semi_distance)
    return dataclasses.replace(vehicle, wheelset=dataclasses.replace(
        ws, contact_angle_parameter=cone, roll_angle_parameter=cone, flange_stiffness=0.0))


def lateral_summary(sig: dict[str, np.ndarray], flange_force: np.ndarray | None,
                    contact_y_rel: np.ndarray, keep: np.ndarray, vehicle: Vehicle,
                    static_loads: dict[str, float], normal_slope: float,
                    wheels_lost: dict) -> LateralSummary:
    """Lateral figures of a run (see the module docstring); adds ``flange_force_*`` and
    ``y_over_q_*`` signals to ``sig``; returns a
    :class:`~railride.fmbs.diagnostics.LateralSummary`.

    Parameters
    ----------
    sig : signals of the run (``y_rel_wheelset*``, ``lateral_force_*``, ``wheel_load_*``)
    flange_force : stop forces (n, 4) [N] (see :meth:`Flanges.forces`), None without flange
    contact_y_rel : lateral displacement of each wheelset's lowest points from the track
        centre line, (n, 4) [m]
    keep : mask of the analysed samples
    normal_slope : ``sigma_z`` of the contact (static tilt of the normal force)
    wheels_lost : released wheels (``metadata["contact"]["wheels"]``)
    """
    ws = vehicle.wheelset
    n = sig["y_rel_wheelset1"].shape[0]
    ff = np.zeros((n, 4)) if flange_force is None else flange_force
    y_rel_max = float(np.max(np.abs(contact_y_rel)))
    axle_max = float(max(np.max(np.abs(sig[f"y_rel_wheelset{i + 1}"])) for i in range(4)))
    in_flange, yq_max, share = {}, {}, {}
    any_flange = np.zeros(n, dtype=bool)
    for i in range(4):
        sig[f"flange_force_wheelset{i + 1}"] = -ff[:, i]     # lateral force on the wheelset
        sig[f"y_rel_contact_wheelset{i + 1}"] = contact_y_rel[:, i]
        for side, tag in ((1, f"{i + 1}L"), (-1, f"{i + 1}R")):
            flange = np.maximum(side * ff[:, i], 0.0)         # this wheel's flange force
            q = sig[f"wheel_load_{tag}"]
            # towards the track centre on the wheel: creep + tilt (with its static part)
            y = -side * sig[f"lateral_force_{tag}"] + normal_slope * static_loads[tag] + flange
            on = q > 0.0
            ratio = np.where(on, y / np.where(on, q, 1.0), 0.0)
            sig[f"y_over_q_{tag}"] = ratio
            yq_max[tag] = float(np.max(ratio[keep & on])) if np.any(keep & on) else 0.0
            in_flange[tag] = flange > 0.0
            share[tag] = float(np.mean(in_flange[tag][keep]))
            any_flange |= in_flange[tag]
    nadal = nadal_limit(ws.flange_angle, ws.flange_friction)
    n0_min = min(static_loads.values())
    deflection_limit = nadal * n0_min / ws.flange_stiffness if ws.flange_stiffness > 0 else 0.0
    deflection = float(np.max(np.abs(ff))) / ws.flange_stiffness if ws.flange_stiffness > 0 \
        else max(0.0, y_rel_max - ws.flange_clearance)
    reasons = []
    if wheels_lost:
        reasons.append("wheel lift: " + ", ".join(sorted(wheels_lost)))
    if ws.flange_stiffness > 0 and deflection > deflection_limit:
        reasons.append(f"flange deflection {deflection * 1e3:.2f} mm beyond "
                       f"{deflection_limit * 1e3:.2f} mm (Nadal's limit at the static load)")
    elif not ws.flange_stiffness > 0 and deflection > 0.0:
        reasons.append(f"excursion {y_rel_max * 1e3:.2f} mm beyond the flange clearance "
                       f"{ws.flange_clearance * 1e3:.2f} mm (no flange modelled)")
    worst = max(yq_max.values())
    if worst > nadal:
        reasons.append(f"Y/Q {worst:.2f} beyond Nadal's limit {nadal:.2f}")
    validity = ContactValidity(
        valid=not reasons, reasons=tuple(reasons),
        excursion_limit_m=ws.flange_clearance + deflection_limit,
        flange_deflection_limit_m=deflection_limit, nadal_limit=nadal,
        flange_model=bool(ws.flange_stiffness > 0))
    return LateralSummary(
        max_lateral_excursion_m=y_rel_max, max_axle_lateral_excursion_m=axle_max,
        flange_contact_share=float(np.mean(any_flange[keep])),
        flange_contact_share_by_wheel=share, y_over_q_max=worst,
        y_over_q_max_by_wheel=yq_max, max_flange_deflection_m=deflection, validity=validity)
