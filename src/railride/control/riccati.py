"""Discrete algebraic Riccati equations of the LQG design, solved and checked.

:func:`solve_dare` returns the gain and solution of

    X = A'XA - (A'XB + S)(R + B'XB)^-1 (B'XA + S') + Q

for the sampled regulator and (by duality) the sampled Kalman filter of
:mod:`railride.control.lqg`. Two exact changes of variables keep the solvers' arithmetic
well scaled; neither changes ``X`` nor the residual of a given ``X``:

* input normalisation ``B_n = B L^-T``, ``S_n = S L^-T``, ``R_n = I`` with ``R = L L'``
  (:func:`input_normalisation`). For the Kalman filter the "inputs" are the measurements
  and this is their whitening: the car-body accelerometers' noise (1e-8 (m/s^2)^2/Hz)
  and the bogie accelerometers' (the track's feed-through, about 40 (m/s^2)^2/Hz) make
  ``R`` ill-conditioned (about 4e9), and the Schur methods, which carry ``R`` in their
  extended pencil, lost the FE-matched secondary filter
  (``tools/lqg_riccati_diagnostics.py``). Always applied.
* state balancing ``x = diag(t) x_b`` (:func:`balancing`): the FE design model's states
  span metres to kilonewtons; tried where the unbalanced problem fails.

The attempts of :data:`RICCATI_ATTEMPTS` run in turn, each refined by Newton (Hewer) steps
(:func:`newton_step`) while its residual (:func:`dare_residual`) exceeds
:data:`RICCATI_RTOL`; the first stabilising solution within the tolerance is used.
"""

from __future__ import annotations

import math
import warnings

import control as ct
import numpy as np
from scipy.linalg import matrix_balance, solve_discrete_lyapunov

from ..errors import DesignError

RICCATI_ATTEMPTS = ((False, "scipy"), (True, "scipy"), (True, "slycot"), (False, "slycot"))
"""(state balancing, python-control ``method``) of the solutions tried in turn, all on the
input-normalised problem: scipy's Schur method on the states as posed, then on the
balanced states, then SLICOT's ``sg02ad``."""
NEWTON_STEPS = 2
RICCATI_RTOL = 1e-8


def dare_residual(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray,
                  X: np.ndarray) -> float:
    """Relative residual of ``A'XA - X - (A'XB + S)(R + B'XB)^-1 (B'XA + S') + Q = 0`` [-]."""
    AXB = A.T @ X @ B + S
    quad = AXB @ np.linalg.solve(R + B.T @ X @ B, AXB.T)
    AXA = A.T @ X @ A
    res = AXA - X - quad + Q
    scale = (np.linalg.norm(AXA) + np.linalg.norm(X) + np.linalg.norm(quad)
             + np.linalg.norm(Q))
    return float(np.linalg.norm(res) / max(scale, np.finfo(float).tiny))


def input_normalisation(R: np.ndarray, what: str) -> np.ndarray:
    """Lower Cholesky factor ``L`` of the weight ``R = L L'`` (the inputs ``u = L^-T u_n``
    have the identity weight).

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


def balancing(A: np.ndarray) -> np.ndarray:
    """Diagonal state scaling ``t`` (``x = diag(t) x_b``) that balances ``A``'s rows and
    columns (LAPACK ``gebal`` via scipy, no permutation)."""
    _, (t, _) = matrix_balance(A, permute=False, separate=True)
    return np.asarray(t, dtype=float)


def _gain(A: np.ndarray, B: np.ndarray, R: np.ndarray, S: np.ndarray,
          X: np.ndarray) -> np.ndarray:
    return np.linalg.solve(R + B.T @ X @ B, B.T @ X @ A + S.T)


def newton_step(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray,
                X: np.ndarray) -> np.ndarray:
    """One Newton refinement of a DARE solution: with ``K = (R + B'XB)^-1 (B'XA + S')``
    and ``A_k = A - B K``, solve the Stein equation
    ``X+ = A_k' X+ A_k + Q + K'RK - S K - K'S'`` (Hewer, IEEE Trans. Automatic Control
    16(4), 1971, with the cross term)."""
    K = _gain(A, B, R, S, X)
    Ak = A - B @ K
    rhs = Q + K.T @ R @ K - S @ K - K.T @ S.T
    Xn = solve_discrete_lyapunov(Ak.T, 0.5 * (rhs + rhs.T))
    return 0.5 * (Xn + Xn.T)


def solve_dare(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray,
               what: str) -> tuple[np.ndarray, np.ndarray, float]:
    """Stabilising solution of the DARE (module docstring), its gain and residual.

    Parameters
    ----------
    A, B, Q, R, S
        Sampled state matrix, input matrix, state weight, input weight (positive definite)
        and cross weight.
    what
        Name of the equation for the error message.

    Returns
    -------
    G, X, residual
        Gain ``G = (R + B'XB)^-1 (B'XA + S')`` (``u = -G x`` makes ``A - B G`` stable),
        solution ``X`` and the relative residual of the problem as solved (balanced or
        not; the relative residual is not invariant under the state scaling).

    Raises
    ------
    DesignError
        No attempt reached a stabilising solution within :data:`RICCATI_RTOL`.
    """
    Lr = input_normalisation(R, what)
    Bn = np.linalg.solve(Lr, B.T).T              # B L^-T
    Sn = np.linalg.solve(Lr, S.T).T
    In = np.eye(R.shape[0])
    best = math.inf
    for balanced, method in RICCATI_ATTEMPTS:
        t = balancing(A) if balanced else np.ones(A.shape[0])
        Ab, Bb, Qb, Sb = A * t / t[:, None], Bn / t[:, None], Q * t * t[:, None], Sn * t[:, None]
        Qb = 0.5 * (Qb + Qb.T)
        try:
            with warnings.catch_warnings():   # accuracy is judged by the residual below
                warnings.simplefilter("ignore")
                X = ct.dare(Ab, Bb, Qb, In, S=Sb, method=method)[0]
            res = dare_residual(Ab, Bb, Qb, In, Sb, X)
            for _ in range(NEWTON_STEPS):
                if res < RICCATI_RTOL:
                    break
                X = newton_step(Ab, Bb, Qb, In, Sb, X)
                res = dare_residual(Ab, Bb, Qb, In, Sb, X)
        except (ValueError, np.linalg.LinAlgError, ArithmeticError, Warning):
            continue
        # the gain from X itself (slycot's returned gain was once wrong, docs/pitfalls.md)
        Gn = _gain(Ab, Bb, In, Sb, X)            # gain of the normalised inputs
        stabilising = (np.all(np.isfinite(Gn))
                       and np.abs(np.linalg.eigvals(Ab - Bb @ Gn)).max() < 1.0)
        if res < RICCATI_RTOL and stabilising:
            # u = L^-T u_n = -L^-T G_n x_b = -(L^-T G_n / t) x;  x_b' X_b x_b = x' X x
            return np.linalg.solve(Lr.T, Gn) / t, X / t[:, None] / t, res
        best = min(best, res)
    found = f"best {best:.2e}" if math.isfinite(best) else "every solver failed"
    raise DesignError(f"{what} Riccati equation: no solver reached a residual below "
                      f"{RICCATI_RTOL:g} ({found}); solution rejected")
