"""Hull meshes: closedness, orientation, no facing panels, import, bad input."""

import capytaine as cpt  # dependencies: missing, they must fail the tests, never skip them
import meshio
import numpy as np
import pytest

from models.vessel import hulls
from models.vessel.hydrostatics import hydrostatics
from models.vessel.mesh import Mesh, MeshError, facing_panels, winding_numbers
from models.vessel.mesh_io import load_mesh
from models.vessel.semisub import semisub


@pytest.fixture(scope="module")
def semi():
    return semisub(panel_size=5.0)


def _convex_outward(mesh, centre):
    return np.einsum("ij,ij->i", mesh.normals, mesh.centroids - centre)


@pytest.mark.parametrize("mesh, volume", [
    (hulls.box(10.0, 4.0, 2.0, freeboard=1.0, panel_size=1.0), 10 * 4 * 3),
    # area-preserving polygon: exactly πR² per section
    (hulls.cylinder(5.0, 10.0, freeboard=2.0, panel_size=1.5), np.pi * 25 * 12),
])
def test_convex_hulls_closed_outward_exact_volume(mesh, volume):
    mesh.check_closed()
    assert mesh.enclosed_volume == pytest.approx(volume, rel=1e-12)
    # convex hull about its axis: every normal points away from the centre
    assert np.all(_convex_outward(mesh, np.array([0.0, 0.0, -0.5])) > 0)
    assert facing_panels(mesh).size == 0


def test_wigley_closed_and_has_waterline_vertices():
    mesh = hulls.wigley(panel_size=3.0, draft_divisions=6)
    mesh.check_closed()
    assert facing_panels(mesh).size == 0
    assert np.any(mesh.vertices[:, 2] == 0.0)
    assert mesh.vertices[:, 2].max() == pytest.approx(3.0)  # default freeboard reaches the deck
    # stem and keel: both sides meet on y = 0
    assert np.abs(mesh.vertices[np.isclose(np.abs(mesh.vertices[:, 0]), 34.5), 1]).max() < 1e-12


def test_winding_number_inside_outside():
    mesh = hulls.box(4.0, 2.0, 1.0, freeboard=1.0)
    w = winding_numbers(mesh, [[0.0, 0.0, 0.0], [0.0, 0.0, 5.0], [1.9, 0.9, -0.9]])
    np.testing.assert_allclose(w, [1.0, 0.0, 1.0], atol=1e-9)


def test_facing_panels_detected_on_separately_meshed_components():
    """The thesis's first semisub mesh: column and pontoon as two closed
    volumes touching; the 4×4 column foot and the pontoon top under it face."""
    pontoon = hulls.box(10.0, 10.0, 4.0, freeboard=2.0, panel_size=1.0).translated([0, 0, -2.0])
    column = hulls.box(4.0, 4.0, 2.0, freeboard=2.0, panel_size=1.0).translated([0, 0, 2.0])
    joined = Mesh(np.vstack([pontoon.vertices, column.vertices]),
                  np.vstack([pontoon.faces, column.faces + len(pontoon.vertices)]))
    joined.check_closed()  # each part is closed: only the facing check can catch this
    found = facing_panels(joined)
    assert found.size == 2 * 16
    np.testing.assert_allclose(joined.centroids[found, 2], 0.0, atol=1e-12)


def test_semisub_one_closed_surface_without_facing_panels(semi):
    semi.check_closed()
    assert facing_panels(semi).size == 0


def test_semisub_waterplane_and_volume(semi):
    """Six area-preserving columns pierce the surface: A_wp = π(3·5² + 3·2.5²)
    exactly; above z = 0 there are only the columns (freeboard 8 m)."""
    hs = hydrostatics(semi)
    a_wp = np.pi * (3 * 5.0 ** 2 + 3 * 2.5 ** 2)
    assert hs.waterplane_area == pytest.approx(a_wp, rel=1e-10)
    assert hs.volume == pytest.approx(semi.enclosed_volume - a_wp * 8.0, rel=1e-10)
    # three-fold symmetry about the z axis puts B on it
    assert np.abs(hs.centre_of_buoyancy[:2]).max() < 1e-9 * 35.0


def test_semisub_four_corners_without_mid_columns():
    mesh = semisub(n_corners=4, mid_column_radius=None, panel_size=6.0)
    assert facing_panels(mesh).size == 0
    assert hydrostatics(mesh).waterplane_area == pytest.approx(4 * np.pi * 25.0, rel=1e-10)


@pytest.mark.parametrize("call, word", [
    (lambda: hulls.box(-1.0, 2.0, 1.0), "length"),
    (lambda: hulls.cylinder(5.0, float("nan")), "draft"),
    (lambda: hulls.wigley(beam=0.0), "beam"),
    (lambda: semisub(corner_column_radius=7.0), "column"),
    (lambda: semisub(pontoon_height=20.0), "pontoon_height"),
    (lambda: Mesh([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]], [[0, 1, 2]]), "NaN"),
    (lambda: Mesh([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]]), "degenerate"),
    (lambda: Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 5]]), "out of range"),
])
def test_bad_input_named(call, word):
    with pytest.raises(ValueError, match=word):
        call()


def test_open_and_inverted_meshes_rejected():
    box = hulls.box(4.0, 2.0, 1.0, freeboard=1.0)
    with pytest.raises(MeshError, match="watertight"):
        Mesh(box.vertices, box.faces[1:]).check_closed()
    with pytest.raises(MeshError, match="into the hull"):
        box.flipped().check_closed()
    mixed = np.array(box.faces)
    mixed[0] = box.flipped().faces[0]
    with pytest.raises(MeshError, match="oriented"):
        Mesh(box.vertices, mixed).check_closed()


# ---------------------------------------------------------------- file import
def _write_gdf(path, mesh, half=False):
    faces = mesh.faces[mesh.centroids[:, 1] > 0] if half else mesh.faces
    lines = ["box", "1.0 9.81", f"0 {int(half)}", str(len(faces))]
    lines += [" ".join(f"{c:.12g}" for c in mesh.vertices[i]) for f in faces for i in f]
    path.write_text("\n".join(lines) + "\n")


def _write_nemoh(path, mesh):
    lines = ["2 0"] + [f"{i + 1} " + " ".join(f"{c:.12g}" for c in v) for i, v in enumerate(mesh.vertices)]
    lines += ["0 0. 0. 0."] + [" ".join(str(i + 1) for i in f) for f in mesh.faces] + ["0 0 0 0"]
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def box_mesh():
    return hulls.box(6.0, 3.0, 1.5, freeboard=1.0, panel_size=0.75)


def test_import_gdf_nemoh_and_half_gdf(tmp_path, box_mesh):
    _write_gdf(tmp_path / "full.gdf", box_mesh)
    _write_gdf(tmp_path / "half.gdf", box_mesh, half=True)
    _write_nemoh(tmp_path / "hull.dat", box_mesh)
    for name in ("full.gdf", "half.gdf", "hull.dat"):
        m = load_mesh(tmp_path / name)
        assert len(m.faces) == len(box_mesh.faces)
        assert m.enclosed_volume == pytest.approx(6.0 * 3.0 * 2.5, rel=1e-9)


def test_import_agrees_with_capytaine_reader(tmp_path, box_mesh):
    """Our format reading matches capytaine's reader on the same files."""
    _write_gdf(tmp_path / "hull.gdf", box_mesh)
    _write_nemoh(tmp_path / "hull.dat", box_mesh)
    for name, fmt in (("hull.gdf", "gdf"), ("hull.dat", "nemoh")):
        theirs = cpt.load_mesh(str(tmp_path / name), file_format=fmt)
        ours = load_mesh(tmp_path / name)
        assert theirs.nb_faces == len(ours.faces)
        assert np.sum(theirs.faces_areas) == pytest.approx(ours.areas.sum(), rel=1e-9)
        np.testing.assert_allclose(np.sort(theirs.faces_normals[:, 2]), np.sort(ours.normals[:, 2]), atol=1e-9)


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # meshio probes ASCII STL as binary
def test_import_stl_via_meshio(tmp_path, box_mesh):
    tri = box_mesh.triangles()
    # STL repeats the vertices of every facet: the loader must weld them
    meshio.write_points_cells(tmp_path / "hull.stl", box_mesh.vertices[tri].reshape(-1, 3),
                              [("triangle", np.arange(3 * len(tri)).reshape(-1, 3))], binary=False)
    m = load_mesh(tmp_path / "hull.stl")
    assert m.enclosed_volume == pytest.approx(6.0 * 3.0 * 2.5, rel=1e-6)
    meshio.write_points_cells(tmp_path / "open.stl", box_mesh.vertices, [("triangle", tri[2:])], binary=False)
    with pytest.raises(MeshError, match="open.stl.*watertight"):
        load_mesh(tmp_path / "open.stl")
    with pytest.raises(FileNotFoundError):
        load_mesh(tmp_path / "missing.gdf")


def _triangle_set(mesh, mirror=None):
    """The mesh's triangles as a set of (sorted) vertex-coordinate triples, rounded to
    1e-9 m, mirrored in the plane normal to axis ``mirror`` (None: as they are)."""
    flip = np.ones(3)
    if mirror is not None:
        flip[mirror] = -1.0
    return {tuple(sorted(map(tuple, np.round(tri, 9) + 0.0))) for tri in mesh.vertices[mesh.triangles()] * flip}


@pytest.mark.parametrize("make", [lambda: hulls.wigley(), lambda: hulls.box(12.0, 5.0, 1.25, panel_size=1.0),
                                  lambda: hulls.cylinder(5.0, 10.0, panel_size=0.8)], ids=["wigley", "box", "cylinder"])
def test_parametric_triangulation_is_mirror_symmetric(make):
    """Every triangle the force integrals use has its mirror images in y = 0 and x = 0,
    so a symmetric hull in head seas gets no roll moment from its discretisation (an
    asymmetric quad split once seeded parametric roll in head seas)."""
    mesh = make()
    assert _triangle_set(mesh, mirror=1) == _triangle_set(mesh)
    assert _triangle_set(mesh, mirror=0) == _triangle_set(mesh)
