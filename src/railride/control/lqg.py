"""LQG controller of the seed's Section 3.1 (Eqs. 14-17, 22) for a mechatronic scheme.

Design models: the scheme's plant (bogie pitch cut from the secondary stage only where it
never reaches an accelerometer, as in the seed's Section 3.1 model;
:data:`railride.control.plant.BOGIE_PITCH_STATES`).
The
regulator is designed, as in the seed (Eq. 10), on the model where the force acts directly
(``lag_in_regulator=False``); the Kalman filter on the model with the device lags
(``lag_in_estimator=True``), so it knows the applied force lags its command. (A regulator
that includes the lag minimises the LQR cost for white-noise inputs but did much worse
here on the coloured track input: for active-primary at SF = 1 it spent 3.5x the force RMS
for a smaller Wk reduction; see the study notes.)

* LQR (Eq. 14-16): cost ``y_t' Q y_t + u' R u`` on the car-body accelerations
  ``y_t = Cz x + Dz u`` (front, centre, rear), ``Q = SF * q_acc * I3``, ``R = r_force * I``.
  Accelerations with a feed-through need the cross-term form (docs/pitfalls.md):
  ``Qx = Cz' Q Cz``, ``N = Cz' Q Dz``, ``R + Dz' Q Dz`` (with the lag in the regulator's
  state ``Dz = 0`` and ``N = 0``). Solved by ``ct.lqr(..., method='scipy')`` (the default slycot
  path returned wrong gains on this plant without a warning, docs/pitfalls.md).
* Kalman filter (Eq. 17) on 5 accelerometers (3 car body, 2 bogie centres). The track
  inputs (z_w1..4, dz_w1..4) are the process noise, white with intensities
  ``process_noise_z`` [m^2/Hz] and ``process_noise_v`` [(m/s)^2/Hz]; the accelerometers
  add white noise ``measurement_noise`` [(m/s^2)^2/Hz]. The track reaches the bogie
  accelerometers directly (``y = Cy x + Hy w + v``), so the filter needs the cross-covariance
  ``S = G QN Hy'`` and ``R_eff = RN + Hy QN Hy'``: ``ct.care(A', Cy', G QN G', R_eff, S,
  method='scipy')`` (``ct.lqe`` has no cross term).
* Discrete controller: the continuous observer-based controller, with inputs
  (accelerations, applied command), discretised exactly for inputs held over each interval
  (ZOH). It sees the command actually sent (after the semi-active clipping).

Both Riccati solutions are checked by their residuals, and the design is refused
(:class:`railride.control.controller.DesignError`) unless the continuous loop and the
sampled loop on the full 9-DOF plant are stable.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, replace

import control as ct
import numpy as np
from scipy.linalg import matrix_balance, solve_continuous_lyapunov

from ._threads import blas_threads
from .controller import ControllerMatrices, DesignError, check_stable, discretise_zoh
from .plant import CAR_BODY_ACCELERATIONS, ControlPlant

LQG_SENSORS = ("acc_front", "acc_centre", "acc_rear", "acc_bogie1", "acc_bogie2")
RICCATI_ATTEMPTS = ((False, "scipy"), (True, "scipy"), (True, "slycot"), (False, "slycot"))
"""(balanced, python-control ``method``) of the Riccati solutions tried in turn, all on the
input-normalised problem (:func:`_solve_care`): scipy's Schur method on the states as posed
first, then on the balanced states, then SLICOT's ``sg02ad``; each solution is refined by up to
:data:`NEWTON_STEPS` Newton steps while its residual exceeds the tolerance."""
NEWTON_STEPS = 2
RICCATI_RTOL = 1e-8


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
    measurement_noise : accelerometer noise intensity [(m/s^2)^2/Hz]; default (1e-4)^2,
        the in-band level of the seed's noise weight W_n (Eq. 21)
    lag_in_regulator : LQR on the model with the device lags as states (else the seed's
        Eq. 10 form, force acting directly, with the cross term)
    lag_in_estimator : Kalman filter on the model with the device lags (it then knows the
        force lags the command it sent)
    """

    q_acc: float = 1e4
    r_force: float = 1e-4
    process_noise_z: float = 2.6e-5
    process_noise_v: float = 2.6e-5 * (2 * math.pi) ** 2
    measurement_noise: float = 1e-8
    lag_in_regulator: bool = False
    lag_in_estimator: bool = True

    def __post_init__(self) -> None:
        for name in ("q_acc", "r_force", "process_noise_z", "process_noise_v",
                     "measurement_noise"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise DesignError(f"LQG setting {name} = {value!r}: expected a positive number")


def riccati_residual(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
                     S: np.ndarray, X: np.ndarray) -> float:
    """Relative residual of ``A'X + XA - (XB + S) R^-1 (B'X + S') + Q = 0`` [-]."""
    XB = X @ B + S
    quad = XB @ np.linalg.solve(R, XB.T)
    res = A.T @ X + X @ A - quad + Q
    scale = (np.linalg.norm(A.T @ X) * 2 + np.linalg.norm(quad) + np.linalg.norm(Q))
    return float(np.linalg.norm(res) / max(scale, np.finfo(float).tiny))


def _balancing(A: np.ndarray) -> np.ndarray:
    """Diagonal state scaling ``t`` (``x = diag(t) x_b``) that balances ``A``'s rows and
    columns (LAPACK ``gebal`` via scipy, no permutation)."""
    _, (t, _) = matrix_balance(A, permute=False, separate=True)
    return np.asarray(t, dtype=float)


def _newton_step(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray,
                 X: np.ndarray) -> np.ndarray:
    """One Newton (Kleinman) refinement of a CARE solution: with ``K = R^-1 (B'X + S')``
    and ``A_k = A - B K``, solve ``A_k' X+ + X+ A_k = -(Q + K'RK - S K - K'S')``
    (Kleinman, IEEE Trans. Automatic Control 13(1), 1968, with the cross term)."""
    K = np.linalg.solve(R, B.T @ X + S.T)
    Ak = A - B @ K
    rhs = Q + K.T @ R @ K - S @ K - K.T @ S.T
    Xn = solve_continuous_lyapunov(Ak.T, -rhs)
    return 0.5 * (Xn + Xn.T)


def _input_normalisation(R: np.ndarray, what: str) -> np.ndarray:
    """Lower Cholesky factor ``L`` of the weight ``R = L L'`` (input normalisation
    ``u = L^-T u_n`` makes the weight of ``u_n`` the identity).

    Raises
    ------
    DesignError
        ``R`` not positive definite.
    """
    try:
        return np.linalg.cholesky(0.5 * (R + R.T))
    except np.linalg.LinAlgError:
        raise DesignError(f"{what} Riccati equation: the input weight is not positive "
                          "definite") from None


def _solve_care(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray,
                what: str) -> tuple[np.ndarray, float]:
    """Gain ``G = R^-1 (B' X + S')`` of the stabilising solution of
    ``A'X + XA - (XB + S) R^-1 (B'X + S') + Q = 0``, and its relative residual.

    Two exact changes of variables keep the solvers' arithmetic well scaled; neither
    changes ``X`` nor the residual of a given ``X``:

    * input normalisation ``B_n = B L^-T``, ``S_n = S L^-T``, ``R_n = I`` with ``R = L L'``
      (:func:`_input_normalisation`). For the Kalman filter the "inputs" are the
      measurements and this is their whitening: the car-body accelerometers' noise
      (1e-8 (m/s^2)^2/Hz) and the bogie accelerometers' (the track's feed-through, about
      40 (m/s^2)^2/Hz) make ``R`` ill-conditioned (about 4e9), and the Schur methods,
      which carry ``R`` in their extended pencil, lost the FE-matched secondary filter
      (``tools/lqg_riccati_diagnostics.py``). Always applied.
    * state balancing ``x = diag(t) x_b`` (:func:`_balancing`): the FE design model's states
      span metres to kilonewtons; tried where the unbalanced problem fails.

    The attempts of :data:`RICCATI_ATTEMPTS` run in turn (each refined by Newton steps,
    :func:`_newton_step`) and the first stabilising solution whose residual is below
    :data:`RICCATI_RTOL` is used. The residual is that of the problem as solved (balanced
    or not); the relative residual is not invariant under the state scaling.
    """
    Lr = _input_normalisation(R, what)
    Bn = np.linalg.solve(Lr, B.T).T              # B L^-T
    Sn = np.linalg.solve(Lr, S.T).T
    In = np.eye(R.shape[0])
    best = math.inf
    for balanced, method in RICCATI_ATTEMPTS:
        t = _balancing(A) if balanced else np.ones(A.shape[0])
        Ab, Bb, Qb, Sb = A * t / t[:, None], Bn / t[:, None], Q * t * t[:, None], Sn * t[:, None]
        Qb = 0.5 * (Qb + Qb.T)
        try:
            with warnings.catch_warnings():   # accuracy is judged by the residual below
                warnings.simplefilter("ignore")
                X = ct.care(Ab, Bb, Qb, In, S=Sb, method=method)[0]
        except (ValueError, np.linalg.LinAlgError, ArithmeticError, Warning):
            continue
        res = riccati_residual(Ab, Bb, Qb, In, Sb, X)
        for _ in range(NEWTON_STEPS):
            if res < RICCATI_RTOL:
                break
            X = _newton_step(Ab, Bb, Qb, In, Sb, X)
            res = riccati_residual(Ab, Bb, Qb, In, Sb, X)
        # the gain from X itself (slycot's returned gain was once wrong, docs/pitfalls.md)
        Gn = Bb.T @ X + Sb.T                     # gain of the normalised inputs
        stabilising = np.all(np.isfinite(Gn)) and np.linalg.eigvals(Ab - Bb @ Gn).real.max() < 0
        if res < RICCATI_RTOL and stabilising:
            # u = L^-T u_n = -L^-T G_n x_b = -(L^-T G_n / t) x
            return np.linalg.solve(Lr.T, Gn) / t, res
        best = min(best, res)
    found = f"best {best:.2e}" if math.isfinite(best) else "every solver failed"
    raise DesignError(f"{what} Riccati equation: no solver reached a residual below "
                      f"{RICCATI_RTOL:g} ({found}); solution rejected")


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
        Bad SF, a Riccati solution with a large residual, or an unstable loop.
    """
    with blas_threads(1):
        return _design_lqg(plant, sf, fs_hz, settings)


def _design_lqg(plant: ControlPlant, sf: float, fs_hz: float,
                settings: LqgSettings) -> ControllerMatrices:
    if not (math.isfinite(sf) and sf > 0):
        raise DesignError(f"LQG scaling factor SF = {sf!r}: expected a positive number")
    if settings.lag_in_regulator and not settings.lag_in_estimator:
        raise DesignError("LQG settings: a regulator with the lag needs an estimator with it")
    nd = plant.n_devices
    # Regulator
    A, Bw, Bu, Cy, Hy, Dyu, states_r = _design_model(plant, settings.lag_in_regulator)
    iz = [LQG_SENSORS.index(s) for s in CAR_BODY_ACCELERATIONS]
    Cz, Dz = Cy[iz], Dyu[iz]
    Q = sf * settings.q_acc * np.eye(3)
    R = settings.r_force * np.eye(nd)
    Qx = Cz.T @ Q @ Cz
    Qx = 0.5 * (Qx + Qx.T)
    N = Cz.T @ Q @ Dz
    Rx = R + Dz.T @ Q @ Dz
    Rx = 0.5 * (Rx + Rx.T)
    Kr, res_lqr = _solve_care(A, Bu, Qx, Rx, N, f"LQG design for {plant.scheme} at SF = "
                              f"{sf:g}: LQR")
    eig_reg = np.linalg.eigvals(A - Bu @ Kr)
    # Estimator model; the regulator gain acts on its states (zero on the lag states when
    # the regulator ignores the lag).
    A, Bw, Bu, Cy, Hy, Dyu, states = _design_model(plant, settings.lag_in_estimator)
    K = np.zeros((nd, len(states)))
    K[:, [states.index(n) for n in states_r]] = Kr
    # Kalman filter: dual Riccati equation with the process/measurement cross-covariance.
    QN = np.diag([settings.process_noise_z] * 4 + [settings.process_noise_v] * 4)
    RN = settings.measurement_noise * np.eye(len(LQG_SENSORS))
    W = Bw @ QN @ Bw.T
    Reff = RN + Hy @ QN @ Hy.T
    S = Bw @ QN @ Hy.T
    Lt, res_kf = _solve_care(A.T, Cy.T, 0.5 * (W + W.T), 0.5 * (Reff + Reff.T), S,
                             f"LQG design for {plant.scheme} at SF = {sf:g}: Kalman filter")
    what = f"LQG design for {plant.scheme} at SF = {sf:g}"
    L = Lt.T
    Ao = A - L @ Cy
    eig_obs = np.linalg.eigvals(Ao)
    if eig_reg.real.max() >= 0 or eig_obs.real.max() >= 0:
        raise DesignError(f"{what}: regulator or observer poles not in the left half plane")
    # Continuous controller: inputs [a (5), u_applied (nd)], output r = -K xhat.
    Bc = np.hstack([L, Bu - L @ Dyu])
    Phi, Gam = discretise_zoh(Ao, Bc, 1.0 / fs_hz)
    info = {
        "type": "lqg", "sf": float(sf), "settings": asdict(settings),
        "estimator_states": list(states), "regulator_states": list(states_r),
        "riccati_residual_lqr": res_lqr, "riccati_residual_kf": res_kf,
        "regulator_slowest_damping_s": float(-eig_reg.real.max()),
        "observer_fastest_hz": float(np.abs(eig_obs).max() / (2 * math.pi)),
    }
    trial = ControllerMatrices(Phi, Gam[:, :5], Gam[:, 5:], -K, np.zeros((nd, 5)),
                               1.0 / fs_hz, LQG_SENSORS, plant.devices, plant.semi_active, {})
    # Continuous loop on the full plant (clipping bypassed), then the sampled loop.
    _check_continuous(plant, Ao, Bc, -K, what)
    info["spectral_radius"] = check_stable(plant.discretise(1.0 / fs_hz), trial, what)
    return replace(trial, info=info)          # the record complete before it is frozen


def _check_continuous(plant: ControlPlant, Ak: np.ndarray, Bk: np.ndarray, Ck: np.ndarray,
                      what: str) -> None:
    s = plant.system
    nw = 8
    rows = s.output_index(list(LQG_SENSORS))
    Ca = s.C[rows]
    Bu = s.B[:, nw:]
    # controller state equation with u_applied = r = Ck xk
    Akk = Ak + Bk[:, 5:] @ Ck
    Acl = np.block([[s.A, Bu @ Ck], [Bk[:, :5] @ Ca, Akk]])
    if np.linalg.eigvals(Acl).real.max() >= 0:
        raise DesignError(f"{what}: continuous closed loop on the 9-DOF plant is unstable")
