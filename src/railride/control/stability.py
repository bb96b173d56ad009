"""Computed stability evidence of a sampled control loop: poles and disk margins.

Poles: the eigenvalues ``z`` of the sampled closed loop (plant and controller, the
semi-active clipping bypassed: :func:`railride.control.controller.closed_loop`) are mapped
to ``s = ln(z) / dt``; each has frequency ``|s| / 2 pi`` and damping ratio
``-Re(s) / |s|``. The loop is stable when no pole grows (every ``|z| < 1``, up to the
round-off of the marginal rolling poles: :data:`UNSTABLE_GROWTH_PER_S`); the least damping
ratio of the poles above :data:`F_RIGID_HZ` says how close it comes.

Disk margins (Seiler, Packard and Gahinet, "An introduction to disk margins", IEEE Control
Systems Magazine 40(5), 2020): the loop is broken at the plant input (the device
commands) and ``python-control``'s ``disk_margins`` gives the balanced (skew 0) multi-loop
margin ``alpha``: the loop stays stable for simultaneous, independent gain and phase
changes of all device channels within the disk of gains ``[(1 - a/2)/(1 + a/2),
(1 + a/2)/(1 - a/2)]``. It is the margin of the *design model*: what the design may lose
before it goes unstable on the model it was made on.

A semi-active device only removes energy: whatever the controller demands, the valve's
coefficient stays in ``[d_min, d_max]`` and ``F v_rel >= 0``. The vehicle is not a passive
system (the creep forces are not), so this is no proof; the evidence is the vehicle with
every device a damper at constant coefficients across ``[d_min, d_max]`` (all must be
stable), beside the linear demand loop.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any, Callable

import numpy as np

from .controller import ControllerMatrices, closed_loop
from .plant import DiscretePlant

F_RIGID_HZ = 0.1
"""Poles below this frequency are the rolling/drift freedoms held by tiny supports in the
linearisation; they count for stability (``|z| < 1``) but not for the least damping ratio."""
UNSTABLE_GROWTH_PER_S = 1e-6
"""A pole with ``Re(s)`` above this [1/s] is unstable (the marginal rolling poles sit at
round-off level, ~1e-7 1/s)."""


@dataclass(frozen=True)
class Pole:
    """One closed-loop pole: frequency [Hz], damping ratio [-], growth rate Re(s) [1/s] and
    the coordinate that dominates its shape."""

    f_hz: float
    damping_ratio: float
    growth_rate_per_s: float
    label: str


@dataclass(frozen=True)
class LoopStability:
    """Poles of a sampled closed loop.

    Attributes
    ----------
    stable : no pole grows (sampled loops: every ``|z| < 1``)
    max_growth_rate_per_s : largest ``Re(s)`` [1/s] (``ln |z| / dt`` of a sampled loop)
    least_damped : pole of the least damping ratio above :data:`F_RIGID_HZ`
    unstable : every pole outside the unit circle
    model : what the loop was closed on (``"3-D linearised"``, ``"design model"``, ...)
    """

    stable: bool
    max_growth_rate_per_s: float
    least_damped: Pole | None
    unstable: tuple[Pole, ...]
    model: str

    def to_dict(self) -> dict[str, Any]:
        return {"stable": self.stable, "max_growth_rate_per_s": self.max_growth_rate_per_s,
                "least_damped": None if self.least_damped is None else asdict(self.least_damped),
                "unstable": [asdict(p) for p in self.unstable], "model": self.model}


@dataclass(frozen=True)
class DiskMargin:
    """Balanced multi-loop disk margin at the device commands of the design model.

    Attributes
    ----------
    alpha : disk size [-] (0: no margin)
    gain_margin_db : the disk's gain range, upper end [dB]
    phase_margin_deg : the disk's phase range [deg]
    """

    alpha: float
    gain_margin_db: float
    phase_margin_deg: float

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


def _pole(s: complex, label: str) -> Pole:
    w = abs(s)
    return Pole(float(w / (2 * math.pi)), float(-s.real / w) if w > 0 else 1.0,
                float(s.real), label)


def _summary(s_poles: np.ndarray, model: str,
             label: Callable[[int], str]) -> LoopStability:
    """Stability record from continuous-equivalent poles ``s`` [1/s]; ``label(j)`` names pole j."""
    growth = s_poles.real
    unstable_j = np.flatnonzero(growth > UNSTABLE_GROWTH_PER_S)
    unstable = tuple(_pole(s_poles[j], label(j)) for j in unstable_j
                     if s_poles[j].imag >= 0)
    least, least_j = None, None
    for j in np.flatnonzero((s_poles.imag >= 0) & np.isfinite(s_poles)):
        p = _pole(s_poles[j], "")
        if p.f_hz < F_RIGID_HZ:
            continue
        if least is None or p.damping_ratio < least.damping_ratio:
            least, least_j = p, j
    if least is not None:
        least = dataclasses.replace(least, label=label(least_j))
    return LoopStability(not unstable, float(np.max(growth)), least, unstable, model)


def loop_stability(plant: DiscretePlant, ctrl: ControllerMatrices | None, model: str,
                   label_of: Callable[[np.ndarray], str] | None = None) -> LoopStability:
    """Poles of ``plant`` closed by ``ctrl`` (clipping bypassed); ``ctrl=None``: the
    plant alone (the loop open, commands zero).

    Parameters
    ----------
    plant
        Sampled plant at the controller's interval.
    ctrl
        Controller matrices, or ``None``.
    model
        Name of the plant for the record.
    label_of
        Maps the plant part of an eigenvector to a name; default ``"state <i>"`` of the
        largest entry.
    """
    s, vec = _loop_poles(plant, ctrl)
    return _summary(s, model, _labeller(vec, plant.Ad.shape[0], label_of))


def _loop_poles(plant: DiscretePlant, ctrl: ControllerMatrices | None
                ) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-equivalent poles ``ln(z) / dt`` [1/s] of the sampled loop and its
    eigenvectors."""
    if ctrl is not None and abs(plant.dt_s - ctrl.dt_s) > 1e-12:
        raise ValueError(f"plant sampled at {plant.dt_s} s, controller at {ctrl.dt_s} s")
    phi = plant.Ad if ctrl is None else closed_loop(plant, ctrl)[0]
    lam, vec = np.linalg.eig(phi)
    nonzero = np.abs(lam) > 1e-300
    s = np.full(lam.shape, -np.inf + 0j)
    s[nonzero] = np.log(lam[nonzero].astype(complex)) / plant.dt_s
    return s, vec


def nearest_poles(plant: DiscretePlant, ctrl: ControllerMatrices, poles: Sequence[Pole],
                  label_of: Callable[[np.ndarray], str] | None = None) -> tuple[Pole, ...]:
    """The poles of ``plant`` closed by ``ctrl`` nearest to given poles of another loop.

    Parameters
    ----------
    plant
        Sampled plant at the controller's interval (for example the design model).
    ctrl
        Controller matrices.
    poles
        Poles of another loop (for example those that grow in the 3-D loop).
    label_of
        Maps the plant part of an eigenvector to a name (see :func:`loop_stability`).

    Returns
    -------
    tuple of Pole
        One per pole given, in its order: the pole of this loop with the upper half-plane
        ``s`` nearest to it in the complex plane [1/s] (so frequency and growth count
        alike); empty if this loop has no oscillatory pole.
    """
    s, vec = _loop_poles(plant, ctrl)
    label = _labeller(vec, plant.Ad.shape[0], label_of)
    cand = np.flatnonzero((s.imag > 0) & np.isfinite(s))
    if not cand.size:
        return ()
    out = []
    for p in poles:
        w = 2 * math.pi * p.f_hz
        target = complex(p.growth_rate_per_s, math.sqrt(max(w * w - p.growth_rate_per_s ** 2,
                                                            0.0)))
        j = cand[int(np.argmin(np.abs(s[cand] - target)))]
        out.append(_pole(s[j], label(j)))
    return tuple(out)


def continuous_stability(A: np.ndarray, model: str, n_plant: int | None = None,
                         label_of: Callable[[np.ndarray], str] | None = None) -> LoopStability:
    """Poles of ``dx/dt = A x`` (for example the vehicle with its devices as dampers)."""
    lam, vec = np.linalg.eig(A)
    n_plant = A.shape[0] if n_plant is None else n_plant
    return _summary(lam.astype(complex), model, _labeller(vec, n_plant, label_of))


def _labeller(vec: np.ndarray, n_plant: int, label_of) -> Callable[[int], str]:
    def label(j: int) -> str:
        v = vec[:, j]
        if np.linalg.norm(v[n_plant:]) > np.linalg.norm(v[:n_plant]):
            return "controller state"
        if label_of is not None:
            return label_of(v[:n_plant])
        return f"state {int(np.argmax(np.abs(v[:n_plant])))}"
    return label


def controller_poles(ctrl: ControllerMatrices) -> tuple[int, float]:
    """Unstable poles of a controller on its own: its linear loop ``A + Bu C`` (clipping
    bypassed), the loop to the plant open.

    Parameters
    ----------
    ctrl
        Controller matrices.

    Returns
    -------
    n_unstable : int
        Poles outside the unit circle, a complex pair counted once (as the poles of
        :func:`loop_stability`).
    max_growth_per_s : float
        Largest ``Re(s) = ln|z| / dt`` over all its poles [1/s] (negative for a stable
        controller; ``-inf`` for a static one).
    """
    a = ctrl.linear_loop()[0]
    if not a.size:
        return 0, float("-inf")
    lam = np.linalg.eigvals(a).astype(complex)
    growth = np.log(np.maximum(np.abs(lam), 1e-300)) / ctrl.dt_s
    return (int(np.sum((growth > UNSTABLE_GROWTH_PER_S) & (lam.imag >= 0))),
            float(growth.max()))


def design_disk_margin(plant: DiscretePlant, ctrl: ControllerMatrices) -> DiskMargin:
    """:func:`disk_margin` as the stability evidence reports it on a design model: 200
    log-spaced frequencies from 0.05 Hz to 0.9 times the Nyquist frequency, resolved near
    the loop's lightly damped poles."""
    nyquist_hz = 0.5 / ctrl.dt_s
    return disk_margin(plant, ctrl, np.logspace(math.log10(0.05),
                                                math.log10(0.9 * nyquist_hz), 200))


RESOLVE_STEPS = (-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0)
"""Frequencies added around each lightly damped closed-loop pole, in half-power
half-widths ``zeta f`` from its damped frequency."""
RESOLVE_DAMPING = 0.1
"""Poles with a damping ratio below this get the added frequencies (a better damped one
is as wide as the default grid's spacing, a few per cent, or wider)."""
BASE_POINTS = 200
"""Log-spaced frequencies over the span at least (besides any grid given)."""
REFINE_POINTS, REFINE_ROUNDS, REFINE_MINIMA = 24, 3, 8
"""Each of the smallest local minima found is refined on this many points between its
neighbours, this many rounds."""


def _pole_frequencies(plant: DiscretePlant, ctrl: ControllerMatrices, lo: float,
                      hi: float) -> np.ndarray:
    """Frequencies [Hz] in [lo, hi] around every lightly damped pole of the sampled loop."""
    lam = np.linalg.eigvals(closed_loop(plant, ctrl)[0]).astype(complex)
    lam = lam[(np.abs(lam) > 1e-300) & (lam.imag > 0)]
    s = np.log(lam) / plant.dt_s
    s = s[-s.real < RESOLVE_DAMPING * np.abs(s)]
    f0 = np.abs(s) / (2 * math.pi)
    fd = s.imag / (2 * math.pi)
    width = np.maximum(-s.real / (2 * math.pi), 1e-6 * f0)     # zeta f0 [Hz]
    f = (fd[:, None] + np.asarray(RESOLVE_STEPS)[None, :] * width[:, None]).ravel()
    return f[(f >= lo) & (f <= hi)]


def disk_margin(plant: DiscretePlant, ctrl: ControllerMatrices,
                f_hz: np.ndarray | None = None) -> DiskMargin:
    """Balanced disk margin of ``ctrl`` on ``plant``, loop broken at the device commands.

    The controller's commands feed the plant's ``cmd`` inputs with positive sign
    (``u = K y``), so the loop transfer in python-control's negative-feedback convention is
    ``L = -K P`` at the plant input. Evaluated on ``f_hz`` [Hz] (default 200 log-spaced
    frequencies from 0.05 Hz to just below the Nyquist frequency, :data:`BASE_POINTS` at
    least over the span given), on points around every lightly damped pole of the closed
    loop within that span (:data:`RESOLVE_STEPS`), refined around the smallest local minima
    of the cheap bound 1/sigma_max and then around the smallest margin
    (:data:`REFINE_POINTS`). This is a search, not a guarantee: a dip narrower than the
    points and away from both is still missed. A grid alone misses narrow dips: on the
    FE-matched model the active-primary LQG design at filter noise 1e-2 read 0.60 on 200
    log-spaced points, where 20 000 give 0.236, and the semi-active-primary one at 1e-8
    read 0.17 where they give 0.004 (at 9.9 Hz, with no lightly damped pole near; python
    benchmarks/disk_margin_resolution.py); tested against a dense scan.
    """
    import control as ct

    dt = plant.dt_s
    Ca, _ = plant.rows(ctrl.sensor_names)    # the track feedthrough is outside the loop
    n_u = plant.Bu.shape[1]
    P = ct.ss(plant.Ad, plant.Bu, Ca, np.zeros((Ca.shape[0], n_u)), dt)
    Ak, Bk, Ck, Dk = ctrl.linear_loop()
    K = ct.ss(Ak, Bk, Ck, Dk, dt) if Ak.size else ct.ss([], [], [], Dk, dt)
    L = -K * P
    if f_hz is None:
        f_hz = np.logspace(math.log10(0.05), math.log10(0.45 / dt), BASE_POINTS)
    f = np.asarray(f_hz, dtype=float)
    lo, hi = float(f.min()), float(f.max())
    f = np.unique(np.concatenate([f, np.logspace(math.log10(lo), math.log10(hi), BASE_POINTS),
                                  _pole_frequencies(plant, ctrl, lo, hi)]))
    n = L.ninputs
    balanced = ct.ss([], [], [], np.eye(n), dt).feedback(L) - 0.5 * np.eye(n)  # (S - T)/2

    def response(freqs: np.ndarray) -> np.ndarray:
        mag, phase, _ = balanced.frequency_response(2 * math.pi * freqs)
        return np.moveaxis(np.reshape(mag * np.exp(1j * phase), (n, n, -1)), 2, 0)

    m = response(f)
    bound = 1.0 / np.linalg.svd(m, compute_uv=False)[:, 0]    # <= the margin, cheap

    def with_points(local: np.ndarray):
        ml = response(local)
        ff = np.concatenate([f, local])
        mm = np.concatenate([m, ml])
        bb = np.concatenate([bound, 1.0 / np.linalg.svd(ml, compute_uv=False)[:, 0]])
        ff, keep = np.unique(ff, return_index=True)          # sorted by frequency
        return ff, mm[keep], bb[keep]

    def around(i: int) -> np.ndarray:
        return np.linspace(f[max(i - 1, 0)], f[min(i + 1, len(f) - 1)], REFINE_POINTS)

    for _ in range(REFINE_ROUNDS):       # the narrow dips of a lightly damped loop
        interior = np.r_[True, bound[1:-1] <= np.minimum(bound[:-2], bound[2:]), True]
        minima = np.flatnonzero(interior)
        minima = minima[np.argsort(bound[minima])][:REFINE_MINIMA]
        f, m, bound = with_points(np.concatenate([around(i) for i in minima]))
    alpha, at = _multiloop_margin(m, bound)
    for _ in range(REFINE_ROUNDS):       # and around the smallest value of the margin itself
        f_at = f[at]
        f, m, bound = with_points(around(at))
        alpha, at = _multiloop_margin(m, bound)
        if f[at] == f_at:
            break
    return DiskMargin(alpha, _disk_gain_db(alpha), _disk_phase_deg(alpha))


def _multiloop_margin(m: np.ndarray, bound: np.ndarray) -> tuple[float, int]:
    """min over the frequencies of ``1 / mu(m)`` for one complex scalar uncertainty per
    loop (SLICOT AB13MD's upper bound of mu, as python-control's ``disk_margins``), and
    the index where it is reached. ``bound = 1 / sigma_max(m)`` is a lower bound of each
    term (mu <= sigma_max for any block structure): the frequencies are taken in
    increasing order of the bound, and those whose bound is not below the smallest margin
    found cannot change it."""
    from slycot import ab13md

    n = m.shape[1]
    best, at = math.inf, int(np.argmin(bound))
    for i in np.argsort(bound):
        if bound[i] >= best:
            break
        if n == 1:
            value = float(1.0 / abs(m[i, 0, 0]))
        else:
            value = float(1.0 / ab13md(m[i], np.ones(n, dtype=int),
                                       2 * np.ones(n, dtype=int))[0])
        if value < best:
            best, at = value, int(i)
    return best, at


def _disk_gain_db(alpha: float) -> float:
    """Upper end of the balanced disk's gain range, ``(1 + a/2) / (1 - a/2)`` [dB]."""
    return 20 * math.log10((1 + alpha / 2) / (1 - alpha / 2)) if alpha < 2 else math.inf


def _disk_phase_deg(alpha: float) -> float:
    """The balanced disk's phase range [deg]: ``2 atan(a / 2)`` (as python-control's)."""
    return math.degrees(2 * math.atan(alpha / 2))
