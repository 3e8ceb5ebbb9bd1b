"""Quality metrics against closed forms, published examples and brute force."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize
from scipy.spatial import ConvexHull

import wrenchspace as ws
from conftest import antipodal
from wrenchspace import quality
from wrenchspace.quality import LOAD_MARGIN_CAP, load_margin

MU, GAMMA, FMAX, R = 0.5, 0.004, 10.0, 0.02
SIDES = (0.99, 1.01)  # each bound is tested 1 % inside and 1 % outside


def tangential(F, angle=0.0):
    """A force F in the plane z = 0 (tangential to both contacts of `antipodal`)."""
    return np.array([F * np.cos(angle), F * np.sin(angle), 0, 0, 0, 0])


# ----------------------------------------------------------------- wrench resistance


@pytest.mark.parametrize(
    "model",
    [
        ws.PointWithFriction(MU, FMAX, linearisation="exact"),
        ws.SoftPoint(MU, GAMMA, FMAX, linearisation="exact"),
    ],
    ids=["hard", "soft"],
)
@pytest.mark.parametrize("angle", [0.0, 0.7, 2.0])
def test_exact_cones_resist_tangential_load_up_to_2_mu_fmax(model, angle):
    # Two contacts squeezing with at most f_max each: |F| <= 2 mu f_max (closed form).
    grasp = antipodal(model, R)
    for side in SIDES:
        r = ws.wrench_resistance(grasp, tangential(side * 2 * MU * FMAX, angle))
        assert r.resists == (side < 1), (side, r.relative_residual)
        assert r.exact and r.solver == "clarabel"


@pytest.mark.parametrize("m", [4, 8, 16])
def test_inner_pyramid_resists_2_mu_fmax_cos_pi_over_m_in_its_worst_direction(m):
    grasp = antipodal(ws.PointWithFriction(MU, FMAX, edges=m), R)
    bound = 2 * MU * FMAX * np.cos(np.pi / m)
    for side in SIDES:
        w = tangential(side * bound, np.pi / m)
        assert ws.wrench_resistance(grasp, w).resists == (side < 1)
    # Along an edge the full 2 mu f_max is available.
    for side in SIDES:
        assert ws.wrench_resistance(grasp, tangential(side * 2 * MU * FMAX)).resists == (side < 1)


@pytest.mark.parametrize("linearisation", ["exact", "polytope"])
def test_soft_contacts_resist_torsion_up_to_2_gamma_fmax(linearisation):
    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX, linearisation=linearisation), R)
    for side in SIDES:
        w = np.array([0, 0, 0, 0, 0, side * 2 * GAMMA * FMAX])
        assert ws.wrench_resistance(grasp, w).resists == (side < 1)
    # Hard contacts cannot resist any torsion about the grasp axis.
    hard = antipodal(ws.PointWithFriction(MU, FMAX), R)
    assert not ws.wrench_resistance(hard, [0, 0, 0, 0, 0, 1e-3]).resists


def test_box_linearisation_is_inscribed():
    # Dex-Net 3.0 box: |fx| <= mu fz / sqrt(3) per contact, so 2 mu f_max / sqrt(3) in total.
    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX, linearisation="box"), R)
    bound = 2 * MU * FMAX / np.sqrt(3)
    for side in SIDES:
        assert ws.wrench_resistance(grasp, tangential(side * bound)).resists == (side < 1)


def test_resistance_returns_the_contact_wrenches():
    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX), R)
    w = np.array([1.0, -2.0, 0.5, 0.01, -0.02, 0.005])
    r = ws.wrench_resistance(grasp, w)
    assert r.resists
    np.testing.assert_allclose(r.object_wrenches.sum(axis=0), -w, atol=1e-9)
    for c, wc in zip(grasp.contacts, r.contact_wrenches, strict=True):
        assert c.wrench_set.violation(wc @ c.wrench_set.W) <= 1e-9


def test_gravity_resistance_of_a_pinch():
    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX), R, axis=0, tangent=(0, 0, 1))
    heavy, light = 1.01 * 2 * MU * FMAX / 9.81, 0.99 * 2 * MU * FMAX / 9.81
    assert ws.gravity_resistance(grasp, light).resists
    assert not ws.gravity_resistance(grasp, heavy).resists
    # An offset COM adds a torque about the grasp axis' normal: mass * g * offset.
    off = ws.gravity_resistance(grasp, 0.1, com=[0.0, 0.5, 0.0])
    np.testing.assert_allclose(off.wrench, [0, 0, -0.981, -0.4905, 0, 0])


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-5, 5), min_size=6, max_size=6))
# Scaled, this is the wrench that test_resistance_returns_the_contact_wrenches asserts is
# resisted, so the implication is exercised at least once.
@example([1.0, -2.0, 0.5, 0.5, -1.0, 0.25])
def test_resisting_w_implies_resisting_half_w(w):
    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX), R)
    w = np.array(w) * np.array([1, 1, 1, 0.02, 0.02, 0.02])
    if ws.wrench_resistance(grasp, w).resists:
        assert ws.wrench_resistance(grasp, 0.5 * w).resists


def test_solvers_agree_on_random_problems(rng):
    # DAQP (polyhedral) and Clarabel / PIQP give the same minimum residual.
    contacts = tuple(
        ws.Contact.at(
            ws.SoftPoint(0.4, 0.005, 5.0), rng.standard_normal(3) * 0.03, rng.standard_normal(3)
        )
        for _ in range(3)
    )
    grasp = ws.ContactGrasp(contacts)
    for w in rng.standard_normal((20, 6)) * [4, 4, 4, 0.05, 0.05, 0.05]:
        ref = ws.wrench_resistance(grasp, w, solver="clarabel").residual
        for name in ("daqp", "piqp"):
            r = ws.wrench_resistance(grasp, w, solver=name)
            assert r.residual == pytest.approx(ref, abs=1e-7 * (1 + w @ w))


def test_daqp_finds_the_exact_minimiser_of_a_singular_qp():
    """The wrench-resistance Hessian 2 G^T G is singular; DAQP's proximal iterations
    (solvers._daqp_settings) reach its exact minimum, 0 for a wrench the grasp resists
    (measured: 1e-27 N^2; without them, 1.3e-13)."""
    grasp = antipodal(ws.SoftPoint(0.5, 0.004, 10.0), 0.02)
    w = np.array([1.0, -2.0, 0.5, 0.01, -0.02, 0.005])
    r = ws.wrench_resistance(grasp, w, solver="daqp")
    assert r.solver == "daqp" and r.resists and r.residual <= 1e-20


def test_qps_are_routed_by_their_size():
    """Issue 19: a polyhedral QP goes to DAQP up to DAQP_VARIABLE_LIMIT variables and to
    Clarabel above (REACH's QPs, whose DAQP times had a tail of seconds:
    benchmarks/bench_qp_tails.py); both give the same verdict and residual."""
    from wrenchspace.solvers import DAQP_VARIABLE_LIMIT

    def pinch(n_contacts: int) -> ws.ContactGrasp:
        # n frictional point contacts (SoftPoint: 4 variables each) around a ring
        a = np.linspace(0, 2 * np.pi, n_contacts, endpoint=False)
        p = 0.02 * np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)])
        return ws.ContactGrasp(
            tuple(ws.Contact.at(ws.SoftPoint(MU, GAMMA, FMAX), x, -x) for x in p)
        )

    w = np.array([0.0, 0.0, -3.0, 0.0, 0.0, 0.0])
    small, big = pinch(DAQP_VARIABLE_LIMIT // 4), pinch(DAQP_VARIABLE_LIMIT // 4 + 1)
    assert small.grasp_map.shape[1] <= DAQP_VARIABLE_LIMIT < big.grasp_map.shape[1]
    assert ws.wrench_resistance(small, w).solver == "daqp"
    routed = ws.wrench_resistance(big, w)
    forced = ws.wrench_resistance(big, w, solver="daqp")
    assert routed.solver == "clarabel" and forced.solver == "daqp"
    assert routed.resists == forced.resists
    assert routed.residual == pytest.approx(forced.residual, abs=1e-7)


def test_solver_failure_is_an_error_not_false(monkeypatch):
    from wrenchspace import solvers

    def broken(problem, tolerances):
        return None, "numerical trouble"

    monkeypatch.setitem(
        solvers.QP_SOLVERS, "broken", solvers.QPBackend("broken", broken, conic=False)
    )
    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX), R)
    with pytest.raises(ws.SolverError, match="numerical trouble"):
        ws.wrench_resistance(grasp, np.ones(6), solver="broken")
    with pytest.raises(ws.InvalidInputError, match="solver"):
        ws.wrench_resistance(grasp.exact(), np.ones(6), solver="daqp")


def test_a_fallback_is_recorded_and_a_defect_is_not_hidden(monkeypatch):
    """Issue 20: every exception of a back end moved on to the next one, so a misspelt
    option read as 'solver piqp'. Now only the solver's own failure (qpsolvers'
    SolverError, numerical errors) hands over, and the answer names what failed."""
    import qpsolvers

    from wrenchspace import solvers

    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX), R)
    problem = solvers.QPProblem(np.eye(2), np.ones(2), -np.eye(2), np.zeros(2),
                                np.zeros((0, 2)), np.zeros(0), ())  # fmt: skip
    backend = solvers.QPBackend("daqp", solvers._qpsolvers_backend("daqp"), False, "clarabel")
    monkeypatch.setitem(solvers.QP_SOLVERS, "daqp", backend)
    for error in (qpsolvers.ParamError("unknown option 'eps_prx'"), TypeError("bad keyword")):

        def raising(*args, error=error, **kwargs):
            raise error

        monkeypatch.setattr(qpsolvers, "solve_problem", raising)
        with pytest.raises(type(error)):  # a defect: raised, not handed to Clarabel
            ws.wrench_resistance(grasp, np.ones(6), solver="daqp")

    def failing(*args, **kwargs):
        raise qpsolvers.SolverError("no convergence")

    monkeypatch.setattr(qpsolvers, "solve_problem", failing)
    assert ws.wrench_resistance(grasp, np.ones(6), solver="daqp").solver == "clarabel"
    sol = solvers.solve_qp(problem, solver="daqp")
    assert sol.solver == "clarabel" and sol.failures == ("daqp: SolverError: no convergence",)


# ----------------------------------------------------------------------- task scale


def test_task_scale_of_a_pinch_under_gravity():
    # Contacts at full force: the vertical capacity is 2 mu f_max (edge along z), so
    # q* = 2 mu f_max / (m g) (closed form; Krug et al. 2016 eq. 8).
    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX), R, axis=0, tangent=(0, 0, 1))
    m = 0.2
    r = ws.task_scale(grasp, [0, 0, m * 9.81, 0, 0, 0])
    assert r.feasible and r.q == pytest.approx(2 * MU * FMAX / (m * 9.81), rel=1e-9)
    # Several tasks: the smallest of their own scales.
    both = ws.task_scale(grasp, [[0, 0, m * 9.81, 0, 0, 0], [0, 0, 0, 0.05, 0, 0]])
    alone = ws.task_scale(grasp, [0, 0, 0, 0.05, 0, 0])
    assert both.q == pytest.approx(min(r.q, alone.q), rel=1e-9)


@settings(max_examples=10, deadline=None)
@given(st.floats(0.1, 10.0))
def test_task_scale_is_linear_in_max_force(k):
    def grasp(fmax):
        return antipodal(ws.SoftPoint(MU, GAMMA, fmax), R, axis=0, tangent=(0, 0, 1))

    # Tangential force and a torque about the pinch axis: a positive q* (a force along the
    # pinch axis would give q* = 0 at full force, and the test nothing to compare).
    tasks = [[0, 0, 1.0, 0, 0, 0], [0, 0.3, 0, 0.01, 0, 0]]
    base = ws.task_scale(grasp(FMAX), tasks).q
    assert base > 1.0
    assert ws.task_scale(grasp(k * FMAX), tasks).q == pytest.approx(k * base, rel=1e-7)


def test_task_scale_infeasible_and_release():
    # Six frictionless contacts at full force can only squeeze: no net wrench, q* = 0;
    # letting them push less gives the box's real capacity along z (f_max).
    box = ws.ContactGrasp(
        tuple(
            ws.Contact.at(ws.Frictionless(10.0), -0.05 * e, e)
            for e in np.vstack([np.eye(3), -np.eye(3)])
        )
    )
    assert ws.task_scale(box, [0, 0, 1.0, 0, 0, 0]).q == 0.0
    assert ws.task_scale(box, [0, 0, 1.0, 0, 0, 0], release=True).q == pytest.approx(10.0)
    one = ws.ContactGrasp((ws.Contact.at(ws.Frictionless(), [0, 0, 0], [0, 0, 1]),))
    r = ws.task_scale(one, [1.0, 0, 0, 0, 0, 0])
    assert not r.feasible and r.q == 0.0
    with pytest.raises(ws.InvalidInputError, match="task_wrenches"):
        ws.task_scale(one, np.zeros(6))


@pytest.mark.parametrize("method", ["per-task", "joint"])
def test_task_scale_tasks_whose_scales_do_not_meet(method):
    # One frictionless contact at its full 1 N makes exactly the wrench n: task t = n
    # admits only q = 1, task t = 2 n only q = 1/2. Each alone is feasible, eq. 8 with
    # both is not (no one q serves both); releasing the force lets q = 1/2 serve both.
    one = ws.ContactGrasp((ws.Contact.at(ws.Frictionless(), [0, 0, 0], [0, 0, 1]),))
    n = np.array([0, 0, 1.0, 0, 0, 0])
    assert ws.task_scale(one, n, method=method).q == pytest.approx(1.0)
    assert ws.task_scale(one, 2 * n, method=method).q == pytest.approx(0.5)
    both = ws.task_scale(one, [n, 2 * n], method=method)
    assert not both.feasible and both.q == 0.0
    released = ws.task_scale(one, [n, 2 * n], release=True, method=method)
    assert released.feasible and released.q == pytest.approx(0.5)


def test_task_scale_per_task_equals_the_joint_lp_on_random_task_sets():
    # eq. 8 solved as one LP against the split, on random task sets for a soft pinch and for
    # one soft finger at its full force (which makes only wrenches with f_z = 10 N, so
    # two tasks with different f_z admit no common scale)
    rng = np.random.default_rng(4)
    soft = ws.SoftPoint(0.5, 0.004, max_force=10.0, edges=6)
    pinch = ws.ContactGrasp((ws.Contact.at(soft, [0, 0, -0.02], [0, 0, 1]),
                             ws.Contact.at(soft, [0, 0, 0.02], [0, 0, -1])))  # fmt: skip
    finger = ws.ContactGrasp((ws.Contact.at(soft, [0, 0, 0], [0, 0, 1]),))
    infeasible = 0
    for k in range(60):
        grasp = pinch if k % 2 else finger
        tasks = rng.normal(size=(1 + k % 3, 6)) * np.array([0.1, 0.1, 2, 0.0, 0.0, 0.0002])
        tasks[:, 2] = np.abs(tasks[:, 2]) + 0.5
        for release in (False, True):
            a = ws.task_scale(grasp, tasks, release=release, method="per-task")
            b = ws.task_scale(grasp, tasks, release=release, method="joint")
            assert a.feasible == b.feasible and a.q == pytest.approx(b.q, rel=1e-6, abs=1e-9)
            alone = all(ws.task_scale(grasp, t, release=release).feasible for t in tasks)
            infeasible += alone and not b.feasible  # feasible one by one, not together
    assert infeasible > 5  # the draw reaches the case


# ------------------------------------------------------------------- hull metrics


def facet_distance_brute_force(points: np.ndarray) -> float:
    """Min over facets of the distance from the origin to the facet *simplex* (small QPs)."""
    hull = ConvexHull(points)
    best = np.inf
    for simplex in hull.simplices:
        V = points[simplex]
        k = len(V)
        res = minimize(
            lambda lam, V=V: np.sum((lam @ V) ** 2),
            np.full(k, 1 / k),
            jac=lambda lam, V=V: 2 * V @ (lam @ V),
            method="SLSQP",
            bounds=[(0, 1)] * k,
            constraints=[{"type": "eq", "fun": lambda lam: lam.sum() - 1}],
            options={"ftol": 1e-14, "maxiter": 200},
        )
        best = min(best, np.sqrt(res.fun))
    return best


def test_epsilon_of_hand_derivable_sets():
    # Cross-polytope conv(+-e_i) in R^6: facet distance 1/sqrt(6); cube [-1, 1]^6: 1.
    cross = np.vstack([np.eye(6), -np.eye(6)])
    assert quality.epsilon_from_hull_equations(ConvexHull(cross).equations) == pytest.approx(
        1 / np.sqrt(6)
    )
    cube = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6)).reshape(6, -1).T
    assert quality.epsilon_from_hull_equations(ConvexHull(cube).equations) == pytest.approx(1.0)
    # Origin on a facet (x_6 = 0): not strictly inside, epsilon 0.
    flat = np.vstack([np.eye(6)[:5], -np.eye(6)[:5], np.eye(6)[5]])
    assert quality.epsilon_from_hull_equations(ConvexHull(flat).equations) == 0.0


def test_ferrari_canny_matches_brute_force_on_soft_grasps(rng):
    checked = 0
    for _ in range(6):
        u = rng.standard_normal((4, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)  # four contacts on a sphere
        contacts = tuple(
            ws.Contact.at(
                ws.SoftPoint(0.6, 0.01, edges=4), 0.03 * ui, -ui + 0.2 * rng.standard_normal(3)
            )
            for ui in u
        )
        grasp = ws.ContactGrasp(contacts)
        fc = ws.ferrari_canny(grasp)
        if not fc.inside:
            continue
        from wrenchspace.wrench import gws_union

        pts = gws_union(grasp.contacts, grasp.com, fc.torque_scale)
        assert fc.epsilon == pytest.approx(facet_distance_brute_force(pts), rel=1e-6)
        checked += 1
    assert checked >= 2


def test_ferrari_canny_linf_matches_the_support_function(rng):
    # The joggled Minkowski hull's epsilon equals the exact support function of the sum,
    # minimised over the hull's facet normals (support of a sum = sum of supports).
    from wrenchspace.wrench import contact_generators, gws_hull, gws_minkowski

    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX), R)
    fc = ws.ferrari_canny(grasp, "Linf")
    assert fc.inside
    pts = gws_minkowski(grasp.contacts, grasp.com, fc.torque_scale)
    normals = gws_hull(pts, joggle=True).equations[:, :-1]
    sets = [
        np.vstack([np.zeros((1, 6)), g])
        for g in contact_generators(grasp.contacts, grasp.com, fc.torque_scale, at_max_force=True)
    ]
    support = sum((normals @ s.T).max(axis=1) for s in sets)
    assert fc.epsilon == pytest.approx(support.min(), rel=1e-6)


def test_ferrari_canny_scales_with_torque_scale_and_is_zero_without_closure():
    hard = antipodal(ws.PointWithFriction(MU, FMAX), R)
    assert ws.ferrari_canny(hard).epsilon == 0.0 and not ws.ferrari_canny(hard).inside
    soft = antipodal(ws.SoftPoint(MU, GAMMA, FMAX), R)
    fc = ws.ferrari_canny(soft)
    assert fc.inside and fc.torque_scale == pytest.approx(1 / R)
    assert ws.ferrari_canny(soft, torque_scale=10.0).torque_scale == 10.0
    assert ws.gws_volume(soft).volume > 0 and ws.gws_volume(hard).volume == 0.0


# -------------------------------------------------------------------- force closure


@given(st.floats(0.01, 3.0))
@settings(max_examples=15, deadline=None)
def test_hard_pair_is_never_force_closure_soft_pair_always(mu):
    # Singh & Ambike 2015 (golf ball): hard contacts rank 5, soft contacts rank 6.
    hard = ws.force_closure(antipodal(ws.PointWithFriction(mu), R))
    assert not hard.force_closure and hard.rank == 5
    soft = ws.force_closure(antipodal(ws.SoftPoint(mu, GAMMA), R))
    assert soft.force_closure and soft.rank == 6


def test_frictionless_box_face_centres_are_not_force_closure():
    box = ws.ContactGrasp(
        tuple(
            ws.Contact.at(ws.Frictionless(), -h * e, e)
            for h, e in zip(
                [0.05, 0.03, 0.02] * 2, np.vstack([np.eye(3), -np.eye(3)]), strict=True
            )
        )
    )
    for method in ("lp", "hull"):
        r = ws.force_closure(box, method=method)
        assert not r.force_closure and r.rank == 3


def test_force_closure_methods_agree(rng):
    # Three contacts on a sphere, normals inward and tilted at random: well spread and
    # little tilted they close (three frictional contacts can, Nguyen 1988), bunched or
    # tilted past the friction angle they do not. The draw must reach both outcomes, or
    # a method hard-wired to either answer would pass.
    verdicts = []
    for _ in range(40):
        p = rng.standard_normal((3, 3))
        p *= 0.03 / np.linalg.norm(p, axis=1, keepdims=True)
        n = -p / 0.03 + rng.uniform(0.0, 0.8) * rng.standard_normal((3, 3))
        grasp = ws.ContactGrasp(
            tuple(
                ws.Contact.at(ws.PointWithFriction(0.5, edges=6), pi, ni)
                for pi, ni in zip(p, n, strict=True)
            )
        )
        lp = ws.force_closure(grasp, "lp").force_closure
        assert lp == ws.force_closure(grasp, "hull").force_closure
        verdicts.append(lp)
    assert 5 <= sum(verdicts) <= 35


# ---------------------------------------------------------- caliber and intensity


def test_caliber_of_the_soft_pinch_is_sqrt2_r():
    # Hand-derived: G G^T has eigenvalues 2 (fx, fy, fz, tz) and 2 r^2 (the two tilts).
    for r in (0.01, 0.02135, 0.05):
        c = ws.grasp_caliber(antipodal(ws.SoftPoint(MU, GAMMA), r))
        assert c.caliber == pytest.approx(np.sqrt(2) * r)
        np.testing.assert_allclose(np.sort(c.singular_values)[2:], np.sqrt(2))
    assert ws.grasp_caliber(antipodal(ws.PointWithFriction(MU), R)).caliber == pytest.approx(
        0.0, abs=1e-12
    )


def test_intensity_of_a_pure_squeeze_and_with_a_load():
    grasp = antipodal(ws.SoftPoint(MU, GAMMA), R)
    squeeze = np.array([0, 0, 3.0, 0, 0, 0, 3.0, 0])  # both push 3 N: internal only
    r = ws.grasp_intensity(grasp, squeeze)
    assert r.intensity == pytest.approx(3.0 * np.sqrt(2))  # ||f_H|| = ||f_C||
    np.testing.assert_allclose(r.f_particular, 0, atol=1e-12)
    # Add tangential forces that carry a 2 N load: they are in the row space.
    f = squeeze + np.array([0, 1.0, 0, 0, 0, -1.0, 0, 0])
    r2 = ws.grasp_intensity(grasp, f)
    w = -grasp.grasp_map @ f
    assert r2.intensity == pytest.approx(3.0 * np.sqrt(2))
    np.testing.assert_allclose(r2.f_particular + r2.f_internal, f, atol=1e-12)
    assert abs(r2.f_particular @ r2.f_internal) < 1e-12
    assert r2.equilibrium_residual == pytest.approx(0.0, abs=1e-12)
    assert ws.grasp_intensity(grasp, f, w=w).intensity == pytest.approx(r2.intensity)
    with pytest.raises(ws.InvalidInputError, match="contact_forces"):
        ws.grasp_intensity(grasp, [1.0, 2.0])


# --------------------------------------------------------------------- load margin


def test_load_margin_of_a_pinch():
    # Two soft contacts pinching along x, their first cone edge along z: a weight along z
    # is held up to 2 mu f_max (closed form, as in test_task_scale_of_a_pinch_under_gravity),
    # so the margin of a weight m g is 2 mu f_max / (m g), linear cones and exact alike.
    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX), R, axis=0, tangent=(0, 0, 1))
    w = np.array([0, 0, -2.0, 0, 0, 0])
    expected = 2 * MU * FMAX / 2.0
    assert load_margin(grasp, w).margin == pytest.approx(expected, rel=1e-7)
    assert load_margin(grasp.exact(), w).margin == pytest.approx(expected, rel=1e-6)
    capped = load_margin(grasp, w / 100.0)
    assert capped.capped and capped.margin == LOAD_MARGIN_CAP
    # the fallback used when the LP back ends fail: bisection on the resistance QP
    bisected = quality.resistance._margin_by_bisection(grasp, w, LOAD_MARGIN_CAP, None, ws.tol)
    assert bisected == pytest.approx(expected, rel=2e-4)  # the QP verdict's tolerance
    # the margin and the resistance QP agree: s w is in the wrench set for s below the
    # margin (residual 0) and outside it above (a positive residual; the QP's verdict has a
    # tolerance of 1e-4 |w| in distance, which a direction grazing the set can stay under)
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(20):
        v = rng.standard_normal(6) * [2, 2, 2, 0.02, 0.02, 0.02]
        m = load_margin(grasp, v).margin
        if 0.0 < m < LOAD_MARGIN_CAP:
            checked += 1
            assert ws.wrench_resistance(grasp, 0.99 * m * v).resists
            outside = ws.wrench_resistance(grasp, 1.02 * m * v)
            assert outside.relative_residual > 1e-12
    assert checked > 5


def test_load_margin_is_zero_when_the_squeeze_alone_cannot_be_held():
    # MFE fixes each pad's load at the closing force: on a box tilted 20 deg in the pads and
    # held there, the pads' couple needs more friction than there is, so not even a zero
    # load is balanced (an infeasible program), which is a margin of 0, not a failure.
    import trimesh

    from wrenchspace.grasps import weight_wrench
    from wrenchspace.jaws import jaw_contacts

    box = ws.GraspableObject.from_mesh(trimesh.creation.box([0.03, 0.06, 0.06]), mass=0.1)
    t = np.radians(20)
    g = ws.ParallelJawGrasp([0, 0, 0], [np.cos(t), 0, np.sin(t)], [0, 1, 0])
    jc = jaw_contacts(box, g, ws.YUMI, "mfe", settle="none", rng=0)
    r = load_margin(jc.grasp, weight_wrench(0.1, box.com, box.com))
    assert r.margin == 0.0 and "infeasible" in r.solver


def test_an_lp_highs_cannot_decide_goes_to_clarabel(monkeypatch):
    # min -x - y  s.t. x + 2 y <= 4, 3 x + y <= 6, x, y >= 0: optimum at (1.6, 1.2), -2.8
    # (by hand: the two constraints' intersection); with x + y >= 5 added, infeasible.
    import scipy.optimize

    from wrenchspace import solvers

    real = scipy.optimize.linprog
    calls = []

    def undecided(*args, **kwargs):  # HiGHS's "model status unknown" (status 4)
        calls.append(1)
        res = real(*args, **kwargs)
        res.status, res.message = 4, "model_status is Unknown"
        return res

    monkeypatch.setattr(solvers, "linprog", undecided)
    sol = solvers.solve_lp(np.array([-1.0, -1.0]), A_ub=[[1, 2], [3, 1]], b_ub=[4, 6])
    assert calls and sol.solver == "clarabel" and sol.status == "optimal"
    np.testing.assert_allclose(sol.x, [1.6, 1.2], atol=1e-6)
    assert sol.objective == pytest.approx(-2.8, abs=1e-6)
    none = solvers.solve_lp(np.array([-1.0, -1.0]), A_ub=[[1, 2], [3, 1], [-1, -1]],
                            b_ub=[4, 6, -5])  # fmt: skip
    assert none.status == "infeasible" and none.solver == "clarabel"
    free = solvers.solve_lp(np.array([-1.0, 0.0]), A_eq=[[0, 1.0]], b_eq=[1.0])
    assert free.status == "unbounded"


class _FixedBox:
    """A contact model whose wrench set is the box ``|w - a|_inf <= 1`` about ``a = (5, 0,
    ..., 0)`` (``W = I``): a fixed load, so the set does not hold the zero wrench."""

    max_force = 1.0

    def wrench_set(self):
        from wrenchspace.contacts.base import WrenchSet

        a = np.array([5.0, 0, 0, 0, 0, 0])
        return WrenchSet(
            W=np.eye(6),
            F=np.vstack([np.eye(6), -np.eye(6)]),
            h=np.concatenate([a + 1.0, 1.0 - a]),
            E=np.zeros((0, 6)),
            e=np.zeros(0),
            cones=(),
            generators=a[None, :],
            max_force=1.0,
            linearisation="outer",
            error=0.0,
            fixed_load=True,
        )

    def exact(self):
        return self


def test_resists_load_agrees_with_the_qp_and_skips_it_where_the_margin_decides(monkeypatch):
    # resists_load: the load margin first, the resistance QP only where the margin leaves
    # the verdict open. Its verdicts must be the QP's (Dex-Net 3.0 Prop. 1), on loads
    # inside, near and outside the pinch's wrench set, and the QP must be skipped where
    # the margin is at least MARGIN_SURE on a set that holds the zero wrench.
    from wrenchspace.quality import MARGIN_SURE, resistance, resists_load

    grasp = antipodal(ws.SoftPoint(MU, GAMMA, FMAX), R, axis=0, tangent=(0, 0, 1))
    calls = []
    real = resistance.wrench_resistance
    monkeypatch.setattr(
        resistance, "wrench_resistance", lambda *a, **k: calls.append(1) or real(*a, **k)
    )
    rng = np.random.default_rng(11)
    skipped = asked = 0
    for scale in (0.2, 1.0, 5.0, 20.0):
        for _ in range(10):
            v = scale * rng.standard_normal(6) * [1, 1, 1, 0.01, 0.01, 0.01]
            before = len(calls)
            held, margin = resists_load(grasp, v)
            used_qp = len(calls) > before
            assert held == real(grasp, v).resists
            assert margin.margin == load_margin(grasp, v).margin
            if margin.margin >= MARGIN_SURE:
                assert held and not used_qp
                skipped += 1
            else:
                assert used_qp
                asked += 1
    assert skipped > 5 and asked > 5  # both branches reached
    # A fixed load whose set does not hold 0: the box about a = (5, 0, ...) resists the
    # load w = (-3, 0, ...) as s w for s in [4/3, 2] only (a contact at the COM in the
    # object's axes: G x = -s w with x in the box), so the margin is 2 and yet w itself
    # (s = 1, x = (3, 0, ...)) is not resisted: the margin alone would over-claim.
    box = ws.ContactGrasp((ws.Contact(_FixedBox(), np.eye(3), np.zeros(3)),))
    w = np.array([-3.0, 0, 0, 0, 0, 0])
    held, margin = resists_load(box, w)
    assert margin.margin == pytest.approx(2.0, rel=1e-7)
    assert not held and not real(box, w).resists
    assert resists_load(box, 1.5 * w)[0]  # x = (4.5, 0, ...): in the box, by the QP
