"""Gamma search of the H-infinity design: sb10ad trials, their verification, bisection.

Every sb10ad(job=4) trial is classified (:class:`Trial`):

* ``feasible``: our own closed loop of P and K is stable and its H-infinity norm (ab13dd;
  for the final controller also the grid peak) is <= gamma (1 + 1e-3);
* ``infeasible``: sb10ad reports gamma too small (info 6), or it returned a controller
  whose loop is stable but misses gamma;
* ``failed``: any other sb10ad error (e.g. info 12, "a stabilizing controller cannot be
  found"), a non-finite controller, or a loop that is unstable by our check. This says
  nothing about gamma.

Feasibility is monotone in gamma, so a trial that does not succeed at a gamma above one
already shown feasible is counted as failed, never as infeasible. A failed trial is retried
at a slightly larger gamma (``HinfSettings.retries``, ``retry_step``); in the bracket search
upwards a failure sets no lower bound; in the bisection a failure that persists is taken as
a provisional lower end (so the search ends), and the record says whether the final lower
bound was shown infeasible (:class:`Synthesis`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import control as ct
import numpy as np

from .controller import DesignError
from .hinf_plant import GeneralisedPlant, _parts, check_rank_conditions

FEASIBLE, INFEASIBLE, FAILED = "feasible", "infeasible", "failed"


@dataclass(frozen=True)
class HinfSettings:
    """Synthesis settings (see :mod:`railride.control.hinf`).

    Attributes
    ----------
    gamma_factor : design gamma / optimal gamma [-], >= 1
    gamma_rtol : relative accuracy of the bisection on gamma_opt [-]
    bracket_factor : step of the bracket search around the first guess [-], > 1
    max_calls : most sb10ad calls per design
    time_limit_s : hang guard, most wall time per design [s] (not a design knob)
    order : controller order after balanced truncation (None: full order)
    retries : retries of a failed sb10ad trial, each at gamma (1 + retry_step)^k
    retry_step : relative gamma step of a retry [-]
    """

    gamma_factor: float = 1.5
    gamma_rtol: float = 0.05
    bracket_factor: float = 1.15
    max_calls: int = 60
    time_limit_s: float = 600.0
    order: int | None = 30
    retries: int = 1
    retry_step: float = 0.01


def _closed_loop(gp: GeneralisedPlant, Ak, Bk, Ck, Dk) -> ct.StateSpace:
    """Our own closed loop of P and K (u = K y), independent of sb10ad's."""
    A, B1, B2, C1, C2, D11, D12, D21, _ = _parts(gp)
    Acl = np.block([[A + B2 @ Dk @ C2, B2 @ Ck], [Bk @ C2, Ak]])
    Bcl = np.vstack([B1 + B2 @ Dk @ D21, Bk @ D21])
    Ccl = np.hstack([C1 + D12 @ Dk @ C2, D12 @ Ck])
    Dcl = D11 + D12 @ Dk @ D21
    return ct.ss(Acl, Bcl, Ccl, Dcl)


#: Frequency grid of the peak check [Hz] (refined at lightly damped poles, see peak_gain).
GRID_HZ = np.geomspace(1e-4, 1e4, 640)


def peak_gain(cl: ct.StateSpace) -> tuple[float, float]:
    """(max over a frequency grid of the largest singular value, its frequency [Hz]).

    The grid is :data:`GRID_HZ` plus 13 points around every closed-loop pole with damping
    below 0.3 (where narrow peaks hide). Evaluated by python-control (slycot ``tb05ad``,
    Hessenberg form), which stays accurate where the loop's eigenvectors are nearly
    defective (repeated weight poles).
    """
    lam = np.linalg.eigvals(cl.A)
    light = lam[(lam.imag > 0) & (-lam.real < 0.3 * np.abs(lam))]
    extra = [l.imag / (2 * math.pi) * (1 + np.linspace(-3, 3, 13) * (-l.real / abs(l)))
             for l in light]
    f = np.unique(np.concatenate([GRID_HZ] + extra))
    f = f[f > 0]
    H = np.moveaxis(np.asarray(cl(2j * math.pi * f)).reshape(cl.noutputs, cl.ninputs, -1),
                    -1, 0)
    sv = np.linalg.svd(H, compute_uv=False)[:, 0]
    k = int(np.argmax(sv))
    return float(sv[k]), float(f[k])


def hinf_norm(cl: ct.StateSpace, tol: float = 1e-4) -> float:
    """H-infinity norm of a stable system (slycot ``ab13dd``, as python-control's
    ``norm``), to relative accuracy ``tol`` (the checks compare it with gamma (1 + 1e-3)).

    ``ab13dd``'s QR/QZ iteration can fail to converge on a closed loop of about 150 states
    (seen on the beam model's active-secondary design at SF 1, depending on round-off).
    Then it is tried again on the realisation balanced by ``scipy.linalg.matrix_balance``
    (the same system), and without ``ab13dd``'s own scaling; ``nan`` if every attempt
    fails, and the caller treats the trial as failed rather than crashing the design.
    """
    from scipy.linalg import matrix_balance
    from slycot import ab13dd
    from slycot.exceptions import SlycotError

    a, b, c, d = (np.asarray(M, dtype=float) for M in (cl.A, cl.B, cl.C, cl.D))
    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    if n == 0:
        return float(np.linalg.svd(d, compute_uv=False)[0])
    if not cl.isctime():
        raise ValueError("hinf_norm: expected a continuous-time system")
    a_bal, (scale, _) = matrix_balance(a, permute=False, separate=True)
    balanced = (a_bal, b / scale[:, None], c * scale[None, :])   # D^-1 A D, D^-1 B, C D
    jobd = "Z" if not np.any(d) else "D"
    for (aa, bb, cc), equil in (((a, b, c), "S"), (balanced, "S"), (balanced, "N")):
        try:
            gpeak, _ = ab13dd("C", "I", equil, jobd, n, m, p, aa, np.eye(n), bb, cc, d, tol)
            return float(gpeak)
        except (SlycotError, ArithmeticError, np.linalg.LinAlgError):
            continue
    return math.nan


@dataclass(frozen=True)
class Trial:
    """One sb10ad(job=4) trial at ``gamma`` (module docstring).

    Attributes
    ----------
    gamma : gamma of the trial [-]
    status : ``"feasible"``, ``"infeasible"`` or ``"failed"``
    reason : why it is not feasible (empty if it is)
    K : (Ak, Bk, Ck, Dk) of a feasible trial (units of the plant's force unit), else None
    norm, peak : closed-loop H-infinity norm and grid peak [-] (nan where not computed)
    """

    gamma: float
    status: str
    reason: str = ""
    K: tuple | None = None
    norm: float = math.nan
    peak: float = math.nan

    @property
    def feasible(self) -> bool:
        return self.status == FEASIBLE


def _try(gp: GeneralisedPlant, gamma: float, final: bool = False) -> Trial:
    """sb10ad(job=4) at gamma, classified by our own closed loop (module docstring);
    with ``final`` the grid peak is checked too."""
    from slycot import sb10ad
    from slycot.exceptions import SlycotError

    P = gp.P
    try:
        out = sb10ad(P.nstates, P.ninputs, P.noutputs, gp.n_controls, gp.n_measurements,
                     gamma, P.A, P.B, P.C, P.D, job=4)
    except SlycotError as exc:
        info = getattr(exc, "info", None)
        if info == 6:
            return Trial(gamma, INFEASIBLE, "sb10ad: gamma too small (info 6)")
        return Trial(gamma, FAILED, f"sb10ad info {info}")
    except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
        return Trial(gamma, FAILED, f"sb10ad: {type(exc).__name__}")
    K = tuple(np.asarray(M, dtype=float) for M in out[1:5])
    if not all(np.all(np.isfinite(M)) for M in K):
        return Trial(gamma, FAILED, "non-finite controller")
    cl = _closed_loop(gp, *K)
    if np.linalg.eigvals(cl.A).real.max() >= 0:
        return Trial(gamma, FAILED, "closed loop unstable")
    norm = hinf_norm(cl)
    if not math.isfinite(norm):
        return Trial(gamma, FAILED, "norm not computed (ab13dd) or not finite")
    if norm > gamma * (1 + 1e-3):
        return Trial(gamma, INFEASIBLE, f"norm {norm:.4g} > gamma", norm=norm)
    peak = peak_gain(cl)[0] if final else norm
    if peak > gamma * (1 + 1e-3):
        return Trial(gamma, INFEASIBLE, f"grid peak {peak:.4g} > gamma", norm=norm, peak=peak)
    return Trial(gamma, FEASIBLE, "", K, norm, peak)


@dataclass(frozen=True)
class Synthesis:
    """Result of :func:`synthesize`.

    Attributes
    ----------
    Ak, Bk, Ck, Dk : continuous controller (u = K y, u in the plant's force unit)
    gamma_opt : least gamma shown feasible by the bisection [-]
    gamma : gamma of the controller (``gamma_factor * gamma_opt``, or slightly above it
        after a retry) [-]
    norm : achieved closed-loop H-infinity norm (ab13dd) [-]
    peak : achieved peak gain on the frequency grid (the norm when the grid check is left
        to the reduced controller) [-]
    calls : sb10ad calls
    failures : calls classed ``failed`` (numerical; no statement about gamma)
    infeasible : calls classed ``infeasible``
    gamma_lower : the bisection's lower end [-]
    lower_verified : whether ``gamma_lower`` was shown infeasible (else it is the gamma of
        a persistent failure)
    time_s : wall time [s]
    trials : (gamma, status, reason) of every call, in order
    """

    Ak: np.ndarray
    Bk: np.ndarray
    Ck: np.ndarray
    Dk: np.ndarray
    gamma_opt: float
    gamma: float
    norm: float
    peak: float
    calls: int
    failures: int
    infeasible: int
    gamma_lower: float
    lower_verified: bool
    time_s: float
    trials: tuple = ()

    def to_dict(self) -> dict:
        """The record without the controller matrices."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name not in ("Ak", "Bk", "Ck", "Dk")}


def synthesize(gp: GeneralisedPlant, settings: HinfSettings = HinfSettings(),
               gamma_guess: float = 0.01, what: str = "H-infinity design",
               reduce_next: bool = False) -> Synthesis:
    """Bisection for gamma_opt, then the controller at ``gamma_factor * gamma_opt``
    (grid-checked unless ``reduce_next``, when the reduced controller is checked instead).

    Raises
    ------
    DesignError
        Rank conditions violated, call or time bound reached, no feasible gamma, or the
        final controller failed verification after its retries.
    """
    check_rank_conditions(gp, what)
    t0 = time.perf_counter()
    log: list[Trial] = []
    hi: Trial | None = None                     # least gamma shown feasible

    def attempt(g: float, final: bool = False) -> Trial:
        if len(log) >= settings.max_calls or time.perf_counter() - t0 > settings.time_limit_s:
            raise DesignError(f"{what}: no gamma bracket within {settings.max_calls} sb10ad "
                              f"calls / {settings.time_limit_s:g} s "
                              f"({sum(t.status == FAILED for t in log)} failed); "
                              "design refused")
        t = _try(gp, g, final)
        if not t.feasible and hi is not None and g >= hi.gamma:   # monotone in gamma
            t = dataclasses.replace(t, status=FAILED,
                                    reason=f"{t.reason} above feasible {hi.gamma:.4g}")
        log.append(t)
        return t

    def probe(g: float, final: bool = False) -> Trial:
        t = attempt(g, final)
        for k in range(1, settings.retries + 1):
            g_k = g * (1 + settings.retry_step) ** k
            if t.status != FAILED or (hi is not None and not final and g_k >= hi.gamma):
                break
            t = attempt(g_k, final)
        return t

    # Bracket: steps grow geometrically (f, f^2, f^4, ...) from the guess, so a good guess
    # costs two calls and a poor one only a few more.
    step = settings.bracket_factor
    lo, lo_verified = 0.0, False
    t = probe(float(gamma_guess))
    if t.feasible:
        hi = t
        while True:
            t = probe(hi.gamma / step)
            if not t.feasible:
                lo, lo_verified = t.gamma, t.status == INFEASIBLE
                break
            hi, step = t, step * step
            if hi.gamma < 1e-12:
                raise DesignError(f"{what}: gamma has no positive lower bound; check weights")
    else:
        first = t
        if t.status == INFEASIBLE:
            lo, lo_verified = t.gamma, True
        g = float(gamma_guess) * step
        while True:
            t = probe(g)
            if t.feasible:
                hi = t
                break
            if t.status == INFEASIBLE:          # a failure sets no lower bound
                lo, lo_verified = t.gamma, True
            step *= step
            g *= step
            if g > 1e12:
                raise DesignError(f"{what}: no stabilising controller meets any gamma "
                                  f"<= 1e12 ({sum(x.status == FAILED for x in log)} of "
                                  f"{len(log)} sb10ad calls failed numerically); "
                                  "infeasible design")
        if lo == 0.0:                           # only failures below: provisional lower end
            lo = first.gamma
    while hi.gamma / lo > 1 + settings.gamma_rtol:
        t = probe(math.sqrt(hi.gamma * lo))
        if t.feasible:
            hi = t
        else:
            lo, lo_verified = t.gamma, t.status == INFEASIBLE
    gamma = settings.gamma_factor * hi.gamma
    res = probe(gamma, final=not reduce_next)
    if not res.feasible:
        raise DesignError(f"{what}: the controller at gamma = {gamma:.4g} "
                          f"({settings.gamma_factor:g} x optimum) failed verification "
                          f"({res.reason})")
    return Synthesis(*res.K, hi.gamma, res.gamma, float(res.norm), float(res.peak), len(log),
                     sum(x.status == FAILED for x in log),
                     sum(x.status == INFEASIBLE for x in log), lo, lo_verified,
                     time.perf_counter() - t0,
                     tuple((x.gamma, x.status, x.reason) for x in log))
