"""The formulation check's record, warning and report text (railride.validation.
formulation_check) on made-up records: the deviation is the linearised run's Wk RMS over
the multibody run's, a failed run is named as such, and the report says which
formulation ran when there is no check."""

from __future__ import annotations

import warnings
from types import SimpleNamespace

import pytest

from railride.validation.formulation_check import BOUND, check_record, check_table


def _case(scheme, form):
    opts = {"formulation": form, "duration_s": 10.0}
    return SimpleNamespace(kind="formulation", scheme=SimpleNamespace(name=scheme),
                           option=lambda k, d=None: opts.get(k, d))


def _rms(front, centre, rear):
    return {"rms_wk": {"front": front, "centre": centre, "rear": rear},
            "realtime_factor": 1.0}


def test_deviation_and_no_warning_within_the_bound():
    cases = [_case("passive", "linearised"), _case("passive", "multibody")]
    recs = [_rms(0.401, 0.300, 0.2), _rms(0.400, 0.300, 0.2)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rec = check_record(cases, recs)
    assert rec["schemes"]["passive"]["deviation"]["front"] == pytest.approx(0.0025)
    assert rec["within_bound"] and rec["max_abs_deviation"] == pytest.approx(0.0025)
    assert "within the 0.5 %" in check_table(rec)


def test_a_failed_run_is_named_and_not_reported_as_a_deviation():
    cases = [_case(s, f) for s in ("passive", "semi-active-primary")
             for f in ("linearised", "multibody")]
    recs = [_rms(0.401, 0.3, 0.2), _rms(0.400, 0.3, 0.2), _rms(0.3, 0.2, 0.2),
            {"failed": "SolverError: diverged"}]
    with pytest.warns(UserWarning) as got:
        rec = check_record(cases, recs)
    (w,) = got
    text = str(w.message)
    assert "semi-active-primary: multibody run failed (SolverError: diverged)" in text
    assert "passive" not in text and "\n" not in text
    assert not rec["within_bound"]


def test_a_deviation_beyond_the_bound_warns_naming_scheme_and_position():
    cases = [_case("active-secondary", "linearised"), _case("active-secondary", "multibody")]
    recs = [_rms(0.1, 0.1 * (1 + 2 * BOUND), 0.1), _rms(0.1, 0.1, 0.1)]
    with pytest.warns(UserWarning, match=r"active-secondary, centre: \+1\.00 %"):
        rec = check_record(cases, recs)
    assert "**beyond**" in check_table(rec)


def test_the_check_runs_warnings_are_said_in_one_line_and_kept():
    # each check run's own warnings (e.g. a flange deflection past Nadal's limit) are in
    # its record; the check says them once, not once per run
    cases = [_case(s, f) for s in ("passive", "active-primary")
             for f in ("linearised", "multibody")]
    flange = "the run left the contact model's validity: flange deflection 5.40 mm"
    recs = [{**_rms(0.4, 0.3, 0.2), "warnings": [flange]},
            {**_rms(0.4, 0.3, 0.2), "warnings": [flange]},
            _rms(0.3, 0.2, 0.2), {**_rms(0.3, 0.2, 0.2), "warnings": [flange, "other"]}]
    with pytest.warns(UserWarning) as got:
        rec = check_record(cases, recs)
    (w,) = got
    assert str(w.message).startswith("formulation check: 3 of 4 runs warned, e.g. passive "
                                     "(linearised): " + flange)
    assert rec["within_bound"]
    assert rec["schemes"]["active-primary"]["warnings"] == {"multibody": [flange, "other"]}
    assert set(rec["schemes"]["passive"]["warnings"]) == {"linearised", "multibody"}


def test_a_check_run_keeps_its_user_warnings_and_says_the_others():
    from railride.validation.engine import kept_user_warnings

    with pytest.warns(RuntimeWarning, match="overflow"):
        with kept_user_warnings(True) as said:
            warnings.warn("flange deflection 5.40 mm", UserWarning)
            warnings.warn("overflow", RuntimeWarning)
    assert said == ["flange deflection 5.40 mm"]
    # a run that raises: every warning is said, none is lost
    with pytest.warns(UserWarning, match="before the end"), pytest.raises(ValueError):
        with kept_user_warnings(True) as said:
            warnings.warn("before the end", UserWarning)
            raise ValueError("diverged")
    # not a check run: nothing is caught
    with pytest.warns(UserWarning, match="said"):
        with kept_user_warnings(False) as said:
            warnings.warn("said", UserWarning)
    assert said == []


def test_report_text_without_a_check_names_the_formulation_that_ran():
    assert check_record([], []) is None
    assert "ran linearised; the formulation check was switched off" in check_table(None)
    assert "multibody integration" in check_table(None, "multibody")
