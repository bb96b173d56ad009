"""Validation studies on one studies engine: the 9-DOF Section-4 study, the 3-D validation.

The engine (:mod:`.engine`, :mod:`.runner`): a frozen :class:`Case` with ``key()`` and
``to_json()``, one :class:`CaseStore` (resume), one :class:`DesignCache` keyed by frozen
:class:`DesignKey` objects, and :func:`run_cases`, the design-then-simulate runner over a
process pool or a Dask cluster. A study is a configuration of it: its case list and its
:class:`Runner` (:class:`StudyRunner` for :func:`run_study`, :class:`ValidationRunner` for
:func:`run_validation`).

The names below are the package's public interface (the command line imports only these);
they are loaded on first use, so importing the package stays cheap.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_PUBLIC = {
    # the engine
    "Case": "engine", "CaseStore": "engine", "DesignCache": "engine",
    "DesignFailure": "engine", "DesignKey": "engine", "DESIGNS": "engine",
    "Runner": "engine", "Variant": "engine", "make_options": "engine",
    "run_cases": "runner", "parallel_map": "runner",
    # the 9-DOF study
    "StudyConfig": "ninedof_study", "run_study": "ninedof_study",
    "default_jobs": "ninedof_study", "summary_json": "ninedof_study",
    "StudyRunner": "_study_work", "StudySetup": "_study_work", "StudyDesign": "_study_work",
    "calibrate_actuator_level": "weight_calibration",
    # the 3-D validation
    "ValidationConfig": "fmbs_validation", "run_validation": "fmbs_validation",
    "DESIGN_MODELS": "fmbs_validation",
    "ValidationRunner": "_fmbs_cases", "ValidationSetup": "_fmbs_setup",
    "ValidationDesign": "_fmbs_setup", "TrackSpec": "_fmbs_setup",
    "build_track": "_fmbs_setup", "design_carbody": "_fmbs_setup",
    "vehicle_variant": "_fmbs_setup", "summary_table": "_fmbs_report",
    "SchemeController": "scheme_controller",
    "design_scheme_controller": "scheme_controller",
    "stability_evidence": "stability_evidence", "StabilityEvidence": "stability_evidence",
    "compare_spectra": "agreement",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    try:
        module = _PUBLIC[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
