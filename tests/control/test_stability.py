"""Stability evidence: poles of sampled loops and disk margins against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railride.control.controller import ControllerMatrices
from railride.control.plant import DiscretePlant
from railride.control.stability import continuous_stability, disk_margin, loop_stability

DT = 1e-3


def _plant(a: float, b: float) -> DiscretePlant:
    """x[k+1] = a x[k] + b u[k], y = x (one measured output ``acc_centre``)."""
    z = np.zeros((1, 0))
    return DiscretePlant(DT, np.array([[a]]), z, z, np.array([[b]]), np.array([[1.0]]), z,
                         ("acc_centre",))


def _gain(k: float) -> ControllerMatrices:
    e = np.zeros((0, 0))
    return ControllerMatrices(e, np.zeros((0, 1)), np.zeros((0, 1)), np.zeros((1, 0)),
                              np.array([[k]]), DT, ("acc_centre",), ("s1",))


@pytest.mark.parametrize("k, stable", [(-0.5, True), (-1.8, True), (0.15, False), (-2.1, False)])
def test_pole_of_a_static_loop(k, stable):
    """z = a + b k; stable iff |z| < 1; growth rate ln|z| / dt."""
    a, b = 0.9, 1.0
    ls = loop_stability(_plant(a, b), _gain(k), "test")
    z = a + b * k
    assert ls.stable is stable
    assert ls.max_growth_rate_per_s == pytest.approx(math.log(abs(z)) / DT, rel=1e-9)
    assert len(ls.unstable) == (0 if stable else 1)


def test_continuous_least_damped_mode():
    """Two oscillators: 2 Hz at 5 % and 7 Hz at 1 %; the least damped is the second."""
    blocks = []
    for f, zeta in ((2.0, 0.05), (7.0, 0.01)):
        w = 2 * math.pi * f
        blocks.append(np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]]))
    a = np.block([[blocks[0], np.zeros((2, 2))], [np.zeros((2, 2)), blocks[1]]])
    ls = continuous_stability(a, "test")
    assert ls.stable
    assert ls.least_damped.f_hz == pytest.approx(7.0, rel=1e-9)
    assert ls.least_damped.damping_ratio == pytest.approx(0.01, rel=1e-9)


def test_disk_margin_of_a_static_loop():
    """Static loop gain g (negative feedback convention L = g): S - T = (1 - g)/(1 + g), so
    the balanced disk margin is alpha = 2 (1 + g) / |1 - g| (Seiler et al. 2020, Eq. 7)."""
    g = 0.25
    # x[k+1] = u, y = x gives L(z) = g / z, |L| = g at every frequency, and
    # S - T = (1 - L)/(1 + L)
    plant = DiscretePlant(DT, np.zeros((1, 1)), np.zeros((1, 0)), np.zeros((1, 0)),
                          np.array([[1.0]]), np.array([[1.0]]), np.zeros((1, 0)),
                          ("acc_centre",))
    dm = disk_margin(plant, _gain(-g))
    w = np.linspace(1e-3, math.pi / DT * 0.9, 20001)
    L = g * np.exp(-1j * w * DT)
    alpha_scan = 1.0 / np.max(np.abs(0.5 * (1 - L) / (1 + L)))
    assert dm.alpha == pytest.approx(alpha_scan, rel=2e-2)
    assert dm.alpha < 2 * (1 + g) / (1 - g) + 1e-9         # the static bound at w = 0
    # the disk's gain range: (1 + a/2) / (1 - a/2) in dB (inf for a >= 2)
    a = dm.alpha
    expected_db = 20 * math.log10((1 + a / 2) / (1 - a / 2)) if a < 2 else math.inf
    assert dm.gain_margin_db == pytest.approx(expected_db, rel=1e-3)


def test_a_controller_is_counted_unstable_by_its_own_poles(with_unstable_state):
    """controller_poles: none for a stable controller; one more state at z = 1.01 (at
    1 kHz it grows at ln(1.01) / 1 ms, about 10 1/s) is one unstable pole; a complex
    pair outside the circle counts once."""
    import dataclasses

    from railride.control.stability import controller_poles

    dt = 1e-3
    a = np.array([[0.9, 0.1], [-0.1, 0.9]])               # |z| = 0.906: stable pair
    ctrl = ControllerMatrices(a, np.ones((2, 1)), np.zeros((2, 1)), np.ones((1, 2)),
                              np.zeros((1, 1)), dt, ("acc_centre",), ("s1",), None, {})
    n, growth = controller_poles(ctrl)
    assert n == 0 and growth == pytest.approx(np.log(np.hypot(0.9, 0.1)) / dt)
    n, growth = controller_poles(with_unstable_state(ctrl))
    assert n == 1 and growth == pytest.approx(np.log(1.01) / dt)
    pair = dataclasses.replace(ctrl, A=np.array([[1.0, 0.1], [-0.1, 1.0]]))
    assert controller_poles(pair)[0] == 1
    static = dataclasses.replace(ctrl, A=np.zeros((0, 0)), By=np.zeros((0, 1)),
                                 Bu=np.zeros((0, 1)), C=np.zeros((1, 0)))
    assert controller_poles(static) == (0, float("-inf"))


def _two_oscillators(gain: np.ndarray):
    """Oscillators at 37.3 and 52.1 Hz (damping 4 % and 5.5 %) driven by one device each
    and measured by their displacement, sampled at 1 kHz with the command held, under the
    static feedback ``u = gain y``: (plant, controller, python-control loop L = -K P)."""
    import control as ct
    from scipy.linalg import expm

    blocks, b = [], []
    for f, zeta in ((37.3, 0.04), (52.1, 0.055)):
        w = 2 * math.pi * f
        blocks.append(np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]]))
        b.append(np.array([[0.0], [w * w]]))
    a = np.block([[blocks[0], np.zeros((2, 2))], [np.zeros((2, 2)), blocks[1]]])
    bu = np.block([[b[0], np.zeros((2, 1))], [np.zeros((2, 1)), b[1]]])
    m = expm(np.block([[a, bu], [np.zeros((2, 6))]]) * DT)
    ad, bd = m[:4, :4], m[:4, 4:]
    c = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
    z = np.zeros((4, 0))
    names = ("acc_front", "acc_rear")
    plant = DiscretePlant(DT, ad, z, z, bd, c, np.zeros((2, 0)), names)
    e = np.zeros((0, 0))
    ctrl = ControllerMatrices(e, np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((2, 0)),
                              gain, DT, names, ("s1", "s2"))
    L = -ct.ss(e, np.zeros((0, 2)), np.zeros((2, 0)), gain, DT) * ct.ss(
        ad, bd, c, np.zeros((2, 2)), DT)
    return plant, ctrl, L


def test_disk_margin_resolves_a_narrow_dip_a_grid_misses():
    """Both loops under negative displacement feedback of 60 % of their stiffness: the
    hold's delay takes nearly all the damping, and the closed loop keeps resonances at
    47.05 and 65.55 Hz damped 0.40 % and 0.52 %, where S - T peaks over a few tenths of a
    hertz. The margin must be that of a dense scan there, not that of a log grid that
    steps over the peak."""
    import control as ct

    plant, ctrl, L = _two_oscillators(-0.6 * np.eye(2))
    ls = loop_stability(plant, ctrl, "test")
    assert ls.stable and ls.least_damped.damping_ratio < 0.005
    grid = np.logspace(math.log10(0.05), math.log10(450.0), 200)
    resolved = disk_margin(plant, ctrl, grid)
    dense = np.concatenate([grid] + [np.linspace(f - 1.0, f + 1.0, 2001)
                                     for f in (47.05, 65.55)])
    exact = ct.disk_margins(L, 2 * math.pi * dense)[0]
    coarse = ct.disk_margins(L, 2 * math.pi * grid)[0]
    assert resolved.alpha == pytest.approx(exact, rel=0.02)
    assert coarse > 1.5 * exact                              # the grid alone misses it


def test_disk_margin_of_a_coupled_loop_is_mu_not_sigma_max():
    """Cross-coupled feedback: the loop's least damped pole (0.7 %) is near 45 Hz, where
    the multi-loop margin 1/mu lies well above the bound 1/sigma_max. The search prunes
    with that bound and must still return the mu margin of a dense scan."""
    import control as ct

    gain = np.array([[-0.4, 0.8], [-0.05, -0.4]])
    plant, ctrl, L = _two_oscillators(gain)
    ls = loop_stability(plant, ctrl, "test")
    assert ls.stable and ls.least_damped.damping_ratio < 0.01
    grid = np.logspace(math.log10(0.05), math.log10(450.0), 200)
    resolved = disk_margin(plant, ctrl, grid)
    dense = np.concatenate([grid, np.linspace(44.0, 46.0, 2001)])
    exact = ct.disk_margins(L, 2 * math.pi * dense)[0]
    balanced = ct.ss([], [], [], np.eye(2), DT).feedback(L) - 0.5 * np.eye(2)
    mag, phase, _ = balanced.frequency_response(2 * math.pi * dense)
    sigma_bound = 1.0 / np.linalg.svd(np.moveaxis(mag * np.exp(1j * phase), 2, 0),
                                      compute_uv=False)[:, 0].max()
    assert sigma_bound < 0.8 * exact                         # mu is well below sigma_max
    assert resolved.alpha == pytest.approx(exact, rel=0.02)


def test_nearest_poles_name_the_loops_pole_at_a_frequency():
    """Two sampled oscillators (2 Hz at 5 %, 7 Hz at 1 %) and a zero gain: asked near 6.5
    and 1 Hz, the nearest poles in the complex plane are the 7 Hz and 2 Hz ones."""
    from scipy.linalg import expm

    from railride.control.stability import Pole, nearest_poles

    blocks = []
    for f, zeta in ((2.0, 0.05), (7.0, 0.01)):
        w = 2 * math.pi * f
        blocks.append(np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]]))
    a = np.block([[blocks[0], np.zeros((2, 2))], [np.zeros((2, 2)), blocks[1]]])
    z = np.zeros((4, 0))
    plant = DiscretePlant(DT, expm(a * DT), z, z, np.full((4, 1), 1e-3),
                          np.array([[1.0, 0.0, 1.0, 0.0]]), np.zeros((1, 0)), ("acc_centre",))
    asked = [Pole(6.5, -0.002, 0.08, "grows"), Pole(1.0, 0.3, -1.9, "")]
    near, low = nearest_poles(plant, _gain(0.0), asked)
    assert near.f_hz == pytest.approx(7.0, rel=1e-9)
    assert near.damping_ratio == pytest.approx(0.01, rel=1e-6)
    assert low.f_hz == pytest.approx(2.0, rel=1e-9) and low.damping_ratio == pytest.approx(0.05)
