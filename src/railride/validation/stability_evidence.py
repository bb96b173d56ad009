"""Computed stability evidence of a controller in the 3-D vehicle and on its design model.

For one design and one vehicle (nominal or a robustness variant):

* ``three_d``: poles of the controller with the linearised 3-D vehicle
  (:func:`railride.fmbs.linear_plant.linear_plant`, built with the scheme's residual
  damping, device lags, sampled at the controller's interval), and ``three_d_open`` the same
  vehicle with the controller off, so a least-damped pole the controller did not move can be
  told from one it did;
* ``design_model``: poles of the same controller on the design model of this vehicle, and
  its balanced disk margin at the device commands (:mod:`railride.control.stability`);
* ``controller_unstable_poles``: poles of the controller's own linear loop (the loop to
  the plant open) outside the unit circle, a complex pair counted once
  (:func:`railride.control.stability.controller_poles`): such a loop relies on the plant
  to stabilise its controller, and the controller's states diverge whenever the loop is
  broken outside it (a failed device or sensor);
* ``design_counterparts``: for each pole that grows in the 3-D loop, the pole of the same
  controller on the design model of this vehicle (for a robustness variant: of the
  variant) nearest to it in the complex plane (:func:`railride.control.stability.
  nearest_poles`), named by its kinetic energy: whether the design model already leaves
  that mode growing or near it;
* semi-active schemes: ``device_bounds``, the 3-D vehicle with every device a damper of
  constant coefficient, at ``d_min``, at ``d_max`` and at :data:`N_BOUNDS` - 2 levels
  between (geometric). The valve keeps ``F v_rel >= 0`` whatever the demand, so the device
  cannot feed energy in; the vehicle with coefficients in that range is what it can make.
  The vehicle itself is not passive (creep forces), so this is evidence, not proof.
  ``three_d`` is then the linear demand loop (clipping bypassed), kept for information.
  A semi-active design made about a nominal damper ``c0``
  (:mod:`railride.control.semi_active_design`) is evaluated as it was designed: on the
  plants with ``c0`` in parallel with each device (the valve holding ``c0`` is that
  damper, without lag), with the design's correction through the device lag.

``stable`` is what the eigenvalues say: for full-active schemes the closed 3-D loop, for
semi-active ones every constant-coefficient vehicle.

A process keeps what does not depend on the case (:mod:`railride.fmbs.linear_cache`): the
linearised 3-D vehicle of a stage with its sampled plant, open-loop poles and damper rows
(:data:`VEHICLES`, by the vehicle's build inputs: the active and semi-active scheme of a
stage, the H-infinity and LQG rows of one vehicle share it), and the poles and margins
(:data:`LOOPS`, by the plant's key and the content of the controller's linear loop; the
semi-active clipping law plays no part in them). The pieces are computed as a single case
computes them, so a cached record equals a fresh one.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Callable

import numpy as np

from ..control import Controller, ControllerMatrices
from ..control.actuators import lag_from_mechatronic
from ..control.plant import stage_of
from ..control.semi_active_design import (designed_loop, nominal_damper_of, with_damper,
                                          without_nominal_damper)
from ..control.stability import (DiskMargin, LoopStability, Pole, continuous_stability,
                                 controller_poles, design_disk_margin, loop_stability,
                                 nearest_poles)
from ..fmbs.linear_cache import ResultCache, array_digest, build_key
from ..vehicle import Vehicle

N_BOUNDS = 5
"""Constant device coefficients checked for a semi-active scheme (d_min, d_max and between)."""
VEHICLES = ResultCache(maxsize=16)
"""The process's linearised 3-D vehicles of a stage (:class:`Vehicle3D`)."""
LOOPS = ResultCache(maxsize=512)
"""The process's poles and margins, by plant key and controller content."""


@dataclass(frozen=True)
class StabilityEvidence:
    """Poles and margins of one controller (see the module docstring)."""

    three_d: LoopStability
    three_d_open: LoopStability
    design_model: LoopStability
    disk_margin: DiskMargin | None
    device_bounds: dict[str, LoopStability] = field(default_factory=dict)
    controller_unstable_poles: int = 0
    design_counterparts: tuple[Pole, ...] = ()

    @property
    def stable(self) -> bool:
        if self.device_bounds:
            return all(b.stable for b in self.device_bounds.values())
        return self.three_d.stable

    def to_dict(self) -> dict[str, Any]:
        return {"stable": self.stable, "three_d": self.three_d.to_dict(),
                "three_d_open": self.three_d_open.to_dict(),
                "design_model": self.design_model.to_dict(),
                "disk_margin": None if self.disk_margin is None else self.disk_margin.to_dict(),
                "device_bounds": {k: v.to_dict() for k, v in self.device_bounds.items()},
                "controller_unstable_poles": self.controller_unstable_poles,
                "design_model_counterparts": [asdict(p) for p in self.design_counterparts]}


@dataclass(frozen=True)
class Vehicle3D:
    """The linearised 3-D vehicle of one stage, as the stability evidence uses it.

    Attributes
    ----------
    key : what it depends on (cache key)
    lin : the linearisation (:class:`railride.fmbs.linear_plant.LinearVehicle`)
    plant : the stage's plant with the device lags, sampled at the controller's interval
    open_loop : its poles with the controller off
    extension_rates : the stage's damper rows (:func:`railride.fmbs.linear_plant.
        stage_extension_rates`)
    reduced : the reduced plant of the ``"3d"`` design model, or ``None``
    fm : the 3-D vehicle linearised (for plants with a nominal damper added)
    """

    key: tuple
    lin: Any
    plant: Any
    open_loop: LoopStability
    extension_rates: dict
    reduced: Any = None
    fm: Any = None

    def plant_with_damper(self, stage: str, lag: Any, dt_s: float, c0: float) -> Any:
        """The sampled plant with a damper of ``c0`` [N s/m] in parallel with each device
        (the nominal damper of a semi-active design made about it), cached."""
        from ..fmbs.linear_plant import linear_plant, sampled

        return LOOPS.get(("plant c0", self.key, float(c0)), lambda: sampled(
            linear_plant(self.fm, stage, lag, self.lin, parallel_damping=c0), dt_s))

    def label(self, v: np.ndarray) -> str:
        """Name of a pole by the velocities of its plant part ``[q, q', forces]``."""
        n = self.lin.n
        return " ".join(self.lin.dominant_coordinate(v[n:2 * n]))


def vehicle_3d(vehicle: Vehicle, flexible: Any, stage: str, speed_ms: float, dt_s: float,
               settings: Any, ctrl: ControllerMatrices, reduced: bool = False) -> Vehicle3D:
    """The stage's linearised 3-D vehicle (from :data:`VEHICLES` when known).

    Parameters
    ----------
    vehicle, flexible, speed_ms, settings
        As :func:`stability_evidence`.
    stage
        ``"secondary"`` or ``"primary"`` (its residual damping, devices and lags).
    dt_s
        Controller interval [s] the plant is sampled at.
    ctrl
        A controller of the stage for the vehicle's actuators (the vehicle does not depend
        on it: only the stage's residual damping counts).
    reduced
        Also the reduced plant of the ``"3d"`` design model.
    """
    from ..fmbs import SolverSettings

    settings = settings if settings is not None else SolverSettings()
    key = build_key(vehicle, speed_ms, flexible, settings, vehicle.vertical_damping(stage)) \
        + ("stability", stage, float(dt_s), bool(reduced))
    return VEHICLES.get(key, lambda: _vehicle_3d(key, vehicle, flexible, stage, speed_ms,
                                                  dt_s, settings, ctrl, reduced))


def _vehicle_3d(key, vehicle, flexible, stage, speed_ms, dt_s, settings, ctrl,
                reduced) -> Vehicle3D:
    from ..fmbs import ActuatorInput, FmbsVehicle
    from ..fmbs.linear_plant import linear_plant, linear_vehicle, sampled, stage_extension_rates

    fm = FmbsVehicle(vehicle, speed_ms, flexible,
                     actuators=ActuatorInput(Controller(ctrl), stage), settings=settings)
    lin = linear_vehicle(fm)
    plant = sampled(linear_plant(fm, stage, lag_from_mechatronic(vehicle.mechatronic), lin),
                    dt_s)
    rp = None
    if reduced:
        from ..fmbs.design_plant import reduced_plant_of

        rp = reduced_plant_of(fm, f"active-{stage}", lin)
    v3 = Vehicle3D(key, lin, plant, None, stage_extension_rates(fm, stage, lin), rp)
    open_loop = loop_stability(plant, None, "3-D linearised, controller off", v3.label)
    return Vehicle3D(key, lin, plant, open_loop, v3.extension_rates, rp, fm)


def _energy_labeller(cp: Any, design_model: str) -> Callable[[np.ndarray], str]:
    """Names a design-model pole by the coordinate with the largest share of its kinetic
    energy; the reduced 3-D plant has no coordinates, so its largest state names it."""
    if design_model == "3d":
        names = cp.system.state_names
        return lambda v: names[int(np.argmax(np.abs(v)))]
    return cp.pole_labeller()


def controller_digest(ctrl: ControllerMatrices) -> str:
    """Content hash of what the poles and margins take of a controller: its linear loop
    (the matrices, interval, sensors and devices; not the clipping law or the record)."""
    return array_digest(ctrl.A, ctrl.By, ctrl.Bu, ctrl.C, ctrl.Dy, float(ctrl.dt_s),
                        tuple(ctrl.sensor_names), tuple(ctrl.devices))


def _loop(key: tuple, compute: Callable[[], Any]) -> Any:
    return LOOPS.get(key, compute)


def stability_evidence(vehicle: Vehicle, flexible: Any, ctrl: ControllerMatrices,
                       scheme: str, speed_ms: float, design_model: str,
                       settings: Any = None) -> StabilityEvidence:
    """Stability evidence of ``ctrl`` running ``scheme`` on ``vehicle`` at ``speed_ms``.

    Parameters
    ----------
    vehicle
        The vehicle the controller runs on (nominal or a variant).
    flexible
        ``False`` (rigid car body) or the car body's modal basis, as the 3-D run.
    ctrl
        The design (with its semi-active law for a semi-active scheme).
    scheme
        Mechatronic scheme name.
    speed_ms
        Forward speed [m/s].
    design_model
        Car body of the design model (``"beam"``, ``"fe"`` or ``"rigid"``), or ``"3d"``
        (the reduced linearised 3-D vehicle, :mod:`railride.fmbs.design_plant`, of
        ``vehicle`` at ``speed_ms``).
    settings
        The run's :class:`railride.fmbs.SolverSettings` (its car-body formulation); default
        the default settings.
    """
    from ..fmbs.linear_plant import damped_vehicle

    stage = stage_of(scheme)
    v3 = vehicle_3d(vehicle, flexible, stage, speed_ms, ctrl.dt_s, settings, ctrl,
                    design_model == "3d")
    # A semi-active design made about a nominal damper c0: its loops are those it was
    # designed as, the plant with c0 in parallel with each device (the valve at c0 is that
    # damper, F = c0 v_rel with no lag) and the correction through the device lag.
    c0 = nominal_damper_of(ctrl)
    loop_ctrl = without_nominal_damper(ctrl)
    with_c0 = f", nominal damper {c0:g} N s/m" if c0 else ""
    plant_3d = (v3.plant_with_damper(stage, lag_from_mechatronic(vehicle.mechatronic),
                                     ctrl.dt_s, c0) if c0 else v3.plant)
    three_d = _loop(("3-D", v3.key, c0, controller_digest(loop_ctrl)), lambda: loop_stability(
        plant_3d, loop_ctrl, "3-D linearised" + with_c0, v3.label))
    if design_model == "3d" and not c0:   # the reduced linearised 3-D vehicle
        cp, dkey, design_ctrl = v3.reduced, ("3d",) + v3.key, ctrl
    elif design_model == "3d":   # ... of the vehicle with c0, as make_design reduces it
        from ..fmbs.design_plant import reduced_plant_3d

        cp = LOOPS.get(("reduced c0", v3.key, c0), lambda: reduced_plant_3d(
            with_damper(vehicle, stage, c0), f"active-{stage}", speed_ms, flexible,
            settings))
        dkey, design_ctrl = ("3d c0", c0) + v3.key, loop_ctrl
    else:
        cp, design_ctrl = designed_loop(vehicle, stage, ctrl, design_model)
        dkey = (vehicle, stage, design_model, c0)
    names = cp.system.state_names
    dkey = dkey + (float(ctrl.dt_s), controller_digest(design_ctrl))
    design_plant = cp.discretise(ctrl.dt_s)
    design = _loop(("design",) + dkey, lambda: loop_stability(
        design_plant, design_ctrl, f"design model ({design_model}){with_c0}",
        lambda v: names[int(np.argmax(np.abs(v)))]))
    margin = _loop(("margin",) + dkey, lambda: design_disk_margin(design_plant, design_ctrl))
    bounds: dict[str, LoopStability] = {}
    if ctrl.semi_active is not None:
        law = ctrl.semi_active
        inner = np.geomspace(max(law.d_min, 1e-3 * law.d_max), law.d_max, N_BOUNDS)[1:-1]
        levels = {"d_min": law.d_min, **{f"c = {c:.3g} N s/m": c for c in inner},
                  "d_max": law.d_max}
        for key, c in levels.items():
            bounds[key] = _loop(("dampers", v3.key, float(c)), lambda c=c: continuous_stability(
                damped_vehicle(None, stage, float(c), v3.lin, v3.extension_rates),
                f"3-D linearised, devices as dampers of {float(c):g} N s/m",
                label_of=v3.label))
    growing = three_d.unstable
    counterparts = _loop(("counterparts", growing) + dkey, lambda: nearest_poles(
        design_plant, design_ctrl, growing, _energy_labeller(cp, design_model))) \
        if growing else ()
    return StabilityEvidence(three_d, v3.open_loop, design, margin, bounds,
                             controller_poles(loop_ctrl)[0], counterparts)
