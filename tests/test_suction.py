"""Suction: seal formation cases, the ring model's derivation (Dex-Net 3.0 supplement,
sec. IV-B), closed-form resistance limits, Proposition 2, RWR and the CLI."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
import trimesh

import wrenchspace as ws
from wrenchspace import cli
from wrenchspace.contacts.suction import SoftSuction, SuctionRing
from wrenchspace.grasps import SuctionGrasp
from wrenchspace.grippers import BELLOWS_20MM as CUP
from wrenchspace.grippers import SuctionCup
from wrenchspace.io.grippers import read_cup
from wrenchspace.quality import wrench_resistance
from wrenchspace.robust import reliability
from wrenchspace.suction import metric_options, suction_metrics, suction_resistance
from wrenchspace.suction_seal import cup_frame, seal_formation
from wrenchspace.uncertainty import NOMINAL, SUCTION_UNCERTAINTY

DOWN = [0.0, 0.0, -1.0]


@pytest.fixture(scope="module")
def slab():
    return ws.GraspableObject.from_mesh(trimesh.creation.box([0.1, 0.1, 0.04]), mass=1.0, mu=0.5)


def test_flat_face_seals_without_stretch(slab):
    s = seal_formation(slab, SuctionGrasp([0.01, 0.02, 0.02], DOWN), CUP)
    assert s.formed and s.reason is None
    assert s.max_stretch < 1e-12 and s.planarity < 1e-12
    np.testing.assert_allclose(s.apex, [0.01, 0.02, 0.02 + CUP.height], atol=1e-12)


@pytest.mark.parametrize(
    ("point", "approach", "reason"),
    [
        ([0.05, 0.0, 0.02], DOWN, "gap"),  # the ring overhangs an edge
        ([0.05, 0.05, 0.02], DOWN, "gap"),  # a corner
        ([0.05, 0.0, 0.02], [-1.0, 0.0, -1.0], "edge"),  # across the edge at 45 degrees
    ],
)
def test_edges_and_corners_do_not_seal(slab, point, approach, reason):
    s = seal_formation(slab, SuctionGrasp(point, approach), CUP)
    assert not s.formed and s.reason == reason


def test_hole_under_the_cup_does_not_seal():
    import manifold3d

    box = manifold3d.Manifold.cube([0.1, 0.1, 0.04], True)
    hole = manifold3d.Manifold.cylinder(0.1, 0.002, 0.002, 32, True).translate([0.005, 0, 0])
    m = (box - hole).to_mesh64()
    mesh = trimesh.Trimesh(np.asarray(m.vert_properties)[:, :3], np.asarray(m.tri_verts))
    obj = ws.GraspableObject.from_mesh(mesh, mass=0.5)
    s = seal_formation(obj, SuctionGrasp([0, 0, 0.02], DOWN), CUP)
    assert not s.formed and s.reason == "gap"
    far = seal_formation(obj, SuctionGrasp([-0.03, 0, 0.02], DOWN), CUP)
    assert far.formed


def test_surface_too_curved_for_the_cup():
    # A cylinder of radius 30 mm seals (the ring bends by 4 %); 12 mm does not.
    for radius, formed in ((0.03, True), (0.012, False)):
        cyl = ws.GraspableObject.from_mesh(
            trimesh.creation.cylinder(radius, 0.08, sections=256), mass=0.1
        )
        s = seal_formation(cyl, SuctionGrasp([radius, 0, 0], [-1, 0, 0]), CUP)
        assert s.formed is formed
        if not formed:
            assert s.reason == "curvature" and s.max_stretch > CUP.max_stretch


def _sphere_stretch(R, r=CUP.radius, n=CUP.vertices):
    """The perimeter springs' stretch on a sphere of radius R, by plane geometry: the prism
    face at distance r cos(pi/n) from the axis cuts the sphere in a circle of radius rho;
    the spring is its arc over the chord c = 2 r sin(pi/n)."""
    c = 2 * r * np.sin(np.pi / n)
    rho = np.sqrt(R**2 - (r * np.cos(np.pi / n)) ** 2)
    return 2 * rho * np.arcsin(c / (2 * rho)) / c - 1.0


def test_a_ring_on_a_sphere_fails_below_the_radius_its_springs_allow():
    from scipy.optimize import brentq

    # On a sphere every perimeter vertex lands at one height: the flexion and cone springs
    # keep their rest lengths and the perimeter arcs alone stretch, past 10 % below
    # R* = 10.22 mm for the 10 mm, 16-vertex cup (derived above, solved here).
    R_star = brentq(lambda R: _sphere_stretch(R) - CUP.max_stretch, 1.0001 * CUP.radius, 0.05)
    assert R_star == pytest.approx(0.01022, abs=5e-5)
    for R in (0.99 * R_star, 1.03 * R_star, 0.012, 0.02):
        ball = ws.GraspableObject.from_mesh(trimesh.creation.icosphere(6, radius=R), mass=0.1)
        s = seal_formation(ball, SuctionGrasp([0, 0, R], DOWN), CUP)
        assert s.formed is (R_star < R), R
        if s.formed:
            # the measured arcs (five chords per face of the faceted sphere) against the
            # closed form; the straight springs stay at rest
            assert np.max(s.perimeter_stretch) == pytest.approx(_sphere_stretch(R), abs=3e-3)
            assert np.max(np.abs(s.flexion_stretch)) < 2e-3
            assert np.max(np.abs(s.cone_stretch)) < 2e-3
        else:
            assert s.reason == "curvature"


def test_flexion_and_cone_springs_on_a_cylinder():
    # A cylinder of radius 30 mm along y under a cup approaching along -z: vertex k of the
    # ring, at (x, y) = r (cos t, sin t) in the cup's frame, lands at height
    # z = sqrt(R^2 - x^2) (x across the axis). The flexion spring k -> k + 2 is the chord
    # of the flat ring lifted by the height difference; the apex sits h above the mean
    # height, so cone spring k has length sqrt(r^2 + (h + mean z - z_k)^2).
    R, r, h, n = 0.03, CUP.radius, CUP.height, CUP.vertices
    mesh = trimesh.creation.cylinder(R, 0.1, sections=512)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    cyl = ws.GraspableObject.from_mesh(mesh, mass=0.1)
    s = seal_formation(cyl, SuctionGrasp([0, 0, R], DOWN), CUP)
    e1, e2 = cup_frame(np.array(DOWN, dtype=float))
    t = 2 * np.pi * np.arange(n) / n
    ring = r * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)
    z = np.sqrt(R**2 - ring[:, 0] ** 2)
    rest_f = 2 * r * np.sin(2 * np.pi / n)
    flex = np.sqrt(rest_f**2 + (np.roll(z, -2) - z) ** 2) / rest_f - 1
    cone = np.sqrt(r**2 + (h + z.mean() - z) ** 2) / np.hypot(r, h) - 1
    np.testing.assert_allclose(s.flexion_stretch, flex, atol=2e-4)
    np.testing.assert_allclose(s.cone_stretch, cone, atol=2e-4)
    assert s.formed and np.max(np.abs(flex)) > 1e-3  # the case reaches bent springs


def test_ring_limits_from_the_linear_pressure(rng):
    # Supplement sec. IV-B: the ring's pressure p(theta) = p0 + px cos + py sin gives
    # f_N = 2 pi p0, tau_x = pi r py, tau_y = pi r px (sign as printed: tau_y from px).
    # With every point of the ring slipping (Coulomb, |t| = mu p), tangentially it resists
    # the torsion mu r f_N, all along x the shear mu f_N, whatever px and py: by quadrature
    # here, independently of the model, whose exact ellipsoid must hold just below each
    # limit (with the tilting torques of the pressure on top) and not just above.
    r, V, mu = 0.01, 18.0, 0.5
    th = np.linspace(0, 2 * np.pi, 200001)
    px, py = rng.uniform(0.1, 0.5, 2)
    p = V / (2 * np.pi) + px * np.cos(th) + py * np.sin(th)
    integrate = lambda f: np.trapezoid(f, th)  # noqa: E731
    fN = integrate(p)
    tau_x, tau_y = integrate(r * np.sin(th) * p), integrate(r * np.cos(th) * p)
    assert fN == pytest.approx(V, rel=1e-9)
    assert (tau_x, tau_y) == pytest.approx((np.pi * r * py, np.pi * r * px), rel=1e-9)
    torsion, shear = integrate(mu * r * p), integrate(mu * p)
    ring = SuctionRing(mu, r, V, 1.0, 10.0, linearisation="exact")
    assert np.hypot(tau_x, tau_y) < ring.torque_limit  # the material holds the tilt
    c = ws.ContactGrasp((ws.Contact.at(ring, [0, 0, 0], [0, 0, 1], [1, 0, 0]),))
    for load in ([0, 0, 0, tau_x, tau_y, torsion], [shear, 0, 0, tau_x, tau_y, 0]):
        load = np.array(load)
        tilt = np.array([0, 0, 0, 1, 1, 0]) * load
        assert wrench_resistance(c, tilt + 0.99 * (load - tilt)).resists
        assert not wrench_resistance(c, tilt + 1.01 * (load - tilt)).resists


def test_inscribed_box_lies_in_the_friction_ellipsoid():
    ring = SuctionRing(0.5, 0.01, 18.0, 1.0, 50.0)
    ws_box = ring.wrench_set()
    ws_exact = ring.exact().wrench_set()
    V = ws_box.vertices()  # every vertex of the linear set
    assert max(ws_exact.violation(x) for x in V) < 1e-9
    # The box corners touch the ellipsoid: ||f_t||^2/(mu fN)^2 + tz^2/(r mu fN)^2 = 1.
    top = V[np.isclose(V[:, 2], 50.0)]
    fN = 50.0 + 18.0
    val = (top[:, 0] ** 2 + top[:, 1] ** 2) / (0.5 * fN) ** 2 + top[:, 5] ** 2 / (
        0.01 * 0.5 * fN
    ) ** 2
    np.testing.assert_allclose(val, 1.0, rtol=1e-9)


def test_top_face_holds_up_to_the_vacuum_and_the_torque_limit(slab):
    # Above the COM the cup must pull m g: f_z = -m g >= -V, so it holds up to m = V / g.
    top = SuctionGrasp([0, 0, 0.02], DOWN)
    g = 9.81
    assert suction_resistance(slab, top, CUP, mass=0.95 * CUP.vacuum / g)[0]
    assert not suction_resistance(slab, top, CUP, mass=1.05 * CUP.vacuum / g)[0]
    # Off the COM by d, the weight's moment m g d needs sqrt(2) |tau| <= pi r kappa:
    # d* = pi r kappa / (sqrt(2) m g).
    m = 0.5
    d_star = np.pi * CUP.radius * CUP.kappa / (np.sqrt(2) * m * g)
    assert suction_resistance(slab, SuctionGrasp([0.97 * d_star, 0, 0.02], DOWN), CUP, mass=m)[0]
    assert not suction_resistance(slab, SuctionGrasp([1.03 * d_star, 0, 0.02], DOWN), CUP, mass=m)[
        0
    ]


@pytest.mark.parametrize("linearisation", ["inner", "exact"])
def test_soft_suction_is_the_supplement_model_with_its_closed_form_limits(linearisation):
    # A single contact must cancel the load, so a load without a z component leaves
    # f_z = 0 and f_N = V: friction up to mu V on the disc (the inscribed octagon: mu V
    # along a vertex, mu V cos(pi/8) across a face), torsion up to gamma V.
    mu, gamma, V = 0.5, 0.005, 18.0
    c = ws.Contact.at(SoftSuction(mu, gamma, V, linearisation=linearisation), [0, 0, 0],
                      [0, 0, 1], [1, 0, 0])  # fmt: skip
    g = ws.ContactGrasp((c,))
    across = mu * V * (np.cos(np.pi / 8) if linearisation == "inner" else 1.0)
    face = np.array([np.cos(np.pi / 8), np.sin(np.pi / 8), 0.0])
    for load, limit in (([1.0, 0, 0], mu * V), (face, across)):
        f = np.concatenate([load, np.zeros(3)])
        assert wrench_resistance(g, 0.99 * limit * f).resists
        assert not wrench_resistance(g, 1.01 * limit * f).resists
    assert wrench_resistance(g, [0, 0, 0, 0, 0, 0.99 * gamma * V]).resists
    assert not wrench_resistance(g, [0, 0, 0, 0, 0, 1.01 * gamma * V]).resists
    # the vacuum lets it pull (the load pushing the object off the cup) up to V
    assert wrench_resistance(g, [0, 0, 0.99 * V, 0, 0, 0]).resists
    assert not wrench_resistance(g, [0, 0, 1.01 * V, 0, 0, 0]).resists
    # as printed (no vacuum term) the disc forces f_z >= 0: it cannot pull at all, and
    # holds a tangential load only while pushed
    printed = ws.ContactGrasp((ws.Contact.at(SoftSuction(mu, gamma), [0, 0, 0], [0, 0, 1]),))
    assert not wrench_resistance(printed, [0, 0, 1e-3, 0, 0, 0]).resists
    assert not wrench_resistance(printed, [1e-3, 0, 0, 0, 0, 0]).resists
    assert wrench_resistance(printed, [0.4, 0, -1.0, 0, 0, 0]).resists  # 0.4 < mu * 1 N


def test_proposition_2_soft_suction_cannot_resist_tangent_torques():
    ring = ws.Contact.at(SuctionRing(0.5, 0.01, 18.0, 1.0), [0, 0, 0], [0, 0, 1])
    soft = ws.Contact.at(SoftSuction(0.5, 0.005, 18.0), [0, 0, 0], [0, 0, 1])
    limit = np.pi * 0.01 * 1.0 / np.sqrt(2)
    for tau in (1e-4, 0.9 * limit):
        w = np.array([0, 0, 0, tau, 0, 0])
        assert not wrench_resistance(ws.ContactGrasp((soft,)), w).resists
        assert wrench_resistance(ws.ContactGrasp((ring,)), w).resists
    assert not wrench_resistance(ws.ContactGrasp((ring,)), [0, 0, 0, 1.1 * limit, 0, 0]).resists


def test_rwr_is_seeded_and_falls_as_the_perturbation_grows(slab):
    # RWR is the one reliability with a cup for the gripper and the supplement's
    # perturbations; 0.3 kg held at the centre of the top face.
    light = slab.replaced(mass=0.3)
    top = SuctionGrasp([0, 0, 0.02], DOWN)
    a = reliability(light, top, CUP, n=40, uncertainty=SUCTION_UNCERTAINTY, rng=3)
    b = reliability(light, top, CUP, n=40, uncertainty=SUCTION_UNCERTAINTY, rng=3)
    np.testing.assert_array_equal(a.held, b.held)
    assert a.models == ("ring",) and a.n == 40
    # every failed sample is counted by the seal's reason (a tilted cup stretches)
    assert sum(a.failures.values()) + a.held.sum() <= 40 and set(a.failures) <= {
        "gap", "edge", "curvature", "miss"
    }  # fmt: skip
    qs = [
        reliability(light, top, CUP, n=40, uncertainty=SUCTION_UNCERTAINTY.scaled(f), rng=3).q[
            0, 0
        ]
        for f in (0.0, 0.5, 1.0, 2.0, 4.0)
    ]
    assert qs[0] == 1.0 and qs[-1] < 0.2
    assert all(x >= y for x, y in itertools.pairwise(qs))


def test_metrics(slab):
    # 5 mm off the COM: within d* = 7.5 mm for 0.3 kg (see the torque-limit test).
    m = suction_metrics(slab, SuctionGrasp([0.005, 0, 0.02], DOWN), CUP, mass=0.3, n=10)
    assert m["pc3d"] == pytest.approx(1 / np.hypot(0.005, 0.02))
    assert m["ss"] == pytest.approx(1.0) and m["wr"] == 1.0 and 0 <= m["rwr"] <= 1
    # Unperturbed, RWR is WR, with the same mass: 0.3 kg holds there, the slab's own 1 kg
    # does not (d* = 7.5 mm at 0.3 kg).
    still = SUCTION_UNCERTAINTY.scaled(0.0)
    for mass, held in ((0.3, 1.0), (None, 0.0)):
        m = suction_metrics(slab, SuctionGrasp([0.005, 0, 0.02], DOWN), CUP, mass=mass, n=4,
                            uncertainty=still)  # fmt: skip
        assert m["wr"] == m["rwr"] == held
        # WR's load margin: the torque limit pi r kappa over the weight's torque
        # m g 0.005 (1 + tangential share), below 1 exactly when it does not hold
        assert (m["wr_margin"] >= 1.0) == bool(held)
    edge = suction_metrics(slab, SuctionGrasp([0.05, 0, 0.02], DOWN), CUP, n=5)
    assert edge["ss"] == 0.0 and edge["wr"] == 0.0 and edge["rwr"] == 0.0
    assert edge["pc3d"] == 0.0  # no seal: the target scores 0 under every metric
    # the mug's outer side (radius 22 mm), reached along the normal of the inner wall at
    # x = 19 mm (the line crosses the outer wall between two facet columns), seals with an
    # RMS of 0.70 mm from a plane under the cup: not planar at the default 0.5 mm, planar at
    # 1 mm, then scored 1 / |p - com|
    mug = ws.bundled.bundled("mug")
    inner, n = ws.suction.nearest_surface_normal(mug, [0.02, 0.0, 0.027])
    hits, _, _ = mug.first_hits((inner - 0.1 * n)[None], n)
    side = SuctionGrasp(hits[0], n)
    seal = seal_formation(mug, side, CUP)  # p is the target where the line meets the mug
    assert seal.formed and 5e-4 < seal.planarity < 1e-3
    assert suction_metrics(mug, side, CUP, metrics=("pc3d",))["pc3d"] == 0.0
    loose = suction_metrics(mug, side, CUP, metrics=("pc3d",), planarity_tol=1e-3)["pc3d"]
    assert loose == pytest.approx(1.0 / np.linalg.norm(seal.point - mug.com))


def test_suction_criteria_refuse_a_parallel_jaw_grasp():
    # the seal criteria judge a cup's seal; a parallel-jaw grasp has none
    box = ws.GraspableObject.from_mesh(trimesh.creation.box([0.04, 0.04, 0.04]), mass=0.1)
    g = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, -1])
    with pytest.raises(ws.InvalidInputError, match="criterion: 'seal' judges a suction cup"):
        reliability(box, g, ws.YUMI, "point", uncertainty=NOMINAL, n=1, criterion="seal")
    assert metric_options("wr", 7)["uncertainty"] is NOMINAL
    assert metric_options("rwr", 7)["robust"] == 7


def test_cup_file(tmp_path):
    path = tmp_path / "cup.json"
    path.write_text(json.dumps({"radius": 0.015, "vacuum": 40.0}))
    cup = read_cup(path)
    assert cup.radius == 0.015 and cup.vacuum == 40.0 and cup.height == CUP.height
    path.write_text(json.dumps({"radius": 0.015, "vaccum": 40.0}))
    with pytest.raises(ws.InvalidInputError, match="unknown field"):
        read_cup(path)
    with pytest.raises(ws.InvalidInputError, match="vertices"):
        SuctionCup(vertices=2)


def test_suction_cli(capsys):
    code = cli.main(
        ["suction", "--object", "vase", "--point", "0", "0", "0.08", "--samples", "5", "--json"]
    )
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and set(d) >= {"seal", "pc3d", "ss", "wr", "rwr"}
    code = cli.main(["plan", "--object", "bracket", "--gripper", "suction", "--candidates", "10",
                     "--robust", "3", "--poses", "1", "--json"])  # fmt: skip
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["metric"] == "rwr" and len(d["poses"]) == 1
    code = cli.main(["suction", "--object", "vase", "--point", "0", "0", "0.5", "--approach",
                     "1", "0", "0"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and "misses the object" in err


def test_evaluate_suction_dataset(tmp_path, capsys, slab):
    from wrenchspace.evaluation import predict
    from wrenchspace.io.dataset import LabelledGrasp, read_dataset, write_dataset

    # Two targets that hold (centre of the top face) and two that do not (over the edge).
    rows = []
    for x, label in ((0.0, 1.0), (0.002, 1.0), (0.05, 0.0), (0.049, 0.0)):
        g = ws.ParallelJawGrasp([x, 0, 0.02], [1, 0, 0], [0, 0, -1])
        rows.append(LabelledGrasp("slab", g, label, np.array([0, 0, -9.81]), mass=0.3))
    write_dataset(tmp_path / "ds", {"slab": slab}, rows)
    ds = read_dataset(tmp_path / "ds")
    np.testing.assert_allclose(ds.grasps[0].approach, [0, 0, -1])
    scores = np.column_stack(
        [predict(ds, ["ring"], gripper=CUP, **metric_options(m, 5)) for m in ("ss", "wr", "rwr")]
    )
    np.testing.assert_array_equal(scores[2:], 0.0)
    np.testing.assert_allclose(scores[:2, :2], 1.0)
    code = cli.main(["evaluate", str(tmp_path / "ds"), "--gripper", "suction", "--models",
                     "wr,ss", "--robust", "3", "--json"])  # fmt: skip
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["metrics"]["wr"]["mAP"] == pytest.approx(1.0)
    # PC3D is an inverse distance (1/m): rank metrics only, no thresholded figures
    assert d["metrics"]["ss"]["accuracy"] is not None
    code = cli.main(["evaluate", str(tmp_path / "ds"), "--gripper", "suction", "--models",
                     "pc3d", "--json"])  # fmt: skip
    pc3d = json.loads(capsys.readouterr().out)["metrics"]["pc3d"]
    assert code == 0 and pc3d["accuracy"] is None and pc3d["mAR"] is None
    assert pc3d["roc_auc"] == pytest.approx(1.0)  # the two that hold are the planar ones
    # the load every grasp holds, in place of the rows' 0.3 kg: V = 18.85 N carries no
    # more than V / g = 1.92 kg, so at 2 kg no target holds, at 1 kg the centred ones do
    for kg, held in ((2.0, [0, 0, 0, 0]), (1.0, [1, 1, 0, 0])):
        got = predict(ds, ["ring"], gripper=CUP, mass=kg, **metric_options("wr", 1))
        np.testing.assert_array_equal(got[:, 0], held)
    code = cli.main(["evaluate", str(tmp_path / "ds"), "--gripper", "suction", "--models",
                     "wr", "--load-mass", "2", "--json"])  # fmt: skip
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["load_mass"] == 2.0 and d["metrics"]["wr"]["recall"] == 0.0


def test_ring_friction_limit_closed_form():
    # A purely tangential load f along x leaves f_z = 0, so f_N = V and the ring holds
    # while sqrt(3)|f| <= mu V (the linear model), or |f| <= mu V (the exact ellipsoid).
    ring = SuctionRing(0.5, 0.01, 18.0, 1.0, 10.0)
    c = ws.ContactGrasp((ws.Contact.at(ring, [0, 0, 0], [0, 0, 1], [1, 0, 0]),))
    limit = 0.5 * 18.0 / np.sqrt(3)
    assert wrench_resistance(c, [0.99 * limit, 0, 0, 0, 0, 0]).resists
    assert not wrench_resistance(c, [1.01 * limit, 0, 0, 0, 0, 0]).resists
    e = ws.ContactGrasp((ws.Contact.at(ring.exact(), [0, 0, 0], [0, 0, 1], [1, 0, 0]),))
    assert wrench_resistance(e, [0.99 * np.sqrt(3) * limit, 0, 0, 0, 0, 0]).resists
    assert not wrench_resistance(e, [1.01 * np.sqrt(3) * limit, 0, 0, 0, 0, 0]).resists


def test_suction_plans_as_data(tmp_path, capsys):
    """plan --gripper suction --out FILE.json: the text names suction targets (their point
    and approach, not a jaw axis) and the rows carry the cup's 4x4 poses."""
    import json

    from wrenchspace import cli

    out = tmp_path / "s.json"
    argv = ["plan", "--object", "vase", "--gripper", "suction", "--candidates", "12",
            "--robust", "2", "--poses", "1", "--out", str(out)]  # fmt: skip
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "vase: 12 suction targets, 2 samples each" in text and "axis" not in text
    rows = json.loads(out.read_text())
    assert rows  # the vase's side holds (2 targets with these seeds)
    for row in rows:
        T = np.asarray(row["T_object"])
        assert T.shape == (4, 4) and np.allclose(T[:3, 3], row["point"])
        assert np.allclose(T[:3, 2], row["approach"])  # the cup's z axis is its approach
