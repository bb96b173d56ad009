"""The 3-D vehicle as a linear time-invariant system about its static state (run formulation).

``SolverSettings(vehicle_formulation="linearised")`` runs the vehicle of
:class:`~railride.fmbs.simulate.FmbsVehicle` as this system instead of Exudyn's time
integration (:mod:`railride.fmbs.linear_run` steps it). Everything is taken from the built
Exudyn system at the static equilibrium on the rails at t = 0:

* ``M, K, D`` (Exudyn's ``ComputeLinearizedSystem``; no supports: the rolling along the
  track and the wheelset spins keep their zero eigenvalues, as in the multibody run);
* the rail inputs as input columns: every wheel's contact ``RigidBodySpringDamper`` sees
  its rail only through its offset ``(0, y_rail, z_rail + (c_n / k_n) (dz_rail - s sigma_z
  dy_rail), 0, 0, 0)`` (:mod:`railride.fmbs.inputs`), and its force is linear in the offset,
  so the generalised force per unit offset (central difference of Exudyn's right-hand
  side, exact up to round-off) carries all four irregularity channels (vertical,
  alignment, cross level, gauge) exactly: 16 inputs, the lateral and vertical offset of
  the eight wheels;
* device inputs: a device force ``F`` acts through its two damper connectors,
  ``split F J_e^T`` each, with ``J_e`` the connector's extension rate per unit velocity
  (:mod:`railride.fmbs.linear_plant`);
* outputs: every Exudyn sensor of the vehicle linearised, ``y = y0 + J_q q + J_v q' + J_a
  q'' + J_o o`` (central differences about the static state, so the quadratic velocity
  terms of the accelerations drop out), so that the run's signals come out of
  :func:`railride.fmbs.sensors.collect_signals` with the same names and conventions as the
  multibody run.

Kept nonlinear (forces evaluated each step, :mod:`railride.fmbs.linear_loop`): the flange
stops (dead band) and (``SolverSettings.linear_rod_terms``, on by default) the stiff rods'
force beyond its linear part, exactly: a traction rod or link of length ``L`` whose ends
move across it by a stroke ``s`` lengthens by ``s^2 / 2L``, at its stiffness a force of a
few hundred newtons to 2 kN. With active control the controller removes most of the
linear response and this term is much of what is left: dropped, it takes the controlled
runs' Wk RMS up to 4 % from the multibody run's on the tests' short runs (up to 0.6 % on
the 10 s runs of ``benchmarks/fmbs.py``). Left out
(the price of the formulation): the rest of the change of the geometry with the motion
(rotations of a few mrad; the second-order roll term of the contact; the devices' and
dampers' change of direction), the velocity-product terms of the sensors' accelerations
and of the flexible body (as in the constant-mass formulation) and loss of contact (the
linear contact never lifts: the run warns when a normal force goes negative).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import exudyn as exu
import numpy as np
from scipy.linalg import expm

from .assembly import to_axle_frame
from .linear_loop import Corrections
from .eigen import _linearise
from .sensors import device_dampers
from .simulate import FmbsVehicle

SPLIT = 0.5
"""Share of a device's force (or valve coefficient) on each of its two damper connectors."""
OFFSET_COMPONENTS = (1, 2)
"""Track-frame components of a contact connector's offset that the rails move (y, z)."""


@dataclass(frozen=True)
class SensorMap:
    """Every sensor's reading as a linear function of the state.

    Attributes
    ----------
    numbers : Exudyn sensor numbers
    sizes : components of each sensor's value
    y0 : readings at the static state, stacked ``(ny,)``
    jq, jv, ja : per unit independent coordinate, velocity, acceleration, ``(ny, n)``
    jo : per unit rail offset (the 16 inputs), ``(ny, 16)``
    """

    numbers: tuple[int, ...]
    sizes: tuple[int, ...]
    y0: np.ndarray
    jq: np.ndarray
    jv: np.ndarray
    ja: np.ndarray
    jo: np.ndarray

    def rows(self, sensor: int) -> slice:
        """Rows of ``sensor`` in the stacked readings."""
        k = self.numbers.index(int(sensor))
        start = int(sum(self.sizes[:k]))
        return slice(start, start + self.sizes[k])


@dataclass(frozen=True)
class LinearisedVehicle:
    """The vehicle about its static state (module docstring).

    Attributes
    ----------
    M, K, D : independent coordinates [kg, N/m, N s/m and rotational]
    basis : ``(n_ode2, n)``; ODE2 coordinates are ``q_s + basis @ q``
    q_static : ODE2 coordinates at the static state
    b_offset : generalised force per unit rail offset, ``(n, 16)`` (wheel k: columns
        ``2k`` lateral, ``2k + 1`` vertical, track frame) [N/m]
    ext : extension rate of every damper element per unit velocity, name -> ``(n,)``
    sensors : the linear sensor map
    static_loads : static wheel loads [N]
    rods : the stiff rods (:class:`Rods`)
    """

    M: np.ndarray
    K: np.ndarray
    D: np.ndarray
    basis: np.ndarray
    q_static: np.ndarray
    b_offset: np.ndarray
    ext: dict[str, np.ndarray]
    sensors: SensorMap
    static_loads: dict[str, float]
    rods: "Rods"

    @property
    def n(self) -> int:
        return int(self.M.shape[0])

    def element_columns(self, scheme: str) -> tuple[tuple[str, ...], np.ndarray]:
        """Damper elements of a stage's devices (device order, left then right) and their
        generalised force per unit compression-positive element force, ``(n, 2 nd)``."""
        names = tuple(e for pair in device_dampers(scheme).values() for e in pair)
        return names, np.column_stack([self.ext[e] for e in names])


def _rhs(solver, mbs, n: int) -> np.ndarray:
    solver.ComputeODE2RHS(mbs)
    return np.array(solver.GetSystemResidual())[:n]


def offset_columns(fm: FmbsVehicle, basis: np.ndarray) -> np.ndarray:
    """Generalised force per unit rail offset of each wheel, ``(n, 16)`` (module docstring)."""
    mbs = fm.mbs
    sim = exu.SimulationSettings()
    sim.solution.file.write = False
    sim.staticSolver.verboseMode = 0
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, sim)
    n = solver.GetODE2size()
    eps = 1.0e-4
    cols = []
    try:
        for tag in fm.model.wheel_names:
            obj = fm.model.contact[tag][0]
            off0 = np.asarray(mbs.GetObjectParameter(obj, "offset"), dtype=float)
            for comp in OFFSET_COMPONENTS:
                unit = np.zeros(6)
                unit[comp] = eps
                d = to_axle_frame(unit)
                mbs.SetObjectParameter(obj, "offset", (off0 + d).tolist())
                fp = _rhs(solver, mbs, n)
                mbs.SetObjectParameter(obj, "offset", (off0 - d).tolist())
                fmn = _rhs(solver, mbs, n)
                mbs.SetObjectParameter(obj, "offset", off0.tolist())
                cols.append((fp - fmn) / (2 * eps))
    finally:
        solver.FinalizeSolver(mbs, sim)
    return basis.T @ np.column_stack(cols)


def sensor_map(fm: FmbsVehicle, basis: np.ndarray) -> SensorMap:
    """Linearise every sensor about the current (static) state by central differences."""
    mbs, sd = fm.mbs, fm.mbs.systemData
    cur = exu.ConfigurationType.Current
    numbers = tuple(range(sd.NumberOfSensors()))

    def read() -> np.ndarray:
        return np.concatenate([np.atleast_1d(np.asarray(mbs.GetSensorValues(s, configuration=cur),
                                                        dtype=float)) for s in numbers])

    q0 = np.array(sd.GetODE2Coordinates(configuration=cur))
    v0 = np.array(sd.GetODE2Coordinates_t(configuration=cur))
    a0 = np.array(sd.GetODE2Coordinates_tt(configuration=cur))
    z = np.zeros_like(q0)
    sd.SetODE2Coordinates_t(z, configuration=cur)
    sd.SetODE2Coordinates_tt(z, configuration=cur)
    sizes = tuple(np.atleast_1d(mbs.GetSensorValues(s, configuration=cur)).size for s in numbers)
    y0 = read()
    n = basis.shape[1]
    jac = {}
    try:
        for level, setter, base, eps in (
                ("q", sd.SetODE2Coordinates, q0, 1.0e-6),
                ("v", sd.SetODE2Coordinates_t, z, 1.0e-3),
                ("a", sd.SetODE2Coordinates_tt, z, 1.0)):
            j = np.empty((y0.size, n))
            for i in range(n):
                setter(base + eps * basis[:, i], configuration=cur)
                yp = read()
                setter(base - eps * basis[:, i], configuration=cur)
                j[:, i] = (yp - read()) / (2 * eps)
            setter(base, configuration=cur)
            jac[level] = j
        jo = np.empty((y0.size, 2 * len(fm.model.wheel_names)))
        eps = 1.0e-4
        for k, tag in enumerate(fm.model.wheel_names):
            obj = fm.model.contact[tag][0]
            off0 = np.asarray(mbs.GetObjectParameter(obj, "offset"), dtype=float)
            for c, comp in enumerate(OFFSET_COMPONENTS):
                unit = np.zeros(6)
                unit[comp] = eps
                d = to_axle_frame(unit)
                mbs.SetObjectParameter(obj, "offset", (off0 + d).tolist())
                yp = read()
                mbs.SetObjectParameter(obj, "offset", (off0 - d).tolist())
                jo[:, 2 * k + c] = (yp - read()) / (2 * eps)
                mbs.SetObjectParameter(obj, "offset", off0.tolist())
    finally:
        sd.SetODE2Coordinates(q0, configuration=cur)
        sd.SetODE2Coordinates_t(v0, configuration=cur)
        sd.SetODE2Coordinates_tt(a0, configuration=cur)
    return SensorMap(numbers, sizes, y0, jac["q"], jac["v"], jac["a"], jo)


@dataclass(frozen=True)
class Rods:
    """The stiff rods (traction rods and links) whose second-order length change the run
    keeps (:mod:`railride.fmbs.linear_loop`).

    Attributes
    ----------
    names : element names
    jd : relative displacement of the ends (end 1 minus end 0) per unit independent
        coordinate, ``(3 n_r, n)`` [m]
    axis : unit axis at the static state, ``(n_r, 3)``
    length : length at the static state [m]
    stiffness : axial stiffness [N/m]
    tension : axial force at the static state, ``k (L - L_0)`` (tension positive) [N]
    """

    names: tuple[str, ...]
    jd: np.ndarray
    axis: np.ndarray
    length: np.ndarray
    stiffness: np.ndarray
    tension: np.ndarray


def rods(fm: FmbsVehicle, basis: np.ndarray, prefixes: tuple[str, ...]) -> Rods:
    """Rod elements (names starting with ``prefixes``) linearised about the current state:
    ``Displacement`` of the connector (``p1 - p0``) by central differences."""
    mbs, sd = fm.mbs, fm.mbs.systemData
    cur = exu.ConfigurationType.Current
    disp = exu.OutputVariableType.Displacement
    names = tuple(nm for nm in fm.model.elements if nm.startswith(prefixes))
    objs = [fm.model.elements[nm] for nm in names]

    def read() -> np.ndarray:
        return np.concatenate([np.asarray(mbs.GetObjectOutput(o, disp, configuration=cur))
                               for o in objs])

    q0 = np.array(sd.GetODE2Coordinates(configuration=cur))
    d0 = read().reshape(-1, 3)
    eps = 1.0e-6
    jd = np.empty((3 * len(objs), basis.shape[1]))
    try:
        for i in range(basis.shape[1]):
            sd.SetODE2Coordinates(q0 + eps * basis[:, i], configuration=cur)
            yp = read()
            sd.SetODE2Coordinates(q0 - eps * basis[:, i], configuration=cur)
            jd[:, i] = (yp - read()) / (2 * eps)
    finally:
        sd.SetODE2Coordinates(q0, configuration=cur)
    length = np.linalg.norm(d0, axis=1)
    k = np.array([float(mbs.GetObjectParameter(o, "stiffness")) for o in objs])
    rest = np.array([float(mbs.GetObjectParameter(o, "referenceLength")) for o in objs])
    return Rods(names, jd, d0 / length[:, None], length, k, k * (length - rest))


def linearised_vehicle(fm: FmbsVehicle) -> LinearisedVehicle:
    """Linearise ``fm`` about its current state (call after ``static_equilibrium``)."""
    m, k, d, nullspace = _linearise(fm)
    n_ode2 = fm.mbs.systemData.ODE2Size()
    basis = np.eye(n_ode2) if nullspace is None else np.asarray(nullspace).T
    q_s = np.array(fm.mbs.systemData.GetODE2Coordinates())
    smap = sensor_map(fm, basis)
    ext = {}
    for name, s in fm.sensors.damper.items():
        rows = smap.rows(s)
        ext[name] = fm.model.element_axis[name] @ smap.jv[rows]
    from .linear_suspension import ROD_ELEMENTS

    return LinearisedVehicle(m, k, d, basis, q_s, offset_columns(fm, basis), ext, smap,
                             fm.wheel_loads(), rods(fm, basis, ROD_ELEMENTS))


def frozen_arrays(obj):
    """``obj`` with every array in it (dataclass fields, dict values, nested) read-only, so
    that a result kept in a cache and shared by several runs cannot be changed by one."""
    if isinstance(obj, np.ndarray):
        obj.setflags(write=False)
    elif isinstance(obj, dict):
        for v in obj.values():
            frozen_arrays(v)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            frozen_arrays(getattr(obj, f.name))
    return obj


def discretise_foh_zoh(A: np.ndarray, B_foh: np.ndarray, B_zoh: np.ndarray, h: float
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Exact discretisation of ``x' = A x + B_foh u(t) + B_zoh w(t)`` over a step ``h`` with
    ``u`` linear between its samples (first-order hold) and ``w`` held (ZOH).

    Returns ``(Ad, B0, B1, Bw)``: ``x[k+1] = Ad x[k] + B0 u[k] + B1 u[k+1] + Bw w[k]``
    (one matrix exponential of the augmented system; Van Loan's construction).
    """
    nx, nu, nw = A.shape[0], B_foh.shape[1], B_zoh.shape[1]
    big = np.zeros((nx + 2 * nu + nw,) * 2)
    big[:nx, :nx] = A * h
    big[:nx, nx:nx + nu] = B_foh * h
    big[:nx, nx + nu:nx + nu + nw] = B_zoh * h
    big[nx:nx + nu, nx + nu + nw:] = np.eye(nu)
    e = expm(big)
    ad = e[:nx, :nx]
    g0 = e[:nx, nx:nx + nu]                       # int_0^h e^{A(h-s)} B ds
    g1 = e[:nx, nx + nu + nw:]                    # int_0^h e^{A(h-s)} B s/h ds
    bw = e[:nx, nx + nu:nx + nu + nw]
    return ad, g0 - g1, g1, bw


def corrections(fm: FmbsVehicle, lin: LinearisedVehicle, rails, nx: int, A: np.ndarray,
                h: float) -> Corrections:
    """The flange stops and the rods' second-order terms (:class:`~railride.fmbs.
    linear_loop.Corrections`) for the plant's states ``x``: readings, ZOH columns, stops
    relative to the static state."""
    from .flange import LATERAL, ROLL

    flanges = fm.flanges
    mbs, n = fm.mbs, lin.n
    rows = np.zeros((4, lin.basis.shape[0]))
    for i, node in enumerate(fm.model.wheelset_nodes):
        i0 = mbs.GetNodeODE2Index(node)
        rows[i, i0 + LATERAL] = 1.0
        rows[i, i0 + ROLL] = flanges.wheel_radius
    g_q = rows @ lin.basis                                   # (4, n)
    r = lin.rods
    if not fm.settings.linear_rod_terms:        # the flange stops only
        r = dataclasses.replace(r, names=(), jd=np.zeros((0, n)), axis=np.zeros((0, 3)),
                                length=np.zeros(0), stiffness=np.zeros(0), tension=np.zeros(0))
    y_q = np.vstack([g_q, r.jd])
    Y = np.zeros((y_q.shape[0], nx))
    Y[:, :n] = y_q
    # generalised force per unit force: the flange acts against g, a rod force on its ends
    gen = np.hstack([g_q.T, r.jd.T])
    B = np.zeros((nx, gen.shape[1]))
    B[n:2 * n] = np.linalg.solve(lin.M, gen)
    _, _, b_end, b = discretise_foh_zoh(A, B, B, h)     # end-value FOH and ZOH columns
    if flanges.enabled:
        up, low = flanges.stop_positions(rails.y)
        g0 = rows @ lin.q_static                              # static contact-point offsets
        up, low, k_f = up - g0, low - g0, float(flanges.stiffness)
    else:
        up = np.full((rails.y.shape[0], 4), np.inf)
        low, k_f = -up, 0.0
    return Corrections(Y, b, up, low, k_f, r.axis, r.stiffness, r.length, r.tension,
                       B[n:2 * n], b_end if r.names else None)
