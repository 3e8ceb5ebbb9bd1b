"""Closing parallel jaws on a free object: first touch, friction, settling.

A parallel-jaw model judged at the commanded pose with the object held fixed is wrong
whenever the pads do not meet the object squarely: a tilted pad presses a face with one
edge, the two pressure centres are offset, and the squeeze makes a couple that friction
cannot balance. A real object (or a simulated one) is not held fixed: while the jaws close
it is pushed and turned by the pads until their pressures balance. :func:`close_jaws`
predicts where it ends up, and the contact models then judge that grasp.

**Protocol.** The object floats free while the jaws close (no gravity, as in the usual
simulation protocol and in :mod:`wrenchspace.sim`); each jaw is driven with the closing
force ``F`` along the grasp axis, starting from the grasp's ``opening``; the jaws and the
hand do not rotate.

**Model** (quasi-static; frames: the hand frame of the commanded grasp, x the closing
axis, z the approach):

1. *First touch.* Each jaw closes from its own side until it meets the object
   (:func:`wrenchspace.patch.first_touch`); a free object is pushed along the axis by the
   first jaw until the second touches, so both touch at once, at the object's width
   ``W = s1 - s0`` over the pads' footprint. An open jaw that already overlaps the object,
   or no surface between the jaws, ends the closing there. Once closed, the force-driven
   jaws stay on the object as it moves: surface that comes under a pad up to a jaw's
   body thickness behind its face pushes the jaw back, and surface farther behind (a
   mug's far wall behind a pad closed inside it) is behind the jaw, wherever the open
   jaw was.
2. *Does friction hold it where it is?* The pads are Winkler beds (:mod:`wrenchspace.patch`:
   pressure ``p = k delta`` normal to the surface). Their normal pressures give the object
   a net wrench ``w_N`` (zero along the axis, as both jaws push with ``F``); the object
   stays where it is when the Coulomb friction of both patches can balance ``w_N``
   (:func:`friction_holds`: ``-w_N`` in the Minkowski sum of the pads' friction discs
   ``|t| <= mu p``, the exact Coulomb set of the pressure distribution). This is tested
   at first touch, in the limit of vanishing force, which is the two-finger test of
   Brost (1988) and Nguyen (1988) — the squeeze line within both friction cones — on
   the pads' contact sets, and again at the full force ``F``.
3. *Otherwise it settles.* The object turns and slides towards the equilibrium of the
   pads: the minimum, over the object's pose in the hand, of the potential energy
   ``V = sum_jaws (k/2) integral delta^2 dA + F (W - d_0 - d_1)`` (the pads' elastic
   energy and the work of the two closing forces; ``d_j`` the pads' depths, each set so
   that its pad carries ``F``). Its gradient is the net pressure wrench and its Hessian
   the pads' stiffness (:func:`_stiffness`: a material part
   ``sum_t (k A_t / c_t) J_t J_t^T - m m^T / C`` per jaw, ``J_t = [n_t; p_t x n_t]``,
   ``c_t = n_t . a``, the second term keeping the jaw force constant, and a geometric
   part), so a trust-region Newton method finds it (:func:`_descend`). As the force
   goes to zero, ``V / F`` becomes the width ``W``: this is the frictionless squeeze of
   Goldberg (1993), which turns a part to a local minimum of its width, made smooth by
   the pads' compliance. The object stops at the first pose on this path where friction
   holds it: first at the vanishing force (the pads' force ramps up from zero, so this is
   where a quasi-static closing decides the turn), then, pressed to the full force, where
   friction holds the full pressures. For a tilted flat face this is the flat pose: the
   Winkler pads' couple on a pressed edge stays above friction until the pad lies flat
   (the pressure centre of an edge contact sits a third of the contact length from the
   edge, and at a vanishing force that length vanishes).
4. *Checks.* The object escapes sideways (``squeezed_out``: it keeps sliding, as a wedge
   steeper than the friction angle does, or a pad loses it); a finger (below its pad) or
   the palm meets the object.

The result (:class:`Closing`) carries the outcome, the settled grasp (the hand's pose in
the object frame after closing), the settled patches, the jaw width and how far the object
turned and moved. The load is then applied in the hand frame: gravity does not turn with
the object (:meth:`Closing.load_direction`).

References: R. C. Brost, "Automatic grasp planning in the presence of uncertainty",
IJRR 7(1), 1988; V.-D. Nguyen, "Constructing force-closure grasps", IJRR 7(3), 1988;
K. Y. Goldberg, "Orienting polygonal parts without sensors", Algorithmica 10, 1993.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .errors import InvalidInputError, NoContactError
from .geometry import corner_bounds, cross, skew, so3_exp, so3_log
from .grasps import ParallelJawGrasp
from .grippers import ParallelJawGripper
from .objects import GraspableObject
from .patch import (
    TOUCHED,
    ContactPatch,
    JawCollisionError,
    Pressed,
    clip_rect,
    first_touches,
    footprint_of_vertices,
    footprint_surface,
    in_reach,
    pad_surface,
    press,
    press_many,
)

__all__ = [
    "OUTCOMES",
    "SETTLE_MODES",
    "Closing",
    "close_jaws",
    "close_jaws_many",
    "friction_holds",
]

#: What can happen while the jaws close, and what each outcome means.
OUTCOMES = {
    "held": "friction holds the object where the pads first touch it",
    "settled": "the object turned and slid into the pads' equilibrium",
    "commanded": "the object is held at the commanded pose (settling off)",
    "squeezed_out": "the pads squeeze the object out sideways",
    "jaw_collision": "an open jaw overlaps the object: it would land on it",
    "finger_collision": "a finger meets the object (its pad does not close on it)",
    "palm_collision": "the palm meets the object",
    "missed": "the pads close on no object surface",
}
#: ``"quasi-static"``: let the object settle (this module); ``"none"``: the commanded pose.
SETTLE_MODES = ("quasi-static", "none")

#: Fraction of the closing force at which the first touch is tested, standing for the
#: quasi-static limit of vanishing force. Where a turning object stops moves with it in
#: proportion (a 15 mm cylinder turning square stops 0.1 deg short at 1e-3, 0.02 deg at
#: 1e-4), but so does the pressed patch's size: at much smaller forces the Winkler pads
#: press a single facet's corner of a tessellated surface, whose face normals, not the
#: surface's, then decide (a point contact resists no twist), and coarse meshes turn
#: where smooth ones would not. ``benchmarks/README.md`` records the dev-set agreement at
#: 1e-3 and 1e-4.
TOUCH_FORCE = 1e-3
#: Convergence: net pressure force below this fraction of ``F``, torque below it times
#: ``F`` times the pad's half diagonal.
RESIDUAL = 2e-3
#: A settling object is at rest when four steps lower the pads' energy by less than this
#: fraction of ``F`` times the pad's half diagonal (a minimum where the energy has a kink).
REST_ENERGY = 1e-6
#: Largest step of the settling descent: a rotation (rad), or a translation of this many
#: pad half diagonals.
MAX_STEP_ROTATION = 0.15
#: A settling object is at rest when the descent's trust region, cut back by steps that
#: do not lower the energy as predicted, is smaller than this rotation (rad) or this many
#: pad half diagonals of translation: a kink of the energy (a pad on an edge of the
#: mesh) or the rim where a pad leaves the surface.
MIN_STEP = 1e-6
#: The faces a settling closing presses are chosen again once the object has moved by
#: half this many pad sizes (:class:`_Surface`): a cost, not an answer (faces left out
#: are checked as they come into reach).
SURFACE_MARGIN = 0.5
#: Pressed normals within 1 deg of their mean make a flat patch (:func:`_flat_step`).
FLAT_PATCH = float(np.cos(np.radians(1.0)))
#: Friction cells per pad side in :func:`friction_holds`.
FRICTION_CELLS = 5


@dataclass(frozen=True, eq=False)
class Closing:
    """What happens when the jaws close (:func:`close_jaws`).

    Attributes:
        outcome: a key of :data:`OUTCOMES`.
        reason: a sentence for people.
        commanded: the commanded grasp.
        grasp: the hand's pose in the object frame after closing (the commanded grasp when
            the object did not move); its patches are ``patches``.
        patches: both pads' patches at the closing force, or ``None`` when the outcome is
            not :attr:`ok`.
        force: the closing force per jaw, newtons.
        width: distance between the pad faces after closing, metres (``nan`` without
            patches).
        iterations: settling steps taken.
        residual: the net pressure wrench left at the end, relative to ``F`` (forces) and
            ``F`` times the pad's half diagonal (torques).
        com: the object's centre of mass, object frame (for :attr:`shift`).
        pads: the two pad faces' coordinates along the settled grasp's axis after closing
            (``None`` without patches): jaw 0's face at ``pads[0]``, jaw 1's at
            ``pads[1]``.
        states: how many pressed states of the pads the closing computed (its cost: each
            is a clip, a first-touch search and a depth solve, most also a friction
            test).
    """

    outcome: str
    reason: str
    commanded: ParallelJawGrasp
    grasp: ParallelJawGrasp
    patches: tuple[ContactPatch, ContactPatch] | None
    force: float
    width: float = float("nan")
    iterations: int = 0
    residual: float = float("nan")
    com: NDArray = field(default_factory=lambda: np.zeros(3))
    pads: tuple[float, float] | None = None
    states: int = 0

    @property
    def ok(self) -> bool:
        """Whether both pads close on the object (``held``, ``settled`` or ``commanded``)."""
        return self.outcome in ("held", "settled", "commanded")

    @property
    def rotation(self) -> NDArray:
        """``(3, 3)`` the object's rotation in the hand frame since the commanded pose."""
        return self.grasp.rotation.T @ self.commanded.rotation

    @property
    def turned(self) -> float:
        """How far the object turned in the hand while the jaws closed, radians."""
        return float(np.linalg.norm(so3_log(self.rotation)))

    @property
    def shift(self) -> NDArray:
        """``(3,)`` how far the centre of mass moved in the hand frame, metres."""
        before = (self.com - self.commanded.center) @ self.commanded.rotation
        after = (self.com - self.grasp.center) @ self.grasp.rotation
        return after - before

    def with_patches(self, patches: tuple[ContactPatch, ContactPatch]) -> Closing:
        """The same closing with its patches recut (another patch route)."""
        return replace(self, patches=patches)

    def load_direction(self, g: ArrayLike) -> NDArray:
        """A vector given in the object frame at the commanded pose (gravity, a lift),
        expressed in the settled object frame: it is fixed in the hand, which does not
        turn with the object."""
        return self.grasp.rotation @ (self.commanded.rotation.T @ np.asarray(g, dtype=float))

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary."""
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "grasp": self.grasp.to_dict(),
            "width": None if not np.isfinite(self.width) else self.width,
            "turned_deg": float(np.degrees(self.turned)),
            "shift": self.shift.tolist(),
            "iterations": self.iterations,
            "states": self.states,
            "residual": None if not np.isfinite(self.residual) else self.residual,
        }


# ------------------------------------------------------------------ friction


def friction_holds(
    patches: tuple[ContactPatch, ...] | list[ContactPatch],
    mu: float,
    reference: ArrayLike,
    wrench: ArrayLike | None = None,
    *,
    quick: bool = True,
) -> bool:
    """Whether the pads' Coulomb friction can balance their net normal pressure wrench.

    Each patch triangle ``t`` can carry a friction force ``|u_t| <= mu f_N,t`` in its plane
    at its pressure centroid; the question is whether ``-w_N`` (plus ``-wrench``, an
    external wrench about ``reference``, if given) lies in the Minkowski sum of those
    discs' wrenches. Triangles are grouped into :data:`FRICTION_CELLS` x
    :data:`FRICTION_CELLS` cells per patch over its extent; within a cell the friction is
    one shared direction in the cell's mean tangent plane, projected onto each triangle's
    plane and split in proportion to the normal forces, which is inside the exact set
    (so the answer errs only towards "does not hold"). The second-order cone program
    ``min t`` over ``||M u + w|| <= t``, ``||u_c|| <= mu F_c`` is solved by Clarabel
    (:mod:`wrenchspace.solvers`); the object is held when ``t <= 1e-4 ||w||``.

    Args:
        patches: the pads' patches (object frame).
        mu: friction coefficient.
        reference: ``(3,)`` the point torques are taken about, object frame.
        wrench: ``(6,)`` an external wrench on the object about ``reference``.
        quick: try cheap certificates before the cone program (a direction in which
            the wrench exceeds the set's support: no; a reweighted least-squares
            friction inside every disc that balances it: yes; :func:`_reweighted`);
            ``False``: the cone program only.

    Raises:
        SolverError: the cone program failed.
    """
    mu = _validate.real("mu", mu, minimum=0.0, strict=True)
    ref = np.asarray(reference, dtype=float)
    patches = list(patches)
    points = np.concatenate([pt.points for pt in patches]) - ref
    group = np.repeat(np.arange(len(patches)), [pt.n_triangles for pt in patches])
    uv = np.concatenate([pt.local_points[:, :2] for pt in patches])
    extra = None if wrench is None else _validate.vector("wrench", wrench, 6)
    return _holds(
        points,
        np.concatenate([pt.normals for pt in patches]),
        np.concatenate([pt.forces for pt in patches]),
        group,
        uv,
        mu,
        extra,
        length=max(max(pt.radius for pt in patches), 1e-6),
        scale=sum(pt.force for pt in patches),
        quick=quick,
    )


def _holds(points, normals, forces, group, uv, mu, extra, length, scale, quick=True) -> bool:
    """:func:`friction_holds` on arrays: per triangle its point (about the reference),
    inward normal, normal force, patch (``group``) and 2D coordinates ``uv`` in its
    patch's plane (for the cells)."""
    from .solvers import QPProblem, SecondOrderCone, solve_qp

    n, f = normals, forces
    total = np.concatenate([f @ n, f @ cross(points, n)])
    if extra is not None:
        total = total + extra
    S = np.concatenate([np.ones(3), np.full(3, 1.0 / length)])  # torques / length
    w = S * total
    if np.linalg.norm(w) <= 1e-9 * max(scale, 1e-12):
        return True
    if quick:  # the exact set's support along -w, before any cells: not held if below
        d = -S * w  # the direction -w of the scaled space, in raw wrench coordinates
        u = d[:3] + cross(np.broadcast_to(d[3:], points.shape), points)
        u -= np.einsum("mi,mi->m", u, n)[:, None] * n  # P_t (d_f + d_tau x p_t)
        if w @ w > 1.0001 * mu * float(f @ np.sqrt(np.einsum("mi,mi->m", u, u))):
            return False
    M, cap = _cell_maps(points, n, f, group, uv, mu)
    M = S[:, None] * M  # (6, 2 C)
    if quick:
        verdict = _reweighted(M, cap, w)
        if verdict is not None:
            return verdict
    # The cone program: min t over ||M u + w|| <= t and one cone (cap_c, u_c) per cell,
    # as one block of cones; t is the distance itself, so the solver's gap tolerance
    # bounds it directly (a squared objective would blur distances below its square root).
    nv, n_cells = M.shape[1], len(cap)
    C = np.zeros((7 + 3 * n_cells, nv + 1))
    C[0, nv], C[1:7, :nv] = 1.0, M
    rows = 7 + 3 * np.arange(n_cells)
    C[rows + 1, 2 * np.arange(n_cells)] = 1.0
    C[rows + 2, 2 * np.arange(n_cells) + 1] = 1.0
    d = np.zeros(7 + 3 * n_cells)
    d[1:7], d[rows] = w, cap
    q = np.zeros(nv + 1)
    q[nv] = 1.0
    prob = QPProblem(
        P=np.zeros((nv + 1, nv + 1)),
        q=q,
        F=np.zeros((0, nv + 1)),
        h=np.zeros(0),
        E=np.zeros((0, nv + 1)),
        e=np.zeros(0),
        cones=(SecondOrderCone(C, d, (7,) + (3,) * n_cells),),
    )
    sol = solve_qp(prob, solver="clarabel")
    residual = float(np.linalg.norm(M @ sol.x[:nv] + w))
    return residual <= 1e-4 * float(np.linalg.norm(w))


#: Reweighting rounds of :func:`_reweighted` before the cone program decides.
REWEIGHT_ROUNDS = 30


def _reweighted(M: NDArray, cap: NDArray, w: NDArray) -> bool | None:
    """Cheap certificates for :func:`friction_holds` in its scaled space: ``True`` with a
    friction ``u`` inside every cell's disc ``||u_c|| <= cap_c`` that balances ``w``
    (``||M u + w|| <= 1e-6 ||w||``), ``False`` with a direction ``d`` along which ``-w``
    lies beyond the set's support ``h(d) = sum_c cap_c ||M_c^T d||``, ``None`` when
    neither is found.

    The frictions tried are weighted least squares, ``u = -D M^T (M D M^T)^-1 w``: first
    with ``D_c = cap_c^2`` (the capacity-weighted one), then reweighted towards the
    minimax friction ``min_u max_c ||u_c|| / cap_c`` by ``D_c <- D_c cap_c / ||u_c||``
    (a cell that carries nothing gains at most a thousandfold a round)
    (at that optimum every loaded cell carries ``u_c = -D_c M_c^T lam`` at one common
    ratio, so ``D_c`` is proportional to ``cap_c / ||M_c^T lam||``: a fixed point of the
    update; Lawson's iteration for minimax fits, C. L. Lawson, PhD thesis, UCLA, 1961),
    for :data:`REWEIGHT_ROUNDS` rounds; each round's multiplier ``-lam`` is the
    direction tried. The first round's directions (``-w`` and ``-lam``) count when the
    load exceeds the support by more than 1e-4 of it, the later ones when ``-w`` lies
    more than ``1e-4 ||w||`` from the set, the cone program's own tolerance, so that
    either answer is one the cone program would give."""
    D = np.repeat(cap * cap, 2)
    norm_w = float(np.sqrt(w @ w))
    for it in range(REWEIGHT_ROUNDS + 1):
        lam = np.linalg.lstsq((M * D) @ M.T, w, rcond=1e-12)[0]
        for d in (-w, -lam) if it == 0 else (-lam,):
            proj = (d @ M).reshape(-1, 2)
            support = float(cap @ np.sqrt(np.einsum("ci,ci->c", proj, proj)))
            if it == 0 and -d @ w > 1.0001 * support:
                return False
            if it > 0 and -d @ w - support > 1e-4 * norm_w * float(np.sqrt(d @ d)):
                return False
        u = -(D * (lam @ M))
        uu = u.reshape(-1, 2)
        load = np.sqrt(np.einsum("ci,ci->c", uu, uu))
        if np.linalg.norm(M @ u + w) > 1e-6 * norm_w:
            return None  # the weighted friction does not balance w: leave it to the program
        if np.all(load <= cap * (1.0 + 1e-9)):
            return True
        ratio = np.repeat(load / cap, 2)
        D = D / np.maximum(ratio, 1e-3 * float(ratio.max()))
        D = D / float(D.max())
    return None


def _pressed_holds(p: Pressed, mu: float) -> bool:
    """:func:`friction_holds` of the pressed pads (hand frame, about its origin)."""
    radius = float(np.max(np.linalg.norm(p.points - p.points.mean(axis=0), axis=1)))
    return _holds(
        p.points,
        p.normals,
        p.forces,
        p.jaw,
        p.points[:, 1:],
        mu,
        None,
        length=max(0.5 * radius, 1e-6),
        scale=2.0 * p.force,
    )


def _cell_maps(
    p: NDArray, n: NDArray, f: NDArray, group: NDArray, uv: NDArray, mu: float
) -> tuple[NDArray, NDArray]:
    """``M`` (``(6, 2 C)``) mapping each cell's tangential force (2 coordinates in its
    mean tangent plane) to the wrench of its triangles, and each cell's capacity
    ``mu F_c``; cells are :data:`FRICTION_CELLS` squared per group over its ``uv``
    extent."""
    g = FRICTION_CELLS
    lo = np.stack([uv[group == k].min(axis=0) for k in range(group.max() + 1)])[group]
    hi = np.stack([uv[group == k].max(axis=0) for k in range(group.max() + 1)])[group]
    cell_uv = np.minimum((g * (uv - lo) / np.maximum(hi - lo, 1e-12)).astype(int), g - 1)
    cell = (group * g + cell_uv[:, 0]) * g + cell_uv[:, 1]
    used, cell = np.unique(cell, return_inverse=True)
    C = len(used)
    Fc = np.bincount(cell, weights=f, minlength=C)
    fn = f[:, None] * n
    nbar = np.stack([np.bincount(cell, weights=fn[:, k], minlength=C) for k in range(3)], 1)
    nbar = nbar / np.sqrt(np.einsum("ci,ci->c", nbar, nbar))[:, None]
    helper = np.where(np.abs(nbar[:, :1]) < 0.9, np.eye(3)[0], np.eye(3)[1])
    b1 = cross(nbar, helper)
    b1 /= np.sqrt(np.einsum("ci,ci->c", b1, b1))[:, None]
    b2 = cross(nbar, b1)
    share = (f / Fc[cell])[:, None]
    M = np.zeros((6, 2 * C))
    for k, b in enumerate((b1, b2)):
        bt = b[cell]  # the cell's tangent direction at each triangle
        pb = share * (bt - np.einsum("mi,mi->m", n, bt)[:, None] * n)  # share * P_t b
        tq = cross(p, pb)
        for r in range(3):
            M[r, k::2] = np.bincount(cell, weights=pb[:, r], minlength=C)
            M[3 + r, k::2] = np.bincount(cell, weights=tq[:, r], minlength=C)
    return M, mu * Fc


# ------------------------------------------------------------------ the pads' state


@dataclass(frozen=True, eq=False)
class _State:
    """The pads pressed on the object at one pose of the object in the hand (the hand's
    pose in the object frame is ``grasp``); vectors in the hand frame."""

    grasp: ParallelJawGrasp
    pressed: Pressed
    stiffness: float  # the pads' k, Pa/m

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
        """``(6, 6)`` the pads' stiffness, same frame (:func:`_stiffness`)."""
        return _stiffness(self.pressed, self.stiffness)

    @cached_property
    def energy(self) -> float:
        """The pads' energy ``V`` (module docstring, step 3)."""
        p = self.pressed
        return _energy(p, self.stiffness) + p.force * (p.s1 - p.s0 - float(p.depth.sum()))

    @cached_property
    def patches(self) -> tuple[ContactPatch, ContactPatch]:
        """The two patches in the object frame."""
        return self.pressed.patches(self.grasp)


class _Surface:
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
        local_v = (self.obj.vertices - grasp.center) @ grasp.rotation
        yv, zv = local_v[:, 1], local_v[:, 2]
        out = np.stack([yv < -w, yv > w, zv < -h, zv > h], axis=1)  # beside the pads
        faces = np.flatnonzero(~out[self.obj.faces].all(axis=1).any(axis=1))
        self.left_out = faces[:0]
        self.left_lo = self.left_hi = np.zeros((0, 3))
        self.left_radius = np.zeros(0)
        if touches is not None:
            s = local_v[self.obj.faces[faces], 0]
            lo, hi = corner_bounds(s)
            d = gripper.max_depth + margin
            s0, s1 = touches
            reach = ((lo <= s0 + d) & (hi >= s0 - margin)) | ((lo <= s1 + margin) & (hi >= s1 - d))
            faces, self.left_out = faces[reach], faces[~reach]
            # the left-out faces' bounds and reach in this frame, for _misses' first test
            corners = local_v[self.obj.faces[self.left_out]]
            self.left_lo, self.left_hi = corner_bounds(corners)
            self.left_radius = np.sqrt(np.einsum("fvi,fvi->fv", corners, corners).max(axis=1))
        self.faces = faces
        self.grasp = grasp
        # the chosen faces' bounds and reach in this frame, for _states' first test
        corners = local_v[self.obj.faces[faces]]
        self.face_lo, self.face_hi = corner_bounds(corners)
        self.face_radius = np.sqrt(np.einsum("fvi,fvi->fv", corners, corners).max(axis=1))

    def refresh(self, grasp: ParallelJawGrasp, jaws: tuple[float, float], body: float) -> None:
        """Choose the faces again about ``grasp``, from its first touches on all faces
        beside the pads with the jaws closing from ``jaws`` (:func:`_closing_from`;
        raises as :func:`~wrenchspace.patch.pad_surface`)."""
        self._choose(grasp, None)
        _, _, s0, s1 = pad_surface(self.obj, grasp, self.gripper, self.faces, jaws, body)
        self._choose(grasp, (s0, s1))

    def covers(self, grasp: ParallelJawGrasp, radius: float) -> bool:
        """Whether points within ``radius`` of the hand origin have moved less than the
        margin since the faces were chosen."""
        turn = _turn(self.grasp.rotation, grasp.rotation)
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
        faces at ``jaws``, :func:`_closing_from`) or in a jaw's ``body``, within the
        pads' largest depth of the touches ``s0, s1`` found on the chosen faces (or nearer
        the jaw): the touches, or what the pads press, would then be wrong
        (:func:`_misses`)."""
        out = _misses([self], [grasp], np.array([s0]), np.array([s1]), np.array([jaws]), [body])
        return bool(out[0])


def _turn(Ra: NDArray, Rb: NDArray) -> float:
    """The angle (rad) of the rotation between the frames ``Ra`` and ``Rb`` (from its sine
    and cosine: accurate for small angles too)."""
    R = Ra.T @ Rb
    sin = 0.5 * float(np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]))
    return float(np.arctan2(sin, 0.5 * (np.trace(R) - 1.0)))


def _widened(
    surfaces: Sequence[_Surface],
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
    pairs = zip(surfaces, grasps, strict=True)
    turn = np.array([_turn(sf.grasp.rotation, g.rotation) for sf, g in pairs])
    centres = np.stack([g.center for g in grasps])
    shift = np.linalg.norm(centres - np.stack([sf.grasp.center for sf in surfaces]), axis=1)
    slack = (turn[of] * radius + shift[of]) * (1.0 + 1e-9) + 1e-9
    return lo - slack[:, None], hi + slack[:, None]


def _misses(
    surfaces: Sequence[_Surface],
    grasps: Sequence[ParallelJawGrasp],
    s0: NDArray,
    s1: NDArray,
    jaws: NDArray,
    body: ArrayLike,
) -> NDArray:
    """:meth:`_Surface.misses` of several surfaces (of one object and gripper) at once:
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
    # (_widened); only the faces that might then be near are moved into the hand frame.
    lo, hi = _widened(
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
    lo, hi = corner_bounds(_to_hand(obj.triangles[faces] - c[of][:, None, :], R[of]))
    under = (lo[:, 1] <= w) & (hi[:, 1] >= -w) & (lo[:, 2] <= h) & (hi[:, 2] >= -h)
    suspect = under & near(lo[:, 0], hi[:, 0], of)
    for k in np.unique(of[suspect]):
        local, _ = footprint_surface(obj, grasps[k], (-w, w), (-h, h), faces[suspect & (of == k)])
        if len(local):
            s_lo, s_hi = corner_bounds(local[:, :, 0])
            out[k] = bool(np.any(near(s_lo, s_hi, np.full(len(local), k))))
    return out


def _energy(p: Pressed, k: float) -> float:
    """The pads' elastic energy ``(k/2) integral delta^2 dA`` (projected area) over their
    patches: per clipped triangle ``c_t A_t (sum a_i^2 + sum_{i<j} a_i a_j) / 6``."""
    a = p.depths
    quad = (a * a).sum(axis=1) + a[:, 0] * a[:, 1] + a[:, 1] * a[:, 2] + a[:, 0] * a[:, 2]
    return float(0.5 * k * np.sum(p.cos * p.areas * quad) / 6.0)


def _stiffness(p: Pressed, k: float) -> NDArray:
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
class _Request:
    """A pressed state that a closing asks for (:func:`_states`): the pads pressed with
    ``force`` at the object pose ``grasp``, on ``surface``'s faces (``None``: the whole
    mesh), near the state ``near``."""

    grasp: ParallelJawGrasp
    force: float
    surface: _Surface | None
    near: _State | None = None


def _state(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    force: float,
    surface: _Surface | None,
    near: _State | None = None,
) -> _State:
    """The pads at the object pose ``grasp`` (:func:`_states` of one request; raises its
    :class:`~wrenchspace.errors.NoContactError`)."""
    out = _states(obj, gripper, [_Request(grasp, force, surface, near)])[0]
    if isinstance(out, NoContactError):
        raise out
    return out


def _states(
    obj: GraspableObject, gripper: ParallelJawGripper, requests: Sequence[_Request]
) -> list[_State | NoContactError]:
    """The pressed states of several requests at once, each a :class:`_State` or the
    :class:`~wrenchspace.errors.NoContactError` it meets. ``near``, a state at a nearby
    pose, starts the pads' depth search, and the jaws close from where they were there
    (:func:`_closing_from`) rather than from the open gripper.

    The requests on a chosen surface go through one clip, one first-touch search and one
    depth solve for all of them (the per-triangle arithmetic does not depend on which
    other requests share the batch, so one request's answer is the same alone or in a
    batch); a request on the whole mesh, one whose chosen faces no longer cover its
    touches (:meth:`_Surface.misses`) or one that meets no contact is answered alone
    (:func:`_state_alone`)."""
    out: list[_State | NoContactError | None] = [None] * len(requests)
    batch = [i for i, r in enumerate(requests) if r.surface is not None and len(r.surface.faces)]
    for i in set(range(len(requests))) - set(batch):
        out[i] = _state_alone(obj, gripper, requests[i])
    if not batch:
        return out  # type: ignore[return-value]
    reqs = [requests[i] for i in batch]
    closing_from = [_closing_from(r.near, r.grasp, gripper) for r in reqs]
    jaws = np.array([c[0] for c in closing_from], dtype=float)
    body = np.array([c[1] for c in closing_from], dtype=float)
    surfaces = [sf for r in reqs if (sf := r.surface) is not None]  # all: see batch
    faces = np.concatenate([sf.faces for sf in surfaces])
    of = np.repeat(np.arange(len(reqs)), [len(sf.faces) for sf in surfaces])
    w, h = 0.5 * gripper.pad_width, 0.5 * gripper.pad_height
    # Only faces whose bounds, widened by the motion since their surface was chosen, reach
    # the pads' footprint are moved into the hand frame and clipped (the rest clip to
    # nothing): the same triangles, in the same order.
    lo, hi = _widened(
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
    tris = _to_hand(obj.triangles[faces] - c[of][:, None, :], R[of])
    local, at = clip_rect(tris, np.arange(len(faces)), (-w, w), (-h, h))
    req, src = of[at], faces[at]
    s0, s1, status = first_touches(local, req, None, body, jaws)
    alone = status != TOUCHED
    ok = np.flatnonzero(~alone)
    alone[ok] = _misses(
        [surfaces[k] for k in ok],
        [reqs[k].grasp for k in ok],
        s0[ok],
        s1[ok],
        jaws[ok],
        body[ok],
    )
    keep = in_reach(local, s0, s1, req, gripper) & ~alone[req]
    local, req, src = local[keep], req[keep], src[keep]
    # Renumber the batched requests so that the depth solve sees only them.
    use = np.flatnonzero(~alone)
    index = np.full(len(reqs), -1)
    index[use] = np.arange(len(use))
    req = index[req]
    normals = -_to_hand(obj.face_normals[src][:, None, :], R[use][req])[:, 0, :]
    guess = np.full((len(use), 2), np.nan)
    for row, k in enumerate(use):
        nearby = reqs[k].near
        if nearby is not None:
            guess[row] = nearby.pressed.depth
    forces = np.array([reqs[k].force for k in use], dtype=float)
    pressed = press_many(local, src, normals, req, s0[use], s1[use], gripper, forces, guess)
    for k, p in zip(use, pressed, strict=True):
        out[batch[k]] = (
            p if isinstance(p, NoContactError) else _State(reqs[k].grasp, p, gripper.stiffness)
        )
    for k in np.flatnonzero(alone):
        out[batch[k]] = _state_alone(obj, gripper, reqs[k])
    return out  # type: ignore[return-value]


def _to_hand(d: NDArray, R: NDArray) -> NDArray:
    """``d @ R`` per row of ``(m, v, 3)`` points with ``(m, 3, 3)`` rotations, written out
    elementwise so that each row's answer does not depend on the others."""
    return (
        d[..., 0:1] * R[:, None, 0, :]
        + d[..., 1:2] * R[:, None, 1, :]
        + d[..., 2:3] * R[:, None, 2, :]
    )


def _state_alone(
    obj: GraspableObject, gripper: ParallelJawGripper, request: _Request
) -> _State | NoContactError:
    """One request of :func:`_states` on its own: the first touches on the chosen faces,
    chosen again when a face left out has come into reach (or none touches), else on the
    whole mesh."""
    grasp, surface, near = request.grasp, request.surface, request.near
    jaws, body = _closing_from(near, grasp, gripper)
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
        normals = -_to_hand(obj.face_normals[src][:, None, :], R)[:, 0, :]
        guess = None if near is None else near.pressed.depth
        pressed = press(local, src, normals, s0, s1, gripper, request.force, guess)
    except NoContactError as exc:
        return exc
    return _State(grasp, pressed, gripper.stiffness)


def _closing_from(
    near: _State | None, grasp: ParallelJawGrasp, gripper: ParallelJawGripper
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
    half = 0.5 * gripper.opening_for(grasp)
    if near is None:
        return (-half, half), gripper.jaw_thickness
    w, h = 0.5 * gripper.pad_width, 0.5 * gripper.pad_height
    corners = np.array(
        [[s, y, z] for s in (near.s0, near.s1) for y in (-w, w) for z in (-h, h)], dtype=float
    )
    Ra, ca = near.grasp.rotation, near.grasp.center
    Rb, cb = grasp.rotation, grasp.center
    moved = (corners @ Ra.T + (ca - cb)) @ Rb  # the same object points at the new pose
    back = float(np.max(np.linalg.norm(moved - corners, axis=1))) + gripper.jaw_thickness
    return (max(near.s0 - back, -half), min(near.s1 + back, half)), 0.0


def _moved(grasp: ParallelJawGrasp, xi: NDArray) -> ParallelJawGrasp:
    """The hand's pose in the object frame after the object moves by the hand-frame twist
    ``xi = (v, omega)`` (``x_H -> exp(omega) x_H + v``)."""
    Rw = so3_exp(xi[3:])
    G = grasp.rotation @ Rw.T
    c = grasp.center - G @ xi[:3]
    return ParallelJawGrasp._of_rotation(G, c, grasp.opening)


def _residual(wrench: NDArray, force: float, length: float) -> float:
    return float(
        max(np.max(np.abs(wrench[:3])) / force, np.max(np.abs(wrench[3:])) / (force * length))
    )


# ------------------------------------------------------------------ collisions


def _hits(obj: GraspableObject, local_v: NDArray, lo: NDArray, hi: NDArray) -> bool:
    """Whether the object's surface (its vertices ``local_v`` in the grasp frame) enters
    the box ``[lo, hi]`` of the grasp frame."""
    local, _ = footprint_of_vertices(obj, local_v, (lo[1], hi[1]), (lo[2], hi[2]))
    if not len(local):
        return False
    s_lo, s_hi = corner_bounds(local[:, :, 0])
    return bool(np.any((s_hi > lo[0]) & (s_lo < hi[0])))


def _body_collision(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    faces: tuple[float, float] | None,
) -> str | None:
    """``"finger_collision"`` or ``"palm_collision"`` if a finger (swept from the open jaw
    until its pad face is at ``faces``, grasp frame; ``None``: the open jaws) or the palm
    meets the object, else ``None``. Over the pad's own footprint the finger lies behind
    the pad, where the pressed object cannot reach (``max_depth <= pad_thickness``)."""
    boxes = gripper.named_boxes(gripper.opening_for(grasp))
    t = gripper.pad_thickness
    (lo0, hi0), (lo1, hi1) = boxes["finger0"], boxes["finger1"]
    if faces is not None:  # the fingers have moved in with their pads
        hi0 = np.array([faces[0] - t, hi0[1], hi0[2]])
        lo1 = np.array([faces[1] + t, lo1[1], lo1[2]])
    local_v = (obj.vertices - grasp.center) @ grasp.rotation  # one transform for all boxes
    local, _ = footprint_of_vertices(obj, local_v, (lo0[1], hi0[1]), (lo0[2], hi0[2]))
    if len(local):
        lo, hi = corner_bounds(local[:, :, 0])
        if np.any((hi > lo0[0]) & (lo < hi0[0])) or np.any((hi > lo1[0]) & (lo < hi1[0])):
            return "finger_collision"
    if _hits(obj, local_v, *boxes["palm"]):
        return "palm_collision"
    return None


# ------------------------------------------------------------------ closing


def _no_contact(
    commanded: ParallelJawGrasp, grasp: ParallelJawGrasp, outcome: str, reason: str, F, com, it=0
) -> Closing:
    return Closing(outcome, reason, commanded, grasp, None, F, iterations=it, com=com)


def close_jaws(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    force: float | None = None,
    *,
    mu: float | None = None,
    settle: str = "quasi-static",
    max_iterations: int = 40,
) -> Closing:
    """Close the jaws on the free object and let it settle (module docstring).

    Args:
        obj: the object (mesh frame).
        grasp: the commanded grasp, object frame (with its ``opening``).
        gripper: the gripper (pads, fingers, palm).
        force: the closing force per jaw, newtons (default the gripper's ``max_force``).
        mu: friction between the pads and the object (default the object's).
        settle: ``"quasi-static"`` (default) or ``"none"``: press the pads at the
            commanded pose with the object held there (the 6DFC paper's assumption).
        max_iterations: settling steps before giving up (the object then counts as
            squeezed out: it has not come to rest).

    Returns:
        a :class:`Closing`; its ``outcome`` is a key of :data:`OUTCOMES`, and its
        ``patches`` are set when the pads close on the object.

    Raises:
        InvalidInputError: bad arguments.
        SolverError: a friction test failed to solve.
    """
    return close_jaws_many(
        obj, [grasp], gripper, force, mu=mu, settle=settle, max_iterations=max_iterations
    )[0]


def close_jaws_many(
    obj: GraspableObject,
    grasps: Sequence[ParallelJawGrasp],
    gripper: ParallelJawGripper,
    force: float | None = None,
    *,
    mu: float | Sequence[float] | None = None,
    settle: str = "quasi-static",
    max_iterations: int = 40,
) -> list[Closing]:
    """:func:`close_jaws` for several grasps on one object (``mu``: one friction
    coefficient or one per grasp), the same answers: the closings step in lockstep and each
    round's pressed states are computed together (:func:`_states`), which is what costs
    (a Monte Carlo run's perturbed samples of one grasp)."""
    mus: list[Any] = (
        [mu] * len(grasps) if mu is None or np.ndim(mu) == 0 else list(np.asarray(mu).ravel())
    )
    if len(mus) != len(grasps):
        raise InvalidInputError(f"mu: expected one per grasp ({len(grasps)}), got {len(mus)}")
    steps = [
        _closing(obj, g, gripper, force, m, settle, max_iterations)
        for g, m in zip(grasps, mus, strict=True)
    ]
    out: list[Closing | None] = [None] * len(steps)
    pending: dict[int, _Request] = {}
    for i, gen in enumerate(steps):
        try:
            pending[i] = next(gen)
        except StopIteration as stop:
            out[i] = stop.value
    count = [0] * len(steps)
    while pending:
        keys = list(pending)
        answers = _states(obj, gripper, [pending[i] for i in keys])
        for i, answer in zip(keys, answers, strict=True):
            count[i] += 1
            try:
                if isinstance(answer, NoContactError):
                    pending[i] = steps[i].throw(answer)
                else:
                    pending[i] = steps[i].send(answer)
            except StopIteration as stop:
                out[i] = replace(stop.value, states=count[i])
                del pending[i]
    return out  # type: ignore[return-value]


def _closing(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    force: float | None,
    mu: float | None,
    settle: str,
    max_iterations: int,
) -> Generator[_Request, _State, Closing]:
    """:func:`close_jaws`' steps: yields each pressed state it needs as a
    :class:`_Request`, is sent the :class:`_State` (or thrown the
    :class:`~wrenchspace.errors.NoContactError` it met) and returns the :class:`Closing`."""
    F = (
        gripper.max_force
        if force is None
        else _validate.real("force", force, minimum=0, strict=True)
    )
    mu = obj.mu if mu is None else _validate.real("mu", mu, minimum=0.0, strict=True)
    settle = _validate.choice("settle", settle, SETTLE_MODES)
    max_iterations = _validate.integer("max_iterations", max_iterations, minimum=0)
    com = obj.com
    length = float(np.hypot(gripper.pad_width, gripper.pad_height)) / 2
    margin = SURFACE_MARGIN * max(gripper.pad_width, gripper.pad_height)
    # Step 1, the first touch: the faces beside the pads' footprint (plus the margin)
    # cannot touch them; the first touches on the others (they do not depend on the
    # force) choose the faces near the pads' reach. Settling starts at the vanishing force.
    first_force = F if settle == "none" else TOUCH_FORCE * F
    try:
        first = yield _Request(grasp, first_force, _Surface(obj, grasp, gripper, margin))
        surface = _Surface(obj, grasp, gripper, margin, (first.s0, first.s1))
    except JawCollisionError as exc:
        return _no_contact(grasp, grasp, "jaw_collision", str(exc), F, com)
    except NoContactError as exc:
        return _no_contact(grasp, grasp, "missed", str(exc), F, com)
    hit = _body_collision(obj, grasp, gripper, None)
    if hit is not None:
        return _no_contact(grasp, grasp, hit, OUTCOMES[hit] + " before the jaws close", F, com)
    if settle == "none":
        return _finish(obj, grasp, gripper, first, "commanded", OUTCOMES["commanded"], 0, length)

    # Step 2: at first touch (vanishing force) the object turns and slides until friction
    # holds it; then the pads press in to the full force, and it moves again if friction
    # no longer holds it there.
    def stuck(st: _State) -> bool:
        return _pressed_holds(st.pressed, mu)

    steps = 0
    touch = first
    if stuck(touch):
        try:  # held where it first touches: pressed to the full force there
            state = yield _Request(grasp, F, surface)
        except NoContactError as exc:
            return _no_contact(grasp, grasp, "missed", str(exc), F, com)
    else:
        touch, status, steps, surface = yield from _descend(
            obj,
            grasp,
            gripper,
            TOUCH_FORCE * F,
            stuck,
            touch,
            surface,
            margin,
            length,
            max_iterations,
        )
        failed = _failed(status, stuck, touch, grasp, F, com, steps)
        if failed is not None:
            return failed
        state = yield _Request(touch.grasp, F, surface, touch)
    if not stuck(state):
        state, status, more, surface = yield from _descend(
            obj, grasp, gripper, F, stuck, state, surface, margin, length, max_iterations
        )
        steps += more
        failed = _failed(status, stuck, state, grasp, F, com, steps)
        if failed is not None:
            return failed
    outcome = "held" if steps == 0 else "settled"
    return _finish(obj, grasp, gripper, state, outcome, OUTCOMES[outcome], steps, length)


def _failed(status, stuck, state, commanded, F, com, steps) -> Closing | None:
    """The squeezed-out result of a descent that escaped or found no rest, else ``None``."""
    if status == "escaped":
        why = " (it slid more than a pad's size)"
    elif status == "stalled" and not stuck(state):
        why = " (the pads' pressures do not come to balance)"
    else:
        return None
    return _no_contact(
        commanded, state.grasp, "squeezed_out", OUTCOMES["squeezed_out"] + why, F, com, steps
    )


def _trust_step(B: NDArray, g: NDArray, radius: float) -> NDArray:
    """The step ``x`` that maximises ``g . x - x^T B x / 2`` over ``||x|| <= radius``
    (``B`` symmetric PSD): the Newton step if it is short enough, else the boundary point
    ``x = (B + sigma I)^-1 g``, ``sigma > 0`` from Newton's method on the secular equation
    ``1 / ||x(sigma)|| = 1 / radius`` (Moré and Sorensen 1983), which is concave in
    ``sigma`` and so converges from below."""
    vals, vecs = np.linalg.eigh(0.5 * (B + B.T))
    vals = np.maximum(vals, 0.0)
    gp = vecs.T @ g
    top = max(float(vals[-1]), 1e-300)
    curved = vals > 1e-9 * top
    flat_g = float(np.max(np.abs(gp[~curved]))) if np.any(~curved) else 0.0
    if flat_g <= 1e-12 * max(float(np.max(np.abs(gp))), 1e-300):
        newton = np.where(curved, gp / np.where(curved, vals, 1.0), 0.0)
        if float(np.sqrt(newton @ newton)) <= radius:
            return vecs @ newton
    live = gp != 0.0
    g2, lam = gp[live] * gp[live], vals[live]
    # ||x(sigma)|| >= radius at this start, and falls as sigma grows
    sigma = max(float(np.sqrt(g2.sum())) / radius - top, 1e-12 * top)
    for _ in range(50):
        d = lam + sigma
        q = g2 / (d * d)
        norm = float(np.sqrt(q.sum()))
        if abs(norm - radius) <= 1e-10 * radius:
            break
        dnorm = -float((q / d).sum()) / norm  # d||x|| / d sigma
        # Newton on phi(sigma) = 1 / ||x|| - 1 / radius, phi' = -dnorm / ||x||^2
        sigma = max(sigma + (1.0 / norm - 1.0 / radius) * norm * norm / dnorm, 1e-300)
    x = np.zeros_like(gp)
    x[live] = gp[live] / (lam + sigma)
    return vecs @ x


def _descend(obj, commanded, gripper, force, stuck, state, surface, margin, length, budget):
    """Trust-region Newton descent of the pads' energy at ``force`` (module docstring,
    step 3), in coordinates where rotations are arcs of the pad's half diagonal, until
    ``stuck(state)`` (friction holds the object) or the pressures balance; a generator of
    the pressed states it needs, as :func:`_closing`.

    While it lowers the energy, each step first tries :func:`_flat_step` (the turn that
    lays the pressed faces flat). A step that passes the minimum along its direction (the
    pressure wrench turns against it) is cut back to the minimum of the energy's cubic
    fit along it, so that the object does not jump over its equilibrium; a step that ends
    stuck is bisected back to the first stuck pose along it (three halvings), where the
    turning object would stop.

    Returns:
        ``(state, status, steps, surface)`` with status ``"stuck"``, ``"balanced"``,
        ``"rest"`` (a minimum of the energy where it is not smooth: a pad on an edge or a
        vertex of the mesh, or at the rim where it leaves the surface, where no step
        longer than :data:`MIN_STEP` lowers it, or four lower it by less than
        :data:`REST_ENERGY` of ``F`` times the pad's half diagonal),
        ``"escaped"`` (it slid more than two pad half diagonals from the commanded pose)
        or ``"stalled"`` (the budget of steps is spent while the object still moves).
    """
    S = np.concatenate([np.ones(3), np.full(3, 1.0 / length)])
    start_com = (obj.com - commanded.center) @ commanded.rotation
    radius = MAX_STEP_ROTATION * length

    def at(base: _State, step: NDArray) -> Generator[_Request, _State, _State | None]:
        nonlocal surface
        grasp = _moved(base.grasp, S * step)
        if not surface.covers(grasp, length + 0.5 * (base.s1 - base.s0)):
            surface = _Surface(obj, grasp, gripper, margin, (base.s0, base.s1))
        try:
            return (yield _Request(grasp, force, surface, base))
        except NoContactError:
            return None

    energies = [state.energy]
    probing = True
    secant = None  # (unit direction, curvature) measured along the last accepted step
    for it in range(budget):
        if _residual(state.wrench, force, length) <= RESIDUAL:
            return state, "balanced", it, surface
        if len(energies) > 4 and energies[-5] - energies[-1] < REST_ENERGY * force * length:
            return state, "rest", it, surface
        g = S * state.wrench
        trial = None
        if probing:  # first try turning the pressed faces flat against their pads
            flat = _flat_step(state.pressed)
            step = np.zeros(6) if flat is None else flat / S
            probing = float(np.linalg.norm(step[3:])) > 1e-6 * length
            if probing:
                trial = yield from at(state, step)
                probing = trial is not None and trial.energy < state.energy
                trial = trial if probing else None
        if trial is None:
            B = S[:, None] * state.K * S[None, :]
            if secant is not None:  # the curvature the last step met, where K missed it
                u, curv = secant
                B = B + (curv - float(u @ B @ u)) * np.outer(u, u)
            step = _trust_step(B, g, radius)
            predicted = float(g @ step - 0.5 * step @ B @ step)
            trial = yield from at(state, step)
            if trial is None:
                radius *= 0.25
                continue
            ratio = (state.energy - trial.energy) / max(predicted, 1e-300)
            if ratio > 0.75 and np.linalg.norm(step) > 0.99 * radius:
                radius = min(2.0 * radius, MAX_STEP_ROTATION * length)
            elif ratio < 0.25:
                radius *= 0.25
            if ratio <= 0.05:
                if radius < MIN_STEP * length:
                    return state, "rest", it + 1, surface
                continue
        d0, d1 = float(g @ step), float((S * trial.wrench) @ step)
        if d1 < 0.0:  # past the minimum along the step: go back to it
            t = _cubic_minimum(state.energy, trial.energy, -d0, -d1)
            back = yield from at(state, t * step)
            if back is not None and back.energy < trial.energy:
                trial, step = back, t * step
        # the curvature of the energy along this step, from the change of its gradient
        # (-w): where the pressed area grows as the object turns, well below K's
        y = g - S * trial.wrench
        length_s = float(np.linalg.norm(step))
        if length_s > 0.0 and d1 >= 0.0:
            u = step / length_s
            model = float(u @ (S[:, None] * state.K * S[None, :]) @ u)
            secant = (u, float(np.clip(y @ u / length_s, 0.01 * model, model)))
        else:
            secant = None
        previous, state = state, trial
        energies.append(state.energy)
        now_com = (obj.com - state.grasp.center) @ state.grasp.rotation
        if np.linalg.norm((now_com - start_com)[1:]) > 2.0 * length:
            return state, "escaped", it + 1, surface
        if stuck(state):
            lo, hi = 0.0, 1.0
            for _ in range(3):
                mid = yield from at(previous, 0.5 * (lo + hi) * step)
                if mid is not None and stuck(mid):
                    hi, state = 0.5 * (lo + hi), mid
                else:
                    lo = 0.5 * (lo + hi)
            return state, "stuck", it + 1, surface
    return state, "stalled", budget, surface


def _flat_step(p: Pressed) -> NDArray | None:
    """The object's rotation (a hand-frame twist about its origin) that turns the pads'
    pressed faces onto their closing directions, both jaws' rotations averaged: one step
    onto the equilibrium of a pair of flat faces, whatever the tilt. ``None`` unless each
    pad presses one plane (normals within 1 deg): on a curved patch the pressed normals
    move as the object turns, and Newton's steps do better."""
    omega = np.zeros(3)
    for j, target in ((0, np.array([1.0, 0.0, 0.0])), (1, np.array([-1.0, 0.0, 0.0]))):
        sel = p.jaw == j
        nbar = p.forces[sel] @ p.normals[sel]
        nbar = nbar / np.linalg.norm(nbar)
        if float(np.min(p.normals[sel] @ nbar)) < FLAT_PATCH:
            return None
        axis = np.cross(nbar, target)
        sin = float(np.linalg.norm(axis))
        if sin > 1e-12:
            omega += 0.5 * axis / sin * float(np.arctan2(sin, nbar @ target))
    return np.concatenate([np.zeros(3), omega])


def _cubic_minimum(e0: float, e1: float, d0: float, d1: float) -> float:
    """Where on ``[0, 1]`` the cubic with values ``e0, e1`` and slopes ``d0 < 0 < d1`` at
    the ends is least (Hermite interpolation), kept within ``[0.05, 0.95]``."""
    # e(t) = e0 + d0 t + b t^2 + c t^3 with e(1) = e1, e'(1) = d1.
    c = d0 + d1 - 2.0 * (e1 - e0)
    b = (e1 - e0) - d0 - c
    if abs(c) < 1e-14 * max(abs(b), 1e-300):
        t = -d0 / (2.0 * b) if b > 0 else 0.5
    else:
        disc = max(b * b - 3.0 * c * d0, 0.0)
        t = (-b + np.sqrt(disc)) / (3.0 * c)
    return float(np.clip(t, 0.05, 0.95))


def _finish(obj, commanded, gripper, state, outcome, reason, iterations, length) -> Closing:
    """The final collision checks and the result."""
    d = state.pressed.depth
    faces = (state.s0 + d[0], state.s1 - d[1])  # the pad faces, grasp frame
    hit = _body_collision(obj, state.grasp, gripper, faces)
    com = obj.com
    F = state.pressed.force
    if hit is not None:
        return _no_contact(commanded, state.grasp, hit, OUTCOMES[hit], F, com, iterations)
    width = faces[1] - faces[0]
    r = _residual(state.wrench, F, length)
    return Closing(
        outcome,
        reason,
        commanded,
        state.grasp,
        state.patches,
        F,
        width,
        iterations,
        r,
        com,
        (float(faces[0]), float(faces[1])),
    )
