"""Actuator lag (seed Eq. 8), semi-active clipping law (seed Eq. 9) and the valve model."""

from __future__ import annotations

import numpy as np
import pytest

from railride.control.actuators import (DiscreteLag, FirstOrderLag, SemiActiveLaw, SemiActiveValve,
                                        non_dissipative_fraction, semi_active_coefficient,
                                        semi_active_force)
from railride.errors import InputError
from railride.vehicle import load_vehicle


@pytest.mark.parametrize("tr", [0.005, 0.010, 0.030])
def test_discrete_lag_step_response_is_exact_exponential(tr):
    # Eq. 8 with a unit step: u_a(t) = 1 - exp(-t / T_r); the ZOH discretisation is exact
    # at the samples for a held command (to rounding).
    dt = 1e-3
    lag = DiscreteLag(FirstOrderLag(tr), dt, 2)
    out = np.array([lag.step(np.ones(2)).copy() for _ in range(200)])
    t = dt * np.arange(1, 201)
    np.testing.assert_allclose(out[:, 0], 1 - np.exp(-t / tr), rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[:, 1], out[:, 0], rtol=0, atol=0)
    # at t = T_r the response is 1 - 1/e
    k = int(round(tr / dt)) - 1
    assert out[k, 0] == pytest.approx(1 - np.exp(-1), abs=1e-12)
    lag.reset()
    assert np.all(lag.output == 0)


def test_continuous_lag_matches_discrete():
    lag = FirstOrderLag(0.01)
    A, B, C, D = lag.continuous(1)
    from scipy.linalg import expm
    assert expm(A * 1e-3)[0, 0] == pytest.approx(lag.pole_factor(1e-3), rel=1e-14)
    assert (C @ np.linalg.solve(-A, B) + D).item() == pytest.approx(1.0)  # unit DC gain


def test_semi_active_force_within_damper_limits_and_dissipative():
    rng = np.random.default_rng(3)
    law = SemiActiveLaw.from_mechatronic(load_vehicle().mechatronic)
    assert (law.d_min, law.d_max) == (5e3, 100e3)          # seed Section 2.1
    u = rng.normal(0, 5e3, 20000)
    v = rng.normal(0, 0.1, 20000)
    f = law(u, v)
    av = np.abs(v)
    tol = 1e-9 * (1 + np.abs(f))
    assert np.all(np.abs(f) >= law.d_min * av - tol)
    assert np.all(np.abs(f) <= law.d_max * av + tol)
    # a damper force: same sign as the relative velocity, so the power f v is >= 0
    assert np.all(f * v >= -tol)
    # where the reference is achievable it is met exactly
    ok = (u * v > 0) & (np.abs(u) > law.d_min * av) & (np.abs(u) < law.d_max * av)
    np.testing.assert_array_equal(f[ok], u[ok])
    # where it asks for energy input, the damper falls back to d_min v
    bad = u * v < 0
    np.testing.assert_allclose(f[bad], law.d_min * v[bad])
    assert np.all(semi_active_force(np.ones(3), np.zeros(3), 5e3, 1e5) == 0)


def test_bad_device_values_are_input_errors():
    with pytest.raises(InputError, match="response time"):
        FirstOrderLag(0.0)
    with pytest.raises(InputError, match="d_max"):
        SemiActiveLaw(5e3, 1e3)
    with pytest.raises(InputError, match="lag"):
        SemiActiveLaw(5e3, 1e5, lag="valve")


def test_law_equals_eq9_literally_and_its_clip_form():
    # seed Eq. 9 written out case by case, against the implementation and against the
    # clip(u, min(dmin v, dmax v), max(dmin v, dmax v)) form used by the batched loop
    rng = np.random.default_rng(5)
    dmin, dmax = 5e3, 1e5
    u = rng.normal(0, 5e3, 5000)
    v = np.where(rng.random(5000) < 0.02, 0.0, rng.normal(0, 0.05, 5000))
    lit = np.array([dmin * vi if ui * vi < 0 else
                    np.sign(vi) * max(min(abs(dmax * vi), abs(ui)), abs(dmin * vi))
                    for ui, vi in zip(u, v)])
    np.testing.assert_allclose(semi_active_force(u, v, dmin, dmax), lit, rtol=1e-15, atol=0)
    a, b = dmin * v, dmax * v
    clip = np.minimum(np.maximum(u, np.minimum(a, b)), np.maximum(a, b))
    np.testing.assert_allclose(clip, lit, rtol=1e-15, atol=0)


def test_valve_is_the_default_and_the_force_lag_is_named():
    mech = load_vehicle().mechatronic
    law = SemiActiveLaw.from_mechatronic(mech)
    assert law.lag == "coefficient" and law.is_valve and law.mode == "valve"
    old = SemiActiveLaw.from_mechatronic(mech, lag="force")
    assert not old.is_valve and old.mode == "force-lag (seed Eq. 9 literal)"
    assert old.describe() == {"mode": "force-lag (seed Eq. 9 literal)", "lag_on": "force",
                              "d_min_ns_per_m": 5e3, "d_max_ns_per_m": 1e5}


def test_demanded_coefficient_is_eq9_as_a_coefficient():
    # c_dem = clip(u / v, d_min, d_max) where u v >= 0, else d_min, written out case by
    # case; c_dem v is the Eq. 9 force; zero and tiny velocities give no warning (the
    # pytest configuration turns railride's RuntimeWarnings into errors)
    rng = np.random.default_rng(11)
    dmin, dmax = 5e3, 1e5
    u = rng.normal(0, 5e3, 5000)
    v = np.where(rng.random(5000) < 0.02, 0.0, rng.normal(0, 0.05, 5000))
    lit = np.array([dmin if (ui * vi < 0 or vi == 0) else min(max(ui / vi, dmin), dmax)
                    for ui, vi in zip(u, v)])
    c = semi_active_coefficient(u, v, dmin, dmax)
    np.testing.assert_allclose(c, lit, rtol=1e-15, atol=0)
    assert np.all((c >= dmin) & (c <= dmax))
    f = semi_active_force(u, v, dmin, dmax)
    np.testing.assert_allclose(c * v, f, rtol=1e-14, atol=1e-12)
    law = SemiActiveLaw(dmin, dmax)
    out = np.empty(5000)
    assert law.coefficient(u, v, out=out) is out
    np.testing.assert_array_equal(out, c)
    # v = 0, subnormal and tiny velocities, zero and huge references: finite, in range
    edge_u = np.array([0.0, 1e3, -1e3, 1e3, 1e6, 1e3, 0.0])
    edge_v = np.array([0.0, 0.0, 5e-324, 1e-300, 1e-150, 1e-12, 1e-3])
    with np.errstate(all="raise"):
        ce = semi_active_coefficient(edge_u, edge_v, dmin, dmax)
    np.testing.assert_array_equal(ce, [dmin, dmin, dmin, dmin, dmax, dmax, dmin])


@pytest.mark.parametrize("tr", [0.005, 0.010])
def test_valve_lag_is_the_exact_exponential_on_the_coefficient(tr):
    # a step of the demanded coefficient from d_min to c1 at t = 0, then down to c2 at t1:
    # c(t) = c1 + (d_min - c1) exp(-t / T_r), then c2 + (c(t1) - c2) exp(-(t - t1) / T_r),
    # exact at the samples (ZOH); the force is c(t) v with the current velocity
    dmin, dmax, dt = 5e3, 1e5, 1e-3
    law = SemiActiveLaw(dmin, dmax)
    valve = SemiActiveValve(law, FirstOrderLag(tr), dt, 3)
    assert np.all(valve.coefficient == dmin)
    c1, c2, n1 = 8e4, 2e4, 60
    valve.set_demand(np.full(3, c1))
    c = np.array([valve.step().copy() for _ in range(n1)])
    t = dt * np.arange(1, n1 + 1)
    np.testing.assert_allclose(c[:, 0], c1 + (dmin - c1) * np.exp(-t / tr), rtol=0,
                               atol=1e-10 * dmax)
    valve.set_demand(np.full(3, c2))
    c_t1 = c[-1, 0]
    down = np.array([valve.step().copy() for _ in range(100)])
    np.testing.assert_allclose(down[:, 1], c2 + (c_t1 - c2) * np.exp(-dt * np.arange(1, 101) / tr),
                               rtol=0, atol=1e-10 * dmax)
    assert np.all((down >= dmin) & (down <= dmax))
    v = np.array([0.1, -0.2, 0.0])
    f = valve.forces(v)
    np.testing.assert_array_equal(f, valve.coefficient * v)
    assert np.all(f * v >= 0)
    # demands outside the limits are clipped; an ideal valve (no lag) follows at once
    ideal = SemiActiveValve(law, None, dt, 2)
    ideal.set_demand(np.array([1e6, -1.0]))
    np.testing.assert_array_equal(ideal.step(), [dmax, dmin])
    valve.reset()
    assert np.all(valve.coefficient == dmin) and np.all(valve.force == 0)


def test_non_dissipative_fraction():
    v = np.array([[1.0, -1.0, 2.0, 0.0], [1.0, 1.0, 1.0, 1.0]])
    f = np.array([[1.0, 1.0, 2.0, 3.0], [-1.0, -1.0, -1.0, 1.0]])
    assert non_dissipative_fraction(f, v) == 0.75          # device 2 pushes 3 of 4
    assert non_dissipative_fraction(f[0], v[0]) == 0.25
    assert non_dissipative_fraction(np.abs(v) * v, v) == 0.0
    with pytest.raises(InputError, match="shapes"):
        non_dissipative_fraction(f, v[0])
