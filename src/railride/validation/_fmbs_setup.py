"""The 3-D validation's settings and controller designs (its configuration of the engine).

:class:`ValidationSetup` is what every validation case shares (track, records, rates, the
3-D solver's formulations, the design model); :class:`ValidationDesign` the part of it a
controller design depends on, the ``setup`` of the validation's
:class:`~railride.validation.engine.DesignKey`. :func:`make_design` builds one design:
H-infinity or LQG on the stage's full-active plant of the design model at the design speed,
the track weights fitted to a 100 s record of the track.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..control import (ActuatorWeight, ControlPlant, ControllerMatrices, HinfWeights,
                       NoiseWeight,
                       design_hinf, design_lqg, track_weights_from_inputs)
from ..control.lqg import track_fitted_settings
from ..control.semi_active_design import (SEMI_ACTIVE_DESIGNS, about_nominal_damper,
                                          nominal_damping, nominal_design_vehicle,
                                          semi_active_design_of)
from ..control.weights import HINF_NOISE_FACTOR, TABLE2_LEVEL
from ..schemes import stage_of
from ..track import Irregularity, WheelInputs, load_track_csv, wheel_inputs
from ..vehicle import Vehicle
from .engine import DesignKey, vehicle_id

DESIGN_RECORD_S = 100.0    # track record the H-inf track weights are fitted to (as the study)


@dataclass(frozen=True)
class TrackSpec:
    """How the validation's track is made: a PSD with a seed and band, or a CSV file.

    Attributes
    ----------
    psd : spectrum name (:func:`railride.track.get_spectrum`) or ``None``
    seed : random seed of the synthetic profile
    band_m : (shortest, longest) wavelength [m]
    file : measured track CSV (instead of ``psd``)
    """

    psd: str | None = None
    seed: int | None = None
    band_m: tuple[float, float] | None = None
    file: str | None = None

    @classmethod
    def from_dict(cls, spec: dict[str, Any]) -> "TrackSpec":
        """From ``{"file": path}`` or ``{"psd": name, "seed": n, "band_m": [lo, hi]}``."""
        if "file" in spec:
            return cls(file=str(spec["file"]))
        lo, hi = spec["band_m"]
        return cls(psd=spec["psd"], seed=spec["seed"], band_m=(float(lo), float(hi)))

    def to_dict(self) -> dict[str, Any]:
        if self.file is not None:
            return {"file": self.file}
        return {"psd": self.psd, "seed": self.seed, "band_m": list(self.band_m or ())}

    def build(self, length_m: float) -> Irregularity:
        """The track profile (long enough for ``length_m`` [m] if synthetic)."""
        if self.file is not None:
            return load_track_csv(self.file)
        lo, hi = self.band_m
        return Irregularity.from_spectrum(self.psd, length_m=length_m, wavelength_min_m=lo,
                                          wavelength_max_m=hi, seed_or_rng=self.seed)


def build_track(spec: dict[str, Any], length_m: float) -> Irregularity:
    """The track of a spec dict: ``{"file": path}`` or ``{"psd", "seed", "band_m"}``."""
    return TrackSpec.from_dict(spec).build(length_m)


@dataclass(frozen=True)
class ValidationDesign:
    """What a validation controller design depends on besides vehicle, stage, controller,
    SF and rate.

    Attributes
    ----------
    track : the track the weights are fitted to
    lead_in_s : lead-in of the design record [s]
    design_speed_kmh : design speed [km/h]
    actuator_f_high_hz, actuator_level_per_n : H-infinity force weight (band edge [Hz],
        in-band level [1/N])
    design_model : ``"beam"``, ``"fe"``, ``"rigid"`` or ``"3d"``
    flexible, fmbs_step_s, carbody_formulation, suspension_formulation : the 3-D vehicle
        of the ``"3d"`` design model (``None`` for the 9-DOF design models)
    semi_active_design : how a semi-active scheme gets its controller
        (:data:`railride.control.semi_active_design.SEMI_ACTIVE_DESIGNS`)
    lqg_measurement_noise : the LQG Kalman filter's accelerometer noise intensity
        [(m/s^2)^2/Hz]; ``None`` until the noise rule has chosen it
        (:func:`with_lqg_noise`, :mod:`railride.validation.lqg_noise`)
    hinf_noise_factor : factor on the seed's level of the H-infinity noise weight W_n
        (:data:`railride.control.weights.HINF_NOISE_FACTOR`; 1: the seed's)
    """

    track: TrackSpec
    lead_in_s: float
    design_speed_kmh: float
    actuator_f_high_hz: float
    actuator_level_per_n: float
    design_model: str
    flexible: bool | None = None
    fmbs_step_s: float | None = None
    carbody_formulation: str | None = None
    suspension_formulation: str | None = None
    semi_active_design: str = SEMI_ACTIVE_DESIGNS[0]
    lqg_measurement_noise: float | None = None
    hinf_noise_factor: float = HINF_NOISE_FACTOR

    def to_dict(self) -> dict[str, Any]:
        return {**dataclasses.asdict(self), "track": self.track.to_dict()}

    def settings(self):
        """The 3-D solver settings of the ``"3d"`` design model."""
        from ..fmbs import SolverSettings

        default = SolverSettings()
        return SolverSettings(
            step_s=self.fmbs_step_s or default.step_s,
            carbody_formulation=self.carbody_formulation or default.carbody_formulation,
            suspension_formulation=self.suspension_formulation
            or default.suspension_formulation)


@dataclass(frozen=True)
class ValidationSetup:
    """What every case of the validation shares (SI except the km/h speed).

    Attributes
    ----------
    track : the track
    lead_in_s, duration_s : lead-in and analysed record of every run [s]
    fs_hz : controller rate and 9-DOF simulation rate [Hz]
    fmbs_step_s : 3-D solver step [s]
    flexible : FFRF car body in the 3-D runs (else rigid)
    design_speed_kmh : the controllers' design speed [km/h]
    actuator_f_high_hz, actuator_level_per_n : H-infinity force weight
    design_model : the design model's car body, resolved (``beam``, ``fe``, ``rigid``, ``3d``)
    carbody_formulation, suspension_formulation, vehicle_formulation : the 3-D solver's
        formulations (:class:`railride.fmbs.SolverSettings`)
    semi_active_design : how a semi-active scheme gets its controller
        (:mod:`railride.control.semi_active_design`)
    lqg_measurement_noise : the LQG Kalman filter's accelerometer noise intensity
        [(m/s^2)^2/Hz], ``None``: the noise rule's (:func:`with_lqg_noise` resolves it)
    hinf_noise_factor : factor on the seed's level of the H-infinity noise weight W_n
    """

    track: TrackSpec
    lead_in_s: float = 5.0
    duration_s: float = 60.0
    fs_hz: float = 1000.0
    fmbs_step_s: float = 1.0e-3
    flexible: bool = True
    design_speed_kmh: float = 120.0
    actuator_f_high_hz: float = 10.0
    actuator_level_per_n: float = TABLE2_LEVEL
    design_model: str = "beam"
    carbody_formulation: str = "constant-mass"
    suspension_formulation: str = "connectors"
    vehicle_formulation: str = "multibody"
    semi_active_design: str = SEMI_ACTIVE_DESIGNS[0]
    lqg_measurement_noise: float | None = None
    hinf_noise_factor: float = HINF_NOISE_FACTOR

    def to_dict(self) -> dict[str, Any]:
        return {**dataclasses.asdict(self), "track": self.track.to_dict()}

    def settings(self):
        """The 3-D solver settings (step, car-body, suspension and vehicle formulation)."""
        from ..fmbs import SolverSettings

        return SolverSettings(step_s=self.fmbs_step_s,
                              carbody_formulation=self.carbody_formulation,
                              suspension_formulation=self.suspension_formulation,
                              vehicle_formulation=self.vehicle_formulation)

    @property
    def ninedof_carbody(self) -> str:
        """Car body of the 9-DOF model that stands for the design model in the 9-DOF runs:
        the design model's, or for ``"3d"`` the matched one (``"fe"``, or ``"rigid"``)."""
        return ninedof_carbody(self.design_model, self.flexible)

    def design(self) -> ValidationDesign:
        """The design part of the setup (with the 3-D vehicle only for ``"3d"``)."""
        three_d = self.design_model == "3d"
        return ValidationDesign(
            self.track, self.lead_in_s, self.design_speed_kmh, self.actuator_f_high_hz,
            self.actuator_level_per_n, self.design_model,
            self.flexible if three_d else None, self.fmbs_step_s if three_d else None,
            self.carbody_formulation if three_d else None,
            self.suspension_formulation if three_d else None, self.semi_active_design,
            self.lqg_measurement_noise, self.hinf_noise_factor)


def design_carbody(design_model: str, flexible: bool) -> str:
    """Car body of the design model: ``"matched"`` is the simplified model of the same
    vehicle as the 3-D one (``"fe"`` for the flexible car body, ``"rigid"`` for the rigid
    one); any other name stands for itself."""
    if design_model == "matched":
        return "fe" if flexible else "rigid"
    return design_model



def ninedof_carbody(design_model: str, flexible: bool = True) -> str:
    """Car body of the 9-DOF model standing for a design model (``"3d"``: the matched)."""
    if design_model != "3d":
        return design_model
    return "fe" if flexible else "rigid"


def for_controller(settings: Any, controller: str | None) -> Any:
    """``settings`` (a :class:`ValidationSetup` or :class:`ValidationDesign`) with the noise
    settings that ``controller`` does not use at their defaults: the LQG filter's noise
    matters only to ``"lqg"``, the H-infinity noise weight only to ``"hinf"`` (so that a
    record or design key does not change with a setting it does not depend on)."""
    if controller != "lqg":
        settings = dataclasses.replace(settings, lqg_measurement_noise=None)
    if controller != "hinf":
        settings = dataclasses.replace(settings, hinf_noise_factor=HINF_NOISE_FACTOR)
    return settings


def design_key(vehicle: Vehicle, design: ValidationDesign, scheme: str, controller: str,
               sf: float, fs_hz: float) -> DesignKey:
    """Key of a scheme's design: its stage's, and whether it is the full-active one (which
    the semi-active scheme shares under the ``"clipped-active"`` rule) or the semi-active
    scheme's own (``"about-passive"``, :mod:`railride.control.semi_active_design`). An
    H-infinity design does not depend on the LQG filter's noise, nor an LQG design on the
    H-infinity noise weight, so each key leaves the other out (:func:`for_controller`)."""
    design = for_controller(design, controller)
    return DesignKey(vehicle, stage_of(scheme), controller, float(sf),
                     float(vehicle.mechatronic.actuator_response_time), float(fs_hz), design,
                     semi_active_design_of(scheme, design.semi_active_design))


def run_inputs(track: TrackSpec, speed_kmh: float, run_s: float, vehicle: Vehicle,
               fs_hz: float) -> tuple[WheelInputs, Irregularity]:
    """Wheelset inputs of a run of ``run_s`` [s] at ``speed_kmh`` sampled at ``fs_hz``."""
    v = speed_kmh / 3.6
    t = np.arange(int(round(run_s * fs_hz)) + 1) / fs_hz
    span = max(vehicle.axle_x) - min(vehicle.axle_x)
    irr = track.build(v * run_s + span + 10.0)
    return wheel_inputs(irr, v, t, vehicle.axle_x), irr


def design_plant(vehicle: Vehicle, scheme: str, design: ValidationDesign, speed_ms: float,
                 flexible: Any = None) -> ControlPlant:
    """The design model of a scheme: the 9-DOF plant with the design model's car body, or
    for ``"3d"`` the reduced linearised 3-D vehicle
    (:func:`railride.fmbs.design_plant.reduced_plant_3d`) at ``speed_ms`` [m/s] with the
    car body ``flexible`` (its modal basis or ``False``; default from the design)."""
    if design.design_model != "3d":
        return ControlPlant.from_vehicle(vehicle, scheme, carbody=design.design_model)
    from ..fmbs.design_plant import reduced_plant_3d

    if flexible is None:
        flexible = design.flexible if design.flexible is not None else True
        if flexible:
            from ..carbody_fe import modal_basis

            flexible = modal_basis(vehicle)
    return reduced_plant_3d(vehicle, scheme, speed_ms, flexible, design.settings())


def make_design(key: DesignKey) -> ControllerMatrices:
    """The controller of a design key, on the stage's full-active plant (the semi-active
    scheme attaches its clipping law, :func:`for_scheme`); for a semi-active scheme's own
    design the plant has the passive vehicle's damping in the stage and the controller
    adds the nominal damper's force (:mod:`railride.control.semi_active_design`)."""
    d: ValidationDesign = key.setup
    vehicle, fs_hz = key.vehicle, key.fs_hz
    about_passive = key.device == "semi-active"
    if about_passive:
        c0 = nominal_damping(vehicle, key.stage)
        vehicle = nominal_design_vehicle(vehicle, key.stage)
    v = d.design_speed_kmh / 3.6
    track_w = design_track_weights(vehicle, d, fs_hz)
    plant = design_plant(vehicle, f"active-{key.stage}", d, v)
    if key.controller == "hinf":
        act = ActuatorWeight(f_high_hz=d.actuator_f_high_hz,
                             level=d.actuator_level_per_n or TABLE2_LEVEL)
        ctrl = design_hinf(plant, key.sf, fs_hz, HinfWeights(
            track_w, act, NoiseWeight().scaled(d.hinf_noise_factor)))
    elif key.controller == "lqg":
        if d.lqg_measurement_noise is None:
            raise ValueError("LQG design: the noise rule has not chosen the filter's noise "
                             "(with_lqg_noise)")
        ctrl = design_lqg(plant, key.sf, fs_hz, track_fitted_settings(
            track_w, measurement_noise=d.lqg_measurement_noise))
    else:
        raise ValueError(f"unknown controller {key.controller!r}")
    reduction = getattr(plant, "reduction", None)
    if reduction is not None:   # the 3-D design model: its reduction goes with the record
        ctrl = dataclasses.replace(ctrl, info={**ctrl.info,
                                               "plant_reduction": reduction.to_dict()})
    return about_nominal_damper(ctrl, c0) if about_passive else ctrl


def design_track_weights(vehicle: Vehicle, d: ValidationDesign, fs_hz: float):
    """The track weights fitted to the wheel inputs of the design record (the design's track,
    :data:`DESIGN_RECORD_S` after its lead-in, at its speed, sampled at ``fs_hz``)."""
    wi, _ = run_inputs(d.track, d.design_speed_kmh, d.lead_in_s + DESIGN_RECORD_S, vehicle,
                       fs_hz)
    return track_weights_from_inputs(wi.displacement, wi.velocity, fs_hz,
                                     d.design_speed_kmh / 3.6)


def with_lqg_noise(vehicle: Vehicle, setup: ValidationSetup
                   ) -> tuple[ValidationSetup, dict[str, Any] | None]:
    """The setup with the LQG filter's noise chosen by the noise rule
    (:func:`railride.validation.lqg_noise.lqg_noise_by_rule`) if it is ``None``, and the
    rule's record (``None`` where the setup gave a level). The rule runs on the design
    model's 9-DOF car body (for ``"3d"``: the matched one) with the process noise of the
    design record."""
    from .lqg_noise import lqg_noise_by_rule

    if setup.lqg_measurement_noise is not None:
        return setup, None
    key = (vehicle_id(vehicle), setup)
    if key in _RULED:
        return _RULED[key]
    track_w = design_track_weights(vehicle, setup.design(), setup.fs_hz)
    choice = lqg_noise_by_rule(vehicle, setup.ninedof_carbody, setup.fs_hz,
                               track_fitted_settings(track_w), setup.semi_active_design)
    _RULED[key] = (dataclasses.replace(setup, lqg_measurement_noise=choice.noise),
                   choice.to_dict())
    return _RULED[key]


_RULED: dict[tuple, tuple[ValidationSetup, dict[str, Any]]] = {}
""":func:`with_lqg_noise`'s answers in this process (the design record need not be
rebuilt for every design)."""


def for_scheme(ctrl: ControllerMatrices, vehicle: Vehicle, scheme: str) -> ControllerMatrices:
    """A stage's design as a scheme runs it: with the scheme's semi-active law (if any)."""
    return ctrl.with_semi_active(ControlPlant.from_vehicle(vehicle, scheme).semi_active)


def vehicle_variant(vehicle: Vehicle, carbody_mass: float = 1.0,
                    suspension: float = 1.0) -> Vehicle:
    """The vehicle with every part of the car body's mass (shell density, or each section's
    of a user mesh, distributed masses, equipment, payload; hence its inertias) scaled by
    ``carbody_mass`` and every stiffness and damping coefficient of the primary and
    secondary suspension tables scaled by ``suspension`` (not the residual damping of a
    mechatronic stage, in the ``[mechatronic]`` table)."""
    cb = vehicle.carbody
    f = carbody_mass

    def heavier(items: tuple) -> tuple:
        return tuple(dataclasses.replace(it, mass=it.mass * f) for it in items)

    mesh = cb.mesh if cb.mesh is None else dataclasses.replace(cb.mesh, sections=tuple(
        dataclasses.replace(sec, density=sec.density * f) for sec in cb.mesh.sections))
    cb = dataclasses.replace(
        cb, shell=dataclasses.replace(cb.shell, density=cb.shell.density * f), mesh=mesh,
        distributed=heavier(cb.distributed), equipment=heavier(cb.equipment),
        payload=dataclasses.replace(cb.payload, mass=cb.payload.mass * f),
        **{k: getattr(cb, k) * f for k in ("mass", "inertia_xx", "inertia_yy", "inertia_zz")
           if getattr(cb, k) is not None})

    def scaled(part: Any) -> Any:
        keys = [f.name for f in dataclasses.fields(part)
                if any(w in f.name for w in ("stiffness", "damping", "coefficient"))]
        return dataclasses.replace(part, **{k: getattr(part, k) * suspension for k in keys})

    return dataclasses.replace(vehicle, carbody=cb, primary=scaled(vehicle.primary),
                               secondary=scaled(vehicle.secondary))
