"""FE decks read with meshio (Abaqus .inp, Nastran .bdf, Gmsh .msh, VTK .vtk/.vtu) as shells.

Triangles and quads (each split into two triangles along its shorter diagonal) are the shell
elements; other cells (lines, vertices, solids) are ignored. Each shell element gets the
:class:`ShellSection` of the named element set it belongs to. Set names, per format:

* Abaqus: ``*ELSET`` / ``*ELEMENT, ELSET=`` names (matched case-insensitively if not exact).
* Gmsh: physical-group names (``$PhysicalNames``), or the physical tag as a string ("3").
* Nastran: the property id of the element card as a string ("1" for ``CTRIA3 7 1 ...``;
  "PSHELL 1" is accepted too). meshio ignores PSHELL/MAT1 cards.
* VTK/VTU: integer cell-data arrays; meshio writes cell sets as one array named
  ``"a-b-c"`` holding the index of the set (-1 = none), which gives the names a, b, c;
  any other integer array ``key`` gives sets ``"key <value>"``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .assembly import ShellModel
from .mesh import split_quads
from .usermesh import UNIT_SCALE, check_surface

__all__ = ["ShellSection", "load_shell_deck", "SHELL_CELL_TYPES"]

SHELL_CELL_TYPES = ("triangle", "quad")
_SECOND_ORDER = ("triangle6", "triangle7", "quad8", "quad9")
_MAX_LISTED = 20


@dataclass(frozen=True, kw_only=True)
class ShellSection:
    """Shell section and isotropic material of one element set (SI units).

    Parameters
    ----------
    thickness : float
        Membrane thickness (mass and in-plane stiffness), m.
    bending_thickness : float, optional
        Thickness giving the flexural rigidity ``E tb^3 / 12 (1 - nu^2)``, m;
        default ``thickness``.
    youngs_modulus : float
        Pa.
    poisson : float
        Poisson's ratio, 0 <= nu < 0.5.
    density : float
        kg/m^3.
    """

    thickness: float
    bending_thickness: float | None = None
    youngs_modulus: float
    poisson: float
    density: float

    def __post_init__(self) -> None:
        if self.bending_thickness is None:
            object.__setattr__(self, "bending_thickness", self.thickness)


def _check_section(where: str, name: str, sec: object) -> None:
    if not isinstance(sec, ShellSection):
        raise InputError(f"{where}: section {name!r} is a {type(sec).__name__}: "
                         f"expected a ShellSection")
    for key, unit in (("thickness", "m"), ("bending_thickness", "m"),
                      ("youngs_modulus", "Pa"), ("density", "kg/m^3")):
        v = getattr(sec, key)
        if not (isinstance(v, (int, float, np.number)) and np.isfinite(v) and v > 0):
            raise InputError(f"{where}: section {name!r}: {key} = {v!r}: expected a positive "
                             f"finite number [{unit}]")
    nu = sec.poisson
    if not (isinstance(nu, (int, float, np.number)) and np.isfinite(nu) and 0 <= nu < 0.5):
        raise InputError(f"{where}: section {name!r}: poisson = {nu!r}: "
                         f"expected 0 <= nu < 0.5")


def _read(where: str, path: str | Path):
    import meshio

    if not Path(path).is_file():
        raise InputError(f"{where}: FE deck file not found")
    try:
        return meshio.read(str(path))
    except Exception as exc:  # meshio raises ReadError, ValueError, KeyError, ... on bad input
        msg = " ".join(str(exc).split())[:200]
        raise InputError(f"{where}: cannot read FE deck ({type(exc).__name__}: {msg}); "
                         f"expected an Abaqus .inp, Nastran .bdf, Gmsh .msh or VTK .vtk/.vtu "
                         f"file") from None


def _set_masks(mesh, starts: dict[int, int], n_cells: int) -> dict[str, np.ndarray]:
    """Named sets as boolean masks over the shell cells (in block order)."""
    sets: dict[str, np.ndarray] = {}

    def add_indices(name: str, per_block: Sequence) -> None:
        mask = np.zeros(n_cells, bool)
        for k, idx in enumerate(per_block):
            if k in starts and idx is not None and len(idx):
                mask[starts[k] + np.asarray(idx, np.int64)] = True
        sets.setdefault(name, mask)

    def add_tags(per_block: Sequence, name_of) -> None:
        tags = np.full(n_cells, -1, np.int64)
        for k, v in enumerate(per_block):
            if k in starts:
                tags[starts[k]:starts[k] + len(v)] = v
        for tag in np.unique(tags):
            if name_of(int(tag)) is not None:
                sets.setdefault(name_of(int(tag)), tags == tag)

    for name, per_block in mesh.cell_sets.items():
        if not str(name).startswith("gmsh:") and len(per_block) == len(mesh.cells):
            add_indices(str(name), per_block)
    cell_data = {k: v for k, v in mesh.cell_data.items()
                 if all(np.ndim(a) == 1 and np.asarray(a).dtype.kind in "iu" for a in v)}
    if "gmsh:physical" in cell_data:
        phys = {int(t): n for n, (t, d, *_) in mesh.field_data.items() if int(d) == 2}
        add_tags(cell_data.pop("gmsh:physical"), lambda t: phys.get(t, str(t)))
    if "nastran:ref" in cell_data:
        add_tags(cell_data.pop("nastran:ref"), str)
    for key, per_block in cell_data.items():
        if key.startswith("gmsh:"):
            continue
        names = key.split("-")
        values = np.concatenate([np.asarray(a) for a in per_block] + [np.zeros(1, int)])
        if len(set(names)) == len(names) and values.min() >= -1 and values.max() < len(names):
            add_tags(per_block, lambda t, names=names: names[t] if t >= 0 else None)
        else:
            add_tags(per_block, lambda t, key=key: f"{key} {t}")
    return sets


def _listing(names: Sequence[str]) -> str:
    more = f" and {len(names) - _MAX_LISTED} more" if len(names) > _MAX_LISTED else ""
    return ", ".join(repr(n) for n in list(names)[:_MAX_LISTED]) + more if names else "none"


def load_shell_deck(
    path: str | Path,
    sections: Mapping[str, ShellSection],
    units: str = "m",
    offset: Sequence[float] = (0.0, 0.0, 0.0),
) -> ShellModel:
    """Read an FE deck and make a shell with one section per named element set.

    Parameters
    ----------
    path : path
        Abaqus ``.inp``, Nastran ``.bdf``/``.nas``, Gmsh ``.msh``, VTK ``.vtk``/``.vtu`` or
        any other format ``meshio.read`` knows by its extension.
    sections : mapping of str to ShellSection
        Section of each element set (names as described in the module docstring); every
        shell element must be in exactly one of these sets. Thicknesses in m whatever
        ``units`` is.
    units : {"m", "mm"}
        Length unit of the deck's node coordinates.
    offset : sequence of 3 float
        Added to the node coordinates after scaling to metres, m (vehicle axes: x forward
        from body centre, y left, z up from top of rail).

    Returns
    -------
    ShellModel
        Nodes in m (unused nodes dropped, renumbered), triangles in file order (quads
        split in place of each quad block), region ``i`` = ``list(sections)[i]``.

    Raises
    ------
    InputError
        Unreadable file, no shell elements, second-order shell elements, a section set
        missing from the deck, elements in no (or two) sections, bad section values,
        unknown units, implausible size or degenerate elements.
    """
    where = str(path)
    if units not in UNIT_SCALE:
        raise InputError(f"{where}: units = {units!r}: expected one of "
                         f"{', '.join(repr(u) for u in UNIT_SCALE)}")
    off = np.asarray(offset, float)
    if off.shape != (3,) or not np.all(np.isfinite(off)):
        raise InputError(f"{where}: offset = {offset!r}: expected 3 finite numbers (x, y, z) [m]")
    if not sections:
        raise InputError(f"{where}: no sections given: expected a mapping of element-set "
                         f"name to ShellSection")
    for name, sec in sections.items():
        _check_section(where, name, sec)
    mesh = _read(where, path)
    blocks = [(k, c) for k, c in enumerate(mesh.cells) if c.type in SHELL_CELL_TYPES]
    higher = sorted({c.type for c in mesh.cells if c.type in _SECOND_ORDER})
    if higher:
        raise InputError(f"{where}: second-order shell elements ({', '.join(higher)}) are not "
                         f"supported: expected linear triangles or quads")
    if not blocks:
        found = sorted({c.type for c in mesh.cells}) or ["no cells"]
        raise InputError(f"{where}: no shell elements (triangles or quads) in the deck; "
                         f"found {', '.join(found)}")
    sizes = np.cumsum([0] + [len(c.data) for _, c in blocks])
    starts, n_cells = {k: int(sizes[i]) for i, (k, _) in enumerate(blocks)}, int(sizes[-1])
    sets = _set_masks(mesh, starts, n_cells)
    folded: dict[str, list[str]] = {}
    for n in sets:
        folded.setdefault(n.casefold(), []).append(n)
    sec_of = np.full(n_cells, -1, np.int64)
    for i, name in enumerate(sections):
        key = str(name)
        pid = re.fullmatch(r"(?:PSHELL|PID)[\s_:=-]*(\d+)", key.strip(), re.IGNORECASE)
        key = pid.group(1) if key not in sets and pid and pid.group(1) in sets else key
        match = [key] if key in sets else folded.get(key.casefold(), [])
        if len(match) != 1:
            raise InputError(f"{where}: section {name!r} is not an element set of the deck; "
                             f"sets present: {_listing(list(sets))}")
        mask = sets[match[0]]
        if not mask.any():
            raise InputError(f"{where}: element set {name!r} contains no shell elements "
                             f"(triangles or quads)")
        both = mask & (sec_of >= 0)
        if both.any():
            other = list(sections)[sec_of[np.flatnonzero(both)[0]]]
            raise InputError(f"{where}: element sets {other!r} and {name!r} share "
                             f"{int(both.sum())} shell elements: each element needs exactly "
                             f"one section")
        sec_of[mask] = i
    points = np.zeros((len(mesh.points), 3))
    points[:, :np.shape(mesh.points)[1]] = mesh.points
    tri_parts, sec_parts = [], []
    for k, c in blocks:
        conn = np.asarray(c.data, np.int64)
        sec = sec_of[starts[k]:starts[k] + len(conn)]
        if c.type == "quad":
            p = points[conn]
            alt = (np.linalg.norm(p[:, 3] - p[:, 1], axis=1)
                   < np.linalg.norm(p[:, 2] - p[:, 0], axis=1) * (1 - 1e-9))
            conn, sec = split_quads(conn, alt), np.concatenate([sec, sec])
        tri_parts.append(conn)
        sec_parts.append(sec)
    tri, region = np.concatenate(tri_parts), np.concatenate(sec_parts)
    if np.any(region < 0):
        cells_free = np.flatnonzero(sec_of < 0)
        k0 = max(k for k in starts if starts[k] <= cells_free[0])
        centre = points[mesh.cells[k0].data[cells_free[0] - starts[k0]]].mean(0)
        raise InputError(f"{where}: {cells_free.size} of {n_cells} shell elements are in none "
                         f"of the sections {_listing(list(sections))}, e.g. the "
                         f"{mesh.cells[k0].type} at ({', '.join(f'{v:.6g}' for v in centre)}) "
                         f"[{units}]; sets present: {_listing(list(sets))}")
    used = np.unique(tri)
    remap = np.full(len(points), -1, np.int64)
    remap[used] = np.arange(len(used))
    nodes = points[used] * UNIT_SCALE[units] + off
    tri = check_surface(nodes, remap[tri], where, units)
    diag = float(np.linalg.norm(nodes.max(0) - nodes.min(0)))
    for name, sec in sections.items():
        if max(sec.thickness, sec.bending_thickness) > 0.1 * diag:
            raise InputError(f"{where}: section {name!r}: thickness {sec.thickness} m is not "
                             f"thin compared with the {diag:.4g} m deck; thicknesses are in "
                             f"metres, check them and units")

    def prop(key: str) -> np.ndarray:
        return np.array([float(getattr(s, key)) for s in sections.values()])[region]

    return ShellModel(nodes, tri, prop("thickness"), prop("youngs_modulus"), prop("poisson"),
                      prop("density"), prop("bending_thickness"), region,
                      tuple(str(n) for n in sections))
