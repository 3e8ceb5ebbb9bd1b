"""Samplers of the limit surface: the 6DFC paper's (:func:`sample_6dfc`), a dense one, and
Xu et al.'s dense sampling with farthest-point downsampling (:func:`sample_xu`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from .._validate import RNG
from ..geometry import sample_unit_vectors
from .exact import PatchFriction, torque_scaling


def sample_6dfc(
    friction: PatchFriction,
    k1: int = 100,
    k2: int = 40,
    r: float | None = None,
    rng: RNG = 0,
) -> NDArray:
    """The 6DFC sampler (sec. IV-C.1): ``(k1 + k2, 6)`` wrenches on the limit surface.

    Args:
        friction: the patch's friction.
        k1: rotations: axis ``omega_i`` uniform on the sphere, through ``c_i`` uniform in the
            ball of radius ``r`` about the pressure centre.
        k2: translations: unit velocities uniform on the sphere.
        r: the ball's radius, metres; default the patch radius.
        rng: generator, seed or ``None`` (default 0).
    """
    rng = np.random.default_rng(rng)
    k1 = _validate.integer("k1", k1, minimum=0)
    k2 = _validate.integer("k2", k2, minimum=0)
    r = friction.length if r is None else _validate.real("r", r, minimum=0.0)
    omega = sample_unit_vectors(k1, rng)
    c = sample_unit_vectors(k1, rng) * (r * rng.random(k1) ** (1.0 / 3.0))[:, None]
    v = sample_unit_vectors(k2, rng)
    # Rotation about the axis (c, omega): velocity omega x (p - c) = (c x omega) + omega x p.
    lin = np.vstack([np.cross(c, omega), v])
    ang = np.vstack([omega, np.zeros((k2, 3))])
    return friction.twist_wrenches(lin, ang)


def sample_dense(
    friction: PatchFriction,
    n_axes: int = 14,
    n_positions: int = 14,
    r: float | None = None,
    decades: float = 3.0,
) -> NDArray:
    """The dense baseline (after Xu et al.'s 6DLS): every pair of an evenly spread axis
    direction (``n_axes``, a Fibonacci lattice) and an axis position (``n_positions``
    points: evenly spread directions at distances log-spaced from ``r 10^-decades/2`` to
    ``r 10^decades/2``, the far ones approaching translations). ``(n_axes n_positions, 6)``.
    """
    from ..geometry import fibonacci_sphere

    r = friction.length if r is None else _validate.real("r", r, minimum=0.0, strict=True)
    omega = fibonacci_sphere(_validate.integer("n_axes", n_axes, minimum=1))
    n_positions = _validate.integer("n_positions", n_positions, minimum=1)
    dist = r * np.logspace(-decades / 2, decades / 2, n_positions)
    c = fibonacci_sphere(n_positions) * dist[:, None]
    W, C = np.repeat(omega, n_positions, axis=0), np.tile(c, (len(omega), 1))
    return friction.twist_wrenches(np.cross(C, W), W)


def downsample(W: ArrayLike, k: int, length: float = 1.0) -> NDArray:
    """``k`` of the wrenches ``W`` spread over the set they sample: farthest-point
    sampling in the scaled space (torques divided by ``length``), from the wrench of
    largest norm, each next the one farthest from those kept. Deterministic; returns the
    wrenches (all of them if ``k >= len(W)``)."""
    W = np.asarray(W, dtype=float)
    k = _validate.integer("k", k, minimum=1)
    if k >= len(W):
        return W.copy()
    X = W * torque_scaling(length)
    keep = [int(np.argmax(np.einsum("ij,ij->i", X, X)))]
    gap = np.full(len(X), np.inf)
    for _ in range(k - 1):
        diff = X - X[keep[-1]]
        gap = np.minimum(gap, np.einsum("ij,ij->i", diff, diff))
        keep.append(int(np.argmax(gap)))
    return W[keep]


#: Dense wrenches per kept one in :func:`sample_xu` (its downsampling factor).
XU_DENSITY = 4


def sample_xu(
    friction: PatchFriction, k: int = 140, r: float | None = None, density: int = XU_DENSITY
) -> NDArray:
    """Xu et al.'s sampler as the 6DFC paper describes it (sec. II: "densely sampling body
    twists and ... the downsampled wrenches"): :func:`sample_dense` with about
    ``density k`` twists, then :func:`downsample` to ``k`` wrenches. Fitted with
    ``fit_ellipsoid(..., convex=True)`` (their "ellipsoid via convex optimization"), it is
    the paper's baseline of Fig. 3c, ``sampler="xu"`` in :func:`limit_surface`. The paper
    gives neither the density nor the downsampling; both are this library's choice."""
    k = _validate.integer("k", k, minimum=1)
    density = _validate.integer("density", density, minimum=1)
    side = max(int(np.ceil(np.sqrt(density * k))), 1)
    return downsample(sample_dense(friction, side, side, r), k, friction.length)
