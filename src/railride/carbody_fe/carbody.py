"""The built-in car body: vehicle file -> meshed shell + its parts -> interfaces.

The structure is the parametric shell (:mod:`railride.carbody_fe.geometry`); the distributed
masses, equipment and payload of the vehicle file are added by
:mod:`railride.carbody_fe.buildup`, so mass, centre of gravity and inertias follow from the
parts.

Interface node sets (node indices of the shell model):

* ``secondary_<front|rear>_<left|right>``: floor nodes within ``radius`` of the secondary
  suspension attachment points ``(+-bogie.semi_base, +-secondary.air_spring_semi_spacing,
  floor)``; a few nodes each, as Exudyn's super-element markers want small sets;
* ``sensor_front``, ``sensor_centre``, ``sensor_rear``: the single floor-centreline node at
  ``x = +bogie.semi_base, 0, -bogie.semi_base`` (seed Eq. 6 positions).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import ShellModel
from .geometry import CarbodyGeometry, carbody_mesh
from .buildup import CarbodyMassProperties, EquippedShell, equip_shell
from .modal import ModalResult, free_free_modes

__all__ = ["CarbodyModel", "build_carbody", "build_carbody_from_parts", "nearest_node",
           "nodes_within"]

DEFAULT_MESH_SIZE = 0.2  # m; first vertical bending within 1.2 % of the h = 0.1 m mesh


@dataclass(frozen=True, eq=False)
class CarbodyModel:
    """Shell model of the car body with its parts and interface node sets.

    ``model`` holds the shell nodes followed by one node per equipment item
    (:class:`~railride.carbody_fe.buildup.EquippedShell`); use :meth:`modes` for its
    free-free modes (rigid items are eliminated, mount springs included).
    """

    equipped: EquippedShell
    geometry: CarbodyGeometry
    interfaces: tuple[tuple[str, tuple[int, ...]], ...]
    mesh_size: float

    @property
    def model(self) -> ShellModel:
        """The shell with the equipment nodes and all non-structural masses."""
        return self.equipped.model

    @property
    def mass_properties(self) -> CarbodyMassProperties:
        """Mass, centre of gravity, inertias and the build-up table."""
        return self.equipped.mass_properties()

    def matrices(self, lumped: bool = False):
        """Full stiffness and mass matrices (all nodes), see ``EquippedShell.matrices``."""
        return self.equipped.matrices(lumped=lumped)

    def modes(self, n_modes: int = 30, lumped: bool = False) -> ModalResult:
        """Free-free modes of the equipped body (shapes over all nodes)."""
        return free_free_modes(self.model, n_modes=n_modes, lumped=lumped,
                               matrices=self.matrices(lumped), reduction=self.equipped.reduction())

    def interface(self, name: str) -> tuple[int, ...]:
        """Node indices of the interface set ``name``."""
        for key, nodes in self.interfaces:
            if key == name:
                return nodes
        raise KeyError(f"no interface node set {name!r}; have {[k for k, _ in self.interfaces]}")


def nearest_node(nodes: np.ndarray, point: np.ndarray, candidates: np.ndarray | None = None) -> int:
    """Index of the node closest to ``point`` (m), optionally among ``candidates``."""
    idx = np.arange(len(nodes)) if candidates is None else np.asarray(candidates)
    d = np.linalg.norm(nodes[idx] - np.asarray(point, float), axis=1)
    return int(idx[np.argmin(d)])


def nodes_within(nodes: np.ndarray, point: np.ndarray, radius: float,
                 candidates: np.ndarray | None = None) -> tuple[int, ...]:
    """Nodes within ``radius`` (m) of ``point``; at least the nearest one."""
    idx = np.arange(len(nodes)) if candidates is None else np.asarray(candidates)
    d = np.linalg.norm(nodes[idx] - np.asarray(point, float), axis=1)
    sel = idx[d <= radius]
    if len(sel) == 0:
        sel = idx[[np.argmin(d)]]
    return tuple(int(i) for i in np.sort(sel))


def build_carbody(vehicle: object, mesh_size: float = DEFAULT_MESH_SIZE,
                  interface_radius: float = 0.25) -> CarbodyModel:
    """Mesh the vehicle's car body and add its parts.

    Parameters
    ----------
    vehicle : railride.vehicle.Vehicle
        Vehicle description (``carbody``, ``bogie.semi_base``,
        ``secondary.air_spring_semi_spacing`` are used).
    mesh_size : float
        Target element size, m.
    interface_radius : float
        Radius of the secondary-suspension node patches, m.
    """
    return build_carbody_from_parts(
        vehicle.carbody, vehicle.bogie.semi_base,  # type: ignore[attr-defined]
        vehicle.secondary.air_spring_semi_spacing, mesh_size,  # type: ignore[attr-defined]
        interface_radius)


def build_carbody_from_parts(carbody: object, semi_base: float, air_spring_semi_spacing: float,
                             mesh_size: float = DEFAULT_MESH_SIZE,
                             interface_radius: float = 0.25) -> CarbodyModel:
    """:func:`build_carbody` from the car-body table and the two suspension positions [m]."""
    geom = CarbodyGeometry.from_parts(carbody, semi_base, air_spring_semi_spacing)
    shell = carbody_mesh(geom, mesh_size)
    equipped = equip_shell(shell, carbody, geom.floor_z, geom.roof_z)
    nodes = equipped.model.nodes
    zf = geom.floor_z
    floor = np.flatnonzero(np.abs(nodes[:equipped.n_shell_nodes, 2] - zf) < 1e-6)
    sets: list[tuple[str, tuple[int, ...]]] = []
    for xname, x in (("front", semi_base), ("rear", -semi_base)):
        for yname, y in (("left", air_spring_semi_spacing), ("right", -air_spring_semi_spacing)):
            sets.append((f"secondary_{xname}_{yname}",
                         nodes_within(nodes, (x, y, zf), interface_radius, floor)))
    for name, x in (("sensor_front", semi_base), ("sensor_centre", 0.0),
                    ("sensor_rear", -semi_base)):
        sets.append((name, (nearest_node(nodes, (x, 0.0, zf), floor),)))
    return CarbodyModel(equipped, geom, tuple(sets), mesh_size)
