"""The batched time loop of the semi-active (nonlinear) closed-loop cases and the valve plant.

See :mod:`railride.control.closed_loop` (module docstring) for the two semi-active device
models: the clipped force lags (``"force"``, the plant's own lag state), or the valve's
coefficient lags (``"coefficient"``): then the plant is :class:`ValvePlant`, the 9-DOF
model without its lag states with the applied force ``F = c vrel`` as input.
:func:`_batch_loop` runs every semi-active case of a batch in one time loop.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

from ..errors import InputError
from ..ninedof.model import TRACK_INPUTS
from ..ninedof.simulate import foh_matrices
from .actuators import semi_active_coefficient
from .plant import ControlPlant, DiscretePlant

if TYPE_CHECKING:
    from .closed_loop import ClosedLoopCase


@dataclass(frozen=True)
class ValvePlant(DiscretePlant):
    """Sampled 9-DOF plant whose device forces are inputs (semi-active valve mode).

    ``x[k+1] = Ad x[k] + Bw0 w[k] + Bw1 w[k+1] + (Bu - Bu1) F[k] + Bu1 F[k+1]``,
    ``y[k] = C x[k] + Dw w[k] + Du F[k]``: the 18 states of the 9-DOF model (no lag
    states), track inputs and applied forces ``F`` [N] first-order hold (piecewise linear
    between samples; ``Bu`` alone is the force held over the interval). ``force_<d>``
    outputs are ``F`` itself (``Du`` identity rows); the accelerations have a direct
    feed-through of ``F``, the velocities ``vrel_<d>`` none. See the module docstring for
    why the valve mode bypasses the plant's lag.

    Attributes
    ----------
    Du : numpy.ndarray
        Feed-through of the applied forces, shape (n_outputs, n_devices).
    Bu1 : numpy.ndarray
        Share of ``Bu`` that the interval's end force drives (first-order hold), shape
        (n_states, n_devices).
    """

    Du: np.ndarray
    Bu1: np.ndarray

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
                      s.C[:, :n], s.D[:, :nw], s.output_names, s.C[:, n:].copy(),
                      B1[:, nw:].copy())


def valve_step_matrix(P: ValvePlant, vrel_names: Sequence[str], d: float) -> np.ndarray:
    """State transition of the valve loop with every device frozen at the coefficient ``d``.

    The loop's force is ``F = c v_rel`` at every sample and linear between samples
    (first-order hold, :class:`ValvePlant`); the force at an interval's end is solved
    with the velocity it ends with (implicit, as the 3-D solver evaluates ``c v_rel``
    inside each step): with ``F[k] = d Cv x[k]``, ``v_rel[k+1] = Cv (Ad x + B0 F[k]) +
    Q F[k+1]``, ``B0 = Bu - Bu1`` and ``Q = Cv Bu1``,
    ``x[k+1] = (I + Bu1 (I - d Q)^-1 d Cv) (Ad + B0 d Cv) x`` (track at rest).

    Parameters
    ----------
    P
        The valve plant (:func:`valve_plant`) at the loop's interval.
    vrel_names
        The devices' relative-velocity outputs, in device order.
    d
        Valve coefficient [N s/m].
    """
    Cv, _ = P.rows(list(vrel_names))
    nd, n = Cv.shape[0], P.Ad.shape[0]
    start = P.Ad + d * ((P.Bu - P.Bu1) @ Cv)
    end = np.eye(n) + P.Bu1 @ np.linalg.solve(np.eye(nd) - d * (Cv @ P.Bu1), d * Cv)
    return end @ start


def check_valve_hold(P: ValvePlant, vrel_names: Sequence[str], d_max: float,
                     what: str) -> float:
    """Spectral radius of the valve loop with every device frozen at ``d_max``
    (:func:`valve_step_matrix`); an :class:`InputError` if it is 1 or more.

    With the interval's end force solved implicitly a damper of any coefficient decays (an
    explicit hold, ``F = c v_rel[k]`` over the interval, grows once ``c dt / m`` passes
    about 2 for one mass ``m``; 100 times the built-in car's ``d_max`` did so at 1 ms),
    so the check guards the loop's numerics rather than limits the device.

    Parameters
    ----------
    P
        The valve plant (:func:`valve_plant`) at the loop's interval.
    vrel_names
        The devices' relative-velocity outputs, in device order.
    d_max
        Largest valve coefficient [N s/m].
    what
        Name of the case for the message.
    """
    rho = float(np.abs(np.linalg.eigvals(valve_step_matrix(P, vrel_names, d_max))).max())
    if not rho < 1.0:
        raise InputError(f"{what}: the 9-DOF valve loop with every valve at d_max = "
                         f"{d_max:g} N s/m does not decay at {P.dt_s * 1e3:g} ms "
                         f"(spectral radius {rho:.4f}); lower d_max or raise the rate")
    return rho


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
                w: np.ndarray, outputs: Sequence[Sequence[str]] | None = None,
                compiled: bool = True) -> list[_Trace]:
    """All cases in one batched time loop (``compiled``: the steps in
    :func:`railride.control.semi_active_kernel.batch_steps`, else in numpy, the
    reference).

    ``plants`` are the cases' sampled plants (:meth:`ControlPlant.discretise`); a valve-mode
    case runs on :func:`valve_plant` of its plant instead (module docstring). Per case the
    loop vector is ``s[k] = [x_plant; x_controller; F; F_k; u[k]; w[k]; w[k+1]]`` (padded
    to common sizes over the batch): ``F`` the plant's device input over the interval (the
    command ``u`` held, for a force lag; for a valve zero, its end force ``F_k+1`` is added
    once solved), ``F_k`` a valve's force at the sample, ``c_k v_k``, which starts the
    interval's force and which the controller's accelerations read, and ``u`` the Eq. 9
    command the controller's observer is fed. One batched product per step gives the next
    state and, for the next sample, the controller reference without the force
    feed-through ``r0`` and the relative velocities ``v``::

        [z[k+1]; r0[k+1]; v[k+1]] = Mbig s[k]
        force lag:  u = clip(r0, min(d_min v, d_max v), max(...)),  F = u
        valve:      r = r0 + R F_k,  c_dem = coefficient(r, v),  u = c_dem v,
                    c <- a c + (1 - a) c_dem,
                    F_k+1 = c v[k+1] = c (v0 + Q F_k+1),  (I - diag(c) Q) F_k+1 = c v0

    (Eq. 9 in clip form, see :func:`railride.control.actuators.semi_active_force`, and as a
    coefficient, :func:`railride.control.actuators.semi_active_coefficient`; ``R`` the
    accelerations' feed-through of ``F`` seen by the controller). A valve's force is its
    coefficient times the relative velocity at every sample, ``F_k = c_k v_k``, and linear
    in between (first-order hold, :class:`ValvePlant`); the end force ``F_k+1`` depends on
    the velocity the interval ends with (``v0`` that velocity without it, ``Q = Cv Bu1``
    its share), so it is solved implicitly: a damper of any coefficient then decays (the
    3-D solver, too, evaluates ``c v_rel`` inside each implicit step), every sample holds
    ``F_k v_k = c_k v_k^2 >= 0``, and the loop converges at second order in the interval
    to the damper's continuous force (the tests).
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
    checked: set[tuple] = set()

    def plant_of(b: int) -> DiscretePlant:
        if not valve[b]:
            return plants[b]
        c = cases[b].plant
        key = (c.scheme, c.lag.time_constant_s, c.params, getattr(c, "cache_key", None),
               plants[b].dt_s)
        d_max = cases[b].controller.semi_active.d_max
        if key not in vcache:
            vcache[key] = valve_plant(c, plants[b].dt_s)
        if (key, d_max) not in checked:
            check_valve_hold(vcache[key], c.vrel_names, d_max, c.scheme)
            checked.add((key, d_max))
        return vcache[key]

    plants = [plant_of(b) for b in range(B)]
    n = max(p.Ad.shape[0] + c.controller.order for c, p in zip(cases, plants))
    fs_, fk_, us_ = (slice(n + j * nu, n + (j + 1) * nu) for j in range(3))
    w0_, w1_ = slice(n + 3 * nu, n + 3 * nu + nw), slice(n + 3 * nu + nw, n + 3 * nu + 2 * nw)
    ns = n + 3 * nu + 2 * nw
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
        fb, fkb, ub = (slice(n + j * nu, n + j * nu + nd) for j in range(3))
        M[b, xs, xs], M[b, xs, fb] = P.Ad, P.Bu     # valve: replaced below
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
            M[b, cs_, fkb] = K.By @ Fa              # the sensors' share of F_k
            M[b, xs, fb], M[b, xs, fkb] = P.Bu1, P.Bu - P.Bu1   # the force's FOH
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
    vs_ = slice(n + nu, n + 2 * nu)             # rows of v[k+1]
    MF = np.ascontiguousarray(Mbig[:, :, fs_])  # every row's share of the end force
    Q = np.ascontiguousarray(MF[:, vs_])        # v[k+1] = v0 + Q F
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
    g = Gw @ w[:, 0]                            # sample 0: state at rest
    f[:] = np.where(is_valve, c * g[:, nu:], 0.0)   # F_0 = c v[0]
    eye = np.eye(nu)
    c_dem = np.empty((B, nu))
    f3 = f[:, :, None]
    rf = np.zeros((B, nu, 1))
    if any_valve:
        cfout = np.zeros((N, B, 2, nu))
    gy = slice(n, n + 2 * nu)
    if compiled:
        from .semi_active_kernel import batch_steps

        batch_steps(np.ascontiguousarray(Mbig), np.ascontiguousarray(R), Q,
                    np.ascontiguousarray(g), f, d_lo, d_hi, np.ascontiguousarray(a_lag[:, 0]),
                    linear, np.array(valve, dtype=bool), any_valve, wT, n, nu, ny, c, out, yout,
                    cfout if any_valve else np.zeros((0, B, 2, nu)))
    for k in range(N if not compiled else 0):
        r, v = g[:, :nu], g[:, nu:]
        if any_valve:
            np.matmul(R, f3, out=rf)
            r += rf[:, :, 0]                    # the accelerations' share of F_k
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
            s[:, fs_, 0] = 0.0 if all_valve else np.where(is_valve, 0.0, u)
            s[:, fk_, 0] = f
            c -= c_dem                          # exact ZOH of the valve lag:
            c *= a_lag                          # c[k+1] = a c[k] + (1 - a) c_dem[k]
            c += c_dem
            np.maximum(c, d_lo, out=c)          # rounding only
            np.minimum(c, d_hi, out=c)
        else:
            s[:, fs_, 0] = u
        s[:, us_, 0] = u
        s[:, n + 3 * nu:, 0] = wT[k]
        np.matmul(Mbig, s, out=o)
        if any_valve:                           # F_k+1 = c v[k+1], solved implicitly
            cv = c if all_valve else np.where(is_valve, c, 0.0)
            rhs = (cv * o[:, vs_, 0])[:, :, None]
            f[:] = np.linalg.solve(eye - cv[:, :, None] * Q, rhs)[:, :, 0]
            o += MF @ f3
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
