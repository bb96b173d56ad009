"""One vehicle, two models: what the 3-D model and its simplified partners share, and how
their passive spectra agree (part 1 of :mod:`railride.validation.fmbs_validation`)."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import SolverError
from ..schemes import REPORT_POSITIONS as POSITIONS
from ..vehicle import Vehicle
from . import _fmbs_cases as work
from .agreement import compare_spectra


def agreement_by_position(pf: dict, pn: dict) -> dict[str, dict]:
    """One-third-octave agreement of two PSD records (``f_hz`` and one PSD per position)."""
    out = {}
    for pos in POSITIONS:
        f = np.asarray(pf["f_hz"])
        out[pos] = compare_spectra(f, np.asarray(pf[pos]),
                                   np.interp(f, pn["f_hz"], pn[pos])).to_dict()
    return out


def add_matched(result: dict[str, Any], ninedof_fe: dict[str, dict], carbody: str) -> None:
    """Add the FE-matched simplified model's results and agreement to ``result``."""
    pf = result["at_design_speed"]["fmbs"]["passive"]["psd"]
    agreement = agreement_by_position(pf, ninedof_fe["passive"]["psd"])
    result["ninedof_fe"] = {s: record_summary(r) for s, r in ninedof_fe.items()}
    result["ninedof_fe_carbody"] = carbody
    result["agreement_below_15hz_fe"] = {p: agreement[p]["rms_db"] for p in POSITIONS}
    result["agreement_fe"] = agreement
    result["at_design_speed"]["ninedof_fe"] = ninedof_fe


def record_summary(rec: dict[str, Any], extra: tuple[str, ...] = ()) -> dict[str, Any]:
    """Wk and band RMS at front and centre [m/s^2], peak and RMS device force [N] and the
    share of samples in which a device pushes (and the keys ``extra``) of one run's
    record, or its failure."""
    if not rec.get("rms_wk"):
        return {"rms_wk": None, "failed": rec.get("failed")}
    out: dict[str, Any] = {"rms_wk": {p: rec["rms_wk"][p] for p in POSITIONS}}
    if rec.get("rms_band"):
        out["rms_band"] = {p: rec["rms_band"][p] for p in POSITIONS}
    for k in ("peak_force_n", "rms_force_n", "non_dissipative_fraction") + extra:
        if k in rec:
            out[k] = rec[k]
    return out


def model_differences(vehicle: Vehicle, flexible: bool = True) -> dict[str, Any]:
    """What the three models share and where they differ (mass, modes, damping).

    Mass and pitch inertia come from the one build-up in all three; the residual damping of
    every scheme from :meth:`Vehicle.vertical_damping`; the difference is the car body's
    flexibility: three Euler-beam modes in the seed's model, the FE modes in the other two.
    """
    from ..carbody_fe.buildup import carbody_mass_properties
    from ..ninedof import parameters_from_vehicle

    props = carbody_mass_properties(vehicle)
    beam = parameters_from_vehicle(vehicle, "passive", "beam")
    fe = parameters_from_vehicle(vehicle, "passive", "fe" if flexible else "rigid")

    def modes(p: Any) -> list[dict[str, Any]]:
        return [{"f_hz": m.f_hz, "damping_ratio": m.damping_ratio, "label": m.label,
                 "secondary_over_centre": (m.shape[0] / m.shape[3]) if m.shape[3] else None}
                for m in p.modes if m.f_hz <= 15.0]

    damping = {s: {"secondary_per_bogie_n_s_m": vehicle.vertical_damping(s).per_bogie,
                   "primary_per_wheelset_n_s_m": vehicle.vertical_damping(s).per_wheelset}
               for s in work.SCHEMES}
    return {"mass_kg": {"fmbs": props.mass, "ninedof": beam.Mc, "ninedof_fe": fe.Mc},
            "pitch_inertia_kgm2": {"fmbs": float(props.inertia[1, 1]), "ninedof": beam.Jc,
                                   "ninedof_fe": fe.Jc},
            "cog_m": props.cog.tolist(),
            "modes_below_15hz": {"ninedof": modes(beam), "ninedof_fe": modes(fe)},
            "n_flexible_modes": {"ninedof": beam.n_bending, "ninedof_fe": fe.n_bending},
            "damping_both_models": damping}


# -- modes of the same vehicle in both models --------------------------------------------

#: Seed-beam labels -> words of the matching 3-D label (the beam names its modes itself).
_BEAM_NAMES = {"bending 1": "1st vertical bending", "bending 2": "2nd vertical bending",
               "bending 3": "3rd vertical bending",
               "bogie pitch (both bogies, uncoupled)": "bogie pitch"}


def mode_kind(label: str) -> str:
    """What a mode is, without which body of a pair or which side it is: ``"wheelset 3
    longitudinal"`` and ``"wheelset 1 longitudinal"`` -> ``"wheelset longitudinal"``;
    ``"axle-box 3R pitch"`` and ``"axle-boxes 2 pitch"`` -> ``"axle-box pitch"``;
    ``"car-body breathing (25.0 Hz FE)"`` -> ``"breathing"``; a bogie pair's phase is
    dropped (the two models may order a degenerate pair differently)."""
    s = _BEAM_NAMES.get(label, label).lower()
    s = re.sub(r"\([^)]*hz fe\)", "", s)
    s = re.sub(r"\((in phase|anti-phase)\)", "", s)
    s = s.replace("axle-boxes", "axle-box").replace("car-body ", "")
    s = re.sub(r"\b\d+[lr]?\b", "", s)
    return " ".join(s.split())


@dataclass(frozen=True)
class ModePair:
    """A mode of the simplified model and the 3-D mode of the same kind nearest to it.

    Attributes
    ----------
    kind : what the mode is (:func:`mode_kind`)
    f_simplified_hz, zeta_simplified : the simplified model's mode [Hz, -]
    f_3d_hz, zeta_3d : the 3-D mode [Hz, -], NaN where the 3-D model has none of the kind
    """

    kind: str
    f_simplified_hz: float
    zeta_simplified: float
    f_3d_hz: float
    zeta_3d: float

    @property
    def frequency_error(self) -> float:
        """``f_simplified / f_3d - 1`` [-] (NaN without a 3-D partner)."""
        return self.f_simplified_hz / self.f_3d_hz - 1.0

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "f_simplified_hz": self.f_simplified_hz,
                "zeta_simplified": self.zeta_simplified, "f_3d_hz": self.f_3d_hz,
                "zeta_3d": self.zeta_3d}


def _family(kind: str) -> str:
    """Modes compared with each other: the longitudinal ones of every body as one family
    (which body carries most of a longitudinal mode's energy differs between the models
    where bodies move together), every other kind on its own."""
    return "longitudinal" if "longitudinal" in kind else kind


#: A pair further apart in frequency than this ratio is no pair [-].
MAX_PAIR_RATIO = 1.3


def pair_modes(modes_3d: Sequence[Any], modes_simplified: Sequence[Any]) -> list[ModePair]:
    """Pair the simplified model's modes with the 3-D model's.

    Parameters
    ----------
    modes_3d, modes_simplified
        Modes with ``f_hz`` [Hz], ``zeta`` [-] and ``label``; modes without a positive
        finite frequency are left out.

    Returns
    -------
    list of ModePair
        One per simplified-model mode, by frequency: with a 3-D mode of its family
        (:func:`_family`), each 3-D mode used once, the pairs chosen to minimise the summed
        ``|log(f / f_3d)|``; none further apart than :data:`MAX_PAIR_RATIO` (NaN partner).
        Only this direction is checked: a 3-D mode the simplified model lacks is not
        reported.
    """
    from scipy.optimize import linear_sum_assignment

    def valid(mo: Any) -> bool:
        return math.isfinite(mo.f_hz) and mo.f_hz > 0

    modes_3d = [m for m in modes_3d if valid(m)]
    simplified = sorted((m for m in modes_simplified if valid(m)), key=lambda mo: mo.f_hz)
    kinds = [mode_kind(m.label) for m in simplified]
    kinds_3d = [mode_kind(m.label) for m in modes_3d]
    partner: dict[int, Any] = {}
    for fam in sorted({_family(k) for k in kinds}):
        rows = [i for i, k in enumerate(kinds) if _family(k) == fam]
        cols = [j for j, k in enumerate(kinds_3d) if _family(k) == fam]
        if not cols:
            continue
        cost = np.abs(np.log([[simplified[i].f_hz / modes_3d[j].f_hz for j in cols]
                              for i in rows]))
        for r, c in zip(*linear_sum_assignment(cost)):
            if cost[r, c] <= math.log(MAX_PAIR_RATIO):
                partner[rows[r]] = modes_3d[cols[c]]
    out = []
    for i, m in enumerate(simplified):
        m3 = partner.get(i)
        f3, z3 = (m3.f_hz, m3.zeta) if m3 is not None else (math.nan, math.nan)
        out.append(ModePair(kinds[i], float(m.f_hz), float(m.zeta), float(f3), float(z3)))
    return out


@dataclass(frozen=True)
class ModeComparison:
    """The modes of the linearised 3-D vehicle and of its simplified model, paired.

    Attributes
    ----------
    modes_3d : the 3-D vehicle's modes up to ``f_max_hz`` (:class:`railride.fmbs.eigen.Mode3D`)
    modes_simplified : the simplified model's (:func:`simplified_modes`)
    pairs : one :class:`ModePair` per simplified-model mode (3-D partners up to 1.1 f_max)
    static_wheel_loads_n : the 3-D vehicle's static wheel loads [N] by wheel
    n_flexible_modes : FE modes of the 3-D car body (0 for the rigid one)
    f_max_hz : highest frequency compared [Hz]
    """

    modes_3d: list[Any]
    modes_simplified: list[Any]
    pairs: list[ModePair]
    static_wheel_loads_n: dict[str, float]
    n_flexible_modes: int
    f_max_hz: float


def mode_comparison(vehicle: Vehicle, scheme: str = "passive", partner: str = "fe",
                    speed_ms: float = 120 / 3.6, flexible: Any = True,
                    f_max_hz: float = 30.0) -> ModeComparison:
    """Modes of the linearised 3-D vehicle and of a simplified model of it, paired.

    Parameters
    ----------
    vehicle
        Vehicle description.
    scheme
        ``passive``, or a mechatronic scheme: its stage keeps only the residual damping in
        both models (the controller off, the plant the scheme's controller is designed on).
    partner
        The simplified model's car body: ``fe`` (FE-matched), ``rigid`` or ``beam``.
    speed_ms
        Forward speed [m/s] (the 3-D creep terms).
    flexible
        The 3-D car body: ``True`` (the vehicle's FE basis), a modal basis, or ``False``
        (rigid).
    f_max_hz
        Highest frequency compared [Hz]; 3-D partners are sought up to 1.1 times it.

    Returns
    -------
    ModeComparison
        Its pairs: one per simplified-model mode up to ``f_max_hz``, the 3-D modes those
        not dominated by lateral motion (:func:`vertical_plane`).

    Raises
    ------
    SolverError
        The 3-D vehicle's static equilibrium fails.
    """
    from ..fmbs import FmbsVehicle
    from ..fmbs.eigen import eigenmodes_3d

    fm = FmbsVehicle(vehicle, speed_ms, flexible=flexible,
                     stage_damping=vehicle.vertical_damping(scheme))
    try:
        loads = fm.static_equilibrium()
    except SolverError:
        raise
    except RuntimeError as exc:
        raise SolverError(f"static equilibrium of the 3-D vehicle failed: {exc}") from None
    near = eigenmodes_3d(fm, f_max_hz=1.1 * f_max_hz)   # partners just above f_max count too
    simplified = simplified_modes(vehicle, scheme, partner, f_max_hz)
    return ModeComparison([m for m in near if m.f_hz <= f_max_hz], simplified,
                          pair_modes(vertical_plane(near), simplified), dict(loads),
                          int(fm.carbody.n_flexible_modes), float(f_max_hz))


def vertical_plane(modes_3d: Sequence[Any]) -> list[Any]:
    """The 3-D modes a vertical-plane model can have.

    Parameters
    ----------
    modes_3d
        :class:`railride.fmbs.eigen.Mode3D` modes.

    Returns
    -------
    list
        Those whose lateral coordinates carry less than half of the kinetic energy.
    """
    from ..fmbs.stability import LATERAL_SHARE_MIN

    return [m for m in modes_3d if m.lateral_share < LATERAL_SHARE_MIN]


def simplified_modes(vehicle: Vehicle, scheme: str = "passive", partner: str = "fe",
                     f_max_hz: float = 30.0) -> list[Any]:
    """Oscillatory modes of the simplified model of ``vehicle``.

    Parameters
    ----------
    vehicle
        Vehicle description.
    scheme
        ``passive`` or a mechatronic scheme (its stage with the residual damping only).
    partner
        Car body: ``fe``, ``rigid`` or ``beam``.
    f_max_hz
        Highest frequency [Hz].

    Returns
    -------
    list of railride.ninedof.eigen.Mode
        From 0.1 Hz to ``f_max_hz``, without the FE modes the model keeps only for their
        vertical motion at the five points (lateral bending, torsion: the 3-D
        eigen-analysis counts those as lateral).
    """
    from ..ninedof import NineDofModel, eigenmodes, parameters_from_vehicle

    model = NineDofModel.from_parameters(parameters_from_vehicle(vehicle, scheme, partner))
    return [m for m in eigenmodes(model) if 0.1 < m.f_hz <= f_max_hz
            and "lateral" not in m.label and "torsion" not in m.label]
