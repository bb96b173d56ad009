"""Discrete controller interface and the closed-loop simulation paths agree."""

from __future__ import annotations

import numpy as np
import pytest

from railride.control import (ClosedLoopCase, Controller, DesignError, SemiActiveLaw, check_stable,
                              design_lqg, simulate_closed_loop)
from railride.control.actuators import non_dissipative_fraction
from railride.control.closed_loop import discrete_response
from railride.control.semi_active_loop import _batch_commands, _batch_loop, valve_plant
from railride.control.controller import ControllerMatrices, closed_loop
from railride.errors import InputError

from ctl_helpers import FS, LEAD_IN


@pytest.fixture(scope="module")
def lqg_semi(plants):
    return design_lqg(plants["semi-active-secondary"], 1.0, FS)


def _short(inputs, n):
    return np.vstack([inputs.displacement[:, :n], inputs.velocity[:, :n]])


@pytest.fixture(scope="module")
def lqg_semi_primary(plants):
    return design_lqg(plants["semi-active-primary"], 1.0, FS)


def _with_lag(ctrl, lag):
    law = ctrl.semi_active
    return ctrl.with_semi_active(SemiActiveLaw(law.d_min, law.d_max, lag))


def _step_by_step(plant, K, w):
    """The force-lag loop written plainly with the object a step callback uses
    (Controller.step) on the plant's own lag state."""
    P = plant.discretise(1 / FS)
    ctrl = Controller(K)
    idx = [P.output_names.index(n) for n in ctrl.measurement_names]
    x = np.zeros(P.Ad.shape[0])
    N = w.shape[1]
    cmds = np.empty((plant.n_devices, N))
    for k in range(N):
        u = ctrl.step((P.C @ x + P.Dw @ w[:, k])[idx])
        cmds[:, k] = u
        if k + 1 < N:
            x = P.Ad @ x + P.Bw0 @ w[:, k] + P.Bw1 @ w[:, k + 1] + P.Bu @ u
    return cmds, ctrl


def test_controller_step_reproduces_the_force_lag_loop(plants, inputs, lqg_semi):
    # The object a step callback uses (Controller.step + the sampled plant) gives the same
    # commands as the vectorised batch loop, sample by sample, for the seed's Eq. 9 read
    # literally (the clipped force lags)
    plant = plants["semi-active-secondary"]
    K = _with_lag(lqg_semi, "force")
    w = _short(inputs, 1500)
    (tr,) = _batch_loop([ClosedLoopCase(plant, K)], [plant.discretise(1 / FS)], w)
    cmds, ctrl = _step_by_step(plant, K, w)
    np.testing.assert_allclose(cmds, tr.u, rtol=0, atol=1e-9 * np.abs(tr.u).max())
    assert tr.c is None
    ctrl.reset()
    assert not np.any(ctrl.state)
    assert np.all(ctrl.demanded_coefficient == K.semi_active.d_min)
    with pytest.raises(InputError, match="measurement vector"):
        ctrl.step(np.zeros(3))


def test_valve_loop_replays_sample_by_sample(plants, inputs, lqg_semi):
    # The valve loop, taken apart and replayed on its own record: Controller.step fed the
    # recorded measurements gives the recorded commands and, through the valve lag, the
    # recorded coefficients; the valve plant driven by the recorded forces (linear between
    # samples) gives the recorded outputs; and every force is the valve's coefficient
    # times the relative velocity at the same sample.
    # A replay, not a second closed loop: Eq. 9's coefficient r / v_rel switches near
    # v_rel = 0, so two closed loops that differ in round-off drift apart after a few
    # switchings.
    plant = plants["semi-active-secondary"]
    K = _with_lag(lqg_semi, "coefficient")
    dt = 1 / FS
    P = valve_plant(plant, dt)
    w = _short(inputs, 1500)
    (tr,) = _batch_loop([ClosedLoopCase(plant, K)], [plant.discretise(dt)], w,
                        [list(P.output_names)])
    y = tr.y
    ctrl = Controller(K)
    idx = [P.output_names.index(n) for n in ctrl.measurement_names]
    iv = [P.output_names.index(n) for n in plant.vrel_names]
    iF = [P.output_names.index(f"force_{d}") for d in plant.devices]
    F, vrel = y[iF], y[iv]
    a = plant.lag.pole_factor(dt)
    c = np.full(plant.n_devices, K.semi_active.d_min)
    x = np.zeros(P.Ad.shape[0])
    N = w.shape[1]
    y_scale = np.abs(y).max(axis=1)
    for k in range(N):
        np.testing.assert_allclose(c, tr.c[:, k], rtol=0, atol=1e-9 * K.semi_active.d_max)
        np.testing.assert_allclose(F[:, k], c * vrel[:, k], rtol=0,
                                   atol=1e-9 * np.abs(F).max())
        y_k = P.C @ x + P.Dw @ w[:, k] + P.Du @ F[:, k]
        assert np.all(np.abs(y_k - y[:, k]) <= 1e-9 * (y_scale + 1e-30)), k
        u = ctrl.step(y[idx, k])
        np.testing.assert_allclose(u, tr.u[:, k], rtol=0, atol=1e-9 * np.abs(tr.u).max())
        c = a * tr.c[:, k] + (1 - a) * ctrl.demanded_coefficient
        if k + 1 < N:
            x = (P.Ad @ x + P.Bw0 @ w[:, k] + P.Bw1 @ w[:, k + 1]
                 + (P.Bu - P.Bu1) @ F[:, k] + P.Bu1 @ F[:, k + 1])
    assert tr.c.max() > 0.5 * K.semi_active.d_max            # the valve does open and close
    assert tr.c.min() < 2 * K.semi_active.d_min
    assert non_dissipative_fraction(F, vrel) == 0.0


def test_controller_command_is_the_same_in_both_modes(plants, lqg_semi):
    # the valve mode only adds the demanded coefficient: the command (the Eq. 9 target the
    # observer is fed) and so the controller recursion are those of the force-lag mode
    rng = np.random.default_rng(2)
    a, b = Controller(_with_lag(lqg_semi, "force")), Controller(_with_lag(lqg_semi, "coefficient"))
    law = lqg_semi.semi_active
    for _ in range(200):
        m = np.concatenate([rng.normal(0, 0.3, 5), rng.normal(0, 0.05, 2)])
        ua, ub = a.step(m), b.step(m)
        np.testing.assert_allclose(ub, ua, rtol=1e-13, atol=1e-9)
        np.testing.assert_allclose(b.demanded_coefficient * m[5:], ub, rtol=1e-13, atol=1e-9)
        assert np.all((b.demanded_coefficient >= law.d_min) & (b.demanded_coefficient <= law.d_max))
    np.testing.assert_allclose(b.state, a.state, rtol=1e-12, atol=1e-12 * np.abs(a.state).max())
    assert b.semi_active.mode == "valve" and a.semi_active.mode.startswith("force-lag")


def test_mixed_batch_equals_single_runs(plants, inputs, lqg_semi, lqg_semi_primary):
    # valve and force-lag cases of both stages in one batch give what each gives alone
    w = _short(inputs, 2000)
    cases = [ClosedLoopCase(plants[f"semi-active-{st}"], _with_lag(K, lag))
             for st, K in (("secondary", lqg_semi), ("primary", lqg_semi_primary))
             for lag in ("coefficient", "force")]
    names = [["acc_centre", f"force_{c.plant.devices[0]}"] for c in cases]
    P = [c.plant.discretise(1 / FS) for c in cases]
    batch = _batch_loop(cases, P, w, names)
    for i, c in enumerate(cases):
        (one,) = _batch_loop([c], [P[i]], w, [names[i]])
        np.testing.assert_allclose(batch[i].u, one.u, rtol=0, atol=1e-9 * np.abs(one.u).max())
        for yb, y1 in zip(batch[i].y, one.y):
            np.testing.assert_allclose(yb, y1, rtol=0, atol=1e-9 * np.abs(y1).max())
        assert (batch[i].c is None) == (one.c is None) == (not c.controller.semi_active.is_valve)
    # the compiled loop (railride.control.semi_active_kernel) against the numpy loop, with a
    # linear (full-active) case in the batch too
    cases.append(ClosedLoopCase(plants["semi-active-secondary"],
                                lqg_semi.with_semi_active(None)))
    names.append(["acc_centre", "force_s1"])
    P.append(P[0])
    fast, ref = (_batch_loop(cases, P, w, names, compiled=flag) for flag in (True, False))
    for a, b in zip(fast, ref):
        np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-12 * np.abs(b.u).max())
        np.testing.assert_allclose(a.y, b.y, rtol=0, atol=1e-12 * np.abs(b.y).max())
        if b.c is not None:
            np.testing.assert_allclose(a.c, b.c, rtol=0, atol=1e-12 * np.abs(b.c).max())


def test_batched_loop_equals_modal_closed_loop_for_a_linear_case(plants, inputs, lqg_semi):
    plant = plants["active-secondary"]
    ctrl = lqg_semi.with_semi_active(None)
    P = plant.discretise(1 / FS)
    w = _short(inputs, 3000)
    names = ["acc_front", "acc_centre", "force_s2", "vrel_s1"]
    (u_loop,), (y_loop,) = _batch_commands([ClosedLoopCase(plant, ctrl)], [P], w, [names])
    Phi, G0, G1 = closed_loop(P, ctrl)
    Ca, Da = P.rows(ctrl.sensor_names)
    _, _, Ck, Dk = ctrl.linear_loop()
    H = np.hstack([Dk @ Ca, Ck])
    u_modal = discrete_response(Phi, G0, G1, H, Dk @ Da, w)
    np.testing.assert_allclose(u_modal, u_loop, rtol=0, atol=1e-8 * np.abs(u_loop).max())
    Co, Do = P.rows(names)
    y_modal = discrete_response(Phi, G0, G1, np.hstack([Co, np.zeros((4, ctrl.order))]), Do, w)
    for a, b in zip(y_loop, y_modal):   # modal path: ~1e-8 (near-repeated lag poles)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-7 * np.abs(b).max())


def test_semi_active_dampers_never_push_in_valve_mode(plants, inputs, lqg_semi,
                                                     lqg_semi_primary):
    # Valve mode (default): F[k] = c[k] vrel[k] with c in [d_min, d_max], so every device
    # dissipates at every sample. The force-lag mode (seed Eq. 9 literal) keeps the lagged
    # force of before, which pushes for a while after vrel changes sign.
    cases = [ClosedLoopCase(plants[f"semi-active-{st}"], _with_lag(K, lag))
             for st, K in (("secondary", lqg_semi), ("primary", lqg_semi_primary))
             for lag in ("coefficient", "force")]
    assert plants["semi-active-primary"].semi_active.is_valve          # the default
    n = int(13 * FS) + 1                                                # 13 s of the track
    results = simulate_closed_loop(cases, inputs.displacement[:, :n], inputs.velocity[:, :n],
                                   FS, LEAD_IN)
    shares = {}
    for case, res in zip(cases, results):
        plant, law = case.plant, case.controller.semi_active
        F = np.vstack([res[f"force_{d}"] for d in plant.devices])
        v = np.vstack([res[f"vrel_{d}"] for d in plant.devices])
        u = np.vstack([res[f"cmd_{d}"] for d in plant.devices])
        tol = 1e-9 * np.abs(u).max()
        # Eq. 9 at every sample: d_min |v| <= |u| <= d_max |v|, same sign as v
        assert np.all(np.abs(u) <= law.d_max * np.abs(v) + tol)
        assert np.all(np.abs(u) >= law.d_min * np.abs(v) - tol)
        assert np.all(u * v >= -tol * np.abs(v))
        assert np.mean(F * v) > 0                                   # dissipates on average
        meta = res.metadata["controller"]["semi_active"]
        assert meta["mode"] == law.mode and meta["d_max_ns_per_m"] == law.d_max
        shares[(plant.stage, law.lag)] = non_dissipative_fraction(F, v)
        if law.is_valve:
            c = np.vstack([res[f"damping_{d}"] for d in plant.devices])
            assert res.units[f"damping_{plant.devices[0]}"] == "N s/m"
            assert np.all((c >= law.d_min) & (c <= law.d_max))
            assert c.max() > 0.9 * law.d_max and c.min() == law.d_min
            np.testing.assert_allclose(F, c * v, rtol=1e-9, atol=1e-9 * np.abs(F).max())
            assert non_dissipative_fraction(F, v) == 0.0
            assert np.all(F * v >= 0)
        else:
            # the lag of seed Eq. 8 on the clipped force, exact for the held command
            a = plant.lag.pole_factor(1 / FS)
            np.testing.assert_allclose(F[:, 1:], a * F[:, :-1] + (1 - a) * u[:, :-1],
                                       rtol=0, atol=1e-8 * np.abs(F).max())
            assert f"damping_{plant.devices[0]}" not in res.signals
    # force lag: about 8 % (secondary) and 25 % (primary) of the samples push
    assert 0.02 < shares[("secondary", "force")] < 0.15
    assert 0.10 < shares[("primary", "force")] < 0.35
    assert results[0].metadata["scheme"] == "semi-active-secondary"
    assert results[0].units["cmd_s1"] == "N" and results[0].units["acc_front"] == "m/s^2"


def test_valve_plant_is_the_ninedof_plant_with_forces_as_inputs(plants):
    # built by splitting the lagged plant at its lag states; the same as the 9-DOF model's
    # own state space (force inputs) sampled with the commands' hold
    from railride.ninedof import NineDofModel
    from railride.ninedof.simulate import foh_matrices

    p = plants["semi-active-primary"]
    s9 = NineDofModel.from_parameters(p.params, p.stage).state_space()
    V = valve_plant(p, 1 / FS)
    Ad, B0, B1 = foh_matrices(s9.A, s9.B, 1 / FS)
    nw, m = 8, len(s9.output_names)
    assert V.output_names[:m] == s9.output_names
    for a, b in ((V.Ad, Ad), (V.Bw0, B0[:, :nw]), (V.Bw1, B1[:, :nw]),
                 (V.Bu, B0[:, nw:] + B1[:, nw:]), (V.C[:m], s9.C), (V.Dw[:m], s9.D[:, :nw]),
                 (V.Du[:m], s9.D[:, nw:])):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
    np.testing.assert_array_equal(V.rows_u(list(p.force_names)), np.eye(p.n_devices))
    assert not np.any(V.rows_u(list(p.vrel_names)))        # no feed-through to velocities
    assert np.any(V.rows_u(["acc_bogie1"]))                 # but to accelerations


def test_unstable_controller_is_refused(plants):
    plant = plants["active-secondary"]
    P = plant.discretise(1 / FS)
    # positive acceleration feedback with a large gain: "negative damping" of the body
    ctrl = ControllerMatrices(np.zeros((0, 0)), np.zeros((0, 3)), np.zeros((0, 2)),
                              np.zeros((2, 0)), 2e5 * np.ones((2, 3)), 1 / FS,
                              ("acc_front", "acc_centre", "acc_rear"), plant.devices)
    with pytest.raises(DesignError, match="unstable"):
        check_stable(P, ctrl, "test gain")


def test_controller_rate_must_match_simulation(plants, inputs, lqg_semi):
    with pytest.raises(InputError, match="controller interval"):
        simulate_closed_loop([ClosedLoopCase(plants["semi-active-secondary"], lqg_semi)],
                             inputs.displacement, inputs.velocity, 500.0)


def test_a_stiff_valve_decays_in_the_loop(plants, inputs, lqg_semi_primary):
    # The valve's force at an interval's end is solved with the velocity it ends with (the
    # force linear between samples): with
    # every valve frozen at 1000 times the built-in d_max the loop still decays on both
    # stages, where holding F = c v_rel[k] from the interval's start (an explicit step)
    # grows: on the primary stage's light masses from about 30 times d_max at 1 ms, on the
    # secondary stage between 30 and 100 times
    from railride.control.semi_active_loop import check_valve_hold

    law = lqg_semi_primary.semi_active
    for scheme in ("semi-active-primary", "semi-active-secondary"):
        plant = plants[scheme]
        P = valve_plant(plant, 1.0 / FS)
        Cv, _ = P.rows(list(plant.vrel_names))
        for factor in (1, 30, 1000):
            assert check_valve_hold(P, plant.vrel_names, factor * law.d_max, "x") < 1.0
        explicit = P.Ad + 1000 * law.d_max * (P.Bu @ Cv)
        assert np.abs(np.linalg.eigvals(explicit)).max() > 1.0
    # a closed loop with a valve range 100 times the built-in one stays bounded and
    # dissipative (before, the explicit hold refused it; earlier still, it diverged)
    plant = plants["semi-active-primary"]
    stiff = lqg_semi_primary.with_semi_active(SemiActiveLaw(law.d_min, 100 * law.d_max))
    w = _short(inputs, 2000)
    P = valve_plant(plant, 1.0 / FS)
    names = [f"force_{d}" for d in plant.devices] + list(plant.vrel_names)
    (tr,) = _batch_loop([ClosedLoopCase(plant, stiff)], [plant.discretise(1.0 / FS)], w, [names])
    nd = plant.n_devices
    F, v = tr.y[:nd], tr.y[nd:]
    assert np.all(np.isfinite(F)) and np.abs(F).max() < 1e6
    assert tr.c.max() > 10 * law.d_max                      # the stiff range is used
    assert non_dissipative_fraction(F, v) == 0.0
