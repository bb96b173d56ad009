"""What the semi-active device costs a design on its design model.

Module under test: railride.validation.semi_active_limits.

The finding it asserts: a semi-active primary design's own linear loop promises far more
than the valve gives, because a large share of the force it asks for would have to push;
neither of the valve's limits is what costs it. Evaluated on another track realisation
than the design record (FRA 5 seed 1), 120 km/h, H-infinity SF 1, FE-matched model.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from railride.track import Irregularity, wheel_inputs
from railride.validation.semi_active_limits import RUNS, device_cost
from railride.vehicle import load_vehicle

FS, LEAD_IN, DURATION, SPEED = 1000.0, 3.0, 20.0, 120 / 3.6


@pytest.fixture(scope="module")
def primary():
    vehicle = load_vehicle()
    t = np.arange(int((LEAD_IN + DURATION) * FS) + 1) / FS
    irr = Irregularity.from_spectrum("fra5", length_m=SPEED * t[-1] + 40.0, seed_or_rng=2)
    wi = wheel_inputs(irr, SPEED, t, vehicle.axle_x)
    # at the seed's H-infinity noise weight (the finding below is that design's)
    return device_cost(vehicle, "semi-active-primary", "hinf", 1.0, "about-passive", "fe",
                       wi, FS, LEAD_IN, hinf_noise_factor=1.0)


def test_the_design_promises_more_than_the_valve_gives(primary):
    runs = primary.runs
    assert tuple(runs) == RUNS
    lin, valve = runs["linear"].change_wk, runs["valve"].change_wk
    print({k: (v.change_wk, v.change_band["centre"]) for k, v in runs.items()})  # -rP
    # measured (20 s, seed 2): linear -40 / -51 %, valve -9 / -16 % (front / centre)
    assert lin["centre"] < -0.40
    assert valve["centre"] < -0.05                   # the valve still helps ...
    assert valve["centre"] - lin["centre"] > 0.25    # ... but gives less than half of it


def test_relaxing_the_limits_recovers_little_and_the_design_pushes(primary):
    runs = primary.runs
    # measured: 30 % of the linear loop's device power would push
    assert 0.2 < primary.pushing_power_share < 0.45
    assert 0.05 < primary.pushing_sample_share < 0.6
    assert 0.0 <= primary.over_d_max_power_share < primary.pushing_power_share
    valve = runs["valve"].change_wk["centre"]
    lost = valve - runs["linear"].change_wk["centre"]
    # relaxing the limits, alone or together, recovers a small part of what is lost
    for name in ("valve, no d_min", "valve, 3 d_max", "valve, both"):
        assert valve - runs[name].change_wk["centre"] < 0.25 * lost, name


def test_bending_band_is_a_quarter_of_the_centre(primary):
    """The FE-matched car body (the 3-D one) has a quarter of the centre's weighted
    variance in 8.5-9.5 Hz; the seed's beam car body has about half (measured 0.55)."""
    assert 0.18 < primary.band_share_centre < 0.32


def test_record_is_json_ready(primary):
    import json

    data = json.loads(json.dumps(primary.to_dict(), allow_nan=False))
    assert data["scheme"] == "semi-active-primary" and set(data["runs"]) == set(RUNS)
    assert data["design"]["nominal_damping_ns_per_m"] == pytest.approx(29e3)
    assert data["design"]["actuator_level_per_n"] == pytest.approx(1.6e-5)
    assert data["design"]["hinf_noise_factor"] == 1.0
    # the linear run's force includes the nominal damper's: larger than the correction's
    assert data["runs"]["linear"]["peak_force_n"] > 0
    # the design's controller is stable on its own (its valve loop cannot run away when the
    # valve cuts the loop through the car)
    assert data["design"]["controller_unstable_poles"] == 0
    assert data["design"]["controller_growth_per_s"] < 0


def test_tool_refuses_bad_input_in_one_line(capsys):
    path = Path(__file__).resolve().parents[2] / "tools" / "semi_active_limits.py"
    spec = importlib.util.spec_from_file_location("semi_active_limits_tool", path)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    assert tool.main(["--sf", "-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--sf" in err[0]
    assert tool.main(["--controllers", "pid"]) == 2
    assert "hinf, lqg" in capsys.readouterr().err
    for bad, word in ((["--sf", "1,x"], "--sf"), (["--seed", "-1"], "--seed"),
                      (["--duration-s", "0.001"], "--duration-s"),
                      (["--json", "/nonexistent-folder/x.json"], "--json"),
                      (["--actuator-weight", "strong"], "--actuator-weight")):
        assert tool.main(bad) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and word in err[0], bad
    with pytest.raises(SystemExit) as exit_:
        tool.main(["--carbody", "rigid"])
    assert exit_.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
