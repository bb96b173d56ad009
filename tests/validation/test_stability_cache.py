"""The stability evidence's caches (railride.validation.stability_evidence): the linearised
3-D vehicle of a stage is made once per process and shared by the stage's schemes and
controllers; poles and margins are kept by plant and controller content; a cached record
equals a fresh one exactly, and a changed vehicle or speed is computed afresh."""

from __future__ import annotations

import importlib

import pytest

from railride.control import ControlPlant, design_lqg
from railride.fmbs import SolverSettings
from railride.validation import stability_evidence, vehicle_variant
from railride.vehicle import load_vehicle

se = importlib.import_module("railride.validation.stability_evidence")   # the module
SETTINGS = SolverSettings(step_s=1e-3, vehicle_formulation="linearised")
SPEED = 120 / 3.6


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


@pytest.fixture(scope="module")
def controllers(vehicle):
    """An LQG design of the primary stage on the rigid 9-DOF model, as the active scheme
    and with the semi-active scheme's clipping law."""
    ctrl = design_lqg(ControlPlant.from_vehicle(vehicle, "active-primary", carbody="rigid"),
                      1.0, 1000.0)
    law = ControlPlant.from_vehicle(vehicle, "semi-active-primary").semi_active
    return ctrl, ctrl.with_semi_active(law)


def _evidence(vehicle, ctrl, scheme, speed=SPEED):
    return stability_evidence(vehicle, False, ctrl, scheme, speed, "rigid", SETTINGS)


def _clear():
    se.VEHICLES.clear()
    se.LOOPS.clear()


def test_cached_evidence_equals_a_fresh_one(vehicle, controllers):
    active, semi = controllers
    _clear()
    fresh = _evidence(vehicle, semi, "semi-active-primary").to_dict()
    assert (se.VEHICLES.hits, se.VEHICLES.misses) == (0, 1)
    again = _evidence(vehicle, semi, "semi-active-primary").to_dict()
    assert se.VEHICLES.hits == 1 and se.LOOPS.misses == 8      # 3-D, design, margin, 5 dampers
    assert again == fresh and len(fresh["device_bounds"]) == se.N_BOUNDS
    # the active scheme of the stage: the same vehicle and linear loop, no damper rows
    act = _evidence(vehicle, active, "active-primary").to_dict()
    assert se.VEHICLES.hits == 2 and se.LOOPS.misses == 8
    assert act["three_d"] == fresh["three_d"] and act["disk_margin"] == fresh["disk_margin"]
    assert act["device_bounds"] == {}
    _clear()        # computed afresh, with nothing kept: the same record
    assert _evidence(vehicle, semi, "semi-active-primary").to_dict() == fresh


def test_another_vehicle_or_speed_is_computed_afresh(vehicle, controllers):
    _, semi = controllers
    _clear()
    nominal = _evidence(vehicle, semi, "semi-active-primary").to_dict()
    heavier = _evidence(vehicle_variant(vehicle, 1.2, 1.0), semi,
                        "semi-active-primary").to_dict()
    faster = _evidence(vehicle, semi, "semi-active-primary", SPEED * 1.15).to_dict()
    assert (se.VEHICLES.hits, se.VEHICLES.misses) == (0, 3)
    assert heavier["three_d_open"] != nominal["three_d_open"]
    assert faster["three_d_open"] != nominal["three_d_open"]


def test_controlled_cases_of_one_vehicle_speed_and_stage_run_in_one_task(vehicle):
    """The validation's batches: the cases that share a linearised vehicle go to one worker
    (so its cache serves them all); 9-DOF runs, passive and controller-off runs alone."""
    from collections import defaultdict

    from railride.validation import ValidationConfig, ValidationRunner, ValidationSetup
    from railride.validation._fmbs_setup import TrackSpec
    from railride.validation.fmbs_validation import _cases

    cfg = ValidationConfig(vehicle_formulation="linearised")
    cases = _cases(cfg, vehicle, ValidationSetup(TrackSpec("fra5", 1, (1.0, 150.0))))
    runner = ValidationRunner()
    groups = defaultdict(list)
    for c in cases:
        groups[runner.batch(c)].append(c)
    alone = groups.pop(None)
    assert {c.kind for c in alone} >= {"ninedof", "baseline", "formulation"}
    # the formulation check's runs stand alone: no stability evidence, another formulation
    assert all(not c.scheme.mechatronic or c.kind in ("ninedof", "baseline", "formulation")
               for c in alone)
    for members in groups.values():
        assert len({(c.variant, c.speed_kmh, c.scheme.stage) for c in members}) == 1
        assert {c.scheme.name.startswith("semi-active") for c in members} == {True, False}
    # the robustness vehicles: H-infinity and LQG, active and semi-active of a stage
    assert max(len(m) for m in groups.values()) == 4
    assert sum(len(m) for m in groups.values()) == sum(
        c.scheme.mechatronic and c.kind in ("speed", "robustness") for c in cases)


def test_evidence_counts_the_controllers_own_unstable_poles(vehicle, controllers,
                                                          with_unstable_state):
    """The record says whether the controller is stable with the loop open, and the
    robustness table's margin cell says so when it is not."""
    from railride.validation._fmbs_report import _stability_cells

    active, _ = controllers
    rec = _evidence(vehicle, active, "active-primary").to_dict()
    assert rec["controller_unstable_poles"] == 0
    assert "unstable on its own" not in _stability_cells(rec)[1]
    # one more controller state, decoupled, just outside the unit circle
    bad = with_unstable_state(active)
    rec = _evidence(vehicle, bad, "active-primary").to_dict()
    assert rec["controller_unstable_poles"] == 1
    assert "controller unstable on its own (1 pole)" in _stability_cells(rec)[1]

