"""Computed stability evidence of a controller in the 3-D vehicle and on its design model.

For one design and one vehicle (nominal or a robustness variant):

* ``three_d``: poles of the controller with the linearised 3-D vehicle
  (:func:`railride.fmbs.linear_plant.linear_plant`, built with the scheme's residual
  damping, device lags, sampled at the controller's interval), and ``three_d_open`` the same
  vehicle with the controller off, so a least-damped pole the controller did not move can be
  told from one it did;
* ``design_model``: poles of the same controller on the design model of this vehicle, and
  its balanced disk margin at the device commands (:mod:`railride.control.stability`);
* semi-active schemes: ``device_bounds``, the 3-D vehicle with every device a damper of
  constant coefficient, at ``d_min``, at ``d_max`` and at :data:`N_BOUNDS` - 2 levels
  between (geometric). The valve keeps ``F v_rel >= 0`` whatever the demand, so the device
  cannot feed energy in; the vehicle with coefficients in that range is what it can make.
  The vehicle itself is not passive (creep forces), so this is evidence, not proof.
  ``three_d`` is then the linear demand loop (clipping bypassed), kept for information.

``stable`` is what the eigenvalues say: for full-active schemes the closed 3-D loop, for
semi-active ones every constant-coefficient vehicle.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..control import ControlPlant, Controller, ControllerMatrices
from ..control.actuators import lag_from_mechatronic
from ..control.plant import stage_of
from ..control.stability import (DiskMargin, LoopStability, continuous_stability,
                                 disk_margin, loop_stability)
from ..vehicle import Vehicle

N_BOUNDS = 5
"""Constant device coefficients checked for a semi-active scheme (d_min, d_max and between)."""


@dataclass(frozen=True)
class StabilityEvidence:
    """Poles and margins of one controller (see the module docstring)."""

    three_d: LoopStability
    three_d_open: LoopStability
    design_model: LoopStability
    disk_margin: DiskMargin | None
    device_bounds: dict[str, LoopStability] = field(default_factory=dict)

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
                "device_bounds": {k: v.to_dict() for k, v in self.device_bounds.items()}}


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
    from ..fmbs import ActuatorInput, FmbsVehicle, SolverSettings
    from ..fmbs.linear_plant import (damped_vehicle, linear_plant, linear_vehicle, sampled,
                                     stage_extension_rates)

    stage = stage_of(scheme)
    fm = FmbsVehicle(vehicle, speed_ms, flexible,
                     actuators=ActuatorInput(Controller(ctrl), stage),
                     settings=settings if settings is not None else SolverSettings())
    lin = linear_vehicle(fm)
    n = lin.n

    def label(v: np.ndarray) -> str:   # plant part [q, q', forces]: name by the velocities
        return " ".join(lin.dominant_coordinate(v[n:2 * n]))

    plant = sampled(linear_plant(fm, stage, lag_from_mechatronic(vehicle.mechatronic), lin),
                    ctrl.dt_s)
    three_d = loop_stability(plant, ctrl, "3-D linearised", label)
    three_d_open = loop_stability(plant, None, "3-D linearised, controller off", label)
    if design_model == "3d":   # the reduced linearised 3-D vehicle of this vehicle
        from ..fmbs.design_plant import reduced_plant_of

        cp = reduced_plant_of(fm, f"active-{stage}", lin)
    else:
        cp = ControlPlant.from_vehicle(vehicle, f"active-{stage}", carbody=design_model)
    names = cp.system.state_names
    design_plant = cp.discretise(ctrl.dt_s)
    design = loop_stability(design_plant, ctrl, f"design model ({design_model})",
                            lambda v: names[int(np.argmax(np.abs(v)))])
    nyquist_hz = 0.5 / ctrl.dt_s
    margin = disk_margin(design_plant, ctrl,
                         np.logspace(np.log10(0.05), np.log10(0.9 * nyquist_hz), 200))
    bounds: dict[str, LoopStability] = {}
    if ctrl.semi_active is not None:
        law = ctrl.semi_active
        inner = np.geomspace(max(law.d_min, 1e-3 * law.d_max), law.d_max, N_BOUNDS)[1:-1]
        levels = {"d_min": law.d_min, **{f"c = {c:.3g} N s/m": c for c in inner},
                  "d_max": law.d_max}
        ext = stage_extension_rates(fm, stage, lin)
        for key, c in levels.items():
            bounds[key] = continuous_stability(
                damped_vehicle(fm, stage, float(c), lin, ext),
                f"3-D linearised, devices as dampers of {float(c):g} N s/m",
                label_of=lambda v: " ".join(lin.dominant_coordinate(v[n:2 * n])))
    return StabilityEvidence(three_d, three_d_open, design, margin, bounds)
