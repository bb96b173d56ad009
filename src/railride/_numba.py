"""Shared pieces of the compiled (numba) loops: the compile options and small products.

``cache=True`` keeps the machine code beside the modules (or in the user's cache
directory), so a loop is compiled once per environment; ``error_model="numpy"``: a
division by zero gives inf/nan as in numpy instead of raising.
"""

from __future__ import annotations

from numba import njit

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
