"""How far a design's loop stays stable when the car's load and suspension change, measured
on its design model, beside what the design does there.

A car body's mass changes with its load: between an empty and a full car by about 20 %
(the validation's robustness rows vary it by +-20 %, and the primary and secondary
stiffness and damping by +-20 %). A controller that is stable only near the nominal car
is of no use on a train. Whether it is can be decided on the design model alone, before
any 3-D run: :func:`load_robustness` makes a scheme's design as the validation makes it
(:func:`railride.validation.scheme_controller.design_scheme_controller`, at a given level
of the H-infinity force weight W_act), and reports

``ride``
    the design on its design model over an evaluation record (another track record than
    the design's): Wk and 8.5-9.5 Hz band RMS at front / centre / rear against the passive
    car, and the largest device force. A semi-active scheme runs with its valve.
``disk_margin``
    the balanced multi-loop disk margin at the device commands (the nominal design model).
``ranges``
    for the car-body mass factor and for the suspension factor (every part of the car
    body's mass; every stiffness and damping of the primary and secondary suspension
    tables, not the controlled stage's residual damping nor a semi-active design's nominal
    damper; scaled as the robustness rows scale them,
    :func:`railride.validation._fmbs_setup.vehicle_variant`):
    the factors on a grid of :data:`STEP` from 1 outward up to :data:`REACH` over which the
    sampled loop on the variant's design model keeps every pole inside the unit circle,
    and the first grid factor each side that does not, with its fastest-growing pole. The
    range is the unbroken stretch around 1; a loop that recovers further out is not counted.
    A semi-active scheme's range is that of its linear demand loop (the clipping bypassed;
    the valve itself cannot feed energy in, :mod:`railride.validation.stability_evidence`).
``controller_unstable_poles``
    the controller's own poles outside the unit circle, the loop to the plant open
    (:func:`railride.control.stability.controller_poles`).

The level of W_act sets how hard the H-infinity designs work: the seed's Table 2 is
reproduced at :data:`railride.control.weights.TABLE2_LEVEL`; a higher level asks the
devices for less force. The LQG designs' counterpart is the accelerometer noise intensity
their Kalman filter assumes: the lower, the more the filter trusts the sensors, and the
less margin its loop keeps (the default is the noise rule's level,
:mod:`railride.validation.lqg_noise`). ``railride study load-robustness`` runs the designs over levels
and prints the trade-off.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..comfort.ride import RideMetrics
from ..control import ClosedLoopCase, ControlPlant, ControllerMatrices
from ..control.semi_active_design import designed_loop
from ..control.weights import HINF_NOISE_FACTOR, TABLE2_LEVEL
from ..control.stability import (DiskMargin, LoopStability, controller_poles,
                                 design_disk_margin, loop_stability)
from ..errors import InputError
from ..schemes import stage_of
from ..track import WheelInputs
from ..vehicle import Vehicle
from ._fmbs_setup import vehicle_variant
from .scheme_controller import design_scheme_controller, lqg_rule_noise
from .semi_active_limits import RunFigures, run_closed_loop, run_figures

STEP = 0.05
"""Grid step of the load and suspension factors [-]."""
REACH = 0.3
"""Largest change of a factor checked, each side of 1 [-]."""
PARAMETERS = ("carbody_mass", "suspension")
"""The factors a range is found for (:func:`railride.validation._fmbs_setup.vehicle_variant`)."""


@dataclass(frozen=True)
class StableRange:
    """Factors of one parameter over which a loop stays stable (module docstring).

    Attributes
    ----------
    parameter : ``"carbody_mass"`` or ``"suspension"``
    lower, upper : smallest and largest grid factor of the stable stretch around 1 [-]
        (both 1 with ``unstable_below = unstable_above = 1`` where the nominal loop itself
        is unstable: then :attr:`nominal_stable` is false and the range is empty)
    unstable_below, unstable_above : the first grid factor outside it each side, ``None``
        where the loop is stable up to :data:`REACH`
    pole_below, pole_above : the fastest-growing pole there (``f_hz``, ``damping_ratio``,
        ``growth_rate_per_s``, ``label``: the design-model state that dominates it)
    """

    parameter: str
    lower: float
    upper: float
    unstable_below: float | None = None
    unstable_above: float | None = None
    pole_below: dict[str, Any] | None = None
    pole_above: dict[str, Any] | None = None

    @property
    def nominal_stable(self) -> bool:
        """Whether the loop is stable at factor 1."""
        return self.unstable_below != 1.0

    def covers(self, change: float) -> bool:
        """Whether the loop is stable for every grid factor within ``1 +- change``."""
        return (self.nominal_stable and self.lower <= 1.0 - change + 1e-9
                and self.upper >= 1.0 + change - 1e-9)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready record."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class LoadRobustness:
    """One design on its design model: what it does and how far it stays stable.

    Attributes
    ----------
    scheme, controller, sf, carbody : the design (scheme, ``"hinf"``/``"lqg"``, scaling
        factor, design model's car body)
    level_per_n : in-band level of W_act [1/N] (``None`` for LQG, which has no W_act)
    hinf_noise_factor : factor on the seed's level of the noise weight W_n (``None`` for
        LQG)
    lqg_measurement_noise : the LQG filter's accelerometer noise intensity [(m/s^2)^2/Hz]
        (``None`` for H-infinity)
    ride : :class:`railride.validation.semi_active_limits.RunFigures` of the design on its
        design model, or ``None`` (why in ``ride_failure``)
    disk_margin : balanced disk margin on the nominal design model, ``None`` if that loop
        is unstable
    ranges : parameter -> :class:`StableRange`
    design : the design's own record (gamma, order, nominal damper [N s/m], ...)
    ride_failure : ``None``, ``"unstable"`` (the sampled loop has a pole outside the unit
        circle: not simulated) or ``"diverged"`` (the record is not finite or exceeds
        :data:`railride.validation.semi_active_limits.DIVERGED_ACC`)
    controller_unstable_poles : poles of the controller itself (its linear loop, clipping
        bypassed, the loop to the plant open) outside the unit circle, a complex pair
        counted once. Such a loop relies on the plant to stabilise its controller, and
        the controller's states diverge whenever the loop is broken outside it (a failed
        device or sensor)
    controller_max_growth_per_s : largest ``Re(s)`` over all the controller's poles [1/s]
        (negative when it is stable; ``None`` in the JSON for a static controller)
    """

    scheme: str
    controller: str
    sf: float
    carbody: str
    level_per_n: float | None
    ride: RunFigures | None
    disk_margin: DiskMargin | None
    ranges: dict[str, StableRange]
    design: dict[str, Any] = dataclasses.field(default_factory=dict)
    ride_failure: str | None = None
    controller_unstable_poles: int = 0
    controller_max_growth_per_s: float = float("-inf")
    lqg_measurement_noise: float | None = None
    hinf_noise_factor: float | None = None

    def covers(self, change: float) -> bool:
        """Whether every parameter's range covers ``1 +- change``."""
        return bool(self.ranges) and all(r.covers(change) for r in self.ranges.values())

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready record."""
        return {"scheme": self.scheme, "controller": self.controller, "sf": self.sf,
                "carbody": self.carbody, "level_per_n": self.level_per_n,
                "hinf_noise_factor": self.hinf_noise_factor,
                "lqg_measurement_noise": self.lqg_measurement_noise,
                "ride": None if self.ride is None else self.ride.to_dict(),
                "disk_margin": None if self.disk_margin is None else self.disk_margin.to_dict(),
                "ranges": {k: v.to_dict() for k, v in self.ranges.items()},
                "design": dict(self.design), "ride_failure": self.ride_failure,
                "controller_unstable_poles": self.controller_unstable_poles,
                "controller_max_growth_per_s": (
                    self.controller_max_growth_per_s
                    if np.isfinite(self.controller_max_growth_per_s) else None)}


def design_loop_stability(vehicle: Vehicle, stage: str, ctrl: ControllerMatrices,
                          carbody: str) -> LoopStability:
    """Poles of ``ctrl``'s linear loop, as designed, on ``vehicle``'s design model.

    Parameters
    ----------
    vehicle
        The vehicle whose design model closes the loop (nominal or a variant).
    stage
        ``"secondary"`` or ``"primary"``.
    ctrl
        The controller (a design about a nominal damper is closed with that damper in the
        plant, :func:`railride.control.semi_active_design.designed_loop`; a semi-active
        law's clipping is bypassed).
    carbody
        Car body of the design model, ``"fe"`` or ``"beam"``.
    """
    plant, loop_ctrl = designed_loop(vehicle, stage, ctrl, carbody)
    return _stability(plant, plant.discretise(loop_ctrl.dt_s), loop_ctrl, carbody)


def _stability(plant: ControlPlant, sampled: Any, loop_ctrl: ControllerMatrices,
               carbody: str) -> LoopStability:
    return loop_stability(sampled, loop_ctrl, f"design model ({carbody})",
                          plant.pole_labeller())


def _variant(vehicle: Vehicle, parameter: str, factor: float) -> Vehicle:
    if parameter == "carbody_mass":
        return vehicle_variant(vehicle, carbody_mass=factor)
    if parameter == "suspension":
        return vehicle_variant(vehicle, suspension=factor)
    raise InputError(f"parameter {parameter!r}: expected one of {', '.join(PARAMETERS)}")


def _fastest(st: LoopStability) -> dict[str, Any]:
    p = max(st.unstable, key=lambda p: p.growth_rate_per_s)
    return dataclasses.asdict(p)


def stable_range(vehicle: Vehicle, stage: str, ctrl: ControllerMatrices, carbody: str,
                 parameter: str, step: float = STEP, reach: float = REACH,
                 nominal: LoopStability | None = None) -> StableRange:
    """The stretch of factors of ``parameter`` around 1 over which ``ctrl``'s loop on the
    design model stays stable (module docstring).

    Parameters
    ----------
    vehicle, stage, ctrl, carbody
        The nominal vehicle, the controller's stage, the controller and the design
        model's car body.
    parameter
        ``"carbody_mass"`` or ``"suspension"``.
    step, reach
        Grid step and largest change each side of 1 [-].
    nominal
        :func:`design_loop_stability` of the nominal vehicle, if already known.

    Returns
    -------
    StableRange
        With ``lower = upper = 1`` and both sides unstable if the nominal loop is.
    """
    if not (0 < step <= reach < 1):
        raise InputError(f"step {step!r}, reach {reach!r}: expected 0 < step <= reach < 1")
    if nominal is None:
        nominal = design_loop_stability(vehicle, stage, ctrl, carbody)
    if not nominal.stable:
        p = _fastest(nominal)
        return StableRange(parameter, 1.0, 1.0, 1.0, 1.0, p, p)
    n = int(round(reach / step))
    found: dict[str, tuple[float, float | None, dict | None]] = {}
    for side, sign in (("below", -1.0), ("above", 1.0)):
        last, bad, pole = 1.0, None, None
        for k in range(1, n + 1):
            f = round(1.0 + sign * k * step, 10)
            st = design_loop_stability(_variant(vehicle, parameter, f), stage, ctrl, carbody)
            if not st.stable:
                bad, pole = f, _fastest(st)
                break
            last = f
        found[side] = (last, bad, pole)
    return StableRange(parameter, found["below"][0], found["above"][0], found["below"][1],
                       found["above"][1], found["below"][2], found["above"][2])


def load_robustness(vehicle: Vehicle, scheme: str, controller: str, level_per_n: float,
                    carbody: str, inputs: WheelInputs, fs_hz: float, lead_in_s: float,
                    passive: RideMetrics, sf: float = 1.0, speed_kmh: float = 120.0,
                    step: float = STEP, reach: float = REACH,
                    parameters: tuple[str, ...] = PARAMETERS,
                    lqg_measurement_noise: float | None = None,
                    hinf_noise_factor: float = HINF_NOISE_FACTOR) -> LoadRobustness:
    """Make one design and measure it on its design model (module docstring).

    Parameters
    ----------
    vehicle
        The nominal vehicle.
    scheme, controller, sf
        Mechatronic scheme, ``"hinf"`` or ``"lqg"``, scaling factor.
    speed_kmh
        Design speed [km/h] (that of ``inputs``).
    level_per_n
        In-band level of the H-infinity force weight W_act [1/N] (not used by LQG).
    lqg_measurement_noise
        The LQG filter's accelerometer noise intensity [(m/s^2)^2/Hz] (``None``: the noise
        rule's; not used by H-infinity).
    hinf_noise_factor
        Factor on the seed's level of the H-infinity noise weight W_n (not used by LQG).
    carbody
        Design and evaluation model's car body (``"fe"``, the validation's, or ``"beam"``).
    inputs
        Wheelset inputs of the evaluation record at ``fs_hz`` [Hz].
    fs_hz, lead_in_s
        Controller and sample rate [Hz]; start of the analysed record [s].
    passive
        Ride figures of the passive car on the same model and record
        (:func:`railride.validation.semi_active_limits.passive_ride`).
    step, reach, parameters
        The range grid (:func:`stable_range`) and the parameters it is found for.

    Raises
    ------
    InputError
        Unknown scheme, controller or parameter, or a design that fails.
    DesignError
        A design refused by its synthesis checks
        (:class:`railride.control.controller.DesignError`).
    """
    stage = stage_of(scheme)
    sc = design_scheme_controller(vehicle, scheme, controller=controller, sf=sf,
                                  design_model=carbody, fs_hz=fs_hz,
                                  design_speed_kmh=speed_kmh,
                                  actuator_level_per_n=level_per_n,
                                  lqg_measurement_noise=lqg_measurement_noise,
                                  hinf_noise_factor=hinf_noise_factor)
    ctrl = sc.matrices
    plant = ControlPlant.from_vehicle(vehicle, scheme, carbody=carbody)
    res, ride_failure = run_closed_loop(ClosedLoopCase(plant, ctrl), inputs, fs_hz,
                                        lead_in_s)
    ride = None if res is None else run_figures(res, passive, plant.devices)
    design_plant, loop_ctrl = designed_loop(vehicle, stage, ctrl, carbody)
    sampled = design_plant.discretise(loop_ctrl.dt_s)
    nominal = _stability(design_plant, sampled, loop_ctrl, carbody)
    ranges = {p: stable_range(vehicle, stage, ctrl, carbody, p, step, reach, nominal)
              for p in parameters}
    n_unstable, growth = controller_poles(loop_ctrl)
    margin = design_disk_margin(sampled, loop_ctrl) if nominal.stable else None
    design = {k: ctrl.info[k] for k in ("gamma_opt", "gamma", "order",
                                        "nominal_damping_ns_per_m") if k in ctrl.info}
    hinf = controller == "hinf"
    return LoadRobustness(scheme, controller, float(sf), carbody,
                          float(level_per_n) if hinf else None, ride, margin,
                          ranges, design, ride_failure, n_unstable, growth,
                          None if hinf else sc.record["lqg_measurement_noise"],
                          float(hinf_noise_factor) if hinf else None)


def record_covers(record: dict[str, Any], change: float) -> bool:
    """:meth:`LoadRobustness.covers` of a record (:meth:`LoadRobustness.to_dict`); false for
    a design that failed (no ranges)."""
    ranges = [StableRange(**r) for r in record["ranges"].values()]
    return bool(ranges) and all(r.covers(change) for r in ranges)


SWEEP_FIELDS = ("scheme", "controller", "level_per_n", "lqg_measurement_noise",
                "hinf_noise_factor")
"""What identifies a record of a sweep: scheme, controller, W_act level and W_n factor
(none for LQG) and LQG noise intensity (none for H-infinity)."""


def sweep_key(record: dict[str, Any]) -> tuple:
    """The :data:`SWEEP_FIELDS` of a record."""
    return (*(record[k] for k in SWEEP_FIELDS[:3]),
            *(record.get(k) for k in SWEEP_FIELDS[3:]))


def load_robustness_sweep(vehicle: Vehicle, schemes: list[str], controllers: list[str],
                          levels_per_n: list[float], carbody: str, inputs: WheelInputs,
                          fs_hz: float, lead_in_s: float, passive: RideMetrics,
                          sf: float = 1.0, speed_kmh: float = 120.0,
                          done: list[dict[str, Any]] | None = None,
                          on_record: Callable[[list[dict[str, Any]]], None] | None = None,
                          lqg_noises: tuple[float | None, ...] = (None,),
                          hinf_noise_factors: tuple[float, ...] = (HINF_NOISE_FACTOR,)
                          ) -> list[dict[str, Any]]:
    """:func:`load_robustness` over schemes, controllers and levels: W_act levels for
    H-infinity, accelerometer noise intensities for LQG.

    Parameters
    ----------
    vehicle, carbody, inputs, fs_hz, lead_in_s, passive, sf, speed_kmh
        As :func:`load_robustness`.
    schemes, controllers
        Mechatronic schemes; ``"hinf"`` and/or ``"lqg"`` (repeats are dropped).
    levels_per_n
        W_act levels [1/N] of the H-infinity designs (repeats are dropped).
    hinf_noise_factors
        Factors on the seed's W_n level of the H-infinity designs, each with every W_act
        level (repeats are dropped).
    lqg_noises
        Noise intensities [(m/s^2)^2/Hz] of the LQG designs (``None``: the noise rule's
        level, :func:`railride.validation.scheme_controller.lqg_rule_noise`; repeats are
        dropped).
    done
        Records of an earlier run of the same sweep; those found again are kept, not
        recomputed.
    on_record
        Called with the list of records after each one (to store it, print it).

    Returns
    -------
    list of dict
        :meth:`LoadRobustness.to_dict` of each design, in the sweep's order, with the
        package versions that computed it (``versions``); a design that fails is a record
        with its one-line reason in ``error`` and no figures.
    """
    from ..errors import RailrideError
    from ..results import package_versions

    known = {sweep_key(r): r for r in (done or [])}
    out: list[dict[str, Any]] = []
    levels = list(dict.fromkeys(float(x) for x in levels_per_n))
    factors = list(dict.fromkeys(float(x) for x in hinf_noise_factors))
    noises = list(dict.fromkeys(
        float(lqg_rule_noise(vehicle, carbody, fs_hz, speed_kmh)[0] if x is None else x)
        for x in lqg_noises)) if "lqg" in controllers else []
    for scheme in dict.fromkeys(schemes):
        for controller in dict.fromkeys(controllers):
            hinf = controller == "hinf"
            for level, noise, factor in ([(x, None, f) for f in factors for x in levels]
                                         if hinf else [(None, x, None) for x in noises]):
                key = (scheme, controller, level, noise, factor)
                rec = known.get(key)
                if rec is None:
                    try:
                        rec = load_robustness(
                            vehicle, scheme, controller, TABLE2_LEVEL if level is None else level,
                            carbody, inputs, fs_hz, lead_in_s, passive, sf, speed_kmh,
                            lqg_measurement_noise=noise,
                            hinf_noise_factor=HINF_NOISE_FACTOR if factor is None else factor
                            ).to_dict()
                    except RailrideError as exc:
                        rec = {**dict(zip(SWEEP_FIELDS, key)),
                               "error": str(exc).splitlines()[0], "ride": None,
                               "disk_margin": None, "ranges": {}}
                    rec["versions"] = package_versions()
                out.append(rec)
                if on_record is not None:
                    on_record(out)
    return out
