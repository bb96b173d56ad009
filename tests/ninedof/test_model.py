"""9-DOF model: structure, statics and closed-form checks."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from railride.ninedof import (NineDofModel, bending_shape, eigenmodes, parameters_from_vehicle,
                              simulate_linear)
from railride.ninedof.parameters import BETA_L
from railride.vehicle import load_vehicle

G = 9.81


@pytest.fixture(scope="module")
def params():
    return parameters_from_vehicle(load_vehicle())


@pytest.fixture(scope="module", params=[None, "secondary", "primary"])
def model(request, params):
    return NineDofModel.from_parameters(params, request.param)


def test_matrices_symmetric_positive_definite(model):
    for mat in (model.M, model.K, model.C):
        np.testing.assert_allclose(mat, mat.T, rtol=0, atol=1e-9 * np.abs(mat).max())
    assert np.all(np.linalg.eigvalsh(model.M) > 0)
    assert np.all(np.linalg.eigvalsh(model.K) > 0)
    assert np.all(np.linalg.eigvalsh(model.C) >= -1e-9 * np.abs(model.C).max())


def test_static_deflection_equals_weight_over_stiffness(params):
    m = NineDofModel.from_parameters(params)
    q = np.linalg.solve(m.K, m.gravity_load(G))
    p = params
    # The body rests on two air-spring pairs: statically determinate, so the lever rule
    # with the build-up's centre of gravity at x = xc splits its weight between the bogies
    # (front bogie at +Lt); each wheelset carries half of (its bogie's share + frame).
    f_sec = p.Mc * G / 2 * np.array([1 + p.xc / p.Lt, 1 - p.xc / p.Lt])
    assert p.xc != 0.0  # the build-up's CoG is off-centre: the split is really tested
    z_bogie = -(f_sec + p.Mt * G) / (2 * p.Kp)
    z_body = z_bogie - f_sec / p.Ks           # car body over the front and rear bogie
    assert q[2] == pytest.approx(z_bogie[0], rel=1e-10)
    assert q[4] == pytest.approx(z_bogie[1], rel=1e-10)
    # The body's rigid coordinates also carry the bending deflection at the bogies.
    y1 = np.array([bending_shape(p.Lc / 2 + p.Lt, b, p.Lc) for b in BETA_L])
    y2 = np.array([bending_shape(p.Lc / 2 - p.Lt, b, p.Lc) for b in BETA_L])
    omega = 2 * np.pi * p.bending_frequencies_hz
    # Eq. 3 statics: modal force of the two air-spring forces (modal mass Mc).
    q_bend = (f_sec[0] * y1 + f_sec[1] * y2) / (p.Mc * omega**2)
    np.testing.assert_allclose(q[6:], q_bend, rtol=1e-6, atol=1e-12)
    assert q[0] + p.Lt * q[1] + y1 @ q[6:] == pytest.approx(z_body[0], rel=1e-6)
    assert q[0] - p.Lt * q[1] + y2 @ q[6:] == pytest.approx(z_body[1], rel=1e-6)
    assert abs(q[3]) < 1e-15 and abs(q[5]) < 1e-15  # bogie frames stay level
    # Static wheel loads (primary spring forces) add up to the sprung weight, per bogie too.
    strokes = m.stroke_rows @ q
    assert np.sum(p.Kp * strokes[2:]) == pytest.approx((p.Mc + 2 * p.Mt) * G, rel=1e-12)
    assert p.Kp * (strokes[2] + strokes[3]) == pytest.approx(f_sec[0] + p.Mt * G, rel=1e-10)


def test_mass_and_cog_come_from_build_up(params):
    from railride.carbody_fe.buildup import carbody_mass_properties

    props = carbody_mass_properties(load_vehicle())
    assert params.Mc == pytest.approx(props.mass, rel=1e-12)
    assert params.Jc == pytest.approx(props.inertia[1, 1], rel=1e-12)
    assert params.xc == pytest.approx(props.cog[0], rel=1e-12)
    # The build-up meets the file's stated (Table A) mass within its 2 % check.
    assert params.Mc == pytest.approx(load_vehicle().carbody.mass, rel=0.02)


def test_bending_frequencies_follow_eq4(params):
    # Seed Eq. 4 with the given beta L: f_i = f_1 (beta_i L / beta_1 L)^2 = 9.0, 24.8, 48.6 Hz.
    np.testing.assert_allclose(params.bending_frequencies_hz, [9.0, 24.8, 48.6], rtol=2e-3)
    # Eq. 4: xi_i proportional to omega_i.
    cb = load_vehicle().carbody
    np.testing.assert_allclose(params.bending_damping / params.bending_frequencies_hz,
                               cb.first_bending_damping / cb.first_bending_frequency)
    assert params.bending_damping[0] == cb.first_bending_damping
    # Modal mass of the unnormalised Eq. 2 shapes is the body mass.
    assert all(mode.modal_mass == params.Mc for mode in params.modes)


def test_bending_shapes_unit_mean_square_and_notes_values():
    # Unnormalised Eq. 2 shapes: integral of Y^2 over the length equals L (modal mass Mc).
    L = 26.0
    x = np.linspace(0, L, 40001)
    for b in BETA_L:
        assert np.trapezoid(bending_shape(x, b, L) ** 2, x) / L == pytest.approx(1.0, abs=1e-4)
    # Seed Eq. 2 evaluated for Lc = 26 m, bogie at 3.5 m from the end: Y1 = 0.761, centre -1.216.
    assert bending_shape(3.5, BETA_L[0], L) == pytest.approx(0.761, abs=1e-3)
    assert bending_shape(13.0, BETA_L[0], L) == pytest.approx(-1.216, abs=1e-3)


def test_undamped_bogie_pitch_closed_form(params):
    # Bogie pitch is decoupled in the 9-DOF model: omega^2 = 2 Kp Lw^2 / Jt.
    m = NineDofModel.from_parameters(params)
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(m.M, m.K)).real)
    expected = 2 * params.Kp * params.Lw**2 / params.Jt
    assert np.min(np.abs(w2 - expected)) / expected < 1e-10


def test_eigenmodes_are_labelled(params):
    modes = eigenmodes(NineDofModel.from_parameters(params))
    labels = [m.label for m in modes]
    assert labels[0] == "car-body bounce" and labels[1] == "car-body pitch"
    bend = [m for m in modes if m.label == "bending 1"]
    assert len(bend) == 1 and 8.0 < bend[0].f_hz < 9.5
    assert all(0 < m.zeta < 1 for m in modes)
    assert len(modes) == 9


def test_exact_discretisation_matches_scipy_lsim(params):
    # Both assume inputs linear between samples: results agree to round-off.
    sys = NineDofModel.from_parameters(params, "secondary").state_space()
    rng = np.random.default_rng(3)
    n = 4000
    dt = 1e-3
    u = rng.standard_normal((sys.B.shape[1], n)) * 1e-3
    u[8:] *= 1e6  # forces of ~1 kN
    y = simulate_linear(sys, u, dt)
    t = np.arange(n) * dt
    _, y_ref, _ = signal.lsim((sys.A, sys.B, sys.C, sys.D), u.T, t)
    scale = np.abs(y_ref).max(axis=0)
    np.testing.assert_allclose(y.T / scale, y_ref / scale, atol=1e-8)


def test_control_force_sign_and_inputs(params):
    # A constant secondary force pushing bodies apart lifts the car body by F / Ks per
    # bogie; an internal force leaves the load on the primary springs, so the bogies stay
    # (static response; their displacement is round-off, of either sign).
    m = NineDofModel.from_parameters(params, "secondary")
    q = np.linalg.solve(m.K, m.Bu @ np.array([1000.0, 1000.0]))
    assert q[0] == pytest.approx(1000.0 / params.Ks, rel=1e-9)
    assert abs(q[2]) < 1e-9 * q[0]
    m = NineDofModel.from_parameters(params, "primary")
    q = np.linalg.solve(m.K, m.Bu @ np.full(4, 1000.0))
    assert q[2] > 0
    assert m.state_space().input_names[-4:] == ("u_p1", "u_p2", "u_p3", "u_p4")
