"""Wheel-rail contact: Hertz normal contact, linear Kalker creep, linearised profile geometry.

The model (one tread contact point per wheel; the flange in :mod:`railride.fmbs.flange`)
is linear about the nominal centred position of a wheelset on straight track. The full
derivation and the sources are in ``docs/contact.md``.

Geometry (linearised profile pair, Wickens, "Fundamentals of rail vehicle dynamics", 2003,
Ch. 2; Garg & Dukkipati, "Dynamics of railway vehicle systems", 1984, Ch. 5)
    Three parameters of the profile pair, for a lateral displacement ``y`` of the wheelset
    on its rails: the equivalent conicity ``lambda`` (``r_L - r_R = 2 lambda y``, EN 15302),
    the contact-angle parameter ``eps`` (``delta_L - delta_R = 2 eps y / e``, angles in the
    track frame) and the roll-angle parameter ``sigma`` (``phi = sigma y / e``). Wheel ``s``
    (``s = +1`` left, ``-1`` right) has, with ``y_c,s`` the lateral displacement of its
    lowest point (material contact point, ``y_w + r0 phi``) and ``y_r,s`` its rail's:

    * rolling radius ``r_s = r0 + s lambda (y_c,s - y_r,s)``;
    * contact height: the wheel's side rises by ``s sigma_z (y_c,s - y_r,s)`` with the
      slope ``sigma_z = sigma e / (e + sigma r0)``, which gives the roll ``sigma y / e`` of
      the kinematically rolling wheelset exactly (its lowest points move by ``r0 phi``);
      the normal is tilted by the same slope (``(0, -s sigma_z, 1)`` in the wheelset
      frame: the elastic normal force stays conservative);
    * contact angle change in the track frame ``kappa (y_c,s - y_r,s) + phi`` with the
      profile curvature term ``kappa = (eps - sigma) / (e + sigma r0)`` [1/m]; on the
      kinematic roll the two wheels differ by ``2 eps y / e``.

    A pure cone on knife-edge rails is the special case ``eps = sigma = lambda e / (e -
    lambda r0)`` (``sigma_z = lambda``, ``kappa = 0``), the model of earlier versions.

Normal contact (linearised Hertz; all contact terms sit in one ``RigidBodySpringDamper``
per wheel on the axle above the contact, the static load in a constant force)
    ``N_s = N0_s + k_n u_s + c_n du_s/dt`` with the compression
    ``u_s = z_rail_s - s sigma_z y_rail_s + s sigma_z y_c,s - z_c,s`` (``z_c,s`` the height
    of the wheel's lowest point) and ``k_n = 3/2 N0 / delta``, the tangent of Hertz's
    ``N ~ delta^(3/2)`` at the static load. The normal force acts along the tilted normal:
    lateral ``-s sigma_z (N - N0)`` and the tilt of the static load with the contact
    angle change, ``-N0 (kappa (y_c - y_r) + phi)`` (the constant ``-s sigma_z N0`` cancels
    across the axle and is left out). Summed over the axle on the kinematic roll this is
    the gravitational stiffness ``W eps / e`` (``W = 2 N0``, Wickens 2003, Ch. 2), see
    :meth:`WheelRailContact.gravitational_stiffness`. Loss of contact (N < 0) is detected
    by the simulation and the wheel is released (see :mod:`railride.fmbs.simulate`).
    Hertz's solution and Kalker's coefficients are in :mod:`railride.fmbs.hertz_kalker`.

Creep (Kalker's linear theory, coefficients at the static load)
    ``F_x = -f11 xi_x``, ``F_y = -f22 xi_y - f23 phi_sp``; the spin moment ``M_z`` is
    neglected (f33, f23 xi_y: tens of N m). In the track-following frame the nominal
    forward speed ``v`` and the nominal spin ``v / r0`` are not integrated, so the
    creepages are the relative velocities of the wheel's material contact point divided by
    ``v`` plus the terms of the nominal motion::

        xi_x   = dx_c/dt / v - s lambda (y_c - y_rail_s) / r0
        xi_y   = dy_c/dt / v - psi
        phi_sp = omega_z / v - (kappa (y_c - y_rail_s) + phi) / r0
                                  (the constant -s sigma_z / r0 cancels across the axle)

    i.e. the nominal spin ``v / r0`` projected on the tilted normal. The spin creep force
    ``f23 (kappa y + phi) / r0`` opposes the gravitational stiffness (Wickens 2003, Ch. 2):
    the net lateral stiffness per wheelset on the kinematic roll is
    ``2 (N0 - f23 / r0) eps / e``.
    ``f11 = G a b C11``, ``f22 = G a b C22``, ``f23 = G (a b)^1.5 C23`` with Hertz's semi-axes
    ``a`` (rolling direction) and ``b`` and Kalker's coefficients (Kalker 1990, Table E.3).
    Linear creep holds for creepages well below mu N / f (about 1e-3 here): no saturation.

Limits: one tread contact point (the Hertz ellipse is that of a transversally flat tread
on the rail crown, independent of the geometry parameters above), rigid knife-edge rails
(no track flexibility: the unsprung masses follow 1 m wavelengths exactly, which raises
the dynamic wheel loads; no P2 resonance damping by the track), linear creep without
saturation, coefficients fixed at the static wheel load, constant geometry parameters
(no jump to flange contact in the rolling radii; the flange is a separate lateral spring).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .hertz_kalker import (RAIL_CROWN_RADIUS, STEEL_POISSON, STEEL_YOUNGS_MODULUS,
                           HertzContact, hertz_contact, kalker_coefficients)

CONTACT_DAMPING = 1.0e5
"""Normal contact damping per wheel [N s/m] (rail-pad-like; damps the wheelset-on-Hertz
mode near 180 Hz to a few percent; below 30 Hz it changes nothing measurable)."""


@dataclass(frozen=True)
class WheelRailContact:
    """Linear contact parameters of one wheel at its static load.

    Attributes
    ----------
    static_load : N0 [N]
    normal_stiffness : k_n [N/m]
    normal_damping : c_n [N s/m]
    f11, f22 : longitudinal, lateral creep coefficients [N]
    f23 : lateral/spin creep coefficient [N m]
    conicity : equivalent conicity lambda [-]
    wheel_radius : r0 [m]
    contact_semi_distance : e [m]
    hertz : the Hertz solution it comes from
    contact_angle_parameter : eps [-] (``None``: the pure cone's, see the module docstring)
    roll_angle_parameter : sigma [-] (``None``: the pure cone's)
    """

    static_load: float
    normal_stiffness: float
    normal_damping: float
    f11: float
    f22: float
    f23: float
    conicity: float
    wheel_radius: float
    contact_semi_distance: float
    hertz: HertzContact
    contact_angle_parameter: float | None = None
    roll_angle_parameter: float | None = None

    def __post_init__(self) -> None:
        cone = cone_roll_parameter(self.conicity, self.wheel_radius, self.contact_semi_distance)
        if self.roll_angle_parameter is None:
            object.__setattr__(self, "roll_angle_parameter", cone)
        if self.contact_angle_parameter is None:
            object.__setattr__(self, "contact_angle_parameter", cone)
        if not self.roll_angle_parameter * self.wheel_radius < self.contact_semi_distance:
            raise InputError(f"roll-angle parameter {self.roll_angle_parameter!r}: expected "
                             "sigma r0 < e")

    @classmethod
    def at_load(cls, static_load: float, wheel_radius: float, contact_semi_distance: float,
                conicity: float, normal_damping: float = CONTACT_DAMPING,
                poisson: float = STEEL_POISSON,
                youngs_modulus: float = STEEL_YOUNGS_MODULUS,
                rail_crown_radius: float = RAIL_CROWN_RADIUS,
                contact_angle_parameter: float | None = None,
                roll_angle_parameter: float | None = None) -> "WheelRailContact":
        """Contact parameters from the geometry and the static wheel load [N] (the vehicle
        file gives ``normal_damping``, ``rail_crown_radius`` and the geometry parameters,
        ``[wheelset]``; without ``contact_angle_parameter`` / ``roll_angle_parameter`` the
        pure cone's)."""
        hz = hertz_contact(static_load, wheel_radius, rail_crown_radius=rail_crown_radius,
                           poisson=poisson, youngs_modulus=youngs_modulus)
        c11, c22, c23 = kalker_coefficients(hz.a / hz.b, poisson)
        shear = youngs_modulus / (2.0 * (1.0 + poisson))
        ab = hz.a * hz.b
        return cls(static_load=static_load, normal_stiffness=hz.stiffness,
                   normal_damping=normal_damping, f11=shear * ab * c11, f22=shear * ab * c22,
                   f23=shear * ab ** 1.5 * c23, conicity=conicity, wheel_radius=wheel_radius,
                   contact_semi_distance=contact_semi_distance, hertz=hz,
                   contact_angle_parameter=contact_angle_parameter,
                   roll_angle_parameter=roll_angle_parameter)

    @property
    def normal_slope(self) -> float:
        """``sigma_z = sigma e / (e + sigma r0)`` [-]: height change of a wheel's contact
        per lateral displacement of its lowest point, and the tilt of its normal."""
        e, sig = self.contact_semi_distance, self.roll_angle_parameter
        return sig * e / (e + sig * self.wheel_radius)

    @property
    def contact_angle_gradient(self) -> float:
        """``kappa = (eps - sigma) / (e + sigma r0)`` [1/m]: change of a wheel's contact angle
        (relative to the wheelset) per lateral displacement of its lowest point on its rail
        (on the kinematic roll the lowest point moves by ``y (1 + sigma r0 / e)``, so the
        two wheels' angles differ by ``2 eps y / e``)."""
        e, sig = self.contact_semi_distance, self.roll_angle_parameter
        return (self.contact_angle_parameter - sig) / (e + sig * self.wheel_radius)

    def gravitational_stiffness(self) -> float:
        """Lateral gravitational stiffness of the wheelset, ``W eps / e`` [N/m] with the axle
        load ``W = 2 N0`` (Wickens 2003, Ch. 2): the lateral resultant of the two tilted
        static normal forces, ``-N0 (delta_L - delta_R)``, per lateral displacement."""
        return 2.0 * self.static_load * self.contact_angle_parameter / self.contact_semi_distance

    def net_lateral_stiffness(self) -> float:
        """Gravitational stiffness less the spin-creep force of the same contact-angle change,
        ``2 (N0 - f23 / r0) eps / e`` [N/m] (wheelset on its kinematic roll)."""
        return 2.0 * (self.static_load - self.f23 / self.wheel_radius) \
            * self.contact_angle_parameter / self.contact_semi_distance

    def normal_vectors(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        """(force direction n, compression gradient g) of the normal contact of wheel ``side``.

        In the material-contact-point coordinates ``q = [dx, dy, dz, theta_x, theta_y,
        theta_z]`` the compression is ``u = -g . (q - offset)`` with
        ``g = (0, -s sigma_z, 1, 0, 0, 0)``, and the normal force ``N - N0 = k_n u + c_n
        du/dt`` acts on the wheel along ``n = g`` (vertical plus the lateral tilt).
        """
        s, slope = float(side), self.normal_slope
        n = np.array([0.0, -s * slope, 1.0, 0.0, 0.0, 0.0])
        return n, n.copy()

    def contact_point_stiffness(self, side: int) -> np.ndarray:
        """6x6 stiffness in the coordinates of the wheel's *material contact point*.

        Order ``[dx, dy, dz, theta_x, theta_y, theta_z]`` of the material point of the wheel
        at the nominal contact (track frame) and the wheelset rotation (roll, spin, yaw);
        the force on the wheel is ``-(K (q - offset) + D dq/dt)`` with the offset
        ``(0, y_rail, z_rail, 0, 0, 0)``. Holds the normal stiffness with the cone's
        lateral/vertical coupling, the tilt of the static normal force with the wheelset
        roll and with the profile's contact-angle change (gravitational stiffness, less the
        spin creep of the same tilt), the creep terms of the nominal motion and the spin
        term of the wheelset roll. See :meth:`stiffness_matrix` for the connector's
        (axle-point) version.
        """
        s = float(side)
        lam, r0 = self.conicity, self.wheel_radius
        n, g = self.normal_vectors(side)
        k = self.normal_stiffness * np.outer(n, g)
        # longitudinal creep of the rolling-radius difference: F_x = f11 s lam (y_c - y_r) / r0
        k[0, 1] += -self.f11 * s * lam / r0
        # lateral: tilt of N0 with the contact angle change (roll and profile curvature) and
        # the spin creep of the same tilt; creep of the yaw angle
        tilt = self.static_load - self.f23 / r0
        k[1, 1] += tilt * self.contact_angle_gradient
        k[1, 3] += tilt
        k[1, 5] += -self.f22
        return k

    def contact_point_damping(self, side: int, speed_ms: float,
                              spin_inertia: float = 0.0) -> np.ndarray:
        """6x6 damping in the material-contact-point coordinates at speed ``speed_ms`` [m/s].

        Normal contact damping ``c_n`` (with the cone's tilt, as the stiffness); creep:
        ``f11 / v`` and ``f22 / v`` on the contact point's velocity and ``f23 / v`` of the
        yaw rate in the lateral force. ``spin_inertia`` [kg m^2] adds half the gyroscopic
        moment of the nominal spin ``v / r0`` of a wheelset with that polar inertia (each of
        the two wheels carries half): ``M = -I_yy Omega (omega x e_y)``.
        """
        v = float(speed_ms)
        if not v > 0:
            raise InputError(f"contact damping: speed {v!r} m/s; expected > 0")
        n, g = self.normal_vectors(side)
        d = self.normal_damping * np.outer(n, g)
        d[0, 0] += self.f11 / v
        d[1, 1] += self.f22 / v
        d[1, 5] += self.f23 / v
        h = 0.5 * spin_inertia * v / self.wheel_radius
        d[3, 5] += -h   # applied M_x = +I Omega omega_z
        d[5, 3] += h    # applied M_z = -I Omega omega_x
        return d

    def axle_transform(self) -> np.ndarray:
        """T with ``q_contact = T q_axle``: material contact point from the axle point above it.

        The connector sits on the axle (on the spin axis, in the wheel's plane): a point
        there does not move when the wheel turns, so the static wheel load does not act on
        a point that "rolls away" (which would give the spin a negative stiffness
        ``N0 r0``), while the material point's velocity, which the creepages need, follows
        from the rigid-body relation ``v_c = v_a + omega x r_c`` with ``r_c = (0, 0, -r0)``.
        """
        r0 = self.wheel_radius
        t = np.eye(6)
        t[0, 4] = -r0   # dx_c = dx_a - r0 theta_y
        t[1, 3] = r0    # dy_c = dy_a + r0 theta_x
        return t

    def stiffness_matrix(self, side: int) -> np.ndarray:
        """6x6 stiffness of the contact connector on the axle point: ``T' K_c T``.

        Force and moment on the wheelset at the axle point are
        ``-(K (q - offset) + D dq/dt)`` with the offset ``(0, y_rail, z_rail, 0, 0, 0)``
        (unchanged by the transformation since its rotational part is zero).
        """
        t = self.axle_transform()
        return t.T @ self.contact_point_stiffness(side) @ t

    def damping_matrix(self, side: int, speed_ms: float, spin_inertia: float = 0.0
                       ) -> np.ndarray:
        """6x6 damping of the contact connector on the axle point: ``T' D_c T``.

        The rail's velocity enters through the offset (a linear force does not care
        whether ``c_n dz_rail/dt`` comes with the damper or with the spring): the connector
        offset is ``(0, y_rail, z_rail + (c_n / k_n) (dz_rail/dt - s sigma_z dy_rail/dt), 0,
        0, 0)``, see :meth:`connector_offset`.
        """
        t = self.axle_transform()
        return t.T @ self.contact_point_damping(side, speed_ms, spin_inertia) @ t

    def connector_offset(self, side: int, z_rail, y_rail, dz_rail, dy_rail) -> np.ndarray:
        """Connector offsets ``(..., 6)`` for rail height/lateral position and their rates."""
        z_rail = np.asarray(z_rail, dtype=float)
        off = np.zeros(z_rail.shape + (6,))
        off[..., 1] = y_rail
        off[..., 2] = z_rail + self.normal_damping / self.normal_stiffness * (
            np.asarray(dz_rail) - side * self.normal_slope * np.asarray(dy_rail))
        return off


def cone_roll_parameter(conicity: float, wheel_radius: float,
                        contact_semi_distance: float) -> float:
    """Roll- and contact-angle parameter of a pure cone on knife-edge rails,
    ``lambda e / (e - lambda r0)`` [-] (its lowest points move by ``r0 phi``)."""
    e = contact_semi_distance
    if not conicity * wheel_radius < e:
        raise InputError(f"conicity {conicity!r}: expected lambda r0 < e")
    return conicity * e / (e - conicity * wheel_radius)


def nadal_limit(flange_angle: float, friction: float) -> float:
    """Nadal's limit of Y/Q for flange climbing, ``(tan g - mu) / (1 + mu tan g)`` [-]
    (Nadal 1908; EN 14363 uses it with the flange angle g and friction mu)."""
    t = math.tan(flange_angle)
    return (t - friction) / (1.0 + friction * t)


def klingel_wavelength(wheel_radius: float, contact_semi_distance: float,
                       conicity: float) -> float:
    """Kinematic (Klingel) wavelength ``2 pi sqrt(r0 e / lambda)`` [m]."""
    return 2.0 * math.pi * math.sqrt(wheel_radius * contact_semi_distance / conicity)
