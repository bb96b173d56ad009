"""What the semi-active device costs a scheme's design, measured on its design model.

A semi-active scheme runs a linear design whose reference force ``r`` the device can only
follow where a damper can give it: ``r v_rel >= 0`` and ``d_min |v_rel| <= |r| <=
d_max |v_rel|`` (seed Eq. 9, "An examination of alternative schemes for active and
semi-active control of vertical car-body vibration to improve ride comfort"). Where the
design asks the device to push, the valve gives ``d_min v_rel`` instead. How much of the
design's effect survives is therefore a property of the design and of the vehicle, and it
can be measured without the 3-D model: :func:`device_cost` runs one design on the 9-DOF
design model five ways on the same track record,

``linear``
    the design's own loop, the device an ideal force element with the same first-order lag
    (the loop the synthesis optimised; for a design about a nominal damper ``c0``, that
    damper in the plant and the correction through the lag,
    :func:`railride.control.semi_active_design.designed_loop`);
``valve``
    the scheme as it runs: the law and the valve (coefficient lag, ``F = c v_rel``);
``valve, 3 d_max``
    the valve with ``d_max`` three times larger: what the upper limit costs;
``valve, no d_min``
    the valve with ``d_min`` at 1 N s/m: what the lower limit costs;
``valve, both``
    both limits relaxed together;

and reports, for the linear loop, the share of samples and of device power ``|F v_rel|``
in which its device pushes (``F v_rel < 0``): the part of the design no damper can give;
and the share of its power where it dissipates more than ``d_max |v_rel|`` allows. The
difference between ``linear`` and ``valve`` is the cost of the device (limits, pushing and
the valve's coefficient lag together); how much relaxing the limits recovers says how
much of it is theirs.

``python tools/semi_active_limits.py`` runs it over the semi-active schemes, controllers,
rules and SF levels and prints the table.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..comfort.ride import RideMetrics, ride_metrics
from ..control import ClosedLoopCase, ControlPlant, ControllerMatrices, iter_closed_loop
from ..control.semi_active_design import designed_loop, nominal_damper_of
from ..control.stability import controller_poles
from ..control.weights import HINF_NOISE_FACTOR, TABLE2_LEVEL
from ..errors import DesignError, InputError
from ..ninedof.run import simulate_passive
from ..results import SimulationResult
from ..schemes import stage_of
from ..track import WheelInputs
from ..vehicle import Vehicle
from .scheme_controller import design_scheme_controller

#: The five ways a design runs (module docstring), in the order of :attr:`DeviceCost.runs`.
RUNS = ("linear", "valve", "valve, 3 d_max", "valve, no d_min", "valve, both")

RELAXED_D_MAX = 3.0         # factor on d_max in "valve, 3 d_max" and "valve, both"
RELAXED_D_MIN = 1.0         # N s/m: d_min in "valve, no d_min" and "valve, both"
_DESIGN_KEYS = ("nominal_damping_ns_per_m", "gamma_opt", "gamma", "order", "full_order",
                "spectral_radius", "controller_stable")
#: A run whose car-body acceleration exceeds this anywhere [m/s^2] (about 10 g) has diverged.
DIVERGED_ACC = 100.0


@dataclass(frozen=True)
class RunFigures:
    """Ride figures of one run against the passive car on the same record.

    Attributes
    ----------
    rms_wk : Wk-weighted RMS acceleration at front / centre / rear [m/s^2]
    rms_band : 8.5-9.5 Hz band RMS at the same points [m/s^2]
    change_wk, change_band : relative change against the passive car (-0.3: 30 % less)
    peak_force_n : largest device force [N] (for a design about a nominal damper, its
        linear run's force includes the damper's ``c0 v_rel``)
    """

    rms_wk: dict[str, float]
    rms_band: dict[str, float]
    change_wk: dict[str, float]
    change_band: dict[str, float]
    peak_force_n: float

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready record."""
        return dataclasses.asdict(self)


def _finite_or_none(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


@dataclass(frozen=True)
class DeviceCost:
    """One semi-active design on its design model (module docstring).

    Attributes
    ----------
    scheme, controller, sf, rule, carbody : the design (scheme, ``"hinf"``/``"lqg"``,
        scaling factor, semi-active design rule, design model's car body)
    runs : run name (:data:`RUNS`) -> :class:`RunFigures`, or ``None`` for a run that
        failed (its reason in ``failures``)
    design : the design's own record (nominal damper ``c0`` [N s/m], gamma, order, the
        H-infinity force-weight level ``actuator_level_per_n`` [1/N], the controller's
        own unstable poles ``controller_unstable_poles`` and largest growth rate
        ``controller_growth_per_s`` [1/s], :func:`railride.control.stability.
        controller_poles`, ...)
    failures : run name -> why it has no figures: ``"unstable"`` (the sampled linear loop
        has a pole outside the unit circle; not simulated) or ``"diverged"`` (the record
        is not finite or exceeds :data:`DIVERGED_ACC`)
    pushing_sample_share : share of samples in which the linear loop's device pushes
        (``F v_rel < 0``), largest over the devices
    pushing_power_share : share of the linear loop's device power ``sum |F v_rel|`` that
        is pushing power, largest over the devices
    over_d_max_power_share : share of the same power that the linear loop's device
        dissipates beyond what the valve can (``(|F| - d_max |v_rel|) |v_rel|`` where
        positive and ``F v_rel > 0``), largest over the devices
    passive_rms_wk, passive_rms_band : the passive car's Wk and 8.5-9.5 Hz band RMS on the
        same record, front / centre / rear [m/s^2] (their squared ratio at the centre is
        the share of the centre's weighted variance that lies in the 8.5-9.5 Hz band, where
        Wk is 1.0 within 4 %)
    """

    scheme: str
    controller: str
    sf: float
    rule: str
    carbody: str
    runs: dict[str, RunFigures | None]
    pushing_sample_share: float
    pushing_power_share: float
    over_d_max_power_share: float
    passive_rms_wk: dict[str, float]
    passive_rms_band: dict[str, float]
    failures: dict[str, str] = dataclasses.field(default_factory=dict)
    design: dict[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def band_share_centre(self) -> float:
        """(band RMS / Wk RMS)^2 of the passive car at the centre (see attributes)."""
        return (self.passive_rms_band["centre"] / self.passive_rms_wk["centre"]) ** 2

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready record (a share that could not be measured is ``None``)."""
        out = dataclasses.asdict(self)
        out["runs"] = {k: (v.to_dict() if v is not None else None)
                       for k, v in self.runs.items()}
        for k in ("pushing_sample_share", "pushing_power_share", "over_d_max_power_share"):
            out[k] = _finite_or_none(out[k])
        out["band_share_centre"] = self.band_share_centre
        return out


def _analysed(result: SimulationResult) -> np.ndarray:
    return result.time_s >= float(result.metadata.get("analysis_start_s", 0.0)) - 1e-12


def _device_force(result: SimulationResult, d: str, c0_ns_per_m: float) -> np.ndarray:
    """Force of device ``d`` [N]: the recorded one plus a nominal damper's ``c0 v_rel``."""
    f = result[f"force_{d}"]
    return f + c0_ns_per_m * result[f"vrel_{d}"] if c0_ns_per_m else f


def run_closed_loop(case: ClosedLoopCase, inputs: WheelInputs, fs_hz: float,
                    lead_in_s: float) -> tuple[SimulationResult | None, str | None]:
    """``(result, None)`` of one 9-DOF closed-loop run, or ``(None, why)``: ``"unstable"``
    (the sampled loop has a pole outside the unit circle: not simulated) or ``"diverged"``
    (the record is not finite or exceeds :data:`DIVERGED_ACC`)."""
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            res = next(iter_closed_loop([case], inputs.displacement, inputs.velocity, fs_hz,
                                        lead_in_s))
    except DesignError:
        return None, "unstable"
    acc = np.vstack([res[f"acc_{p}"] for p in ("front", "centre", "rear")])
    if not (np.all(np.isfinite(acc)) and np.abs(acc).max() < DIVERGED_ACC):
        return None, "diverged"
    return res, None


def run_figures(result: SimulationResult, passive: RideMetrics, devices: tuple[str, ...],
                c0_ns_per_m: float = 0.0) -> RunFigures:
    """Ride figures of a 9-DOF run against ``passive`` (same model and record), with the
    largest force of ``devices`` [N] (plus a nominal damper's ``c0 v_rel``, [N s/m])."""
    ride = ride_metrics(result)
    keep = _analysed(result)
    peak = max(float(np.abs(_device_force(result, d, c0_ns_per_m)[keep]).max())
               for d in devices)
    return RunFigures(
        dict(ride.rms_wk), dict(ride.rms_band),
        {p: ride.rms_wk[p] / passive.rms_wk[p] - 1.0 for p in ride.rms_wk},
        {p: ride.rms_band[p] / passive.rms_band[p] - 1.0 for p in ride.rms_band}, peak)


def _power_shares(result: SimulationResult, devices: tuple[str, ...], c0_ns_per_m: float,
                  d_max: float) -> tuple[float, float, float]:
    """Of the device force ``F = c0 v_rel + force``: share of samples that push, share of
    power that pushes, share of power dissipated beyond ``d_max |v_rel|`` (each the
    largest over the devices)."""
    keep = _analysed(result)
    samples, pushing, over = 0.0, 0.0, 0.0
    for d in devices:
        v = result[f"vrel_{d}"][keep]
        f = _device_force(result, d, c0_ns_per_m)[keep]
        p = f * v
        samples = max(samples, float(np.mean(p < 0.0)))
        total = float(np.abs(p).sum())
        if total > 0:
            pushing = max(pushing, float(-p[p < 0.0].sum()) / total)
            excess = np.where(p > 0.0, np.abs(f) - d_max * np.abs(v), 0.0)
            over = max(over, float((np.maximum(excess, 0.0) * np.abs(v)).sum()) / total)
    return samples, pushing, over


def valve_variants(ctrl: ControllerMatrices) -> dict[str, ControllerMatrices]:
    """The controller of each valve run of :data:`RUNS` (its law as designed or relaxed)."""
    law = ctrl.semi_active
    if law is None:
        raise ValueError("not a semi-active controller (no clipping law)")
    return {
        "valve": ctrl,
        "valve, 3 d_max": dataclasses.replace(
            ctrl, semi_active=dataclasses.replace(law, d_max=law.d_max * RELAXED_D_MAX)),
        "valve, no d_min": dataclasses.replace(
            ctrl, semi_active=dataclasses.replace(law, d_min=RELAXED_D_MIN)),
        "valve, both": dataclasses.replace(ctrl, semi_active=dataclasses.replace(
            law, d_min=RELAXED_D_MIN, d_max=law.d_max * RELAXED_D_MAX)),
    }


def passive_ride(vehicle: Vehicle, carbody: str, inputs: WheelInputs, fs_hz: float,
                 lead_in_s: float) -> RideMetrics:
    """Ride figures of the passive 9-DOF car (car body ``carbody``) on ``inputs``."""
    return ride_metrics(simulate_passive(vehicle, inputs.displacement, inputs.velocity,
                                         fs_hz, lead_in_s, carbody=carbody))


def device_cost(vehicle: Vehicle, scheme: str, controller: str, sf: float, rule: str,
                carbody: str, inputs: WheelInputs, fs_hz: float, lead_in_s: float,
                passive: RideMetrics | None = None,
                actuator_level_per_n: float = TABLE2_LEVEL,
                hinf_noise_factor: float = HINF_NOISE_FACTOR) -> DeviceCost:
    """Run one semi-active design on its 9-DOF design model five ways (module docstring).

    Parameters
    ----------
    vehicle
        The vehicle (its semi-active limits and residual damping).
    scheme
        ``"semi-active-secondary"`` or ``"semi-active-primary"``.
    controller, sf, rule
        ``"hinf"`` or ``"lqg"``, scaling factor, semi-active design rule; the design is
        that of :func:`railride.validation.scheme_controller.design_scheme_controller` on
        the design model ``carbody`` (its own 100 s design record).
    carbody
        Design and evaluation model: ``"fe"`` (FE-matched) or ``"beam"`` (the seed's).
    inputs
        Wheelset inputs of the evaluation record at ``fs_hz`` [Hz] (take another track
        than the design record's, so that no design is judged on its own record).
    lead_in_s
        Start of the analysed part of the record [s].
    passive
        :func:`passive_ride` of the same vehicle, car body and record, if already known
        (a sweep computes it once); computed otherwise.
    actuator_level_per_n
        In-band level of the H-infinity force weight W_act [1/N] (default the Table-2
        level; LQG designs do not use it).
    hinf_noise_factor
        Factor on the seed's level of the H-infinity noise weight W_n (default the
        validation's, :data:`railride.control.weights.HINF_NOISE_FACTOR`).

    Returns
    -------
    DeviceCost
        The figures of each run of :data:`RUNS` and the linear loop's power shares.

    Raises
    ------
    InputError
        Not a semi-active scheme, or a design that fails or is refused (from
        :func:`railride.validation.scheme_controller.design_scheme_controller`).
    """
    if not scheme.startswith("semi-active"):
        raise InputError(f"scheme {scheme!r}: expected a semi-active scheme")
    stage_of(scheme)
    ctrl = design_scheme_controller(vehicle, scheme, controller=controller, sf=sf,
                                    design_model=carbody, fs_hz=fs_hz,
                                    semi_active_design=rule,
                                    actuator_level_per_n=actuator_level_per_n,
                                    hinf_noise_factor=hinf_noise_factor).matrices
    plant = ControlPlant.from_vehicle(vehicle, scheme, carbody=carbody)
    if passive is None:
        passive = passive_ride(vehicle, carbody, inputs, fs_hz, lead_in_s)
    lin_plant, lin_ctrl = designed_loop(vehicle, stage_of(scheme),
                                        dataclasses.replace(ctrl, semi_active=None), carbody)
    cases = [("linear", ClosedLoopCase(lin_plant, lin_ctrl))]
    cases += [(name, ClosedLoopCase(plant, k)) for name, k in valve_variants(ctrl).items()]
    c0 = nominal_damper_of(ctrl)
    runs: dict[str, RunFigures | None] = {}
    failures: dict[str, str] = {}
    shares = (float("nan"),) * 3
    for name, case in cases:
        res, why = run_closed_loop(case, inputs, fs_hz, lead_in_s)
        if res is None:
            runs[name], failures[name] = None, why
            continue
        if name == "linear":
            runs[name] = run_figures(res, passive, plant.devices, c0)
            shares = _power_shares(res, plant.devices, c0, ctrl.semi_active.d_max)
        else:
            runs[name] = run_figures(res, passive, plant.devices)
    design = {k: ctrl.info[k] for k in _DESIGN_KEYS if k in ctrl.info}
    n_own, growth = controller_poles(ctrl)
    design["controller_unstable_poles"] = n_own
    design["controller_growth_per_s"] = _finite_or_none(growth)
    if controller == "hinf":
        design["actuator_level_per_n"] = float(actuator_level_per_n)
        design["hinf_noise_factor"] = float(hinf_noise_factor)
    return DeviceCost(scheme, controller, float(sf), rule, carbody, runs, *shares,
                      dict(passive.rms_wk), dict(passive.rms_band), failures, design)
