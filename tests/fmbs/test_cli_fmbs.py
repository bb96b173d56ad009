"""``railride simulate`` and ``railride eigen`` (parsers built here until the lead wires them)."""

from __future__ import annotations

import argparse
import json

import pytest

from railride.cli import eigen_cmd, simulate_cmd
from railride.errors import InputError


def _run(argv):
    parser = argparse.ArgumentParser(prog="railride")
    sub = parser.add_subparsers(dest="command")
    simulate_cmd.add_parser(sub)
    eigen_cmd.add_parser(sub)
    args = parser.parse_args(argv)
    return args.run(args)


def test_simulate_json_keys(tmp_path, capsys):
    out = tmp_path / "sim.json"
    code = _run(["simulate", "--speed-kmh", "120", "--track-psd", "fra4", "--duration-s", "6",
                 "--seed", "2", "--no-progress", "--json", str(out), "--plot",
                 str(tmp_path / "plots")])
    assert code == 0
    assert "Wk RMS" in capsys.readouterr().out
    data = json.loads(out.read_text())
    for key in ("rms_wk", "rms", "rms_band"):
        assert set(data[key]) == {"front", "centre", "rear"}
        assert all(v > 0 for v in data[key].values())
    assert len(data["wheel_loads_n"]) == 8
    assert data["n_flexible_modes"] > 0          # flexible car body by default
    for key in ("vehicle_mass_kg", "realtime_factor", "min_wheel_load_n"):
        assert data[key] > 0
    assert data["seed"] == 2 and "step_s" in data["solver"] and "exudyn" in data["versions"]
    # Lateral / overall comfort (EN 12299): 6 s analysed -> one 5 s window; all three floor
    # axes are recorded, so N_MV is given and exceeds its (y, z) part.
    comfort = data["comfort"]
    assert not comfort["missing_signals"]
    for pos in ("front", "centre", "rear"):
        c = comfort[pos]
        assert c["en12299"]["windows"]["n_windows"] == 1
        assert c["n_mv"] >= c["en12299"]["n_mv_present_axes"] > 0
        assert c["en12299"]["n_mv_present_axes"] > 0 and c["weighted_rms_mps2"]["wd_y"] > 0
        # the same Wk filter over the same analysed part as rms_wk (mean removal aside)
        assert c["weighted_rms_mps2"]["wk_z"] == pytest.approx(data["rms_wk"][pos], rel=1e-3)
    assert (tmp_path / "plots" / "psd_centre.png").stat().st_size > 1000
    # lateral figures of the run (railride.fmbs.flange)
    assert data["max_lateral_excursion_m"] > 0 and 0 <= data["flange_contact_share"] <= 1
    assert data["y_over_q_max"] > 0
    assert data["validity"]["valid"] == (not data["validity"]["reasons"])


def test_simulate_rigid_vertical_only(tmp_path):
    out = tmp_path / "r.json"
    assert _run(["simulate", "--rigid", "--vertical-only", "--duration-s", "1",
                 "--no-progress", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["n_flexible_modes"] == 0 and data["channels"] == ["vertical"]


def test_eigen_json(tmp_path, capsys):
    out = tmp_path / "e.json"
    assert _run(["eigen", "--rigid", "--f-max-hz", "12", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "car-body bounce" in text and "beside the simplified model (rigid" in text
    data = json.loads(out.read_text())
    assert {"f_hz", "zeta", "label"} <= set(data["modes_3d"][0])
    assert data["partner"] == "rigid" and data["scheme"] == "passive"
    pairs = {p["kind"]: p for p in data["comparison"]}
    assert pairs["bounce"]["f_3d_hz"] == pytest.approx(0.99, abs=0.05)
    assert pairs["bounce"]["f_simplified_hz"] == pytest.approx(0.99, abs=0.05)


def test_eigen_scheme_with_its_controller_off(capsys):
    # the primary dampers replaced by the residual damping in both models: bogie pitch
    # (about 10 Hz) falls from about 30 % to about 1 % damping in both
    assert _run(["eigen", "--rigid", "--f-max-hz", "12", "--scheme", "active-primary"]) == 0
    text = capsys.readouterr().out
    assert "active-primary with its controller off" in text
    row = next(r for r in text.splitlines() if r.startswith("bogie pitch "))
    zeta_simplified, zeta_3d = (float(x) for x in row.split()[-2:])
    assert zeta_simplified < 0.03 and zeta_3d < 0.03


@pytest.mark.parametrize("argv,fragment", [
    (["simulate", "--speed-kmh", "-3", "--duration-s", "1"], "--speed-kmh"),
    (["simulate", "--duration-s", "0"], "--duration-s"),
    (["simulate", "--track-psd", "fra9", "--duration-s", "1"], "fra9"),
    (["simulate", "--step-s", "0.5", "--duration-s", "1"], "solver step"),
    (["eigen", "--f-max-hz", "-1"], "--f-max-hz"),
    (["eigen", "--speeds", "100:120:10", "--scheme", "active-primary"], "--scheme"),
])
def test_user_errors_are_input_errors(argv, fragment):
    with pytest.raises(InputError, match=fragment):
        _run(argv)


def test_simulate_linearised_formulation_is_recorded(tmp_path):
    out = tmp_path / "lin.json"
    code = _run(["simulate", "--rigid", "--duration-s", "2", "--lead-in-s", "1",
                 "--vehicle-formulation", "linearised", "--no-progress", "--json", str(out)])
    assert code == 0
    data = json.loads(out.read_text())
    assert data["solver"]["vehicle_formulation"] == "linearised"
    assert data["solver"]["linearised"]["states"] > 100
    assert all(v > 0 for v in data["rms_wk"].values())
