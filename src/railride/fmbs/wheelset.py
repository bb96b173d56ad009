"""A single free wheelset on the contact model: its kinematic (Klingel) oscillation.

A wheelset without suspension, loaded by its share of the vehicle weight, rolling at a
low speed and released from a lateral offset, oscillates with Klingel's kinematic
wavelength ``2 pi sqrt(r0 e / lambda)`` (Klingel 1883; e.g. Wickens, Fundamentals of Rail
Vehicle Dynamics, 2003, Sec. 2.2): the creep forces keep it rolling almost without slip,
and pure rolling of a coned wheelset gives ``y'' = -lambda / (r0 e) y``. The same contact
connectors as in the vehicle (:func:`railride.fmbs.assembly.add_wheel_contact`) are used,
so this checks the creep and cone terms of the contact model.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (LoadForceVector, MarkerBodyPosition, ObjectGround,
                                  SensorNode)

from ..schemes import GRAVITY
from ..vehicle import Vehicle
from .assembly import (WHEELSET_REFERENCE_ANGLES, _rigid_body, add_wheel_contact,
                       static_load_paths)
from .contact import WheelRailContact, klingel_wavelength
from .settings import SolverSettings


def free_wheelset_run(vehicle: Vehicle, speed_ms: float, y0_m: float = 1.0e-3,
                      duration_s: float = 6.0, settings: SolverSettings = SolverSettings()
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Release a free wheelset from lateral offset ``y0_m`` at ``speed_ms``.

    Returns
    -------
    t, y, yaw : time [s], lateral displacement [m] and yaw angle [rad] of the wheelset
    """
    ws = vehicle.wheelset
    n0 = static_load_paths(vehicle, vehicle.carbody_mass, 0.0)["wheel"][0]
    con = WheelRailContact.at_load(n0, ws.wheel_radius, ws.contact_semi_distance,
                                   ws.equivalent_conicity, ws.contact_damping,
                                   rail_crown_radius=ws.rail_crown_radius,
                                   contact_angle_parameter=ws.contact_angle_parameter,
                                   roll_angle_parameter=ws.roll_angle_parameter)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddObject(ObjectGround())
    ref = np.array([0.0, 0.0, ws.wheel_radius])
    body, node = _rigid_body(mbs, ref, ws.mass, (ws.inertia_xx, ws.inertia_zz, ws.inertia_yy),
                             "wheelset", WHEELSET_REFERENCE_ANGLES)
    # the rest of the axle load (car body, bogie, axle-boxes) as a vertical force
    extra = 2.0 * n0 - ws.mass * GRAVITY
    m_c = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    mbs.AddLoad(LoadForceVector(markerNumber=m_c, loadVector=[0.0, 0.0, -extra]))
    for side in (1, -1):
        add_wheel_contact(mbs, ground, body, ref, con, side, speed_ms, ws.inertia_yy,
                          "L" if side > 0 else "R")
    # start on the kinematic roll that puts both wheels on the rails at offset y0
    roll0 = con.roll_angle_parameter * y0_m / ws.contact_semi_distance
    mbs.SetNodeParameter(node, "initialCoordinates", [0.0, y0_m, 0.0, roll0, 0.0, 0.0])
    sensor = mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True,
                                      outputVariableType=exu.OutputVariableType.Coordinates))
    mbs.Assemble()
    n = int(round(duration_s / settings.step_s))
    sim = settings.simulation_settings(n)
    mbs.SolveDynamic(sim)
    d = np.asarray(mbs.GetSensorStoredData(sensor))
    # local z = axle; the second Tait-Bryan angle is minus the yaw (see assembly)
    return d[:, 0], d[:, 2], -d[:, 5]


def measured_wavelength(t: np.ndarray, y: np.ndarray, speed_ms: float) -> float:
    """Wavelength [m] from the mean period between interpolated upward zero crossings."""
    s = np.sign(y)
    idx = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
    if idx.size < 2:
        raise ValueError("fewer than two upward zero crossings; run longer")
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    return float(np.mean(np.diff(tc)) * speed_ms)


__all__ = ["free_wheelset_run", "measured_wavelength", "klingel_wavelength"]
