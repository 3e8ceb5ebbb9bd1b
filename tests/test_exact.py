"""The exact Coulomb wrench set of a patch ("6dfc-exact"), the friction refinement of
coarse facets, and the closed forms every area model is checked against (REFERENCES.md;
issue 15)."""

from __future__ import annotations

import re

import numpy as np
import pytest
import scipy.sparse as sp
import trimesh
from scipy.optimize import linprog, minimize_scalar

from wrenchspace.contacts.area import ExactPatch, PatchCone, area_model
from wrenchspace.errors import InvalidInputError
from wrenchspace.grasps import ParallelJawGrasp
from wrenchspace.grippers import YUMI
from wrenchspace.jaws import jaw_contacts, resists_gravity
from wrenchspace.limit_surface import PatchFriction, refined_patch, refined_patches
from wrenchspace.objects import GraspableObject
from wrenchspace.patch import contact_patches, subdivide_many
from wrenchspace.quality import load_margin

MU = 0.5
F = YUMI.max_force
X = ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
#: A uniform square of side s resists the spin torque c mu N s, c = (sqrt 2 + ln(1 +
#: sqrt 2)) / 6 (REFERENCES.md).
SQUARE = (np.sqrt(2) + np.log(1 + np.sqrt(2))) / 6


def box(size=0.04, fine=False):
    mesh = trimesh.creation.box([size] * 3)
    if fine:
        mesh = mesh.subdivide_to_size(0.002)
    return GraspableObject.from_mesh(mesh, mass=0.1, mu=MU)


def end_disc_cylinder(radius=0.008, length=0.03, sections=256):
    """A cylinder along x: the jaws of ``X`` press its flat ends, uniform discs."""
    cyl = trimesh.creation.cylinder(radius=radius, height=length, sections=sections)
    cyl.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    return GraspableObject.from_mesh(cyl, mass=0.1, mu=MU)


def margin(obj, model, w, grasp=X):
    jc = jaw_contacts(obj, grasp, YUMI, model, rng=0, settle="none")
    return load_margin(jc.grasp, w, cap=1e6).margin


def unit(*w):
    return np.array(w, dtype=float)


# ------------------------------------------------------------------ refinement


def test_subdivision_keeps_force_and_moment_and_recovers_the_torsion_of_a_coarse_facet():
    # The 12-face box: each pad presses two triangles of the face, whose friction at two
    # centroids gives 0.62 of the square's torsion; subdivided, within 1 % of it.
    patch = contact_patches(box(), X, YUMI)[0]
    assert patch.n_triangles == 2
    coarse = PatchFriction.from_patch(patch, MU, refine=False).spin_torque
    fine_patch = refined_patch(patch)
    fine = PatchFriction.from_patch(fine_patch, MU, refine=False).spin_torque
    expected = SQUARE * MU * 0.02  # per newton of closing force, pad 20 mm square
    assert coarse / expected == pytest.approx(0.616, abs=0.002)
    assert fine / expected == pytest.approx(1.0, abs=0.01)
    assert fine_patch.n_triangles > 50
    np.testing.assert_allclose(fine_patch.forces.sum(), patch.forces.sum(), rtol=1e-12)
    np.testing.assert_allclose(fine_patch.normal_wrench, patch.normal_wrench, atol=1e-12)
    np.testing.assert_allclose(fine_patch.area, patch.area, rtol=1e-12)
    # a mesh already fine comes back as it is
    fine_mesh_patch = contact_patches(box(fine=True), X, YUMI)[0]
    assert refined_patch(fine_mesh_patch) is fine_mesh_patch


def test_subdivision_of_a_linear_pressure_matches_its_integral():
    # A tilted pad on a coarse face: the depth, and so the pressure, is linear across the
    # patch. The pieces' force-weighted centroid is the exact pressure centre of the
    # triangle, computed here by the closed form sum(d_i x_i + d x) / (4 d).
    tilted = ParallelJawGrasp([0, 0, 0], [np.cos(0.05), np.sin(0.05), 0], [0, 0, 1])
    patch = contact_patches(box(), tilted, YUMI)[0]
    assert np.ptp(patch.depths) > 1e-5
    sub = patch.subdivided(0.001)
    assert np.max(np.linalg.norm(sub.triangles - sub.triangles[:, [1, 2, 0]], axis=-1)) <= 0.001
    centre = sub.forces @ sub.points / sub.forces.sum()
    np.testing.assert_allclose(
        centre, patch.forces @ patch.points / patch.forces.sum(), atol=1e-12
    )
    with pytest.raises(InvalidInputError, match="max_edge"):
        patch.subdivided(0.0)


def test_patches_subdivided_together_are_subdivided_alone():
    # subdivide_many splits all patches' triangles in one pass (robust runs refine their
    # samples' patches so): each patch's pieces must be those it gets alone, to the bit,
    # whatever else is in the batch; a patch needing no split comes back as it is.
    tilted = ParallelJawGrasp([0, 0, 0], [np.cos(0.05), np.sin(0.05), 0], [0, 0, 1])
    patches = [*contact_patches(box(), X, YUMI), *contact_patches(box(), tilted, YUMI)]
    patches.append(contact_patches(box(fine=True), X, YUMI)[0])
    edges = [0.004, 0.002, 0.003, 0.001, 0.01]
    together = subdivide_many(patches, edges)
    assert together[-1] is patches[-1]
    for patch, edge, piece in zip(patches, edges, together, strict=True):
        alone = subdivide_many([patch], [edge])[0]
        assert alone.n_triangles == piece.n_triangles
        for field in ("triangles", "normals", "areas", "depths", "points", "forces"):
            assert np.array_equal(getattr(alone, field), getattr(piece, field)), field
    assert [p.n_triangles for p in together[:4]] != [p.n_triangles for p in patches[:4]]
    # refined_patches caches what refined_patch then returns
    fresh = contact_patches(box(), tilted, YUMI)
    refined = refined_patches(fresh)
    assert all(refined_patch(p) is r for p, r in zip(fresh, refined, strict=True))


def test_the_refinement_cache_lets_its_patches_go():
    # The cache is per patch while it is alive: once a patch is dropped it must go, and
    # its refinement with it, on a fine mesh (whose patches are their own refinement:
    # kept as their own values, they kept themselves alive, 13 MB a grasp on a 1.3M-face
    # sphere) and on a coarse one alike.
    import gc
    import weakref

    for fine in (True, False):
        patch = contact_patches(box(fine=fine), X, YUMI)[0]
        refined = refined_patch(patch)
        assert (refined is patch) == fine
        gone, gone_refined = weakref.ref(patch), weakref.ref(refined)
        del patch, refined
        gc.collect()
        assert gone() is None and gone_refined() is None, fine


# ------------------------------------------------------------------ closed forms


@pytest.mark.parametrize("angle", [0.0, 11.25, 22.5, 45.0])
def test_pure_shear_is_two_mu_f_at_every_direction(angle):
    # Two flat pads, a force at the COM in their plane: the limit is 2 mu f_C,max whatever
    # its direction (the exact set is round; a linearisation is not).
    a = np.radians(angle)
    w = unit(0, np.sin(a), np.cos(a), 0, 0, 0)
    assert margin(box(), "6dfc-exact", w) == pytest.approx(2 * MU * F, rel=1e-6)


@pytest.mark.parametrize("fine", [False, True])
def test_torsion_of_square_pads_on_coarse_and_fine_meshes(fine):
    # Torque about the closing axis: each 20 mm square pad resists SQUARE mu F s.
    expected = 2 * SQUARE * MU * F * 0.02
    got = margin(box(fine=fine), "6dfc-exact", unit(0, 0, 0, 1, 0, 0))
    assert got == pytest.approx(expected, rel=0.01)
    assert got <= expected * (1 + 1e-6)  # the pieces' friction never exceeds the area's


def test_uniform_disc_torsion():
    # REFERENCES.md: a uniform disc of radius a resists (2/3) mu N a about its normal.
    a = 0.008
    got = margin(end_disc_cylinder(a), "6dfc-exact", unit(0, 0, 0, 1, 0, 0))
    assert got == pytest.approx(2 * (2 / 3) * MU * F * a, rel=0.01)


def _disc_support(df: float, dt: float, a: float, n: int = 600) -> float:
    """h(d) of a uniform disc at unit normal force, by polar midpoint quadrature:
    mu / (pi a^2) * integral ||df y_hat + dt (x_hat x r)|| dA, r in the y-z plane."""
    r = (np.arange(n) + 0.5) / n * a
    th = (np.arange(n) + 0.5) / n * 2 * np.pi
    R, T = np.meshgrid(r, th)
    y, z = R * np.cos(T), R * np.sin(T)
    # x_hat x (0, y, z) = (0, -z, y)
    vy, vz = df - dt * z, dt * y
    speed = np.sqrt(vy * vy + vz * vz)
    return float(MU / (np.pi * a * a) * np.sum(speed * R) * (a / n) * (2 * np.pi / n))


@pytest.mark.parametrize("phi", [0.3, 0.8, 1.2])
def test_uniform_disc_coupled_force_torque_limit(phi):
    # A force along y with a torque about the closing axis x, at once: two coaxial discs
    # hold (f, tau) iff (f, tau) / (2 F) is in one disc's limit set, whose support
    # function h is integrated independently here. The margin is the gauge
    # min over d of 2 F h(d) / (d . u), u the wrench the pads must supply.
    a = 0.008
    u = np.array([np.cos(phi), np.sin(phi) * a])  # (f_y, tau_x), tau scaled by a
    w = -unit(0, u[0], 0, u[1], 0, 0)

    def ratio(psi: float) -> float:
        d = np.array([np.cos(psi), np.sin(psi) / a])
        return 2 * F * _disc_support(d[0], d[1], a, 300) / (d @ u)

    grid = np.linspace(phi - 1.5, phi + 1.5, 61)
    best = grid[np.argmin([ratio(p) if np.cos(p - phi) > 0.05 else np.inf for p in grid])]
    res = minimize_scalar(ratio, bounds=(best - 0.05, best + 0.05), method="bounded")
    expected = (
        2
        * F
        * _disc_support(np.cos(res.x), np.sin(res.x) / a, a)
        / (np.array([np.cos(res.x), np.sin(res.x) / a]) @ u)
    )
    got = margin(end_disc_cylinder(a), "6dfc-exact", w)
    assert got == pytest.approx(expected, rel=0.01)


# ------------------------------------------------------- independent transcription


def _polygon_lp_margin(obj, grasp, w, sides: int, outer: bool) -> float:
    """The load margin with each piece's friction disc replaced by a regular polygon
    (inscribed, or circumscribed when ``outer``), as one LP solved by HiGHS: a bracket on
    the exact margin built from the patches alone, not from the model's matrices."""
    com = obj.com
    cols, bounds_f = [], []
    n_rows = []
    fc_cols = []
    for patch in contact_patches(obj, grasp, YUMI):
        q = refined_patch(patch)
        wt = q.forces / q.force
        p, n = q.points - com, q.normals
        fc_cols.append(np.concatenate([wt @ n, wt @ np.cross(p, n)]))
        helper = np.where(np.abs(n[:, :1]) < 0.9, [1.0, 0, 0], [0, 1.0, 0])
        b1 = np.cross(n, helper)
        b1 /= np.linalg.norm(b1, axis=1, keepdims=True)
        b2 = np.cross(n, b1)
        ang = 2 * np.pi * np.arange(sides) / sides
        scale = 1 / np.cos(np.pi / sides) if outer else 1.0
        for t in range(len(wt)):
            e = scale * (np.cos(ang)[:, None] * b1[t] + np.sin(ang)[:, None] * b2[t])
            cols.append(np.hstack([e, np.cross(p[t], e)]))
            n_rows.append((len(fc_cols) - 1, MU * wt[t]))
    k = sides
    n_lam = k * len(cols)
    # variables: lambdas, fC_0, fC_1, s
    A_eq = np.zeros((6, n_lam + 3))
    A_eq[:, :n_lam] = np.vstack(cols).T
    A_eq[:, n_lam] = fc_cols[0]
    A_eq[:, n_lam + 1] = fc_cols[1]
    A_eq[:, n_lam + 2] = w
    caps = np.array([cap for _, cap in n_rows])
    jaws = np.array([jaw for jaw, _ in n_rows])
    t = np.arange(len(cols))
    A_ub = sp.csr_matrix(
        (
            np.concatenate([np.ones(n_lam), -caps]),
            (
                np.concatenate([np.repeat(t, k), t]),
                np.concatenate([np.arange(n_lam), n_lam + jaws]),
            ),
        ),
        shape=(len(cols), n_lam + 3),
    )
    bounds_f = [(0, None)] * n_lam + [(0, F), (0, F), (0, 1e6)]
    c = np.zeros(n_lam + 3)
    c[-1] = -1.0
    res = linprog(c, A_ub, np.zeros(len(cols)), A_eq, np.zeros(6), bounds_f, method="highs-ipm")
    assert res.status == 0
    return -res.fun


@pytest.mark.parametrize("seed", [0, 1])
def test_exact_margin_lies_between_inscribed_and_circumscribed_polygon_lps(seed):
    # Curved patches (a sphere and a tilted cylinder) under random loads: the SOCP's margin
    # is bracketed by the two polygon LPs, which are 0.5 % apart at 32 sides.
    rng = np.random.default_rng(seed)
    meshes = [
        trimesh.creation.icosphere(3, radius=0.012),
        trimesh.creation.cylinder(radius=0.01, height=0.05, sections=48),
    ]
    meshes[1].apply_transform(trimesh.transformations.rotation_matrix(0.4, [1, 0, 0]))
    for mesh in meshes:
        obj = GraspableObject.from_mesh(mesh, mass=0.1, mu=MU)
        w = rng.normal(size=6)
        w[3:] *= 0.01  # torques of a grasp's size
        got = margin(obj, "6dfc-exact", w)
        lo = _polygon_lp_margin(obj, X, w, 32, outer=False)
        hi = _polygon_lp_margin(obj, X, w, 32, outer=True)
        assert lo * (1 - 1e-6) <= got <= hi * (1 + 1e-6)
        assert hi / lo < 1.006


def test_exact_verdict_is_monotone_in_the_load():
    # The margin is one SOCP, so the verdict cannot flip back as the weight grows
    # (issue 15: the conic QP's "holds" came and went between 1.87 and 1.97 kg).
    obj = end_disc_cylinder(0.008)
    limit = margin(obj, "6dfc-exact", unit(0, 0, 9.81, 0, 0, 0))  # kg of weight along -z
    verdicts = [
        resists_gravity(
            GraspableObject(obj.mesh, m, obj.com, MU, "c"), X, YUMI, "6dfc-exact", settle="none"
        ).resists
        for m in limit * np.array([0.9, 0.97, 0.995, 1.005, 1.03, 1.1])
    ]
    assert verdicts == [True, True, True, False, False, False]
    assert limit == pytest.approx(2 * MU * F / 9.81, rel=1e-6)


def test_model_by_name_and_its_wrench_set_views():
    model = area_model("6dfc-exact")
    assert isinstance(model, ExactPatch)
    jc = jaw_contacts(box(), X, YUMI, model, settle="none")
    cone = jc.grasp.contacts[0].model
    assert isinstance(cone, PatchCone) and cone.exact() is cone
    ws = cone.wrench_set()
    m = len(cone.friction.weights)
    assert ws.n_vars == 2 * m + 1 and ws.linearisation == "exact"
    assert ws.cones[0].block_sizes == (3,) * m
    # The V-view: the set's support points along the unit directions, so along each
    # direction d its value d . g is the support f_N . d + h(d) of the exact set.
    from wrenchspace.limit_surface import unit_directions

    U, _ = unit_directions(cone.planes)
    S = np.concatenate([np.ones(3), np.full(3, 1 / cone.friction.length)])
    d = U * S
    np.testing.assert_allclose(
        np.einsum("ki,ki->k", ws.generators, d),
        d @ cone.normal_wrench + cone.friction.support(d),
        rtol=1e-12,
    )


def test_check_exact_reports_the_fitted_models_over_claim():
    # Issue 15's case: a tangential load at 22.5 deg from the approach on a 40 mm cube.
    # The limit is 2 mu F / g = 2.039 kg; 6DFC's tangent planes hold 2.18 kg, the exact
    # sets do not, and the check says so with a certified bracket.
    obj = GraspableObject(box().mesh, 2.18, np.zeros(3), MU, "cube")
    g = 9.81 * np.array([0, np.sin(np.radians(22.5)), -np.cos(np.radians(22.5))])
    r = resists_gravity(obj, X, YUMI, "6dfc", gravity=g, rng=0, check_exact=True)
    assert r.exact_margin is not None and r.exact_resists is False
    lo, hi = r.exact_margin.bracket
    assert lo <= r.exact_margin.margin <= hi and hi - lo <= 1e-6 * hi
    assert r.exact_margin.margin * 2.18 == pytest.approx(2 * MU * F / 9.81, rel=1e-6)
    d = r.to_dict()
    assert d["exact_resists"] is False and d["exact_margin"] == r.exact_margin.margin
    assert resists_gravity(obj, X, YUMI, "6dfc", gravity=g, rng=0).exact_margin is None


def test_cli_grasp_check_exact(tmp_path, capsys):
    from wrenchspace.cli import main

    path = tmp_path / "cube.stl"
    trimesh.creation.box([0.04] * 3).export(path)
    args = ["grasp", str(path), "--center", "0", "0", "0", "--axis", "1", "0", "0"]
    args += ["--approach", "0", "0", "1", "--mass", "2.18"]
    args += ["--gravity-dir", "0", "0.38268", "-0.92388", "--check-exact"]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "exact Coulomb limit of these patches: load margin 0.935" in text
    # the planes spread over the flat patch's 3D subspace: 6DFC within 2 % of the limit
    assert "6dfc: the grasp does NOT resist" in text
    claim = re.search(r"does NOT hold; 6dfc claims ([0-9.]+) times it", text)
    assert claim and abs(float(claim.group(1)) - 1.0) <= 0.02
    assert main([*args, "--model", "6dfc-exact"]) == 0
    assert "6dfc-exact: the grasp does NOT resist" in capsys.readouterr().out
    # conservative 6DFC: below the exact limit; refused for a model it does not apply to
    assert main([*args, "--conservative"]) == 0
    assert "6dfc claims 0.9" in capsys.readouterr().out
    assert main([*args, "--conservative", "--model", "point"]) == 2
    err = capsys.readouterr().err
    assert "--conservative: applies to the fitted models" in err and "Traceback" not in err


#: The stated tolerance of each model against the exact limit on flat pads: outer
#: linearisations (point: 128 tangent planes, 2.6 %; 6DFC and MFE: planes spread over
#: the flat patch's 3D subspace, 2.9 %, plus the calibrated fit, exact on its axes) up
#: to 3 %; inner ones (REACH's 16-point polytopes, conservative 6DFC) and the exact
#: model not at all.
OVER = {"point": 0.03, "reach": 1e-6, "mfe": 0.03, "6dfc": 0.03, "6dfc-exact": 1e-6}


@pytest.mark.parametrize("fine", [False, True])
@pytest.mark.parametrize("name", [*OVER, "conservative"])
def test_no_model_claims_more_than_the_closed_forms(name, fine):
    # Issue 15's cases: a tangential load at 0, 11.25, 22.5 and 45 deg from the approach
    # (limit 2 mu F) and a torque about the closing axis (limit 2 SQUARE mu F s), on the
    # 12-face box and on a fine one.
    from wrenchspace.contacts.area import FrictionCone6D

    model = FrictionCone6D(conservative=True) if name == "conservative" else name
    tolerance = 1e-6 if name == "conservative" else OVER[name]
    jc = jaw_contacts(box(fine=fine), X, YUMI, model, rng=0, settle="none")
    for angle in (0.0, 11.25, 22.5, 45.0):
        a = np.radians(angle)
        got = load_margin(jc.grasp, unit(0, np.sin(a), -np.cos(a), 0, 0, 0), cap=1e6).margin
        assert got <= 2 * MU * F * (1 + tolerance), angle
    torsion = load_margin(jc.grasp, unit(0, 0, 0, 1, 0, 0), cap=1e6).margin
    assert torsion <= 2 * SQUARE * MU * F * 0.02 * (1 + tolerance)


@pytest.mark.parametrize(
    ("profile", "c"),
    [("uniform", 2 / 3), ("paraboloid", 8 / 15), ("hertz", 3 * np.pi / 16)],
)
def test_exact_cone_spin_of_pressure_profiles(profile, c):
    # REFERENCES.md: a flat disc of radius a under normal force N resists the spin torque
    # c mu N a: uniform 2/3, paraboloid p ~ 1 - r^2/a^2 8/15, Hertz p ~ sqrt(1 - r^2/a^2)
    # 3 pi / 16; and a pure tangential force mu N. One contact, N = f_C,max = 1 N, the
    # pressure on 4,000 equal-area cells (a sunflower lattice).
    from wrenchspace.contacts.base import Contact
    from wrenchspace.grasps import ContactGrasp

    n, a = 4000, 0.01
    r = np.sqrt((np.arange(n) + 0.5) / n) * a
    th = np.arange(n) * np.pi * (3 - np.sqrt(5))
    p = {"uniform": np.ones(n), "paraboloid": 1 - (r / a) ** 2, "hertz": np.sqrt(1 - (r / a) ** 2)}
    w = p[profile] / p[profile].sum()
    pts = np.column_stack([r * np.cos(th), r * np.sin(th), np.zeros(n)])
    fr = PatchFriction(pts, np.tile([0, 0, 1.0], (n, 1)), MU * w, a)
    cone = PatchCone(fr, np.array([0, 0, 1.0, 0, 0, 0]), 1.0)
    grasp = ContactGrasp((Contact(cone, np.eye(3), np.zeros(3)),))

    # One contact must push the load back: with the load pressing it at N = 1 N, a
    # torque about the normal is held up to c mu N a and not beyond; a tangential force
    # up to mu N. The load margin (a conic program) answers sharply: 1 (the contact's
    # f_C,max = N) when held, 0 when not.
    def holds(w):
        m = load_margin(grasp, w, cap=1e6).margin
        assert m == pytest.approx(1.0, abs=1e-6) or m <= 1e-6
        return m > 0.5

    assert holds(unit(0, 0, -1, 0, 0, 0.998 * c * MU * a))
    assert not holds(unit(0, 0, -1, 0, 0, 1.002 * c * MU * a))
    assert holds(unit(0.999999 * MU, 0, -1, 0, 0, 0))
    assert not holds(unit(1.000001 * MU, 0, -1, 0, 0, 0))


def test_hull_metrics_on_area_contacts_use_a_small_inner_view():
    # Issue 15: a Ferrari-Canny on 6DFC contacts hulled the 8,101 vertices per contact of
    # the outer polytope. The hull metrics now take the tangent points on the ellipsoid
    # (inner: the epsilon is at most the outer polytope's), and an L-infinity sum too
    # large to build is refused with a clear error.
    from wrenchspace.quality import ferrari_canny
    from wrenchspace.wrench import MAX_MINKOWSKI_POINTS

    obj = end_disc_cylinder(0.008)
    jc = jaw_contacts(obj, X, YUMI, "6dfc", rng=0, settle="none")
    ws0 = jc.grasp.contacts[0].wrench_set
    assert len(ws0.metric_generators) == 136 < len(ws0.generators)
    inner = ferrari_canny(jc.grasp, "L1")
    assert inner.n_points == 2 * 136 and inner.inside
    # inner: every hull generator, at the largest load, satisfies the model's H-view
    F_max = ws0.max_force
    for g in ws0.metric_generators:
        assert ws0.violation(np.r_[F_max * g, F_max]) <= 1e-9 * F_max
    reach = jaw_contacts(box(fine=True), X, YUMI, "reach", settle="none")
    assert 19 ** len(reach.grasp.contacts) > MAX_MINKOWSKI_POINTS
    with pytest.raises(InvalidInputError, match="use norm='L1'"):
        ferrari_canny(reach.grasp, "Linf")


def test_support_fit_is_seed_free_and_exact_on_an_ellipsoidal_set():
    # fit="support" (the default) fits the ellipsoid to the exact support function in
    # seeded directions: the answer does not move with rng. Uncalibrated (the model's
    # default), a least-squares compromise over all directions, within 10 % of the flat
    # disc's closed forms on its axes (the disc's set is not an ellipsoid); calibrated,
    # the axes are the exact set's extent: mu N and (2/3) mu N a.
    from wrenchspace.contacts.area import FrictionCone6D
    from wrenchspace.limit_surface import fit_support

    obj = end_disc_cylinder(0.008)
    w = unit(0, 0.6, 0, 0.8 * 0.008, 0, 0)
    got = {seed: margin_with(obj, FrictionCone6D(), w, seed) for seed in (0, 1, 2)}
    assert got[0] == got[1] == got[2]
    fr = PatchFriction.from_patch(contact_patches(obj, X, YUMI)[0], MU)
    e_tz, e_fx = unit(0, 0, 0, 0, 0, 1)[None], unit(1, 0, 0, 0, 0, 0)[None]
    for calibrate, rel in ((True, 0.005), (False, 0.1)):
        surface = fit_support(fr, calibrate=calibrate)
        assert surface.method == ("support+calibrated" if calibrate else "support")
        assert surface.dim == 3
        assert surface.support(e_tz)[0] == pytest.approx(2 / 3 * MU * 0.008, rel=rel)
        assert surface.support(e_fx)[0] == pytest.approx(MU, rel=rel)


def margin_with(obj, model, w, seed):
    jc = jaw_contacts(obj, X, YUMI, model, rng=seed, settle="none")
    return load_margin(jc.grasp, w, cap=1e6).margin


def test_reach_on_many_triangles_stacks_sparse_constraints():
    # Issue 15: REACH built one dense block-diagonal matrix over every triangle contact
    # (26 GB for a 2,440-triangle patch). Past DENSE_QP_LIMIT variables the blocks are
    # sparse and the QP goes to Clarabel in its lifted form; the answer is unchanged:
    # REACH's inner 16-point polytopes hold the tangential limit 2 mu F exactly along the
    # approach (one of their rim points).
    import scipy.sparse as sp

    from wrenchspace.solvers import DENSE_QP_LIMIT

    jc = jaw_contacts(box(fine=True), X, YUMI, "reach", settle="none")
    cons = jc.grasp.constraints
    assert jc.grasp.grasp_map.shape[1] > DENSE_QP_LIMIT and sp.issparse(cons.F)
    got = load_margin(jc.grasp, unit(0, 0, -1, 0, 0, 0), cap=1e6)
    assert got.margin == pytest.approx(2 * MU * F, rel=1e-6)
    from wrenchspace.quality import wrench_resistance

    assert wrench_resistance(jc.grasp, unit(0, 0, -0.99 * 2 * MU * F, 0, 0, 0)).resists
    assert not wrench_resistance(jc.grasp, unit(0, 0, -1.01 * 2 * MU * F, 0, 0, 0)).resists
