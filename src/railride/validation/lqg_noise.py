"""The LQG noise rule: the accelerometer noise the Kalman filter is designed for.

The seed ("An examination of alternative schemes for active and semi-active control of
vertical car-body vibration to improve ride comfort", Section 3.1) gives the LQG weights
(Eq. 22) but no noise level for its Kalman filter. Taken at the in-band level of its
H-infinity noise weight W_n (Eq. 21, 1e-4 m/s^2 per root hertz, 1e-8 (m/s^2)^2/Hz), the
filter trusts the car-body accelerometers so far that it counts on the design model being
exact: on the FE-matched 9-DOF model of the built-in car every scheme's LQG loop has a disk
margin of 0.00-0.21 and goes unstable within +-5 % car-body mass, while on the seed's beam
model the same designs keep 0.98-1.40. The noise the filter assumes is the LQG design's
robustness knob (as W_act's level is H-infinity's): a filter that takes the sensors as
noisier stands for the model error a real car brings, as the fictitious noise of
loop-transfer recovery does. It is a design weight, not a sensor specification.

The rule, one level for all four schemes and argued on the design model alone:

    the lowest of :data:`LQG_NOISE_DECADES` at which the most mechatronic schemes' LQG
    designs at SF 1 keep a balanced disk margin of at least :data:`LQG_MARGIN_TARGET` on
    the model they were designed on.

Where every scheme can meet the target, that is the lowest decade at which all of them do.
A margin of 0.5 stands a simultaneous gain change of -4.4 / +4.4 dB, or a phase change of
+-28 degrees, at every device loop at once (:mod:`railride.control.stability`; the margins
resolved near the loop's lightly damped poles). The margin of a semi-active scheme is that
of its linear demand loop as designed (the valve itself only dissipates).
:func:`lqg_noise_by_rule` evaluates the rule for a vehicle, design model and track fit. On
the built-in car (tested): the FE-matched model (the 3-D validation's design model) gets
1e-2, where the two secondary designs keep 0.60-0.63 and the two primary ones, which reach
the target at no decade, 0.24-0.40; the beam model keeps the seed's 1e-8, where all four
keep 0.98-1.40. For the ``"3d"`` design model the rule is judged on the matched 9-DOF
model.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from ..control import ControlPlant, ControllerMatrices, LqgSettings, design_lqg
from ..control.controller import DesignError
from ..control.semi_active_design import nominal_design_vehicle, semi_active_design_of
from ..control.stability import design_disk_margin
from ..schemes import MECHATRONIC, stage_of
from ..vehicle import Vehicle
from .engine import vehicle_id

#: Decades of accelerometer noise intensity [(m/s^2)^2/Hz] the rule chooses from, from the
#: in-band level of the seed's W_n upward.
LQG_NOISE_DECADES = (1e-8, 1e-6, 1e-4, 1e-2, 1.0)
#: Balanced disk margin the rule asks of each scheme's LQG design on its design model.
LQG_MARGIN_TARGET = 0.5


@dataclass(frozen=True)
class LqgNoiseChoice:
    """The rule's level and the margins it was chosen on.

    Attributes
    ----------
    noise : the chosen intensity [(m/s^2)^2/Hz]
    margins : decade -> scheme -> balanced disk margin on the design model (0 for a loop
        that is unstable there or a design that fails); the decades evaluated (all, unless
        every scheme met the target at one)
    target : the margin asked for [-]
    carbody : the design model's car body
    """

    noise: float
    margins: dict[float, dict[str, float]]
    target: float
    carbody: str

    @property
    def short_of_target(self) -> list[str]:
        """The schemes whose design misses the target at the chosen level."""
        return [s for s, a in self.margins[self.noise].items() if a < self.target]

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready record (decades as strings)."""
        return {"noise": self.noise, "target": self.target, "carbody": self.carbody,
                "short_of_target": self.short_of_target,
                "margins": {f"{k:g}": dict(v) for k, v in self.margins.items()},
                "rule": "lowest decade at which the most schemes' LQG designs keep a disk "
                        "margin >= target"}


def stage_lqg_design(vehicle: Vehicle, scheme: str, carbody: str, sf: float, fs_hz: float,
                     settings: LqgSettings, semi_active_design: str
                     ) -> tuple[ControlPlant, ControllerMatrices]:
    """A scheme's LQG design loop as the validation and the study make it: the plant the
    design is made on (the stage's full-active plant; for a semi-active scheme under
    ``"about-passive"`` that of the vehicle with its nominal damper) and the controller of
    that loop (the scheme adds the nominal damper's feedback and its clipping law to it,
    :mod:`railride.control.semi_active_design`)."""
    stage = stage_of(scheme)
    about_passive = semi_active_design_of(scheme, semi_active_design) == "semi-active"
    design_vehicle = nominal_design_vehicle(vehicle, stage) if about_passive else vehicle
    plant = ControlPlant.from_vehicle(design_vehicle, f"active-{stage}", carbody=carbody)
    return plant, design_lqg(plant, sf, fs_hz, settings)


def lqg_margin(vehicle: Vehicle, scheme: str, carbody: str, fs_hz: float,
               settings: LqgSettings, semi_active_design: str, sf: float = 1.0) -> float:
    """Balanced disk margin of a scheme's LQG design on the loop it was designed on (0 if
    that loop is unstable or the design is refused)."""
    try:      # design_lqg refuses a loop that is unstable on this plant (DesignError)
        plant, ctrl = stage_lqg_design(vehicle, scheme, carbody, sf, fs_hz, settings,
                                       semi_active_design)
    except DesignError:
        return 0.0
    return float(design_disk_margin(plant.discretise(ctrl.dt_s), ctrl).alpha)


_CHOICES: dict[tuple, LqgNoiseChoice] = {}


def lqg_noise_by_rule(vehicle: Vehicle, carbody: str, fs_hz: float, base: LqgSettings,
                      semi_active_design: str, schemes: tuple[str, ...] = MECHATRONIC,
                      decades: tuple[float, ...] = LQG_NOISE_DECADES,
                      target: float = LQG_MARGIN_TARGET) -> LqgNoiseChoice:
    """Evaluate the noise rule (module docstring) at SF 1.

    Parameters
    ----------
    vehicle
        The nominal vehicle.
    carbody
        Car body of the 9-DOF design model (``"beam"``, ``"fe"``, ``"rigid"``).
    fs_hz
        Controller rate [Hz].
    base
        The other LQG settings (process noise fitted to the design's track); its
        ``measurement_noise`` is replaced by each decade.
    semi_active_design
        How the semi-active schemes get their designs
        (:data:`railride.control.semi_active_design.SEMI_ACTIVE_DESIGNS`).
    schemes, decades, target
        The schemes whose designs are counted, the levels tried (in increasing order)
        [(m/s^2)^2/Hz] and the margin asked for.

    Returns
    -------
    LqgNoiseChoice
        Kept for the process: the same question is answered once.
    """
    key = (vehicle_id(vehicle), carbody, float(fs_hz), base, semi_active_design, tuple(schemes),
           tuple(decades), float(target))
    if key in _CHOICES:
        return _CHOICES[key]
    margins: dict[float, dict[str, float]] = {}
    for noise in sorted(decades):
        settings = dataclasses.replace(base, measurement_noise=float(noise))
        by_design: dict[tuple[str, str], float] = {}     # a shared design counted once
        for s in schemes:
            d = (stage_of(s), semi_active_design_of(s, semi_active_design))
            if d not in by_design:
                by_design[d] = lqg_margin(vehicle, s, carbody, fs_hz, settings,
                                          semi_active_design)
        margins[float(noise)] = {s: by_design[(stage_of(s), semi_active_design_of(
            s, semi_active_design))] for s in schemes}
        if min(margins[float(noise)].values()) >= target:
            break                                        # all meet it: no decade does better

    def meeting(x: float) -> int:
        return sum(a >= target for a in margins[x].values())
    best = max(meeting(x) for x in margins)
    chosen = min(x for x in margins if meeting(x) == best)
    _CHOICES[key] = LqgNoiseChoice(chosen, margins, float(target), carbody)
    return _CHOICES[key]
