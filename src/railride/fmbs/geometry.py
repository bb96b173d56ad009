"""Where every body and suspension element of the 3-D vehicle sits.

All positions are in the track-following frame at static equilibrium: x forward from the
car-body centre, y to the left, z up from the top of the rail. Bogie 1 is the front bogie
(x = +Lt); wheelsets 1-4 from the front; side ``+1`` is the left side.

Every position comes from the vehicle file (element ends in ``[primary]``, ``[secondary]``);
nothing is a module constant.

Car-body ends of the elements are on the floor (``carbody.shell.floor_height_above_rail``),
where the FE shell has nodes, for the rigid and the flexible car body alike (so the two
differ only in flexibility): air springs (their bogie end at ``air_spring_height``),
vertical and lateral dampers. The traction-link pin hangs below the floor at
``secondary.traction_link_height`` (a rigid extension of the underframe).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..carbody_fe.buildup import carbody_mass_properties
from ..vehicle import Vehicle

SIDES = (1, -1)
"""Left (+1) and right (-1)."""
SIDE_NAMES = {1: "L", -1: "R"}


@dataclass(frozen=True)
class VehicleGeometry:
    """Derived positions of bodies and element ends [m] (see module docstring).

    Attributes
    ----------
    carbody_cog, bogie_cog, wheelset_centre, axlebox_centre : body reference points
    floor_height : car-body floor (sensor level)
    """

    carbody_cog: np.ndarray
    bogie_cog: tuple[np.ndarray, np.ndarray]
    wheelset_centre: tuple[np.ndarray, ...]
    floor_height: float
    wheel_radius: float
    contact_semi_distance: float
    side_beam_semi_spacing: float
    primary_damper_semi_spacing: float
    traction_rod_semi_spacing: float
    air_spring_semi_spacing: float
    air_spring_height: float
    secondary_damper_semi_spacing: float
    primary_spring_height_above_axle: float
    primary_damper_length: float
    traction_rod_length: float
    secondary_damper_lower_height: float
    lateral_damper_half_length: float
    anti_roll_bar_height: float
    traction_link_height: float
    traction_link_length: float

    @classmethod
    def from_vehicle(cls, vehicle: Vehicle) -> "VehicleGeometry":
        cb, bg, ws = vehicle.carbody, vehicle.bogie, vehicle.wheelset
        lt = bg.semi_base
        return cls(
            carbody_cog=np.array(carbody_mass_properties(vehicle).cog, dtype=float),
            bogie_cog=(np.array([lt, 0.0, bg.cog_height]), np.array([-lt, 0.0, bg.cog_height])),
            wheelset_centre=tuple(np.array([x, 0.0, ws.wheel_radius]) for x in vehicle.axle_x),
            floor_height=cb.shell.floor_height_above_rail,
            wheel_radius=ws.wheel_radius,
            contact_semi_distance=ws.contact_semi_distance,
            side_beam_semi_spacing=bg.side_beam_semi_spacing,
            primary_damper_semi_spacing=vehicle.primary.damper_semi_spacing,
            traction_rod_semi_spacing=vehicle.primary.traction_rod_semi_spacing,
            air_spring_semi_spacing=vehicle.secondary.air_spring_semi_spacing,
            air_spring_height=vehicle.secondary.air_spring_height,
            secondary_damper_semi_spacing=vehicle.secondary.vertical_damper_semi_spacing,
            primary_spring_height_above_axle=vehicle.primary.spring_height_above_axle,
            primary_damper_length=vehicle.primary.damper_length,
            traction_rod_length=vehicle.primary.traction_rod_length,
            secondary_damper_lower_height=vehicle.secondary.damper_lower_height,
            lateral_damper_half_length=vehicle.secondary.lateral_damper_half_length,
            anti_roll_bar_height=vehicle.secondary.anti_roll_bar_height,
            traction_link_height=vehicle.secondary.traction_link_height,
            traction_link_length=vehicle.secondary.traction_link_length,
        )

    @staticmethod
    def bogie_of_wheelset(i: int) -> int:
        """Index of the bogie (0 front, 1 rear) carrying wheelset ``i`` (0..3)."""
        return 0 if i < 2 else 1

    def axlebox_centre(self, i: int, side: int) -> np.ndarray:
        """Axle-box centre: on the axle, under the primary spring."""
        c = self.wheelset_centre[i]
        return np.array([c[0], side * self.side_beam_semi_spacing, c[2]])

    def contact_point(self, i: int, side: int) -> np.ndarray:
        """Nominal wheel-rail contact point of wheelset ``i`` on rail ``side``."""
        c = self.wheelset_centre[i]
        return np.array([c[0], side * self.contact_semi_distance, 0.0])

    def primary_spring_point(self, i: int, side: int) -> np.ndarray:
        p = self.axlebox_centre(i, side)
        return p + np.array([0.0, 0.0, self.primary_spring_height_above_axle])

    def primary_damper_ends(self, i: int, side: int) -> tuple[np.ndarray, np.ndarray]:
        """(lower end on the axle-box, upper end on the bogie)."""
        c = self.wheelset_centre[i]
        low = np.array([c[0], side * self.primary_damper_semi_spacing, c[2]])
        return low, low + np.array([0.0, 0.0, self.primary_damper_length])

    def traction_rod_ends(self, i: int, side: int) -> tuple[np.ndarray, np.ndarray]:
        """(end on the axle-box, end on the bogie side beam towards the bogie centre)."""
        c = self.wheelset_centre[i]
        xb = self.bogie_cog[self.bogie_of_wheelset(i)][0]
        box = np.array([c[0], side * self.traction_rod_semi_spacing, c[2]])
        return box, box + np.array([np.sign(xb - c[0]) * self.traction_rod_length, 0.0, 0.0])

    def air_spring_point(self, j: int, side: int) -> np.ndarray:
        """Bogie end (seat) of the air spring."""
        return np.array([self.bogie_cog[j][0], side * self.air_spring_semi_spacing,
                         self.air_spring_height])

    def air_spring_body_point(self, j: int, side: int) -> np.ndarray:
        """Car-body end of the air spring (on the floor above its seat)."""
        p = self.air_spring_point(j, side)
        return np.array([p[0], p[1], self.floor_height])

    def secondary_damper_ends(self, j: int, side: int) -> tuple[np.ndarray, np.ndarray]:
        """(lower end on the bogie, upper end on the car body at floor level)."""
        x = self.bogie_cog[j][0]
        y = side * self.secondary_damper_semi_spacing
        return (np.array([x, y, self.secondary_damper_lower_height]),
                np.array([x, y, self.floor_height]))

    def lateral_damper_ends(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """(end on the bogie, end on the car body): horizontal, along y."""
        x = self.bogie_cog[j][0]
        z, h = self.floor_height, self.lateral_damper_half_length
        return np.array([x, -h, z]), np.array([x, h, z])

    def anti_roll_bar_point(self, j: int) -> np.ndarray:
        return np.array([self.bogie_cog[j][0], 0.0, self.anti_roll_bar_height])

    def traction_link_ends(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """(pivot on the bogie centre, pin on the car body rearward of it)."""
        x = self.bogie_cog[j][0]
        z = self.traction_link_height
        return np.array([x, 0.0, z]), np.array([x - self.traction_link_length, 0.0, z])

    def floor_point(self, x: float) -> np.ndarray:
        """Point on the car-body centreline at floor level."""
        return np.array([x, 0.0, self.floor_height])

    def sensor_points(self) -> dict[str, np.ndarray]:
        """Car-body floor points over the front bogie, at the centre, over the rear bogie."""
        lt = self.bogie_cog[0][0]
        return {"front": self.floor_point(lt), "centre": self.floor_point(0.0),
                "rear": self.floor_point(-lt)}
