"""Markdown report of the 3-D validation (``<out>/index.md``) and its figures."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ..comfort.ride import BAND_HZ
from ..comfort.spectrum import rms_from_psd
from ..results import write_atomic
from ._fmbs_cases import SCHEMES, reduction
from .formulation_check import check_table

# Seed study, Section 5 (FMBS, 120 km/h): passive Wk RMS and the reductions quoted there.
SEED_PASSIVE = {"fmbs": {"front": 0.31, "centre": 0.44}, "ninedof": {"front": 0.30, "centre": 0.33}}
SEED_FMBS_REDUCTION = {"active-secondary": "~ -70 % (both)", "semi-active-secondary":
                       "~ -50 % (both)", "semi-active-primary": "-44 % (centre)",
                       "active-primary": "slightly better than semi-active primary"}


def _f(x: Any, nd: int = 3) -> str:
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{nd}f}"


def _pct(x: float) -> str:
    return "—" if not math.isfinite(x) else f"{x:+.0f} %"


def _rms(rec: dict, pos: str) -> float:
    r = rec.get("rms_wk") if rec else None
    return r[pos] if r else math.nan


def _fastest(poles: list[dict]) -> int:
    """Index of the fastest-growing pole of a record's list."""
    return max(range(len(poles)), key=lambda j: poles[j]["growth_rate_per_s"])


def growing_loop(result: dict[str, Any], scheme: str) -> dict | None:
    """The fastest-growing pole of ``scheme``'s 3-D vehicle at the design speed when its
    run finished although the eigenvalues call it unstable (a slow growth stays small over
    a short record): of the closed loop, or for a semi-active scheme of the vehicle with
    its devices as dampers; ``{}`` if the record names none; ``None`` otherwise."""
    rec = result.get("at_design_speed", {}).get("fmbs", {}).get(scheme) or {}
    st = rec.get("stability") or {}
    if rec.get("failed") or st.get("stable") is not False:
        return None
    grows = (st.get("three_d") or {}).get("unstable") or []
    if st.get("device_bounds"):   # semi-active: a constant-coefficient vehicle decides
        grows = [p for b in st["device_bounds"].values() for p in b.get("unstable", [])]
    return grows[_fastest(grows)] if grows else {}


def _growing_text(p: dict) -> str:
    if not p:
        return "unstable by its eigenvalues; the figures are those of a growing run"
    return (f"unstable by its eigenvalues: {p['f_hz']:.1f} Hz ({p['label']}) grows at "
            f"{p['growth_rate_per_s']:.2g} 1/s; the figures are those of a growing run")


def summary_table(result: dict[str, Any]) -> str:
    """Wk RMS of both models and the change against passive, at the design speed."""
    nd, fm = result["ninedof"], result["fmbs"]
    fe = result.get("ninedof_fe", {})
    lines = ["| scheme | 9-DOF front | 9-DOF centre | matched front | matched centre | 3-D front | "
             "3-D centre | 3-D change front | 3-D change centre | seed (3-D) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for s in SCHEMES:
        n_f, n_c, f_f, f_c = _rms(nd[s], "front"), _rms(nd[s], "centre"), \
            _rms(fm[s], "front"), _rms(fm[s], "centre")
        m_f, m_c = _rms(fe.get(s, {}), "front"), _rms(fe.get(s, {}), "centre")
        seed = (f"{SEED_PASSIVE['fmbs']['front']} / {SEED_PASSIVE['fmbs']['centre']} m/s²"
                if s == "passive" else SEED_FMBS_REDUCTION[s])
        ch_f = "" if s == "passive" else _pct(reduction(f_f, _rms(fm["passive"], "front")))
        ch_c = "" if s == "passive" else _pct(reduction(f_c, _rms(fm["passive"], "centre")))
        failed = f" (failed: {fm[s]['failed']})" if fm[s].get("failed") else ""
        grows = growing_loop(result, s)
        if grows is not None:
            failed = f" (3-D vehicle {_growing_text(grows)})"
        lines.append(f"| {s}{failed} | {_f(n_f)} | {_f(n_c)} | {_f(m_f)} | {_f(m_c)} | {_f(f_f)} | "
                     f"{_f(f_c)} | {ch_f} | {ch_c} | {seed} |")
    lines.append("")
    ctrl = result.get("controllers", {})
    design = ctrl.get("design_model", "beam")
    rule = ctrl.get("semi_active_design", "clipped-active")
    weights = ctrl.get("hinf_weights", {})
    noise = weights.get("noise_factor")
    level = weights.get("actuator_level_per_n")
    lqg = ctrl.get("lqg_measurement_noise")
    settings = "".join([
        f"; H-inf force weight {level:.3g} /N" if level else "",
        f", noise weight W_n {noise:g} x the seed's" if noise else "",
        f"; LQG accelerometer noise {lqg:.3g} (m/s^2)^2/Hz" if lqg else ""])
    lines.append("9-DOF: the seed's beam model; matched: the FE-matched simplified model; both "
                 f"run the same controllers, designed on the {design} model (— where a design "
                 f"is unstable on that model); semi-active design rule: {rule}{settings} "
                 "(docs/controllers.md).")
    return "\n".join(lines)


#: Where :func:`split_table` splits the centre's Wk RMS [Hz]; its upper band ends at the
#: stored PSDs' upper limit.
SPLIT_HZ = 15.0


def _split(rec: dict | None, pos: str = "centre") -> tuple[float, float]:
    """Wk RMS of ``rec``'s stored PSD at ``pos`` below and above :data:`SPLIT_HZ`."""
    psd = rec.get("psd") if rec else None
    if not psd or pos not in psd:
        return math.nan, math.nan
    f = psd["f_hz"]
    return (rms_from_psd(f, psd[pos], "wk", (0.0, SPLIT_HZ)),
            rms_from_psd(f, psd[pos], "wk", (SPLIT_HZ, f[-1])))


def _bands(rec: dict | None, pos: str = "centre") -> tuple[float, float, float]:
    """Wk RMS below and above :data:`SPLIT_HZ` and the bending band's RMS of ``rec``."""
    band = ((rec or {}).get("rms_band") or {}).get(pos, math.nan)
    return (*_split(rec, pos), float(band))


def split_table(result: dict[str, Any]) -> str:
    """Centre Wk RMS below and above 15 Hz (from the stored PSDs) and RMS in the first
    bending mode's band (8.5-9.5 Hz, unweighted) of the FE-matched model and the 3-D model,
    with each scheme's change against its model's passive car."""
    at = result.get("at_design_speed", {})
    fm, fe = at.get("fmbs", {}), at.get("ninedof_fe", {})
    top = (fm.get("passive") or {}).get("psd", {}).get("f_hz", [math.nan])[-1]
    hi = f"{SPLIT_HZ:g}-{top:g} Hz" if math.isfinite(top) else f"above {SPLIT_HZ:g} Hz"
    band = f"{BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz band"
    lines = [f"| scheme | matched 0-{SPLIT_HZ:g} Hz | matched {hi} | matched {band} | "
             f"3-D 0-{SPLIT_HZ:g} Hz | 3-D {hi} | 3-D {band} |", "|---|---|---|---|---|---|---|"]
    base = {"matched": _bands(fe.get("passive")), "3-D": _bands(fm.get("passive"))}
    for s in SCHEMES:
        cells = []
        for model, rec in (("matched", fe.get(s)), ("3-D", fm.get(s))):
            for k, x in enumerate(_bands(rec)):
                change = reduction(x, base[model][k])
                ch = "" if s == "passive" or not math.isfinite(change) else f" ({_pct(change)})"
                cells.append(f"{_f(x)}{ch}")
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _baseline_table(result: dict[str, Any]) -> str:
    lines = ["| stage | 3-D front | 3-D centre |", "|---|---|---|"]
    for stage, rec in result.get("residual_damping_baseline", {}).items():
        lines.append(f"| {stage} | {_f(_rms(rec, 'front'))} | {_f(_rms(rec, 'centre'))} |")
    return "\n".join(lines)


def _agreement_table(result: dict[str, Any]) -> str:
    lines = ["| simplified model | position | RMS band difference [dB] | max band difference "
             "[dB] | 3-D peaks [Hz] | simplified peaks [Hz] |", "|---|---|---|---|---|---|"]
    matched = f"FE-matched ({result.get('ninedof_fe_carbody', 'fe')})"
    for name, key in (("seed's Euler beam", "agreement"), (matched, "agreement_fe")):
        for pos, a in result.get(key, {}).items():
            pa = ", ".join(f"{f:.2f}" for f, _ in a["peaks_a"])
            pb = ", ".join(f"{f:.2f}" for f, _ in a["peaks_b"])
            lines.append(f"| {name} | {pos} | {a['rms_db']:.2f} | {a['max_abs_db']:.2f} | {pa} | "
                         f"{pb} |")
    return "\n".join(lines)


def _differences_table(result: dict[str, Any]) -> str:
    d = result.get("model_differences")
    if not d:
        return ""
    lines = ["| quantity | 3-D | beam model | FE-matched model |", "|---|---|---|---|"]
    for key, unit in (("mass_kg", "kg"), ("pitch_inertia_kgm2", "kg m²")):
        v = d[key]
        lines.append(f"| {key.split('_kg')[0].replace('_', ' ')} [{unit}] | {v['fmbs']:.5g} | "
                     f"{v['ninedof']:.5g} | {v['ninedof_fe']:.5g} |")
    n = d["n_flexible_modes"]
    lines.append(f"| flexible modes (all) | FE, up to 30 Hz | {n['ninedof']} | {n['ninedof_fe']} |")
    for name in ("ninedof", "ninedof_fe"):
        modes = "; ".join(f"{m['f_hz']:.2f} Hz {m['label']} (zeta {m['damping_ratio']:.3f})"
                          for m in d["modes_below_15hz"][name])
        lines.append(f"| modes below 15 Hz, {name} | | {modes if name == 'ninedof' else ''} | "
                     f"{modes if name == 'ninedof_fe' else ''} |")
    lines.append("")
    lines.append("Vertical damping per bogie / per wheelset [N s/m], the same in all models: "
                 + "; ".join(f"{s} {v['secondary_per_bogie_n_s_m']:.0f} / "
                             f"{v['primary_per_wheelset_n_s_m']:.0f}"
                             for s, v in d["damping_both_models"].items()) + ".")
    return "\n".join(lines)


def _sweep_table(result: dict[str, Any]) -> str:
    speeds = sorted({r["speed_kmh"] for r in result["speed_sweep"]})
    lines = ["| scheme | " + " | ".join(f"{s:g} km/h" for s in speeds) + " |",
             "|---|" + "---|" * len(speeds)]
    for s in SCHEMES:
        cells = []
        for sp in speeds:
            r = next(x for x in result["speed_sweep"] if x["scheme"] == s and x["speed_kmh"] == sp)
            rec = {"rms_wk": r["fmbs_rms_wk"]}
            cells.append("failed" if r.get("failed") else
                         f"{_f(_rms(rec, 'front'), 2)} / {_f(_rms(rec, 'centre'), 2)}")
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _pole_text(pole: dict[str, Any] | None) -> str:
    if not pole:
        return "—"
    return f"{100 * pole['damping_ratio']:.2f} % at {pole['f_hz']:.1f} Hz ({pole['label']})"


def _stability_cells(st: dict[str, Any] | None) -> tuple[str, str, str]:
    """(3-D poles, design-model margin, stable) cells of one robustness row."""
    if not st:
        return "—", "—", "—"
    if st.get("failed"):
        return f"not computed: {st['failed']}", "—", "—"
    three = st["three_d"]
    if st.get("device_bounds"):   # semi-active: the devices as dampers decide
        bounds = st["device_bounds"]
        worst = min((b["least_damped"] for b in bounds.values() if b["least_damped"]),
                    key=lambda p: p["damping_ratio"], default=None)
        bad = [k for k, b in bounds.items() if not b["stable"]]
        poles = (f"devices as dampers ({len(bounds)} coefficients, d_min to d_max): "
                 + (f"UNSTABLE at {', '.join(bad)}" if bad else _pole_text(worst)))
        if not three["stable"]:
            poles += f"; unclipped demand loop unstable ({_pole_text(three['unstable'][0])})"
    elif three["stable"]:
        poles = _pole_text(three["least_damped"])
    else:
        k = _fastest(three["unstable"])
        p, n = three["unstable"][k], len(three["unstable"])
        poles = (f"UNSTABLE: {n} pole{'s' if n > 1 else ''}, fastest {p['f_hz']:.1f} Hz "
                 f"({p['label']}) grows at {p['growth_rate_per_s']:.2g} 1/s")
        twins = st.get("design_model_counterparts") or []
        if len(twins) == n:
            poles += (f"; design model there: {twins[k]['f_hz']:.1f} Hz ({twins[k]['label']}), "
                      f"damping {100 * twins[k]['damping_ratio']:.2f} %")
    dm = st.get("disk_margin")
    margin = ("—" if not dm else f"{dm['alpha']:.2f} ({dm['gain_margin_db']:.1f} dB / "
              f"{dm['phase_margin_deg']:.0f}°)")
    if not st["design_model"]["stable"]:
        margin = "design loop unstable"
    n_own = st.get("controller_unstable_poles")
    if n_own is None:
        margin += "; controller's own poles not recorded"
    elif n_own:
        margin += (f"; controller unstable on its own ({n_own} pole"
                   f"{'s' if n_own > 1 else ''})")
    return poles, margin, "yes" if st["stable"] else "NO"


def _robust_table(result: dict[str, Any]) -> str:
    lines = ["| variant | scheme | controller | 3-D front | 3-D centre | 9-DOF front | "
             "9-DOF centre | 3-D closed-loop poles: least damped | disk margin (design "
             "model) | stable (eigenvalues) | 3-D run |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(result["robustness"], key=lambda r: (r["variant"], r["scheme"],
                                                         r["controller"] or "")):
        poles, margin, stable = _stability_cells(r.get("stability"))
        ran = "failed" if r.get("failed") or not r.get("finite", True) else "finished"
        lines.append(f"| {r['variant']} | {r['scheme']} | {r['controller'] or '—'} | "
                     f"{_f(_rms(r, 'front'))} | {_f(_rms(r, 'centre'))} | "
                     f"{_f(_rms({'rms_wk': r.get('ninedof_rms_wk')}, 'front'))} | "
                     f"{_f(_rms({'rms_wk': r.get('ninedof_rms_wk')}, 'centre'))} | {poles} | "
                     f"{margin} | {stable} | {ran} |")
    lines.append("")
    lines.append("Poles: the controller with the 3-D vehicle linearised about its static "
                 "state (device lags, sampled at the controller's interval); least damping "
                 "ratio above 0.1 Hz and the coordinate that dominates the mode. Semi-active: "
                 "the valve cannot feed energy in, so the vehicle with every device a damper "
                 "of constant coefficient from d_min to d_max decides (evidence, not proof: "
                 "the creep forces make the vehicle itself non-passive). Disk margin: "
                 "balanced multi-loop margin alpha at the device commands of the design "
                 "model (gain and phase range); 'controller unstable on its own': the "
                 "controller's poles with the loop to the plant open, outside the unit circle "
                 "(a complex pair counted once; its states diverge whenever the loop is "
                 "broken outside it, by a failed device or sensor).")
    lines.append("")
    lines.append("9-DOF columns: the same nominal design on the perturbed 9-DOF model (same "
                 "vertical track); shown for the perturbed variants.")
    return "\n".join(lines)


def _comfort_table(result: dict[str, Any]) -> str:
    """EN 12299 / ISO 2631-1 / Sperling figures of the 3-D runs at the design speed."""
    runs = result.get("at_design_speed", {}).get("fmbs", {})
    lines = ["| scheme | position | Wd y RMS | Wb z RMS | N_MV | N_MV (y, z only) | "
             "Sperling y | Sperling z | windows |", "|---|---|---|---|---|---|---|---|---|"]
    missing: set[str] = set()
    for s in SCHEMES:
        comfort = runs.get(s, {}).get("comfort")
        if not comfort:
            continue
        missing.update(comfort.get("missing_signals", []))
        for pos in ("front", "centre", "rear"):
            c = comfort[pos]
            if c is None:     # non-finite samples (a diverged run)
                continue
            w, en = c["weighted_rms_mps2"], c["en12299"]
            lines.append(f"| {s} | {pos} | {_f(w['wd_y'])} | {_f(w['wb_z'])} | {_f(c['n_mv'], 2)} "
                         f"| {_f(en['n_mv_present_axes'], 2)} | {_f(c['sperling']['y'], 2)} | "
                         f"{_f(c['sperling']['z'], 2)} | {en['windows']['n_windows']} x "
                         f"{en['windows']['window_s']:g} s |")
    if len(lines) == 2:
        return "No 3-D run at the design speed recorded these figures."
    if missing:
        lines += ["", "Not in the 3-D results: " + ", ".join(sorted(missing)) + "; N_MV needs "
                  "the longitudinal axis, so the (y, z only) column is a lower bound."]
    return "\n".join(lines)


def _lateral_rows(result: dict[str, Any]) -> list[tuple[str, dict | None]]:
    """(case name, lateral record) of every 3-D run in the result."""
    rows = [(f"{s}, {result['speed_kmh']:g} km/h", rec.get("lateral"))
            for s, rec in result.get("at_design_speed", {}).get("fmbs", {}).items()]
    rows += [(f"{r['scheme']}, {r['speed_kmh']:g} km/h (sweep)", r.get("lateral"))
             for r in result.get("speed_sweep", []) if r["speed_kmh"] != result["speed_kmh"]]
    rows += [(f"{r['variant']}, {r['scheme']}, {r['controller'] or 'passive'}", r.get("lateral"))
             for r in result.get("robustness", []) if r["variant"] != "nominal"]
    return rows


def lateral_table(result: dict[str, Any]) -> str:
    """Per 3-D case: lateral excursion, flange contact, Y/Q and the validity flag."""
    lines = ["| 3-D case | max lateral excursion [mm] | flange contact (any wheel) | "
             "max Y/Q | flange deflection [mm] | model validity |",
             "|---|---|---|---|---|---|"]
    for name, lat in _lateral_rows(result):
        if not lat or lat.get("validity") is None:
            lines.append(f"| {name} | — | — | — | — | not recorded |")
            continue
        v = lat["validity"]
        flag = "valid" if v["valid"] else "**OUTSIDE**: " + "; ".join(v["reasons"])
        lines.append(f"| {name} | {1e3 * lat['max_lateral_excursion_m']:.1f} | "
                     f"{100 * lat['flange_contact_share']:.1f} % | {lat['y_over_q_max']:.2f} | "
                     f"{1e3 * lat['max_flange_deflection_m']:.2f} | {flag} |")
    lines.append("")
    lines.append("Excursion: the wheelsets' lowest points (where tread and flange meet the "
                 "rail) from the track centre line, whole run; flange contact "
                 "share and Y/Q over the analysed time (Y towards the track centre, Q the wheel "
                 "load). Outside the validity: wheel lift, flange deflection beyond Nadal's "
                 "limit at the static load (the excursion past clearance plus flange "
                 "deflection), or Y/Q beyond Nadal's limit.")
    return "\n".join(lines)


def findings(result: dict[str, Any]) -> list[str]:
    """Short text of findings computed from the numbers."""
    out = []
    fm, nd = result["fmbs"], result["ninedof"]
    agr = result["agreement_below_15hz"]
    out.append(f"Below 15 Hz the passive 3-D and the seed's beam-model spectra differ by "
               f"{agr['front']:.1f} dB (front) and {agr['centre']:.1f} dB (centre) RMS over "
               "one-third-octave bands.")
    if "agreement_below_15hz_fe" in result:
        fe = result["agreement_below_15hz_fe"]
        nfe = result["ninedof_fe"]["passive"]
        out.append(f"Against the FE-matched simplified model (same mass build-up, FE modes and "
                   f"damping as the 3-D car) they differ by {fe['front']:.1f} dB (front) and "
                   f"{fe['centre']:.1f} dB (centre); its passive Wk RMS is "
                   f"{_f(_rms(nfe, 'front'))} / {_f(_rms(nfe, 'centre'))} m/s². What remains "
                   "between the seed's beam model and the 3-D car is the car body's flexibility "
                   "(three Euler-beam modes against the FE body's modes) and the longitudinal "
                   "coupling through the traction links, which the beam model lacks and the "
                   "matched model has (see the table of model differences and docs/carbody.md).")
    out.append(f"Passive Wk RMS: 3-D {_f(_rms(fm['passive'], 'front'))} / "
               f"{_f(_rms(fm['passive'], 'centre'))} m/s², 9-DOF "
               f"{_f(_rms(nd['passive'], 'front'))} / {_f(_rms(nd['passive'], 'centre'))} m/s² "
               f"(front / centre; seed 0.31 / 0.44 and 0.30 / 0.33).")
    grows = {s: growing_loop(result, s) for s in SCHEMES}
    for pos in ("front", "centre"):
        rank = lambda m: [s for s in sorted(SCHEMES[1:], key=lambda s: _rms(m[s], pos))
                          if math.isfinite(_rms(m[s], pos))]
        three_d = [s + (" (unstable loop)" if grows[s] is not None else "")
                   for s in rank(fm)]
        out.append(f"Ranking at the {pos} (best first): 3-D {', '.join(three_d)}; "
                   f"9-DOF {', '.join(rank(nd))}.")
    for stage, rec in result.get("residual_damping_baseline", {}).items():
        out.append(f"With the {stage} controller off (residual damping only) the 3-D car gives "
                   f"{_f(_rms(rec, 'front'))} / {_f(_rms(rec, 'centre'))} m/s² (front / centre): "
                   f"the plant the {stage} schemes start from.")
    failed = [s for s in SCHEMES if fm[s].get("failed")]
    if failed:
        out.append("3-D runs that failed (solver diverged): " + ", ".join(failed) + ".")
    growing = [s for s in SCHEMES if grows[s] is not None]
    if growing:
        out.append("3-D runs that finished on a loop their eigenvalues call unstable (their "
                   "figures are those of a growing run, not of a working controller): "
                   + ", ".join(growing) + ".")
    outside = [name for name, lat in _lateral_rows(result)
               if lat and lat.get("validity") and not lat["validity"]["valid"]]
    if outside:
        out.append(f"{len(outside)} 3-D run(s) left the contact model's validity (see the "
                   "wheel-rail contact table): " + ", ".join(outside) + ".")
    unstable = [r for r in result["robustness"] if r.get("failed")]
    out.append(f"Robustness: {len(result['robustness']) - len(unstable)} of "
               f"{len(result['robustness'])} perturbed/nominal 3-D runs completed.")
    evid = [r["stability"] for r in result["robustness"] if r.get("stability")]
    judged = [e for e in evid if e.get("stable") is not None]
    if judged:
        n_ok = sum(bool(e["stable"]) for e in judged)
        out.append(f"Stability (eigenvalues of the linearised 3-D loop): {n_ok} of "
                   f"{len(judged)} controlled rows stable.")
    return out


def write_report(result: dict[str, Any], out: Path, figures: bool = True) -> Path:
    """Write ``index.md`` (and the PNG figures) into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    figs = []
    if figures:
        from ..plotting.validation import all_figures

        figs = all_figures(result, out)
        from ..plotting.comfort_map import plot_comfort_map

        for s in comfort_map_schemes(result):
            figs.append(plot_comfort_map(result["at_design_speed"]["fmbs"][s]["comfort_map"],
                                         out / f"comfort_map_{s}.png",
                                         title=f"3-D {s}, {result['speed_kmh']:g} km/h"))
    meta = result.get("metadata", {})
    text = [f"# railride validation: 3-D FMBS vs 9-DOF at {result['speed_kmh']:g} km/h", "",
            f"Vehicle: {meta.get('vehicle', '')}. Track: {meta.get('track', '')}.", "",
            "## Findings", "", *[f"- {x}" for x in findings(result)], "",
            "## Wk-weighted RMS at the design speed [m/s²] (H-inf SF = 1)", "",
            summary_table(result), "",
            "Controller off (dampers replaced by the residual damping only), 3-D model, "
            "Wk RMS [m/s²]: the baseline a mechatronic stage starts from.", "",
            _baseline_table(result), "",
            f"Car-body centre, Wk RMS below and above {SPLIT_HZ:g} Hz [m/s²] (from the "
            "stored PSDs; the two add in quadrature to the Wk RMS up to their upper limit), "
            f"the RMS in the first bending mode's band ({BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz, "
            "unweighted, from the time record) and the change against each model's passive "
            "car: what each model's scheme does in the band the simplified model is built "
            "for, above it, and at the bending mode.", "",
            split_table(result), "",
            "## Lateral and overall comfort, 3-D model (EN 12299, Sperling) [m/s²]", "",
            _comfort_table(result), "",
            "## Wheel-rail contact of the 3-D runs", "", lateral_table(result), "",
            "## Agreement of the passive models below 15 Hz", "", _agreement_table(result), "",
            "## What differs between the models", "", _differences_table(result), "",
            "## Speed sweep, 3-D model (Wk RMS front / centre [m/s²])", "", _sweep_table(result),
            "", f"## Robustness (controllers designed on the nominal "
            f"{result.get('controllers', {}).get('design_model', 'beam')} design model)", "",
            _robust_table(result), "",
            "## Comfort over the floor (3-D, design speed)", "",
            "Weighted RMS over the whole floor, reconstructed from the car body's frame motion "
            "and modal coordinates (small rotations); passive and the best scheme.", "",
            _comfort_map_table(result), "",
            "## Formulation check: the linearised 3-D run against the multibody run", "",
            check_table(result.get("formulation_check"),
                        meta.get("config", {}).get("vehicle_formulation", "linearised")), "",
            "## Figures", "",
            *[f"![{p.stem}]({p.name})" for p in figs], "",
            f"Wall time {meta.get('wall_time_s', 0):.0f} s; versions: {meta.get('versions', {})}.",
            ""]
    path = out / "index.md"
    data = "\n".join(text).encode("utf-8")
    write_atomic(path, lambda f: f.write(data))
    return path


def comfort_map_schemes(result: dict[str, Any]) -> list[str]:
    """Passive and the best scheme (lowest 3-D Wk RMS at the centre) with a stored floor map."""
    at = result.get("at_design_speed", {}).get("fmbs", {})
    ranked = sorted((s for s in SCHEMES[1:] if math.isfinite(_rms(at.get(s), "centre"))),
                    key=lambda s: _rms(at[s], "centre"))
    return [s for s in ["passive"] + ranked[:1] if at.get(s, {}).get("comfort_map")]


def _comfort_map_table(result: dict[str, Any]) -> str:
    at = result["at_design_speed"]["fmbs"]
    lines = ["| scheme | worst Wk vertical [m/s²] at (x, y) [m] | Wk centre (map / sensor) | "
             "worst Wd lateral [m/s²] at (x, y) [m] |", "|---|---|---|---|"]
    for s in comfort_map_schemes(result):
        m = at[s]["comfort_map"]
        wv, wl, c = m["worst"]["vertical"], m["worst"]["lateral"], m["sensors"]["centre"]
        lines.append(f"| {s} | {wv['rms_m_s2']:.3f} at ({wv['x_m']:.2f}, {wv['y_m']:.2f}) | "
                     f"{c['map_rms_wk']:.3f} / {c['sensor_rms_wk']:.3f} | "
                     f"{wl['rms_m_s2']:.3f} at ({wl['x_m']:.2f}, {wl['y_m']:.2f}) |")
    if len(lines) == 2:
        return "No floor maps in the stored cases (computed by runs of this version)."
    return "\n".join(lines)
