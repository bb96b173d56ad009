"""3-D multibody vehicle in Exudyn: car body (rigid or FFRF), bogies, wheelsets, axle-boxes,
full suspension, simplified wheel-rail contact and 3-D track input (seed Section 2.2).

See :mod:`railride.fmbs.assembly` for the track-following reference frame and the elements,
:mod:`railride.fmbs.contact` for the contact model and its limits.
"""

from .._exudyn import exudyn_module

exudyn_module()   # before any submodule imports Exudyn: RAILRIDE_EXUDYN picks its module

from .contact import WheelRailContact, hertz_contact, kalker_coefficients, klingel_wavelength
from .control_hook import ActuatorInput
from .eigen import Mode3D, eigenmodes_3d
from .inputs import RailInputs
from .diagnostics import RunDiagnostics
from .run import only_channels, simulate_inputs, simulate_track
from .settings import SolverSettings
from .simulate import LEAD_IN_S, FmbsVehicle
from .wheelset import free_wheelset_run, measured_wavelength

__all__ = [
    "ActuatorInput", "FmbsVehicle", "LEAD_IN_S", "Mode3D", "RailInputs", "RunDiagnostics",
    "SolverSettings",
    "WheelRailContact", "eigenmodes_3d", "free_wheelset_run", "hertz_contact",
    "kalker_coefficients", "klingel_wavelength", "measured_wavelength", "only_channels",
    "simulate_inputs", "simulate_track",
]
