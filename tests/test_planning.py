"""Antipodal sampling, collisions, stable poses, planning and the bundled objects."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

import wrenchspace as ws
from conftest import nested_close
from wrenchspace.bundled import bundled, bundled_names
from wrenchspace.planning import Plan, axis_angle, plan_grasps, suppress
from wrenchspace.robust import NOMINAL
from wrenchspace.sampling import (
    _vertices_inside,
    antipodal_grasps,
    collides_with_object,
    collides_with_table,
    gripper_corners,
)


def _surface_hits(obj, g):
    """Where the closing line leaves the object on each side, and the outward normals
    there (rays from the centre; the test objects are convex)."""
    d = np.stack([-g.axis, g.axis])
    loc, ray, tri = obj.mesh.ray.intersects_location(np.stack([g.center] * 2), d)
    out = {}
    for lo, r, t in zip(loc, ray, tri, strict=True):
        dist = np.linalg.norm(lo - g.center)
        if r not in out or dist > out[r][0]:
            out[r] = (dist, lo, obj.face_normals[t])
    return out[0], out[1]


@pytest.mark.parametrize(
    "mesh", [trimesh.creation.icosphere(3, 0.015), trimesh.creation.box([0.03, 0.02, 0.04])]
)
def test_sampled_grasps_are_antipodal_and_fit(mesh):
    obj = ws.GraspableObject.from_mesh(mesh, mass=0.1, mu=0.4)
    grasps = antipodal_grasps(obj, ws.YUMI, 40, rng=0)
    assert len(grasps) == 40
    cos_alpha = np.cos(np.arctan(0.4))
    for g in grasps:
        (_, p, n0), (_, q, n1) = _surface_hits(obj, g)
        # Each jaw's closing direction lies in the friction cone of the inward normal.
        assert g.axis @ -n0 >= cos_alpha - 1e-9
        assert -g.axis @ -n1 >= cos_alpha - 1e-9
        assert np.linalg.norm(q - p) <= ws.YUMI.max_opening
        assert not collides_with_object(obj, g, ws.YUMI)


def test_vertex_prefilter_agrees_with_the_boolean(rng):
    obj = bundled("mug")
    grasps = [
        ws.ParallelJawGrasp(rng.uniform(-0.03, 0.05, 3), rng.normal(size=3), rng.normal(size=3))
        for _ in range(60)
    ]
    inside = _vertices_inside(obj, grasps, ws.YUMI)
    exact = np.array([collides_with_object(obj, g, ws.YUMI) for g in grasps])
    assert np.all(exact[inside])  # a vertex inside is a collision
    assert inside.any() and (~exact).any()


def test_table_check_uses_the_gripper_corners():
    obj = ws.GraspableObject.from_mesh(trimesh.creation.box([0.03] * 3), mass=0.1)
    pose = obj.stable_poses()[0][0]
    grasps = [
        ws.ParallelJawGrasp([0, 0, 0], pose[:3, :3].T @ [1, 0, 0], pose[:3, :3].T @ [0, 0, -1]),
        ws.ParallelJawGrasp([0, 0, 0], pose[:3, :3].T @ [1, 0, 0], pose[:3, :3].T @ [0, 0, 1]),
    ]
    hit = collides_with_table(grasps, ws.YUMI, pose)
    # From above the palm is over the box; from below it is under the table.
    assert list(hit) == [False, True]
    z = gripper_corners(grasps, ws.YUMI) @ pose[2, :3] + pose[2, 3]
    assert z[0].min() > 0 > z[1].min()


def test_stable_poses_of_regular_solids():
    # REFERENCES.md: a regular icosahedron has 20 stable poses of probability 0.05 each.
    ico = ws.GraspableObject.from_mesh(trimesh.creation.icosahedron(), mass=1.0)
    T, prob = ico.stable_poses()
    assert len(prob) == 20
    np.testing.assert_allclose(prob, 0.05, atol=1e-9)
    cube = ws.GraspableObject.from_mesh(trimesh.creation.box([1, 1, 1]), mass=1.0)
    T, prob = cube.stable_poses(max_poses=3)
    assert len(prob) == 3
    np.testing.assert_allclose(prob, 1 / 6, atol=1e-9)
    for t in T:  # resting on the table: lowest vertex at z = 0
        z = cube.mesh.vertices @ t[2, :3] + t[2, 3]
        assert z.min() == pytest.approx(0.0, abs=1e-9)


def test_suppression_keeps_apart_and_breaks_ties_with_the_seed():
    g = [
        ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0]),
        ws.ParallelJawGrasp([0.001, 0, 0], [1, 0.05, 0]),  # near the first
        ws.ParallelJawGrasp([0.02, 0, 0], [1, 0, 0]),  # far in position
        ws.ParallelJawGrasp([0, 0, 0], [0, 1, 0]),  # far in angle
    ]
    scores = np.array([0.9, 1.0, 0.5, 0.5])
    kept = suppress(g, scores, 3, 0.005, np.radians(20), 0)
    assert kept[0] == 1 and 0 not in kept and set(kept) == {1, 2, 3}
    ties = [suppress(g, np.ones(4), 1, 0.0, 0.0, seed)[0] for seed in range(20)]
    assert len(set(ties)) > 1  # the seed decides ties ...
    assert ties == [suppress(g, np.ones(4), 1, 0.0, 0.0, s)[0] for s in range(20)]  # ... alone
    assert axis_angle(np.array([1.0, 0, 0]), np.array([-1.0, 0, 0])) == 0.0


def test_plan_is_reproducible_and_respects_suppression():
    obj = bundled("vase")
    kw = {"poses": 2, "top": 3, "candidates": 40, "robust": 3, "rng": 5}
    a = plan_grasps(obj, ws.YUMI, ["point", "6dfc"], **kw)
    b = plan_grasps(obj, ws.YUMI, ["point", "6dfc"], **kw)
    assert a.to_dict() == b.to_dict()
    # A plan read back from its dict (the store, --json) is a Plan with the same grasps.
    back = Plan.from_dict(json.loads(json.dumps(a.to_dict())))
    assert nested_close(back.to_dict(), a.to_dict()) and back.q.shape == (2, 2, 0)
    pg, pb = a.poses[0].grasps["6dfc"][0], back.poses[0].grasps["6dfc"][0]
    assert type(pb.grasp) is type(pg.grasp) and np.array_equal(pb.grasp.axis, pg.grasp.axis)
    # a suction plan that has grasps whatever the machine's rounding: a light cube, whose
    # flat faces seal away from their edges, and twenty targets (six or eight on the vase
    # or the bottle held or not with OpenBLAS's kernel choice, which moves a candidate
    # across the table-clearance threshold; here 6-8 of 20 hold with either kernel)
    cube = ws.GraspableObject.from_mesh(trimesh.creation.box([0.06] * 3), mass=0.01)
    cup = plan_grasps(cube, ws.BELLOWS_20MM, "ring", poses=1, candidates=20, robust=1, rng=1)
    again = Plan.from_dict(cup.to_dict())
    assert isinstance(again.poses[0].grasps["ring"][0].grasp, ws.SuctionGrasp)
    assert nested_close(again.to_dict(), cup.to_dict())
    with pytest.raises(ws.InvalidInputError, match="not a plan"):
        Plan.from_dict({"object": "x"})
    for pose in a.poses:
        for grasps in pose.grasps.values():
            assert len(grasps) <= 3
            assert [x.q for x in grasps] == sorted((x.q for x in grasps), reverse=True)
            for i, x in enumerate(grasps):
                for y in grasps[:i]:
                    near = np.linalg.norm(x.grasp.center - y.grasp.center) < 0.005
                    assert not (near and axis_angle(x.grasp.axis, y.grasp.axis) < np.radians(20))
            # No planned grasp reaches through the table in its pose.
            if grasps:
                assert not collides_with_table(
                    [x.grasp for x in grasps], ws.YUMI, pose.transform
                ).any()


def test_plan_nominal_on_a_box():
    obj = ws.GraspableObject.from_mesh(trimesh.creation.box([0.03] * 3), mass=0.1, mu=0.8)
    # About 1 in 11 antipodal candidates on a cube keeps the open gripper above the table
    # of a resting pose (36 of 400 over 20 seeds): 80 leave none with probability 5e-4.
    plan = plan_grasps(obj, ws.YUMI, "6dfc", poses=1, candidates=80, robust=1, uncertainty=NOMINAL)
    assert plan.poses[0].candidates > 0
    best = plan.poses[0].grasps["6dfc"]
    assert best and best[0].q == 1.0


@pytest.mark.parametrize("name", bundled_names())
def test_bundled_objects(name):
    obj = bundled(name)
    assert obj.mesh.is_watertight and obj.mass > 0
    size = obj.mesh.extents
    assert 0.02 < size.max() < 0.1  # a few centimetres
    assert obj.mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-9)  # base on z = 0


def test_sampler_in_a_stable_pose_keeps_above_the_table():
    obj = bundled("bottle")
    T, _ = obj.stable_poses(max_poses=2)
    for pose in T:
        grasps = antipodal_grasps(obj, ws.YUMI, 20, rng=1, pose=pose)
        assert grasps
        z = gripper_corners(grasps, ws.YUMI) @ pose[2, :3] + pose[2, 3]
        assert z.min() >= 0.001  # the clearance


def test_contacts_are_reused_when_only_the_weight_varies():
    from wrenchspace.robust import Uncertainty, perturbed_samples, reliability, sample_stream

    obj = ws.GraspableObject.from_mesh(trimesh.creation.box([0.03] * 3), mass=1.5, mu=0.5)
    g = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
    u = Uncertainty(sigma_r=0.0, sigma_mass=0.4, sigma_com=0.004)
    r = reliability(obj, g, ws.YUMI, "point", uncertainty=u, n=30, rng=0)
    assert 0.0 < r.q[0, 0] < 1.0  # heavier or off-centre samples slip
    # Rebuilt for every sample (mass and COM only move the weight), the same answers.
    held = [
        ws.resists_gravity(
            ws.GraspableObject(obj.mesh, s.mass, s.com, obj.mu), s.grasp, ws.YUMI, "point"
        ).resists
        for s in perturbed_samples(obj, g, u, 30, sample_stream(0))
    ]
    np.testing.assert_array_equal(held, r.held[0, 0])


def test_stable_poses_of_a_faceted_cylinder_merge_into_families():
    # A 48-sided prism (adjacent sides 7.5 degrees apart) rests on an end or on its side;
    # the side family's probability is the sum over the 48 side faces (counted unmerged).
    prism = ws.GraspableObject.from_mesh(
        trimesh.creation.cylinder(radius=0.02, height=0.09, sections=48), mass=0.1
    )
    T0, p0 = prism.stable_poses(merge_angle=0.0)
    down0 = -T0[:, 2, :3]
    side = np.abs(down0[:, 2]) < 0.1
    assert len(p0) == 50 and side.sum() == 48
    T, p = prism.stable_poses()
    down = -T[:, 2, :3]
    assert len(p) == 3 and p.sum() == pytest.approx(1.0)
    lying = np.abs(down[:, 2]) < 0.1
    assert lying.sum() == 1
    assert p[lying][0] == pytest.approx(p0[side].sum(), abs=1e-12)
    assert p[0] == p.max() and np.abs(down[0, 2]) < 0.1  # most probable: on its side
    # the families' transforms still put the prism on the table
    for t in T:
        z = prism.mesh.vertices @ t[2, :3] + t[2, 3]
        assert z.min() == pytest.approx(0.0, abs=1e-9)


def test_a_centred_pinch_outranks_a_corner_grasp_once_settled():
    # A 6 mm plate pinched across its thickness, robust to 3 mm and 1.7 deg: a centred
    # pinch holds in every sample once the plate settles flat in the pads (rotations only
    # tilt it), while a corner grasp with a quarter of each pad on the plate holds less
    # (its weight acts 28 mm from the pads; some samples put the palm on it). Judged at the
    # commanded pose instead, every tilted sample of the centred pinch fails and the
    # corner grasp ranks first, the planner's old preference for edges and corners.
    from wrenchspace.robust import reliability

    plate = ws.GraspableObject.from_mesh(trimesh.creation.box([0.04, 0.04, 0.006]))
    centred = ws.ParallelJawGrasp([0, 0, 0], [0, 0, 1], [1, 0, 0])
    corner = ws.ParallelJawGrasp([0.02, 0.02, 0], [0, 0, 1], [1, 0, 0])
    q = {
        (name, settle): reliability(plate, g, ws.YUMI, "6dfc", n=20, rng=0, settle=settle).q[0, 0]
        for name, g in (("centred", centred), ("corner", corner))
        for settle in ("quasi-static", "none")
    }
    assert q["centred", "quasi-static"] == 1.0 > q["corner", "quasi-static"]
    assert q["centred", "none"] < q["corner", "none"]


def test_every_probable_pose_gets_candidates_of_its_own():
    # Candidates are shared out over the poses in proportion to their probability (a
    # quarter of an equal share at least) and sampled clear of each pose's table, so the
    # mug's two poses of probability 0.34 both get grasps (drawn once for all poses and
    # filtered by the table, the demo showed none in one of them).
    from wrenchspace.planning import pose_counts

    np.testing.assert_array_equal(pose_counts(100, np.array([0.6, 0.3, 0.1])), [60, 30, 10])
    np.testing.assert_array_equal(pose_counts(100, np.array([0.97, 0.02, 0.01])), [97, 8, 8])
    mug = bundled("mug")
    plan = ws.plan_grasps(mug, ws.YUMI, "point", candidates=40, robust=2, top=2)
    for pose in plan.poses:
        if pose.probability > 0.05:
            assert pose.candidates > 0 and pose.grasps["point"], pose.index
    # every candidate is judged in its own pose only, and is clear of that table
    owner = np.argmax(np.isfinite(plan.q[0]), axis=0)
    assert np.all(np.isfinite(plan.q[0]).sum(axis=0) == 1)
    for k, pose in enumerate(plan.poses):
        mine = [c for c, o in zip(plan.candidates, owner, strict=True) if o == k]
        assert len(mine) == pose.candidates
        assert not collides_with_table(mine, ws.YUMI, pose.transform).any()


def test_plans_as_data_put_the_pads_on_the_object(tmp_path, capsys):
    # plan --out plans.json / .csv: each row's settled 4x4 pose, applied to the gripper's
    # pad faces (at -+ width / 2 along the closing axis, x), puts both on the object's
    # surface (within the pads' compression); the table-frame pose is the stable pose
    # times the object-frame one.
    import csv
    import json

    import trimesh

    from wrenchspace import cli

    argv = ["plan", "--object", "vase", "--candidates", "12", "--robust", "1", "--poses", "2",
            "--top", "2", "--quiet"]  # fmt: skip
    assert cli.main([*argv, "--out", str(tmp_path / "plans.json")]) == 0
    rows = json.loads((tmp_path / "plans.json").read_text())
    assert rows and {r["model"] for r in rows} == {"6dfc"}
    vase = bundled("vase")
    T, _ = vase.stable_poses(max_poses=2)
    half_w, half_h = ws.YUMI.pad_width / 2, ws.YUMI.pad_height / 2
    yy, zz = np.meshgrid(np.linspace(-half_w, half_w, 9), np.linspace(-half_h, half_h, 9))
    ones = np.ones(yy.size)
    for r in rows:
        To, Tt = np.asarray(r["T_object"]), np.asarray(r["T_table"])
        np.testing.assert_allclose(Tt, T[r["pose"]] @ To, atol=1e-12)
        np.testing.assert_allclose(To[:3, 3], r["center"], atol=1e-12)
        np.testing.assert_allclose(To[:3, 0], r["axis"], atol=1e-12)
        Ts = np.asarray(r["T_settled"])
        assert r["pad_face_1"] - r["pad_face_0"] == pytest.approx(r["width"], abs=1e-12)
        for x in (r["pad_face_0"], r["pad_face_1"]):
            # the pad face (a grid over it, settled hand frame) presses into the object
            # somewhere and nowhere deeper than the pads' compression: a point of the face
            # inside the object is no farther from the surface than its depth along the
            # closing axis. (Its centre need not touch: on a concave surface a saturated
            # pad presses with its rim.)
            pts = np.column_stack([np.full(yy.size, x), yy.ravel(), zz.ravel(), ones])
            depth = trimesh.proximity.signed_distance(vase.mesh, (pts @ Ts.T)[:, :3])
            assert -1e-4 < depth.max() <= ws.YUMI.max_depth + 1e-6, depth.max()
    assert cli.main([*argv, "--out", str(tmp_path / "plans.csv")]) == 0
    with (tmp_path / "plans.csv").open() as f:
        table = list(csv.DictReader(f))
    assert len(table) == len(rows) and float(table[0]["T_table_33"]) == 1.0
    assert float(table[0]["T_settled_03"]) == pytest.approx(rows[0]["T_settled"][0][3])
    # a plan judged at the commanded pose (--settle none) settles nowhere: T_settled is it
    assert cli.main([*argv, "--settle", "none", "--out", str(tmp_path / "fixed.json")]) == 0
    for r in json.loads((tmp_path / "fixed.json").read_text()):
        np.testing.assert_allclose(r["T_settled"], r["T_object"], atol=1e-12)
