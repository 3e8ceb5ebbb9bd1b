"""Labelling a dataset in chunks (:func:`label_dataset`; see :mod:`wrenchspace.engine`)."""

from __future__ import annotations

import itertools
import os
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import _validate
from ..contacts.area import AREA_MODELS
from ..criteria import get_criterion
from ..errors import InvalidInputError, WrenchSpaceError
from ..io.dataset import write_predictions
from .executors import WORKER_CACHE, check_engine, limit_threads, run_dask, run_local
from .store import ResultsStore, dataset_checksum, prediction_rows

__all__ = ["CHUNK_SIZE", "JAW_MODELS", "LabelResult", "label_dataset", "run_predictions"]

#: The parallel-jaw models by name: the contact-model registry's names.
JAW_MODELS = tuple(AREA_MODELS)
#: The default (largest automatic) chunk: Dask costs ~2 ms a task, a 6DFC grasp ~40 ms.
CHUNK_SIZE = 100


def _run_chunk(
    key: str, start: int, grasps: list[Any], params: dict[str, Any]
) -> tuple[int, np.ndarray, float, dict[str, float]]:
    """Predict one chunk (runs in a worker): its first row, ``(len(grasps), n_columns)``
    scores, seconds, and seconds per part."""
    from ..evaluation import predict
    from ..io.dataset import Dataset

    limit_threads()
    begin = time.perf_counter()
    try:
        root, gripper, objects = WORKER_CACHE[key]
    except KeyError:
        raise WrenchSpaceError(f"worker has no data for run {key!r}") from None
    sub = Dataset(root, gripper, objects, grasps)
    timings: dict[str, float] = {}
    model, columns = run_predictions(params, gripper)
    q = np.column_stack(
        [
            predict(sub, models, gripper=model, rng=params["seed"], timings=timings, **options)
            for models, options in columns
        ]
    )
    return start, q, time.perf_counter() - begin, timings


def run_predictions(
    params: dict[str, Any], gripper: Any
) -> tuple[Any, list[tuple[list, dict[str, Any]]]]:
    """A stored run's grasp model (:mod:`wrenchspace.grasp_models`: the dataset's
    ``gripper`` with the run's closing options, or the run's suction cup) and the
    :func:`~wrenchspace.evaluation.predict` calls (contact models, options) that give its
    columns: all jaw models in one call, or one call per suction metric
    (:func:`~wrenchspace.suction.metric_columns`)."""
    from ..grasp_models import grasp_model

    if params["gripper"] == "suction":
        from ..grippers import SuctionCup
        from ..suction import metric_columns

        cup = grasp_model(SuctionCup(**params["cup"]))
        columns = metric_columns(params["models"], params["robust"])
        return cup, [(m, {**o, "mass": params.get("mass")}) for m, o in columns]
    from ..contacts.area import Reach, area_model
    from ..robust import Uncertainty

    jaws = grasp_model(
        gripper, settle=params.get("settle", "none"), patch_method=params.get("patch", "clip")
    )
    models = [
        Reach(k=params["reach_k"]) if m == "reach" else area_model(m) for m in params["models"]
    ]
    options = {
        "robust": params["robust"],
        "uncertainty": Uncertainty(
            sigma_r=params["sigma_r"], sigma_rotation=params.get("sigma_rot")
        ),
        "lift_accel": params["lift_accel"],
        "score": params["score"],
        "criterion": params.get("criterion", "resists"),
        "mass": params.get("mass"),
    }
    return jaws, [(models, options)]


@dataclass(frozen=True)
class LabelResult:
    """Summary of a labelling run.

    Attributes:
        folder: the results folder.
        grasps: grasps in the dataset.
        computed: grasps computed by this run.
        skipped: grasps already in the store (resumed).
        chunks: chunks computed by this run.
        seconds: wall-clock seconds of this run.
        engine, workers: where it ran.
    """

    folder: Path
    grasps: int
    computed: int
    skipped: int
    chunks: int
    seconds: float
    engine: str
    workers: int

    @property
    def grasps_per_second(self) -> float:
        return self.computed / max(self.seconds, 1e-9)


def _ranges(runs: Sequence[tuple[str, int, int]], done: np.ndarray, size: int):
    """``(start, stop)`` ranges of at most ``size`` rows not yet done, each within one run of
    rows on one object, in file order."""
    for _, a, b in runs:
        todo = np.flatnonzero(~done[a:b]) + a
        if len(todo) == 0:
            continue
        breaks = np.flatnonzero(np.diff(todo) != 1) + 1
        for seg in np.split(todo, breaks):
            for i in range(0, len(seg), size):
                yield int(seg[i]), int(seg[min(i + size, len(seg)) - 1]) + 1


def _label_tasks(
    index: Any, ranges: Iterable[tuple[int, int]], first: int, key: str, params: dict
) -> Iterator[tuple[int, tuple]]:
    """The chunks' tasks, their grasps read from the CSV in one pass as they are needed."""
    grasps = index.grasps()
    pos = 0
    for k, (a, b) in enumerate(ranges, first):
        if a > pos:
            next(itertools.islice(grasps, a - pos - 1, None), None)  # skip finished rows
        yield k, (key, a, list(itertools.islice(grasps, b - a)), params)
        pos = b


def label_dataset(
    dataset: str | Path,
    out: str | Path,
    *,
    models: Sequence[str] = ("6dfc",),
    robust: int = 10,
    sigma_r: float = 0.003,
    seed: int = 0,
    reach_k: int | None = None,
    patch: str = "clip",
    settle: str = "quasi-static",
    lift_accel: float = 0.0,
    score: str = "reliability",
    criterion: str = "resists",
    cup: Any = None,
    mass: float | None = None,
    sigma_rot: float | None = None,
    engine: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    chunk_size: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    retries: int = 2,
) -> LabelResult:
    """Label a dataset (see the module docstring); results go to ``out/results.sqlite``
    and, at the end, ``out/predictions.csv``.

    Args:
        models: parallel-jaw models (``point``, ``reach``, ``mfe``, ``6dfc``) or suction
            metrics (``pc3d``, ``ss``, ``wr``, ``rwr``: :data:`~wrenchspace.suction.METRICS`;
            rows read as suction grasps, see :func:`~wrenchspace.evaluation.predict`), not
            both.
        robust: Monte Carlo samples per grasp (RWR samples for suction).
        settle: as for :func:`~wrenchspace.evaluation.predict` (parallel jaws).
        lift_accel: as for :func:`~wrenchspace.evaluation.predict` (parallel jaws).
        score: as for :func:`~wrenchspace.evaluation.predict` (parallel jaws): what the
            store holds per grasp and model.
        criterion: the success criterion by name (:mod:`wrenchspace.criteria`; parallel
            jaws); registered in the workers too (a local pool's workers are given
            this process's registrations; Dask workers must import the module that
            registers it).
        sigma_rot: the grasp's rotation-vector deviation per axis, radians, apart from
            ``sigma_r`` (default ``10 rad/m * sigma_r``; parallel jaws).
        mass: the mass (kg) every grasp holds, in place of the rows' and the objects'
            (the Dex-Net 3.0 supplement's RWR: 1 kg; :func:`~wrenchspace.evaluation.
            predict`).
        cup: the :class:`~wrenchspace.grippers.SuctionCup` (suction only; default
            :data:`~wrenchspace.grippers.BELLOWS_20MM`).
        chunk_size: grasps per chunk; ``None``: up to :data:`CHUNK_SIZE`, smaller when
            the grasps left would otherwise give fewer than four chunks per worker.
        progress: called with (grasps done, grasps in the dataset) as chunks finish.
        retries: how many times a chunk whose worker died is retried.

    Raises:
        InvalidInputError: a bad dataset or parameter, parameters that differ from a stored
            run, or a results folder that is not a wrenchspace store.
        WrenchSpaceError: a chunk failed ``retries`` times.
    """
    check_engine(engine, scheduler)
    if chunk_size is not None:
        chunk_size = _validate.integer("chunk_size", chunk_size, minimum=1)
    retries = _validate.integer("retries", retries, minimum=0)
    if workers is not None:
        workers = _validate.integer("workers", workers, minimum=1)
    models = list(models)
    index, params = _label_parameters(
        dataset, models, robust, sigma_r, seed, reach_k, patch, settle, lift_accel, score,
        criterion, cup, mass, sigma_rot,
    )  # fmt: skip
    n, root = index.n, params["dataset"]
    store = ResultsStore(out)
    start = time.perf_counter()
    try:
        store.lock()
        store.check_parameters(params)
        done = store.done_mask(n)
        skipped = int(done.sum())
        workers = workers or os.cpu_count() or 1
        size = chunk_size or max(1, min(CHUNK_SIZE, -(-(n - skipped) // (4 * workers))))
        ranges = list(_ranges(index.runs, done, size))
        finished = skipped

        def started() -> None:  # the bar appears once the workers are reached
            if progress is not None:
                progress(finished, n)

        key = f"{root}#{os.getpid()}-{time.time_ns()}"
        tasks = _label_tasks(index, ranges, store.next_chunk(), key, params)
        shared = (key, (index.root, index.gripper, index.objects))
        runner = run_local if engine == "local" else run_dask
        for k, (first_row, q, seconds, timings) in runner(
            _run_chunk, tasks, workers, scheduler, retries, shared, started
        ):
            store.commit(k, first_row, models, q, seconds, timings)
            finished += len(q)
            if progress is not None:
                progress(finished, n)
        store.check_complete(n, "grasps", "rows")
        rows = prediction_rows(store, index, models)
        write_predictions(Path(out) / "predictions.csv", rows, models)
        return LabelResult(
            Path(out),
            n,
            n - skipped,
            skipped,
            len(ranges),
            time.perf_counter() - start,
            engine,
            workers,
        )
    except BaseException:
        store.forget_unused_parameters()
        raise
    finally:
        store.close()


def _label_parameters(
    dataset: str | Path,
    models: list[str],
    robust: int,
    sigma_r: float,
    seed: int,
    reach_k: int | None,
    patch: str,
    settle: str,
    lift_accel: float,
    score: str,
    criterion: str,
    cup: Any,
    mass: float | None,
    sigma_rot: float | None,
) -> tuple[Any, dict[str, Any]]:
    """The dataset's index (every row checked, none kept) and the run's parameters, as
    stored with it (:func:`label_dataset`'s arguments, checked)."""
    from ..grippers import BELLOWS_20MM
    from ..io.dataset import scan_dataset
    from ..suction import METRICS

    _validate.choice("patch", patch, ("csg", "clip"))
    robust = _validate.integer("robust", robust, minimum=1)
    suction = bool(models) and all(m in METRICS for m in models)
    jaw_models = tuple(AREA_MODELS)  # at call time: models may be registered later
    known = METRICS if suction else jaw_models
    if not models or any(m not in known for m in models) or len(set(models)) < len(models):
        raise InvalidInputError(
            f"models: expected distinct names from {', '.join(jaw_models)} (parallel jaws) "
            f"or from {', '.join(METRICS)} (suction), got {models}"
        )
    seed = _validate.integer("seed", seed, minimum=0)
    sigma_r = _validate.real("sigma_r", sigma_r, minimum=0.0)
    if reach_k is not None:
        reach_k = _validate.integer("reach_k", reach_k, minimum=1)
    root = str(Path(dataset).resolve())
    index = scan_dataset(root)  # checks every row before any work, keeping none
    params: dict[str, Any] = {
        "kind": "label",
        "dataset": root,
        "grasps": index.n,
        "gripper": "suction" if suction else "jaws",
        "models": models,
        "robust": robust,
        "seed": seed,
    }
    params["checksum"] = dataset_checksum(index)
    if mass is not None:  # only when given, so that runs stored without it still resume
        params["mass"] = _validate.real("mass", mass, minimum=0.0, strict=True)
    if sigma_rot is not None:
        params["sigma_rot"] = _validate.real("sigma_rot", sigma_rot, minimum=0.0)
    if suction:
        params["cup"] = (BELLOWS_20MM if cup is None else cup).to_dict()
    else:
        params.update(
            sigma_r=float(sigma_r),
            reach_k=None if reach_k is None else int(reach_k),
            patch=patch,
            settle=_validate.choice("settle", settle, ("quasi-static", "none")),
            lift_accel=_validate.real("lift_accel", lift_accel, minimum=0.0),
            score=_validate.choice("score", score, ("reliability", "margin")),
            criterion=get_criterion(criterion).name,
        )
    return index, params
