"""Evaluation of contact models against labelled grasps (6DFC paper, sec. V-B, Table I).

**Dataset format.** A directory with

- ``grasps.csv``: one row per grasp. Required columns ``object, center_x, center_y,
  center_z, axis_x, axis_y, axis_z, label``; optional ``approach_x/y/z`` (default: the mesh
  axis least aligned with the closing axis), ``gravity_x/y/z`` (the direction of gravity in
  the object frame for that grasp, default ``0 0 -1``; normalised and scaled to 9.81 m/s^2),
  ``force`` (closing force, N; default the gripper's), ``mu``, ``mass`` (kg), ``com_x/y/z``
  (metres), ``scale`` (mesh units to metres, one value per object), ``opening`` (the
  jaws' opening before they close, metres; default the gripper's ``max_opening``).
  ``label`` is 1 (held)
  or 0 (dropped), or an empirical success rate in ``[0, 1]`` (a grasp counts as a success
  for the classification metrics when ``label >= 0.5``). Centres are in mesh units (scaled
  like the mesh); empty optional cells take the default.
- the object meshes: ``NAME.stl`` (or ``.obj``, ``.ply``, ``.off``, ``.glb``) for each
  ``object`` named in the CSV, in the directory or in its ``meshes/`` folder;
- ``gripper.json`` (:mod:`wrenchspace.grippers`); the YuMi-like default when absent.

For suction grasps (:func:`predict_suction`) a row's ``center`` is the target point and its
``approach`` the approach direction; ``axis`` is required by the format but not used (any
direction not parallel to the approach).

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

import csv
import itertools
import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _validate
from ._validate import RNG
from .constants import STANDARD_GRAVITY
from .errors import InvalidInputError, WrenchSpaceError
from .grasps import ParallelJawGrasp
from .grippers import YUMI, ParallelJawGripper, read_gripper
from .objects import DEFAULT_MU, GraspableObject, load_object

__all__ = [
    "AR_THRESHOLDS",
    "SCORES",
    "Dataset",
    "DatasetIndex",
    "LabelledGrasp",
    "average_recall",
    "cross_validate",
    "evaluate",
    "predict",
    "predict_suction",
    "read_dataset",
    "reliabilities",
    "scan_dataset",
    "score_thresholds",
    "write_dataset",
    "write_predictions",
]

REQUIRED = (
    "object",
    "center_x",
    "center_y",
    "center_z",
    "axis_x",
    "axis_y",
    "axis_z",
    "label",
)
OPTIONAL = (
    "approach_x",
    "approach_y",
    "approach_z",
    "gravity_x",
    "gravity_y",
    "gravity_z",
    "force",
    "mu",
    "mass",
    "com_x",
    "com_y",
    "com_z",
    "scale",
    "opening",
)
MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".glb")
#: The thresholds over which recall is averaged (AR).
AR_THRESHOLDS = np.round(np.arange(0.05, 0.951, 0.05), 2)


@dataclass(frozen=True, eq=False)
class LabelledGrasp:
    """One row of a dataset.

    Attributes:
        object: the object's name.
        grasp: the grasp, object frame, metres.
        label: 1 held, 0 dropped, or a success rate in ``[0, 1]``.
        gravity: gravity in the object frame, m/s^2.
        force: closing force, N, or ``None`` for the gripper's.
        mu, mass, com: overrides of the object's values, or ``None``.
        row: the CSV row number (1 = the first grasp), for messages.
    """

    object: str
    grasp: ParallelJawGrasp
    label: float
    gravity: NDArray
    force: float | None = None
    mu: float | None = None
    mass: float | None = None
    com: NDArray | None = None
    row: int = 0
    approach: NDArray | None = None


@dataclass(frozen=True, eq=False)
class Dataset:
    """A labelled grasp dataset: objects, a gripper and grasps."""

    root: Path
    gripper: ParallelJawGripper
    objects: dict[str, GraspableObject]
    grasps: list[LabelledGrasp]

    @property
    def labels(self) -> NDArray:
        """``(n,)`` the labels."""
        return np.array([g.label for g in self.grasps], dtype=float)

    @property
    def object_names(self) -> NDArray:
        """``(n,)`` each grasp's object."""
        return np.array([g.object for g in self.grasps])


def _number(row: dict[str, str], key: str, where: str, default: float | None = None):
    text = (row.get(key) or "").strip()
    if not text:
        if default is None and key in REQUIRED:
            raise InvalidInputError(f"{where}: {key}: missing value")
        return default
    try:
        value = float(text)
    except ValueError:
        raise InvalidInputError(f"{where}: {key}: expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise InvalidInputError(f"{where}: {key}: must be finite, got {text!r}")
    return value


def _vector(row, prefix, where, default=None):
    vals = [_number(row, f"{prefix}_{c}", where, None) for c in "xyz"]
    if all(v is None for v in vals):
        return default
    if any(v is None for v in vals):
        raise InvalidInputError(f"{where}: {prefix}_x/y/z: give all three or none")
    return np.array(vals, dtype=float)


def _find_mesh(root: Path, name: str) -> Path:
    for folder in (root, root / "meshes"):
        for suffix in MESH_SUFFIXES:
            path = folder / f"{name}{suffix}"
            if path.is_file():
                return path
    raise InvalidInputError(
        f"{root / 'grasps.csv'}: object {name!r}: no mesh {name}.stl/.obj/.ply/.off/.glb in "
        f"{root} or {root / 'meshes'}"
    )


@contextmanager
def _csv_rows(root: Path) -> Iterator[tuple[Path, Iterator[tuple[int, dict[str, str]]]]]:
    """The CSV's path and its rows ``(number, row)``, numbered from 1, after the column
    checks; read as they are consumed."""
    csv_path = root / "grasps.csv"
    if not csv_path.is_file():
        raise InvalidInputError(f"dataset: no grasps.csv in {str(root)!r}")
    with csv_path.open(newline="") as f:
        reader = csv.DictReader(f)
        columns = [c.strip() for c in (reader.fieldnames or [])]
        missing = [c for c in REQUIRED if c not in columns]
        if missing:
            raise InvalidInputError(f"{csv_path}: missing column(s) {', '.join(missing)}")
        unknown = [c for c in columns if c not in REQUIRED + OPTIONAL]
        if unknown:
            raise InvalidInputError(
                f"{csv_path}: unknown column(s) {', '.join(unknown)}; known: "
                f"{', '.join(REQUIRED + OPTIONAL)}"
            )
        yield (
            csv_path,
            (
                (i, {k.strip(): v for k, v in r.items() if k is not None})
                for i, r in enumerate(reader, 1)
            ),
        )


def _row_scale(r: dict[str, str], where: str, scales: dict[str, float]) -> str:
    """Check a row's object and scale against the earlier rows'; its object's name."""
    name = (r.get("object") or "").strip()
    if not name:
        raise InvalidInputError(f"{where}: object: missing value")
    s = _number(r, "scale", where, 1.0)
    if scales.setdefault(name, s) != s:
        raise InvalidInputError(
            f"{where}: scale: object {name!r} has scale {scales[name]} in an earlier row, {s} here"
        )
    return name


def _parse_row(r: dict[str, str], i: int, where: str, scale: float) -> LabelledGrasp:
    """One CSV row as a labelled grasp (the message of a bad value names row and column)."""
    name = r["object"].strip()
    try:
        center = _vector(r, "center", where) * scale
        g = _vector(r, "gravity", where, np.array([0.0, 0.0, -1.0]))
        if not np.linalg.norm(g) > 0:
            raise InvalidInputError(f"{where}: gravity_x/y/z: must not be zero")
        label = _number(r, "label", where)
        if not 0.0 <= label <= 1.0:
            raise InvalidInputError(f"{where}: label: must be in [0, 1], got {label}")
        approach = _vector(r, "approach", where)
        opening = _number(r, "opening", where, None)
        if opening is not None and not opening > 0:
            raise InvalidInputError(f"{where}: opening: must be > 0, got {opening}")
        grasp = ParallelJawGrasp(center, _vector(r, "axis", where), approach, opening)
        return LabelledGrasp(
            object=name,
            grasp=grasp,
            label=label,
            gravity=STANDARD_GRAVITY * g / np.linalg.norm(g),
            force=_number(r, "force", where, None),
            mu=_number(r, "mu", where, None),
            mass=_number(r, "mass", where, None),
            com=_vector(r, "com", where),
            row=i,
            approach=approach,
        )
    except InvalidInputError as exc:
        msg = str(exc)
        raise InvalidInputError(msg if msg.startswith(where) else f"{where}: {msg}") from None


def _load_objects(root: Path, scales: dict[str, float]) -> dict[str, GraspableObject]:
    objects = {}
    for name, scale in scales.items():
        mesh = _find_mesh(root, name)
        try:
            objects[name] = load_object(mesh, scale=scale, mu=DEFAULT_MU)
        except WrenchSpaceError as exc:
            raise InvalidInputError(f"{mesh}: {exc}") from None
    return objects


def _gripper(root: Path) -> ParallelJawGripper:
    return read_gripper(root / "gripper.json") if (root / "gripper.json").is_file() else YUMI


def read_dataset(path: str | Path) -> Dataset:
    """Read a dataset directory (format in the module docstring).

    Raises:
        InvalidInputError: a missing file or column, an unknown object, a bad value (the
            message names the row and the column), or a mesh that does not load.
    """
    root = Path(path)
    gripper = _gripper(root)
    with _csv_rows(root) as (csv_path, reader):
        rows = list(reader)
    if not rows:
        raise InvalidInputError(f"{csv_path}: no grasps")
    scales: dict[str, float] = {}
    for i, r in rows:
        _row_scale(r, f"{csv_path} row {i}", scales)
    objects = _load_objects(root, scales)
    grasps = [
        _parse_row(r, i, f"{csv_path} row {i}", scales[r["object"].strip()]) for i, r in rows
    ]
    for lg in grasps:
        _check_opening(lg, gripper, f"{csv_path} row {lg.row}")
    return Dataset(root, gripper, objects, grasps)


def _check_opening(lg: LabelledGrasp, gripper: ParallelJawGripper, where: str) -> None:
    """A row's opening must fit the dataset's gripper."""
    opening = lg.grasp.opening
    if opening is not None and opening > gripper.max_opening * (1 + 1e-12):
        raise InvalidInputError(
            f"{where}: opening: must be <= the gripper's max_opening "
            f"({gripper.max_opening:g} m), got {opening:g}"
        )


@dataclass(frozen=True, eq=False)
class DatasetIndex:
    """A dataset read without keeping its grasps (:func:`scan_dataset`), for runs over
    datasets larger than memory.

    Attributes:
        root: the directory.
        gripper: its gripper.
        objects: name -> object (meshes loaded).
        scales: name -> the mesh scale of its rows.
        n: number of grasps.
        runs: ``(object, start, stop)`` for each run of consecutive rows on one object
            (0-based, ``stop`` excluded), in file order.
    """

    root: Path
    gripper: ParallelJawGripper
    objects: dict[str, GraspableObject]
    scales: dict[str, float]
    n: int
    runs: list[tuple[str, int, int]]

    def grasps(self, start: int = 0) -> Iterator[LabelledGrasp]:
        """The grasps from index ``start`` on, parsed as they are read."""
        with _csv_rows(self.root) as (csv_path, reader):
            for i, r in itertools.islice(reader, start, None):
                yield _parse_row(r, i, f"{csv_path} row {i}", self.scales[r["object"].strip()])


def scan_dataset(path: str | Path) -> DatasetIndex:
    """Check every row of a dataset (as :func:`read_dataset`) in one streaming pass, load
    its objects and gripper, and index its runs of rows per object; memory does not grow
    with the number of grasps."""
    root = Path(path)
    gripper = _gripper(root)
    scales: dict[str, float] = {}
    runs: list[tuple[str, int, int]] = []
    n = 0
    with _csv_rows(root) as (csv_path, reader):
        for i, r in reader:
            where = f"{csv_path} row {i}"
            name = _row_scale(r, where, scales)
            _check_opening(_parse_row(r, i, where, scales[name]), gripper, where)
            if runs and runs[-1][0] == name:
                runs[-1] = (name, runs[-1][1], i)
            else:
                runs.append((name, i - 1, i))
            n = i
    if n == 0:
        raise InvalidInputError(f"{csv_path}: no grasps")
    return DatasetIndex(root, gripper, _load_objects(root, scales), scales, n, runs)


def write_dataset(
    path: str | Path,
    objects: dict[str, GraspableObject],
    grasps: Sequence[LabelledGrasp],
    gripper: ParallelJawGripper = YUMI,
) -> Path:
    """Write a dataset directory: ``NAME.stl`` per object (metres, so ``scale`` is 1),
    ``gripper.json`` and ``grasps.csv``."""
    import json

    root = Path(path)
    root.mkdir(parents=True, exist_ok=True)
    for name, obj in objects.items():
        obj.mesh.export(root / f"{name}.stl")
    (root / "gripper.json").write_text(json.dumps(gripper.to_dict(), indent=2))
    columns = [*REQUIRED, "approach_x", "approach_y", "approach_z"]
    columns += ["gravity_x", "gravity_y", "gravity_z", "force", "mu", "mass", "opening"]
    with (root / "grasps.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for lg in grasps:
            g = lg.grasp
            gdir = lg.gravity / np.linalg.norm(lg.gravity)
            opt = [lg.force, lg.mu, lg.mass, g.opening]
            w.writerow(
                [lg.object, *g.center, *g.axis, lg.label, *g.approach, *gdir]
                + ["" if v is None else v for v in opt]
            )
    return root


# ------------------------------------------------------------------ predictions


#: What a prediction scores a grasp by: its reliability (the fraction of samples that
#: hold, the 6DFC paper's ``Q``) or its mean load margin (capped at
#: :data:`~wrenchspace.quality.LOAD_MARGIN_CAP`; 1 means the grasp holds its load exactly).
SCORES = ("reliability", "margin")


def score_thresholds(score: str) -> tuple[float, NDArray]:
    """The decision threshold and the AR thresholds of a :data:`SCORES` kind: a
    reliability holds at ``>= 0.5`` (AR over 0.05, ..., 0.95), a load margin at ``>= 1``
    (AR over the same fractions of :data:`~wrenchspace.quality.LOAD_MARGIN_CAP`)."""
    from .quality import LOAD_MARGIN_CAP

    _validate.choice("score", score, SCORES)
    if score == "margin":
        return 1.0, LOAD_MARGIN_CAP * AR_THRESHOLDS
    return 0.5, AR_THRESHOLDS


def reliabilities(
    dataset: Dataset,
    models: Sequence[Any],
    *,
    robust: int = 10,
    uncertainty: Any = None,
    mu: float | None = None,
    gripper: ParallelJawGripper | None = None,
    rng: RNG = 0,
    patch_method: str = "clip",
    settle: str = "quasi-static",
    lift_accel: float = 0.0,
    criterion: Any = "resists",
) -> Iterator[Any]:
    """Each grasp's :class:`~wrenchspace.robust.Reliability` under ``models``, in row order
    (the arguments as for :func:`predict`)."""
    from .robust import DEFAULT_UNCERTAINTY, grasp_seed, reliability

    uncertainty = DEFAULT_UNCERTAINTY if uncertainty is None else uncertainty
    gripper = dataset.gripper if gripper is None else gripper
    seed = int(np.random.default_rng(rng).integers(2**62))
    for lg in dataset.grasps:
        obj = dataset.objects[lg.object]
        mu_i = lg.mu if lg.mu is not None else (mu if mu is not None else obj.mu)
        if lg.mass is not None or lg.com is not None or mu_i != obj.mu:
            obj = obj.replaced(mass=lg.mass, com=lg.com, mu=mu_i)
        yield reliability(
            obj,
            lg.grasp,
            gripper,
            list(models),
            uncertainty=uncertainty,
            n=robust,
            gravity=lg.gravity,
            lift_accel=lift_accel,
            force=lg.force,
            rng=grasp_seed(seed, lg.grasp, lg.object),
            patch_method=patch_method,
            settle=settle,
            criterion=criterion,
        )


def predict(
    dataset: Dataset,
    models: Sequence[Any],
    *,
    robust: int = 10,
    uncertainty: Any = None,
    mu: float | None = None,
    gripper: ParallelJawGripper | None = None,
    rng: RNG = 0,
    patch_method: str = "clip",
    settle: str = "quasi-static",
    lift_accel: float = 0.0,
    score: str = "reliability",
    progress: Callable[[int, int], None] | None = None,
    timings: dict[str, float] | None = None,
    criterion: Any = "resists",
) -> NDArray:
    """``(n_grasps, n_models)`` predicted scores of every grasp under every model
    (:func:`~wrenchspace.robust.reliability`: the jaws close and the object settles, unless
    ``settle="none"``; the load is the weight plus ``lift_accel`` along gravity).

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


def predict_suction(
    dataset: Dataset,
    metrics: Sequence[str],
    cup: Any = None,
    *,
    robust: int = 50,
    rng: RNG = 0,
    progress: Callable[[int, int], None] | None = None,
) -> NDArray:
    """``(n_grasps, n_metrics)`` suction metrics (``pc3d``, ``ss``, ``wr``, ``rwr``) of every
    row, read as a suction grasp: ``center`` is the target point and ``approach`` the
    approach direction (default: the inward normal of the nearest face). ``mass`` and
    ``mu`` columns override the object's; RWR samples are seeded per row."""
    from .grasps import SuctionGrasp
    from .grippers import BELLOWS_20MM
    from .suction import SuctionUncertainty, nearest_surface_normal, suction_metrics

    cup = BELLOWS_20MM if cup is None else cup
    seed = int(np.random.default_rng(rng).integers(2**62))
    out = np.zeros((len(dataset.grasps), len(metrics)))
    for i, lg in enumerate(dataset.grasps):
        obj = dataset.objects[lg.object]
        if lg.mass is not None or lg.com is not None or lg.mu is not None:
            obj = obj.replaced(mass=lg.mass, com=lg.com, mu=lg.mu)
        point = lg.grasp.center
        approach = (
            lg.approach if lg.approach is not None else nearest_surface_normal(obj, point)[1]
        )
        try:
            m = suction_metrics(
                obj,
                SuctionGrasp(point, approach),
                cup,
                metrics=tuple(metrics),
                gravity=lg.gravity,
                n=robust,
                uncertainty=SuctionUncertainty(mass=obj.mass),
                rng=[seed, lg.row],
            )
            out[i] = [m[k] for k in metrics]
        except WrenchSpaceError as exc:
            if type(exc).__name__ != "NoContactError":
                raise
            out[i] = 0.0  # the line of approach misses the object
        if progress is not None:
            progress(i + 1, len(dataset.grasps))
    return out


def write_predictions(
    path: str | Path,
    rows: Iterable[tuple[LabelledGrasp, Sequence[float]]],
    names: Sequence[str],
) -> Path:
    """The predictions CSV (the one writer of it: ``evaluate --predictions``, ``label``'s
    ``predictions.csv`` and ``export``): one row per grasp, its row number, object, label
    and score per model (``q_<name>``; ``nan`` where there is none). ``rows``: ``(grasp,
    scores)`` pairs, e.g. ``zip(dataset.grasps, scores)``; streamed, not kept."""
    path = Path(path)
    try:
        with path.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["row", "object", "label", *(f"q_{n}" for n in names)])
            for lg, q in rows:
                w.writerow([lg.row, lg.object, lg.label, *(f"{v:.6g}" for v in q)])
    except OSError as exc:
        raise InvalidInputError(f"predictions: cannot write {str(path)!r} ({exc})") from None
    return path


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
    """Metrics of each model's scores (``(n, n_models)``) against ``labels`` (``(n,)``);
    ``objects`` (``(n,)``) groups the grasps for the per-object averages. ``threshold``
    is where a score predicts "holds" (0.5 for reliabilities, 1 for load margins, see
    :data:`SCORES`); AR averages the recall over ``ar_thresholds`` (reliabilities:
    :data:`AR_THRESHOLDS`; margins: :func:`score_thresholds`).

    Returns:
        model name -> ``{"mAP", "mAR", "AP", "AR" (per object), "precision", "recall",
        "accuracy", "roc_auc", "spearman", "success_curve", "threshold", "n"}``.
    """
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
) -> dict[tuple, NDArray]:
    """Predictions of one model for each ``(mu, modulus, sigma_r)`` of ``grid``
    (:func:`predict`'s other arguments)."""
    from .robust import DEFAULT_UNCERTAINTY

    out = {}
    for k, (mu, modulus, sigma_r) in enumerate(grid):
        gripper = dataset.gripper if modulus is None else replace(dataset.gripper, modulus=modulus)
        u = (
            DEFAULT_UNCERTAINTY
            if sigma_r is None
            else replace(DEFAULT_UNCERTAINTY, sigma_r=sigma_r)
        )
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
        )[:, 0]
        if progress is not None:
            progress(k + 1, len(grid))
    return out
