"""The suspension as one linear element: constant stiffness and damping about the static state.

Every suspension element of the vehicle (air springs, secondary and lateral dampers,
anti-roll bars, traction links, axle-box bearings, primary springs, primary dampers,
traction rods) is linear in its own deflection; what makes it nonlinear in the body
coordinates is only the rotation of its ends, and in the track-following frame the bodies
rotate by a few mrad. The same small-rotation argument that gives the car body a constant
mass matrix (:mod:`railride.carbody_fe.ffrf`) then gives the whole suspension as

    f_s(q, q_t) = f_s(q_s) - K_s (q - q_s) - D_s q_t

about the static state ``q_s``: the preload forces ``f_s(q_s)`` (which carry the car's
weight), the tangent stiffness ``K_s`` (with the geometric stiffness of the preloads) and
damping ``D_s``, all evaluated by Exudyn from the element connectors themselves. Only the
suspension's own share is kept: each quantity is evaluated with the connectors on and off
and the difference taken, so bodies, car-body modes, contact and flange stay out.

The connectors then stay in the system, switched off (``activeConnector = False``): their
sensors still give strokes and relative velocities (kinematics of their markers). One
``ObjectGenericODE2`` (sparse, constant coefficients) replaces some forty connector
evaluations per right-hand side. Elements a controller changes during the run (the
controlled stage's dampers, whose force or damping coefficient it sets) stay connectors.
What stays nonlinear: the wheel-rail contact (lift-off, moving rail inputs), the flange
stops, the car body's kinematics and gravity, and the stiff rods (:data:`ROD_ELEMENTS`).

Rods stay connectors. A traction rod (axle-box to bogie) or traction link (bogie to car
body) is a stiff spring along a short lever: when its ends move across it by the suspension
stroke ``s``, its length changes by ``s^2 / (2 L)`` to second order, and with the rod's
stiffness that is a force of the order of a hundred newtons on a few-millimetre stroke -
not small against what it transmits. Linearised with the rest (``keep_rods=False``) they
take a four-channel run's Wk RMS further from the connectors' than all the other elements
together; kept as connectors, the rest linearised stays within the 0.5 % bound on passive
runs (``tests/fmbs/test_linear_suspension.py`` shows both; ``benchmarks/fmbs.py`` reports
the deviation of every run).
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.itemInterface import ObjectGenericODE2
from scipy import sparse


ROD_ELEMENTS = ("tr", "tl")
"""Name prefixes of the suspension elements kept as connectors (traction rods and links)."""


@dataclass(frozen=True)
class LinearSuspension:
    """The suspension's linear element in a built vehicle.

    Attributes
    ----------
    element_names : names of the connectors it replaces (switched off)
    kept_names : suspension connectors that stay (changed by a controller)
    object_number : the ``ObjectGenericODE2``
    coordinates : global ODE2 indices it acts on (those of all nodes)
    stiffness_matrix : K_s on ``coordinates`` [N/m, N, N m/rad]
    damping_matrix : D_s on ``coordinates`` [N s/m, N s, N m s/rad]
    nonzeros : stored entries of K_s and D_s
    preload_norm_n : norm of the static forces ``f_s(q_s)`` [N]
    """

    element_names: tuple[str, ...]
    kept_names: tuple[str, ...]
    object_number: int
    coordinates: np.ndarray
    stiffness_matrix: np.ndarray
    damping_matrix: np.ndarray
    nonzeros: int
    preload_norm_n: float

    @property
    def n_coordinates(self) -> int:
        return int(self.coordinates.size)

    def to_dict(self) -> dict:
        return {"replaced_connectors": len(self.element_names),
                "kept_connectors": list(self.kept_names),
                "coordinates": self.n_coordinates, "nonzeros": self.nonzeros}


def system_tangent(mbs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Right-hand side f, K = -df/dq and D = -df/dq_t of the ODE2 system at its current
    state (Exudyn's static solver, as ``ComputeLinearizedSystem``)."""
    sim = exu.SimulationSettings()
    sim.solution.file.write = False
    sim.staticSolver.verboseMode = 0
    # numerical differentiation of the whole right-hand side: the exact tangent, including
    # the terms some items' analytic Jacobians leave out (markers on the FE body)
    diff = sim.staticSolver.newton.numericalDifferentiation
    diff.doSystemWideDifferentiation = True
    diff.forODE2 = True
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, sim)
    n = solver.GetODE2size()
    solver.ComputeODE2RHS(mbs)
    f = np.array(solver.GetSystemResidual())[:n]
    solver.ComputeJacobianODE2RHS(mbs, scalarFactor_ODE2=-1, scalarFactor_ODE2_t=0,
                                  scalarFactor_ODE1=0)
    k = np.array(solver.GetSystemJacobian())[:n, :n]
    solver.ComputeJacobianODE2RHS(mbs, scalarFactor_ODE2=0, scalarFactor_ODE2_t=-1,
                                  scalarFactor_ODE1=0)
    d = np.array(solver.GetSystemJacobian())[:n, :n]
    solver.FinalizeSolver(mbs, sim)
    return f, k, d


def _ode2_nodes(mbs) -> tuple[list[int], np.ndarray]:
    """Nodes with ODE2 coordinates and their global coordinate indices, in node order."""
    nodes, index = [], []
    for node in range(mbs.systemData.NumberOfNodes()):
        ltg = list(mbs.systemData.GetNodeLTGODE2(node))
        if ltg:
            nodes.append(node)
            index.extend(ltg)
    return nodes, np.asarray(index, dtype=int)


def _container(a: np.ndarray) -> tuple[exu.MatrixContainer, int]:
    """Sparse Exudyn container of ``a`` and its number of stored entries."""
    mc = exu.MatrixContainer()
    csr = sparse.csr_matrix(a)
    mc.SetWithSparseMatrix(csr, useDenseMatrix=False)
    return mc, int(csr.nnz)


def linearise_suspension(mbs, elements: dict[str, int], keep: tuple[str, ...] = (),
                         keep_rods: bool = True) -> LinearSuspension:
    """Replace the suspension connectors ``elements`` (name -> object) but ``keep`` and the
    rods (:data:`ROD_ELEMENTS`) by one linear element about the system's current state (the
    static equilibrium).

    The system must be assembled and in its static state (current and initial values, as
    after ``SolveStatic(updateInitialValues=True)``); it is assembled again here and left
    in that state.
    """
    if keep_rods:
        keep = tuple(keep) + tuple(n for n in elements
                                   if n.startswith(ROD_ELEMENTS) and n not in keep)
    replaced = tuple(n for n in elements if n not in keep)
    f_on, k_on, d_on = system_tangent(mbs)
    for name in replaced:
        mbs.SetObjectParameter(elements[name], "activeConnector", False)
    f_off, k_off, d_off = system_tangent(mbs)
    f_s, k_s, d_s = f_on - f_off, k_on - k_off, d_on - d_off
    nodes, index = _ode2_nodes(mbs)
    k_loc = k_s[np.ix_(index, index)]
    d_loc = d_s[np.ix_(index, index)]
    sd = mbs.systemData
    q_s = np.asarray(sd.GetODE2Coordinates(configuration=exu.ConfigurationType.Current))[index]
    # entries below this are the on/off difference's round-off, far below any physical one
    tol_k = 1e-12 * max(np.abs(k_on).max(), 1.0)
    tol_d = 1e-12 * max(np.abs(d_on).max(), 1.0)
    k_loc = np.where(np.abs(k_loc) > tol_k, k_loc, 0.0)
    d_loc = np.where(np.abs(d_loc) > tol_d, d_loc, 0.0)
    km, nk = _container(k_loc)
    dm, nd = _container(d_loc)
    force = f_s[index] + k_loc @ q_s
    obj = mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=nodes, massMatrix=exu.MatrixContainer(), stiffnessMatrix=km,
        dampingMatrix=dm, forceVector=force.tolist(), name="linear_suspension"))
    # Assemble resets the state to the nodes' initial values: restore the static state
    initial = sd.GetSystemState(configuration=exu.ConfigurationType.Initial)
    current = sd.GetSystemState(configuration=exu.ConfigurationType.Current)
    mbs.Assemble()
    sd.SetSystemState(initial, configuration=exu.ConfigurationType.Initial)
    sd.SetSystemState(current, configuration=exu.ConfigurationType.Current)
    return LinearSuspension(replaced, tuple(keep), int(obj), index, k_loc, d_loc, nk + nd,
                            float(np.linalg.norm(f_s)))
