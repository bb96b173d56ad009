"""Command line: the ninedof job, vehicle show/check, and one-line errors."""

from __future__ import annotations

import json
import tomllib

import pytest

from railride.cli import main
from railride.vehicle import default_vehicle_text


def test_vehicle_show_prints_the_default_file(capsys):
    assert main(["vehicle", "show"]) == 0
    out = capsys.readouterr().out
    assert tomllib.loads(out) == tomllib.loads(default_vehicle_text())


def test_vehicle_check(tmp_path, capsys):
    p = tmp_path / "car.toml"
    p.write_text(default_vehicle_text())
    assert main(["vehicle", "check", str(p)]) == 0
    assert "OK" in capsys.readouterr().out


def test_ninedof_json_schema(tmp_path, capsys):
    out = tmp_path / "r.json"
    plots = tmp_path / "plots"
    code = main(["ninedof", "--track-psd", "fra4", "--speed-kmh", "120", "--duration-s", "20",
                 "--fs-hz", "400", "--seed", "3", "--json", str(out), "--plot", str(plots)])
    assert code == 0
    text = capsys.readouterr().out
    assert "Wk RMS" in text and "bending 1" in text
    data = json.loads(out.read_text())
    for key in ("rms_wk", "rms", "rms_band"):
        assert set(data[key]) == {"front", "centre", "rear"}
        assert all(v > 0 for v in data[key].values())
    assert data["speed_kmh"] == 120
    assert data["seed"] == 3
    assert {"f_hz", "zeta", "label"} <= set(data["eigen"][0])
    par = data["parameters"]
    for name in ("Mc", "Jc", "Lc", "Lt", "Mt", "Jt", "Lw", "Kp", "Cp", "Ks", "Cs", "carbody",
                 "xc", "carbody_modes"):
        assert name in par
    # default: the seed's beam car body, its first bending mode from the vehicle file
    from railride.vehicle import load_vehicle

    cb = load_vehicle().carbody
    assert par["carbody"] == "beam" and len(par["carbody_modes"]) == 3
    first = par["carbody_modes"][0]
    assert {"f_hz", "damping_ratio", "label", "modal_mass", "shape"} <= set(first)
    assert first["f_hz"] == pytest.approx(cb.first_bending_frequency)
    assert first["damping_ratio"] == pytest.approx(cb.first_bending_damping)
    assert first["modal_mass"] == pytest.approx(par["Mc"])
    assert "numpy" in data["versions"] and "fs_hz" in data["solver"]
    assert (plots / "psd_centre.png").stat().st_size > 1000


def test_same_seed_same_result(tmp_path):
    args = ["ninedof", "--duration-s", "10", "--fs-hz", "200", "--seed", "5", "--json"]
    main(args + [str(tmp_path / "a.json")])
    main(args + [str(tmp_path / "b.json")])
    a, b = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json"))
    assert a["rms_wk"] == b["rms_wk"]


@pytest.mark.parametrize("args,fragment", [
    (["ninedof", "--track-psd", "fra9"], "fra9"),
    (["ninedof", "--track-file", "/nonexistent/track.csv"], "track.csv"),
    (["ninedof", "--speed-kmh", "-5"], "--speed-kmh"),
    (["ninedof", "--duration-s", "0"], "--duration-s"),
    (["ninedof", "--fs-hz", "20"], "--fs-hz"),
    (["ninedof", "--seed", "-3"], "--seed"),
    (["validate", "--quick", "--track-psd", "nope"], "nope"),
    (["validate", "--quick", "--jobs", "0"], "--jobs"),
    (["validate", "--quick", "--formulation-check-s", "-1"], "--formulation-check-s"),
    (["validate", "--quick", "--vehicle-formulation", "multibody", "--formulation-check-s", "5"],
     "nothing to check"),
    (["ninedof", "--vehicle", "/nonexistent/car.toml"], "car.toml"),
    (["validate", "--quick", "--lqg-noise", "0"], "--lqg-noise"),
    (["validate", "--quick", "--hinf-noise", "-1"], "--hinf-noise"),
    (["simulate", "--scheme", "active-secondary", "--hinf-noise", "x"], "--hinf-noise"),
    (["study", "ninedof", "--lqg-noise", "loud"], "--lqg-noise"),
])
def test_bad_input_is_one_line_exit_2(capsys, args, fragment):
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("railride: error:") and fragment in err
    assert "\n" not in err and "Traceback" not in err


def test_track_file_too_short(tmp_path, capsys):
    p = tmp_path / "short.csv"
    p.write_text("distance_m,vertical_m\n" + "".join(f"{i},{0.001 * (i % 3)}\n" for i in range(50)))
    assert main(["ninedof", "--track-file", str(p), "--duration-s", "10"]) == 2
    err = capsys.readouterr().err
    assert "short.csv" in err or "long" in err


def test_warnings_print_as_one_line(monkeypatch, capsys):
    """A warning raised inside any subcommand prints as one line, no source line."""
    import warnings

    import railride.cli as cli

    def warn_and_succeed(args):
        warnings.warn("the run left the contact model's validity\nsecond line", UserWarning)
        return 0

    parser = cli.build_parser()
    args = parser.parse_args(["vehicle", "show"])
    monkeypatch.setattr(cli, "build_parser", lambda: _Fixed(parser, args, warn_and_succeed))
    import sys

    with warnings.catch_warnings():   # Python's own printing (pytest records otherwise)
        warnings.simplefilter("always")
        warnings.showwarning = lambda m, c, f, n, file=None, line=None: sys.stderr.write(
            warnings.formatwarning(m, c, f, n, line))
        assert cli.main(["vehicle", "show"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["railride: warning: the run left the contact model's validity"]
    assert warnings.formatwarning is not cli._one_line      # restored afterwards


class _Fixed:
    """A parser stand-in that returns fixed arguments with another ``run``."""

    def __init__(self, parser, args, run):
        self.args = args
        self.args.run = run

    def parse_args(self, argv):
        return self.args
