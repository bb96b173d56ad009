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
  its input and runs the valve itself in the loop: the force is ``F = c vrel`` at every
  sample and linear in between (first-order hold), the end force of an interval solved
  with the velocity it ends with (a small linear solve per step, see
  :func:`railride.control.semi_active_loop._batch_loop`), with
  ``c[k+1] = a c[k] + (1 - a) c_dem[k]`` (exact ZOH of the valve lag, ``a = exp(-dt /
  T_r)``, ``c`` in ``[d_min, d_max]``). Hence ``F vrel = c vrel^2 >= 0`` at every sample,
  a damper of any coefficient decays (holding ``c[k] vrel[k]`` over the interval, an
  explicit step, grows for a coefficient large against a light mass), and the loop
  converges at second order in the interval to the continuous damper. The force
  reaches the accelerations directly (feed-through ``Du``), so the accelerations the
  controller reads at sample k include the force acting there. The controller and its
  *design* model are unchanged (an LQG observer still assumes a lag on the Eq. 9 target
  force it is fed); only the simulated device differs.

Both paths give the same result for a linear case (checked by the tests). The batched
loop and the valve plant are in :mod:`railride.control.semi_active_loop`.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import Any, Iterator, Sequence

import numpy as np
from scipy.signal import lfilter

from ..errors import InputError
from ..ninedof.run import UNITS as NINEDOF_UNITS
from ..results import SimulationResult, package_versions
from ._threads import blas_threads
from .controller import ControllerMatrices, DesignError, closed_loop
from .plant import ControlPlant, DiscretePlant
from .semi_active_loop import _batch_loop, _Trace


@dataclass(frozen=True)
class ClosedLoopCase:
    """One closed-loop run: a plant, its discrete controller and labels for the record."""

    plant: ControlPlant
    controller: ControllerMatrices
    labels: dict[str, Any] = field(default_factory=dict, compare=False)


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
                                  "exact sampled 9-DOF plant (FOH track; applied forces "
                                  "c vrel at the samples, FOH between, the end force "
                                  "implicit), valve lag exact ZOH; ")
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
