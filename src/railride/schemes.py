"""The project's vocabulary: suspension schemes, stages, devices, measuring positions and the
constants every room shares.

A scheme is the passive vehicle or one of the seed's four mechatronic suspensions: full- or
semi-active, in the secondary stage (devices ``s1, s2``, one per bogie, between bogie frame
and car body) or the primary stage (``p1 .. p4``, one per wheelset, between axle-box and
bogie frame). Every other module takes names and tuples from here.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import InputError

STAGES = ("secondary", "primary")
"""Suspension stages a mechatronic scheme can act in."""
DEVICES = {"secondary": ("s1", "s2"), "primary": ("p1", "p2", "p3", "p4")}
"""Device labels of each stage (front first)."""
POSITIONS = ("front", "centre", "rear")
"""Car-body measuring points on the floor centreline: over the front bogie, at the centre,
over the rear bogie."""
REPORT_POSITIONS = ("front", "centre")
"""The points the seed reports (its Figs. 12-18) and the tables here compare."""
LEAD_IN_S = 5.0
"""Default lead-in simulated before the analysed record [s] (both models)."""
GRAVITY = 9.81
"""Gravitational acceleration [m/s^2]."""
SUSPENSION_FORMULATIONS = ("connectors", "linear")
"""Suspension of the 3-D model: its Exudyn connectors (the reference and default) or one
linear element about the static state (:mod:`railride.fmbs.linear_suspension`)."""


@dataclass(frozen=True)
class Scheme:
    """A suspension scheme.

    Attributes
    ----------
    name : ``passive``, ``active-secondary``, ``semi-active-secondary``, ``active-primary``
        or ``semi-active-primary``
    stage : ``"secondary"``, ``"primary"`` or ``None`` (passive)
    semi_active : devices are controllable dampers (else force actuators)
    """

    name: str
    stage: str | None
    semi_active: bool

    @property
    def mechatronic(self) -> bool:
        return self.stage is not None

    @property
    def devices(self) -> tuple[str, ...]:
        """Device labels (empty for passive)."""
        return DEVICES[self.stage] if self.stage else ()


PASSIVE = Scheme("passive", None, False)
MECHATRONIC_SCHEMES_BY_NAME = {
    f"{'semi-active' if semi else 'active'}-{stage}": Scheme(
        f"{'semi-active' if semi else 'active'}-{stage}", stage, semi)
    for stage in STAGES for semi in (False, True)}
SCHEMES_BY_NAME = {"passive": PASSIVE, **MECHATRONIC_SCHEMES_BY_NAME}
MECHATRONIC = tuple(MECHATRONIC_SCHEMES_BY_NAME)
"""Names of the mechatronic schemes: active-secondary, semi-active-secondary,
active-primary, semi-active-primary."""
SCHEME_NAMES = tuple(SCHEMES_BY_NAME)
"""``passive`` and the mechatronic scheme names."""


def scheme(name: str) -> Scheme:
    """The :class:`Scheme` of a name (one-line :class:`InputError` for an unknown one)."""
    try:
        return SCHEMES_BY_NAME[name]
    except (KeyError, TypeError):
        raise InputError(f"scheme {name!r}: expected one of {', '.join(SCHEME_NAMES)}") from None


def stage_of(name: str) -> str:
    """``"secondary"`` or ``"primary"`` for a mechatronic scheme name."""
    s = scheme(name)
    if s.stage is None:
        raise InputError(f"scheme {name!r} is not a mechatronic scheme; expected one of "
                         + ", ".join(MECHATRONIC))
    return s.stage


def device_names(stage: str) -> tuple[str, ...]:
    """Device labels of a stage: ``s1, s2`` or ``p1 .. p4``."""
    try:
        return DEVICES[stage]
    except KeyError:
        raise InputError(f"stage {stage!r}: expected {' or '.join(STAGES)}") from None
