"""Mechatronic suspensions on the 9-DOF model: actuators, semi-active dampers, controllers.

* :mod:`.actuators` - device lag (seed Eq. 8) and semi-active clipping law (Eq. 9);
* :mod:`.plant` - the 9-DOF plant of a scheme with its device lags, exact sampling;
* :mod:`.controller` - the discrete :class:`Controller` (9-DOF loop and Exudyn callbacks);
* :mod:`.lqg`, :mod:`.hinf`, :mod:`.weights` - the two designs of the seed's Section 3;
* :mod:`.riccati` - the checked Riccati solutions of the sampled LQG;
* :mod:`.closed_loop` - batched closed-loop time simulation.

Inside railride, python-control is imported as ``import control as ct``; this package is
reached as ``railride.control``.
"""

from .actuators import DiscreteLag, FirstOrderLag, SemiActiveLaw, semi_active_force
from .closed_loop import ClosedLoopCase, iter_closed_loop, simulate_closed_loop
from .controller import Controller, ControllerMatrices, DesignError, check_stable
from .hinf import HinfSettings, design_hinf, generalised_plant
from .lqg import LqgSettings, design_lqg
from .plant import MECHATRONIC_SCHEMES, ControlPlant, stage_of
from .weights import (ActuatorWeight, HinfWeights, NoiseWeight, TrackWeights,
                      fit_track_weights, track_weights_from_inputs)

__all__ = [
    "DiscreteLag", "FirstOrderLag", "SemiActiveLaw", "semi_active_force", "ClosedLoopCase",
    "iter_closed_loop", "simulate_closed_loop", "Controller", "ControllerMatrices",
    "DesignError", "check_stable", "HinfSettings", "design_hinf", "generalised_plant",
    "LqgSettings", "design_lqg", "MECHATRONIC_SCHEMES", "ControlPlant", "stage_of",
    "ActuatorWeight", "HinfWeights", "NoiseWeight", "TrackWeights", "fit_track_weights",
    "track_weights_from_inputs",
]
