"""``railride modes``: free-free modes of the built-in car body or of a user surface mesh."""

from __future__ import annotations

import argparse
import dataclasses
import time
import warnings

import numpy as np

from ..errors import InputError
from ..results import write_json_atomic
from ..vehicle import load_vehicle
from .common import add_vehicle_args, positive_arg


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("modes", help="free-free modes of the car body (built-in FE shell or "
                                     "a surface mesh file)")
    add_vehicle_args(p)
    p.add_argument("--mesh", metavar="FILE", help="surface mesh (STL, OBJ, PLY, ... anything "
                   "trimesh reads) to analyse instead of the built-in car body")
    p.add_argument("--thickness-m", type=float, help="shell thickness of --mesh [m]")
    p.add_argument("--youngs-pa", type=float, help="Young's modulus of --mesh [Pa]")
    p.add_argument("--density-kgm3", type=float, help="density of --mesh [kg/m^3]")
    p.add_argument("--poisson", type=float, default=0.3, help="Poisson's ratio of --mesh "
                   "(default 0.3)")
    p.add_argument("--units", choices=("m", "mm"), default="m",
                   help="length unit of the --mesh coordinates (default m)")
    p.add_argument("--mesh-size", type=float, default=None,
                   help="element size of the built-in car body [m] (default 0.2)")
    p.add_argument("--n-modes", type=int, default=30, help="flexible modes (default 30)")
    p.add_argument("--lumped", action="store_true", help="lumped instead of consistent mass")
    p.add_argument("--json", metavar="OUT", help="write frequencies, labels and masses as JSON")
    p.add_argument("--plot", metavar="DIR", help="write PNG plots of the first six mode shapes")
    p.add_argument("--export", metavar="DIR",
                   help="write the displaced mode shapes as PLY and GLB files")
    p.set_defaults(run=run)


def _user_model(args: argparse.Namespace):
    from ..carbody_fe.usermesh import load_surface_mesh

    missing = [flag for flag, v in (("--thickness-m", args.thickness_m),
                                    ("--youngs-pa", args.youngs_pa),
                                    ("--density-kgm3", args.density_kgm3)) if v is None]
    if missing:
        raise InputError(f"--mesh {args.mesh}: also give {', '.join(missing)}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = load_surface_mesh(args.mesh, args.thickness_m, args.youngs_pa,
                                  args.density_kgm3, args.poisson, args.units)
    for w in caught:
        print(f"railride: warning: {w.message}")
    params = {"mesh": str(args.mesh), "thickness_m": args.thickness_m,
              "youngs_pa": args.youngs_pa, "density_kgm3": args.density_kgm3,
              "poisson": args.poisson, "units": args.units}
    return model, params, f"mesh {args.mesh}"


def _carbody_model(args: argparse.Namespace):
    from ..carbody_fe.carbody import DEFAULT_MESH_SIZE, build_carbody

    vehicle = load_vehicle(args.vehicle)
    h = DEFAULT_MESH_SIZE if args.mesh_size is None else positive_arg(
        args.mesh_size, "--mesh-size", "m")
    body = build_carbody(vehicle, h)
    props = body.mass_properties
    shell = props.parts[0].mass
    j = props.inertia
    print(f"car body of {vehicle.name}: shell {shell:.0f} kg + parts {props.mass - shell:.0f} kg "
          f"= {props.mass:.0f} kg, CoG ({props.cog[0]:.3f}, {props.cog[1]:.3f}, "
          f"{props.cog[2]:.3f}) m")
    print(f"  inertia about CoG [kg m^2]: Ixx {j[0, 0]:.4g}, Iyy {j[1, 1]:.4g}, Izz {j[2, 2]:.4g}"
          f" (pitch radius of gyration {props.radius_of_gyration_pitch:.2f} m)")
    for part in props.parts:
        print(f"  {part.mass:8.0f} kg  {part.name} [{part.kind}, {part.mounting}] at x "
              f"{part.cog[0]:+.2f} m, z {part.cog[2]:.2f} m")
    params = {"vehicle": str(vehicle.source), "mesh_size_m": h,
              "mass_properties": props.to_dict()}

    def solve(n_modes: int, lumped: bool):
        res = body.modes(n_modes=n_modes, lumped=lumped)
        from ..carbody_fe.basis import mount_mode_labels

        return dataclasses.replace(res, labels=mount_mode_labels(body, res))

    return body.model, params, "built-in car body", solve


def run(args: argparse.Namespace) -> int:
    from ..carbody_fe.export import export_mode_shapes, modes_summary
    from ..carbody_fe.modal import free_free_modes

    if not 1 <= args.n_modes <= 500:
        raise InputError(f"--n-modes = {args.n_modes}: expected 1 to 500")
    if args.mesh:
        model, params, what = _user_model(args)

        def solve(n_modes: int, lumped: bool):
            return free_free_modes(model, n_modes=n_modes, lumped=lumped)
    else:
        if any(v is not None for v in (args.thickness_m, args.youngs_pa, args.density_kgm3)):
            raise InputError("--thickness-m, --youngs-pa and --density-kgm3 need --mesh FILE")
        model, params, what, solve = _carbody_model(args)
    if model.n_dofs < 6 * (args.n_modes + 8):
        raise InputError(f"{what}: {model.n_nodes} nodes are too few for {args.n_modes} modes")
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = solve(args.n_modes, args.lumped)
    for w in caught:
        print(f"railride: warning: {w.message}")
    elapsed = time.perf_counter() - t0
    print(f"{what}: {model.n_nodes} nodes, {len(model.triangles)} triangles, mass "
          f"{res.mass:.1f} kg; {args.n_modes} modes in {elapsed:.1f} s")
    print(f"{'mode':>4} {'f [Hz]':>9}  {'label':<22} {'eff. mass [kg]':>14}")
    for i, (f, lab, m) in enumerate(zip(res.frequencies, res.labels, res.effective_mass), 1):
        print(f"{i:4d} {f:9.3f}  {lab:<22} {m:14.1f}")
    print(f"flexible modes below 30 Hz: {int(np.count_nonzero(res.frequencies < 30.0))}")
    params.update({"n_modes": args.n_modes, "lumped_mass": bool(args.lumped),
                   "solve_time_s": elapsed})
    if args.json:
        write_json_atomic(args.json, modes_summary(model, res, params))
        print(f"wrote {args.json}")
    if args.plot:
        from ..plotting.modes import plot_mode_shapes

        for path in plot_mode_shapes(model.nodes, model.triangles, res.frequencies, res.labels,
                                     res.translations(), args.plot):
            print(f"wrote {path}")
    if args.export:
        paths = export_mode_shapes(model, res, args.export)
        print(f"wrote {len(paths)} mode-shape files to {args.export}")
    return 0
