"""The process's cache of linearisations (railride.fmbs.linear_cache): a hit on the same
vehicle and static state, a miss on any input that changes the system, and a cached result
that equals a fresh one exactly."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railride.fmbs import FmbsVehicle, SolverSettings, simulate_track
from railride.fmbs.linear_cache import LINEARISED, ResultCache, build_key, system_key
from railride.fmbs.linear_system import linearised_vehicle
from railride.validation import vehicle_variant

SETTINGS = SolverSettings(step_s=1e-3, vehicle_formulation="linearised")


def test_result_cache_computes_each_key_once_and_drops_the_oldest():
    cache = ResultCache(maxsize=2)
    calls = []

    def compute(v):
        calls.append(v)
        return [v]

    a = cache.get("a", lambda: compute(1))
    assert cache.get("a", lambda: compute(2)) is a and calls == [1]
    assert (cache.hits, cache.misses) == (1, 1)
    cache.get("b", lambda: compute(3))
    cache.get("c", lambda: compute(4))           # "a" is the oldest: dropped
    assert "a" not in cache and len(cache) == 2
    assert cache.get(None, lambda: compute(5)) == [5] and len(cache) == 2   # not kept


def test_build_key_changes_with_every_input(vehicle, speed, basis):
    damping = vehicle.vertical_damping("passive")
    key = build_key(vehicle, speed, False, SETTINGS, damping)
    assert key == build_key(dataclasses.replace(vehicle), speed, False, SETTINGS,
                            vehicle.vertical_damping("passive"))
    others = [
        build_key(vehicle_variant(vehicle, 1.2, 1.0), speed, False, SETTINGS, damping),
        build_key(vehicle_variant(vehicle, 1.0, 0.8), speed, False, SETTINGS, damping),
        build_key(vehicle, speed * 1.1, False, SETTINGS, damping),
        build_key(vehicle, speed, basis, SETTINGS, damping),
        build_key(vehicle, speed, basis, dataclasses.replace(
            SETTINGS, carbody_formulation="ffrf"), damping),
        build_key(vehicle, speed, False, SETTINGS, vehicle.vertical_damping("primary")),
        build_key(vehicle, speed, False, SETTINGS, damping, (("p1", (1.0, 0.0, 1.2)),)),
    ]
    assert len({key, *others}) == len(others) + 1


def _run(vehicle, track, speed):
    return simulate_track(vehicle, track, speed, duration_s=0.5, lead_in_s=0.5,
                          settings=SETTINGS)


def test_linearised_run_reuses_the_linearisation_and_gives_the_same_run(vehicle, track,
                                                                         speed):
    LINEARISED.clear()
    first = _run(vehicle, track, speed)
    assert (LINEARISED.hits, LINEARISED.misses) == (0, 1)
    second = _run(vehicle, track, speed)
    assert (LINEARISED.hits, LINEARISED.misses) == (1, 1)
    for name in first.signals:
        np.testing.assert_array_equal(second[name], first[name])
    # another vehicle (suspension -20 %) and another speed: linearised afresh
    _run(vehicle_variant(vehicle, 1.0, 0.8), track, speed)
    _run(vehicle, track, speed * 0.9)
    assert (LINEARISED.hits, LINEARISED.misses) == (1, 3)


def test_cached_linearisation_equals_a_fresh_one(vehicle, track, speed):
    LINEARISED.clear()
    _run(vehicle, track, speed)
    fm = FmbsVehicle(vehicle, speed, settings=SETTINGS)
    fm.static_equilibrium()
    key = system_key(fm)
    assert key is not None and key in LINEARISED     # the run settles on zero offsets too
    cached = LINEARISED.get(key, lambda: pytest.fail("expected a hit"))
    fresh = linearised_vehicle(fm)
    for f in ("M", "K", "D", "basis", "q_static", "b_offset"):
        np.testing.assert_array_equal(getattr(cached, f), getattr(fresh, f))
        assert not getattr(cached, f).flags.writeable        # shared: read-only
    for f in ("y0", "jq", "jv", "ja", "jo"):
        np.testing.assert_array_equal(getattr(cached.sensors, f), getattr(fresh.sensors, f))
    assert cached.ext.keys() == fresh.ext.keys()
    assert all(np.array_equal(cached.ext[k], fresh.ext[k]) for k in fresh.ext)
    assert cached.static_loads == fresh.static_loads


def test_other_rail_offsets_at_the_start_are_another_key(vehicle, speed):
    fm = FmbsVehicle(vehicle, speed, settings=SETTINGS)
    key0 = system_key(fm)
    tag = fm.model.wheel_names[0]
    obj = fm.model.contact[tag][0]
    off = np.asarray(fm.mbs.GetObjectParameter(obj, "offset"), dtype=float)
    off[1] += 1e-4
    fm.mbs.SetObjectParameter(obj, "offset", off.tolist())
    assert system_key(fm) != key0
