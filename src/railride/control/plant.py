"""The 9-DOF plant of a mechatronic scheme, with the actuator lag, for design and simulation.

:class:`ControlPlant` joins the 9-DOF state space of a scheme (residual passive damping in
the stage that carries the devices, see :func:`railride.ninedof.parameters_from_vehicle`)
with one first-order lag per device (seed Eq. 8)::

    states   x = [9-DOF states (18), force_<d> (one per device)]
    inputs     = [z_w1..4, dz_w1..4, cmd_<d>]        track [m, m/s], device commands [N]
    outputs    = [9-DOF OUTPUTS, force_<d>]          the applied device forces [N]

Devices ``<d>`` are ``s1, s2`` (one per bogie, secondary) or ``p1..p4`` (one per wheelset,
primary). Since the applied force is a state, no output has a direct feed-through from a
command: a discrete controller never closes an algebraic loop.

:meth:`ControlPlant.discretise` gives the exact sampled model: track inputs piecewise
linear between samples (first-order hold, as :func:`railride.ninedof.simulate_linear`),
device commands held over each interval (zero-order hold, as a digital controller).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..ninedof import LinearSystem, NineDofModel, NineDofParameters, parameters_from_vehicle
from ..ninedof.model import ACCELERATION_OUTPUTS, TRACK_INPUTS
from ..ninedof.simulate import foh_matrices
from ..schemes import MECHATRONIC, device_names, stage_of  # noqa: F401 (re-exported)
from ..vehicle import Vehicle
from .actuators import FirstOrderLag, SemiActiveLaw, lag_from_mechatronic

#: The mechatronic schemes (:data:`railride.schemes.MECHATRONIC`).
MECHATRONIC_SCHEMES = MECHATRONIC
CAR_BODY_ACCELERATIONS = ACCELERATION_OUTPUTS[:3]
#: Bogie-pitch coordinates. In the seed's vertical model they never reach a car-body or
#: bogie-centre accelerometer (the secondary suspension acts at the bogie centre, the
#: primary pair is symmetric about it), so the secondary design model leaves them out (seed
#: Section 3.1), but only where that is exact: no kept state, no output depends on them
#: (:meth:`ControlPlant.design_model`). In the FE-matched model the traction links couple
#: bogie pitch to the car body's longitudinal motion and bending, so there they stay: cut
#: out (pitch held at zero), the car-centre response to one track profile under the four
#: axles at 120 km/h is about 6 times too small at 7 Hz (``tests/control/test_plant.py``).
#: The primary stage always keeps them: its four forces drive bogie pitch directly.
BOGIE_PITCH_STATES = ("theta_t1", "theta_t2", "dtheta_t1", "dtheta_t2")


@dataclass(frozen=True)
class DiscretePlant:
    """Sampled plant ``x[k+1] = Ad x[k] + Bw0 w[k] + Bw1 w[k+1] + Bu u[k]``,
    ``y[k] = C x[k] + Dw w[k]`` (``w`` track inputs, ``u`` device commands held)."""

    dt_s: float
    Ad: np.ndarray
    Bw0: np.ndarray
    Bw1: np.ndarray
    Bu: np.ndarray
    C: np.ndarray
    Dw: np.ndarray
    output_names: tuple[str, ...]

    def rows(self, names: tuple[str, ...] | list[str]) -> tuple[np.ndarray, np.ndarray]:
        """(C, Dw) rows of the named outputs."""
        idx = [self.output_names.index(n) for n in names]
        return self.C[idx], self.Dw[idx]


@dataclass(frozen=True)
class ControlPlant:
    """9-DOF plant of one mechatronic scheme with its device lags (see module docstring).

    Build with :meth:`from_vehicle`.
    """

    scheme: str
    stage: str
    params: NineDofParameters
    lag: FirstOrderLag
    semi_active: SemiActiveLaw | None
    system: LinearSystem

    @classmethod
    def from_vehicle(cls, vehicle: Vehicle, scheme: str,
                     response_time_s: float | None = None,
                     carbody: str = "beam") -> "ControlPlant":
        """Plant of ``scheme`` for ``vehicle``.

        Parameters
        ----------
        vehicle
            Vehicle description (``[mechatronic]`` gives T_r and the damper limits).
        scheme
            One of :data:`MECHATRONIC_SCHEMES`.
        response_time_s
            Device response time T_r [s]; default the vehicle's ``actuator_response_time``.
        carbody
            Car body of the simplified model, ``"beam"`` or ``"fe"``
            (:func:`railride.ninedof.parameters_from_vehicle`).
        """
        stage = stage_of(scheme)
        params = parameters_from_vehicle(vehicle, scheme, carbody)
        lag = lag_from_mechatronic(vehicle.mechatronic, response_time_s)
        semi = (SemiActiveLaw.from_mechatronic(vehicle.mechatronic)
                if scheme.startswith("semi-active") else None)
        sys = NineDofModel.from_parameters(params, stage).state_space()
        return cls(scheme, stage, params, lag, semi, _with_lag(sys, lag, device_names(stage)))

    @property
    def devices(self) -> tuple[str, ...]:
        """Device labels (``s1, s2`` or ``p1..p4``)."""
        return device_names(self.stage)

    @property
    def n_devices(self) -> int:
        return len(self.devices)

    @property
    def command_names(self) -> tuple[str, ...]:
        """Input names of the device commands (``cmd_s1``...)."""
        return tuple(f"cmd_{d}" for d in self.devices)

    @property
    def force_names(self) -> tuple[str, ...]:
        """Output names of the applied device forces (``force_s1``...) [N]."""
        return tuple(f"force_{d}" for d in self.devices)

    @property
    def vrel_names(self) -> tuple[str, ...]:
        """Relative velocities across the devices (``vrel_s1``...) [m/s], dissipative sense."""
        return tuple(f"vrel_{d}" for d in self.devices)

    def pole_labeller(self) -> Callable[[np.ndarray], str]:
        """Names a pole of this plant's loops by the 9-DOF coordinate with the largest share
        of its kinetic energy (``Re(conj(v_i) (M v)_i)`` over the velocity part ``v`` of the
        plant part of its eigenvector)."""
        model = NineDofModel.from_parameters(self.params, self.stage)
        names, labels = self.system.state_names, model.coordinate_labels
        n = model.M.shape[0]
        first = names.index("d" + names[0])

        def label(vec: np.ndarray) -> str:
            v = vec[first:first + n]
            energy = np.real(np.conj(v) * (model.M @ v))
            return labels[int(np.argmax(energy))]

        return label

    def design_model(self, outputs: tuple[str, ...] | list[str]) -> LinearSystem:
        """Continuous model restricted to the named outputs; without bogie pitch for the
        secondary stage where no kept state and no named output depends on it, so the cut
        is exact (see :data:`BOGIE_PITCH_STATES`).

        Inputs are the track (8) then the commands.
        """
        s = self.system
        rows = s.output_index(list(outputs))
        drop = [i for i, n in enumerate(s.state_names)
                if self.stage == "secondary" and n in BOGIE_PITCH_STATES]
        keep = [i for i in range(len(s.state_names)) if i not in drop]
        if drop and (np.any(s.A[np.ix_(keep, drop)]) or np.any(s.C[np.ix_(rows, drop)])):
            keep = list(range(len(s.state_names)))      # coupled: dropping would not be exact
        return LinearSystem(s.A[np.ix_(keep, keep)], s.B[keep], s.C[np.ix_(rows, keep)],
                            s.D[rows], tuple(s.state_names[i] for i in keep), s.input_names,
                            tuple(outputs))

    def discretise(self, dt_s: float) -> DiscretePlant:
        """Exact sampled model at step ``dt_s`` [s]: FOH track, ZOH commands."""
        s = self.system
        nw = len(TRACK_INPUTS)
        Ad, B0, B1 = foh_matrices(s.A, s.B, dt_s)
        return DiscretePlant(float(dt_s), Ad, B0[:, :nw], B1[:, :nw], B0[:, nw:] + B1[:, nw:],
                             s.C, s.D[:, :nw], s.output_names)


def _with_lag(sys: LinearSystem, lag: FirstOrderLag, devices: tuple[str, ...]) -> LinearSystem:
    """Append one lag per device between the command and the 9-DOF control input."""
    nw = len(TRACK_INPUTS)
    n, nd = sys.A.shape[0], len(devices)
    La, Lb, _, _ = lag.continuous(nd)
    A = np.block([[sys.A, sys.B[:, nw:]], [np.zeros((nd, n)), La]])
    B = np.block([[sys.B[:, :nw], np.zeros((n, nd))], [np.zeros((nd, nw)), Lb]])
    C = np.block([[sys.C, sys.D[:, nw:]], [np.zeros((nd, n)), np.eye(nd)]])
    D = np.vstack([np.hstack([sys.D[:, :nw], np.zeros((sys.C.shape[0], nd))]),
                   np.zeros((nd, nw + nd))])
    forces = tuple(f"force_{d}" for d in devices)
    return LinearSystem(A, B, C, D, sys.state_names + forces,
                        TRACK_INPUTS + tuple(f"cmd_{d}" for d in devices),
                        sys.output_names + forces)
