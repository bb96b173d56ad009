"""tools/compare_results.py: numbers beyond rtol, keys and leaves that differ, ignored keys."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pytest

_PATH = Path(__file__).resolve().parents[2] / "tools" / "compare_results.py"
_spec = importlib.util.spec_from_file_location("compare_results", _PATH)
compare = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compare)

BASE = {"passive": {"rms_wk": {"front": 0.37, "centre": 0.34}},
        "cases": [{"scheme": "active-secondary", "sf": 1.0, "peak_force_n": 5000.0,
                   "stable": True}],
        "nan": math.nan, "zero": 0.0,
        "metadata": {"wall_time_s": 102.2, "versions": {"numpy": "2.4"},
                     "solver": {"steps_per_s": 650.0, "steps": 3000}}}


def _write(tmp_path: Path, name: str, data) -> str:
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return str(path)


def _changed(**edits):
    data = json.loads(json.dumps(BASE))
    for path, value in edits.items():
        node = data
        *head, last = path.split("__")
        for k in head:
            node = node[int(k)] if isinstance(node, list) else node[k]
        if value is KeyError:
            del node[last]
        else:
            node[last] = value
    return data


def test_equal_files_and_run_dependent_keys(tmp_path, capsys):
    a = _write(tmp_path, "a.json", BASE)
    # timings and versions differ between runs of the same configuration: ignored
    b = _write(tmp_path, "b.json", _changed(metadata__wall_time_s=50.0,
                                            metadata__versions={"numpy": "3.0"},
                                            metadata__solver__steps_per_s=1200.0))
    assert compare.main([a, b]) == 0
    assert capsys.readouterr().out.startswith("equal")


def test_relative_tolerance_is_the_bound(tmp_path, capsys):
    a = _write(tmp_path, "a.json", BASE)
    # 0.37 -> 0.37 (1 + 2e-9): inside rtol 1e-8, outside the default 1e-9
    b = _write(tmp_path, "b.json", _changed(passive__rms_wk__front=0.37 * (1 + 2e-9)))
    assert compare.main([a, b, "--rtol", "1e-8"]) == 0
    capsys.readouterr()
    assert compare.main([a, b]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("passive.rms_wk.front: A 0.37")
    assert out[-1].startswith("1 difference(s)")


def test_every_kind_of_difference_is_reported(tmp_path, capsys):
    a = _write(tmp_path, "a.json", BASE)
    b = _write(tmp_path, "b.json", _changed(
        cases__0__scheme="semi-active-secondary", cases__0__stable=False,
        cases__0__peak_force_n="5000", passive__rms_wk__centre=KeyError,
        passive__rms_wk__rear=0.1, metadata__solver__steps=3001, zero=1e-300))
    assert compare.main([a, b]) == 1
    lines = capsys.readouterr().out.splitlines()
    report = "\n".join(lines)
    for expected in ("passive.rms_wk.centre: only in A", "passive.rms_wk.rear: only in B",
                     "cases[0].scheme:", "cases[0].stable:",
                     "cases[0].peak_force_n: number in A", "metadata.solver.steps: A 3000",
                     "zero: A 0.0"):
        assert expected in report, expected
    assert lines[-1].startswith("7 difference(s)")
    # NaN agrees with NaN; a list of another length is reported
    c = _write(tmp_path, "c.json", _changed(cases=[]))
    assert compare.main([a, c]) == 1
    assert "cases: list length 1 in A, 0 in B" in capsys.readouterr().out


def test_extra_ignored_key_and_unreadable_files(tmp_path, capsys):
    a = _write(tmp_path, "a.json", BASE)
    b = _write(tmp_path, "b.json", _changed(cases__0__sf=2.0))
    assert compare.main([a, b, "--ignore", "sf"]) == 0
    capsys.readouterr()
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert compare.main([a, str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not JSON" in err[0]
    assert compare.main([a, str(tmp_path / "missing.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot read" in err[0]


@pytest.mark.parametrize("a, b, equal", [(1, 1.0, True), (math.inf, math.inf, True),
                                         (math.inf, 1e308, False), (True, 1, False)])
def test_leaf_rules(a, b, equal):
    assert (not list(compare.differences({"x": a}, {"x": b}))) is equal
