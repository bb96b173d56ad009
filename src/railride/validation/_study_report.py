"""Tables, Markdown summary, figures and the ``--json`` summary of the 9-DOF study.

Files are written atomically.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

from ..control.weights import FORCE_LEVEL, TABLE2_LEVEL
from ..results import write_atomic, write_json_atomic

QUADRANTS = ("semi-active-secondary", "active-secondary", "semi-active-primary",
             "active-primary")
POS = ("front", "centre")


def _write_text(path: Path, text: str) -> Path:
    data = text.encode("utf-8")
    write_atomic(path, lambda f: f.write(data))
    return path


def _csv(rows: list[dict], columns: list[str]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({c: r.get(c) for c in columns})
    return buf.getvalue()


def _flat(row: dict) -> dict:
    out = {k: row[k] for k in ("scheme", "controller", "sf", "sf_level", "tr_ms") if k in row}
    for m in ("rms_wk", "rms_band", "rms"):
        for p in POS:
            out[f"{m}_{p}_ms2"] = row[m][p]
    for k in ("peak_force_n", "rms_force_n", "mean_power_w", "non_dissipative_fraction",
              "wall_time_s"):
        out[k] = row.get(k)
    d = row.get("design", {})
    for k in ("gamma_opt", "gamma", "order", "controller_stable", "design_time_s"):
        out[k] = d.get(k)
    if row.get("change_vs_10ms"):
        for p in POS:
            out[f"change_vs_10ms_{p}"] = row["change_vs_10ms"][p]
    return out


def _figure(name: str, args: tuple) -> Path:
    """One figure (top level: a process pool can run it)."""
    from ..control.weights import HinfWeights
    from ..plotting import study as fig

    if name == "plot_hinf_weights":
        args = (HinfWeights.from_dict(args[0]),) + args[1:]
    return getattr(fig, name)(*args)


def write_outputs(result: dict[str, Any], out: Path, jobs: int = 1,
                  figures: bool = True) -> list[Path]:
    """study.json, cases.csv, response_time.csv, summary.md and the PNG figures
    (rendered by ``jobs`` processes)."""

    out.mkdir(parents=True, exist_ok=True)
    paths = []
    write_json_atomic(out / "study.json", result)
    paths.append(out / "study.json")
    rows = [_flat(r) for r in result["cases"]]
    cols = list(rows[0]) if rows else []
    paths.append(_write_text(out / "cases.csv", _csv(rows, cols)))
    trs = [_flat(r) for r in result["response_time"]]
    paths.append(_write_text(out / "response_time.csv", _csv(trs, list(trs[0]) if trs else [])))
    paths.append(_write_text(out / "summary.md", summary_markdown(result)))
    if not figures:
        return paths
    lv = result["levels"]["hinf"]
    figs = [("plot_psd_quadrants", (result, c, p, out / f"psd_{c}_{p}.png"))
            for c in ("lqg", "hinf") for p in POS]
    figs += [("plot_metric_vs_level", (result, "rms_wk", out / "rms_wk_vs_sf.png")),
             ("plot_metric_vs_level", (result, "rms_band", out / "rms_band_vs_sf.png")),
             ("plot_peak_force", (result, out / "peak_force_vs_sf.png")),
             ("plot_response_time", (result, out / "response_time.png")),
             ("plot_hinf_weights", (result["weights"], out / "hinf_weights.png",
                                    [lv[0], 1.0, lv[-1]], result.get("track_input_psd")))]
    from .runner import parallel_map

    paths += parallel_map(_figure, figs, jobs)
    return paths


def _f(x: float, nd: int = 3) -> str:
    return f"{x:.{nd}f}"


def _actuator_level_origin(level: float) -> str:
    """Which calibration a force-weight level [1/N] is (``control.weights``)."""
    if abs(level - TABLE2_LEVEL) <= 1e-9 * TABLE2_LEVEL:
        return ("the Table 2 level: the full-active designs at SF_Hinf = 1 change the Wk RMS by "
                "the seed's Table 2 ratios")
    if abs(level - FORCE_LEVEL) <= 1e-9 * FORCE_LEVEL:
        return ("the force level: active-secondary peak force near 10 kN at SF_Hinf = 1, seed "
                "Fig. 14 level 6")
    return "set by --actuator-weight"


def summary_markdown(result: dict[str, Any]) -> str:
    """Markdown tables: passive, reduction factors at levels 1/6/10, peak forces, Table 2."""
    meta = result.get("metadata", {})
    cfg = meta.get("config", {})
    pas = result["passive"]
    lines = [
        "# 9-DOF study: four mechatronic schemes, LQG and H-infinity (seed Section 4)",
        "",
        f"Vehicle: {meta.get('vehicle', '?')}; speed {cfg.get('speed_kmh', '?')} km/h; "
        f"{cfg.get('duration_s', '?')} s analysed after a {cfg.get('lead_in_s', '?')} s "
        f"lead-in at {cfg.get('fs_hz', '?')} Hz; track {meta.get('track', {})}.",
        "",
        "Accelerations in m/s^2; `factor` = passive / controlled (seed Fig. 12 speaks of "
        "factors ~3 front and ~6 centre for full-active secondary at level 1).",
        "",
        "## Passive",
        "",
        "| position | Wk RMS | 8.5-9.5 Hz band RMS | RMS |",
        "|---|---|---|---|",
    ]
    for p in POS:
        lines.append(f"| {p} | {_f(pas['rms_wk'][p])} | {_f(pas['rms_band'][p], 4)} | "
                     f"{_f(pas['rms'][p])} |")
    for ctrl, title in (("lqg", "LQG (SF_LQG)"), ("hinf", "H-infinity (SF_Hinf)")):
        lines += ["", f"## {title}: Wk RMS, factor vs passive, band RMS, peak force", "",
                  "| scheme | level | SF | Wk front | factor | Wk centre | factor | "
                  "band front | band centre | peak force kN |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for scheme in QUADRANTS:
            rows = sorted((c for c in result["cases"] if c["scheme"] == scheme
                           and c["controller"] == ctrl), key=lambda c: c["sf"])
            for c in rows:
                if c["sf_level"] not in (1, 6, 10):
                    continue
                lines.append(
                    f"| {scheme} | {c['sf_level']} | {c['sf']:.3g} | {_f(c['rms_wk']['front'])}"
                    f" | {pas['rms_wk']['front'] / c['rms_wk']['front']:.2f} | "
                    f"{_f(c['rms_wk']['centre'])} | "
                    f"{pas['rms_wk']['centre'] / c['rms_wk']['centre']:.2f} | "
                    f"{_f(c['rms_band']['front'], 4)} | {_f(c['rms_band']['centre'], 4)} | "
                    f"{c['peak_force_n'] / 1e3:.1f} |")
    how = ("each T_r with its own design" if cfg.get("redesign_for_tr")
           else "the 10 ms design, only the device changes")
    lines += ["", "## Response time (seed Table 2): H-infinity at SF_Hinf = "
              f"{cfg.get('response_time_sf', 1.0)}, {how}", ""]
    trs = sorted({r["tr_ms"] for r in result["response_time"]})
    lines.append("| scheme | position | " + " | ".join(f"{t:g} ms" for t in trs) + " |")
    lines.append("|---|---|" + "---|" * len(trs))
    for scheme in QUADRANTS:
        rows = {r["tr_ms"]: r for r in result["response_time"] if r["scheme"] == scheme}
        for p in POS:
            cells = []
            for t in trs:
                r = rows.get(t)
                if r is None or r.get("change_vs_10ms") is None:
                    cells.append("-")
                elif abs(t - 10.0) < 1e-9:
                    cells.append(f"0% ({r['rms_wk'][p]:.3f})")
                else:
                    cells.append(f"{100 * r['change_vs_10ms'][p]:+.2f}%")
            lines.append(f"| {scheme} | {p} | " + " | ".join(cells) + " |")
    w = result["weights"]
    lines += ["", "## Design notes", "",
              f"- H-infinity force weight W_act: {w['actuator']['level']:.3g} /N in "
              f"{w['actuator']['f_low_hz']:g}-{w['actuator']['f_high_hz']:g} Hz "
              f"({_actuator_level_origin(w['actuator']['level'])}).",
              f"- Track weights fitted at the design speed: W_wd gain "
              f"{w['track']['displacement']['gain']:.3g} m/sqrt(Hz), corners "
              f"{w['track']['displacement']['corner_hz']:.3g} and "
              f"{w['track']['displacement'].get('corner2_hz') or float('inf'):.3g} Hz; "
              "W_wv gain "
              f"{w['track']['velocity']['gain']:.3g} (m/s)/sqrt(Hz), corner "
              f"{w['track']['velocity']['corner_hz']:.3g} Hz.",
              f"- Gamma rule: {cfg.get('hinf', {}).get('gamma_factor', 1.5)} x the optimum "
              f"(bisection to {cfg.get('hinf', {}).get('gamma_rtol', 0.05):.0%}); controller "
              f"order {cfg.get('hinf', {}).get('order')} after balanced truncation.",
              f"- Wall time {meta.get('wall_time_s', 0):.1f} s before tables and figures "
              f"(all designs done after {meta.get('design_s', 0):.1f} s, all cases after "
              f"{meta.get('compute_s', 0):.1f} s; simulations overlap the designs with "
              f"jobs > 1); {meta.get('cases_computed', '?')} of "
              f"{meta.get('cases_total', '?')} cases computed in this run (the others came "
              "from the case store).", ""]
    return "\n".join(lines)


def summary_json(result: dict[str, Any]) -> dict[str, Any]:
    """The ``--json`` summary: ``passive``, ``cases``, ``response_time``.

    ``rms_wk`` / ``rms_band`` are ``{front, centre}`` in m/s^2, ``peak_force_n`` in N,
    ``non_dissipative_fraction`` (semi-active cases: share of samples with ``F v_rel < 0``,
    largest over the devices), ``tr_ms`` in ms; ``metadata`` adds what produced them (speed, track, seed, versions).
    """
    pos = ("front", "centre")

    def two(d: dict) -> dict:
        return {p: float(d[p]) for p in pos}

    pas = result["passive"]
    meta = result.get("metadata", {})
    return {
        "passive": {"rms_wk": two(pas["rms_wk"]), "rms_band": two(pas["rms_band"])},
        "cases": [{"scheme": c["scheme"], "controller": c["controller"], "sf": float(c["sf"]),
                   "rms_wk": two(c["rms_wk"]), "rms_band": two(c["rms_band"]),
                   "peak_force_n": float(c["peak_force_n"]),
                   **({"non_dissipative_fraction": c.get("non_dissipative_fraction")}
                      if c["scheme"].startswith("semi-active") else {})}
                  for c in result["cases"]],
        "response_time": [{"scheme": r["scheme"], "tr_ms": float(r["tr_ms"]),
                           "rms_wk": two(r["rms_wk"])} for r in result["response_time"]],
        "metadata": {k: meta.get(k) for k in ("study", "vehicle", "track", "config", "lqg",
                                              "lqg_noise_rule", "versions", "wall_time_s")},
    }
