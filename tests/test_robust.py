"""Reliability under uncertainty: closed forms on a box, reproducibility, intervals."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import trimesh

import wrenchspace as ws
from wrenchspace.errors import InvalidInputError
from wrenchspace.grippers import ParallelJawGripper
from wrenchspace.robust import (
    NOMINAL,
    Uncertainty,
    perturbed_samples,
    reliability,
    wilson_interval,
)

X = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
#: Translations only: a tilted pad touches a flat face along one edge, which the closed
#: forms below leave out.
SHIFT = Uncertainty(sigma_r=0.003, rotation_per_metre=0.0)


def box(mass: float, mu: float) -> ws.GraspableObject:
    # 30 mm: the open jaws (50 mm) clear it even with the grasp moved by a few mm.
    return ws.GraspableObject.from_mesh(trimesh.creation.box([0.03] * 3), mass=mass, mu=mu)


def test_light_box_with_ample_friction_always_holds():
    r = reliability(box(0.1, 1.0), X, ws.YUMI, ["point", "6dfc"], n=20, rng=1)
    np.testing.assert_array_equal(r.q, 1.0)
    assert r.misses == 0 and r.held.shape == (2, 1, 20)


@pytest.mark.parametrize("model", ["point", "6dfc"])
def test_box_fails_when_friction_or_force_is_too_small(model):
    # Closed form for a centred grasp on a box: the jaws hold the weight m g by friction
    # alone iff m g <= 2 mu f_C. Here m g = 4.9 N: mu = 0.1 with 20 N gives 4 N (fails),
    # and mu = 0.5 with 4 N of closing force gives 4 N (fails).
    kw = {"uncertainty": SHIFT, "n": 10, "rng": 2}
    assert reliability(box(0.5, 0.1), X, ws.YUMI, model, **kw).q[0, 0] == 0.0
    weak = ParallelJawGripper(max_force=4.0)
    assert reliability(box(0.5, 0.5), X, weak, model, **kw).q[0, 0] == 0.0
    assert reliability(box(0.5, 0.5), X, ws.YUMI, model, **kw).q[0, 0] == 1.0


def test_tilted_pads_cost_reliability_only_on_a_fixed_object():
    # With rotations as well, some samples press a face with one edge of the pad only. A box
    # held fixed at the commanded pose (the 6DFC paper's assumption) then slips in some of
    # them; a free box turns flat against the pads while they close and holds in all.
    fixed = reliability(box(1.5, 0.5), X, ws.YUMI, "6dfc", n=20, rng=3, settle="none")
    assert 0.0 < fixed.q[0, 0] < 1.0
    free = reliability(box(1.5, 0.5), X, ws.YUMI, "6dfc", n=20, rng=3)
    assert free.q[0, 0] == 1.0
    assert np.nanmax(free.turned) > np.radians(1.0)  # the samples did tilt the pads


def test_reliability_is_monotone_in_the_closing_force():
    obj = box(0.6, 0.5)  # needs 2 mu f_C >= 5.9 N, i.e. f_C >= 5.9 N, more with offsets
    qs = [
        reliability(
            obj, X, ParallelJawGripper(max_force=f), "6dfc", uncertainty=SHIFT, n=20, rng=3
        ).q[0, 0]
        for f in (3.0, 6.0, 6.5, 8.0, 20.0)
    ]
    assert qs[0] == 0.0 and qs[-1] == 1.0
    assert all(a <= b for a, b in itertools.pairwise(qs))


def test_nominal_reliability_is_the_resistance_answer():
    obj = box(0.5, 0.5)
    for mass in (0.5, 2.5):
        o = ws.GraspableObject(obj.mesh, mass, obj.com, obj.mu)
        r = reliability(o, X, ws.YUMI, "6dfc", uncertainty=NOMINAL, n=1, rng=0)
        assert r.q[0, 0] == float(ws.resists_gravity(o, X, ws.YUMI, "6dfc", rng=r.n).resists)


def test_reproducible_and_gravity_per_pose():
    obj = box(1.5, 0.5)
    u = Uncertainty(sigma_r=0.004, sigma_mu=0.1, sigma_mass=0.2, sigma_com=0.003)
    g = np.array([[0, 0, -9.81], [0, -9.81, 0]])
    a = reliability(obj, X, ws.YUMI, ["point", "6dfc"], uncertainty=u, n=12, gravity=g, rng=7)
    b = reliability(obj, X, ws.YUMI, ["point", "6dfc"], uncertainty=u, n=12, gravity=g, rng=7)
    np.testing.assert_array_equal(a.held, b.held)
    assert a.q.shape == (2, 2)
    assert np.all((a.low <= a.q) & (a.q <= a.high))


def test_perturbations_follow_the_settings():
    obj = box(1.0, 0.3)
    u = Uncertainty(sigma_r=0.002, sigma_mu=0.5, mu_min=0.1, sigma_mass=0.1, sigma_com=0.001)
    s = perturbed_samples(obj, X, u, 4000, 0)
    mus = np.array([x.mu for x in s])
    assert mus.min() >= 0.1  # truncated Gaussian
    centres = np.array([x.grasp.center for x in s])
    assert np.std(centres, axis=0) == pytest.approx([0.002] * 3, rel=0.1)
    assert np.std([x.mass for x in s]) == pytest.approx(0.1, rel=0.1)
    assert all(np.allclose(x.R_obj, np.eye(3)) for x in s[:10])  # no object pose error


def test_rotation_noise_apart_from_the_translation_and_the_weight_noise():
    from wrenchspace.geometry import so3_log

    obj = box(1.0, 0.3)
    angles = {}
    for name, u in (
        ("tied", Uncertainty(sigma_r=0.003)),  # 10 rad/m x 3 mm = 0.03 rad per axis
        ("apart", Uncertainty(sigma_r=0.003, sigma_rotation=0.1)),
        ("none", Uncertainty(sigma_r=0.003, sigma_rotation=0.0)),
    ):
        s = perturbed_samples(obj, X, u, 3000, 1)
        omega = np.array([so3_log(X.rotation.T @ x.grasp.rotation) for x in s])
        angles[name] = np.std(omega, axis=0)
        # the translation is sigma_r per axis whatever the rotation
        centres = np.array([x.grasp.center for x in s])
        assert np.std(centres, axis=0) == pytest.approx([0.003] * 3, rel=0.1)
    assert angles["tied"] == pytest.approx([0.03] * 3, rel=0.1)
    assert angles["apart"] == pytest.approx([0.1] * 3, rel=0.1)
    assert np.all(angles["none"] < 1e-12)
    # 0.01 N per axis on a 1 kg object's weight moves its gravity by 0.01 m/s^2 per axis
    u = Uncertainty(sigma_r=0.0, sigma_gravity=0.01)
    g = np.array([0.0, 0.0, -9.81])
    tilt = np.array([x.gravity(g) - g for x in perturbed_samples(obj, X, u, 3000, 2)])
    assert obj.mass == 1.0 and np.std(tilt, axis=0) == pytest.approx([0.01] * 3, rel=0.1)


def test_wilson_interval_reference_values():
    # Wilson (1927) 95 % interval for 5 of 10: [0.2366, 0.7634]; for 0 of 10: [0, 0.2775].
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)


def test_bad_input():
    with pytest.raises(InvalidInputError, match="sigma_r"):
        Uncertainty(sigma_r=-1)
    with pytest.raises(InvalidInputError, match="gravity"):
        reliability(box(0.1, 0.5), X, ws.YUMI, gravity=[1, 2])
    with pytest.raises(InvalidInputError, match="n"):
        reliability(box(0.1, 0.5), X, ws.YUMI, n=0)


def test_a_grasps_samples_depend_on_the_grasp_not_on_its_row_or_the_other_models():
    from wrenchspace.evaluation import predict
    from wrenchspace.io.dataset import Dataset, LabelledGrasp

    obj = ws.GraspableObject.from_mesh(trimesh.creation.icosphere(3, radius=0.015), mass=0.4)
    grasps = [
        LabelledGrasp(
            "ball",
            ws.ParallelJawGrasp([0, 0, 0.002 * k], [1, 0, 0]),
            1.0,
            np.array([0, 0, -9.81]),
            row=k + 1,
        )
        for k in range(3)
    ]
    ds = Dataset(None, ws.YUMI, {"ball": obj}, grasps)
    u = Uncertainty(sigma_r=0.004, sigma_mu=0.15)
    alone = predict(ds, ["6dfc"], robust=8, uncertainty=u, rng=5)[:, 0]
    with_others = predict(ds, ["mfe", "point", "6dfc"], robust=8, uncertainty=u, rng=5)[:, 2]
    np.testing.assert_array_equal(alone, with_others)
    moved = Dataset(None, ws.YUMI, {"ball": obj}, grasps[::-1])
    np.testing.assert_array_equal(
        predict(moved, ["6dfc"], robust=8, uncertainty=u, rng=5)[::-1, 0], alone
    )
    assert alone.max() > 0.0 and alone.min() < 1.0  # the samples reach both outcomes


def _same(a, b):
    for field in ("q", "low", "high", "held", "margins", "turned"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)
    assert a.failures == b.failures and a.models == b.models and a.n == b.n


@pytest.mark.parametrize("uncertainty", ["default", "nominal"])
def test_many_grasps_at_once_give_each_grasp_its_own_answer(uncertainty):
    # reliability_many engages every sample of every grasp together (the closings in
    # lockstep); each grasp must get exactly what reliability gives it alone, whatever
    # the batch, including its failed samples and several gravities.
    from wrenchspace.bundled import bundled
    from wrenchspace.robust import reliability_many
    from wrenchspace.sampling import antipodal_grasps

    mug = bundled("mug")
    grasps = antipodal_grasps(mug, ws.YUMI, 6, rng=3)
    u = ws.NOMINAL if uncertainty == "nominal" else None
    gravities = [[0, 0, -9.81]] * 5 + [[[0, 0, -9.81], [9.81, 0, 0]]]
    seeds = [11, 12, 13, 14, 15, 16]
    kw = {"uncertainty": u, "n": 4, "lift_accel": 1.0}
    many = reliability_many(
        mug, grasps, ws.YUMI, ["point", "6dfc"], rngs=seeds, gravities=gravities, **kw
    )
    alone = [
        reliability(mug, g, ws.YUMI, ["point", "6dfc"], rng=s, gravity=gv, **kw)
        for g, s, gv in zip(grasps, seeds, gravities, strict=True)
    ]
    for a, b in zip(many, alone, strict=True):
        _same(a, b)
    assert many[-1].q.shape == (2, 2)
    if uncertainty == "default":  # the batch reaches failed samples and mixed answers
        assert sum(r.misses for r in many) > 0
        assert len({float(r.q[1, 0]) for r in many}) > 1
    with pytest.raises(InvalidInputError, match="rngs: expected one per grasp"):
        reliability_many(mug, grasps, ws.YUMI, rngs=seeds[:2])
