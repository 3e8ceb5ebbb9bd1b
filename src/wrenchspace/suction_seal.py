"""Seal formation of a suction cup on a mesh: the quasi-static spring model (Dex-Net 3.0
supplement, sec. III).

The cup is a ring of ``n`` perimeter vertices and an apex joined by three kinds of springs
(the main Dex-Net 3.0 paper's: *perimeter* springs from each perimeter vertex to the next,
*flexion* springs from each to the one after the next, which resist the ring's bending, and
*cone* springs from the apex to each); at rest it is a right pyramid with a regular ``n``-gon
base of circumradius ``r`` and height ``h``. Placed on the line of approach through the
target ``p`` (direction ``v``, into the object), its perimeter is pressed onto the mesh
without moving sideways: the perimeter vertices land where the side edges of the right
prism over the base meet the mesh, and the perimeter springs follow the intersection of the
prism's side faces with the mesh (sampled at ``samples`` points per face); the flexion and
cone springs are straight. The apex stays on the line of approach, at the height that
keeps the average displacement between it and the perimeter vertices along ``v`` equal to
``h``, and not below the surface::

    a* = p - t* v,    t* = max(h - (1/n) sum_i (v_i - p)^T v, 0).

(The supplement prints ``t* = min([(1/n) sum_i (v_i - p)^T v] - h, 0)``, which is the same
with ``v`` pointing away from the object.) A seal forms when every spring's length is within
``max_stretch`` (10 %) of its rest length; otherwise the reason is reported:

- ``"gap"``: a ray of the ring, or one inside it, misses the object (the cup overhangs an
  edge, or a hole lies under it: the vacuum would leak);
- ``"edge"``: the ring crosses a crease (neighbouring surface normals more than 45 degrees
  apart) or a step (a height change along the ring steeper than the cup can follow), or the
  surface inside the ring lies more than the cup's height above or below it (a ledge);
- ``"curvature"``: the surface is smooth under the ring but curved more than the springs
  can stretch.

What this model does not see: on a sphere every perimeter vertex lands at one height, so
the flexion and cone springs keep their rest lengths and only the perimeter springs'
paths, arcs of the circles where the prism's faces cut the sphere, stretch; a ring of
radius ``r`` with ``n`` vertices fails there only on spheres whose radius ``R`` is below the
root of ``2 rho asin(c / (2 rho)) = (1 + max_stretch) c``, ``c = 2 r sin(pi / n)``,
``rho^2 = R^2 - r^2 cos^2(pi / n)`` (10.22 mm for the default 10 mm, 16-vertex cup: the
model is permissive on spheres, as published).

All rays go to the mesh's ray engine (Embree through ``embreex``) in one call.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import NoContactError
from .grasps import SuctionGrasp
from .grippers import SuctionCup
from .objects import GraspableObject

__all__ = ["Seal", "cup_frame", "seal_formation"]

#: Neighbouring ring samples whose normals differ by more than this are a crease.
CREASE_ANGLE = float(np.radians(45.0))
#: A height change along the ring steeper than this slope is a step.
MAX_SLOPE = 2.0


@dataclass(frozen=True, eq=False)
class Seal:
    """Answer of :func:`seal_formation`.

    Attributes:
        formed: whether the cup seals.
        reason: ``None`` when it does, else ``"gap"``, ``"edge"`` or ``"curvature"``.
        point: where the line of approach meets the surface (the target), object frame.
        perimeter: ``(n, 3)`` perimeter vertices on the surface (NaN where a ray missed).
        apex: ``(3,)`` the apex ``a*``.
        perimeter_stretch: ``(n,)`` relative length change of each perimeter spring (vertex
            ``i`` to ``i + 1``, along the surface).
        flexion_stretch: ``(n,)`` relative length change of each flexion spring (vertex
            ``i`` to ``i + 2``).
        cone_stretch: ``(n,)`` relative length change of each cone spring (the apex to
            vertex ``i``).
        max_stretch: the largest of them (``inf`` with a gap).
        energy: the springs' elastic energy, J.
        planarity: RMS distance of the surface points under the cup from their best plane, m.
        normal: ``(3,)`` the surface normal at the target (inward).
    """

    formed: bool
    reason: str | None
    point: NDArray
    perimeter: NDArray
    apex: NDArray
    perimeter_stretch: NDArray
    flexion_stretch: NDArray
    cone_stretch: NDArray
    max_stretch: float
    energy: float
    planarity: float
    normal: NDArray
    details: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values."""
        return {
            "formed": self.formed,
            "reason": self.reason,
            "point": self.point.tolist(),
            "apex": self.apex.tolist(),
            "max_stretch": self.max_stretch,
            "perimeter_stretch": np.nan_to_num(self.perimeter_stretch, nan=-1).tolist(),
            "flexion_stretch": np.nan_to_num(self.flexion_stretch, nan=-1).tolist(),
            "cone_stretch": np.nan_to_num(self.cone_stretch, nan=-1).tolist(),
            "energy": self.energy,
            "planarity": self.planarity,
        }


def cup_frame(approach: NDArray, angle: float = 0.0) -> tuple[NDArray, NDArray]:
    """Two unit vectors spanning the plane normal to ``approach``, turned by ``angle``."""
    v = approach / np.linalg.norm(approach)
    helper = np.eye(3)[int(np.argmin(np.abs(v)))]
    e1 = np.cross(v, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(v, e1)
    c, s = np.cos(angle), np.sin(angle)
    return c * e1 + s * e2, -s * e1 + c * e2


def _first_hits(obj: GraspableObject, origins: NDArray, direction: NDArray):
    """First hit of each ray (NaN where it misses) and the hit face's outward normal."""
    loc, ray, tri = obj.first_hits(origins, direction)
    pts = np.full(origins.shape, np.nan)
    nrm = np.full(origins.shape, np.nan)
    pts[ray], nrm[ray] = loc, obj.face_normals[tri]
    return pts, nrm


def seal_formation(
    obj: GraspableObject,
    grasp: SuctionGrasp,
    cup: SuctionCup,
    *,
    angle: float = 0.0,
    samples: int = 4,
    interior: int = 2,
) -> Seal:
    """Whether ``cup`` seals on ``obj`` along ``grasp``'s line of approach.

    Args:
        obj: the object.
        grasp: target point (on or near the surface) and approach direction.
        cup: the suction cup.
        angle: rotation of the ring about the approach (the result barely depends on it
            for ``n`` large enough).
        samples: points per side face of the prism, between two perimeter vertices.
        interior: rings of rays inside the cup checked for holes.

    Raises:
        NoContactError: the line of approach misses the object, or meets it more than the
            cup's radius before the target (the target faces away from the approach or is
            hidden behind another part: the cup cannot reach it).
    """
    v = grasp.approach
    n, r, h = cup.vertices, cup.radius, cup.height
    e1, e2 = cup_frame(v, angle)
    far = 2.0 * (obj.extent + np.linalg.norm(grasp.point - obj.com)) + h
    start = grasp.point - far * v
    pts, nrm = _first_hits(obj, start + _ray_offsets(e1, e2, n, samples, interior) * r, v)
    if not np.all(np.isfinite(pts[0])):
        raise NoContactError(
            f"suction: the line of approach through {grasp.point.tolist()} along "
            f"{v.tolist()} misses the object"
        )
    p = pts[0]
    before = float(np.dot(grasp.point - p, v))
    if before > r:
        raise NoContactError(
            f"suction: the line of approach along {v.tolist()} meets the object at "
            f"{p.tolist()}, {1e3 * before:.3g} mm before the target {grasp.point.tolist()}: "
            "the target faces away from the approach or lies behind another surface"
        )
    ring = np.vstack([pts[1 : 1 + n], pts[1 + n : 1 + n + n * samples]])
    perimeter = pts[1 : 1 + n]
    side_pts = pts[1 + n : 1 + n + n * samples].reshape(n, samples, 3)
    side_nrm = nrm[1 + n : 1 + n + n * samples].reshape(n, samples, 3)
    inner = pts[1 + n + n * samples :]
    # Each perimeter spring's path: v_i, the side samples, v_{i+1}.
    path = np.concatenate(
        [perimeter[:, None], side_pts, np.roll(perimeter, -1, axis=0)[:, None]], axis=1
    )
    seg = np.linalg.norm(np.diff(path, axis=1), axis=2)  # (n, samples + 1)
    rest_p = 2 * r * np.sin(np.pi / n)
    depth = (perimeter - p) @ v
    t = max(h - float(np.nanmean(depth)), 0.0) if np.all(np.isfinite(depth)) else h
    apex = p - t * v
    rest_c = float(np.hypot(r, h))
    cone = (np.linalg.norm(perimeter - apex, axis=1) - rest_c) / rest_c
    rest_f = 2 * r * np.sin(2 * np.pi / n)
    flex = (np.linalg.norm(np.roll(perimeter, -2, axis=0) - perimeter, axis=1) - rest_f) / rest_f
    perim = (seg.sum(axis=1) - rest_p) / rest_p
    gap = not (np.all(np.isfinite(ring)) and np.all(np.isfinite(inner)))
    reason = None
    if gap:
        reason = "gap"
    else:
        path_normals = np.concatenate(
            [nrm[1 : 1 + n][:, None], side_nrm, np.roll(nrm[1 : 1 + n], -1, axis=0)[:, None]],
            axis=1,
        )
        # a step inside the ring: the target or an inner ring higher or lower than the
        # perimeter by more than the cup's height (a ledge or a neck under the cup)
        inner_h = np.concatenate([[0.0], (inner - p) @ v])
        ledge = np.max(np.abs(inner_h - float(np.mean(depth)))) > h
        if ledge or _crease_or_step(path, path_normals, v, rest_p / (samples + 1)):
            reason = "edge"
    stretches = np.concatenate([np.abs(perim), np.abs(flex), np.abs(cone)])
    max_stretch = float(np.max(stretches)) if not gap else float("inf")
    if reason is None and max_stretch > cup.max_stretch:
        reason = "curvature"
    under = np.vstack([p[None], perimeter, inner]) if not gap else np.vstack([p[None]])
    planarity = (
        _planarity(under) if len(under) >= 3 and np.all(np.isfinite(under)) else float("inf")
    )
    energy = 0.5 * (
        cup.perimeter_stiffness * np.nansum((perim * rest_p) ** 2)
        + cup.flexion_stiffness * np.nansum((flex * rest_f) ** 2)
        + cup.cone_stiffness * np.nansum((cone * rest_c) ** 2)
    )
    return Seal(
        formed=reason is None,
        reason=reason,
        point=p,
        perimeter=perimeter,
        apex=apex,
        perimeter_stretch=perim,
        flexion_stretch=flex,
        cone_stretch=cone,
        max_stretch=max_stretch,
        energy=float(energy),
        planarity=planarity,
        normal=-nrm[0],
    )


def _ray_offsets(e1: NDArray, e2: NDArray, n: int, samples: int, interior: int) -> NDArray:
    """The rays' offsets from the line of approach, in units of the cup's radius: the
    target's (0), the ``n`` side edges, ``samples`` per side face, and ``interior`` inner
    rings at fractions of the radius."""
    th = 2 * np.pi * np.arange(n) / n
    corners = np.cos(th)[:, None] * e1 + np.sin(th)[:, None] * e2  # unit, (n, 3)
    w = (np.arange(1, samples + 1) / (samples + 1))[None, :, None]
    sides = corners[:, None, :] * (1 - w) + np.roll(corners, -1, axis=0)[:, None, :] * w
    rings = [corners * (k / (interior + 1)) for k in range(1, interior + 1)]
    return np.vstack([np.zeros((1, 3)), corners, sides.reshape(-1, 3), *rings])


def _crease_or_step(path: NDArray, normals: NDArray, v: NDArray, spacing: float) -> bool:
    """Whether the perimeter springs' paths (``(n, k, 3)`` points with their surface
    normals) cross a crease (neighbouring normals more than :data:`CREASE_ANGLE` apart)
    or a step (a height change along ``v`` steeper than :data:`MAX_SLOPE` over the
    samples' ``spacing``)."""
    cosang = np.sum(normals[:, 1:] * normals[:, :-1], axis=2)
    steep = np.abs(np.diff(path @ v, axis=1)) > MAX_SLOPE * spacing
    return bool(np.any(cosang < np.cos(CREASE_ANGLE)) or np.any(steep))


def _planarity(points: NDArray) -> float:
    """RMS distance of points from their least-squares plane."""
    c = points - points.mean(axis=0)
    s = np.linalg.svd(c, compute_uv=False)
    return float(s[-1] / np.sqrt(len(points)))
