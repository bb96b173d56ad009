"""The linearised 3-D vehicle as a control plant: device commands in, sensor signals out.

About the static equilibrium Exudyn gives ``M q'' + D q' + K q = Q`` (see
:func:`railride.fmbs.eigen.linearise`). The input and output matrices come from the same
Exudyn objects the time simulation uses, evaluated at the static state:

* a device of a mechatronic scheme acts through the ``force`` of its two damper connectors
  (:mod:`railride.fmbs.control_hook`: each element carries ``-split F``, tension positive).
  With ``J_e = dL_e/dq`` the extension rate of element ``e`` per unit coordinate velocity
  (read from the connector's velocity sensor with ``q' = e_i``), a tension ``T`` gives the
  generalised force ``-T J_e^T``, so device ``d`` enters as ``split (J_L + J_R)^T F_d``;
* a device's relative velocity (compression positive) is ``-(J_L + J_R) q' / 2``, so with
  ``split = 1/2`` its input column is minus its output row: the power a device puts in is
  ``-F v_rel``, as in the 9-DOF model;
* car-body and bogie accelerations are the sensors' vertical readings with ``q'' = e_i`` and
  ``q' = 0`` (the quadratic velocity terms vanish at rest).

The device lag (seed Eq. 8) sits between command and force, as in the 3-D run; the plant
is sampled with the command held (ZOH) at the controller's interval, which is how the step
callback applies it. With the Euler-parameter nodes of the FFRF body the equations are in
the independent coordinates (``q'_ode2 = N^T q'``).
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np

from ..control.actuators import FirstOrderLag
from ..control.controller import discretise_zoh
from ..control.plant import DiscretePlant
from ..errors import InputError
from ..ninedof.model import LinearSystem
from .eigen import _coordinate_names, linearise
from .sensors import device_dampers
from .simulate import FmbsVehicle

SPLIT = 0.5
"""Share of a device's force on each of its two damper connectors (control_hook)."""
ACCELERATION_OUTPUTS = ("acc_front", "acc_centre", "acc_rear", "acc_bogie1", "acc_bogie2")


@dataclass(frozen=True)
class LinearVehicle:
    """The 3-D vehicle linearised about its static equilibrium.

    Attributes
    ----------
    M, K, D : matrices in the independent coordinates [kg, N/m, N s/m and rotational]
    basis : ``(n_ode2, n)``; ODE2 velocities are ``basis @ q'``
    coordinate_names : (body, motion) of every ODE2 coordinate
    mass_diagonal : diagonal of the ODE2 mass matrix (energy shares of mode labels)
    """

    M: np.ndarray
    K: np.ndarray
    D: np.ndarray
    basis: np.ndarray
    coordinate_names: tuple[tuple[str, str], ...]
    mass_diagonal: np.ndarray

    @property
    def n(self) -> int:
        return int(self.M.shape[0])

    def dominant_coordinate(self, velocity_shape: np.ndarray) -> tuple[str, str]:
        """(body, motion) with the largest kinetic-energy share of a shape (independent
        coordinates)."""
        full = self.basis @ velocity_shape
        energy = self.mass_diagonal * np.abs(full) ** 2
        return self.coordinate_names[int(np.argmax(energy))]


def linear_vehicle(fm: FmbsVehicle) -> LinearVehicle:
    """Linearise ``fm`` (settled first if it has not been)."""
    m, k, d, nullspace = linearise(fm)
    n_ode2 = fm.mbs.systemData.ODE2Size()
    basis = np.eye(n_ode2) if nullspace is None else np.asarray(nullspace).T
    full_m = basis @ m @ basis.T
    return LinearVehicle(m, k, d, basis, tuple(_coordinate_names(fm)),
                         np.real(np.diag(full_m)).clip(min=0.0))


def _sensor_jacobian(fm: FmbsVehicle, sensors: dict[str, int], level: str
                     ) -> dict[str, np.ndarray]:
    """Each sensor's reading per unit ODE2 velocity (``level="velocity"``) or acceleration
    (``"acceleration"``, velocities zero) at the static state: ``(3, n_ode2)`` arrays."""
    mbs = fm.mbs
    cur = exu.ConfigurationType.Current
    state = mbs.systemData.GetSystemState()   # coordinates, velocities (not accelerations)
    acc = np.array(mbs.systemData.GetODE2Coordinates_tt(configuration=cur))
    n = mbs.systemData.ODE2Size()
    out = {name: np.zeros((3, n)) for name in sensors}
    unit = np.zeros(n)
    try:
        mbs.systemData.SetODE2Coordinates_t(np.zeros(n), configuration=cur)
        mbs.systemData.SetODE2Coordinates_tt(np.zeros(n), configuration=cur)
        setter = (mbs.systemData.SetODE2Coordinates_t if level == "velocity"
                  else mbs.systemData.SetODE2Coordinates_tt)
        for i in range(n):
            unit[:] = 0.0
            unit[i] = 1.0
            setter(unit, configuration=cur)
            for name, s in sensors.items():
                out[name][:, i] = mbs.GetSensorValues(s, configuration=cur)
    finally:
        mbs.systemData.SetSystemState(state)
        mbs.systemData.SetODE2Coordinates_tt(acc, configuration=cur)
    return out


def _extension_rates(fm: FmbsVehicle, lin: LinearVehicle, pairs: dict[str, tuple[str, str]]
                     ) -> dict[str, np.ndarray]:
    """Extension rate of every device element per unit independent velocity, ``(n,)``."""
    elements = sorted({e for pair in pairs.values() for e in pair})
    jv = _sensor_jacobian(fm, {e: fm.sensors.damper[e] for e in elements}, "velocity")
    return {e: fm.model.element_axis[e] @ jv[e] @ lin.basis for e in elements}


def stage_extension_rates(fm: FmbsVehicle, stage: str, lin: LinearVehicle
                          ) -> dict[str, np.ndarray]:
    """Extension rate of each damper connector of the stage's devices per unit independent
    velocity (the rows the device inputs and relative velocities are built from)."""
    return _extension_rates(fm, lin, _pairs(stage))


def _pairs(stage: str) -> dict[str, tuple[str, str]]:
    try:
        return device_dampers(stage)
    except ValueError:
        raise InputError(f"stage {stage!r}; expected 'secondary' or 'primary'") from None


def damped_vehicle(fm: FmbsVehicle, stage: str, coefficient: float,
                   lin: LinearVehicle | None = None,
                   extension_rates: dict[str, np.ndarray] | None = None) -> np.ndarray:
    """First-order matrix ``A`` (states ``q, q'``) of the vehicle whose devices are dampers
    of ``coefficient`` [N s/m] per device, on top of the residual damping.

    As the semi-active valve applies it: each of a device's two connectors gets
    ``split * coefficient`` on its own relative velocity (not the mean of the pair).
    ``extension_rates`` (:func:`stage_extension_rates`) saves reading the sensors again
    when several coefficients are checked on one linearisation.
    """
    lin = lin or linear_vehicle(fm)
    ext = (extension_rates if extension_rates is not None
           else _extension_rates(fm, lin, _pairs(stage)))
    d = lin.D + SPLIT * float(coefficient) * sum(np.outer(j, j) for j in ext.values())
    minv = np.linalg.inv(lin.M)
    n = lin.n
    return np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ lin.K, -minv @ d]])


@dataclass(frozen=True)
class PlantParts:
    """Input and output rows of one stage's devices and the accelerometers.

    Attributes
    ----------
    devices : device labels
    acc_names : accelerometer outputs (:data:`ACCELERATION_OUTPUTS` present)
    c_acc : vertical acceleration per unit ``q''``, ``(na, n)`` [-]
    c_vrel : device relative velocity per unit ``q'``, ``(nd, n)`` [-]
    b_force : generalised force per unit device force, ``(n, nd)`` [-]
    """

    devices: tuple[str, ...]
    acc_names: tuple[str, ...]
    c_acc: np.ndarray
    c_vrel: np.ndarray
    b_force: np.ndarray


def plant_parts(fm: FmbsVehicle, stage: str, lin: LinearVehicle) -> PlantParts:
    """Rows of the device inputs, relative velocities and accelerations (module docstring)."""
    pairs = _pairs(stage)
    sens = fm.sensors
    ext = _extension_rates(fm, lin, pairs)
    acc_sensors = {f"acc_{p}": s for p, s in sens.carbody.items()}
    acc_sensors.update({f"acc_bogie{j + 1}": s for j, s in enumerate(sens.bogie)})
    ja = _sensor_jacobian(fm, acc_sensors, "acceleration")
    c_vrel = np.array([-0.5 * (ext[a] + ext[b]) for a, b in pairs.values()])   # (nd, n)
    b_force = np.array([SPLIT * (ext[a] + ext[b]) for a, b in pairs.values()]).T   # (n, nd)
    acc_names = tuple(nm for nm in ACCELERATION_OUTPUTS if nm in ja)
    c_acc = np.array([ja[nm][2] @ lin.basis for nm in acc_names])   # (na, n)
    return PlantParts(tuple(pairs), acc_names, c_acc, c_vrel, b_force)


def linear_plant(fm: FmbsVehicle, stage: str, lag: FirstOrderLag | None,
                 lin: LinearVehicle | None = None,
                 parallel_damping: float = 0.0) -> LinearSystem:
    """Continuous plant ``cmd_<d> -> acc_*, vrel_<d>, force_<d>`` of one stage's devices.

    Parameters
    ----------
    fm
        The 3-D vehicle, built with the scheme's residual damping (``actuators`` given).
    stage
        ``"secondary"`` (devices ``s1, s2``) or ``"primary"`` (``p1 .. p4``).
    lag
        Device lag between command and force, or ``None`` (force = command).
    lin
        Linearisation of ``fm`` if already computed.
    parallel_damping
        A damper of this coefficient [N s/m] per device in parallel with each device, as
        :func:`damped_vehicle` applies it (the nominal damper of a semi-active design made
        about it, :mod:`railride.control.semi_active_design`); 0: none.

    Returns
    -------
    LinearSystem
        States ``q`` (independent coordinates), ``q'``, and one force per device [N];
        inputs ``cmd_<d>`` [N]; outputs the five accelerations [m/s^2], ``vrel_<d>`` [m/s]
        and ``force_<d>`` [N].
    """
    lin = lin or linear_vehicle(fm)
    parts = plant_parts(fm, stage, lin)
    devices, acc_names = parts.devices, parts.acc_names
    c_acc, c_vrel, b_force = parts.c_acc, parts.c_vrel, parts.b_force
    nd, n = len(devices), lin.n
    minv = np.linalg.inv(lin.M)
    damping = lin.D
    if parallel_damping:
        ext = _extension_rates(fm, lin, _pairs(stage))
        damping = lin.D + SPLIT * float(parallel_damping) * sum(np.outer(j, j)
                                                                for j in ext.values())
    if lag is None:
        la, lb = -1e6 * np.eye(nd), 1e6 * np.eye(nd)   # a 1 us lag: force = command
    else:
        la, lb, _, _ = lag.continuous(nd)
    z = np.zeros
    A = np.block([[z((n, n)), np.eye(n), z((n, nd))],
                  [-minv @ lin.K, -minv @ damping, minv @ b_force],
                  [z((nd, 2 * n)), la]])
    B = np.vstack([z((2 * n, nd)), lb])
    acc_rows = c_acc @ np.hstack([-minv @ lin.K, -minv @ damping, minv @ b_force])
    C = np.vstack([acc_rows, np.hstack([z((nd, n)), c_vrel, z((nd, nd))]),
                   np.hstack([z((nd, 2 * n)), np.eye(nd)])])
    D = z((C.shape[0], nd))
    states = (tuple(f"q{i}" for i in range(n)) + tuple(f"dq{i}" for i in range(n))
              + tuple(f"force_{d}" for d in devices))
    outputs = (acc_names + tuple(f"vrel_{d}" for d in devices)
               + tuple(f"force_{d}" for d in devices))
    return LinearSystem(A, B, C, D, states, tuple(f"cmd_{d}" for d in devices), outputs)


def sampled(plant: LinearSystem, dt_s: float) -> DiscretePlant:
    """The plant sampled with the commands held over ``dt_s`` [s] (no track input)."""
    Ad, Bu = discretise_zoh(plant.A, plant.B, dt_s)
    n, ny = plant.A.shape[0], plant.C.shape[0]
    return DiscretePlant(float(dt_s), Ad, np.zeros((n, 0)), np.zeros((n, 0)), Bu, plant.C,
                         np.zeros((ny, 0)), plant.output_names)
