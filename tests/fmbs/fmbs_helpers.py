"""Helpers of the 3-D model tests (harmonic inputs, sine fits, a small sampled system)."""

from __future__ import annotations

import numpy as np


def harmonic_inputs(vehicle, speed_ms, f_hz, amplitude_m, duration_s, step_s,
                    in_phase=True, channel="vertical"):
    """WheelInputs with a harmonic channel: in phase at all axles, or as a track profile."""
    from railride.track import WheelInputs

    t = np.arange(int(round(duration_s / step_s)) + 1) * step_s
    x = np.asarray(vehicle.axle_x, dtype=float)
    delay = np.zeros(4) if in_phase else (x[0] - x) / speed_ms
    w = 2 * np.pi * f_hz
    arg = w * (t[None, :] - delay[:, None])
    z, dz = amplitude_m * np.sin(arg), amplitude_m * w * np.cos(arg)
    zero = np.zeros_like(z)
    fields = {k: zero for k in ("displacement", "velocity", "alignment", "alignment_velocity",
                                "cross_level", "cross_level_velocity", "gauge",
                                "gauge_velocity")}
    key = "displacement" if channel == "vertical" else channel
    fields[key], fields["velocity" if channel == "vertical" else f"{channel}_velocity"] = z, dz
    return WheelInputs(time_s=t, speed_ms=speed_ms, axle_x_m=x,
                       track_distance_m=speed_ms * t[None, :] + x[:, None], source="harmonic",
                       **fields)


def sine_fit(t, y, f_hz):
    """Amplitude and phase of the f_hz component of y(t) (least squares)."""
    w = 2 * np.pi * f_hz
    a = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(a, y, rcond=None)
    return float(np.hypot(c[0], c[1])), float(np.arctan2(c[1], c[0]))


def lever_rule_wheelset_loads(vehicle, body_mass, body_cog_x, mass_at_bogies=0.0):
    """Static load of each wheelset (both wheels) [N], front first, in closed form.

    The car body (``body_mass`` [kg], centre of gravity at ``body_cog_x`` [m]) rests on the
    two bogies at x = +-Lt: the lever rule splits its weight (statically determinate). Each
    bogie's share, its frame and ``mass_at_bogies`` [kg] (a mass above each bogie centre, as
    the flexible body's bolsters) go half to each of its wheelsets, which add their own
    weight and their two axle-boxes'.
    """
    from railride.schemes import GRAVITY

    lt = vehicle.bogie.semi_base
    body = body_mass * GRAVITY
    share = (body * (lt + body_cog_x) / (2 * lt), body * (lt - body_cog_x) / (2 * lt))
    unsprung = (vehicle.wheelset.mass + 2 * vehicle.axlebox.mass) * GRAVITY
    return np.array([(share[b] + (vehicle.bogie.mass + mass_at_bogies) * GRAVITY) / 2
                     + unsprung for b in (0, 0, 1, 1)])


def roll_moments(fm, loads):
    """Moments about the track centreline (x axis at rail level) in the current state [N m]:
    of the wheel loads, ``sum N y_wheel``, and of the weights, ``sum m g y_cog``.

    In static equilibrium they are equal (the other contact forces are lateral and act at
    one height, summing to zero). Positions are the deformed ones, so the lateral shift of
    the centres of gravity as the bodies roll on their springs is included.
    """
    import exudyn as exu

    from railride.schemes import GRAVITY
    from railride.fmbs.flexible import FlexibleCarbody

    mbs, model, v = fm.mbs, fm.model, fm.vehicle
    pos = exu.OutputVariableType.Position

    def y(node):
        return float(mbs.GetNodeOutput(node, pos)[1])

    weights = [(y(n), v.bogie.mass) for n in model.bogie_nodes]
    weights += [(y(n), v.wheelset.mass) for n in model.wheelset_nodes]
    weights += [(y(n), v.axlebox.mass) for n in model.axlebox_nodes.values()]
    cb = fm.carbody
    if isinstance(cb, FlexibleCarbody):
        m = np.asarray(cb.basis.nodal_mass, dtype=float)
        p = np.array([mbs.GetObjectOutputSuperElement(cb.body, pos, i) for i in range(len(m))])
        weights.append((float(m @ p[:, 1] / m.sum()), float(m.sum())))
        weights += [(y(n), v.carbody.bolster.mass) for n in cb.node_numbers[2:]]
    else:
        weights.append((y(cb.node_numbers[0]), cb.mass))
    of_weights = GRAVITY * sum(yy * mm for yy, mm in weights)
    b = v.wheelset.contact_semi_distance
    of_loads = 0.0
    for tag, load in loads.items():
        side = 1.0 if tag.endswith("L") else -1.0
        of_loads += load * (side * b + y(model.wheelset_nodes[int(tag[:-1]) - 1]))
    return of_loads, of_weights


def centreline_vehicle(vehicle):
    """The vehicle with every car-body equipment item moved to y = 0: the same masses and
    the same longitudinal centre of gravity, the centre of gravity on the centreline (the
    default build-up has it a few mm to the left), so the car is left/right symmetric."""
    import dataclasses

    cb = vehicle.carbody
    items = tuple(dataclasses.replace(e, y=0.0) for e in cb.equipment)
    return dataclasses.replace(vehicle, carbody=dataclasses.replace(cb, equipment=items))


def short_run_wk(vehicle, flexible, track, speed_ms, settings, actuators=None):
    """A 2 s run after a 1 s lead-in (the formulation comparisons): (Wk RMS by position,
    result)."""
    from railride.comfort.ride import ride_metrics
    from railride.fmbs import simulate_track

    r = simulate_track(vehicle, track, speed_ms, duration_s=2.0, lead_in_s=1.0,
                       flexible=flexible, actuators=actuators, settings=settings)
    return ride_metrics(r).rms_wk, r


class Runaway:
    """A user controller (two devices) whose force grows tenfold every 20 ms, whatever it
    measures, sampled every ``dt_s`` [s]."""

    def __init__(self, dt_s: float) -> None:
        self.dt_s = float(dt_s)
        self.force = 1.0

    def step(self, measurements):
        self.force *= 10.0 ** (self.dt_s / 0.02)
        return np.array([self.force, self.force])


def oscillator_chain(step_s, n_modes=6, n_readings=4, seed=0):
    """A sampled chain of damped oscillators (1-12 Hz) with 16 inputs and ``n_readings``
    position readings: ``(A, ad, b0, b1, Y, rng)``, ``rng`` the generator after drawing
    the input columns and the readings."""
    from railride.fmbs.linear_system import discretise_foh_zoh

    rng = np.random.default_rng(seed)
    n = n_modes
    w = 2 * np.pi * np.linspace(1.0, 12.0, n)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.diag(w ** 2) + 5.0 * (np.eye(n, k=1) + np.eye(n, k=-1))
    A[n:, n:] = -np.diag(0.1 * w)
    B = np.vstack([np.zeros((n, 16)), rng.normal(size=(n, 16))])
    ad, b0, b1, _ = discretise_foh_zoh(A, B, np.zeros((2 * n, 0)), step_s)
    Y = np.hstack([rng.normal(size=(n_readings, n)), np.zeros((n_readings, n))])
    return A, ad, b0, b1, Y, rng
