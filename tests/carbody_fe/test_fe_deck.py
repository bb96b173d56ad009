"""FE decks through meshio (Abaqus, Gmsh, VTU, Nastran) with shell sections per element set."""

from __future__ import annotations

import meshio
import numpy as np
import pytest

from railride.carbody_fe import CarbodyGeometry, carbody_mesh, carbody_quads, free_free_modes
from railride.carbody_fe.deck import ShellSection, load_shell_deck
from railride.errors import InputError
from railride.vehicle import load_vehicle

H = 0.5  # coarse car-body mesh, m
N_MODES = 8
RTOL = 5e-3

# Written by Gmsh 4.15 (msh 4.1 with $Entities): a quad in "skin", two triangles in
# "floor pan", a line in "edge"; a 2 m x 1 m plate.
GMSH41 = """$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
3
1 3 "edge"
2 1 "skin"
2 2 "floor pan"
$EndPhysicalNames
$Entities
6 7 2 0
1 0 0 0 0
2 1 0 0 0
3 2 0 0 0
4 2 1 0 0
5 1 1 0 0
6 0 1 0 0
1 0 0 0 1 0 0 0 2 1 -2
2 1 0 0 1 1 0 0 2 2 -5
3 0 1 0 1 1 0 0 2 5 -6
4 0 0 0 0 1 0 1 3 2 6 -1
5 1 0 0 2 0 0 0 2 2 -3
6 2 0 0 2 1 0 0 2 3 -4
7 1 1 0 2 1 0 0 2 4 -5
1 0 0 0 1 1 0 1 1 4 1 2 3 4
2 1 0 0 2 1 0 1 2 4 5 6 7 -2
$EndEntities
$Nodes
9 6 1 6
0 1 0 1
1
0 0 0
0 2 0 1
2
1 0 0
0 3 0 1
3
2 0 0
0 4 0 1
4
2 1 0
0 5 0 1
5
1 1 0
0 6 0 1
6
0 1 0
1 4 0 0
2 1 0 0
2 2 0 0
$EndNodes
$Elements
3 4 1 4
1 4 1 1
1 6 1
2 1 3 1
2 1 2 5 6
2 2 2 2
3 2 3 5
4 5 3 4
$EndElements
"""


@pytest.fixture(scope="module")
def body():
    """Parametric shell, its sections per region and its reference frequencies."""
    geom = CarbodyGeometry.from_vehicle(load_vehicle())
    model = carbody_mesh(geom, H)
    sections = {}
    for i, name in enumerate(model.region_names):
        el = np.flatnonzero(model.region == i)[0]
        sections[name] = ShellSection(
            thickness=float(model.thickness[el]),
            bending_thickness=float(model.bending_thickness[el]),
            youngs_modulus=float(model.youngs_modulus[el]), poisson=float(model.poisson[el]),
            density=float(model.density[el]))
    assert len({s.thickness for s in sections.values()}) >= 2  # distinct sections
    freq = free_free_modes(model, n_modes=N_MODES).frequencies
    return geom, model, sections, freq


def _write(path, model, scale=1.0, shift=(0.0, 0.0, 0.0)):
    nodes = model.nodes * scale + np.asarray(shift)
    tri = [("triangle", model.triangles)]
    names = model.region_names
    sets = {n: [np.flatnonzero(model.region == i)] for i, n in enumerate(names)}
    ext = path.suffix
    if ext == ".msh":  # meshio's msh writer ignores cell_sets: physical tags + names instead
        tags = [model.region + 1]
        mesh = meshio.Mesh(nodes, tri, cell_data={"gmsh:physical": tags,
                                                  "gmsh:geometrical": tags},
                           field_data={n: np.array([i + 1, 2]) for i, n in enumerate(names)})
        meshio.write(path, mesh, file_format="gmsh22", binary=False)
    elif ext == ".bdf":  # property ids; meshio's GRID* writer fails on 12-digit negatives
        mesh = meshio.Mesh(np.round(nodes, 8), tri, cell_data={"nastran:ref": [model.region + 1]})
        meshio.write(path, mesh)
    else:  # .inp: ELSETs; .vtu: meshio turns the sets into cell data "floor-side-roof-end"
        meshio.write(path, meshio.Mesh(nodes, tri, cell_sets=sets))
    return path


def _assert_same_modes(deck, model, freq):
    """Check the first free-free frequencies and the mass; return the largest deviation."""
    got = free_free_modes(deck, n_modes=N_MODES).frequencies
    np.testing.assert_allclose(got, freq, rtol=RTOL)
    np.testing.assert_allclose(deck.structural_mass(), model.structural_mass(), rtol=1e-6)
    return np.max(np.abs(got / freq - 1))


@pytest.mark.parametrize("ext", [".inp", ".msh", ".vtu"])
def test_carbody_round_trip_with_named_sets(body, tmp_path, ext):
    _, model, sections, freq = body
    deck = load_shell_deck(_write(tmp_path / f"body{ext}", model), sections)
    assert deck.n_nodes == model.n_nodes and np.array_equal(deck.triangles, model.triangles)
    np.testing.assert_array_equal(deck.region, model.region)
    assert deck.region_names == model.region_names
    assert _assert_same_modes(deck, model, freq) < 1e-9


def test_carbody_nastran_property_ids(body, tmp_path):
    _, model, sections, freq = body
    by_pid = {str(i + 1): sections[n] for i, n in enumerate(model.region_names)}
    deck = load_shell_deck(_write(tmp_path / "body.bdf", model), by_pid)
    assert deck.region_names == ("1", "2", "3", "4")
    np.testing.assert_array_equal(deck.region, model.region)
    np.testing.assert_allclose(deck.nodes, model.nodes, atol=1e-8)
    assert _assert_same_modes(deck, model, freq) < 1e-6


def test_carbody_millimetres_with_offset(body, tmp_path):
    _, model, sections, freq = body
    shift = np.array([0.0, 0.0, -1.2])  # deck origin 1.2 m above rail
    path = _write(tmp_path / "body_mm.inp", model, 1000.0, 1000.0 * shift)
    deck = load_shell_deck(path, sections, units="mm", offset=-shift)
    np.testing.assert_allclose(deck.nodes, model.nodes, atol=1e-9)
    assert _assert_same_modes(deck, model, freq) < 1e-9


def test_carbody_quads_split_in_deck(body, tmp_path):
    geom, model, sections, freq = body
    nodes, quads, region, _ = carbody_quads(geom, H)
    sets = {n: [np.flatnonzero(region == i)] for i, n in enumerate(model.region_names)}
    meshio.write(tmp_path / "quads.inp", meshio.Mesh(nodes, [("quad", quads)], cell_sets=sets))
    deck = load_shell_deck(tmp_path / "quads.inp", sections)
    assert len(deck.triangles) == 2 * len(quads) == len(model.triangles)
    _assert_same_modes(deck, model, freq)  # other diagonals than carbody_mesh: ~0.3 %


def test_gmsh41_written_by_gmsh(tmp_path):
    path = tmp_path / "plate.msh"
    path.write_text(GMSH41)
    steel = dict(youngs_modulus=2.1e11, poisson=0.3, density=7850.0)
    deck = load_shell_deck(path, {"floor pan": ShellSection(thickness=0.003, **steel),
                                  "skin": ShellSection(thickness=0.002, **steel)})
    assert deck.n_nodes == 6 and len(deck.triangles) == 4  # line ignored, quad split
    assert deck.region_names == ("floor pan", "skin")
    np.testing.assert_array_equal(np.bincount(deck.region), [2, 2])
    np.testing.assert_allclose(deck.structural_mass(), 7850.0 * (0.003 + 0.002), rtol=1e-12)
    np.testing.assert_array_equal(deck.bending_thickness, deck.thickness)


@pytest.fixture
def plate(tmp_path):
    """Abaqus deck of a 2 m x 1 m plate: ELSETs A (2 triangles) and B (1 quad), a line."""
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], float)
    cells = [("line", np.array([[0, 1]])), ("triangle", np.array([[0, 1, 2], [0, 2, 3]])),
             ("quad", np.array([[1, 4, 5, 2]]))]
    empty = np.zeros(0, int)
    sets = {"A": [empty, np.array([0, 1]), empty], "B": [empty, empty, np.array([0])]}
    path = tmp_path / "plate.inp"
    meshio.write(path, meshio.Mesh(pts, cells, cell_sets=sets))
    return path


SEC = ShellSection(thickness=0.004, youngs_modulus=7e10, poisson=0.33, density=2700.0)


def _raises(path, *words, **kwargs):
    with pytest.raises(InputError) as err:
        load_shell_deck(path, **kwargs)
    msg = str(err.value)
    for w in (str(path), *words):
        assert w in msg, msg
    assert "\n" not in msg
    return msg


def test_plate_reads_and_abaqus_names_case_insensitive(plate):
    deck = load_shell_deck(plate, {"a": SEC, "B": SEC})
    assert deck.region_names == ("a", "B") and len(deck.triangles) == 4
    np.testing.assert_allclose(deck.structural_mass(), 2700.0 * 0.004 * 2.0)


def test_errors_sections(plate):
    msg = _raises(plate, "'C'", sections={"A": SEC, "B": SEC, "C": SEC})
    assert "'A', 'B'" in msg  # lists the sets present
    msg = _raises(plate, "1 of 3 shell elements", "'A'", sections={"A": SEC})
    assert "quad at (1.5, 0.5, 0)" in msg  # an example element
    zero = ShellSection(thickness=0.0, youngs_modulus=7e10, poisson=0.33, density=2700.0)
    _raises(plate, "'B'", "thickness", sections={"A": SEC, "B": zero})
    nan_e = ShellSection(thickness=0.004, youngs_modulus=float("nan"), poisson=0.3, density=1.0)
    _raises(plate, "'A'", "youngs_modulus", sections={"A": nan_e, "B": SEC})
    thick = ShellSection(thickness=4.0, youngs_modulus=7e10, poisson=0.3, density=1.0)
    _raises(plate, "'A'", "not thin", sections={"A": thick, "B": SEC})


def test_errors_units_and_files(plate, tmp_path):
    secs = {"A": SEC, "B": SEC}
    _raises(plate, "'inch'", "'mm'", sections=secs, units="inch")
    _raises(plate, "--units m", sections=secs, units="mm")  # 2 mm plate: implausibly small
    garbage = tmp_path / "garbage.inp"
    garbage.write_bytes(b"*NODE\n1, 0., x, 0.\n*ELEMENT, TYPE=S3\n1, 1, 2\n\x00\xff")
    _raises(garbage, "cannot read", sections=secs)
    _raises(tmp_path / "deck.xyz", "not found", sections=secs)
    (tmp_path / "deck.xyz").write_text("1 2 3\n")
    _raises(tmp_path / "deck.xyz", "cannot read", sections=secs)
    lines = tmp_path / "lines.vtu"
    meshio.write(lines, meshio.Mesh(np.eye(3), [("line", np.array([[0, 1], [1, 2]]))]))
    _raises(lines, "no shell elements", "line", sections=secs)


def test_errors_overlapping_sets(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    tri = [("triangle", np.array([[0, 1, 2], [0, 2, 3]]))]
    path = tmp_path / "overlap.inp"
    meshio.write(path, meshio.Mesh(pts, tri, cell_sets={"ALL": [np.array([0, 1])],
                                                        "B": [np.array([1])]}))
    assert load_shell_deck(path, {"ALL": SEC}).n_nodes == 4  # unused overlapping set: fine
    _raises(path, "'ALL'", "'B'", "share 1", sections={"ALL": SEC, "B": SEC})


ABAQUS = """*Heading
*Node
1, 0., 0., 0.
2, 1., 0., 0.
3, 1., 1., 0.
4, 0., 1., 0.
5, 2., 0., 0.
6, 2., 1., 0.
*Element, type=S3, elset=PANEL
1, 1, 2, 3
2, 1, 3, 4
*Element, type=S4R, elset=Skin-2
3, 2, 5, 6, 3
*Elset, elset=ALL, generate
1, 3, 1
*Shell Section, elset=PANEL, material=AL
0.004, 5
"""

NASTRAN = """SOL 103
CEND
BEGIN BULK
GRID,1,,0.,0.,0.
GRID,2,,1000.,0.,0.
GRID,3,,1000.,1000.,0.
GRID,4,,0.,1000.,0.
GRID,5,,2000.,0.,0.
GRID,6,,2000.,1000.,0.
CTRIA3,1,7,1,2,3
CTRIA3,2,7,1,3,4
CQUAD4,3,8,2,5,6,3
CBAR,4,9,1,2,0.,0.,1.
PSHELL,7,1,4.
PSHELL,8,1,3.
MAT1,1,70000.,,0.33,2.7-9
ENDDATA
"""


def test_hand_written_abaqus_and_nastran_decks(tmp_path):
    (tmp_path / "plate.inp").write_text(ABAQUS)
    (tmp_path / "plate.bdf").write_text(NASTRAN)
    thin = ShellSection(thickness=0.003, youngs_modulus=7e10, poisson=0.33, density=2700.0)
    aba = load_shell_deck(tmp_path / "plate.inp", {"PANEL": SEC, "skin-2": thin})
    nas = load_shell_deck(tmp_path / "plate.bdf", {"7": SEC, "PSHELL 8": thin}, units="mm",
                          offset=(-1.0, 0.0, 1.1))
    for deck in (aba, nas):
        np.testing.assert_array_equal(deck.region, [0, 0, 1, 1])  # CBAR ignored
        np.testing.assert_allclose(deck.structural_mass(), 2700.0 * (0.004 + 0.003))
    assert nas.region_names == ("7", "PSHELL 8")
    np.testing.assert_allclose(nas.nodes, aba.nodes + [-1.0, 0.0, 1.1])
