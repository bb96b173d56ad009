"""Shared fixtures of the 3-D model tests (models are built once per module)."""

from __future__ import annotations

import pytest

from railride.track import Irregularity
from railride.vehicle import load_vehicle


@pytest.fixture(scope="session")
def vehicle():
    return load_vehicle()


@pytest.fixture(scope="session")
def speed():
    return 120.0 / 3.6


@pytest.fixture(scope="session")
def basis(vehicle):
    """The built-in vehicle's FE modal basis (car-body formulation tests)."""
    from railride.carbody_fe import modal_basis

    return modal_basis(vehicle)


@pytest.fixture(scope="session")
def track():
    """200 m of FRA class 5 track, seed 3 (short formulation comparisons)."""
    return Irregularity.from_spectrum("fra5", length_m=200.0, seed_or_rng=3)
