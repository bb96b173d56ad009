"""The Section 4 study on a small grid: physics of the results, files, resume, JSON schema."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from railride.cli import study_cmd
from railride.errors import InputError
from railride.track import Irregularity
from railride.validation.ninedof_study import StudyConfig, summary_json, run_study

FS = 500.0


@pytest.fixture(scope="module")
def small(tmp_path_factory, vehicle):
    out = tmp_path_factory.mktemp("study")
    cfg = StudyConfig(duration_s=12.0, lead_in_s=3.0, fs_hz=FS, n_levels=2,
                      response_times_ms=(10.0, 25.0), jobs=1)
    irr = Irregularity.from_spectrum("fra5", length_m=120 / 3.6 * 15 + 40, seed_or_rng=2)
    return out, cfg, irr, run_study(vehicle, irr, cfg, out, {"psd": "fra5", "seed": 2},
                                    progress=False)


def test_study_physics(small):
    _, _, _, res = small
    pas = res["passive"]
    cases = {(c["scheme"], c["controller"], c["sf_level"]): c for c in res["cases"]}
    assert len(cases) == 4 * 2 * 2
    for ctrl in ("lqg", "hinf"):
        hi = cases[("active-secondary", ctrl, 2)]
        lo = cases[("active-secondary", ctrl, 1)]
        for p in ("front", "centre"):
            # full-active secondary beats the passive car, more so at the higher SF
            assert hi["rms_wk"][p] < lo["rms_wk"][p] < pas["rms_wk"][p]
        # the bending-mode band at the centre is cut strongly (seed Fig. 13)
        assert hi["rms_band"]["centre"] < 0.3 * pas["rms_band"]["centre"]
        for scheme in ("active-secondary", "active-primary"):
            assert cases[(scheme, ctrl, 2)]["peak_force_n"] > cases[(scheme, ctrl, 1)]["peak_force_n"]
        for scheme in ("semi-active-secondary", "semi-active-primary"):
            c = cases[(scheme, ctrl, 2)]
            assert c["mean_power_w"] > 0                      # dampers dissipate on average
            # the valve damper (lag on the coefficient, F = c v_rel) never pushes: not one
            # sample with F v_rel < 0 on any device
            assert c["non_dissipative_fraction"] == 0.0
    # H-infinity designs are recorded with the gamma rule
    d = cases[("active-primary", "hinf", 1)]["design"]
    assert d["gamma"] == pytest.approx(1.5 * d["gamma_opt"]) and d["peak"] <= d["gamma"] * 1.001


def test_study_files_json_and_resume(small, vehicle):
    out, cfg, irr, res = small
    for name in ("summary.md", "cases.csv", "response_time.csv", "study.json",
                 "psd_lqg_front.png", "psd_hinf_centre.png", "rms_wk_vs_sf.png",
                 "rms_band_vs_sf.png", "peak_force_vs_sf.png", "response_time.png",
                 "hinf_weights.png"):
        assert (out / name).stat().st_size > 0, name
    # the design notes name the force-weight calibration that ran (the default: Table 2)
    assert "the Table 2 level" in (out / "summary.md").read_text()
    assert "Fig. 14" not in (out / "summary.md").read_text()
    assert len(list((out / "cases").glob("*.json"))) == 16 + 8 + 1
    j = summary_json(res)
    assert set(j) >= {"passive", "cases", "response_time"}
    assert set(j["passive"]) == {"rms_wk", "rms_band"}
    assert set(j["passive"]["rms_wk"]) == {"front", "centre"}
    for c in j["cases"]:
        semi = c["scheme"].startswith("semi-active")
        assert set(c) == {"scheme", "controller", "sf", "rms_wk", "rms_band", "peak_force_n"} | (
            {"non_dissipative_fraction"} if semi else set())
        if semi:
            assert c["non_dissipative_fraction"] == 0.0     # the valve never pushes
        assert c["controller"] in ("lqg", "hinf")
        assert c["scheme"] in ("active-secondary", "semi-active-secondary", "active-primary",
                               "semi-active-primary")
    assert {r["tr_ms"] for r in j["response_time"]} == {10.0, 25.0}
    assert all(set(r) == {"scheme", "tr_ms", "rms_wk"} for r in j["response_time"])
    json.dumps(j)                                             # serialisable
    ten = [r for r in res["response_time"] if r["tr_ms"] == 10.0]
    assert all(abs(r["change_vs_10ms"]["front"]) < 1e-12 for r in ten)
    # resume: nothing recomputed, same numbers
    again = run_study(vehicle, irr, cfg, out, progress=False, figures=False)
    assert again["metadata"]["cases_computed"] == 0
    a = np.array([c["rms_wk"]["centre"] for c in again["cases"]])
    b = np.array([c["rms_wk"]["centre"] for c in res["cases"]])
    np.testing.assert_array_equal(a, b)


def _parser():
    p = argparse.ArgumentParser(prog="railride")
    study_cmd.add_parser(p.add_subparsers(dest="command"))
    return p


@pytest.mark.parametrize("argv, match", [
    (["--duration-s", "2"], "duration"),
    (["--jobs", "0"], "jobs"),
    (["--gamma-factor", "0.5"], "gamma-factor"),
    (["--fs-hz", "50"], "fs-hz"),
])
def test_cli_rejects_bad_values(argv, match, tmp_path):
    args = _parser().parse_args(["study", "ninedof", "--out", str(tmp_path)] + argv)
    with pytest.raises(InputError, match=match):
        args.run(args)


@pytest.mark.slow
def test_cli_full_study(tmp_path, capsys):
    out = tmp_path / "s.json"
    args = _parser().parse_args(["study", "ninedof", "--out", str(tmp_path / "o"),
                                 "--duration-s", "30", "--json", str(out), "--no-progress"])
    assert args.run(args) == 0
    data = json.loads(out.read_text())
    assert len(data["cases"]) == 80 and len(data["response_time"]) == 24
    assert "passive" in capsys.readouterr().out



@pytest.mark.slow
def test_study_semi_active_design_rule(small, tmp_path, vehicle):
    """``about-passive``: the semi-active schemes get their own designs, made about the
    passive dampers they replace; the full-active cases are the same designs as before.

    On the seed's beam model the seed's rule is the better one for semi-active secondary
    but at the highest LQG level (measured, centre Wk, seed's rule against about-passive:
    H-inf SF 0.3 0.134 against 0.173 m/s^2, SF 3 0.185 against 0.198; LQG SF 0.1 0.152
    against 0.278, SF 10 0.175 against 0.169): its full-active design does not lean on the
    1 Hz forces a damper cannot give, unlike the one on the FE-matched model
    (``tests/validation/test_semi_active_rule.py``). Slow: a second small study.
    """
    _, cfg, irr, base = small
    from dataclasses import replace

    res = run_study(vehicle, irr, replace(cfg, semi_active_design="about-passive"), tmp_path,
                    {"psd": "fra5", "seed": 2}, progress=False)
    old = {(c["scheme"], c["controller"], c["sf_level"]): c for c in base["cases"]}
    new = {(c["scheme"], c["controller"], c["sf_level"]): c for c in res["cases"]}
    for key, c in new.items():
        if key[0].startswith("semi-active"):
            assert c["design"]["nominal_damping_ns_per_m"] > 0
            assert c["non_dissipative_fraction"] == 0.0
            assert "nominal_damping_ns_per_m" not in old[key]["design"]
        else:
            assert "nominal_damping_ns_per_m" not in c["design"]
            assert c["rms_wk"] == old[key]["rms_wk"]
        if key[0] == "semi-active-secondary" and key[1:] != ("lqg", 2):
            assert old[key]["rms_wk"]["centre"] < new[key]["rms_wk"]["centre"]
        elif key[0] == "semi-active-secondary":         # within 5 % there, either way
            assert old[key]["rms_wk"]["centre"] == pytest.approx(
                new[key]["rms_wk"]["centre"], rel=0.05)


@pytest.mark.parametrize("level, words", [(1.6e-5, "Table 2"), (4e-5, "Fig. 14"),
                                          (8e-5, "--actuator-weight")])
def test_design_notes_name_the_force_weight_calibration(level, words):
    from railride.validation._study_report import _actuator_level_origin
    assert words in _actuator_level_origin(level)
