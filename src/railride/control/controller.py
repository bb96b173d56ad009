"""One discrete-time controller for the 9-DOF simulation and the Exudyn step callback.

A controller runs at a fixed interval ``dt_s``. At sample k it takes the measurement
vector ``m[k]`` and returns the device commands ``u[k]`` to hold over the next interval::

    m[k] = [sensor_names, vrel of each device (semi-active only, if not a sensor)]
    r[k] = C xc[k] + Dy a[k]                      reference forces [N]
    u[k] = r[k]                                   full-active
         = semi_active(r[k], vrel[k])             semi-active, force-lag mode (seed Eq. 9)
         = c_dem[k] vrel[k]                       semi-active, valve mode (the same to
    c_dem[k] = semi_active.coefficient(r[k], vrel[k])    rounding) [N], c_dem [N s/m]
    xc[k+1] = A xc[k] + By a[k] + Bu u[k]

with ``a[k]`` the sensor inputs (the accelerations; a semi-active design made about a
nominal damper also reads the device velocities, see
:mod:`railride.control.semi_active_design`). Measurement vector, in this order:

* ``acc_front, acc_centre, acc_rear`` [m/s^2]: car-body floor over the front bogie, at the
  centre, over the rear bogie (vertical, up positive);
* LQG adds ``acc_bogie1, acc_bogie2`` [m/s^2]: bogie-frame centres;
* semi-active schemes add ``vrel_<d>`` [m/s] for each device ``<d>`` (``s1, s2`` or
  ``p1..p4``): the damper relative velocity, lower end minus upper end, so that a force
  ``+c vrel`` on the upper body is a passive damper.

``Bu`` lets an observer-based controller (LQG) see the command actually sent after the
semi-active clipping; it is zero for H-infinity controllers. ``step`` is plain numpy on
small arrays (about 10 us), cheap enough for a per-step callback. The device lag
(:class:`railride.control.actuators.DiscreteLag`, or the valve of
:class:`railride.control.actuators.SemiActiveValve`) is the plant's, not the controller's.

Semi-active modes (:attr:`railride.control.actuators.SemiActiveLaw.lag`): in
``"force"`` mode the device is the force lag driven by ``u[k]``. In ``"valve"`` mode the
device is a valve driven by the demanded coefficient ``c_dem[k]``
(:attr:`Controller.demanded_coefficient`, held over the interval); its force is
``c(t) vrel(t)``. The command ``u[k]``, the Eq. 9 target force, is the same in both
modes (to rounding) and is what the observer's design model (lag on a force command) is
fed, so the controller's own recursion does not depend on the mode.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.linalg import expm

from ..errors import DesignError, InputError
from .actuators import SemiActiveLaw
from .plant import DiscretePlant


@dataclass(frozen=True)
class ControllerMatrices:
    """Matrices and signal names of a discrete controller (see module docstring).

    Attributes
    ----------
    A, By, Bu, C, Dy : controller matrices (state order n_c; By/Dy take the accelerations)
    dt_s : sample interval [s]
    sensor_names : inputs of the linear controller, in order (names of 9-DOF outputs: the
        accelerations, and ``vrel_<d>`` for a design about a nominal damper)
    devices : device labels (``s1, s2`` or ``p1..p4``)
    semi_active : clipping law of a semi-active scheme (its ``mode`` says whether the valve
        or the force lags), ``None`` for full-active
    info : design record (controller type, SF, gamma, residuals, order, ...)
    """

    A: np.ndarray
    By: np.ndarray
    Bu: np.ndarray
    C: np.ndarray
    Dy: np.ndarray
    dt_s: float
    sensor_names: tuple[str, ...]
    devices: tuple[str, ...]
    semi_active: SemiActiveLaw | None = None
    info: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def order(self) -> int:
        """Number of controller states."""
        return int(self.A.shape[0])

    @property
    def measurement_names(self) -> tuple[str, ...]:
        """Names of the entries of the measurement vector passed to :meth:`Controller.step`."""
        vrel = tuple(f"vrel_{d}" for d in self.devices) if self.semi_active else ()
        return self.sensor_names + tuple(v for v in vrel if v not in self.sensor_names)

    @property
    def command_names(self) -> tuple[str, ...]:
        return tuple(f"cmd_{d}" for d in self.devices)

    def with_semi_active(self, law: SemiActiveLaw | None) -> "ControllerMatrices":
        """The same controller with (or without) a semi-active law at its output."""
        from dataclasses import replace

        return replace(self, semi_active=law)

    def linear_loop(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) of the controller with the clipping bypassed (u = r): input a."""
        return self.A + self.Bu @ self.C, self.By + self.Bu @ self.Dy, self.C, self.Dy


class Controller:
    """Stateful discrete controller; see the module docstring for the signals.

    Parameters
    ----------
    matrices : ControllerMatrices
    """

    def __init__(self, matrices: ControllerMatrices) -> None:
        self.matrices = matrices
        m = matrices
        self._A, self._By, self._Bu = m.A.copy(), m.By.copy(), m.Bu.copy()
        self._C, self._Dy = m.C.copy(), m.Dy.copy()
        self._na = len(m.sensor_names)
        self._nm = len(m.measurement_names)
        names = m.measurement_names
        iv = [names.index(f"vrel_{d}") for d in m.devices] if m.semi_active else []
        #: where the device velocities sit in the measurement vector (a slice: no copy)
        self._v = (slice(iv[0], iv[-1] + 1) if iv and iv == list(range(iv[0], iv[-1] + 1))
                   else np.array(iv, dtype=int))
        self._law = m.semi_active
        self._valve = m.semi_active is not None and m.semi_active.is_valve
        self._use_bu = bool(np.any(self._Bu))
        self.state = np.zeros(m.order)
        #: Demanded damping coefficients of the last sample [N s/m] (valve mode; ``d_min``
        #: at rest and in the other modes).
        self.demanded_coefficient = np.full(len(m.devices), m.semi_active.d_min
                                            if m.semi_active is not None else 0.0)

    @property
    def semi_active(self) -> SemiActiveLaw | None:
        """The semi-active law at the output (its ``mode`` says which device runs)."""
        return self._law

    @property
    def dt_s(self) -> float:
        """Sample interval [s]."""
        return self.matrices.dt_s

    @property
    def measurement_names(self) -> tuple[str, ...]:
        return self.matrices.measurement_names

    def reset(self) -> None:
        """Zero the controller state (vehicle at rest)."""
        self.state = np.zeros(self.matrices.order)
        if self._law is not None:
            self.demanded_coefficient[:] = self._law.d_min

    def step(self, measurements: np.ndarray) -> np.ndarray:
        """One sample: measurements [m/s^2, m/s] -> device commands [N] (held one interval).

        Semi-active schemes return the Eq. 9 target force; in valve mode the demanded
        coefficients [N s/m] of the same sample are in :attr:`demanded_coefficient`.
        """
        m = np.asarray(measurements, dtype=float)
        if m.shape != (self._nm,):
            raise InputError(f"controller measurement vector has shape {m.shape}; expected "
                             f"({self._nm},): {', '.join(self.measurement_names)}")
        a = m[:self._na]
        u = self._C @ self.state + self._Dy @ a
        if self._law is not None:
            v = m[self._v]
            if self._valve:
                c = self._law.coefficient(u, v, out=self.demanded_coefficient)
                u = c * v
            else:
                u = self._law(u, v)
        x = self._A @ self.state + self._By @ a
        if self._use_bu:
            x += self._Bu @ u
        self.state = x
        return u


def discretise_zoh(A: np.ndarray, B: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation (inputs held over each interval)."""
    n, m = B.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = A * dt_s, B * dt_s
    E = expm(big)
    return E[:n, :n], E[:n, n:]


def closed_loop(plant: DiscretePlant, ctrl: ControllerMatrices
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sampled closed loop of the full 9-DOF plant and the controller, clipping bypassed.

    Returns
    -------
    Phi, G0, G1
        ``z[k+1] = Phi z[k] + G0 w[k] + G1 w[k+1]`` with ``z = [x_plant, x_controller]``.
    """
    Ca, Da = plant.rows(ctrl.sensor_names)
    Ak, Bk, Ck, Dk = ctrl.linear_loop()
    Bu = plant.Bu
    top = np.hstack([plant.Ad + Bu @ Dk @ Ca, Bu @ Ck])
    bottom = np.hstack([Bk @ Ca, Ak])
    Phi = np.vstack([top, bottom])
    G0 = np.vstack([plant.Bw0 + Bu @ Dk @ Da, Bk @ Da])
    G1 = np.vstack([plant.Bw1, np.zeros((Ak.shape[0], plant.Bw1.shape[1]))])
    return Phi, G0, G1


def spectral_radius(plant: DiscretePlant, ctrl: ControllerMatrices) -> float:
    """Largest |eigenvalue| of the sampled closed loop (< 1: stable)."""
    return float(np.max(np.abs(np.linalg.eigvals(closed_loop(plant, ctrl)[0]))))


def check_stable(plant: DiscretePlant, ctrl: ControllerMatrices, what: str) -> float:
    """Raise :class:`DesignError` unless the sampled loop is stable.

    Returns the spectral radius.
    """
    rho = spectral_radius(plant, ctrl)
    if not rho < 1.0 - 1e-9:
        raise DesignError(f"{what}: closed loop on the 9-DOF plant is unstable (spectral radius "
                         f"{rho:.6f} >= 1 at dt = {plant.dt_s:g} s); design refused")
    return rho
