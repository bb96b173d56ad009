"""Vehicle description: frozen dataclasses and :func:`load_vehicle` with validation.

The vehicle file is TOML in SI units (see ``railride/data/vehicle.toml``, the seed study's
trailer car, which documents the source of every value). Every key is required, unknown
keys are errors, numbers must be finite and, where physical, positive; the geometry is
checked for consistency. Errors are :class:`railride.errors.InputError` with a one-line
message naming the file and the dotted key.

Conventions: x forward (front bogie at +``bogie.semi_base``), y to the left, z up.

The car body's tables (shell, user mesh, mass build-up, bolster) are in
:mod:`railride.vehicle_carbody`; they are re-exported here.
"""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from ._schema import _FRAC, _check_keys, _nonneg, _parse_table, _pos
from .errors import InputError
from .schemes import STAGES, scheme as scheme_of
from .vehicle_carbody import (ATTACHMENTS, BUILD_UP_TOLERANCE, MESH_UNITS,  # noqa: F401
                              REGION_NAMES, Bolster, Carbody, CarbodyMesh, CarbodyShell,
                              DistributedMass, EquipmentItem, MeshSection, Payload,
                              check_build_up, resolve_mesh)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

DEFAULT_VEHICLE_RESOURCE = "vehicle.toml"


@dataclass(frozen=True)
class Bogie:
    """Bogie frame."""

    mass: float = _pos("kg")
    inertia_xx: float = _pos("kg m^2")
    inertia_yy: float = _pos("kg m^2")
    inertia_zz: float = _pos("kg m^2")
    semi_base: float = _pos("m")
    cog_height: float = _pos("m")
    side_beam_semi_spacing: float = _pos("m")


@dataclass(frozen=True)
class Wheelset:
    """Wheelset and wheel-rail geometry."""

    mass: float = _pos("kg")
    inertia_xx: float = _pos("kg m^2")
    inertia_yy: float = _pos("kg m^2")
    inertia_zz: float = _pos("kg m^2")
    semi_wheelbase: float = _pos("m")
    wheel_radius: float = _pos("m")
    contact_semi_distance: float = _pos("m")
    equivalent_conicity: float = _nonneg("-")
    rail_crown_radius: float = _pos("m")
    contact_damping: float = _nonneg("N s/m")
    flange_clearance: float = _pos("m")
    # linearised contact geometry beyond the cone and the flange (railride.fmbs.contact)
    contact_angle_parameter: float = _nonneg("-")
    roll_angle_parameter: float = _nonneg("-")
    flange_stiffness: float = _pos("N/m")
    flange_angle: float = _pos("rad")
    flange_friction: float = _nonneg("-")


@dataclass(frozen=True)
class Axlebox:
    """Axle-box (two per wheelset, rotating about the axle)."""

    mass: float = _pos("kg")
    inertia_yy: float = _pos("kg m^2")
    inertia_transverse: float = _pos("kg m^2")
    bearing_stiffness: float = _pos("N/m")
    bearing_tilt_stiffness: float = _pos("N m/rad")
    bearing_damping_ratio: float = field(metadata={**_FRAC, "unit": "-"})


@dataclass(frozen=True)
class Primary:
    """Primary suspension, per axle-box element."""

    spring_stiffness_x: float = _pos("N/m")
    spring_stiffness_y: float = _pos("N/m")
    spring_stiffness_z: float = _pos("N/m")
    damper_coefficient: float = _nonneg("N s/m")
    damper_semi_spacing: float = _pos("m")
    traction_rod_stiffness: float = _pos("N/m")
    traction_rod_semi_spacing: float = _pos("m")
    spring_height_above_axle: float = _nonneg("m")
    damper_length: float = _pos("m")
    traction_rod_length: float = _pos("m")


@dataclass(frozen=True)
class Secondary:
    """Secondary suspension, per element (two air springs and two vertical dampers per bogie)."""

    air_spring_stiffness_x: float = _pos("N/m")
    air_spring_stiffness_y: float = _pos("N/m")
    air_spring_stiffness_z: float = _pos("N/m")
    air_spring_damping_z: float = _nonneg("N s/m")
    air_spring_semi_spacing: float = _pos("m")
    air_spring_height: float = _pos("m")
    vertical_damper_coefficient: float = _nonneg("N s/m")
    vertical_damper_semi_spacing: float = _pos("m")
    lateral_damper_coefficient: float = _nonneg("N s/m")
    anti_roll_bar_stiffness: float = _nonneg("N m/rad")
    traction_link_bushing_stiffness: float = _pos("N/m")
    damper_lower_height: float = _pos("m")
    lateral_damper_half_length: float = _pos("m")
    anti_roll_bar_height: float = _pos("m")
    traction_link_height: float = _pos("m")
    traction_link_length: float = _pos("m")


@dataclass(frozen=True)
class Mechatronic:
    """Actuator / semi-active damper data and residual passive damping."""

    actuator_response_time: float = _pos("s")
    semi_active_damping_min: float = _nonneg("N s/m")
    semi_active_damping_max: float = _pos("N s/m")
    residual_damping_secondary: float = _nonneg("N s/m per bogie")
    residual_damping_primary: float = _nonneg("N s/m per wheelset")


@dataclass(frozen=True)
class Vehicle:
    """A complete vehicle description (one car body, two bogies, four wheelsets)."""

    schema: int
    name: str
    carbody: Carbody
    bogie: Bogie
    wheelset: Wheelset
    axlebox: Axlebox
    primary: Primary
    secondary: Secondary
    mechatronic: Mechatronic
    source: str = field(default="", compare=False)

    @property
    def carbody_mass(self) -> float:
        """Car-body mass from its build-up [kg] (:mod:`railride.carbody_fe.buildup`)."""
        from .carbody_fe.buildup import carbody_mass_properties

        return carbody_mass_properties(self).mass

    def vertical_damping(self, scheme: str = "passive") -> "StageDamping":
        """Vertical damping coefficients of each element for ``scheme`` (see StageDamping)."""
        return StageDamping.of(self, scheme)

    @property
    def total_mass(self) -> float:
        """Mass of the whole vehicle [kg]."""
        return (
            self.carbody_mass
            + 2 * self.bogie.mass
            + 4 * self.wheelset.mass
            + 8 * self.axlebox.mass
        )

    @property
    def axle_x(self) -> tuple[float, float, float, float]:
        """Longitudinal axle positions [m], front axle first (x forward, body centre 0)."""
        lt, lw = self.bogie.semi_base, self.wheelset.semi_wheelbase
        return (lt + lw, lt - lw, -lt + lw, -lt - lw)

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict of all values, JSON-normalised (arrays as lists), for result
        metadata and case keys: a dict equals its own JSON round trip."""
        import json

        d = dataclasses.asdict(self)
        d.pop("source", None)
        return json.loads(json.dumps(d))


@dataclass(frozen=True)
class StageDamping:
    """Vertical damping of each suspension element [N s/m], one definition for both models.

    Passive: the file's dampers and the air springs' own damping. Where a mechatronic
    stage replaces the dampers, the stage keeps only the residual damping of the
    ``[mechatronic]`` table (seed Section 4: 10 kN s/m per bogie, "the minor damping effects
    due to the passive air spring", and 1 kN s/m per wheelset), split equally over the
    elements: in the secondary stage all of it on the air springs, the vertical dampers
    removed; in the primary stage all of it on the (removed) dampers' places. (Table A's
    air-spring damping, 10 kN s/m, is read per air spring, i.e. 20 kN s/m per bogie in the
    passive car; the seed's residual is applied as the seed states it.) The 9-DOF model sums these
    per bogie / wheelset, the 3-D model applies them per element.
    """

    secondary_damper: float
    air_spring: float
    primary_damper: float

    @classmethod
    def of(cls, vehicle: "Vehicle", scheme: str = "passive") -> "StageDamping":
        """Coefficients for ``scheme`` (``passive``, a mechatronic scheme or a stage name)."""
        sec, pri, mech = vehicle.secondary, vehicle.primary, vehicle.mechatronic
        out = cls(sec.vertical_damper_coefficient, sec.air_spring_damping_z,
                  pri.damper_coefficient)
        # a scheme name or a stage name (the 3-D actuators name their stage)
        stage = scheme if scheme in STAGES else scheme_of(scheme).stage
        if stage == "secondary":
            out = dataclasses.replace(out, secondary_damper=0.0,
                                      air_spring=0.5 * mech.residual_damping_secondary)
        elif stage == "primary":
            out = dataclasses.replace(out, primary_damper=0.5 * mech.residual_damping_primary)
        return out

    @property
    def per_bogie(self) -> float:
        """Secondary vertical damping per bogie (two dampers, two air springs) [N s/m]."""
        return 2.0 * (self.secondary_damper + self.air_spring)

    @property
    def per_wheelset(self) -> float:
        """Primary vertical damping per wheelset (two axle-box dampers) [N s/m]."""
        return 2.0 * self.primary_damper


SUPPORTED_SCHEMA = 1
# TOML tables and the dataclass that parses each.
_TABLES: dict[str, type] = {
    "carbody": Carbody,
    "bogie": Bogie,
    "wheelset": Wheelset,
    "axlebox": Axlebox,
    "primary": Primary,
    "secondary": Secondary,
    "mechatronic": Mechatronic,
}


def default_vehicle_path() -> Path:
    """Path of the built-in default vehicle file."""
    return Path(str(resources.files("railride.data").joinpath(DEFAULT_VEHICLE_RESOURCE)))


def default_vehicle_text() -> str:
    """Text of the built-in default vehicle file (for ``railride vehicle show``)."""
    return resources.files("railride.data").joinpath(DEFAULT_VEHICLE_RESOURCE).read_text("utf-8")


def load_vehicle(path: str | Path | None = None) -> Vehicle:
    """Read and validate a vehicle TOML file.

    Parameters
    ----------
    path
        Vehicle file; ``None`` loads the built-in default (the seed study's car).

    Returns
    -------
    Vehicle
        Validated, frozen vehicle description.

    Raises
    ------
    InputError
        Missing or unreadable file, TOML syntax error, unknown/missing key, wrong type,
        non-finite or non-positive value, or inconsistent geometry.
    """
    p = default_vehicle_path() if path is None else Path(path)
    where = str(p)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise InputError(f"{where}: vehicle file not found") from None
    except OSError as exc:
        raise InputError(f"{where}: cannot read vehicle file ({exc.strerror})") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{where}: not valid TOML ({exc})") from None
    return vehicle_from_dict(data, where)


def vehicle_from_dict(data: dict[str, Any], where: str = "<dict>") -> Vehicle:
    """Build a validated :class:`Vehicle` from a nested dict (as read from TOML)."""
    _check_keys(data, {"schema", "name", *_TABLES}, where, "")
    schema = data["schema"]
    if not isinstance(schema, int) or isinstance(schema, bool) or schema != SUPPORTED_SCHEMA:
        raise InputError(f"{where}: key 'schema' = {schema!r}, expected {SUPPORTED_SCHEMA}")
    name = data["name"]
    if not isinstance(name, str) or not name.strip():
        raise InputError(f"{where}: key 'name' must be a non-empty string")
    parts = {key: _parse_table(cls, data[key], where, key) for key, cls in _TABLES.items()}
    parts["carbody"] = resolve_mesh(parts["carbody"], where)
    vehicle = Vehicle(schema=schema, name=name, source=where, **parts)
    _check_geometry(vehicle, where)
    check_build_up(vehicle, where)
    return vehicle


def _check_geometry(v: Vehicle, where: str) -> None:
    """Consistency checks between keys; each names the keys involved."""

    def need(ok: bool, message: str) -> None:
        if not ok:
            raise InputError(f"{where}: inconsistent geometry: {message}")

    cb, bg, ws = v.carbody, v.bogie, v.wheelset
    need(2 * ws.semi_wheelbase < 2 * bg.semi_base,
         f"wheelset.semi_wheelbase = {ws.semi_wheelbase} m must be smaller than "
         f"bogie.semi_base = {bg.semi_base} m (wheelbase longer than the bogie base)")
    need(bg.semi_base < cb.length / 2,
         f"bogie.semi_base = {bg.semi_base} m must be less than half of carbody.length "
         f"= {cb.length} m")
    half_width = cb.shell.width / 2
    for key, value in (
        ("secondary.air_spring_semi_spacing", v.secondary.air_spring_semi_spacing),
        ("secondary.vertical_damper_semi_spacing", v.secondary.vertical_damper_semi_spacing),
    ):
        need(value < half_width,
             f"{key} = {value} m must be less than half of carbody.shell.width = {cb.shell.width} m")
    need(v.mechatronic.semi_active_damping_min < v.mechatronic.semi_active_damping_max,
         "mechatronic.semi_active_damping_min must be smaller than semi_active_damping_max")
    need(ws.flange_angle < 1.5,
         f"wheelset.flange_angle = {ws.flange_angle} rad; expected below 1.5 rad (86 deg)")
    need(ws.equivalent_conicity * ws.wheel_radius < ws.contact_semi_distance,
         "wheelset.equivalent_conicity * wheel_radius must be smaller than "
         "contact_semi_distance")
    need(ws.roll_angle_parameter * ws.wheel_radius < ws.contact_semi_distance,
         "wheelset.roll_angle_parameter * wheel_radius must be smaller than "
         "contact_semi_distance")
    need(ws.wheel_radius < bg.cog_height + 0.5,
         f"wheelset.wheel_radius = {ws.wheel_radius} m is implausibly large for "
         f"bogie.cog_height = {bg.cog_height} m")
    half_length, zf = cb.length / 2, cb.shell.floor_height_above_rail
    for i, d in enumerate(cb.distributed):
        need(-half_length <= d.x_min < d.x_max <= half_length,
             f"carbody.distributed[{i}] ({d.name}): need -length/2 <= x_min < x_max <= "
             f"length/2, got x_min = {d.x_min} m, x_max = {d.x_max} m")
    for i, e in enumerate(cb.equipment):
        need(abs(e.x) + e.length / 2 <= half_length + 1e-9
             and abs(e.y) + e.width / 2 <= half_width + 1e-9,
             f"carbody.equipment[{i}] ({e.name}): its footprint must lie within the car body")
        if e.attachment == "floor":
            need(e.z < zf + cb.shell.height,
                 f"carbody.equipment[{i}] ({e.name}): z = {e.z} m must lie below the roof")
        else:
            need(e.z > zf, f"carbody.equipment[{i}] ({e.name}): z = {e.z} m must lie above "
                 "the floor for a roof attachment")
    n_win = cb.shell.window_count_per_side
    need(n_win * cb.shell.window_width < 0.8 * cb.length,
         "carbody.shell.window_count_per_side * window_width must be less than 80 % of "
         "carbody.length")
    need(cb.shell.window_height < 0.8 * cb.shell.height,
         "carbody.shell.window_height must be less than 80 % of carbody.shell.height")
