"""The pads pressed at an object pose: the pressed states a closing asks for, computed one
batch per round (:func:`pressed_states`), the faces searched while settling
(:class:`Surface`), and the pads' energy, pressure wrench and stiffness (:class:`State`;
see :mod:`wrenchspace.closing`, step 3)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import NoContactError
from ..face_grid import BLOCK, bounds_in_frame
from ..geometry import corner_bounds, cross, skew, so3_exp
from ..grasps import ParallelJawGrasp
from ..grippers import ParallelJawGripper
from ..objects import GraspableObject
from ..patch import (
    TOUCHED,
    ContactPatch,
    Pressed,
    clip_rect,
    first_touches,
    footprint_surface,
    in_reach,
    pad_surface,
    press,
    press_many,
)

#: The faces a settling closing presses are chosen again once the object has moved by
#: half this many pad sizes (:class:`Surface`): a cost, not an answer (faces left out
#: are checked as they come into reach).
SURFACE_MARGIN = 0.5


@dataclass(frozen=True, eq=False)
class State:
    """The pads pressed on the object at one pose of the object in the hand (the hand's
    pose in the object frame is ``grasp``); vectors in the hand frame."""

    grasp: ParallelJawGrasp
    pressed: Pressed
    stiffness: float  # the pads' k, Pa/m
    #: friction verdicts asked of this state, by friction coefficient (:class:`Verdict`)
    verdicts: dict[float, bool] = field(default_factory=dict)

    @property
    def s0(self) -> float:
        return self.pressed.s0

    @property
    def s1(self) -> float:
        return self.pressed.s1

    @property
    def wrench(self) -> NDArray:
        """``(6,)`` the net pressure wrench on the object, hand frame, about its origin."""
        return self.pressed.wrench

    @cached_property
    def K(self) -> NDArray:
        """``(6, 6)`` the pads' stiffness, same frame (:func:`stiffness`)."""
        return stiffness(self.pressed, self.stiffness)

    @cached_property
    def energy(self) -> float:
        """The pads' energy ``V`` (module docstring, step 3)."""
        p = self.pressed
        return energy(p, self.stiffness) + p.force * (p.s1 - p.s0 - float(p.depth.sum()))

    @cached_property
    def patches(self) -> tuple[ContactPatch, ContactPatch]:
        """The two patches in the object frame."""
        return self.pressed.patches(self.grasp)


class Surface:
    """The object's faces that can come under the pads while it settles near a pose: those
    within ``margin`` of the pads' footprint and, once the first touches ``s0, s1`` are
    known, within ``margin`` of the pads' reach along the axis. The faces left out by the
    reach are kept to check that none has come into reach (:meth:`misses`): a pad that
    slides off a ridge drops onto surface far from its first touch."""

    def __init__(
        self,
        obj: GraspableObject,
        grasp: ParallelJawGrasp,
        gripper,
        margin: float,
        touches: tuple[float, float] | None = None,
    ):
        self.obj, self.gripper, self.margin = obj, gripper, margin
        self._choose(grasp, touches)

    def _choose(self, grasp: ParallelJawGrasp, touches: tuple[float, float] | None) -> None:
        gripper, margin = self.gripper, self.margin
        w, h = 0.5 * gripper.pad_width + margin, 0.5 * gripper.pad_height + margin
        R, c = grasp.rotation, grasp.center
        faces = self.obj.faces_near_box(R, c, (-np.inf, -w, -h), (np.inf, w, h))
        lo, hi = bounds_in_frame(self.obj.triangles, faces, R, c)
        beside = (hi[:, 1] < -w) | (lo[:, 1] > w) | (hi[:, 2] < -h) | (lo[:, 2] > h)
        faces, lo, hi = faces[~beside], lo[~beside], hi[~beside]
        # how far the faces reach from the origin: the far corner of their bounding box
        radius = np.sqrt(np.maximum(lo * lo, hi * hi).sum(axis=1))
        self.left_out = faces[:0]
        self.left_lo = self.left_hi = np.zeros((0, 3))
        self.left_radius = np.zeros(0)
        if touches is not None:
            d = gripper.max_depth + margin
            s0, s1 = touches
            a, b = lo[:, 0], hi[:, 0]
            reach = ((a <= s0 + d) & (b >= s0 - margin)) | ((a <= s1 + margin) & (b >= s1 - d))
            # the left-out faces' bounds and reach in this frame, for misses' first test
            self.left_out = faces[~reach]
            self.left_lo, self.left_hi = lo[~reach], hi[~reach]
            self.left_radius = radius[~reach]
            faces, lo, hi, radius = faces[reach], lo[reach], hi[reach], radius[reach]
        self.faces = faces
        self.grasp = grasp
        # the chosen faces' bounds and reach in this frame, for pressed_states' first test
        self.face_lo, self.face_hi, self.face_radius = lo, hi, radius

    def refresh(self, grasp: ParallelJawGrasp, jaws: tuple[float, float], body: float) -> None:
        """Choose the faces again about ``grasp``, from its first touches on all faces
        beside the pads with the jaws closing from ``jaws`` (:func:`closing_from`;
        raises as :func:`~wrenchspace.patch.pad_surface`)."""
        self._choose(grasp, None)
        _, _, s0, s1 = pad_surface(self.obj, grasp, self.gripper, self.faces, jaws, body)
        self._choose(grasp, (s0, s1))

    def covers(self, grasp: ParallelJawGrasp, radius: float) -> bool:
        """Whether points within ``radius`` of the hand origin have moved less than the
        margin since the faces were chosen."""
        turn = turn_angle(self.grasp.rotation, grasp.rotation)
        move = float(np.linalg.norm(grasp.center - self.grasp.center))
        return radius * turn + move < 0.5 * self.margin

    def misses(
        self,
        grasp: ParallelJawGrasp,
        s0: float,
        s1: float,
        jaws: tuple[float, float],
        body: float,
    ) -> bool:
        """Whether a left-out face lies under a pad at ``grasp``, between the jaws (their
        faces at ``jaws``, :func:`closing_from`) or in a jaw's ``body``, within the
        pads' largest depth of the touches ``s0, s1`` found on the chosen faces (or nearer
        the jaw): the touches, or what the pads press, would then be wrong
        (:func:`misses`)."""
        out = misses([self], [grasp], np.array([s0]), np.array([s1]), np.array([jaws]), [body])
        return bool(out[0])


def turn_angle(Ra: NDArray, Rb: NDArray) -> float:
    """The angle (rad) of the rotation between the frames ``Ra`` and ``Rb`` (from its sine
    and cosine: accurate for small angles too)."""
    R = Ra.T @ Rb
    sin = 0.5 * float(np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]))
    return float(np.arctan2(sin, 0.5 * (np.trace(R) - 1.0)))


def turn_angles(Ra: NDArray, Rb: NDArray) -> NDArray:
    """:func:`turn_angle` of stacks of frames, ``(n, 3, 3)`` each."""
    R = np.einsum("nji,njk->nik", Ra, Rb)
    axis = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]])
    sin = 0.5 * np.sqrt(np.einsum("in,in->n", axis, axis))
    return np.arctan2(sin, 0.5 * (R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2] - 1.0))


def widened(
    surfaces: Sequence[Surface],
    grasps: Sequence[ParallelJawGrasp],
    of: NDArray,
    lo: NDArray,
    hi: NDArray,
    radius: NDArray,
) -> tuple[NDArray, NDArray]:
    """Bounds ``lo, hi`` (``(m, 3)``) of faces in the frames their surfaces were chosen in
    (face ``i`` of surface ``of[i]``, its corners within ``radius[i]`` of that frame's
    origin) widened to hold the faces in the frames of ``grasps``: a point at ``l`` there
    is now within ``theta |l| + |dc|`` of it (``theta`` the turn, ``dc`` the shift of the
    hand's origin since), plus a nanometre for rounding."""
    turn = turn_angles(
        np.stack([sf.grasp.rotation for sf in surfaces]), np.stack([g.rotation for g in grasps])
    )
    centres = np.stack([g.center for g in grasps])
    shift = np.linalg.norm(centres - np.stack([sf.grasp.center for sf in surfaces]), axis=1)
    slack = (turn[of] * radius + shift[of]) * (1.0 + 1e-9) + 1e-9
    return lo - slack[:, None], hi + slack[:, None]


def misses(
    surfaces: Sequence[Surface],
    grasps: Sequence[ParallelJawGrasp],
    s0: NDArray,
    s1: NDArray,
    jaws: NDArray,
    body: ArrayLike,
) -> NDArray:
    """:meth:`Surface.misses` of several surfaces (of one object and gripper) at once:
    the left-out faces' bounds first, all together, then the exact clip of the few left
    for the surfaces that have any."""
    out = np.zeros(len(surfaces), dtype=bool)
    counts = [len(sf.left_out) for sf in surfaces]
    if not sum(counts):
        return out
    obj, gripper = surfaces[0].obj, surfaces[0].gripper
    w, h = 0.5 * gripper.pad_width, 0.5 * gripper.pad_height
    d = gripper.max_depth
    body = np.broadcast_to(np.asarray(body, dtype=float), (len(surfaces),))
    faces = np.concatenate([sf.left_out for sf in surfaces])
    of = np.repeat(np.arange(len(surfaces)), counts)
    R = np.stack([g.rotation for g in grasps])
    c = np.stack([g.center for g in grasps])

    def near(lo: NDArray, hi: NDArray, k: NDArray) -> NDArray:
        return ((lo <= s0[k] + d) & (hi >= jaws[k, 0] - body[k])) | (
            (hi >= s1[k] - d) & (lo <= jaws[k, 1] + body[k])
        )

    # First the bounds kept in each surface's own frame, widened by the motion since
    # (widened); only the faces that might then be near are moved into the hand frame.
    lo, hi = widened(
        surfaces,
        grasps,
        of,
        np.concatenate([sf.left_lo for sf in surfaces]),
        np.concatenate([sf.left_hi for sf in surfaces]),
        np.concatenate([sf.left_radius for sf in surfaces]),
    )
    under = (lo[:, 1] <= w) & (hi[:, 1] >= -w) & (lo[:, 2] <= h) & (hi[:, 2] >= -h)
    maybe = np.flatnonzero(under & near(lo[:, 0], hi[:, 0], of))
    faces, of = faces[maybe], of[maybe]
    lo, hi = corner_bounds(hand_triangles(obj.triangles, faces, of, R, c))
    under = (lo[:, 1] <= w) & (hi[:, 1] >= -w) & (lo[:, 2] <= h) & (hi[:, 2] >= -h)
    suspect = under & near(lo[:, 0], hi[:, 0], of)
    for k in np.unique(of[suspect]):
        local, _ = footprint_surface(obj, grasps[k], (-w, w), (-h, h), faces[suspect & (of == k)])
        if len(local):
            s_lo, s_hi = corner_bounds(local[:, :, 0])
            out[k] = bool(np.any(near(s_lo, s_hi, np.full(len(local), k))))
    return out


def energy(p: Pressed, k: float) -> float:
    """The pads' elastic energy ``(k/2) integral delta^2 dA`` (projected area) over their
    patches: per clipped triangle ``c_t A_t (sum a_i^2 + sum_{i<j} a_i a_j) / 6``."""
    a = p.depths
    quad = (a * a).sum(axis=1) + a[:, 0] * a[:, 1] + a[:, 1] * a[:, 2] + a[:, 0] * a[:, 2]
    return float(0.5 * k * np.sum(p.cos * p.areas * quad) / 6.0)


def stiffness(p: Pressed, k: float) -> NDArray:
    """``(6, 6)`` the pads' stiffness in the hand frame about its origin, with each pad's
    force held at the closing force.

    Material part: a pad point's penetration changes by ``-(u . n) / c`` under an object
    motion ``u = v + omega x x`` (``c = n . a``), so with ``J(x) = [n; x x n]``, per jaw,
    ``K_m = k integral J J^T / c dA - m m^T / C``, ``m = k integral J dA``,
    ``C = k integral c dA`` (the second term: the jaw moves to keep its force). ``J J^T``
    is quadratic in ``x``, so the rule of the three edge midpoints (weights ``A / 3``)
    integrates it exactly over each pressed triangle. Geometric part (per triangle, at its
    pressure centroid, integrated over the pad plane, which is fixed in the hand): the
    surface point under a pad point slides along ``a`` by ``ds = (J . xi) / c`` and its
    normal turns by ``omega x n``, so the force changes by
    ``f (omega x n - n ((omega x n) . a) / c)`` and its torque also by
    ``ds f (a x n)``; on a pair of squeezed faces this is the squeeze times their
    distance. Symmetrised; the curvature of the surface (facets are flat) is left out."""
    V, n, c = p.triangles, p.normals, p.cos
    A = k * p.areas
    Q = 0.5 * (V + V[:, [1, 2, 0]]).reshape(-1, 3)  # edge midpoints
    nq = np.repeat(n, 3, axis=0)
    J = np.hstack([nq, cross(Q, nq)])  # (3 m, 6)
    K = (J.T * np.repeat(A / (3.0 * np.maximum(c, 1e-6)), 3)) @ J
    jq = np.repeat(p.jaw, 3)
    wq = np.repeat(A / 3.0, 3)
    for j in (0, 1):
        m = wq[jq == j] @ J[jq == j]
        sel = p.jaw == j
        K -= np.outer(m, m) / max(float(A[sel] @ c[sel]), 1e-300)
    # Geometric part, integrated over the fixed pad plane: under the motion xi the
    # surface point under a pad point moves along the closing direction a by
    # ds = (J . xi) / c, and its normal turns by omega x n, which changes the force
    # f n / c per pad area by f (omega x n - n (omega x n) . a / c).
    f, pt = p.forces, p.points
    a = np.zeros_like(n)
    a[:, 0] = 1.0 - 2.0 * p.jaw
    na = cross(n, a)
    J_t = np.hstack([n, cross(pt, n)])
    D_fr = -f[:, None, None] * skew(n) - (f / c)[:, None, None] * n[:, :, None] * na[:, None, :]
    D = np.zeros((6, 6))
    D[:3, 3:] = D_fr.sum(axis=0)
    D[3:, :] = np.einsum("m,mi,mj->ij", -f / c, na, J_t)  # (a x n) = -(n x a)
    D[3:, 3:] += np.einsum("mij,mjk->ik", skew(pt), D_fr)
    K -= 0.5 * (D + D.T)
    return K


@dataclass(frozen=True, eq=False)
class Request:
    """A pressed state that a closing asks for (:func:`pressed_states`): the pads pressed with
    ``force`` at the object pose ``grasp``, on ``surface``'s faces (``None``: the whole
    mesh), near the state ``near``."""

    grasp: ParallelJawGrasp
    force: float
    surface: Surface | None
    near: State | None = None


@dataclass(frozen=True, eq=False)
class Verdict:
    """A friction verdict that a closing asks for: whether friction with coefficient
    ``mu`` holds the object at ``state``
    (:func:`~wrenchspace.closing.friction.pressed_holds_many` answers a round's verdicts
    together)."""

    state: State
    mu: float


def pressed_state(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    force: float,
    surface: Surface | None,
    near: State | None = None,
) -> State:
    """The pads at the object pose ``grasp`` (:func:`pressed_states` of one request; raises its
    :class:`~wrenchspace.errors.NoContactError`)."""
    out = pressed_states(obj, gripper, [Request(grasp, force, surface, near)])[0]
    if isinstance(out, NoContactError):
        raise out
    return out


def pressed_states(
    obj: GraspableObject, gripper: ParallelJawGripper, requests: Sequence[Request]
) -> list[State | NoContactError]:
    """The pressed states of several requests at once, each a :class:`State` or the
    :class:`~wrenchspace.errors.NoContactError` it meets. ``near``, a state at a nearby
    pose, starts the pads' depth search, and the jaws close from where they were there
    (:func:`closing_from`) rather than from the open gripper.

    The requests on a chosen surface go through one clip, one first-touch search and one
    depth solve for all of them (the per-triangle arithmetic does not depend on which
    other requests share the batch, so one request's answer is the same alone or in a
    batch); a request on the whole mesh, one whose chosen faces no longer cover its
    touches (:meth:`Surface.misses`) or one that meets no contact is answered alone
    (:func:`_state_alone`)."""
    out: list[State | NoContactError | None] = [None] * len(requests)
    batch = [i for i, r in enumerate(requests) if r.surface is not None and len(r.surface.faces)]
    for i in set(range(len(requests))) - set(batch):
        out[i] = _state_alone(obj, gripper, requests[i])
    if not batch:
        return out  # type: ignore[return-value]
    reqs = [requests[i] for i in batch]
    jaws, body = closing_from_many([r.near for r in reqs], [r.grasp for r in reqs], gripper)
    surfaces = [sf for r in reqs if (sf := r.surface) is not None]  # all: see batch
    faces = np.concatenate([sf.faces for sf in surfaces])
    of = np.repeat(np.arange(len(reqs)), [len(sf.faces) for sf in surfaces])
    w, h = 0.5 * gripper.pad_width, 0.5 * gripper.pad_height
    # Only faces whose bounds, widened by the motion since their surface was chosen, reach
    # the pads' footprint are moved into the hand frame and clipped (the rest clip to
    # nothing): the same triangles, in the same order.
    lo, hi = widened(
        surfaces,
        [r.grasp for r in reqs],
        of,
        np.concatenate([sf.face_lo for sf in surfaces]),
        np.concatenate([sf.face_hi for sf in surfaces]),
        np.concatenate([sf.face_radius for sf in surfaces]),
    )
    near = (lo[:, 1] <= w) & (hi[:, 1] >= -w) & (lo[:, 2] <= h) & (hi[:, 2] >= -h)
    faces, of = faces[near], of[near]
    R = np.stack([r.grasp.rotation for r in reqs])
    c = np.stack([r.grasp.center for r in reqs])
    tris = hand_triangles(obj.triangles, faces, of, R, c)
    local, at = clip_rect(tris, np.arange(len(faces)), (-w, w), (-h, h))
    req, src = of[at], faces[at]
    s0, s1, status = first_touches(local, req, None, body, jaws)
    alone = status != TOUCHED
    ok = np.flatnonzero(~alone)
    alone[ok] = misses(
        [surfaces[k] for k in ok],
        [reqs[k].grasp for k in ok],
        s0[ok],
        s1[ok],
        jaws[ok],
        body[ok],
    )
    keep = in_reach(local, s0, s1, req, gripper) & ~alone[req]
    local, req, src = np.compress(keep, local, axis=0), req[keep], src[keep]
    # Renumber the batched requests so that the depth solve sees only them.
    use = np.flatnonzero(~alone)
    index = np.full(len(reqs), -1)
    index[use] = np.arange(len(use))
    req = index[req]
    n_src = np.take(obj.face_normals, src, axis=0)[:, None, :]
    normals = -to_hand(n_src, np.take(R[use], req, axis=0))[:, 0, :]
    guess = np.full((len(use), 2), np.nan)
    for row, k in enumerate(use):
        nearby = reqs[k].near
        if nearby is not None:
            guess[row] = nearby.pressed.depth
    forces = np.array([reqs[k].force for k in use], dtype=float)
    pressed = press_many(local, src, normals, req, s0[use], s1[use], gripper, forces, guess)
    for k, p in zip(use, pressed, strict=True):
        out[batch[k]] = (
            p if isinstance(p, NoContactError) else State(reqs[k].grasp, p, gripper.stiffness)
        )
    for k in np.flatnonzero(alone):
        out[batch[k]] = _state_alone(obj, gripper, reqs[k])
    return out  # type: ignore[return-value]


def to_hand(d: NDArray, R: NDArray) -> NDArray:
    """``d @ R`` per row of ``(m, v, 3)`` points with ``(m, 3, 3)`` rotations, written out
    elementwise so that each row's answer does not depend on the others: output column
    ``j`` is ``(d_0 R_0j + d_1 R_1j) + d_2 R_2j``, one column at a time (numpy's loops over
    the short last axis, broadcast, cost four times more)."""
    dt = d.transpose(2, 0, 1)  # dt[i] = d[..., i]
    Rt = R.transpose(1, 2, 0)  # Rt[i, j] = R[:, i, j]
    out = np.empty(d.shape)
    for j in range(3):
        col = dt[0] * Rt[0, j][:, None]
        col += dt[1] * Rt[1, j][:, None]
        col += dt[2] * Rt[2, j][:, None]
        out[:, :, j] = col
    return out


def hand_triangles(
    triangles: NDArray, faces: NDArray, of: NDArray, R: NDArray, c: NDArray
) -> NDArray:
    """``(m, 3, 3)`` the faces ``faces`` of ``triangles`` in the hand frames of their
    requests (face ``i`` in the frame ``R[of[i]], c[of[i]]``: :func:`to_hand` of the corners
    less ``c``), computed in blocks of :data:`~wrenchspace.face_grid.BLOCK` faces so that
    the temporaries stay small on a large mesh (every face of a fine sphere can lie near
    the pads); each row's numbers are its own, whatever the blocks."""
    out = np.empty((len(faces), 3, 3))
    for i in range(0, len(faces), BLOCK):
        f, k = faces[i : i + BLOCK], of[i : i + BLOCK]
        # (numpy.take: the same rows, several times faster than fancy indexing here)
        d = np.take(triangles, f, axis=0) - np.take(c, k, axis=0)[:, None, :]
        out[i : i + BLOCK] = to_hand(d, np.take(R, k, axis=0))
    return out


def _state_alone(
    obj: GraspableObject, gripper: ParallelJawGripper, request: Request
) -> State | NoContactError:
    """One request of :func:`pressed_states` on its own: the first touches on the chosen faces,
    chosen again when a face left out has come into reach (or none touches), else on the
    whole mesh."""
    grasp, surface, near = request.grasp, request.surface, request.near
    jaws, body = closing_from(near, grasp, gripper)
    try:
        if surface is None:
            local, src, s0, s1 = pad_surface(obj, grasp, gripper, None, jaws, body)
        else:
            try:
                local, src, s0, s1 = pad_surface(obj, grasp, gripper, surface.faces, jaws, body)
                stale = surface.misses(grasp, s0, s1, jaws, body)
            except NoContactError:  # perhaps only on the chosen faces
                stale = len(surface.left_out) > 0
                if not stale:
                    raise
            if stale:
                surface.refresh(grasp, jaws, body)
                local, src, s0, s1 = pad_surface(obj, grasp, gripper, surface.faces, jaws, body)
        R = np.broadcast_to(grasp.rotation, (len(src), 3, 3))
        normals = -to_hand(obj.face_normals[src][:, None, :], R)[:, 0, :]
        guess = None if near is None else near.pressed.depth
        pressed = press(local, src, normals, s0, s1, gripper, request.force, guess)
    except NoContactError as exc:
        return exc
    return State(grasp, pressed, gripper.stiffness)


def closing_from(
    near: State | None, grasp: ParallelJawGrasp, gripper: ParallelJawGripper
) -> tuple[tuple[float, float], float]:
    """Where the jaw faces close from along the axis at the object pose ``grasp``, and how
    far behind them a surface means the object has run into a jaw: at the commanded pose
    (``near`` is ``None``) the open gripper's faces ``-+opening / 2`` and the jaws' body
    thickness (:func:`~wrenchspace.patch.first_touch`). While the object settles the
    jaws are closed on it, at the touches of the nearby state ``near``: surface that
    comes to lie up to a body's thickness behind a pad face (plus ``gap``, the farthest
    a point of the box between the touches and under the pads moves from ``near``'s
    pose to ``grasp``; a rigid motion's displacement is affine, so its largest norm over
    the box is at a corner) pushes that force-driven jaw back; surface farther behind is
    behind the jaw (a far wall of a mug behind a pad closed inside it), and only surface
    across that plane has run into it. The open faces bound both."""
    jaws, body = closing_from_many([near], [grasp], gripper)
    return (float(jaws[0, 0]), float(jaws[0, 1])), float(body[0])


def closing_from_many(
    nears: Sequence[State | None],
    grasps: Sequence[ParallelJawGrasp],
    gripper: ParallelJawGripper,
) -> tuple[NDArray, NDArray]:
    """:func:`closing_from` of several requests at once: ``(jaws, body)``, ``(n, 2)`` and
    ``(n,)``."""
    n = len(grasps)
    half = 0.5 * np.array([gripper.opening_for(g) for g in grasps], dtype=float)
    jaws = np.column_stack([-half, half])
    body = np.full(n, float(gripper.jaw_thickness))
    settling = [k for k, st in enumerate(nears) if st is not None]
    if not settling:
        return jaws, body
    w, h = 0.5 * gripper.pad_width, 0.5 * gripper.pad_height
    near = [st for st in nears if st is not None]
    s = np.array([[st.s0, st.s1] for st in near], dtype=float)
    corners = np.empty((len(near), 8, 3))
    corners[:, :, 0] = np.repeat(s, 4, axis=1)
    corners[:, :, 1] = np.tile(np.repeat([-w, w], 2), 2)
    corners[:, :, 2] = np.tile([-h, h], 4)
    Ra = np.stack([st.grasp.rotation for st in near])
    ca = np.stack([st.grasp.center for st in near])
    Rb = np.stack([grasps[k].rotation for k in settling])
    cb = np.stack([grasps[k].center for k in settling])
    # the same object points at the new pose
    moved = (corners @ Ra.transpose(0, 2, 1) + (ca - cb)[:, None, :]) @ Rb
    back = np.linalg.norm(moved - corners, axis=2).max(axis=1) + gripper.jaw_thickness
    jaws[settling, 0] = np.maximum(s[:, 0] - back, -half[settling])
    jaws[settling, 1] = np.minimum(s[:, 1] + back, half[settling])
    body[settling] = 0.0
    return jaws, body


def moved(grasp: ParallelJawGrasp, xi: NDArray) -> ParallelJawGrasp:
    """The hand's pose in the object frame after the object moves by the hand-frame twist
    ``xi = (v, omega)`` (``x_H -> exp(omega) x_H + v``)."""
    Rw = so3_exp(xi[3:])
    G = grasp.rotation @ Rw.T
    c = grasp.center - G @ xi[:3]
    return ParallelJawGrasp._of_rotation(G, c, grasp.opening)


def residual(wrench: NDArray, force: float, length: float) -> float:
    return float(
        max(np.max(np.abs(wrench[:3])) / force, np.max(np.abs(wrench[3:])) / (force * length))
    )
