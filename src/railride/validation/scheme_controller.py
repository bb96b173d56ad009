"""A scheme's controller designed exactly as the 3-D validation designs it.

:func:`design_scheme_controller` is the validation's design (the same
:class:`~railride.validation.engine.DesignKey` and the process's
:data:`~railride.validation.engine.DESIGNS` cache as
:func:`railride.validation.fmbs_validation.run_validation`) for one scheme, with the force
input for the 3-D model, for ``railride simulate`` and the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..control import Controller
from ..control.controller import spectral_radius
from ..control.semi_active_design import (SEMI_ACTIVE_DESIGNS, check_semi_active_design,
                                          designed_loop)
from ..control.weights import HINF_NOISE_FACTOR, TABLE2_LEVEL
from ..errors import InputError
from ..schemes import stage_of
from ..vehicle import Vehicle
from . import _fmbs_cases as work
from .engine import DESIGNS
from .fmbs_validation import ValidationConfig


@dataclass(frozen=True)
class SchemeController:
    """A mechatronic scheme's controller designed as the validation designs it.

    Attributes
    ----------
    scheme : ``active-secondary``, ``semi-active-secondary``, ``active-primary`` or
        ``semi-active-primary``
    matrices : the discrete controller (with the scheme's semi-active law, if any)
    actuators : its force input for the 3-D model (:class:`railride.fmbs.ActuatorInput`)
    record : design settings and figures (controller, SF, design model and speed, rate,
        track, gamma, order, spectral radius on the design-model plant)
    """

    scheme: str
    matrices: Any
    actuators: Any
    record: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        return {"scheme": self.scheme, **self.record}


DESIGN_TRACK = {"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]}
"""The validation's design record (FRA 5, seed 1, wavelengths 1-150 m)."""


def lqg_rule_noise(vehicle: Vehicle, design_model: str = "fe",
                   fs_hz: float = ValidationConfig.fs_hz,
                   design_speed_kmh: float = ValidationConfig.speed_kmh,
                   track_spec: dict[str, Any] | None = None,
                   lead_in_s: float = ValidationConfig.lead_in_s,
                   semi_active_design: str = SEMI_ACTIVE_DESIGNS[0]
                   ) -> tuple[float, dict[str, Any]]:
    """The LQG filter noise [(m/s^2)^2/Hz] the noise rule gives the validation's designs
    (:func:`railride.validation._fmbs_setup.with_lqg_noise`) on a design model, and the
    rule's record (margins per decade and scheme)."""
    setup = work.ValidationSetup(
        work.TrackSpec.from_dict(track_spec or DESIGN_TRACK), lead_in_s=float(lead_in_s),
        fs_hz=float(fs_hz), design_speed_kmh=float(design_speed_kmh),
        design_model=design_model,
        semi_active_design=check_semi_active_design(semi_active_design))
    setup, rule = work.with_lqg_noise(vehicle, setup)
    return float(setup.lqg_measurement_noise), rule


def design_scheme_controller(vehicle: Vehicle, scheme: str, controller: str = "hinf",
                             sf: float = 1.0, track_spec: dict[str, Any] | None = None,
                             design_speed_kmh: float = ValidationConfig.speed_kmh,
                             fs_hz: float = ValidationConfig.fs_hz,
                             design_model: str = "fe",
                             actuator_f_high_hz: float = ValidationConfig.actuator_f_high_hz,
                             lead_in_s: float = ValidationConfig.lead_in_s,
                             actuator_level_per_n: float = TABLE2_LEVEL,
                             flexible: bool = True,
                             carbody_formulation: str = "constant-mass",
                             semi_active_design: str = SEMI_ACTIVE_DESIGNS[0],
                             lqg_measurement_noise: float | None = None,
                             hinf_noise_factor: float = HINF_NOISE_FACTOR
                             ) -> SchemeController:
    """Design a scheme's H-infinity or LQG controller exactly as :func:`run_validation` does.

    The design runs on the simplified model (``design_model`` ``"fe"``, the FE-matched one
    and the validation's choice for the flexible car; ``"rigid"``; or ``"beam"``) or on the
    reduced linearised 3-D vehicle (``"3d"``, with the car body ``flexible`` and the
    ``carbody_formulation`` of the run) at ``design_speed_kmh``; H-infinity's track weights
    are fitted to the wheel inputs of a 100 s record of ``track_spec`` (``{"psd", "seed",
    "band_m"}`` or ``{"file"}``, default the validation's FRA 5, seed 1, 1-150 m), LQG's
    process noise to the same, its filter to the accelerometer noise intensity
    ``lqg_measurement_noise`` [(m/s^2)^2/Hz] (``None``: the noise rule's,
    :mod:`railride.validation.lqg_noise`), H-infinity's noise weight W_n to
    ``hinf_noise_factor`` times the seed's level (default
    :data:`railride.control.weights.HINF_NOISE_FACTOR`). A semi-active scheme gets its
    controller by the rule
    ``semi_active_design`` (:mod:`railride.control.semi_active_design`). Designs are kept
    in the process's design cache (:data:`railride.validation.engine.DESIGNS`), shared
    with :func:`run_validation`.

    Raises
    ------
    InputError
        Unknown scheme, controller or design model; a design that fails
        (:class:`railride.control.controller.DesignError`).
    """
    from ..fmbs import ActuatorInput

    if scheme not in work.MECHATRONIC:
        raise InputError(f"scheme {scheme!r}: expected one of {', '.join(work.MECHATRONIC)}")
    if controller not in ("hinf", "lqg"):
        raise InputError(f"controller {controller!r}: expected hinf or lqg")
    if design_model not in ("beam", "fe", "rigid", "3d"):
        raise InputError(f"design model {design_model!r}: expected beam, fe, rigid or 3d")
    if not (np.isfinite(sf) and sf > 0):
        raise InputError(f"scaling factor SF = {sf!r}: expected a positive number")
    track = track_spec or DESIGN_TRACK
    if lqg_measurement_noise is not None:
        try:
            lqg_measurement_noise = float(lqg_measurement_noise)
        except (TypeError, ValueError):
            lqg_measurement_noise = math.nan
        if not (math.isfinite(lqg_measurement_noise) and lqg_measurement_noise > 0):
            raise InputError("LQG noise: expected a positive number [(m/s^2)^2/Hz] or None "
                             "(the noise rule's)")
    setup = work.ValidationSetup(
        work.TrackSpec.from_dict(track), lead_in_s=float(lead_in_s),
        fs_hz=float(fs_hz), flexible=bool(flexible), design_speed_kmh=float(design_speed_kmh),
        actuator_f_high_hz=float(actuator_f_high_hz),
        actuator_level_per_n=float(actuator_level_per_n), design_model=design_model,
        carbody_formulation=carbody_formulation,
        semi_active_design=check_semi_active_design(semi_active_design),
        lqg_measurement_noise=lqg_measurement_noise,
        hinf_noise_factor=float(hinf_noise_factor))
    if controller == "lqg":
        setup, _ = work.with_lqg_noise(vehicle, setup)
    design = setup.design()
    key = work.design_key(vehicle, design, scheme, controller, float(sf), float(fs_hz))
    try:
        if key not in DESIGNS:
            DESIGNS.add([key], [work.make_design(key)])
        ctrl = work.for_scheme(DESIGNS.get(key), vehicle, scheme)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise InputError(f"{controller} design of {scheme}: {exc}".splitlines()[0]) from None
    record = {"controller": controller, "sf": float(sf), "design_model": design_model,
              "semi_active_design": semi_active_design,
              "design_speed_kmh": float(design_speed_kmh), "fs_hz": float(fs_hz),
              "track": track, "design_record_s": work.DESIGN_RECORD_S,
              "actuator_f_high_hz": float(actuator_f_high_hz),
              "actuator_level_per_n": float(actuator_level_per_n),
              "hinf_noise_factor": float(hinf_noise_factor),
              "lqg_measurement_noise": setup.lqg_measurement_noise,
              "devices": list(ctrl.devices), "measurements": list(ctrl.measurement_names),
              "design": {k: ctrl.info[k] for k in ("gamma_opt", "gamma", "order",
                                                   "plant_reduction",
                                                   "nominal_damping_ns_per_m")
                         if k in ctrl.info},
              "ninedof_spectral_radius": _design_model_spectral_radius(
                  vehicle, scheme, work.ninedof_carbody(design_model, flexible), ctrl)}
    return SchemeController(scheme, ctrl, ActuatorInput(Controller(ctrl), stage_of(scheme)),
                            record)


def _design_model_spectral_radius(vehicle: Vehicle, scheme: str, carbody: str,
                                  ctrl: Any) -> float:
    """Largest |eigenvalue| of the sampled loop of ``ctrl`` on the 9-DOF model ``carbody``
    standing for its design model (the matched one for ``"3d"``; < 1: stable); a design
    made about a nominal damper as it was designed, with that damper in the plant."""
    plant, loop_ctrl = designed_loop(vehicle, stage_of(scheme), ctrl, carbody)
    return float(spectral_radius(plant.discretise(ctrl.dt_s), loop_ctrl))
