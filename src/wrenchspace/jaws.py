"""Parallel-jaw grasp analysis: object + gripper + commanded grasp -> closing -> contacts
-> resistance.

:func:`jaw_contacts` closes the jaws on the free object (:mod:`wrenchspace.closing`: first
touch, friction, settling; ``settle="none"`` keeps the commanded pose, as the 6DFC paper
does), takes both contact patches of the settled grasp (:mod:`wrenchspace.patch`) and
models each with an area contact model (:mod:`wrenchspace.contacts.area`), giving a
:class:`~wrenchspace.grasps.ContactGrasp` about the object's centre of mass.
:func:`resists_gravity` then asks the QP of the 6DFC paper (eq. IV.3) whether the contacts
can balance the load, the object's weight with an optional lift acceleration, applied in
the hand frame (the hand does not turn with the object), and reports the load margin, the
closing and a timing breakdown.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import _validate
from ._validate import RNG
from .closing import Closing, close_jaws_many
from .constants import GRAVITY
from .contacts.area import AreaModel, ExactPatch, area_models
from .errors import NoContactError
from .grasps import ContactGrasp, ParallelJawGrasp, lifted_gravity, weight_wrench
from .grippers import ParallelJawGripper
from .objects import GraspableObject
from .patch import PATCH_DEPTHS, ContactPatch, contact_patches
from .quality import (
    MarginResult,
    ResistanceResult,
    holds_by_margin,
    load_margin,
    wrench_resistance,
)

__all__ = [
    "ClosingFailed",
    "JawContacts",
    "JawResult",
    "exact_load_margin",
    "jaw_contacts",
    "jaw_load",
    "resists_gravity",
    "settled_patches",
    "warm_up",
]


class ClosingFailed(NoContactError):
    """The jaws do not close on the object (squeezed out, a collision, a miss); the
    :class:`~wrenchspace.closing.Closing` says what happened."""

    def __init__(self, closing: Closing):
        super().__init__(f"grasp: {closing.outcome.replace('_', ' ')}: {closing.reason}")
        self.closing = closing


def warm_up(planes: int = 136) -> float:
    """Build the one-off tables (the tangent-plane directions and their polytope) and load
    the QP back ends, so that later timings are per grasp. Returns the seconds spent."""
    import qpsolvers  # noqa: F401  (imported here: its first import is slow)

    from .limit_surface import unit_directions

    start = time.perf_counter()
    unit_directions(planes)  # builds and caches the directions and their polytope
    return time.perf_counter() - start


@dataclass(frozen=True, eq=False)
class JawContacts:
    """Both jaws' patches and their modelled contacts.

    Attributes:
        patches: the two contact patches (at the settled grasp).
        grasp: the contacts as a :class:`ContactGrasp` about the object's COM.
        model: the area model used.
        force: the closing force the patches carry, newtons.
        timings: seconds spent on ``patch`` (closing and patches) and on ``model`` (limit
            surfaces, wrench sets).
        closing: what happened while the jaws closed (the settled grasp, how far the
            object turned).
    """

    patches: tuple[ContactPatch, ContactPatch]
    grasp: ContactGrasp
    model: AreaModel
    force: float
    timings: dict[str, float]
    closing: Closing


def settled_patches(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    force: float | None = None,
    *,
    mu: float | None = None,
    settle: str = "quasi-static",
    patch_method: str = "clip",
    patch_depth: str = "force",
) -> Closing:
    """Close the jaws (:func:`~wrenchspace.closing.close_jaws`) and return the closing with
    its patches cut by ``patch_method``: ``"clip"`` keeps the closing's own (numpy
    clipping), ``"csg"`` recuts them at the settled grasp with manifold3d (the same
    surface, REACH's construction). ``patch_depth="max"`` recuts them with the pads at
    their largest depth, pressures scaled to the force (the 6DFC paper's patch,
    :func:`~wrenchspace.patch.press`)."""
    return settled_patches_many(
        obj,
        [grasp],
        gripper,
        force,
        mu=mu,
        settle=settle,
        patch_method=patch_method,
        patch_depth=patch_depth,
    )[0]


def settled_patches_many(
    obj: GraspableObject,
    grasps: Sequence[ParallelJawGrasp],
    gripper: ParallelJawGripper,
    force: float | None = None,
    *,
    mu: float | Sequence[float] | None = None,
    settle: str = "quasi-static",
    patch_method: str = "clip",
    patch_depth: str = "force",
) -> list[Closing]:
    """:func:`settled_patches` of several grasps on one object (``mu``: one or one per
    grasp), the closings computed together
    (:func:`~wrenchspace.closing.close_jaws_many`)."""
    _validate.choice("patch_method", patch_method, ("clip", "csg"))
    _validate.choice("patch_depth", patch_depth, PATCH_DEPTHS)
    closings = close_jaws_many(obj, grasps, gripper, force, mu=mu, settle=settle)
    if patch_method == "csg" or patch_depth == "max":
        closings = [
            c.with_patches(
                contact_patches(
                    obj, c.grasp, gripper, c.force, method=patch_method, depth=patch_depth
                )
            )
            if c.ok
            else c
            for c in closings
        ]
    return closings


def jaw_contacts(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    model: AreaModel | str = "6dfc",
    *,
    force: float | None = None,
    mu: float | None = None,
    rng: RNG = 0,
    patch_method: str = "clip",
    settle: str = "quasi-static",
    patch_depth: str = "force",
) -> JawContacts:
    """Close the jaws on the object, then model the settled patches.

    Args:
        obj: the object (mesh frame).
        grasp: the commanded grasp in the mesh frame.
        gripper: the gripper.
        model: an area model or its name (``point``, ``reach``, ``mfe``, ``6dfc``).
        force: the largest closing force ``f_C,max`` (default the gripper's); the jaws
            close with it and the patches are computed at it.
        mu: friction coefficient (default the object's).
        rng: generator or seed for the limit-surface sampler.
        patch_method: ``"clip"`` (numpy, default) or ``"csg"`` (manifold3d), see
            :func:`settled_patches`.
        settle: ``"quasi-static"`` (the object settles in the closing jaws, default) or
            ``"none"`` (the commanded pose, held fixed: the 6DFC paper's assumption).
        patch_depth: ``"force"`` (the pads pressed to carry the force, default) or
            ``"max"`` (at their largest depth: the 6DFC paper's patch).

    Raises:
        ClosingFailed: the jaws do not close on the object (its ``closing`` says why).
    """
    (model,) = area_models(model)
    rng = np.random.default_rng(rng)
    mu = obj.mu if mu is None else _validate.friction("mu", mu)
    F = gripper.max_force if force is None else _validate.force("force", force)
    t0 = time.perf_counter()
    closing = settled_patches(
        obj,
        grasp,
        gripper,
        F,
        mu=mu,
        settle=settle,
        patch_method=patch_method,
        patch_depth=patch_depth,
    )
    if not closing.ok:
        raise ClosingFailed(closing)
    patches = closing.patches
    assert patches is not None  # a closing that is ok carries its patches
    t1 = time.perf_counter()
    contacts = tuple(c for p in patches for c in model.contacts(p, mu, F, rng))
    cgrasp = ContactGrasp(contacts, obj.com, 1.0 / max(obj.extent, 1e-9))
    for c in contacts:  # build the wrench sets now, so that their time is the model's
        _ = c.wrench_set
    t2 = time.perf_counter()
    timings = {"patch": t1 - t0, "model": t2 - t1}
    return JawContacts(patches, cgrasp, model, F, timings, closing)


def jaw_load(
    closing: Closing,
    mass: float,
    com: ArrayLike,
    reference: ArrayLike,
    gravity: ArrayLike = GRAVITY,
    lift_accel: float = 0.0,
) -> np.ndarray:
    """The load on a settled grasp: the weight ``m (g + a g_hat)`` at ``com``, about
    ``reference``, in the settled object frame.

    ``gravity`` is given in the object frame of the commanded grasp; it is fixed in the
    hand, which does not turn with the object (:meth:`Closing.load_direction`).
    ``lift_accel`` (m/s^2, ``>= 0``) adds the hand's upward acceleration while it lifts:
    the object's apparent weight grows by ``m a`` along gravity."""
    g_total = lifted_gravity(gravity, lift_accel)
    return weight_wrench(mass, com, reference, closing.load_direction(g_total))


@dataclass(frozen=True, eq=False)
class JawResult:
    """Answer of :func:`resists_gravity`.

    Attributes:
        resists: whether the jaws close on the object and the contacts can hold the load.
        closing: what happened while the jaws closed.
        resistance: the QP's answer (residual, contact wrenches, solver), or ``None`` when
            the jaws did not close on the object.
        margin: the load margin (:func:`~wrenchspace.quality.load_margin`), or ``None``
            likewise.
        contacts: the patches and the contacts, or ``None`` likewise.
        load: ``(6,)`` the load wrench (settled object frame, about the COM).
        timings: seconds for ``patch``, ``model``, ``solve`` and ``total``.
        exact_margin: with ``check_exact``, the load margin of the same patches' exact
            Coulomb wrench sets (:class:`~wrenchspace.contacts.area.ExactPatch`), with
            its certified bracket: the answer the model approximates.
    """

    resists: bool
    closing: Closing
    resistance: ResistanceResult | None
    margin: MarginResult | None
    contacts: JawContacts | None
    load: np.ndarray
    timings: dict[str, float]
    exact_margin: MarginResult | None = None

    @property
    def exact_resists(self) -> bool | None:
        """Whether the exact Coulomb sets hold the load (``None`` unless checked)."""
        if self.exact_margin is None:
            return None
        return holds_by_margin(self.exact_margin)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary."""
        out: dict[str, Any] = {
            "resists": self.resists,
            "closing": self.closing.to_dict(),
            "load": self.load.tolist(),
            "timings_ms": {k: 1e3 * v for k, v in self.timings.items()},
        }
        if self.resistance is None or self.contacts is None or self.margin is None:
            return out
        r = self.resistance
        if self.exact_margin is not None:
            out["exact_margin"] = self.exact_margin.margin
            out["exact_margin_bracket"] = self.exact_margin.bracket
            out["exact_resists"] = self.exact_resists
        out.update(
            {
                "residual": r.residual,
                "relative_residual": r.relative_residual,
                "margin": self.margin.margin,
                "margin_capped": self.margin.capped,
                "wrench": r.wrench.tolist(),
                "model": self.contacts.model.name,
                "force": self.contacts.force,
                "solver": r.solver,
                "jaws": [
                    {
                        "jaw": p.jaw,
                        "triangles": p.n_triangles,
                        "area": p.area,
                        "normal_force": p.force,
                        "depth": p.depth,
                        "saturated": p.saturated,
                        "center": p.p.tolist(),
                        "normal": p.normal.tolist(),
                    }
                    for p in self.contacts.patches
                ],
            }
        )
        return out


def resists_gravity(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    model: AreaModel | str = "6dfc",
    *,
    gravity: ArrayLike = GRAVITY,
    lift_accel: float = 0.0,
    force: float | None = None,
    mu: float | None = None,
    exact: bool = False,
    solver: str | None = None,
    rng: RNG = 0,
    patch_method: str = "clip",
    settle: str = "quasi-static",
    check_exact: bool = False,
    patch_depth: str = "force",
) -> JawResult:
    """Whether a parallel-jaw grasp holds the object (6DFC paper, eq. IV.3), after the
    jaws have closed on it.

    Args:
        obj: as for :func:`jaw_contacts`.
        grasp: as for :func:`jaw_contacts`.
        gripper: as for :func:`jaw_contacts`.
        model: as for :func:`jaw_contacts`.
        force: as for :func:`jaw_contacts`.
        mu: as for :func:`jaw_contacts`.
        rng: as for :func:`jaw_contacts`.
        patch_method: as for :func:`jaw_contacts`.
        settle: as for :func:`jaw_contacts`.
        patch_depth: as for :func:`jaw_contacts`.
        gravity: gravity in the mesh frame at the commanded pose, m/s^2 (fixed in the
            hand: it does not turn with the settling object).
        lift_accel: the lift's acceleration margin, m/s^2, added to ``|g|``.
        exact: use each contact model's exact cone (Clarabel) instead of its linearisation.
        solver: the QP back end (default DAQP, or Clarabel for exact cones).
        check_exact: also compute the load margin of the same patches' exact Coulomb
            wrench sets (``exact_margin``), what the model's answer approximates.

    Raises:
        SolverError: the QP failed (never reported as not resisting).
    """
    t0 = time.perf_counter()
    try:
        jc = jaw_contacts(
            obj,
            grasp,
            gripper,
            model,
            force=force,
            mu=mu,
            rng=rng,
            patch_method=patch_method,
            settle=settle,
            patch_depth=patch_depth,
        )
    except ClosingFailed as exc:
        load = jaw_load(exc.closing, obj.mass, obj.com, obj.com, gravity, lift_accel)
        dt = time.perf_counter() - t0
        return JawResult(False, exc.closing, None, None, None, load, {"patch": dt, "total": dt})
    cgrasp = jc.grasp.exact() if exact else jc.grasp
    t1 = time.perf_counter()
    load = jaw_load(jc.closing, obj.mass, obj.com, obj.com, gravity, lift_accel)
    res = wrench_resistance(cgrasp, load, solver=solver)
    margin = load_margin(cgrasp, load, solver=solver)
    t2 = time.perf_counter()
    timings = {**jc.timings, "solve": t2 - t1, "total": t2 - t0}
    exact_margin = None
    if check_exact:
        exact_margin = exact_load_margin(jc, obj.mu if mu is None else mu, obj.com, load)
        timings["exact"] = time.perf_counter() - t2
        timings["total"] = time.perf_counter() - t0
    # exact (conic) sets: the margin's verdict (monotone in the load, no residual tolerance)
    resists = holds_by_margin(margin) if cgrasp.is_conic else res.resists
    return JawResult(resists, jc.closing, res, margin, jc, load, timings, exact_margin)


def exact_load_margin(
    contacts: JawContacts, mu: float, com: ArrayLike, load: ArrayLike
) -> MarginResult:
    """The load margin of ``contacts``' patches under their exact Coulomb wrench sets
    with friction ``mu`` (:class:`~wrenchspace.contacts.area.ExactPatch`, the same
    closing force): the value every fitted model approximates, with Clarabel's
    certified bracket."""
    model = ExactPatch()
    exact = tuple(c for p in contacts.patches for c in model.contacts(p, mu, contacts.force))
    centre = np.asarray(com, dtype=float)
    return load_margin(ContactGrasp(exact, centre, contacts.grasp.torque_scale), load)
