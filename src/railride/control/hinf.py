"""H-infinity controller of the seed's Section 3.2 (Eqs. 18-21, Fig. 8) for a scheme.

Generalised plant of Fig. 8 (its inputs and outputs: :mod:`railride.control.hinf_plant`).

The plant is the scheme's design model (:meth:`railride.control.plant.ControlPlant.design_model`:
bogie pitch cut from the secondary stage only where that is exact) with the device lag
(:class:`railride.control.plant.ControlPlant`); weights are in
:mod:`railride.control.weights`.

Synthesis (slycot ``sb10ad``, the routine behind ``ct.hinfsyn``): ``ct.hinfsyn`` scans gamma
from 1e100 down and took ~20 s per design here, and it can report a gamma the loop does
not meet (docs/pitfalls.md). Instead:

1. the rank conditions are checked first (D12 full column rank, D21 full row rank, no
   imaginary-axis zeros of P12 and P21), so ``sb10ad`` is never called on a problem it
   would spin on;
2. ``gamma_opt`` is found by a log-bisection with ``sb10ad(job=4)`` (one suboptimal
   synthesis per trial, :mod:`railride.control.hinf_search`); a trial counts as feasible
   only if our own closed loop of P and K is stable and its norm is <= gamma, and a
   numerical failure of sb10ad is told apart from an infeasible gamma (retried, never
   taken as a bound above a feasible gamma, counted in the record). P is built with the
   forces in kN and balanced (:mod:`railride.control.hinf_plant`); the controller
   returned acts on N. The number of calls is bounded
   (``max_calls``, which decides the outcome); the wall time only guards against a hang
   (``time_limit_s``, far above what 60 calls take on a loaded machine, so the result does
   not depend on the machine's load);
3. **gamma rule**: the controller used is the one at ``gamma = gamma_factor * gamma_opt``
   (1.5 by default). Near-optimal controllers were themselves unstable here and worse in
   RMS; 1.5-2 x the optimum gave stable controllers with better RMS (docs/pitfalls.md, confirmed by
   the tests: the controller at 1.5 x is stable);
4. optional balanced truncation (``ct.balred``) to ``order`` states, kept only if the
   reduced loop is still stable with norm and grid peak <= gamma and its sampled loop on
   the full 9-DOF plant is stable (else the full controller is used, and the record's
   ``reduction_refused`` says why). The controller used is always checked on the grid;
   the full-order one also by its exact norm;
5. exact ZOH discretisation at the controller rate and a stability check of the sampled
   loop on the full 9-DOF plant (:func:`railride.control.controller.check_stable`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import asdict

import control as ct
import numpy as np

from ._threads import blas_threads
from .controller import ControllerMatrices, DesignError, check_stable, discretise_zoh
from .hinf_plant import (FORCE_UNIT_N, GeneralisedPlant, balanced, check_rank_conditions,
                         conditioning, controller_in_newtons, generalised_plant, with_sf)
from .hinf_search import (FAILED, FEASIBLE, GRID_HZ, INFEASIBLE, HinfSettings, Synthesis,
                          Trial, _closed_loop, _try, hinf_norm, peak_gain, synthesize)
from .plant import CAR_BODY_ACCELERATIONS, ControlPlant
from .weights import HinfWeights

__all__ = ["FORCE_UNIT_N", "GeneralisedPlant", "balanced", "check_rank_conditions",
           "conditioning", "controller_in_newtons", "generalised_plant", "with_sf", "FAILED",
           "FEASIBLE", "GRID_HZ", "INFEASIBLE", "HinfSettings", "Synthesis", "Trial",
           "_closed_loop", "_try", "hinf_norm", "peak_gain", "synthesize", "design_hinf"]


def design_hinf(plant: ControlPlant, sf: float, fs_hz: float, weights: HinfWeights,
                settings: HinfSettings = HinfSettings(),
                gamma_guess: float = 0.01,
                base: GeneralisedPlant | None = None) -> ControllerMatrices:
    """Design the discrete H-infinity controller of a scheme at scaling factor ``sf``.

    Parameters
    ----------
    plant
        Scheme plant (lag; semi-active law, applied at the controller output).
    sf
        Scaling factor SF_Hinf on W_acc [-].
    fs_hz
        Controller rate [Hz].
    weights
        The H-infinity weights.
    settings
        Gamma rule, bounds and order reduction.
    gamma_guess
        Start of the gamma bracket search (e.g. the optimum of a neighbouring design).
    base
        ``generalised_plant(plant, 1.0, weights)`` if already built (a sweep over SF
        reuses it: SF only scales rows).

    Returns
    -------
    ControllerMatrices
        Measurements ``acc_front, acc_centre, acc_rear`` (plus ``vrel`` for semi-active
        schemes); ``info`` records gamma_opt, gamma, the achieved peak, orders and timing.

    Raises
    ------
    DesignError
        Rank conditions violated, no feasible gamma, bounds exceeded, unstable loop.
    """
    with blas_threads(1):
        return _design_hinf(plant, sf, fs_hz, weights, settings, gamma_guess, base)


def _design_hinf(plant, sf, fs_hz, weights, settings, gamma_guess, base) -> ControllerMatrices:
    what = f"H-infinity design for {plant.scheme} at SF = {sf:g}"
    if not (math.isfinite(sf) and sf > 0):
        raise DesignError(f"{what}: expected a positive scaling factor")
    if not settings.gamma_factor >= 1:
        raise DesignError(f"{what}: gamma_factor = {settings.gamma_factor!r}, expected >= 1")
    gp = with_sf(base, sf) if base is not None else generalised_plant(plant, sf, weights)
    want_reduced = settings.order is not None and settings.order < gp.P.nstates
    syn = synthesize(gp, settings, gamma_guess, what, reduce_next=want_reduced)
    Ak, Bk, Ck, Dk = syn.Ak, syn.Bk, syn.Ck, syn.Dk
    full_order = Ak.shape[0]
    reduced = None
    if want_reduced:
        reduced = _reduce(gp, Ak, Bk, Ck, Dk, settings.order, syn.gamma)
    if reduced is not None:
        Ak, Bk, Ck, peak_used = reduced
    elif want_reduced:              # the reduction failed: grid check of the full order
        peak_used = peak_gain(_closed_loop(gp, Ak, Bk, Ck, Dk))[0]
        if peak_used > syn.gamma * (1 + 1e-3):
            raise DesignError(f"{what}: grid peak {peak_used:.4g} exceeds gamma "
                              f"{syn.gamma:.4g}")
    else:
        peak_used = syn.peak
    ctrl_poles = np.linalg.eigvals(Ak)
    info = {
        "type": "hinf", "sf": float(sf), "gamma_opt": syn.gamma_opt, "gamma": syn.gamma,
        "gamma_factor": settings.gamma_factor, "norm_full_order": syn.norm,
        "peak": peak_used, "plant_order": gp.P.nstates, "full_order": full_order,
        "order": Ak.shape[0], "reduced": reduced is not None,
        "controller_stable": bool(ctrl_poles.real.max() < 0),
        "sb10ad_calls": syn.calls, "sb10ad_failures": syn.failures,
        "sb10ad_infeasible": syn.infeasible, "gamma_lower": syn.gamma_lower,
        "gamma_lower_verified": syn.lower_verified, "force_unit_n": gp.force_unit_n,
        "synthesis_time_s": syn.time_s,
        "settings": asdict(settings), "weights": weights.to_dict(),
    }
    if want_reduced and reduced is None:
        info["reduction_refused"] = "truncated loop failed its continuous checks"
    sampled_plant = plant.discretise(1.0 / fs_hz)
    trial = _sampled(plant, Ak, Bk, *controller_in_newtons(gp, Ck, Dk), fs_hz)
    if reduced is not None:
        try:
            info["spectral_radius"] = check_stable(sampled_plant, trial, what)
        except DesignError:       # truncation passed the continuous checks, not the sampled
            reduced = None        # loop: use the full-order controller (checked below)
            Ak, Bk, Ck = syn.Ak, syn.Bk, syn.Ck
            peak_full = peak_gain(_closed_loop(gp, Ak, Bk, Ck, Dk))[0]
            if peak_full > syn.gamma * (1 + 1e-3):
                raise DesignError(f"{what}: grid peak {peak_full:.4g} exceeds gamma "
                                  f"{syn.gamma:.4g}") from None
            trial = _sampled(plant, Ak, Bk, *controller_in_newtons(gp, Ck, Dk), fs_hz)
            info.update(order=Ak.shape[0], reduced=False, peak=peak_full,
                        reduction_refused="sampled loop unstable",
                        controller_stable=bool(np.linalg.eigvals(Ak).real.max() < 0))
    if reduced is None:
        info["spectral_radius"] = check_stable(sampled_plant, trial, what)
    return dataclasses.replace(trial, info=info)   # the record complete before it is frozen


def _sampled(plant: ControlPlant, Ak, Bk, Ck, Dk, fs_hz: float) -> ControllerMatrices:
    """The controller (Ak, Bk) with outputs (Ck, Dk) in N, ZOH-sampled at ``fs_hz``."""
    Phi, Gam = discretise_zoh(Ak, Bk, 1.0 / fs_hz)
    return ControllerMatrices(Phi, Gam, np.zeros((Ak.shape[0], plant.n_devices)), Ck, Dk,
                              1.0 / fs_hz, CAR_BODY_ACCELERATIONS, plant.devices,
                              plant.semi_active, {})


def _reduce(gp: GeneralisedPlant, Ak, Bk, Ck, Dk, order: int, gamma: float):
    """Balanced truncation of K to ``order``; (Ak, Bk, Ck, peak) or None if it fails."""
    try:
        Kr = ct.balred(ct.ss(Ak, Bk, Ck, Dk), order, method="truncate")
    except Exception:  # noqa: BLE001 - slycot raises several types; fall back to full order
        return None
    cl = _closed_loop(gp, Kr.A, Kr.B, Kr.C, Dk)
    if np.linalg.eigvals(cl.A).real.max() >= 0:
        return None
    peak, _ = peak_gain(cl)
    norm = hinf_norm(cl)
    if peak > gamma * (1 + 1e-3) or not norm <= gamma * (1 + 1e-3):   # nan: unverified
        return None
    return Kr.A, Kr.B, Kr.C, peak
