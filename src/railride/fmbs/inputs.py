"""Per-step rail inputs of the wheel-rail contacts and the loss-of-contact monitor.

Each wheel's contact ``RigidBodySpringDamper`` sees its rail through its offset, which a
``PreStepUserFunction`` sets once per step (adaptive step off, so the callback runs once
per step, with ``t`` the end of the step, where the implicit integrator evaluates the
forces): ``(0, y_rail, z_rail + (c_n / k_n) (dz_rail/dt - s sigma_z dy_rail/dt), 0, 0,
0)`` (``sigma_z`` the normal slope of :mod:`railride.fmbs.contact`).
The last term carries the rail's velocity into the normal damping force (the force is
linear, so it may come through the offset of the spring). Rail displacement *and*
velocity are exact cubic-spline values of the track at the contact point
(``railride.track.wheel_inputs``), not differences of sampled offsets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..track import WheelInputs
from .assembly import VehicleModel, to_axle_frame
from .geometry import SIDES


@dataclass(frozen=True)
class RailInputs:
    """Rail inputs of the eight wheels at every step time ``n h`` (n = 0 .. n_steps).

    Attributes
    ----------
    step_s : h [s]
    z, y, dz, dy : rail height, lateral position and their rates, shape (n+1, 8) [m, m/s]
    side_slope : ``s sigma_z`` of each wheel (normal slope, :mod:`railride.fmbs.contact`),
        shape (8,) [-]
    velocity_offsets : compression rate of the rail ``dz - s sigma_z dy``, (n+1, 8) [m/s]
    """

    step_s: float
    z: np.ndarray
    y: np.ndarray
    dz: np.ndarray
    dy: np.ndarray
    side_slope: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "velocity_offsets", self.dz - self.side_slope * self.dy)

    def connector_offsets(self, model: VehicleModel) -> np.ndarray:
        """Offsets of the eight contact connectors at every step, shape (n+1, 8, 6) [m],
        in the connectors' axle frame (see :func:`railride.fmbs.assembly.to_axle_frame`)."""
        out = np.empty(self.z.shape + (6,))
        for k, tag in enumerate(model.wheel_names):
            side = 1 if tag[1] == "L" else -1
            out[:, k] = model.contacts[tag].connector_offset(side, self.z[:, k], self.y[:, k],
                                                             self.dz[:, k], self.dy[:, k])
        return to_axle_frame(out)

    @property
    def n_steps(self) -> int:
        return int(self.z.shape[0] - 1)

    @classmethod
    def from_wheel_inputs(cls, inputs: WheelInputs, model: VehicleModel,
                          step_s: float) -> "RailInputs":
        """Rail inputs from :func:`railride.track.wheel_inputs` sampled at ``n step_s``."""
        t = np.asarray(inputs.time_s)
        n = t.size - 1
        if inputs.n_axles != 4:
            raise InputError(f"wheel inputs have {inputs.n_axles} axles; expected 4")
        if not np.allclose(t, np.arange(n + 1) * step_s, rtol=0, atol=1e-9 * max(1, t[-1])):
            raise InputError("wheel inputs must be sampled at the solver step times 0, h, 2h, ...")
        z, y, dz, dy = (np.empty((n + 1, 8)) for _ in range(4))
        side_slope = np.empty(8)
        rails = {s: inputs.rail("left" if s > 0 else "right") for s in SIDES}
        for k, (i, s) in enumerate((i, s) for i in range(4) for s in SIDES):
            rail = rails[s]
            z[:, k], dz[:, k] = rail["vertical"][i], rail["vertical_velocity"][i]
            y[:, k], dy[:, k] = rail["lateral"][i], rail["lateral_velocity"][i]
            side_slope[k] = s * model.contacts[f"{i + 1}{'L' if s > 0 else 'R'}"].normal_slope
        return cls(float(step_s), z, y, dz, dy, side_slope)

    def with_ramp(self, ramp_s: float) -> "RailInputs":
        """The inputs faded in over ``ramp_s`` [s] with ``w = (1 - cos(pi t / T)) / 2``.

        The vehicle settles on a perfect track and starts at rest; a sudden rail velocity
        at t = 0 would hit the unsprung masses like an impact (0.1 m/s against the Hertz
        contact is ~100 kN). Displacements are multiplied by ``w`` and velocities become
        ``w dz/dt + dw/dt z``, so both stay consistent.
        """
        if ramp_s <= 0:
            return self
        t = np.arange(self.z.shape[0]) * self.step_s
        x = np.clip(t / ramp_s, 0.0, 1.0)
        w = (0.5 * (1.0 - np.cos(np.pi * x)))[:, None]
        dw = np.where(t < ramp_s, 0.5 * np.pi / ramp_s * np.sin(np.pi * x), 0.0)[:, None]
        return RailInputs(self.step_s, w * self.z, w * self.y, w * self.dz + dw * self.z,
                          w * self.dy + dw * self.y, self.side_slope)

    @classmethod
    def zeros(cls, n_steps: int, step_s: float, side_slope: np.ndarray | None = None
              ) -> "RailInputs":
        """A perfect track."""
        a = np.zeros((n_steps + 1, 8))
        return cls(step_s, a, a, a, a, np.zeros(8) if side_slope is None else side_slope)


class ContactMonitor:
    """Normal force of each wheel from the current state, for the loss-of-contact check.

    ``N = N0 + k_n u + c_n du/dt`` with the compression
    ``u = z_rail - s sigma_z y_rail + s sigma_z (y_w + r0 roll) - z_w - s e roll`` of
    :mod:`railride.fmbs.contact`, evaluated as two small matrix products with the state.
    """

    def __init__(self, mbs, model: VehicleModel) -> None:
        tags = model.wheel_names
        n_q = mbs.systemData.ODE2Size()
        g = np.zeros((8, n_q))
        cons = [model.contacts[t] for t in tags]
        for k, tag in enumerate(tags):
            i0 = mbs.GetNodeODE2Index(model.wheelset_nodes[int(tag[0]) - 1])
            s = 1.0 if tag[1] == "L" else -1.0
            con = cons[k]
            g[k, i0 + 1] = s * con.normal_slope
            g[k, i0 + 2] = -1.0
            # roll (small angle): lowest point moves by r0 phi sideways, s e phi vertically
            g[k, i0 + 3] = s * (con.normal_slope * con.wheel_radius - con.contact_semi_distance)
        self.kn = np.array([c.normal_stiffness for c in cons])
        self.cn = np.array([c.normal_damping for c in cons])
        self.n0 = np.array([c.static_load for c in cons])
        self.kg = self.kn[:, None] * g
        self.cg = self.cn[:, None] * g
        # second order: the axle point at +-e moves inwards by e roll^2 / 2 when the wheelset
        # rolls (cross level rolls it by a few mrad: ~1 kN); the connector has it exactly
        self.roll_index = np.array([mbs.GetNodeODE2Index(model.wheelset_nodes[int(t[0]) - 1]) + 3
                                    for t in tags])
        self.roll_quadratic = -0.5 * self.kn * np.array(
            [c.normal_slope * c.contact_semi_distance for c in cons])
        self.mbs = mbs

    def rail_forces(self, rails: RailInputs) -> np.ndarray:
        """``N0 + k_n (z - s sigma_z y) + c_n (dz - s sigma_z dy)`` of the rails, (n+1, 8) [N]."""
        return (self.n0 + self.kn * (rails.z - rails.side_slope * rails.y)
                + self.cn * rails.velocity_offsets)

    def normal_forces(self, rail_force: np.ndarray, q: np.ndarray | None = None,
                      q_t: np.ndarray | None = None) -> np.ndarray:
        """Linear normal forces [N] of the eight wheels for the current state (or for the
        coordinates ``q`` and velocities ``q_t`` given)."""
        if q is None or q_t is None:
            sd = self.mbs.systemData
            q, q_t = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t()
        roll = q[self.roll_index]
        return rail_force + self.kg @ q + self.cg @ q_t + self.roll_quadratic * roll * roll
