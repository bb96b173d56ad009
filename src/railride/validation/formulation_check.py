"""The linearised 3-D run checked against Exudyn's multibody run in every validation job.

The validation runs its 3-D cases with the vehicle linearised about its static state
(``vehicle_formulation="linearised"``, the default: 23-34 times faster than the multibody
run with or without a controller, docs/speed.md) because its cases are ride-comfort runs
on straight track, where the car body rotates by milliradians and the suspension strokes
are millimetres. That is an argument about this vehicle on this track, so each job checks
it: the passive car and every scheme (at its H-infinity design of the job) also run on a
short record with both formulations, and the Wk RMS deviation of the linearised run from
the multibody run is reported (section "Formulation check" of the report). Beyond
:data:`BOUND` the job warns in one line and says how to run the reference.
"""

from __future__ import annotations

import math
import warnings
from typing import Any, Callable, Sequence

from .engine import Case

CHECK_SCHEMES = ("passive", "active-secondary", "semi-active-secondary", "active-primary",
                 "semi-active-primary")
"""Schemes the formulation check runs (at the design speed, H-inf SF of the job): every
one, since the controllers amplify small plant differences differently (the semi-active
secondary valve run deviated most in ``benchmarks/fmbs.py --semi-active``)."""
BOUND = 5.0e-3
"""Largest Wk RMS deviation of the linearised run from the multibody run [-] the check
accepts without a warning (the 0.5 % to which the formulation was verified)."""
FORMULATIONS = ("linearised", "multibody")


def check_cases(make_case: Callable[..., Case], schemes: Sequence[str], hinf_sf: float,
                speed_kmh: float, duration_s: float) -> list[Case]:
    """The check's cases: each scheme with both formulations on a record of
    ``duration_s`` after the lead-in. ``make_case(kind, scheme, controller, sf, speed,
    **options)`` builds a case of the job."""
    out = []
    for scheme in schemes:
        controller, sf = (None, None) if scheme == "passive" else ("hinf", hinf_sf)
        for form in FORMULATIONS:
            out.append(make_case("formulation", scheme, controller, sf, speed_kmh,
                                 formulation=form, duration_s=float(duration_s)))
    return out


def check_record(cases: Sequence[Case], records: Sequence[dict[str, Any]]
                 ) -> dict[str, Any] | None:
    """Wk RMS of both formulations and the deviation per scheme and position; warns once
    if any deviation is beyond :data:`BOUND`, and once for the check runs' own warnings
    (which their records keep, ``warnings``, instead of saying each). None without check
    cases."""
    runs: dict[str, dict[str, dict]] = {}
    duration = None
    for c, r in zip(cases, records):
        if c.kind == "formulation":
            runs.setdefault(c.scheme.name, {})[c.option("formulation")] = r
            duration = c.option("duration_s")
    if not runs:
        return None
    schemes: dict[str, Any] = {}
    worst = (0.0, "", "")
    for scheme, by in runs.items():
        lin, ref = by.get("linearised", {}), by.get("multibody", {})
        row: dict[str, Any] = {f: by.get(f, {}).get("rms_wk") for f in FORMULATIONS}
        row["realtime_factor"] = {f: by.get(f, {}).get("realtime_factor") for f in FORMULATIONS}
        failed = {f: by[f]["failed"] for f in FORMULATIONS if by.get(f, {}).get("failed")}
        if failed:
            row["failed"] = failed
        if lin.get("rms_wk") and ref.get("rms_wk"):
            dev = {p: lin["rms_wk"][p] / ref["rms_wk"][p] - 1.0 for p in ref["rms_wk"]}
            row["deviation"] = dev
            for p, d in dev.items():
                if math.isfinite(d) and abs(d) > abs(worst[0]):
                    worst = (d, scheme, p)
        schemes[scheme] = row
    said: dict[str, list[str]] = {}
    for scheme, by in runs.items():
        w = {f: by[f]["warnings"] for f in FORMULATIONS if by.get(f, {}).get("warnings")}
        if w:
            schemes[scheme]["warnings"] = w
            said.update({f"{scheme} ({f})": msgs for f, msgs in w.items()})
    if said:
        first = next(iter(said.values()))[0]
        n_runs = sum(len(by) for by in runs.values())
        warnings.warn(f"formulation check: {len(said)} of {n_runs} runs warned, e.g. "
                      f"{next(iter(said))}: {first} (all in validation.json, "
                      "formulation_check)", UserWarning, stacklevel=2)
    within = all("deviation" in r and all(abs(d) <= BOUND for d in r["deviation"].values())
                 for r in schemes.values())
    if not within:
        problems = [f"{scheme}: {form} run failed ({msg})"
                    for scheme, r in schemes.items() for form, msg in r.get("failed", {}).items()]
        problems += [f"{scheme}, {p}: {d * 100:+.2f} %" for scheme, r in schemes.items()
                     for p, d in r.get("deviation", {}).items() if not abs(d) <= BOUND]
        warnings.warn("formulation check: the linearised run against the multibody run, "
                      + "; ".join(problems) + f" (bound {BOUND * 100:.1f} %): run the job with "
                      "--vehicle-formulation multibody for the reference", UserWarning,
                      stacklevel=2)
    return {"duration_s": duration, "reference": "multibody", "bound": BOUND,
            "within_bound": within, "max_abs_deviation": abs(worst[0]), "schemes": schemes}


def check_table(check: dict[str, Any] | None, formulation: str = "linearised") -> str:
    """Markdown of :func:`check_record` (a sentence if there is no check; ``formulation``:
    the one the job's 3-D cases ran)."""
    if not check:
        if formulation == "multibody":
            return ("The 3-D cases ran with Exudyn's multibody integration (the reference); "
                    "no formulation check.")
        return "The 3-D cases ran linearised; the formulation check was switched off."
    lines = ["| scheme | multibody Wk front / centre / rear [m/s²] | linearised | deviation | "
             "real-time factor multibody / linearised |", "|---|---|---|---|---|"]

    def rms(x: dict | None) -> str:
        return "failed" if not x else " / ".join(f"{v:.4f}" for v in x.values())

    for scheme, r in check["schemes"].items():
        dev = r.get("deviation")
        cell = " / ".join(f"{d * 100:+.2f} %" for d in dev.values()) if dev else "—"
        rt = r["realtime_factor"]
        speed = " / ".join("—" if rt[f] is None else f"{rt[f]:.1f}" for f in
                           ("multibody", "linearised"))
        lines.append(f"| {scheme} | {rms(r['multibody'])} | {rms(r['linearised'])} | {cell} | "
                     f"{speed} |")
    lines.append("")
    verdict = ("within" if check["within_bound"] else "**beyond**")
    lines.append(f"Both formulations on a {check['duration_s']:g} s record (after the "
                 "lead-in) of the job's track specification, H-inf designs of the job; "
                 f"largest deviation {check['max_abs_deviation'] * 100:.2f} %, {verdict} "
                 f"the {check['bound'] * 100:.1f} % to which the linearised formulation was "
                 "verified (docs/speed.md). The other 3-D cases ran linearised.")
    return "\n".join(lines)
