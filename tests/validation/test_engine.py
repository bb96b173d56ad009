"""The studies engine: case keys, the case store (resume), the design cache, the runner, and
that the 9-DOF study and the 3-D validation both go through it."""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import pytest

from railride.errors import InputError
from railride.schemes import PASSIVE, scheme
from railride.validation import (Case, CaseStore, DesignCache, DesignKey, Runner, TrackSpec,
                                 ValidationSetup, Variant, make_options, run_cases)
from railride.vehicle import load_vehicle


@dataclasses.dataclass(frozen=True)
class Toy:
    """Settings of the toy study (marks: folder where every evaluation leaves a file)."""

    marks: str
    offset: float = 0.0

    def to_dict(self) -> dict:
        return {"marks": self.marks, "offset": self.offset}


def _mark(folder: str, what: str) -> None:
    Path(folder, f"{what}-{os.getpid()}-{os.urandom(4).hex()}").touch()


def _count(folder: Path, prefix: str) -> int:
    return sum(p.name.startswith(prefix) for p in folder.iterdir())


class ToyRunner(Runner):
    """Design: the gain ``sf * 10`` (chained per stage: each design knows the one before);
    simulation: ``x = sf * gain + offset`` (passive: ``offset``)."""

    def chain(self, key):
        return key.stage

    def chain_order(self, key):
        return key.sf

    def design(self, keys):
        out, prev = [], None
        for k in keys:
            _mark(k.setup.marks, f"design_{k.stage}_{k.sf:g}")
            out.append({"gain": 10 * k.sf, "previous": prev})
            prev = k.sf
        return out

    def batch(self, case):
        return case.scheme.stage if case.scheme.semi_active else None

    def simulate(self, cases, designs):
        recs = []
        for c, d in zip(cases, designs):
            _mark(c.setup.marks, f"case_{c.key()}")
            x = c.setup.offset + (c.sf * d["gain"] if d else 0.0)
            recs.append({"x": x, "batch": len(cases), "previous": d and d["previous"]})
        return recs


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def _cases(vehicle, marks: Path, offset: float = 0.0) -> list[Case]:
    setup = Toy(str(marks), offset)
    out = [Case("toy-v1", "passive", vehicle, PASSIVE, setup)]
    for name in ("active-secondary", "semi-active-secondary", "active-primary",
                 "semi-active-primary"):
        s = scheme(name)
        for sf in (1.0, 2.0, 3.0):
            key = DesignKey(vehicle, s.stage, "hinf", sf, 0.01, 1000.0, setup)
            out.append(Case("toy-v1", "sf", vehicle, s, setup, "hinf", sf, 120.0, design=key,
                            options=make_options(level=int(sf))))
    return out


@pytest.fixture
def marks(tmp_path):
    m = tmp_path / "marks"
    m.mkdir()
    return m


def test_case_key_is_stable_and_distinct(vehicle, marks):
    cases = _cases(vehicle, marks)
    again = _cases(load_vehicle(), marks)         # equal objects built anew
    assert [c.key() for c in cases] == [c.key() for c in again]
    assert len({c.key() for c in cases}) == len(cases)
    c = cases[1]
    variants = [dataclasses.replace(c, study="toy-v2"), dataclasses.replace(c, sf=1.0 + 1e-12),
                dataclasses.replace(c, speed_kmh=121.0), dataclasses.replace(c, tr_s=0.02),
                dataclasses.replace(c, variant=Variant("heavy", 1.2)),
                dataclasses.replace(c, options=make_options(level=2)),
                dataclasses.replace(c, setup=Toy(str(marks), 0.5)),
                dataclasses.replace(c, design=dataclasses.replace(c.design, controller="lqg")),
                dataclasses.replace(c, vehicle=dataclasses.replace(
                    vehicle, bogie=dataclasses.replace(vehicle.bogie,
                                                       mass=vehicle.bogie.mass + 1)))]
    keys = {v.key() for v in variants}
    assert len(keys) == len(variants) and c.key() not in keys
    # to_json is plain JSON, equal to its own round trip, and the key depends on it only
    j = c.to_json()
    assert json.loads(json.dumps(j)) == j
    assert j["scheme"] == "active-secondary" and j["design"]["stage"] == "secondary"
    assert j["vehicle"] == vehicle.to_dict()


def test_typed_validation_case_keys(vehicle):
    track = TrackSpec.from_dict({"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]})
    assert track.to_dict() == {"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]}
    a = Case("v", "speed", vehicle, PASSIVE, ValidationSetup(track), speed_kmh=120.0)
    b = Case("v", "speed", vehicle, PASSIVE, ValidationSetup(track, flexible=False),
             speed_kmh=120.0)
    assert a.key() != b.key() and a.key() == dataclasses.replace(a).key()
    assert a.to_json()["setup"]["track"] == track.to_dict()


def test_resume_skips_finished_cases(vehicle, marks, tmp_path):
    cases = _cases(vehicle, marks)
    store = CaseStore(tmp_path / "store")
    first = run_cases(cases[:5], ToyRunner(), store, workers=1, progress=False)
    assert _count(marks, "case") == 5
    stats: dict = {}
    results = run_cases(cases, ToyRunner(), store, workers=2, progress=False, stats=stats)
    assert results[:5] == first
    assert stats["cases_computed"] == len(cases) - 5
    assert _count(marks, "case") == len(cases)          # each case evaluated once
    assert results[0]["x"] == 0.0
    assert [r["x"] for r in results[1:4]] == [10.0, 40.0, 90.0]     # sf * 10 sf
    run_cases(cases, ToyRunner(), store, workers=2, progress=False, stats=stats)
    assert stats["cases_computed"] == 0 and _count(marks, "case") == len(cases)


def test_corrupt_or_partial_store_entry_is_recomputed(vehicle, marks, tmp_path):
    cases = _cases(vehicle, marks)[:4]
    store = CaseStore(tmp_path / "store")
    ref = run_cases(cases, ToyRunner(), store, workers=1, progress=False)
    text = store.path(cases[1]).read_text()
    store.path(cases[1]).write_text("{not json")
    store.path(cases[2]).write_text(text[: len(text) // 2])              # a partial write
    other = json.loads(text)
    store.path(cases[3]).write_text(json.dumps({**other, "key": cases[3].key()}))  # wrong case
    again = run_cases(cases, ToyRunner(), store, workers=1, progress=False)
    assert again == ref
    assert _count(marks, "case") == 4 + 3
    assert store.get(cases[1]) == ref[1]                # the entry was rewritten


def test_design_cache_builds_each_design_once(vehicle, marks, tmp_path):
    cases = _cases(vehicle, marks)
    cache = DesignCache()
    stats: dict = {}
    res = run_cases(cases, ToyRunner(), None, workers=2, designs=cache, progress=False,
                    stats=stats)
    # 2 stages x 3 SF: the active and semi-active scheme of a stage share each design
    assert stats["designs_built"] == 6 and len(cache) == 6
    for stage in ("secondary", "primary"):
        for sf in (1, 2, 3):
            assert _count(marks, f"design_{stage}_{sf}-") == 1
    # a chain is made in its order: each design saw the one before it
    assert [r["previous"] for r in res[1:4]] == [None, 1.0, 2.0]
    # the semi-active cases of a stage are simulated as one batch
    assert {r["batch"] for c, r in zip(cases, res) if c.scheme.semi_active} == {3}
    # a second run (nothing stored) with the same cache designs nothing again
    run_cases(cases, ToyRunner(), None, workers=1, designs=cache, progress=False, stats=stats)
    assert stats["designs_built"] == 0 and _count(marks, "design") == 6


def test_study_and_validation_go_through_the_one_runner(vehicle, monkeypatch, tmp_path):
    """Both studies hand their typed cases and their runner to the engine's run_cases."""
    import numpy as np

    from railride.track import Irregularity
    from railride.validation import (StudyConfig, StudyRunner, ValidationConfig,
                                     ValidationRunner, fmbs_validation, ninedof_study, runner)

    class Stop(Exception):
        pass

    seen = []

    def spy(cases, run, store=None, **kw):
        seen.append((cases, run, store))
        raise Stop

    assert ninedof_study.run_cases is runner.run_cases
    assert fmbs_validation.run_cases is runner.run_cases
    monkeypatch.setattr(ninedof_study, "run_cases", spy)
    monkeypatch.setattr(fmbs_validation, "run_cases", spy)
    irr = Irregularity.from_spectrum("fra5", length_m=600.0, seed_or_rng=1)
    with pytest.raises(Stop):
        ninedof_study.run_study(vehicle, irr, StudyConfig(duration_s=10.0, n_levels=2,
                                                          response_times_ms=(10.0,)),
                                tmp_path / "s", progress=False)
    with pytest.raises(Stop):
        fmbs_validation.run_validation(
            vehicle, {"psd": "fra5", "seed": 1, "band_m": [1.0, 150.0]},
            ValidationConfig.quick(flexible=False), tmp_path / "v", progress=False)
    (study_cases, study_runner, s1), (val_cases, val_runner, s2) = seen
    assert isinstance(study_runner, StudyRunner) and isinstance(val_runner, ValidationRunner)
    assert isinstance(s1, CaseStore) and isinstance(s2, CaseStore)
    for cases in (study_cases, val_cases):
        assert all(isinstance(c, Case) and c.vehicle == vehicle for c in cases)
        assert len({c.key() for c in cases}) == len(cases)
    # 1 passive + 4 schemes x 2 controllers x 2 SF + 4 response-time cases
    assert len(study_cases) == 1 + 16 + 4
    assert {c.kind for c in val_cases} == {"speed", "baseline", "robustness", "ninedof",
                                           "formulation"}
    # the formulation check's multibody runs are the longest tasks: they start first
    check = [c for c in val_cases if c.kind == "formulation"]
    slow = [val_runner.cost(c) for c in check if c.option("formulation") == "multibody"]
    assert len(slow) == 5 and min(slow) > max(val_runner.cost(c) for c in val_cases
                                              if c.kind != "formulation")
    # the active and semi-active scheme of a stage share one design key
    keys = {c.design for c in study_cases if c.design is not None}
    assert len(keys) == 2 * 2 * 2 + 2
    assert isinstance(study_runner.w, np.ndarray)
    # the engine owns the package's only process pool
    src = Path(runner.__file__).parent
    pools = [p.name for p in src.glob("*.py") if "ProcessPoolExecutor(" in p.read_text()]
    assert pools == ["runner.py"]


def test_dask_cluster_gives_the_same_results(vehicle, marks):
    distributed = pytest.importorskip("distributed")
    cases = _cases(vehicle, marks)[:5]
    local = run_cases(cases, ToyRunner(), workers=1, progress=False)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        results = run_cases(cases, ToyRunner(), scheduler=cluster.scheduler_address,
                            progress=False)
    assert results == local


def test_unreachable_scheduler_is_a_clear_error(vehicle, marks):
    pytest.importorskip("distributed")
    with pytest.raises(InputError, match="cannot connect"):
        run_cases(_cases(vehicle, marks)[:2], ToyRunner(), scheduler="tcp://127.0.0.1:1",
                  progress=False, connect_timeout_s=2)


def test_a_case_warning_names_the_case_and_is_not_lost_on_failure(vehicle, marks):
    import warnings

    from railride.validation.engine import labelled_warnings

    case = dataclasses.replace(_cases(vehicle, marks)[0], controller="hinf", sf=1.0,
                               speed_kmh=140.0)

    def run(c, value):
        warnings.warn("the linear contact pulls", UserWarning)
        if value is None:
            raise RuntimeError("diverged")
        return value

    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        assert labelled_warnings(case, run, 7) == 7
        with pytest.raises(RuntimeError):
            labelled_warnings(case, run, None)
    texts = [str(w.message) for w in got]
    assert len(texts) == 2 and texts[0] == texts[1]
    assert texts[0] == f"{case.label()}: the linear contact pulls"
    assert "hinf SF 1 at 140 km/h" in texts[0] and case.scheme.name in texts[0]


def test_the_scheduler_starts_the_costliest_ready_task_first():
    from railride.validation.runner import _schedule

    started: list = []

    class Fut:
        def __init__(self, item):
            self.item = item

        def result(self):
            return [None] * len(self.item)

    def submit(kind, *args):
        started.append(args[0] if kind == "design" else tuple(c for c in args[0]))
        return Fut(args[0])

    batches = [[0], [1, 2], [3], [4]]
    cost = {0: 1.0, 1: 1.0, 2: 1.0, 3: 5.0, 4: 0.5}
    _schedule(submit, lambda fs: fs[:1], 1, [("design-a",)], batches, lambda k, m: None,
              lambda idx: True, lambda idx: (idx, [None] * len(idx)), lambda idx, r: None,
              cost=lambda idx: sum(cost[i] for i in idx))
    assert started == [("design-a",), (3,), (1, 2), (0,), (4,)]
