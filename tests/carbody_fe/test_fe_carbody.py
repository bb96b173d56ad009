"""Built-in car body: build-up from parts, free-free modes, labels, rigid modes, mounts."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railride.carbody_fe.basis import modal_basis
from railride.carbody_fe.buildup import carbody_mass_properties, rigid_fit
from railride.carbody_fe.carbody import build_carbody
from railride.vehicle import load_vehicle


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


@pytest.fixture(scope="module")
def coarse(vehicle):
    body = build_carbody(vehicle, mesh_size=0.4)
    return body, body.modes(n_modes=12)


def test_build_up_adds_up_and_the_mass_matrix_carries_it(vehicle, coarse):
    body, res = coarse
    props = body.mass_properties
    cb = vehicle.carbody
    listed = sum(p.mass for p in props.parts)
    np.testing.assert_allclose(props.mass, listed, rtol=1e-12)
    # the file states the tare mass of seed Table A; the build-up meets it within 2 %
    assert props.mass == pytest.approx(cb.mass, rel=0.02)
    # the consistent mass matrix (rigid items eliminated) carries the same mass and CoG;
    # inertia: consistent vs lumped shell mass differ by O(h^2) (within 1 % here)
    np.testing.assert_allclose(res.mass, props.mass, rtol=1e-9)
    np.testing.assert_allclose(res.cog, props.cog, atol=1e-6)
    np.testing.assert_allclose(np.diag(res.inertia), np.diag(props.inertia), rtol=1e-2)
    # underfloor equipment puts the centre of gravity below the mid-height of the shell
    zf = cb.shell.floor_height_above_rail
    assert zf < props.cog[2] < zf + 0.5 * cb.shell.height
    # pitch radius of gyration of a plausible 25 m car body: 0.28-0.34 L (uniform: 0.289 L)
    assert 0.28 * cb.length < props.radius_of_gyration_pitch < 0.34 * cb.length


def test_six_rigid_modes_separated_and_orthogonal(coarse):
    body, res = coarse
    assert np.all(np.abs(res.rigid_frequencies) < 0.01)  # Hz, against 9 Hz flexible
    _, m = body.matrices()
    allm = np.concatenate([res.rigid_shapes, res.shapes], axis=1)
    gram = allm.T @ (m @ allm)
    np.testing.assert_allclose(gram, np.eye(gram.shape[0]), atol=1e-8)


def test_rigid_fit_reproduces_rigid_motion():
    rng = np.random.default_rng(3)
    pts = rng.uniform(-1, 1, (7, 3)) * [2.0, 1.0, 0.0] + [3.0, 0.5, 1.1]   # coplanar floor
    c = np.array([3.2, 0.4, 0.7])
    u0, th = rng.normal(size=3), rng.normal(size=3) * 1e-2
    disp = u0 + np.cross(th, pts - c)
    np.testing.assert_allclose(rigid_fit(pts, c) @ disp.ravel(), np.r_[u0, th], atol=1e-12)


def test_first_vertical_bending_at_nine_hz_with_a_beam_like_shape(vehicle):
    # seed Section 2.1: first vertical bending at 9.0 Hz (target 9 Hz +- 5 %) on the
    # default mesh.
    basis = modal_basis(vehicle)
    k = list(basis.labels).index("1st vertical bending")
    assert 8.55 < basis.frequencies[k] < 9.45
    uz = np.asarray(basis.modes)[:, 2, k]
    sec = np.mean([uz[i] for s in ("secondary_front_left", "secondary_front_right",
                                   "secondary_rear_left", "secondary_rear_right")
                   for i in basis.interface(s)])
    centre = uz[basis.interface("sensor_centre")[0]]
    # A uniform free-free beam moves at the bogies 0.63-0.73 times (opposite sign) as much as
    # at the centre (Y1 of seed Eq. 2 for L = 25-26 m); a body with its mass piled on the ends
    # gave 0.35. The built-up body must be beam-like.
    assert -0.85 < sec / centre < -0.55


def test_resilient_mount_adds_its_mode_at_the_mount_frequency(vehicle):
    """A light box on 25 Hz mounts on the (much heavier) body: a mode near 25 Hz with the
    mount's damping (single-DOF oscillator on a rigid base, f = sqrt(k/m) / 2 pi)."""
    cb = vehicle.carbody
    box = dataclasses.replace(cb.equipment[2], name="test box", mass=20.0,
                              mount_frequency=25.0, mount_damping=0.07, x=0.0, y=0.0)
    v = dataclasses.replace(vehicle, carbody=dataclasses.replace(cb, equipment=(box,),
                                                                 mass=None))
    body = build_carbody(v, mesh_size=0.4)
    res = body.modes(n_modes=60)
    from railride.carbody_fe.basis import basis_from_modes

    b = basis_from_modes(body, res, cb.first_bending_damping)
    mount = [i for i, lab in enumerate(b.labels) if lab == "test box on its mounts"]
    assert mount, b.labels
    f = b.frequencies[mount]
    # vertical and the two horizontal translations at 25 Hz; the floor's local flexibility
    # under the box lowers them slightly
    assert np.any(np.abs(f / 25.0 - 1) < 0.03), f
    i = mount[int(np.argmin(np.abs(f - 25.0)))]
    assert b.damping[i] == pytest.approx(0.07, rel=0.15)


def test_interface_node_sets(vehicle, coarse):
    body, _ = coarse
    nodes = body.model.nodes
    zf = vehicle.carbody.shell.floor_height_above_rail
    for name in ("secondary_front_left", "secondary_rear_right"):
        idx = body.interface(name)
        assert 1 <= len(idx) <= 12
        assert np.allclose(nodes[list(idx), 2], zf)
    p = nodes[body.interface("sensor_front")[0]]
    np.testing.assert_allclose(p, [vehicle.bogie.semi_base, 0.0, zf], atol=1e-9)
    p = nodes[body.interface("sensor_centre")[0]]
    np.testing.assert_allclose(p, [0.0, 0.0, zf], atol=1e-9)
    with pytest.raises(KeyError):
        body.interface("roof")


def test_mass_properties_are_cached_per_car_body(vehicle):
    assert carbody_mass_properties(vehicle) is carbody_mass_properties(load_vehicle())


@pytest.mark.slow
def test_mesh_convergence_first_bending(vehicle):
    """First vertical bending at h = 0.2 / 0.1 m within 1.5 % (calibration mesh check)."""
    f = []
    for h in (0.2, 0.1):
        res = build_carbody(vehicle, mesh_size=h).modes(n_modes=4)
        f.append(res.frequencies[res.labels.index("1st vertical bending")])
    assert abs(f[0] / f[1] - 1) < 0.015
