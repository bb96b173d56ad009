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
from railride.control.hinf import _closed_loop, _try, check_rank_conditions, with_sf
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
