"""Flexible car body: the floating-frame body built by :mod:`railride.carbody_fe`.

The FE model, its modes and the Exudyn body are ``carbody_fe``'s (``modal_basis``,
``add_ffrf_body``); this module only attaches the vehicle to it. Two formulations of the same
body (:mod:`railride.carbody_fe.ffrf`): ``"constant-mass"`` (default; small frame rotations,
constant mass matrix) and ``"ffrf"`` (Exudyn's ``ObjectFFRFreducedOrder`` with all FFRF
terms, the reference); ``SolverSettings.carbody_formulation`` selects one. Both give the same
markers, sensors and gravity (those of the ``ObjectFFRFreducedOrder``).

Bolsters. Every connector on a super-element marker costs Exudyn about 20-40 us per step
on this 7700-node body (measured: 16 position-marker springs run at 1/3 of the speed of
4; a ``MarkerSuperElementRigid`` costs several times more), so the 14 secondary elements
do not attach to the FE body directly. Each bogie has a small rigid *bolster* body (the
body bolster / cross beam of a real car) fixed to the FE floor by three stiff Cartesian
springs at the node patches above the two air springs and above the traction-link pin;
air springs, secondary dampers, anti-roll bar and traction link act on the bolster at
their real positions. The bolster makes the floor between its three patches move
rigidly (as the stiff bolster of a real underframe does); its mass, connection stiffness,
damping and patch radius are the vehicle file's ``[carbody.bolster]`` (the mass is extra,
0.3 %, included in the reported vehicle mass), the pin patch sits under the traction link's
body pin (``secondary.traction_link_length`` behind the bogie centre).
Each patch is handed to the FFRF object as one averaged, massless mesh node
(``add_ffrf_body(..., virtual_nodes=...)``): a marker over a 9-node patch costs Exudyn about
4x a one-node marker, and the averaged node gives the same patch mean up to round-off
(measured: the flexible vehicle runs ~20 % faster, Wk RMS unchanged to 2e-6).

Floor accelerations come from ``SensorSuperElement`` at the basis's sensor nodes
(``SensorMarker`` on super-element markers does not give accelerations, docs/pitfalls.md);
gravity is applied by the FFRF object itself. Modes above ``max_frequency_hz`` (default
30 Hz, seed Section 2.2) are left out.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (LoadMassProportional, MarkerBodyMass, MarkerBodyPosition,
                                  MarkerBodyRigid, MarkerSuperElementPosition, NodeRigidBodyRxyz,
                                  ObjectConnectorCartesianSpringDamper, ObjectRigidBody,
                                  SensorSuperElement)

from ..schemes import GRAVITY
from ..errors import InputError
from ..vehicle import Vehicle

BOLSTER_BEAM = (2.5, 0.3)
"""Length and depth of the beam whose inertia each bolster body gets [m]."""
MAX_FREQUENCY_HZ = 30.0
"""Highest flexible mode kept [Hz] (seed Section 2.2: modes up to 30 Hz)."""


def truncated_basis(basis: Any, max_frequency_hz: float | None) -> Any:
    """The basis with only the modes up to ``max_frequency_hz`` [Hz] (None: all)."""
    if max_frequency_hz is None:
        return basis
    keep = np.flatnonzero(np.asarray(basis.frequencies) <= max_frequency_hz)
    if keep.size == 0:
        raise InputError(f"the car-body modal basis has no mode below {max_frequency_hz:g} Hz")
    if keep.size == basis.n_modes:
        return basis
    return dataclasses.replace(
        basis, modes=np.asarray(basis.modes)[:, :, keep],
        modal_mass=np.asarray(basis.modal_mass)[keep],
        modal_stiffness=np.asarray(basis.modal_stiffness)[keep],
        frequencies=np.asarray(basis.frequencies)[keep],
        damping=np.asarray(basis.damping)[keep],
        labels=tuple(basis.labels[i] for i in keep),
        key=f"{basis.key}-fmax{max_frequency_hz:g}")


class FlexibleCarbody:
    """FFRF car body with the :class:`railride.fmbs.carbody.Carbody` services.

    Parameters
    ----------
    mbs : exudyn MainSystem
    vehicle : Vehicle
    basis : railride.carbody_fe.basis.ModalBasis, optional
        Default: ``railride.carbody_fe.basis.modal_basis(vehicle)`` (cached on disk).
    max_frequency_hz : float or None
        Highest mode kept.
    formulation : {"constant-mass", "ffrf"}
        The constant-mass small-rotation body or Exudyn's ``ObjectFFRFreducedOrder`` (the
        reference), :mod:`railride.carbody_fe.ffrf`.
    """

    def __init__(self, mbs, vehicle: Vehicle, basis: Any = None,
                 max_frequency_hz: float | None = MAX_FREQUENCY_HZ,
                 formulation: str = "constant-mass") -> None:
        from ..carbody_fe.ffrf import FORMULATIONS, add_ffrf_body

        if formulation not in FORMULATIONS:
            raise InputError(f"car-body formulation {formulation!r}; expected one of "
                             f"{', '.join(FORMULATIONS)}")
        self.formulation = formulation

        if basis is None:
            from ..carbody_fe.basis import modal_basis

            basis = modal_basis(vehicle)
        self.full_basis = basis
        self.basis = truncated_basis(basis, max_frequency_hz)
        self.mbs = mbs
        nodes = np.asarray(self.basis.nodes, dtype=float)
        mass = np.asarray(self.basis.nodal_mass, dtype=float)
        self.nodes = nodes
        self.mass = float(mass.sum())
        self.cog = (mass[:, None] * nodes).sum(axis=0) / self.mass
        self.floor_z = float(vehicle.carbody.shell.floor_height_above_rail)
        self.floor = np.flatnonzero(np.abs(nodes[:, 2] - self.floor_z) < 1e-3)
        if self.floor.size == 0:
            raise InputError("the car-body mesh has no nodes at floor level "
                             f"{self.floor_z} m (carbody.shell.floor_height_above_rail)")
        self.n_flexible_modes = int(self.basis.n_modes)
        self.bolster = vehicle.carbody.bolster
        self.pin_offset = float(vehicle.secondary.traction_link_length)
        self.torsion_span_y = float(vehicle.secondary.air_spring_semi_spacing)
        lt = vehicle.bogie.semi_base
        self.bogie_x = (lt, -lt)
        # each bolster patch enters the FFRF object as one averaged (virtual) mesh node
        points = [pt for xb in self.bogie_x for pt in self._bolster_points(xb)]
        patches = [self._patch(px, py) for px, py in points]
        out = add_ffrf_body(mbs, self.basis, position=(0.0, 0.0, 0.0),
                            gravity=(0.0, 0.0, -GRAVITY), name="carbody",
                            virtual_nodes=[(p, [1.0 / len(p)] * len(p)) for p in patches],
                            formulation=formulation)
        self._patch_node = {pt: int(v) for pt, v in zip(points, out["virtual_nodes"])}
        self.body = out["oFFRFreducedOrder"]
        self.node_numbers = (int(out["nRigidBody"]), int(out["nGenericODE2"]))
        weight = self.mass * GRAVITY
        cx = float(self.cog[0])
        self.bogie_loads = (weight * (lt + cx) / (2 * lt), weight * (lt - cx) / (2 * lt))
        self.bolsters: dict[int, tuple[int, np.ndarray]] = {}
        self.linear_connectors: dict[str, int] = {}
        """Connectors of the body that are linear but for small rotations (the bolster
        mounts; :mod:`railride.fmbs.linear_suspension` may replace them)."""
        self.fe_mass = self.mass
        self.mass = self.fe_mass + 2 * self.bolster.mass

    def _bolster_points(self, xb: float) -> tuple[tuple[float, float], ...]:
        """Floor points (x, y) of the three connections of the bolster at ``xb``."""
        return ((xb, self.torsion_span_y), (xb, -self.torsion_span_y),
                (xb - self.pin_offset, 0.0))

    def _patch(self, x: float, y: float) -> list[int]:
        p = self.nodes[self.floor]
        d = np.hypot(p[:, 0] - x, p[:, 1] - y)
        sel = self.floor[d <= self.bolster.patch_radius]
        if sel.size < 1:
            sel = self.floor[np.argsort(d)[:1]]
        return [int(i) for i in sel]

    def _bolster(self, x: float) -> tuple[int, np.ndarray]:
        """The bolster at the bogie nearest to ``x`` (created on first use)."""
        j = int(np.argmin([abs(x - xb) for xb in self.bogie_x]))
        if j not in self.bolsters:
            mbs, xb = self.mbs, self.bogie_x[j]
            ref = np.array([xb, 0.0, self.floor_z])
            m = self.bolster.mass
            bl, bd = BOLSTER_BEAM
            inertia = [m * bl ** 2 / 12, m * bd ** 2 / 12, m * bl ** 2 / 12]
            node = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=list(ref) + [0.0] * 3))
            body = mbs.AddObject(ObjectRigidBody(mass=m, inertia=inertia + [0.0] * 3,
                                                 nodeNumber=node, name=f"bolster{j + 1}"))
            mm = mbs.AddMarker(MarkerBodyMass(bodyNumber=body))
            mbs.AddLoad(LoadMassProportional(markerNumber=mm, loadVector=[0.0, 0.0, -GRAVITY]))
            share = self.bogie_loads[j]
            loads = (0.5 * share, 0.5 * share, 0.0)
            k = self.bolster.stiffness
            c = 2.0 * self.bolster.damping_ratio * np.sqrt(k * m / 3.0)
            for i, ((px, py), load) in enumerate(zip(self._bolster_points(xb), loads)):
                nodes = self._patch(px, py)
                centre = self.nodes[nodes].mean(axis=0)
                # the patch average, as the object's virtual node (carbody_fe.ffrf)
                m_fe = mbs.AddMarker(MarkerSuperElementPosition(
                    bodyNumber=self.body, meshNodeNumbers=[self._patch_node[(px, py)]],
                    weightingFactors=[1.0]))
                m_b = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body,
                                                       localPosition=list(centre - ref)))
                # preload: the bolster carries its share of the car body on the air springs
                self.linear_connectors[f"bolster{j + 1}_mount{i + 1}"] = mbs.AddObject(
                    ObjectConnectorCartesianSpringDamper(
                        markerNumbers=[m_b, m_fe], stiffness=[k] * 3, damping=[c] * 3,
                        offset=[0.0, 0.0, load / k]))
            self.bolsters[j] = (body, ref)
            self.node_numbers = self.node_numbers + (int(node),)
        return self.bolsters[j]

    def position_marker(self, point: np.ndarray) -> int:
        body, ref = self._bolster(float(point[0]))
        return self.mbs.AddMarker(MarkerBodyPosition(
            bodyNumber=body, localPosition=list(np.asarray(point, float) - ref)))

    def rigid_marker(self, point: np.ndarray) -> int:
        body, ref = self._bolster(float(point[0]))
        return self.mbs.AddMarker(MarkerBodyRigid(
            bodyNumber=body, localPosition=list(np.asarray(point, float) - ref)))

    def acceleration_sensor(self, point: np.ndarray) -> int:
        point = np.asarray(point, dtype=float)
        p = self.nodes[self.floor]
        node = int(self.floor[np.argmin(np.linalg.norm(p - point, axis=1))])
        return self.mbs.AddSensor(SensorSuperElement(
            bodyNumber=self.body, meshNodeNumber=node, storeInternal=True,
            outputVariableType=exu.OutputVariableType.Acceleration))

    def add_gravity(self, g: float) -> None:
        """Gravity is part of the FFRF object (set at construction)."""

    def description(self) -> dict:
        b = self.basis
        return {"type": "ffrf", "formulation": self.formulation, "mass_kg": self.mass,
                "fe_mass_kg": self.fe_mass,
                "bolster_mass_kg": self.bolster.mass, "cog_m": self.cog.tolist(),
                "n_flexible_modes": self.n_flexible_modes, "n_nodes": int(self.nodes.shape[0]),
                "basis_key": str(b.key),
                "modes": [{"f_hz": float(f), "zeta": float(z), "label": str(lab)}
                          for f, z, lab in zip(b.frequencies, b.damping, b.labels)]}
