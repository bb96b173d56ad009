"""The LQG noise rule: the accelerometer noise the Kalman filter is designed for.

Module under test: railride.validation.lqg_noise (and its use by the validation's designs).

The findings it asserts, on the built-in car at SF 1, 1 kHz, the validation's design record:

* on the FE-matched 9-DOF model (the 3-D validation's design model) the rule chooses
  1 (m/s^2)^2/Hz: there both secondary designs and the semi-active primary one keep a disk
  margin of at least 0.5, one decade lower (1e-2) only the two secondary ones, below that
  none; the active-primary design reaches it at no decade; at the seed's W_n level (1e-8)
  the secondary designs' margins are below 0.01;
* on the seed's beam model it keeps the seed's W_n level, 1e-8, where every margin is
  above 0.9;
* the rule takes the lowest decade at which the most schemes meet the target, and stops
  once all do.
"""

from __future__ import annotations

import pytest

from railride.control import LqgSettings
from railride.errors import InputError
from railride.schemes import MECHATRONIC
from railride.validation import lqg_noise
from railride.validation.lqg_noise import LQG_MARGIN_TARGET, lqg_noise_by_rule
from railride.validation.scheme_controller import design_scheme_controller, lqg_rule_noise
from railride.vehicle import load_vehicle


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def test_rule_on_the_fe_matched_model_chooses_1(vehicle):
    noise, rule = lqg_rule_noise(vehicle, "fe")
    assert noise == pytest.approx(1.0)
    margins = rule["margins"]
    assert list(margins) == ["1e-08", "1e-06", "0.0001", "0.01", "1"]
    assert set(margins["1"]) == set(MECHATRONIC)
    secondary = ("active-secondary", "semi-active-secondary")

    def meeting(decade):
        return sorted(s for s, a in margins[decade].items() if a >= LQG_MARGIN_TARGET)
    assert meeting("1") == sorted(secondary + ("semi-active-primary",))
    assert meeting("0.01") == sorted(secondary)
    assert all(not meeting(d) for d in ("1e-08", "1e-06", "0.0001"))
    assert all(margins[d]["active-primary"] < LQG_MARGIN_TARGET for d in margins)
    assert rule["short_of_target"] == ["active-primary"]
    assert all(margins["1e-08"][s] < 0.01 for s in secondary)


def test_rule_on_the_beam_model_keeps_the_seeds_level(vehicle):
    noise, rule = lqg_rule_noise(vehicle, "beam")
    assert noise == pytest.approx(1e-8)
    assert min(rule["margins"]["1e-08"].values()) > 0.9


def test_a_design_records_the_rules_noise(vehicle):
    sc = design_scheme_controller(vehicle, "active-primary", "lqg", design_model="fe")
    assert sc.record["lqg_measurement_noise"] == pytest.approx(1.0)      # not the default
    assert sc.matrices.info["settings"]["measurement_noise"] == sc.record["lqg_measurement_noise"]
    given = design_scheme_controller(vehicle, "active-primary", "lqg", design_model="beam",
                                     lqg_measurement_noise=1e-3)
    assert given.matrices.info["settings"]["measurement_noise"] == 1e-3
    for bad in (-1.0, float("nan"), "loud"):
        with pytest.raises(InputError, match="LQG noise"):
            design_scheme_controller(vehicle, "active-primary", "hinf", design_model="beam",
                                     lqg_measurement_noise=bad)


def test_resolved_margin_finds_the_dip_the_grid_misses(vehicle):
    """The semi-active-primary LQG design at the seed's level on the FE-matched model: its
    margin, 0.03 on 20 000 points (benchmarks/disk_margin_resolution.py), is read well over
    twice as large on the 200-point grid."""
    import math

    import control as ct
    import numpy as np

    from railride.control.semi_active_design import designed_loop
    from railride.control.stability import design_disk_margin

    ctrl = design_scheme_controller(vehicle, "semi-active-primary", "lqg", design_model="fe",
                                    lqg_measurement_noise=1e-8).matrices
    plant, loop = designed_loop(vehicle, "primary", ctrl, "fe")
    sampled = plant.discretise(loop.dt_s)
    resolved = design_disk_margin(sampled, loop).alpha
    ca, _ = sampled.rows(loop.sensor_names)
    ak, bk, ck, dk = loop.linear_loop()
    L = -ct.ss(ak, bk, ck, dk, loop.dt_s) * ct.ss(sampled.Ad, sampled.Bu, ca,
                                                  np.zeros((ca.shape[0], 4)), loop.dt_s)
    grid = np.logspace(math.log10(0.05), math.log10(450.0), 200)
    assert resolved < 0.035
    assert ct.disk_margins(L, 2 * math.pi * grid)[0] > 2 * resolved


def _patched(monkeypatch, table):
    calls = []

    def margin(vehicle, scheme, carbody, fs_hz, settings, semi_active_design, sf=1.0):
        calls.append(settings.measurement_noise)
        return table[settings.measurement_noise][scheme]
    monkeypatch.setattr(lqg_noise, "lqg_margin", margin)
    monkeypatch.setattr(lqg_noise, "_CHOICES", {})
    return calls


TWO = ("active-secondary", "active-primary")


def test_rule_stops_at_the_lowest_decade_all_schemes_meet(monkeypatch, vehicle):
    table = {1e-4: {"active-secondary": 0.7, "active-primary": 0.3},
             1e-2: {"active-secondary": 0.6, "active-primary": 0.55},
             1.0: {"active-secondary": 0.9, "active-primary": 0.9}}
    calls = _patched(monkeypatch, table)
    choice = lqg_noise_by_rule(vehicle, "beam", 1000.0, LqgSettings(), "about-passive",
                               TWO, (1e-4, 1e-2, 1.0))
    assert choice.noise == 1e-2 and choice.short_of_target == []
    assert 1.0 not in calls                              # nothing past it is evaluated


def test_rule_takes_the_lowest_decade_the_most_schemes_meet(monkeypatch, vehicle):
    table = {1e-4: {"active-secondary": 0.2, "active-primary": 0.1},
             1e-2: {"active-secondary": 0.6, "active-primary": 0.3},
             1.0: {"active-secondary": 0.9, "active-primary": 0.45}}
    _patched(monkeypatch, table)
    choice = lqg_noise_by_rule(vehicle, "beam", 1000.0, LqgSettings(), "about-passive",
                               TWO, (1e-4, 1e-2, 1.0))
    assert choice.noise == 1e-2                          # 1 of 2 there and at 1.0
    assert choice.short_of_target == ["active-primary"]
    record = choice.to_dict()
    assert record["margins"]["1"]["active-primary"] == 0.45 and record["noise"] == 1e-2
    monkeypatch.setattr(lqg_noise, "_CHOICES", {})
    none = {x: {s: 0.1 for s in TWO} for x in (1e-4, 1e-2)}
    _patched(monkeypatch, none)
    assert lqg_noise_by_rule(vehicle, "beam", 1000.0, LqgSettings(), "about-passive",
                             TWO, (1e-4, 1e-2)).noise == 1e-4   # none meets: the lowest
