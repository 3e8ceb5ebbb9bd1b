"""Contacts JSON: parsing, errors that name the field, round trips (wrenchspace.io)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

import wrenchspace as ws
from wrenchspace import io

GOOD = {
    "com": [0, 0, 0],
    "torque_scale": None,
    "contacts": [
        {
            "position": [0, 0, -0.04],
            "normal": [0, 0, 2],
            "model": "soft_point",
            "mu": 0.5,
            "gamma": 0.004,
            "max_force": 10.0,
            "edges": 8,
            "tangent": [1, 0, 0],
        },
        {"position": [0, 0, 0.04], "normal": [0, 0, -1], "model": "point", "mu": 0.5},
    ],
}


def with_contact(**changes):
    data = json.loads(json.dumps(GOOD))
    data["contacts"][0].update(changes)
    return data


def test_parse_the_issue_example():
    f = io.parse_contacts(GOOD)
    c0, c1 = f.grasp.contacts
    np.testing.assert_allclose(c0.normal, [0, 0, 1])  # normalised on load
    assert isinstance(c0.model, ws.SoftPoint) and c0.model.max_force == 10.0
    assert isinstance(c1.model, ws.PointWithFriction) and c1.model.max_force == 1.0
    assert c1.model.edges == 8
    assert f.grasp.resolved_torque_scale == pytest.approx(25.0)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (with_contact(mu=-0.5), r"contacts\[0\]\.mu: must be > 0"),
        (with_contact(mu=float("nan")), r"contacts\[0\]\.mu: must be finite"),
        (with_contact(normal=[0, 0, 0]), r"contacts\[0\]\.normal: must be non-zero"),
        (with_contact(position=[0, 0]), r"contacts\[0\]\.position: expected 3 numbers"),
        (with_contact(model="sticky"), r"contacts\[0\]\.model: unknown model 'sticky'"),
        (with_contact(mu_=0.3), r"contacts\[0\]\.mu_: unknown field"),
        (with_contact(edges=2), r"contacts\[0\]\.edges: must be >= 3"),
        (with_contact(linearisation="cubic"), r"contacts\[0\]\.linearisation"),
        ({"contacts": []}, r"contacts: expected a non-empty list"),
        ({**GOOD, "com": [0, 0]}, r"com: expected 3 numbers"),
        ({**GOOD, "torque_scale": -1}, r"torque_scale: must be > 0"),
        ({**GOOD, "gravity": 1}, r"gravity: unknown top-level field"),
    ],
)
def test_bad_input_names_the_field(data, message):
    with pytest.raises(ws.InvalidInputError, match=message):
        io.parse_contacts(data)


def test_missing_required_field():
    data = with_contact()
    del data["contacts"][0]["gamma"]
    with pytest.raises(ws.InvalidInputError, match=r"contacts\[0\]\.gamma: missing"):
        io.parse_contacts(data)


def test_file_errors(tmp_path):
    with pytest.raises(ws.InvalidInputError, match="no such file"):
        io.read_contacts(tmp_path / "nope.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"contacts": [', encoding="utf-8")
    with pytest.raises(ws.InvalidInputError, match="invalid JSON at line 1"):
        io.read_contacts(bad)


def test_round_trip(tmp_path):
    f = io.parse_contacts(GOOD)
    path = tmp_path / "grasp.json"
    io.write_contacts(f.grasp, path, mass=0.1)
    back = io.read_contacts(path)
    assert back.mass == 0.1
    np.testing.assert_allclose(back.grasp.grasp_map, f.grasp.grasp_map, atol=1e-15)
    for a, b in zip(back.grasp.contacts, f.grasp.contacts, strict=True):
        assert a.model == b.model


def test_every_parametric_model_round_trips_and_the_others_are_refused(tmp_path):
    from wrenchspace.contacts.area import MaxForceEllipsoid
    from wrenchspace.contacts.suction import SoftSuction, SuctionRing
    from wrenchspace.grippers import YUMI
    from wrenchspace.jaws import jaw_contacts

    models = [
        ws.Frictionless(),
        ws.PointWithFriction(0.4, edges=6, max_force=3.0),
        ws.SoftPoint(0.5, 0.004, max_force=2.0),
        SuctionRing(0.5, 0.01, 18.0, 1.0, 20.0, linearisation="exact"),
        SoftSuction(0.5, 0.005, 18.0, 20.0),
    ]
    assert {io.contacts._MODEL_NAMES[type(m)] for m in models} == set(io.CONTACT_MODELS)
    grasp = ws.ContactGrasp(
        tuple(ws.Contact.at(m, [0.01 * i, 0, 0], [0, 0, 1]) for i, m in enumerate(models))
    )
    io.write_contacts(grasp, tmp_path / "all.json")
    back = io.read_contacts(tmp_path / "all.json").grasp
    assert [c.model for c in back.contacts] == models
    np.testing.assert_allclose(back.grasp_map, grasp.grasp_map, atol=1e-15)
    box = ws.GraspableObject.from_mesh(trimesh.creation.box([0.04] * 3), mass=0.1)
    g = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, -1])
    area = jaw_contacts(box, g, YUMI, MaxForceEllipsoid(), rng=0).grasp
    with pytest.raises(ws.InvalidInputError, match=r"contacts\[0\]: a \w+ contact has no"):
        io.write_contacts(area, tmp_path / "area.json")


def test_bundled_examples_load():
    names = io.example_names()
    assert {"golf_ball_soft", "golf_ball_thimbles", "box_frictionless", "can_tripod"} <= set(names)
    for name in names:
        f = io.read_contacts(io.example_path(name))
        assert f.mass is not None and f.description
    with pytest.raises(ws.InvalidInputError, match="unknown example"):
        io.example_path("nothing")


def test_a_union_of_parts_touching_at_an_edge_loads(tmp_path):
    # Two cubes sharing one edge, as a boolean union of convex parts writes them: merging
    # their coincident vertices would glue them into a non-manifold mesh. Written with
    # shared vertices (OBJ) the mesh is kept as it is; as a triangle soup (STL) manifold3d
    # merges it without gluing the parts.
    import manifold3d

    a = manifold3d.Manifold.cube([0.02, 0.02, 0.02])
    b = manifold3d.Manifold.cube([0.02, 0.02, 0.02]).translate([0.02, 0.02, 0.0])
    m = (a + b).to_mesh()
    mesh = trimesh.Trimesh(np.asarray(m.vert_properties)[:, :3], np.asarray(m.tri_verts),
                           process=False)  # fmt: skip
    for suffix in ("obj", "stl"):
        path = tmp_path / f"parts.{suffix}"
        mesh.export(path)
        obj = ws.load_object(path)
        assert obj.mesh.is_watertight and obj.mesh.volume == pytest.approx(1.6e-5, rel=1e-6)
        _ = obj.manifold  # a valid solid for the patch Booleans


@pytest.mark.parametrize("file_type", ["stl", "stl_ascii"])
def test_an_stl_soup_closes_by_joining_equal_corners(tmp_path, monkeypatch, file_type):
    # An STL file stores each facet's corners (binary: float32): the loader joins the
    # corners equal to the bit, which closes a closed mesh without trimesh's repairs
    # (refused here); the facets, their corners and the solid are those of the mesh
    # written.
    import wrenchspace.objects as objects

    mesh = trimesh.creation.icosphere(3, radius=0.03)
    path = tmp_path / "ball.stl"
    mesh.export(path, file_type=file_type)
    monkeypatch.setattr(objects, "_repaired", lambda *a: pytest.fail("repaired"))
    obj = ws.load_object(path)
    assert len(obj.mesh.vertices) == len(mesh.vertices) and len(obj.faces) == len(mesh.faces)
    np.testing.assert_allclose(obj.triangles, mesh.triangles, atol=1e-8)  # float32 file
    assert obj.mesh.is_watertight and obj.mesh.is_winding_consistent
    assert obj.mesh.volume == pytest.approx(mesh.volume, rel=1e-6)
    # the join itself: -0.0 is 0.0, corners keep their first occurrence's order
    V = np.array([[5.0, 5, 5], [0, 1, 2], [-0.0, 1, 2], [5, 5, 5.0000001], [5, 5, 5]])
    joined, faces = objects._exactly_merged(V, np.array([[0, 1, 2], [3, 4, 2]]))
    np.testing.assert_array_equal(joined, V[[0, 1, 3]])
    np.testing.assert_array_equal(faces, [[0, 1, 1], [2, 0, 1]])


def test_a_file_named_stl_that_is_not_one_is_refused_clearly(tmp_path):
    path = tmp_path / "noise.stl"
    path.write_bytes(np.random.default_rng(0).bytes(300))
    with pytest.raises(ws.InvalidInputError, match=r"neither a binary STL .* nor an ASCII one"):
        ws.load_object(path)


def test_without_embree_the_ray_users_agree():
    # Embree (embreex) has wheels for x86-64 only; elsewhere trimesh casts rays itself
    # (with rtree). Both engines must give the project's ray users the same answers: the
    # suction seal (a ring of rays) and antipodal sampling (a ray per candidate).
    from trimesh.ray.ray_triangle import RayMeshIntersector

    from wrenchspace.bundled import BUNDLED, _to_trimesh
    from wrenchspace.grasps import SuctionGrasp
    from wrenchspace.grippers import BELLOWS_20MM, YUMI
    from wrenchspace.sampling import antipodal_grasps
    from wrenchspace.suction_seal import seal_formation

    def vase(engine: bool) -> ws.GraspableObject:
        obj = ws.GraspableObject.from_mesh(_to_trimesh(BUNDLED["vase"]()), mass=0.1)
        if engine:
            obj.mesh.ray = RayMeshIntersector(obj.mesh)
        return obj

    fast, own = vase(False), vase(True)
    assert type(own.mesh.ray) is not type(fast.mesh.ray) or not trimesh.ray.has_embree
    for point in ([0.0, 0.0, 0.1], [0.02, 0.0, 0.05], [0.0, 0.0, -0.2]):
        g = SuctionGrasp(point, [0.0, 0.0, -1.0] if point[2] > 0.06 else [-1.0, 0.0, 0.0])
        try:
            a = seal_formation(fast, g, BELLOWS_20MM)
        except ws.NoContactError:
            with pytest.raises(ws.NoContactError):
                seal_formation(own, g, BELLOWS_20MM)
            continue
        b = seal_formation(own, g, BELLOWS_20MM)
        assert a.formed == b.formed and a.reason == b.reason
        np.testing.assert_allclose(a.point, b.point, atol=1e-6)
    ga = antipodal_grasps(fast, YUMI, 20, rng=0)
    gb = antipodal_grasps(own, YUMI, 20, rng=0)
    assert len(ga) == len(gb) == 20
    np.testing.assert_allclose([g.center for g in ga], [g.center for g in gb], atol=1e-5)


def test_the_api_is_reachable_from_the_package():
    # Every exported name resolves, to the object its module defines; the submodules are
    # attributes; heavy dependencies wait until a workflow needs them.
    import importlib
    import subprocess
    import sys

    for name in ws.__all__:
        value = getattr(ws, name)
        if name in ws._LAZY:
            module = importlib.import_module(f"wrenchspace.{ws._LAZY[name]}")
            assert getattr(module, name) is value, name
    for name in ws._SUBMODULES:
        assert getattr(ws, name).__name__ == f"wrenchspace.{name}"
    assert set(ws._LAZY) & set(ws._SUBMODULES) == set()
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = ws.nope
    heavy = "{'mujoco', 'sklearn', 'dask', 'matplotlib', 'manifold3d'}"
    code = f"import sys, wrenchspace; print(sorted({heavy} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_every_json_reader_gives_one_line_for_a_bad_file(tmp_path):
    # A folder, a binary file, invalid JSON and a JSON bomb (too deep to decode), through
    # each format's reader: one InvalidInputError naming the format (io.files.read_json).
    from wrenchspace.io.grippers import read_cup, read_gripper
    from wrenchspace.io.prehension import read_layout
    from wrenchspace.io.tactile import read_snapshot

    (tmp_path / "binary.json").write_bytes(b"\xff\xfe\x00\x81")
    (tmp_path / "broken.json").write_text('{"a": ', encoding="utf-8")
    (tmp_path / "bomb.json").write_text("[" * 100_000 + "]" * 100_000, encoding="utf-8")
    (tmp_path / "latin1.json").write_bytes('{"name": "été"}'.encode("latin-1"))
    (tmp_path / "bom.json").write_bytes(b"\xef\xbb\xbf[1, 2")  # a BOM is fine: the JSON is not
    cases = {tmp_path: "is not a file",
             tmp_path / "binary.json": r"not UTF-8 text \(0xff at byte 0\)",
             tmp_path / "latin1.json": r"not UTF-8 text \(0xe9 at byte 10\)",
             tmp_path / "broken.json": "invalid JSON at line 1",
             tmp_path / "bom.json": "invalid JSON at line 1 column 6",
             tmp_path / "nothing.json": "no such file",
             tmp_path / "bomb.json": "nests too deeply"}  # fmt: skip
    readers = {"contacts": io.read_contacts, "gripper": read_gripper, "cup": read_cup,
               "layout": read_layout, "snapshot": read_snapshot}  # fmt: skip
    for field, reader in readers.items():
        for path, message in cases.items():
            with pytest.raises(ws.InvalidInputError, match=f"^{field}: .*{message}"):
                reader(path)
