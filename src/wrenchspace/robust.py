"""Grasp reliability under uncertainty: Monte Carlo over perturbed grasps and objects.

The reliability of a grasp ``u`` on an object ``x`` is the probability that it holds,
estimated as the sample mean ``Q(x, u) = (1/N) sum_i R_i`` over ``N`` perturbed copies of
the situation (6DFC paper, sec. III-B; Dex-Net 1.0), with a Wilson score interval for the
binomial proportion alongside. What is perturbed is an
:class:`~wrenchspace.uncertainty.Uncertainty` (the grasp pose, the object pose, friction,
mass, centre of mass, the weight), and what the gripper does in each sample is its grasp
model's (:mod:`wrenchspace.grasp_models`: the jaws close on the free object and it
settles; the suction cup seals or not); a success criterion (:mod:`wrenchspace.criteria`)
judges each contact model's contacts against the load.

Every sample's random numbers come from the seed, so a result is reproducible. Work that a
perturbation leaves unchanged is reused: the patches of a sample serve every model and every
gravity direction asked for, the contacts of a sample every gravity direction, and without
pose perturbations all samples share one engagement (one pair of patches, one seal). A
sample whose engagement fails (a pad misses the object, a jaw lands on it, the cup does not
seal) is a failure of that sample (``R_i = 0``) and is counted by its outcome; a solver
failure is raised, never counted as a failure.
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from ._validate import RNG
from .constants import GRAVITY
from .criteria import Criterion, get_criterion
from .errors import InvalidInputError
from .grasp_models import Engagement, GraspModel, grasp_model
from .grasps import ContactGrasp
from .objects import GraspableObject
from .uncertainty import (
    DEFAULT_UNCERTAINTY,
    NOMINAL,
    SUCTION_UNCERTAINTY,
    Sample,
    Uncertainty,
    perturbed_samples,
)

__all__ = [
    "DEFAULT_UNCERTAINTY",
    "NOMINAL",
    "SUCTION_UNCERTAINTY",
    "Reliability",
    "Sample",
    "Uncertainty",
    "batch_size",
    "child_rng",
    "grasp_seed",
    "model_rng",
    "perturbed_samples",
    "reliability",
    "reliability_many",
    "sample_stream",
    "seed_sequence",
    "wilson_interval",
]


def grasp_seed(seed: int, grasp: Any, name: str = "") -> list[int]:
    """A seed for one grasp's samples from the run's ``seed``, the grasp itself (its
    centre, axis, approach and opening, to 1e-12; a suction grasp's target and approach)
    and its object's ``name``: the same grasp gets the same samples wherever it stands in
    a dataset."""
    opening = getattr(grasp, "opening", None)
    values = [*grasp.center, *grasp.axis, *grasp.approach, opening or 0.0]
    text = name + ":" + ",".join(f"{v:.12e}" for v in values)
    return [int(seed), zlib.crc32(text.encode()), zlib.adler32(text.encode())]


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (Wilson 1927)."""
    from scipy.stats import norm

    if n == 0:
        return 0.0, 1.0
    z = float(norm.ppf(0.5 + 0.5 * confidence))
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True, eq=False)
class Reliability:
    """Answer of :func:`reliability`, for each model and gravity direction.

    Attributes:
        q: ``(n_models, n_gravity)`` the fraction of samples that hold (the reliability).
        low, high: the 95 % Wilson interval of ``q``, same shape.
        held: ``(n_models, n_gravity, n)`` each sample's outcome.
        margins: ``(n_models, n_gravity, n)`` each sample's score under the criterion: for
            ``resists`` (the default) the load margin
            (:func:`~wrenchspace.quality.load_margin`, capped); 0 where the jaws did not
            close on the object.
        failures: how many samples each closing outcome other than a grasp cost
            (``squeezed_out``, ``finger_collision``, ...; :data:`~wrenchspace.closing.OUTCOMES`).
        turned: ``(n,)`` how far the object turned in each sample's closing, radians (NaN
            where the jaws did not close on it).
        n: number of samples.
        models: the models' names.
        timings: seconds spent on ``patch`` (closing and patches), ``model`` and ``solve``.
        model_seconds: seconds spent on each model (its contacts and its programs, not the
            patches the models share).
    """

    q: NDArray
    low: NDArray
    high: NDArray
    held: NDArray
    margins: NDArray
    failures: dict[str, int]
    turned: NDArray
    n: int
    models: tuple[str, ...]
    timings: dict[str, float] = field(default_factory=dict)
    model_seconds: dict[str, float] = field(default_factory=dict)

    @property
    def misses(self) -> int:
        """Samples in which the jaws did not close on the object (they count as failures)."""
        return int(sum(self.failures.values()))

    @property
    def margin(self) -> NDArray:
        """``(n_models, n_gravity)`` the mean score over the samples (the load margin for
        the default criterion)."""
        return self.margins.mean(axis=2)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values."""
        return {
            "q": self.q.tolist(),
            "low": self.low.tolist(),
            "high": self.high.tolist(),
            "margin": self.margin.tolist(),
            "failures": dict(self.failures),
            "misses": self.misses,
            "turned_deg": [
                None if not np.isfinite(t) else float(np.degrees(t)) for t in self.turned
            ],
            "n": self.n,
            "models": list(self.models),
            "timings_ms": {k: 1e3 * v for k, v in self.timings.items()},
        }


def seed_sequence(rng) -> np.random.SeedSequence:
    """The seed sequence behind ``rng`` (a seed, a list of seeds, a ``SeedSequence`` or a
    ``Generator``), without drawing from it."""
    if isinstance(rng, np.random.SeedSequence):
        return rng
    if isinstance(rng, np.random.Generator):
        seq = getattr(rng.bit_generator, "seed_seq", None)
        if isinstance(seq, np.random.SeedSequence):
            return seq
        return np.random.SeedSequence(int(rng.integers(2**63)))
    return np.random.SeedSequence(rng)


def child_rng(seq: np.random.SeedSequence, *key: int) -> np.random.Generator:
    """The stream of ``seq`` named by the integers ``key`` (independent of every other
    key, and of the order in which streams are asked for)."""
    return np.random.default_rng(
        np.random.SeedSequence(seq.entropy, spawn_key=(*seq.spawn_key, *key))
    )


#: Stream keys: the samples' perturbations, and each model's sampler in each sample.
_SAMPLES, _MODEL = 0, 1


def sample_stream(rng) -> np.random.Generator:
    """The stream :func:`reliability` draws a run's perturbations from."""
    return child_rng(seed_sequence(rng), _SAMPLES)


def model_rng(seq: np.random.SeedSequence, sample: int, name: str) -> np.random.Generator:
    """The random stream of one model in one sample: from the run's seed sequence, the
    sample's index and the model's name, so that a model's answer does not depend on the
    other models asked for in the same run."""
    return child_rng(seq, _MODEL, sample, zlib.crc32(name.encode()))


def reliability(
    obj: GraspableObject,
    grasp: Any,
    gripper: Any,
    models: Any = None,
    *,
    uncertainty: Uncertainty | None = None,
    n: int = 10,
    gravity: ArrayLike = GRAVITY,
    lift_accel: float = 0.0,
    force: float | None = None,
    rng: RNG = 0,
    patch_method: str = "clip",
    settle: str = "quasi-static",
    patch_depth: str = "force",
    criterion: str | Criterion = "resists",
) -> Reliability:
    """Monte Carlo reliability ``Q = (1/N) sum_i R_i`` of a grasp, for any gripper.

    In each sample the gripper engages the (perturbed) object as its grasp model says
    (:mod:`wrenchspace.grasp_models`: the jaws close on the free object, which settles; the
    suction cup seals or not), and every contact model's contacts on the engagement are
    judged against the load (the weight, plus ``lift_accel``) by the success ``criterion``
    (:mod:`wrenchspace.criteria`; by default ``resists``: wrench resistance, scored by the
    load margin), whose score is recorded. A sample whose engagement fails (the jaws do not
    close on the object, the cup does not seal) fails for every model, with score 0.

    Args:
        obj: the object (nominal mass, COM and friction).
        grasp: the nominal grasp, object frame (a :class:`~wrenchspace.grasps.
            ParallelJawGrasp` for jaws, a :class:`~wrenchspace.grasps.SuctionGrasp` for a
            cup).
        gripper: a :class:`~wrenchspace.grippers.ParallelJawGripper`, a
            :class:`~wrenchspace.grippers.SuctionCup` or a grasp model
            (:func:`~wrenchspace.grasp_models.grasp_model`).
        models: one contact model (or name) or several, all seeing the same samples
            (default: the grasp model's, ``6dfc`` for jaws and ``ring`` for a cup).
        uncertainty: what is perturbed (:class:`~wrenchspace.uncertainty.Uncertainty`;
            ``NOMINAL`` for none; default the grasp model's: the grasp pose with
            ``sigma_r = 3`` mm for jaws, the supplement's for a cup).
        n: number of samples ``N`` (the 6DFC paper's best: 10).
        gravity: ``(3,)`` or ``(k, 3)`` gravity vectors in the (assumed) object frame, for
            instance one per stable pose; each gets its own ``Q``.
        lift_accel: acceleration margin of the lift, m/s^2, added to ``|g|``.
        force: the jaws' closing force (default the gripper's).
        rng: seed or generator: the same seed gives the same samples and answer.
        patch_method, settle, patch_depth: the jaws' closing options
            (:class:`~wrenchspace.grasp_models.jaws.ParallelJaws`), used when ``gripper``
            is a :class:`~wrenchspace.grippers.ParallelJawGripper`.
        criterion: a criterion or its name in :data:`~wrenchspace.criteria.CRITERIA`.

    Raises:
        SolverError: a QP or LP failed.
    """
    return reliability_many(
        obj,
        [grasp],
        gripper,
        models,
        rngs=[rng],
        gravities=[gravity],
        uncertainty=uncertainty,
        n=n,
        lift_accel=lift_accel,
        force=force,
        patch_method=patch_method,
        settle=settle,
        patch_depth=patch_depth,
        criterion=criterion,
    )[0]


def reliability_many(
    obj: GraspableObject,
    grasps: Sequence[Any],
    gripper: Any,
    models: Any = None,
    *,
    rngs: Sequence[RNG],
    gravities: Sequence[ArrayLike] | None = None,
    uncertainty: Uncertainty | None = None,
    n: int = 10,
    lift_accel: float = 0.0,
    force: float | None = None,
    patch_method: str = "clip",
    settle: str = "quasi-static",
    patch_depth: str = "force",
    criterion: str | Criterion = "resists",
) -> list[Reliability]:
    """:func:`reliability` of several grasps of one object, the same answers: each grasp
    has its own seed (``rngs``) and gravity vectors (``gravities``, each ``(3,)`` or
    ``(k, 3)``; default :data:`~wrenchspace.constants.GRAVITY` for all), and the
    engagements of all their samples are computed together (the jaws' closings step in
    lockstep, :func:`~wrenchspace.closing.close_jaws_many`), which is what costs. Each
    result's ``timings["patch"]`` is its share (``1/len(grasps)``) of that joint time.
    """
    n = _validate.integer("n", n, minimum=1)
    judge = get_criterion(criterion)
    model = grasp_model(
        gripper, settle=settle, patch_method=patch_method, patch_depth=patch_depth, force=force
    )
    chosen = model.contact_models(model.default_models if models is None else models)
    u = model.default_uncertainty if uncertainty is None else uncertainty
    grasps = list(grasps)
    rngs = list(rngs)
    if len(rngs) != len(grasps):
        raise InvalidInputError(f"rngs: expected one per grasp ({len(grasps)}), got {len(rngs)}")
    if gravities is None:
        gravities = [GRAVITY] * len(grasps)
    gravities = list(gravities)
    if len(gravities) != len(grasps):
        raise InvalidInputError(
            f"gravities: expected one per grasp ({len(grasps)}), got {len(gravities)}"
        )
    gs = [np.atleast_2d(np.asarray(g, dtype=float)) for g in gravities]
    for g in gs:
        if g.ndim != 2 or g.shape[1] != 3 or not np.all(np.isfinite(g)):
            raise InvalidInputError(f"gravity: expected (3,) or (k, 3) vectors, got {g}")
    lift_accel = _validate.real("lift_accel", lift_accel, minimum=0.0)
    seqs = [seed_sequence(r) for r in rngs]
    samples = [
        perturbed_samples(obj, grasp, u, n, sample_stream(seq))
        for grasp, seq in zip(grasps, seqs, strict=True)
    ]
    t0 = time.perf_counter()
    engagements = _engagements(obj, model, samples, u)
    share = (time.perf_counter() - t0) / max(len(grasps), 1)
    return [
        _judged(obj, model, chosen, judge, s, e, g, lift_accel, seq, share)
        for s, e, g, seq in zip(samples, engagements, gs, seqs, strict=True)
    ]


#: :func:`batch_size`: grasps scored together times the mesh's faces stays within this
#: (each closing in flight keeps the faces near its pads: a few tens of bytes each).
BATCH_FACES = 300_000


def batch_size(obj: GraspableObject, most: int) -> int:
    """How many grasps of ``obj`` to score together in :func:`reliability_many`: at most
    ``most``, fewer on large meshes (:data:`BATCH_FACES`), at least one."""
    return max(1, min(int(most), BATCH_FACES // max(len(obj.faces), 1)))


def _judged(
    obj: GraspableObject,
    model: GraspModel,
    chosen: list[Any],
    judge: Criterion,
    samples: list[Sample],
    engagements: list[Engagement],
    g: NDArray,
    lift_accel: float,
    seq: np.random.SeedSequence,
    patch_seconds: float,
) -> Reliability:
    """One grasp's :class:`Reliability` from its samples' engagements: every model's
    contacts on each engagement judged against each gravity's load."""
    n = len(samples)
    held = np.zeros((len(chosen), len(g), n), dtype=bool)
    margins = np.zeros((len(chosen), len(g), n))
    turned = np.full(n, np.nan)
    failures: dict[str, int] = {}
    t = {"patch": patch_seconds, "model": 0.0, "solve": 0.0}
    per_model = np.zeros(len(chosen))
    cache: dict[int, ContactGrasp] = {}
    previous = None
    for i, (s, e) in enumerate(zip(samples, engagements, strict=True)):
        if e is not previous:  # the same engagement and friction give the same contacts
            cache.clear()
            previous = e
        if not e.ok:
            failures[e.outcome] = failures.get(e.outcome, 0) + 1
            continue
        turned[i] = e.turned
        for k, m in enumerate(chosen):
            t1 = time.perf_counter()
            cg = cache.get(k)
            if cg is None:
                cg = cache[k] = model.contact_grasp(obj, e, m, s.mu, model_rng(seq, i, m.name))
            t2 = time.perf_counter()
            t["model"] += t2 - t1
            for j, gj in enumerate(g):
                w = model.load(obj, e, s, s.gravity(gj), lift_accel)
                held[k, j, i], margins[k, j, i] = judge(cg, w, e)
            t3 = time.perf_counter()
            t["solve"] += t3 - t2
            per_model[k] += t3 - t1
    q = held.mean(axis=2)
    lows, highs = np.vectorize(lambda c: wilson_interval(int(c), n))(held.sum(axis=2))
    return Reliability(
        q=q,
        low=np.asarray(lows, dtype=float),
        high=np.asarray(highs, dtype=float),
        held=held,
        margins=margins,
        failures=failures,
        turned=turned,
        n=n,
        models=tuple(m.name for m in chosen),
        timings=t,
        model_seconds={m.name: float(s) for m, s in zip(chosen, per_model, strict=True)},
    )


def _engagements(
    obj: GraspableObject,
    model: GraspModel,
    samples: list[list[Sample]],
    uncertainty: Uncertainty,
) -> list[list[Engagement]]:
    """Each grasp's samples' engagements (``samples``: one list per grasp), all computed
    together; samples of one grasp that move nothing and share their friction share one
    engagement (the same object, so that their contacts are reused)."""
    keys = [
        (k, i if uncertainty.moves_pose else 0, float(s.mu))
        for k, grasp_samples in enumerate(samples)
        for i, s in enumerate(grasp_samples)
    ]
    flat = [s for grasp_samples in samples for s in grasp_samples]
    first: dict[tuple, int] = {}
    for i, key in enumerate(keys):
        first.setdefault(key, i)
    found = model.engage(obj, [flat[i] for i in first.values()])
    of_key = dict(zip(first, found, strict=True))
    out: list[list[Engagement]] = [[] for _ in samples]
    for key in keys:
        out[key[0]].append(of_key[key])
    return out
