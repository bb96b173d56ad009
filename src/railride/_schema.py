"""Schema-driven parsing of TOML tables into frozen dataclasses (the vehicle file's).

Fields carry their unit and check in ``dataclasses.field(metadata=...)``: ``positive``,
``nonnegative``, ``fraction``, ``poisson``, ``name`` (non-empty string) or ``choices``.
Optional fields default to ``None`` and may be left out; nested dataclasses are tables,
``tuple[X, ...]`` fields arrays of tables. Every error is one
:class:`railride.errors.InputError` line naming the file and the dotted key.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from typing import Any, get_type_hints

from .errors import InputError


def _check_keys(table: Any, expected: set[str], where: str, prefix: str,
                optional: set[str] = frozenset()) -> None:
    label = f"table '{prefix}'" if prefix else "top level"
    if not isinstance(table, dict):
        raise InputError(f"{where}: '{prefix}' must be a table")
    unknown = sorted(set(table) - expected)
    if unknown:
        key = f"{prefix}.{unknown[0]}" if prefix else unknown[0]
        raise InputError(f"{where}: unknown key '{key}' in {label}; expected one of: "
                         + ", ".join(sorted(expected)))
    missing = sorted(expected - set(table) - set(optional))
    if missing:
        key = f"{prefix}.{missing[0]}" if prefix else missing[0]
        raise InputError(f"{where}: missing key '{key}'")


def _parse_table(cls: type, table: Any, where: str, prefix: str) -> Any:
    hints = get_type_hints(cls)
    fields = dataclasses.fields(cls)
    optional = {f.name for f in fields if f.default is None}
    _check_keys(table, {f.name for f in fields}, where, prefix, optional)
    values: dict[str, Any] = {}
    for f in fields:
        key = f"{prefix}.{f.name}"
        if f.name not in table or (f.name in optional and table[f.name] is None):
            continue  # an optional key left out
        value = table[f.name]
        kind = hints[f.name]
        if f.name in optional:
            kind = next(a for a in typing.get_args(kind) if a is not type(None))
        if dataclasses.is_dataclass(kind):
            values[f.name] = _parse_table(kind, value, where, key)
        elif typing.get_origin(kind) is tuple:
            values[f.name] = _parse_array(typing.get_args(kind)[0], value, where, key)
        elif kind is str:
            values[f.name] = _parse_string(value, f.metadata, where, key)
        elif kind is bool:
            if not isinstance(value, bool):
                raise InputError(f"{where}: key '{key}' = {value!r}, expected true or false")
            values[f.name] = value
        else:
            values[f.name] = _parse_number(value, kind, f.metadata, where, key)
    return cls(**values)


def _parse_array(item_cls: type, value: Any, where: str, key: str) -> tuple[Any, ...]:
    """An array of tables (``[[key]]`` in TOML), each parsed as ``item_cls``."""
    if not isinstance(value, (list, tuple)):
        raise InputError(f"{where}: '{key}' must be an array of tables ([[{key}]])")
    items = tuple(_parse_table(item_cls, t, where, f"{key}[{i}]") for i, t in enumerate(value))
    names = [getattr(it, "name", None) for it in items]
    for i, n in enumerate(names):
        if n is not None and n in names[:i]:
            raise InputError(f"{where}: '{key}[{i}].name' = {n!r} is used twice")
    return items


def _parse_string(value: Any, meta: Any, where: str, key: str) -> str:
    choices = meta.get("choices")
    if not isinstance(value, str) or not value.strip():
        expected = f"one of {', '.join(choices)}" if choices else "a non-empty string"
        raise InputError(f"{where}: key '{key}' = {value!r}, expected {expected}")
    if choices and value not in choices:
        raise InputError(f"{where}: key '{key}' = {value!r}, expected one of "
                         + ", ".join(choices))
    return value


def _parse_number(value: Any, kind: type, meta: Any, where: str, key: str) -> float | int:
    unit = meta.get("unit", "")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        expected = "an integer" if kind is int else "a number"
        raise InputError(f"{where}: key '{key}' = {value!r}, expected {expected} [{unit}]")
    if kind is int and not isinstance(value, int):
        raise InputError(f"{where}: key '{key}' = {value!r}, expected an integer")
    if not math.isfinite(value):
        raise InputError(f"{where}: key '{key}' = {value!r}, expected a finite number [{unit}]")
    check = meta.get("check")
    if check == "positive" and not value > 0:
        raise InputError(f"{where}: key '{key}' = {value!r}, expected a positive value [{unit}]")
    if check == "nonnegative" and value < 0:
        raise InputError(f"{where}: key '{key}' = {value!r}, expected a value >= 0 [{unit}]")
    if check == "fraction" and not 0 <= value < 1:
        raise InputError(f"{where}: key '{key}' = {value!r}, expected 0 <= value < 1")
    if check == "poisson" and not 0 <= value < 0.5:
        raise InputError(f"{where}: key '{key}' = {value!r}, expected 0 <= value < 0.5")
    return int(value) if kind is int else float(value)


# Metadata keys for fields: ``positive`` (strictly > 0), ``nonnegative`` (>= 0),
# ``fraction`` (0 <= value < 1).
_POS = {"check": "positive"}
_NONNEG = {"check": "nonnegative"}
_FRAC = {"check": "fraction"}


def _pos(unit: str) -> Any:
    return dataclasses.field(metadata={**_POS, "unit": unit})


def _nonneg(unit: str) -> Any:
    return dataclasses.field(metadata={**_NONNEG, "unit": unit})
