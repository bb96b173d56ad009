"""Input checks shared by the comfort modules (private).

Every check raises :class:`railride.errors.InputError` with a one-line message that names
the offending value and says what was expected.
"""

from __future__ import annotations

import math

import numpy as np

from railride.errors import InputError


def as_signal(x: object, name: str = "signal", min_samples: int = 1, axis: int = -1) -> np.ndarray:
    """Return ``x`` as a float array with time (``axis``) moved last, or raise InputError."""
    try:
        arr = np.asarray(x)
    except Exception as exc:  # pragma: no cover - exotic inputs only
        raise InputError(f"{name}: expected a numeric array, got {type(x).__name__}") from exc
    if arr.dtype.kind not in "biuf":
        raise InputError(f"{name}: expected a real numeric array, got dtype {arr.dtype}")
    arr = arr.astype(float, copy=False)
    if arr.ndim == 0:
        raise InputError(f"{name}: expected an array of samples, got a scalar")
    if not -arr.ndim <= axis < arr.ndim:
        raise InputError(f"axis = {axis}: expected an axis of the {arr.ndim}-D {name}")
    arr = np.moveaxis(arr, axis, -1)
    n = arr.shape[-1]
    if n < min_samples:
        raise InputError(f"{name}: has {n} samples along its time axis, expected >= {min_samples}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name}: contains NaN or infinite values")
    return arr


def _finite_number(value: object, name: str, kind: str, bound: str, ok) -> float:
    """``value`` as a finite float with ``ok(v)`` true, or an InputError that asks for
    ``kind`` (not a number) or for a finite number ``bound`` (out of range)."""
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} = {value!r}: expected {kind}") from exc
    if not math.isfinite(v) or not ok(v):
        raise InputError(f"{name} = {value!r}: expected a finite number {bound}")
    return v


def positive(value: object, name: str) -> float:
    """Return ``value`` as a finite float > 0, or raise InputError."""
    return _finite_number(value, name, "a positive number", "> 0", lambda v: v > 0.0)


def non_negative(value: object, name: str) -> float:
    """Return ``value`` as a finite float >= 0, or raise InputError."""
    return _finite_number(value, name, "a number >= 0", ">= 0", lambda v: v >= 0.0)


def band(value: object, name: str, upper_limit_hz: float | None = None) -> tuple[float, float]:
    """Return ``value`` as ``(lo, hi)`` with ``0 <= lo < hi`` (< ``upper_limit_hz``), or raise."""
    try:
        lo, hi = (float(v) for v in value)  # type: ignore[union-attr]
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} = {value!r}: expected a pair (low_hz, high_hz)") from exc
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo < 0.0 or hi <= lo:
        raise InputError(f"{name} = {value!r}: expected 0 <= low_hz < high_hz")
    if upper_limit_hz is not None and hi >= upper_limit_hz:
        raise InputError(
            f"{name} = {value!r}: high_hz must be below the Nyquist frequency {upper_limit_hz:g} Hz"
        )
    return lo, hi


def psd_pair(f_hz: object, psd: object) -> tuple[np.ndarray, np.ndarray]:
    """Return (f, psd) checked: increasing f >= 0, psd >= 0 with one value per f (last axis)."""
    f = as_signal(f_hz, "f_hz", min_samples=2)
    if f.ndim != 1:
        raise InputError(f"f_hz: expected a 1-D array of frequencies, got shape {f.shape}")
    if np.any(f < 0.0) or np.any(np.diff(f) <= 0.0):
        raise InputError("f_hz: expected non-negative, strictly increasing frequencies")
    p = as_signal(psd, "psd")
    if p.shape[-1] != f.size:
        raise InputError(
            f"psd: has {p.shape[-1]} values along its last axis, expected {f.size} (one per f_hz)"
        )
    if np.any(p < 0.0):
        raise InputError("psd: contains negative values; expected a power spectral density")
    return f, p
