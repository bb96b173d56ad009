"""Generalised plant P of the seed's Fig. 8 for the H-infinity design (Section 3.2).

Inputs then outputs::

    d1-d4   wheelset velocity disturbances   -> W_wv -> dz_w1..4
    d5-d8   wheelset displacement disturbances -> W_wd -> z_w1..4
    d9-d11  accelerometer noise              -> W_n  -> added to the 3 measurements
    u       device commands (2 or 4)         -> device lag -> 9-DOF plant
    e1-e3   SF * Wk * (acc_front, acc_centre, acc_rear)
    e4-     W_act * u
    y       acc_front, acc_centre, acc_rear + noise

Numerics: the commands and device forces are in kN inside P (:data:`FORCE_UNIT_N`) and the
realisation is balanced (:func:`balanced`); neither changes a transfer or a gamma.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control as ct
import numpy as np

from .controller import DesignError
from .plant import CAR_BODY_ACCELERATIONS, ControlPlant
from .weights import HinfWeights, acceleration_weight


#: Unit of the device commands and forces inside the generalised plant [N] (kN, see
#: :func:`generalised_plant`).
FORCE_UNIT_N = 1.0e3


@dataclass(frozen=True)
class GeneralisedPlant:
    """P of Fig. 8 with its partition sizes.

    ``force_unit_n`` [N] is the unit of the commands u and of the device-force states
    inside P: a controller designed on P (``u = K y`` in that unit) acts on newtons as
    ``force_unit_n * K`` (:func:`controller_in_newtons`)."""

    P: ct.StateSpace
    n_disturbances: int
    n_errors: int
    n_measurements: int
    n_controls: int
    force_unit_n: float = 1.0


def _force_scaled(m, n_track: int, unit_n: float):
    """(A, B, C, D) of the design model ``m`` with its commands and device-force states in
    units of ``unit_n`` newtons (x_force = unit_n x_force', u = unit_n u')."""
    S = np.array([unit_n if n.startswith("force_") else 1.0 for n in m.state_names])
    A = m.A * S[None, :] / S[:, None]
    B = m.B / S[:, None]
    B[:, n_track:] *= unit_n
    D = np.array(m.D, dtype=float)
    D[:, n_track:] *= unit_n
    return A, B, m.C * S[None, :], D


def generalised_plant(plant: ControlPlant, sf: float, weights: HinfWeights,
                      force_unit_n: float = FORCE_UNIT_N,
                      balance: bool = True) -> GeneralisedPlant:
    """Assemble Fig. 8 for ``plant`` at scaling factor ``sf`` (see module docstring).

    Parameters
    ----------
    plant, sf, weights
        Scheme plant, scaling factor on W_acc [-], weights (W_act level in 1/N).
    force_unit_n
        Unit of the commands and device forces inside P [N]. The default, kN, brings the
        command columns and W_act (level then per kN, 1000 x the 1/N value) near unity:
        with N, the direct feed-through D12 is 0.0144 and ``B2 D12^+`` (the command
        direction sb10ad works with after normalising D12) 1.1e3 (6.9e3 unbalanced), with
        kN 14.4 and 12 (7.7) (active secondary, ``tests/control/test_hinf.py``,
        ``benchmarks/hinf_design.py``). The transfer
        from disturbances to errors and measurements is unchanged, and so is every gamma.
    balance
        Balance the realisation (:func:`balanced`); ``False`` only to study the numerics.

    SF only scales the rows of e1-e3; :func:`with_sf` rescales an assembled plant."""
    if not (math.isfinite(force_unit_n) and force_unit_n > 0):
        raise DesignError(f"force_unit_n = {force_unit_n!r}: expected a positive unit [N]")
    m = plant.design_model(CAR_BODY_ACCELERATIONS)
    cmds = list(plant.command_names)
    acc = ["acc_f", "acc_c", "acc_r"]
    A, B, C, D = _force_scaled(m, len(m.input_names) - len(cmds), force_unit_n)
    G = ct.ss(A, B, C, D, inputs=list(m.input_names), outputs=acc, name="G")
    blocks = [G]
    for i in range(1, 5):
        blocks.append(ct.ss(weights.track.velocity.ss(), inputs=f"d_v{i}",
                            outputs=f"dz_w{i}", name=f"Wwv{i}"))
        blocks.append(ct.ss(weights.track.displacement.ss(), inputs=f"d_d{i}",
                            outputs=f"z_w{i}", name=f"Wwd{i}"))
    w_act = dataclasses.replace(weights.actuator, level=weights.actuator.level * force_unit_n)
    Wact, Wn, We = w_act.ss(), weights.noise.ss(), acceleration_weight(sf)
    for c in cmds:
        blocks.append(ct.ss(Wact, inputs=c, outputs=f"e_{c}", name=f"Wact_{c}"))
    for a in acc:
        blocks.append(ct.ss(We, inputs=a, outputs=f"e_{a}", name=f"Wacc_{a}"))
        blocks.append(ct.ss(Wn, inputs=f"n_{a}", outputs=f"nw_{a}", name=f"Wn_{a}"))
        blocks.append(ct.summing_junction(inputs=[a, f"nw_{a}"], output=f"y_{a}",
                                          name=f"sum_{a}"))
    dist = ([f"d_v{i}" for i in range(1, 5)] + [f"d_d{i}" for i in range(1, 5)]
            + [f"n_{a}" for a in acc])
    errs = [f"e_{a}" for a in acc] + [f"e_{c}" for c in cmds]
    P = ct.interconnect(blocks, inplist=dist + cmds, outlist=errs + [f"y_{a}" for a in acc])
    return GeneralisedPlant(balanced(P) if balance else P, len(dist), len(errs), len(acc), len(cmds),
                            float(force_unit_n))


def controller_in_newtons(gp: GeneralisedPlant, Ck: np.ndarray,
                          Dk: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Ck, Dk) of a controller designed on ``gp`` rescaled to commands in N."""
    return gp.force_unit_n * np.asarray(Ck), gp.force_unit_n * np.asarray(Dk)


def with_sf(gp: GeneralisedPlant, factor: float) -> GeneralisedPlant:
    """The same plant with W_acc multiplied by ``factor`` (rows e1-e3 of C and D scaled)."""
    scale = np.ones(gp.P.noutputs)
    scale[:3] = factor
    P = ct.ss(gp.P.A, gp.P.B, scale[:, None] * gp.P.C, scale[:, None] * gp.P.D)
    return dataclasses.replace(gp, P=balanced(P))


def balanced(P: ct.StateSpace) -> ct.StateSpace:
    """P after a diagonal state similarity that balances ``[A B; C 0]`` (slycot ``tb01id``).

    Same transfer matrix, inputs and outputs; only the state basis changes, so a controller
    designed on it is the same system. The 9-DOF model, the weights and the device lag
    span 1e-3 to 1e5 in A and C; unbalanced, ``sb10ad`` failed (info 12, "a stabilizing
    controller cannot be found") at gamma 0.3 and 1 of the active-primary design with
    W_n x 0.1 (optimum 0.13), balanced it gave verified controllers at both
    (``tests/control/test_hinf.py``)."""
    from slycot import tb01id

    A, B, C = (np.array(M, dtype=float, order="F") for M in (P.A, P.B, P.C))
    _, A, B, C, _ = tb01id(A.shape[0], B.shape[1], C.shape[0], 0.0, A, B, C, job="A")
    return ct.ss(A, B, C, np.array(P.D, dtype=float))


def conditioning(gp: GeneralisedPlant) -> dict[str, float]:
    """Size of the control blocks of P (2-norms; D12 also its condition number).

    ``norm_B2_D12pinv`` is the command direction after sb10ad normalises D12 to identity;
    ``norm_A`` etc. are 1-norms of the (balanced) realisation."""
    A, B1, B2, C1, C2, _, D12, _, _ = _parts(gp)
    sv = np.linalg.svd(D12, compute_uv=False)
    return {"norm_B2": float(np.linalg.norm(B2, 2)), "norm_C1": float(np.linalg.norm(C1, 2)),
            "norm_D12": float(sv.max()), "cond_D12": float(sv.max() / sv.min()),
            "norm_B2_D12pinv": float(np.linalg.norm(B2 @ np.linalg.pinv(D12), 2)),
            "norm_A": float(np.linalg.norm(A, 1)), "norm_B": float(np.linalg.norm(gp.P.B, 1)),
            "norm_C": float(np.linalg.norm(gp.P.C, 1))}


def _parts(gp: GeneralisedPlant):
    P, m1, p1 = gp.P, gp.n_disturbances, gp.n_errors
    A, B, C, D = P.A, P.B, P.C, P.D
    return A, B[:, :m1], B[:, m1:], C[:p1], C[p1:], D[:p1, :m1], D[:p1, m1:], D[p1:, :m1], \
        D[p1:, m1:]


def check_rank_conditions(gp: GeneralisedPlant, what: str = "H-infinity design") -> None:
    """Raise :class:`DesignError` unless sb10ad's assumptions (A2)-(A4) hold."""
    A, B1, B2, C1, C2, _, D12, D21, D22 = _parts(gp)
    tol = math.sqrt(np.finfo(float).eps)
    for name, M, need in (("D12", D12, D12.shape[1]), ("D21", D21, D21.shape[0])):
        sv = np.linalg.svd(M, compute_uv=False)
        rank = int(np.sum(sv > tol * max(1.0, sv.max(initial=0.0))))
        if rank < need:
            raise DesignError(f"{what}: {name} has rank {rank} < {need} (give the "
                              f"{'force' if name == 'D12' else 'noise'} weight a direct "
                              "feed-through: it must be biproper)")
    if np.any(D22):
        raise DesignError(f"{what}: D22 must be zero (no feed-through from commands to "
                          "measurements)")
    for name, sys in (("P12", ct.ss(A, B2, C1, D12)), ("P21", ct.ss(A, B1, C2, D21))):
        z = sys.zeros()
        z = z[np.isfinite(z)]
        bad = z[np.abs(z.real) <= 1e-7 * np.maximum(1.0, np.abs(z))]
        if bad.size:
            raise DesignError(f"{what}: {name} has a zero on the imaginary axis at "
                              f"{bad[0]:.4g} rad/s (an integrator or a pure differentiator "
                              "in a weight?)")
