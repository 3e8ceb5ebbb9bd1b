"""Contact models: both views of each wrench set describe the same set (wrenchspace.contacts)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

import wrenchspace as ws
from wrenchspace.errors import InvalidInputError

MU, GAMMA, FMAX = 0.4, 0.005, 3.0

LINEAR_MODELS = [
    ws.PointWithFriction(MU, FMAX, edges=4),
    ws.PointWithFriction(MU, FMAX, edges=8),
    ws.PointWithFriction(MU, FMAX, edges=7, linearisation="outer"),
    ws.SoftPoint(MU, GAMMA, FMAX, edges=12),
    ws.SoftPoint(MU, GAMMA, FMAX, linearisation="box"),
    ws.SoftPoint(MU, GAMMA, FMAX, linearisation="tangent-planes", planes=20),
    ws.Frictionless(FMAX),
]


def exact_value(model, x):
    """How far x = (components) is inside the exact set, as a ratio (<= 1 inside)."""
    if isinstance(model, ws.SoftPoint):
        fx, fy, fz, tz = x
        return np.sqrt((fx**2 + fy**2) / model.mu**2 + tz**2 / model.gamma**2) / fz
    fx, fy, fz = x
    return np.hypot(fx, fy) / (model.mu * fz)


def in_hull(points, x) -> bool:
    """Brute-force membership: x is a convex combination of points (an LP)."""
    k = len(points)
    res = linprog(
        np.zeros(k),
        A_eq=np.vstack([points.T, np.ones(k)]),
        b_eq=np.append(x, 1.0),
        bounds=(0, None),
        method="highs",
    )
    return res.status == 0


@pytest.mark.parametrize("model", LINEAR_MODELS, ids=lambda m: f"{type(m).__name__}")
def test_h_and_v_views_describe_the_same_polytope(model, rng):
    ws_ = model.wrench_set()
    V = ws_.vertices()  # (k + 1, 6) wrenches
    X = V @ ws_.W  # as variables (W is a selection basis)
    # Every V-view vertex satisfies the H-view.
    for x in X:
        assert ws_.violation(x) <= 1e-9
    # Random points: H-view membership agrees with the LP hull test (away from the boundary).
    lo, hi = X.min(axis=0), X.max(axis=0)
    pts = lo + (hi - lo) * rng.random((300, ws_.n_vars)) * 1.2 - 0.1 * (hi - lo)
    for x in pts:
        slack = np.max(ws_.F @ x - ws_.h)
        if abs(slack) < 1e-6:
            continue
        assert (slack < 0) == in_hull(X, x)


@pytest.mark.parametrize("m", [4, 8, 16])
def test_inner_pyramid_keeps_mu_cos_pi_over_m(m):
    # REFERENCES.md: an m-edge inner pyramid keeps mu cos(pi/m) in its worst direction.
    ws_ = ws.PointWithFriction(MU, 1.0, edges=m).wrench_set()
    assert ws_.error == pytest.approx(1 - np.cos(np.pi / m), abs=1e-12)
    worst = np.pi / m
    for scale, inside in ((0.999, True), (1.001, False)):
        f = scale * MU * np.cos(np.pi / m)
        x = [f * np.cos(worst), f * np.sin(worst), 1.0]
        assert (ws_.violation(x) <= 1e-12) == inside
    # The first edge lies along +x and reaches the cone.
    np.testing.assert_allclose(ws_.generators[0], [MU, 0, 1, 0, 0, 0])


def test_outer_pyramid_circumscribes_the_cone():
    m = 6
    ws_ = ws.PointWithFriction(MU, 1.0, edges=m, linearisation="outer").wrench_set()
    assert ws_.error == pytest.approx(1 / np.cos(np.pi / m) - 1)
    np.testing.assert_allclose(
        ws_.generators[0], [MU / np.cos(np.pi / m), 0, 1, 0, 0, 0], atol=1e-15
    )
    # Every point of the exact cone is inside.
    t = np.linspace(0, 2 * np.pi, 97)
    for a in t:
        assert ws_.violation([MU * np.cos(a), MU * np.sin(a), 1.0]) <= 1e-12


def test_box_is_the_dexnet_inscribed_prism():
    # Dex-Net 3.0 supplement sec. IV-B: sqrt(3)|fx| <= mu fN, sqrt(3)|fy| <= mu fN,
    # sqrt(3)|tz| <= gamma fN.
    ws_ = ws.SoftPoint(MU, GAMMA, 1.0, linearisation="box").wrench_set()
    corner = np.array([MU, MU, np.sqrt(3), GAMMA]) / np.sqrt(3)  # fz = 1
    assert ws_.violation(corner) <= 1e-12
    for i in (0, 1, 3):
        x = corner.copy()
        x[i] *= 1.001
        assert ws_.violation(x) > 0
    assert len(ws_.generators) == 8
    assert ws_.error == pytest.approx(1 - 1 / np.sqrt(3))


def test_fourteen_vertex_polytope_of_krug():
    # Krug et al. 2016, Fig. 3: the two apices and 12 equidistant base-circle points.
    ws_ = ws.SoftPoint(MU, GAMMA, 1.0, edges=12).wrench_set()
    g = ws_.generators
    assert g.shape == (14, 6)
    np.testing.assert_allclose(g[:, 2], 1.0)
    apices = g[np.abs(g[:, 5]) > 0]
    np.testing.assert_allclose(np.sort(apices[:, 5]), [-GAMMA, GAMMA])
    rim = g[g[:, 5] == 0]
    np.testing.assert_allclose(np.hypot(rim[:, 0], rim[:, 1]), MU)
    # Inradius of the bipyramid: c / sqrt(1 + c^2) with c = cos(pi/12) (hand-derived).
    c = np.cos(np.pi / 12)
    assert ws_.error == pytest.approx(1 - c / np.sqrt(1 + c * c))


@pytest.mark.parametrize(
    "model",
    [ws.PointWithFriction(MU, FMAX, edges=8), ws.SoftPoint(MU, GAMMA, FMAX, edges=8)],
    ids=["point", "soft"],
)
def test_exact_cone_contains_its_inner_v_view_within_the_error(model, rng):
    exact = model.exact().wrench_set()
    assert exact.is_conic and exact.linearisation == "exact"
    # V-view points are in the exact set.
    X = exact.vertices() @ exact.W
    for x in X:
        assert exact.violation(x) <= 1e-12
    # Points of the exact set shrunk by (1 - error) are in the V-view hull.
    d = exact.n_vars
    for _ in range(40):
        x = rng.standard_normal(d)
        x[2] = 1.0
        x[[i for i in range(d) if i != 2]] /= exact_value(model, x)  # onto the boundary
        y = x.copy()
        y[[i for i in range(d) if i != 2]] *= (1 - exact.error) * 0.999
        assert exact.violation(x * FMAX) <= 1e-9
        assert in_hull(X, y * FMAX)


def test_tangent_planes_circumscribe_the_ellipsoid(rng):
    model = ws.SoftPoint(MU, GAMMA, 1.0, linearisation="tangent-planes", planes=24)
    ws_ = model.wrench_set()
    assert ws_.linearisation == "outer"
    u = rng.standard_normal((500, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    x = np.column_stack([MU * u[:, 0], MU * u[:, 1], np.ones(500), GAMMA * u[:, 2]])
    assert max(ws_.violation(xi) for xi in x) <= 1e-12
    # ... and stay within (1 + error) of it.
    ratio = max(exact_value(model, xv) for xv in ws_.generators @ ws_.W)
    assert ratio == pytest.approx(1 + ws_.error)
    assert ws_.error < 0.3


def test_frictionless_is_a_unilateral_push():
    ws_ = ws.Frictionless(2.0).wrench_set()
    assert ws_.violation([2.0]) == 0 and ws_.violation([-0.1]) > 0 and ws_.violation([2.1]) > 0
    np.testing.assert_allclose(ws_.generators, [[0, 0, 1, 0, 0, 0]])


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: ws.PointWithFriction(-0.5), "mu"),
        (lambda: ws.PointWithFriction(0.0), "mu"),
        (lambda: ws.PointWithFriction(0.5, max_force=np.nan), "max_force"),
        (lambda: ws.PointWithFriction(0.5, edges=2), "edges"),
        (lambda: ws.PointWithFriction(0.5, linearisation="cubic"), "linearisation"),
        (lambda: ws.SoftPoint(0.5, 0.0), "gamma"),
        (lambda: ws.SoftPoint(0.5, 0.01, planes=4), "planes"),
        (lambda: ws.Frictionless(0.0), "max_force"),
    ],
)
def test_bad_parameters_name_the_field(make, field):
    with pytest.raises(InvalidInputError, match=f"^{field}:"):
        make()


def test_contact_placement():
    c = ws.Contact.at(ws.Frictionless(), [1, 2, 3], [0, 0, -5])
    np.testing.assert_allclose(c.normal, [0, 0, -1])
    np.testing.assert_allclose(c.position, [1, 2, 3])
    assert c.wrench_set is c.wrench_set  # computed once
