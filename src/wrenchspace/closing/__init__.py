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
   the pads' stiffness (:func:`stiffness`: a material part
   ``sum_t (k A_t / c_t) J_t J_t^T - m m^T / C`` per jaw, ``J_t = [n_t; p_t x n_t]``,
   ``c_t = n_t . a``, the second term keeping the jaw force constant, and a geometric
   part), so a trust-region Newton method finds it (:func:`descend`). As the force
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

The package: :mod:`~wrenchspace.closing.friction` (the friction test),
:mod:`~wrenchspace.closing.states` (the pressed states) and
:mod:`~wrenchspace.closing.descent` (the settling descent); this module runs a closing.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..errors import InvalidInputError, NoContactError
from ..face_grid import bounds_in_frame
from ..geometry import corner_bounds, so3_log
from ..grasps import ParallelJawGrasp
from ..grippers import ParallelJawGripper
from ..objects import GraspableObject
from ..patch import (
    ContactPatch,
    JawCollisionError,
    footprint_surface,
)
from .descent import (
    descend,
)
from .friction import (
    friction_holds,
    pressed_holds_many,
)
from .states import (
    SURFACE_MARGIN,
    Request,
    State,
    Surface,
    Verdict,
    pressed_states,
    residual,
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


def _hits(obj: GraspableObject, grasp: ParallelJawGrasp, lo: NDArray, hi: NDArray) -> bool:
    """Whether the object's surface enters the box ``[lo, hi]`` of the grasp frame (open
    along the closing axis: touching its end faces is not entering)."""
    R, c = grasp.rotation, grasp.center
    faces = obj.faces_near_box(R, c, lo, hi)
    # only faces whose own bounds reach into the box can leave a piece there (a clipped
    # piece lies within its face's bounds; a picometre spared for rounding)
    f_lo, f_hi = bounds_in_frame(obj.triangles, faces, R, c)
    faces = faces[np.all((f_hi > lo - 1e-12) & (f_lo < hi + 1e-12), axis=1)]
    if not len(faces):
        return False
    local, _ = footprint_surface(obj, grasp, (lo[1], hi[1]), (lo[2], hi[2]), faces)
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
    if _hits(obj, grasp, lo0, hi0) or _hits(obj, grasp, lo1, hi1):
        return "finger_collision"
    if _hits(obj, grasp, *boxes["palm"]):
        return "palm_collision"
    return None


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
    round's pressed states are computed together (:func:`pressed_states`), as are its
    friction verdicts (:func:`~wrenchspace.closing.friction.pressed_holds_many`), which
    is what costs (a Monte Carlo run's perturbed samples of one grasp)."""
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
    pending: dict[int, Request | Verdict] = {}
    for i, gen in enumerate(steps):
        try:
            pending[i] = next(gen)
        except StopIteration as stop:
            out[i] = stop.value
    count = [0] * len(steps)
    while pending:
        # A round answers every closing's request: the pressed states together
        # (pressed_states), then the friction verdicts together (pressed_holds_many).
        keys = list(pending)
        requests = {i: r for i in keys if isinstance(r := pending[i], Request)}
        asked = {i: v for i in keys if isinstance(v := pending[i], Verdict)}
        answers: dict[int, Any] = dict(
            zip(requests, pressed_states(obj, gripper, list(requests.values())), strict=True)
        )
        held = pressed_holds_many(
            [v.state.pressed for v in asked.values()], [v.mu for v in asked.values()]
        )
        for (i, v), h in zip(asked.items(), held, strict=True):
            v.state.verdicts[v.mu] = answers[i] = h
        for i in keys:
            answer = answers[i]
            count[i] += i in requests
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
) -> Generator[Request | Verdict, Any, Closing]:
    """:func:`close_jaws`' steps: yields each pressed state it needs as a
    :class:`Request`, is sent the :class:`State` (or thrown the
    :class:`~wrenchspace.errors.NoContactError` it met), yields each friction verdict it
    needs as a :class:`Verdict`, is sent the answer, and returns the :class:`Closing`."""
    F = gripper.max_force if force is None else _validate.force("force", force)
    mu = obj.mu if mu is None else _validate.friction("mu", mu)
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
        first = yield Request(grasp, first_force, Surface(obj, grasp, gripper, margin))
        surface = Surface(obj, grasp, gripper, margin, (first.s0, first.s1))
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
    def stuck(st: State) -> Generator[Verdict, bool, bool]:
        """Whether friction holds the object at ``st`` (:func:`pressed_holds`, asked of
        the driver, which answers a round's verdicts together)."""
        if mu not in st.verdicts:
            return (yield Verdict(st, mu))
        return st.verdicts[mu]

    steps = 0
    touch = first
    if (yield from stuck(touch)):
        try:  # held where it first touches: pressed to the full force there
            state = yield Request(grasp, F, surface)
        except NoContactError as exc:
            return _no_contact(grasp, grasp, "missed", str(exc), F, com)
    else:
        touch, status, steps, surface = yield from descend(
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
        held = (yield from stuck(touch)) if status == "stalled" else None
        failed = _failed(status, held, touch, grasp, F, com, steps)
        if failed is not None:
            return failed
        state = yield Request(touch.grasp, F, surface, touch)
    if not (yield from stuck(state)):
        state, status, more, surface = yield from descend(
            obj, grasp, gripper, F, stuck, state, surface, margin, length, max_iterations
        )
        steps += more
        held = (yield from stuck(state)) if status == "stalled" else None
        failed = _failed(status, held, state, grasp, F, com, steps)
        if failed is not None:
            return failed
    outcome = "held" if steps == 0 else "settled"
    return _finish(obj, grasp, gripper, state, outcome, OUTCOMES[outcome], steps, length)


def _failed(status, held, state, commanded, F, com, steps) -> Closing | None:
    """The squeezed-out result of a descent that escaped or found no rest (``held``:
    whether friction holds the object where a stalled one ended), else ``None``."""
    if status == "escaped":
        why = " (it slid more than a pad's size)"
    elif status == "stalled" and not held:
        why = " (the pads' pressures do not come to balance)"
    else:
        return None
    return _no_contact(
        commanded, state.grasp, "squeezed_out", OUTCOMES["squeezed_out"] + why, F, com, steps
    )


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
    r = residual(state.wrench, F, length)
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
