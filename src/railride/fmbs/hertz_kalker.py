"""Hertz's elliptic wheel-rail contact and Kalker's linear creep coefficients.

The contact model that uses them (normal stiffness at the static load, creep forces) is
:class:`railride.fmbs.contact.WheelRailContact`; its module docstring gives the formulas
and their limits. Sources: Johnson, "Contact mechanics", 1985, Sec. 4.2 (Hertz); Kalker,
"Three-dimensional elastic bodies in rolling contact", Kluwer 1990, Table E.3 (creep).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from ..errors import InputError

# Material and profile data of the contact (not in the vehicle file; proposed there as a
# [contact] table, see the fmbs report).
STEEL_YOUNGS_MODULUS = 210.0e9
"""Young's modulus of wheel and rail steel [Pa]."""
STEEL_POISSON = 0.28
"""Poisson's ratio of wheel and rail steel [-]."""
RAIL_CROWN_RADIUS = 0.30
"""UIC60 rail-head crown radius [m] (EN 13674-1: 300 mm crown, 80 mm and 13 mm gauge corner)."""
WHEEL_TRANSVERSE_RADIUS = math.inf
"""Transverse radius of the wheel tread at the contact [m] (equivalent cone: flat)."""
# Kalker's coefficients of the linear theory for elliptic contact (Kalker, "Three-dimensional
# elastic bodies in rolling contact", Kluwer 1990, Table E.3). Rows: g = 0.1 ... 1.0; for
# each row C11, C22, C23 at Poisson's ratio 0, 0.25, 0.5. Table "A" is for a/b = g <= 1,
# table "B" for b/a = g <= 1 (a along the rolling direction).
_KALKER_NU = (0.0, 0.25, 0.5)
_KALKER_A = np.array([
    # C11 (nu 0, .25, .5)   C22                  C23
    [2.51, 3.31, 4.85, 2.51, 2.52, 2.53, 0.334, 0.473, 0.731],
    [2.59, 3.37, 4.81, 2.59, 2.63, 2.66, 0.483, 0.603, 0.809],
    [2.68, 3.44, 4.80, 2.68, 2.75, 2.81, 0.607, 0.715, 0.889],
    [2.78, 3.53, 4.82, 2.78, 2.88, 2.98, 0.720, 0.823, 0.977],
    [2.88, 3.62, 4.83, 2.88, 3.01, 3.14, 0.827, 0.929, 1.07],
    [2.98, 3.72, 4.91, 2.98, 3.14, 3.31, 0.930, 1.03, 1.18],
    [3.09, 3.81, 4.97, 3.09, 3.28, 3.48, 1.03, 1.14, 1.29],
    [3.19, 3.91, 5.05, 3.19, 3.41, 3.65, 1.13, 1.25, 1.40],
    [3.29, 4.01, 5.12, 3.29, 3.54, 3.82, 1.23, 1.36, 1.51],
    [3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63],
])
_KALKER_B = np.array([
    [10.7, 11.7, 12.9, 10.7, 12.8, 16.0, 12.2, 14.6, 18.0],
    [6.96, 7.78, 8.82, 6.96, 8.14, 9.79, 5.72, 6.63, 7.89],
    [5.57, 6.34, 7.34, 5.57, 6.40, 7.51, 3.79, 4.32, 5.01],
    [4.84, 5.57, 6.57, 4.84, 5.48, 6.31, 2.88, 3.24, 3.70],
    [4.37, 5.10, 6.11, 4.37, 4.90, 5.56, 2.35, 2.62, 2.96],
    [4.06, 4.78, 5.80, 4.06, 4.50, 5.04, 2.01, 2.23, 2.50],
    [3.82, 4.54, 5.58, 3.82, 4.21, 4.67, 1.76, 1.95, 2.18],
    [3.65, 4.36, 5.42, 3.65, 3.99, 4.39, 1.58, 1.75, 1.94],
    [3.51, 4.22, 5.30, 3.51, 3.81, 4.16, 1.44, 1.59, 1.77],
    [3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63],
])
_KALKER_G = np.linspace(0.1, 1.0, 10)


def kalker_coefficients(a_over_b: float, poisson: float = STEEL_POISSON) -> tuple[float, float, float]:
    """Kalker's C11, C22, C23 [-] for an elliptic contact with semi-axis ratio ``a / b``.

    Linear in g = min(a/b, b/a) between the table rows, quadratic (Lagrange through the
    three tabulated values) in Poisson's ratio. Valid for 0.1 <= a/b <= 10.
    """
    if not (0.1 - 1e-12 <= a_over_b <= 10.0 + 1e-12):
        raise InputError(f"contact ellipse a/b = {a_over_b:.4g}: outside Kalker's table "
                         "(0.1 ... 10)")
    if not 0.0 <= poisson <= 0.5:
        raise InputError(f"Poisson's ratio {poisson}: expected 0 ... 0.5")
    table, g = (_KALKER_A, a_over_b) if a_over_b <= 1.0 else (_KALKER_B, 1.0 / a_over_b)
    row = np.array([np.interp(g, _KALKER_G, table[:, j]) for j in range(9)])
    n0, n1, n2 = _KALKER_NU
    w = np.array([(poisson - n1) * (poisson - n2) / ((n0 - n1) * (n0 - n2)),
                  (poisson - n0) * (poisson - n2) / ((n1 - n0) * (n1 - n2)),
                  (poisson - n0) * (poisson - n1) / ((n2 - n0) * (n2 - n1))])
    c = row.reshape(3, 3) @ w
    return float(c[0]), float(c[1]), float(c[2])


@dataclass(frozen=True)
class HertzContact:
    """Hertz solution of one wheel-rail contact.

    Attributes
    ----------
    a, b : semi-axes along the rolling direction and laterally [m]
    approach : normal approach delta [m]
    stiffness : tangent normal stiffness dN/d delta = 1.5 N / delta [N/m]
    """

    a: float
    b: float
    approach: float
    stiffness: float


def hertz_contact(normal_load: float, wheel_radius: float,
                  rail_crown_radius: float = RAIL_CROWN_RADIUS,
                  wheel_transverse_radius: float = WHEEL_TRANSVERSE_RADIUS,
                  youngs_modulus: float = STEEL_YOUNGS_MODULUS,
                  poisson: float = STEEL_POISSON) -> HertzContact:
    """Hertz's elliptic contact of a wheel on a rail (both steel, convex radii positive).

    Relative curvatures ``A = 1/(2 r_wheel)`` (rolling direction; the rail is straight)
    and ``B = 1/(2 R_rail) + 1/(2 R_wheel,y)``. With ``e^2 = 1 - (minor/major)^2``
    (Johnson, Contact Mechanics, 1985, Sec. 4.2)::

        B/A = ((major/minor)^2 E(e) - K(e)) / (K(e) - E(e))    (major axis along A)
        major^3 = 3 N (K - E) / (2 pi E* e^2 A_small),  delta = p0 minor K(e) / E*

    with ``p0 = 3 N / (2 pi a b)`` and ``1/E* = 2 (1 - nu^2) / E``.
    """
    for name, value in (("normal_load", normal_load), ("wheel_radius", wheel_radius),
                        ("rail_crown_radius", rail_crown_radius)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"hertz_contact: {name} = {value!r}; expected a positive number")
    e_star = youngs_modulus / (2.0 * (1.0 - poisson ** 2))
    curv_x = 0.5 / wheel_radius
    curv_y = 0.5 / rail_crown_radius + (0.0 if math.isinf(wheel_transverse_radius)
                                        else 0.5 / wheel_transverse_radius)
    small, large = min(curv_x, curv_y), max(curv_x, curv_y)
    ratio = large / small
    if abs(ratio - 1.0) < 1e-9:
        m = 0.0
    else:
        def mismatch(m: float) -> float:
            k, e = ellipk(m), ellipe(m)
            return ((e / (1.0 - m)) - k) / (k - e) - ratio
        m = brentq(mismatch, 1e-12, 1.0 - 1e-12, xtol=1e-15)
    k_m, e_m = ellipk(m), ellipe(m)
    if m == 0.0:
        major = (3.0 * normal_load / (4.0 * e_star * 2.0 * small)) ** (1.0 / 3.0)
    else:
        major = (3.0 * normal_load * (k_m - e_m) / (2.0 * math.pi * e_star * m * small)) ** (1 / 3)
    minor = major * math.sqrt(1.0 - m)
    p0 = 3.0 * normal_load / (2.0 * math.pi * major * minor)
    approach = p0 * minor * k_m / e_star
    a, b = (major, minor) if curv_x <= curv_y else (minor, major)
    return HertzContact(a=a, b=b, approach=approach, stiffness=1.5 * normal_load / approach)
