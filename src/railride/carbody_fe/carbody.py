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
from ..errors import InputError
from .geometry import CarbodyGeometry, carbody_mesh
from .buildup import CarbodyMassProperties, EquippedShell, equip_shell
from .modal import ModalResult, free_free_modes

__all__ = ["CarbodyModel", "build_carbody", "build_carbody_from_parts", "nearest_node",
           "nodes_within", "user_shell", "SURFACE_TOLERANCE"]

SURFACE_TOLERANCE = 1e-3
"""Nodes within this distance [m] of the floor (roof) height belong to the floor (roof)."""
SURFACE_MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".glb", ".gltf")
"""Surface-mesh formats read with trimesh (one section ``"*"``); others go to meshio."""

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


def build_carbody(vehicle: object, mesh_size: float = DEFAULT_MESH_SIZE) -> CarbodyModel:
    """Mesh the vehicle's car body and add its parts.

    Parameters
    ----------
    vehicle : railride.vehicle.Vehicle
        Vehicle description (``carbody``, ``bogie.semi_base``,
        ``secondary.air_spring_semi_spacing`` are used).
    mesh_size : float
        Target element size, m (the parametric shell only).
    """
    sec = vehicle.secondary  # type: ignore[attr-defined]
    return build_carbody_from_parts(
        vehicle.carbody, vehicle.bogie.semi_base,  # type: ignore[attr-defined]
        sec.air_spring_semi_spacing, sec.traction_link_length, mesh_size)


def build_carbody_from_parts(carbody: object, semi_base: float, air_spring_semi_spacing: float,
                             pin_offset: float,
                             mesh_size: float = DEFAULT_MESH_SIZE) -> CarbodyModel:
    """:func:`build_carbody` from the car-body table, the bogie semi-base, the air springs'
    semi-spacing and the traction pin's offset behind the bogie centre [m]. The secondary
    node patches have the radius ``carbody.bolster.patch_radius``."""
    interface_radius = carbody.bolster.patch_radius  # type: ignore[attr-defined]
    geom = CarbodyGeometry.from_parts(carbody, semi_base, air_spring_semi_spacing)
    mesh = getattr(carbody, "mesh", None)
    shell = carbody_mesh(geom, mesh_size) if mesh is None else user_shell(mesh)
    zf = geom.floor_z
    floor = np.flatnonzero(np.abs(shell.nodes[:, 2] - zf) < SURFACE_TOLERANCE)
    if mesh is not None:
        _check_attachments(shell.nodes, floor, zf, semi_base, air_spring_semi_spacing, mesh,
                           pin_offset)
    equipped = equip_shell(shell, carbody, geom.floor_z, geom.roof_z)
    nodes = equipped.model.nodes
    sets: list[tuple[str, tuple[int, ...]]] = []
    for xname, x in (("front", semi_base), ("rear", -semi_base)):
        for yname, y in (("left", air_spring_semi_spacing), ("right", -air_spring_semi_spacing)):
            sets.append((f"secondary_{xname}_{yname}",
                         nodes_within(nodes, (x, y, zf), interface_radius, floor)))
    for name, x in (("sensor_front", semi_base), ("sensor_centre", 0.0),
                    ("sensor_rear", -semi_base)):
        sets.append((name, (nearest_node(nodes, (x, 0.0, zf), floor),)))
    return CarbodyModel(equipped, geom, tuple(sets), mesh_size)


def user_shell(mesh: object) -> ShellModel:
    """The shell of a vehicle file's ``[carbody.mesh]`` (:class:`railride.vehicle.CarbodyMesh`)."""
    from pathlib import Path

    from .deck import ShellSection, load_shell_deck
    from .usermesh import load_surface_mesh

    m = mesh
    offset = np.array([m.offset_x, m.offset_y, m.offset_z])  # type: ignore[attr-defined]
    if Path(m.file).suffix.lower() in SURFACE_MESH_SUFFIXES:  # type: ignore[attr-defined]
        secs = m.sections  # type: ignore[attr-defined]
        if len(secs) != 1 or secs[0].set != "*":
            raise InputError(f"{m.file}: a surface mesh takes exactly one section with set = "
                             "\"*\" (carbody.mesh.sections)")
        s = secs[0]
        base = load_surface_mesh(m.file, s.thickness, s.youngs_modulus, s.density, s.poisson,
                                 m.units)  # type: ignore[attr-defined]
        return ShellModel(base.nodes + offset, base.triangles, base.thickness,
                          base.youngs_modulus, base.poisson, base.density, s.bending_thickness,
                          0, ("*",))
    sections = {s.set: ShellSection(thickness=s.thickness, bending_thickness=s.bending_thickness,
                                    youngs_modulus=s.youngs_modulus, poisson=s.poisson,
                                    density=s.density)
                for s in m.sections}  # type: ignore[attr-defined]
    return load_shell_deck(m.file, sections, m.units, offset)  # type: ignore[attr-defined]


def _check_attachments(nodes: np.ndarray, floor: np.ndarray, zf: float, lt: float, ys: float,
                       mesh: object, pin_offset: float) -> None:
    """Every suspension and sensor position needs a floor node within the tolerance."""
    where = f"{mesh.file} (carbody.mesh)"  # type: ignore[attr-defined]
    tol = mesh.attach_tolerance  # type: ignore[attr-defined]
    if floor.size == 0:
        raise InputError(f"{where}: no mesh node at the floor height z = {zf} m "
                         "(carbody.shell.floor_height_above_rail; check offset_z and units)")
    points = {}
    for name, x in (("front", lt), ("rear", -lt)):
        points[f"air spring {name} left"] = (x, ys)
        points[f"air spring {name} right"] = (x, -ys)
        points[f"traction pin {name}"] = (x - pin_offset, 0.0)
        points[f"sensor {name}"] = (x, 0.0)
    points["sensor centre"] = (0.0, 0.0)
    p = nodes[floor]
    for name, (x, y) in points.items():
        d = float(np.min(np.hypot(p[:, 0] - x, p[:, 1] - y)))
        if d > tol:
            raise InputError(f"{where}: no floor node within attach_tolerance = {tol} m of the "
                             f"{name} at x = {x:g}, y = {y:g} m (nearest {d:.3f} m)")
