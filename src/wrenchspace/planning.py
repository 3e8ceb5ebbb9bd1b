"""Grasp planning: rank candidate grasps by reliability in each stable pose, suppress
near-duplicates, keep the best (6DFC paper, sec. V-C; Dex-Net 3.0 for suction).

For an object resting in each of its most probable stable poses (gravity then points along
``-z`` of the table, which is a known direction in the object frame), the candidates of the
gripper's grasp model (:mod:`wrenchspace.grasp_models`: antipodal grasps for parallel
jaws, surface targets for a suction cup) that keep the gripper above the table are ranked
by their Monte Carlo reliability (:func:`~wrenchspace.robust.reliability`; the same
perturbed samples, the same engagements and contacts serve every pose and every model).
Going down the ranking, a grasp is dropped when an already kept grasp is within
``min_distance`` of its centre *and* within ``min_angle`` of its axis (jaws are symmetric:
an axis and its opposite are the same; for a suction cup any two approaches to one place
are the same target); the first ``top`` survive. Equal reliabilities are ordered at
random with the seed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from . import _validate
from ._validate import RNG
from .constants import GRAVITY
from .criteria import Criterion
from .errors import InvalidInputError
from .grasp_models import grasp_model
from .grippers import ParallelJawGripper
from .objects import GraspableObject
from .robust import Uncertainty, batch_size, reliability_many

__all__ = [
    "Plan",
    "PlannedGrasp",
    "PosePlan",
    "axis_angle",
    "plan_grasps",
    "plan_rows",
    "pose_counts",
    "suppress",
]

#: :func:`plan_grasps` evaluates up to this many candidates together
#: (:func:`~wrenchspace.robust.reliability_many`: their closings step in lockstep; fewer
#: on large meshes, :func:`~wrenchspace.robust.batch_size`); the progress callback is
#: called after each batch.
PLAN_BATCH = 16


def axis_angle(a: NDArray, b: NDArray) -> float:
    """Angle between two closing axes, radians, in ``[0, pi/2]`` (an axis is its opposite)."""
    c = abs(float(np.dot(a, b)) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return float(np.arccos(min(1.0, c)))


class Posed(Protocol):
    """What :func:`suppress` compares: a grasp's centre and axis (object frame)."""

    @property
    def center(self) -> NDArray: ...

    @property
    def axis(self) -> NDArray: ...


def suppress(
    grasps: Sequence[Posed],
    scores: NDArray,
    top: int,
    min_distance: float,
    min_angle: float,
    rng: RNG,
    secondary: NDArray | None = None,
) -> list[int]:
    """Indices of up to ``top`` grasps (anything with a ``center`` and an ``axis``), best
    score first, none near a better one.

    Equal scores are ordered by ``secondary`` (higher first; the mean load margin in
    :func:`plan_grasps`), then by a random key drawn from ``rng``; only grasps with a
    positive score are returned.
    """
    rng = np.random.default_rng(rng)
    tie = rng.random(len(grasps))
    second = np.zeros(len(grasps)) if secondary is None else -np.asarray(secondary, dtype=float)
    order = np.lexsort((tie, second, -np.asarray(scores, dtype=float)))
    kept: list[int] = []
    for i in order:
        if scores[i] <= 0.0 or len(kept) == top:
            break
        g = grasps[i]
        if all(
            np.linalg.norm(g.center - grasps[j].center) >= min_distance
            or axis_angle(g.axis, grasps[j].axis) >= min_angle
            for j in kept
        ):
            kept.append(int(i))
    return kept


@dataclass(frozen=True, eq=False)
class PlannedGrasp:
    """One planned grasp: the grasp (object frame; a parallel-jaw grasp or a suction
    target), its reliability and 95 % interval, and its criterion's mean score over the
    samples (the load margin, capped, by default; it orders equal reliabilities)."""

    grasp: Any
    q: float
    low: float
    high: float
    margin: float = float("nan")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values."""
        return {
            **self.grasp.to_dict(),
            "q": self.q,
            "low": self.low,
            "high": self.high,
            "margin": self.margin,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PlannedGrasp:
        """The planned grasp of :meth:`to_dict` (a suction target when ``d`` has a
        ``point``, a parallel-jaw grasp otherwise)."""
        from .grasps import ParallelJawGrasp, SuctionGrasp

        try:
            if "point" in d:
                grasp: Any = SuctionGrasp(d["point"], d["approach"])
            else:
                grasp = ParallelJawGrasp(d["center"], d["axis"], d["approach"], d.get("opening"))
            return cls(grasp, *(float(d[k]) for k in ("q", "low", "high", "margin")))
        except KeyError as exc:
            raise InvalidInputError(f"plan: a planned grasp has no {exc.args[0]!r}") from None


@dataclass(frozen=True, eq=False)
class PosePlan:
    """The top grasps of each model in one stable pose.

    Attributes:
        index: the pose's rank by probability (0: most probable).
        transform: ``(4, 4)`` places the object on the table ``z = 0``.
        probability: the pose's probability.
        gravity: gravity in the object frame, m/s^2.
        candidates: how many candidates the pose sampled (its share of them, clear of its
            table: :func:`pose_counts`).
        grasps: model name -> its top grasps, best first.
    """

    index: int
    transform: NDArray
    probability: float
    gravity: NDArray
    candidates: int
    grasps: dict[str, list[PlannedGrasp]]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values."""
        return {
            "index": self.index,
            "probability": self.probability,
            "transform": self.transform.tolist(),
            "gravity": self.gravity.tolist(),
            "candidates": self.candidates,
            "grasps": {m: [g.to_dict() for g in gs] for m, gs in self.grasps.items()},
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PosePlan:
        """The pose plan of :meth:`to_dict`."""
        return cls(
            int(d["index"]),
            np.asarray(d["transform"], dtype=float),
            float(d["probability"]),
            np.asarray(d["gravity"], dtype=float),
            int(d["candidates"]),
            {m: [PlannedGrasp.from_dict(g) for g in gs] for m, gs in d["grasps"].items()},
        )


@dataclass(frozen=True, eq=False)
class Plan:
    """Answer of :func:`plan_grasps` (and, per object, of
    :func:`~wrenchspace.engine.plan_objects`).

    Attributes:
        object: the object's name.
        models: the contact models that ranked the grasps.
        poses: the stable poses' plans, most probable first.
        candidates: every candidate grasp, in sampling order.
        q: ``(n_models, n_poses, n_candidates)`` the candidates' reliabilities; NaN where a
            candidate belongs to another pose (each pose samples its own).
        settings: the plan's settings (JSON-ready).

    :meth:`to_dict` keeps the planned grasps, not every candidate: a plan read back
    (:meth:`from_dict`, :func:`~wrenchspace.engine.read_plans`) has ``candidates == []``
    and ``q`` of shape ``(n_models, n_poses, 0)``.
    """

    object: str
    models: tuple[str, ...]
    poses: list[PosePlan]
    candidates: list[Any]
    q: NDArray  # (n_models, n_poses, n_candidates); NaN where the gripper hits the table
    settings: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values."""
        return {
            "object": self.object,
            "models": list(self.models),
            "candidates": sum(p.candidates for p in self.poses),
            "settings": self.settings,
            "poses": [p.to_dict() for p in self.poses],
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Plan:
        """The plan of :meth:`to_dict` (without the candidates: see the class).

        Raises:
            InvalidInputError: ``d`` is not a plan's dict.
        """
        try:
            poses = [PosePlan.from_dict(p) for p in d["poses"]]
            models = tuple(d["models"])
            return cls(
                str(d["object"]),
                models,
                poses,
                [],
                np.empty((len(models), len(poses), 0)),
                dict(d.get("settings", {})),
            )
        except (KeyError, TypeError) as exc:
            raise InvalidInputError(f"plan: not a plan's dict (missing or bad {exc})") from None


def plan_rows(
    plan: Plan, obj: GraspableObject | None = None, gripper: Any = None
) -> list[dict[str, Any]]:
    """One row per planned grasp, best first in each pose and model, with what a robot
    needs: the object, the pose's index and probability, the model, the rank, ``q`` and its
    interval, the mean score, the grasp itself, and the gripper's 4x4 pose ``T_object``
    (its frame, :attr:`~wrenchspace.grasps.ParallelJawGrasp.rotation`, at the grasp
    centre, object frame) and ``T_table`` (the same in the table frame of the stable
    pose). With the object and a parallel-jaw ``gripper``, also ``T_settled``, the hand's
    pose once the jaws have closed on the free object (:func:`~wrenchspace.closing.
    close_jaws`, with the plan's ``settle``; ``None`` where they do not close on it),
    ``width``, the distance between the pad faces then, and ``pad_face_0``,
    ``pad_face_1``, where jaw 0's and jaw 1's pad faces are then along the settled frame's
    closing axis (each jaw is driven by its force, so the two need not lie at
    ``-+width / 2``)."""
    from .geometry import pose_matrix

    rows = []
    closings: dict[int, Any] = {}
    for pose in plan.poses:
        for model, grasps in pose.grasps.items():
            for rank, pg in enumerate(grasps, 1):
                T_obj = pose_matrix(pg.grasp.rotation, pg.grasp.center)
                row = {
                    "object": plan.object,
                    "pose": pose.index,
                    "pose_probability": pose.probability,
                    "model": model,
                    "rank": rank,
                    "q": pg.q,
                    "low": pg.low,
                    "high": pg.high,
                    "margin": pg.margin,
                    **pg.grasp.to_dict(),
                    "T_object": T_obj,
                    "T_table": pose.transform @ T_obj,
                }
                if obj is not None and isinstance(gripper, ParallelJawGripper):
                    key = id(pg.grasp)
                    if key not in closings:
                        from .closing import close_jaws

                        settle = plan.settings.get("settle", "quasi-static")
                        closings[key] = close_jaws(obj, pg.grasp, gripper, settle=settle)
                    c = closings[key]
                    row["T_settled"] = (
                        pose_matrix(c.grasp.rotation, c.grasp.center) if c.ok else None
                    )
                    row["width"] = float(c.width) if c.ok else None
                    faces = c.pads if c.ok and c.pads is not None else (None, None)
                    row["pad_face_0"], row["pad_face_1"] = faces
                rows.append(row)
    return rows


def pose_counts(candidates: int, probabilities: NDArray) -> NDArray:
    """How many candidates each stable pose samples: in proportion to its probability, and
    at least a quarter of an equal share (so that an improbable pose still gets some)."""
    p = np.asarray(probabilities, dtype=float)
    floor = max(1, candidates // (4 * len(p)))
    return np.maximum(np.round(candidates * p / p.sum()).astype(int), floor)


def object_seed(seed: int, name: str) -> list[int]:
    """The seed of an object's plan in the CLI and :func:`~wrenchspace.engine.plan_objects`:
    the run's seed and a checksum of the object's name (CRC-32), so that a plan depends on
    neither the engine nor the other objects planned with it."""
    import zlib

    return [int(seed), zlib.crc32(name.encode())]


def plan_grasps(
    obj: GraspableObject,
    gripper: Any,
    models: Any = None,
    *,
    poses: int = 3,
    top: int = 3,
    candidates: int = 200,
    robust: int = 10,
    uncertainty: Uncertainty | None = None,
    min_distance: float | None = None,
    min_angle: float | None = None,
    rng: RNG = 0,
    patch_method: str = "clip",
    settle: str = "quasi-static",
    lift_accel: float = 0.0,
    progress: Callable[[int, int], None] | None = None,
    criterion: str | Criterion = "resists",
) -> Plan:
    """Plan grasps on ``obj`` in its ``poses`` most probable stable poses.

    Args:
        obj: the object.
        gripper: a :class:`~wrenchspace.grippers.ParallelJawGripper`, a
            :class:`~wrenchspace.grippers.SuctionCup` or a grasp model.
        models: contact model(s) or name(s); each gets its own ranking (default: the
            grasp model's).
        poses: how many stable poses (most probable first).
        top: grasps kept per pose and model.
        candidates: candidates sampled by the grasp model, shared out over the poses in
            proportion to their probability (:func:`pose_counts`), each pose's clear of its
            table.
        robust: Monte Carlo samples per candidate (``N_r``; 1 with ``uncertainty=NOMINAL``
            is the nominal grasp only).
        uncertainty: the perturbations (:class:`~wrenchspace.uncertainty.Uncertainty`;
            default the grasp model's).
        min_distance: non-maximum suppression radius in position, metres (default the
            grasp model's: 5 mm for jaws, the cup's radius for a cup).
        min_angle: non-maximum suppression radius in axis angle, radians (default the
            grasp model's: 20 degrees for jaws, any angle for a cup).
        rng: seed: the same seed gives the same plan.
        patch_method: ``"clip"`` or ``"csg"`` (jaws).
        settle: ``"quasi-static"`` (each sample's jaws close on the free object, which
            settles before it is judged) or ``"none"`` (the commanded pose, fixed; jaws).
        lift_accel: acceleration of the lift, m/s^2, added to gravity in the load.
        progress: called with ``(done, total)`` after each candidate.
        criterion: the success criterion (:mod:`wrenchspace.criteria`, default
            ``resists``): the reliability is the fraction of samples it accepts, ties are
            broken by its mean score.

    Candidates are ranked by reliability, equal reliabilities by their mean load margin.
    """
    rng = np.random.default_rng(rng)
    poses = _validate.integer("poses", poses, minimum=1)
    top = _validate.integer("top", top, minimum=1)
    robust = _validate.integer("robust", robust, minimum=1)
    model = grasp_model(gripper, settle=settle, patch_method=patch_method)
    min_distance = model.min_distance if min_distance is None else min_distance
    min_distance = _validate.real("min_distance", min_distance, minimum=0.0)
    min_angle = model.min_angle if min_angle is None else min_angle
    min_angle = _validate.real("min_angle", min_angle, minimum=0.0)
    uncertainty = model.default_uncertainty if uncertainty is None else uncertainty
    chosen = model.contact_models(model.default_models if models is None else models)
    names = tuple(m.name for m in chosen)
    T, prob = obj.stable_poses(max_poses=poses)
    gravity = np.stack([t[:3, :3].T @ np.array(GRAVITY) for t in T])
    counts = pose_counts(candidates, prob)
    cands: list[Any] = []
    owner: list[int] = []
    for k, t in enumerate(T):  # each pose its own candidates, clear of its table
        found = model.candidates(obj, int(counts[k]), rng, pose=t)
        cands += found
        owner += [k] * len(found)
    q = np.full((len(chosen), len(T), len(cands)), np.nan)
    low, high, margin = np.full_like(q, np.nan), np.full_like(q, np.nan), np.full_like(q, np.nan)
    seeds = rng.integers(0, 2**63, size=len(cands))
    step = batch_size(obj, PLAN_BATCH)
    for start in range(0, len(cands), step):  # closings of a batch in lockstep
        part = range(start, min(start + step, len(cands)))
        runs = reliability_many(
            obj,
            [cands[i] for i in part],
            model,
            chosen,
            rngs=[seeds[i] for i in part],
            gravities=[gravity[owner[i] : owner[i] + 1] for i in part],
            uncertainty=uncertainty,
            n=robust,
            lift_accel=lift_accel,
            criterion=criterion,
        )
        for i, r in zip(part, runs, strict=True):
            k = owner[i]
            q[:, k, i], low[:, k, i], high[:, k, i] = r.q[:, 0], r.low[:, 0], r.high[:, 0]
            margin[:, k, i] = r.margin[:, 0]
        if progress is not None:
            progress(part[-1] + 1, len(cands))
    plans = []
    for k in range(len(T)):
        per_model = {}
        for m, name in enumerate(names):
            scores = np.nan_to_num(q[m, k], nan=-1.0)
            second = np.nan_to_num(margin[m, k], nan=-1.0)
            keep = suppress(cands, scores, top, min_distance, min_angle, rng, second)
            per_model[name] = [
                PlannedGrasp(
                    cands[i],
                    float(q[m, k, i]),
                    float(low[m, k, i]),
                    float(high[m, k, i]),
                    float(margin[m, k, i]),
                )
                for i in keep
            ]
        plans.append(PosePlan(k, T[k], float(prob[k]), gravity[k], owner.count(k), per_model))
    settings = {
        "poses": poses,
        "top": top,
        "candidates": candidates,
        "robust": robust,
        "uncertainty": uncertainty.to_dict(),
        "min_distance": min_distance,
        "min_angle": min_angle,
        "settle": settle,
        "lift_accel": lift_accel,
        "gripper": model.kind,
    }
    return Plan(obj.name, names, plans, cands, q, settings)
