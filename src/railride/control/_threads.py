"""Limit the BLAS thread pools (numpy, scipy and slycot each bundle an OpenBLAS).

The designs here work on 20-120 state matrices, where threaded BLAS only adds overhead: on
the 2-core project machine, with other work running, one ``sb10ad`` H-infinity design took
20 s with the default thread count and 0.5 s with one thread (docs/pitfalls.md: a single BLAS
thread was faster). ``OMP_NUM_THREADS=1`` works only if set before numpy is imported;
:func:`blas_threads` sets the pools of the already loaded libraries through their own
``*openblas_set_num_threads*`` entry points (what ``threadpoolctl`` does, without the
dependency). Linux only (it reads ``/proc/self/maps``); elsewhere it does nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
from typing import Iterator

_SETTERS = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads",
            "openblas_set_num_threads64_", "openblas_set_num_threads")
_GETTERS = ("scipy_openblas_get_num_threads64_", "scipy_openblas_get_num_threads",
            "openblas_get_num_threads64_", "openblas_get_num_threads")


def _libraries() -> list[ctypes.CDLL]:
    try:
        import slycot  # noqa: F401  (load its OpenBLAS too)
    except ImportError:  # pragma: no cover
        pass
    try:
        with open("/proc/self/maps", encoding="utf-8") as f:
            paths = {line.split()[-1] for line in f if "openblas" in line.lower()}
    except OSError:  # pragma: no cover - not Linux
        return []
    libs = []
    for p in sorted(paths):
        try:
            libs.append(ctypes.CDLL(p))
        except OSError:  # pragma: no cover
            continue
    return libs


def _call(lib: ctypes.CDLL, names: tuple[str, ...], *args: int) -> int | None:
    for name in names:
        fn = getattr(lib, name, None)
        if fn is not None:
            return fn(*args)
    return None


def set_blas_threads(n: int) -> list[int]:
    """Set every loaded OpenBLAS pool to ``n`` threads; returns the previous counts."""
    previous = []
    for lib in _libraries():
        old = _call(lib, _GETTERS)
        if _call(lib, _SETTERS, int(n)) is not None or old is not None:
            previous.append(int(old) if old is not None else n)
    return previous


@contextlib.contextmanager
def blas_threads(n: int = 1) -> Iterator[None]:
    """Context manager: run the block with ``n`` BLAS threads, then restore."""
    libs = _libraries()
    old = [_call(lib, _GETTERS) for lib in libs]
    for lib in libs:
        _call(lib, _SETTERS, int(n))
    try:
        yield
    finally:
        for lib, o in zip(libs, old):
            if o is not None:
                _call(lib, _SETTERS, int(o))
