"""Shared test helpers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest


def _with_unstable_state(ctrl, z: float = 1.01):
    """``ctrl`` with one more state, decoupled from its inputs and outputs, of pole ``z``
    (its other poles, and its loop with any plant, unchanged)."""
    n = ctrl.A.shape[0]
    a = np.zeros((n + 1, n + 1))
    a[:n, :n], a[n, n] = ctrl.A, z
    return dataclasses.replace(
        ctrl, A=a, By=np.vstack([ctrl.By, np.zeros((1, ctrl.By.shape[1]))]),
        Bu=np.vstack([ctrl.Bu, np.zeros((1, ctrl.Bu.shape[1]))]),
        C=np.hstack([ctrl.C, np.zeros((ctrl.C.shape[0], 1))]))


@pytest.fixture
def with_unstable_state():
    """:func:`_with_unstable_state`: a controller made unstable on its own by one state."""
    return _with_unstable_state
