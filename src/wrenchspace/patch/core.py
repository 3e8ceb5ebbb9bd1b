"""The contact patch (:class:`ContactPatch`: the pressed triangles of one pad, their
pressures and frame) and its subdivision."""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..errors import InvalidInputError
from ..geometry import cross

#: Triangles whose inward normal is further than this from the closing direction are not
#: pressed: a surface that steep would carry a normal force ``1 / cos`` times the pad's
#: push (the Winkler pad cannot press a wall parallel to its motion; in reality it slides
#: off or bulges around it). 80 degrees caps that factor at 5.8.
MAX_CONTACT_ANGLE = float(np.radians(80.0))


FACING = float(np.cos(MAX_CONTACT_ANGLE))


#: How deep the pads press (:func:`press`): to carry the closing force, or at their
#: largest depth (the 6DFC paper's patch) with the pressures scaled to the force.
PATCH_DEPTHS = ("force", "max")


@dataclass(frozen=True, eq=False)
class ContactPatch:
    """The contact patch of one pad, object frame.

    Attributes:
        jaw: 0 or 1.
        triangles: ``(m, 3, 3)`` patch triangles, metres.
        normals: ``(m, 3)`` inward unit normals of the triangles.
        areas: ``(m,)`` triangle areas, m^2.
        depths: ``(m, 3)`` pad penetration at the triangles' corners, metres.
        points: ``(m, 3)`` where each triangle's normal force acts (its pressure centroid).
        forces: ``(m,)`` normal forces, newtons; their components along the closing
            direction sum to ``force``.
        force: the closing force, newtons.
        depth: the pad's penetration depth ``d``, metres.
        elastic_force: the pad's force at ``depth`` (``= force`` unless saturated, or
            pressed to ``max_depth`` by :func:`press`'s ``depth="max"``).
        saturated: whether the pad reached ``max_depth`` before carrying ``force``.
        closing: ``(3,)`` the jaw's closing direction.
        R: ``(3, 3)`` patch frame (z: mean inward normal); p: ``(3,)`` its origin, the
            pressure centre.
    """

    jaw: int
    triangles: NDArray
    normals: NDArray
    areas: NDArray
    depths: NDArray
    points: NDArray
    forces: NDArray
    force: float
    depth: float
    elastic_force: float
    saturated: bool
    closing: NDArray
    R: NDArray
    p: NDArray

    @property
    def n_triangles(self) -> int:
        """Number of triangles."""
        return len(self.areas)

    @property
    def area(self) -> float:
        """Total patch area, m^2."""
        return float(self.areas.sum())

    @property
    def normal(self) -> NDArray:
        """Mean inward normal (the frame's z)."""
        return self.R[:, 2]

    @property
    def pressures(self) -> NDArray:
        """``(m,)`` mean normal pressure on each triangle, pascals."""
        return self.forces / self.areas

    @cached_property
    def local_points(self) -> NDArray:
        """``(m, 3)`` the force points in the patch frame."""
        return (self.points - self.p) @ self.R

    @cached_property
    def local_normals(self) -> NDArray:
        """``(m, 3)`` the triangle normals in the patch frame."""
        return self.normals @ self.R

    @property
    def weights(self) -> NDArray:
        """``(m,)`` normal forces per newton of closing force (``sum_t w_t (n_t . a) = 1``)."""
        return self.forces / self.force

    @cached_property
    def normal_wrench(self) -> NDArray:
        """``f_N`` (``(6,)``): the normal pressure's wrench at unit closing force, patch
        frame, ``sum_t w_t [n_t; p_t x n_t]``. ``[0, 0, 1, 0, 0, 0]`` for a flat patch."""
        n, p, w = self.local_normals, self.local_points, self.weights
        return np.concatenate([w @ n, w @ cross(p, n)])

    @cached_property
    def radius(self) -> float:
        """Largest distance from the pressure centre to a patch corner, metres."""
        return float(np.max(np.linalg.norm(self.triangles - self.p, axis=-1)))

    def subdivided(self, max_edge: float) -> ContactPatch:
        """The same patch with its triangles split until no edge is longer than
        ``max_edge`` (longest-edge bisection: a sliver is cut across, into pieces about
        ``max_edge`` long, not into ``n^2`` slivers), each piece with its share of the
        pressure (:func:`subdivide_many` of this one patch).

        The pad's penetration is linear over a facet, so each piece's corner depths,
        force ``f_t (A_piece sum of its corner depths) / (A_t sum of the triangle's)``
        and pressure centroid (module docstring) are exact: the pieces' forces sum to
        the triangle's and so do their force moments (the normal wrench is unchanged).
        What changes is friction: each piece's friction acts at its own point, so a
        coarse facet resists the torsion its area gives, not that of a point at its
        centroid.
        """
        return subdivide_many([self], [max_edge])[0]


def subdivide_many(
    patches: list[ContactPatch] | tuple[ContactPatch, ...], max_edges: ArrayLike
) -> list[ContactPatch]:
    """:meth:`ContactPatch.subdivided` of several patches, each to its own ``max_edge``,
    in one pass over all their triangles: the same pieces, in the same order, to the bit
    (every step acts on each triangle alone). A patch that needs no split comes back as
    it is."""
    patches = list(patches)
    limits = np.array(
        [_validate.real("max_edge", m, minimum=0.0, strict=True) for m in np.ravel(max_edges)]
    )
    if len(limits) != len(patches):
        raise InvalidInputError(
            f"max_edges: expected one per patch ({len(patches)}), got {len(limits)}"
        )
    if not patches:
        return []
    counts = np.array([pt.n_triangles for pt in patches])
    starts = np.concatenate([[0], np.cumsum(counts)])
    # corners and their depths together, (m, 3, 4): one split moves both
    VD = np.concatenate(
        [np.concatenate([pt.triangles, pt.depths[:, :, None]], axis=2) for pt in patches]
    )
    rep = np.arange(len(VD))  # each piece's source triangle, over all the patches
    limit = np.repeat(limits, counts)  # per source triangle
    done: list[tuple[NDArray, NDArray]] = []
    cut = np.zeros(len(VD), dtype=bool)  # source triangles split at least once
    for _ in range(64):  # each round halves the longest edge of every long triangle
        V = VD[:, :, :3]
        lengths = np.linalg.norm(V[:, [1, 2, 0]] - V, axis=-1)  # edge i: corner i to i+1
        top = lengths.max(axis=1)
        # the first of the edges as long as the longest up to rounding: the same split
        # whatever the patch's pose (an isosceles facet has two)
        longest = np.argmax(lengths >= top[:, None] * (1.0 - 1e-9), axis=1)
        split = top > limit[rep] * (1.0 + 1e-9)  # an edge of exactly max_edge stays
        if not split.any():
            done.append((VD, rep))
            break
        done.append((VD[~split], rep[~split]))
        cut[rep[split]] = True
        # Rotate each cut triangle's corners so that its longest edge is 0 -> 1.
        order = (longest[split][:, None] + np.arange(3)) % 3
        C = np.take_along_axis(VD[split], order[:, :, None], axis=1)
        mid = 0.5 * (C[:, 0] + C[:, 1])
        k = len(C)
        VD = np.empty((2 * k, 3, 4))
        VD[:k, 0], VD[:k, 1], VD[:k, 2] = C[:, 0], mid, C[:, 2]
        VD[k:, 0], VD[k:, 1], VD[k:, 2] = mid, C[:, 1], C[:, 2]
        rep = np.tile(rep[split], 2)
    VD, rep = (np.concatenate(x) for x in zip(*done, strict=True))
    order = np.argsort(rep, kind="stable")
    VD, rep = VD[order], rep[order]
    bounds = np.searchsorted(rep, starts)
    out = []
    for i, pt in enumerate(patches):
        if not cut[starts[i] : starts[i + 1]].any():
            out.append(pt)
            continue
        a, b = bounds[i], bounds[i + 1]
        out.append(_pieces(pt, VD[a:b], rep[a:b] - starts[i]))
    return out


def _pieces(pt: ContactPatch, VD: NDArray, rep: NDArray) -> ContactPatch:
    """``pt`` made of the pieces ``VD`` (corners and depths, ``(m, 3, 4)``) of its
    triangles ``rep``, each with its share of the pressure."""
    V, D = np.ascontiguousarray(VD[:, :, :3]), np.ascontiguousarray(VD[:, :, 3])
    areas = triangle_areas(V)
    dsum = D.sum(axis=1)
    whole = pt.areas * pt.depths.sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        # a facet of no area or no depth: its force split evenly
        even = 1.0 / np.bincount(rep, minlength=len(whole))[rep]
        share = np.where(whole[rep] > 0.0, areas * dsum / whole[rep], even)
        pressure = (np.einsum("mi,mij->mj", D, V) + dsum[:, None] * V.sum(axis=1)) / (
            4.0 * dsum[:, None]
        )
    points = np.where((dsum > 0.0)[:, None], pressure, V.mean(axis=1))
    return replace(
        pt,
        triangles=V,
        normals=pt.normals[rep],
        areas=areas,
        depths=D,
        points=points,
        forces=pt.forces[rep] * share,
    )


def triangle_areas(tris: NDArray) -> NDArray:
    """``(m,)`` areas of ``(m, 3, 3)`` triangles."""
    c = cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    return 0.5 * np.sqrt(np.einsum("mi,mi->m", c, c))
