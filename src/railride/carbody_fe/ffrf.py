"""Exudyn ObjectFFRFreducedOrder from a :class:`~railride.carbody_fe.basis.ModalBasis`.

Route (docs/pitfalls.md, Exudyn 1.13): Exudyn's FEMinterface assumes 3 translational DOFs per node,
the shell has 6. The modes are computed on the full shell model; the FEM interface gets the
translational rows of the modes (``modeBasis``) and the lumped translational nodal masses
(``massMatrix``, which give the rigid-body inertia terms). After building
``ObjectFFRFreducedOrderInterface`` its ``massMatrixReduced`` and ``stiffnessMatrixReduced``
are overwritten with ``Phi' M Phi`` and ``Phi' K Phi`` of the full shell model (without that
the reduced stiffness would come from the 3-DOF interface and be wrong). Modal damping
``diag(2 zeta omega)`` (for unit modal masses) is set as the object's
``dampingMatrixReduced`` before ``mbs.Assemble()``.

Averaged interface points (``virtual_nodes``). A ``MarkerSuperElementPosition`` over a patch
of ``k`` nodes costs Exudyn work per node in every right-hand side (measured: a 9-node patch
marker on this body about 4x a 1-node one). The weighted mean of node positions
``sum w_i (x_i + Psi_i q)`` is itself the position of one point with reference position
``sum w_i x_i`` and mode-shape rows ``sum w_i Psi_i``, so such a patch is given to the object
as one extra massless mesh node appended after the shell nodes. All inertia invariants
(mass, centre of mass, inertia, ``Phi_t' M Psi``, ``Psi~' M Psi``, ...) and the reduced
matrices are computed from the shell mesh before the nodes are appended, so the body's
dynamics are unchanged and a marker on the virtual node gives the patch average up to
round-off.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp

from .basis import ModalBasis

__all__ = ["add_ffrf_body"]


def add_ffrf_body(mbs: Any, basis: ModalBasis, position: tuple[float, float, float] = (0, 0, 0),
                  gravity: tuple[float, float, float] = (0.0, 0.0, 0.0),
                  name: str = "carbody", virtual_nodes: Any = ()) -> dict[str, Any]:
    """Add the flexible car body to an Exudyn ``MainSystem``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system.
    basis : ModalBasis
        Modes, masses, damping.
    position : tuple of float
        Reference position of the body frame, m.
    gravity : tuple of float
        Gravity vector, m/s^2 (``(0, 0, -9.81)`` for weight).
    name : str
        Object name.
    virtual_nodes : sequence of (node indices, weights)
        Patches given to the object as one massless averaged mesh node each; the ``j``-th has
        mesh node number ``N + j`` (``N`` shell nodes), listed in ``out["virtual_nodes"]``.

    Returns
    -------
    dict
        Exudyn's dictionary (``oFFRFreducedOrder``, ``nRigidBody``, ``nGenericODE2``) plus
        ``interface``: the FFRF interface object; ``virtual_nodes``: mesh node number of each
        averaged patch node.
    """
    import exudyn as exu
    from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface

    n = basis.n_modes
    fem = FEMinterface()
    fem.nodes = {"Position": np.array(basis.nodes, float)}
    fem.surface = [{"Name": "shell", "Trigs": np.array(basis.triangles, int)}]
    fem.modeBasis = {"matrix": np.array(basis.mode_matrix(), float), "type": "NormalModes"}
    fem.eigenValues = (2 * np.pi * np.asarray(basis.frequencies)) ** 2
    fem.postProcessingModes = {}
    nn = basis.nodes.shape[0]
    fem.massMatrix = sp.diags(np.repeat(np.asarray(basis.nodal_mass, float), 3)).tocsr()
    fem.stiffnessMatrix = sp.csr_matrix((3 * nn, 3 * nn))
    cms = ObjectFFRFreducedOrderInterface(fem)
    cms.massMatrixReduced = np.diag(np.asarray(basis.modal_mass, float))
    cms.stiffnessMatrixReduced = np.diag(np.asarray(basis.modal_stiffness, float))
    cms.massMatrixFFRFreduced[cms.nODE2rigid:, cms.nODE2rigid:] = cms.massMatrixReduced
    virtual = []
    if len(virtual_nodes):
        # invariants above come from the shell mesh; the appended nodes carry no mass
        x = np.asarray(basis.nodes, float)
        psi = np.asarray(cms.modeBasis, float).reshape(nn, 3, -1)
        xv, pv = [], []
        for idx, w in virtual_nodes:
            idx = np.asarray(idx, dtype=int)
            w = np.asarray(w, dtype=float)
            if idx.ndim != 1 or idx.shape != w.shape or idx.size == 0:
                raise ValueError("virtual node: node indices and weights of equal length needed")
            xv.append(w @ x[idx])
            pv.append(np.einsum("i,ijk->jk", w, psi[idx]))
        virtual = list(range(nn, nn + len(xv)))
        cms.modeBasis = np.ascontiguousarray(np.concatenate([psi, np.array(pv)]).reshape(
            -1, psi.shape[2]))
        cms.xRef = np.concatenate([np.asarray(cms.xRef, float), np.array(xv).ravel()])
        cms.nNodes = nn + len(xv)
    out = cms.AddObjectFFRFreducedOrder(mbs, positionRef=list(position), gravity=list(gravity),
                                        name=name)
    omega = np.sqrt(np.asarray(basis.modal_stiffness) / np.asarray(basis.modal_mass))
    c = 2.0 * np.asarray(basis.damping) * omega * np.asarray(basis.modal_mass)
    dmc = exu.MatrixContainer()
    dmc.SetWithDenseMatrix(np.diag(c), useDenseMatrix=False)
    mbs.SetObjectParameter(out["oFFRFreducedOrder"], "dampingMatrixReduced", dmc)
    out = dict(out)
    out["interface"] = cms
    out["virtual_nodes"] = virtual
    assert n == cms.nModes
    return out
