"""How a semi-active scheme gets its controller: the design rule, argued from the design model.

Two rules, :data:`SEMI_ACTIVE_DESIGNS`:

``"clipped-active"`` (the seed's rule, "An examination of alternative schemes for active and
semi-active control of vertical car-body vibration to improve ride comfort", Sections 3 and
4: "the damping force of controllable damper is derived from the actuator force through
Eq. (9)")
    The full-active design of the stage, made on the plant that keeps only the residual
    damping, with the clipping law at its output. The design asks the device for all the
    damping of the stage; where that force would have to push, or is larger than
    ``d_max |v_rel|``, the damper gives something else. Near the car body's rigid modes
    (about 1 Hz) the damper velocity is small, so the forces the design counts on there
    are out of reach (the seed notes the resulting rise near 1 Hz, its Section 4.2).

``"about-passive"`` (default)
    The design is made on the stage's plant with the damping of the *passive* vehicle: the
    device at its nominal coefficient ``c0`` replaces the passive dampers it stands for
    (``c0`` = passive stage damping minus the residual one, per device; 90 kN s/m per bogie
    and 29 kN s/m per wheelset for the built-in car, inside ``[d_min, d_max]`` = [5, 100]
    kN s/m). The controller's reference force is that damper's force plus the design's
    correction, ``r = c0 v_rel + K(a)``, and the clipping law acts on ``r``. With the
    correction at zero the device is the passive damper (no clipping: ``c0`` lies in the
    valve's range), so the clipping only ever cuts the correction, never the damping the
    rigid modes need. Exactly so in the 9-DOF model and the 3-D primary stage; in the 3-D
    secondary stage the per-bogie damping is the passive one but sits 5 kN s/m more on each
    damper connector and 5 kN s/m less on each air spring (the seed's residual damping
    rule), about 4 % more roll damping. The design model is the same vehicle the passive
    comparison runs on, with the same weights and SF rule as every other scheme. The rule
    assumes the valve device (lag on the coefficient): with the seed's force lag the
    nominal damper's force would be sampled and lagged too (refused by the study).

    A robustness variant (suspension +-20 %) keeps the design's ``c0``: its passive
    dampers are scaled, the semi-active device is not.

Implementation: :func:`about_nominal_damper` turns a design ``K`` made on the plant with
``c0`` into a controller of the residual plant that also reads the device velocities,
``r = K(a) + c0 v_rel``; for an observer-based design (LQG, ``Bu != 0``) the observer is fed
the command minus ``c0 v_rel``, so that without clipping the loop is exactly the designed
one. Every loop, time run and stability check of the package reads the controller's
inputs by name, so nothing else changes.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from ..schemes import stage_of
from ..vehicle import Vehicle
from .controller import ControllerMatrices
from .plant import ControlPlant

#: Semi-active design rules (module docstring); the first is the default.
SEMI_ACTIVE_DESIGNS = ("about-passive", "clipped-active")


def check_semi_active_design(rule: str) -> str:
    """``rule`` if it is one of :data:`SEMI_ACTIVE_DESIGNS`, else an :class:`InputError`."""
    if rule not in SEMI_ACTIVE_DESIGNS:
        raise InputError(f"semi-active design {rule!r}: expected one of "
                         f"{', '.join(SEMI_ACTIVE_DESIGNS)}")
    return rule


def nominal_damping(vehicle: Vehicle, stage: str) -> float:
    """Nominal coefficient ``c0`` of one device of ``stage`` [N s/m] (module docstring).

    The passive vehicle's damping of the stage minus the residual damping the mechatronic
    scheme keeps, per device (per bogie for the secondary stage, per wheelset for the
    primary one), clipped to the valve's range ``[d_min, d_max]``.
    """
    passive = vehicle.vertical_damping("passive")
    residual = vehicle.vertical_damping(stage)
    per = "per_bogie" if stage == "secondary" else "per_wheelset"
    c0 = getattr(passive, per) - getattr(residual, per)
    mech = vehicle.mechatronic
    return float(np.clip(c0, mech.semi_active_damping_min, mech.semi_active_damping_max))


def nominal_design_vehicle(vehicle: Vehicle, stage: str) -> Vehicle:
    """The vehicle whose ``stage`` plant is the design model of the ``"about-passive"``
    rule: the residual damping of the stage raised by :func:`nominal_damping`."""
    return with_damper(vehicle, stage, nominal_damping(vehicle, stage))


def with_damper(vehicle: Vehicle, stage: str, c0_ns_per_m: float) -> Vehicle:
    """``vehicle`` whose mechatronic ``stage`` keeps ``c0_ns_per_m`` [N s/m] per device on
    top of its residual damping (the plant a nominal-damper controller's correction sees;
    for a robustness variant, its own residual plus the design's ``c0``)."""
    key = f"residual_damping_{stage}"
    mech = vehicle.mechatronic
    return dataclasses.replace(vehicle, mechatronic=dataclasses.replace(
        mech, **{key: getattr(mech, key) + float(c0_ns_per_m)}))


def about_nominal_damper(ctrl: ControllerMatrices, c0_ns_per_m: float) -> ControllerMatrices:
    """The controller ``r = K(a) + c0 v_rel`` of a design ``K`` made about a damper ``c0``.

    Parameters
    ----------
    ctrl
        Design on the plant that contains the nominal damper ``c0`` on every device.
    c0_ns_per_m
        Nominal coefficient per device [N s/m].

    Returns
    -------
    ControllerMatrices
        The same controller with ``vrel_<d>`` appended to its sensor inputs: ``Dy`` gains
        ``c0 I`` for them, ``By`` gains ``-c0 Bu`` (the observer of an LQG design sees the
        command less the nominal damper's force). Its record says ``nominal_damping``.
    """
    c0 = float(c0_ns_per_m)
    if not (np.isfinite(c0) and c0 >= 0):
        raise InputError(f"nominal damping {c0!r}: expected a value >= 0 [N s/m]")
    vrel = tuple(f"vrel_{d}" for d in ctrl.devices)
    if any(v in ctrl.sensor_names for v in vrel):
        raise InputError("controller already reads the device velocities; the nominal "
                         "damper cannot be added twice")
    nd = len(ctrl.devices)
    return dataclasses.replace(
        ctrl, sensor_names=ctrl.sensor_names + vrel,
        By=np.hstack([ctrl.By, -c0 * ctrl.Bu]), Dy=np.hstack([ctrl.Dy, c0 * np.eye(nd)]),
        info={**ctrl.info, "nominal_damping_ns_per_m": c0})


def nominal_damper_of(ctrl: ControllerMatrices) -> float:
    """The nominal coefficient [N s/m] a controller adds (0 for any other controller)."""
    return float(ctrl.info.get("nominal_damping_ns_per_m", 0.0))


def without_nominal_damper(ctrl: ControllerMatrices) -> ControllerMatrices:
    """The design ``K`` back from :func:`about_nominal_damper`: the controller of the plant
    that contains the nominal damper (no device-velocity inputs); ``ctrl`` itself if it
    adds none."""
    c0 = nominal_damper_of(ctrl)
    if not c0:
        return ctrl
    nd = len(ctrl.devices)
    info = {k: v for k, v in ctrl.info.items() if k != "nominal_damping_ns_per_m"}
    return dataclasses.replace(ctrl, sensor_names=ctrl.sensor_names[:-nd],
                               By=ctrl.By[:, :-nd], Dy=ctrl.Dy[:, :-nd],
                               info=info)


def designed_loop(vehicle: Vehicle, stage: str, ctrl: ControllerMatrices,
                  carbody: str) -> tuple[ControlPlant, ControllerMatrices]:
    """The 9-DOF plant (car body ``carbody``) and controller of ``ctrl``'s loop as it was
    designed: for a design about a nominal damper, the plant with that damper and the
    controller without it; any other controller on the stage's residual plant."""
    c0 = nominal_damper_of(ctrl)
    plant = ControlPlant.from_vehicle(with_damper(vehicle, stage, c0) if c0 else vehicle,
                                      f"active-{stage}", carbody=carbody)
    return plant, without_nominal_damper(ctrl)


def semi_active_design_of(scheme: str, rule: str) -> str:
    """What a scheme's design is made for: ``"active"`` (the stage's full-active design)
    or ``"semi-active"`` (its own design under the ``"about-passive"`` rule)."""
    check_semi_active_design(rule)
    stage_of(scheme)
    return ("semi-active" if scheme.startswith("semi-active") and rule == "about-passive"
            else "active")
