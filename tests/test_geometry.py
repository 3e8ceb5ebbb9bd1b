"""Frame changes, contact frames, exponential maps and sampling (wrenchspace.geometry)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from wrenchspace import geometry as g
from wrenchspace.errors import InvalidInputError

finite = st.floats(-2.0, 2.0, allow_nan=False)
vec3 = arrays(np.float64, 3, elements=finite)
vec6 = arrays(np.float64, 6, elements=finite)


def pose(rv, p):
    return g.so3_exp(rv), p


def test_skew_is_the_cross_product(rng):
    a, b = rng.standard_normal((2, 5, 3))
    np.testing.assert_allclose(g.skew(a) @ b[..., None], np.cross(a, b)[..., None], atol=1e-14)
    np.testing.assert_allclose(g.unskew(g.skew(a)), a)


@given(vec3, vec3, vec3, vec3)
def test_poses_compose_and_invert(rv1, p1, rv2, p2):
    R1, R2 = g.so3_exp(rv1), g.so3_exp(rv2)
    R, p = g.compose_poses(R1, p1, R2, p2)
    # Same as multiplying homogeneous matrices (an independent computation).
    np.testing.assert_allclose(
        g.pose_matrix(R, p), g.pose_matrix(R1, p1) @ g.pose_matrix(R2, p2), atol=1e-12
    )
    Ri, pi = g.invert_pose(R, p)
    R_id, z = g.compose_poses(R, p, Ri, pi)
    np.testing.assert_allclose(R_id, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(z, 0.0, atol=1e-12)


@given(vec3, vec3, vec3, vec3, vec6)
def test_wrench_transforms_compose_and_invert(rv1, p1, rv2, p2, w):
    R1, R2 = g.so3_exp(rv1), g.so3_exp(rv2)
    X12 = g.wrench_transform(R1, p1) @ g.wrench_transform(R2, p2)
    np.testing.assert_allclose(
        X12, g.wrench_transform(*g.compose_poses(R1, p1, R2, p2)), atol=1e-12
    )
    back = g.wrench_transform(*g.invert_pose(R1, p1)) @ g.wrench_transform(R1, p1) @ w
    np.testing.assert_allclose(back, w, atol=1e-11)


@given(vec3, vec3, vec6, vec6)
def test_wrench_and_twist_transforms_preserve_power(rv, p, w, V):
    R = g.so3_exp(rv)
    w_A = g.wrench_transform(R, p) @ w
    V_A = g.twist_transform(R, p) @ V
    assert w_A @ V_A == pytest.approx(w @ V, abs=1e-10)


def test_wrench_transform_is_force_and_moment(rng):
    # Brute force: the moment about A's origin of a force f applied at point p (plus a couple).
    R = g.sample_rotations(1, rng)[0]
    p = rng.standard_normal(3)
    f, tau = rng.standard_normal((2, 3))
    w_A = g.transform_wrenches(R, p, np.concatenate([f, tau]))
    np.testing.assert_allclose(w_A[:3], R @ f)
    np.testing.assert_allclose(w_A[3:], np.cross(p, R @ f) + R @ tau)


def test_contact_frame_axes(rng):
    n = rng.standard_normal((50, 3))
    R, _ = g.contact_frame(np.zeros((50, 3)), n)
    np.testing.assert_allclose(R[..., 2], n / np.linalg.norm(n, axis=1, keepdims=True))
    np.testing.assert_allclose(
        np.swapaxes(R, 1, 2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0)
    # Deterministic: the same normal gives the same frame.
    R2, _ = g.contact_frame(np.zeros((50, 3)), n)
    np.testing.assert_array_equal(R, R2)


def test_contact_frame_tangent_hint_is_projected():
    R, _ = g.contact_frame([0, 0, 0], [0, 0, 2.0], tangent=[1.0, 1.0, 5.0])
    np.testing.assert_allclose(R[:, 0], [2**-0.5, 2**-0.5, 0.0])
    np.testing.assert_allclose(R[:, 2], [0, 0, 1.0])


def test_contact_frame_rejects_bad_normals_and_tangents():
    with pytest.raises(InvalidInputError, match="normal"):
        g.contact_frame([0, 0, 0], [0, 0, 0])
    with pytest.raises(InvalidInputError, match="tangent"):
        g.contact_frame([0, 0, 0], [0, 0, 1], tangent=[0, 0, 3])
    with pytest.raises(InvalidInputError, match="position"):
        g.contact_frame([0, np.nan, 0], [0, 0, 1])


@settings(max_examples=50)
@given(vec6)
def test_se3_exp_log_round_trip(xi):
    xi = xi.copy()
    if np.linalg.norm(xi[3:]) > 3.0:  # stay away from the angle-pi cut of the log
        xi[3:] *= 3.0 / np.linalg.norm(xi[3:])
    R, p = g.se3_exp(xi)
    np.testing.assert_allclose(g.se3_log(R, p), xi, atol=1e-9)


def test_se3_exp_matches_matrix_exponential(rng):
    # Independent value: scipy's matrix exponential of the 4x4 twist matrix.
    from scipy.linalg import expm

    for xi in rng.standard_normal((5, 6)):
        M = np.zeros((4, 4))
        M[:3, :3] = g.skew(xi[3:])
        M[:3, 3] = xi[:3]
        R, p = g.se3_exp(xi)
        np.testing.assert_allclose(g.pose_matrix(R, p), expm(M), atol=1e-12)
    R, p = g.se3_exp(np.array([1.0, 2.0, 3.0, 1e-9, 0, 0]))  # small-angle series branch
    np.testing.assert_allclose(p, [1.0, 2.0, 3.0], atol=1e-8)


def test_so3_exp_of_one_vector_is_the_batched_one_to_the_bit(rng):
    # One vector goes through scalar arithmetic (the settling descent's steps), a batch
    # through scipy's Rotation: the same operations, so the same bits, on angles from
    # 1e-9 rad (the Taylor branch, below 1e-3) to 3 rad; both are the matrix exponential
    # of the skew matrix (an independent value, scipy.linalg.expm).
    from scipy.linalg import expm

    w = rng.standard_normal((4000, 3)) * 10.0 ** rng.uniform(-9, 0.5, (4000, 1))
    w[:2] = [[1e-3, 0, 0], [0, 0, 0]]  # the branch point and the identity
    batched = g.so3_exp(w)
    one = np.stack([g.so3_exp(v) for v in w])
    np.testing.assert_array_equal(one, batched)
    for v, R in zip(w[::400], one[::400], strict=True):
        np.testing.assert_allclose(R, expm(g.skew(v)), atol=1e-14)


def test_sampling_is_uniform_and_seeded():
    v = g.sample_unit_vectors(20000, 1)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0)
    # Uniform on the sphere: mean 0 and second moment I/3 (standard error ~0.004).
    np.testing.assert_allclose(v.mean(axis=0), 0.0, atol=0.02)
    np.testing.assert_allclose(v.T @ v / len(v), np.eye(3) / 3, atol=0.02)
    R = g.sample_rotations(20000, 2)
    np.testing.assert_allclose(np.linalg.det(R), 1.0)
    # Haar measure: E[R] = 0 and E[trace R] = 0.
    np.testing.assert_allclose(R.mean(axis=0), 0.0, atol=0.02)
    np.testing.assert_array_equal(g.sample_rotations(3, 7), g.sample_rotations(3, 7))


def test_perturb_pose_statistics_and_seed():
    R0, p0 = g.so3_exp([0.3, -0.2, 0.1]), np.array([0.1, 0.2, 0.3])
    R, p = g.perturb_pose(R0, p0, 0.003, 0.01, 5000, rng=3)
    _, p2 = g.perturb_pose(R0, p0, 0.003, 0.01, 5000, rng=3)
    np.testing.assert_array_equal(p, p2)
    # Body-frame perturbation: the log of X0^-1 X has the stated standard deviations.
    Ri, pi = g.invert_pose(R0, p0)
    xi = g.se3_log(*g.compose_poses(Ri, pi, R, p))
    np.testing.assert_allclose(xi.std(axis=0), [0.003] * 3 + [0.01] * 3, rtol=0.05)
    Rz, _ = g.perturb_pose(R0, p0, 0.0, 0.0, 2, rng=0)
    np.testing.assert_allclose(Rz, np.broadcast_to(R0, (2, 3, 3)))
    with pytest.raises(InvalidInputError, match="sigma_translation"):
        g.perturb_pose(R0, p0, -1.0, 0.0, 2)
