"""Car-body variants for the 3-D vehicle: rigid body or FFRF flexible body.

Both give the assembly the same few services (markers at element attachment points, floor
acceleration sensors, gravity, mass and centre of gravity), so the rest of the vehicle does
not know which one it has. ``RigidCarbody`` is an ``ObjectRigidBody`` with the vehicle file's
mass and inertia; it is the benchmark's baseline and the model used until a ``ModalBasis``
is given. Both take mass, centre of gravity and inertias from the car body's build-up
(:func:`railride.carbody_fe.buildup.carbody_mass_properties`). ``FlexibleCarbody`` wraps the
floating-frame body that :mod:`railride.carbody_fe` builds (constant-mass or full FFRF, see
:mod:`railride.fmbs.flexible`).
"""

from __future__ import annotations

from typing import Protocol

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (LoadMassProportional, MarkerBodyMass, MarkerBodyPosition,
                                  MarkerBodyRigid, NodeRigidBodyRxyz, ObjectRigidBody,
                                  SensorBody)

from ..vehicle import Vehicle


class Carbody(Protocol):
    """What the vehicle assembly needs from a car body."""

    mass: float
    cog: np.ndarray
    n_flexible_modes: int
    node_numbers: tuple[int, ...]

    def position_marker(self, point: np.ndarray) -> int: ...

    def rigid_marker(self, point: np.ndarray) -> int: ...

    def acceleration_sensor(self, point: np.ndarray) -> int: ...

    def add_gravity(self, g: float) -> None: ...

    def description(self) -> dict: ...


class RigidCarbody:
    """Rigid car body: ``NodeRigidBodyRxyz`` (small perturbation angles) + ``ObjectRigidBody``.

    Parameters
    ----------
    mbs : exudyn MainSystem
    vehicle : Vehicle
        Mass, centre of gravity and inertia tensor from the car body's build-up.
    """

    def __init__(self, mbs, vehicle: Vehicle) -> None:
        from ..carbody_fe.buildup import carbody_mass_properties

        props = carbody_mass_properties(vehicle)
        j = props.inertia
        self.mbs = mbs
        self.mass = props.mass
        self.cog = np.array(props.cog, dtype=float)
        self.n_flexible_modes = 0
        self.linear_connectors: dict[str, int] = {}   # none (the flexible body's mounts)
        node = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=list(self.cog) + [0.0] * 3))
        # Exudyn's inertia order: xx, yy, zz, yz, xz, xy
        self.body = mbs.AddObject(ObjectRigidBody(
            mass=self.mass, inertia=[j[0, 0], j[1, 1], j[2, 2], j[1, 2], j[0, 2], j[0, 1]],
            nodeNumber=node, name="carbody"))
        self.node_numbers = (int(node),)

    def _local(self, point: np.ndarray) -> list[float]:
        return [float(c) for c in np.asarray(point, dtype=float) - self.cog]

    def position_marker(self, point: np.ndarray) -> int:
        return self.mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.body,
                                                     localPosition=self._local(point)))

    def rigid_marker(self, point: np.ndarray) -> int:
        return self.mbs.AddMarker(MarkerBodyRigid(bodyNumber=self.body,
                                                  localPosition=self._local(point)))

    def acceleration_sensor(self, point: np.ndarray) -> int:
        return self.mbs.AddSensor(SensorBody(
            bodyNumber=self.body, localPosition=self._local(point), storeInternal=True,
            outputVariableType=exu.OutputVariableType.Acceleration))

    def add_gravity(self, g: float) -> None:
        m = self.mbs.AddMarker(MarkerBodyMass(bodyNumber=self.body))
        self.mbs.AddLoad(LoadMassProportional(markerNumber=m, loadVector=[0.0, 0.0, -g]))

    def description(self) -> dict:
        return {"type": "rigid", "mass_kg": self.mass, "cog_m": self.cog.tolist(),
                "n_flexible_modes": 0}
