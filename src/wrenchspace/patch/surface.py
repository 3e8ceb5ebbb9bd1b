"""The surface under the pads: the footprint clip, each jaw's first touch from its own side,
and the patches of a grasp (:func:`contact_patches`, by clipping or by a manifold3d
Boolean)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .. import _validate
from ..errors import NoContactError
from ..geometry import corner_bounds
from ..grasps import ParallelJawGrasp
from ..grippers import ParallelJawGripper
from ..objects import GraspableObject
from .core import (
    ContactPatch,
)
from .pressing import (
    clip_below,
    press,
)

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
    # (numpy.compress: the rows of a boolean mask, several times faster than a mask index
    # on a multi-dimensional array)
    part, part_tags = np.compress(cut, tris, axis=0), tags[cut]
    for axis, bound, sign in ((1, y[1], 1.0), (1, y[0], -1.0), (2, z[1], 1.0), (2, z[0], -1.0)):
        if not len(part):
            break
        part, _, src = clip_below(part, sign * (bound - part[:, :, axis]))
        part_tags = part_tags[src]
    kept = np.compress(inside, tris, axis=0)
    return np.concatenate([kept, part]), np.concatenate([tags[inside], part_tags])


def footprint_surface(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    y: tuple[float, float],
    z: tuple[float, float],
    faces: NDArray | None = None,
) -> tuple[NDArray, NDArray]:
    """The object surface over a rectangle of the grasp frame's ``y-z`` plane.

    The object's faces (or the candidate ``faces``, indices; by default those the
    object's :attr:`~wrenchspace.objects.GraspableObject.face_grid` finds near the
    rectangle) are moved into the grasp frame (x: closing axis, z: approach) and clipped to
    ``y[0] <= y <= y[1]``, ``z[0] <= z <= z[1]``, so that what is left is exactly the
    surface a body with that footprint, moving along the closing axis, can meet.

    Returns:
        ``(local, source)``: ``(m, 3, 3)`` clipped triangles in the grasp frame and the
        index of the mesh face each came from.
    """
    R, c = grasp.rotation, grasp.center
    if faces is None:
        faces = obj.faces_near_box(R, c, (-np.inf, y[0], z[0]), (np.inf, y[1], z[1]))
    idx = np.asarray(faces, dtype=np.int64)
    tris = (np.take(obj.triangles, idx, axis=0) - c) @ R
    return clip_rect(tris, idx, y, z)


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
    if len(local):
        lo, hi = corner_bounds(local[:, :, 0])
        raise_touch(int(status[0]), opening, float(hi.max() - lo.min()))
    raise_touch(int(status[0]), opening)
    return float(s0[0]), float(s1[0])


def raise_touch(status: int, opening: float, span: float | None = None) -> None:
    """The error of a :func:`first_touches` status other than :data:`TOUCHED`; ``span``:
    the extent along the axis of the surface under the pads, which says whether the object
    is too wide for the jaws or only off-centre (a boss that a jaw would land on)."""
    if status in (IN_JAW_0, IN_JAW_1):
        jaw = 0 if status == IN_JAW_0 else 1
        if span is not None and span < opening:
            raise JawCollisionError(
                f"open jaw {jaw} would land on the object: under the pads it spans "
                f"{span:g} m along the axis, which fits the opening ({opening:g} m), but "
                f"not centred (move the grasp centre along the axis)"
            )
        raise JawCollisionError(
            f"the object does not fit between the open jaws (opening {opening:g} m"
            + ("" if span is None else f"; under the pads it spans {span:g} m")
            + f"): it reaches into jaw {jaw}, which would land on it"
        )
    if status == NOT_UNDER:
        raise NoContactError("no object surface under the pads")
    if status == NOT_BETWEEN:
        raise NoContactError("no object surface between the open jaws")


def miss(grasp: ParallelJawGrasp, gripper: ParallelJawGripper, why: str) -> NoContactError:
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
            f"grasp: on the closing line through {grasp.center.tolist()} (axis "
            f"{grasp.axis.tolist()}), {exc}"
        ) from None
    except NoContactError as exc:
        raise miss(grasp, gripper, str(exc)) from None
    keep = in_reach(local, np.array([s0]), np.array([s1]), np.zeros(len(local), int), gripper)
    return np.compress(keep, local, axis=0), src[keep], s0, s1


def in_reach(local: NDArray, s0: NDArray, s1: NDArray, req: NDArray, gripper) -> NDArray:
    """Which triangles lie between their grasp's first touches and within the pads'
    largest depth of one of them."""
    s = local[:, :, 0]
    lo, hi = corner_bounds(s)
    a, b = s0[req], s1[req]
    keep = (lo <= a + gripper.max_depth) | (hi >= b - gripper.max_depth)
    return keep & (lo >= a - 1e-12) & (hi <= b + 1e-12)


def csg_surface(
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
    F = gripper.max_force if force is None else _validate.force("force", force)
    method = _validate.choice("method", method, PATCH_METHODS)
    local, src, s0, s1 = pad_surface(obj, grasp, gripper)
    if method == "csg":
        corners, src = csg_surface(obj, grasp, gripper, s0, s1)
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
