"""Rigid-body geometry: SE(3) poses, wrench and twist transforms, contact frames, sampling.

The functional layer under every model (as ``spatialmath.base`` is under its classes).
Names follow the monogram notation: ``R_AB, p_AB`` is the pose of frame B in frame A
(``x_A = R_AB x_B + p_AB``), ``w_B`` a wrench expressed in B.

Conventions (see DESIGN.md):

- a wrench is ``w = [f; tau]`` (force first), a twist ``V = [v; omega]`` (linear first);
- the wrench transform is ``w_A = [[R, 0], [skew(p) R, R]] w_B`` and the twist transform
  (adjoint) ``V_A = [[R, skew(p) R], [0, R]] V_B``; they preserve power,
  ``w_A . V_A = w_B . V_B``. :func:`wrench_transform` is *the* frame change for wrenches:
  nothing else in the package re-derives it;
- contact frames have z along the inward surface normal (into the object).

Every function is batched over leading axes: ``R`` may be ``(..., 3, 3)`` with ``p``
``(..., 3)``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from ._validate import RNG
from .errors import InvalidInputError
from .tolerances import tol

__all__ = [
    "compose_poses",
    "contact_frame",
    "cross",
    "fibonacci_sphere",
    "invert_pose",
    "perturb_pose",
    "pose_from_matrix",
    "pose_matrix",
    "sample_rotations",
    "sample_unit_vectors",
    "se3_exp",
    "se3_log",
    "skew",
    "so3_exp",
    "so3_log",
    "transform_points",
    "transform_wrenches",
    "twist_transform",
    "unskew",
    "wrench_transform",
]


def _vec3(v: ArrayLike, name: str) -> NDArray[np.float64]:
    a = np.asarray(v, dtype=float)
    if a.shape[-1:] != (3,):
        raise InvalidInputError(f"{name}: expected shape (..., 3), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InvalidInputError(f"{name}: must be finite, got {a.tolist()}")
    return a


def cross(a: NDArray, b: NDArray) -> NDArray[np.float64]:
    """``a x b`` for ``(..., 3)`` arrays (``numpy.cross`` without its axis handling, which
    costs more than the product on the small arrays of the hot paths)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def corner_bounds(a: NDArray) -> tuple[NDArray, NDArray]:
    """The least and greatest of each triangle's three corner values, ``a`` ``(m, 3)`` or
    ``(m, 3, k)`` (three elementwise comparisons: a numpy reduction over the short axis
    costs ten times more)."""
    lo = np.minimum(np.minimum(a[:, 0], a[:, 1]), a[:, 2])
    hi = np.maximum(np.maximum(a[:, 0], a[:, 1]), a[:, 2])
    return lo, hi


def skew(v: ArrayLike) -> NDArray[np.float64]:
    """Skew-symmetric matrix ``[v]x`` with ``[v]x u = v x u``.

    Args:
        v: ``(..., 3)`` vectors.

    Returns:
        ``(..., 3, 3)`` matrices.
    """
    v = np.asarray(v, dtype=float)
    S = np.zeros((*v.shape[:-1], 3, 3))
    S[..., 0, 1] = -v[..., 2]
    S[..., 0, 2] = v[..., 1]
    S[..., 1, 0] = v[..., 2]
    S[..., 1, 2] = -v[..., 0]
    S[..., 2, 0] = -v[..., 1]
    S[..., 2, 1] = v[..., 0]
    return S


def unskew(S: ArrayLike) -> NDArray[np.float64]:
    """Inverse of :func:`skew`: the vector of the skew part of ``(..., 3, 3)`` matrices."""
    S = np.asarray(S, dtype=float)
    return 0.5 * np.stack(
        [S[..., 2, 1] - S[..., 1, 2], S[..., 0, 2] - S[..., 2, 0], S[..., 1, 0] - S[..., 0, 1]],
        axis=-1,
    )


# --------------------------------------------------------------------------- poses


def invert_pose(R_AB: ArrayLike, p_AB: ArrayLike) -> tuple[NDArray, NDArray]:
    """Pose of A in B from the pose of B in A: ``(R^T, -R^T p)``."""
    R_AB = np.asarray(R_AB, dtype=float)
    p_AB = np.asarray(p_AB, dtype=float)
    R_BA = np.swapaxes(R_AB, -1, -2)
    return R_BA, -np.einsum("...ij,...j->...i", R_BA, p_AB)


def compose_poses(
    R_AB: ArrayLike, p_AB: ArrayLike, R_BC: ArrayLike, p_BC: ArrayLike
) -> tuple[NDArray, NDArray]:
    """Pose of C in A from the poses of B in A and of C in B."""
    R_AB = np.asarray(R_AB, dtype=float)
    R_AC = R_AB @ np.asarray(R_BC, dtype=float)
    p_AC = np.einsum("...ij,...j->...i", R_AB, np.asarray(p_BC, dtype=float)) + p_AB
    return R_AC, p_AC


def pose_matrix(R: ArrayLike, p: ArrayLike) -> NDArray[np.float64]:
    """Homogeneous ``(..., 4, 4)`` matrix of a pose ``(R, p)``."""
    R = np.asarray(R, dtype=float)
    p = np.asarray(p, dtype=float)
    T = np.zeros((*R.shape[:-2], 4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def pose_from_matrix(T: ArrayLike) -> tuple[NDArray, NDArray]:
    """``(R, p)`` of homogeneous ``(..., 4, 4)`` matrices."""
    T = np.asarray(T, dtype=float)
    if T.shape[-2:] != (4, 4):
        raise InvalidInputError(f"pose: expected shape (..., 4, 4), got {T.shape}")
    return T[..., :3, :3].copy(), T[..., :3, 3].copy()


def transform_points(R_AB: ArrayLike, p_AB: ArrayLike, x_B: ArrayLike) -> NDArray[np.float64]:
    """Points ``x_B`` (``(..., 3)``) expressed in A: ``R_AB x_B + p_AB``."""
    return np.einsum("...ij,...j->...i", np.asarray(R_AB, float), np.asarray(x_B, float)) + p_AB


# ------------------------------------------------------------ wrenches and twists


def wrench_transform(R_AB: ArrayLike, p_AB: ArrayLike) -> NDArray[np.float64]:
    """The 6x6 matrix taking a wrench in B to the same wrench expressed in A.

    ``w_A = [[R, 0], [skew(p) R, R]] w_B`` with ``(R, p) = (R_AB, p_AB)``: the force is
    rotated and the torque gains the moment ``p x f`` of the force about A's origin.

    Args:
        R_AB: ``(..., 3, 3)`` rotation of B in A.
        p_AB: ``(..., 3)`` origin of B in A, metres.

    Returns:
        ``(..., 6, 6)`` matrices. The inverse transform is
        ``wrench_transform(*invert_pose(R_AB, p_AB))``.
    """
    R = np.asarray(R_AB, dtype=float)
    p = np.asarray(p_AB, dtype=float)
    X = np.zeros((*np.broadcast_shapes(R.shape[:-2], p.shape[:-1]), 6, 6))
    X[..., :3, :3] = R
    X[..., 3:, 3:] = R
    X[..., 3:, :3] = skew(p) @ R
    return X


def twist_transform(R_AB: ArrayLike, p_AB: ArrayLike) -> NDArray[np.float64]:
    """The adjoint ``(..., 6, 6)`` taking a twist ``[v; omega]`` in B to A.

    ``V_A = [[R, skew(p) R], [0, R]] V_B``. It is the inverse transpose of
    :func:`wrench_transform`, so ``w_A . V_A = w_B . V_B`` (power is frame independent).
    """
    # The adjoint is the transpose of the wrench transform of the inverse pose.
    return np.swapaxes(wrench_transform(*invert_pose(R_AB, p_AB)), -1, -2)


def transform_wrenches(R_AB: ArrayLike, p_AB: ArrayLike, w_B: ArrayLike) -> NDArray[np.float64]:
    """Wrenches ``w_B`` (``(..., 6)``) expressed in A, by :func:`wrench_transform`."""
    return np.einsum("...ij,...j->...i", wrench_transform(R_AB, p_AB), np.asarray(w_B, float))


# ------------------------------------------------------------------ contact frames


def contact_frame(
    position: ArrayLike, normal: ArrayLike, tangent: ArrayLike | None = None
) -> tuple[NDArray, NDArray]:
    """Contact frame from a point and an inward normal.

    z is the normalised inward normal; x is ``tangent`` projected onto the tangent plane
    and normalised, or, without a hint, the world axis least aligned with z (lowest index
    on ties) projected likewise; ``y = z x x``.

    Args:
        position: ``(..., 3)`` contact points, metres.
        normal: ``(..., 3)`` inward normals (any non-zero length).
        tangent: optional ``(..., 3)`` hints for the x axis (first cone edge).

    Returns:
        ``(R_OC, p_OC)``: ``(..., 3, 3)`` rotations whose columns are the frame axes, and
        the positions.

    Raises:
        InvalidInputError: a zero normal, or a tangent hint parallel to the normal.
    """
    p = _vec3(position, "position")
    n = _vec3(normal, "normal")
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    if np.any(norm <= tol.zero):
        raise InvalidInputError(f"normal: must be non-zero, got {n.tolist()}")
    z = n / norm
    if tangent is None:
        idx = np.argmin(np.abs(z), axis=-1)
        hint = np.eye(3)[idx]
    else:
        hint = np.broadcast_to(_vec3(tangent, "tangent"), z.shape)
    x = hint - np.sum(hint * z, axis=-1, keepdims=True) * z
    xn = np.linalg.norm(x, axis=-1, keepdims=True)
    if np.any(xn <= tol.zero * np.maximum(1.0, np.linalg.norm(hint, axis=-1, keepdims=True))):
        raise InvalidInputError(
            f"tangent: must not be parallel to the normal, got tangent "
            f"{np.asarray(tangent).tolist()} for normal {n.tolist()}"
        )
    x = x / xn
    y = cross(z, x)
    R = np.stack([x, y, z], axis=-1)
    return R, np.broadcast_to(p, z.shape).copy()


# ------------------------------------------------------------------------ sampling


def sample_unit_vectors(n: int, rng: RNG = 0, dim: int = 3) -> NDArray[np.float64]:
    """``(n, dim)`` unit vectors uniform on the sphere (normalised Gaussians).

    Args:
        n: number of samples.
        rng: ``numpy.random.Generator``, seed or ``None`` (default 0; see ``RNG``).
        dim: ambient dimension.
    """
    rng = np.random.default_rng(rng)
    v = rng.standard_normal((int(n), int(dim)))
    norms = np.linalg.norm(v, axis=1, keepdims=True)
    # A Gaussian sample of exactly zero has probability 0; guard anyway.
    bad = norms[:, 0] == 0.0
    v[bad] = np.eye(dim)[0]
    norms[bad] = 1.0
    return v / norms


def sample_rotations(n: int, rng: RNG = 0) -> NDArray[np.float64]:
    """``(n, 3, 3)`` rotations uniform (Haar) on SO(3), from uniform unit quaternions."""
    q = sample_unit_vectors(n, rng, dim=4)
    return Rotation.from_quat(q).as_matrix().reshape(int(n), 3, 3)


# ------------------------------------------------------------- exponential maps


def so3_exp(omega: ArrayLike) -> NDArray[np.float64]:
    """Rotation ``exp([omega]x)`` of rotation vectors ``(..., 3)`` (Rodrigues)."""
    w = np.asarray(omega, dtype=float)
    if w.shape == (3,):  # one vector, as the settling descent's steps: scalar arithmetic
        return _so3_exp_one(float(w[0]), float(w[1]), float(w[2]))
    flat = w.reshape(-1, 3)
    return Rotation.from_rotvec(flat).as_matrix().reshape(*w.shape[:-1], 3, 3)


def _so3_exp_one(x: float, y: float, z: float) -> NDArray[np.float64]:
    """:func:`so3_exp` of one vector through its unit quaternion
    ``(sin(t/2) omega / t, cos(t/2))`` (``t = |omega|``; below 1e-3 rad ``sin(t/2) / t``
    by its Taylor series) and the quaternion's rotation matrix: the arithmetic of scipy's
    ``Rotation.from_rotvec(...).as_matrix()``, operation for operation, in Python floats
    (a fifth of its cost for one vector; ``test_geometry`` checks the two agree)."""
    angle = math.sqrt(x * x + y * y + z * z)
    if angle <= 1e-3:
        a2 = angle * angle
        scale = 0.5 - a2 / 48 + a2 * a2 / 3840
    else:
        scale = math.sin(angle / 2) / angle
    qx, qy, qz, qw = x * scale, y * scale, z * scale, math.cos(angle / 2)
    x2, y2, z2, w2 = qx * qx, qy * qy, qz * qz, qw * qw
    xy, zw, xz, yw, yz, xw = qx * qy, qz * qw, qx * qz, qy * qw, qy * qz, qx * qw
    return np.array(
        [
            [x2 - y2 - z2 + w2, 2 * (xy - zw), 2 * (xz + yw)],
            [2 * (xy + zw), -x2 + y2 - z2 + w2, 2 * (yz - xw)],
            [2 * (xz - yw), 2 * (yz + xw), -x2 - y2 + z2 + w2],
        ]
    )


def so3_log(R: ArrayLike) -> NDArray[np.float64]:
    """Rotation vectors ``(..., 3)`` of rotations ``(..., 3, 3)``, angles in ``[0, pi]``."""
    R = np.asarray(R, dtype=float)
    flat = R.reshape(-1, 3, 3)
    return Rotation.from_matrix(flat).as_rotvec().reshape(*R.shape[:-2], 3)


def _se3_left_jacobian_coeffs(theta: NDArray) -> tuple[NDArray, NDArray]:
    """``a = (1 - cos t)/t^2`` and ``b = (t - sin t)/t^3`` with series near 0."""
    small = theta < 1e-4
    t = np.where(small, 1.0, theta)
    t2 = theta * theta
    a = np.where(small, 0.5 - t2 / 24.0, (1.0 - np.cos(t)) / t**2)
    b = np.where(small, 1.0 / 6.0 - t2 / 120.0, (t - np.sin(t)) / t**3)
    return a, b


def se3_exp(xi: ArrayLike) -> tuple[NDArray, NDArray]:
    """Pose ``exp(xi)`` of twists ``xi = [v; omega]`` (``(..., 6)``).

    ``R = exp([omega]x)``, ``p = V v`` with ``V = I + a [omega]x + b [omega]x^2``,
    ``a = (1 - cos t)/t^2``, ``b = (t - sin t)/t^3``, ``t = |omega|``.
    """
    xi = np.asarray(xi, dtype=float)
    v, w = xi[..., :3], xi[..., 3:]
    theta = np.linalg.norm(w, axis=-1)
    a, b = _se3_left_jacobian_coeffs(theta)
    W = skew(w)
    V = np.eye(3) + a[..., None, None] * W + b[..., None, None] * (W @ W)
    return so3_exp(w), np.einsum("...ij,...j->...i", V, v)


def se3_log(R: ArrayLike, p: ArrayLike) -> NDArray[np.float64]:
    """Twists ``[v; omega]`` (``(..., 6)``) with ``se3_exp(xi) == (R, p)``."""
    w = so3_log(R)
    theta = np.linalg.norm(w, axis=-1)
    a, b = _se3_left_jacobian_coeffs(theta)
    W = skew(w)
    V = np.eye(3) + a[..., None, None] * W + b[..., None, None] * (W @ W)
    v = np.linalg.solve(V, np.asarray(p, dtype=float)[..., None])[..., 0]
    return np.concatenate([v, w], axis=-1)


def perturb_pose(
    R: ArrayLike,
    p: ArrayLike,
    sigma_translation: float,
    sigma_rotation: float,
    n: int,
    rng: RNG = 0,
) -> tuple[NDArray, NDArray]:
    """``n`` small random perturbations of a pose through the SE(3) exponential map.

    ``X_i = X exp(xi_i)`` with ``xi_i = [v_i; omega_i]``, ``v_i ~ N(0, sigma_translation^2 I)``
    and ``omega_i ~ N(0, sigma_rotation^2 I)``: perturbations in the body frame of X.

    Args:
        R: the nominal pose's rotation, ``(3, 3)``.
        p: the nominal pose's translation, ``(3,)``.
        sigma_translation: standard deviation of each translation component, metres.
        sigma_rotation: standard deviation of each rotation-vector component, radians.
        n: number of samples.
        rng: ``numpy.random.Generator``, seed or ``None`` (default 0; see ``RNG``).

    Returns:
        ``(n, 3, 3)`` rotations and ``(n, 3)`` positions.
    """
    for name, value in (
        ("sigma_translation", sigma_translation),
        ("sigma_rotation", sigma_rotation),
    ):
        if not np.isfinite(value) or value < 0:
            raise InvalidInputError(f"{name}: must be finite and >= 0, got {value}")
    rng = np.random.default_rng(rng)
    xi = rng.standard_normal((int(n), 6)) * np.repeat([sigma_translation, sigma_rotation], 3)
    dR, dp = se3_exp(xi)
    return compose_poses(np.asarray(R, float), np.asarray(p, float), dR, dp)


def fibonacci_sphere(k: int) -> np.ndarray:
    """``(k, 3)`` nearly evenly spread unit vectors (the Fibonacci lattice)."""
    i = np.arange(k) + 0.5
    z = 1.0 - 2.0 * i / k
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])
