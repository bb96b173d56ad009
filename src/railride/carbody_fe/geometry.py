"""Parametric car-body shell: floor, side walls, roof, end walls, window and door openings.

The body is a closed prismatic box along x (x forward, y left, z up; x = 0 at mid-length,
z = 0 at top of rail): floor at ``z_floor``, roof at ``z_floor + height``, side walls at
``y = +-width / 2``, end walls at ``x = +-length / 2``. Side walls carry rectangular window
openings (evenly spaced between the door zones) and door openings near the ends. The mesh is
structured (quads split into triangles) with grid lines through every opening edge and
through the suspension and sensor points, so those points are nodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .assembly import ShellModel
from .mesh import merge_coincident_nodes, split_quads

__all__ = ["Opening", "CarbodyGeometry", "carbody_mesh", "REGIONS"]

REGIONS = ("floor", "side", "roof", "end")


@dataclass(frozen=True)
class Opening:
    """Rectangular opening in a side wall, m: x from ``x0`` to ``x1``, z from ``z0`` to ``z1``."""

    x0: float
    x1: float
    z0: float
    z1: float
    kind: str = "window"


@dataclass(frozen=True)
class CarbodyGeometry:
    """Dimensions (m), section properties per region and material of the shell.

    ``thickness`` is the membrane (mass) thickness per region, ``bending_thickness`` the
    thickness that gives the region's flexural rigidity (double-skin extrusions and floor
    cross-members are much stiffer in bending than a single sheet of the same mass).
    """

    length: float
    width: float
    height: float
    floor_z: float
    thickness: dict[str, float]
    bending_thickness: dict[str, float]
    youngs_modulus: float
    poisson: float
    density: float
    openings: tuple[Opening, ...] = ()
    x_stations: tuple[float, ...] = ()
    y_stations: tuple[float, ...] = ()

    @property
    def roof_z(self) -> float:
        """Height of the roof above rail, m."""
        return self.floor_z + self.height

    @classmethod
    def from_vehicle(cls, vehicle: object) -> "CarbodyGeometry":
        """Geometry of ``vehicle.carbody`` (a :class:`railride.vehicle.Vehicle`)."""
        return cls.from_parts(vehicle.carbody, vehicle.bogie.semi_base,  # type: ignore
                              vehicle.secondary.air_spring_semi_spacing)  # type: ignore

    @classmethod
    def from_parts(cls, cb: object, lt: float, ys: float) -> "CarbodyGeometry":
        """Geometry of a car-body table with grid lines at x = 0, +-lt and y = 0, +-ys [m]."""
        s = cb.shell  # type: ignore[attr-defined]
        zf = s.floor_height_above_rail
        openings = _side_openings(cb.length, zf, s)  # type: ignore[attr-defined]
        return cls(
            length=cb.length,
            width=s.width,
            height=s.height,
            floor_z=zf,
            thickness={"floor": s.thickness_floor, "side": s.thickness_side,
                       "roof": s.thickness_roof, "end": s.thickness_end},
            bending_thickness={"floor": s.bending_thickness_floor,
                               "side": s.bending_thickness_side,
                               "roof": s.bending_thickness_roof,
                               "end": s.bending_thickness_end},
            youngs_modulus=s.youngs_modulus,
            poisson=s.poisson,
            density=s.density,
            openings=openings,
            x_stations=(-lt, 0.0, lt),
            y_stations=(-ys, 0.0, ys),
        )


def _side_openings(length: float, zf: float, s: object) -> tuple[Opening, ...]:
    """Doors near both ends and windows evenly spaced between them (both side walls)."""
    out: list[Opening] = []
    half = length / 2
    n_doors = int(s.door_count_per_side)  # type: ignore[attr-defined]
    dw, dh = s.door_width, s.door_height  # type: ignore[attr-defined]
    dc = half - s.door_centre_from_end  # type: ignore[attr-defined]
    if n_doors not in (0, 1, 2):
        raise InputError(f"carbody.shell.door_count_per_side = {n_doors}, expected 0, 1 or 2")
    door_x = {0: [], 1: [dc], 2: [dc, -dc]}[n_doors]
    for x in door_x:
        out.append(Opening(x - dw / 2, x + dw / 2, zf, zf + dh, "door"))
    n_win = int(s.window_count_per_side)  # type: ignore[attr-defined]
    if n_win:
        ww, wh, sill = s.window_width, s.window_height, s.window_sill_height  # type: ignore
        end_zone = half - dc + dw / 2 + 0.3 if n_doors else 0.8
        span = length - 2 * end_zone
        pitch = span / n_win
        if pitch < ww + 0.1:
            raise InputError(
                f"carbody.shell: {n_win} windows of {ww} m do not fit between the doors "
                f"({span:.2f} m available); reduce window_count_per_side or window_width")
        if sill + wh > s.height - 0.1:  # type: ignore[attr-defined]
            raise InputError("carbody.shell: window_sill_height + window_height must stay "
                             "0.1 m below the roof (height)")
        for i in range(n_win):
            xc = -span / 2 + (i + 0.5) * pitch
            out.append(Opening(xc - ww / 2, xc + ww / 2, zf + sill, zf + sill + wh))
    return tuple(out)


def _grid(breaks: list[float], h: float) -> np.ndarray:
    """Sorted grid through all break points with spacing <= h (break points closer than
    h/4 are merged)."""
    b = np.unique(np.round(np.asarray(breaks, float), 9))
    keep = [b[0]]
    for v in b[1:-1]:
        if v - keep[-1] > 0.25 * h and b[-1] - v > 0.25 * h:
            keep.append(v)
    keep.append(b[-1])
    pts = [keep[0]]
    for a, c in zip(keep[:-1], keep[1:]):
        n = max(1, int(np.ceil((c - a) / h - 1e-9)))
        pts.extend(np.linspace(a, c, n + 1)[1:])
    return np.asarray(pts)


def carbody_mesh(geom: CarbodyGeometry, h: float = 0.2) -> ShellModel:
    """Mesh the car-body shell with target element size ``h`` (m).

    Returns a :class:`ShellModel` with regions ``floor``, ``side``, ``roof``, ``end``
    (each quad of :func:`carbody_quads` split into two triangles).
    """
    nodes, quads, region, parity = carbody_quads(geom, h)
    tri = split_quads(quads, parity)
    tri_region = np.concatenate([region, region])
    names = REGIONS
    t = np.array([geom.thickness[n] for n in names])[tri_region]
    tb = np.array([geom.bending_thickness[n] for n in names])[tri_region]
    return ShellModel(nodes, tri, t, geom.youngs_modulus, geom.poisson, geom.density, tb,
                      tri_region, names)


def carbody_quads(
    geom: CarbodyGeometry, h: float = 0.2
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Quadrilateral mesh of the shell: nodes (N, 3), quads (Q, 4), region index (Q,) into
    :data:`REGIONS` and a diagonal-parity flag (Q,) used when splitting into triangles."""
    if not h > 0 or h > min(geom.width, geom.height) / 4:
        h_max = min(geom.width, geom.height) / 4
        raise InputError(f"mesh size h = {h} m, expected 0 < h <= {h_max:.3g} m")
    half_l, half_w = geom.length / 2, geom.width / 2
    zf, zr = geom.floor_z, geom.roof_z
    xb = [-half_l, half_l, *geom.x_stations]
    zb = [zf, zr]
    for o in geom.openings:
        xb += [o.x0, o.x1]
        zb += [o.z0, o.z1]
    xs = _grid(xb, h)
    ys = _grid([-half_w, half_w, *geom.y_stations], h)
    zs = _grid(zb, h)
    # cross-section ring: floor (y up), left wall (z up), roof (y down), right wall (z down)
    ring_y = np.concatenate([ys[:-1], np.full(len(zs) - 1, half_w), ys[::-1][:-1],
                             np.full(len(zs) - 1, -half_w)])
    ring_z = np.concatenate([np.full(len(ys) - 1, zf), zs[:-1], np.full(len(ys) - 1, zr),
                             zs[::-1][:-1]])
    seg_region = np.concatenate([np.full(len(ys) - 1, 0), np.full(len(zs) - 1, 1),
                                 np.full(len(ys) - 1, 2), np.full(len(zs) - 1, 1)])
    nr = len(ring_y)
    nx = len(xs)
    nodes = np.column_stack([np.repeat(xs, nr), np.tile(ring_y, nx), np.tile(ring_z, nx)])
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(nr), indexing="ij")
    i, j = i.ravel(), j.ravel()
    jn = (j + 1) % nr
    quads = np.stack([i * nr + j, (i + 1) * nr + j, (i + 1) * nr + jn, i * nr + jn], axis=1)
    region = seg_region[j]
    # remove side-wall cells inside openings
    xc = 0.5 * (xs[i] + xs[i + 1])
    zc = 0.5 * (ring_z[j] + ring_z[jn])
    keep = np.ones(len(quads), bool)
    for o in geom.openings:
        keep &= ~((region == 1) & (xc > o.x0) & (xc < o.x1) & (zc > o.z0) & (zc < o.z1))
    quads, region, parity = quads[keep], region[keep], ((i + j) % 2 == 1)[keep]
    # end walls: y x z grids sharing the ring's nodes on their boundary
    all_nodes = [nodes]
    all_quads = [quads]
    all_region = [region]
    all_parity = [parity]
    offset = len(nodes)
    ny, nz = len(ys), len(zs)
    for x in (-half_l, half_l):
        yy, zz = np.meshgrid(ys, zs, indexing="ij")
        end_nodes = np.column_stack([np.full(yy.size, x), yy.ravel(), zz.ravel()])
        a, b = np.meshgrid(np.arange(ny - 1), np.arange(nz - 1), indexing="ij")
        a, b = a.ravel(), b.ravel()
        n0 = offset + a * nz + b
        q = np.stack([n0, n0 + nz, n0 + nz + 1, n0 + 1], axis=1)
        all_nodes.append(end_nodes)
        all_quads.append(q)
        all_region.append(np.full(len(q), 3))
        all_parity.append((a + b) % 2 == 1)
        offset += len(end_nodes)
    nodes = np.concatenate(all_nodes)
    quads = np.concatenate(all_quads)
    region = np.concatenate(all_region)
    parity = np.concatenate(all_parity)
    nodes, quads = merge_coincident_nodes(nodes, quads, tol=1e-6)
    used = np.unique(quads)
    remap = -np.ones(len(nodes), np.int64)
    remap[used] = np.arange(len(used))
    return nodes[used], remap[quads], region, parity
