"""Car-body FE shell model and modal analysis.

Flat triangular shells (Allman membrane with drilling rotations + DKT plate, 6 DOF/node),
sparse assembly, free-free modes by shift-invert Lanczos with rigid-mode separation and mode
labels, the parametric car body of the vehicle file built up from its parts, user surface
meshes, a cached :class:`ModalBasis` and an Exudyn FFRF body built from it. SI units.

Typical use::

    from railride.vehicle import load_vehicle
    from railride.carbody_fe import build_carbody, free_free_modes, modal_basis

    body = build_carbody(load_vehicle())          # shell + parts + interfaces
    res = body.modes(n_modes=30)                   # frequencies, shapes, labels
    basis = modal_basis(load_vehicle())            # cached; feed to add_ffrf_body(mbs, basis)
"""

from .assembly import ShellModel, assemble_mass, assemble_stiffness, rigid_body_vectors
from .basis import ModalBasis, modal_basis
from .carbody import DEFAULT_MESH_SIZE, CarbodyModel, build_carbody
from .classify import classify_modes
from .export import export_mode_shapes, modes_summary
from .geometry import CarbodyGeometry, carbody_mesh, carbody_quads
from .buildup import CarbodyMassProperties, EquippedShell, carbody_mass_properties
from .modal import ModalResult, free_free_modes, solve_lowest
from .usermesh import load_surface_mesh


def add_ffrf_body(*args, **kwargs):  # noqa: D103 - thin lazy wrapper (imports exudyn)
    from .ffrf import add_ffrf_body as _add

    return _add(*args, **kwargs)


add_ffrf_body.__doc__ = "Add the flexible car body to an Exudyn MainSystem (ffrf.add_ffrf_body)."

__all__ = [
    "ShellModel", "assemble_mass", "assemble_stiffness", "rigid_body_vectors",
    "ModalBasis", "modal_basis", "DEFAULT_MESH_SIZE", "CarbodyModel", "build_carbody",
    "classify_modes", "export_mode_shapes", "modes_summary", "CarbodyGeometry",
    "carbody_mesh", "carbody_quads", "CarbodyMassProperties", "EquippedShell",
    "carbody_mass_properties", "ModalResult", "free_free_modes", "solve_lowest",
    "load_surface_mesh", "add_ffrf_body",
]
