"""Car-body part of the vehicle description: shell, user mesh, mass build-up, bolster.

Frozen dataclasses parsed from the vehicle file's ``[carbody]`` table (schema in the
fields' metadata, :mod:`railride._schema`), and the two checks that need more than one
key: the stated mass and inertias against the build-up, and the user mesh file. The whole
vehicle is :class:`railride.vehicle.Vehicle`, which re-exports these classes.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ._schema import _FRAC, _POS, _nonneg, _pos
from .errors import InputError

if TYPE_CHECKING:
    from .vehicle import Vehicle


@dataclass(frozen=True)
class CarbodyShell:
    """Parametric FE shell of the car body (used by :mod:`railride.carbody_fe`).

    The shell's length is :attr:`Carbody.length`.
    """

    width: float = _pos("m")
    height: float = _pos("m")
    floor_height_above_rail: float = _pos("m")
    thickness_floor: float = _pos("m")
    thickness_side: float = _pos("m")
    thickness_roof: float = _pos("m")
    thickness_end: float = _pos("m")
    youngs_modulus: float = _pos("Pa")
    poisson: float = field(metadata={"check": "poisson", "unit": "-"})
    density: float = _pos("kg/m^3")
    window_count_per_side: int = _nonneg("-")
    window_width: float = _pos("m")
    window_height: float = _pos("m")
    # opening layout and panel bending stiffness (railride.carbody_fe)
    window_sill_height: float = _pos("m")
    door_count_per_side: int = _nonneg("-")
    door_width: float = _pos("m")
    door_height: float = _pos("m")
    door_centre_from_end: float = _pos("m")
    bending_thickness_floor: float = _pos("m")
    bending_thickness_side: float = _pos("m")
    bending_thickness_roof: float = _pos("m")
    bending_thickness_end: float = _pos("m")


REGION_NAMES = ("floor", "side", "roof", "end")
MESH_UNITS = ("m", "mm")


@dataclass(frozen=True)
class MeshSection:
    """Shell section of the cells of one set/group of a user's FE deck."""

    set: str = field(metadata={"check": "name"})
    thickness: float = _pos("m")
    bending_thickness: float = _pos("m")
    youngs_modulus: float = _pos("Pa")
    poisson: float = field(metadata={"check": "poisson", "unit": "-"})
    density: float = _pos("kg/m^3")


@dataclass(frozen=True)
class CarbodyMesh:
    """The user's own FE car body, replacing the parametric shell's geometry.

    ``file`` (relative paths are relative to the vehicle file): an FE deck meshio reads
    (Abaqus .inp, Nastran .bdf, Gmsh .msh, VTK/VTU), with one section per cell set/group,
    or a surface mesh trimesh reads (STL, OBJ, PLY, ...) with one section named ``"*"``.
    Coordinates in ``units``, vehicle axes (x forward from the body centre, y left, z up
    from top of rail) after adding ``offset`` [m]. Every suspension and sensor attachment
    needs a mesh node within ``attach_tolerance`` [m] of its position. The shell table's
    ``width``, ``height`` and ``floor_height_above_rail`` still give the floor and roof
    heights the equipment and the suspension attach to; its thickness, material and opening
    keys are not used with a mesh.
    """

    file: str = field(metadata={"check": "name"})
    units: str = field(metadata={"choices": MESH_UNITS})
    offset_x: float = field(metadata={"unit": "m"})
    offset_y: float = field(metadata={"unit": "m"})
    offset_z: float = field(metadata={"unit": "m"})
    attach_tolerance: float = _pos("m")
    sections: tuple[MeshSection, ...]
ATTACHMENTS = ("floor", "roof")


@dataclass(frozen=True)
class DistributedMass:
    """Non-structural mass spread over a shell region (interior, lining, glazing, cables).

    The mass goes to the region's nodes in proportion to their tributary area between
    ``x_min`` and ``x_max`` (the whole length if they span it). Its height is the region's:
    interior items whose own centre of gravity lies well above the floor belong in
    :class:`EquipmentItem` instead.
    """

    name: str = field(metadata={"check": "name"})
    mass: float = _pos("kg")
    region: str = field(metadata={"choices": REGION_NAMES})
    x_min: float = field(metadata={"unit": "m"})
    x_max: float = field(metadata={"unit": "m"})


@dataclass(frozen=True)
class EquipmentItem:
    """A piece of equipment of the car body: a box of mass at its real place.

    ``attachment`` is the shell surface it hangs from (underfloor boxes hang from the
    floor, air-conditioning units sit on the roof); it is attached to the surface nodes
    under its footprint (``length`` x ``width`` around ``x, y``). ``mount_frequency = 0``
    attaches it rigidly (its motion follows the footprint as a rigid body); a positive value
    mounts it resiliently with a vertical mount frequency [Hz] (isotropic mounts at the
    footprint corners) and a mount damping ratio, which adds its own modes to the FE body.
    """

    name: str = field(metadata={"check": "name"})
    mass: float = _pos("kg")
    x: float = field(metadata={"unit": "m"})
    y: float = field(metadata={"unit": "m"})
    z: float = _pos("m")
    length: float = _pos("m")
    width: float = _pos("m")
    height: float = _pos("m")
    attachment: str = field(metadata={"choices": ATTACHMENTS})
    mount_frequency: float = _nonneg("Hz")
    mount_damping: float = field(metadata={**_FRAC, "unit": "-"})


@dataclass(frozen=True)
class Payload:
    """Passenger payload spread over the floor; ``included`` selects laden (true) or tare."""

    mass: float = _nonneg("kg")
    included: bool = field(metadata={"unit": "-"})


@dataclass(frozen=True)
class Bolster:
    """The 3-D model's rigid interface of each bogie's secondary elements with the FE body.

    A small rigid body (the body bolster / cross beam of a real underframe) held by three
    stiff springs at floor node patches (radius ``patch_radius``) over the two air springs
    and over the traction pin; the air springs, dampers, anti-roll bar and traction link act
    on it. Used only by the 3-D model with the flexible car body.
    """

    mass: float = _pos("kg")
    stiffness: float = _pos("N/m")
    damping_ratio: float = field(metadata={**_FRAC, "unit": "-"})
    patch_radius: float = _pos("m")


@dataclass(frozen=True)
class Carbody:
    """Car body: length, bending data of the beam model, shell and mass build-up.

    Mass, centre of gravity and inertias follow from the build-up (shell + ``distributed`` +
    ``equipment`` + ``payload``, see :mod:`railride.carbody_fe.buildup`). ``mass`` and
    ``inertia_*`` are optional checks: where given, a build-up that misses them by more
    than 2 % is an error. ``first_bending_frequency`` feeds only the Euler-beam model.
    """

    length: float = _pos("m")
    first_bending_frequency: float = _pos("Hz")
    first_bending_damping: float = field(metadata={**_FRAC, "unit": "-"})
    shell: CarbodyShell
    distributed: tuple[DistributedMass, ...]
    equipment: tuple[EquipmentItem, ...]
    payload: Payload
    bolster: Bolster
    mass: float | None = field(default=None, metadata={**_POS, "unit": "kg"})
    mesh: CarbodyMesh | None = None
    inertia_xx: float | None = field(default=None, metadata={**_POS, "unit": "kg m^2"})
    inertia_yy: float | None = field(default=None, metadata={**_POS, "unit": "kg m^2"})
    inertia_zz: float | None = field(default=None, metadata={**_POS, "unit": "kg m^2"})


BUILD_UP_TOLERANCE = 0.02
"""Largest relative miss of a stated car-body mass or inertia by the build-up [-]."""


def check_build_up(vehicle: Vehicle, where: str) -> None:
    """Stated car-body mass/inertias against the build-up (within 2 %)."""
    from .carbody_fe.buildup import carbody_mass_properties

    props = carbody_mass_properties(vehicle)
    cb = vehicle.carbody
    built = {"mass": props.mass, "inertia_xx": props.inertia[0, 0],
             "inertia_yy": props.inertia[1, 1], "inertia_zz": props.inertia[2, 2]}
    for key, value in built.items():
        stated = getattr(cb, key)
        if stated is not None and abs(value / stated - 1.0) > BUILD_UP_TOLERANCE:
            raise InputError(
                f"{where}: carbody.{key} = {stated:.6g} but the car-body build-up (shell, "
                f"distributed masses, equipment, payload) gives {value:.6g} "
                f"({100 * (value / stated - 1):+.1f} %, more than "
                f"{100 * BUILD_UP_TOLERANCE:g} %): fix the build-up or remove the key")


def resolve_mesh(cb: Carbody, where: str) -> Carbody:
    """The mesh file relative to the vehicle file; a missing file is an error."""
    if cb.mesh is None:
        return cb
    path = Path(cb.mesh.file)
    if not path.is_absolute() and Path(where).exists():
        path = Path(where).parent / path
    if not path.is_file():
        raise InputError(f"{where}: carbody.mesh.file = {cb.mesh.file!r}: file not found "
                         f"(looked for {path})")
    return dataclasses.replace(cb, mesh=dataclasses.replace(cb.mesh, file=str(path)))
