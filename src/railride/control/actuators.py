"""Actuator and semi-active damper models (seed Eqs. 8 and 9).

Sign convention (the 9-DOF model's, see :mod:`railride.ninedof.model`): a control force
``u`` acts like the suspension force it adds to, pushing the *upper* body up (car body for
the secondary stage, bogie frame for the primary stage). The damper relative velocity
``v_rel`` is the rate of the stroke ``e = lower end - upper end``, so a passive damper
gives ``u = c v_rel`` with ``c > 0`` and dissipates the power ``u v_rel >= 0``.

* Full-active actuator (Eq. 8): a first-order lag ``T_r du_a/dt = u_ref - u_a``.
* Semi-active damper (Eq. 9): the reference force is limited to what a damper with a
  coefficient in ``[d_min, d_max]`` can produce at the current relative velocity, and the
  device responds with the same first-order lag (seed Section 2.1). Where the lag acts is
  a modelling choice, :attr:`SemiActiveLaw.lag`:

  ``"coefficient"`` (default, mode ``"valve"``)
      The physical device. The law gives a *demanded damping coefficient*
      ``c_dem = clip(u_ref / v_rel, d_min, d_max)`` where ``u_ref v_rel >= 0``, else
      ``d_min`` (:func:`semi_active_coefficient`: the same Eq. 9 target as a coefficient;
      ``d_min`` at ``v_rel = 0``).
      The valve lags: ``T_r dc/dt = c_dem - c``, so ``c(t)`` stays in ``[d_min, d_max]``,
      and the force is ``F = c(t) v_rel(t)`` with the *current* relative velocity, so
      ``F v_rel = c v_rel^2 >= 0`` always (:class:`SemiActiveValve`).
  ``"force"`` (mode ``"force-lag (seed Eq. 9 literal)"``)
      The seed's chain read literally: the clipped force of Eq. 9
      (:func:`semi_active_force`) is the command of the force lag of Eq. 8. The lagged
      force can push (``F v_rel < 0``) for a while after ``v_rel`` changes sign (about 8 %
      of the samples for the secondary, 25 % for the primary damper at 10 ms); kept to
      reproduce the seed's Table 2.

Eq. 9 writes the switching condition with ``u_a``; since the law comes *before* the lag,
the force it can act on is the requested one, so the condition here is ``u_ref v_rel < 0``
(the classic clipped-optimal law). :func:`non_dissipative_fraction` measures the share of
samples with ``F v_rel < 0``.

The discrete lag is exact for a command held constant over each sample interval (ZOH):
``y[k+1] = a y[k] + (1 - a) y_cmd[k]`` with ``a = exp(-dt / T_r)``, for the force of an
actuator and for the coefficient of a valve alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..vehicle import Mechatronic


def _positive(value: float, name: str, unit: str) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{name} = {value!r}: expected a positive number [{unit}]")
    return value


@dataclass(frozen=True)
class FirstOrderLag:
    """First-order actuator lag of seed Eq. 8, ``T_r du_a/dt = u_ref - u_a``.

    Attributes
    ----------
    time_constant_s : response time T_r [s]
    """

    time_constant_s: float

    def __post_init__(self) -> None:
        _positive(self.time_constant_s, "actuator response time", "s")

    def continuous(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """State space (A, B, C, D) of ``n`` independent lags (state = output force [N])."""
        a = -1.0 / self.time_constant_s
        return a * np.eye(n), -a * np.eye(n), np.eye(n), np.zeros((n, n))

    def pole_factor(self, dt_s: float) -> float:
        """``a = exp(-dt / T_r)`` of the exact ZOH discretisation at step ``dt_s`` [s]."""
        return math.exp(-_positive(dt_s, "sample interval", "s") / self.time_constant_s)

    def step_response(self, t_s: np.ndarray) -> np.ndarray:
        """Continuous unit-step response ``1 - exp(-t / T_r)`` (t >= 0) [-]."""
        t = np.asarray(t_s, dtype=float)
        return np.where(t >= 0, 1.0 - np.exp(-np.maximum(t, 0.0) / self.time_constant_s), 0.0)


class DiscreteLag:
    """Stateful bank of identical discrete first-order lags (exact ZOH at ``dt_s``).

    For a controller loop (9-DOF or Exudyn step callback): ``step(command)`` takes the
    command held over the coming interval and returns the force at the end of it.

    Parameters
    ----------
    lag : FirstOrderLag
        Continuous lag.
    dt_s : float
        Controller sample interval [s].
    n : int
        Number of devices.
    """

    def __init__(self, lag: FirstOrderLag, dt_s: float, n: int) -> None:
        self.lag = lag
        self.dt_s = float(dt_s)
        self.a = lag.pole_factor(dt_s)
        self.output = np.zeros(int(n))

    def reset(self) -> None:
        """Set every output force back to zero."""
        self.output[:] = 0.0

    def step(self, command: np.ndarray) -> np.ndarray:
        """Advance one interval with ``command`` [N] held; returns the new forces [N]."""
        self.output *= self.a
        self.output += (1.0 - self.a) * np.asarray(command, dtype=float)
        return self.output


#: Where the device lag of a semi-active damper acts -> mode name recorded in results.
SEMI_ACTIVE_MODES = {"coefficient": "valve", "force": "force-lag (seed Eq. 9 literal)"}


@dataclass(frozen=True)
class SemiActiveLaw:
    """Clipping law of seed Eq. 9 for a damper with coefficient in ``[d_min, d_max]``.

    Attributes
    ----------
    d_min, d_max : damping coefficient limits [N s/m], 0 <= d_min < d_max
    lag : {"coefficient", "force"}
        Where the device lag acts (module docstring): on the valve's damping coefficient
        (default, the physical device) or on the clipped force (seed Eq. 9 literally).
    """

    d_min: float
    d_max: float
    lag: str = "coefficient"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.d_min) and self.d_min >= 0):
            raise InputError(f"semi-active d_min = {self.d_min!r}: expected a value >= 0 [N s/m]")
        if not (math.isfinite(self.d_max) and self.d_max > self.d_min):
            raise InputError(f"semi-active d_max = {self.d_max!r}: expected a value > d_min "
                             f"= {self.d_min} [N s/m]")
        if self.lag not in SEMI_ACTIVE_MODES:
            raise InputError(f"semi-active lag {self.lag!r}; expected one of "
                             + ", ".join(repr(k) for k in SEMI_ACTIVE_MODES))

    @property
    def mode(self) -> str:
        """``"valve"`` or ``"force-lag (seed Eq. 9 literal)"`` (recorded in results)."""
        return SEMI_ACTIVE_MODES[self.lag]

    @property
    def is_valve(self) -> bool:
        """True if the lag acts on the damping coefficient (force ``c(t) v_rel(t)``)."""
        return self.lag == "coefficient"

    def __call__(self, u_ref: np.ndarray, v_rel: np.ndarray) -> np.ndarray:
        """Eq. 9 target force [N] for reference forces ``u_ref`` [N] at ``v_rel`` [m/s].

        ``d_min v`` where the reference asks for energy input (``u_ref v < 0``), otherwise
        ``sign(v) * clip(|u_ref|, d_min |v|, d_max |v|)``. Element-wise; any shapes that
        broadcast. In ``"force"`` mode this is the command of the device lag; in
        ``"valve"`` mode it is ``c_dem v_rel`` (to rounding), the force the valve aims at.
        """
        return semi_active_force(u_ref, v_rel, self.d_min, self.d_max)

    def coefficient(self, u_ref: np.ndarray, v_rel: np.ndarray,
                    out: np.ndarray | None = None) -> np.ndarray:
        """Demanded damping coefficient [N s/m] (see :func:`semi_active_coefficient`)."""
        return semi_active_coefficient(u_ref, v_rel, self.d_min, self.d_max, out)

    def describe(self) -> dict[str, Any]:
        """JSON-serialisable record: mode, lag placement and limits [N s/m]."""
        return {"mode": self.mode, "lag_on": self.lag, "d_min_ns_per_m": float(self.d_min),
                "d_max_ns_per_m": float(self.d_max)}

    @classmethod
    def from_mechatronic(cls, mech: Mechatronic, lag: str = "coefficient") -> "SemiActiveLaw":
        """The vehicle file's ``[mechatronic]`` damper limits, lag on ``lag``."""
        return cls(mech.semi_active_damping_min, mech.semi_active_damping_max, lag)


def semi_active_force(u_ref: np.ndarray, v_rel: np.ndarray, d_min: float,
                      d_max: float) -> np.ndarray:
    """Seed Eq. 9 (see :class:`SemiActiveLaw`); forces in N, velocities in m/s."""
    u = np.asarray(u_ref, dtype=float)
    v = np.asarray(v_rel, dtype=float)
    av = np.abs(v)
    mag = np.where(u * v >= 0.0, np.abs(u), 0.0)
    mag = np.minimum(np.maximum(mag, d_min * av), d_max * av)
    return np.copysign(mag, v)


#: Relative velocities at or below this [m/s] count as zero in
#: :func:`semi_active_coefficient`: no division by them, so no warning, and no overflow for
#: any reference force below 1e100 N.
ZERO_VELOCITY = 1e-200


def semi_active_coefficient(u_ref: np.ndarray, v_rel: np.ndarray, d_min: float, d_max: float,
                            out: np.ndarray | None = None) -> np.ndarray:
    """Demanded coefficient of a semi-active valve: Eq. 9's target as a coefficient.

    ``c_dem = clip(u_ref / v_rel, d_min, d_max)`` where ``u_ref v_rel >= 0``, else
    ``d_min`` (a negative ratio clips to ``d_min`` by itself), so ``c_dem v_rel`` is
    :func:`semi_active_force` to rounding. Where ``|v_rel| <=`` :data:`ZERO_VELOCITY`
    the valve is asked for ``d_min`` (a zero velocity gives no direction to resist, and
    the force there is zero anyway); no division by such a velocity is done.

    Parameters
    ----------
    u_ref : array_like
        Reference forces [N].
    v_rel : array_like
        Damper relative velocities [m/s] (broadcast with ``u_ref``).
    d_min, d_max : float or array_like
        Coefficient limits [N s/m] (broadcast with the result).
    out : numpy.ndarray, optional
        Result buffer of the broadcast shape (float).

    Returns
    -------
    numpy.ndarray
        ``c_dem`` in ``[d_min, d_max]`` [N s/m].
    """
    u = np.asarray(u_ref, dtype=float)
    v = np.asarray(v_rel, dtype=float)
    if out is None:
        out = np.empty(np.broadcast_shapes(u.shape, v.shape))
    np.copyto(out, d_min)
    np.divide(u, v, out=out, where=np.abs(v) > ZERO_VELOCITY)
    np.maximum(out, d_min, out=out)
    np.minimum(out, d_max, out=out)
    return out


class SemiActiveValve:
    """Stateful bank of semi-active dampers whose valves lag (``"coefficient"`` mode).

    ``T_r dc/dt = c_dem - c`` with ``c_dem`` held over each interval, discretised exactly
    (ZOH): ``c[k+1] = a c[k] + (1 - a) c_dem[k]``, ``a = exp(-dt / T_r)``; the force at a
    relative velocity is ``F = c v_rel``. Every operation works in place on preallocated
    buffers (a per-step callback allocates nothing here).

    Parameters
    ----------
    law : SemiActiveLaw
        Limits ``[d_min, d_max]`` [N s/m]; ``c`` starts (and resets) at ``d_min``.
    lag : FirstOrderLag or None
        Valve lag; ``None`` for an ideal valve (``c = c_dem`` at once).
    dt_s : float
        Update interval [s].
    n : int
        Number of devices.

    Attributes
    ----------
    coefficient : numpy.ndarray
        Current coefficients ``c`` [N s/m].
    demand : numpy.ndarray
        Held demanded coefficients ``c_dem`` [N s/m].
    force : numpy.ndarray
        Forces of the last :meth:`forces` call [N].
    """

    def __init__(self, law: SemiActiveLaw, lag: FirstOrderLag | None, dt_s: float,
                 n: int) -> None:
        self.law = law
        self.dt_s = _positive(dt_s, "sample interval", "s")
        self.a = lag.pole_factor(dt_s) if lag is not None else 0.0
        self.coefficient = np.full(int(n), float(law.d_min))
        self.demand = self.coefficient.copy()
        self.force = np.zeros(int(n))

    def reset(self) -> None:
        """Valves at rest: ``c = c_dem = d_min``, no force."""
        self.coefficient[:] = self.law.d_min
        self.demand[:] = self.law.d_min
        self.force[:] = 0.0

    def set_demand(self, c_dem: np.ndarray) -> None:
        """Hold the demanded coefficients ``c_dem`` [N s/m] (clipped to the limits)."""
        np.maximum(c_dem, self.law.d_min, out=self.demand)
        np.minimum(self.demand, self.law.d_max, out=self.demand)

    def step(self) -> np.ndarray:
        """Advance one interval under the held demand; returns ``c`` [N s/m] (a view)."""
        c = self.coefficient
        c -= self.demand                  # c <- a (c - c_dem) + c_dem
        c *= self.a
        c += self.demand
        np.maximum(c, self.law.d_min, out=c)          # rounding only: c stays in the limits
        np.minimum(c, self.law.d_max, out=c)
        return c

    def forces(self, v_rel: np.ndarray) -> np.ndarray:
        """``F = c v_rel`` [N] at the current coefficients and ``v_rel`` [m/s] (a view)."""
        return np.multiply(self.coefficient, v_rel, out=self.force)


def non_dissipative_fraction(force: np.ndarray, vrel: np.ndarray) -> float:
    """Share of samples where a damper pushes (``F v_rel < 0``), max over the devices.

    Parameters
    ----------
    force : array_like
        Device forces [N], shape (n,) for one device or (n_devices, n).
    vrel : array_like
        Relative velocities [m/s] of the same shape (dissipative sense, ``F = c v_rel``
        for a passive damper).

    Returns
    -------
    float
        ``max_d mean_k(F_d[k] v_d[k] < 0)`` in [0, 1]; 0 for a damper that never pushes.
    """
    f = np.atleast_2d(np.asarray(force, dtype=float))
    v = np.atleast_2d(np.asarray(vrel, dtype=float))
    if f.shape != v.shape or f.ndim != 2 or f.shape[1] == 0:
        raise InputError(f"force and vrel have shapes {np.shape(force)} and {np.shape(vrel)}; "
                         "expected equal shapes (n,) or (n_devices, n) with n >= 1")
    return float(np.max(np.mean(f * v < 0.0, axis=1)))


def lag_from_mechatronic(mech: Mechatronic, time_constant_s: float | None = None) -> FirstOrderLag:
    """The vehicle's actuator lag, or one with another response time [s]."""
    return FirstOrderLag(mech.actuator_response_time if time_constant_s is None
                         else time_constant_s)
