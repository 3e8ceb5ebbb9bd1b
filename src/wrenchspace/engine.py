"""Dataset-scale runs: one interface from a laptop to a cluster, with results that survive
crashes.

:func:`label_dataset` predicts the reliability of every grasp of a labelled dataset
(:mod:`wrenchspace.evaluation`) under one or more parallel-jaw models (``point``, ``reach``,
``mfe``, ``6dfc``) or suction metrics (``pc3d``, ``ss``, ``wr``, ``rwr``), in chunks;
:func:`plan_objects` plans grasps on many objects (:func:`~wrenchspace.planning.plan_grasps`),
one object a chunk. Both run on the same engines and store:

- **Streaming**: the dataset is checked row by row without keeping its grasps
  (:func:`~wrenchspace.evaluation.scan_dataset`); chunks are ranges of consecutive rows on
  one object (``chunk_size`` each), read from the CSV as they are submitted, and at most two
  chunks per worker are in flight, so memory does not grow with the dataset.
- **Engines**: ``"local"``, a process pool over the machine's cores (each worker limited to
  one BLAS thread), or ``"dask"``, Dask distributed: a ``LocalCluster`` or an existing
  scheduler by address. The objects (meshes) and the gripper go to every worker once (the
  local pool's initializer, a Dask worker plugin); a task carries only its grasps, so the
  workers need no shared file system.
- **Determinism**: every grasp's random stream comes from the run's seed and the grasp
  itself (:func:`~wrenchspace.evaluation.predict`), and every plan's from the seed and the
  object's name, so results are the same whatever the engine, the number of workers and the
  chunk size.
- **Results store**: an SQLite database in WAL mode, ``RESULTS/results.sqlite``. SQLite
  because one file holds the run's parameters, the finished chunks and the results, each
  chunk is committed in one transaction (a killed run loses at most the chunks in flight),
  and readers (``evaluate --results``, ``report``) can read while a run writes; Parquet
  files would need a rename per chunk and a separate manifest. Re-running the same command
  resumes with the grasps not yet done (whatever the chunk size); a resumed run with other
  parameters, or on an edited dataset (a checksum is stored), is refused; so are a file
  that is not a wrenchspace store, a damaged database, a store whose results do not match
  its finished chunks, and a non-empty folder without a store. A chunk whose worker dies is
  retried. :func:`export_results` writes CSV or Parquet.
"""

from __future__ import annotations

import itertools
import json
import os
import sqlite3
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__, _validate
from .errors import InvalidInputError, WrenchSpaceError

__all__ = [
    "LabelResult",
    "PlanRun",
    "ResultsStore",
    "StoredRun",
    "export_results",
    "label_dataset",
    "plan_objects",
    "read_plans",
    "read_results",
    "read_run",
]

_MAGIC = "wrenchspace-results-3"
_STORE = "results.sqlite"
#: Files a results folder may hold besides the store.
_OWN = {_STORE, _STORE + "-wal", _STORE + "-shm", "predictions.csv"}
_WORKER_CACHE: dict[str, Any] = {}

JAW_MODELS = ("point", "reach", "mfe", "6dfc", "6dfc-exact")
#: The default (largest automatic) chunk: Dask costs ~2 ms a task, a 6DFC grasp ~40 ms.
CHUNK_SIZE = 100


class ResultsStore:
    """The SQLite results store of a run (see the module docstring)."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.path = self.folder / _STORE
        existed = self.path.exists()
        if not existed and self.folder.is_dir():
            foreign = sorted(p.name for p in self.folder.iterdir() if p.name not in _OWN)
            if foreign:
                raise InvalidInputError(
                    f"results: {str(self.folder)!r} holds other files ({', '.join(foreign[:3])}"
                    f"{', ...' if len(foreign) > 3 else ''}) and no results store; "
                    "use a new or empty folder"
                )
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InvalidInputError(
                f"results: cannot create {str(self.folder)!r} ({exc})"
            ) from None
        try:
            self.db = sqlite3.connect(self.path)
            if existed:
                check = self.db.execute("PRAGMA quick_check").fetchone()[0]
                if check != "ok":
                    raise sqlite3.DatabaseError(f"damaged: {check}")
                rows = dict(self.db.execute("SELECT key, value FROM run").fetchall())
                if rows.get("magic") != _MAGIC:
                    raise sqlite3.DatabaseError("no wrenchspace marker")
            self.db.execute("PRAGMA journal_mode=WAL")
            if not existed:
                with self.db:
                    self.db.executescript(
                        """
                        CREATE TABLE run (key TEXT PRIMARY KEY, value TEXT);
                        CREATE TABLE chunks (chunk INTEGER PRIMARY KEY, start INTEGER,
                                             stop INTEGER, seconds REAL, timings TEXT);
                        CREATE TABLE results (row INTEGER, model TEXT, q REAL,
                                              PRIMARY KEY (row, model));
                        CREATE TABLE plans (item INTEGER PRIMARY KEY, object TEXT, plan TEXT);
                        """
                    )
                    self.db.execute("INSERT INTO run VALUES ('magic', ?)", (_MAGIC,))
        except sqlite3.DatabaseError as exc:
            raise InvalidInputError(
                f"results: {str(self.path)!r} is not a wrenchspace results store ({exc})"
            ) from None

    @property
    def parameters(self) -> dict[str, Any]:
        """The stored run parameters (empty before the first run)."""
        row = self.db.execute("SELECT value FROM run WHERE key = 'params'").fetchone()
        return json.loads(row[0]) if row else {}

    def check_parameters(self, params: dict[str, Any]) -> None:
        """Store the run's parameters, or check them against the stored ones."""
        stored = self.parameters
        if not stored:
            with self.db:
                self.db.execute(
                    "INSERT INTO run VALUES ('params', ?)", (json.dumps(params, sort_keys=True),)
                )
                self.db.execute("INSERT INTO run VALUES ('version', ?)", (__version__,))
            return
        if stored != json.loads(json.dumps(params)):
            diff = sorted(k for k in set(stored) | set(params) if stored.get(k) != params.get(k))
            raise InvalidInputError(
                f"results: {str(self.path)!r} holds a run with other parameters "
                f"({', '.join(diff)} differ); use another folder or the same parameters"
            )

    def done_mask(self, n: int) -> np.ndarray:
        """``(n,)`` which rows (items) the finished chunks hold; checks that the results
        (or plans) table holds exactly their results."""
        done = np.zeros(n, dtype=bool)
        total = 0
        for start, stop in self.db.execute("SELECT start, stop FROM chunks"):
            done[start:stop] = True
            total += stop - start
        params = self.parameters
        if params.get("kind") == "plan":
            count = self.db.execute("SELECT COUNT(*) FROM plans").fetchone()[0]
            expected, what = total, f"{count} plans for {total} finished objects"
        else:
            models = len(params.get("models", []))
            count = self.db.execute("SELECT COUNT(*) FROM results").fetchone()[0]
            expected = total * models
            what = f"{count} results for {total} finished grasps x {models} models"
        if count != expected or int(done.sum()) != total:
            raise InvalidInputError(
                f"results: {str(self.path)!r} is inconsistent: {what} (was it edited?)"
            )
        return done

    def next_chunk(self) -> int:
        return int(self.db.execute("SELECT COALESCE(MAX(chunk) + 1, 0) FROM chunks").fetchone()[0])

    def commit(
        self,
        chunk: int,
        start: int,
        names: Sequence[str],
        q: np.ndarray,
        seconds: float,
        timings: dict[str, float] | None = None,
    ) -> None:
        """Write one chunk's results (rows ``start ...``, ``q`` one row each) and mark it
        finished, in one transaction."""
        with self.db:
            self.db.executemany(
                "INSERT OR REPLACE INTO results VALUES (?, ?, ?)",
                [
                    (start + i, m, float(q[i, j]))
                    for i in range(len(q))
                    for j, m in enumerate(names)
                ],
            )
            self.db.execute(
                "INSERT INTO chunks VALUES (?, ?, ?, ?, ?)",
                (chunk, start, start + len(q), seconds, json.dumps(timings or {})),
            )

    def commit_plan(self, chunk: int, item: int, name: str, plan: dict, seconds: float) -> None:
        """Write one object's plan and mark its chunk finished, in one transaction."""
        with self.db:
            self.db.execute(
                "INSERT OR REPLACE INTO plans VALUES (?, ?, ?)", (item, name, json.dumps(plan))
            )
            self.db.execute(
                "INSERT INTO chunks VALUES (?, ?, ?, ?, ?)", (chunk, item, item + 1, seconds, "{}")
            )

    def plans(self) -> dict[str, dict[str, Any]]:
        """object name -> its plan (:meth:`~wrenchspace.planning.Plan.to_dict`)."""
        return {
            name: json.loads(text)
            for name, text in self.db.execute("SELECT object, plan FROM plans ORDER BY item")
        }

    def results(self) -> dict[str, dict[int, float]]:
        """model -> row -> reliability."""
        out: dict[str, dict[int, float]] = {}
        for row, model, q in self.db.execute("SELECT row, model, q FROM results"):
            out.setdefault(model, {})[row] = q
        return out

    def iter_results(self, names: Sequence[str]) -> Iterator[tuple[int, list[float]]]:
        """``(row, [q per model])`` in row order, for the rows with results."""
        index = {m: j for j, m in enumerate(names)}
        cursor = self.db.execute("SELECT row, model, q FROM results ORDER BY row")
        row, values = -1, [float("nan")] * len(names)
        for r, m, q in cursor:
            if r != row:
                if row >= 0:
                    yield row, values
                row, values = r, [float("nan")] * len(names)
            if m in index:
                values[index[m]] = q
        if row >= 0:
            yield row, values

    def timings(self) -> dict[str, float]:
        """Worker seconds summed over the finished chunks: ``"total"``, ``"patch"`` (shared
        by the parallel-jaw models) and one entry per model; and ``"grasps"``."""
        out = {"total": 0.0, "grasps": 0.0}
        query = "SELECT stop - start, seconds, timings FROM chunks"
        for count, seconds, text in self.db.execute(query):
            out["total"] += seconds
            out["grasps"] += count
            for k, v in json.loads(text or "{}").items():
                out[k] = out.get(k, 0.0) + v
        return out

    def close(self) -> None:
        self.db.close()


def read_results(folder: str | Path) -> tuple[dict[str, Any], dict[str, dict[int, float]]]:
    """The parameters and the results (model -> dataset index -> reliability) of a run."""
    store = _open_existing(folder)
    try:
        return store.parameters, store.results()
    finally:
        store.close()


@dataclass(frozen=True)
class StoredRun:
    """Everything a results store holds (:func:`read_run`).

    Attributes:
        params: the run's parameters.
        results: model -> dataset index -> reliability.
        timings: worker seconds (:meth:`ResultsStore.timings`).
        version: the wrenchspace version that started the run.
    """

    params: dict[str, Any]
    results: dict[str, dict[int, float]]
    timings: dict[str, float]
    version: str


def read_run(folder: str | Path) -> StoredRun:
    """The parameters, results, timings and code version of a stored run."""
    store = _open_existing(folder)
    try:
        row = store.db.execute("SELECT value FROM run WHERE key = 'version'").fetchone()
        return StoredRun(
            store.parameters, store.results(), store.timings(), row[0] if row else "unknown"
        )
    finally:
        store.close()


def _open_existing(folder: str | Path) -> ResultsStore:
    if not (Path(folder) / _STORE).is_file():
        raise InvalidInputError(f"results: no results store in {str(folder)!r}")
    return ResultsStore(folder)


def _prediction_rows(
    store: ResultsStore, index: Any, names: Sequence[str]
) -> Iterator[tuple[Any, list[float]]]:
    """``(grasp, [q per model])`` for every grasp of the dataset, in order (``nan`` where
    there is no result yet), streamed from the CSV and the store together."""
    results = store.iter_results(names)
    pending = next(results, None)
    for i, lg in enumerate(index.grasps()):
        if pending is not None and pending[0] == i:
            yield lg, pending[1]
            pending = next(results, None)
        else:
            yield lg, [float("nan")] * len(names)


def _write_csv(path: Path, rows: Iterator[tuple[Any, list[float]]], names: Sequence[str]):
    import csv

    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["row", "object", "label", *(f"q_{n}" for n in names)])
        for lg, q in rows:
            w.writerow([lg.row, lg.object, lg.label, *(f"{v:.6g}" for v in q)])


def _write_parquet(
    path: Path,
    rows: Iterator[tuple[Any, list[float]]],
    names: Sequence[str],
    meta: dict[str, Any],
    batch: int = 100_000,
) -> None:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        from .errors import MissingDependencyError

        raise MissingDependencyError(
            "Parquet export needs pyarrow: pip install 'wrenchspace[parquet]'"
        ) from None
    fields = [("row", pa.int64()), ("object", pa.string()), ("label", pa.float64())]
    schema = pa.schema(fields + [(f"q_{m}", pa.float64()) for m in names]).with_metadata(
        {"wrenchspace": json.dumps(meta)}
    )
    with pq.ParquetWriter(path, schema) as writer:
        while True:
            part = list(itertools.islice(rows, batch))
            if not part:
                break
            q = np.array([v for _, v in part], dtype=float).reshape(len(part), len(names))
            columns = [
                pa.array([lg.row for lg, _ in part], pa.int64()),
                pa.array([lg.object for lg, _ in part], pa.string()),
                pa.array([lg.label for lg, _ in part], pa.float64()),
            ] + [
                pa.array(q[:, j], pa.float64(), mask=np.isnan(q[:, j])) for j in range(len(names))
            ]
            writer.write_table(pa.Table.from_arrays(columns, schema=schema))


def export_results(folder: str | Path, path: str | Path) -> Path:
    """Write a stored labelling run's predictions, one row per grasp (``row, object,
    label`` and ``q_<model>`` per model), as CSV or, for a ``.parquet`` path, Parquet
    (needs pyarrow: extra ``parquet``), streamed. Grasps not yet labelled have ``nan`` (CSV)
    or null (Parquet) values."""
    from .evaluation import scan_dataset

    path = Path(path)
    fmt = path.suffix.lower()
    if fmt not in (".csv", ".parquet"):
        raise InvalidInputError(f"export: expected a .csv or .parquet file, got {str(path)!r}")
    store = _open_existing(folder)
    try:
        params = store.parameters
        if params.get("kind") != "label":
            raise InvalidInputError(f"results: {str(folder)!r} holds no labelling run")
        names = params["models"]
        index = scan_dataset(params["dataset"])
        rows = _prediction_rows(store, index, names)
        try:
            if fmt == ".csv":
                _write_csv(path, rows, names)
            else:
                _write_parquet(path, rows, names, {"version": __version__, "params": params})
        except OSError as exc:
            raise InvalidInputError(f"export: cannot write {str(path)!r} ({exc})") from None
    finally:
        store.close()
    return path


# ---------------------------------------------------------------------- workers


def _limit_threads() -> None:
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:  # pragma: no cover - threadpoolctl comes with scikit-learn
        pass


def _init_worker(key: str, shared: Any) -> None:
    """Keep a run's shared data (gripper and objects) in the worker process."""
    _WORKER_CACHE[key] = shared


def _run_chunk(
    key: str, start: int, grasps: list[Any], params: dict[str, Any]
) -> tuple[int, np.ndarray, float, dict[str, float]]:
    """Predict one chunk (runs in a worker): its first row, ``(len(grasps), n_models)``
    reliabilities, seconds, and seconds per part."""
    from .evaluation import Dataset, predict, predict_suction

    _limit_threads()
    begin = time.perf_counter()
    try:
        root, gripper, objects = _WORKER_CACHE[key]
    except KeyError:
        raise WrenchSpaceError(f"worker has no data for run {key!r}") from None
    sub = Dataset(root, gripper, objects, grasps)
    timings: dict[str, float] = {}
    if params["gripper"] == "suction":
        from .grippers import SuctionCup

        q = predict_suction(
            sub,
            params["models"],
            SuctionCup(**params["cup"]),
            robust=params["robust"],
            rng=params["seed"],
        )
    else:
        from .contacts.area import Reach, area_model
        from .robust import Uncertainty

        models = [
            Reach(k=params["reach_k"]) if m == "reach" else area_model(m) for m in params["models"]
        ]
        q = predict(
            sub,
            models,
            robust=params["robust"],
            uncertainty=Uncertainty(sigma_r=params["sigma_r"]),
            rng=params["seed"],
            patch_method=params["patch"],
            settle=params["settle"],
            lift_accel=params["lift_accel"],
            score=params["score"],
            timings=timings,
        )
    return start, q, time.perf_counter() - begin, timings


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


def _dataset_checksum(index: Any) -> str:
    """SHA-1 of the dataset's contents (grasps.csv, the gripper and the loaded objects), so
    that a run is not resumed on a dataset that was edited in between."""
    import hashlib

    h = hashlib.sha1()
    with (Path(index.root) / "grasps.csv").open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    h.update(json.dumps(index.gripper.to_dict(), sort_keys=True).encode())
    for name in sorted(index.objects):
        h.update(f"{name}:{_mesh_digest(index.objects[name])}".encode())
    return h.hexdigest()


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
    reach_k: int = 10,
    patch: str = "clip",
    settle: str = "quasi-static",
    lift_accel: float = 0.0,
    score: str = "reliability",
    cup: Any = None,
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
            metrics (``pc3d``, ``ss``, ``wr``, ``rwr``; rows read as suction grasps, see
            :func:`~wrenchspace.evaluation.predict_suction`), not both.
        robust: Monte Carlo samples per grasp (RWR samples for suction).
        settle: as for :func:`~wrenchspace.evaluation.predict` (parallel jaws).
        lift_accel: as for :func:`~wrenchspace.evaluation.predict` (parallel jaws).
        score: as for :func:`~wrenchspace.evaluation.predict` (parallel jaws): what the
            store holds per grasp and model.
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
    from .evaluation import scan_dataset
    from .grippers import BELLOWS_20MM
    from .suction import METRICS

    _validate.choice("engine", engine, ("local", "dask"))
    _validate.choice("patch", patch, ("csg", "clip"))
    robust = _validate.integer("robust", robust, minimum=1)
    if chunk_size is not None:
        chunk_size = _validate.integer("chunk_size", chunk_size, minimum=1)
    retries = _validate.integer("retries", retries, minimum=0)
    models = list(models)
    suction = bool(models) and all(m in METRICS for m in models)
    known = METRICS if suction else JAW_MODELS
    if not models or any(m not in known for m in models) or len(set(models)) < len(models):
        raise InvalidInputError(
            f"models: expected distinct names from {', '.join(JAW_MODELS)} (parallel jaws) "
            f"or from {', '.join(METRICS)} (suction), got {models}"
        )
    if workers is not None:
        workers = _validate.integer("workers", workers, minimum=1)
    root = str(Path(dataset).resolve())
    index = scan_dataset(root)  # checks every row before any work, keeping none
    n = index.n
    params: dict[str, Any] = {
        "kind": "label",
        "dataset": root,
        "grasps": n,
        "gripper": "suction" if suction else "jaws",
        "models": models,
        "robust": robust,
        "seed": int(seed),
    }
    params["checksum"] = _dataset_checksum(index)
    if suction:
        params["cup"] = (BELLOWS_20MM if cup is None else cup).to_dict()
    else:
        params.update(
            sigma_r=float(sigma_r),
            reach_k=int(reach_k),
            patch=patch,
            settle=_validate.choice("settle", settle, ("quasi-static", "none")),
            lift_accel=_validate.real("lift_accel", lift_accel, minimum=0.0),
            score=_validate.choice("score", score, ("reliability", "margin")),
        )
    store = ResultsStore(out)
    start = time.perf_counter()
    try:
        store.check_parameters(params)
        done = store.done_mask(n)
        skipped = int(done.sum())
        workers = workers or os.cpu_count() or 1
        size = chunk_size or max(1, min(CHUNK_SIZE, -(-(n - skipped) // (4 * workers))))
        ranges = list(_ranges(index.runs, done, size))
        finished = skipped
        if progress is not None:
            progress(finished, n)
        key = f"{root}#{os.getpid()}-{time.time_ns()}"
        tasks = _label_tasks(index, ranges, store.next_chunk(), key, params)
        shared = (key, (index.root, index.gripper, index.objects))
        runner = _run_local if engine == "local" else _run_dask
        for k, (first_row, q, seconds, timings) in runner(
            _run_chunk, tasks, workers, scheduler, retries, shared
        ):
            store.commit(k, first_row, models, q, seconds, timings)
            finished += len(q)
            if progress is not None:
                progress(finished, n)
        try:
            _write_csv(
                Path(out) / "predictions.csv", _prediction_rows(store, index, models), models
            )
        except OSError as exc:
            raise InvalidInputError(f"results: cannot write predictions.csv ({exc})") from None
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
    finally:
        store.close()


def _run_local(
    fn: Callable[..., Any],
    tasks: Iterable[tuple[int, tuple]],
    workers: int,
    scheduler: str | None,
    retries: int,
    shared: tuple[str, Any] | None = None,
) -> Iterator[tuple[int, Any]]:
    """``fn(*args)`` for every ``(k, args)`` of ``tasks`` (consumed lazily) on a local
    process pool, at most two per worker in flight, yielding ``(k, result)`` as they finish.
    ``shared = (key, data)`` goes to each worker process once, at its start. A pool broken by
    a dead worker is rebuilt and its unfinished chunks resubmitted (``retries`` times each).
    """
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    source = iter(tasks)
    retry: list[tuple[int, tuple]] = []
    attempts: dict[int, int] = {}
    init: dict[str, Any] = {"initializer": _init_worker, "initargs": shared} if shared else {}
    exhausted = False
    while True:
        with ProcessPoolExecutor(max_workers=workers, **init) as pool:
            running: dict[Any, tuple[int, tuple]] = {}
            try:
                while True:
                    while len(running) < 2 * workers:
                        task = retry.pop(0) if retry else None
                        if task is None and not exhausted:
                            task = next(source, None)
                            exhausted = task is None
                        if task is None:
                            break
                        running[pool.submit(fn, *task[1])] = task
                    if not running:
                        return
                    finished, _ = wait(running, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        result = fut.result()  # may raise BrokenProcessPool
                        yield running.pop(fut)[0], result
            except BrokenProcessPool:
                lost = sorted(running.values(), key=lambda t: t[0])
                for k, _ in lost:
                    attempts[k] = attempts.get(k, 0) + 1
                    if attempts[k] > retries:
                        raise WrenchSpaceError(
                            f"chunk {k}: its worker died {attempts[k]} times"
                        ) from None
                retry = lost + retry


#: Dask settings of the LocalCluster that ``engine="dask"`` starts (give them to the workers
#: of an existing cluster too). Dask's default ``MALLOC_TRIM_THRESHOLD_=65536`` for worker
#: processes turns off glibc's adaptive mmap threshold, and its statistical profiler samples
#: the task thread every 10 ms; with both, the many small arrays of the contact models and
#: QPs made 6DFC labelling ~20 % slower than on the local pool (benchmarks/README.md). The
#: slower ticks and monitors take a few more per cent of wake-ups off the compute thread.
LOCAL_CLUSTER_CONFIG = {
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "500ms",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def _shared_plugin(key: str, data: Any) -> Any:
    """A Dask worker plugin that keeps a run's shared data in the worker's cache (set up on
    every worker, including those that join or restart later; removed at the end)."""
    from distributed import WorkerPlugin

    class SharedData(WorkerPlugin):
        name = f"wrenchspace-{key}"

        def __init__(self) -> None:
            self.key, self.data = key, data

        # The class travels by value (cloudpickle), so it reaches the cache via the module.
        def setup(self, worker: Any) -> None:
            from wrenchspace import engine

            engine._WORKER_CACHE[self.key] = self.data

        def teardown(self, worker: Any) -> None:
            from wrenchspace import engine

            engine._WORKER_CACHE.pop(self.key, None)

    return SharedData()


def _run_dask(
    fn: Callable[..., Any],
    tasks: Iterable[tuple[int, tuple]],
    workers: int,
    scheduler: str | None,
    retries: int,
    shared: tuple[str, Any] | None = None,
) -> Iterator[tuple[int, Any]]:
    """``fn(*args)`` for every ``(k, args)`` of ``tasks`` (consumed lazily) on Dask
    distributed (a LocalCluster, or the scheduler at ``scheduler``), at most two per worker
    thread in flight, yielding ``(k, result)`` as they finish. ``shared = (key, data)`` goes
    to every worker once, in a worker plugin. Dask reruns a task whose worker died (up to
    its ``allowed-failures``)."""
    try:
        from distributed import Client, LocalCluster, as_completed
        from distributed.scheduler import KilledWorker
    except ImportError:
        from .errors import MissingDependencyError

        raise MissingDependencyError(
            "the dask engine needs Dask: pip install 'wrenchspace[distributed]'"
        ) from None
    cluster = None
    try:
        if scheduler:
            client = Client(scheduler, timeout=30)
        else:
            import dask

            with dask.config.set(LOCAL_CLUSTER_CONFIG):
                cluster = LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                )
            client = Client(cluster)
    except (OSError, TimeoutError) as exc:
        raise InvalidInputError(f"scheduler: cannot connect to {scheduler!r} ({exc})") from None
    try:
        slots = 2 * max(sum(client.nthreads().values()), 1)
        plugin = None
        if shared is not None:
            plugin = _shared_plugin(*shared)
            client.register_plugin(plugin)
        source = iter(tasks)
        running = as_completed(loop=client.loop)  # this client's loop, not the default one
        keys: dict[Any, int] = {}  # Dask's future keys

        def submit() -> bool:
            task = next(source, None)
            if task is None:
                return False
            fut = client.submit(fn, *task[1], retries=retries, pure=False)
            keys[fut.key] = task[0]
            running.add(fut)
            return True

        for _ in range(slots):
            if not submit():
                break
        for fut in running:
            k = keys.pop(fut.key)
            try:
                result = fut.result()
            except KilledWorker as exc:
                raise WrenchSpaceError(f"chunk {k}: its workers kept dying ({exc})") from None
            fut.release()
            yield k, result
            submit()
        if plugin is not None:
            client.unregister_worker_plugin(plugin.name)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# ---------------------------------------------------------------------- planning


def _plan_chunk(obj: Any, gripper: Any, params: dict[str, Any]) -> tuple[dict, float]:
    """Plan one object (runs in a worker): its plan as a dict, and seconds."""
    from .planning import object_seed, plan_grasps
    from .robust import Uncertainty

    _limit_threads()
    start = time.perf_counter()
    plan = plan_grasps(
        obj,
        gripper,
        list(params["models"]),
        poses=params["poses"],
        top=params["top"],
        candidates=params["candidates"],
        robust=params["robust"],
        uncertainty=Uncertainty(sigma_r=params["sigma_r"]),
        rng=object_seed(params["seed"], obj.name),
        patch_method=params["patch"],
        settle=params["settle"],
        lift_accel=params["lift_accel"],
    )
    return plan.to_dict(), time.perf_counter() - start


@dataclass(frozen=True)
class PlanRun:
    """Answer of :func:`plan_objects`.

    Attributes:
        folder: the results folder.
        plans: object name -> its plan (:meth:`~wrenchspace.planning.Plan.to_dict`), in the
            order the objects were given.
        computed: objects planned by this run.
        skipped: objects already in the store (resumed).
        seconds: wall-clock seconds of this run.
        engine, workers: where it ran.
    """

    folder: Path
    plans: dict[str, dict[str, Any]]
    computed: int
    skipped: int
    seconds: float
    engine: str
    workers: int


def _mesh_digest(obj: Any) -> str:
    import hashlib

    h = hashlib.sha1(np.ascontiguousarray(obj.mesh.vertices, dtype=float).tobytes())
    h.update(np.ascontiguousarray(obj.mesh.faces, dtype=np.int64).tobytes())
    h.update(np.array([obj.mass, *obj.com, obj.mu]).tobytes())
    return h.hexdigest()[:16]


def plan_objects(
    objects: Sequence[Any],
    out: str | Path,
    *,
    gripper: Any = None,
    models: Sequence[str] = ("6dfc",),
    poses: int = 3,
    top: int = 3,
    candidates: int = 200,
    robust: int = 10,
    sigma_r: float = 0.003,
    seed: int = 0,
    patch: str = "clip",
    settle: str = "quasi-static",
    lift_accel: float = 0.0,
    engine: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    retries: int = 2,
) -> PlanRun:
    """Plan parallel-jaw grasps on many objects (:func:`~wrenchspace.planning.plan_grasps`
    with the same settings for each), one object a chunk, on the engines and in the store
    of :func:`label_dataset`; plans go to ``out/results.sqlite`` (read them back with
    :func:`read_plans`). Each object's plan is seeded by ``seed`` and the object's name, so
    it is the same whatever the engine, the workers and the other objects.

    Args:
        objects: :class:`~wrenchspace.objects.GraspableObject` instances with distinct
            names.
        gripper: the :class:`~wrenchspace.grippers.ParallelJawGripper` (default YuMi-like).
        progress: called with (objects done, objects) as plans finish.

    Raises:
        InvalidInputError: bad settings, duplicate names, a store holding another run.
    """
    from .grippers import YUMI
    from .objects import GraspableObject

    _validate.choice("engine", engine, ("local", "dask"))
    _validate.choice("patch", patch, ("csg", "clip"))
    for name, value in (("poses", poses), ("top", top), ("candidates", candidates)):
        _validate.integer(name, value, minimum=1)
    robust = _validate.integer("robust", robust, minimum=1)
    retries = _validate.integer("retries", retries, minimum=0)
    models = list(models)
    if not models or any(m not in JAW_MODELS for m in models) or len(set(models)) < len(models):
        raise InvalidInputError(
            f"models: expected distinct names from {', '.join(JAW_MODELS)}, got {models}"
        )
    objects = list(objects)
    if not objects or not all(isinstance(o, GraspableObject) for o in objects):
        raise InvalidInputError("objects: expected one or more GraspableObject instances")
    names = [o.name for o in objects]
    if len(set(names)) < len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise InvalidInputError(f"objects: names must be distinct; repeated: {', '.join(dup)}")
    if workers is not None:
        workers = _validate.integer("workers", workers, minimum=1)
    gripper = YUMI if gripper is None else gripper
    params: dict[str, Any] = {
        "kind": "plan",
        "objects": [[o.name, _mesh_digest(o)] for o in objects],
        "gripper": gripper.to_dict(),
        "models": models,
        "poses": int(poses),
        "top": int(top),
        "candidates": int(candidates),
        "robust": robust,
        "sigma_r": float(sigma_r),
        "seed": int(seed),
        "patch": patch,
        "settle": _validate.choice("settle", settle, ("quasi-static", "none")),
        "lift_accel": _validate.real("lift_accel", lift_accel, minimum=0.0),
    }
    store = ResultsStore(out)
    start = time.perf_counter()
    try:
        store.check_parameters(params)
        done = store.done_mask(len(objects))
        first = store.next_chunk()
        todo = [i for i in range(len(objects)) if not done[i]]
        chunks = {first + j: i for j, i in enumerate(todo)}
        finished = int(done.sum())
        if progress is not None:
            progress(finished, len(objects))
        workers = workers or os.cpu_count() or 1
        tasks = ((k, (objects[i], gripper, params)) for k, i in chunks.items())
        runner = _run_local if engine == "local" else _run_dask
        for k, (plan, seconds) in runner(_plan_chunk, tasks, workers, scheduler, retries):
            store.commit_plan(k, chunks[k], names[chunks[k]], plan, seconds)
            finished += 1
            if progress is not None:
                progress(finished, len(objects))
        plans = store.plans()
        return PlanRun(
            Path(out),
            plans,
            len(todo),
            finished - len(todo),
            time.perf_counter() - start,
            engine,
            workers,
        )
    finally:
        store.close()


def read_plans(folder: str | Path) -> dict[str, dict[str, Any]]:
    """The plans of a stored :func:`plan_objects` run, object name -> plan."""
    store = _open_existing(folder)
    try:
        return store.plans()
    finally:
        store.close()
