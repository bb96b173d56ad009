"""Fast stepping of a sampled linear system with the rail inputs and the few nonlinear
elements the linearisation keeps.

``z[k+1] = Phi z[k] + G0 o[k] + G1 o[k+1] + B_c f(Y_c z[k], k)`` with ``f`` the forces of
:class:`Corrections` evaluated on the state at the step's start and held over the step
(ZOH): the flange stops (dead band, :mod:`railride.fmbs.flange`) and the second-order
length change of the stiff rods (:mod:`railride.fmbs.linear_system`). The system is taken
to modal coordinates (``Phi = V diag(lam) V^-1``, complex), so that a step is an
element-wise product instead of a dense matrix product; without corrections a whole
stretch is one first-order recursion per mode (``scipy.signal.lfilter``). The modal form is
used only where ``V`` is well conditioned (:data:`MAX_CONDITION`); otherwise the dense
recursion runs. :func:`step_dense` is the reference the tests compare it with.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

MAX_CONDITION = 1.0e8
"""Largest condition number of the eigenvector matrix for the modal form [-]."""
CHUNK = 2000
"""Steps whose input terms are formed in one matrix product."""


@dataclass(frozen=True)
class Corrections:
    """Nonlinear forces held over each step: ``f = forces(Y z, k)``, entering as ``B f``.

    Attributes
    ----------
    rows : ``Y``, ``(4 + 3 n_r, nz)``: contact-point lateral displacement of the four
        wheelsets [m], then the relative displacement of each rod's ends [m]
    cols : ``B``, ``(nz, 4 + 3 n_r)``: state change over a step per unit force held over
        it (flange force against the displacement, rod end force)
    up, low : flange stop positions relative to the static state, ``(n_steps + 1, 4)`` [m]
    k_f : flange stiffness [N/m]
    axis : unit axis of each rod at the static state, ``(n_r, 3)``
    k_over_2l : ``k / (2 L)`` of each rod [N/m^2]
    accel : ``M^-1 G``, ``(n, 4 + 3 n_r)``: generalised acceleration per unit force (the
        forces' share of the sensors' acceleration readings), or None
    """

    rows: np.ndarray
    cols: np.ndarray
    up: np.ndarray
    low: np.ndarray
    k_f: float
    axis: np.ndarray
    k_over_2l: np.ndarray
    accel: np.ndarray | None = None

    def padded(self, n_extra: int) -> "Corrections":
        """The same with ``n_extra`` further states (a controller's) that it does not touch."""
        m = self.rows.shape[0]
        return Corrections(np.hstack([self.rows, np.zeros((m, n_extra))]),
                           np.vstack([self.cols, np.zeros((n_extra, m))]), self.up, self.low,
                           self.k_f, self.axis, self.k_over_2l, self.accel)

    def __post_init__(self) -> None:
        # each rod's end force is a quadratic form of its d: rod_c = d' Q_c d with
        # Q_c = (k / 2L) (3 a_c a a' - a_c I - a e_c' - e_c a'); evaluated as one matrix
        # product with the six products d_p d_q (p <= q) of every rod
        n_r = self.axis.shape[0]
        pairs = [(p, q) for p in range(3) for q in range(p, 3)]
        i1 = np.array([3 * i + p for i in range(n_r) for p, _ in pairs], dtype=int)
        i2 = np.array([3 * i + q for i in range(n_r) for _, q in pairs], dtype=int)
        hs = np.zeros((3 * n_r, 6 * n_r))
        eye = np.eye(3)
        for i in range(n_r):
            a = self.axis[i]
            for c in range(3):
                qc = self.k_over_2l[i] * (3 * a[c] * np.outer(a, a) - a[c] * eye
                                          - np.outer(a, eye[c]) - np.outer(eye[c], a))
                for j, (p, q) in enumerate(pairs):
                    hs[3 * i + c, 6 * i + j] = qc[p, q] if p == q else 2 * qc[p, q]
        object.__setattr__(self, "_i1", i1)
        object.__setattr__(self, "_i2", i2)
        object.__setattr__(self, "_hs", hs)

    def forces(self, y: np.ndarray, k: int) -> np.ndarray:
        """Forces for the readings ``y = Y z`` at step ``k``: the flange forces (positive on
        the left flange, acting against the displacement) and each rod's end force of the
        cubic term of its energy ``(k / 2L) (a . d) |d_perp|^2``,
        ``-(k / 2L) (|d_perp|^2 a + 2 (a . d) d_perp)``."""
        out = np.empty(y.size)
        g = y[:4]
        out[:4] = self.k_f * (np.minimum(np.maximum(g, self.low[k]), self.up[k]) - g)
        if y.size > 4:
            d = y[4:]
            out[4:] = self._hs @ (d[self._i1] * d[self._i2])
        return out


LOOKAHEAD = 64
"""Steps stepped at once (a parallel prefix scan over all modes) while no flange acts."""
SETTLE = 32
"""Steps without flange force after which the stepping looks ahead again."""


def _scan(lam: np.ndarray, z: np.ndarray, w: np.ndarray, powers: np.ndarray) -> np.ndarray:
    """``z[j + 1] = lam z[j] + w[j]`` for the rows of ``w`` from ``z[0] = z``: the states
    ``z[1..L]``, by a prefix scan (``log2 L`` vectorised passes, only powers ``|lam| <= 1``
    of the eigenvalues); ``powers[j] = lam^(j + 1)``."""
    acc = w.copy()
    p = lam
    s = 1
    n = acc.shape[0]
    while s < n:
        acc[s:] += p * acc[:-s]
        p = p * p
        s *= 2
    return acc + powers[:n] * z


def _flange_chunk(lam, zm, w, buf, F, ym, bm, corr, c0):
    """One chunk with the flange stops only: looks ahead :data:`LOOKAHEAD` steps at a
    time without flange force and keeps the steps before the first contact; from there on
    steps one at a time until no flange has acted for :data:`SETTLE` steps."""
    m = w.shape[0]
    powers = lam[None, :] ** np.arange(1, LOOKAHEAD + 1)[:, None]
    up, low, k_f = corr.up, corr.low, corr.k_f
    j = 0
    while j < m:
        n = min(LOOKAHEAD, m - j)
        ahead = _scan(lam, zm, w[j:j + n], powers)
        start = np.vstack([zm[None, :], ahead[:-1]])          # states at the step starts
        g = (start @ ym.T).real
        k = c0 + j
        hit = np.flatnonzero(np.any((g > up[k:k + n]) | (g < low[k:k + n]), axis=1))
        free = n if hit.size == 0 else int(hit[0])
        buf[j:j + free] = ahead[:free]
        if free:
            zm = ahead[free - 1]
        j += free
        quiet = 0
        while j < m and quiet < SETTLE and free < n:
            k = c0 + j
            gk = (ym @ zm).real
            f = k_f * (np.minimum(np.maximum(gk, low[k]), up[k]) - gk)
            zm = lam * zm + w[j]
            if f.any():
                F[k] = f
                zm = zm + bm @ f
                quiet = 0
            else:
                quiet += 1
            buf[j] = zm
            j += 1


def step_dense(phi, g0, g1, off, z0, corr: Corrections | None = None):
    """The recursion with dense matrices; returns ``(Z, F)``, the states and the forces of
    the corrections at every step (``F`` with zero columns without corrections)."""
    n_steps = off.shape[0] - 1
    Z = np.empty((n_steps + 1, phi.shape[0]))
    F = np.zeros((n_steps + 1, 0 if corr is None else corr.rows.shape[0]))
    z = np.array(z0, dtype=float)
    Z[0] = z
    for c0 in range(0, n_steps, CHUNK):
        c1 = min(n_steps, c0 + CHUNK)
        w = off[c0:c1] @ g0.T + off[c0 + 1:c1 + 1] @ g1.T
        for k in range(c0, c1):
            if corr is not None:
                f = corr.forces(corr.rows @ z, k)
                F[k] = f
                z = phi @ z + w[k - c0] + corr.cols @ f
            else:
                z = phi @ z + w[k - c0]
            Z[k + 1] = z
    if corr is not None:
        F[-1] = corr.forces(corr.rows @ z, n_steps)
    return Z, F


def modal_form(phi: np.ndarray):
    """``(lam, W, U)`` of ``phi``, or ``None`` if its eigenvector matrix ``V`` is
    ill-conditioned (1-norm condition number above :data:`MAX_CONDITION`).

    Only one eigenvalue of each complex-conjugate pair is kept (with the real ones): a real
    state is ``x = Re(W z)`` with ``W`` the kept columns of ``V``, doubled for the pairs,
    and ``z = U x`` the kept rows of ``V^-1`` (the conjugate modes carry the conjugate
    coordinates), which halves the work of every step and of the conversion back.
    """
    lam, V = np.linalg.eig(phi)
    try:
        Vi = np.linalg.inv(V)
    except np.linalg.LinAlgError:
        return None
    if not np.linalg.norm(V, 1) * np.linalg.norm(Vi, 1) < MAX_CONDITION:
        return None
    keep = lam.imag >= 0.0
    weight = np.where(lam.imag > 0.0, 2.0, 1.0)[keep]
    return lam[keep], V[:, keep] * weight, Vi[keep]


def step_modal(modal, g0, g1, off, z0, corr: Corrections | None = None):
    """The same recursion in modal coordinates (module docstring), ``modal`` from
    :func:`modal_form`."""
    lam, V, Vi = modal
    n_steps = off.shape[0] - 1
    nx, nz = V.shape
    h0, h1 = Vi @ g0, Vi @ g1
    Z = np.empty((n_steps + 1, nx))
    Z[0] = z0
    zm = Vi @ np.asarray(z0, dtype=float)
    buf = np.empty((CHUNK, nz), dtype=complex)          # modal states of one chunk
    F = np.zeros((n_steps + 1, 0 if corr is None else corr.rows.shape[0]))
    if corr is not None:
        ym, bm = corr.rows @ V, Vi @ corr.cols
    for c0 in range(0, n_steps, CHUNK):
        c1 = min(n_steps, c0 + CHUNK)
        m = c1 - c0
        w = off[c0:c1] @ h0.T + off[c0 + 1:c1 + 1] @ h1.T      # (steps, nz) complex
        if corr is None:
            # one first-order recursion per mode over the chunk, from its start state
            for j in range(nz):
                buf[:m, j], _ = lfilter([1.0], [1.0, -lam[j]], w[:, j], zi=[lam[j] * zm[j]])
        elif corr.rows.shape[0] == 4:
            _flange_chunk(lam, zm, w, buf, F, ym, bm, corr, c0)
        else:
            forces = corr.forces
            for k in range(c0, c1):
                f = forces((ym @ zm).real, k)
                F[k] = f
                zm = lam * zm + w[k - c0] + bm @ f
                buf[k - c0] = zm
        zm = buf[m - 1].copy()
        Z[c0 + 1:c1 + 1] = (buf[:m] @ V.T).real
    if corr is not None:
        F[-1] = corr.forces(corr.rows @ Z[-1], n_steps)
    return Z, F


def step_modal_controlled(modal, g0, g1, off, z0, ctrl, corr: Corrections | None = None):
    """The plant in modal coordinates with a linear discrete controller in the loop (its
    own dense state: the closed loop's eigenvectors are ill-conditioned where the plant's
    are not). ``ctrl = (Ak, Bk, Ck, Dk, Mx, Mo, Bu)``: ``u = Ck s + Dk y``, ``s' = Ak s +
    Bk y`` on the measurements ``y = Mx z + Mo o`` at the step's start, the plant driven
    by ``Bu u`` held over the step. Returns ``(Z, F, S)``: plant states, correction
    forces, controller states."""
    lam, V, Vi = modal
    Ak, Bk, Ck, Dk, Mx, Mo, Bu = ctrl
    n_steps = off.shape[0] - 1
    (nx, nz), ny = V.shape, Mx.shape[0]
    h0, h1 = Vi @ g0, Vi @ g1
    n_c = 0 if corr is None else corr.rows.shape[0]
    read = np.vstack([Mx, np.zeros((0, nx)) if corr is None else corr.rows]) @ V
    drive = np.hstack([Vi @ Bu, np.zeros((nz, 0)) if corr is None else Vi @ corr.cols])
    Z = np.empty((n_steps + 1, nx))
    S = np.zeros((n_steps + 1, Ak.shape[0]))
    Z[0] = z0
    zm = Vi @ np.asarray(z0, dtype=float)
    buf = np.empty((CHUNK, nz), dtype=complex)
    F = np.zeros((n_steps + 1, n_c))
    uf = np.zeros(Bu.shape[1] + n_c, dtype=complex)     # complex: no cast in drive @ uf
    nu, n_s = Bu.shape[1], Ak.shape[0]
    flange_only = n_c == 4
    if flange_only:
        up, low, k_f = corr.up, corr.low, corr.k_f
        fb = np.zeros(4)
    loop = np.block([[Ck, Dk], [Ak, Bk]])
    sy = np.zeros(n_s + ny)                      # controller state and measurements
    for c0 in range(0, n_steps, CHUNK):
        c1 = min(n_steps, c0 + CHUNK)
        m = c1 - c0
        w = off[c0:c1] @ h0.T + off[c0 + 1:c1 + 1] @ h1.T
        yo = off[c0:c1] @ Mo.T
        for k in range(c0, c1):
            j = k - c0
            r = (read @ zm).real
            sy[n_s:] = r[:ny]
            sy[n_s:] += yo[j]
            us = loop @ sy                       # [u; s'] = [[Ck, Dk], [Ak, Bk]] [s; y]
            uf[:nu] = us[:nu]
            sy[:n_s] = us[nu:]
            S[k + 1] = us[nu:]
            if flange_only:                      # the dead band inline (the common case)
                g = r[ny:]
                np.maximum(g, low[k], out=fb)
                np.minimum(fb, up[k], out=fb)
                fb -= g
                fb *= k_f
                F[k] = fb
                uf[nu:] = fb
            elif n_c:
                f = corr.forces(r[ny:], k)
                F[k] = f
                uf[nu:] = f
            zm = lam * zm + w[j] + drive @ uf
            buf[j] = zm
        zm = buf[m - 1].copy()
        Z[c0 + 1:c1 + 1] = (buf[:m] @ V.T).real
    if n_c:
        F[-1] = corr.forces(corr.rows @ Z[-1], n_steps)
    return Z, F, S
