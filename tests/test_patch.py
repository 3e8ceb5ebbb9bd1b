"""Contact patches: closed forms for flat, spherical, edge and vertex contacts; bad meshes;
invariance to vertex order and rigid motion."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from wrenchspace.errors import InvalidInputError, NoContactError
from wrenchspace.grasps import ParallelJawGrasp
from wrenchspace.grippers import YUMI, ParallelJawGripper
from wrenchspace.objects import GraspableObject, clean_mesh
from wrenchspace.patch import clip_below, contact_patches, pressed_area_integral

X = ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
K = YUMI.stiffness


def obj(mesh: trimesh.Trimesh, **kw) -> GraspableObject:
    return GraspableObject.from_mesh(mesh, mass=kw.pop("mass", 0.1), **kw)


def axial_force(p, grasp=X) -> float:
    return float(p.forces @ (p.normals @ grasp.closing_direction(p.jaw)))


def test_flat_face_uniform_pressure_closed_form():
    # A 40 mm cube pressed by 20 x 20 mm pads: the patch is the pad's footprint, the
    # pressure uniform, F / A, at depth F / (k A) (Winkler: p = E delta / t).
    patches = contact_patches(obj(trimesh.creation.box([0.04] * 3)), X, YUMI)
    A = YUMI.pad_width * YUMI.pad_height
    for p, side in zip(patches, (-1, 1), strict=True):
        assert p.area == pytest.approx(A, rel=1e-9)
        assert p.depth == pytest.approx(YUMI.max_force / (K * A), rel=1e-9)
        np.testing.assert_allclose(p.pressures, YUMI.max_force / A, rtol=1e-9)
        np.testing.assert_allclose(p.p, [side * 0.02, 0, 0], atol=1e-12)
        np.testing.assert_allclose(p.normal, [-side, 0, 0], atol=1e-12)
        np.testing.assert_allclose(p.normal_wrench, [0, 0, 1, 0, 0, 0], atol=1e-12)
        assert not p.saturated
        assert axial_force(p) == pytest.approx(YUMI.max_force, rel=1e-12)


def test_sphere_depth_matches_winkler_cap_integral():
    # Independent closed form: a sphere of radius R pressed by d carries
    # F = k * integral over the projected disc of (d - (R - sqrt(R^2 - rho^2))) 2 pi rho.
    R = 0.02
    patches = contact_patches(obj(trimesh.creation.icosphere(5, radius=R)), X, YUMI)

    def force(d):
        rho2 = 2 * R * d - d * d
        return K * (
            np.pi * rho2 * d - np.pi * R * rho2 + 2 * np.pi / 3 * (R**3 - (R * R - rho2) ** 1.5)
        )

    d = brentq(lambda d: force(d) - YUMI.max_force, 1e-9, YUMI.max_depth)
    for p in patches:
        assert p.depth == pytest.approx(d, rel=0.01)  # faceting of the icosphere
        assert p.area == pytest.approx(2 * np.pi * R * d, rel=0.03)  # cap area
        assert axial_force(p) == pytest.approx(YUMI.max_force, rel=1e-12)
        assert p.normal_wrench[2] == pytest.approx(1.0, abs=1e-9)  # symmetric cap


def test_patch_wraps_around_an_edge_like_a_wedge():
    # Cube turned 45 degrees about z: each pad presses an edge, and the patch covers both
    # faces at 45 degrees. Balance along the axis: sum f_t cos 45 = F.
    box = trimesh.creation.box([0.03] * 3)
    box.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 4, [0, 0, 1]))
    for p in contact_patches(obj(box), X, YUMI):
        cos = np.abs(p.normals[:, 0])
        np.testing.assert_allclose(cos, np.sqrt(0.5), atol=1e-9)
        assert len(np.unique(np.round(p.normals, 9), axis=0)) == 2
        assert p.forces.sum() == pytest.approx(np.sqrt(2) * YUMI.max_force, rel=1e-9)
        np.testing.assert_allclose(p.normal_wrench[[0, 1, 3, 4, 5]], 0, atol=1e-9)


def test_vertex_contact_three_faces():
    # A corner pointing at each jaw: three faces with cos = 1/sqrt(3), so sum f_t = sqrt(3) F.
    box = trimesh.creation.box([0.02] * 3)
    R, _ = Rotation.align_vectors([[1.0, 0, 0]], [np.ones(3) / np.sqrt(3)])
    T = np.eye(4)
    T[:3, :3] = R.as_matrix()
    box.apply_transform(T)
    for p in contact_patches(obj(box), X, YUMI):
        assert len(np.unique(np.round(p.normals, 9), axis=0)) == 3
        assert p.forces.sum() == pytest.approx(np.sqrt(3) * YUMI.max_force, rel=1e-9)
        assert abs(p.normal @ [1, 0, 0]) == pytest.approx(1.0, abs=1e-9)


def test_thin_plate_patches_face_their_jaws():
    # A 0.5 mm plate, thinner than the pad's 1.5 mm maximum depth: each patch holds only the
    # face towards its jaw.
    plate = trimesh.creation.box([0.0005, 0.04, 0.04])
    p0, p1 = contact_patches(obj(plate), X, YUMI)
    np.testing.assert_allclose(p0.normals, np.tile([1, 0, 0], (p0.n_triangles, 1)), atol=1e-12)
    np.testing.assert_allclose(p1.normals, np.tile([-1, 0, 0], (p1.n_triangles, 1)), atol=1e-12)
    assert p0.area == pytest.approx(4e-4) and p1.area == pytest.approx(4e-4)


def test_saturated_pad_is_reported_and_carries_the_force():
    soft = ParallelJawGripper(modulus=1e4, max_force=20.0)
    p0, _ = contact_patches(obj(trimesh.creation.icosphere(3, radius=0.02)), X, soft)
    assert p0.saturated and p0.depth == soft.max_depth
    assert p0.elastic_force < 20.0
    assert axial_force(p0) == pytest.approx(20.0)


def test_no_contact_and_too_wide():
    ball = obj(trimesh.creation.icosphere(3, radius=0.01))
    with pytest.raises(NoContactError, match="miss the object"):
        contact_patches(ball, ParallelJawGrasp([0, 0, 0.05], [1, 0, 0]), YUMI)
    big = obj(trimesh.creation.box([0.06, 0.06, 0.06]))
    with pytest.raises(NoContactError, match="does not fit between the open jaws"):
        contact_patches(big, X, YUMI)


def test_a_jaw_landing_on_a_boss_is_named_as_such():
    """A 30 mm cube with a 15 mm boss on its +x face spans 45 mm: it fits the 50 mm
    opening, but grasped at the cube's centre the open jaw 1 (at x = +25 mm) lands on the
    boss (issue 18: it was "does not fit"); centred on the span (x = 7.5 mm) it closes."""
    boss = trimesh.creation.cylinder(radius=0.004, height=0.017, sections=32)
    boss.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    boss.apply_translation([0.0225 - 0.001, 0, 0])
    solid = trimesh.boolean.union([trimesh.creation.box([0.03] * 3), boss], engine="manifold")
    part = obj(solid)
    at_cube = ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, -1])
    with pytest.raises(NoContactError, match=r"open jaw 1 would land on the object.*0\.045 m"):
        contact_patches(part, at_cube, YUMI)
    _, p1 = contact_patches(part, ParallelJawGrasp([0.0075, 0, 0], [1, 0, 0], [0, 0, -1]), YUMI)
    assert p1.area == pytest.approx(np.pi * 0.004**2, rel=0.02)  # jaw 1 on the boss's end


def test_meshes_are_repaired_or_refused():
    box = trimesh.creation.box([0.04] * 3)
    holed = trimesh.Trimesh(box.vertices, box.faces[1:], process=False)
    assert clean_mesh(holed).is_watertight
    inverted = box.copy()
    inverted.invert()
    ref = contact_patches(obj(box), X, YUMI)
    for p, q in zip(contact_patches(obj(inverted), X, YUMI), ref, strict=True):
        assert p.area == pytest.approx(q.area)
        np.testing.assert_allclose(p.normal, q.normal, atol=1e-12)
    tube = trimesh.creation.cylinder(radius=0.01, height=0.03, sections=32)
    open_tube = trimesh.Trimesh(tube.vertices, tube.faces[np.abs(tube.face_normals[:, 2]) < 0.5])
    with pytest.raises(InvalidInputError, match="not watertight"):
        clean_mesh(open_tube)


def _summary(patches):
    return np.concatenate(
        [np.r_[p.area, p.depth, p.p, p.normal, p.normal_wrench, p.forces.sum()] for p in patches]
    )


def test_patch_independent_of_vertex_and_face_order(rng):
    mesh = trimesh.creation.icosphere(4, radius=0.015)
    mesh.apply_transform(trimesh.transformations.scale_matrix(1.3, direction=[0, 1, 0]))
    g = ParallelJawGrasp([0.001, 0.002, 0.0], [1, 0.2, 0.1], [0, 0, 1])
    ref = _summary(contact_patches(obj(mesh), g, YUMI))
    perm_v = rng.permutation(len(mesh.vertices))
    inv = np.argsort(perm_v)
    faces = inv[mesh.faces][rng.permutation(len(mesh.faces))]
    faces = np.roll(faces, 1, axis=1)  # same winding, another first corner
    shuffled = trimesh.Trimesh(mesh.vertices[perm_v], faces, process=False)
    np.testing.assert_allclose(_summary(contact_patches(obj(shuffled), g, YUMI)), ref, atol=1e-9)


def test_patch_moves_with_object_and_grasp(rng):
    mesh = trimesh.creation.cylinder(radius=0.012, height=0.05, sections=64)
    g = ParallelJawGrasp([0, 0, 0.005], [1, 0, 0], [0, 1, 0])
    o = obj(mesh)
    R = Rotation.random(random_state=3).as_matrix()
    t = np.array([0.1, -0.2, 0.3])
    a = contact_patches(o, g, YUMI)
    b = contact_patches(o.transformed(R, t), g.transformed(R, t), YUMI)
    for p, q in zip(a, b, strict=True):
        assert q.area == pytest.approx(p.area, rel=1e-9)
        np.testing.assert_allclose(q.p, R @ p.p + t, atol=1e-9)
        np.testing.assert_allclose(q.R, R @ p.R, atol=1e-9)
        np.testing.assert_allclose(q.normal_wrench, p.normal_wrench, atol=1e-9)


def test_clip_and_pressed_integral_agree_with_brute_force(rng):
    # Brute force: Monte Carlo over each triangle of max(a, 0) and of the clipped area.
    tris = rng.normal(size=(20, 3, 3))
    a = rng.normal(size=(20, 3))
    closed, frac = pressed_area_integral(a)
    u = rng.random((200000, 2))
    u = np.where(u.sum(1, keepdims=True) > 1, 1 - u, u)
    bary = np.column_stack([1 - u.sum(1), u])
    mc = np.maximum(bary @ a.T, 0).mean(axis=0)
    np.testing.assert_allclose(closed, mc, atol=5e-3)
    np.testing.assert_allclose(frac, ((bary @ a.T) > 0).mean(axis=0), atol=5e-3)
    clipped, vals, src = clip_below(tris, a)
    area = lambda t: 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)  # noqa: E731
    integral = np.bincount(src, area(clipped) * vals.sum(1) / 3, minlength=20)
    np.testing.assert_allclose(integral, area(tris) * closed, rtol=1e-9, atol=1e-12)
    assert np.all(vals >= -1e-12)


@pytest.mark.parametrize("shape", ["sphere", "edge", "corner", "cylinder"])
def test_csg_and_clipping_give_the_same_patches(shape, rng):
    # Two independent routes to the patch: manifold3d's Boolean and numpy clipping.
    meshes = {
        "sphere": trimesh.creation.icosphere(3, radius=0.015),
        "edge": trimesh.creation.box([0.03] * 3),
        "corner": trimesh.creation.box([0.02, 0.025, 0.03]),
        "cylinder": trimesh.creation.cylinder(radius=0.01, height=0.04, sections=48),
    }
    o = obj(meshes[shape])
    for _ in range(8):
        axis, approach = rng.normal(size=(2, 3))
        g = ParallelJawGrasp(rng.normal(scale=0.002, size=3), axis, approach)
        try:
            a = contact_patches(o, g, YUMI, method="csg")
        except NoContactError:
            with pytest.raises(NoContactError):
                contact_patches(o, g, YUMI, method="clip")
            continue
        b = contact_patches(o, g, YUMI, method="clip")
        np.testing.assert_allclose(_summary(b), _summary(a), rtol=1e-7, atol=1e-10)


def test_pressing_several_grasps_at_once_equals_one_by_one():
    # press_many (one vectorised pass over all grasps' surfaces, one depth search over all
    # pads) against press per grasp, on a ball and three grasps of different widths.
    from wrenchspace.patch import pad_surface, press, press_many

    ball = obj(trimesh.creation.icosphere(3, radius=0.012))
    grasps = [ParallelJawGrasp([0, 0, dz], [1, 0, 0], [0, 0, 1]) for dz in (0.0, 0.004, 0.007)]
    parts, forces = [], np.array([20.0, 10.0, 5.0])
    for g in grasps:
        local, src, s0, s1 = pad_surface(ball, g, YUMI)
        parts.append((local, src, -ball.face_normals[src] @ g.rotation, s0, s1))
    req = np.concatenate([np.full(len(p[0]), k) for k, p in enumerate(parts)])
    many = press_many(
        np.concatenate([p[0] for p in parts]),
        np.concatenate([p[1] for p in parts]),
        np.concatenate([p[2] for p in parts]),
        req,
        np.array([p[3] for p in parts]),
        np.array([p[4] for p in parts]),
        YUMI,
        forces,
    )
    for (local, src, normals, s0, s1), f, m in zip(parts, forces, many, strict=True):
        one = press(local, src, normals, s0, s1, YUMI, f)
        # the same bits: each pad's sums run over its own triangles in their order,
        # whichever pads share the search and however long the others search
        np.testing.assert_array_equal(m.depth, one.depth)
        np.testing.assert_array_equal(m.wrench, one.wrench)
        assert m.force == f and len(m.forces) == len(one.forces)
