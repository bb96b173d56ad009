"""Diagnose the LQG design's Riccati equations and sampled loop on each design model.

For the beam and FE-matched models, secondary and primary stage, at SF = 1 with the
validation's process noise (fitted to its FRA 5 record, seed 1, 120 km/h, 1 kHz), prints
JSON with

* the conditioning: sizes, cond(A), the measurement-noise intensity ``R_eff`` of the
  Kalman filter (its eigenvalues and condition number);
* the continuous Kalman filter's CARE (the design before the sampled synthesis): each
  solver attempt on the problem as posed and on the input-normalised (whitened) one, with
  its outcome (error or relative residual);
* its Hamiltonian (normalised, balanced): the smallest |Re| of its eigenvalues and the
  largest modulus (an eigenvalue on or near the imaginary axis would make the equation
  singular);
* PBH tests of the design model's bogie-pitch modes and its least damped modes: the
  smallest singular value of ``[A - lambda I; C]`` (sensors) and of
  ``[A - lambda I, G QN^1/2]`` (track noise), rows/columns scaled to unit norm;
* the continuous observer's fastest and least damped poles, the spectral radius of the
  sampled loop of that continuous LQG discretised with a ZOH (the earlier controller), with
  the frequency of its largest eigenvalue, and the spectral radius and least damped
  observer poles of the sampled synthesis (:func:`railride.control.design_lqg`, or its
  refusal).

Run: ``python tools/lqg_riccati_diagnostics.py [--sf 1]``
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import warnings

import control as ct
import numpy as np

from railride.control import ControlPlant, LqgSettings, design_lqg
from railride.control.controller import ControllerMatrices, closed_loop, discretise_zoh
from railride.control.lqg import LQG_SENSORS, SEED_WN_NOISE, _design_model
from railride.control.riccati import balancing
from railride.errors import DesignError
from railride.validation.scheme_controller import design_scheme_controller
from railride.vehicle import load_vehicle

FS = 1000.0
ATTEMPTS = ((False, "scipy"), (True, "scipy"), (True, "slycot"), (False, "slycot"))


def _care(A, B, Q, R, S, balanced, method):
    """X of the CARE (python-control), optionally on balanced states; its residual."""
    t = balancing(A) if balanced else np.ones(A.shape[0])
    Ab, Bb, Qb, Sb = A * t / t[:, None], B / t[:, None], Q * t * t[:, None], S * t[:, None]
    Qb = 0.5 * (Qb + Qb.T)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        X = ct.care(Ab, Bb, Qb, R, S=Sb, method=method)[0]
    XB = X @ Bb + Sb
    quad = XB @ np.linalg.solve(R, XB.T)
    res = Ab.T @ X + X @ Ab - quad + Qb
    scale = 2 * np.linalg.norm(Ab.T @ X) + np.linalg.norm(quad) + np.linalg.norm(Qb)
    G = np.linalg.solve(R, Bb.T @ X + Sb.T) / t
    return G, float(np.linalg.norm(res) / scale)


def _attempts(A, B, Q, R, S):
    out, gain = {}, None
    for balanced, method in ATTEMPTS:
        key = f"{'balanced' if balanced else 'as posed'} {method}"
        try:
            G, res = _care(A, B, Q, R, S, balanced, method)
            out[key] = f"residual {res:.2e}"
            if gain is None and res < 1e-8:
                gain = G
        except Exception as exc:                     # report every failure by its type
            out[key] = f"{type(exc).__name__}: {str(exc).splitlines()[0][:70]}"
    return out, gain


def _pbh(A, M, lam, side):
    n = A.shape[0]
    An = A - lam * np.eye(n)
    s = np.linalg.norm(An, 2)
    if side == "rows":                                # observability: [A - lam I; C]
        Mn = M / np.linalg.norm(M, axis=1, keepdims=True) * s
        mat = np.vstack([An, Mn])
    else:                                             # reachability: [A - lam I, B]
        Mn = M / np.maximum(np.linalg.norm(M, axis=0, keepdims=True), 1e-300) * s
        mat = np.hstack([An, Mn])
    return float(np.linalg.svd(mat, compute_uv=False)[-1] / s)


def _case(vehicle, scheme, carbody, settings, sf):
    plant = ControlPlant.from_vehicle(vehicle, scheme, carbody=carbody)
    A, Bw, Bu, Cy, Hy, Dyu, states = _design_model(plant, True)
    QN = np.diag([settings.process_noise_z] * 4 + [settings.process_noise_v] * 4)
    RN = settings.measurement_noise * np.eye(len(LQG_SENSORS))
    W = Bw @ QN @ Bw.T
    W = 0.5 * (W + W.T)
    Reff = RN + Hy @ QN @ Hy.T
    Reff = 0.5 * (Reff + Reff.T)
    S = Bw @ QN @ Hy.T
    rec = {"states": len(states), "cond_A": float(np.linalg.cond(A)),
           "R_eff_eigenvalues": np.linalg.eigvalsh(Reff).tolist(),
           "cond_R_eff": float(np.linalg.cond(Reff))}
    raw, _ = _attempts(A.T, Cy.T, W, Reff, S)
    Lc = np.linalg.cholesky(Reff)
    Cn, Sn = np.linalg.solve(Lc, Cy), np.linalg.solve(Lc, S.T).T
    white, Gn = _attempts(A.T, Cn.T, W, np.eye(len(LQG_SENSORS)), Sn)
    rec["continuous_kf_care"] = {"as posed": raw, "input-normalised": white}
    # Hamiltonian of the normalised filter problem on balanced states
    t = balancing(A.T)
    Af = (A.T - Cn.T @ Sn.T) * t / t[:, None]
    Bf = Cn.T / t[:, None]
    Qf = (W - Sn @ Sn.T) * t * t[:, None]
    H = np.block([[Af, -Bf @ Bf.T], [-Qf, -Af.T]])
    eh = np.linalg.eigvals(H)
    rec["hamiltonian"] = {"min_abs_real": float(np.abs(eh.real).min()),
                          "max_modulus": float(np.abs(eh).max())}
    # PBH tests of bogie pitch and of the least damped modes
    ev, V = np.linalg.eig(A)
    Gn_noise = Bw @ np.sqrt(QN)
    pitch = [states.index(n) for n in ("theta_t1", "theta_t2", "dtheta_t1", "dtheta_t2")
             if n in states]
    zeta = -ev.real / np.abs(ev)
    modes = []
    for i in np.argsort(zeta):
        if ev[i].imag < 0:
            continue
        v = np.abs(V[:, i]) / np.abs(V[:, i]).max()
        pitchy = bool(pitch) and float(v[pitch].max()) > 0.3
        if pitchy or len([m for m in modes if not m["bogie_pitch"]]) < 4:
            top = [states[k] for k in np.argsort(-np.abs(V[:, i]))[:3]]
            modes.append({"eigenvalue": [float(ev[i].real), float(ev[i].imag)],
                          "f_hz": float(abs(ev[i]) / (2 * math.pi)), "zeta": float(zeta[i]),
                          "bogie_pitch": pitchy, "states": top,
                          "pbh_sensors": _pbh(A, Cy, ev[i], "rows"),
                          "pbh_noise": _pbh(A, Gn_noise, ev[i], "cols")})
    rec["modes"] = modes
    # continuous LQG (earlier design) and its ZOH emulation
    Ar, _, Bur, Cyr, _, Dyr, states_r = _design_model(plant, False)
    Q = sf * settings.q_acc * np.eye(3)
    R = settings.r_force * np.eye(plant.n_devices)
    Qx = Cyr[:3].T @ Q @ Cyr[:3]
    Kr = ct.lqr(Ar, Bur, 0.5 * (Qx + Qx.T), R + Dyr[:3].T @ Q @ Dyr[:3],
                Cyr[:3].T @ Q @ Dyr[:3], method="scipy")[0]
    K = np.zeros((plant.n_devices, len(states)))
    K[:, [states.index(n) for n in states_r]] = Kr
    if Gn is not None:
        L = (np.linalg.solve(Lc.T, Gn)).T            # back to the measurements' units
        Ao = A - L @ Cy
        eo = np.linalg.eigvals(Ao)
        zo = -eo.real / np.abs(eo)
        k = [i for i in np.argsort(zo) if eo[i].imag >= 0][:2]
        Phi, Gam = discretise_zoh(Ao, np.hstack([L, Bu - L @ Dyu]), 1 / FS)
        emu = ControllerMatrices(Phi, Gam[:, :5], Gam[:, 5:], -K, np.zeros((plant.n_devices, 5)),
                                 1 / FS, LQG_SENSORS, plant.devices, None, {})

        ed = np.linalg.eigvals(closed_loop(plant.discretise(1 / FS), emu)[0])
        j = int(np.argmax(np.abs(ed)))
        rec["continuous_observer"] = {
            "fastest_hz": float(np.abs(eo).max() / (2 * math.pi)),
            "least_damped": [{"f_hz": float(abs(eo[i]) / (2 * math.pi)),
                              "zeta": float(zo[i])} for i in k]}
        rec["zoh_emulation_spectral_radius"] = float(np.abs(ed[j]))
        rec["zoh_emulation_largest_eigenvalue_hz"] = float(
            abs(np.angle(ed[j])) * FS / (2 * math.pi))
    try:
        c = design_lqg(plant, sf, FS, settings)
        rec["sampled_synthesis_spectral_radius"] = c.info["spectral_radius"]
        rec["sampled_synthesis_residuals"] = [c.info["riccati_residual_lqr"],
                                              c.info["riccati_residual_kf"]]
        zs = np.log(np.linalg.eigvals(c.A).astype(complex)) * FS   # observer poles [1/s]
        zz = -zs.real / np.abs(zs)
        rec["sampled_synthesis_observer_least_damped"] = [
            {"f_hz": float(abs(zs[i]) / (2 * math.pi)), "zeta": float(zz[i])}
            for i in [i for i in np.argsort(zz) if zs[i].imag > 0][:2]]
    except DesignError as exc:
        rec["sampled_synthesis_refused"] = str(exc)
    return rec


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sf", type=float, default=1.0)
    args = ap.parse_args()
    vehicle = load_vehicle()
    sc = design_scheme_controller(vehicle, "active-primary", controller="lqg", sf=args.sf)
    # the diagnosis is of the filter at the seed's W_n level (the validation's default noise
    # now comes from the noise rule, railride.validation.lqg_noise)
    settings = dataclasses.replace(LqgSettings(**sc.matrices.info["settings"]),
                                   measurement_noise=SEED_WN_NOISE)
    out = {"sf": args.sf, "process_noise": [settings.process_noise_z,
                                            settings.process_noise_v]}
    for carbody in ("beam", "fe"):
        for scheme in ("active-secondary", "active-primary"):
            out[f"{carbody} {scheme}"] = _case(vehicle, scheme, carbody, settings, args.sf)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
