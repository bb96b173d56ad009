"""A run of the linearised 3-D vehicle: exact discretisation and a tight loop (run formulation).

``SolverSettings(vehicle_formulation="linearised")`` makes
:meth:`railride.fmbs.simulate.FmbsVehicle.run` call :func:`run_linearised`. The system is
that of :mod:`railride.fmbs.linear_system` (all four irregularity channels through the
contact offsets); states ``q, q'`` (independent coordinates) and, for force actuators, the
device lag's forces (the linearisation is made once per distinct vehicle and static state
in a process and shared by its runs, :mod:`railride.fmbs.linear_cache`). Over each step
``h``:

* the rail offsets are linear between their samples (first-order hold: the rail inputs
  are smooth, and the multibody run applies them at the step ends);
* a controller's command is held (ZOH) over its sample interval, as the step callback
  holds it; the device lag (seed Eq. 8) is a state of the system, so the lagged force is
  exact under the held command;
* a semi-active valve's coefficient ``c`` advances by the exact ZOH lag under the held
  demand (:class:`railride.control.actuators.SemiActiveValve`, as the multibody run) and is
  held over the step; the element forces ``split c v_e`` enter with first-order hold
  between the step's start and its end, the end value implicit (a small linear solve, as
  many unknowns as damper elements): the valve force is ``c v_rel`` at every output
  sample, so it never feeds energy in.

Passive and force-actuator runs are the exact solution of the linear system for
piecewise-linear rail inputs (``Ad = exp(A h)``, Van Loan's construction), with the flange
stops and the stiff rods' force beyond its linear part as forces of the state, entering
by first-order hold over the step (only the flange stops: held; :mod:`railride.fmbs.
linear_loop`). A :class:`railride.control.Controller` without a
semi-active law sampled at every step is stepped beside the plant from its matrices (the
same linear update as its ``step``; its ``state`` is left at the end of the run); any other
controller is called through ``step`` as the multibody run calls it. Controller
timing is that of the multibody run (:mod:`railride.fmbs.control_hook`): at sample ``t_k``
the controller gets the measurements of the state at ``t_k`` (accelerations with their
feed-through of the rail offsets, the device forces and the flange and rod forces of that
state) and its command acts from ``t_k``. A diverging loop (non-finite states or
accelerations beyond :data:`DIVERGED_ACCELERATION_MPS2`, checked every 2000 steps) ends
the run with a :class:`~railride.errors.SolverError`, without numpy overflow warnings.

(One module above 400 lines: the setup, the three loops and the result share the dozen
matrices of the sampled system.)
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
import warnings
from typing import Any

import numpy as np

from ..control.actuators import SemiActiveValve, lag_from_mechatronic
from ..errors import InputError, SolverError
from ..results import SimulationResult
from .control_hook import measurement_terms
from .diagnostics import ContactLoss, RunDiagnostics
from .flange import lateral_summary
from .inputs import RailInputs
from .linear_cache import LINEARISED, system_key
from .linear_loop import (Diverged, modal_form, step_dense, step_modal,
                          step_modal_controlled)
from .linear_system import (SPLIT, LinearisedVehicle, corrections, discretise_foh_zoh,
                            frozen_arrays, linearised_vehicle)
from .sensors import add_relative_lateral, collect_signals

CHUNK = 2000
"""Steps whose rail-input terms are formed in one matrix product."""
DENSE_MAX = 300
"""Closed-loop states (plant and controller) up to which a controlled run is stepped as the
dense closed loop (a matrix product of that size costs less than the modal plant's extra
operations with the controller beside it); above it, and always for a passive run, the
modal form."""
FAST_LAG_S = 1.0e-6
"""Time constant standing for an ideal device (``lag=None``: force = command)."""


class _Stored:
    """Stands in for the Exudyn system in :func:`collect_signals`: stored sensor data."""

    def __init__(self, data: dict[int, np.ndarray]) -> None:
        self.data = data

    def GetSensorStoredData(self, sensor: int) -> np.ndarray:   # noqa: N802 (Exudyn's name)
        return self.data[int(sensor)]


#: Accelerations [m/s^2] no run of a rail vehicle reaches (1e5 g): a linearised run beyond
#: them has diverged (the multibody run fails in its Newton iterations long before).
DIVERGED_ACCELERATION_MPS2 = 1.0e6


def rail_offsets(rails: RailInputs, fm) -> np.ndarray:
    """The 16 offset inputs (lateral, vertical of each wheel, track frame) at every step."""
    out = np.empty((rails.z.shape[0], 16))
    for k, tag in enumerate(fm.model.wheel_names):
        side = 1 if tag[1] == "L" else -1
        off = fm.model.contacts[tag].connector_offset(side, rails.z[:, k], rails.y[:, k],
                                                      rails.dz[:, k], rails.dy[:, k])
        out[:, 2 * k], out[:, 2 * k + 1] = off[:, 1], off[:, 2]
    return out


def _measurement_rows(lin: LinearisedVehicle, fm, names) -> tuple[np.ndarray, ...]:
    """``(Cq, Cv, Ca, Co)``: measurements per unit ``q, q', q''`` and rail offset."""
    rows = [np.zeros((len(names), lin.n)) for _ in range(3)] + [np.zeros((len(names), 16))]
    sm = lin.sensors
    for i, name in enumerate(names):
        for sensor, w, _kind in measurement_terms(name, fm.model, fm.sensors):
            r = sm.rows(sensor)
            for j, m in zip(range(4), (sm.jq, sm.jv, sm.ja, sm.jo)):
                rows[j][i] += w @ m[r]
    return tuple(rows)


def _plain_controller(controller) -> bool:
    """A :class:`railride.control.Controller` itself (not a subclass, which may step
    differently): its step is known from its matrices and law."""
    from ..control import Controller

    return type(controller) is Controller


def _fusable(controller, ctrl_every: int, nd: int) -> bool:
    """A :class:`railride.control.Controller` without a semi-active law, sampled at every
    step, whose measurements are all sensors: linear, so it joins the sampled plant."""
    return (_plain_controller(controller) and controller.semi_active is None
            and ctrl_every == 1
            and len(controller.matrices.sensor_names) == len(controller.measurement_names))


def run_linearised(fm, rails: RailInputs, lead_in_s: float, metadata: dict | None = None,
                   perturb=None) -> SimulationResult:
    """Run ``fm`` over ``rails`` as the linear system (module docstring); BLAS on one
    thread (the matrices are a few hundred rows: more threads only contend)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        return _run(fm, rails, lead_in_s, metadata, perturb)


def _run(fm, rails: RailInputs, lead_in_s: float, metadata: dict | None = None,
         perturb=None) -> SimulationResult:
    """The run (:func:`run_linearised`).

    Raises
    ------
    InputError
        Rail inputs at another step, or a controller period not a whole number of steps.
    SolverError
        The state becomes non-finite (an unstable closed loop).
    """
    h = fm.settings.step_s
    if abs(rails.step_s - h) > 1e-12:
        raise InputError(f"rail inputs at step {rails.step_s:g} s; solver step is {h:g} s")
    n_steps = rails.n_steps
    t_build = _time.perf_counter()
    fm.static_equilibrium(rails)
    sd = fm.mbs.systemData
    q_s = np.array(sd.GetODE2Coordinates())
    q_now, v_now = q_s, np.zeros_like(q_s)
    if perturb is not None:   # linearise about the static state, start from the perturbed one
        perturb(fm)
        q_now, v_now = np.array(sd.GetODE2Coordinates()), np.array(sd.GetODE2Coordinates_t())
        sd.SetODE2Coordinates(q_s)
        sd.SetODE2Coordinates_t(np.zeros_like(q_s))
    # one linearisation per distinct vehicle and static state in a process (linear_cache);
    # a perturbed start is linearised afresh (the perturbation is not part of the key)
    lin = (linearised_vehicle(fm) if perturb is not None
           else LINEARISED.get(system_key(fm), lambda: frozen_arrays(linearised_vehicle(fm))))
    pinv = np.linalg.pinv(lin.basis)
    x0_q = pinv @ (q_now - lin.q_static)
    x0_v = pinv @ v_now
    n = lin.n
    minv = np.linalg.inv(lin.M)
    act = fm.actuators
    valve = act is not None and act.valve
    nd = 0 if act is None else len(act.devices)
    lag = None
    if act is not None:
        lag = lag_from_mechatronic(fm.vehicle.mechatronic) if act.lag == "vehicle" else act.lag
    elements, b_el = lin.element_columns(act.scheme) if act is not None else ((), np.zeros((n, 0)))
    n_lag = nd if (act is not None and not valve) else 0
    nx = 2 * n + n_lag
    A = np.zeros((nx, nx))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -minv @ lin.K
    A[n:2 * n, n:2 * n] = -minv @ lin.D
    b_dev = np.zeros((n, nd))            # generalised force per unit device force
    for d in range(nd):
        b_dev[:, d] = SPLIT * (b_el[:, 2 * d] + b_el[:, 2 * d + 1])
    if n_lag:
        tau = lag.time_constant_s if lag is not None else FAST_LAG_S
        A[n:2 * n, 2 * n:] = minv @ b_dev
        A[2 * n:, 2 * n:] = -np.eye(nd) / tau
    B_o = np.zeros((nx, 16))
    B_o[n:2 * n] = minv @ lin.b_offset
    B_w = np.zeros((nx, nd if n_lag else b_el.shape[1]))
    if n_lag:
        B_w[2 * n:] = np.eye(nd) / tau
    else:
        B_w[n:2 * n] = minv @ b_el                     # valve element forces
    if valve:
        ad, bo0, bo1, bw0 = discretise_foh_zoh(A, np.hstack([B_o, B_w]), np.zeros((nx, 0)), h)
        be0, be1 = bo0[:, 16:], bo1[:, 16:]
        bo0, bo1 = bo0[:, :16], bo1[:, :16]
    else:
        ad, bo0, bo1, bw0 = discretise_foh_zoh(A, B_o, B_w, h)
    # q'' in terms of the state and the inputs: acc = Sa x + Sao o + Sae f_el
    Sa = A[n:2 * n]
    Sao = B_o[n:2 * n]
    Sae = minv @ b_el if valve else np.zeros((n, 0))
    off = rail_offsets(rails, fm)
    corr = corrections(fm, lin, rails, nx, A, h)
    from .linear_kernels import warm_up

    warm_up()        # numba's import and cache load (or compile): setup, not stepping
    setup_s = _time.perf_counter() - t_build

    # ---- the loop -------------------------------------------------------------------------
    x = np.zeros(nx)
    x[:n], x[n:2 * n] = x0_q, x0_v
    ctrl_every = 1
    if act is not None:
        every = act.dt_s / h
        ctrl_every = int(round(every))
        if ctrl_every < 1 or abs(every - ctrl_every) > 1e-6:
            raise InputError(f"controller dt_s = {act.dt_s:g} s is not a whole number of "
                             f"solver steps ({h:g} s)")
        cq, cv, ca, co = _measurement_rows(lin, fm, act.measurement_names)
        m_x = cq @ np.hstack([np.eye(n), np.zeros((n, nx - n))]) + \
            cv @ np.hstack([np.zeros((n, n)), np.eye(n), np.zeros((n, n_lag))]) + ca @ Sa
        m_o = co + ca @ Sao
        m_e = ca @ Sae
        # the flange and rod forces held over the step act on the bodies directly: their
        # share of the accelerations the controller measures (as the multibody run's
        # sensors read them)
        m_c = ca @ corr.accel if corr.accel is not None else np.zeros((len(ca), 0))
        controller = act.controller
        if _plain_controller(controller) and controller.matrices.C.shape[0] != nd:
            raise InputError(f"controller commands {controller.matrices.C.shape[0]} devices "
                             f"({', '.join(controller.matrices.devices)}); the stage has {nd}: "
                             f"{', '.join(act.devices)}")
        if hasattr(controller, "reset"):
            controller.reset()
        cmd_rec = np.zeros((n_steps + 1, nd))
        coef_rec = np.zeros((n_steps + 1, nd))
        f_el = np.zeros(b_el.shape[1])
        if valve:
            sv = SemiActiveValve(act.semi_active, lag, h, nd)
            coef_rec[0] = sv.coefficient
            ce = np.array([-lin.ext[e] for e in elements])      # element compression rates
            ce_x = np.hstack([np.zeros((len(elements), n)), ce])
            ce_be1 = ce_x @ be1
            pick = np.repeat(np.arange(nd), 2)
    F_c = np.zeros((n_steps + 1, corr.rows.shape[0]))
    f_c = np.zeros(corr.rows.shape[0])
    fused = act is None or _fusable(act.controller, ctrl_every, nd)
    cpu0 = _time.process_time()
    t0 = _time.perf_counter()
    command = np.zeros(nd)

    def check(z: np.ndarray) -> bool:
        # finite, and accelerations no rail vehicle reaches: else the loop has diverged
        return bool(np.all(np.isfinite(z))
                    and np.max(np.abs(Sa @ z[:nx])) < DIVERGED_ACCELERATION_MPS2)

    try:
        # a diverging loop overflows: no numpy warnings, the check makes it a SolverError
        with np.errstate(over="ignore", invalid="ignore"):
            if fused:
                # passive, or a linear controller at every step: the sampled plant in modal
                # coordinates (the controller beside it), else the dense sampled closed loop
                ctrl_m = None
                n_loop = nx
                if act is not None:
                    Ak, Bk, Ck, Dk = controller.matrices.linear_loop()
                    ctrl_m = (Ak, Bk, Ck, Dk, m_x, m_o, bw0)
                    n_loop += Ak.shape[0]
                modal = (modal_form(ad) if fm.settings.linear_modal
                         and (act is None or n_loop > DENSE_MAX) else None)
                setup_s += _time.perf_counter() - t0
                cpu0 = _time.process_time()
                t0 = _time.perf_counter()
                if modal is not None and ctrl_m is not None:
                    X, F_c, S = step_modal_controlled(modal, bo0, bo1, off, x, ctrl_m, corr, m_c,
                                                      check)
                elif modal is not None:
                    X, F_c = step_modal(modal, bo0, bo1, off, x, corr, check)
                else:
                    phi, g0, g1, nc = ad, bo0, bo1, 0
                    if act is not None:
                        nc = Ak.shape[0]
                        phi = np.block([[ad + bw0 @ Dk @ m_x, bw0 @ Ck], [Bk @ m_x, Ak]])
                        g0 = np.vstack([bo0 + bw0 @ Dk @ m_o, Bk @ m_o])
                        g1 = np.vstack([bo1, np.zeros((nc, 16))])
                    corr_loop = corr.padded(nc)
                    if act is not None and np.any(m_c):
                        # a held force f also enters the measurements (m_c f), so the controller's
                        # update and the command see it within the same step
                        corr_loop = dataclasses.replace(corr_loop, cols=corr_loop.cols + np.vstack(
                            [bw0 @ Dk @ m_c, Bk @ m_c]))
                    Z, F_c = step_dense(phi, g0, g1, off, np.concatenate([x, np.zeros(nc)]),
                                        corr_loop, check)
                    X, S = Z[:, :nx], Z[:, nx:]
                if act is not None:
                    meas = X[:-1] @ m_x.T + off[:-1] @ m_o.T + F_c[:-1] @ m_c.T
                    cmd_rec[1:] = S[:-1] @ Ck.T + meas @ Dk.T
                    controller.state = S[-1].copy()
            if not fused:     # a valve or another controller: called at its samples
                X = np.empty((n_steps + 1, nx))
                X[0] = x
            foh = corr.cols_end is not None        # first-order hold of the corrections (rods)
            compiled = not fused and _plain_controller(controller)
            if compiled:      # the loop compiled with the controller in it (linear_kernels)
                from .linear_kernels import run_controller_loop

                run_controller_loop(
                    modal_form(ad) if fm.settings.linear_modal else None, ad, bo0, bo1, bw0,
                    off, x, corr, (m_x, m_o, m_c, m_e), ctrl_every, controller,
                    (sv, be0, be1, ce_x, ce_be1, pick) if valve else None, f_el, command,
                    (X, F_c, cmd_rec, coef_rec), check)
            for c0 in range(0, n_steps if not compiled and not fused else 0, CHUNK):
                c1 = min(n_steps, c0 + CHUNK)
                w = off[c0:c1] @ bo0.T + off[c0 + 1:c1 + 1] @ bo1.T
                for k in range(c0, c1):
                    f_c = corr.forces(corr.rows @ x, k)      # the step's start value
                    F_c[k] = f_c
                    if k % ctrl_every == 0:
                        meas = m_x @ x + m_o @ off[k] + m_c @ f_c
                        if valve:
                            meas += m_e @ f_el
                        command = np.asarray(controller.step(meas), dtype=float)
                        if command.shape != (nd,):
                            raise InputError(f"controller returned {command.shape} forces; "
                                             f"expected ({nd},): {', '.join(act.devices)}")
                        if valve:
                            sv.set_demand(controller.demanded_coefficient)
                    cmd_rec[k + 1] = command
                    if valve:
                        c = sv.step()
                        coef_rec[k + 1] = c
                        s = SPLIT * c[pick]
                        # the flange/rod forces first, so the valve sees the step's end state
                        z = ad @ x + w[k - c0] + be0 @ f_el + corr.cols @ f_c
                        if foh:
                            z += corr.cols_end @ (corr.forces(corr.rows @ z, k + 1) - f_c)
                        # v_e = Ce x1 with x1 = z + Be1 S v_e  ->  (I - Ce Be1 S) v_e = Ce z
                        v_e = np.linalg.solve(np.eye(s.size) - ce_be1 * s, ce_x @ z)
                        f_el = s * v_e
                        x = z + be1 @ f_el
                    else:
                        x = ad @ x + w[k - c0] + bw0 @ command + corr.cols @ f_c
                        if foh:
                            x += corr.cols_end @ (corr.forces(corr.rows @ x, k + 1) - f_c)
                    X[k + 1] = x
                if not check(x):
                    raise Diverged(c1)
    except Diverged as exc:
        raise SolverError(f"linearised run of the 3-D vehicle diverged by t = "
                          f"{exc.step * h:.3f} s (unstable closed loop: accelerations beyond "
                          f"{DIVERGED_ACCELERATION_MPS2:g} m/s^2 or not finite)") from None
    wall = _time.perf_counter() - t0
    cpu = _time.process_time() - cpu0
    if not fused:
        F_c[-1] = corr.forces(corr.rows @ X[-1], n_steps)
    F_fl = -F_c[:, :4] if fm.flanges.enabled else None      # stop force, positive on the left
    return _result(fm, lin, rails, lead_in_s, metadata, X, off, Sa, Sao, Sae, b_el, elements,
                   cmd_rec if act is not None else None,
                   coef_rec if valve else None, wall, cpu, setup_s,
                   F_fl, (F_c, corr.accel) if corr.accel is not None else None)


def _result(fm, lin, rails, lead_in_s, metadata, X, off, Sa, Sao, Sae, b_el, elements,
            cmd_rec, coef_rec, wall, cpu, setup_s, F_fl, held=None) -> SimulationResult:
    """The run's result from its states ``X``; ``held``: the flange and rod forces held
    over each step and their generalised accelerations per unit force, ``(F_c, accel)``,
    or None."""
    h, every = fm.settings.step_s, fm.settings.output_every
    n = lin.n
    idx = np.arange(0, X.shape[0], every)
    Xs, O = (X, off) if every == 1 else (X[idx], off[idx])
    t = idx * h
    act = fm.actuators
    valve = coef_rec is not None
    v = Xs[:, n:2 * n]
    sm = lin.sensors
    # readings y0 + jq q + jv q' + ja q'' + jo o with q'' = Sa x + Sao o (+ the held
    # flange and rod forces' and the valve forces' accelerations): one product per term
    jx = sm.ja @ Sa
    jx[:, :2 * n] += np.hstack([sm.jq, sm.jv])
    Y = Xs @ jx.T
    Y += O @ (sm.jo + sm.ja @ Sao).T
    Y += sm.y0
    # forces acting beside the linear system, ``(forces, accelerations per unit force)``:
    # their share of the readings is one product with the force history
    extra = []
    if held is not None:        # the flange and rod forces held over each step
        F_c, accel = held
        extra.append((F_c if every == 1 else F_c[idx], accel))
    if valve:
        ce = np.array([-lin.ext[e] for e in elements])
        pick = np.repeat(np.arange(len(act.devices)), 2)
        extra.append((SPLIT * coef_rec[idx][:, pick] * (v @ ce.T), Sae))
    for forces, accel in extra:
        Y += forces @ (sm.ja @ accel).T
    # divergence: the generalised accelerations on every 20th sample and the last one
    probe = np.r_[0:Xs.shape[0]:20, Xs.shape[0] - 1]
    acc = Xs[probe] @ Sa.T + O[probe] @ Sao.T
    for forces, accel in extra:
        acc += forces[probe] @ accel.T
    if not (np.all(np.isfinite(Y)) and np.all(np.abs(acc) < DIVERGED_ACCELERATION_MPS2)):
        # an unstable loop grown for long: finite states, absurd (or overflowing) signals
        raise SolverError("linearised run of the 3-D vehicle diverged (unstable closed loop: "
                          f"accelerations beyond {DIVERGED_ACCELERATION_MPS2:g} m/s^2)")
    data = {}
    for s in sm.numbers:
        r = sm.rows(s)
        data[s] = np.column_stack([t, Y[:, r]])
    if F_fl is not None:
        for i, s in enumerate(fm.flanges.sensors):
            data[int(s)] = np.column_stack([t, F_fl[idx, i]])
    shim = _Stored(data)
    times, sig, units = collect_signals(shim, fm.model, fm.sensors, None)
    centre = add_relative_lateral(sig, units, rails.y, every)
    if act is not None:
        for d, dev in enumerate(act.devices):
            sig[f"cmd_{dev}"] = cmd_rec[idx, d].copy()
            units[f"cmd_{dev}"] = "N"
            if valve:
                sig[f"damping_{dev}"] = coef_rec[idx, d].copy()
                units[f"damping_{dev}"] = "N s/m"
                sig[f"force_{dev}"] = coef_rec[idx, d] * sig[f"vrel_{dev}"]
            else:
                sig[f"force_{dev}"] = Xs[:, 2 * n + d].copy()
            units[f"force_{dev}"] = "N"
    tags = fm.model.wheel_names
    keep = times >= float(lead_in_s) - 1e-12
    loads = np.column_stack([sig[f"wheel_load_{x}"] for x in tags])
    below = loads < 0.0
    onsets = below[0] + np.sum(np.diff(below.astype(int), axis=0) == 1, axis=0)
    lifted = {tag: {"releases": int(onsets[k]), "time_s": float(np.sum(below[:, k]) * h * every),
                    "min_normal_force_n": float(loads[:, k].min())}
              for k, tag in enumerate(tags) if below[:, k].any()}
    flanges = fm.flanges
    contact_y = flanges.contact_point_lateral(shim) - centre
    lateral = lateral_summary(sig, flanges.forces(shim) if F_fl is not None else None,
                              contact_y, keep, fm.vehicle, lin.static_loads,
                              fm.model.contacts[tags[0]].normal_slope, lifted)
    units.update({k: ("-" if k.startswith("y_over_q") else "m" if k.startswith("y_rel")
                      else "N") for k in sig
                  if k.startswith(("flange_force_", "y_over_q_", "y_rel_contact"))})
    clearance = fm.vehicle.wheelset.flange_clearance
    reasons = list(lateral.validity.reasons)
    if F_fl is None and lateral.max_lateral_excursion_m > clearance:
        reasons.append(f"lateral excursion {lateral.max_lateral_excursion_m * 1e3:.2f} mm beyond "
                       f"the flange clearance {clearance * 1e3:.2f} mm (no flange contact in "
                       "the linearised formulation)")
    if reasons != list(lateral.validity.reasons):
        lateral = dataclasses.replace(lateral, validity=dataclasses.replace(
            lateral.validity, valid=False, reasons=tuple(reasons)))
    if lifted:
        worst = min(lifted, key=lambda k: lifted[k]["min_normal_force_n"])
        warnings.warn(f"linearised run outside its validity: the linear contact pulls (wheel "
                      f"{worst} down to {lifted[worst]['min_normal_force_n']:.0f} N; wheels "
                      f"{', '.join(lifted)})", UserWarning, stacklevel=3)
    elif not lateral.validity.valid:
        warnings.warn("linearised run outside its validity: " + "; ".join(reasons),
                      UserWarning, stacklevel=3)
    sim_time = (X.shape[0] - 1) * h
    min_load = float(loads.min())
    diagnostics = RunDiagnostics(
        analysis_start_s=float(lead_in_s), duration_s=float(sim_time - lead_in_s),
        static_wheel_loads_n=lin.static_loads, min_wheel_load_n=min_load,
        min_linear_wheel_load_n=min_load, contact=ContactLoss(lifted),
        floor_sensors=fm.sensors.floor_positions,
        carbody_reference_m=fm.sensors.reference_point,
        flange_clearance_exceeded=lateral.max_lateral_excursion_m > clearance,
        lateral=lateral, wall_time_s=wall,
        realtime_factor=sim_time / wall if wall > 0 else math.inf,
        steps=X.shape[0] - 1,
        steps_per_s=(X.shape[0] - 1) / wall if wall > 0 else math.inf,
        callback_time_s=0.0, callback_share=0.0,
        solver_statistics={"cpu_time_s": float(cpu), "callback_time_s": 0.0,
                           "newton_iterations": 0, "newton_iterations_per_step": 0.0,
                           "jacobian_updates": 0, "setup_time_s": float(setup_s)})
    meta: dict[str, Any] = {**fm.metadata(), **diagnostics.to_dict(), **(metadata or {})}
    meta["linearised"] = {
        "states": int(X.shape[1]), "coordinates": n,
        "rail_inputs": "lateral and vertical offsets of the eight contacts: vertical, "
                       "alignment, cross_level and gauge channels",
        "discretisation": "exact (matrix exponential), rail offsets first-order hold, "
                          "commands zero-order hold" + (", valve forces first-order hold "
                                                        "with the step end implicit"
                                                        if valve else ""),
        "setup_time_s": float(setup_s), "loop_cpu_time_s": float(cpu)}
    return SimulationResult(times, sig, units, meta, diagnostics)
