"""The linearised 3-D vehicle, reduced by balanced truncation, as a controller design model.

Design model ``"3d"``: the plant of :func:`railride.fmbs.linear_plant.linear_plant` with the
track as an input, reduced to an order comparable to the 9-DOF design model and packed as a
:class:`railride.control.ControlPlant` (same inputs and outputs), so that the H-infinity
and LQG designs use it unchanged.

Track input (as the 9-DOF model's ``z_w1..4, dz_w1..4``). Each wheel's contact is a linear
spring-damper on the compression ``u = z_rail + g q`` (:class:`railride.fmbs.inputs.
ContactMonitor`: ``g`` has ``-1`` on the wheelset's height, the slope and roll terms on its
lateral and roll coordinates), with the normal force ``N = N0 + k_n u + c_n du/dt``. Its
virtual work ``-N g dq`` makes the linear terms ``k_n g' g`` of the stiffness (already in
Exudyn's linearisation) and the input force ``-k_n g' z_rail - c_n g' dz_rail``: the
wheelset input ``z_wi`` is the height of both rails at axle ``i`` (no cross level), its
column the sum of the two wheels'. A rail lift of all eight wheels lifts the vehicle as a
rigid body, so ``K q_heave = B_z 1`` (the test checks it).

Mechanical plant (device forces acting directly, as the 9-DOF model's ``u_<d>``)::

    inputs   z_w1..4 [m], dz_w1..4 [m/s], u_<d> [N]
    outputs  acc_front, acc_centre, acc_rear, acc_bogie1, acc_bogie2 [m/s^2], vrel_<d> [m/s]

Reduction, in three steps:

1. the slow part: the rolling along the track and the wheelsets' spins have no stiffness;
   the linearisation holds them by tiny supports (:data:`railride.fmbs.eigen.
   EIGEN_SUPPORT_STIFFNESS`), which leaves eigenvalues below :data:`SLOW_HZ`. They are split
   off by an ordered real Schur form and a Sylvester equation (an exact block
   diagonalisation) and dropped; their share of the frequency response in the band
   (:data:`BAND_HZ`) is measured and the reduction is refused (``DesignError``) above
   :data:`SLOW_SHARE_MAX` (they are nearly uncontrollable and unobservable from the
   vertical inputs and outputs);
2. the modes above :data:`RESIDUAL_HZ` are replaced by their static gain (added to ``D``);
3. balanced truncation (SLICOT ``ab09md`` as ``ct.balred``: an unstable part, e.g. hunting
   above the critical speed, is kept whole) of the rest, with inputs and outputs scaled by
   typical magnitudes (:data:`INPUT_SCALE`, :data:`OUTPUT_SCALE`) so that the Hankel
   singular values weigh the channels alike. In those units the error of the stable part
   is bounded by twice the sum of the discarded Hankel singular values (Glover 1984, "All
   optimal Hankel-norm approximations of linear multivariable systems and their
   L-infinity error bounds", Int. J. Control 39(6)).

The reduced model is built at the design speed (the creep terms depend on it) with the
scheme's residual damping, the car body of the 3-D run (rigid or the modal basis) and the
run's car-body formulation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import schur, solve_sylvester

from ..control.controller import DesignError
from ..control.plant import ControlPlant
from ..errors import InputError
from ..ninedof.model import ACCELERATION_OUTPUTS, CONTROL_INPUTS, LinearSystem, TRACK_INPUTS
from .inputs import ContactMonitor
from .linear_plant import LinearVehicle, linear_vehicle, plant_parts
from ..vehicle import Vehicle
from .simulate import FmbsVehicle, SolverSettings

SLOW_HZ = 0.05
"""Eigenvalues below this [Hz] are the held rolling/spin freedoms (step 1)."""
RESIDUAL_HZ = 300.0
"""Eigenvalues above this [Hz] (axle-boxes, local contact modes) are replaced by their
static gain before the truncation (step 2). The wheelset bounce on the Hertz contact
(~170 Hz) stays: its quasi-static velocity drives the primary dampers, which a static
gain would lose (48 % error on the bogie accelerations at 15 Hz with the bound at 40 Hz)."""
BAND_HZ = (0.5, 20.0)
"""Band where the reduced model must follow the full one [Hz]."""
SLOW_SHARE_MAX = 1e-2
"""Largest in-band gain of the dropped slow part relative to the full plant's [-]."""
INPUT_SCALE = {"z": 1e-3, "dz": 1e-2, "u": 1e3}
"""Typical wheelset displacement [m], velocity [m/s] and device force [N] (scaling)."""
OUTPUT_SCALE = {"acc": 0.1, "vrel": 1e-2}
"""Typical acceleration [m/s^2] and device relative velocity [m/s] (scaling)."""
DEFAULT_ORDER = 48
"""States of the reduced mechanical plant (the device lags come on top); the FE-matched
9-DOF design model of the secondary stage has 84."""


def track_input_matrices(fm: FmbsVehicle, lin: LinearVehicle) -> tuple[np.ndarray, np.ndarray]:
    """Generalised forces per unit wheelset height and velocity, ``(n, 4)`` each
    [N/m, N s/m], in the independent coordinates (see the module docstring)."""
    mon = ContactMonitor(fm.mbs, fm.model)
    bz_w = -(lin.basis.T @ mon.kg.T)      # (n, 8): one column per wheel
    bdz_w = -(lin.basis.T @ mon.cg.T)
    axle = np.array([int(tag[0]) - 1 for tag in fm.model.wheel_names])
    pick = np.zeros((len(axle), 4))
    pick[np.arange(len(axle)), axle] = 1.0
    return bz_w @ pick, bdz_w @ pick


def vehicle_plant(fm: FmbsVehicle, stage: str, lin: LinearVehicle | None = None
                  ) -> LinearSystem:
    """Full-order mechanical plant of the linearised 3-D vehicle: track and device forces
    in, the five accelerations and the device relative velocities out (module docstring).

    States ``q, q'`` (independent coordinates); the accelerations have a direct
    feed-through of the device forces and of the wheelset heights and velocities.
    """
    lin = lin or linear_vehicle(fm)
    parts = plant_parts(fm, stage, lin)
    n, nd = lin.n, len(parts.devices)
    bz, bdz = track_input_matrices(fm, lin)
    minv = np.linalg.inv(lin.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ lin.K, -minv @ lin.D]])
    forcing = minv @ np.hstack([bz, bdz, parts.b_force])          # q'' per unit input
    B = np.vstack([np.zeros((n, forcing.shape[1])), forcing])
    C = np.vstack([parts.c_acc @ A[n:], np.hstack([np.zeros((nd, n)), parts.c_vrel])])
    D = np.vstack([parts.c_acc @ forcing, np.zeros((nd, forcing.shape[1]))])
    states = tuple(f"q{i}" for i in range(n)) + tuple(f"dq{i}" for i in range(n))
    outputs = parts.acc_names + tuple(f"vrel_{d}" for d in parts.devices)
    return LinearSystem(A, B, C, D, states, TRACK_INPUTS + CONTROL_INPUTS[stage], outputs)


@dataclass(frozen=True)
class Reduction:
    """Record of a reduction (:func:`reduce_plant`).

    Attributes
    ----------
    full_order : states of the full mechanical plant
    slow_order : states of the dropped slow part (step 1)
    residual_order : states above :data:`RESIDUAL_HZ`, replaced by their static gain
    order : states of the reduced plant
    unstable_order : states kept whole by the truncation (eigenvalues with Re >= 0)
    hankel_singular_values : of the stable part, scaled units, descending [-]
    error_bound : ``2 sum`` of the discarded ones: bound on the H-infinity norm of the
        error of the stable part, scaled units [-]
    slow_share : in-band peak gain of the dropped slow part over the full plant's [-]
    """

    full_order: int
    slow_order: int
    residual_order: int
    order: int
    unstable_order: int
    hankel_singular_values: tuple[float, ...]
    error_bound: float
    slow_share: float

    def to_dict(self) -> dict[str, Any]:
        return {"full_order": self.full_order, "slow_order": self.slow_order,
                "residual_order": self.residual_order,
                "order": self.order, "unstable_order": self.unstable_order,
                "hankel_singular_values": list(self.hankel_singular_values),
                "error_bound": self.error_bound, "slow_share": self.slow_share,
                "input_scale": INPUT_SCALE, "output_scale": OUTPUT_SCALE,
                "slow_hz": SLOW_HZ, "residual_hz": RESIDUAL_HZ, "band_hz": list(BAND_HZ)}


def io_scales(sys: LinearSystem) -> tuple[np.ndarray, np.ndarray]:
    """Typical magnitude of every input and output of ``sys`` (:data:`INPUT_SCALE`,
    :data:`OUTPUT_SCALE`), by name."""
    def of(name: str, table: dict[str, float]) -> float:
        for key in sorted(table, key=len, reverse=True):
            if name.startswith(key):
                return table[key]
        raise InputError(f"signal {name!r}: no typical magnitude (expected a name starting "
                         f"with one of {', '.join(table)})")
    return (np.array([of(nm, INPUT_SCALE) for nm in sys.input_names]),
            np.array([of(nm, OUTPUT_SCALE) for nm in sys.output_names]))


def peak_gain_in_band(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                      f_hz: np.ndarray) -> np.ndarray:
    """Largest singular value of ``C (jw - A)^-1 B + D`` at each frequency [Hz]."""
    n = A.shape[0]
    out = np.empty(len(f_hz))
    for k, f in enumerate(f_hz):
        h = C @ np.linalg.solve(2j * math.pi * f * np.eye(n) - A, B) + D
        out[k] = np.linalg.svd(h, compute_uv=False)[0]
    return out


def split_modes(A: np.ndarray, B: np.ndarray, C: np.ndarray, f_hz: float):
    """Block-diagonalise ``(A, B, C)`` into the eigenvalues below ``f_hz`` [Hz] (in
    modulus) and the rest: ordered real Schur form, then the Sylvester equation that
    removes the coupling block.

    Returns ``(low, high)``, each ``(A, B, C)``: the transfer is the sum of the two.
    """
    w = 2 * math.pi * f_hz
    T, Z, k = schur(A, output="real", sort=lambda re, im: math.hypot(re, im) < w)
    X = solve_sylvester(T[:k, :k], -T[k:, k:], -T[:k, k:])   # T11 X - X T22 + T12 = 0
    Bt, Ct = Z.T @ B, C @ Z
    return (T[:k, :k], Bt[:k] - X @ Bt[k:], Ct[:, :k]), (T[k:, k:], Bt[k:], Ct[:, k:] + Ct[:, :k] @ X)


def reduce_plant(sys: LinearSystem, order: int = DEFAULT_ORDER
                 ) -> tuple[LinearSystem, Reduction]:
    """Reduce a mechanical plant (:func:`vehicle_plant`) to ``order`` states (module
    docstring); the feed-through ``D`` is kept. States of the result are ``x0, x1, ...``.

    Raises
    ------
    InputError
        ``order`` not a positive integer.
    DesignError
        The slow part matters in the band, or the order is below the unstable part's.
    """
    from slycot import ab09md

    if not (isinstance(order, (int, np.integer)) and order > 0):
        raise InputError(f"reduced order {order!r}: expected a positive integer")
    su, sy = io_scales(sys)
    A, B, C, D = sys.A, sys.B * su, sys.C / sy[:, None], sys.D * su / sy[:, None]
    (As, Bs, Cs), (Af, Bf, Cf) = split_modes(A, B, C, SLOW_HZ)
    f = np.geomspace(*BAND_HZ, 120)
    full = peak_gain_in_band(A, B, C, D, f)
    slow = peak_gain_in_band(As, Bs, Cs, np.zeros_like(D), f) if As.size else 0.0 * f
    share = float(np.max(slow) / np.max(full))
    if share > SLOW_SHARE_MAX:
        raise DesignError(f"3-D design model: the slow part (below {SLOW_HZ:g} Hz) reaches "
                          f"{share:.2g} of the in-band gain (> {SLOW_SHARE_MAX:g}); it cannot "
                          "be dropped")
    (Af, Bf, Cf), (Ah, Bh, Ch) = split_modes(Af, Bf, Cf, RESIDUAL_HZ)
    D = D - Ch @ np.linalg.solve(Ah, Bh)           # the fast part by its static gain
    n_unstable = int(np.sum(np.linalg.eigvals(Af).real >= 0.0))
    if order < n_unstable or order > Af.shape[0]:
        raise DesignError(f"3-D design model: order {order} outside [{n_unstable}, "
                          f"{Af.shape[0]}] (unstable part, fast part)")
    nr, Ar, Br, Cr, ns, hsv = ab09md("C", "B", "N", Af.shape[0], B.shape[1], C.shape[0],
                                     Af, Bf, Cf, alpha=0.0, nr=order, tol=0.0)
    hsv = np.asarray(hsv)[:ns]
    kept = nr - (Af.shape[0] - ns)
    red = Reduction(A.shape[0], As.shape[0], Ah.shape[0], int(nr), Af.shape[0] - int(ns),
                    tuple(float(h) for h in hsv), float(2.0 * np.sum(hsv[kept:])), share)
    Ar, Br, Cr = Ar[:nr, :nr], Br[:nr] / su, Cr[:, :nr] * sy[:, None]
    return LinearSystem(Ar, Br, Cr, D * sy[:, None] / su, tuple(f"x{i}" for i in range(nr)),
                        sys.input_names, sys.output_names), red


@dataclass(frozen=True)
class ReducedPlant3D(ControlPlant):
    """A :class:`railride.control.ControlPlant` whose model is the reduced linearised 3-D
    vehicle (same inputs ``z_w1..4, dz_w1..4, cmd_<d>`` and outputs as the 9-DOF plant's,
    less the strokes). ``params`` are the matched 9-DOF model's (records only).

    Attributes
    ----------
    speed_ms : speed of the linearisation [m/s]
    reduction : the reduction record
    """

    speed_ms: float
    reduction: Reduction

    @property
    def cache_key(self) -> tuple:
        """Distinguishes this plant from the 9-DOF plant of the same parameters."""
        return ("3d", self.speed_ms, self.reduction.hankel_singular_values[:4])


def reduced_plant_3d(vehicle: Vehicle, scheme: str, speed_ms: float, flexible: Any = True,
                     settings: SolverSettings | None = None, order: int = DEFAULT_ORDER,
                     response_time_s: float | None = None) -> ReducedPlant3D:
    """The design model ``"3d"`` of ``scheme`` (module docstring).

    Parameters
    ----------
    vehicle
        Vehicle description.
    scheme
        A mechatronic scheme (:data:`railride.control.plant.MECHATRONIC_SCHEMES`).
    speed_ms
        Speed of the linearisation [m/s] (the design speed).
    flexible
        ``False`` (rigid car body), ``True`` (the vehicle's modal basis) or a modal basis.
    settings
        3-D solver settings (its car-body formulation); default the default settings.
    order
        States of the reduced mechanical plant.
    response_time_s
        Device response time [s]; default the vehicle's.

    Raises
    ------
    InputError
        Unknown scheme or bad order.
    DesignError
        The reduction is refused (see :func:`reduce_plant`).
    """
    from ..control.plant import MECHATRONIC_SCHEMES
    from ..schemes import device_names, stage_of
    from .control_hook import ActuatorInput

    if scheme not in MECHATRONIC_SCHEMES:
        raise InputError(f"scheme {scheme!r}: expected one of {', '.join(MECHATRONIC_SCHEMES)}")
    stage = stage_of(scheme)
    devices = device_names(stage)
    fm = FmbsVehicle(vehicle, speed_ms, flexible,
                     actuators=ActuatorInput(_Idle(len(devices)), stage),
                     settings=settings if settings is not None else SolverSettings())
    return reduced_plant_of(fm, scheme, order=order, response_time_s=response_time_s)


def reduced_plant_of(fm: FmbsVehicle, scheme: str, lin: LinearVehicle | None = None,
                     order: int = DEFAULT_ORDER, response_time_s: float | None = None
                     ) -> ReducedPlant3D:
    """:func:`reduced_plant_3d` of a 3-D vehicle already built (with the scheme's stage's
    residual damping, ``actuators`` given) and, optionally, linearised."""
    from ..control.actuators import SemiActiveLaw, lag_from_mechatronic
    from ..control.plant import _with_lag
    from ..ninedof import parameters_from_vehicle
    from ..schemes import device_names, stage_of

    stage = stage_of(scheme)
    vehicle = fm.vehicle
    reduced, record = reduce_plant(vehicle_plant(fm, stage, lin or linear_vehicle(fm)), order)
    lag = lag_from_mechatronic(vehicle.mechatronic, response_time_s)
    semi = (SemiActiveLaw.from_mechatronic(vehicle.mechatronic)
            if scheme.startswith("semi-active") else None)
    rigid = fm.carbody.n_flexible_modes == 0
    params = parameters_from_vehicle(vehicle, scheme, "rigid" if rigid else "fe")
    return ReducedPlant3D(scheme, stage, params, lag, semi,
                          _with_lag(reduced, lag, device_names(stage)), fm.speed_ms, record)


class _Idle:
    """A controller that commands no force (the devices' residual damping only)."""

    dt_s = 1.0e-3
    measurement_names = ("acc_front", "acc_centre", "acc_rear")

    def __init__(self, n_devices: int) -> None:
        self.n = n_devices

    def step(self, measurements: np.ndarray) -> np.ndarray:
        return np.zeros(self.n)
