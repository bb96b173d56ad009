"""The main job on a tiny configuration (rigid car body, short records): files, schema, resume."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from railride.cli import main
from railride.validation import ValidationConfig, run_validation, vehicle_variant
from railride.validation.formulation_check import BOUND, CHECK_SCHEMES
from railride.vehicle import load_vehicle

SCHEMES = ("passive", "active-secondary", "semi-active-secondary", "active-primary",
           "semi-active-primary")


def test_vehicle_variant_scales_body_and_suspension():
    v = load_vehicle()
    w = vehicle_variant(v, carbody_mass=1.2, suspension=0.8)
    # Every part of the build-up is 20 % heavier: mass and inertia tensor scale by 1.2, the
    # centre of gravity stays; the optional stated mass check scales with them, absent
    # optional checks stay absent.
    from railride.carbody_fe.buildup import carbody_mass_properties

    pv, pw = carbody_mass_properties(v), carbody_mass_properties(w)
    assert w.carbody_mass == pytest.approx(1.2 * v.carbody_mass, rel=1e-9)
    np.testing.assert_allclose(pw.inertia, 1.2 * pv.inertia, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(pw.cog, pv.cog, atol=1e-9)
    assert w.carbody.mass == pytest.approx(1.2 * v.carbody.mass)
    assert w.carbody.inertia_yy is None and v.carbody.inertia_yy is None
    assert w.carbody.payload.mass == pytest.approx(1.2 * v.carbody.payload.mass)
    assert w.primary.spring_stiffness_z == pytest.approx(0.8 * v.primary.spring_stiffness_z)
    assert w.secondary.vertical_damper_coefficient == pytest.approx(
        0.8 * v.secondary.vertical_damper_coefficient)
    assert w.secondary.air_spring_semi_spacing == v.secondary.air_spring_semi_spacing
    assert w.bogie == v.bogie


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    cfg = ValidationConfig.quick(duration_s=5.0, speeds_kmh=(120.0,), flexible=False,
                                 robustness=(("car-body mass +20 %", 1.2, 1.0),),
                                 robustness_schemes=("semi-active-primary",), workers=2)
    track = {"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]}
    result = run_validation(load_vehicle(), track, cfg, out, progress=False)
    return out, cfg, track, result


def test_the_linearised_job_checks_itself_against_the_multibody_run(tiny):
    # the job's 3-D cases ran linearised (the default); the passive car and every scheme
    # also ran with both formulations on the short record: the linearised run within the
    # 0.5 % it was verified to
    out, cfg, _, _ = tiny
    data = json.loads((out / "validation.json").read_text())
    assert cfg.vehicle_formulation == "linearised"
    assert data["metadata"]["config"]["vehicle_formulation"] == "linearised"
    check = data["formulation_check"]
    assert set(check["schemes"]) == set(CHECK_SCHEMES) and check["duration_s"] == 5.0
    for scheme, row in check["schemes"].items():
        assert row["multibody"]["centre"] > 0 and row["linearised"]["centre"] > 0
        assert all(abs(d) <= BOUND for d in row["deviation"].values()), (scheme, row)
    controlled = check["schemes"]["active-secondary"]["multibody"]["centre"]
    assert controlled < 0.8 * check["schemes"]["passive"]["multibody"]["centre"]
    assert check["within_bound"] and check["max_abs_deviation"] > 0.0
    text = (out / "index.md").read_text()
    assert "## Formulation check" in text and "within the 0.5 %" in text


def test_report_files_and_schema(tiny):
    out, _, _, result = tiny
    data = json.loads((out / "validation.json").read_text())
    for model in ("ninedof", "fmbs"):
        assert set(data[model]) == set(SCHEMES)
        assert set(data[model]["passive"]["rms_wk"]) == {"front", "centre"}
    assert all(math.isfinite(data["agreement_below_15hz"][p]) for p in ("front", "centre"))
    text = (out / "index.md").read_text()
    assert "## Findings" in text and "Robustness" in text
    # the report says which weights designed the controllers
    factor = data["controllers"]["hinf_weights"]["noise_factor"]
    assert factor == 1000.0 and f"noise weight W_n {factor:g} x the seed's" in text
    comfort = data["at_design_speed"]["fmbs"]["passive"]["comfort"]["centre"]
    assert comfort["en12299"]["windows"]["n_windows"] == 1          # 5 s records
    assert comfort["n_mv"] >= comfort["en12299"]["n_mv_present_axes"] > 0   # x, y, z
    assert "Lateral and overall comfort" in text
    assert "## Wheel-rail contact of the 3-D runs" in text
    runs = [r for r in data["at_design_speed"]["fmbs"].values() if not r.get("failed")]
    assert runs and all(r["lateral"]["validity"] is not None for r in runs)
    assert (out / "fig05_passive_psd.png").stat().st_size > 1000
    assert (out / "fig18_speed_sweep.png").exists()
    # The 9-DOF passive figure of the report equals the plain 9-DOF run (same track).
    assert data["ninedof"]["passive"]["rms_wk"]["front"] > 0
    # every semi-active run of the three models records that its valve never pushed
    for model in ("ninedof", "ninedof_fe", "fmbs"):
        for scheme in ("semi-active-secondary", "semi-active-primary"):
            rec = data[model][scheme]
            if rec["rms_wk"] is not None:
                assert rec["non_dissipative_fraction"] == 0.0, (model, scheme)
                assert rec["peak_force_n"] > 0
    # Every controlled robustness row carries computed stability evidence: semi-active
    # rows are judged by the vehicle with the devices as dampers from d_min to d_max.
    rows = [r for r in data["robustness"] if r["controller"]]
    assert rows
    for r in rows:
        st = r["stability"]
        assert isinstance(st["stable"], bool)
        assert {"d_min", "d_max"} <= set(st["device_bounds"]) and len(st["device_bounds"]) == 5
        assert st["disk_margin"]["alpha"] > 0
        assert st["stable"] == all(b["stable"] for b in st["device_bounds"].values())
        # one design-model counterpart per pole that grows in the 3-D loop, near it
        grows = st["three_d"]["unstable"]
        assert len(st["design_model_counterparts"]) == len(grows)
        for g, c in zip(grows, st["design_model_counterparts"]):
            assert abs(c["f_hz"] - g["f_hz"]) < 0.5 * g["f_hz"]
    assert "stable (eigenvalues)" in text


def test_report_splits_the_centre_at_15_hz(tiny):
    # the two bands of the split table tile the stored PSD: they add in quadrature to its
    # Wk RMS, which is the time-domain Wk RMS but for the content above the PSD's range
    from railride.comfort.spectrum import rms_from_psd
    from railride.validation._fmbs_report import _split, split_table

    out, _, _, _ = tiny
    data = json.loads((out / "validation.json").read_text())
    rec = data["at_design_speed"]["fmbs"]["passive"]
    lo, hi = _split(rec)
    whole = rms_from_psd(rec["psd"]["f_hz"], rec["psd"]["centre"], "wk")
    assert math.hypot(lo, hi) == pytest.approx(whole, rel=1e-9)
    assert lo > hi > 0
    assert whole == pytest.approx(rec["rms_wk"]["centre"], rel=0.15)
    table = split_table(data)
    assert table.count("\n") == 1 + len(SCHEMES) and "3-D 15-30 Hz" in table
    # the band column is the record's bending-band RMS, also in the summary JSON
    band = rec["rms_band"]["centre"]
    assert table.splitlines()[2].startswith("| passive |")
    assert f"{band:.3f}" in table.splitlines()[2]
    assert data["fmbs"]["passive"]["rms_band"]["centre"] == band
    assert "Wk RMS below and above 15 Hz" in (out / "index.md").read_text()


def test_split_table_cells_and_a_failed_run():
    # each cell is the band's Wk RMS and its change against the same model's passive car;
    # a failed run has no PSD and shows a dash
    from railride.validation._fmbs_report import split_table

    f = np.linspace(0.0, 30.0, 151)
    flat = np.full_like(f, 1e-3)

    def rec(scale):
        return {"psd": {"f_hz": f.tolist(), "centre": (scale * flat).tolist()},
                "rms_band": {"centre": 0.2 * scale}}

    fm = {s: rec(1.0) for s in SCHEMES}
    fm["semi-active-secondary"] = rec(0.25)          # half the RMS in both bands
    fm["active-primary"] = {"failed": "SolverError: diverged"}
    table = split_table({"at_design_speed": {"fmbs": fm, "ninedof_fe": {}}})
    assert "3-D 8.5-9.5 Hz band" in table.splitlines()[0]
    row = next(r for r in table.splitlines() if r.startswith("| semi-active-secondary"))
    cells = [c.strip() for c in row.split("|")[1:-1]]
    assert cells[1] == cells[2] == cells[3] == "—"   # no matched model in this result
    assert cells[4].endswith("(-50 %)") and cells[5].endswith("(-50 %)")
    assert cells[6] == "0.050 (-75 %)"               # the band RMS, a quarter of passive
    failed = next(r for r in table.splitlines() if r.startswith("| active-primary"))
    assert failed.count("—") >= 6


def test_rerun_resumes_without_recomputing(tiny):
    out, cfg, track, first = tiny
    again = run_validation(load_vehicle(), track, cfg, out, progress=False, figures=False)
    assert again["metadata"]["cases_computed"] == 0
    assert again["fmbs"] == first["fmbs"]


def test_validate_cli_bad_track_file(tmp_path, capsys):
    assert main(["validate", "--quick", "--track-file", str(tmp_path / "none.csv"),
                 "--out", str(tmp_path / "r")]) == 2
    assert "none.csv" in capsys.readouterr().err


def test_report_comfort_maps(tiny):
    from railride.validation._fmbs_report import comfort_map_schemes

    out, _, _, _ = tiny
    data = json.loads((out / "validation.json").read_text())
    text = (out / "index.md").read_text()
    # floor comfort maps of passive and the best scheme: the map at the centre sensor gives
    # the sensor's own Wk RMS, and the best scheme is better than passive there
    assert "## Comfort over the floor" in text and "No floor maps" not in text
    at = data["at_design_speed"]["fmbs"]
    passive, best = comfort_map_schemes(data)
    assert passive == "passive" and (out / f"comfort_map_{best}.png").stat().st_size > 10_000
    assert (at[best]["comfort_map"]["sensors"]["centre"]["map_rms_wk"]
            < at["passive"]["comfort_map"]["sensors"]["centre"]["map_rms_wk"])
    for scheme in [s for s in SCHEMES if at[s].get("rms_wk")]:
        c = at[scheme]["comfort_map"]["sensors"]["centre"]
        assert c["map_rms_wk"] == pytest.approx(c["sensor_rms_wk"], rel=0.01)
        assert c["sensor_rms_wk"] == pytest.approx(at[scheme]["rms_wk"]["centre"], rel=1e-9)


def test_lateral_table_flags_runs_outside_the_validity():
    # every 3-D case gets a row; a run outside the contact model's validity is flagged in
    # the table and in the findings' sense (not only on the console)
    from railride.validation._fmbs_report import lateral_table

    def lat(valid, reasons=()):
        return {"max_lateral_excursion_m": 0.0095, "flange_contact_share": 0.12,
                "y_over_q_max": 0.4, "max_flange_deflection_m": 0.001,
                "validity": {"valid": valid, "reasons": list(reasons)}}

    result = {"speed_kmh": 120.0,
              "at_design_speed": {"fmbs": {"passive": {"lateral": lat(True)},
                                           "active-primary": {"lateral": lat(
                                               False, ["wheel lift: 1L"])}}},
              "speed_sweep": [{"scheme": "passive", "speed_kmh": 160.0, "lateral": None}],
              "robustness": []}
    text = lateral_table(result)
    assert "| passive, 120 km/h | 9.5 | 12.0 % | 0.40 | 1.00 | valid |" in text
    assert "**OUTSIDE**: wheel lift: 1L" in text
    assert "passive, 160 km/h (sweep) | — " in text


def test_a_finished_run_on_an_unstable_loop_is_flagged():
    # a slow growth stays small over a short record: the run finishes, but its figures are
    # not those of a working controller, and the report says so
    from railride.validation._fmbs_report import growing_loop

    pole = {"f_hz": 20.1, "label": "bogie 2 pitch", "growth_rate_per_s": 0.11}
    unstable = {"stable": False, "three_d": {"unstable": [pole]}, "device_bounds": {}}
    stable = {"stable": True, "three_d": {"unstable": []}, "device_bounds": {}}
    valve = {"stable": False, "three_d": {"unstable": []},
             "device_bounds": {"d_max": {"unstable": [pole]}, "d_min": {"unstable": []}}}
    fm = {"active-primary": {"rms_wk": {}, "stability": unstable},
          "active-secondary": {"rms_wk": {}, "stability": stable},
          "semi-active-primary": {"rms_wk": {}, "stability": valve},
          "semi-active-secondary": {"failed": "SolverError: diverged", "stability": unstable}}
    result = {"at_design_speed": {"fmbs": fm}}
    assert growing_loop(result, "active-primary") == pole
    assert growing_loop(result, "semi-active-primary") == pole
    assert growing_loop(result, "active-secondary") is None
    assert growing_loop(result, "semi-active-secondary") is None      # failed: said elsewhere
    assert growing_loop(result, "passive") is None
    fm["active-secondary"]["stability"] = {"stable": False, "three_d": {"unstable": []}}
    assert growing_loop(result, "active-secondary") == {}             # unstable, unnamed


def test_each_noise_setting_reaches_only_the_runs_it_changes():
    """Another H-inf noise weight changes the H-inf runs' case keys and no other (passive,
    controller off, LQG); another LQG noise only the LQG runs'. So a job rerun with one of
    them changed recomputes what it changes and nothing else."""
    from railride.validation.fmbs_validation import _cases

    vehicle = load_vehicle()
    track = {"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]}

    def keys(**over):
        cfg = ValidationConfig.quick(**{"lqg_measurement_noise": 1e-2, **over})
        return {(c.kind, c.scheme.name, c.controller, c.speed_kmh,
                 c.variant.name if c.variant else None, c.option("carbody")): c.key()
                for c in _cases(cfg, vehicle, cfg.setup(track))}

    base, hinf, lqg = keys(), keys(hinf_noise_factor=1.0), keys(lqg_measurement_noise=1.0)
    assert base.keys() == hinf.keys() == lqg.keys()
    for name, other, controller in (("hinf", hinf, "hinf"), ("lqg", lqg, "lqg")):
        changed = {k for k in base if base[k] != other[k]}
        assert changed, name
        for kind, scheme, ctrl, *_ in changed:
            assert ctrl == controller and scheme != "passive", (name, kind, scheme, ctrl)
        # every run of that controller on a mechatronic scheme did change
        assert all(k in changed for k in base if k[2] == controller and k[1] != "passive")
