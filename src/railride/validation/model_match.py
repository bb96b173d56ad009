"""One vehicle, two models: what the 3-D model and its simplified partners share, and how
their passive spectra agree (part 1 of :mod:`railride.validation.fmbs_validation`)."""

from __future__ import annotations

from typing import Any

import numpy as np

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
    result["ninedof_fe"] = {s: ({"rms_wk": {p: r["rms_wk"][p] for p in POSITIONS}}
                                if r.get("rms_wk") else {"rms_wk": None,
                                                         "failed": r.get("failed")})
                            for s, r in ninedof_fe.items()}
    result["ninedof_fe_carbody"] = carbody
    result["agreement_below_15hz_fe"] = {p: agreement[p]["rms_db"] for p in POSITIONS}
    result["agreement_fe"] = agreement
    result["at_design_speed"]["ninedof_fe"] = ninedof_fe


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
