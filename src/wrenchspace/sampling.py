"""Antipodal grasp sampling for parallel jaws, with collision checks.

:func:`antipodal_grasps` (after the antipodal samplers of Dex-Net): surface points are drawn
uniformly over the mesh's area; at each, a closing direction ``v`` is drawn uniformly (in
solid angle) from the friction cone about the inward normal, of half-angle
``atan(mu)``; a ray along ``v`` through the object finds where the line leaves it. The pair
is antipodal when ``v`` is also inside the friction cone at the exit point (its outward
normal within ``atan(mu)`` of ``v``), so that the two contacts can squeeze along their line;
it is kept when the points are closer than the jaws' opening (with a margin). The grasp is
centred between the two points with ``axis = v``; the approach direction is drawn around the
axis. A grasp is returned only if the open gripper (jaws and palm,
:meth:`~wrenchspace.grippers.ParallelJawGripper.boxes`) does not intersect the object
(manifold3d) and, for a stable pose, stays above the table.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import _validate
from ._validate import RNG
from .grasps import ParallelJawGrasp
from .grippers import ParallelJawGripper
from .objects import GraspableObject

__all__ = ["antipodal_grasps", "collides_with_object", "collides_with_table", "gripper_corners"]


def _cone_directions(axes: NDArray, half_angle: float, rng) -> NDArray:
    """Unit vectors uniform (in solid angle) in the cones of ``half_angle`` about ``axes``."""
    n = len(axes)
    cos_t = 1.0 - rng.random(n) * (1.0 - np.cos(half_angle))
    sin_t = np.sqrt(np.maximum(0.0, 1.0 - cos_t**2))
    phi = 2 * np.pi * rng.random(n)
    helper = np.where(np.abs(axes[:, :1]) < 0.9, np.eye(3)[0], np.eye(3)[1])
    e1 = np.cross(axes, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(axes, e1)
    return cos_t[:, None] * axes + sin_t[:, None] * (
        np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2
    )


def gripper_corners(grasps: list[ParallelJawGrasp], gripper: ParallelJawGripper) -> NDArray:
    """``(n, 3 boxes, 8, 3)`` corners of the open gripper's boxes, object frame."""
    corners = []
    for lo, hi in gripper.boxes():
        c = np.array(
            [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
        corners.append(c)
    C = np.stack(corners)  # (3, 8, 3) grasp frame
    R = np.stack([g.rotation for g in grasps])
    c = np.stack([g.center for g in grasps])
    return np.einsum("nij,bkj->nbki", R, C) + c[:, None, None, :]


def collides_with_table(
    grasps: list[ParallelJawGrasp],
    gripper: ParallelJawGripper,
    pose: NDArray,
    clearance: float = 0.001,
) -> NDArray:
    """``(n,)`` whether the open gripper would reach below ``z = clearance`` with the
    object placed by the 4x4 ``pose`` (a stable pose: its table is ``z = 0``)."""
    if not grasps:
        return np.zeros(0, dtype=bool)
    P = gripper_corners(grasps, gripper)
    z = P @ pose[2, :3] + pose[2, 3]
    return np.any(z < clearance, axis=(1, 2))


def collides_with_object(
    obj: GraspableObject, grasp: ParallelJawGrasp, gripper: ParallelJawGripper
) -> bool:
    """Whether the open gripper's boxes intersect the object (manifold3d Boolean)."""
    import manifold3d

    boxes = [
        manifold3d.Manifold.cube(list(hi - lo), False).translate(list(lo))
        for lo, hi in gripper.boxes()
    ]
    T = np.hstack([grasp.rotation, grasp.center[:, None]])
    solid = manifold3d.Manifold.batch_boolean(boxes, manifold3d.OpType.Add).transform(T)
    return (obj.manifold ^ solid).volume() > 1e-12


def antipodal_grasps(
    obj: GraspableObject,
    gripper: ParallelJawGripper,
    n: int = 100,
    *,
    mu: float | None = None,
    approaches: int = 4,
    rng: RNG = 0,
    margin: float = 0.002,
    max_rounds: int = 10,
    pose: NDArray | None = None,
) -> list[ParallelJawGrasp]:
    """Up to ``n`` antipodal, collision-free grasps of ``obj`` (object frame).

    Args:
        obj: the object.
        gripper: its opening and geometry bound the grasps.
        n: how many grasps to return (fewer if the object has no more).
        mu: friction coefficient of the cones (default the object's).
        approaches: approach directions tried about each antipodal axis (evenly spaced,
            with a random offset); each collision-free one is a grasp.
        rng: seed or generator.
        margin: free space each open jaw keeps from the object along the axis, metres.
        max_rounds: rounds of ``4 n`` surface samples before giving up.
        pose: a ``(4, 4)`` stable pose (object to table frame, table at ``z = 0``): only
            grasps whose open gripper stays above the table are returned.
    """
    rng = np.random.default_rng(rng)
    n = _validate.integer("n", n, minimum=1)
    approaches = _validate.integer("approaches", approaches, minimum=1)
    mu = obj.mu if mu is None else _validate.friction("mu", mu)
    alpha = float(np.arctan(mu))
    mesh = obj.mesh
    out: list[ParallelJawGrasp] = []
    for _ in range(max_rounds):
        k = 4 * n
        area = mesh.area_faces / mesh.area_faces.sum()
        faces = rng.choice(len(area), size=k, p=area)
        u = rng.random((k, 2))
        u = np.where(u.sum(axis=1, keepdims=True) > 1.0, 1.0 - u, u)
        tri = mesh.triangles[faces]
        p = tri[:, 0] + u[:, :1] * (tri[:, 1] - tri[:, 0]) + u[:, 1:] * (tri[:, 2] - tri[:, 0])
        inward = -obj.face_normals[faces]
        v = _cone_directions(inward, alpha, rng)
        eps = 1e-6 * max(obj.extent, 1e-3)
        loc, ray, hit = obj.first_hits(p + eps * v, v)
        q = np.full((k, 3), np.nan)
        n_out = np.full((k, 3), np.nan)
        q[ray], n_out[ray] = loc, obj.face_normals[hit]
        width = np.linalg.norm(q - p, axis=1)
        ok = np.isfinite(width)
        ok[ok] &= np.sum(v[ok] * n_out[ok], axis=1) >= np.cos(alpha)
        ok[ok] &= width[ok] <= gripper.max_opening - 2 * margin
        cands = []
        for i in np.flatnonzero(ok):
            axis = v[i]
            offset = rng.random() * 2 * np.pi / approaches
            helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
            e1 = np.cross(axis, helper)
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(axis, e1)
            for j in range(approaches):
                phi = offset + 2 * np.pi * j / approaches
                cands.append(
                    ParallelJawGrasp(
                        0.5 * (p[i] + q[i]), axis, np.cos(phi) * e1 + np.sin(phi) * e2
                    )
                )
        # Cheap first: a mesh vertex inside the open gripper is a collision. The exact
        # Boolean then decides the rest.
        clear = ~_vertices_inside(obj, cands, gripper)
        if pose is not None:
            clear &= ~collides_with_table(cands, gripper, np.asarray(pose, dtype=float))
        for g, free in zip(cands, clear, strict=True):
            if free and not collides_with_object(obj, g, gripper):
                out.append(g)
                if len(out) == n:
                    return out
    return out


def _vertices_inside(
    obj: GraspableObject, grasps: list[ParallelJawGrasp], gripper: ParallelJawGripper
) -> NDArray:
    """``(n,)`` whether some mesh vertex lies inside the open gripper of each grasp."""
    if not grasps:
        return np.zeros(0, dtype=bool)
    V = obj.mesh.vertices
    boxes = gripper.boxes()
    out = np.zeros(len(grasps), dtype=bool)
    step = max(1, 2_000_000 // max(len(V), 1))
    for start in range(0, len(grasps), step):
        chunk = grasps[start : start + step]
        R = np.stack([g.rotation for g in chunk])
        c = np.stack([g.center for g in chunk])
        local = np.einsum("vj,nji->nvi", V, R) - np.einsum("nj,nji->ni", c, R)[:, None, :]
        hit = np.zeros(len(chunk), dtype=bool)
        for lo, hi in boxes:
            hit |= np.any(np.all((local > lo) & (local < hi), axis=2), axis=1)
        out[start : start + len(chunk)] = hit
    return out
