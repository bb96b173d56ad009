"""The nonlinear forces the linearised run keeps, and its controlled loop, against the
multibody run (railride.fmbs.linear_loop, railride.fmbs.linear_run).

The stiff rods (traction rods and links) change length by ``s^2 / 2L`` when their ends
move across them: a force the linearisation drops. With active control the controller
removes most of the linear response and this geometric term is what is left, so the
controlled runs' Wk RMS moved 1-4 % from the multibody run's without it. Checks: the rod
force beyond its linear part against the exact spring force; the first-order hold of the
corrections (modal stepping against the dense recursion); a prescribed device force
history on the rigid car (the plant alone, no controller: the rods carry the car body's
longitudinal and the bogies' pitch response); an LQG-controlled rigid car on a
four-channel track within a bound of the multibody run's Wk RMS; a diverging loop ends
in a SolverError without numpy warnings.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
from fmbs_helpers import Runaway, harmonic_inputs, oscillator_chain

from railride.comfort.ride import ride_metrics
from railride.control import ControlPlant, Controller, design_lqg
from railride.errors import SolverError
from railride.fmbs import ActuatorInput, SolverSettings, simulate_inputs, simulate_track
from railride.fmbs.linear_loop import (Corrections, modal_form, step_dense, step_modal,
                                       step_modal_controlled)
from railride.fmbs.linear_system import discretise_foh_zoh

STEP = 1e-3
POSITIONS = ("front", "centre", "rear")


def _settings(formulation, **kw):
    return SolverSettings(step_s=STEP, vehicle_formulation=formulation, **kw)


def test_rod_correction_is_the_exact_spring_force_beyond_its_linear_part():
    k, length, t0 = 8e6, 0.35, 300.0            # a rod under 300 N static tension
    axis = np.array([[-1.0, 0.0, 0.0], [0.0, 0.6, 0.8]])
    c = Corrections(np.zeros((10, 1)), np.zeros((1, 10)), np.full((2, 4), 7e-3),
                    np.full((2, 4), -7e-3), 1.4e7, axis, np.full(2, k), np.full(2, length),
                    np.full(2, t0))
    d = np.array([[1e-4, 2e-3, 3e-3], [2e-3, -1e-4, 1e-4]])
    f = c.forces(np.concatenate([[0.0, 8e-3, -9e-3, 0.0], d.ravel()]), 1)
    # flange: nothing inside the clearance, k_f times the excess against it outside
    np.testing.assert_allclose(f[:4], [0.0, -1.4e7 * 1e-3, 1.4e7 * 2e-3, 0.0], atol=1e-6)
    rest = length - t0 / k

    def force(a, di):          # exact force on end 1 of a spring k, rest length L0
        r = length * a + di
        return -k * (np.linalg.norm(r) - rest) * r / np.linalg.norm(r)

    for i in range(2):
        a = axis[i]
        linear = -k * np.outer(a, a) - t0 / length * (np.eye(3) - np.outer(a, a))
        exact = force(a, d[i]) - force(a, np.zeros(3)) - linear @ d[i]
        np.testing.assert_allclose(f[4 + 3 * i:7 + 3 * i], exact, rtol=1e-6,
                                   atol=1e-9 * np.abs(exact).max())
    # a rod that turns about its end at constant length carries no force: the correction
    # cancels the linear part exactly. The cubic energy term (what the run kept before)
    # leaves a transverse force there - for the stiff rods, whose length hardly changes,
    # an error of the size of the effect
    free = dataclasses.replace(c, tension=None)
    s = 0.02
    turned = length * np.array([-np.cos(s), np.sin(s), 0.0]) - length * axis[0]
    g = free.rod_forces(np.vstack([turned, np.zeros(3)]))[0]
    np.testing.assert_allclose(g, k * (axis[0] @ turned) * axis[0], rtol=1e-6, atol=1e-6)
    dperp = turned - (axis[0] @ turned) * axis[0]
    cubic = -(k / (2 * length)) * (dperp @ dperp * axis[0] + 2 * (axis[0] @ turned) * dperp)
    assert abs(cubic[1]) > 0.01 * abs(g[0]) and abs(g[1]) < 1e-9 * abs(g[0])


def _oscillators_with_rod(seed=0):
    """Damped oscillators (1-12 Hz), 16 inputs, 4 flange readings and one rod."""
    A, ad, b0, b1, Y, rng = oscillator_chain(STEP, n_readings=7, seed=seed)
    n = A.shape[0] // 2
    Bc = np.vstack([np.zeros((n, 7)), 0.01 * Y[:, :n].T])
    _, _, b_end, b_zoh = discretise_foh_zoh(A, Bc, Bc, STEP)
    return A, ad, b0, b1, Y, b_zoh, b_end, rng


def test_first_order_hold_corrections_modal_equals_dense():
    A, ad, b0, b1, Y, bz, be, rng = _oscillators_with_rod()
    nx, n_steps = ad.shape[0], 1500
    t = np.arange(n_steps + 1) * STEP
    off = np.outer(np.sin(2 * np.pi * 2.0 * t), rng.normal(size=16)) * 0.5
    free, _ = step_dense(ad, b0, b1, off, np.zeros(nx))
    gap = 0.6 * np.abs(free @ Y[:4].T).max()
    d_max = np.abs(free @ Y[4:].T).max()
    corr = Corrections(Y, bz, np.full((n_steps + 1, 4), gap), np.full((n_steps + 1, 4), -gap),
                       50.0, np.array([[1.0, 0.0, 0.0]]), np.array([2e3]),
                       np.array([5.0 * d_max]), None, None, be)
    dense, f_dense = step_dense(ad, b0, b1, off, np.zeros(nx), corr)
    held, _ = step_dense(ad, b0, b1, off, np.zeros(nx), dataclasses.replace(corr, cols_end=None))
    fast, f_fast = step_modal(modal_form(ad), b0, b1, off, np.zeros(nx), corr)
    assert np.abs(f_dense[:, 4:]).max() > 0.05 * np.abs(f_dense[:, :4]).max()   # rod acts
    assert np.abs(dense - held).max() > 1e-4 * np.abs(dense).max()   # FOH is not ZOH
    np.testing.assert_allclose(fast, dense, rtol=0, atol=1e-9 * np.abs(dense).max())
    np.testing.assert_allclose(f_fast, f_dense, rtol=0, atol=1e-9 * np.abs(f_dense).max())
    # with a controller in the loop that also measures the forces' direct share
    nc = 5
    Ak = 0.9 * np.eye(nc) + 0.01 * rng.normal(size=(nc, nc))
    Bk, Ck, Dk = rng.normal(size=(nc, 3)), rng.normal(size=(2, nc)), 0.1 * rng.normal(size=(2, 3))
    Mx, Mo = 0.1 * rng.normal(size=(3, nx)), 0.1 * rng.normal(size=(3, 16))
    Mf = 1e-3 * rng.normal(size=(3, 7))
    Bu = 0.01 * rng.normal(size=(nx, 2))
    phi = np.block([[ad + Bu @ Dk @ Mx, Bu @ Ck], [Bk @ Mx, Ak]])
    g0 = np.vstack([b0 + Bu @ Dk @ Mo, Bk @ Mo])
    g1 = np.vstack([b1, np.zeros((nc, 16))])
    loop = corr.padded(nc)
    loop = dataclasses.replace(loop, cols=loop.cols + np.vstack([Bu @ Dk @ Mf, Bk @ Mf]))
    dense, f_dense = step_dense(phi, g0, g1, off, np.zeros(nx + nc), loop)
    X, f_fast, S = step_modal_controlled(modal_form(ad), b0, b1, off, np.zeros(nx),
                                         (Ak, Bk, Ck, Dk, Mx, Mo, Bu), corr, Mf)
    np.testing.assert_allclose(np.hstack([X, S]), dense, rtol=0,
                               atol=1e-9 * np.abs(dense).max())
    # the compiled loops (railride.fmbs.linear_kernels) against the numpy loops
    ref, f_ref = step_dense(phi, g0, g1, off, np.zeros(nx + nc), loop, compiled=False)
    np.testing.assert_allclose(dense, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_allclose(f_dense, f_ref, rtol=0, atol=1e-12 * np.abs(f_ref).max())
    X_ref, f_ref, S_ref = step_modal_controlled(modal_form(ad), b0, b1, off, np.zeros(nx),
                                                (Ak, Bk, Ck, Dk, Mx, Mo, Bu), corr, Mf,
                                                compiled=False)
    np.testing.assert_allclose(np.hstack([X, S]), np.hstack([X_ref, S_ref]), rtol=0,
                               atol=1e-12 * np.abs(X_ref).max())
    np.testing.assert_allclose(f_fast, f_ref, rtol=0, atol=1e-12 * np.abs(f_ref).max())
    fast, _ = step_modal(modal_form(ad), b0, b1, off, np.zeros(nx), corr)
    ref, _ = step_modal(modal_form(ad), b0, b1, off, np.zeros(nx), corr, compiled=False)
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


class _Prescribed:
    """Device forces as a given function of time (no feedback): 3 kN at each of five
    frequencies, bounce on the front device, bounce and pitch mixed on the rear one."""

    dt_s = STEP
    F_HZ = np.array([0.8, 1.3, 2.2, 3.7, 6.1])

    def __init__(self):
        self.k = 0

    def reset(self):
        self.k = 0

    def step(self, measurements):
        u = 3000.0 * np.sin(2 * np.pi * self.F_HZ * self.k * STEP + self.F_HZ)
        self.k += 1
        return np.array([u.sum(), (u * np.array([1, -1, 1, -1, 1])).sum()])


def test_prescribed_device_forces_on_the_rigid_car_match_the_multibody_run(vehicle, speed):
    # the plant alone: secondary strokes of ~18 mm, perfect track. Measured: relative
    # error of the signals (std of the difference / std of the reference) 0.1 % at the
    # floor, 1.7 % in the car body's longitudinal acceleration and 4.4 % in the front
    # bogie's pitch; without the rods' force beyond its linear part 0.5 %, 62 % and 90 %
    wi = harmonic_inputs(vehicle, speed, 1.0, 0.0, 3.0, STEP)
    runs = {}
    for form, kw in (("multibody", {}), ("linearised", {}),
                     ("rods linear", {"linear_rod_terms": False})):
        runs[form] = simulate_inputs(vehicle, wi, 1.0, actuators=ActuatorInput(
            _Prescribed(), "secondary"), settings=_settings(form.replace("rods linear",
                                                                           "linearised"), **kw))
    ref = runs["multibody"]
    keep = ref.time_s >= 1.0

    def err(r, k):
        return float(np.std(r[k][keep] - ref[k][keep]) / np.std(ref[k][keep]))

    assert np.std(ref["stroke_s1"][keep]) > 0.01
    new, old = runs["linearised"], runs["rods linear"]
    for k in ("acc_front", "acc_centre", "acc_rear"):
        assert err(new, k) < 3e-3, k
    assert err(new, "carbody_acc_x") < 0.05
    assert err(new, "pitch_bogie1") < 0.1
    assert err(old, "carbody_acc_x") > 0.3 and err(old, "pitch_bogie1") > 0.5


def test_controlled_rigid_car_wk_rms_near_the_multibody_run(vehicle, track, speed):
    # LQG active secondary at 1 kHz, four channels, 2 s. Measured: +0.49 / -0.11 / 0.00 %
    # (front / centre / rear); with the rods linear -0.20 / -4.15 / +0.53 %, and with the
    # rods' force kept but not in the controller's measurements (it acts on the car body
    # directly through the traction links) +21 % at the front
    plant = ControlPlant.from_vehicle(vehicle, "active-secondary")
    ctrl = design_lqg(plant, 1.0, 1.0 / STEP)
    wk = {}
    for form in ("multibody", "linearised"):
        r = simulate_track(vehicle, track, speed, duration_s=2.0, lead_in_s=1.0,
                           actuators=ActuatorInput(Controller(ctrl), "secondary"),
                           settings=_settings(form))
        wk[form] = ride_metrics(r).rms_wk
    dev = {p: wk["linearised"][p] / wk["multibody"][p] - 1.0 for p in POSITIONS}
    assert all(abs(d) < 7.5e-3 for d in dev.values()), dev


def test_diverging_runs_are_a_solver_error_without_numpy_warnings(vehicle, speed):
    # an unstable loop (a user controller called at its samples; a linear controller with
    # its feedback reversed, stepped with the plant) ends the run with the SolverError of
    # a failed time integration, early, and no numpy overflow warnings on the way
    plant = ControlPlant.from_vehicle(vehicle, "active-secondary")
    m = design_lqg(plant, 1.0, 1.0 / STEP)
    reversed_ = Controller(dataclasses.replace(m, C=-50.0 * m.C, Dy=-50.0 * m.Dy))
    wi = harmonic_inputs(vehicle, speed, 2.0, 0.001, 6.0, STEP)
    for ctrl in (Runaway(STEP), reversed_):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            with pytest.raises(SolverError, match="diverged by t") as exc:
                simulate_inputs(vehicle, wi, lead_in_s=0.5, actuators=ActuatorInput(
                    ctrl, "secondary"), settings=_settings("linearised"))
        t_fail = float(str(exc.value).split("t = ")[1].split(" s")[0])
        assert t_fail < 6.0
