"""Friction limit surfaces: closed forms of flat patches (REFERENCES.md), the exact support
function, the ellipsoid fit, its fallback, and the tangent-plane linearisation."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from conftest import ELLIPSOID_ERRORS
from wrenchspace.errors import InvalidInputError
from wrenchspace.grasps import ParallelJawGrasp
from wrenchspace.grippers import YUMI
from wrenchspace.limit_surface import (
    PatchFriction,
    downsample,
    ellipsoid_error,
    fit_ellipsoid,
    fit_support,
    limit_surface,
    sample_6dfc,
    sample_dense,
    sample_xu,
    tangent_planes,
    unit_directions,
)
from wrenchspace.objects import GraspableObject
from wrenchspace.patch import contact_patches

MU, A_DISC = 0.5, 0.01


def disc(pressure: str, n: int = 2000) -> PatchFriction:
    """A flat disc of radius A_DISC at unit normal force: n equal-area cells (a sunflower
    lattice), weighted by the pressure profile."""
    r = np.sqrt((np.arange(n) + 0.5) / n) * A_DISC
    th = np.arange(n) * np.pi * (3 - np.sqrt(5))
    p = {"uniform": np.ones(n), "paraboloid": 1 - (r / A_DISC) ** 2}[pressure]
    pts = np.column_stack([r * np.cos(th), r * np.sin(th), np.zeros(n)])
    return PatchFriction(pts, np.tile([0, 0, 1.0], (n, 1)), MU * p / p.sum(), A_DISC)


def square(side: float = 0.02, n: int = 60) -> PatchFriction:
    c = (np.arange(n) + 0.5) / n * side - side / 2
    X, Y = np.meshgrid(c, c)
    pts = np.column_stack([X.ravel(), Y.ravel(), np.zeros(n * n)])
    return PatchFriction(pts, np.tile([0, 0, 1.0], (n * n, 1)), np.full(n * n, MU / n**2), side)


E_TZ = np.array([[0, 0, 0, 0, 0, 1.0]])
E_FX = np.array([[1.0, 0, 0, 0, 0, 0]])


@pytest.mark.parametrize(("pressure", "c"), [("uniform", 2 / 3), ("paraboloid", 8 / 15)])
def test_flat_disc_extreme_points(pressure, c):
    # REFERENCES.md: tau_max = c mu N a (uniform 2/3, paraboloid 8/15); |f_t| = mu N.
    fr = disc(pressure)
    assert fr.spin_torque == pytest.approx(c * MU * A_DISC, rel=2e-3)
    W = sample_6dfc(fr, rng=1)
    # Pure translations of a flat patch give exactly mu N.
    np.testing.assert_allclose(np.linalg.norm(W[100:, :3], axis=1), MU, rtol=1e-12)
    ls = fit_ellipsoid(W, fr.length, friction=fr)
    assert ls.dim == 3  # a planar patch: f_x, f_y, tau_z
    assert ls.method == "least-squares+calibrated"
    assert ls.support(E_TZ)[0] == pytest.approx(c * MU * A_DISC, rel=0.02)
    assert ls.support(E_FX)[0] == pytest.approx(MU, rel=0.02)
    plain = fit_ellipsoid(W, fr.length)  # the paper's fit, without calibration
    assert plain.support(E_TZ)[0] == pytest.approx(c * MU * A_DISC, rel=0.08)
    err = ellipsoid_error(ls, fr)
    ELLIPSOID_ERRORS.append((f"flat disc, {pressure} (calibrated)", *err.values()))
    ELLIPSOID_ERRORS.append(
        (f"flat disc, {pressure} (paper's LS fit)", *ellipsoid_error(plain, fr).values())
    )
    assert err["min_ratio"] > 0.9 and err["max_ratio"] < 1.1


def test_flat_square_spin_closed_form():
    # REFERENCES.md: uniform square of side s, tau_max = mu N s (sqrt 2 + ln(1 + sqrt 2)) / 6.
    fr = square()
    expected = MU * 0.02 * (np.sqrt(2) + np.log(1 + np.sqrt(2))) / 6
    assert fr.spin_torque == pytest.approx(expected, rel=1e-3)
    ls = fit_ellipsoid(sample_6dfc(fr, rng=2), fr.length, friction=fr)
    assert ls.support(E_TZ)[0] == pytest.approx(expected, rel=0.02)
    ELLIPSOID_ERRORS.append(("flat square, uniform", *ellipsoid_error(ls, fr).values()))


def test_sampled_wrenches_are_support_points(rng):
    # A wrench of the 6DFC sampler for the twist (v, omega) is minus the support point of
    # the exact set in the direction d = (v, omega): -w . d = h(d). Brute force: h(d) is at
    # least d . w for any wrench of the set, here random friction directions per triangle.
    fr = disc("paraboloid", 300)
    v, om = rng.normal(size=(40, 3)), rng.normal(size=(40, 3))
    w = fr.twist_wrenches(v, om)
    d = np.hstack([v, om])
    np.testing.assert_allclose(-np.sum(w * d, axis=1), fr.support(d), rtol=1e-12)
    u = rng.normal(size=(500, 300, 3))
    u[..., 2] = 0.0
    u /= np.linalg.norm(u, axis=2, keepdims=True)
    f = np.einsum("t,kti->ki", fr.weights, u)
    tau = np.einsum("t,kti->ki", fr.weights, np.cross(fr.points, u))
    inside = np.hstack([f, tau])
    assert np.all(inside @ d.T <= fr.support(d)[None, :] + 1e-15)


def test_support_in_blocks_is_the_same(monkeypatch, rng):
    """Issue 19: the support function and its points are computed in blocks of directions
    on large patches (memory bounded); forced into blocks of one to five directions, the
    numbers are those of one block, and an empty input gives an empty answer."""
    import wrenchspace.limit_surface.exact as exact

    fr = disc("paraboloid", 300)
    d = rng.normal(size=(23, 6))
    h, pts = fr.support(d), fr.support_points(d)
    for block in (3 * 300, 5 * 3 * 300 - 1):  # 1 and 4 directions a block
        monkeypatch.setattr(exact, "SUPPORT_BLOCK", block)
        assert len(fr._blocks(d)) == (23 if block == 900 else 6)
        np.testing.assert_allclose(fr.support(d), h, rtol=1e-13, atol=0)
        np.testing.assert_allclose(fr.support_points(d), pts, rtol=1e-13, atol=1e-300)
    assert fr.support_points(np.zeros((0, 6))).shape == (0, 6)


def _patch(mesh, grasp=None):
    o = GraspableObject.from_mesh(mesh, mass=0.1)
    return contact_patches(o, grasp or ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1]), YUMI)[0]


def test_curved_patch_gives_rotated_6d_ellipsoid_that_resists_tangent_torque():
    # A pad across a cylinder whose axis is tilted in the pad plane: the patch is curved
    # (6D samples) and its ellipsoid is not axis-aligned in the patch frame.
    cyl = trimesh.creation.cylinder(radius=0.008, height=0.06, sections=96)
    cyl.apply_transform(trimesh.transformations.rotation_matrix(0.5, [1, 0, 0]))
    p = _patch(cyl)
    ls, fr = limit_surface(p, MU, rng=3)
    assert ls.dim == 6
    Ad = np.abs(ls.A) / np.sqrt(np.outer(np.diag(ls.A), np.diag(ls.A)))
    assert np.max(Ad - np.eye(6)) > 0.05  # correlation between components
    flat_ls, flat_fr = limit_surface(_patch(trimesh.creation.box([0.03] * 3)), MU, rng=3)
    assert flat_ls.dim == 3
    e_tx = np.array([[0, 0, 0, 1.0, 0, 0]])
    e_ty = np.array([[0, 0, 0, 0, 1.0, 0]])
    # Exact and fitted: the curved patch resists torque about a tangent axis ...
    assert max(fr.support(e_tx)[0], fr.support(e_ty)[0]) > 1e-4
    assert max(ls.support(e_tx)[0], ls.support(e_ty)[0]) > 1e-4
    # ... the flat one only up to its eps (the exact set has none).
    assert flat_fr.support(e_tx)[0] < 1e-12
    assert flat_ls.support(e_tx)[0] <= 1.01 * flat_ls.eps * flat_ls.length
    ELLIPSOID_ERRORS.append(("tilted cylinder patch, 6D", *ellipsoid_error(ls, fr).values()))


def test_sphere_patch_error_report_and_dense_sampler():
    p = _patch(trimesh.creation.icosphere(4, radius=0.01))
    fr = PatchFriction.from_patch(p, MU)
    for name, W in (
        ("6dfc sampler", sample_6dfc(fr, rng=4)),
        ("dense sampler", sample_dense(fr, 14, 14)),
    ):
        ls = fit_ellipsoid(W, fr.length, friction=fr)
        err = ellipsoid_error(ls, fr)
        ELLIPSOID_ERRORS.append((f"sphere patch, {name}", *err.values()))
        # Curved patches are further from an ellipsoid than flat ones (the table printed
        # after the run has the numbers); bound the error loosely here.
        assert 0.8 < err["min_ratio"] <= err["max_ratio"] < 1.5
        assert np.all(np.linalg.eigvalsh(ls.A) > 0)


def test_hyperboloid_is_detected_and_replaced():
    # Samples on a hyperbola-like saddle: the least-squares quadric is indefinite.
    rng = np.random.default_rng(5)
    t = rng.uniform(-1.5, 1.5, 200)
    W = np.zeros((200, 6))
    W[:, 0], W[:, 1] = np.cosh(t), np.sinh(t)
    W[:, 0] *= rng.choice([-1, 1], 200)
    W[:, 2] = 0.05 * rng.normal(size=200)
    ls = fit_ellipsoid(W, 1.0)
    assert ls.method == "moment"
    assert np.all(np.linalg.eigvalsh(ls.A) > 0)


def test_psd_cone_gives_the_nearest_psd_matrix():
    # min ||X - M||_F over X positive semidefinite has the closed form "clip M's negative
    # eigenvalues" (Higham 1988); as a QP over svec(X) with one PSD cone (Clarabel).
    from wrenchspace.solvers import PSDCone, QPProblem, smat, solve_qp, svec

    rng = np.random.default_rng(2)
    for n in (2, 3, 6):
        G = rng.normal(size=(n, n))
        M = 0.5 * (G + G.T)
        m = n * (n + 1) // 2
        cone = PSDCone(np.eye(m), np.zeros(m), n)
        prob = QPProblem(2 * np.eye(m), -2 * svec(M), np.zeros((0, m)), np.zeros(0),
                         np.zeros((0, m)), np.zeros(0), (cone,))  # fmt: skip
        x = solve_qp(prob).x
        lam, V = np.linalg.eigh(M)
        np.testing.assert_allclose(smat(x, n), (V * np.maximum(lam, 0)) @ V.T, atol=1e-7)
        assert svec(M) @ svec(M) == pytest.approx(np.trace(M @ M))


def _ls_objective(W, A):
    return float(np.sum((np.einsum("ki,ij,kj->k", W, A, W) - 1.0) ** 2))


def test_convex_fit_recovers_an_ellipsoid_and_beats_any_other_on_a_saddle():
    from scipy.optimize import minimize

    rng = np.random.default_rng(8)
    # Samples on a known 6D ellipsoid w^T A0 w = 1: both fits return A0.
    G = rng.normal(size=(6, 6))
    A0 = G @ G.T + 6 * np.eye(6)
    u = rng.normal(size=(300, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    lam, V = np.linalg.eigh(A0)
    W = u @ (V / np.sqrt(lam)) @ V.T  # A0^(-1/2) u
    for convex in (False, True):
        ls = fit_ellipsoid(W, 1.0, convex=convex)
        np.testing.assert_allclose(ls.A, A0, rtol=1e-5, atol=1e-6 * np.abs(A0).max())
    assert fit_ellipsoid(W, 1.0, convex=True).method == "convex"
    # The saddle of the hyperboloid test in 3D: the plain fit is indefinite (the moment
    # ellipsoid replaces it); the convex fit is positive definite, and no positive
    # definite B = L L^T found by a general minimiser from other starts fits better.
    t = rng.uniform(-1.5, 1.5, 200)
    S = np.column_stack([np.cosh(t) * rng.choice([-1, 1], 200), np.sinh(t),
                         0.3 * rng.normal(size=200)])  # fmt: skip
    W = np.zeros((200, 6))
    W[:, :3] = S
    conv = fit_ellipsoid(W, 1.0, convex=True, dim_tol=1e-12)
    assert conv.dim == 3 and np.all(np.linalg.eigvalsh(conv.A) > 0)
    B = conv.A[:3, :3]
    best = np.inf
    for start in range(4):
        L0 = np.linalg.cholesky(np.eye(3) * (0.5 + start))
        iu = np.tril_indices(3)

        def f(x, iu=iu):
            L = np.zeros((3, 3))
            L[iu] = x
            return _ls_objective(S, L @ L.T)

        best = min(best, minimize(f, L0[iu], method="BFGS", options={"gtol": 1e-10}).fun)
    # (up to 1e-4: the fit keeps B above 1e-6 of the moment matrix's largest eigenvalue,
    # where this saddle's optimum is nearly singular)
    assert _ls_objective(S, B) <= best * (1 + 1e-4)
    assert fit_ellipsoid(W, 1.0, dim_tol=1e-12).method == "moment"
    assert _ls_objective(S, B) < _ls_objective(S, fit_ellipsoid(W, 1.0, dim_tol=1e-12).A[:3, :3])


def test_downsample_is_within_twice_the_best_spread():
    # Farthest-point sampling is a 2-approximation of the k-centre problem (Gonzalez
    # 1985): the largest distance from a sample to the kept ones is at most twice the
    # best possible, found here by brute force over every subset.
    from itertools import combinations

    rng = np.random.default_rng(3)
    W = np.zeros((12, 6))
    W[:, :3] = rng.normal(size=(12, 3))

    def radius(kept):
        d = np.linalg.norm(W[:, None, :] - W[None, kept, :], axis=2)
        return d.min(axis=1).max()

    for k in (2, 3, 4):
        kept = downsample(W, k)
        idx = [int(np.flatnonzero((row == W).all(axis=1))[0]) for row in kept]
        best = min(radius(list(c)) for c in combinations(range(12), k))
        assert len(set(idx)) == k and radius(idx) <= 2 * best + 1e-12
    np.testing.assert_array_equal(downsample(W, 4), downsample(W, 4))  # deterministic
    assert len(downsample(W, 50)) == 12


def test_xu_pipeline_on_a_curved_patch():
    # Xu et al.'s pipeline (dense twists, downsampled, convex fit) on the sphere patch:
    # k wrenches, a positive definite fit as close to the exact set as the others.
    p = _patch(trimesh.creation.icosphere(4, radius=0.01))
    fr = PatchFriction.from_patch(p, MU)
    W = sample_xu(fr, 140)
    assert W.shape == (140, 6)
    np.testing.assert_array_equal(W, sample_xu(fr, 140))
    ls, _ = limit_surface(p, MU, sampler="xu")
    assert ls.method.startswith("convex") and np.all(np.linalg.eigvalsh(ls.A) > 0)
    err = ellipsoid_error(ls, fr)
    ELLIPSOID_ERRORS.append(("sphere patch, xu (convex fit)", *err.values()))
    assert 0.8 < err["min_ratio"] <= err["max_ratio"] < 1.5
    with pytest.raises(InvalidInputError, match="sampler"):
        limit_surface(p, MU, sampler="xue")


def test_fit_input_errors():
    with pytest.raises(InvalidInputError, match="samples"):
        fit_ellipsoid(np.zeros((10, 5)))
    with pytest.raises(InvalidInputError, match="zero"):
        fit_ellipsoid(np.zeros((50, 6)))
    with pytest.raises(InvalidInputError, match="cannot fit"):
        fit_ellipsoid(np.random.default_rng(0).normal(size=(10, 6)))


def test_tangent_planes_contain_the_ellipsoid(rng):
    fr = disc("uniform", 500)
    ls = fit_ellipsoid(sample_6dfc(fr, rng=6), fr.length, friction=fr)
    x, normals = tangent_planes(ls)
    np.testing.assert_allclose(ls.value(x), 1.0, rtol=1e-9)  # points on the ellipsoid
    np.testing.assert_allclose(np.sum(x * normals, axis=1), 1.0, rtol=1e-9)
    inside = rng.normal(size=(2000, 6))
    inside /= np.sqrt(ls.value(inside))[:, None]  # on the surface
    assert np.all(inside @ normals.T <= 1 + 1e-9)
    U, inradius = unit_directions()
    assert len(U) == 136 and inradius == pytest.approx(0.7887, abs=1e-4)


def test_a_surfaces_plane_set_is_computed_once_per_count(monkeypatch):
    # The plane directions of a fitted surface are cached per surface and number of
    # planes (every view of a contact's wrench set asks): each count its own set, the
    # same as computed afresh, and one computation per surface and count.
    from wrenchspace.limit_surface import planes

    fr = disc("uniform", 300)
    ls = fit_support(fr)
    calls = []
    real = planes._plane_directions

    def counted(surface, n):
        calls.append(n)
        return real(surface, n)

    monkeypatch.setattr(planes, "_plane_directions", counted)
    for n in (136, 24, 136, 24):
        x, normals = tangent_planes(ls, n)
        U, _, _ = real(ls, n)
        assert len(x) == n
        np.testing.assert_array_equal(x, U @ ls.sqrt[1])
        np.testing.assert_array_equal(normals, U @ ls.sqrt[0])
    planes.tangent_polytope_vertices(ls, 24)
    planes.plane_inradius(ls, 136)
    assert calls == [136, 24]


def test_the_tangent_planes_depend_on_the_ellipsoid_alone(rng):
    """A flat patch's fit has three eps axes of one eigenvalue, whose eigenvector basis is
    any rotation of another: the eps axes of the tangent polytope are the frame's own axes
    in that subspace (fit._canonical_basis), so any basis of it gives the same planes.
    Before, two triangulations of one bracket patch (clip and csg routes: A equal to 1e-6)
    gave mfe load margins 9 % apart; now they agree to 1e-4 (measured on these grasps)."""
    from wrenchspace.bundled import bundled
    from wrenchspace.contacts.area import MaxForceEllipsoid
    from wrenchspace.jaws import resists_gravity
    from wrenchspace.limit_surface.fit import _canonical_basis
    from wrenchspace.sampling import antipodal_grasps

    basis, _ = np.linalg.qr(rng.normal(size=(6, 3)))
    axes = rng.normal(size=(6, 6))
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    a, b = _canonical_basis(basis, axes, basis), _canonical_basis(basis @ Q, axes, basis @ Q)
    np.testing.assert_allclose(a, b, atol=1e-12)
    np.testing.assert_allclose(a.T @ a, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(a @ a.T, basis @ basis.T, atol=1e-12)  # the same subspace

    obj = bundled("bracket")
    grasps = antipodal_grasps(obj, YUMI, 24, rng=5)
    for k in (4, 20):
        m = [
            resists_gravity(obj, grasps[k], YUMI, MaxForceEllipsoid(), patch_method=r).margin
            for r in ("clip", "csg")
        ]
        assert m[0].margin == pytest.approx(m[1].margin, rel=1e-4)


def test_the_seeded_directions_are_drawn_once_and_are_the_seeds_own():
    # The fits' and probes' fixed seeds: the cached directions are those a fresh generator
    # of the seed draws (the same subspace directions to the bit, so fits do not change),
    # read-only (a caller cannot spoil the cache), and a generator is still drawn from.
    from wrenchspace.limit_surface import fit

    fr = disc("uniform", 300)
    cached = fit._exact_subspace(fr, 400, 17)
    fresh = fit._exact_subspace(fr, 400, np.random.default_rng(17))
    for a, b in zip(cached, fresh, strict=True):
        np.testing.assert_array_equal(a, b)
    d = fit._seeded_directions(400, 17)
    assert d is fit._seeded_directions(400, 17) and not d.flags.writeable
    np.testing.assert_array_equal(d, fit._directions(400, np.random.default_rng(17)))
    gen = np.random.default_rng(3)
    first = fit._exact_subspace(fr, 50, gen)[1]
    assert not np.array_equal(first, fit._exact_subspace(fr, 50, gen)[1])
