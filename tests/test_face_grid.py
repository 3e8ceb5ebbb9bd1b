"""The face index and the lean object (issue 19): every face that meets a box of the hand
is found, against a brute-force clip of every face; the surface under the pads is the same
through the index as from all faces; the loader's own watertight test, volume, centre of
mass and longest edge against trimesh's and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from wrenchspace.face_grid import FaceGrid
from wrenchspace.grasps import ParallelJawGrasp
from wrenchspace.objects import GraspableObject
from wrenchspace.patch import clip_below, footprint_surface


def _meets(tris: np.ndarray, R: np.ndarray, c: np.ndarray, lo, hi) -> np.ndarray:
    """Brute force, written apart from the index: each face moved into the box's frame and
    clipped against the box's six planes (Sutherland-Hodgman through ``clip_below``); a
    face meets the box where a piece survives."""
    part = (tris - c) @ R
    src = np.arange(len(tris))
    for axis in range(3):
        for bound, sign in ((hi[axis], 1.0), (lo[axis], -1.0)):
            if np.isfinite(bound) and len(part):
                part, _, keep = clip_below(part, sign * (bound - part[:, :, axis]) + 1e-12)
                src = src[keep]
    return np.unique(src)


def _meshes() -> list[trimesh.Trimesh]:
    long_faces = trimesh.creation.cylinder(radius=0.01, height=0.2, sections=24)
    blob = trimesh.creation.icosphere(4, radius=0.03)
    blob.vertices *= [1.0, 0.6, 1.7]
    return [long_faces, blob, trimesh.creation.box([0.05, 0.02, 0.08]).subdivide().subdivide()]


@pytest.mark.parametrize("mesh", _meshes(), ids=["cylinder", "ellipsoid", "box"])
def test_near_box_holds_every_face_that_meets_the_box(mesh):
    tris = np.asarray(mesh.triangles, dtype=float)
    grid = FaceGrid(tris)
    rng = np.random.default_rng(7)
    found = cut = 0
    for R in Rotation.random(40, random_state=3).as_matrix():
        c = rng.uniform(-0.03, 0.03, 3)
        half = rng.uniform(0.002, 0.03, 3)
        lo, hi = -half, half
        if rng.random() < 0.5:  # the pads' footprint: open along the closing axis
            lo[0], hi[0] = -np.inf, np.inf
        got = grid.near_box(R, c, lo, hi)
        want = _meets(tris, R, c, lo, hi)
        assert np.all(np.diff(got) > 0)  # increasing: the exact tests keep mesh order
        assert np.isin(want, got).all(), "a face that meets the box was left out"
        found += len(want)
        cut += len(tris) - len(got)
    # The boxes reach faces and the index leaves some out: the test reaches both cases.
    assert found > 0 and cut > 0


def test_near_box_on_a_box_face_edge():
    # Faces lying exactly on a bound of the box (a cube's face at x = 0.02 against a box
    # ending there) count as meeting it: rounding in the frame change must not drop them.
    tris = np.asarray(trimesh.creation.box([0.04] * 3).triangles, dtype=float)
    grid = FaceGrid(tris)
    R = Rotation.from_euler("z", 90, degrees=True).as_matrix()
    got = grid.near_box(R, np.zeros(3), [0.02, -1, -1], [1, 1, 1])  # local x = world y
    want = _meets(tris, R, np.zeros(3), [0.02, -1, -1], [1, 1, 1])
    assert len(want) >= 2 and np.isin(want, got).all()


def test_empty_mesh_and_empty_answer():
    grid = FaceGrid(np.zeros((0, 3, 3)))
    assert grid.n_cells == 0
    assert len(grid.near_box(np.eye(3), np.zeros(3), [-1, -1, -1], [1, 1, 1])) == 0
    tris = np.asarray(trimesh.creation.box([0.04] * 3).triangles, dtype=float)
    far = FaceGrid(tris).near_box(np.eye(3), np.array([1.0, 0, 0]), [-0.01] * 3, [0.01] * 3)
    assert len(far) == 0


def test_footprint_surface_through_the_index_equals_all_faces():
    mesh = trimesh.creation.icosphere(5, radius=0.02)
    obj = GraspableObject.from_mesh(mesh, mass=0.1)
    assert obj.face_grid.n_cells > 50  # a grid of many cells, not one bin of everything
    grasp = ParallelJawGrasp([0.003, -0.002, 0.001], [1, 1, 0.3], [0, 0.2, 1])
    y, z = (-0.01, 0.01), (-0.008, 0.008)
    local, src = footprint_surface(obj, grasp, y, z)
    every, every_src = footprint_surface(obj, grasp, y, z, np.arange(len(obj.faces)))
    np.testing.assert_array_equal(src, every_src)
    np.testing.assert_array_equal(local, every)
    assert 0 < len(np.unique(src)) < len(obj.faces) / 2


def _flipped(mesh: trimesh.Trimesh, face: int) -> trimesh.Trimesh:
    faces = mesh.faces.copy()
    faces[face] = faces[face, ::-1]
    return trimesh.Trimesh(mesh.vertices, faces, process=False)


@pytest.mark.parametrize(
    "case",
    ["closed", "one face flipped", "soup", "open", "degenerate face", "face twice"],
)
def test_closed_and_consistent_agrees_with_trimesh(case):
    # The loader's quick test against trimesh's own edge groups: a mesh passes exactly
    # when trimesh calls it watertight with consistent winding.
    from wrenchspace.objects import _closed_and_consistent

    m = trimesh.creation.icosphere(2)
    if case == "one face flipped":
        m = _flipped(m, 7)
    elif case == "soup":
        m = trimesh.Trimesh(m.triangles.reshape(-1, 3), np.arange(3 * len(m.faces)).reshape(-1, 3),
                            process=False)  # fmt: skip
    elif case == "open":
        m = trimesh.Trimesh(m.vertices, m.faces[1:], process=False)
    elif case == "degenerate face":
        f = m.faces.copy()
        f[0, 1] = f[0, 0]
        m = trimesh.Trimesh(m.vertices, f, process=False)
    elif case == "face twice":
        m = trimesh.Trimesh(m.vertices, np.vstack([m.faces, m.faces[:1]]), process=False)
    expected = bool(m.is_watertight and m.is_winding_consistent)
    assert _closed_and_consistent(m.faces) == expected
    assert expected == (case == "closed")


def test_solid_properties_against_trimesh_and_a_closed_form():
    from wrenchspace.objects import solid_properties

    # A box 20 x 40 x 60 mm centred at (1, 2, 3) m, far from the origin: volume 4.8e-5 m^3.
    box = trimesh.creation.box([0.02, 0.04, 0.06])
    box.apply_translation([1.0, 2.0, 3.0])
    vol, com = solid_properties(box.vertices, box.faces)
    assert vol == pytest.approx(0.02 * 0.04 * 0.06, rel=1e-12)
    np.testing.assert_allclose(com, [1.0, 2.0, 3.0], atol=1e-12)
    # An irregular closed mesh, in blocks smaller than the mesh: trimesh's mass properties.
    blob = trimesh.creation.icosphere(3, radius=0.05)
    blob.vertices = blob.vertices * [1.0, 0.5, 1.5] + blob.vertices[:, :1] ** 2
    import wrenchspace.objects as objects

    block, objects._BLOCK = objects._BLOCK, 100
    try:
        vol, com = solid_properties(blob.vertices, blob.faces)
    finally:
        objects._BLOCK = block
    assert vol == pytest.approx(blob.volume, rel=1e-12)
    np.testing.assert_allclose(com, blob.center_mass, atol=1e-14)
    inverted = blob.copy()
    inverted.invert()
    assert solid_properties(inverted.vertices, inverted.faces)[0] == pytest.approx(-vol)


def test_max_edge_is_the_longest_edge():
    mesh = trimesh.creation.cylinder(radius=0.01, height=0.2, sections=24)
    obj = GraspableObject.from_mesh(mesh, mass=0.1)
    assert obj.max_edge == pytest.approx(float(obj.mesh.edges_unique_length.max()), rel=1e-15)


def test_the_callers_mesh_is_left_alone_unless_copy_is_false():
    # An inward-facing closed mesh is inverted by the loader: on a copy by default.
    mesh = trimesh.creation.box([0.02, 0.03, 0.04])
    mesh.invert()
    before = mesh.faces.copy()
    obj = GraspableObject.from_mesh(mesh, mass=0.1)
    np.testing.assert_array_equal(mesh.faces, before)
    assert obj.mesh.volume > 0 and mesh.volume < 0
    lean = GraspableObject.from_mesh(mesh, mass=0.1, copy=False)
    assert lean.mesh.volume == pytest.approx(obj.mesh.volume)
    np.testing.assert_allclose(lean.com, [0, 0, 0], atol=1e-15)


def test_a_mesh_with_a_point_at_infinity_or_nan_is_refused_by_name():
    from wrenchspace.errors import InvalidInputError

    box = trimesh.creation.box([0.04] * 3)
    for value in (np.nan, np.inf):
        v = box.vertices.copy()
        v[3, 1] = value
        bad = trimesh.Trimesh(v, box.faces, process=False)
        with pytest.raises(InvalidInputError, match="part: vertex 3 is not a finite point"):
            GraspableObject.from_mesh(bad, mass=0.1, name="part")
