"""How far a design's loop stays stable when the car's load and suspension change.

Module under test: railride.validation.load_robustness (and ``railride study
load-robustness``).

The findings it asserts, on the design models, H-infinity SF 1, 120 km/h:

* the seed's beam model: the active-secondary design at the Table-2 force-weight level is
  stable over +-20 % car-body mass and suspension (default run);
* the FE-matched model, the validation's design model (slow): at the Table-2 level and
  the seed's noise weight W_n the same scheme's design loses stability within +-10 %
  car-body mass, and ten times the force level does not make it stand a lighter car; at
  the W_n rule's level (1000 times the seed's) every scheme's design stands +-20 % of both,
  at the seed's none does, and each cuts the centre's Wk RMS by less;
* LQG on the FE-matched model: the active-secondary design at the noise rule's level
  stands +-20 % car-body mass and suspension; at the seed's W_n level (1e-8) it is unstable
  at +-5 % of either while cutting the centre by no more than 10 points more.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from railride.cli import main
from railride.control.weights import FORCE_LEVEL, HINF_NOISE_FACTOR, TABLE2_LEVEL
from railride.errors import InputError
from railride.track import Irregularity, wheel_inputs
from railride.validation.load_robustness import (design_loop_stability, load_robustness,
                                                 stable_range)
from railride.validation.scheme_controller import design_scheme_controller, lqg_rule_noise
from railride.validation.semi_active_limits import passive_ride
from railride.vehicle import load_vehicle

FS, LEAD_IN, DURATION, SPEED = 1000.0, 3.0, 15.0, 120 / 3.6


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


@pytest.fixture(scope="module")
def inputs(vehicle):
    t = np.arange(int((LEAD_IN + DURATION) * FS) + 1) / FS
    irr = Irregularity.from_spectrum("fra5", length_m=SPEED * t[-1] + 40.0, seed_or_rng=2)
    return wheel_inputs(irr, SPEED, t, vehicle.axle_x)


def _record(vehicle, inputs, carbody, level, factor=HINF_NOISE_FACTOR,
            scheme="active-secondary"):
    passive = passive_ride(vehicle, carbody, inputs, FS, LEAD_IN)
    return load_robustness(vehicle, scheme, "hinf", level, carbody, inputs, FS,
                           LEAD_IN, passive, hinf_noise_factor=factor)


def test_beam_design_stands_twenty_percent(vehicle, inputs):
    rec = _record(vehicle, inputs, "beam", TABLE2_LEVEL)
    mass, susp = rec.ranges["carbody_mass"], rec.ranges["suspension"]
    assert mass.lower <= 0.8 and mass.upper >= 1.2, mass
    assert susp.lower <= 0.8 and susp.upper >= 1.2, susp
    assert rec.covers(0.2)
    assert rec.ride is not None and rec.ride.change_wk["centre"] < -0.5
    assert rec.disk_margin is not None and rec.disk_margin.alpha > 0.3
    assert rec.ride_failure is None
    json.dumps(rec.to_dict())


def test_a_range_stops_where_the_loop_goes_unstable(vehicle):
    ctrl = design_scheme_controller(vehicle, "active-secondary", "hinf", 1.0,
                                    design_model="beam").matrices
    # The same controller with its commands reversed: positive feedback of the car body's
    # acceleration, unstable at the nominal vehicle already.
    flipped = dataclasses.replace(ctrl, C=-ctrl.C, Dy=-ctrl.Dy)
    assert not design_loop_stability(vehicle, "secondary", flipped, "beam").stable
    r = stable_range(vehicle, "secondary", flipped, "beam", "carbody_mass")
    assert (r.lower, r.upper, r.unstable_below, r.unstable_above) == (1.0, 1.0, 1.0, 1.0)
    assert r.pole_below["growth_rate_per_s"] > 0
    assert not r.nominal_stable and not r.covers(0.0) and not r.covers(0.05)
    # A finer, shorter grid of the stable design.
    r = stable_range(vehicle, "secondary", ctrl, "beam", "suspension", step=0.1, reach=0.2)
    assert (r.lower, r.upper) == (0.8, 1.2) and r.unstable_below is None
    with pytest.raises(InputError, match="step"):
        stable_range(vehicle, "secondary", ctrl, "beam", "suspension", step=0.3, reach=0.2)


def test_a_range_is_the_unbroken_stretch_around_one(vehicle, monkeypatch):
    """Stable at 0.95 and 0.90, unstable at 0.85, stable again at 0.80: the range ends at
    0.90 and names 0.85; above 1 it ends at the first unstable factor, 1.10."""
    import railride.validation.load_robustness as lr

    ctrl = design_scheme_controller(vehicle, "active-secondary", "hinf", 1.0,
                                    design_model="beam").matrices
    real = lr.design_loop_stability
    unstable = real(vehicle, "secondary", dataclasses.replace(ctrl, C=-ctrl.C, Dy=-ctrl.Dy),
                    "beam")
    stable = real(vehicle, "secondary", ctrl, "beam")
    masses = []

    def fake(v, stage, c, carbody):
        m = v.carbody.payload.mass / vehicle.carbody.payload.mass
        masses.append(round(m, 6))
        return unstable if round(m, 6) in (0.85, 1.1) else stable

    monkeypatch.setattr(lr, "design_loop_stability", fake)
    r = lr.stable_range(vehicle, "secondary", ctrl, "beam", "carbody_mass")
    assert (r.lower, r.upper, r.unstable_below, r.unstable_above) == (0.9, 1.05, 0.85, 1.1)
    assert 0.8 not in masses and 1.15 not in masses          # no search past a loss
    assert r.covers(0.05) and not r.covers(0.1)


def test_poles_are_named_by_their_kinetic_energy(vehicle):
    """The open-loop beam plant's 1 Hz pair is the car body's bounce or pitch, its
    bogie pairs near 7 Hz the bogies'."""
    import numpy as np

    from railride.control import ControlPlant

    plant = ControlPlant.from_vehicle(vehicle, "active-secondary", carbody="beam")
    label = plant.pole_labeller()
    lam, vec = np.linalg.eig(plant.system.A)
    names = {}
    for j in np.flatnonzero(lam.imag > 0):
        names[round(abs(lam[j]) / (2 * np.pi), 2)] = label(vec[:, j])
    low = [n for f, n in names.items() if f < 1.5]
    assert sorted(low) == ["car-body bounce", "car-body pitch"]
    assert all(n.startswith("bogie") for f, n in names.items() if 6.5 < f < 7.5)


@pytest.mark.slow
def test_fe_design_at_the_seeds_noise_weight_loses_a_lighter_car(vehicle, inputs):
    table2 = _record(vehicle, inputs, "fe", TABLE2_LEVEL, factor=1.0)
    mass = table2.ranges["carbody_mass"]
    assert mass.lower > 0.9 or mass.upper < 1.1, mass
    assert not table2.covers(0.2)
    # ten times the level buys the suspension change and a heavier car, not a lighter one:
    # at 0.95 a 20 Hz mode of the closed loop (3rd vertical bending beside the bogies'
    # longitudinal modes near 18 Hz) goes unstable (measured: stable 1.00-1.30 and
    # 0.70-1.30)
    robust = _record(vehicle, inputs, "fe", 10 * TABLE2_LEVEL, factor=1.0)
    susp, mass10 = robust.ranges["suspension"], robust.ranges["carbody_mass"]
    assert susp.lower <= 0.8 and susp.upper >= 1.2, robust.ranges
    assert mass10.upper >= 1.2 and mass10.lower > 0.9, robust.ranges
    assert table2.ride is not None and robust.ride is not None
    assert table2.ride.change_wk["centre"] < robust.ride.change_wk["centre"] < 0
    assert robust.ride.peak_force_n < table2.ride.peak_force_n


@pytest.mark.slow
@pytest.mark.parametrize("scheme", ["active-secondary", "semi-active-secondary",
                                    "active-primary", "semi-active-primary"])
def test_the_noise_weight_rule_makes_every_design_stand_the_load_range(vehicle, inputs,
                                                                      scheme):
    # measured (60 s, seed 2): at the seed's W_n none of the four stands +-20 %, at the
    # rule's all four do, each cutting the centre by less (active primary -51 % to -5 %)
    seed_wn = _record(vehicle, inputs, "fe", TABLE2_LEVEL, factor=1.0, scheme=scheme)
    rule = _record(vehicle, inputs, "fe", TABLE2_LEVEL, scheme=scheme)
    assert rule.hinf_noise_factor == HINF_NOISE_FACTOR and seed_wn.hinf_noise_factor == 1.0
    assert not seed_wn.covers(0.2), seed_wn.ranges
    assert rule.covers(0.2), rule.ranges
    assert rule.disk_margin.alpha > 0.3
    assert seed_wn.ride.change_wk["centre"] < rule.ride.change_wk["centre"] < 0


def _lqg(vehicle, inputs, scheme, noise, parameters=()):
    passive = passive_ride(vehicle, "fe", inputs, FS, LEAD_IN)
    return load_robustness(vehicle, scheme, "lqg", TABLE2_LEVEL, "fe", inputs, FS, LEAD_IN,
                           passive, parameters=parameters, lqg_measurement_noise=noise)


def test_lqg_at_the_rules_noise_stands_a_load_change(vehicle, inputs):
    ranges = ("carbody_mass", "suspension")
    robust = _lqg(vehicle, inputs, "active-secondary", None, ranges)
    assert robust.lqg_measurement_noise == lqg_rule_noise(vehicle, "fe")[0]
    assert robust.covers(0.2), robust.ranges
    seed_wn = _lqg(vehicle, inputs, "active-secondary", 1e-8, ranges)
    assert seed_wn.lqg_measurement_noise == 1e-8
    for r in seed_wn.ranges.values():
        assert r.lower > 0.95 and r.upper < 1.05, r
    # the robustness costs ride: the seed's level cuts the centre more, on the nominal car
    assert robust.ride.change_wk["centre"] < -0.3
    assert seed_wn.ride.change_wk["centre"] < robust.ride.change_wk["centre"]


def _cli(out, *options: str) -> list[str]:
    """``railride study load-robustness`` on the beam model, active secondary, 12 s."""
    return ["study", "load-robustness", "--carbody", "beam", "--schemes", "active-secondary",
            *options, "--duration-s", "12", "--json", str(out)]


def test_cli_writes_resumes_extends_and_refuses_another_setup(tmp_path, capsys):
    out = tmp_path / "lr.json"
    args = _cli(out, "--controllers", "hinf", "--levels", "table2")
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "1 of 1 H-infinity designs stable" in text and "1 designs computed" in text
    rec = json.loads(out.read_text())
    assert rec["config"]["carbody"] == "beam" and len(rec["records"]) == 1
    assert "numpy" in rec["versions"]
    assert main(args) == 0                                   # resumed: nothing to do
    assert "0 designs computed" in capsys.readouterr().out
    assert main([("force" if a == "table2" else a) for a in args]) == 0    # one more level
    assert "1 designs computed" in capsys.readouterr().out
    levels = [r["level_per_n"] for r in json.loads(out.read_text())["records"]]
    assert sorted(levels) == sorted([TABLE2_LEVEL, FORCE_LEVEL])
    assert main([("13" if a == "12" else a) for a in args]) == 2           # another record
    err = capsys.readouterr().err.strip()
    assert "lr.json" in err and "duration_s" in err and "\n" not in err
    stored = json.loads(out.read_text())
    stored["records"][0].pop("ranges")
    out.write_text(json.dumps(stored))
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert "lr.json" in err and "records" in err and "\n" not in err


def test_cli_sweeps_lqg_noise_levels(tmp_path, capsys):
    out = tmp_path / "lqg.json"
    args = _cli(out, "--controllers", "lqg", "--lqg-noise", "rule,1e-4")
    assert main(args) == 0
    text = capsys.readouterr().out
    rule = lqg_rule_noise(load_vehicle(), "beam")[0]        # 1e-8 (tests/validation/test_lqg_noise.py)
    assert f"LQG noise {rule:.2g} (m/s^2)^2/Hz: 1 of 1" in text
    assert "LQG noise 0.0001 (m/s^2)^2/Hz: 1 of 1" in text
    assert f"LQG noise rule on the beam design model: {rule:.2g}" in text
    records = json.loads(out.read_text())["records"]
    assert sorted(r["lqg_measurement_noise"] for r in records) == sorted([1e-4, rule])
    assert all(r["level_per_n"] is None for r in records)
    assert main(args) == 0
    assert "0 designs computed" in capsys.readouterr().out


@pytest.mark.parametrize("extra,fragment", [
    (["--levels", "strong"], "--levels"),
    (["--lqg-noise", "0"], "--lqg-noise"),
    (["--lqg-noise", "quiet"], "--lqg-noise"),
    (["--hinf-noise", "0"], "--hinf-noise"),
    (["--hinf-noise", "loud"], "--hinf-noise"),
    (["--schemes", "active-tertiary"], "--schemes"),
    (["--controllers", "pid"], "--controllers"),
    (["--sf", "-1"], "--sf"),
    (["--json", "/nonexistent/dir/x.json"], "folder"),
])
def test_bad_options_are_one_line_exit_2(capsys, extra, fragment):
    assert main(["study", "load-robustness"] + extra) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("railride: error:") and fragment in err and "\n" not in err

