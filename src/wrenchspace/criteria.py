"""Success criteria: what "the grasp holds" means, once, for every workflow.

A criterion judges one contact grasp (a :class:`~wrenchspace.grasps.ContactGrasp`, from any
contact model) under one external load wrench ``w`` (about the grasp's centre of mass,
``[f; tau]``): it returns whether the grasp succeeds and a continuous score (higher is
better) that ranks grasps with the same verdict. :func:`~wrenchspace.robust.reliability`
(and so :func:`~wrenchspace.planning.plan_grasps`, :func:`~wrenchspace.evaluation.predict`
and :func:`~wrenchspace.engine.label_dataset`) takes a criterion by name; the reliability is
the fraction of Monte Carlo samples that succeed and the mean score is the tie-breaker.

Built in (:data:`CRITERIA`):

- ``resists`` (the default): wrench resistance of the load (Dex-Net 3.0 Prop. 1: the QP
  ``min ||G f + w||`` over the contact wrench sets reaches zero; for exact conic sets the
  load margin's verdict), scored by the load margin (how many times the load it could
  hold, capped at :data:`~wrenchspace.quality.LOAD_MARGIN_CAP`); the margin is solved
  first and the QP only where the margin leaves the verdict open
  (:func:`~wrenchspace.quality.resists_load`);
- ``task-scale``: Krug et al.'s task scale ``q*`` of the load (eq. 8: the largest factor
  by which the contacts can produce ``-w``) at least 1, scored by ``q*``;
- ``force-closure``: the contacts can resist any wrench (the load is not used), scored by
  the closure LP's margin;
- ``ferrari-canny``: the L1 Ferrari-Canny epsilon is positive (force closure measured by
  the largest wrench ball in the grasp wrench space), scored by epsilon;
- ``seal`` (suction cups): the cup seals, scored by the spring-stretch margin ``1 -
  max_stretch / limit`` in ``[0, 1]`` (Dex-Net 3.0 supplement's SS; the load unused);
- ``planarity-centroid`` (suction cups): the surface under the cup is planar (RMS distance
  from its plane at most 0.5 mm), scored by ``1 / ||p - com||`` (the supplement's PC3D;
  :func:`planarity_centroid` for another tolerance).

A criterion sees the contact grasp and the load; one registered with ``engagement=True``
also sees how the gripper met the object in that sample (the jaws' closing, the cup's
seal: :mod:`wrenchspace.grasp_models`). A sample whose engagement failed (the jaws missed,
the cup did not seal) fails under every criterion.

A new criterion is one function and one :func:`register_criterion` call; it is then
usable by name in reliability, planning, evaluation and labelling (and on the command
line's ``--criterion``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidInputError

if TYPE_CHECKING:  # annotations only: the criteria are listed by --help without scipy
    from .grasps import ContactGrasp

__all__ = [
    "CRITERIA",
    "PLANARITY_TOL",
    "Criterion",
    "get_criterion",
    "planarity_centroid",
    "register_criterion",
]

#: The largest RMS distance (m) of the surface under a cup from its plane for PC3D.
PLANARITY_TOL = 0.0005

#: A criterion's judgement: ``(grasp, load) -> (succeeds, score)``, or, registered with
#: ``engagement=True``, ``(grasp, load, engagement) -> (succeeds, score)``.
Judge = Callable[..., tuple[bool, float]]


@dataclass(frozen=True)
class Criterion:
    """A success criterion (module docstring).

    Attributes:
        name: its name in the registry and on the command line.
        judge: ``(grasp, load) -> (succeeds, score)`` (with ``engagement``: ``(grasp,
            load, engagement)``).
        description: one line for people (``--help``).
        engagement: whether the judge also takes the sample's engagement.
    """

    name: str
    judge: Judge
    description: str = ""
    engagement: bool = False

    def __call__(
        self, grasp: ContactGrasp, load: NDArray, engagement: Any = None
    ) -> tuple[bool, float]:
        if self.engagement:
            held, score = self.judge(grasp, load, engagement)
        else:
            held, score = self.judge(grasp, load)
        return bool(held), float(score)


#: The registered criteria by name.
CRITERIA: dict[str, Criterion] = {}


def register_criterion(
    name: str, judge: Judge, description: str = "", *, engagement: bool = False
) -> Criterion:
    """Add a criterion to :data:`CRITERIA` (replacing one of the same name) and return it;
    ``engagement=True`` passes the sample's engagement to ``judge`` as a third argument."""
    if not isinstance(name, str) or not name:
        raise InvalidInputError(f"name: expected a non-empty string, got {name!r}")
    if not callable(judge):
        raise InvalidInputError(f"judge: expected a function (grasp, load), got {judge!r}")
    criterion = Criterion(name, judge, description, bool(engagement))
    CRITERIA[name] = criterion
    return criterion


def get_criterion(criterion: str | Criterion) -> Criterion:
    """A criterion by name (or itself)."""
    if isinstance(criterion, Criterion):
        return criterion
    if criterion not in CRITERIA:
        raise InvalidInputError(
            f"criterion: must be one of {', '.join(CRITERIA)}; got {criterion!r}"
        )
    return CRITERIA[criterion]


def _resists(grasp: ContactGrasp, load: NDArray) -> tuple[bool, float]:
    from .quality import resists_load

    held, margin = resists_load(grasp, load)
    return held, margin.margin


def _task_scale(grasp: ContactGrasp, load: NDArray) -> tuple[bool, float]:
    from .quality import task_scale

    q = task_scale(grasp, -load[None, :]).q
    return q >= 1.0, q


def _force_closure(grasp: ContactGrasp, load: NDArray) -> tuple[bool, float]:
    from .quality import force_closure

    r = force_closure(grasp)
    return r.force_closure, r.margin


def _ferrari_canny(grasp: ContactGrasp, load: NDArray) -> tuple[bool, float]:
    from .quality import ferrari_canny

    eps = ferrari_canny(grasp, "L1").epsilon
    return eps > 0.0, eps


def _seal_of(engagement: Any, criterion: str) -> Any:
    seal = getattr(engagement, "seal", None)
    if seal is None:
        raise InvalidInputError(
            f"criterion: {criterion!r} judges a suction cup's seal; this grasp has none "
            f"({type(engagement).__name__})"
        )
    return seal


def _seal(grasp: ContactGrasp, load: NDArray, engagement: Any) -> tuple[bool, float]:
    seal = _seal_of(engagement, "seal")
    margin = float(np.clip(1.0 - seal.max_stretch / engagement.cup.max_stretch, 0.0, 1.0))
    return bool(seal.formed), margin if seal.formed else 0.0


def planarity_centroid(tolerance: float = PLANARITY_TOL) -> Criterion:
    """The supplement's PC3D as a criterion: planar within ``tolerance`` (RMS, m), scored
    by the inverse distance from the seal's target to the grasp's centre of mass."""
    from . import _validate

    tol = _validate.real("planarity_tol", tolerance, minimum=0.0)

    def judge(grasp: ContactGrasp, load: NDArray, engagement: Any) -> tuple[bool, float]:
        seal = _seal_of(engagement, "planarity-centroid")
        if seal.planarity > tol:
            return False, 0.0
        return True, 1.0 / max(float(np.linalg.norm(seal.point - grasp.com)), 1e-9)

    return Criterion(
        "planarity-centroid", judge, f"planar within {tol} m, scored 1/|p - com|", True
    )


register_criterion("resists", _resists, "resists the load (QP), scored by the load margin")
register_criterion("task-scale", _task_scale, "task scale q* of the load >= 1 (Krug 2016)")
register_criterion("force-closure", _force_closure, "force closure (LP), the load unused")
register_criterion("ferrari-canny", _ferrari_canny, "L1 Ferrari-Canny epsilon > 0")
register_criterion(
    "seal", _seal, "the suction cup seals, scored by its spring-stretch margin", engagement=True
)
CRITERIA["planarity-centroid"] = planarity_centroid()
