"""Free-free modal analysis: shift-invert Lanczos, rigid-mode separation, mode labels.

The generalised problem ``K phi = omega^2 M phi`` is solved with
:func:`scipy.sparse.linalg.eigsh` in shift-invert mode about a slightly negative shift
``sigma = -(2 pi f_shift)^2`` (so ``K - sigma M`` is positive definite although ``K`` is
singular). ``K - sigma M`` is factorised once with SuperLU (minimum-degree ordering on
``A + A'``, no pivoting: the matrix is symmetric positive definite).

Six rigid-body modes are detected by their near-zero eigenvalues and replaced by the exact
rigid-body fields (translations and rotations about the principal axes at the centre of
gravity, mass-normalised); the flexible modes are made M-orthogonal to them.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from .assembly import (DOF_PER_NODE, ShellModel, assemble_mass, assemble_stiffness,
                       rigid_body_vectors)
from .classify import classify_modes

__all__ = ["ModalResult", "RigidSplit", "solve_lowest", "free_free_modes", "separate_rigid"]


@dataclass(frozen=True, eq=False)
class ModalResult:
    """Free-free modes of a shell model (SI units).

    Attributes
    ----------
    frequencies : ndarray, shape (n,)
        Flexible natural frequencies, Hz, ascending.
    shapes : ndarray, shape (6N, n)
        Flexible mode shapes, mass-normalised (``phi' M phi = 1``, 1/sqrt(kg)).
    rigid_frequencies : ndarray, shape (6,)
        Computed (near-zero) rigid-body frequencies, Hz (a check of the model).
    rigid_shapes : ndarray, shape (6N, 6)
        Exact mass-normalised rigid-body modes: translations x, y, z, then rotations about
        the principal axes through the centre of gravity.
    labels : tuple of str
        Label of each flexible mode (see :func:`classify.classify_modes`).
    fractions : ndarray, shape (n, 4)
        Kinetic-energy fractions (vertical, lateral, torsion, other).
    effective_mass : ndarray, shape (n,)
        Modal mass with the shape scaled to unit peak translational displacement, kg
        (``1 / max_node |phi|^2``). For free-free flexible modes the classical effective
        mass for rigid-body excitation is zero by M-orthogonality, so this is the mass an
        equivalent oscillator at the point of largest motion would have.
    mass : float
        Total mass, kg.
    cog : ndarray, shape (3,)
        Centre of gravity, m.
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the centre of gravity from the mass matrix, kg m^2.
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    rigid_frequencies: np.ndarray
    rigid_shapes: np.ndarray
    labels: tuple[str, ...]
    fractions: np.ndarray
    effective_mass: np.ndarray
    mass: float
    cog: np.ndarray
    inertia: np.ndarray

    @property
    def omega(self) -> np.ndarray:
        """Flexible circular frequencies, rad/s."""
        return 2.0 * np.pi * self.frequencies

    def translations(self, shapes: np.ndarray | None = None) -> np.ndarray:
        """Translational part of mode shapes as (N, 3, n)."""
        s = self.shapes if shapes is None else shapes
        return s.reshape(-1, DOF_PER_NODE, s.shape[1])[:, :3, :]


def node_ordering(a: sp.spmatrix, block: int = DOF_PER_NODE) -> np.ndarray:
    """Fill-reducing DOF ordering from a minimum-degree ordering of the node graph.

    Ordering the (6x smaller) node graph and keeping each node's DOFs together gives
    SuperLU dense supernodes: about 2.5x faster factorisation than ordering the DOFs.
    """
    n = a.shape[0] // block
    coo = a.tocoo()
    g = sp.csr_matrix((np.ones(coo.nnz), (coo.row // block, coo.col // block)), shape=(n, n))
    g.data[:] = -1.0
    lap = (g + sp.diags(1.0 - np.asarray(g.sum(axis=1)).ravel())).tocsc()
    perm_c = sla.splu(lap, permc_spec="MMD_AT_PLUS_A",
                      options={"SymmetricMode": True, "DiagPivotThresh": 0.0}).perm_c
    order = np.argsort(perm_c)
    return (block * order[:, None] + np.arange(block)).ravel()


def factorise(a: sp.spmatrix) -> sla.LinearOperator:
    """Solver for the symmetric positive definite ``a`` (SuperLU, no pivoting).

    Returns a :class:`~scipy.sparse.linalg.LinearOperator` applying ``a^-1`` to vectors and
    to blocks of vectors.
    """
    if a.shape[0] % DOF_PER_NODE == 0:
        p = node_ordering(a)
        ap = a.tocsr()[p][:, p].tocsc()
        spec = "NATURAL"
    else:
        p = np.arange(a.shape[0])
        ap = a.tocsc()
        spec = "MMD_AT_PLUS_A"
    lu = sla.splu(ap, permc_spec=spec, options={"SymmetricMode": True, "DiagPivotThresh": 0.0})

    def solve(b: np.ndarray) -> np.ndarray:
        out = np.empty_like(b, dtype=float)
        out[p] = lu.solve(np.ascontiguousarray(b[p]))
        return out

    return sla.LinearOperator(a.shape, matvec=solve, matmat=solve, dtype=float)


def solve_lowest(
    k: sp.spmatrix, m: sp.spmatrix, n: int, sigma: float, tol: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n`` eigenpairs of ``K x = lambda M x`` nearest ``sigma`` (rad^2/s^2).

    Returns eigenvalues (ascending, rad^2/s^2) and M-normalised vectors (columns).
    """
    ndof = k.shape[0]
    if n >= ndof - 1:
        raise ValueError(f"model has {ndof} DOFs: too few for {n} modes")
    op = factorise(k - sigma * m)
    v0 = np.full(ndof, 1.0 / np.sqrt(ndof))
    w2, v = sla.eigsh(k, k=n, M=m, sigma=sigma, OPinv=op, which="LM", tol=tol, v0=v0)
    order = np.argsort(w2)
    w2, v = w2[order], v[:, order]
    v = v / np.sqrt(np.einsum("ij,ij->j", v, m @ v))[None, :]
    return w2, v


@dataclass(frozen=True, eq=False)
class RigidSplit:
    """Eigenpairs split into rigid-body and flexible modes (:func:`separate_rigid`).

    Attributes
    ----------
    rigid_w2 : ndarray, shape (r,)
        Computed (near-zero) eigenvalues of the rigid-body modes, rad^2/s^2.
    rigid_shapes : ndarray, shape (ndof, 6)
        Exact mass-normalised rigid-body modes: translations x, y, z, then rotations about
        the principal axes through the centre of gravity, 1/sqrt(kg).
    flex_w2 : ndarray, shape (n,)
        Eigenvalues of the flexible modes, rad^2/s^2.
    flex_shapes : ndarray, shape (ndof, n)
        Flexible modes, M-orthogonal to the rigid ones and mass-normalised, 1/sqrt(kg).
    mass : float
        Total mass, kg.
    cog : ndarray, shape (3,)
        Centre of gravity, m.
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the centre of gravity, kg m^2.
    """

    rigid_w2: np.ndarray
    rigid_shapes: np.ndarray
    flex_w2: np.ndarray
    flex_shapes: np.ndarray
    mass: float
    cog: np.ndarray
    inertia: np.ndarray


def separate_rigid(
    nodes: np.ndarray, m: sp.spmatrix, w2: np.ndarray, v: np.ndarray, rel_tol: float = 1e-6
) -> RigidSplit:
    """Split eigenpairs into rigid and flexible; see :class:`ModalResult`.

    Parameters
    ----------
    nodes : ndarray, shape (N, 3)
        Node coordinates of the DOFs of ``m``, m.
    m : sparse (6N, 6N)
        Mass matrix, kg.
    w2, v : ndarray
        Eigenvalues (rad^2/s^2) and M-normalised eigenvectors (columns).
    rel_tol : float
        A mode is rigid if ``omega^2 < rel_tol * max(omega^2)`` of the computed set.

    Returns
    -------
    RigidSplit
        Rigid and flexible eigenpairs and the mass properties.
    """
    scale = max(float(np.max(np.abs(w2))), 1e-300)
    is_rigid = np.abs(w2) < rel_tol * scale
    n_rigid = int(is_rigid.sum())
    if n_rigid != 6:
        warnings.warn(f"found {n_rigid} rigid-body modes instead of 6: the model may have "
                      "disconnected parts or mechanisms", stacklevel=3)
    # mass properties from the consistent mass matrix
    r0 = rigid_body_vectors(nodes, np.zeros(3))
    mr = r0.T @ (m @ r0)
    mass = float(np.trace(mr[:3, :3]) / 3.0)
    # M r0 couples translation i with rotation j through the static moment: cog from it
    cog = np.array([mr[1, 5], mr[2, 3], mr[0, 4]]) / mass
    r = rigid_body_vectors(nodes, cog)
    mr = r.T @ (m @ r)
    inertia = 0.5 * (mr[3:, 3:] + mr[3:, 3:].T)
    evals, axes = np.linalg.eigh(inertia)
    rot = r[:, 3:] @ axes
    rigid = np.concatenate([r[:, :3] / np.sqrt(mass), rot / np.sqrt(evals)[None, :]], axis=1)
    flex = v[:, ~is_rigid]
    coupling = rigid.T @ (m @ flex)
    flex = flex - rigid @ coupling
    flex = flex / np.sqrt(np.einsum("ij,ij->j", flex, m @ flex))[None, :]
    return RigidSplit(rigid_w2=w2[is_rigid], rigid_shapes=rigid, flex_w2=w2[~is_rigid],
                      flex_shapes=flex, mass=mass, cog=cog, inertia=inertia)


def free_free_modes(
    model: ShellModel,
    n_modes: int = 30,
    lumped: bool = False,
    shift_hz: float = 1.0,
    drill_penalty: float = 1e-2,
    matrices: tuple[sp.spmatrix, sp.spmatrix] | None = None,
    reduction: sp.spmatrix | None = None,
) -> ModalResult:
    """Free-free modes of a shell model.

    Parameters
    ----------
    model : ShellModel
        The shell.
    n_modes : int
        Number of flexible modes wanted.
    lumped : bool
        Use the lumped mass matrix.
    shift_hz : float
        Shift ``sigma = -(2 pi shift_hz)^2``, Hz.
    drill_penalty : float
        Drilling stabilisation factor.
    matrices : (K, M), optional
        Pre-assembled matrices over all DOFs of ``model``.
    reduction : sparse (6N, 6Nm), optional
        ``u = R u_master`` for models whose last nodes are dependent (rigidly attached
        equipment, :mod:`railride.carbody_fe.buildup`): the eigenproblem is solved on the
        first ``Nm`` (master) nodes and the shapes are recovered over all nodes.
    """
    if n_modes < 1:
        raise ValueError("n_modes must be >= 1")
    k, m = matrices if matrices is not None else (
        assemble_stiffness(model, drill_penalty), assemble_mass(model, lumped))
    sigma = -(2.0 * np.pi * shift_hz) ** 2
    master_nodes = model.nodes
    if reduction is not None:
        r = sp.csr_matrix(reduction)
        k, m = (r.T @ k @ r).tocsr(), (r.T @ m @ r).tocsr()
        master_nodes = model.nodes[: r.shape[1] // DOF_PER_NODE]
    w2, v = solve_lowest(k, m, n_modes + 6, sigma)
    split = separate_rigid(master_nodes, m, w2, v)
    rigid, flex, fw2, rw2 = split.rigid_shapes, split.flex_shapes, split.flex_w2, split.rigid_w2
    if reduction is not None:
        rigid, flex = r @ rigid, r @ flex
    freqs = np.sqrt(np.maximum(fw2, 0.0)) / (2.0 * np.pi)
    trans = flex.reshape(-1, DOF_PER_NODE, flex.shape[1])[:, :3, :]
    labels, fractions = classify_modes(model.nodes, model.nodal_mass(), trans)
    peak = np.max(np.einsum("nim,nim->nm", trans, trans), axis=0)
    return ModalResult(
        frequencies=freqs,
        shapes=flex,
        rigid_frequencies=np.sign(rw2) * np.sqrt(np.abs(rw2)) / (2.0 * np.pi),
        rigid_shapes=rigid,
        labels=tuple(labels),
        fractions=fractions,
        effective_mass=1.0 / peak,
        mass=split.mass,
        cog=split.cog,
        inertia=split.inertia,
    )
