"""The linearised run formulation against Exudyn's multibody run (the reference).

``SolverSettings(vehicle_formulation="linearised")``: the 3-D vehicle linearised about its
static state, discretised exactly and stepped with the track, the flange stops and the
controller in the loop (railride.fmbs.linear_run). Checks: the discretisation against the
continuous solution, the modal stepping against the dense one, energy decay of the free
vehicle, the valve never pushing, a pulling contact flagged, and the Wk RMS at front /
centre / rear against the multibody run on short runs: the 0.5 % bound on passive
vertical-only runs and on the rigid car's semi-active valve run; the four-channel
flexible runs and the controlled runs (which amplify small plant differences) are held
to bounds just above the deviations measured (benchmarks/linear_run.py, docs/speed.md).
The stiff rods' force beyond its linear part and the controlled loop's timing have their
own tests (test_linear_corrections.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from fmbs_helpers import Runaway, harmonic_inputs, oscillator_chain
from scipy.linalg import expm

from railride.comfort.ride import ride_metrics
from railride.control import ControlPlant, Controller, design_lqg
from railride.errors import InputError
from railride.fmbs import ActuatorInput, FmbsVehicle, SolverSettings, simulate_track
from railride.fmbs.inputs import RailInputs
from railride.fmbs.linear_loop import modal_form, step_dense, step_modal
from railride.fmbs.linear_system import discretise_foh_zoh, linearised_vehicle
from railride.fmbs.sensors import device_force_summary

STEP = 1e-3
POSITIONS = ("front", "centre", "rear")


def _settings(formulation, **kw):
    return SolverSettings(step_s=STEP, vehicle_formulation=formulation, **kw)


def _wk(vehicle, flexible, track, speed, formulation, actuators=None, channels=None):
    r = simulate_track(vehicle, track, speed, duration_s=2.0, lead_in_s=1.0,
                       flexible=flexible, actuators=actuators, channels=channels,
                       settings=_settings(formulation))
    assert r.metadata["solver"]["vehicle_formulation"] == formulation
    return ride_metrics(r).rms_wk, r


def _deviation(new, ref):
    return {p: new[p] / ref[p] - 1.0 for p in POSITIONS}


def _mechanical_system(vehicle, speed):
    """(fm, lin, A, Bo): the linearised vehicle's first-order state matrix and its
    rail-offset input columns (no devices)."""
    fm = FmbsVehicle(vehicle, speed, settings=_settings("linearised"))
    fm.static_equilibrium()
    lin = linearised_vehicle(fm)
    n = lin.n
    minv = np.linalg.inv(lin.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ lin.K, -minv @ lin.D]])
    Bo = np.vstack([np.zeros((n, 16)), minv @ lin.b_offset])
    return fm, lin, A, Bo


# ---- discretisation -------------------------------------------------------------------------

def test_foh_discretisation_is_exact_for_a_ramp_and_zoh_for_a_held_input():
    # a damped oscillator driven by a ramp (first-order hold) and a held force (ZOH):
    # the sampled recursion equals the continuous solution at the samples
    w, z, h = 2 * np.pi * 40.0, 0.05, 1e-3
    A = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    B = np.array([[0.0], [1.0]])
    ad, b0, b1, bw = discretise_foh_zoh(A, B, B, h)
    n = 200
    t = np.arange(n + 1) * h
    u = 3.0 * t                      # ramp
    f = 0.7                          # held
    x = np.zeros(2)
    for k in range(n):
        x = ad @ x + b0[:, 0] * u[k] + b1[:, 0] * u[k + 1] + bw[:, 0] * f
    # continuous: augmented exponential over the whole time (u = 3 t, f constant)
    big = np.zeros((5, 5))
    big[:2, :2], big[:2, 2] = A, B[:, 0]
    big[:2, 3] = B[:, 0]
    big[2, 4] = 3.0                  # u' = 3
    e = expm(big * t[-1]) @ np.array([0.0, 0.0, 0.0, f, 1.0])
    np.testing.assert_allclose(x, e[:2], rtol=1e-9, atol=1e-12)


def test_linear_run_step_response_equals_the_continuous_solution(vehicle, speed):
    # the sampled vehicle (1 ms) against the matrix exponential of the continuous
    # system at the sample times, for a held rail lift at all wheels
    fm, lin, A, Bo = _mechanical_system(vehicle, speed)
    n = lin.n
    ad, b0, b1, _ = discretise_foh_zoh(A, Bo, np.zeros((2 * n, 0)), STEP)
    u = np.zeros(16)
    u[1::2] = 1e-3                                   # 1 mm rail lift, all wheels
    k = 300
    off = np.tile(u, (k + 1, 1))
    Z, _ = step_dense(ad, b0, b1, off, np.zeros(2 * n))
    big = np.zeros((2 * n + 1, 2 * n + 1))       # A is singular (rolling, spins): augment
    big[:2 * n, :2 * n], big[:2 * n, -1] = A, Bo @ u
    x_cont = (expm(big * k * STEP)[:, -1])[:2 * n]
    np.testing.assert_allclose(Z[-1], x_cont, rtol=0, atol=1e-9 * np.abs(x_cont).max())
    # a finer step (0.25 ms) reaches the same state: the discretisation is exact
    ad4, b04, b14, _ = discretise_foh_zoh(A, Bo, np.zeros((2 * n, 0)), STEP / 4)
    Z4, _ = step_dense(ad4, b04, b14, np.tile(u, (4 * k + 1, 1)), np.zeros(2 * n))
    np.testing.assert_allclose(Z4[-1], Z[-1], rtol=0, atol=1e-9 * np.abs(x_cont).max())


def test_modal_stepping_equals_the_dense_recursion(vehicle, speed):
    fm, lin, A, Bo = _mechanical_system(vehicle, speed)
    n = lin.n
    ad, b0, b1, _ = discretise_foh_zoh(A, Bo, np.zeros((2 * n, 0)), STEP)
    rng = np.random.default_rng(1)
    off = np.cumsum(rng.normal(0, 1e-5, (2500, 16)), axis=0)
    dense, _ = step_dense(ad, b0, b1, off, np.zeros(2 * n))
    modal = modal_form(ad)
    assert modal is not None
    fast, _ = step_modal(modal, b0, b1, off, np.zeros(2 * n))
    np.testing.assert_allclose(fast, dense, rtol=0, atol=1e-8 * np.abs(dense).max())


def test_modal_lookahead_with_flange_contact_equals_the_dense_recursion():
    # dead-band stops that the motion reaches part of the time: the lookahead (prefix
    # scan without contact, one step at a time from the first contact on) equals the
    # dense recursion with the stops evaluated at every step
    from railride.fmbs.linear_loop import Corrections

    A, ad, b0, b1, Y, rng = oscillator_chain(STEP)
    nx = ad.shape[0]
    n_steps = 3000
    t = np.arange(n_steps + 1) * STEP
    off = np.outer(np.sin(2 * np.pi * 2.0 * t), rng.normal(size=16)) * 2.0
    _, _, _, bf = discretise_foh_zoh(A, np.zeros((nx, 0)), np.vstack([np.zeros((nx // 2, 4)),
                                                                        Y[:, :nx // 2].T]), STEP)
    free, _ = step_dense(ad, b0, b1, off, np.zeros(nx))
    gap = 0.6 * np.abs(free @ Y.T).max()
    corr = Corrections(Y, bf, np.full((n_steps + 1, 4), gap), np.full((n_steps + 1, 4), -gap),
                       50.0, np.zeros((0, 3)), np.zeros(0), np.zeros(0))
    dense, f_dense = step_dense(ad, b0, b1, off, np.zeros(nx), corr)
    fast, f_fast = step_modal(modal_form(ad), b0, b1, off, np.zeros(nx), corr)
    share = np.mean(np.any(f_dense != 0.0, axis=1))
    assert 0.05 < share < 0.9                       # the stops act part of the time
    np.testing.assert_allclose(fast, dense, rtol=0, atol=1e-9 * np.abs(dense).max())
    np.testing.assert_allclose(f_fast, f_dense, rtol=0, atol=1e-9 * np.abs(f_dense).max())


def test_modal_plant_with_controller_equals_the_dense_closed_loop():
    from railride.fmbs.linear_loop import step_modal_controlled

    A, ad, b0, b1, Y, rng = oscillator_chain(STEP, seed=1)
    nx = ad.shape[0]
    nc = 5
    Ak = 0.9 * np.eye(nc) + 0.01 * rng.normal(size=(nc, nc))
    Bk, Ck, Dk = rng.normal(size=(nc, 3)), rng.normal(size=(2, nc)), 0.1 * rng.normal(size=(2, 3))
    Mx, Mo = 0.1 * rng.normal(size=(3, nx)), 0.1 * rng.normal(size=(3, 16))
    Bu = 0.01 * rng.normal(size=(nx, 2))
    off = rng.normal(size=(1501, 16))
    phi = np.block([[ad + Bu @ Dk @ Mx, Bu @ Ck], [Bk @ Mx, Ak]])
    g0 = np.vstack([b0 + Bu @ Dk @ Mo, Bk @ Mo])
    g1 = np.vstack([b1, np.zeros((nc, 16))])
    dense, _ = step_dense(phi, g0, g1, off, np.zeros(nx + nc))
    X, _, S = step_modal_controlled(modal_form(ad), b0, b1, off, np.zeros(nx),
                                    (Ak, Bk, Ck, Dk, Mx, Mo, Bu))
    np.testing.assert_allclose(np.hstack([X, S]), dense, rtol=0,
                               atol=1e-9 * np.abs(dense).max())
    # with flange stops that act part of the time (the inline dead band)
    from railride.fmbs.linear_loop import Corrections

    gap = 1.5 * np.std(dense[:, :nx] @ Y.T)
    n = off.shape[0]
    _, _, _, bf = discretise_foh_zoh(A, np.zeros((nx, 0)), np.vstack([np.zeros((nx // 2, 4)),
                                                                        Y[:, :nx // 2].T]), STEP)
    corr = Corrections(Y, bf, np.full((n, 4), gap),
                       np.full((n, 4), -gap), 2.0, np.zeros((0, 3)), np.zeros(0), np.zeros(0))
    dense, f_dense = step_dense(phi, g0, g1, off, np.zeros(nx + nc), corr.padded(nc))
    assert np.all(np.isfinite(dense))
    X, f_fast, S = step_modal_controlled(modal_form(ad), b0, b1, off, np.zeros(nx),
                                         (Ak, Bk, Ck, Dk, Mx, Mo, Bu), corr)
    assert 0.02 < np.mean(np.any(f_dense != 0.0, axis=1)) < 0.95
    np.testing.assert_allclose(np.hstack([X, S]), dense, rtol=0,
                               atol=1e-9 * np.abs(dense).max())
    np.testing.assert_allclose(f_fast, f_dense, rtol=0, atol=1e-9 * np.abs(f_dense).max())


# ---- physics checks ---------------------------------------------------------------------------

def test_free_vehicle_energy_of_an_initial_disturbance_decays(vehicle, speed):
    # track still, no controller: a bounce and roll velocity of the car body at t = 0;
    # the mechanical energy 1/2 v'Mv + 1/2 q'Kq (K symmetrised; the creep terms make it
    # non-symmetric) dies out and never grows much above its start
    fm, lin, A, _ = _mechanical_system(vehicle, speed)
    n = lin.n
    ad, b0, b1, _ = discretise_foh_zoh(A, np.zeros((2 * n, 16)), np.zeros((2 * n, 0)), STEP)
    idx = fm.mbs.GetNodeODE2Index(fm.carbody.node_numbers[0])
    x0 = np.zeros(2 * n)
    x0[n + idx + 2], x0[n + idx + 3] = 0.05, 0.01
    Z, _ = step_dense(ad, b0, b1, np.zeros((3001, 16)), x0)
    ks = 0.5 * (lin.K + lin.K.T)
    q, v = Z[:, :n], Z[:, n:]
    energy = 0.5 * np.einsum("ij,jk,ik->i", v, lin.M, v) + 0.5 * np.einsum(
        "ij,jk,ik->i", q, ks, q)
    assert energy[0] > 0
    assert energy.max() < 1.05 * energy[0]
    assert energy[-1] < 1e-2 * energy[0]
    # the same through the run (perturbed initial state, track still)
    fm = FmbsVehicle(vehicle, speed, settings=_settings("linearised"))

    def kick(f):
        vel = np.zeros(f.mbs.systemData.ODE2Size())
        vel[idx + 2], vel[idx + 3] = 0.05, 0.01
        f.mbs.systemData.SetODE2Coordinates_t(vel)

    r = fm.run(RailInputs.zeros(3000, STEP), lead_in_s=0.0, perturb=kick)
    acc = np.abs(r["acc_centre"])
    assert acc[:500].max() > 0.05 and acc[-500:].max() < 0.05 * acc[:500].max()


def test_pulling_contact_is_flagged(vehicle, speed):
    # a 30 mm rail dip at 30 Hz unloads the wheels beyond their static load: the linear
    # contact would pull, the run warns and marks the run outside its validity
    wi = harmonic_inputs(vehicle, speed, 30.0, 0.03, 1.5, STEP)
    from railride.fmbs import simulate_inputs

    with pytest.warns(UserWarning, match="contact pulls") as record:
        r = simulate_inputs(vehicle, wi, lead_in_s=0.5, settings=_settings("linearised"))
    texts = [str(w.message) for w in record]
    # the lift is said once (the Y/Q and flange figures of a lifted wheel follow from it)
    assert sum("contact pulls" in t or "wheel lift" in t for t in texts) == 1
    assert r.metadata["min_wheel_load_n"] < 0.0
    assert not r.diagnostics.valid
    assert r.metadata["contact"]["lost"]


def test_diverging_run_is_a_solver_error_not_overflowing_signals(vehicle, speed):
    # what a multibody run reports as a failed time integration: signals of a run that has
    # grown beyond any physical motion end the linearised run with a SolverError, so a
    # sweep records the case as failed instead of taking spectra of overflowing values
    from railride.errors import SolverError
    from railride.fmbs import simulate_inputs

    wi = harmonic_inputs(vehicle, speed, 2.0, 0.001, 3.0, STEP)
    with pytest.raises(SolverError, match="diverged"):
        simulate_inputs(vehicle, wi, lead_in_s=0.5,
                        actuators=ActuatorInput(Runaway(STEP), "secondary"),
                        settings=_settings("linearised"))


def test_unknown_vehicle_formulation_is_refused():
    with pytest.raises(InputError, match="vehicle formulation"):
        SolverSettings(vehicle_formulation="modal")


# ---- against the multibody reference ----------------------------------------------------------

@pytest.mark.parametrize("flexible", [False, True], ids=["rigid", "flexible"])
def test_passive_vertical_wk_rms_equals_the_multibody_run(vehicle, basis, track, speed,
                                                          flexible):
    body = basis if flexible else False
    ref, _ = _wk(vehicle, body, track, speed, "multibody", channels=("vertical",))
    new, r = _wk(vehicle, body, track, speed, "linearised", channels=("vertical",))
    assert r.metadata["linearised"]["states"] > 150
    for p in POSITIONS:
        assert new[p] == pytest.approx(ref[p], rel=5e-3), p


def test_passive_four_channel_wk_rms_near_the_multibody_run(vehicle, basis, track, speed):
    # all four channels, flange contact included (16 % of the time on this track). The
    # stiff rods' force beyond its linear part (their s^2 / 2L length change) kept, as by
    # default: measured -0.15 / +0.26 / -0.74 %; dropped (linear rods): -1.2 / -0.2 / -1.4 %
    ref, r_ref = _wk(vehicle, basis, track, speed, "multibody")
    new, r = _wk(vehicle, basis, track, speed, "linearised")
    dev = _deviation(new, ref)
    assert max(abs(d) for d in dev.values()) < 1e-2, dev
    linear = simulate_track(vehicle, track, speed, duration_s=2.0, lead_in_s=1.0,
                            flexible=basis, settings=_settings("linearised",
                                                                linear_rod_terms=False))
    dev_linear = _deviation(ride_metrics(linear).rms_wk, ref)
    assert max(abs(d) for d in dev_linear.values()) < 0.02, dev_linear
    assert max(abs(d) for d in dev.values()) < max(abs(d) for d in dev_linear.values())
    # the flange contact is in the loop: same contact share as the multibody run
    assert r.metadata["flange_contact_share"] == pytest.approx(
        r_ref.metadata["flange_contact_share"], abs=0.02)
    assert r.metadata["flange_contact_share"] > 0.05


@pytest.mark.slow
def test_controlled_wk_rms_near_the_multibody_run(vehicle, basis, track, speed):
    # LQG active secondary at 1 kHz (the controller joins the sampled plant). Measured
    # when introduced: rigid car, vertical only, front / centre / rear -0.6 / -3.8 /
    # +0.6 % (the centre's Wk RMS is only 0.04 m/s^2 here: the 0.5 % bound is missed
    # there); flexible car, four channels, -1.2 / +1.7 / -1.7 %
    plant = ControlPlant.from_vehicle(vehicle, "active-secondary")
    ctrl = design_lqg(plant, 1.0, 1.0 / STEP)
    bounds = {False: {"front": 1e-2, "centre": 5e-2, "rear": 1e-2},
              True: {"front": 2.5e-2, "centre": 2.5e-2, "rear": 2.5e-2}}
    for body, channels in ((False, ("vertical",)), (basis, None)):
        bound = bounds[body is not False]
        out, rec = {}, {}
        for form in ("multibody", "linearised"):
            act = ActuatorInput(Controller(ctrl), "secondary")
            out[form], rec[form] = _wk(vehicle, body, track, speed, form, act, channels)
        f_ref, f_new = rec["multibody"]["force_s1"], rec["linearised"]["force_s1"]
        assert np.std(f_new) == pytest.approx(np.std(f_ref), rel=2e-2)
        dev = _deviation(out["linearised"], out["multibody"])
        assert all(abs(dev[p]) < bound[p] for p in POSITIONS), dev


@pytest.mark.slow
def test_semi_active_valve_never_pushes_and_matches_the_multibody_run(vehicle, track, speed):
    plant = ControlPlant.from_vehicle(vehicle, "semi-active-secondary")
    law = plant.semi_active
    ctrl = design_lqg(plant, 1.0, 1.0 / STEP)
    out, rec = {}, {}
    for form in ("multibody", "linearised"):
        act = ActuatorInput(Controller(ctrl), "secondary")
        out[form], rec[form] = _wk(vehicle, False, track, speed, form, act)
    r = rec["linearised"]
    c = np.vstack([r[f"damping_{d}"] for d in plant.devices])
    assert np.all((c >= law.d_min) & (c <= law.d_max))
    assert c.max() > 0.5 * law.d_max                       # the valve opens and closes
    assert device_force_summary(r)["non_dissipative_fraction"] == 0.0
    f, v = r["force_s1"], r["vrel_s1"]
    assert np.all(f * v >= 0.0) and np.max(np.abs(f)) > 100.0
    dev = _deviation(out["linearised"], out["multibody"])
    assert max(abs(d) for d in dev.values()) < 5e-3, dev
