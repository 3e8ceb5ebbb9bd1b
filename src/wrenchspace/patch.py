"""Contact patches of compliant pads on a mesh (6DFC paper, sec. IV-C.1; REACH).

For a :class:`~wrenchspace.grasps.ParallelJawGrasp` each pad sweeps, as the jaws close, the
box ``footprint x [-opening/2, opening/2]`` along the closing axis. The constructive solid
geometry intersection of that box with the object (manifold3d) gives the part of the object
surface each pad can reach; it is computed with one Boolean for both jaws, on two thin slabs
of the box that are sure to hold each jaw's first touch and its deepest press (the cost of a
Boolean grows with its output). Jaw ``j`` first touches the object at the extreme point
``s_0`` of that solid along its closing direction (both jaws touch at once, assumption 4 of
the paper) and is then pressed in by a depth ``d``: the pad volume at that depth,
``s <= s_0 + d``, overlaps the object in the **contact patch**, the object triangles that
face the jaw (within :data:`MAX_CONTACT_ANGLE` of its closing direction), clipped at the
plane ``s = s_0 + d``. ``method="clip"`` finds the same surface
without a Boolean, by clipping the faces under the footprint against its four side planes.

Pressure (Winkler or mattress foundation): a surface point at penetration
``delta = s_0 + d - s`` carries the normal pressure ``p = E delta / t`` (assumption 5 of the
paper: the pad pushes normally to the surface). Integrating the linear ``delta`` exactly
over each triangle (REACH's barycentric integration) gives its normal force along its
inward unit normal ``n_t``

    f_N,t = (E / t) A_t (delta_1 + delta_2 + delta_3) / 3

at the point ``p_t = (sum_i delta_i x_i + (sum_i delta_i)(sum_i x_i)) / (4 sum_i delta_i)``,
the centroid of the pressure over the triangle. The jaw's closing force is the patch's
force along the closing direction ``a``, ``sum_t f_N,t (n_t . a)``: on a patch that wraps
around an edge the normal forces add up to more than the closing force, as on a wedge.
The depth ``d`` is the one at which the pad's force along ``a``,
``(E / t) sum_t (n_t . a) integral of delta``, equals the closing force (Newton's method on
the exact integral of the clipped, piecewise linear penetration); when even ``max_depth``
gives less, the pad is saturated (fully pressed), the patch is the one at ``max_depth`` and
its pressures are scaled up to the closing force. The patch frame is at the pressure centre
with z along the force-weighted mean inward normal and x along the approach direction
projected on the tangent plane.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .errors import InvalidInputError, NoContactError
from .geometry import corner_bounds, cross
from .grasps import ParallelJawGrasp
from .grippers import ParallelJawGripper
from .objects import GraspableObject

__all__ = [
    "MAX_CONTACT_ANGLE",
    "PATCH_DEPTHS",
    "PATCH_METHODS",
    "ContactPatch",
    "JawCollisionError",
    "Pressed",
    "clip_below",
    "contact_patches",
    "first_touch",
    "footprint_surface",
    "pad_surface",
    "patches_from_surface",
    "press",
    "pressed_area_integral",
]

#: Triangles whose inward normal is further than this from the closing direction are not
#: pressed: a surface that steep would carry a normal force ``1 / cos`` times the pad's
#: push (the Winkler pad cannot press a wall parallel to its motion; in reality it slides
#: off or bulges around it). 80 degrees caps that factor at 5.8.
MAX_CONTACT_ANGLE = float(np.radians(80.0))
_FACING = float(np.cos(MAX_CONTACT_ANGLE))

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
    areas = _areas(V)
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


def pressed_area_integral(a: NDArray, presorted: bool = False) -> tuple[NDArray, NDArray]:
    """Per triangle with linear ``a`` of corner values ``a`` (``(m, 3)``): the exact
    ``(1/A) * integral of max(a, 0)`` and the area fraction where ``a > 0`` (the first
    one's derivative with respect to a constant added to ``a``). Closed form: the clipped
    corner is a triangle similar to the whole.

    ``presorted``: the rows of ``a`` are already in ascending order (adding a constant to
    every corner, as the depth search does, keeps that order)."""
    s = a if presorted else np.sort(a, axis=1)
    a1, a2, a3 = s[:, 0], s[:, 1], s[:, 2]
    mean = (a1 + a2 + a3) / 3.0
    value = np.where(a1 >= 0.0, mean, 0.0)
    frac = np.where(a1 >= 0.0, 1.0, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        one_out = (a1 < 0.0) & (a2 >= 0.0)
        cut = a1 * a1 / ((a1 - a2) * (a1 - a3))  # area fraction of the cut-off corner
        value = np.where(one_out, mean - cut * a1 / 3.0, value)
        frac = np.where(one_out, 1.0 - cut, frac)
        two_out = (a2 < 0.0) & (a3 > 0.0)
        kept = a3 * a3 / ((a3 - a1) * (a3 - a2))  # area fraction of the pressed corner
        value = np.where(two_out, kept * a3 / 3.0, value)
        frac = np.where(two_out, kept, frac)
    return value, frac


def _depths_for_force(
    pad_area: NDArray,
    base: NDArray,
    seg: NDArray,
    force: NDArray,
    max_depth: float,
    guess: NDArray | None = None,
) -> tuple[NDArray, NDArray]:
    """Each pad's depth ``d_j`` at which ``sum_{t in j} pad_area_t *
    pressed_area_integral(base_t + d_j) = force_j``, and whether it is saturated (even
    ``max_depth`` gives less; ``d_j = max_depth``); all pads (``seg``: each triangle's pad,
    ``0 .. len(force) - 1``) at once.

    The pad force is convex and increasing in ``d`` (an integral of positive parts of
    functions linear in ``d``), so Newton's method started above the root (at
    ``max_depth``) descends monotonically onto it; one started below (at ``guess``, a
    nearby pose's depth) lands above it in one step. Bisection guards the steps where the
    derivative vanishes."""
    n = len(force)
    s = np.sort(base, axis=1)
    lo, hi = np.zeros(n), np.full(n, max_depth)
    d = np.full(n, max_depth)
    if guess is not None:
        g = np.asarray(guess, dtype=float)
        d = np.where((g > 0.0) & (g < max_depth), g, max_depth)
    checked = np.zeros(n, dtype=bool)
    saturated = np.zeros(n, dtype=bool)
    done = np.zeros(n, dtype=bool)
    for _ in range(60):
        value, frac = pressed_area_integral(s + d[seg][:, None], presorted=True)
        excess = np.bincount(seg, weights=pad_area * value, minlength=n) - force
        slope = np.bincount(seg, weights=pad_area * frac, minlength=n)
        at_max = d == max_depth
        full = at_max & (excess <= 0.0) & ~done
        saturated |= full & (excess < -1e-9 * force)
        done |= full | (np.abs(excess) <= 1e-10 * force)
        checked |= at_max
        if done.all():
            break
        lo = np.where(excess < 0.0, d, lo)
        hi = np.where(excess > 0.0, d, hi)
        mid = 0.5 * (lo + hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(slope > 0.0, d - excess / slope, mid)
        step = np.where(step >= hi, np.where(~checked & (hi == max_depth), max_depth, mid), step)
        step = np.where(step > lo, step, mid)
        d = np.where(done, d, step)
    return d, saturated


def clip_below(tris: NDArray, a: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Clip triangles to the half-space where the linear function ``a >= 0``.

    Args:
        tris: ``(m, 3, 3)`` triangles; a: ``(m, 3)`` the function at their corners.

    Returns:
        ``(triangles, values, source)``: the clipped triangles (winding kept), the function
        at their corners and the index of the input triangle each came from.
    """
    inside = a > 0.0
    count = inside[:, 0].astype(np.int8) + inside[:, 1] + inside[:, 2]
    full = np.flatnonzero(count == 3)
    cut = np.flatnonzero((count == 1) | (count == 2))
    if not len(cut):  # nothing to cut (the common case on a fine mesh)
        return tris[full], a[full], full
    # Roll each cut triangle so that its odd corner (the one inside when one is, the one
    # outside when two are) comes first; the two edges from it cross a = 0 at q1, q2.
    one = count[cut] == 1
    odd = np.where(one[:, None], inside[cut], ~inside[cut])
    order = (np.argmax(odd, axis=1)[:, None] + np.arange(3)) % 3
    v = tris[cut[:, None], order]
    f = a[cut[:, None], order]
    t = f[:, :1] / (f[:, :1] - f[:, 1:])  # (k, 2)
    q1 = v[:, 0] + t[:, :1] * (v[:, 1] - v[:, 0])
    q2 = v[:, 0] + t[:, 1:] * (v[:, 2] - v[:, 0])
    i1, i2 = np.flatnonzero(one), np.flatnonzero(~one)
    n3, n1, n2 = len(full), len(i1), len(i2)
    out_t = np.empty((n3 + n1 + 2 * n2, 3, 3))
    out_a = np.zeros((n3 + n1 + 2 * n2, 3))
    out_t[:n3], out_a[:n3] = tris[full], a[full]
    b, c = n3 + n1, n3 + n1 + n2
    out_t[n3:b, 0], out_t[n3:b, 1], out_t[n3:b, 2] = v[i1, 0], q1[i1], q2[i1]
    out_a[n3:b, 0] = f[i1, 0]
    out_t[b:c, 0], out_t[b:c, 1], out_t[b:c, 2] = v[i2, 1], v[i2, 2], q2[i2]
    out_a[b:c, 0], out_a[b:c, 1] = f[i2, 1], f[i2, 2]
    out_t[c:, 0], out_t[c:, 1], out_t[c:, 2] = v[i2, 1], q2[i2], q1[i2]
    out_a[c:, 0] = f[i2, 1]
    return out_t, out_a, np.concatenate([full, cut[i1], cut[i2], cut[i2]])


#: Surface that reaches at most this far (m) into an open jaw touches its pad rather than
#: overlapping the jaw: the open gripper may graze the object (as a sampler's collision
#: test, by volume, lets it), and the pad then starts pressed by that much.
OPEN_TOUCH = 1e-6


class JawCollisionError(NoContactError):
    """The open gripper's jaw (its pad or the finger behind it) already overlaps the object
    along the closing line: the jaw would land on the object instead of closing on it."""


def clip_rect(
    tris: NDArray, tags: NDArray, y: tuple[float, float], z: tuple[float, float]
) -> tuple[NDArray, NDArray]:
    """Triangles (grasp frame) clipped to ``y[0] <= y <= y[1]``, ``z[0] <= z <= z[1]``,
    each with the tag of the triangle it came from."""
    lo, hi = corner_bounds(tris[:, :, 1:])
    hit = (hi[:, 0] >= y[0]) & (lo[:, 0] <= y[1]) & (hi[:, 1] >= z[0]) & (lo[:, 1] <= z[1])
    inside = (lo[:, 0] >= y[0]) & (hi[:, 0] <= y[1]) & (lo[:, 1] >= z[0]) & (hi[:, 1] <= z[1])
    cut = hit & ~inside  # only the triangles across the rectangle's edges need cutting
    part, part_tags = tris[cut], tags[cut]
    for axis, bound, sign in ((1, y[1], 1.0), (1, y[0], -1.0), (2, z[1], 1.0), (2, z[0], -1.0)):
        if not len(part):
            break
        part, _, src = clip_below(part, sign * (bound - part[:, :, axis]))
        part_tags = part_tags[src]
    return np.concatenate([tris[inside], part]), np.concatenate([tags[inside], part_tags])


def footprint_surface(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    y: tuple[float, float],
    z: tuple[float, float],
    faces: NDArray | None = None,
) -> tuple[NDArray, NDArray]:
    """The object surface over a rectangle of the grasp frame's ``y-z`` plane.

    The object's faces (or the candidate ``faces``, indices) are moved into the grasp frame
    (x: closing axis, z: approach) and clipped to ``y[0] <= y <= y[1]``,
    ``z[0] <= z <= z[1]``, so that what is left is exactly the surface a body with that
    footprint, moving along the closing axis, can meet.

    Returns:
        ``(local, source)``: ``(m, 3, 3)`` clipped triangles in the grasp frame and the
        index of the mesh face each came from.
    """
    R, c = grasp.rotation, grasp.center
    if faces is None:
        return footprint_of_vertices(obj, (obj.vertices - c) @ R, y, z)
    idx = np.asarray(faces, dtype=np.int64)
    tris = (obj.triangles[idx] - c) @ R
    return clip_rect(tris, idx, y, z)


def footprint_of_vertices(
    obj: GraspableObject, local_v: NDArray, y: tuple[float, float], z: tuple[float, float]
) -> tuple[NDArray, NDArray]:
    """:func:`footprint_surface` of all faces from the object's vertices already in the
    grasp frame (``local_v``), for several rectangles of one grasp."""
    # Cheap first: faces whose corners all lie to one side of the rectangle miss it.
    yv, zv = local_v[:, 1], local_v[:, 2]
    out = np.stack([yv < y[0], yv > y[1], zv < z[0], zv > z[1]], axis=1)
    idx = np.flatnonzero(~out[obj.faces].all(axis=1).any(axis=1))
    return clip_rect(local_v[obj.faces[idx]], idx, y, z)


#: :func:`first_touches`' answers per grasp.
TOUCHED, IN_JAW_0, IN_JAW_1, NOT_UNDER, NOT_BETWEEN = range(5)


def first_touches(
    local: NDArray,
    req: NDArray,
    openings: NDArray | None,
    body: float | NDArray,
    jaws: NDArray | None = None,
) -> tuple[NDArray, NDArray, NDArray]:
    """:func:`first_touch` for several grasps at once: ``local`` holds every grasp's
    surface over the footprint, ``req`` each triangle's grasp, ``openings`` each grasp's
    opening (or ``jaws``, ``(n, 2)``: where each grasp's two jaw faces close from, along
    the axis), ``body`` the jaws' body thickness (or one per grasp). Returns ``(s0, s1,
    status)`` per grasp, ``status`` one of :data:`TOUCHED`, :data:`IN_JAW_0`,
    :data:`IN_JAW_1` (the open jaw overlaps the object), :data:`NOT_UNDER` (no surface
    under the pads) or :data:`NOT_BETWEEN`."""
    if jaws is None:
        half = 0.5 * np.asarray(openings, dtype=float)
        jaws = np.column_stack([-half, half])
    n = len(jaws)
    lo, hi = corner_bounds(local[:, :, 0])
    a0, a1 = jaws[req, 0], jaws[req, 1]
    b = np.broadcast_to(np.asarray(body, dtype=float), (n,))[req]
    eps = OPEN_TOUCH
    in0 = (lo < a0 - eps) & (hi > a0 - b)
    in1 = (hi > a1 + eps) & (lo < a1 + b)
    between = (lo >= a0 - eps) & (hi <= a1 + eps)
    s0, s1 = np.full(n, np.inf), np.full(n, -np.inf)
    np.minimum.at(s0, req[between], lo[between])
    np.maximum.at(s1, req[between], hi[between])
    status = np.full(n, TOUCHED)
    status[np.isinf(s0)] = NOT_BETWEEN
    status[np.bincount(req, minlength=n) == 0] = NOT_UNDER
    status[np.bincount(req, weights=in1, minlength=n) > 0] = IN_JAW_1
    status[np.bincount(req, weights=in0, minlength=n) > 0] = IN_JAW_0
    return s0, s1, status


def first_touch(
    local: NDArray, opening: float, body: float, jaws: tuple[float, float] | None = None
) -> tuple[float, float]:
    """Where each jaw first touches the object, closing from its own side.

    ``local`` is the object surface over the pads' footprint in the grasp frame
    (:func:`footprint_surface`). Jaw 0's pad face starts at ``s = -opening / 2`` (or
    ``jaws[0]``) and moves along ``+s``, jaw 1's at ``+opening / 2`` (``jaws[1]``) along
    ``-s``; each jaw's body (pad and finger)
    is ``body`` thick behind its face. Surface beyond a jaw's body is never met by it (a
    mug's far wall behind a pad that closes inside the cup); surface inside a jaw's body
    means the open jaw already overlaps the object. Each jaw first touches the surface
    nearest to it between the open faces, so both touch the same solid.

    Returns:
        ``(s0, s1)``: the first-touch coordinates of jaw 0 and jaw 1 along the axis
        (``s0 <= s1``; their difference is the jaw width at first touch).

    Raises:
        JawCollisionError: the surface enters a jaw's body.
        NoContactError: there is no surface between the open jaws.
    """
    req = np.zeros(len(local), dtype=np.int64)
    at = None if jaws is None else np.array([jaws], dtype=float)
    s0, s1, status = first_touches(local, req, np.array([opening], dtype=float), body, at)
    _raise_touch(int(status[0]), opening)
    return float(s0[0]), float(s1[0])


def _raise_touch(status: int, opening: float) -> None:
    """The error of a :func:`first_touches` status other than :data:`TOUCHED`."""
    if status in (IN_JAW_0, IN_JAW_1):
        raise JawCollisionError(
            f"the object does not fit between the open jaws (opening {opening:g} m): it "
            f"reaches into jaw {0 if status == IN_JAW_0 else 1}, which would land on it"
        )
    if status == NOT_UNDER:
        raise NoContactError("no object surface under the pads")
    if status == NOT_BETWEEN:
        raise NoContactError("no object surface between the open jaws")


def _miss(grasp: ParallelJawGrasp, gripper: ParallelJawGripper, why: str) -> NoContactError:
    return NoContactError(
        f"grasp: the pads ({gripper.pad_width:g} m x {gripper.pad_height:g} m) miss the "
        f"object along the closing line through {grasp.center.tolist()} "
        f"(axis {grasp.axis.tolist()}): {why}"
    )


def pad_surface(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    faces: NDArray | None = None,
    jaws: tuple[float, float] | None = None,
    body: float | None = None,
) -> tuple[NDArray, NDArray, float, float]:
    """The surface under the pads between the open jaws, and the first touches
    (``faces``: only those mesh faces; ``jaws``, ``body``: the jaw faces close from these
    axis coordinates, with bodies this thick behind them, instead of the open gripper's).

    Returns:
        ``(local, source, s0, s1)``: the clipped triangles in the grasp frame that lie
        between the open jaws, their mesh faces, and :func:`first_touch`'s ``s0, s1``.

    Raises:
        JawCollisionError, NoContactError: as :func:`first_touch`, with the grasp named.
    """
    w, h = 0.5 * gripper.pad_width, 0.5 * gripper.pad_height
    opening = gripper.opening_for(grasp)
    local, src = footprint_surface(obj, grasp, (-w, w), (-h, h), faces)
    try:
        body = gripper.jaw_thickness if body is None else body
        s0, s1 = first_touch(local, opening, body, jaws)
    except JawCollisionError as exc:
        raise JawCollisionError(
            f"grasp: {exc} along the closing line through {grasp.center.tolist()} "
            f"(axis {grasp.axis.tolist()})"
        ) from None
    except NoContactError as exc:
        raise _miss(grasp, gripper, str(exc)) from None
    keep = in_reach(local, np.array([s0]), np.array([s1]), np.zeros(len(local), int), gripper)
    return local[keep], src[keep], s0, s1


def in_reach(local: NDArray, s0: NDArray, s1: NDArray, req: NDArray, gripper) -> NDArray:
    """Which triangles lie between their grasp's first touches and within the pads'
    largest depth of one of them."""
    s = local[:, :, 0]
    lo, hi = corner_bounds(s)
    a, b = s0[req], s1[req]
    keep = (lo <= a + gripper.max_depth) | (hi >= b - gripper.max_depth)
    return keep & (lo >= a - 1e-12) & (hi <= b + 1e-12)


def _csg_surface(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    s0: float,
    s1: float,
) -> tuple[NDArray, NDArray]:
    """The object surface in the pads' reach by manifold3d (one Boolean for both jaws):
    the object intersected with the box ``footprint x [s0, s0 + max_depth]`` and its
    twin at ``s1``, merged where they overlap; the triangles the object contributes (not
    the box's cut faces), object frame, and their source faces."""
    import manifold3d

    w, h, d = gripper.pad_width, gripper.pad_height, gripper.max_depth
    pad = 1e-6 * max(obj.max_edge, 1e-3)
    slabs = [(s0 - pad, s0 + d + pad), (s1 - d - pad, s1 + pad)]
    if slabs[0][1] >= slabs[1][0]:
        slabs = [(slabs[0][0], slabs[1][1])]
    boxes = [
        manifold3d.Manifold.cube([b - a, w, h], True).translate([0.5 * (a + b), 0.0, 0.0])
        for a, b in slabs
    ]
    T = np.hstack([grasp.rotation, grasp.center[:, None]])
    # the slabs are disjoint (overlapping ones were merged): their union is their sum
    box = manifold3d.Manifold.batch_boolean(boxes, manifold3d.OpType.Add)
    box = box.transform(T).as_original()
    solid = obj.manifold ^ box  # box.as_original(): its own run id; the rest is the object's
    mesh = solid.to_mesh64()
    tri = np.asarray(mesh.tri_verts, dtype=np.int64).reshape(-1, 3)
    V = np.asarray(mesh.vert_properties, dtype=float)[:, :3]
    run_start = np.asarray(mesh.run_index) // 3
    mine = np.zeros(len(tri), dtype=bool)
    for rid, a, b in zip(mesh.run_original_id, run_start[:-1], run_start[1:], strict=True):
        if rid != box.original_id():
            mine[a:b] = True
    face_id = np.asarray(mesh.face_id, dtype=np.int64)
    return V[tri[mine]], face_id[mine]


PATCH_METHODS = ("csg", "clip")


def contact_patches(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    force: float | None = None,
    method: str = "csg",
    depth: str = "force",
) -> tuple[ContactPatch, ContactPatch]:
    """The contact patches of both jaws at the closing force ``force``, the object held
    where it is (the commanded pose; :mod:`wrenchspace.closing` lets it settle first).

    Each jaw closes from its own side to its first touch (:func:`first_touch`) and is
    pressed in until it carries ``force``.

    Args:
        obj: the object (its manifold3d solid is built once and cached).
        grasp: the grasp pose, object frame; its ``opening`` (default the gripper's
            ``max_opening``) is where the jaws start.
        gripper: the gripper; ``force`` defaults to its ``max_force``.
        method: ``"csg"``: the pads' reach intersected with the object by manifold3d
            (REACH's construction); ``"clip"``: the mesh triangles clipped to the pads'
            footprint in numpy. Both give the same patch (tested).
        depth: ``"force"`` (default) or ``"max"`` (the 6DFC paper's patch), as
            :func:`press`.

    Raises:
        NoContactError: a pad misses the object or touches no surface facing it.
        JawCollisionError: an open jaw already overlaps the object.
    """
    F = (
        gripper.max_force
        if force is None
        else _validate.real("force", force, minimum=0, strict=True)
    )
    method = _validate.choice("method", method, PATCH_METHODS)
    local, src, s0, s1 = pad_surface(obj, grasp, gripper)
    if method == "csg":
        corners, src = _csg_surface(obj, grasp, gripper, s0, s1)
        local = (corners - grasp.center) @ grasp.rotation
    return patches_from_surface(obj, grasp, gripper, F, local, src, s0, s1, depth=depth)


def patches_from_surface(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    force: float,
    local: NDArray,
    source: NDArray,
    s0: float,
    s1: float,
    depths: NDArray | None = None,
    depth: str = "force",
) -> tuple[ContactPatch, ContactPatch]:
    """Both jaws' patches from the surface in their reach (``local``: triangles in the
    grasp frame, from mesh faces ``source``) and their first touches ``s0, s1``;
    ``depths``, if given, are guesses of the pads' depths (a nearby pose's); ``depth``
    as :func:`press`."""
    normals = -obj.face_normals[source] @ grasp.rotation
    pressed = press(local, source, normals, s0, s1, gripper, force, depths, depth)
    return pressed.patches(grasp)


def _areas(tris: NDArray) -> NDArray:
    """``(m,)`` areas of ``(m, 3, 3)`` triangles."""
    c = cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    return 0.5 * np.sqrt(np.einsum("mi,mi->m", c, c))


@dataclass(frozen=True, eq=False)
class Pressed:
    """Both pads pressed into the surface, in the grasp frame (x: the closing axis; jaw 0
    closes along +x, jaw 1 along -x). Per pressed (clipped) triangle ``t``:

    Attributes:
        jaw: ``(m,)`` 0 or 1.
        triangles: ``(m, 3, 3)`` corners; depths: ``(m, 3)`` the pad's penetration there.
        areas, forces: ``(m,)`` area and normal force; points, normals: ``(m, 3)`` the
            pressure centroid and the inward unit normal.
        cos: ``(m,)`` the normal's component along its jaw's closing direction.
        source: ``(m,)`` the mesh face each came from.
        force: the closing force per jaw; depth, elastic, saturated: ``(2,)`` per jaw.
        s0, s1: the jaws' first touches along x.
    """

    jaw: NDArray
    triangles: NDArray
    depths: NDArray
    areas: NDArray
    forces: NDArray
    points: NDArray
    normals: NDArray
    cos: NDArray
    source: NDArray
    force: float
    depth: NDArray
    elastic: NDArray
    saturated: NDArray
    s0: float
    s1: float

    @cached_property
    def wrench(self) -> NDArray:
        """``(6,)`` the net normal-pressure wrench on the object, grasp frame, about its
        origin: ``sum_t f_t [n_t; p_t x n_t]``."""
        f, n = self.forces, self.normals
        return np.concatenate([f @ n, f @ cross(self.points, n)])

    def patches(self, grasp: ParallelJawGrasp) -> tuple[ContactPatch, ContactPatch]:
        """The two :class:`ContactPatch` es in the object frame."""
        R, c = grasp.rotation, grasp.center
        out = []
        for j in (0, 1):
            sel = self.jaw == j
            tris = self.triangles[sel] @ R.T + c
            normals = self.normals[sel] @ R.T
            points = self.points[sel] @ R.T + c
            forces = self.forces[sel]
            a_dir = grasp.closing_direction(j)
            centre = forces @ points / forces.sum()
            z = forces @ normals
            z = z / np.sqrt(z @ z)
            hint = (
                grasp.approach
                if abs(grasp.approach @ z) < 0.99
                else np.cross(a_dir, grasp.approach)
            )
            x = hint - (hint @ z) * z
            x = x / np.sqrt(x @ x)
            frame = np.column_stack([x, np.cross(z, x), z])  # contact_frame's, unchecked
            out.append(
                ContactPatch(
                    jaw=j,
                    triangles=tris,
                    normals=normals,
                    areas=self.areas[sel],
                    depths=self.depths[sel],
                    points=points,
                    forces=forces,
                    force=self.force,
                    depth=float(self.depth[j]),
                    elastic_force=float(self.elastic[j]),
                    saturated=bool(self.saturated[j]),
                    closing=a_dir,
                    R=frame,
                    p=centre,
                )
            )
        return out[0], out[1]


def press(
    local: NDArray,
    source: NDArray,
    normals: NDArray,
    s0: float,
    s1: float,
    gripper: ParallelJawGripper,
    force: float,
    depths: NDArray | None = None,
    depth: str = "force",
) -> Pressed:
    """Press both pads into the surface until each carries ``force`` (module docstring).

    Args:
        local: ``(m, 3, 3)`` the surface in the pads' reach, grasp frame
            (:func:`pad_surface`); source: its mesh faces.
        normals: ``(m, 3)`` their inward unit normals, grasp frame.
        s0: jaw 0's first touch along x.
        s1: jaw 1's first touch along x.
        gripper: pads' stiffness and largest depth.
        force: closing force per jaw, newtons.
        depths: guesses of the two depths (a nearby pose's), or ``None``.
        depth: ``"force"``: each pad pressed to the depth at which it carries ``force``;
            ``"max"``: each pad at its largest depth with its pressures scaled to
            ``force`` (the 6DFC paper's patch, sec. IV-C.1: the pad "at its maximum
            depth of deformation"; larger on curved surfaces).

    Raises:
        NoContactError: a pad touches no surface facing it, or carries no force.
    """
    out = press_many(
        local,
        source,
        normals,
        np.zeros(len(local), dtype=np.int64),
        np.array([s0]),
        np.array([s1]),
        gripper,
        np.array([float(force)]),
        None if depths is None else np.asarray(depths, dtype=float)[None, :],
        depth,
    )[0]
    if isinstance(out, NoContactError):
        raise out
    return out


def press_many(
    local: NDArray,
    source: NDArray,
    normals: NDArray,
    req: NDArray,
    s0: NDArray,
    s1: NDArray,
    gripper: ParallelJawGripper,
    forces: NDArray,
    depths: NDArray | None = None,
    depth: str = "force",
) -> list[Pressed | NoContactError]:
    """:func:`press` for several grasps at once, one vectorised pass: ``req`` gives each
    triangle's grasp, ``s0, s1, forces`` (and ``depths``, ``(n, 2)`` guesses) are per grasp.
    Returns a :class:`Pressed` per grasp, or the :class:`NoContactError` that grasp met."""
    depth_rule = _validate.choice("depth", depth, PATCH_DEPTHS)
    n = len(forces)
    s = local[:, :, 0]
    c = normals[:, 0]
    dmax = gripper.max_depth
    base0, base1 = s0[req][:, None] - s, s - s1[req][:, None]  # penetration at depth 0
    i0 = np.flatnonzero((c > _FACING) & (corner_bounds(base0)[1] + dmax > 0.0))
    i1 = np.flatnonzero((-c > _FACING) & (corner_bounds(base1)[1] + dmax > 0.0))
    idx = np.concatenate([i0, i1])
    jaw = np.repeat(np.array([0, 1]), [len(i0), len(i1)])
    seg = 2 * req[idx] + jaw  # one segment per grasp and jaw
    errors: list[NoContactError | None] = [None] * n
    facing = np.bincount(seg, minlength=2 * n).reshape(n, 2)
    for k in np.flatnonzero((facing == 0).any(axis=1)):
        j = int(np.argmin(facing[k]))
        errors[k] = NoContactError(f"jaw {j}: the pad touches no surface facing it")
    tris = local[idx]
    base = np.concatenate([base0[i0], base1[i1]])
    cos = np.concatenate([c[i0], -c[i1]])
    k_pad = gripper.stiffness
    pad_area = k_pad * cos * _areas(tris)
    seg_force = np.repeat(np.asarray(forces, dtype=float), 2)
    guess = None if depths is None else np.asarray(depths, dtype=float).reshape(-1)
    if depth_rule == "force":
        pad_depth, saturated = _depths_for_force(pad_area, base, seg, seg_force, dmax, guess)
    else:  # the pad at its largest depth, its pressures scaled to the force below
        pad_depth = np.full(2 * n, dmax)
    ctris, delta, src = clip_below(tris, base + pad_depth[seg][:, None])
    areas = _areas(ctris)
    dsum = delta.sum(axis=1)
    fn = k_pad * areas * dsum / 3.0
    ok = (fn > 0.0) & (areas > 0.0)
    ctris, delta, src, areas, dsum, fn = (x[ok] for x in (ctris, delta, src, areas, dsum, fn))
    seg, jaw, cos = seg[src], jaw[src], cos[src]
    elastic = np.bincount(seg, weights=fn * cos, minlength=2 * n)  # along each closing dir
    if depth_rule == "max":  # saturated as for "force": even max_depth carries less
        saturated = elastic < seg_force * (1.0 - 1e-9)
    for k in np.flatnonzero((elastic.reshape(n, 2) <= 0.0).any(axis=1)):
        if errors[k] is None:
            j = int(np.argmin(elastic.reshape(n, 2)[k]))
            errors[k] = NoContactError(f"jaw {j}: the pad carries no force on the object")
    with np.errstate(divide="ignore", invalid="ignore"):
        fn = fn * (seg_force / elastic)[seg]
    points = (np.einsum("mi,mij->mj", delta, ctris) + dsum[:, None] * ctris.sum(axis=1)) / (
        4.0 * dsum[:, None]
    )
    which = seg // 2
    order = np.argsort(which, kind="stable")
    bounds = np.concatenate([[0], np.cumsum(np.bincount(which, minlength=n))])
    kept = idx[src]
    out: list[Pressed | NoContactError] = []
    for i in range(n):
        err = errors[i]
        if err is not None:
            out.append(err)
            continue
        sel = order[bounds[i] : bounds[i + 1]]
        out.append(
            Pressed(
                jaw=jaw[sel],
                triangles=ctris[sel],
                depths=delta[sel],
                areas=areas[sel],
                forces=fn[sel],
                points=points[sel],
                normals=normals[kept[sel]],
                cos=cos[sel],
                source=source[kept[sel]],
                force=float(forces[i]),
                depth=pad_depth[2 * i : 2 * i + 2],
                elastic=elastic[2 * i : 2 * i + 2],
                saturated=saturated[2 * i : 2 * i + 2],
                s0=float(s0[i]),
                s1=float(s1[i]),
            )
        )
    return out
