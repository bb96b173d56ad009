"""Time-integration settings of the 3-D model and a quiet context for Exudyn's solvers.

Solver: Exudyn's implicit generalized-alpha at a fixed step (adaptive step off, so the one
``PreStepUserFunction`` runs once per step), modified Newton with tolerances scaled to the
force level (:class:`SolverSettings`).
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import asdict, dataclass
from typing import Any

import exudyn as exu

from ..errors import InputError
from ..schemes import SUSPENSION_FORMULATIONS

__all__ = ["SolverSettings", "VEHICLE_FORMULATIONS", "quiet_exudyn"]

VEHICLE_FORMULATIONS = ("multibody", "linearised")
"""How a 3-D run is integrated: Exudyn's nonlinear multibody system (the reference and
default) or the linear time-invariant system about the static state
(:mod:`railride.fmbs.linear_run`)."""


@dataclass(frozen=True)
class SolverSettings:
    """Time-integration settings of the 3-D model.

    Attributes
    ----------
    step_s : fixed step h [s]; 2 ms gives Wk RMS within 0.3 % of a 1 ms run with tight
        Newton tolerances (rigid: 0.02 %; benchmarks/fmbs.py reports both) at 2-3x the speed
    spectral_radius : generalized-alpha rho_inf (numerical damping of modes above ~1/h)
    relative_tolerance, absolute_tolerance : Newton tolerances (absolute in the residual's
        units per coordinate, N or N m)
    output_every : store the sensors every this many steps
    dense : dense LU (faster than the sparse solver for a few hundred coordinates)
    carbody_formulation : flexible car body as the constant-mass small-rotation body
        (``"constant-mass"``, the default, :mod:`railride.carbody_fe.ffrf`; Wk RMS within
        0.2 % of the reference at 1.5-1.7x its speed, docs/speed.md) or as Exudyn's
        ``ObjectFFRFreducedOrder`` (``"ffrf"``, the reference); unused for the rigid car body
    suspension_formulation : the suspension elements as their Exudyn connectors
        (``"connectors"``, the reference and default) or as one linear element about the
        static state (``"linear"``, :mod:`railride.fmbs.linear_suspension`); the contact
        stays nonlinear
    vehicle_formulation : how the run is integrated: ``"multibody"`` (Exudyn's time
        integration of the nonlinear system, the reference and default) or ``"linearised"``
        (the vehicle linearised about its static state as a linear time-invariant system,
        discretised exactly and stepped with the track and the controller in the loop,
        :mod:`railride.fmbs.linear_run`; no loss of contact (a pulling contact is warned
        of), the flange stops kept)
    linear_modal : the linearised run steps the sampled plant in modal coordinates
        (element-wise, :mod:`railride.fmbs.linear_loop`): passive runs, and controlled runs
        above 300 states of plant and controller; ``False``: always dense matrices
    linear_rod_terms : the linearised run keeps the stiff rods' (traction rods and links)
        force beyond its linear part, exactly (their ``s^2 / 2L`` length change as their
        ends move across them, and the rotation of their axial force), with the flange
        stops entering by first-order hold (:mod:`railride.fmbs.linear_loop`); on by
        default: without it the controlled runs' Wk RMS is up to 0.6 % from the multibody
        run's on the 10 s benchmark and up to 4 % on the tests' short runs (the controller
        removes the linear response, the geometric term stays); ``False`` steps 3-4 times
        faster with a controller and 5-8 times without (docs/speed.md)
    timers : collect Exudyn's solver timers (the breakdown in ``metadata["solver_statistics"]``;
        off by default, each timer call costs a little)
    """

    step_s: float = 2.0e-3
    spectral_radius: float = 0.8
    relative_tolerance: float = 2.0e-3
    absolute_tolerance: float = 10.0
    output_every: int = 1
    dense: bool = True
    carbody_formulation: str = "constant-mass"
    suspension_formulation: str = SUSPENSION_FORMULATIONS[0]
    timers: bool = False
    vehicle_formulation: str = VEHICLE_FORMULATIONS[0]
    linear_modal: bool = True
    linear_rod_terms: bool = True

    def __post_init__(self) -> None:
        from ..carbody_fe.ffrf import FORMULATIONS

        if self.carbody_formulation not in FORMULATIONS:
            raise InputError(f"car-body formulation {self.carbody_formulation!r}; expected one "
                             f"of {', '.join(FORMULATIONS)}")
        if self.suspension_formulation not in SUSPENSION_FORMULATIONS:
            raise InputError(f"suspension formulation {self.suspension_formulation!r}; "
                             f"expected one of {', '.join(SUSPENSION_FORMULATIONS)}")
        if self.vehicle_formulation not in VEHICLE_FORMULATIONS:
            raise InputError(f"vehicle formulation {self.vehicle_formulation!r}; expected one "
                             f"of {', '.join(VEHICLE_FORMULATIONS)}")
        if not (math.isfinite(self.step_s) and 0 < self.step_s <= 0.01):
            raise InputError(f"solver step {self.step_s!r} s; expected 0 < h <= 0.01 s")
        if not 0.0 <= self.spectral_radius <= 1.0:
            raise InputError(f"spectral radius {self.spectral_radius!r}; expected 0 ... 1")
        if int(self.output_every) != self.output_every or self.output_every < 1:
            raise InputError(f"output_every {self.output_every!r}; expected an integer >= 1")

    @property
    def fs_hz(self) -> float:
        """Output sample rate [Hz]."""
        return 1.0 / (self.step_s * self.output_every)

    def to_dict(self) -> dict[str, Any]:
        from .._exudyn import loaded_module_name

        method = ("Exudyn generalized-alpha, fixed step, modified Newton"
                  if self.vehicle_formulation == "multibody" else
                  "linearised about the static state, exact discretisation (matrix "
                  "exponential), fixed step")
        return {"method": method,
                **asdict(self), "fs_hz": self.fs_hz, "exudyn_module": loaded_module_name()}

    def simulation_settings(self, n_steps: int) -> "exu.SimulationSettings":
        sim = exu.SimulationSettings()
        ti = sim.timeIntegration
        ti.numberOfSteps = int(n_steps)
        ti.endTime = n_steps * self.step_s
        ti.adaptiveStep = False
        ti.verboseMode = 0
        ti.generalizedAlpha.spectralRadius = self.spectral_radius
        ti.newton.relativeTolerance = self.relative_tolerance
        ti.newton.absoluteTolerance = self.absolute_tolerance
        ti.newton.useModifiedNewton = True
        sim.solution.file.write = False
        sim.solution.sensors.writePeriod = self.step_s * self.output_every * (1 - 1e-9)
        sim.show.statistics = False
        sim.show.computationTime = bool(self.timers)   # Exudyn collects its timers then
        sim.linearSolver.solverType = (exu.LinearSolverType.EXUdense if self.dense
                                       else exu.LinearSolverType.EigenSparse)
        return sim


@contextlib.contextmanager
def quiet_exudyn():
    """Exudyn's own console output off (its solver-failure banner, statistics and hints);
    failures reach the caller as exceptions and are reported in one line."""
    before = exu.config.printToConsole
    exu.config.printToConsole = False
    try:
        yield
    finally:
        exu.config.printToConsole = before
