"""LQG controller of the seed's Section 3.1 (Eqs. 14-17, 22) for a mechatronic scheme.

Design models: the scheme's plant (bogie pitch cut from the secondary stage only where it
never reaches an accelerometer, as in the seed's Section 3.1 model;
:data:`railride.control.plant.BOGIE_PITCH_STATES`).
The regulator is designed, as in the seed (Eq. 10), on the model where the force acts
directly (``lag_in_regulator=False``); the Kalman filter on the model with the device lags
(``lag_in_estimator=True``), so it knows the applied force lags its command. (A regulator
that includes the lag minimises the LQR cost for white-noise inputs but did much worse
here on the coloured track input: for active-primary at SF = 1 it spent 3.5x the force RMS
for a smaller Wk reduction; see the study notes.)

The controller runs at ``fs_hz`` with its commands held (zero-order hold), so both halves
are synthesised on the exactly sampled design model (ZOH), for the same continuous-time
criteria as the seed's:

* LQR (Eq. 14-16): cost ``integral(y_t' Q y_t + u' R u) dt`` on the car-body accelerations
  ``y_t = Cz x + Dz u`` (front, centre, rear), ``Q = SF * q_acc * I3``, ``R = r_force * I``,
  integrated exactly over each interval with the command held (:func:`sampled_cost`, Van
  Loan's block exponential). The feed-through ``Dz`` gives the cross term (docs/pitfalls.md;
  zero with the lag in the regulator's state).
* Kalman filter (Eq. 17) on 5 accelerometers (3 car body, 2 bogie centres). The track
  inputs (z_w1..4, dz_w1..4) are the process noise, white with intensities
  ``process_noise_z`` [m^2/Hz] and ``process_noise_v`` [(m/s)^2/Hz]; the accelerometers
  add white noise ``measurement_noise`` [(m/s^2)^2/Hz]. Sampled as the plant is (track
  piecewise linear between its samples, :func:`sampled_estimator_model`), the track
  samples are a white sequence of covariance ``QN / h`` and the sensor noise ``RN / h``
  (the intensities over the interval ``h``; their ratio, hence the filter, as in the
  continuous Eq. 17). The track reaches the bogie accelerometers directly, so process and
  measurement noise are correlated (``S = G QN Hd'``). (A model whose samples average a
  white track over the interval instead lets the bogie positions drift between samples,
  which the track, smooth at 1 kHz, does not; on the FE-matched models that filter spent
  far more force for a smaller Wk reduction.)
* Controller: the current estimator (Franklin, Powell & Workman, Digital Control of
  Dynamic Systems): the command of sample k uses that sample's
  accelerations, ``r[k] = -K xhat[k|k]``; the one-step prediction is the controller's
  state and sees the command actually sent (after the semi-active clipping). With an
  estimator model where the command reaches a measurement directly
  (``lag_in_estimator=False``) the prediction form ``r[k] = -K xhat[k|k-1]`` is used.

No discretisation error is left in the controller: on its sampled design model the loop
has the observer's poles and those of the regulator gain on the model with the lag
(separation). The earlier design, the continuous LQG discretised with a ZOH, had observer
poles up to 750 Hz, above the 500 Hz Nyquist frequency at 1 kHz; on the FE-matched
secondary model the discretisation moved two lightly damped 28.7 Hz observer poles
(damping ratio 0.0013) into instability (``tools/lqg_riccati_diagnostics.py``). Both
Riccati solutions are checked by their residuals (:func:`railride.control.riccati.solve_dare`),
and the design is refused (:class:`railride.control.controller.DesignError`) unless the
regulator and the observer poles are inside the unit circle and the sampled loop on the
full 9-DOF plant is stable.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
from scipy.linalg import expm

from ._threads import blas_threads
from ..ninedof.simulate import foh_matrices
from .controller import ControllerMatrices, DesignError, check_stable, discretise_zoh
from .plant import CAR_BODY_ACCELERATIONS, ControlPlant
from .riccati import solve_dare

LQG_SENSORS = ("acc_front", "acc_centre", "acc_rear", "acc_bogie1", "acc_bogie2")

#: The in-band level of the seed's H-infinity noise weight W_n (Eq. 21, 1e-4 m/s^2 per
#: root hertz) as an accelerometer noise intensity [(m/s^2)^2/Hz]: the default of a bare
#: :class:`LqgSettings`. The validation and the 9-DOF study choose the level by the noise
#: rule instead (:mod:`railride.validation.lqg_noise`).
SEED_WN_NOISE = 1e-8


@dataclass(frozen=True)
class LqgSettings:
    """LQG weights and noise levels (defaults: seed Eq. 22 and the notes below).

    Attributes
    ----------
    q_acc : acceleration weight per position [1/(m/s^2)^2], seed 1e4 (times SF)
    r_force : force weight [1/N^2], seed 1e-4
    process_noise_z : intensity of the wheelset displacement inputs [m^2/Hz]; default: the
        FRA class 5 wheelset-input PSD at 1 Hz and 120 km/h (2.6e-5 m^2/Hz)
    process_noise_v : intensity of the wheelset velocity inputs [(m/s)^2/Hz]; default
        (2 pi 1 Hz)^2 times the above
    measurement_noise : accelerometer noise intensity the filter is designed for
        [(m/s^2)^2/Hz]; default :data:`SEED_WN_NOISE` (the validation and the study use
        the noise rule's level, :mod:`railride.validation.lqg_noise`)
    lag_in_regulator : LQR on the model with the device lags as states (else the seed's
        Eq. 10 form, force acting directly, with the cross term)
    lag_in_estimator : Kalman filter on the model with the device lags (it then knows the
        force lags the command it sent)
    """

    q_acc: float = 1e4
    r_force: float = 1e-4
    process_noise_z: float = 2.6e-5
    process_noise_v: float = 2.6e-5 * (2 * math.pi) ** 2
    measurement_noise: float = SEED_WN_NOISE
    lag_in_regulator: bool = False
    lag_in_estimator: bool = True

    def __post_init__(self) -> None:
        for name in ("q_acc", "r_force", "process_noise_z", "process_noise_v",
                     "measurement_noise"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise DesignError(f"LQG setting {name} = {value!r}: expected a positive number")


def track_fitted_settings(track_w: Any, **overrides: Any) -> LqgSettings:
    """LQG settings whose process noise is the wheelset input PSD of the track weights'
    fit at 1 Hz (displacement and velocity, :meth:`railride.control.weights.TrackWeights.psd_at`),
    the seed's weights and ``overrides``."""
    qz, qv = track_w.psd_at(1.0)
    return LqgSettings(process_noise_z=qz, process_noise_v=qv, **overrides)


def _van_loan(F: np.ndarray, W: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """``(e^(F h), integral_0^h e^(F's) W e^(F s) ds)`` by Van Loan's block exponential
    (IEEE Trans. Automatic Control 23(3), 1978); ``W`` is scaled to unit norm inside the
    exponential (the integral is linear in it)."""
    n = F.shape[0]
    c = float(np.abs(W).max()) or 1.0
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n], M[:n, n:], M[n:, n:] = -F.T * h, W / c * h, F * h
    E = expm(M)
    Phi = E[n:, n:]
    integral = Phi.T @ E[:n, n:] * c
    return Phi, 0.5 * (integral + integral.T)


def sampled_cost(A: np.ndarray, B: np.ndarray, Cz: np.ndarray, Dz: np.ndarray,
                 Q: np.ndarray, R: np.ndarray, h: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weights ``(Q1, N1, R1)`` of the sampled cost: over one interval of ``h`` [s] with
    ``u`` held, ``integral (z'Qz + u'Ru) dt = h (x'Q1 x + 2 x'N1 u + u'R1 u)`` for
    ``x' = Ax + Bu``, ``z = Cz x + Dz u`` (per unit time, so ``h -> 0`` gives the
    continuous weights ``Cz'Q Cz``, ``Cz'Q Dz``, ``R + Dz'Q Dz``)."""
    n, m = B.shape
    F = np.zeros((n + m, n + m))
    F[:n, :n], F[:n, n:] = A, B
    Czd = np.hstack([Cz, Dz])
    _, W = _van_loan(F, Czd.T @ Q @ Czd, h)
    W = W / h
    R1 = W[n:, n:] + R
    return W[:n, :n], W[:n, n:], 0.5 * (R1 + R1.T)


def sampled_estimator_model(A: np.ndarray, Bw: np.ndarray, Bu: np.ndarray, Cy: np.ndarray,
                            Hy: np.ndarray, h: float
                            ) -> tuple[np.ndarray, ...]:
    """The estimator's model sampled as the plant is (track inputs piecewise linear between
    samples, commands held; :meth:`railride.control.plant.ControlPlant.discretise`),
    in the state ``xt[k] = x[k] - Bw1 w[k]`` that makes the track samples ``w[k]`` enter
    both equations at the same index::

        xt[k+1] = Phi xt[k] + G w[k] + Gam u[k],   a[k] = Cy xt[k] + Hd w[k] (+ noise)

    Returns
    -------
    Phi, G, Gam, Bw1, Hd
        with ``G = Phi Bw1 + Bw0`` and ``Hd = Cy Bw1 + Hy`` (``x[k] = xt[k] + Bw1 w[k]``).
    """
    nw = Bw.shape[1]
    Phi, B0, B1 = foh_matrices(A, np.hstack([Bw, Bu]), h)
    Bw0, Bw1, Gam = B0[:, :nw], B1[:, :nw], B0[:, nw:] + B1[:, nw:]
    return Phi, Phi @ Bw1 + Bw0, Gam, Bw1, Cy @ Bw1 + Hy


def _design_model(plant: ControlPlant, lag_in_design: bool):
    """(A, Bw, Bu, C, Dw, Du) of the design model with the 5 accelerations as outputs."""
    m = plant.design_model(LQG_SENSORS)
    nw, nd = 8, plant.n_devices
    A, B, C, D = m.A, m.B, m.C, m.D
    if lag_in_design:
        return A, B[:, :nw], B[:, nw:], C, D[:, :nw], D[:, nw:], m.state_names
    n = A.shape[0] - nd                      # lag states are the last nd
    return (A[:n, :n], B[:n, :nw], A[:n, n:], C[:, :n], D[:, :nw], C[:, n:],
            m.state_names[:n])


def design_lqg(plant: ControlPlant, sf: float, fs_hz: float,
               settings: LqgSettings = LqgSettings()) -> ControllerMatrices:
    """Design the discrete LQG controller of a scheme at scaling factor ``sf``.

    Parameters
    ----------
    plant
        Scheme plant (its lag and, for semi-active schemes, its damper law).
    sf
        Scaling factor SF_LQG of Q (seed Eq. 22) [-].
    fs_hz
        Controller rate [Hz].
    settings
        Weights and noise levels.

    Returns
    -------
    ControllerMatrices
        Measurements ``acc_front, acc_centre, acc_rear, acc_bogie1, acc_bogie2`` (plus the
        device ``vrel`` for semi-active schemes); ``info`` records the Riccati residuals,
        the closed-loop spectral radius and the settings.

    Raises
    ------
    DesignError
        Bad SF or rate, a Riccati solution with a large residual, or an unstable loop.
    """
    with blas_threads(1):
        return _design_lqg(plant, sf, fs_hz, settings)


def _design_lqg(plant: ControlPlant, sf: float, fs_hz: float,
                settings: LqgSettings) -> ControllerMatrices:
    if not (math.isfinite(sf) and sf > 0):
        raise DesignError(f"LQG scaling factor SF = {sf!r}: expected a positive number")
    if not (math.isfinite(fs_hz) and fs_hz > 0):
        raise DesignError(f"LQG controller rate fs = {fs_hz!r} Hz: expected a positive number")
    if settings.lag_in_regulator and not settings.lag_in_estimator:
        raise DesignError("LQG settings: a regulator with the lag needs an estimator with it")
    nd, h = plant.n_devices, 1.0 / fs_hz
    what = f"LQG design for {plant.scheme} at SF = {sf:g}"
    # Regulator on the sampled model, for the continuous cost of Eq. 14.
    A, Bw, Bu, Cy, Hy, Dyu, states_r = _design_model(plant, settings.lag_in_regulator)
    iz = [LQG_SENSORS.index(s) for s in CAR_BODY_ACCELERATIONS]
    Q = sf * settings.q_acc * np.eye(3)
    R = settings.r_force * np.eye(nd)
    Q1, N1, R1 = sampled_cost(A, Bu, Cy[iz], Dyu[iz], Q, R, h)
    Phi_r, Gam_r = discretise_zoh(A, Bu, h)
    Kr, _, res_lqr = solve_dare(Phi_r, Gam_r, Q1, R1, N1, f"{what}: LQR")
    eig_reg = np.linalg.eigvals(Phi_r - Gam_r @ Kr)
    # Estimator model; the regulator gain acts on its states (zero on the lag states when
    # the regulator ignores the lag).
    A, Bw, Bu, Cy, Hy, Dyu, states = _design_model(plant, settings.lag_in_estimator)
    K = np.zeros((nd, len(states)))
    K[:, [states.index(n) for n in states_r]] = Kr
    # Kalman filter of the sampled model (track samples as white noise, commands held).
    QN = np.diag([settings.process_noise_z] * 4 + [settings.process_noise_v] * 4) / h
    RN = settings.measurement_noise * np.eye(len(LQG_SENSORS)) / h
    Phi, G, Gam, Bw1, Hd = sampled_estimator_model(A, Bw, Bu, Cy, Hy, h)
    Qd, Sd, Rd = G @ QN @ G.T, G @ QN @ Hd.T, Hd @ QN @ Hd.T + RN
    Lt, P, res_kf = solve_dare(Phi.T, Cy.T, 0.5 * (Qd + Qd.T), 0.5 * (Rd + Rd.T), Sd,
                               f"{what}: Kalman filter")
    Lp = Lt.T                                # (Phi P C' + Sd)(C P C' + Rd)^-1
    Ao = Phi - Lp @ Cy
    eig_obs = np.linalg.eigvals(Ao)
    if np.abs(eig_reg).max() >= 1.0 or np.abs(eig_obs).max() >= 1.0:
        raise DesignError(f"{what}: regulator or observer poles not inside the unit circle")
    current = not np.any(Dyu)
    if current:        # r[k] = -K xhat[k|k], xhat[k|k] = xp + M (a[k] - Cy xp)
        M = (P @ Cy.T + Bw1 @ QN @ Hd.T) @ np.linalg.inv(Cy @ P @ Cy.T + Rd)
        Ck, Dk, Buk = -K @ (np.eye(len(states)) - M @ Cy), -K @ M, Gam
    else:              # r[k] = -K xp (the command reaches a measurement directly)
        Ck, Dk, Buk = -K, np.zeros((nd, len(LQG_SENSORS))), Gam - Lp @ Dyu
    info = {
        "type": "lqg", "sf": float(sf), "settings": asdict(settings),
        "synthesis": "sampled design model (track first-order hold, commands held)",
        "estimator_form": "current" if current else "prediction",
        "estimator_states": list(states), "regulator_states": list(states_r),
        "riccati_residual_lqr": res_lqr, "riccati_residual_kf": res_kf,
        "regulator_slowest_damping_s": float(-np.log(np.abs(eig_reg).max()) / h),
        "observer_fastest_hz": float(np.abs(np.log(np.maximum(np.abs(eig_obs), 1e-300))
                                            + 1j * np.angle(eig_obs)).max() / (2 * math.pi * h)),
    }
    trial = ControllerMatrices(Ao, Lp, Buk, Ck, Dk, h, LQG_SENSORS, plant.devices,
                               plant.semi_active, {})
    info["spectral_radius"] = check_stable(plant.discretise(h), trial, what)
    return replace(trial, info=info)          # the record complete before it is frozen
