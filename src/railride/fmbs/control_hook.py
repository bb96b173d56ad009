"""Force input of mechatronic suspensions: a controller drives actuator forces in the 3-D model.

A controller is any object with ``step(measurements) -> forces`` and ``dt_s`` (for example
:class:`railride.control.controller.Controller`); optional ``measurement_names`` say what it
takes (default ``acc_front, acc_centre, acc_rear``; names as in :mod:`railride.fmbs.sensors`)
and optional ``reset()`` is called before a run. It runs inside the simulation's
``PreStepUserFunction`` every ``dt_s`` (a whole number of solver steps): at sample k it gets
the measurements of the state at ``t_k`` and returns one command per device, held until the
next sample. The device lag (seed Eq. 8, first-order, vehicle file's response time) is
applied at every solver step (exact for the held command); ``lag=None`` switches it off.

Semi-active valves: a controller whose ``semi_active`` attribute is a
:class:`~railride.control.actuators.SemiActiveLaw` in valve mode (the default; ``lag`` =
``"coefficient"``) also provides ``demanded_coefficient`` [N s/m] after each ``step``.
Then the devices are dampers with a lagging valve
(:class:`~railride.control.actuators.SemiActiveValve`): at every solver step the
coefficient ``c`` is advanced exactly (ZOH, same lag) under the held demand and set as the
*damping coefficient* of the device's two damper connectors (on top of their residual
damping, ``split c`` each), so the solver itself evaluates ``F = c v_rel`` with the
current velocity inside the implicit step: the device never pushes, ``F v_rel >= 0`` at
every instant, and a large ``d_max`` on the light axle-box cannot destabilise the run as a
force ``c v_rel`` computed from the previous step's state and held could (the price: the
modified Newton's Jacobian no longer matches exactly, about 1.7 instead of 1 iteration per
step, ~40 % more wall time than the force-lag mode). The records are ``damping_<d>`` (``c`` at the output times) [N s/m],
``force_<d> = c v_rel`` at the same instants (``v_rel`` the ``vrel_<d>`` sensor) [N] and
``cmd_<d>`` (the controller's Eq. 9 target force) [N]. A semi-active law in
``"force"`` mode (seed Eq. 9 literal) and full-active controllers drive the lagged force as
below. :attr:`ActuatorInput.mode` and :meth:`ActuatorInput.describe` say which ran.

Devices and where their force acts (the 9-DOF model's labels and sign):

* ``scheme="secondary"``: ``s1, s2``, between bogie frame and car body along the two
  secondary vertical dampers of that bogie;
* ``scheme="primary"``: ``p1 .. p4``, between axle-box and bogie frame along the two primary
  vertical dampers of that wheelset.

A positive force pushes the upper body (car body, resp. bogie frame) up. Each device's force
is shared equally by the left and right element (``split = 0.5``, so the sum equals the
9-DOF force) and enters as the ``force`` of those damper connectors, whose passive
coefficient is replaced by what the stage keeps (:meth:`railride.vehicle.Vehicle.
vertical_damping`: in the secondary stage the dampers go and the residual damping sits on the
air springs; in the primary stage half the per-wheelset residual on each damper). A zero-force controller therefore equals the passive vehicle with those
dampers set to the residual damping (tested).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..control.actuators import (DiscreteLag, FirstOrderLag, SemiActiveLaw, SemiActiveValve,
                                 lag_from_mechatronic)
from ..errors import InputError
from ..schemes import STAGES
from ..vehicle import Vehicle
from .sensors import device_dampers

SCHEMES = STAGES
DEFAULT_MEASUREMENTS = ("acc_front", "acc_centre", "acc_rear")


class ActuatorInput:
    """A controller and where its forces go.

    Parameters
    ----------
    controller : object
        ``step(np.ndarray) -> np.ndarray`` and ``dt_s`` [s] (see module docstring); with a
        ``semi_active`` law in valve mode also ``demanded_coefficient`` [N s/m].
    scheme : {"secondary", "primary"}
    lag : FirstOrderLag, "vehicle" or None
        Device lag (of the force, or of a valve's coefficient); ``"vehicle"`` (default)
        takes the vehicle file's response time, ``None`` makes the device ideal.
    split : float
        Share of a device's force (or damping coefficient) carried by each of its two
        elements.

    Attributes
    ----------
    semi_active : SemiActiveLaw or None
        The controller's semi-active law (``None`` for a force actuator).
    """

    def __init__(self, controller: Any, scheme: str, lag: FirstOrderLag | str | None = "vehicle",
                 split: float = 0.5) -> None:
        if scheme not in SCHEMES:
            raise InputError(f"actuator scheme {scheme!r}; expected one of {', '.join(SCHEMES)}")
        if not callable(getattr(controller, "step", None)):
            raise InputError("controller has no step(measurements) method")
        dt = float(getattr(controller, "dt_s", float("nan")))
        if not (math.isfinite(dt) and dt > 0):
            raise InputError(f"controller dt_s = {dt!r}; expected a positive sample interval [s]")
        self.controller = controller
        self.scheme = scheme
        self.lag = lag
        self.split = float(split)
        self.dt_s = dt
        self.devices = tuple(device_dampers(scheme))
        self.measurement_names = tuple(getattr(controller, "measurement_names",
                                               DEFAULT_MEASUREMENTS))
        law = getattr(controller, "semi_active", None)
        self.semi_active: SemiActiveLaw | None = law if isinstance(law, SemiActiveLaw) else None
        if self.valve:
            c = getattr(controller, "demanded_coefficient", None)
            if c is None or np.shape(c) != (len(self.devices),):
                raise InputError("a semi-active controller in valve mode must provide "
                                 f"demanded_coefficient, one per device ({len(self.devices)}) "
                                 "[N s/m]")

    @property
    def valve(self) -> bool:
        """True if the devices are semi-active valves (lag on the damping coefficient)."""
        return self.semi_active is not None and self.semi_active.is_valve

    @property
    def mode(self) -> str:
        """``"valve"``, ``"force-lag (seed Eq. 9 literal)"`` or ``"active (force lag)"``."""
        return self.semi_active.mode if self.semi_active is not None else "active (force lag)"

    def describe(self, vehicle: Vehicle | None = None) -> dict[str, Any]:
        """JSON-serialisable record of the devices (for result metadata).

        Parameters
        ----------
        vehicle
            Gives the response time when ``lag="vehicle"``.
        """
        lag = self.lag
        if lag == "vehicle":
            lag = lag_from_mechatronic(vehicle.mechatronic) if vehicle is not None else None
            t_r: float | str | None = lag.time_constant_s if lag is not None else "vehicle"
        else:
            t_r = lag.time_constant_s if lag is not None else None
        return {"scheme": self.scheme, "devices": list(self.devices), "mode": self.mode,
                "semi_active": (self.semi_active.describe() if self.semi_active is not None
                                else None),
                "response_time_s": t_r, "controller_dt_s": self.dt_s, "split": self.split}

    def residual_damping(self, vehicle: Vehicle) -> float:
        """Passive coefficient [N s/m] left on each device's damper connector
        (:meth:`railride.vehicle.Vehicle.vertical_damping`: 0 in the secondary stage, whose
        residual damping sits on the air springs; half the per-wheelset value in the
        primary stage)."""
        d = vehicle.vertical_damping(self.scheme)
        return d.secondary_damper if self.scheme == "secondary" else d.primary_damper

    def bind(self, mbs, model, sensors, step_s: float, n_steps: int, output_every: int
             ) -> "_BoundActuators":
        """Prepare a run (called by the simulation)."""
        return _BoundActuators(self, mbs, model, sensors, step_s, n_steps, output_every)


class _BoundActuators:
    """Per-run state of an :class:`ActuatorInput` (measurement readers, lag, records)."""

    def __init__(self, spec: ActuatorInput, mbs, model, sensors, step_s: float, n_steps: int,
                 output_every: int) -> None:
        every = spec.dt_s / step_s
        self.every = int(round(every))
        if self.every < 1 or abs(every - self.every) > 1e-6:
            raise InputError(f"controller dt_s = {spec.dt_s:g} s is not a whole number of solver "
                             f"steps ({step_s:g} s)")
        self.spec, self.mbs = spec, mbs
        pairs = device_dampers(spec.scheme)
        self.elements = [model.elements[name] for dev in spec.devices for name in pairs[dev]]
        acc, vel, base = self._linear_reader(spec.measurement_names, model, sensors)
        self.read_acc, self.read_base = acc, base
        self.read_vel = vel if np.any(vel) else None
        self.meas = np.zeros(len(base))
        self.meas_v = np.zeros(len(base))
        lag = spec.lag
        if lag == "vehicle":
            lag = lag_from_mechatronic(model.vehicle.mechatronic)
        nd = len(spec.devices)
        self.command = np.zeros(nd)
        self.force = np.zeros(nd)
        n_out = n_steps // output_every + 1
        self.output_every, self.n_steps = output_every, n_steps
        self.cmd_record = np.zeros((n_out, nd))
        self.force_record = np.zeros((n_out, nd))
        self.valve: SemiActiveValve | None = None
        if spec.valve:
            self.lag = None
            self.valve = SemiActiveValve(spec.semi_active, lag, step_s, nd)
            self.force = self.valve.force
            self.residual = spec.residual_damping(model.vehicle)   # per element [N s/m]
            self.damping = np.empty(nd)                           # per element [N s/m]
            # F = c v_rel at the output times, from the stored damper sensors after the run
            self.vrel_terms = [self._sensor_terms(f"vrel_{d}", model, sensors)
                               for d in spec.devices]
            self.coef_record = np.zeros((n_out, nd))
            self.coef_record[0] = self.valve.coefficient
        else:
            self.lag = DiscreteLag(lag, step_s, nd) if lag is not None else None
        if hasattr(spec.controller, "reset"):
            spec.controller.reset()

    def _sensor_terms(self, name: str, model, sensors) -> list[tuple[int, np.ndarray, str]]:
        return measurement_terms(name, model, sensors)

    def _linear_reader(self, names, model, sensors) -> tuple[np.ndarray, np.ndarray,
                                                             np.ndarray]:
        """``(A, V, b)`` with ``measurements = A q_tt + V q_t + b``, probed at the current
        (static) state.

        The sensors are linear in the accelerations (resp. velocities) for a given
        configuration; their rows are read once here by setting unit accelerations
        (velocities) and calling the sensors, so the step callback needs one state read and
        two small products instead of a ``GetSensorValues`` per measurement (each of which
        allocates in Exudyn). What this leaves out: the change of the rows with the
        configuration (rotations of a few mrad) and the velocity-product terms of the
        accelerations (``omega x (omega x p)``, ``2 omega x v``), 1e-5 of the measured
        accelerations here (tested against the sensors during a run).
        """
        import exudyn as exu

        mbs, sd = self.mbs, self.mbs.systemData
        current = exu.ConfigurationType.Current
        terms = [self._sensor_terms(n, model, sensors) for n in names]
        q_t = np.asarray(sd.GetODE2Coordinates_t(configuration=current), float)
        q_tt = np.asarray(sd.GetODE2Coordinates_tt(configuration=current), float)
        nq = q_t.size

        def read() -> np.ndarray:
            return np.array([sum(float(np.dot(w, mbs.GetSensorValues(s))) for s, w, _ in tt)
                             for tt in terms])

        sd.SetODE2Coordinates_t(np.zeros(nq), configuration=current)
        sd.SetODE2Coordinates_tt(np.zeros(nq), configuration=current)
        base = read()
        kinds = np.array([[k == "tt" for _, _, k in tt][0] for tt in terms])
        rows = {"tt": np.zeros((len(names), nq)), "t": np.zeros((len(names), nq))}
        try:
            for kind, setter in (("tt", sd.SetODE2Coordinates_tt),
                                 ("t", sd.SetODE2Coordinates_t)):
                sel = kinds if kind == "tt" else ~kinds
                unit = np.zeros(nq)
                for i in range(nq):
                    unit[i] = 1.0
                    setter(unit, configuration=current)
                    rows[kind][sel, i] = (read() - base)[sel]
                    unit[i] = 0.0
                setter(np.zeros(nq), configuration=current)
        finally:
            sd.SetODE2Coordinates_t(q_t, configuration=current)
            sd.SetODE2Coordinates_tt(q_tt, configuration=current)
        return rows["tt"], rows["t"], base

    def measurements(self) -> np.ndarray:
        """The controller's measurements of the current state (a new array each call)."""
        sd = self.mbs.systemData
        np.matmul(self.read_acc, sd.GetODE2Coordinates_tt(), out=self.meas)
        if self.read_vel is not None:
            np.matmul(self.read_vel, sd.GetODE2Coordinates_t(), out=self.meas_v)
            self.meas += self.meas_v
        self.meas += self.read_base
        return self.meas.copy()

    def _stored_vrel(self) -> np.ndarray:
        """Device relative velocities at the output times [m/s], (n_out, n_devices), from
        the damper sensors' stored data."""
        def stored(s: int) -> np.ndarray:
            return np.asarray(self.mbs.GetSensorStoredData(s))[:, 1:4]

        return np.column_stack([sum(stored(s) @ w for s, w, _ in terms)
                                for terms in self.vrel_terms])

    def __call__(self, n: int) -> None:
        """At the callback of the step ending at ``n h`` (state at ``(n-1) h``)."""
        k = n - 1
        if k % self.every == 0:
            self.command = np.asarray(self.spec.controller.step(self.measurements()), float)
            if self.command.shape != self.force.shape:
                raise InputError(f"controller returned {self.command.shape} forces; expected "
                                 f"{self.force.shape}: {', '.join(self.spec.devices)}")
            if self.valve is not None:
                self.valve.set_demand(self.spec.controller.demanded_coefficient)
        if self.valve is not None:
            self._valve_step(n)
            return
        self.force = self.lag.step(self.command) if self.lag is not None else self.command
        f = -self.spec.split * self.force   # SpringDamper force: tension positive
        for d in range(len(self.force)):
            self.mbs.SetObjectParameter(self.elements[2 * d], "force", float(f[d]))
            self.mbs.SetObjectParameter(self.elements[2 * d + 1], "force", float(f[d]))
        if n % self.output_every == 0:
            j = n // self.output_every
            self.cmd_record[j] = self.command
            self.force_record[j] = self.force

    def _valve_step(self, n: int) -> None:
        """Valve mode: advance ``c`` over the step and set it as the connectors' damping (in
        place on preallocated buffers); ``F = c v_rel`` follows after the run."""
        valve, every = self.valve, self.output_every
        c = valve.step()
        np.multiply(c, self.spec.split, out=self.damping)
        self.damping += self.residual
        set_par, el = self.mbs.SetObjectParameter, self.elements
        for d in range(len(c)):
            dd = float(self.damping[d])
            set_par(el[2 * d], "damping", dd)
            set_par(el[2 * d + 1], "damping", dd)
        if n % every == 0:
            j = n // every
            self.cmd_record[j] = self.command
            self.coef_record[j] = c

    def signals(self) -> tuple[dict[str, np.ndarray], dict[str, str]]:
        """Records ``cmd_<d>``, ``force_<d>`` [N] (and ``damping_<d>`` [N s/m] for valves).

        Called after the run. In valve mode ``F = c v_rel`` at each output time ``t_j``
        from the coefficient of the step ending at ``t_j`` (``damping_<d>``) and the
        relative velocity the damper sensors stored at ``t_j``.
        """
        if self.valve is not None:
            v = self._stored_vrel()
            n = min(len(v), len(self.coef_record))
            self.force_record[:n] = self.coef_record[:n] * v[:n]
        sig, units = {}, {}
        for d, dev in enumerate(self.spec.devices):
            sig[f"cmd_{dev}"] = self.cmd_record[:, d].copy()
            sig[f"force_{dev}"] = self.force_record[:, d].copy()
            units[f"cmd_{dev}"] = units[f"force_{dev}"] = "N"
            if self.valve is not None:
                sig[f"damping_{dev}"] = self.coef_record[:, d].copy()
                units[f"damping_{dev}"] = "N s/m"
        return sig, units


def measurement_terms(name: str, model, sensors) -> list[tuple[int, np.ndarray, str]]:
    """A measurement as ``sum w . value(sensor)``: (sensor, w, "tt" or "t") terms, the
    sensor an acceleration ("tt") or a relative velocity ("t")."""
    up = np.array([0.0, 0.0, 1.0])
    if name.startswith("acc_"):
        pos = name[4:]
        if pos in sensors.carbody:
            return [(sensors.carbody[pos], up, "tt")]
        if pos.startswith("bogie") and pos[5:] in ("1", "2"):
            return [(sensors.bogie[int(pos[5:]) - 1], up, "tt")]
    if name.startswith("vrel_"):
        dev = name[5:]
        pairs = {**device_dampers("secondary"), **device_dampers("primary")}
        names = pairs.get(dev, (dev,) if dev in sensors.damper else None)
        if names is not None:
            w = 1.0 / len(names)
            return [(sensors.damper[n], -w * model.element_axis[n], "t") for n in names]
    raise InputError(f"controller measurement {name!r} is not available in the 3-D model; "
                     "expected acc_front/centre/rear, acc_bogie1/2, vrel_s1.., vrel_p1.. "
                     "or a damper name such as vrel_sd1L")
