"""The batched semi-active time loop of the 9-DOF closed loops, compiled (numba).

:func:`railride.control.semi_active_loop._batch_loop` builds one loop matrix per case
(``[z[k+1]; r0[k+1]; v[k+1]; y[k+1]] = Mbig s[k]``) and steps the batch; each step is a
few small products and the clipping of Eq. 9 (as a force, or as the valve's demanded
coefficient). In numpy every one is a Python-level call, about 70 us a step for a single
case (4 s for a 60 s record at 1 kHz); :func:`batch_steps` does the same arithmetic
compiled, case by case, in the order of the numpy loop, which stays as the reference
(``compiled=False``) that the tests compare it with.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .._numba import JIT as _JIT, mv as _mv, valve_coefficient


@njit(**_JIT)
def _solve_in_place(a, b):
    """``b <- a^-1 b`` for a small dense ``a`` (overwritten), partial pivoting."""
    m = b.shape[0]
    for j in range(m):
        p = j
        for i in range(j + 1, m):
            if abs(a[i, j]) > abs(a[p, j]):
                p = i
        if p != j:
            for q in range(m):
                a[j, q], a[p, q] = a[p, q], a[j, q]
            b[j], b[p] = b[p], b[j]
        for i in range(j + 1, m):
            l = a[i, j] / a[j, j]
            for q in range(j, m):
                a[i, q] -= l * a[j, q]
            b[i] -= l * b[j]
    for j in range(m - 1, -1, -1):
        acc = b[j]
        for q in range(j + 1, m):
            acc -= a[j, q] * b[q]
        b[j] = acc / a[j, j]


@njit(**_JIT)
def batch_steps(Mbig, R, Q, g, f, d_lo, d_hi, a_lag, linear, is_valve, any_valve, wT, n, nu,
                ny, c, out, yout, cfout):
    """Steps ``0 .. N - 1`` of every case ``b`` of the batch (the numpy loop of
    :func:`railride.control.semi_active_loop._batch_loop`, same names): ``g`` the
    controller references and relative velocities of the sample (``(B, 2 nu)``, updated
    in place), ``f`` the valves' forces at the sample and ``c`` their coefficients (both
    in place); records the commands ``out[k, b]``, the outputs ``yout[k + 1, b]`` and,
    with any valve, ``cfout[k, b] = [c, F]``."""
    B, no, ns = Mbig.shape
    N = wT.shape[0]
    nw2 = wT.shape[1]
    s = np.zeros((B, ns))
    o = np.empty(no)
    r = np.empty(nu)
    v = np.empty(nu)
    u = np.empty(nu)
    c_dem = np.empty(nu)
    a = np.empty((nu, nu))
    rhs = np.empty(nu)
    for k in range(N):
        for b in range(B):
            for i in range(nu):
                r[i] = g[b, i]
                v[i] = g[b, nu + i]
            if any_valve:
                for i in range(nu):            # the accelerations' share of F_k
                    acc = 0.0
                    for q in range(nu):
                        acc += R[b, i, q] * f[b, q]
                    r[i] += acc
                for i in range(nu):            # Eq. 9 as a coefficient
                    c_dem[i] = valve_coefficient(r[i], v[i], d_lo[b, i], d_hi[b, i])
            for i in range(nu):
                if any_valve and is_valve[b]:
                    u[i] = c_dem[i] * v[i]
                else:                          # Eq. 9 in clip form
                    lo, hi = d_lo[b, i] * v[i], d_hi[b, i] * v[i]
                    u[i] = min(max(r[i], min(lo, hi)), max(lo, hi))
                if linear[b, i]:
                    u[i] = r[i]
                out[k, b, i] = u[i]
            if any_valve:
                for i in range(nu):
                    cfout[k, b, 0, i] = c[b, i]
                    cfout[k, b, 1, i] = f[b, i]
                    s[b, n + i] = 0.0 if is_valve[b] else u[i]
                    s[b, n + nu + i] = f[b, i]
                    cc = a_lag[b] * (c[b, i] - c_dem[i]) + c_dem[i]   # exact ZOH of the lag
                    c[b, i] = min(max(cc, d_lo[b, i]), d_hi[b, i])
            else:
                for i in range(nu):
                    s[b, n + i] = u[i]
            for i in range(nu):
                s[b, n + 2 * nu + i] = u[i]
            for i in range(nw2):
                s[b, n + 3 * nu + i] = wT[k, i]
            _mv(Mbig[b], s[b], o)
            if any_valve and is_valve[b]:      # F_k+1 = c v[k+1], solved implicitly
                for i in range(nu):
                    rhs[i] = c[b, i] * o[n + nu + i]
                    for q in range(nu):
                        a[i, q] = (1.0 if i == q else 0.0) - c[b, i] * Q[b, i, q]
                _solve_in_place(a, rhs)
                for i in range(nu):
                    f[b, i] = rhs[i]
                for j in range(no):
                    acc = 0.0
                    for q in range(nu):
                        acc += Mbig[b, j, n + q] * rhs[q]
                    o[j] += acc
            for i in range(n):
                s[b, i] = o[i]
            for i in range(2 * nu):
                g[b, i] = o[n + i]
            if ny and k + 1 < N:
                for i in range(ny):
                    yout[k + 1, b, i] = o[n + 2 * nu + i]
