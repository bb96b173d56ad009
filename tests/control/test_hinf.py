"""H-infinity design (seed Section 3.2): weights, rank checks, gamma rule, verification."""

from __future__ import annotations

import dataclasses
import math
import time

import control as ct
import numpy as np
import pytest

from railride.control import (ActuatorWeight, DesignError, HinfSettings, HinfWeights, NoiseWeight,
                              design_hinf, fit_track_weights, generalised_plant)
from railride.control.hinf import (FAILED, FEASIBLE, FORCE_UNIT_N, INFEASIBLE,
                                   Trial, _closed_loop, _try, check_rank_conditions,
                                   conditioning, controller_in_newtons, synthesize, with_sf)
from railride.errors import InputError
from railride.control.weights import (MIN_CORNER_RATIO, SEED_NOISE_POLE_HZ, Lowpass,
                                      acceleration_weight, acceleration_weight_gain)
from railride.comfort.weighting import weighting

from ctl_helpers import FS, SPEED


@pytest.fixture(scope="module")
def design(plants, hinf_weights):
    return design_hinf(plants["active-secondary"], 1.0, FS, hinf_weights)


def test_weights_have_the_documented_shapes():
    # Wk without its 100 Hz low-pass: ISO 2631-1 reference values 0.482 at 1 Hz and
    # 1.036 at 8 Hz (the low-pass changes them by < 0.01 %).
    np.testing.assert_allclose(acceleration_weight_gain([1.0, 8.0]), [0.482, 1.036], atol=1e-3)
    ss = acceleration_weight(2.0)
    assert ss.nstates == 6
    assert abs(ss(2j * math.pi * 8.0)) == pytest.approx(2 * weighting("wk").magnitude(8.0), rel=2e-3)
    wa = ActuatorWeight(level=1e-5)
    g = wa.gain(np.array([1e-5, 1.0, 1e3, 1e5]))
    assert g[1] == pytest.approx(1e-5, rel=0.02)             # flat in 0.1-10 Hz
    assert g[0] == pytest.approx(100 * 1e-5, rel=0.01)       # x rho_l at 0 Hz
    assert g[3] == pytest.approx(900 * 1e-5, rel=0.01)       # x rho_h^2 at high frequency
    assert wa.ss().D.item() == pytest.approx(900 * 1e-5, rel=1e-9)   # biproper
    wn = NoiseWeight()
    # seed Eq. 21: 0.01 at 0 Hz, 1e-4 in 0.2-100 Hz; the upper pole at 1 kHz (not the
    # seed's 10 kHz) stops the rise at 1e-3
    np.testing.assert_allclose(wn.gain_at(np.array([1e-6, 5.0, 1e7])), [0.01, 1e-4, 1e-3],
                               rtol=0.05)
    assert abs(wn.ss()(2j * math.pi * 5.0)) == pytest.approx(wn.gain_at(5.0), rel=1e-9)
    assert wn.ss().D.item() == pytest.approx(1e-3, rel=1e-9)       # biproper
    # against the seed's shape: unchanged in the band, 0.5 % / 10 % lower at 100 / 500 Hz
    seed = NoiseWeight(pole2_hz=SEED_NOISE_POLE_HZ)
    ratio = wn.gain_at(np.array([10.0, 100.0, 500.0])) / seed.gain_at(np.array([10.0, 100.0, 500.0]))
    np.testing.assert_allclose(ratio, [1.0, 0.995, 0.896], atol=2e-3)
    # the fastest pole of W_n is now 1 kHz
    assert np.abs(np.linalg.eigvals(wn.ss().A)).max() == pytest.approx(2 * math.pi * 1e3)


def test_track_weight_fit_recovers_known_lowpasses():
    f = np.linspace(0.01, 100, 20000)
    wd, wv = Lowpass(0.02, 0.5, 4.0), Lowpass(0.03, 4.0)
    tw = fit_track_weights(f, wd.magnitude(f) ** 2, wv.magnitude(f) ** 2, SPEED)
    assert tw.displacement.gain == pytest.approx(0.02, rel=1e-4)
    assert tw.displacement.corner_hz == pytest.approx(0.5, rel=1e-4)
    assert tw.displacement.corner2_hz == pytest.approx(4.0, rel=1e-4)
    assert tw.velocity.corner_hz == pytest.approx(4.0, rel=1e-4)
    assert tw.velocity.corner2_hz is None
    one = fit_track_weights(f, Lowpass(0.02, 0.5).magnitude(f) ** 2, wv.magnitude(f) ** 2,
                            SPEED, displacement_order=1)
    assert one.displacement.corner_hz == pytest.approx(0.5, rel=1e-4)
    # state space and magnitude agree
    assert abs(wd.ss()(2j * math.pi * 2.0)) == pytest.approx(wd.magnitude(2.0), rel=1e-12)
    # the displacement corner never goes below v / lambda_max (no integrator)
    tw = fit_track_weights(f, 1e-6 / f ** 2, wv.magnitude(f) ** 2, SPEED, wavelength_max_m=150,
                           displacement_order=1)
    assert tw.displacement.corner_hz >= SPEED / 150 * (1 - 1e-9)


def test_fitted_track_weights_follow_the_wheel_inputs(hinf_weights):
    # FRA: velocity PSD flat below v Oc / 2 pi = 4.4 Hz, f^-2 above; displacement f^-2
    # above v / lambda_max, f^-4 above 4.4 Hz (two corners)
    tw = hinf_weights.track
    fc = SPEED * 0.8245 / (2 * math.pi)
    assert tw.velocity.corner_hz == pytest.approx(fc, rel=0.15)
    assert tw.displacement.corner2_hz == pytest.approx(fc, rel=0.25)
    assert tw.displacement.corner_hz == pytest.approx(SPEED / 150, rel=0.1)
    assert tw.fit["rms_log10_error_velocity"] < 0.2      # Welch of a 23 s record
    assert tw.fit["rms_log10_error_displacement"] < 0.2


def test_rank_conditions_catch_a_strictly_proper_actuator_weight_fast(plants, hinf_weights):
    # D12 = 0 makes sb10ad spin and fail (docs/pitfalls.md); we refuse before calling it.
    bad = HinfWeights(hinf_weights.track, ActuatorWeight(), NoiseWeight())
    gp = generalised_plant(plants["active-secondary"], 1.0, bad)
    P = gp.P
    nz = ct.ss(P.A, P.B, P.C, np.where(np.arange(P.noutputs)[:, None] >= 3, 0.0, P.D))
    gp_bad = dataclasses.replace(gp, P=nz)
    t0 = time.perf_counter()
    with pytest.raises(DesignError, match="D12 has rank"):
        check_rank_conditions(gp_bad)
    assert time.perf_counter() - t0 < 1.0


def test_hinf_design_meets_its_gamma_and_the_gamma_rule(design, plants, hinf_weights):
    info = design.info
    assert info["gamma"] == pytest.approx(1.5 * info["gamma_opt"], rel=1e-12)   # gamma rule
    # achieved: the grid peak and the exact norm (ab13dd) of our own closed loop <= gamma
    assert info["peak"] <= info["gamma"] * (1 + 1e-3)
    assert info["norm_full_order"] <= info["gamma"] * (1 + 1e-3)
    assert info["controller_stable"]                 # at 1.5 x the optimum (docs/pitfalls.md)
    assert info["spectral_radius"] < 1.0
    assert info["order"] == 30 and info["reduced"]
    assert design.measurement_names == ("acc_front", "acc_centre", "acc_rear")
    # gamma_opt is a real bound: 0.9 x gamma_opt is not achieved by any verified controller
    gp = generalised_plant(plants["active-secondary"], 1.0, hinf_weights)
    assert not _try(gp, 0.9 * info["gamma_opt"]).feasible
    ok = _try(gp, 1.1 * info["gamma_opt"])
    assert ok.feasible and ok.norm <= 1.1 * info["gamma_opt"] * (1 + 1e-3)


def test_independent_check_of_the_closed_loop_peak(design, plants, hinf_weights):
    # Recompute the weighted closed loop with the *reduced* continuous controller
    # reconstructed from the design record is not possible; instead re-synthesise at the
    # recorded gamma and check the peak on a fine grid of our own.
    gp = generalised_plant(plants["active-secondary"], 1.0, hinf_weights)
    Ak, Bk, Ck, Dk = _try(gp, design.info["gamma"], final=True).K
    cl = _closed_loop(gp, Ak, Bk, Ck, Dk)
    f = np.geomspace(1e-3, 200, 6000)
    H = np.moveaxis(cl(2j * np.pi * f), -1, 0)
    peak = np.linalg.svd(H, compute_uv=False)[:, 0].max()
    assert peak <= design.info["gamma"] * (1 + 1e-3)


def test_sf_scaling_of_the_generalised_plant(plants, hinf_weights):
    g1 = generalised_plant(plants["active-primary"], 1.0, hinf_weights)
    g3 = generalised_plant(plants["active-primary"], 3.0, hinf_weights)
    s3 = with_sf(g1, 3.0)
    # same transfer matrix (the realisations differ: ct scales B of SF * Wk); evaluating a
    # 66-state P costs ~1e-4 relative on its smallest entries, so compare to the largest
    for f in (0.5, 9.0, 30.0):
        a, b = s3.P(2j * np.pi * f), g3.P(2j * np.pi * f)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-5 * np.abs(b).max())
        # same realisation: rows e1-e3 are 3 x those of the unit-SF plant, the rest equal
        c = g1.P(2j * np.pi * f)
        np.testing.assert_allclose(a[:3], 3 * c[:3], rtol=0, atol=1e-9 * np.abs(a).max())
        np.testing.assert_allclose(a[3:], c[3:], rtol=0, atol=1e-9 * np.abs(a).max())
    # 18 (the primary design model keeps bogie pitch) + 4 lags + 18 Wk + 12 W_act + 12 + 6
    assert g1.P.nstates == 70


def test_infeasible_or_bad_settings_are_clear_errors(plants, hinf_weights):
    with pytest.raises(DesignError, match="gamma_factor"):
        design_hinf(plants["active-secondary"], 1.0, FS, hinf_weights, HinfSettings(gamma_factor=0.5))
    with pytest.raises(DesignError, match="sb10ad"):
        design_hinf(plants["active-secondary"], 1.0, FS, hinf_weights, HinfSettings(max_calls=2),
                    gamma_guess=1e-6)


def _noisy_primary(plants, hinf_weights, **kw):
    """Active-primary generalised plant with W_n x 0.1 (a problem sb10ad found hard)."""
    w = dataclasses.replace(hinf_weights, noise=dataclasses.replace(NoiseWeight(), gain=1e-3))
    return generalised_plant(plants["active-primary"], 1.0, w, **kw)


def test_forces_in_kn_keep_every_transfer_and_condition_the_control_blocks(plants,
                                                                           hinf_weights):
    gn = generalised_plant(plants["active-secondary"], 1.0, hinf_weights, force_unit_n=1.0)
    gk = generalised_plant(plants["active-secondary"], 1.0, hinf_weights)
    assert gk.force_unit_n == FORCE_UNIT_N == 1e3
    m1 = gn.n_disturbances
    for f in (0.3, 5.0, 40.0):
        a, b = gn.P(2j * np.pi * f), gk.P(2j * np.pi * f)
        scale = np.ones(gn.P.ninputs)
        scale[m1:] = 1e3                                  # u in kN: columns x 1000
        np.testing.assert_allclose(b, a * scale, rtol=0, atol=1e-7 * np.abs(b).max())
    cn, ck = conditioning(gn), conditioning(gk)
    # D12 = W_act(inf) = 900 w0: 0.0144 per N, 14.4 per kN; B2 D12^+ (the command
    # direction after sb10ad normalises D12) 1.1e3 -> 12 balanced, 6.9e3 -> 7.7 unbalanced
    assert cn["norm_D12"] == pytest.approx(900 * 1.6e-5, rel=1e-9)
    assert ck["norm_D12"] == pytest.approx(900 * 1.6e-2, rel=1e-9)
    assert cn["norm_B2_D12pinv"] > 50 * ck["norm_B2_D12pinv"]
    assert ck["norm_B2_D12pinv"] < 20
    un = [conditioning(generalised_plant(plants["active-secondary"], 1.0, hinf_weights,
                                         force_unit_n=u, balance=False))["norm_B2_D12pinv"]
          for u in (1.0, 1e3)]
    assert un[0] > 500 * un[1]
    # the seed's 10 kHz W_n pole set the norm of the balanced A: 6.3e4 against 6.3e3
    seed_w = dataclasses.replace(hinf_weights, noise=NoiseWeight(pole2_hz=SEED_NOISE_POLE_HZ))
    seed_a = conditioning(generalised_plant(plants["active-secondary"], 1.0, seed_w))["norm_A"]
    assert seed_a == pytest.approx(2 * math.pi * 1e4, rel=0.01)
    assert ck["norm_A"] < 0.2 * seed_a
    # a controller designed in kN acts on N as 1000 x (Ck, Dk): the same closed loop
    Ak, Bk, Ck, Dk = _try(gk, 0.12).K
    Cn, Dn = controller_in_newtons(gk, Ck, Dk)
    np.testing.assert_allclose(Cn, 1e3 * Ck)
    loop_k, loop_n = _closed_loop(gk, Ak, Bk, Ck, Dk), _closed_loop(gn, Ak, Bk, Cn, Dn)
    for f in (0.5, 8.0):
        np.testing.assert_allclose(loop_n(2j * np.pi * f), loop_k(2j * np.pi * f),
                                   rtol=0, atol=1e-7)


def test_design_returns_a_controller_on_newtons(design, plants, hinf_weights):
    # The returned (sampled) controller, closed with the generalised plant in N at a few
    # frequencies (ZOH is near exact at <= 10 Hz of a 1 kHz controller), meets the
    # design's gamma; the same controller read as if in kN (1/1000) does not.
    assert design.info["force_unit_n"] == 1e3
    gn = generalised_plant(plants["active-secondary"], 1.0, hinf_weights, force_unit_n=1.0)
    m1, p1 = gn.n_disturbances, gn.n_errors

    def peak(scale: float) -> float:
        out = 0.0
        for f in np.geomspace(0.5, 10.0, 25):
            z = np.exp(2j * np.pi * f * design.dt_s)
            K = scale * (design.C @ np.linalg.solve(z * np.eye(design.A.shape[0]) - design.A,
                                                    design.By) + design.Dy)
            P = gn.P(2j * np.pi * f)
            T = P[:p1, :m1] + P[:p1, m1:] @ K @ np.linalg.solve(
                np.eye(K.shape[1]) - P[p1:, m1:] @ K, P[p1:, :m1])
            out = max(out, np.linalg.svd(T, compute_uv=False)[0])
        return out

    assert peak(1.0) <= 1.05 * design.info["gamma"]
    assert peak(1e-3) > 2 * design.info["gamma"]


def test_balancing_turns_sb10ad_failures_at_feasible_gammas_into_controllers(plants,
                                                                             hinf_weights):
    # W_n x 0.1: unbalanced, sb10ad fails (info 12) at gamma = 0.3 and 1, 2-8 x the
    # optimum; balanced it gives a verified controller there and at 0.3, and at 0.1 a
    # stable loop whose norm misses gamma: an infeasible gamma, not a failure
    raw = _noisy_primary(plants, hinf_weights, balance=False)
    bal = _noisy_primary(plants, hinf_weights)
    t_raw = _try(raw, 1.0)
    assert t_raw.status == FAILED and "info 12" in t_raw.reason
    assert _try(raw, 0.3).status == FAILED
    assert _try(bal, 1.0).feasible and _try(bal, 0.3).feasible
    t_low = _try(bal, 0.1)
    assert t_low.status == INFEASIBLE and t_low.norm > 0.1
    # same transfer: balancing only changes the state basis
    f = 2j * np.pi * 3.0
    np.testing.assert_allclose(bal.P(f), raw.P(f), rtol=0, atol=1e-7 * np.abs(raw.P(f)).max())


def _fake_trials(monkeypatch, g_opt: float, fails_fresh: tuple[float, float],
                 fails_always: tuple[float, float] = (0.0, 0.0), final_misses: int = 0):
    """Replace sb10ad trials: feasible iff gamma >= g_opt, except a first call in
    ``fails_fresh`` (rescued by a retry) and any call in ``fails_always``; below g_opt sb10ad
    fails (info 12, as it does on the real plant); the first ``final_misses`` grid-checked
    calls miss gamma."""
    from railride.control import hinf_search

    state = {"prev_failed": None, "final": 0}
    K = tuple(np.zeros((1, 1)) for _ in range(4))

    def fake(gp, g, final=False):
        retry = state["prev_failed"] is not None and g > state["prev_failed"]
        state["prev_failed"] = None
        if final and state["final"] < final_misses:
            state["final"] += 1
            state["prev_failed"] = g
            return Trial(g, INFEASIBLE, "grid peak > gamma", norm=g, peak=2 * g)
        if g < g_opt or fails_always[0] <= g < fails_always[1] or (
                fails_fresh[0] <= g < fails_fresh[1] and not retry):
            state["prev_failed"] = g
            return Trial(g, FAILED, "sb10ad info 12")
        return Trial(g, FEASIBLE, "", K, 0.9 * g, 0.9 * g)

    monkeypatch.setattr(hinf_search, "_try", fake)


def test_bisection_does_not_take_sb10ad_failures_for_infeasibility(monkeypatch, plants,
                                                                   hinf_weights):
    gp = generalised_plant(plants["active-secondary"], 1.0, hinf_weights)
    # every fresh gamma in [0.13, 0.6) fails once; the guess lies there. Taking a failure
    # for infeasibility (the old rule) ends the bisection at 0.60, 4.6 x the optimum.
    _fake_trials(monkeypatch, 0.13, (0.13, 0.6), final_misses=1)
    syn = synthesize(gp, HinfSettings(), gamma_guess=0.3)
    assert 0.13 <= syn.gamma_opt <= 0.13 * 1.05 * 1.01
    assert syn.failures >= 3 and syn.lower_verified is False
    # the final controller missed gamma once: above a feasible gamma that is a failure,
    # retried 1 % higher, not "infeasible"
    assert syn.gamma == pytest.approx(1.5 * syn.gamma_opt * 1.01, rel=1e-12)
    assert any(s == FAILED and "above feasible" in r for _, s, r in syn.trials)
    assert syn.calls == len(syn.trials)
    # persistent failures below 0.2: the result stays a verified gamma, its lower bound is
    # marked provisional
    _fake_trials(monkeypatch, 0.13, (0.0, 0.0), fails_always=(0.13, 0.2))
    syn = synthesize(gp, HinfSettings(), gamma_guess=0.3)
    assert 0.2 <= syn.gamma_opt <= 0.2 * 1.05 * 1.01 and not syn.lower_verified


def test_track_weight_fit_survives_short_wavelength_bands(vehicle):
    # lambda_max = 50 m at 120 km/h: v / lambda_max = 0.67 Hz lies inside the 0.3-30 Hz
    # band and the record is empty below it; a fit from 0.3 Hz merged the two corners
    # (ratio 1.0000, misfit ~1 decade). Now the band starts at 1.25 v / lambda_max.
    from railride.control import track_weights_from_inputs
    from railride.track import Irregularity, wheel_inputs

    t = np.arange(int(23 * FS) + 1) / FS
    irr = Irregularity.from_spectrum("fra5", length_m=SPEED * t[-1] + 90.0, seed_or_rng=7,
                                     wavelength_max_m=50.0)
    wi = wheel_inputs(irr, SPEED, t, vehicle.axle_x)
    tw = track_weights_from_inputs(wi.displacement, wi.velocity, FS, SPEED,
                                   wavelength_max_m=50.0)
    d = tw.displacement
    assert tw.fit["band_hz"][0] == pytest.approx(1.25 * SPEED / 50.0)
    assert d.corner2_hz / d.corner_hz >= MIN_CORNER_RATIO
    assert d.corner2_hz == pytest.approx(SPEED * 0.8245 / (2 * math.pi), rel=0.25)
    assert tw.fit["rms_log10_error_displacement"] < 0.2
    assert tw.velocity.corner_hz == pytest.approx(SPEED * 0.8245 / (2 * math.pi), rel=0.25)


def test_degenerate_track_weight_fits_are_separated_or_refused():
    f = np.linspace(0.01, 100, 20000)
    wv = Lowpass(0.03, 4.0).magnitude(f) ** 2
    # coincident corners in the data: kept MIN_CORNER_RATIO apart, still a close fit
    tw = fit_track_weights(f, Lowpass(0.02, 2.0, 2.0).magnitude(f) ** 2, wv, SPEED)
    assert tw.displacement.corner2_hz / tw.displacement.corner_hz == pytest.approx(
        MIN_CORNER_RATIO, rel=1e-6)
    assert tw.fit["rms_log10_error_displacement"] < 0.1
    with pytest.raises(InputError, match="wavelength_max_m = 10 m"):
        fit_track_weights(f, Lowpass(0.02, 2.0, 4.0).magnitude(f) ** 2, wv, SPEED,
                          wavelength_max_m=10.0)
    with pytest.raises(InputError, match="misfit"):        # rising PSD: not a track input
        fit_track_weights(f, 1e-6 * f ** 2, wv, SPEED)
    # optional high-pass at v / lambda_max: its state space and magnitude agree, no gain at 0
    hp = Lowpass(0.02, 0.5, 4.0, highpass_hz=0.2)
    assert abs(hp.ss()(2j * math.pi * 1.3)) == pytest.approx(hp.magnitude(1.3), rel=1e-12)
    assert abs(hp.ss()(0.0)) < 1e-12


def test_truncated_controller_unstable_when_sampled_falls_back_to_full_order(monkeypatch,
                                                                              plants,
                                                                              hinf_weights):
    # The truncated controller is checked on the continuous loop; the sampled loop is
    # checked after. A truncation that fails only there (seen with the FE-matched
    # active-secondary design at order 30) gives way to the full-order controller.
    import railride.control.hinf as hinf_mod

    real = hinf_mod.check_stable
    orders = []

    def strict(plant, ctrl, what):
        orders.append(ctrl.order)
        if ctrl.order <= 30:
            raise DesignError(f"{what}: sampled loop unstable (test)")
        return real(plant, ctrl, what)

    monkeypatch.setattr(hinf_mod, "check_stable", strict)
    c = design_hinf(plants["active-secondary"], 1.0, FS, hinf_weights, HinfSettings(order=30))
    assert orders[0] == 30 and orders[-1] == c.order > 30
    assert c.info["reduced"] is False and c.info["reduction_refused"] == "sampled loop unstable"
    assert c.info["order"] == c.order and c.info["spectral_radius"] < 1
    assert c.info["peak"] <= c.info["gamma"] * (1 + 1e-3)


def test_a_failing_norm_computation_is_retried_then_a_failed_trial(monkeypatch):
    """slycot's ab13dd can fail to converge on a large closed loop: it is retried on the
    balanced realisation (same norm), and if every attempt fails the result is nan, which
    the bisection treats as a failed trial, never a crash of the design."""
    import slycot
    from slycot.exceptions import SlycotArithmeticError

    from railride.control import hinf_search

    sys = ct.ss([[-1.0, 50.0], [0.0, -2.0]], [[0.0], [1e3]], [[1e-3, 0.0]], [[0.0]])
    exact = hinf_search.hinf_norm(sys)
    grid = float(np.max(np.abs(sys(1j * np.logspace(-3, 3, 20001)))))   # badly scaled
    assert exact == pytest.approx(grid, rel=1e-3)
    real, calls = slycot.ab13dd, []

    def flaky(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            raise SlycotArithmeticError("QR did not converge", 1)
        return real(*args, **kwargs)

    monkeypatch.setattr(slycot, "ab13dd", flaky)
    assert hinf_search.hinf_norm(sys) == pytest.approx(exact, rel=1e-6) and len(calls) == 2

    def broken(*args, **kwargs):
        raise SlycotArithmeticError("QR did not converge", 1)

    monkeypatch.setattr(slycot, "ab13dd", broken)
    assert math.isnan(hinf_search.hinf_norm(sys))


class NeedsInfoError(Exception):
    """An error whose constructor needs more than its message (as slycot's do): it does
    not survive pickling."""

    def __init__(self, message: str, info: int) -> None:
        super().__init__(message)
        self.info = info


def test_worker_errors_reach_the_parent_readable():
    """Such an error comes back from a worker as a RuntimeError with its type and message,
    not as a broken pool. (Whether slycot's own errors pickle depends on what was imported
    before, so a local class stands for them.)"""
    from railride.validation.runner import _portable

    err = _portable(NeedsInfoError("QR did not converge", 1))
    assert type(err) is RuntimeError
    assert "NeedsInfoError" in str(err) and "QR did not converge" in str(err)
    plain = ValueError("x")
    assert _portable(plain) is plain
