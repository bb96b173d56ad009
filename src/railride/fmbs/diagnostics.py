"""What a 3-D run reports besides its signals: contact, lateral figures, timing, solver.

:meth:`railride.fmbs.simulate.FmbsVehicle.run` fills one :class:`RunDiagnostics` per run.
The result carries it as ``SimulationResult.diagnostics``, and its :meth:`RunDiagnostics.to_dict`
is merged into ``SimulationResult.metadata`` (the JSON form that files keep; the keys are
those the metadata has always had). :class:`LateralSummary` holds the lateral figures
of :func:`railride.fmbs.flange.lateral_summary` (definitions in that module's docstring).

Timing fields (``wall_time_s``, ``realtime_factor``, ``steps_per_s``, ``callback_*`` and the
CPU and timer entries of ``solver_statistics``) depend on the machine and its load; every
other field is a function of the model and its inputs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

LATERAL_DEFINITIONS = {
    "max_lateral_excursion_m": "largest |lateral displacement of a wheelset's lowest "
                               "points (y + r0 roll) - track centre line| over "
                               "wheelsets, whole run (axle centre: "
                               "max_axle_lateral_excursion_m)",
    "flange_contact_share": "fraction of the analysed time with any wheel in "
                            "flange contact",
    "y_over_q_max": "largest Y/Q of any wheel in the analysed time (Y towards the "
                    "track centre, Q the wheel load)"}
"""One-line definitions of the lateral figures (written with them)."""

TIMER_NAMES = ("ODE2RHS", "massMatrix", "newtonIncrement", "factorization", "totalJacobian",
               "integrationFormula", "AERHS", "python", "writeSolution", "overhead")
"""Exudyn solver timers reported (collected with ``SimulationSettings.show.computationTime``)."""


@dataclass(frozen=True)
class ContactValidity:
    """Whether a run stayed inside the contact model's validity.

    Attributes
    ----------
    valid : bool
        No reason below.
    reasons : tuple of str
        Wheel lift, flange deflection beyond Nadal's limit, excursion beyond the flange
        clearance without a flange model, Y/Q beyond Nadal's limit.
    excursion_limit_m : float
        Flange clearance plus the flange deflection limit [m].
    flange_deflection_limit_m : float
        Flange deflection at Nadal's limit under the smallest static wheel load [m].
    nadal_limit : float
        Nadal's limit of Y/Q [-].
    flange_model : bool
        Flange contact modelled (positive flange stiffness).
    """

    valid: bool
    reasons: tuple[str, ...]
    excursion_limit_m: float
    flange_deflection_limit_m: float
    nadal_limit: float
    flange_model: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON form (``reasons`` as a list)."""
        return {"valid": self.valid, "reasons": list(self.reasons),
                "excursion_limit_m": self.excursion_limit_m,
                "flange_deflection_limit_m": self.flange_deflection_limit_m,
                "nadal_limit": self.nadal_limit, "flange_model": self.flange_model}


@dataclass(frozen=True)
class LateralSummary:
    """Lateral figures of a run (:mod:`railride.fmbs.flange` defines them).

    Attributes
    ----------
    max_lateral_excursion_m : float
        Largest lateral excursion of a wheelset's lowest points, whole run [m].
    flange_contact_share : float
        Fraction of the analysed time with any wheel in flange contact [-].
    flange_contact_share_by_wheel : dict
        Wheel (``1L`` ... ``4R``) -> its fraction [-].
    y_over_q_max : float
        Largest Y/Q of any wheel in the analysed time [-].
    y_over_q_max_by_wheel : dict
        Wheel -> its largest Y/Q [-].
    max_axle_lateral_excursion_m : float
        The largest excursion of the axle centres, whole run [m].
    max_flange_deflection_m : float
        Largest flange deflection (or excursion past the clearance without flange) [m].
    validity : ContactValidity
    """

    max_lateral_excursion_m: float
    flange_contact_share: float
    flange_contact_share_by_wheel: dict[str, float]
    y_over_q_max: float
    y_over_q_max_by_wheel: dict[str, float]
    max_axle_lateral_excursion_m: float
    max_flange_deflection_m: float
    validity: ContactValidity

    def to_dict(self) -> dict[str, Any]:
        """The figures, ``validity`` as a dict and ``lateral_definitions``."""
        return {"max_lateral_excursion_m": self.max_lateral_excursion_m,
                "flange_contact_share": self.flange_contact_share,
                "flange_contact_share_by_wheel": dict(self.flange_contact_share_by_wheel),
                "y_over_q_max": self.y_over_q_max,
                "y_over_q_max_by_wheel": dict(self.y_over_q_max_by_wheel),
                "max_axle_lateral_excursion_m": self.max_axle_lateral_excursion_m,
                "max_flange_deflection_m": self.max_flange_deflection_m,
                "validity": self.validity.to_dict(),
                "lateral_definitions": dict(LATERAL_DEFINITIONS)}


@dataclass(frozen=True)
class ContactLoss:
    """Wheels released during a run (negative normal force; no tensile contact).

    Attributes
    ----------
    wheels : dict
        Wheel -> ``{"releases": count, "time_s": released time [s]}``, only wheels that
        were released at least once.
    """

    wheels: dict[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def lost(self) -> bool:
        """Any wheel released."""
        return bool(self.wheels)

    def to_dict(self) -> dict[str, Any]:
        """``{"lost": bool, "wheels": {...}}``."""
        return {"lost": self.lost, "wheels": {k: dict(v) for k, v in self.wheels.items()}}


@dataclass(frozen=True)
class RunDiagnostics:
    """Diagnostics of one 3-D run (SI units; see the module docstring for timing).

    Attributes
    ----------
    analysis_start_s : float
        Start of the analysed record (end of the lead-in) [s].
    duration_s : float
        Analysed duration [s].
    static_wheel_loads_n : dict
        Wheel -> static normal load after settling on the rails at t = 0 [N].
    min_wheel_load_n : float
        Smallest wheel load of any wheel over the run [N].
    min_linear_wheel_load_n : float
        Smallest linear normal force evaluated before the steps [N] (negative: released).
    contact : ContactLoss
    floor_sensors : dict
        Position -> floor sensor location [m] (nearest FE node for a flexible body).
    carbody_reference_m : list of float
        Car-body reference point [m].
    flange_clearance_exceeded : bool
        Lateral excursion beyond the flange clearance.
    lateral : LateralSummary
    wall_time_s : float
        Wall time of the time integration [s].
    realtime_factor : float
        Simulated time / wall time [-].
    steps : int
        Solver steps.
    steps_per_s : float
        Steps per second of wall time [1/s].
    callback_time_s : float
        Wall time spent in the Python step callback [s].
    callback_share : float
        Its share of the wall time [-].
    solver_statistics : dict
        :func:`solver_statistics` plus ``exudyn_allocations``.
    """

    analysis_start_s: float
    duration_s: float
    static_wheel_loads_n: dict[str, float]
    min_wheel_load_n: float
    min_linear_wheel_load_n: float
    contact: ContactLoss
    floor_sensors: dict[str, list[float]]
    carbody_reference_m: list[float]
    flange_clearance_exceeded: bool
    lateral: LateralSummary
    wall_time_s: float
    realtime_factor: float
    steps: int
    steps_per_s: float
    callback_time_s: float
    callback_share: float
    solver_statistics: dict[str, Any]

    @property
    def valid(self) -> bool:
        """The run stayed inside the contact model's validity."""
        return self.lateral.validity.valid

    def to_dict(self) -> dict[str, Any]:
        """The metadata entries of the run (keys and order as in ``SimulationResult.metadata``)."""
        return {
            "analysis_start_s": self.analysis_start_s,
            "duration_s": self.duration_s,
            "static_wheel_loads_n": dict(self.static_wheel_loads_n),
            "wheel_loads_n": dict(self.static_wheel_loads_n),
            "min_wheel_load_n": self.min_wheel_load_n,
            "min_linear_wheel_load_n": self.min_linear_wheel_load_n,
            "contact": self.contact.to_dict(),
            "floor_sensors": {k: list(v) for k, v in self.floor_sensors.items()},
            "carbody_reference_m": list(self.carbody_reference_m),
            "max_lateral_wheelset_displacement_m": self.lateral.max_axle_lateral_excursion_m,
            "flange_clearance_exceeded": self.flange_clearance_exceeded,
            **self.lateral.to_dict(),
            "wall_time_s": self.wall_time_s,
            "realtime_factor": self.realtime_factor,
            "steps": self.steps,
            "steps_per_s": self.steps_per_s,
            "callback_time_s": self.callback_time_s,
            "callback_share": self.callback_share,
            "solver_statistics": dict(self.solver_statistics),
        }

    def timing(self) -> dict[str, Any]:
        """Wall time, steps, steps per second and callback share (the CLI's solver block)."""
        return {"wall_time_s": self.wall_time_s, "steps": self.steps,
                "steps_per_s": self.steps_per_s, "callback_share": self.callback_share}


def solver_statistics(mbs: Any, n_steps: int, cpu_s: float, callback_s: float
                      ) -> dict[str, Any]:
    """Newton statistics and (if collected) Exudyn's timer breakdown of the last run.

    ``cpu_time_s`` is the process CPU time of the time integration (less sensitive to a
    shared machine than the wall time), ``callback_time_s`` the wall time in the Python
    step callback, ``timers_s`` Exudyn's own timers [s] (zero unless
    ``SolverSettings.timers``; Exudyn's fast module has none).
    """
    solver = mbs.sys.get("dynamicSolver") if hasattr(mbs, "sys") else None
    out: dict[str, Any] = {"cpu_time_s": float(cpu_s), "callback_time_s": float(callback_s)}
    if solver is None:
        return out
    it, timer = solver.it, solver.timer
    out.update({"newton_iterations": int(it.newtonStepsCount),
                "newton_iterations_per_step": it.newtonStepsCount / max(1, n_steps),
                "jacobian_updates": int(it.newtonJacobiCount)})
    parts = {k: float(getattr(timer, k)) for k in TIMER_NAMES}
    if sum(parts.values()) > 0:   # Exudyn measures "total" always, the parts only when asked
        out["timers_s"] = {"total": float(timer.total), **parts}
    return out
