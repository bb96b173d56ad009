"""Closed-loop time simulation of the 9-DOF model with a discrete controller in the loop.

The plant (9-DOF + device lags) is discretised exactly at the controller interval
(:meth:`railride.control.plant.ControlPlant.discretise`: track inputs first-order hold,
commands zero-order hold), so the only approximation is the controller's own sampling,
which is what a digital controller does.

* Full-active cases are linear: the sampled closed loop is simulated in its modal
  coordinates (one first-order recursion per eigenvalue, ``scipy.signal.lfilter``), as
  :func:`railride.ninedof.simulate_linear` does for the open loop.
* Semi-active cases are nonlinear (seed Eq. 9 at each sample). All of them run together in
  one time loop over a batch axis (padded to a common size), so the Python overhead per step
  is paid once for the whole batch; the track's contribution is precomputed per plant in
  chunks. The loop records the commands; the outputs then follow from one linear run of the
  plant under track and commands.

Semi-active devices (:attr:`railride.control.actuators.SemiActiveLaw.lag`):

* ``"force"`` (seed Eq. 9 literally): the clipped force is the command of the plant's own
  lag state (``force_<d>`` of :class:`~railride.control.plant.ControlPlant`), exact for the
  held command.
* ``"coefficient"`` (valve, default): the lag acts on the damping coefficient, and the
  applied force ``F = c vrel`` depends on the plant's *current* velocity, so it is no
  longer the output of a linear lag driven by the command: the plant's lag state is in the
  way. The simulation therefore uses the 9-DOF plant *without* the lag states
  (:class:`ValvePlant`, built from the same continuous model) with the device force as
  its input, held over each interval (ZOH, like a command), and runs the valve itself in
  the loop: at sample k, ``F[k] = c[k] vrel[k]`` with ``vrel[k]`` the plant output at
  sample k (no feed-through from a force to a velocity, so no algebraic loop),
  ``c[k+1] = a c[k] + (1 - a) c_dem[k]`` (exact ZOH of the valve lag, ``a = exp(-dt /
  T_r)``, ``c`` in ``[d_min, d_max]``). Hence ``F[k] vrel[k] = c[k] vrel[k]^2 >= 0`` at
  every sample. The force reaches the accelerations directly (feed-through ``Du``), so the
  accelerations the controller reads at sample k include ``F[k]``. The controller and its
  *design* model are unchanged (an LQG observer still assumes a lag on the Eq. 9 target
  force it is fed); only the simulated device differs.

Both paths give the same result for a linear case (checked by the tests).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import Any, Iterator, Sequence

import numpy as np
from scipy.signal import lfilter

from ..errors import InputError
from ..ninedof.model import TRACK_INPUTS
from ..ninedof.run import UNITS as NINEDOF_UNITS
from ..ninedof.simulate import foh_matrices
from ..results import SimulationResult, package_versions
from ._threads import blas_threads
from .actuators import semi_active_coefficient
from .controller import ControllerMatrices, DesignError, closed_loop
from .plant import ControlPlant, DiscretePlant


@dataclass(frozen=True)
class ClosedLoopCase:
    """One closed-loop run: a plant, its discrete controller and labels for the record."""

    plant: ControlPlant
    controller: ControllerMatrices
    labels: dict[str, Any] = field(default_factory=dict, compare=False)


@dataclass(frozen=True)
class ValvePlant(DiscretePlant):
    """Sampled 9-DOF plant whose device forces are inputs (semi-active valve mode).

    ``x[k+1] = Ad x[k] + Bw0 w[k] + Bw1 w[k+1] + Bu F[k]``,
    ``y[k] = C x[k] + Dw w[k] + Du F[k]``: the 18 states of the 9-DOF model (no lag
    states), track inputs first-order hold, applied forces ``F`` [N] held over each
    interval. ``force_<d>`` outputs are ``F`` itself (``Du`` identity rows); the
    accelerations have a direct feed-through of ``F``, the velocities ``vrel_<d>`` none.
    See the module docstring for why the valve mode bypasses the plant's lag.

    Attributes
    ----------
    Du : numpy.ndarray
        Feed-through of the applied forces, shape (n_outputs, n_devices).
    """

    Du: np.ndarray

    def rows_u(self, names: tuple[str, ...] | list[str]) -> np.ndarray:
        """``Du`` rows of the named outputs."""
        return self.Du[[self.output_names.index(n) for n in names]]


def valve_plant(plant: ControlPlant, dt_s: float) -> ValvePlant:
    """The exact sampled plant of ``plant`` without its lag states, forces as inputs.

    Parameters
    ----------
    plant
        Scheme plant; its continuous model ``[9-DOF states, force_<d>]`` is split at the
        lag states (the lag's input column is the 9-DOF force input).
    dt_s
        Sample interval [s].
    """
    s = plant.system
    nd, nw = plant.n_devices, len(TRACK_INPUTS)
    n = s.A.shape[0] - nd
    B = np.hstack([s.B[:n, :nw], s.A[:n, n:]])          # [track, applied forces]
    Ad, B0, B1 = foh_matrices(s.A[:n, :n], B, dt_s)
    return ValvePlant(float(dt_s), Ad, B0[:, :nw], B1[:, :nw], B0[:, nw:] + B1[:, nw:],
                      s.C[:, :n], s.D[:, :nw], s.output_names, s.C[:, n:].copy())


def discrete_response(Phi: np.ndarray, G0: np.ndarray, G1: np.ndarray, H: np.ndarray,
                      J: np.ndarray, w: np.ndarray, w2: np.ndarray | None = None) -> np.ndarray:
    """Zero-state response of ``z[k+1] = Phi z[k] + G0 w[k] + G1 w[k+1]``, ``y = H z + J w``.

    Modal recursion (exact to rounding), checked against the recursion at a few samples;
    a plain recursion if that check fails. ``w`` has shape (n_inputs, n); returns
    (n_outputs, n). ``w2`` may pass ``vstack([w[:, :-1], w[:, 1:]])`` when it is reused.
    """
    n, N = Phi.shape[0], w.shape[1]
    y = J @ w
    if n == 0:
        return y
    lam, V = np.linalg.eig(Phi)
    sel = lam.imag >= 0.0                      # one of each conjugate pair
    if np.linalg.cond(V) < 1e13:
        Vi = np.linalg.inv(V)[sel]
        A = Vi @ np.hstack([G0, G1])
        if w2 is None:
            w2 = np.vstack([w[:, :-1], w[:, 1:]])
        m = A.shape[0]
        RI = np.vstack([A.real, A.imag]) @ w2          # one real product
        r = RI[:m] + 1j * RI[m:]
        Z = np.zeros((int(sel.sum()), N), dtype=complex)
        for i, mu in enumerate(lam[sel]):
            Z[i, 1:] = lfilter([1.0], [1.0, -mu], r[i])
        Vs = V[:, sel] * np.where(lam[sel].imag > 0, 2.0, 1.0)
        if _recursion_ok(Phi, G0, G1, w, Vs, Z):
            return y + ((H @ Vs) @ Z).real
    # nearly defective loop (repeated poles): plain recursion, exact but slower
    z = np.zeros(n)
    f = G0 @ w[:, :-1] + G1 @ w[:, 1:]
    for k in range(N - 1):
        y[:, k] += H @ z
        z = Phi @ z + f[:, k]
    y[:, -1] += H @ z
    return y


def _recursion_ok(Phi: np.ndarray, G0: np.ndarray, G1: np.ndarray, w: np.ndarray,
                  Vs: np.ndarray, Z: np.ndarray, rtol: float = 1e-5) -> bool:
    """Check the modal solution against the recursion at a few samples.

    Repeated poles (the device lag appears in the plant and in an observer) make the
    eigenvectors ill-conditioned (cond ~1e9 here); the modal result was still accurate to
    4e-9, but this check, not the condition number, decides."""
    N = Z.shape[1]
    ks = np.unique(np.linspace(1, N - 2, 25).astype(int))
    x0 = (Vs @ Z[:, ks]).real
    x1 = (Vs @ Z[:, ks + 1]).real
    terms = [x1, Phi @ x0, G0 @ w[:, ks], G1 @ w[:, ks + 1]]
    res = terms[0] - terms[1] - terms[2] - terms[3]
    scale = sum(np.abs(t).max(axis=1) for t in terms)[:, None]
    return bool(np.all(np.abs(res) <= rtol * scale + 1e-300))


@dataclass
class _Trace:
    """Signals of one case of the batched loop: commands ``u`` [N] (n_devices, n),
    requested outputs ``y`` (n_outputs, n) or ``None``, valve coefficients ``c``
    [N s/m] (n_devices, n) or ``None`` (not a valve)."""

    u: np.ndarray
    y: np.ndarray | None
    c: np.ndarray | None


def _batch_commands(cases: Sequence[ClosedLoopCase], plants: Sequence[DiscretePlant],
                    w: np.ndarray, outputs: Sequence[Sequence[str]] | None = None):
    """Commands (n_devices, n) of every case from one batched time loop; with ``outputs``
    (names per case) also those plant outputs (n_outputs, n), as a pair of lists
    (see :func:`_batch_loop`)."""
    traces = _batch_loop(cases, plants, w, outputs)
    cmds = [t.u for t in traces]
    return cmds if outputs is None else (cmds, [t.y for t in traces])


def _batch_loop(cases: Sequence[ClosedLoopCase], plants: Sequence[DiscretePlant],
                w: np.ndarray, outputs: Sequence[Sequence[str]] | None = None
                ) -> list[_Trace]:
    """All cases in one batched time loop.

    ``plants`` are the cases' sampled plants (:meth:`ControlPlant.discretise`); a valve-mode
    case runs on :func:`valve_plant` of its plant instead (module docstring). Per case the
    loop vector is ``s[k] = [x_plant; x_controller; F[k]; u[k]; w[k]; w[k+1]]`` (padded to
    common sizes over the batch), ``F`` the plant's device input (the command ``u`` for a
    force lag, the applied force ``c vrel`` for a valve) and ``u`` the Eq. 9 command the
    controller's observer is fed. One batched product per step gives the next state and,
    for the next sample, the controller reference without the force feed-through ``r0``
    and the relative velocities ``v``::

        [z[k+1]; r0[k+1]; v[k+1]] = Mbig s[k]
        force lag:  u = clip(r0, min(d_min v, d_max v), max(...)),  F = u
        valve:      F = c v,  r = r0 + R F,  c_dem = coefficient(r, v),  u = c_dem v,
                    c <- a c + (1 - a) c_dem

    (Eq. 9 in clip form, see :func:`railride.control.actuators.semi_active_force`, and as a
    coefficient, :func:`railride.control.actuators.semi_active_coefficient`; ``R`` the
    accelerations' feed-through of ``F`` seen by the controller).
    The track enters through the last columns, so nothing is precomputed per case.
    Requested plant outputs ride along as extra rows (``y[k+1] = C x[k+1] + D w[k+1]``;
    the force feed-through ``Du F`` is added after the loop), which costs less than a
    separate linear run per case afterwards.
    """
    B, N = len(cases), w.shape[1]
    nu = max(c.plant.n_devices for c in cases)
    nw = w.shape[0]
    valve = [c.controller.semi_active is not None and c.controller.semi_active.is_valve
             for c in cases]
    vcache: dict[tuple, ValvePlant] = {}

    def plant_of(b: int) -> DiscretePlant:
        if not valve[b]:
            return plants[b]
        c = cases[b].plant
        key = (c.scheme, c.lag.time_constant_s, c.params, getattr(c, "cache_key", None),
               plants[b].dt_s)
        if key not in vcache:
            vcache[key] = valve_plant(c, plants[b].dt_s)
        return vcache[key]

    plants = [plant_of(b) for b in range(B)]
    n = max(p.Ad.shape[0] + c.controller.order for c, p in zip(cases, plants))
    fs_, us_ = slice(n, n + nu), slice(n + nu, n + 2 * nu)
    w0_, w1_ = slice(n + 2 * nu, n + 2 * nu + nw), slice(n + 2 * nu + nw, n + 2 * nu + 2 * nw)
    ns = n + 2 * nu + 2 * nw
    M = np.zeros((B, n, ns))                   # z[k+1] from s[k]
    G = np.zeros((B, 2 * nu, n))               # [r0; v] from z (same sample)
    Gw = np.zeros((B, 2 * nu, nw))             # ... and from w (same sample)
    R = np.zeros((B, nu, nu))                  # r = r0 + R F
    linear = np.zeros((B, nu), dtype=bool)
    d_lo, d_hi = np.zeros((B, nu)), np.ones((B, nu))
    a_lag = np.zeros((B, 1))
    Du: list[np.ndarray | None] = [None] * B
    for b, (case, P) in enumerate(zip(cases, plants)):
        K, nd, npl = case.controller, case.plant.n_devices, P.Ad.shape[0]
        Ca, Da = P.rows(K.sensor_names)
        Cv, Dv = P.rows(case.plant.vrel_names)
        nk = K.order
        xs, cs_ = slice(0, npl), slice(npl, npl + nk)
        fb, ub = slice(n, n + nd), slice(n + nu, n + nu + nd)
        M[b, xs, xs], M[b, xs, fb] = P.Ad, P.Bu
        M[b, xs, w0_], M[b, xs, w1_] = P.Bw0, P.Bw1
        M[b, cs_, xs], M[b, cs_, cs_] = K.By @ Ca, K.A
        M[b, cs_, ub], M[b, cs_, w0_] = K.Bu, K.By @ Da
        G[b, :nd, xs], G[b, :nd, cs_], Gw[b, :nd] = K.Dy @ Ca, K.C, K.Dy @ Da
        G[b, nu:nu + nd, xs], Gw[b, nu:nu + nd] = Cv, Dv
        law = K.semi_active
        if law is None:
            linear[b, :nd] = True
        else:
            d_lo[b], d_hi[b] = law.d_min, law.d_max
        if valve[b]:
            Fa = P.rows_u(K.sensor_names)
            M[b, cs_, fb] = K.By @ Fa
            R[b, :nd, :nd] = K.Dy @ Fa
            a_lag[b] = case.plant.lag.pole_factor(P.dt_s)
            Du[b] = P.rows_u(list(outputs[b])) if outputs is not None and outputs[b] else None
    GM = G @ M                                  # g[k+1] = G z[k+1] + Gw w[k+1]
    GM[:, :, w1_] += Gw
    ny = max((len(o) for o in outputs), default=0) if outputs is not None else 0
    Y = np.zeros((B, ny, ns))                   # y[k+1] = C x[k+1] + D w[k+1]
    Y0 = np.zeros((B, ny))
    for b, P in enumerate(plants):
        if ny and outputs[b]:
            Co, Do = P.rows(list(outputs[b]))
            npl, m = P.Ad.shape[0], len(outputs[b])
            Y[b, :m] = Co @ M[b, :npl]
            Y[b, :m, w1_] += Do
            Y0[b, :m] = Do @ w[:, 0]
    Mbig = np.concatenate([M, GM, Y], axis=1)   # (B, n + 2 nu + ny, ns)
    any_linear, any_valve, all_valve = bool(linear.any()), any(valve), all(valve)
    is_valve = np.array(valve)[:, None]
    wT = np.ascontiguousarray(np.vstack([w, np.hstack([w[:, 1:], w[:, -1:]])]).T)  # (N, 2nw)
    s = np.zeros((B, ns, 1))
    o = np.zeros((B, n + 2 * nu + ny, 1))
    out = np.zeros((N, B, nu))                  # time-major: contiguous writes
    yout = np.zeros((N, B, ny))
    yout[0] = Y0
    cf = np.zeros((B, 2, nu))                   # valve coefficients c [N s/m], forces F [N]
    c, f = cf[:, 0], cf[:, 1]
    c[:] = d_lo                                 # valves at rest: d_min
    c_dem = np.empty((B, nu))
    f3 = f[:, :, None]
    rf = np.zeros((B, nu, 1))
    if any_valve:
        cfout = np.zeros((N, B, 2, nu))
    g = Gw @ w[:, 0]                            # sample 0: state at rest
    gy = slice(n, n + 2 * nu)
    for k in range(N):
        r, v = g[:, :nu], g[:, nu:]
        if any_valve:
            np.multiply(c, v, out=f)            # F[k] = c[k] vrel[k] (unused if no valve)
            np.matmul(R, f3, out=rf)
            r += rf[:, :, 0]                    # the accelerations' share of F[k]
            semi_active_coefficient(r, v, d_lo, d_hi, out=c_dem)
            u = c_dem * v                       # Eq. 9 target force
        if not all_valve:
            lo, hi = d_lo * v, d_hi * v
            u9 = np.minimum(np.maximum(r, np.minimum(lo, hi)), np.maximum(lo, hi))
            u = np.where(is_valve, u, u9) if any_valve else u9
        if any_linear:
            u = np.where(linear, r, u)
        out[k] = u
        if any_valve:
            cfout[k] = cf
            s[:, fs_, 0] = f if all_valve else np.where(is_valve, f, u)
            c -= c_dem                          # exact ZOH of the valve lag:
            c *= a_lag                          # c[k+1] = a c[k] + (1 - a) c_dem[k]
            c += c_dem
            np.maximum(c, d_lo, out=c)          # rounding only
            np.minimum(c, d_hi, out=c)
        else:
            s[:, fs_, 0] = u
        s[:, us_, 0] = u
        s[:, n + 2 * nu:, 0] = wT[k]
        np.matmul(Mbig, s, out=o)
        s[:, :n] = o[:, :n]
        g = o[:, gy, 0]
        if ny and k + 1 < N:
            yout[k + 1] = o[:, n + 2 * nu:, 0]
    out = out.transpose(1, 2, 0)
    yout = yout.transpose(1, 2, 0)
    if any_valve:
        cout, fout = cfout[:, :, 0].transpose(1, 2, 0), cfout[:, :, 1].transpose(1, 2, 0)
    traces = []
    for b, case in enumerate(cases):
        nd = case.plant.n_devices
        y = None
        if outputs is not None:
            y = yout[b, :len(outputs[b])]
            if valve[b] and Du[b] is not None:
                y = y + Du[b] @ fout[b, :nd]
        traces.append(_Trace(out[b, :nd], y, cout[b, :nd] if valve[b] else None))
    return traces


def _check_inputs(displacement: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    zd, zv = np.asarray(displacement, float), np.asarray(velocity, float)
    if zd.ndim != 2 or zd.shape[0] != 4 or zv.shape != zd.shape or zd.shape[1] < 2:
        raise InputError(f"wheel inputs have shapes {zd.shape} and {zv.shape}; expected two "
                         "arrays of shape (4, n) with n >= 2")
    if not (np.all(np.isfinite(zd)) and np.all(np.isfinite(zv))):
        raise InputError("wheel inputs contain NaN or inf; expected finite values in m and m/s")
    return np.vstack([zd, zv])


def _one_case(i: int, case: ClosedLoopCase, P: DiscretePlant, commands: dict[int, _Trace],
              w: np.ndarray, outputs: Sequence[str] | None, loop_time: float,
              w2: np.ndarray) -> tuple[dict, float]:
    """Signals of one case: those recorded by the batched loop for a nonlinear case, or the
    outputs of the modal closed loop for a linear one."""
    t1 = _time.perf_counter()
    names = list(outputs) if outputs is not None else list(P.output_names)
    C, Dw = P.rows(names)
    K = case.controller
    coef = None
    if i in commands:
        tr = commands[i]
        u, y, coef = tr.u, tr.y, tr.c
        wall = loop_time
    else:
        Phi, G0, G1 = closed_loop(P, K)
        rho = float(np.abs(np.linalg.eigvals(Phi)).max())
        if not rho < 1.0:
            raise DesignError(f"{case.plant.scheme} with T_r = "
                              f"{1e3 * case.plant.lag.time_constant_s:g} ms: the sampled closed "
                              f"loop is unstable (spectral radius {rho:.6f}); not simulated")
        Ca, Da = P.rows(K.sensor_names)
        _, _, Ck, Dk = K.linear_loop()
        H = np.vstack([np.hstack([C, np.zeros((len(names), K.order))]),
                       np.hstack([Dk @ Ca, Ck])])
        J = np.vstack([Dw, Dk @ Da])
        yy = discrete_response(Phi, G0, G1, H, J, w, w2)
        y, u = yy[:len(names)], yy[len(names):]
        wall = _time.perf_counter() - t1
    signals = {name: y[j] for j, name in enumerate(names)}
    signals.update({f"cmd_{d}": u[j] for j, d in enumerate(case.plant.devices)})
    if coef is not None:
        signals.update({f"damping_{d}": coef[j] for j, d in enumerate(case.plant.devices)})
    return signals, wall


def iter_closed_loop(cases: Sequence[ClosedLoopCase], wheel_displacement: np.ndarray,
                     wheel_velocity: np.ndarray, fs_hz: float, lead_in_s: float = 0.0,
                     metadata: dict | None = None,
                     outputs: Sequence[str] | None = None,
                     strict: bool = True) -> Iterator[SimulationResult]:
    """Simulate several closed-loop cases on the same wheelset inputs, one result at a time.

    Parameters
    ----------
    cases
        Plants and controllers; every controller must run at ``1 / fs_hz``.
    wheel_displacement, wheel_velocity
        Track input at wheelsets 1-4, shape (4, n) [m, m/s], sampled at ``fs_hz``.
    fs_hz
        Sample (= controller) rate [Hz].
    lead_in_s
        Initial part excluded from the analysis [s] (``metadata["analysis_start_s"]``).
    metadata
        Extra metadata for every result (track, speed, seed).
    outputs
        Plant outputs to keep (default: all 9-DOF outputs and device forces); the commands
        ``cmd_<d>`` [N] are always added, and for a semi-active valve its damping
        coefficients ``damping_<d>`` [N s/m].
    strict
        With ``False``, names in ``outputs`` that a case's plant does not have (e.g.
        ``force_p1`` for a secondary scheme) are skipped instead of raising.

    Yields
    ------
    SimulationResult
        In the order of ``cases``; ``metadata`` holds the case labels, the controller
        record (``metadata["controller"]["semi_active"]``: the semi-active law's mode and
        limits, :meth:`railride.control.actuators.SemiActiveLaw.describe`, or ``None``),
        the response time, the solver and package versions.
    """
    w = _check_inputs(wheel_displacement, wheel_velocity)
    dt = 1.0 / fs_hz
    for c in cases:
        missing = [o for o in (outputs or ()) if o not in c.plant.system.output_names]
        if strict and missing:
            raise InputError(f"output {missing[0]!r} is not an output of the "
                             f"{c.plant.scheme} plant")
        if abs(c.controller.dt_s - dt) > 1e-12 * dt:
            raise InputError(f"controller interval {c.controller.dt_s:g} s differs from the "
                             f"simulation step 1/fs = {dt:g} s; design it at fs = {fs_hz:g} Hz")
    plants: dict[tuple, DiscretePlant] = {}

    def plant_of(c: ClosedLoopCase) -> DiscretePlant:
        key = (c.plant.scheme, c.plant.lag.time_constant_s, c.plant.params,
               getattr(c.plant, "cache_key", None))   # the reduced 3-D plant has one
        if key not in plants:
            plants[key] = c.plant.discretise(dt)
        return plants[key]

    discrete = [plant_of(c) for c in cases]
    t0 = _time.perf_counter()
    semi_idx = [i for i, c in enumerate(cases) if c.controller.semi_active is not None]
    commands: dict[int, _Trace] = {}

    def names_of(P: DiscretePlant) -> list[str]:
        return list(P.output_names) if outputs is None else [o for o in outputs
                                                              if o in P.output_names]
    if semi_idx:
        with blas_threads(1):
            traces = _batch_loop([cases[i] for i in semi_idx], [discrete[i] for i in semi_idx],
                                 w, [names_of(discrete[i]) for i in semi_idx])
        commands = dict(zip(semi_idx, traces))
    loop_time = (_time.perf_counter() - t0) / max(1, len(semi_idx))
    t = np.arange(w.shape[1]) * dt
    versions = package_versions()
    w2 = np.vstack([w[:, :-1], w[:, 1:]])
    for i, (case, P) in enumerate(zip(cases, discrete)):
        with blas_threads(1):
            signals, wall = _one_case(i, case, P, commands, w, names_of(P), loop_time, w2)
        K = case.controller
        law = K.semi_active
        units = {name: ("N s/m" if name.startswith("damping_") else NINEDOF_UNITS.get(name, "N"))
                 for name in signals}
        meta = {
            "model": "ninedof-closed-loop",
            "scheme": case.plant.scheme,
            "response_time_s": case.plant.lag.time_constant_s,
            "parameters": case.plant.params.to_dict(),
            "controller": dict(K.info, order=K.order, dt_s=K.dt_s,
                               measurements=list(K.measurement_names),
                               semi_active=None if law is None else law.describe()),
            "solver": {"method": ("exact sampled plant (FOH track, ZOH commands); "
                                  if law is None or not law.is_valve else
                                  "exact sampled 9-DOF plant (FOH track, ZOH applied forces "
                                  "c[k] vrel[k]), valve lag exact ZOH; ")
                                 + ("batched nonlinear loop" if i in commands
                                    else "modal recursion of the sampled closed loop"),
                       "fs_hz": fs_hz, "lead_in_s": lead_in_s},
            "analysis_start_s": lead_in_s,
            "wall_time_s": wall,
            "versions": versions,
            **case.labels,
            **(metadata or {}),
        }
        yield SimulationResult(t, signals, units, meta)


def simulate_closed_loop(cases: Sequence[ClosedLoopCase], wheel_displacement: np.ndarray,
                         wheel_velocity: np.ndarray, fs_hz: float, lead_in_s: float = 0.0,
                         metadata: dict | None = None,
                         outputs: Sequence[str] | None = None) -> list[SimulationResult]:
    """All results of :func:`iter_closed_loop` as a list (mind the memory for many cases)."""
    return list(iter_closed_loop(cases, wheel_displacement, wheel_velocity, fs_hz, lead_in_s,
                                 metadata, outputs))
