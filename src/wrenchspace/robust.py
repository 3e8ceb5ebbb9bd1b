"""Grasp reliability under uncertainty: Monte Carlo over perturbed grasps and objects.

The reliability of a grasp ``u`` on an object ``x`` is the probability that it holds,
estimated as the sample mean ``Q(x, u) = (1/N) sum_i R_i`` over ``N`` perturbed copies of
the situation (6DFC paper, sec. III-B; Dex-Net 1.0), with a Wilson score interval for the
binomial proportion alongside. :class:`Uncertainty` says what is perturbed:

- the grasp pose (the robot's error): a Gaussian translation of standard deviation
  ``sigma_r`` per axis and a random rotation whose rotation vector has standard deviation
  ``rotation_per_metre * sigma_r`` per axis (10 rad/m: 1.7 degrees at 3 mm). The 6DFC
  paper (sec. V-D.1) samples "a random 3D translation from a zero-mean Gaussian with
  variance sigma_r^2 and a uniformly random 3D rotation with angle theta proportional to
  sigma_r^2", without the constant; ``rotation_per_square_metre`` gives that reading
  literally (a uniformly random axis, the angle ``theta = rotation_per_square_metre *
  sigma_r^2``; 3,333 rad/m^2 is the same 1.7 degrees at 3 mm, but the angle then grows
  with the square of ``sigma_r``);
- the object pose (registration error), which moves the grasp relative to the object and
  tilts gravity in the object frame;
- the friction coefficient (a Gaussian truncated below at ``mu_min``), the mass (relative
  Gaussian, truncated at 5 % of the nominal) and the centre of mass (Gaussian per axis).

Every sample's random numbers come from the seed, so a result is reproducible. Work that a
perturbation leaves unchanged is reused: the patches of a sample serve every model and every
gravity direction asked for, the contacts of a sample every gravity direction, and without
pose perturbations all samples share one pair of patches. A pad that misses the object in
a perturbed sample, or a jaw that would land on it, is a failure of that sample
(``R_i = 0``) and is counted; a solver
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
from scipy.stats import truncnorm

from . import _validate
from ._validate import RNG
from .constants import GRAVITY
from .contacts.area import AreaModel, area_models
from .criteria import Criterion, get_criterion
from .errors import InvalidInputError
from .geometry import perturb_pose, sample_unit_vectors, so3_exp
from .grasps import ContactGrasp, ParallelJawGrasp
from .grippers import ParallelJawGripper
from .objects import GraspableObject

__all__ = [
    "DEFAULT_UNCERTAINTY",
    "NOMINAL",
    "Reliability",
    "Sample",
    "Uncertainty",
    "child_rng",
    "grasp_seed",
    "model_rng",
    "perturbed_samples",
    "reliability",
    "sample_stream",
    "seed_sequence",
    "wilson_interval",
]


@dataclass(frozen=True)
class Uncertainty:
    """What is perturbed, and how much (standard deviations; SI units).

    Attributes:
        sigma_r: grasp translation per axis, metres (the paper's best: 0.003).
        rotation_per_metre: grasp rotation-vector deviation per metre of ``sigma_r``, rad/m.
        rotation_per_square_metre: if given, the grasp rotation is the 6DFC paper's
            literal one instead (sec. V-D.1): a uniformly random axis and the angle
            ``rotation_per_square_metre * sigma_r^2``, rad/m^2.
        sigma_object_t: object position per axis, metres.
        sigma_object_r: object rotation vector per axis, radians.
        sigma_mu: friction coefficient (absolute), truncated below at ``mu_min``.
        mu_min: smallest friction coefficient sampled.
        sigma_mass: mass, relative to the nominal mass.
        sigma_com: centre of mass per axis, metres.
    """

    sigma_r: float = 0.003
    rotation_per_metre: float = 10.0
    rotation_per_square_metre: float | None = None
    sigma_object_t: float = 0.0
    sigma_object_r: float = 0.0
    sigma_mu: float = 0.0
    mu_min: float = 0.05
    sigma_mass: float = 0.0
    sigma_com: float = 0.0

    def __post_init__(self) -> None:
        for name in (
            "sigma_r",
            "rotation_per_metre",
            "sigma_object_t",
            "sigma_object_r",
            "sigma_mu",
            "sigma_mass",
            "sigma_com",
        ):
            object.__setattr__(self, name, _validate.real(name, getattr(self, name), minimum=0))
        object.__setattr__(
            self, "mu_min", _validate.real("mu_min", self.mu_min, minimum=0, strict=True)
        )
        if self.rotation_per_square_metre is not None:
            value = _validate.real(
                "rotation_per_square_metre", self.rotation_per_square_metre, minimum=0
            )
            object.__setattr__(self, "rotation_per_square_metre", value)

    @property
    def moves_pose(self) -> bool:
        """Whether samples move the grasp relative to the object (new patches each)."""
        return self.sigma_r > 0 or self.sigma_object_t > 0 or self.sigma_object_r > 0

    def to_dict(self) -> dict[str, float]:
        """The settings as a plain dict."""
        return dict(self.__dict__)


#: No perturbation at all: the nominal grasp, once.
NOMINAL = Uncertainty(sigma_r=0.0)
#: The default: the grasp pose only, with the paper's best ``sigma_r = 0.003`` m.
DEFAULT_UNCERTAINTY = Uncertainty()


@dataclass(frozen=True, eq=False)
class Sample:
    """One perturbed situation of a grasp (:func:`perturbed_samples`).

    Attributes:
        grasp: the grasp as executed, in the object's true frame.
        R_obj: rotation of the object's true frame in the assumed one (gravity in the
            true frame is ``R_obj.T @ g``).
        mu: the friction coefficient.
        mass: the mass, kg.
        com: the centre of mass, object frame.
    """

    grasp: ParallelJawGrasp
    R_obj: NDArray
    mu: float
    mass: float
    com: NDArray


def perturbed_samples(
    obj: GraspableObject, grasp: ParallelJawGrasp, u: Uncertainty, n: int, rng: RNG = 0
) -> list[Sample]:
    """``n`` perturbed situations of ``grasp`` on ``obj`` under the uncertainty ``u`` (what
    :func:`reliability` and the simulator's trials run); the single sample is the nominal
    one when ``n`` is 1 and nothing is perturbed, otherwise all are random."""
    rng = np.random.default_rng(rng)
    # Grasp pose error, in the grasp's own frame.
    if u.rotation_per_square_metre is None:
        Rg, pg = perturb_pose(
            grasp.rotation, grasp.center, u.sigma_r, u.rotation_per_metre * u.sigma_r, n, rng
        )
    else:  # the paper's reading: a uniformly random axis, the angle k sigma_r^2
        Rg, pg = perturb_pose(grasp.rotation, grasp.center, u.sigma_r, 0.0, n, rng)
        angle = u.rotation_per_square_metre * u.sigma_r**2
        Rg = Rg @ so3_exp(sample_unit_vectors(n, rng) * angle)
    # Object pose error: the object sits at (Ro, po) relative to where it is believed.
    Ro = so3_exp(rng.standard_normal((n, 3)) * u.sigma_object_r)
    po = rng.standard_normal((n, 3)) * u.sigma_object_t
    if u.sigma_mu > 0:
        a = (u.mu_min - obj.mu) / u.sigma_mu
        mus = truncnorm.rvs(a, np.inf, loc=obj.mu, scale=u.sigma_mu, size=n, random_state=rng)
    else:
        mus = np.full(n, obj.mu)
    mass = obj.mass * np.maximum(1.0 + u.sigma_mass * rng.standard_normal(n), 0.05)
    com = obj.com + u.sigma_com * rng.standard_normal((n, 3))
    out = []
    for i in range(n):
        # The grasp in the object's true frame: x_true = Ro^T (x - po).
        R = Ro[i].T @ Rg[i]
        c = Ro[i].T @ (pg[i] - po[i])
        out.append(
            Sample(
                ParallelJawGrasp(c, R[:, 0], R[:, 2], grasp.opening),
                Ro[i],
                mus[i],
                mass[i],
                com[i],
            )
        )
    return out


def grasp_seed(seed: int, grasp: ParallelJawGrasp, name: str = "") -> list[int]:
    """A seed for one grasp's samples from the run's ``seed``, the grasp itself (its
    centre, axis, approach and opening, to 1e-12) and its object's ``name``: the same
    grasp gets the same samples wherever it stands in a dataset."""
    values = [*grasp.center, *grasp.axis, *grasp.approach, grasp.opening or 0.0]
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
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    models: AreaModel | str | Sequence[AreaModel | str] = "6dfc",
    *,
    uncertainty: Uncertainty = DEFAULT_UNCERTAINTY,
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
    """Monte Carlo reliability ``Q = (1/N) sum_i R_i`` of a parallel-jaw grasp.

    In each sample the jaws close on the (perturbed) free object
    (:mod:`wrenchspace.closing`), and every model's contacts on the settled grasp are
    judged against the load (the weight, plus ``lift_accel``, fixed in the hand frame) by
    the success ``criterion`` (:mod:`wrenchspace.criteria`; by default ``resists``: wrench
    resistance, scored by the load margin), whose score is recorded. A sample in which the
    jaws do not close on the object (squeezed out, a finger or the palm hits it, a pad
    misses it) fails for every model, with score 0.

    Args:
        obj: the object (nominal mass, COM and friction).
        grasp: the nominal grasp, object frame.
        gripper: the gripper.
        models: one area model (or name) or several; all see the same samples.
        uncertainty: what is perturbed (:class:`Uncertainty`; ``NOMINAL`` for none).
        n: number of samples ``N`` (the paper's best: 10).
        gravity: ``(3,)`` or ``(k, 3)`` gravity vectors in the (assumed) object frame, for
            instance one per stable pose; each gets its own ``Q``.
        lift_accel: acceleration margin of the lift, m/s^2, added to ``|g|``.
        force: largest closing force (default the gripper's).
        rng: seed or generator: the same seed gives the same samples and answer.
        patch_method: ``"clip"`` or ``"csg"`` (:func:`~wrenchspace.jaws.settled_patches`).
        settle: ``"quasi-static"`` or ``"none"`` (:func:`~wrenchspace.closing.close_jaws`).
        patch_depth: ``"force"`` or ``"max"`` (the 6DFC paper's patch,
            :func:`~wrenchspace.jaws.settled_patches`).
        criterion: a criterion or its name in :data:`~wrenchspace.criteria.CRITERIA`.

    Raises:
        SolverError: a QP or LP failed.
    """
    from .jaws import jaw_load

    n = _validate.integer("n", n, minimum=1)
    judge = get_criterion(criterion)
    chosen = area_models(models)
    g = np.atleast_2d(np.asarray(gravity, dtype=float))
    if g.shape[1] != 3 or not np.all(np.isfinite(g)):
        raise InvalidInputError(f"gravity: expected (3,) or (k, 3) vectors, got {g}")
    lift_accel = _validate.real("lift_accel", lift_accel, minimum=0.0)
    F = (
        gripper.max_force
        if force is None
        else _validate.real("force", force, minimum=0, strict=True)
    )
    seq = seed_sequence(rng)
    samples = perturbed_samples(obj, grasp, uncertainty, n, sample_stream(seq))
    held = np.zeros((len(chosen), len(g), n), dtype=bool)
    margins = np.zeros((len(chosen), len(g), n))
    turned = np.full(n, np.nan)
    failures: dict[str, int] = {}
    t = {"patch": 0.0, "model": 0.0, "solve": 0.0}
    per_model = np.zeros(len(chosen))
    keys, closing_of = _sample_closings(
        obj, gripper, samples, uncertainty, F, settle, patch_depth, patch_method, t
    )
    cache: dict[int, ContactGrasp] = {}
    previous = None
    for i, s in enumerate(samples):
        closing = closing_of[keys[i]]
        if closing is not previous:  # the same patches and friction give the same contacts
            cache.clear()
            previous = closing
        if not closing.ok:
            failures[closing.outcome] = failures.get(closing.outcome, 0) + 1
            continue
        turned[i] = closing.turned
        for k, model in enumerate(chosen):
            t1 = time.perf_counter()
            cg = cache.get(k)
            if cg is None:  # the same patches and friction give the same contacts
                cg = cache[k] = _contact_grasp(
                    obj, closing, model, s.mu, F, model_rng(seq, i, model.name)
                )
            t2 = time.perf_counter()
            t["model"] += t2 - t1
            for j, gj in enumerate(g):
                w = jaw_load(closing, s.mass, s.com, obj.com, s.R_obj.T @ gj, lift_accel)
                held[k, j, i], margins[k, j, i] = judge(cg, w)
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


def _sample_closings(
    obj: GraspableObject,
    gripper: ParallelJawGripper,
    samples: list[Sample],
    uncertainty: Uncertainty,
    F: float,
    settle: str,
    patch_depth: str,
    patch_method: str,
    t: dict[str, float],
) -> tuple[list[tuple], dict[tuple, Any]]:
    """Close the jaws in every sample, all together (:func:`~wrenchspace.jaws.
    settled_patches_many`); samples that move nothing share one closing. Returns each
    sample's key and the closing of each key; ``t`` accumulates the seconds."""
    from .jaws import settled_patches_many
    from .limit_surface import refined_patches

    keys = [(i if uncertainty.moves_pose else 0, float(s.mu)) for i, s in enumerate(samples)]
    first: dict[tuple, int] = {}
    for i, key in enumerate(keys):
        first.setdefault(key, i)
    t0 = time.perf_counter()
    closings = settled_patches_many(
        obj,
        [samples[i].grasp for i in first.values()],
        gripper,
        F,
        mu=[samples[i].mu for i in first.values()],
        settle=settle,
        patch_depth=patch_depth,
        patch_method=patch_method,
    )
    t1 = time.perf_counter()
    t["patch"] += t1 - t0
    # the friction models' refined patches, all samples' in one pass
    refined_patches([p for c in closings if c.patches is not None for p in c.patches])
    t["model"] += time.perf_counter() - t1
    return keys, dict(zip(first, closings, strict=True))


def _contact_grasp(
    obj: GraspableObject, closing: Any, model: AreaModel, mu: float, F: float, rng: Any
) -> ContactGrasp:
    """A model's contacts on a closing's patches, with its grasp map and constraints built."""
    patches = closing.patches
    assert patches is not None  # a closing that is ok carries its patches
    contacts = tuple(c for p in patches for c in model.contacts(p, mu, F, rng))
    cg = ContactGrasp(contacts, obj.com, 1.0 / max(obj.extent, 1e-9))
    _ = cg.grasp_map, cg.constraints
    return cg
