"""The car body built from its parts: shell, distributed masses, equipment, payload.

Mass, centre of gravity and inertias of the car body follow from what it is made of; nothing
is fitted to a target. The parts (vehicle file ``[carbody]``):

* the shell structure (its elements' own mass, :class:`~railride.carbody_fe.assembly.ShellModel`);
* ``distributed`` masses (interior, lining, glazing, cables): lumped at the nodes of a shell
  region in proportion to their tributary area between ``x_min`` and ``x_max``;
* ``equipment`` items (underfloor boxes, roof units): each one a node at its own centre of
  gravity carrying its mass and its box inertia ``m (b^2 + c^2) / 12``, attached to the
  shell nodes under its footprint. A rigid item's six DOFs are the least-squares rigid-body
  fit of its footprint nodes' translations (an RBE3-type interpolation: it adds mass, not
  stiffness) and are eliminated; a resilient item keeps its six DOFs and is joined to that
  fit by a mount spring (vertical ``k = m (2 pi f_mount)^2``, the same in x and y, the
  rotational terms of four corner mounts), which adds its mount modes to the FE body;
* the ``payload`` (passengers) over the floor, when ``included``.

Node order of :class:`EquippedShell`: shell nodes, then the resilient items, then the rigid
items; the first two groups are the *master* nodes of the eigenproblem, the rigid items are
recovered with :meth:`EquippedShell.reduction`.

Modal damping (:func:`modal_damping`) is assigned by the modal strain-energy method
(Johnson & Kienholz, AIAA J. 20 (1982) 1284): the structure's share of a mode's strain
energy gets the structural ratio of seed Eq. 4 (proportional to frequency, anchored at the
first vertical bending mode), each mount's share its own ratio.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from .assembly import DOF_PER_NODE, ShellModel, assemble_mass, assemble_stiffness

__all__ = ["MassPart", "CarbodyMassProperties", "ItemAttachment", "EquippedShell",
           "equip_shell", "carbody_mass_properties", "modal_damping", "rigid_fit"]

MIN_FOOTPRINT_NODES = 4
"""Nodes an equipment footprint takes at least (the nearest ones if fewer lie under it)."""


@dataclass(frozen=True)
class MassPart:
    """One part of the build-up: name, kind, mass [kg], centre of gravity [m], mounting."""

    name: str
    kind: str
    mass: float
    cog: tuple[float, float, float]
    mounting: str = "-"

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "kind": self.kind, "mass_kg": self.mass,
                "cog_m": list(self.cog), "mounting": self.mounting}


@dataclass(frozen=True, eq=False)
class CarbodyMassProperties:
    """Rigid-body properties of the built-up car body.

    Attributes
    ----------
    mass : kg
    cog : (3,) centre of gravity, m (x forward from mid-length, z up from top of rail)
    inertia : (3, 3) inertia tensor about the centre of gravity, kg m^2
    parts : the build-up, one :class:`MassPart` each
    """

    mass: float
    cog: np.ndarray
    inertia: np.ndarray
    parts: tuple[MassPart, ...]

    @property
    def radius_of_gyration_pitch(self) -> float:
        """sqrt(Iyy / m), m."""
        return float(np.sqrt(self.inertia[1, 1] / self.mass))

    def to_dict(self) -> dict[str, Any]:
        return {"mass_kg": self.mass, "cog_m": self.cog.tolist(),
                "inertia_kgm2": {"xx": self.inertia[0, 0], "yy": self.inertia[1, 1],
                                 "zz": self.inertia[2, 2], "xz": self.inertia[0, 2]},
                "parts": [p.to_dict() for p in self.parts]}


@dataclass(frozen=True, eq=False)
class ItemAttachment:
    """An equipment item's node, its footprint nodes and their rigid-fit matrix."""

    item: Any  # railride.vehicle.EquipmentItem
    node: int
    footprint: tuple[int, ...]
    fit: np.ndarray  # (6, 3 k): item (u, theta) from the footprint translations

    @property
    def rigid(self) -> bool:
        return self.item.mount_frequency == 0.0

    def mount_stiffness(self) -> np.ndarray:
        """6x6 mount stiffness [N/m, N m/rad] in (u, theta) of the item's centre."""
        it = self.item
        k = it.mass * (2.0 * np.pi * it.mount_frequency) ** 2
        a, b = 0.5 * it.length, 0.5 * it.width
        return np.diag([k, k, k, k * b * b, k * a * a, k * (a * a + b * b)])


def rigid_fit(points: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Least-squares rigid motion (u, theta) at ``centre`` from point translations.

    Returns T (6, 3k) with ``[u; theta] = T [u_1; ...; u_k]`` for small rotations
    ``u_i = u + theta x (p_i - centre)``; exact for any rigid motion of the points.
    """
    r = np.asarray(points, float) - np.asarray(centre, float)
    a = np.zeros((3 * len(r), 6))
    for i, (x, y, z) in enumerate(r):
        a[3 * i:3 * i + 3, :3] = np.eye(3)
        a[3 * i:3 * i + 3, 3:] = -np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    ata = a.T @ a
    if np.linalg.cond(ata) > 1e12:
        raise ValueError("footprint nodes are collinear")
    return np.linalg.solve(ata, a.T)


@dataclass(frozen=True, eq=False)
class EquippedShell:
    """Shell plus non-structural parts (see module docstring for the node order)."""

    model: ShellModel
    n_shell_nodes: int
    attachments: tuple[ItemAttachment, ...]
    parts: tuple[MassPart, ...]

    @property
    def n_master_nodes(self) -> int:
        return self.n_shell_nodes + sum(1 for a in self.attachments if not a.rigid)

    def _rotary_mass(self) -> sp.csr_matrix:
        d = np.zeros(self.model.n_dofs)
        for att in self.attachments:
            it = att.item
            box = np.array([it.width ** 2 + it.height ** 2, it.length ** 2 + it.height ** 2,
                            it.length ** 2 + it.width ** 2]) * it.mass / 12.0
            d[DOF_PER_NODE * att.node + 3:DOF_PER_NODE * att.node + 6] = box
        return sp.diags(d).tocsr()

    def _coupling(self, att: ItemAttachment) -> tuple[np.ndarray, np.ndarray]:
        """DOF indices (item 6, footprint 3k) and D = [I6, -T] of the relative motion."""
        item = DOF_PER_NODE * att.node + np.arange(6)
        foot = (DOF_PER_NODE * np.asarray(att.footprint)[:, None] + np.arange(3)).ravel()
        return np.concatenate([item, foot]), np.hstack([np.eye(6), -att.fit])

    def mount_stiffness_matrices(self) -> list[tuple[ItemAttachment, sp.csr_matrix]]:
        """Each resilient item's mount stiffness as a full-size sparse matrix."""
        n = self.model.n_dofs
        out = []
        for att in self.attachments:
            if att.rigid:
                continue
            dofs, d = self._coupling(att)
            ke = d.T @ att.mount_stiffness() @ d
            rows = np.repeat(dofs, len(dofs))
            cols = np.tile(dofs, len(dofs))
            out.append((att, sp.csr_matrix((ke.ravel(), (rows, cols)), shape=(n, n))))
        return out

    def matrices(self, drill_penalty: float = 1e-2,
                 lumped: bool = False) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """Full stiffness and mass over all nodes (rigid items' DOFs have no stiffness)."""
        k = assemble_stiffness(self.model, drill_penalty)
        for _, km in self.mount_stiffness_matrices():
            k = k + km
        m = assemble_mass(self.model, lumped) + self._rotary_mass()
        return k.tocsr(), m.tocsr()

    def reduction(self) -> sp.csr_matrix:
        """R (full DOFs x master DOFs): ``u_full = R u_master`` (rigid items recovered)."""
        nm = DOF_PER_NODE * self.n_master_nodes
        rows, cols, vals = list(range(nm)), list(range(nm)), [1.0] * nm
        for att in self.attachments:
            if not att.rigid:
                continue
            foot = self._coupling(att)[0][6:]
            for i in range(6):
                for j, col in enumerate(foot):
                    rows.append(DOF_PER_NODE * att.node + i)
                    cols.append(int(col))
                    vals.append(att.fit[i, j])
        return sp.csr_matrix((vals, (rows, cols)), shape=(self.model.n_dofs, nm))

    def mass_properties(self) -> CarbodyMassProperties:
        """Mass, CoG and inertia tensor (lumped nodal masses plus the items' box inertias)."""
        mass, cog, inertia = self.model.mass_properties()
        rot = self._rotary_mass().diagonal()
        for att in self.attachments:
            inertia = inertia + np.diag(rot[DOF_PER_NODE * att.node + 3:
                                            DOF_PER_NODE * att.node + 6])
        return CarbodyMassProperties(mass, cog, inertia, self.parts)


def _region_weights(model: ShellModel, region: str, x_min: float, x_max: float,
                    where: str) -> np.ndarray:
    if region not in model.region_names:
        raise InputError(f"{where}: region {region!r} is not in the car-body mesh (regions: "
                         + ", ".join(model.region_names) + ")")
    centroid_x = model.nodes[model.triangles].mean(axis=1)[:, 0]
    sel = (model.region == model.region_names.index(region)) & (centroid_x >= x_min) \
        & (centroid_x <= x_max)
    a = model.element_areas()[sel] / 3.0
    w = np.bincount(model.triangles[sel].ravel(), np.repeat(a, 3), minlength=model.n_nodes)
    if w.sum() <= 0:
        raise InputError(f"{where}: no {region} elements between x = {x_min} and {x_max} m")
    return w / w.sum()


def _footprint(nodes: np.ndarray, surface: np.ndarray, item: Any, where: str) -> tuple:
    """Surface nodes under the item's footprint (the nearest ones added while fewer than
    :data:`MIN_FOOTPRINT_NODES` or collinear, as on a coarse mesh) and their rigid fit."""
    p = nodes[surface]
    inside = (np.abs(p[:, 0] - item.x) <= 0.5 * item.length + 1e-9) & \
        (np.abs(p[:, 1] - item.y) <= 0.5 * item.width + 1e-9)
    order = surface[np.argsort(np.hypot(p[:, 0] - item.x, p[:, 1] - item.y))]
    centre = np.array([item.x, item.y, item.z])
    idx = surface[inside]
    for extra in range(0, min(len(order), 64) + 1, 2):
        cand = np.union1d(idx, order[:max(extra, MIN_FOOTPRINT_NODES - idx.size, 0)])
        try:
            return tuple(int(i) for i in cand), rigid_fit(nodes[cand], centre)
        except ValueError:
            continue
    raise InputError(f"{where}: no non-collinear surface nodes to attach it to")


def equip_shell(shell: ShellModel, carbody: Any, floor_z: float, roof_z: float,
                where: str = "carbody") -> EquippedShell:
    """Add the vehicle file's distributed masses, equipment and payload to ``shell``.

    Parameters
    ----------
    shell : ShellModel
        Bare structure (its ``point_mass`` is ignored).
    carbody : railride.vehicle.Carbody
        ``distributed``, ``equipment`` and ``payload`` are used.
    floor_z, roof_z : float
        Heights of the floor and roof surfaces the items attach to [m].
    """
    bare = shell.with_point_mass(np.zeros(shell.n_nodes))
    m_s, cog_s, _ = bare.mass_properties()
    parts = [MassPart("shell structure", "structure", m_s, tuple(float(c) for c in cog_s))]
    n = shell.n_nodes
    point = np.zeros(n)
    loads = [(d.name, d.mass, d.region, d.x_min, d.x_max) for d in carbody.distributed]
    pay = carbody.payload
    if pay.included and pay.mass > 0:
        half = 0.5 * carbody.length
        loads.append(("payload", pay.mass, "floor", -half, half))
    for name, mass, region, x0, x1 in loads:
        w = _region_weights(bare, region, x0, x1, f"{where}: distributed mass {name!r}")
        point += mass * w
        c = (w[:, None] * bare.nodes).sum(0)
        parts.append(MassPart(name, "payload" if name == "payload" else f"distributed ({region})",
                              mass, tuple(float(v) for v in c)))
    tol = 1e-3  # m, as carbody.SURFACE_TOLERANCE
    on = {"floor": np.flatnonzero(np.abs(shell.nodes[:, 2] - floor_z) < tol),
          "roof": np.flatnonzero(np.abs(shell.nodes[:, 2] - roof_z) < tol)}
    items = sorted(carbody.equipment, key=lambda it: it.mount_frequency == 0.0)  # resilient 1st
    extra_nodes, atts = [], []
    for k, it in enumerate(items):
        if on[it.attachment].size < MIN_FOOTPRINT_NODES:
            raise InputError(f"{where}: no {it.attachment} nodes to attach {it.name!r} to")
        foot, fit = _footprint(shell.nodes, on[it.attachment], it,
                               f"{where}: equipment {it.name!r}")
        atts.append(ItemAttachment(it, n + k, foot, fit))
        extra_nodes.append((it.x, it.y, it.z))
        mounting = "rigid" if it.mount_frequency == 0.0 else \
            f"resilient {it.mount_frequency:g} Hz, {100 * it.mount_damping:g} %"
        parts.append(MassPart(it.name, f"equipment ({it.attachment})", it.mass,
                              (it.x, it.y, it.z), mounting))
    nodes = np.vstack([shell.nodes, np.array(extra_nodes).reshape(-1, 3)])
    point = np.concatenate([point, [it.mass for it in items]])
    model = ShellModel(nodes, shell.triangles, shell.thickness, shell.youngs_modulus,
                       shell.poisson, shell.density, shell.bending_thickness, shell.region,
                       shell.region_names, point)
    return EquippedShell(model, n, tuple(atts), tuple(parts))


def modal_damping(body: EquippedShell, shapes: np.ndarray, omega2: np.ndarray,
                  structural: np.ndarray) -> np.ndarray:
    """Modal damping ratios by the modal strain-energy method (see module docstring).

    Parameters
    ----------
    shapes : (6 N_full, n) mass-normalised mode shapes over all nodes.
    omega2 : (n,) squared circular frequencies [rad^2/s^2] (= total modal strain energy x 2).
    structural : (n,) damping ratio of the structure in each mode (seed Eq. 4).
    """
    zeta = np.array(structural, dtype=float)
    for att, km in body.mount_stiffness_matrices():
        e = np.einsum("ij,ij->j", shapes, km @ shapes) / np.maximum(omega2, 1e-300)
        zeta += e * (att.item.mount_damping - np.asarray(structural))
    return zeta


@lru_cache(maxsize=32)
def _cached_properties(carbody: Any, semi_base: float, air_spring_semi_spacing: float,
                       pin_offset: float, mesh_size: float) -> CarbodyMassProperties:
    from .carbody import build_carbody_from_parts

    return build_carbody_from_parts(carbody, semi_base, air_spring_semi_spacing, pin_offset,
                                    mesh_size).equipped.mass_properties()


def carbody_mass_properties(vehicle: Any, mesh_size: float | None = None) -> CarbodyMassProperties:
    """Mass properties of ``vehicle``'s car body from its build-up (cached per car body).

    Parameters
    ----------
    vehicle : railride.vehicle.Vehicle
    mesh_size : float, optional
        Element size of the shell mesh [m]; default the FE model's.
    """
    from .carbody import DEFAULT_MESH_SIZE

    h = DEFAULT_MESH_SIZE if mesh_size is None else float(mesh_size)
    sec = vehicle.secondary
    return _cached_properties(vehicle.carbody, float(vehicle.bogie.semi_base),
                              float(sec.air_spring_semi_spacing),
                              float(sec.traction_link_length), h)
