"""Eigen-analysis of the 3-D vehicle about its static equilibrium."""

from __future__ import annotations

import math

import pytest

from railride.fmbs import FmbsVehicle
from railride.fmbs.eigen import eigenmodes_3d
from railride.ninedof import NineDofModel, eigenmodes, parameters_from_vehicle


@pytest.fixture(scope="module")
def modes(vehicle, speed):
    return eigenmodes_3d(FmbsVehicle(vehicle, speed), f_max_hz=20.0)


def _find(modes, label):
    found = [m for m in modes if m.label == label]
    assert found, f"no mode labelled {label!r}: {[m.label for m in modes]}"
    return found[0]


def test_all_modes_stable_and_labelled(modes):
    assert all(m.zeta > 0 for m in modes)
    assert all(0.05 <= m.f_hz <= 20.0 for m in modes)
    labels = {m.label for m in modes}
    for label in ("car-body bounce", "car-body pitch", "car-body roll", "car-body sway",
                  "car-body yaw"):
        assert label in labels


def test_vertical_modes_match_the_ninedof_model(modes, vehicle):
    # Same masses and summed suspension (seed Sec. 2.1/2.2): car-body bounce and pitch of
    # the rigid 3-D car equal the 9-DOF ones (which have no 3-D details) within 2 %.
    nine = eigenmodes(NineDofModel.from_parameters(parameters_from_vehicle(vehicle)))
    ref = {m.label: m for m in nine}
    for label3, label9 in (("car-body bounce", "car-body bounce"),
                           ("car-body pitch", "car-body pitch")):
        m3, m9 = _find(modes, label3), ref[label9]
        assert m3.f_hz == pytest.approx(m9.f_hz, rel=0.02)
        assert m3.zeta == pytest.approx(m9.zeta, rel=0.05)
    # Bogie pitch: the seed's model has only the vertical primary springs, omega^2 =
    # 2 Kp Lw^2 / Jt. The 3-D bogie also pitches against the longitudinal elements (secondary
    # traction link, 10 MN/m; primary rods and spring shear) acting at heights off its CoG,
    # which stiffen it: above that closed form, and equal (within 3 %) to the matched
    # simplified model that has the same longitudinal coupling (``carbody="rigid"``, the
    # rigid 3-D body's partner).
    p = parameters_from_vehicle(vehicle)
    closed = math.sqrt(2 * p.Kp * p.Lw ** 2 / p.Jt) / (2 * math.pi)
    assert ref["bogie pitch (both bogies, uncoupled)"].f_hz == pytest.approx(closed, rel=1e-9)
    matched = {m.label: m for m in eigenmodes(NineDofModel.from_parameters(
        parameters_from_vehicle(vehicle, carbody="rigid")))}
    for label in ("bogie pitch (in phase)", "bogie pitch (anti-phase)"):
        m3 = _find(modes, label)
        assert m3.f_hz > closed
        assert m3.f_hz == pytest.approx(matched[label].f_hz, rel=0.03)
