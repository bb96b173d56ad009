"""Hertz contact and Kalker coefficients: analytic and tabulated references."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railride.errors import InputError
from railride.fmbs.contact import (STEEL_POISSON, STEEL_YOUNGS_MODULUS, WheelRailContact,
                                   hertz_contact, kalker_coefficients)


def test_hertz_equal_crossed_cylinders_is_a_sphere_on_a_plane():
    # Crossed cylinders of equal radius R behave as a sphere of radius R on a plane
    # (Johnson, Contact Mechanics, 1985, Sec. 4.2): a = (3 N R / 4 E*)^(1/3), delta = a^2 / R.
    n, r = 1000.0, 0.5
    hz = hertz_contact(n, wheel_radius=r, rail_crown_radius=r)
    e_star = STEEL_YOUNGS_MODULUS / (2 * (1 - STEEL_POISSON ** 2))
    a = (3 * n * r / (4 * e_star)) ** (1 / 3)
    assert hz.a == pytest.approx(a, rel=1e-9)
    assert hz.b == pytest.approx(a, rel=1e-9)
    assert hz.approach == pytest.approx(a * a / r, rel=1e-9)
    assert hz.stiffness == pytest.approx(1.5 * n / hz.approach, rel=1e-12)


def test_hertz_elliptic_limit_converges_to_circle():
    # slightly different radii: the ellipse solution must tend to the circular one
    # (continuity: relative changes of the order of the curvature difference, 1e-3)
    n = 5e4
    near = hertz_contact(n, 0.43, 0.43 * (1 + 1e-3))
    exact = hertz_contact(n, 0.43, 0.43)
    assert near.a == pytest.approx(exact.a, rel=1e-3)
    assert near.b == pytest.approx(exact.b, rel=1e-3)
    assert near.approach == pytest.approx(exact.approach, rel=1e-3)


def test_wheel_rail_values_in_the_expected_range():
    # Published values for an 860 mm wheel on UIC60 at 60-80 kN: Hertz tangent stiffness 1.2-1.3e9 N/m;
    # linear Kalker f11 ~ 12 MN, f22 ~ 10.8 MN, f23 ~ 27 kN m (other profile radii). The
    # conical tread (flat transversally) on the 300 mm crown gives slightly smaller values.
    for load, lo, hi in ((60e3, 1.15e9, 1.25e9), (80e3, 1.25e9, 1.35e9)):
        assert lo < hertz_contact(load, 0.43).stiffness < hi
    c = WheelRailContact.at_load(59.2e3, 0.43, 0.75, 0.15)
    assert 0.7 * 12e6 < c.f11 < 1.2 * 12e6
    assert 0.7 * 10.8e6 < c.f22 < 1.2 * 10.8e6
    assert 0.6 * 27e3 < c.f23 < 1.2 * 27e3
    assert c.hertz.a > c.hertz.b   # rail crown curvature > wheel rolling curvature


def test_kalker_table_nodes():
    # Kalker (1990) Table E.3, a/b = 1 and nu = 0.25: C11 4.12, C22 3.67, C23 1.47;
    # b/a = 0.5, nu = 0.5: 6.11, 5.56, 2.96; a/b = 0.1, nu = 0: 2.51, 2.51, 0.334.
    assert kalker_coefficients(1.0, 0.25) == pytest.approx((4.12, 3.67, 1.47), abs=1e-12)
    assert kalker_coefficients(2.0, 0.5) == pytest.approx((6.11, 5.56, 2.96), abs=1e-12)
    assert kalker_coefficients(0.1, 0.0) == pytest.approx((2.51, 2.51, 0.334), abs=1e-12)
    c = kalker_coefficients(1.27, 0.28)
    assert 4.12 < c[0] < 4.78 and 3.67 < c[1] < 4.50
    with pytest.raises(InputError):
        kalker_coefficients(12.0)


def test_contact_matrices_structure():
    c = WheelRailContact.at_load(59.2e3, 0.43, 0.75, 0.15)
    for side in (1, -1):
        k = c.stiffness_matrix(side)
        d = c.damping_matrix(side, 33.3, 110.0)
        # the spin (theta_y) has no stiffness: the axle point does not roll away
        assert np.all(k[:, 4] == 0.0)
        assert k[2, 2] == pytest.approx(c.normal_stiffness)
        # creep damping f/v; the longitudinal creep of the contact point acts on the spin
        assert d[0, 0] == pytest.approx(c.f11 / 33.3)
        assert d[4, 4] == pytest.approx(c.f11 / 33.3 * 0.43 ** 2)
        # the gyroscopic part of the nominal spin is skew-symmetric (it does no work)
        gyro = d - c.damping_matrix(side, 33.3, 0.0)
        np.testing.assert_allclose(gyro + gyro.T, 0.0, atol=1e-9)
        assert abs(gyro[3, 5]) == pytest.approx(0.5 * 110.0 * 33.3 / 0.43)
    # left/right mirror: normal-lateral couplings change sign
    assert c.stiffness_matrix(1)[2, 1] == pytest.approx(-c.stiffness_matrix(-1)[2, 1])
    with pytest.raises(InputError):
        c.damping_matrix(1, 0.0)
    assert math.isfinite(c.hertz.approach)
