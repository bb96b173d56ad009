"""Shared pieces of the compiled (numba) loops: the compile options and small products.

``cache=True`` keeps the machine code beside the modules (or in the user's cache
directory), so a loop is compiled once per environment; ``error_model="numpy"``: a
division by zero gives inf/nan as in numpy instead of raising.
"""

from __future__ import annotations

from numba import njit

from .control.actuators import ZERO_VELOCITY

JIT = {"cache": True, "nogil": True, "error_model": "numpy"}
"""Options of every compiled loop of the package."""


@njit(fastmath={"reassoc", "contract"}, **JIT)
def mv(a, x, out):
    """``out = a @ x`` (real; the sums reassociated, so that they vectorise, as BLAS does)."""
    for i in range(a.shape[0]):
        s = 0.0
        for j in range(a.shape[1]):
            s += a[i, j] * x[j]
        out[i] = s


@njit(fastmath={"reassoc", "contract"}, **JIT)
def mv_add(a, x, out):
    """``out += a @ x`` (real, as :func:`mv`)."""
    for i in range(a.shape[0]):
        s = 0.0
        for j in range(a.shape[1]):
            s += a[i, j] * x[j]
        out[i] += s


@njit(**JIT)
def valve_coefficient(r, v, d_min, d_max):
    """One valve's demanded coefficient for the reference force ``r`` [N] at the relative
    velocity ``v`` [m/s], in ``[d_min, d_max]`` [N s/m]: Eq. 9's target as a coefficient,
    ``d_min`` at (about) zero velocity (:func:`railride.control.actuators.
    semi_active_coefficient`, the numpy form)."""
    c = d_min
    if abs(v) > ZERO_VELOCITY:
        c = r / v
    return min(max(c, d_min), d_max)
