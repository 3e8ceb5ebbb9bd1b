"""Evaluation of contact models against labelled grasps (6DFC paper, sec. V-B, Table I).

**Datasets**: the format is in :mod:`wrenchspace.io.dataset`.

**Metrics** (:func:`evaluate`), per model, from the predicted reliabilities ``Q`` and the
labels, with scikit-learn where a standard definition exists:

- ``AP`` per object: the area under its precision-recall curve,
  ``sum_k (R_k - R_{k-1}) P_k`` over the thresholds (``average_precision_score``);
- ``AR`` per object: the recall averaged over the reliability thresholds
  ``t = 0.05, 0.10, ..., 0.95`` (a grasp is predicted to hold when ``Q >= t``), i.e. the
  area under the recall-threshold curve; high AR means few false negatives at any
  threshold;
- ``mAP`` and ``mAR``: their means over the objects that have at least one success (as
  in Table I of the paper, so that objects with many grasps do not dominate);
- at the threshold ``t`` (default 0.5): precision, recall and accuracy;
- ROC AUC over all grasps (``roc_auc_score``), Spearman's rank correlation between ``Q``
  and the labels (``scipy.stats.spearmanr``), and the success-vs-attempt curve of Dex-Net
  3.0: the success rate of the ``k`` grasps with the highest ``Q``, for every ``k``.

:func:`cross_validate` chooses model parameters (friction, pad modulus, ``sigma_r``) by
leave-one-object-out cross-validation, as in the paper: for each object, the parameters
with the best mAP (then mAR) on the *other* objects are used to score it.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _validate
from ._validate import RNG
from .errors import InvalidInputError
from .io.dataset import (
    Dataset,
)

__all__ = [
    "AR_THRESHOLDS",
    "SCORES",
    "average_recall",
    "cross_validate",
    "evaluate",
    "predict",
    "reliabilities",
    "score_thresholds",
]

#: The thresholds over which recall is averaged (AR).
AR_THRESHOLDS = np.round(np.arange(0.05, 0.951, 0.05), 2)


# ------------------------------------------------------------------ predictions


#: What a prediction scores a grasp by: its reliability (the fraction of samples that
#: hold, the 6DFC paper's ``Q``) or its mean load margin (capped at
#: :data:`~wrenchspace.quality.LOAD_MARGIN_CAP`; 1 means the grasp holds its load exactly).
SCORES = ("reliability", "margin")


def score_thresholds(score: str, threshold: float | None = None) -> tuple[float, NDArray]:
    """The decision threshold and the AR thresholds of a :data:`SCORES` kind: a
    reliability holds at ``>= 0.5`` (AR over 0.05, ..., 0.95), a load margin at ``>= 1``
    (AR over the same fractions of :data:`~wrenchspace.quality.LOAD_MARGIN_CAP`). A given
    ``threshold`` replaces the default once checked to lie in the score's range (``[0,
    1]`` for reliabilities, ``[0, LOAD_MARGIN_CAP]`` for margins)."""
    from .quality import LOAD_MARGIN_CAP

    _validate.choice("score", score, SCORES)
    top = LOAD_MARGIN_CAP if score == "margin" else 1.0
    if threshold is not None:
        threshold = _validate.real("threshold", threshold, minimum=0.0)
        if threshold > top:
            raise InvalidInputError(
                f"threshold: a {score} lies in [0, {top:g}], got {threshold:g}"
            )
    if score == "margin":
        return 1.0 if threshold is None else threshold, LOAD_MARGIN_CAP * AR_THRESHOLDS
    return 0.5 if threshold is None else threshold, AR_THRESHOLDS


def reliabilities(
    dataset: Dataset,
    models: Sequence[Any],
    *,
    robust: int = 10,
    uncertainty: Any = None,
    mu: float | None = None,
    gripper: Any = None,
    rng: RNG = 0,
    patch_method: str = "clip",
    settle: str = "quasi-static",
    lift_accel: float = 0.0,
    criterion: Any = "resists",
    mass: float | None = None,
) -> Iterator[Any]:
    """Each grasp's :class:`~wrenchspace.robust.Reliability` under ``models``, in row order
    (the arguments as for :func:`predict`)."""
    from .grasp_models import grasp_model
    from .robust import batch_size, grasp_seed, reliability_many

    model = grasp_model(
        dataset.gripper if gripper is None else gripper,
        settle=settle,
        patch_method=patch_method,
    )
    if mass is not None:
        mass = _validate.real("mass", mass, minimum=0.0, strict=True)
    seed = int(np.random.default_rng(rng).integers(2**62))
    batch: list[tuple[Any, Any, list[int]]] = []  # (row, grasp, seed) of one variant, force
    key: tuple | None = None
    variant: Any = None

    def scored() -> list[Any]:  # the batch's reliabilities, in order
        if not batch:
            return []
        return reliability_many(
            variant,
            [grasp for _, grasp, _ in batch],
            model,
            list(models),
            rngs=[s for _, _, s in batch],
            gravities=[lg.gravity for lg, _, _ in batch],
            uncertainty=uncertainty,
            n=robust,
            lift_accel=lift_accel,
            force=batch[0][0].force,
            criterion=criterion,
        )

    for lg in dataset.grasps:
        obj = dataset.objects[lg.object]
        mu_i = lg.mu if lg.mu is not None else (mu if mu is not None else obj.mu)
        m_i = mass if mass is not None else lg.mass
        com = None if lg.com is None else tuple(np.asarray(lg.com, dtype=float).tolist())
        row_key = (lg.object, m_i, com, mu_i, lg.force)
        if row_key != key or len(batch) >= batch_size(obj, BATCH_GRASPS):
            yield from scored()
            batch, key = [], row_key
            variant = obj
            if m_i is not None or lg.com is not None or mu_i != obj.mu:
                variant = obj.replaced(mass=m_i, com=lg.com, mu=mu_i)
        grasp = model.row_grasp(lg, variant)
        batch.append((lg, grasp, grasp_seed(seed, grasp, lg.object)))
    yield from scored()


#: :func:`reliabilities` scores up to this many consecutive rows of one object (and
#: force) together (:func:`~wrenchspace.robust.reliability_many`: their closings step in
#: lockstep), fewer on large meshes (:func:`~wrenchspace.robust.batch_size`): the same
#: answers as one at a time, 17 % less time (point and 6DFC, 10 samples, bundled objects).
BATCH_GRASPS = 32


def predict(
    dataset: Dataset,
    models: Sequence[Any],
    *,
    robust: int = 10,
    uncertainty: Any = None,
    mu: float | None = None,
    gripper: Any = None,
    rng: RNG = 0,
    patch_method: str = "clip",
    settle: str = "quasi-static",
    lift_accel: float = 0.0,
    score: str = "reliability",
    progress: Callable[[int, int], None] | None = None,
    timings: dict[str, float] | None = None,
    criterion: Any = "resists",
    mass: float | None = None,
) -> NDArray:
    """``(n_grasps, n_models)`` predicted scores of every grasp under every contact model
    (:func:`~wrenchspace.robust.reliability`: the jaws close and the object settles, unless
    ``settle="none"``; the load is the weight plus ``lift_accel`` along gravity).

    ``gripper`` (default the dataset's) is a gripper description or a grasp model
    (:mod:`wrenchspace.grasp_models`); with a :class:`~wrenchspace.grippers.SuctionCup`
    each row is read as a suction grasp (:mod:`wrenchspace.io.dataset`: ``center`` the
    target, ``approach`` the approach, default the inward normal of the nearest face) and
    ``models`` are the cup's contacts (``ring``, ``soft``); the supplement's metrics are
    :func:`~wrenchspace.suction.metric_options`. ``uncertainty`` defaults to the grasp
    model's. ``mass`` (kg), if given, is the mass every grasp holds, in place of the rows'
    and the objects' (the Dex-Net 3.0 supplement scores RWR on 1 kg for every object,
    sec. VI-A).

    ``score`` is ``"reliability"`` (``Q``) or ``"margin"`` (the mean load margin over the
    samples; for another success ``criterion`` of :mod:`wrenchspace.criteria`, its mean
    score). Each grasp's Monte Carlo samples are seeded from ``rng``, the grasp itself
    and its object (:func:`~wrenchspace.robust.grasp_seed`), so its prediction does not
    depend on its row or on the other grasps and models evaluated. ``mu`` and ``gripper``
    override the dataset's (for cross-validation); row values still win. ``timings``, if
    given, accumulates seconds: ``"patch"`` (the closing and patches, shared by the
    models) and one entry per model name (its contacts and programs).
    """
    _validate.choice("score", score, SCORES)
    out = np.zeros((len(dataset.grasps), len(models)))
    runs = reliabilities(
        dataset,
        models,
        robust=robust,
        uncertainty=uncertainty,
        mu=mu,
        gripper=gripper,
        rng=rng,
        patch_method=patch_method,
        settle=settle,
        lift_accel=lift_accel,
        criterion=criterion,
        mass=mass,
    )
    for i, r in enumerate(runs):
        out[i] = r.q[:, 0] if score == "reliability" else r.margin[:, 0]
        if timings is not None:
            timings["patch"] = timings.get("patch", 0.0) + r.timings["patch"]
            for name, s in r.model_seconds.items():
                timings[name] = timings.get(name, 0.0) + s
        if progress is not None:
            progress(i + 1, len(dataset.grasps))
    return out


# ---------------------------------------------------------------------- metrics


def average_recall(y: NDArray, q: NDArray, thresholds: NDArray = AR_THRESHOLDS) -> float:
    """Recall averaged over the thresholds (NaN without successes)."""
    y = np.asarray(y, dtype=bool)
    if not y.any():
        return float("nan")
    q = np.asarray(q, dtype=float)
    return float(np.mean([(q[y] >= t).mean() for t in thresholds]))


def _success_curve(y: NDArray, q: NDArray, rng) -> NDArray:
    """Success rate of the k most reliable grasps, k = 1..n (ties in random order)."""
    order = np.lexsort((np.random.default_rng(rng).random(len(q)), -q))
    return np.cumsum(y[order]) / np.arange(1, len(q) + 1)


def evaluate(
    labels: NDArray,
    scores: NDArray,
    objects: NDArray,
    names: Sequence[str],
    threshold: float = 0.5,
    rng: RNG = 0,
    ar_thresholds: NDArray = AR_THRESHOLDS,
) -> dict[str, dict[str, Any]]:
    """Metrics of each model's scores (``(n, n_models)``) against ``labels`` (``(n,)``, every
    one given: an unlabelled grasp, NaN, is refused);
    ``objects`` (``(n,)``) groups the grasps for the per-object averages. ``threshold``
    is where a score predicts "holds" (0.5 for reliabilities, 1 for load margins, see
    :data:`SCORES`); AR averages the recall over ``ar_thresholds`` (reliabilities:
    :data:`AR_THRESHOLDS`; margins: :func:`score_thresholds`).

    Returns:
        model name -> ``{"mAP", "mAR", "AP", "AR" (per object), "precision", "recall",
        "accuracy", "roc_auc", "spearman", "success_curve", "threshold", "n"}``.
    """
    missing = np.flatnonzero(np.isnan(np.asarray(labels, dtype=float)))
    if len(missing):
        raise InvalidInputError(
            f"labels: {len(missing)} grasp(s) have no label (the first: row {missing[0] + 1}); "
            "scores of unlabelled grasps come from 'label' or predict, metrics need labels"
        )
    from scipy.stats import spearmanr
    from sklearn.metrics import (
        accuracy_score,
        average_precision_score,
        precision_score,
        recall_score,
        roc_auc_score,
    )

    labels = np.asarray(labels, dtype=float)
    y = labels >= 0.5
    scores = np.atleast_2d(np.asarray(scores, dtype=float).T).T
    objects = np.asarray(objects)
    out = {}
    for m, name in enumerate(names):
        q = scores[:, m]
        ap, ar = {}, {}
        for o in dict.fromkeys(objects):
            sel = objects == o
            if y[sel].any():
                ap[str(o)] = float(average_precision_score(y[sel], q[sel]))
                ar[str(o)] = average_recall(y[sel], q[sel], ar_thresholds)
        pred = q >= threshold
        both = y.any() and (~y).any()
        rho = spearmanr(q, labels).statistic if np.ptp(q) > 0 and np.ptp(labels) > 0 else np.nan
        out[name] = {
            "mAP": float(np.mean(list(ap.values()))) if ap else float("nan"),
            "mAR": float(np.mean(list(ar.values()))) if ar else float("nan"),
            "AP": ap,
            "AR": ar,
            "threshold": threshold,
            "precision": float(precision_score(y, pred, zero_division=0.0)),
            "recall": float(recall_score(y, pred, zero_division=0.0)),
            "accuracy": float(accuracy_score(y, pred)),
            "roc_auc": float(roc_auc_score(y, q)) if both else float("nan"),
            "spearman": float(rho),
            "success_curve": _success_curve(y, q, rng).tolist(),
            "n": len(q),
        }
    return out


# ---------------------------------------------------------------- cross-validation


@dataclass(frozen=True)
class CrossValidation:
    """Leave-one-object-out result for one model.

    Attributes:
        chosen: object -> the parameters chosen without it.
        scores: ``(n,)`` each grasp's prediction under its object's chosen parameters.
        metrics: :func:`evaluate` of those scores.
    """

    chosen: dict[str, tuple]
    scores: NDArray
    metrics: dict[str, Any] = field(default_factory=dict)


def cross_validate(
    labels: NDArray,
    objects: NDArray,
    predictions: dict[tuple, NDArray],
    threshold: float = 0.5,
) -> CrossValidation:
    """Leave-one-object-out choice of parameters for one model.

    Args:
        labels: ``(n,)`` as in :func:`evaluate`.
        objects: ``(n,)`` as in :func:`evaluate`.
        predictions: parameters (any hashable tuple, e.g. ``(mu, modulus, sigma_r)``) ->
            ``(n,)`` predicted reliabilities with those parameters.

    For each object ``o``, the parameters with the highest mAP (ties: mAR, then the first
    given) over the grasps of the other objects are chosen, and ``o``'s grasps are scored
    with them; ``o``'s labels are never looked at while choosing.
    """
    labels = np.asarray(labels, dtype=float)
    objects = np.asarray(objects)
    params = list(predictions)
    if not params:
        raise InvalidInputError("predictions: give at least one parameter set")
    names = list(dict.fromkeys(objects.tolist()))
    if len(names) < 2:
        raise InvalidInputError(
            f"objects: leave-one-object-out cross-validation needs two objects or more, "
            f"got {names}"
        )
    scores = np.zeros(len(labels))
    chosen: dict[str, tuple] = {}
    for o in dict.fromkeys(objects):
        train = objects != o
        best, key = params[0], None
        for p in params:
            m = evaluate(labels[train], predictions[p][train][:, None], objects[train], ["m"])["m"]
            k = (np.nan_to_num(m["mAP"], nan=-1.0), np.nan_to_num(m["mAR"], nan=-1.0))
            if key is None or k > key:
                best, key = p, k
        chosen[str(o)] = best
        scores[~train] = predictions[best][~train]
    metrics = evaluate(labels, scores[:, None], objects, ["cv"], threshold)["cv"]
    return CrossValidation(chosen, scores, metrics)


def parameter_grid(
    mu: Sequence[float] = (),
    modulus: Sequence[float] = (),
    sigma_r: Sequence[float] = (),
) -> list[tuple[float | None, float | None, float | None]]:
    """All combinations ``(mu, modulus, sigma_r)``; ``None`` where a list is empty (keep
    the dataset's value)."""
    keep: list[float | None] = [None]
    return list(itertools.product(mu or keep, modulus or keep, sigma_r or keep))


def cv_predictions(
    dataset: Dataset,
    model: Any,
    grid: Sequence[tuple],
    *,
    robust: int = 10,
    rng: RNG = 0,
    patch_method: str = "clip",
    settle: str = "quasi-static",
    lift_accel: float = 0.0,
    score: str = "reliability",
    progress: Callable[[int, int], None] | None = None,
    criterion: Any = "resists",
    uncertainty: Any = None,
    mass: float | None = None,
) -> dict[tuple, NDArray]:
    """Predictions of one model for each ``(mu, modulus, sigma_r)`` of ``grid``
    (:func:`predict`'s other arguments; ``uncertainty``, default the 6DFC paper's, is what
    a grid's ``sigma_r`` replaces, its other deviations kept)."""
    from .robust import DEFAULT_UNCERTAINTY

    base = DEFAULT_UNCERTAINTY if uncertainty is None else uncertainty
    out = {}
    for k, (mu, modulus, sigma_r) in enumerate(grid):
        gripper = dataset.gripper if modulus is None else replace(dataset.gripper, modulus=modulus)
        u = base if sigma_r is None else replace(base, sigma_r=sigma_r)
        out[(mu, modulus, sigma_r)] = predict(
            dataset,
            [model],
            robust=robust,
            uncertainty=u,
            mu=mu,
            gripper=gripper,
            rng=rng,
            patch_method=patch_method,
            settle=settle,
            lift_accel=lift_accel,
            score=score,
            criterion=criterion,
            mass=mass,
        )[:, 0]
        if progress is not None:
            progress(k + 1, len(grid))
    return out
