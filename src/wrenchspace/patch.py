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

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from . import _validate
from .errors import NoContactError
from .geometry import contact_frame
from .grasps import ParallelJawGrasp
from .grippers import ParallelJawGripper
from .objects import GraspableObject

__all__ = [
    "MAX_CONTACT_ANGLE",
    "ContactPatch",
    "clip_below",
    "contact_patches",
    "pressed_area_integral",
]

#: Triangles whose inward normal is further than this from the closing direction are not
#: pressed: a surface that steep would carry a normal force ``1 / cos`` times the pad's
#: push (the Winkler pad cannot press a wall parallel to its motion; in reality it slides
#: off or bulges around it). 80 degrees caps that factor at 5.8.
MAX_CONTACT_ANGLE = float(np.radians(80.0))
_FACING = float(np.cos(MAX_CONTACT_ANGLE))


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
        elastic_force: the pad's force at ``depth`` (``= force`` unless saturated).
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
        return np.concatenate([w @ n, w @ np.cross(p, n)])

    @cached_property
    def radius(self) -> float:
        """Largest distance from the pressure centre to a patch corner, metres."""
        return float(np.max(np.linalg.norm(self.triangles - self.p, axis=-1)))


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


def _depth_for_force(pad_area: NDArray, base: NDArray, force: float, max_depth: float) -> float:
    """The depth ``d`` at which ``sum pad_area * pressed_area_integral(base + d) = force``.

    The pad force is convex and increasing in ``d`` (an integral of positive parts of
    functions linear in ``d``), so Newton's method started at ``max_depth``, where the force
    exceeds ``force``, descends monotonically onto the root; bisection guards the steps
    where the derivative vanishes."""
    s = np.sort(base, axis=1)
    lo, d = 0.0, max_depth
    for _ in range(60):
        value, frac = pressed_area_integral(s + d, presorted=True)
        excess = float(pad_area @ value) - force
        if abs(excess) <= 1e-12 * force:
            break
        slope = float(pad_area @ frac)
        if excess < 0.0:
            lo = d
        step = d - excess / slope if slope > 0.0 else 0.5 * (lo + d)
        d = step if lo < step <= max_depth else 0.5 * (lo + d)
    return d


def clip_below(tris: NDArray, a: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Clip triangles to the half-space where the linear function ``a >= 0``.

    Args:
        tris: ``(m, 3, 3)`` triangles; a: ``(m, 3)`` the function at their corners.

    Returns:
        ``(triangles, values, source)``: the clipped triangles (winding kept), the function
        at their corners and the index of the input triangle each came from.
    """
    inside = a > 0.0
    count = inside.sum(axis=1)
    idx = np.arange(len(a))
    out_t = [tris[count == 3]]
    out_a = [a[count == 3]]
    out_s = [idx[count == 3]]
    for n_in in (1, 2):
        sel = idx[count == n_in]
        if not len(sel):
            continue
        # Roll so that the odd corner (inside for n_in = 1, outside for 2) comes first.
        first = np.argmax(inside[sel], axis=1) if n_in == 1 else np.argmin(inside[sel], axis=1)
        order = (first[:, None] + np.arange(3)) % 3
        v = tris[sel[:, None], order]
        f = a[sel[:, None], order]
        t1 = (f[:, 0] / (f[:, 0] - f[:, 1]))[:, None]
        t2 = (f[:, 0] / (f[:, 0] - f[:, 2]))[:, None]
        q1 = v[:, 0] + t1 * (v[:, 1] - v[:, 0])
        q2 = v[:, 0] + t2 * (v[:, 2] - v[:, 0])
        zero = np.zeros(len(sel))
        if n_in == 1:
            out_t.append(np.stack([v[:, 0], q1, q2], axis=1))
            out_a.append(np.column_stack([f[:, 0], zero, zero]))
            out_s.append(sel)
        else:
            out_t.append(np.stack([v[:, 1], v[:, 2], q2], axis=1))
            out_a.append(np.column_stack([f[:, 1], f[:, 2], zero]))
            out_t.append(np.stack([v[:, 1], q2, q1], axis=1))
            out_a.append(np.column_stack([f[:, 1], zero, zero]))
            out_s.extend([sel, sel])
    return np.concatenate(out_t), np.concatenate(out_a), np.concatenate(out_s)


def _slabs(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    local: NDArray | None = None,
) -> list[tuple[float, float]]:
    """Ranges of ``s`` (along the axis) that hold each jaw's first touch plus ``max_depth``.

    The Boolean's cost grows with its output, so it is run on two thin slabs instead of the
    whole swept box. Bounds come from the mesh corners: a face that meets the pad's
    footprint has all its corners within one edge length of it, so the first touch is no
    nearer than the nearest such corner; and a corner inside the footprint bounds it from
    the other side. Overlapping slabs (thin parts) are merged.
    """
    o, w, h = gripper.max_opening, gripper.pad_width, gripper.pad_height
    if local is None:  # mesh vertices in the grasp frame
        local = (obj.mesh.vertices - grasp.center) @ grasp.rotation
    s, y, z = local[:, 0], np.abs(local[:, 1]), np.abs(local[:, 2])
    L = obj.max_edge
    near = (y <= 0.5 * w + L) & (z <= 0.5 * h + L)
    inside = (y <= 0.5 * w) & (z <= 0.5 * h)
    half = 0.5 * o
    pad = 1e-6 * max(L, 1e-3)
    if not np.any(near):
        return []
    out = []
    for sign in (1.0, -1.0):  # jaw 0 comes from -s, jaw 1 from +s
        t = sign * s
        lo = max(float(t[near].min()), -half) - pad
        hi = float(t[inside].min()) + gripper.max_depth if np.any(inside) else half
        hi = min(hi + pad, half)
        out.append((lo, hi) if sign > 0 else (-hi, -lo))
    (a0, b0), (a1, b1) = out
    return [(a0, b1)] if b0 >= a1 else out


def _miss(grasp: ParallelJawGrasp, gripper: ParallelJawGripper) -> NoContactError:
    return NoContactError(
        f"grasp: the pads ({gripper.pad_width:g} m x {gripper.pad_height:g} m) miss the "
        f"object along the closing line through {grasp.center.tolist()} "
        f"(axis {grasp.axis.tolist()})"
    )


def _sweep_csg(obj: GraspableObject, grasp: ParallelJawGrasp, gripper: ParallelJawGripper):
    """The object's surface inside the slabs of the box swept by the pads, by manifold3d
    (one Boolean for both jaws): object triangles' corners, their source face ids, and
    the extent along the axis of the whole intersection."""
    import manifold3d

    w, h = gripper.pad_width, gripper.pad_height
    slabs = _slabs(obj, grasp, gripper)
    if not slabs:
        raise _miss(grasp, gripper)
    boxes = [
        manifold3d.Manifold.cube([b - a, w, h], True).translate([0.5 * (a + b), 0.0, 0.0])
        for a, b in slabs
    ]
    T = np.hstack([grasp.rotation, grasp.center[:, None]])
    box = manifold3d.Manifold.compose(boxes).transform(T).as_original()
    solid = obj.manifold ^ box  # box.as_original(): its own run id; the rest is the object's
    mesh = solid.to_mesh64()
    tri = np.asarray(mesh.tri_verts, dtype=np.int64).reshape(-1, 3)
    if not len(tri):
        raise _miss(grasp, gripper)
    V = np.asarray(mesh.vert_properties, dtype=float)[:, :3]
    run_start = np.asarray(mesh.run_index) // 3
    mine = np.zeros(len(tri), dtype=bool)
    for rid, a, b in zip(mesh.run_original_id, run_start[:-1], run_start[1:], strict=True):
        if rid != box.original_id():
            mine[a:b] = True
    face_id = np.asarray(mesh.face_id, dtype=np.int64)
    s = (V - grasp.center) @ grasp.axis
    return V[tri[mine]], face_id[mine], float(s.min()), float(s.max())


def _sweep_clip(obj: GraspableObject, grasp: ParallelJawGrasp, gripper: ParallelJawGripper):
    """The same as :func:`_sweep_csg` by clipping the mesh triangles near the pads'
    footprint against its four side planes in numpy (no Boolean): an independent route
    to the same surface, and faster on large meshes."""
    w, h = gripper.pad_width, gripper.pad_height
    local = (obj.mesh.vertices - grasp.center) @ grasp.rotation
    slabs = _slabs(obj, grasp, gripper, local)
    # A face that meets the footprint has every corner within one edge length of it; keep
    # those, and of them the ones that reach into a slab.
    L = obj.max_edge
    near = (np.abs(local[:, 1]) <= 0.5 * w + L) & (np.abs(local[:, 2]) <= 0.5 * h + L)
    faces = obj.mesh.faces
    idx = np.flatnonzero(near[faces].all(axis=1))
    s_face = local[faces[idx], 0]
    lo, hi = s_face.min(axis=1), s_face.max(axis=1)
    in_slab = np.zeros(len(idx), dtype=bool)
    for a, b in slabs:
        in_slab |= (lo <= b) & (hi >= a)
    idx = idx[in_slab]
    tris = local[faces[idx]]
    for axis, bound in ((1, 0.5 * w), (1, -0.5 * w), (2, 0.5 * h), (2, -0.5 * h)):
        a = bound - tris[:, :, axis] if bound > 0 else tris[:, :, axis] - bound
        tris, _, src = clip_below(tris, a)
        idx = idx[src]
    if not len(tris):
        raise _miss(grasp, gripper)
    s = tris[:, :, 0]
    corners = tris @ grasp.rotation.T + grasp.center
    return corners, idx, float(s.min()), float(s.max())


_SWEEPS = {"csg": _sweep_csg, "clip": _sweep_clip}


def contact_patches(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    force: float | None = None,
    method: str = "csg",
) -> tuple[ContactPatch, ContactPatch]:
    """The contact patches of both jaws at the closing force ``force``.

    Args:
        obj: the object (its manifold3d solid is built once and cached).
        grasp: the grasp pose, object frame.
        gripper: the gripper; ``force`` defaults to its ``max_force``.
        method: ``"csg"``: the pads' swept box intersected with the object by manifold3d
            (REACH's construction); ``"clip"``: the mesh triangles clipped to the pads'
            footprint in numpy. Both give the same patch (tested).

    Raises:
        NoContactError: a pad misses the object, touches no surface facing it, or the
            object reaches past an open jaw along the closing line (the jaw would land on
            it).
    """
    F = (
        gripper.max_force
        if force is None
        else _validate.real("force", force, minimum=0, strict=True)
    )
    sweep = _SWEEPS[_validate.choice("method", method, tuple(_SWEEPS))]
    corners, face_id, s_min, s_max = sweep(obj, grasp, gripper)
    half = 0.5 * gripper.max_opening
    margin = 1e-9 * max(gripper.max_opening, 1.0)
    if s_min <= -half + margin or s_max >= half - margin:
        raise NoContactError(
            f"grasp: the object does not fit between the open jaws (opening "
            f"{gripper.max_opening:g} m) along the closing line through "
            f"{grasp.center.tolist()}: a jaw would land on it"
        )
    n_in = -obj.face_normals[face_id]
    return tuple(  # type: ignore[return-value]
        _jaw_patch(j, grasp, gripper, F, corners, n_in, (s_min, s_max)) for j in (0, 1)
    )


def _jaw_patch(
    jaw: int,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    force: float,
    corners: NDArray,
    n_in: NDArray,
    extent: tuple[float, float],
) -> ContactPatch:
    a_dir = grasp.closing_direction(jaw)
    s0 = extent[0] if jaw == 0 else -extent[1]  # first touch, along a_dir
    cos = n_in @ a_dir
    s = (corners - grasp.center) @ a_dir
    base = s0 - s  # penetration at depth 0 (negative: not yet touched)
    keep = (cos > _FACING) & (base.max(axis=1) + gripper.max_depth > 0.0)
    if not np.any(keep):
        raise NoContactError(f"jaw {jaw}: the pad touches no surface facing it")
    corners, base, cos, normals = corners[keep], base[keep], cos[keep], n_in[keep]
    e1 = corners[:, 1] - corners[:, 0]
    e2 = corners[:, 2] - corners[:, 0]
    area = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)
    k = gripper.stiffness
    pad_area = k * cos * area
    f_max = float(pad_area @ pressed_area_integral(base + gripper.max_depth)[0])
    if f_max <= force:
        depth, saturated = gripper.max_depth, f_max < force * (1.0 - 1e-9)
    else:
        depth, saturated = _depth_for_force(pad_area, base, force, gripper.max_depth), False
    tris, delta, src = clip_below(corners, base + depth)
    e1 = tris[:, 1] - tris[:, 0]
    e2 = tris[:, 2] - tris[:, 0]
    areas = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)
    dsum = delta.sum(axis=1)
    forces = k * areas * dsum / 3.0
    ok = (forces > 0.0) & (areas > 0.0)
    if not np.any(ok):
        raise NoContactError(f"jaw {jaw}: the pad carries no force on the object")
    tris, delta, src, areas, dsum, forces = (
        x[ok] for x in (tris, delta, src, areas, dsum, forces)
    )
    elastic = float(forces @ cos[src])  # the pad's force along the closing direction
    forces = forces * (force / elastic)
    points = (np.einsum("mi,mij->mj", delta, tris) + dsum[:, None] * tris.sum(axis=1)) / (
        4.0 * dsum[:, None]
    )
    normals = normals[src]
    centre = forces @ points / forces.sum()
    mean_n = forces @ normals
    hint = grasp.approach if abs(grasp.approach @ mean_n) < 0.99 * np.linalg.norm(mean_n) else None
    R, p = contact_frame(
        centre, mean_n, hint if hint is not None else np.cross(a_dir, grasp.approach)
    )
    return ContactPatch(
        jaw=jaw,
        triangles=tris,
        normals=normals,
        areas=areas,
        depths=delta,
        points=points,
        forces=forces,
        force=float(force),
        depth=float(depth),
        elastic_force=elastic,
        saturated=bool(saturated),
        closing=a_dir,
        R=R,
        p=p,
    )
