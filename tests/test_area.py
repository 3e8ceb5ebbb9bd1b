"""Area contact models on patches and parallel-jaw gravity resistance (6DFC paper)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from wrenchspace.contacts.area import (
    EllipsoidCone,
    FrictionCone6D,
    MaxForceEllipsoid,
    Reach,
    SoftPointFromPatch,
    area_model,
)
from wrenchspace.contacts.soft_point import SoftPoint
from wrenchspace.errors import InvalidInputError
from wrenchspace.grasps import ParallelJawGrasp, weight_wrench
from wrenchspace.grippers import YUMI
from wrenchspace.io.grippers import parse_gripper, read_gripper
from wrenchspace.jaws import jaw_contacts, resists_gravity
from wrenchspace.limit_surface import unit_directions as ws_unit_directions
from wrenchspace.objects import GraspableObject
from wrenchspace.quality import wrench_resistance

X = ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
MU = 0.5
#: Largest weight two flat pads hold by friction alone: 2 mu f_C,max (N).
TANGENTIAL = 2 * MU * YUMI.max_force


def box_object(size=0.04, mass=0.1, **kw):
    return GraspableObject.from_mesh(trimesh.creation.box([size] * 3), mass=mass, mu=MU, **kw)


def edge_object(mass):
    # A cube turned 45 degrees about z: each pad presses an edge (a wedge-shaped patch).
    box = trimesh.creation.box([0.03] * 3)
    box.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 4, [0, 0, 1]))
    return GraspableObject.from_mesh(box, mass=mass, mu=MU)


def holds(obj, model, g=(0, 0, -9.81), exact=True):
    return resists_gravity(obj, X, YUMI, model, gravity=g, exact=exact, rng=0).resists


def test_flat_patch_6dfc_reduces_to_soft_point():
    # The paper's sampled, calibrated fit (sec. IV-C.2: "this case subsumes the soft
    # point contact case"); the default support fit is 11 % short in torsion there.
    jc = jaw_contacts(box_object(), X, YUMI, FrictionCone6D(fit="samples"), rng=0)
    cone = jc.grasp.contacts[0].model
    assert isinstance(cone, EllipsoidCone) and cone.surface.dim == 3
    np.testing.assert_allclose(cone.normal_wrench, [0, 0, 1, 0, 0, 0], atol=1e-12)
    point = jaw_contacts(box_object(), X, YUMI, "point").grasp.contacts[0].model
    assert isinstance(point, SoftPoint)
    A = cone.surface.A
    # The soft point ellipsoid (f_x^2 + f_y^2) / mu^2 + tau_z^2 / gamma^2 <= 1 (unit force).
    np.testing.assert_allclose(np.diag(A)[[0, 1, 5]], [MU**-2, MU**-2, point.gamma**-2], rtol=0.02)
    off = A[np.ix_([0, 1, 5], [0, 1, 5])] - np.diag(np.diag(A)[[0, 1, 5]])
    assert np.max(np.abs(off)) < 1e-3 * np.max(np.diag(A)[[0, 1, 5]])


@pytest.mark.parametrize("com", [(0, 0, 0), (0, 0.004, 0.003)])
def test_point_and_6dfc_agree_on_flat_grasps(com):
    # Away from the threshold, both say the same: at half the friction limit both hold,
    # at 1.5 times it neither does.
    for factor, expected in ((0.5, True), (1.5, False)):
        obj = box_object(mass=factor * TANGENTIAL / 9.81, com=com)
        assert holds(obj, "point") is expected
        assert holds(obj, "6dfc") is expected
        assert holds(obj, "6dfc", exact=False) is expected


def test_6dfc_holds_a_wedge_grasp_that_point_contacts_drop():
    # Pads pressed into opposite edges (as the small, strongly curved contact of the
    # paper's Fig. 1): the normal forces on the two faces add up to sqrt(2) f_C, so
    # friction along the edge reaches sqrt(2) mu f_C per jaw. The soft point at the
    # patch centre knows only f_C: it drops a weight of 1.2 * 2 mu f_C, 6DFC holds it.
    obj = edge_object(mass=1.2 * TANGENTIAL / 9.81)
    assert not holds(obj, "point")
    assert not holds(obj, "point", exact=False)
    assert holds(obj, "6dfc")
    assert holds(obj, "6dfc", exact=False)
    # ... and the exact frictional set agrees: its support along the edge is sqrt(2) mu f_C.
    from wrenchspace.limit_surface import PatchFriction

    jc = jaw_contacts(obj, X, YUMI, "6dfc", rng=0)
    fr = PatchFriction.from_patch(jc.patches[0], MU)
    edge = jc.patches[0].R.T @ [0, 0, 1.0]
    assert fr.support(np.r_[edge, 0, 0, 0][None])[0] == pytest.approx(np.sqrt(2) * MU)


def test_wrench_sets_views_agree():
    jc = jaw_contacts(edge_object(0.1), X, YUMI, "6dfc", rng=0)
    for model in (jc.grasp.contacts[0].model, jc.grasp.contacts[0].model.exact()):
        ws = model.wrench_set()
        F = ws.max_force
        x = np.hstack([ws.generators * F, np.full((len(ws.generators), 1), F)])
        # rounding of the polytope's vertices (from Qhull's facets), relative to F
        assert ws.violation(x[0]) <= 1e-9 * F
        assert max(ws.violation(xi) for xi in x[:200]) <= 1e-9 * F
        centre = np.r_[model.max_force * model.normal_wrench, model.max_force]
        assert ws.violation(centre) == 0.0
    ws = jc.grasp.contacts[0].model.wrench_set()
    # Outer: every V-view vertex lies on some facet of the H-view.
    rows = ws.F[:-2]
    x = np.hstack([ws.generators, np.ones((len(ws.generators), 1))])
    assert np.all(np.max(x @ rows.T, axis=1) > -1e-9)
    # the polytope reaches 1 / inradius of the ellipsoid at most (in the fitted subspace).
    # 6D: the 136 directions' hull has its nearest facets (through three pair directions
    # and four corner directions) at (3 + sqrt 3) / 6 = 0.78867513; 5D, 4D, 3D: the
    # subspace sets' hulls, by Qhull, rounded (checked for 6D just below).
    surface = jc.grasp.contacts[0].model.surface
    inradius = {6: (3 + np.sqrt(3)) / 6, 5: 0.8129, 4: 0.8536, 3: 0.9715}[surface.dim]
    U = ws_unit_directions(136)[0]
    assert -np.max(ConvexHull(U).equations[:, -1]) == pytest.approx((3 + np.sqrt(3)) / 6)
    assert ws.linearisation == "outer" and ws.error == pytest.approx(1 / inradius - 1, rel=1e-3)


def test_mfe_has_fixed_closing_force():
    jc = jaw_contacts(box_object(), X, YUMI, MaxForceEllipsoid(), rng=0)
    model = jc.grasp.contacts[0].model
    ws = model.wrench_set()
    assert ws.fixed_load and ws.n_vars == 6
    assert ws.violation(YUMI.max_force * model.normal_wrench) == 0.0
    assert ws.violation(np.zeros(6)) > 0.0  # zero force is not available
    assert ws.vertices().shape == ws.generators.shape
    ex = model.exact().wrench_set()
    assert ex.violation(np.zeros(6)) > 0.0
    assert ex.violation(YUMI.max_force * model.normal_wrench) < 1e-12


def test_reach_triangles_and_k():
    obj = GraspableObject.from_mesh(trimesh.creation.icosphere(3, radius=0.01), mass=0.05, mu=MU)
    full = jaw_contacts(obj, X, YUMI, Reach())
    n = sum(p.n_triangles for p in full.patches)
    assert len(full.grasp.contacts) == n
    total = sum(c.model.max_force for c in full.grasp.contacts[: full.patches[0].n_triangles])
    assert total == pytest.approx(np.sum(full.patches[0].forces), rel=1e-9)
    few = jaw_contacts(obj, X, YUMI, Reach(k=5))
    assert len(few.grasp.contacts) == 10
    g = weight_wrench(obj.mass, obj.com, obj.com, (0, 0, -9.81))
    assert wrench_resistance(full.grasp, g).resists and wrench_resistance(few.grasp, g).resists
    with pytest.raises(InvalidInputError, match="k"):
        Reach(k=0)


def test_models_by_name_and_options():
    assert isinstance(area_model("6dfc"), FrictionCone6D)
    assert isinstance(area_model("point", gamma=0.002), SoftPointFromPatch)
    with pytest.raises(InvalidInputError, match="model"):
        area_model("hard")
    with pytest.raises(InvalidInputError, match="sampler"):
        FrictionCone6D(sampler="grid")


def test_result_is_independent_of_rigid_motion():
    obj = edge_object(0.5)
    R = Rotation.random(random_state=7).as_matrix()
    t = np.array([0.2, 0.1, -0.3])
    a = resists_gravity(obj, X, YUMI, "6dfc", rng=0)
    b = resists_gravity(
        obj.transformed(R, t), X.transformed(R, t), YUMI, "6dfc", gravity=R @ [0, 0, -9.81], rng=0
    )
    assert a.resists == b.resists
    A0 = a.contacts.grasp.contacts[0].model.surface.A
    A1 = b.contacts.grasp.contacts[0].model.surface.A
    np.testing.assert_allclose(A1, A0, rtol=1e-6, atol=1e-9 * np.abs(A0).max())


def test_result_dict_and_timings():
    r = resists_gravity(box_object(), X, YUMI, "6dfc", rng=0)
    d = json.loads(json.dumps(r.to_dict()))
    assert d["resists"] is True and d["model"] == "6dfc"
    assert set(d["timings_ms"]) == {"patch", "model", "solve", "total"}
    assert [j["jaw"] for j in d["jaws"]] == [0, 1]


def test_gripper_json(tmp_path):
    g = parse_gripper({"pad_width": 0.01, "stiffness": 2e8, "pad_thickness": 0.002})
    assert g.modulus == pytest.approx(4e5) and g.stiffness == pytest.approx(2e8)
    path = tmp_path / "g.json"
    path.write_text(json.dumps(YUMI.to_dict()))
    assert read_gripper(path) == YUMI
    with pytest.raises(InvalidInputError, match="unknown field"):
        parse_gripper({"pad_widht": 0.01})
    with pytest.raises(InvalidInputError, match="not both"):
        parse_gripper({"modulus": 1e6, "stiffness": 1e8})
    with pytest.raises(InvalidInputError, match="max_force"):
        parse_gripper({"max_force": -1})
    with pytest.raises(InvalidInputError, match="max_depth"):
        parse_gripper({"max_depth": 0.01})
    with pytest.raises(InvalidInputError, match="no such file"):
        read_gripper(tmp_path / "missing.json")


def test_every_metric_accepts_area_contacts():
    from wrenchspace.jaws import warm_up
    from wrenchspace.limit_surface.planes import _unit_set
    from wrenchspace.quality import force_closure, task_scale

    # warm_up builds the tangent-plane table up front: asking for it afterwards is a hit.
    assert warm_up(planes=52) > 0.0
    misses = _unit_set.cache_info().misses
    _unit_set(52)
    assert _unit_set.cache_info().misses == misses
    obj = GraspableObject.from_mesh(trimesh.creation.icosphere(2, radius=0.015), mass=0.1)
    w = weight_wrench(obj.mass, obj.com, obj.com, (0, 0, -9.81))
    for name in ("point", "mfe", "6dfc"):
        jc = jaw_contacts(obj, X, YUMI, name, rng=0)
        assert force_closure(jc.grasp).force_closure  # two area patches span R^6
        assert task_scale(jc.grasp, -w[None]).q > 1.0
        assert wrench_resistance(jc.grasp, w).resists
