"""Compiled inner loops of the linearised run (numba).

A step of the linearised vehicle is a few small matrix-vector products (a few hundred
states) and the nonlinear forces the linearisation keeps (:class:`railride.fmbs.
linear_loop.Corrections`: the flange stops and the stiff rods' force beyond its linear
part, evaluated twice a step under first-order hold). In numpy every one of these is a
Python-level call of a few microseconds, so the interpreter, not the arithmetic, set the
pace: about 250 us a step with the rods kept and a controller in the loop (4x real time at
1 ms). The loops here do the same arithmetic compiled, in the same order of operations as
the numpy loops they replace up to the summation order of the products, so the results
agree to round-off (the numpy loops stay, ``compiled=False``, and the tests compare them).

Three loops, one chunk of steps per call (the caller forms the rail-input terms of a chunk
in one matrix product and checks the state between chunks):

* :func:`modal_chunk`: the plant in modal coordinates with the corrections and, beside it,
  a linear controller (``[u; s'] = loop [s; y]``), or none;
* :func:`dense_chunk`: the dense recursion with the corrections;
* :func:`controller_chunk`: the dense plant with a :class:`railride.control.Controller`
  compiled in (its semi-active law, force-lag or valve, and the valve's coefficient lag),
  sampled every ``every`` steps: the loop of the semi-active runs.

Compiled once per machine (``cache=True``: numba keeps the machine code beside the module
or in the user's cache directory); the first run in a fresh environment spends a few
seconds compiling.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._numba import JIT as _JIT, mv as _mv, mv_add as _mv_add, valve_coefficient

ROD_COLUMNS = 11
"""Columns of the rod table (``Corrections.kernel_args``): end offset ``L a`` (3), axis ``a``
(3), ``k``, ``k L0``, ``T0``, ``k - T0 / L``, ``T0 / L``."""

LAW_NONE, LAW_FORCE, LAW_VALVE = 0, 1, 2
"""Semi-active law of :func:`controller_chunk`: none (full-active), Eq. 9 as a force, the
demanded coefficient of a valve."""


@njit(**_JIT)
def correction_forces(y, k, up, low, k_f, rods, out):
    """Flange forces of the four contact-point readings ``y[:4]`` at step ``k`` and the
    rods' forces beyond their linear part for their end displacements ``y[4:]``, into
    ``out`` (:meth:`railride.fmbs.linear_loop.Corrections.forces`)."""
    for i in range(4):
        g = y[i]
        c = max(g, low[k, i])
        c = min(c, up[k, i])
        out[i] = k_f * (c - g)
    for i in range(rods.shape[0]):
        b = 4 + 3 * i
        d0, d1, d2 = y[b], y[b + 1], y[b + 2]
        r0, r1, r2 = rods[i, 0] + d0, rods[i, 1] + d1, rods[i, 2] + d2
        c_r = rods[i, 7] / math.sqrt(r0 * r0 + r1 * r1 + r2 * r2) - rods[i, 6]
        c_a = rods[i, 8] + rods[i, 9] * (rods[i, 3] * d0 + rods[i, 4] * d1 + rods[i, 5] * d2)
        t0_l = rods[i, 10]
        out[b] = r0 * c_r + rods[i, 3] * c_a + t0_l * d0
        out[b + 1] = r1 * c_r + rods[i, 4] * c_a + t0_l * d1
        out[b + 2] = r2 * c_r + rods[i, 5] * c_a + t0_l * d2


@njit(**_JIT)
def _foh(rows, cols_end, z, f, k1, up, low, k_f, rods, y, f_end):
    """First-order hold of the corrections: ``z += cols_end (f(rows z, k1) - f)``, the
    force on the predicted end state ``z`` minus the step's start value ``f`` (``y``,
    ``f_end``: buffers)."""
    _mv(rows, z, y)
    correction_forces(y, k1, up, low, k_f, rods, f_end)
    for i in range(f.size):
        f_end[i] -= f[i]
    _mv_add(cols_end, f_end, z)


@njit(**_JIT)
def modal_chunk(lam_re, lam_im, read, drive, y_end_rows, b_end, w, yo, z, loop, sy, ny, nu,
                up, low, k_f, rods, sense, foh, F, S, buf, c0):
    """Steps ``c0 .. c0 + len(w) - 1`` of the modal plant with the corrections and a linear
    controller beside it (:func:`railride.fmbs.linear_loop.step_modal_controlled`; a
    passive plant: ``ny = nu = 0`` and an empty ``loop``), in real arithmetic.

    The modal state is ``z = [Re zm, Im zm]`` (``2 nz``, updated in place), one mode of
    each conjugate pair; a complex matrix ``P`` reading it is ``[Re P, -Im P]``, a complex
    column block ``Q`` driving it is ``[Re Q; Im Q]``: ``read`` for ``[Mx; Y] V``,
    ``drive`` for ``V^-1 [Bu, B]``, ``y_end_rows`` for ``Y V`` and ``b_end`` for
    ``V^-1 B_1`` (first-order hold, used if ``foh``); ``w`` the chunk's modal rail-input
    terms ``[Re, Im]``, ``yo`` the measurements' rail-offset terms, ``sy`` the controller
    state followed by its ``ny`` measurements, ``sense`` the forces' direct share of the
    measurements ``(ny, n_c)`` or ``(0, n_c)``. Records: the correction forces in
    ``F[k]``, the controller states in ``S[k + 1]``, the modal states in ``buf[j]``."""
    m, nz = w.shape[0], lam_re.size
    n_read = read.shape[0]
    n_c = n_read - ny
    n_s = sy.size - ny
    r = np.empty(n_read)
    f = np.zeros(n_c)
    f_end = np.empty(n_c)
    y_end = np.empty(n_c)
    us = np.empty(nu + n_s)
    uf = np.zeros(nu + n_c)
    for j in range(m):
        k = c0 + j
        _mv(read, z, r)
        for i in range(ny):
            sy[n_s + i] = r[i] + yo[j, i]
        if n_c:
            correction_forces(r[ny:], k, up, low, k_f, rods, f)
            for i in range(n_c):
                F[k, i] = f[i]
            if sense.shape[0]:
                _mv_add(sense, f, sy[n_s:])
        _mv(loop, sy, us)          # [u; s'] = [[Ck, Dk], [Ak, Bk]] [s; y]
        for i in range(nu):
            uf[i] = us[i]
        for i in range(n_c):
            uf[nu + i] = f[i]
        for i in range(n_s):
            sy[i] = us[nu + i]
            S[k + 1, i] = us[nu + i]
        for q in range(nz):        # zm <- lam zm + w
            zr, zi = z[q], z[nz + q]
            z[q] = lam_re[q] * zr - lam_im[q] * zi + w[j, q]
            z[nz + q] = lam_im[q] * zr + lam_re[q] * zi + w[j, nz + q]
        _mv_add(drive, uf, z)
        if foh:                    # first-order hold to the force on the predicted end state
            _foh(y_end_rows, b_end, z, f, k + 1, up, low, k_f, rods, y_end, f_end)
        for q in range(2 * nz):
            buf[j, q] = z[q]


@njit(**_JIT)
def dense_chunk(phi, w, z, rows, cols, cols_end, up, low, k_f, rods, foh, F, Z, c0):
    """Steps ``c0 .. c0 + len(w) - 1`` of ``z[k+1] = phi z[k] + w[k] + B f`` (``z`` updated
    in place) with the correction forces ``f`` of ``rows z`` (first-order hold with
    ``cols_end`` if ``foh``; :func:`railride.fmbs.linear_loop.step_dense`); states to
    ``Z[k + 1]``, forces to ``F[k]``."""
    n_c = rows.shape[0]
    y = np.empty(n_c)
    f = np.empty(n_c)
    f_end = np.empty(n_c)
    z1 = np.empty(z.size)
    for j in range(w.shape[0]):
        k = c0 + j
        _mv(rows, z, y)
        correction_forces(y, k, up, low, k_f, rods, f)
        for i in range(n_c):
            F[k, i] = f[i]
        _mv(phi, z, z1)
        for i in range(z.size):
            z1[i] += w[j, i]
        _mv_add(cols, f, z1)
        if foh:
            _foh(rows, cols_end, z1, f, k + 1, up, low, k_f, rods, y, f_end)
        for i in range(z.size):
            z[i] = z1[i]
            Z[k + 1, i] = z1[i]


@njit(**_JIT)
def _free_step(ad, lam_re, lam_im, x, w_j, z):
    """``z = ad @ x + w_j`` (dense plant, ``lam`` empty) or, in modal coordinates
    ``x = [Re zm, Im zm]``, ``z = lam zm + w_j`` (``ad`` empty)."""
    nz = lam_re.size
    if nz:
        for q in range(nz):
            zr, zi = x[q], x[nz + q]
            z[q] = lam_re[q] * zr - lam_im[q] * zi + w_j[q]
            z[nz + q] = lam_im[q] * zr + lam_re[q] * zi + w_j[nz + q]
    else:
        _mv(ad, x, z)
        for i in range(z.size):
            z[i] += w_j[i]


@njit(**_JIT)
def _law(u, v, kind, d_min, d_max, c_dem):
    """The controller's semi-active law on the reference forces ``u`` (in place) at the
    device velocities ``v``: Eq. 9 as a force (``kind`` 1), or the valve's demanded
    coefficient ``c_dem`` and its force ``c_dem v`` (2; :func:`railride.control.actuators.
    semi_active_coefficient`, with its zero-velocity rule)."""
    for i in range(u.size):
        if kind == LAW_VALVE:
            c = valve_coefficient(u[i], v[i], d_min, d_max)
            c_dem[i] = c
            u[i] = c * v[i]
        else:
            av = abs(v[i])
            mag = abs(u[i]) if u[i] * v[i] >= 0.0 else 0.0
            mag = min(max(mag, d_min * av), d_max * av)
            u[i] = math.copysign(mag, v[i])


@njit(**_JIT)
def controller_chunk(ad, lam_re, lam_im, w, x, bw0, rows, cols, cols_end, up, low, k_f, rods, foh,
                     m_x, yo, m_c, m_e, every,
                     ka, kby, kbu, kc, kdy, na, iv, kind, d_min, d_max, use_bu, s, c_dem,
                     valve, v_min, v_max, pole, coef, be0, be1, ce_x, ce_be1, pick, split,
                     f_el, command, X, x_row0, F, cmd_rec, coef_rec, c0):
    """Steps ``c0 .. c0 + len(w) - 1`` of the plant ``x`` (in place) with a
    :class:`railride.control.Controller` sampled every ``every`` steps: the loop of
    :func:`railride.fmbs.linear_run.run_linearised` for controllers it calls through
    ``step`` (module docstring).

    The plant is dense (``ad``; ``lam_re``, ``lam_im`` empty) or modal (``x = [Re zm, Im
    zm]``, eigenvalues ``lam``, ``ad`` empty), and every matrix reading the state or
    driving it is given in the same coordinates (for the modal plant in the real form of
    :func:`modal_chunk`); the states go to ``X[k + 1 - x_row0]``.

    Controller: state ``s``, matrices ``ka, kby, kbu, kc, kdy``, ``na`` acceleration
    inputs, device velocities at ``iv`` of the measurements, law ``kind`` with limits
    ``d_min, d_max`` and demanded coefficients ``c_dem``. Valve (``valve``): coefficients
    ``coef`` in ``[v_min, v_max]`` lagging by ``pole`` per step, element forces ``f_el``
    (first-order hold, the step's end implicit: ``(I - ce_be1 diag(split c[pick])) v_e =
    ce_x z``). Otherwise the device is driven by ``bw0 @ command``. Every array given is
    updated in place; records ``X[k + 1]``, ``F[k]``, ``cmd_rec[k + 1]``,
    ``coef_rec[k + 1]``."""
    nx, n_c = x.size, rows.shape[0]
    nm, nd = m_x.shape[0], command.size
    n_el = f_el.size
    y = np.empty(n_c)
    f = np.empty(n_c)
    f_end = np.empty(n_c)
    z = np.empty(nx)
    meas = np.empty(nm)
    u = np.empty(nd)
    s1 = np.empty(s.size)
    v = np.empty(nd)
    demand = np.empty(nd)
    for i in range(nd):
        demand[i] = min(max(c_dem[i], v_min), v_max)
    sys = np.empty((n_el, n_el))
    rhs = np.empty(n_el)
    sc = np.empty(n_el)
    for j in range(w.shape[0]):
        k = c0 + j
        _mv(rows, x, y)
        correction_forces(y, k, up, low, k_f, rods, f)
        for i in range(n_c):
            F[k, i] = f[i]
        if k % every == 0:
            _mv(m_x, x, meas)
            for i in range(nm):
                meas[i] += yo[j, i]
            _mv_add(m_c, f, meas)
            if valve:
                _mv_add(m_e, f_el, meas)
            # the controller's step: u = C s + Dy a, the law, s' = A s + By a + Bu u
            _mv(kc, s, u)
            for i in range(nd):
                acc = 0.0
                for q in range(na):
                    acc += kdy[i, q] * meas[q]
                u[i] += acc
            if kind != LAW_NONE:
                for i in range(nd):
                    v[i] = meas[iv[i]]
                _law(u, v, kind, d_min, d_max, c_dem)
            _mv(ka, s, s1)
            for i in range(s.size):
                acc = 0.0
                for q in range(na):
                    acc += kby[i, q] * meas[q]
                s1[i] += acc
            if use_bu:
                _mv_add(kbu, u, s1)
            for i in range(s.size):
                s[i] = s1[i]
            for i in range(nd):
                command[i] = u[i]
            if valve:
                for i in range(nd):
                    demand[i] = min(max(c_dem[i], v_min), v_max)
        for i in range(nd):
            cmd_rec[k + 1, i] = command[i]
        if valve:
            for i in range(nd):          # c <- a (c - c_dem) + c_dem, in the limits
                c = pole * (coef[i] - demand[i]) + demand[i]
                coef[i] = min(max(c, v_min), v_max)
                coef_rec[k + 1, i] = coef[i]
            for i in range(n_el):
                sc[i] = split * coef[pick[i]]
            # the flange/rod forces first, so that the valve sees the step's end state
            _free_step(ad, lam_re, lam_im, x, w[j], z)
            _mv_add(be0, f_el, z)
        else:
            _free_step(ad, lam_re, lam_im, x, w[j], z)
            _mv_add(bw0, command, z)
        _mv_add(cols, f, z)
        if foh:
            _foh(rows, cols_end, z, f, k + 1, up, low, k_f, rods, y, f_end)
        if valve:
            for a in range(n_el):
                for b in range(n_el):
                    sys[a, b] = -ce_be1[a, b] * sc[b]
                sys[a, a] += 1.0
            _mv(ce_x, z, rhs)
            if not np.all(np.isfinite(rhs)):   # diverged: the caller's chunk check says so
                for i in range(nx):
                    x[i] = np.nan
                return
            v_e = np.linalg.solve(sys, rhs)
            for i in range(n_el):
                f_el[i] = sc[i] * v_e[i]
            _mv_add(be1, f_el, z)
        for i in range(nx):
            x[i] = z[i]
            X[k + 1 - x_row0, i] = z[i]


def controller_arrays(controller) -> tuple:
    """A :class:`railride.control.Controller`'s matrices, law and state as
    :func:`controller_chunk` takes them: ``(ka, kby, kbu, kc, kdy, na, iv, kind, d_min,
    d_max, use_bu, s, c_dem)``. ``s`` is a copy of its state (the caller writes it back);
    ``c_dem`` is its :attr:`~railride.control.Controller.demanded_coefficient` (updated in
    place)."""
    m = controller.matrices
    law = m.semi_active
    names = m.measurement_names
    iv = np.array([names.index(f"vrel_{d}") for d in m.devices] if law is not None else
                  [0] * len(m.devices), dtype=np.int64)
    kind = LAW_NONE if law is None else LAW_VALVE if law.is_valve else LAW_FORCE
    mats = [np.ascontiguousarray(a, dtype=float) for a in (m.A, m.By, m.Bu, m.C, m.Dy)]
    return (*mats, len(m.sensor_names), iv, kind,
            0.0 if law is None else float(law.d_min), 0.0 if law is None else float(law.d_max),
            bool(np.any(m.Bu)), np.array(controller.state, dtype=float),
            controller.demanded_coefficient)


_WARM = {"done": False}


def warm_up() -> None:
    """Load (or, in a fresh environment, compile) the three loops once in this process,
    with the argument types their callers pass and no steps, so that a run's timing is
    its stepping alone (``tests/fmbs/test_linear_kernels.py`` checks that a run then adds
    no signature)."""
    if _WARM["done"]:
        return
    a1, a2 = np.zeros(0), np.zeros((0, 0))
    i1 = np.zeros(0, dtype=np.int64)
    lim = np.zeros((1, 4))
    corr = (lim, lim, 0.0, np.zeros((0, ROD_COLUMNS)))
    modal_chunk(a1, a1, a2, a2, a2, a2, a2, a2, a1, a2, a1, 0, 0, *corr, a2, False, a2, a2,
                a2, 0)
    dense_chunk(a2, a2, a1, a2, a2, a2, *corr, False, a2, a2, 0)
    controller_chunk(a2, a1, a1, a2, a1, a2, a2, a2, a2, *corr, False, a2, a2, a2, a2, 1,
                     a2, a2, a2, a2, a2, 0, i1, LAW_NONE, 0.0, 0.0, False, a1, a1,
                     False, 0.0, 0.0, 0.0, a1, a2, a2, a2, a2, i1, 0.5, a1, a1, a2, 0, a2,
                     a2, a2, 0)
    _WARM["done"] = True


def run_controller_loop(modal, ad, bo0, bo1, bw0, off, x, corr, meas, every, controller,
                        valve, f_el, command, records, check) -> None:
    """Every step of a run with a :class:`railride.control.Controller` compiled into the
    loop (:func:`controller_chunk`), chunk by chunk as :func:`railride.fmbs.linear_run.
    run_linearised` forms the rail-input terms; the controller's state is written back.

    ``modal``: :func:`railride.fmbs.linear_loop.modal_form` of the sampled plant ``ad``
    (the loop then runs on the modal plant in real form) or None (dense); ``bo0, bo1``
    the rail offsets' columns of ``off``, ``bw0`` the command's; ``x`` the start state;
    ``corr`` the :class:`~railride.fmbs.linear_loop.Corrections`; ``meas = (m_x, m_o,
    m_c, m_e)`` the measurements per unit state, rail offset, held force and valve
    element force; ``valve``: ``(valve, be0, be1, ce_x, ce_be1, pick)`` of a
    :class:`~railride.control.actuators.SemiActiveValve` run or None; ``records = (X,
    F_c, cmd_rec, coef_rec)`` filled in place. Raises
    :class:`~railride.fmbs.linear_loop.Diverged` when ``check`` fails on a chunk's last
    state (or the state is no longer finite)."""
    from .linear_loop import CHUNK, Diverged
    from .linear_system import SPLIT

    X, F_c, cmd_rec, coef_rec = records
    m_x, m_o, m_c, m_e = meas
    nx, nd = ad.shape[0], command.size
    n_steps = off.shape[0] - 1
    foh = corr.cols_end is not None
    k_ctrl = controller_arrays(controller)
    if modal is not None:    # the plant in modal coordinates, real form (modal_chunk)
        lam, V, Vi = modal

        def reads(a):
            p = a @ V
            return np.ascontiguousarray(np.hstack([p.real, -p.imag]))

        def drives(a):
            q = Vi @ a
            return np.ascontiguousarray(np.vstack([q.real, q.imag]))

        k_free = (np.zeros((0, 0)), np.ascontiguousarray(lam.real),
                  np.ascontiguousarray(lam.imag))
        w_maps = (Vi @ bo0, Vi @ bo1)
        v_back = np.ascontiguousarray(np.hstack([V.real, -V.imag]).T)
        zm = Vi @ x
        x_k = np.concatenate([zm.real, zm.imag])
        buf = np.empty((CHUNK + 1, x_k.size))
    else:
        def reads(a):
            return np.ascontiguousarray(a, dtype=float)

        drives = reads
        k_free = (reads(ad), np.zeros(0), np.zeros(0))
        w_maps, x_k = (bo0, bo1), x
    if valve is not None:
        sv, be0, be1, ce_x, ce_be1, pick = valve
        k_valve = (True, float(sv.law.d_min), float(sv.law.d_max), float(sv.a),
                   sv.coefficient, drives(be0), drives(be1), reads(ce_x),
                   np.ascontiguousarray(ce_be1), pick, SPLIT)
    else:
        k_valve = (False, 0.0, 0.0, 0.0, np.zeros(nd), drives(np.zeros((nx, 0))),
                   drives(np.zeros((nx, 0))), reads(np.zeros((0, nx))), np.zeros((0, 0)),
                   np.zeros(0, dtype=np.int64), SPLIT)
    k_plant = (drives(bw0), reads(corr.rows), drives(corr.cols),
               drives(corr.cols_end if foh else corr.cols))
    k_meas = (reads(m_x), np.ascontiguousarray(m_c), np.ascontiguousarray(m_e))
    k_corr = corr.kernel_args()
    for c0 in range(0, n_steps, CHUNK):
        c1 = min(n_steps, c0 + CHUNK)
        w = off[c0:c1] @ w_maps[0].T + off[c0 + 1:c1 + 1] @ w_maps[1].T
        if modal is not None:
            w = np.hstack([w.real, w.imag])
        rec, row0 = (X, 0) if modal is None else (buf, c0)
        controller_chunk(*k_free, w, x_k, *k_plant, *k_corr, foh, k_meas[0],
                         off[c0:c1] @ m_o.T, *k_meas[1:], every, *k_ctrl, *k_valve, f_el,
                         command, rec, row0, F_c, cmd_rec, coef_rec, c0)
        if modal is not None:
            X[c0 + 1:c1 + 1] = buf[1:c1 - c0 + 1] @ v_back
        if not (np.all(np.isfinite(x_k)) and check(X[c1])):
            raise Diverged(c1)
    controller.state = k_ctrl[11].copy()
