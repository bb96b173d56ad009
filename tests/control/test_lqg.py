"""LQG design (seed Section 3.1): sampled synthesis, Riccati residuals, stability,
full-state recovery, RMS (beam and FE-matched design models)."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from railride.control import (ClosedLoopCase, ControlPlant, DesignError, LqgSettings, design_lqg,
                              simulate_closed_loop)
from railride.control.closed_loop import discrete_response
from railride.control.controller import discretise_zoh
from railride.control.lqg import _design_model, sampled_cost
from railride.control.riccati import dare_residual, solve_dare
from railride.ninedof.run import simulate_passive

from ctl_helpers import FS, LEAD_IN, wk_rms


def test_dare_residual_and_solution_of_a_known_case():
    # scalar DARE x = a^2 x - (a b x)^2 / (r + b^2 x) + q:
    # b^2 x^2 + (r - a^2 r - q b^2) x - q r = 0, positive root
    a, b, q, r = 1.2, 0.5, 3.0, 0.7
    p = r - a * a * r - q * b * b
    x = (-p + np.sqrt(p * p + 4 * b * b * q * r)) / (2 * b * b)
    A, B, Q, R, S = (np.array([[v]]) for v in (a, b, q, r, 0.0))
    assert dare_residual(A, B, Q, R, S, np.array([[x]])) < 1e-15
    assert dare_residual(A, B, Q, R, S, np.array([[1.1 * x]])) > 1e-3
    G, X, res = solve_dare(A, B, Q, R, S, "scalar")
    assert X[0, 0] == pytest.approx(x, rel=1e-12)
    assert G[0, 0] == pytest.approx(a * b * x / (r + b * b * x), rel=1e-12)
    assert abs(a - b * G[0, 0]) < 1.0                      # stabilising
    # an ill-conditioned input weight (the filter's measurement noise spans 4e9) gives the
    # same solution: the equation is solved on the normalised inputs
    B2, R2, S2 = np.array([[b, 1e-3]]), np.diag([r, 1e-9 * r]), np.zeros((1, 2))
    G2, X2, _ = solve_dare(A, B2, Q, R2, S2, "scaled")
    assert dare_residual(A, B2, Q, R2, S2, X2) < 1e-12


def test_sampled_cost_of_an_integrator_has_the_closed_form():
    # x' = u held over h, z = x: integral_0^h q (x + t u)^2 + r u^2 dt
    #   = h [q x^2 + 2 x (q h / 2) u + (r + q h^2 / 3) u^2]
    q, r, h = 2.0, 0.3, 0.01
    Q1, N1, R1 = sampled_cost(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)),
                              np.zeros((1, 1)), np.array([[q]]), np.array([[r]]), h)
    assert Q1[0, 0] == pytest.approx(q, rel=1e-12)
    assert N1[0, 0] == pytest.approx(q * h / 2, rel=1e-12)
    assert R1[0, 0] == pytest.approx(r + q * h * h / 3, rel=1e-12)


def test_sampled_lqr_tends_to_the_continuous_one(plants):
    # The sampled regulator (cost of Eq. 14 integrated over each held interval) tends to
    # the continuous cross-term LQR as the interval shrinks, to first order in it (measured
    # 7.6 % apart at 1 kHz, 0.46 % at 20 kHz).
    A, _, Bu, Cy, _, Dyu, _ = _design_model(plants["active-secondary"], False)
    Q, R = 1e4 * np.eye(3), 1e-4 * np.eye(2)
    Qx = Cy[:3].T @ Q @ Cy[:3]
    Kc = ct.lqr(A, Bu, 0.5 * (Qx + Qx.T), R + Dyu[:3].T @ Q @ Dyu[:3],
                Cy[:3].T @ Q @ Dyu[:3], method="scipy")[0]
    diff = {}
    for fs in (1000.0, 20000.0):
        Q1, N1, R1 = sampled_cost(A, Bu, Cy[:3], Dyu[:3], Q, R, 1 / fs)
        Phi, Gam = discretise_zoh(A, Bu, 1 / fs)
        Kd = solve_dare(Phi, Gam, Q1, R1, N1, "LQR")[0]
        diff[fs] = np.linalg.norm(Kd - Kc) / np.linalg.norm(Kc)
    assert diff[20000.0] < 1e-2
    assert diff[1000.0] / diff[20000.0] > 10          # first order: 20 expected


@pytest.mark.parametrize("scheme", ["active-secondary", "active-primary"])
@pytest.mark.parametrize("sf", [0.1, 10.0])
def test_lqg_riccati_residuals_and_stability(plants, scheme, sf):
    c = design_lqg(plants[scheme], sf, FS)
    assert c.info["riccati_residual_lqr"] < 1e-8
    assert c.info["riccati_residual_kf"] < 1e-8
    assert c.info["spectral_radius"] < 1.0                  # sampled loop on the 9-DOF plant
    assert c.info["regulator_slowest_damping_s"] > 0
    assert c.measurement_names == ("acc_front", "acc_centre", "acc_rear", "acc_bogie1",
                                   "acc_bogie2")
    # with the lags; the secondary design model drops bogie pitch (4 states), the primary
    # keeps it (its four forces drive it)
    pitch = 4 if scheme.endswith("secondary") else 0
    assert c.order == 18 - pitch + plants[scheme].n_devices
    assert c.info["estimator_form"] == "current" and np.any(c.Dy)  # a[k] acts in sample k


def test_lqr_gain_satisfies_the_optimality_condition(plants):
    # K = R^-1 (B' X + N') for the cross-term LQR, checked on python-control's solution
    A, _, Bu, Cy, _, Dyu, _ = _design_model(plants["active-secondary"], False)
    Q, R = 1e4 * np.eye(3), 1e-4 * np.eye(2)
    Qx = Cy[:3].T @ Q @ Cy[:3]
    Qx = 0.5 * (Qx + Qx.T)
    N = Cy[:3].T @ Q @ Dyu[:3]
    Rx = R + Dyu[:3].T @ Q @ Dyu[:3]
    K, X, _ = ct.lqr(A, Bu, Qx, Rx, N, method="scipy")
    np.testing.assert_allclose(K, np.linalg.solve(Rx, Bu.T @ X + N.T), rtol=1e-8,
                               atol=1e-10 * np.abs(K).max())
    assert np.linalg.eigvals(A - Bu @ K).real.max() < 0


def test_active_secondary_lqg_reduces_wk_rms_and_semi_active_is_between(plants, vehicle, inputs):
    # Physics: a full-active secondary suspension beats the passive car at front and centre
    # (seed Fig. 12: a factor ~3 front, ~6 centre at its level 1); the semi-active damper,
    # limited to d_max |v|, reduces less.
    pas = simulate_passive(vehicle, inputs.displacement, inputs.velocity, FS, LEAD_IN)
    act = design_lqg(plants["active-secondary"], 1.0, FS)
    semi = design_lqg(plants["semi-active-secondary"], 1.0, FS)
    res = simulate_closed_loop([ClosedLoopCase(plants["active-secondary"], act),
                                ClosedLoopCase(plants["semi-active-secondary"], semi)],
                               inputs.displacement, inputs.velocity, FS, LEAD_IN,
                               outputs=["acc_front", "acc_centre"])
    for pos in ("acc_front", "acc_centre"):
        p, a, s = wk_rms(pas, pos), wk_rms(res[0], pos), wk_rms(res[1], pos)
        assert a < 0.5 * p, pos
        assert a < s < p, pos


def test_small_measurement_noise_recovers_full_state_feedback(plants, inputs):
    # With small measurement noise (the seed's W_n level, far below the robustness rule's
    # default) the LQG recovers the full-state result. The full-state loop is the
    # regulator on the true states (no observer).
    plant = plants["active-secondary"]
    lqg = design_lqg(plant, 1.0, FS, LqgSettings(measurement_noise=1e-8))
    A, _, Bu, Cy, _, Dyu, states = _design_model(plant, False)
    Q, R = 1e4 * np.eye(3), 1e-4 * np.eye(2)
    Qx = Cy[:3].T @ Q @ Cy[:3]
    K, _, _ = ct.lqr(A, Bu, 0.5 * (Qx + Qx.T), R + Dyu[:3].T @ Q @ Dyu[:3],
                     Cy[:3].T @ Q @ Dyu[:3], method="scipy")
    sysn = plant.system.state_names
    Kf = np.zeros((2, len(sysn)))
    Kf[:, [sysn.index(n) for n in states]] = K
    # full-state feedback u = -K x on the sampled plant (commands held, as the LQG's)
    P = plant.discretise(1 / FS)
    w = np.vstack([inputs.displacement, inputs.velocity])
    Phi = P.Ad - P.Bu @ Kf
    ia = [P.output_names.index(n) for n in ("acc_front", "acc_centre")]
    y_fs = discrete_response(Phi, P.Bw0, P.Bw1, P.C[ia], P.Dw[ia], w)
    res = simulate_closed_loop([ClosedLoopCase(plant, lqg)], inputs.displacement,
                               inputs.velocity, FS, LEAD_IN, outputs=["acc_front", "acc_centre"])[0]
    keep = res.time_s >= LEAD_IN
    for j, name in enumerate(("acc_front", "acc_centre")):
        full = np.sqrt(np.mean(y_fs[j, keep] ** 2))
        est = np.sqrt(np.mean(res[name][keep] ** 2))
        assert est == pytest.approx(full, rel=0.05), name


def test_estimator_without_the_lag_uses_the_prediction_form(plants):
    # The command then reaches the accelerations directly: the current estimate would need
    # the command it computes, so the command uses the one-step prediction (Dy = 0).
    c = design_lqg(plants["active-secondary"], 1.0, FS, LqgSettings(lag_in_estimator=False))
    assert c.info["estimator_form"] == "prediction"
    assert not np.any(c.Dy)
    assert c.info["spectral_radius"] < 1.0
    assert c.order == 14                                    # no lag states


def test_bad_settings_are_refused(plants):
    with pytest.raises(DesignError, match="SF"):
        design_lqg(plants["active-secondary"], 0.0, FS)
    with pytest.raises(DesignError, match="measurement_noise"):
        LqgSettings(measurement_noise=-1.0)


def test_lqg_on_the_fe_design_model_solves():
    """The FE-matched design model (states from metres to kilonewtons): both Riccati
    equations reach a residual far below the tolerance and the loop is stable (the primary
    Kalman filter failed with scipy's Schur method alone)."""
    from railride.vehicle import load_vehicle

    plant = ControlPlant.from_vehicle(load_vehicle(), "active-primary", carbody="fe")
    c = design_lqg(plant, 1.0, 1000.0)
    assert c.info["riccati_residual_lqr"] < 1e-10
    assert c.info["riccati_residual_kf"] < 1e-10
    assert c.info["spectral_radius"] < 1.0


def test_fe_matched_secondary_lqg_is_designed_and_cuts_wk_rms(vehicle, inputs):
    """The validation's LQG design of active-secondary on the FE-matched model (bogie pitch
    kept, process noise fitted to its FRA 5 record) exists: its Kalman filter's Riccati
    equation solves (it was refused with no solver below 1e-8), the loop is stable on the
    sampled design model, and at SF = 1, at the noise rule's level (1 (m/s^2)^2/Hz on this
    model), it cuts the centre's Wk RMS against the passive car and does not raise the
    front's."""
    from railride.control.controller import spectral_radius
    from railride.validation.scheme_controller import design_scheme_controller

    c = design_scheme_controller(vehicle, "active-secondary", controller="lqg").matrices
    assert c.info["riccati_residual_kf"] < 1e-8
    assert c.info["riccati_residual_lqr"] < 1e-8
    assert "theta_t1" in c.info["estimator_states"]        # bogie pitch kept
    plant = ControlPlant.from_vehicle(vehicle, "active-secondary", carbody="fe")
    assert spectral_radius(plant.discretise(c.dt_s), c) < 1.0
    pas = simulate_passive(vehicle, inputs.displacement, inputs.velocity, FS, LEAD_IN,
                           carbody="fe")
    res = simulate_closed_loop([ClosedLoopCase(plant, c)], inputs.displacement,
                               inputs.velocity, FS, LEAD_IN,
                               outputs=["acc_front", "acc_centre"])[0]
    ratio = {p: wk_rms(res, p) / wk_rms(pas, p) for p in ("acc_front", "acc_centre")}
    assert ratio["acc_centre"] < 0.8
    assert ratio["acc_front"] < 1.0
