#!/usr/bin/env python
"""Compare two result JSON files leaf by leaf; exit 0 if they agree, 1 if not.

Usage::

    python tools/compare_results.py A.json B.json [--rtol 1e-9] [--atol 0] [--ignore KEY ...]

Meant for the summaries ``railride study ninedof --json``, ``railride validate --json`` and
``railride simulate --json`` write: two runs of the same configuration, e.g. before and
after a change that must not move any number.

Both files are walked together. Every difference is reported on one line with its path
(``cases[3].rms_wk.front``):

* a number (int or float, not bool) that differs by more than
  ``atol + rtol * max(|a|, |b|)`` (two NaNs agree; infinities agree only with themselves);
* any other leaf (string, bool, null) that is not equal;
* a key present in one file only, a list of different length, a type that differs
  (a number in one file and a string in the other, say).

Keys in :data:`RUN_DEPENDENT_KEYS` (matched by name at any depth, the whole subtree under
them skipped) are ignored: they change from one run of the same configuration to the next
(timings, package versions, dates, host names). ``--ignore KEY`` adds names.

Exit status: 0 equal, 1 different, 2 a file that cannot be read or is not JSON (one line
on stderr).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any, Iterator

RUN_DEPENDENT_KEYS = frozenset({
    # wall-clock and CPU timings of runs, designs and solvers [s] and what derives from them
    "wall_time_s", "cpu_time_s", "callback_time_s", "callback_share", "timers_s",
    "realtime_factor", "realtime_factor_cpu", "realtime_factor_all", "timer_realtime_factor",
    "steps_per_s", "design_time_s", "synthesis_time_s", "solve_time_s",
    "design_s", "simulation_s", "compute_s",
    # the software and machine a run happened on
    "versions", "date", "created", "timestamp", "hostname", "host",
})
"""Key names whose values (whole subtrees) are run-dependent and never compared."""


def differences(a: Any, b: Any, rtol: float = 1e-9, atol: float = 0.0,
                ignore: frozenset[str] = RUN_DEPENDENT_KEYS, path: str = "") -> Iterator[str]:
    """One line per difference between the JSON values ``a`` and ``b`` (module docstring)."""
    where = path or "<root>"
    if isinstance(a, dict) and isinstance(b, dict):
        for k in a:
            if k in ignore:
                continue
            p = f"{path}.{k}" if path else str(k)
            if k not in b:
                yield f"{p}: only in A"
            else:
                yield from differences(a[k], b[k], rtol, atol, ignore, p)
        for k in b:
            if k not in a and k not in ignore:
                yield f"{path}.{k}: only in B" if path else f"{k}: only in B"
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            yield f"{where}: list length {len(a)} in A, {len(b)} in B"
        for i, (x, y) in enumerate(zip(a, b)):
            yield from differences(x, y, rtol, atol, ignore, f"{path}[{i}]")
    elif _is_number(a) and _is_number(b):
        if not _close(float(a), float(b), rtol, atol):
            yield f"{where}: A {a!r}, B {b!r} (relative difference {_relative(a, b):.3g})"
    elif type(a) is not type(b):
        yield f"{where}: {_kind(a)} in A ({_short(a)}), {_kind(b)} in B ({_short(b)})"
    elif a != b:
        yield f"{where}: A {_short(a)}, B {_short(b)}"


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _close(a: float, b: float, rtol: float, atol: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= atol + rtol * max(abs(a), abs(b))


def _relative(a: float, b: float) -> float:
    scale = max(abs(a), abs(b))
    try:
        return abs(a - b) / scale if scale > 0 else 0.0
    except (OverflowError, ValueError):
        return math.inf


def _kind(x: Any) -> str:
    return {dict: "object", list: "list", str: "string", bool: "bool",
            type(None): "null"}.get(type(x), "number")


def _short(x: Any) -> str:
    text = json.dumps(x)
    return text if len(text) <= 60 else text[:57] + "..."


class _Unreadable(Exception):
    pass


def _load(path: str) -> Any:
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as exc:
        raise _Unreadable(f"cannot read {path}: {exc.strerror or exc}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise _Unreadable(f"{path} is not JSON: {exc}") from None


def _fail(message: str) -> int:
    print(f"compare_results: error: {message}", file=sys.stderr)
    return 2


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="compare_results",
        description="Report every leaf of two result JSON files that differs (numbers beyond "
                    "a relative tolerance); run-dependent keys (timings, versions, dates, "
                    "hosts) are ignored. Exit 0 equal, 1 different, 2 unreadable input.")
    p.add_argument("a", metavar="A.json")
    p.add_argument("b", metavar="B.json")
    p.add_argument("--rtol", type=float, default=1e-9,
                   help="relative tolerance of numbers (default 1e-9)")
    p.add_argument("--atol", type=float, default=0.0,
                   help="absolute tolerance of numbers (default 0)")
    p.add_argument("--ignore", metavar="KEY", action="append", default=[],
                   help="also ignore this key name (repeatable); always ignored: "
                        + ", ".join(sorted(RUN_DEPENDENT_KEYS)))
    args = p.parse_args(argv)
    if not (args.rtol >= 0 and args.atol >= 0):
        return _fail(f"--rtol {args.rtol:g}, --atol {args.atol:g}: expected non-negative "
                     "tolerances")
    try:
        a, b = _load(args.a), _load(args.b)
    except _Unreadable as exc:
        return _fail(str(exc))
    ignore = RUN_DEPENDENT_KEYS | frozenset(args.ignore)
    n = 0
    for line in differences(a, b, args.rtol, args.atol, ignore):
        print(line)
        n += 1
    if n:
        print(f"{n} difference(s) between {args.a} and {args.b} (rtol {args.rtol:g}, "
              f"atol {args.atol:g})")
        return 1
    print(f"equal: {args.a} and {args.b} (rtol {args.rtol:g}, atol {args.atol:g}; ignored "
          "keys: run-dependent timings, versions, dates, hosts)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
