"""The tangent planes of a fitted ellipsoid (sec. IV-C.3): evenly spread directions in the
fitted subspace, their polytope and its inradius."""

from __future__ import annotations

import itertools
import weakref
from functools import cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull

from .. import _validate
from ..geometry import sample_unit_vectors

if TYPE_CHECKING:  # fit imports this module
    from .fit import LimitSurface


@cache
def _unit_set(n: int) -> tuple[NDArray, float, NDArray]:
    """The unit directions, their hull's inradius and the tangent polytope's vertices (the
    polar of the hull: facet ``a.u + b = 0`` gives the vertex ``a / -b``), from one Qhull
    call, cached."""
    eye = np.eye(6)
    axes = np.vstack([eye, -eye])
    if n == 136:
        pairs = [
            (a * eye[i] + b * eye[j]) / np.sqrt(2)
            for i, j in itertools.combinations(range(6), 2)
            for a, b in itertools.product((1, -1), repeat=2)
        ]
        corners = np.array(list(itertools.product((1, -1), repeat=6))) / np.sqrt(6)
        U = np.vstack([axes, pairs, corners])
    else:
        U = np.vstack([axes, sample_unit_vectors(n - 12, np.random.default_rng(6), dim=6)])
    eq = ConvexHull(U).equations
    return U, float(-np.max(eq[:, -1])), eq[:, :-1] / (-eq[:, -1:])


def unit_directions(n: int = 136) -> tuple[NDArray, float]:
    """Evenly spread unit vectors of R^6 and the inradius of their hull.

    ``n = 136`` (the default) is the structured set of the 12 axes, the 60 normalised
    ``+-e_i +- e_j`` and the 64 normalised ``(+-1, ..., +-1)``, whose hull has inradius
    0.789 (tangent planes at these points over-reach the sphere by at most 27 %). Other
    ``n`` take the 12 axes and ``n - 12`` seeded uniform directions. Computed once (Qhull,
    about 60 ms for 136) and cached.
    """
    U, inradius, _ = _unit_set(_validate.integer("planes", n, minimum=12))
    return U, inradius


@cache
def _subspace_set(k: int, n: int) -> tuple[NDArray, float, NDArray]:
    """For a fitted subspace of dimension ``k < 6``: ``n - 2 (6 - k)`` evenly spread unit
    vectors of R^k (a circle, the Fibonacci sphere, or for 4 and 5 the structured set of
    :func:`unit_directions` in k dimensions filled up with seeded uniform directions),
    their hull's inradius and its polar's vertices. Cached."""
    from ..geometry import fibonacci_sphere

    m = n - 2 * (6 - k)
    if k == 1:
        C = np.array([[1.0], [-1.0]])
    elif k == 2:
        t = 2 * np.pi * np.arange(m) / m
        C = np.column_stack([np.cos(t), np.sin(t)])
    elif k == 3:
        C = fibonacci_sphere(m)
    else:
        # the structured set of unit_directions in k dimensions, then a seeded fill
        eye = np.eye(k)
        pairs = [
            (a * eye[i] + b * eye[j]) / np.sqrt(2)
            for i, j in itertools.combinations(range(k), 2)
            for a, b in itertools.product((1, -1), repeat=2)
        ]
        corners = np.array(list(itertools.product((1, -1), repeat=k))) / np.sqrt(k)
        C = np.vstack([eye, -eye, pairs, corners])
        if m > len(C):
            fill = sample_unit_vectors(m - len(C), np.random.default_rng(6), dim=k)
            C = np.vstack([C, fill])
    if k == 1:
        return C, 1.0, C.copy()
    eq = ConvexHull(C).equations
    return C, float(-np.max(eq[:, -1])), eq[:, :-1] / (-eq[:, -1:])


def _plane_directions(surface: LimitSurface, planes: int) -> tuple[NDArray, NDArray, float]:
    """The unit ``u_i`` of :func:`tangent_planes` (whitened coordinates, ``x = A^{-1/2} u``),
    the vertices of the polar of their hull, and its inradius in the fitted subspace.

    A fit of full dimension takes :func:`unit_directions`. A fit of a flat patch spans
    3 of the 6 dimensions (``f_x, f_y, tau_z``; the others are the fit's ``eps`` axes):
    spreading all the planes over 6D puts few of them in that 3D slice, and between them
    the polytope reaches 8 % beyond the ellipsoid there (a tangential load between the
    planes). So the planes go where the set lives: ``planes - 2 (6 - k)`` evenly spread
    over the ``k``-dimensional subspace (its image under ``A^{1/2}``, orthogonal to the
    ``eps`` axes), and one each way along the ``eps`` axes. The polytope is then the
    subspace polytope times a box along the ``eps`` axes."""
    k = surface.dim
    if k >= 6:
        U, inradius, vertices = _unit_set(planes)
        return U, vertices, inradius
    C, inradius, Pv = _subspace_set(k, planes)
    B, Bp = surface.whitened_subspace
    corners = np.array(list(itertools.product((1.0, -1.0), repeat=6 - k)))
    U = np.vstack([C @ B.T, Bp.T, -Bp.T])
    vertices = (Pv @ B.T)[:, None, :] + (corners @ Bp.T)[None, :, :]
    return U, vertices.reshape(-1, 6), inradius


#: :func:`_plane_directions` per fitted surface and number of planes: every view of a
#: contact's wrench set (its planes, polytope and inradius) asks for them.
_PLANE_SETS: weakref.WeakKeyDictionary[LimitSurface, dict[int, tuple]] = (
    weakref.WeakKeyDictionary()
)


def _planes_of(surface: LimitSurface, planes: int) -> tuple[NDArray, NDArray, float]:
    """:func:`_plane_directions` of ``surface``, computed once per surface and count."""
    planes = _validate.integer("planes", planes, minimum=12)
    per = _PLANE_SETS.setdefault(surface, {})
    if planes not in per:
        per[planes] = _plane_directions(surface, planes)
    return per[planes]


def tangent_planes(surface: LimitSurface, planes: int = 136) -> tuple[NDArray, NDArray]:
    """Even resampling and tangent planes (sec. IV-C.3).

    Points ``x_i = A^{-1/2} u_i`` for evenly spread unit ``u_i`` (even in the ellipsoid's
    own metric, so the result does not depend on its shape or units; spread over the
    fitted subspace, :func:`_plane_directions`) and their outward normals ``A x_i``;
    ``{z : z^T A x_i <= 1}`` contains the ellipsoid.

    Returns:
        ``(points, normals)``, each ``(planes, 6)``.
    """
    U, _, _ = _planes_of(surface, planes)
    half, inv_half = surface.sqrt
    return U @ inv_half, U @ half


def tangent_polytope_vertices(surface: LimitSurface, planes: int = 136) -> NDArray:
    """Vertices of the tangent-plane polytope of :func:`tangent_planes` (patch frame)."""
    _, vertices, _ = _planes_of(surface, planes)
    return vertices @ surface.sqrt[1]


def plane_inradius(surface: LimitSurface, planes: int = 136) -> float:
    """The inradius of the plane directions' hull in the fitted subspace: the tangent
    polytope reaches at most ``1 / inradius`` times the ellipsoid there."""
    return _planes_of(surface, planes)[2]
