"""Build, statically settle and run the 3-D vehicle (:class:`FmbsVehicle`).

The entry points over wheel inputs or a track are in :mod:`railride.fmbs.run`
(``simulate_inputs``, ``simulate_track``); the solver settings in
:mod:`railride.fmbs.settings`.

Solver: Exudyn's implicit generalized-alpha at a fixed step (adaptive step off, so the one
``PreStepUserFunction`` runs once per step), modified Newton with tolerances scaled to the
force level (the Exudyn defaults, 1e-8 relative and 1e-10 absolute, cost ~10x for forces of
1e5 N and gain nothing here). The vehicle first settles under gravity (``SolveStatic`` with
the rail inputs at t = 0); the static wheel loads are recorded in the metadata.

Loss of contact: before each step the linear normal force of every wheel is evaluated from
the state; a wheel whose force is negative is released (its contact connectors are
switched off, so no creep force either) until the force computed from the geometry is
positive again. Releases are counted and reported in ``metadata["contact"]`` and a
``UserWarning`` is issued; the connectors therefore never pull for more than one step.

Flange contact and lateral figures: :mod:`railride.fmbs.flange` (its stops follow the rails'
lateral inputs where a wheelset is near a flange); the metadata carry ``max_lateral_excursion_m``,
``flange_contact_share``, ``y_over_q_max`` and a ``validity`` verdict.

Run diagnostics (contact, lateral figures, timing, solver statistics) are one
:class:`~railride.fmbs.diagnostics.RunDiagnostics`, carried by the result as
``result.diagnostics`` and merged into its metadata.
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
import warnings
from typing import Any

import exudyn as exu
import numpy as np

from ..errors import InputError, SolverError
from ..results import SimulationResult, package_versions
from ..schemes import GRAVITY, LEAD_IN_S
from ..vehicle import StageDamping, Vehicle
from .assembly import VehicleModel, build_vehicle
from .carbody import RigidCarbody
from .control_hook import ActuatorInput
from .diagnostics import ContactLoss, RunDiagnostics, solver_statistics
from .flange import add_flanges, lateral_summary
from .inputs import ContactMonitor, RailInputs
from .linear_suspension import LinearSuspension, linearise_suspension
from .sensors import (SensorSet, add_relative_lateral, add_sensors, collect_signals,
                      device_dampers, floor_points)
from .settings import SolverSettings, quiet_exudyn


class FmbsVehicle:
    """The 3-D vehicle in one Exudyn system (built once, run once).

    Parameters
    ----------
    vehicle : Vehicle
    speed_ms : float
        Forward speed v [m/s] (enters the creep terms).
    flexible : bool or ModalBasis
        ``False``: rigid car body (:class:`railride.fmbs.carbody.RigidCarbody`). A
        ``railride.carbody_fe`` modal basis (or ``True``: the vehicle's default basis)
        gives the FFRF flexible car body.
    actuators : ActuatorInput, optional
        Controller-driven forces (the stage keeps only the residual damping,
        :meth:`railride.vehicle.Vehicle.vertical_damping`).
    settings : SolverSettings
    damper_coefficients : dict, optional
        Per-element coefficient [N s/m] replacing the passive one of the ``"primary"`` or
        ``"secondary"`` vertical dampers (e.g. a passive car with the dampers removed).
    stage_damping : StageDamping, optional
        Vertical damping of every element instead of the scheme's
        (:meth:`railride.vehicle.Vehicle.vertical_damping`), e.g. a passive car with a
        mechatronic scheme's residual damping.
    floor_sensors : sequence of (x, y), optional
        Extra floor acceleration sensors [m, car-body frame] (signals ``acc_p1`` ...,
        :func:`railride.fmbs.sensors.floor_points`).
    """

    def __init__(self, vehicle: Vehicle, speed_ms: float, flexible: Any = False,
                 actuators: ActuatorInput | None = None,
                 settings: SolverSettings = SolverSettings(),
                 damper_coefficients: dict[str, float] | None = None,
                 stage_damping: StageDamping | None = None,
                 floor_sensors: Any = ()) -> None:
        v = float(speed_ms)
        if not (math.isfinite(v) and 0 < v <= 170):
            raise InputError(f"speed {speed_ms!r} m/s; expected 0 < v <= 170 m/s")
        self.vehicle, self.speed_ms, self.settings = vehicle, v, settings
        self.actuators = actuators
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        if flexible is False or flexible is None:
            self.carbody = RigidCarbody(self.mbs, vehicle)
        else:
            from .flexible import FlexibleCarbody

            self.carbody = FlexibleCarbody(self.mbs, vehicle, None if flexible is True
                                           else flexible,
                                           formulation=settings.carbody_formulation)
        # one definition of the residual damping for both models (Vehicle.vertical_damping)
        damping = stage_damping or vehicle.vertical_damping(
            "passive" if actuators is None else actuators.scheme)
        over = damper_coefficients or {}
        damping = dataclasses.replace(
            damping, primary_damper=over.get("primary", damping.primary_damper),
            secondary_damper=over.get("secondary", damping.secondary_damper))
        self.damping = damping
        self.model: VehicleModel = build_vehicle(self.mbs, vehicle, self.carbody, v, damping)
        self.sensors: SensorSet = add_sensors(self.mbs, self.model,
                                              floor_points(vehicle, floor_sensors))
        self.flanges = add_flanges(self.mbs, self.model.wheelset_nodes, vehicle)
        self.mbs.Assemble()
        self.monitor = ContactMonitor(self.mbs, self.model)
        self.static_state = None
        self.linear_suspension: LinearSuspension | None = None

    # -- rail inputs -------------------------------------------------------------------------
    def _set_rails(self, rails: RailInputs, n: int) -> None:
        off = rails.connector_offsets(self.model)[n]
        for k, tag in enumerate(self.model.wheel_names):
            self.mbs.SetObjectParameter(self.model.contact[tag][0], "offset", off[k].tolist())

    # -- statics -----------------------------------------------------------------------------
    def static_equilibrium(self, rails: RailInputs | None = None) -> dict[str, float]:
        """Settle under gravity on the rails at t = 0; returns the wheel loads [N] by wheel."""
        if rails is not None:
            self._set_rails(rails, 0)
        sim = self.settings.simulation_settings(1)
        sim.staticSolver.verboseMode = 0
        sim.staticSolver.newton.relativeTolerance = 1e-10
        sim.staticSolver.newton.absoluteTolerance = 1e-6
        for obj in self.model.static_supports:
            self.mbs.SetObjectParameter(obj, "activeConnector", True)
        try:
            with quiet_exudyn():
                ok = self.mbs.SolveStatic(sim, updateInitialValues=True)
        except exu.SolverError:
            ok = False
        finally:
            for obj in self.model.static_supports:
                self.mbs.SetObjectParameter(obj, "activeConnector", False)
        if not ok:
            raise SolverError("static equilibrium of the 3-D vehicle did not converge")
        self.static_state = self.mbs.systemData.GetSystemState()
        return self.wheel_loads()

    def wheel_loads(self) -> dict[str, float]:
        """Current normal wheel loads [N] from the contact connectors."""
        out = {}
        for tag, (rbsd, lsd) in self.model.contact.items():
            fr = self.mbs.GetObjectOutput(rbsd, exu.OutputVariableType.ForceLocal)
            fl = self.mbs.GetObjectOutput(lsd, exu.OutputVariableType.ForceLocal)
            out[tag] = float(fr[1] - fl)     # axle frame: y_axle = -z_track
        return out

    def linearise_suspension(self, keep_rods: bool = True) -> LinearSuspension:
        """Replace the suspension (and the flexible car body's bolster mounts) by one linear
        element about the current (static) state (:mod:`railride.fmbs.linear_suspension`);
        the dampers a controller drives and (``keep_rods``) the rods stay connectors."""
        keep = () if self.actuators is None else tuple(
            name for pair in device_dampers(self.actuators.scheme).values() for name in pair)
        elements = {**self.model.elements, **self.carbody.linear_connectors}
        self.linear_suspension = linearise_suspension(self.mbs, elements, keep, keep_rods)
        return self.linear_suspension

    def static_displacement(self) -> float:
        """Largest static displacement from the nominal geometry [m or rad]."""
        return float(np.max(np.abs(self.mbs.systemData.GetODE2Coordinates())))

    # -- dynamics ----------------------------------------------------------------------------
    def run(self, rails: RailInputs, lead_in_s: float = LEAD_IN_S, progress: bool = False,
            metadata: dict | None = None, perturb=None) -> SimulationResult:
        """Settle on the rails at t = 0, integrate over the rail inputs, return the result.

        ``perturb(self)``, if given, is called after the static solve and may change the
        initial state (e.g. an initial lateral velocity, :mod:`railride.fmbs.stability`).
        With ``settings.vehicle_formulation == "linearised"`` the run is that of the linear
        system about the static state (:func:`railride.fmbs.linear_run.run_linearised`).
        """
        if self.settings.vehicle_formulation == "linearised":
            from .linear_run import run_linearised

            return run_linearised(self, rails, lead_in_s, metadata, perturb)
        h = self.settings.step_s
        if abs(rails.step_s - h) > 1e-12:
            raise InputError(f"rail inputs at step {rails.step_s:g} s; solver step is {h:g} s")
        n_steps = rails.n_steps
        static_loads = self.static_equilibrium(rails)
        if self.settings.suspension_formulation == "linear" and self.linear_suspension is None:
            self.linearise_suspension()
        if perturb is not None:
            perturb(self)
        mbs = self.mbs
        every = self.settings.output_every
        n_out = n_steps // every + 1
        active = np.ones((n_out, 8), dtype=bool)
        state = np.ones(8, dtype=bool)
        releases = np.zeros(8, dtype=int)
        released_steps = np.zeros(8, dtype=int)
        min_force = np.full(8, np.inf)
        hook = None if self.actuators is None else self.actuators.bind(
            mbs, self.model, self.sensors, h, n_steps, every)
        contact = self.model.contact
        tags = self.model.wheel_names
        pairs = [contact[t] for t in tags]
        offsets = rails.connector_offsets(self.model).tolist()
        rbsds = [p[0] for p in pairs]
        monitor = self.monitor
        rail_forces = monitor.rail_forces(rails)
        flanges = self.flanges
        move_stops = flanges.enabled and bool(np.any(rails.y))
        if move_stops:
            stop_up, stop_low = flanges.stop_positions(rails.y)
            follow_stops = flanges.follower(mbs, self.model.wheelset_nodes)
        bar = _progress(progress, n_steps)
        inv_h = 1.0 / h
        callback_time = [0.0]

        error: list[BaseException] = []

        def prestep(mbs_, t):
            try:
                return _prestep(mbs_, t)
            except BaseException as exc:  # re-raised after the solver returns
                error.append(exc)
                return False

        set_par = mbs.SetObjectParameter
        sd = mbs.systemData
        all_in = [True]   # every wheel on the rail (the common case: nothing to update)

        def _prestep(mbs_, t):
            c0 = _time.perf_counter()
            n = int(t * inv_h + 0.5)
            off = offsets[n]
            for k in range(8):
                set_par(rbsds[k], "offset", off[k])
            q, q_t = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t()
            if move_stops:
                follow_stops(q, stop_up[n], stop_low[n])
            force = monitor.normal_forces(rail_forces[n - 1], q, q_t)
            np.minimum(min_force, force, out=min_force)
            if not (all_in[0] and force.min() > 0.0):
                now = force > 0.0
                if not np.array_equal(now, state):
                    for k in np.flatnonzero(now != state):
                        set_par(pairs[k][0], "activeConnector", bool(now[k]))
                        set_par(pairs[k][1], "activeConnector", bool(now[k]))
                        if not now[k]:
                            releases[k] += 1
                    state[:] = now
                all_in[0] = bool(state.all())
                if not all_in[0]:
                    released_steps[~state] += 1
                if n % every == 0:
                    active[n // every] = state
            if hook is not None:
                hook(n)
            if bar is not None and n % 500 == 0:
                bar.update(500)
            callback_time[0] += _time.perf_counter() - c0
            return True

        mbs.SetPreStepUserFunction(prestep)
        sim = self.settings.simulation_settings(n_steps)
        alloc0 = np.asarray(exu.special.InfoStat(False))
        t0 = _time.perf_counter()
        cpu0 = _time.process_time()
        try:
            try:
                with quiet_exudyn():
                    ok = mbs.SolveDynamic(sim)
            except exu.SolverError:
                ok = False
        finally:
            wall = _time.perf_counter() - t0
            cpu = _time.process_time() - cpu0
            alloc = np.asarray(exu.special.InfoStat(False)) - alloc0
            if bar is not None:
                bar.close()
            mbs.SetPreStepUserFunction(0)
        if error:
            raise error[0]
        if not ok:
            raise SolverError(f"time integration of the 3-D vehicle failed at t = "
                               f"{mbs.systemData.GetTime():.3f} s of {n_steps * h:g} s (Newton "
                               f"did not converge at step {h:g} s: a diverging run)")
        t, sig, units = collect_signals(mbs, self.model, self.sensors, active)
        centre = add_relative_lateral(sig, units, rails.y, every)
        if hook is not None:
            s2, u2 = hook.signals()
            sig.update(s2)
            units.update(u2)
        sim_time = n_steps * h
        lost = {tag: {"releases": int(releases[k]), "time_s": float(released_steps[k] * h)}
                for k, tag in enumerate(tags) if releases[k]}
        if lost:
            warnings.warn(f"wheel-rail contact lost during the run: {lost} (wheels released, "
                          "no tensile contact forces)", UserWarning, stacklevel=2)
        keep = t >= float(lead_in_s) - 1e-12
        lateral = lateral_summary(
            sig, flanges.forces(mbs) if flanges.enabled else None,
            flanges.contact_point_lateral(mbs) - centre, keep, self.vehicle, static_loads,
            self.model.contacts[tags[0]].normal_slope, lost)
        units.update({k: ("-" if k.startswith("y_over_q") else "m" if k.startswith("y_rel")
                          else "N") for k in sig
                      if k.startswith(("flange_force_", "y_over_q_", "y_rel_contact"))})
        if not lateral.validity.valid:
            warnings.warn("the run left the contact model's validity: "
                          + "; ".join(lateral.validity.reasons), UserWarning, stacklevel=2)
        diagnostics = RunDiagnostics(
            analysis_start_s=float(lead_in_s),
            duration_s=float(sim_time - lead_in_s),
            static_wheel_loads_n=static_loads,
            min_wheel_load_n=float(min(np.min(sig[f"wheel_load_{x}"]) for x in tags)),
            min_linear_wheel_load_n=float(min_force.min()),
            contact=ContactLoss(lost),
            floor_sensors=self.sensors.floor_positions,
            carbody_reference_m=self.sensors.reference_point,
            flange_clearance_exceeded=(lateral.max_lateral_excursion_m
                                       > self.vehicle.wheelset.flange_clearance),
            lateral=lateral,
            wall_time_s=wall,
            realtime_factor=sim_time / wall if wall > 0 else math.inf,
            steps=n_steps,
            steps_per_s=n_steps / wall if wall > 0 else math.inf,
            callback_time_s=callback_time[0],
            callback_share=callback_time[0] / wall if wall > 0 else 0.0,
            solver_statistics={
                **solver_statistics(mbs, n_steps, cpu, callback_time[0]),
                # Exudyn's array/vector/matrix allocations during the run (it warns when they
                # reach the number of Newton iterations)
                "exudyn_allocations": int(max(alloc[0], alloc[2], alloc[4]))})
        meta = {**self.metadata(), **diagnostics.to_dict(), **(metadata or {})}
        return SimulationResult(t, sig, units, meta, diagnostics)

    def metadata(self) -> dict[str, Any]:
        """Model description for results (JSON-serialisable)."""
        con = next(iter(self.model.contacts.values()))
        return {
            "model": "fmbs",
            "scheme": "passive" if self.actuators is None else self.actuators.scheme,
            "vehicle": self.vehicle.name,
            "vehicle_source": self.vehicle.source,
            "vehicle_mass_kg": self.vehicle.total_mass - self.vehicle.carbody_mass
            + self.carbody.mass,
            "carbody": self.carbody.description(),
            "n_flexible_modes": self.carbody.n_flexible_modes,
            "vertical_damping_per_element_ns_per_m": dataclasses.asdict(self.damping),
            "actuators": (None if self.actuators is None
                          else self.actuators.describe(self.vehicle)),
            "speed_ms": self.speed_ms,
            "solver": self.settings.to_dict(),
            "linear_suspension": (None if self.linear_suspension is None
                                  else self.linear_suspension.to_dict()),
            "contact_model": {
                "normal_stiffness_n_per_m": con.normal_stiffness,
                "normal_damping_ns_per_m": con.normal_damping,
                "f11_n": con.f11, "f22_n": con.f22, "f23_nm": con.f23,
                "hertz_a_m": con.hertz.a, "hertz_b_m": con.hertz.b,
                "conicity": con.conicity,
                "contact_angle_parameter": con.contact_angle_parameter,
                "roll_angle_parameter": con.roll_angle_parameter,
                "gravitational_stiffness_n_per_m": con.gravitational_stiffness(),
                "net_lateral_stiffness_n_per_m": con.net_lateral_stiffness(),
                "flange": {"clearance_m": self.vehicle.wheelset.flange_clearance,
                           "stiffness_n_per_m": self.flanges.stiffness,
                           "enabled": self.flanges.enabled},
                "gravity_m_s2": GRAVITY},
            "versions": package_versions(),
        }


def _progress(enabled: bool, total: int):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="step", desc="fmbs", leave=False)
