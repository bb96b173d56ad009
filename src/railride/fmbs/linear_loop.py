"""Fast stepping of a sampled linear system with the rail inputs and the few nonlinear
elements the linearisation keeps.

``z[k+1] = Phi z[k] + G0 o[k] + G1 o[k+1] + B_c f(Y_c z[k], k)`` with ``f`` the forces of
:class:`Corrections` evaluated on the state at the step's start and held over the step
(ZOH): the flange stops (dead band, :mod:`railride.fmbs.flange`). The stiff rods' forces
beyond their linear part (:mod:`railride.fmbs.linear_system`), when kept, make all the
corrections enter with first-order hold instead: ``f`` linear over the step from its
value at the start to its value on the predicted end state (the step with ``f`` held),
``z[k+1] = z* + B_1 (f(Y_c z*, k + 1) - f(Y_c z[k], k))`` with ``B_1`` the end value's
FOH columns. A force held as a staircase kicks the stiff mounts' fast modes at every
step, which the exact discretisation keeps (the multibody integrator damps them
numerically); with the rods' forces held, a controlled loop on the flexible car (the
traction links act on the light bolsters) drifted far from the multibody run at 1 ms
steps, and came close to it at 0.5 ms; with the first-order hold it is close at 1 ms
(``benchmarks/fmbs.py``). The system is taken
to modal coordinates (``Phi = V diag(lam) V^-1``, complex), so that a step is an
element-wise product instead of a dense matrix product; without corrections a whole
stretch is one first-order recursion per mode (``scipy.signal.lfilter``). The modal form is
used only where ``V`` is well conditioned (:data:`MAX_CONDITION`); otherwise the dense
recursion runs. :func:`step_dense` is the reference the tests compare it with.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

MAX_CONDITION = 1.0e8
"""Largest condition number of the eigenvector matrix for the modal form [-]."""
CHUNK = 2000
"""Steps whose input terms are formed in one matrix product (and after which a stepping
function checks the state, ``check``)."""


class Diverged(Exception):
    """The state failed the caller's ``check`` at the end of a chunk; ``step`` is its index."""

    def __init__(self, step: int) -> None:
        super().__init__(f"state failed its check at step {step}")
        self.step = int(step)


def _checked(check, z: np.ndarray, step: int) -> None:
    if check is not None and not check(z):
        raise Diverged(step)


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
    stiffness : axial stiffness of each rod [N/m]
    length : length of each rod at the static state [m]
    tension : axial force of each rod at the static state (tension positive) [N]; None: 0
    accel : ``M^-1 G``, ``(n, 4 + 3 n_r)``: generalised acceleration per unit force (the
        forces' share of the sensors' acceleration readings), or None
    cols_end : ``B_1``, ``(nz, 4 + 3 n_r)``: state change over a step per unit force at
        the step's end under first-order hold (module docstring), or None: forces held
    """

    rows: np.ndarray
    cols: np.ndarray
    up: np.ndarray
    low: np.ndarray
    k_f: float
    axis: np.ndarray
    stiffness: np.ndarray
    length: np.ndarray
    tension: np.ndarray | None = None
    accel: np.ndarray | None = None
    cols_end: np.ndarray | None = None

    def padded(self, n_extra: int) -> "Corrections":
        """The same with ``n_extra`` further states (a controller's) that it does not touch."""
        m = self.rows.shape[0]
        end = (None if self.cols_end is None
               else np.vstack([self.cols_end, np.zeros((n_extra, m))]))
        return dataclasses.replace(self, rows=np.hstack([self.rows, np.zeros((m, n_extra))]),
                                   cols=np.vstack([self.cols, np.zeros((n_extra, m))]),
                                   cols_end=end)

    def __post_init__(self) -> None:
        n_r = self.axis.shape[0]
        t0 = np.zeros(n_r) if self.tension is None else np.asarray(self.tension, float)
        length = np.asarray(self.length, float).reshape(n_r)
        k = np.asarray(self.stiffness, float).reshape(n_r)
        t0_l = t0 / np.where(length > 0, length, 1.0)
        rest = length - t0 / np.where(k > 0, k, 1.0)
        # rod_forces = r c_r + a (T0 + (k - T0 / L) (a . d)) + (T0 / L) d with
        # c_r = k (L0 / |r| - 1): precomputed per rod (the step loop calls it twice), one
        # row each for the compiled loops (linear_kernels.ROD_COLUMNS), flat for numpy
        table = np.ascontiguousarray(np.column_stack(
            [length[:, None] * self.axis, self.axis, k, k * rest, t0, k - t0_l, t0_l]))
        for name, value in (("_table", table), ("_n_r", n_r),
                            ("_ends", table[:, 0:3].ravel()),
                            ("_axis_flat", table[:, 3:6].ravel()),
                            ("_k", table[:, 6]), ("_k_rest", table[:, 7]), ("_t0", table[:, 8]),
                            ("_k_t0_l", table[:, 9]), ("_t0_l", np.repeat(table[:, 10], 3))):
            object.__setattr__(self, name, value)

    def kernel_args(self) -> tuple:
        """``(up, low, k_f, rods)`` as the compiled loops take them, ``rods`` the rods'
        constants one row each: end offset ``L a``, axis ``a``, ``k``, ``k L0``, ``T0``,
        ``k - T0 / L``, ``T0 / L``."""
        return (np.ascontiguousarray(self.up, dtype=float),
                np.ascontiguousarray(self.low, dtype=float), float(self.k_f), self._table)

    def rod_forces(self, d: np.ndarray) -> np.ndarray:
        """The rods' end forces beyond the linearisation for the end displacements ``d``
        (end 1 minus end 0, ``(n_r, 3)`` [m]): the exact spring force on end 1,
        ``-k (|r| - L_0) r / |r|`` with ``r = L a + d`` and ``L_0`` the rest length, minus
        its value and its linear part at ``d = 0``, ``-T_0 a - k (a . d) a - (T_0 / L)
        (d - (a . d) a)`` [N], ``(n_r, 3)``.

        To second order this is ``-(k / 2L) (|d_perp|^2 a + 2 (a . d) d_perp)``, the cubic
        term of the spring energy; but the rods are stiff, so that ``a . d`` stays near
        ``-|d_perp|^2 / 2L`` and the quartic term, of the same order, cancels most of the
        transverse part: the cubic term alone takes a controlled run further from the
        multibody one than dropping the rods' nonlinearity altogether.
        """
        return self._rods(np.ravel(d)).reshape(-1, 3)

    def _rods(self, d: np.ndarray) -> np.ndarray:
        """:meth:`rod_forces` on the flat ``(3 n_r,)`` end displacements (fewest operations:
        the stepping calls it twice a step)."""
        n_r = self._n_r
        r = self._ends + d
        rr = r * r
        ad = self._axis_flat * d
        nr = np.sqrt(rr.reshape(n_r, 3).sum(axis=1))
        c_r = self._k_rest / nr - self._k
        c_a = self._t0 + self._k_t0_l * ad.reshape(n_r, 3).sum(axis=1)
        out = (r.reshape(n_r, 3) * c_r[:, None]).ravel()
        out += (self.axis * c_a[:, None]).ravel()
        out += self._t0_l * d
        return out

    def forces(self, y: np.ndarray, k: int) -> np.ndarray:
        """Forces for the readings ``y = Y z`` at step ``k``: the flange forces (positive on
        the left flange, acting against the displacement) and each rod's end force beyond
        its linear part (:meth:`rod_forces`)."""
        out = np.empty(y.size)
        g = y[:4]
        out[:4] = self.k_f * (np.minimum(np.maximum(g, self.low[k]), self.up[k]) - g)
        if y.size > 4:
            out[4:] = self._rods(y[4:])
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


def step_dense(phi, g0, g1, off, z0, corr: Corrections | None = None, check=None,
               compiled: bool = True):
    """The recursion with dense matrices; returns ``(Z, F)``, the states and the forces of
    the corrections at every step (``F`` with zero columns without corrections).

    ``check(z) -> bool``, if given, is called on the state after every :data:`CHUNK` steps;
    :class:`Diverged` is raised when it fails (the stepping functions leave numpy's
    floating-point error handling to the caller: a diverging loop overflows).
    ``compiled``: the steps with corrections in the compiled loop
    (:func:`railride.fmbs.linear_kernels.dense_chunk`), else in numpy (the reference)."""
    n_steps = off.shape[0] - 1
    Z = np.empty((n_steps + 1, phi.shape[0]))
    F = np.zeros((n_steps + 1, 0 if corr is None else corr.rows.shape[0]))
    z = np.array(z0, dtype=float)
    Z[0] = z
    foh = corr is not None and corr.cols_end is not None
    if corr is not None and compiled:
        from .linear_kernels import dense_chunk

        arrays = [np.ascontiguousarray(a, dtype=float) for a in
                  (phi, corr.rows, corr.cols, corr.cols_end if foh else corr.cols)]
        kargs = corr.kernel_args()
    for c0 in range(0, n_steps, CHUNK):
        c1 = min(n_steps, c0 + CHUNK)
        w = off[c0:c1] @ g0.T + off[c0 + 1:c1 + 1] @ g1.T
        if corr is not None and compiled:
            dense_chunk(arrays[0], w, z, *arrays[1:], *kargs, foh, F, Z, c0)
            _checked(check, z, c1)
            continue
        for k in range(c0, c1):
            if corr is not None:
                f = corr.forces(corr.rows @ z, k)
                F[k] = f
                z = phi @ z + w[k - c0] + corr.cols @ f
                if foh:          # first-order hold to the force on the predicted end state
                    z += corr.cols_end @ (corr.forces(corr.rows @ z, k + 1) - f)
            else:
                z = phi @ z + w[k - c0]
            Z[k + 1] = z
        _checked(check, z, c1)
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


def step_modal(modal, g0, g1, off, z0, corr: Corrections | None = None, check=None,
               compiled: bool = True):
    """The same recursion in modal coordinates (module docstring), ``modal`` from
    :func:`modal_form`; ``check`` and ``compiled`` as in :func:`step_dense` (only the steps
    with the rods' forces are compiled: the flange stops alone look ahead in numpy)."""
    if compiled and corr is not None and corr.cols_end is not None:
        nx = modal[1].shape[0]
        Z, F, _ = step_modal_controlled(
            modal, g0, g1, off, z0, (np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)),
                                     np.zeros((0, 0)), np.zeros((0, nx)), np.zeros((0, 16)),
                                     np.zeros((nx, 0))), corr, None, check)
        return Z, F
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
        be = None if corr.cols_end is None else Vi @ corr.cols_end
    for c0 in range(0, n_steps, CHUNK):
        c1 = min(n_steps, c0 + CHUNK)
        m = c1 - c0
        w = off[c0:c1] @ h0.T + off[c0 + 1:c1 + 1] @ h1.T      # (steps, nz) complex
        if corr is None:
            # one first-order recursion per mode over the chunk, from its start state
            for j in range(nz):
                buf[:m, j], _ = lfilter([1.0], [1.0, -lam[j]], w[:, j], zi=[lam[j] * zm[j]])
        elif corr.rows.shape[0] == 4 and corr.cols_end is None:
            _flange_chunk(lam, zm, w, buf, F, ym, bm, corr, c0)
        else:
            forces = corr.forces
            for k in range(c0, c1):
                f = forces((ym @ zm).real, k)
                F[k] = f
                zm = lam * zm + w[k - c0] + bm @ f
                if be is not None:   # first-order hold (module docstring)
                    zm = zm + be @ (forces((ym @ zm).real, k + 1) - f)
                buf[k - c0] = zm
        zm = buf[m - 1].copy()
        Z[c0 + 1:c1 + 1] = (buf[:m] @ V.T).real
        _checked(check, Z[c1], c1)
    if corr is not None:
        F[-1] = corr.forces(corr.rows @ Z[-1], n_steps)
    return Z, F


def step_modal_controlled(modal, g0, g1, off, z0, ctrl, corr: Corrections | None = None,
                          meas_f: np.ndarray | None = None, check=None,
                          compiled: bool = True):
    """The plant in modal coordinates with a linear discrete controller in the loop (its
    own dense state: the closed loop's eigenvectors are ill-conditioned where the plant's
    are not). ``ctrl = (Ak, Bk, Ck, Dk, Mx, Mo, Bu)``: ``u = Ck s + Dk y``, ``s' = Ak s +
    Bk y`` on the measurements ``y = Mx z + Mo o + meas_f f`` at the step's start (``f``
    the corrections' forces of the same state, ``meas_f`` their direct share of the
    measurements, ``(ny, n_c)``, or None), the plant driven by ``Bu u`` held over the step.
    Returns ``(Z, F, S)``: plant states, correction forces, controller states; ``check``
    and ``compiled`` (:func:`railride.fmbs.linear_kernels.modal_chunk`) as in
    :func:`step_dense` (on the plant state)."""
    lam, V, Vi = modal
    Ak, Bk, Ck, Dk, Mx, Mo, Bu = ctrl
    n_steps = off.shape[0] - 1
    (nx, nz), ny = V.shape, Mx.shape[0]
    h0, h1 = Vi @ g0, Vi @ g1
    n_c = 0 if corr is None else corr.rows.shape[0]
    read = np.vstack([Mx, np.zeros((0, nx)) if corr is None else corr.rows]) @ V
    drive = np.hstack([Vi @ Bu, np.zeros((nz, 0)) if corr is None else Vi @ corr.cols])
    sense = None if (meas_f is None or n_c == 0 or not np.any(meas_f)) else meas_f
    Z = np.empty((n_steps + 1, nx))
    S = np.zeros((n_steps + 1, Ak.shape[0]))
    Z[0] = z0
    zm = Vi @ np.asarray(z0, dtype=float)
    buf = np.empty((CHUNK, nz), dtype=complex)
    F = np.zeros((n_steps + 1, n_c))
    uf = np.zeros(Bu.shape[1] + n_c, dtype=complex)     # complex: no cast in drive @ uf
    nu, n_s = Bu.shape[1], Ak.shape[0]
    flange_only = n_c == 4 and corr.cols_end is None
    if flange_only:
        up, low, k_f = corr.up, corr.low, corr.k_f
        fb = np.zeros(4)
    loop = np.block([[Ck, Dk], [Ak, Bk]])
    sy = np.zeros(n_s + ny)                      # controller state and measurements
    foh = n_c and corr.cols_end is not None
    if foh:
        y_end, b_end = corr.rows @ V, Vi @ corr.cols_end
    if compiled:          # real arithmetic (linear_kernels.modal_chunk)
        from .linear_kernels import modal_chunk

        def reads(p):
            return np.ascontiguousarray(np.hstack([p.real, -p.imag]))

        def drives(q):
            return np.ascontiguousarray(np.vstack([q.real, q.imag]))

        kargs = (corr.kernel_args() if n_c else
                 (np.zeros((n_steps + 1, 4)), np.zeros((n_steps + 1, 4)), 0.0,
                  np.zeros((0, 11))))
        k_mats = (reads(read), drives(drive),
                  reads(y_end) if foh else np.zeros((n_c, 2 * nz)),
                  drives(b_end) if foh else np.zeros((2 * nz, n_c)))
        k_sense = np.ascontiguousarray(sense if sense is not None else np.zeros((0, n_c)))
        k_loop = np.ascontiguousarray(loop, dtype=float)
        lam_re, lam_im = np.ascontiguousarray(lam.real), np.ascontiguousarray(lam.imag)
        z2 = np.concatenate([zm.real, zm.imag])
        buf2 = np.empty((CHUNK, 2 * nz))
        v_back = np.ascontiguousarray(np.hstack([V.real, -V.imag]).T)   # Z = buf2 @ v_back
    for c0 in range(0, n_steps, CHUNK):
        c1 = min(n_steps, c0 + CHUNK)
        m = c1 - c0
        w = off[c0:c1] @ h0.T + off[c0 + 1:c1 + 1] @ h1.T
        yo = off[c0:c1] @ Mo.T
        if compiled:
            modal_chunk(lam_re, lam_im, *k_mats[:2], *k_mats[2:], np.hstack([w.real, w.imag]),
                        yo, z2, k_loop, sy, ny, nu, *kargs, k_sense, bool(foh), F, S, buf2, c0)
            Z[c0 + 1:c1 + 1] = buf2[:m] @ v_back
            _checked(check, Z[c1], c1)
            continue
        for k in range(c0, c1):
            j = k - c0
            r = (read @ zm).real
            sy[n_s:] = r[:ny]
            sy[n_s:] += yo[j]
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
            if sense is not None:
                sy[n_s:] += sense @ F[k]
            us = loop @ sy                       # [u; s'] = [[Ck, Dk], [Ak, Bk]] [s; y]
            uf[:nu] = us[:nu]
            sy[:n_s] = us[nu:]
            S[k + 1] = us[nu:]
            zm = lam * zm + w[j] + drive @ uf
            if foh:                              # first-order hold (module docstring)
                zm += b_end @ (corr.forces((y_end @ zm).real, k + 1) - F[k])
            buf[j] = zm
        zm = buf[m - 1].copy()
        Z[c0 + 1:c1 + 1] = (buf[:m] @ V.T).real
        _checked(check, Z[c1], c1)
    if n_c:
        F[-1] = corr.forces(corr.rows @ Z[-1], n_steps)
    return Z, F, S
