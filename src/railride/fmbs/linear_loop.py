"""Fast stepping of a sampled linear system with the rail inputs and the flange stops.

``z[k+1] = Phi z[k] + G0 o[k] + G1 o[k+1] - B_f f[k]`` with ``f[k]`` the four flange
forces of the state at the step's start (dead band, :mod:`railride.fmbs.flange`). The
system is taken to modal coordinates (``Phi = V diag(lam) V^-1``, complex), so that a step
is an element-wise product instead of a dense matrix product; without flange contact a
whole stretch is one first-order recursion per mode (``scipy.signal.lfilter``). The modal
form is used only where ``V`` is well conditioned (:data:`MAX_CONDITION`); otherwise the
dense recursion runs. :func:`step_dense` is the reference the tests compare it with.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

MAX_CONDITION = 1.0e8
"""Largest condition number of the eigenvector matrix for the modal form [-]."""
CHUNK = 2000
"""Steps whose input terms are formed in one matrix product."""


def step_dense(phi, g0, g1, off, z0, flange=None):
    """The recursion with dense matrices; returns ``(Z, F)`` (states and flange forces)."""
    n_steps = off.shape[0] - 1
    Z = np.empty((n_steps + 1, phi.shape[0]))
    F = np.zeros((n_steps + 1, 4))
    z = np.array(z0, dtype=float)
    Z[0] = z
    for c0 in range(0, n_steps, CHUNK):
        c1 = min(n_steps, c0 + CHUNK)
        w = off[c0:c1] @ g0.T + off[c0 + 1:c1 + 1] @ g1.T
        for k in range(c0, c1):
            z = phi @ z + w[k - c0]
            if flange is not None:
                f = _flange_force(flange, Z[k], k)
                F[k] = f
                if f.any():
                    z -= flange[1] @ f
            Z[k + 1] = z
    if flange is not None:
        F[-1] = _flange_force(flange, Z[-1], n_steps)
    return Z, F


def _flange_force(flange, z, k):
    g_x, _b, up, low, k_f = flange
    g = g_x @ z
    return k_f * (np.maximum(g - up[k], 0.0) + np.minimum(g - low[k], 0.0))


def modal_form(phi: np.ndarray):
    """``(lam, V, V^-1)`` of ``phi``, or ``None`` if ``V`` is ill-conditioned (1-norm
    condition number above :data:`MAX_CONDITION`)."""
    lam, V = np.linalg.eig(phi)
    try:
        Vi = np.linalg.inv(V)
    except np.linalg.LinAlgError:
        return None
    if not np.linalg.norm(V, 1) * np.linalg.norm(Vi, 1) < MAX_CONDITION:
        return None
    return lam, V, Vi


def step_modal(modal, g0, g1, off, z0, flange=None):
    """The same recursion in modal coordinates (module docstring), ``modal`` from
    :func:`modal_form`."""
    lam, V, Vi = modal
    n_steps = off.shape[0] - 1
    nz = V.shape[0]
    h0, h1 = Vi @ g0, Vi @ g1
    Z = np.empty((n_steps + 1, nz))
    Z[0] = z0
    zm = Vi @ np.asarray(z0, dtype=float)
    buf = np.empty((CHUNK, nz), dtype=complex)          # modal states of one chunk
    F = np.zeros((n_steps + 1, 4))
    if flange is not None:
        g_x, b_f, up, low, k_f = flange
        gm = g_x @ V                       # contact-point lateral per modal coordinate
        bm = Vi @ b_f
    for c0 in range(0, n_steps, CHUNK):
        c1 = min(n_steps, c0 + CHUNK)
        m = c1 - c0
        w = off[c0:c1] @ h0.T + off[c0 + 1:c1 + 1] @ h1.T      # (steps, nz) complex
        if flange is None:
            # one first-order recursion per mode over the chunk, from its start state
            for j in range(nz):
                buf[:m, j], _ = lfilter([1.0], [1.0, -lam[j]], w[:, j], zi=[lam[j] * zm[j]])
        else:
            for k in range(c0, c1):
                g = (gm @ zm).real
                f = k_f * (np.maximum(g - up[k], 0.0) + np.minimum(g - low[k], 0.0))
                zm = lam * zm + w[k - c0]
                if f.any():
                    F[k] = f
                    zm -= bm @ f
                buf[k - c0] = zm
        zm = buf[m - 1].copy()
        Z[c0 + 1:c1 + 1] = (buf[:m] @ V.T).real
    if flange is not None:
        g = Z[-1] @ flange[0].T
        F[-1] = k_f * (np.maximum(g - up[-1], 0.0) + np.minimum(g - low[-1], 0.0))
    return Z, F
