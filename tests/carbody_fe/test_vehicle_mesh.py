"""The user's own FE car body named in the vehicle file ([carbody.mesh])."""

from __future__ import annotations

import re

import meshio
import numpy as np
import pytest

from railride.carbody_fe import CarbodyGeometry, carbody_mesh
from railride.carbody_fe.carbody import build_carbody
from railride.errors import InputError
from railride.vehicle import default_vehicle_text, load_vehicle

H = 0.5  # m: a coarse deck keeps the test fast


def _deck(tmp_path, shift_x=0.0):
    """The parametric shell of the default car, written as an Abaqus deck, one ELSET per
    region (four sections with different thicknesses)."""
    v = load_vehicle()
    shell = carbody_mesh(CarbodyGeometry.from_vehicle(v), H)
    sets = {name: [np.flatnonzero(shell.region == i)] for i, name in enumerate(shell.region_names)}
    nodes = shell.nodes + [shift_x, 0.0, 0.0]
    path = tmp_path / "body.inp"
    meshio.write(path, meshio.Mesh(nodes, [("triangle", shell.triangles)], cell_sets=sets))
    return v, shell, path


def _vehicle_file(tmp_path, v, deck, tolerance=0.3, offset_x=0.0):
    s = v.carbody.shell
    sections = "".join(
        f'[[carbody.mesh.sections]]\nset = "{r}"\nthickness = {getattr(s, "thickness_" + r)}\n'
        f'bending_thickness = {getattr(s, "bending_thickness_" + r)}\n'
        f"youngs_modulus = {s.youngs_modulus}\npoisson = {s.poisson}\ndensity = {s.density}\n"
        for r in ("floor", "side", "roof", "end"))
    mesh = (f'[carbody.mesh]\nfile = "{deck.name}"\nunits = "m"\noffset_x = {offset_x}\n'
            f"offset_y = 0.0\noffset_z = 0.0\nattach_tolerance = {tolerance}\n{sections}\n")
    text = default_vehicle_text().replace("[carbody.payload]", mesh + "[carbody.payload]")
    path = tmp_path / "car.toml"
    path.write_text(text)
    return path


def test_deck_in_the_vehicle_file_gives_the_same_body(tmp_path):
    v, _, deck = _deck(tmp_path)
    user = load_vehicle(_vehicle_file(tmp_path, v, deck))
    assert user.carbody.mesh is not None and user.carbody.mesh.file.endswith("body.inp")
    a = build_carbody(user)
    b = build_carbody(v, mesh_size=H)
    np.testing.assert_allclose(a.mass_properties.mass, b.mass_properties.mass, rtol=1e-9)
    fa, fb = a.modes(n_modes=6).frequencies, b.modes(n_modes=6).frequencies
    # same geometry, sections and parts: free-free modes within 0.5 % (in fact to round-off)
    np.testing.assert_allclose(fa, fb, rtol=5e-3)
    assert dict(a.interfaces).keys() == dict(b.interfaces).keys()


def test_attachment_far_from_any_node_is_an_error(tmp_path):
    v, _, deck = _deck(tmp_path, shift_x=0.13)   # grid lines no longer through the bogies
    with pytest.raises(InputError, match=r"air spring front left") as info:
        build_carbody(load_vehicle(_vehicle_file(tmp_path, v, deck, tolerance=0.01)))
    assert "\n" not in str(info.value) and "body.inp" in str(info.value)


def test_missing_mesh_file_and_missing_set(tmp_path):
    v, _, deck = _deck(tmp_path)
    path = _vehicle_file(tmp_path, v, deck)
    text = path.read_text()
    path.write_text(text.replace('file = "body.inp"', 'file = "nope.inp"'))
    with pytest.raises(InputError, match=r"carbody.mesh.file = 'nope.inp': file not found"):
        load_vehicle(path)
    path.write_text(re.sub(r'set = "roof"', 'set = "ceiling"', text))
    with pytest.raises(InputError, match=r"ceiling"):
        build_carbody(load_vehicle(path))


def test_a_heavier_variant_of_a_mesh_car_is_heavier_in_every_part(tmp_path):
    """The robustness rows' car-body mass factor also scales a user mesh's sections (their
    density, not the shell table's, gives that car body's structural mass)."""
    from railride.validation import vehicle_variant

    v, _, deck = _deck(tmp_path)
    user = load_vehicle(_vehicle_file(tmp_path, v, deck))
    heavy = vehicle_variant(user, carbody_mass=1.2)
    for a, b in zip(user.carbody.mesh.sections, heavy.carbody.mesh.sections):
        assert b.density == pytest.approx(1.2 * a.density)
    m0 = build_carbody(user).mass_properties.mass
    m1 = build_carbody(heavy).mass_properties.mass
    assert m1 == pytest.approx(1.2 * m0, rel=1e-9)
