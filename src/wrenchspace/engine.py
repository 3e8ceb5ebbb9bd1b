"""Dataset-scale runs: one interface from a laptop to a cluster, with results that survive
crashes.

:func:`label_dataset` predicts the reliability of every grasp of a labelled dataset
(:mod:`wrenchspace.evaluation`) under one or more parallel-jaw models (``point``, ``reach``,
``mfe``, ``6dfc``) or suction metrics (``pc3d``, ``ss``, ``wr``, ``rwr``), in chunks;
:func:`plan_objects` plans grasps on many objects (:func:`~wrenchspace.planning.plan_grasps`),
one object a chunk. Both run on the same engines and store:

- **Chunks** are ranges of one object's grasps (``chunk_size`` each), so a worker keeps
  working on the object whose solid and caches it has built.
- **Engines**: ``"local"``, a process pool over the machine's cores (each worker limited to
  one BLAS thread), or ``"dask"``, Dask distributed: a ``LocalCluster`` or an existing
  scheduler by address. Local workers read the dataset once and keep it; on Dask the
  dataset (meshes, gripper) goes to every worker once, in a worker plugin, so a task
  carries only its rows and the workers need no shared file system. At most two chunks
  per worker are in flight, so memory does not grow with the dataset.
- **Determinism**: every grasp's random stream comes from the run's seed and the grasp's
  row (:func:`~wrenchspace.evaluation.predict`), and every plan's from the seed and the
  object's name, so results are the same whatever the engine, the number of workers and the
  chunk size.
- **Results store**: an SQLite database in WAL mode, ``RESULTS/results.sqlite``. SQLite
  because one file holds the run's parameters, the finished chunks and the results, each
  chunk is committed in one transaction (a killed run loses at most the chunks in flight),
  and readers (``evaluate --results``, ``report``) can read while a run writes; Parquet
  files would need a rename per chunk and a separate manifest. Re-running the same command
  resumes with the grasps not yet done (whatever the chunk size); a resumed run with other
  parameters is refused; a file that is not a wrenchspace store, a damaged database, a
  store whose results do not match its finished chunks, and a non-empty folder without a
  store are refused. A chunk whose worker dies is retried. :func:`export_results` writes
  CSV or Parquet.
"""

from __future__ import annotations

import json
import os
import sqlite3
import time
from collections.abc import Callable, Iterator, Sequence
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

_MAGIC = "wrenchspace-results-2"
_STORE = "results.sqlite"
#: Files a results folder may hold besides the store.
_OWN = {_STORE, _STORE + "-wal", _STORE + "-shm", "predictions.csv"}
_WORKER_CACHE: dict[str, Any] = {}

JAW_MODELS = ("point", "reach", "mfe", "6dfc")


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
                    f"--out: {str(self.folder)!r} holds other files ({', '.join(foreign[:3])}"
                    f"{', ...' if len(foreign) > 3 else ''}) and no results store; "
                    "use a new or empty folder"
                )
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InvalidInputError(f"--out: cannot create {str(self.folder)!r} ({exc})") from None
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
                        CREATE TABLE chunks (chunk INTEGER PRIMARY KEY, rows TEXT,
                                             seconds REAL, timings TEXT);
                        CREATE TABLE results (row INTEGER, model TEXT, q REAL,
                                              PRIMARY KEY (row, model));
                        CREATE TABLE plans (item INTEGER PRIMARY KEY, object TEXT, plan TEXT);
                        """
                    )
                    self.db.execute("INSERT INTO run VALUES ('magic', ?)", (_MAGIC,))
        except sqlite3.DatabaseError as exc:
            raise InvalidInputError(
                f"--out: {str(self.path)!r} is not a wrenchspace results store ({exc})"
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
                f"--out: {str(self.path)!r} holds a run with other parameters "
                f"({', '.join(diff)} differ); use another folder or the same parameters"
            )

    def done_rows(self) -> set[int]:
        """The grasps (dataset indices) of the finished chunks; checks that the results
        table holds exactly their results."""
        rows: set[int] = set()
        for (text,) in self.db.execute("SELECT rows FROM chunks"):
            rows.update(json.loads(text))
        params = self.parameters
        if params.get("kind") == "plan":
            count = self.db.execute("SELECT COUNT(*) FROM plans").fetchone()[0]
            if count != len(rows):
                raise InvalidInputError(
                    f"--out: {str(self.path)!r} is inconsistent: {count} plans for "
                    f"{len(rows)} finished objects (was it edited?)"
                )
            return rows
        models = len(params.get("models", []))
        count = self.db.execute("SELECT COUNT(*) FROM results").fetchone()[0]
        if count != len(rows) * models:
            raise InvalidInputError(
                f"--out: {str(self.path)!r} is inconsistent: {count} results for "
                f"{len(rows)} finished grasps x {models} models (was it edited?)"
            )
        return rows

    def next_chunk(self) -> int:
        return int(self.db.execute("SELECT COALESCE(MAX(chunk) + 1, 0) FROM chunks").fetchone()[0])

    def commit(
        self,
        chunk: int,
        rows: Sequence[int],
        names: Sequence[str],
        q: np.ndarray,
        seconds: float,
        timings: dict[str, float] | None = None,
    ) -> None:
        """Write one chunk's results and mark it finished, in one transaction."""
        with self.db:
            self.db.executemany(
                "INSERT OR REPLACE INTO results VALUES (?, ?, ?)",
                [
                    (int(r), m, float(q[i, j]))
                    for i, r in enumerate(rows)
                    for j, m in enumerate(names)
                ],
            )
            self.db.execute(
                "INSERT INTO chunks VALUES (?, ?, ?, ?)",
                (chunk, json.dumps(list(map(int, rows))), seconds, json.dumps(timings or {})),
            )

    def commit_plan(self, chunk: int, item: int, name: str, plan: dict, seconds: float) -> None:
        """Write one object's plan and mark its chunk finished, in one transaction."""
        with self.db:
            self.db.execute(
                "INSERT OR REPLACE INTO plans VALUES (?, ?, ?)", (item, name, json.dumps(plan))
            )
            self.db.execute(
                "INSERT INTO chunks VALUES (?, ?, ?, ?)",
                (chunk, json.dumps([item]), seconds, "{}"),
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

    def timings(self) -> dict[str, float]:
        """Worker seconds summed over the finished chunks: ``"total"``, ``"patch"`` (shared
        by the parallel-jaw models) and one entry per model; and ``"grasps"``."""
        out = {"total": 0.0, "grasps": 0.0}
        for rows, seconds, text in self.db.execute("SELECT rows, seconds, timings FROM chunks"):
            out["total"] += seconds
            out["grasps"] += len(json.loads(rows))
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
        raise InvalidInputError(f"RESULTS: no results store in {str(folder)!r}")
    return ResultsStore(folder)


def export_results(folder: str | Path, path: str | Path) -> Path:
    """Write a stored run's predictions, one row per grasp (``row, object, label`` and
    ``q_<model>`` per model), as CSV or, for a ``.parquet`` path, Parquet (needs pyarrow:
    extra ``parquet``). Grasps not yet labelled have ``nan`` (CSV) or null (Parquet) values."""
    from .evaluation import read_dataset

    path = Path(path)
    fmt = path.suffix.lower()
    if fmt not in (".csv", ".parquet"):
        raise InvalidInputError(f"export: expected a .csv or .parquet file, got {str(path)!r}")
    params, stored = read_results(folder)
    if "dataset" not in params:
        raise InvalidInputError(f"RESULTS: {str(folder)!r} holds no run")
    ds = read_dataset(params["dataset"])
    names = params["models"]
    q = np.full((len(ds.grasps), len(names)), np.nan)
    for j, m in enumerate(names):
        for i, v in stored.get(m, {}).items():
            q[i, j] = v
    try:
        if fmt == ".csv":
            from .evaluation import write_predictions

            write_predictions(path, ds, names, q)
            return path
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            from .errors import MissingDependencyError

            raise MissingDependencyError(
                "Parquet export needs pyarrow: pip install 'wrenchspace[parquet]'"
            ) from None
        columns = {
            "row": pa.array([g.row for g in ds.grasps], pa.int64()),
            "object": pa.array([g.object for g in ds.grasps], pa.string()),
            "label": pa.array(ds.labels, pa.float64()),
        }
        for j, m in enumerate(names):
            columns[f"q_{m}"] = pa.array(q[:, j], pa.float64(), mask=np.isnan(q[:, j]))
        table = pa.table(columns).replace_schema_metadata(
            {"wrenchspace": json.dumps({"version": __version__, "params": params})}
        )
        pq.write_table(table, path)
    except OSError as exc:
        raise InvalidInputError(f"export: cannot write {str(path)!r} ({exc})") from None
    return path


# ---------------------------------------------------------------------- workers


def _limit_threads() -> None:
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:  # pragma: no cover - threadpoolctl comes with scikit-learn
        pass


def _load(source: str) -> Any:
    """The dataset: read once per worker process from its path (or put in the cache by the
    Dask worker plugin)."""
    from .evaluation import read_dataset

    ds = _WORKER_CACHE.get(source)
    if ds is None:
        ds = _WORKER_CACHE[source] = read_dataset(source)
    return ds


def _run_chunk(
    source: str, rows: list[int], params: dict[str, Any]
) -> tuple[list[int], np.ndarray, float, dict[str, float]]:
    """Predict one chunk of rows (runs in a worker): rows, ``(len(rows), n_models)``
    reliabilities, seconds, and seconds per part."""
    from .evaluation import Dataset, predict, predict_suction

    _limit_threads()
    start = time.perf_counter()
    ds = _load(source)
    sub = Dataset(ds.root, ds.gripper, ds.objects, [ds.grasps[i] for i in rows])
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
            timings=timings,
        )
    return rows, q, time.perf_counter() - start, timings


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


def _chunks(ds: Any, todo: Sequence[int], size: int, first: int) -> dict[int, list[int]]:
    """Ranges of at most ``size`` grasps of one object each, numbered from ``first``."""
    by_object: dict[str, list[int]] = {}
    for i in todo:
        by_object.setdefault(ds.grasps[i].object, []).append(i)
    out: dict[int, list[int]] = {}
    for rows in by_object.values():
        for a in range(0, len(rows), size):
            out[first + len(out)] = rows[a : a + size]
    return out


def label_dataset(
    dataset: str | Path,
    out: str | Path,
    *,
    models: Sequence[str] = ("6dfc",),
    robust: int = 10,
    sigma_r: float = 0.003,
    seed: int = 0,
    reach_k: int = 10,
    patch: str = "csg",
    cup: Any = None,
    engine: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    chunk_size: int = 100,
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
        cup: the :class:`~wrenchspace.grippers.SuctionCup` (suction only; default
            :data:`~wrenchspace.grippers.BELLOWS_20MM`).
        progress: called with (grasps done, grasps in the dataset) as chunks finish.
        retries: how many times a chunk whose worker died is retried.

    Raises:
        InvalidInputError: a bad dataset or parameter, parameters that differ from a stored
            run, or a results folder that is not a wrenchspace store.
        WrenchSpaceError: a chunk failed ``retries`` times.
    """
    from .evaluation import read_dataset, write_predictions
    from .grippers import BELLOWS_20MM
    from .suction import METRICS

    _validate.choice("engine", engine, ("local", "dask"))
    _validate.choice("patch", patch, ("csg", "clip"))
    robust = _validate.integer("robust", robust, minimum=1)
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
    ds = read_dataset(root)  # validates the dataset before any work
    n = len(ds.grasps)
    params: dict[str, Any] = {
        "kind": "label",
        "dataset": root,
        "grasps": n,
        "gripper": "suction" if suction else "jaws",
        "models": models,
        "robust": robust,
        "seed": int(seed),
    }
    if suction:
        params["cup"] = (BELLOWS_20MM if cup is None else cup).to_dict()
    else:
        params.update(sigma_r=float(sigma_r), reach_k=int(reach_k), patch=patch)
    store = ResultsStore(out)
    start = time.perf_counter()
    try:
        store.check_parameters(params)
        done = store.done_rows()
        todo = _chunks(ds, [i for i in range(n) if i not in done], chunk_size, store.next_chunk())
        finished = len(done)
        if progress is not None:
            progress(finished, n)
        workers = workers or os.cpu_count() or 1
        tasks = {k: (root, rows, params) for k, rows in todo.items()}
        plugin = (lambda: _dataset_plugin(root, ds)) if engine == "dask" else None
        runner = _run_local if engine == "local" else _run_dask
        for k, (rows, q, seconds, timings) in runner(
            _run_chunk, tasks, workers, scheduler, retries, plugin
        ):
            store.commit(k, rows, models, q, seconds, timings)
            finished += len(rows)
            if progress is not None:
                progress(finished, n)
        results = store.results()
        scores = np.array([[results[m][i] for m in models] for i in range(n)])
        write_predictions(Path(out) / "predictions.csv", ds, models, scores)
        return LabelResult(
            Path(out),
            n,
            n - len(done),
            len(done),
            len(todo),
            time.perf_counter() - start,
            engine,
            workers,
        )
    finally:
        store.close()


def _run_local(
    fn: Callable[..., Any],
    tasks: dict[int, tuple],
    workers: int,
    scheduler: str | None,
    retries: int,
    plugin: Callable[[], Any] | None = None,
) -> Iterator[tuple[int, Any]]:
    """``fn(*tasks[k])`` for every chunk ``k`` on a local process pool, at most two per
    worker in flight, yielding ``(k, result)`` as they finish; a pool broken by a dead worker
    is rebuilt and its unfinished chunks resubmitted (``retries`` times each)."""
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    queue = list(tasks)  # chunk ids, in order
    attempts = dict.fromkeys(queue, 0)
    while queue:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            running: dict[Any, int] = {}
            try:
                while queue or running:
                    while queue and len(running) < 2 * workers:
                        k = queue.pop(0)
                        running[pool.submit(fn, *tasks[k])] = k
                    finished, _ = wait(running, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        result = fut.result()  # may raise BrokenProcessPool
                        yield running.pop(fut), result
            except BrokenProcessPool:
                lost = sorted(running.values())
                for k in lost:
                    attempts[k] += 1
                    if attempts[k] > retries:
                        raise WrenchSpaceError(
                            f"chunk {k}: its worker died {attempts[k]} times"
                        ) from None
                queue = lost + queue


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


def _dataset_plugin(root: str, ds: Any) -> Any:
    """A Dask worker plugin that puts the dataset in the worker's cache under ``root``."""
    from distributed import WorkerPlugin

    class DatasetPlugin(WorkerPlugin):
        name = f"wrenchspace-dataset-{root}"

        def __init__(self, key: str, dataset: Any) -> None:
            self.key, self.dataset = key, dataset

        def setup(self, worker: Any) -> None:
            _WORKER_CACHE[self.key] = self.dataset

    return DatasetPlugin(root, ds)


def _run_dask(
    fn: Callable[..., Any],
    tasks: dict[int, tuple],
    workers: int,
    scheduler: str | None,
    retries: int,
    plugin: Callable[[], Any] | None = None,
) -> Iterator[tuple[int, Any]]:
    """``fn(*tasks[k])`` for every chunk ``k`` on Dask distributed (a LocalCluster, or the
    scheduler at ``scheduler``), at most two per worker thread in flight, yielding
    ``(k, result)`` as they finish. ``plugin()`` is a worker plugin registered first (the
    scheduler gives it to workers that join or restart later too). Dask reruns a task whose
    worker died (up to its ``allowed-failures``)."""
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
        raise InvalidInputError(f"--scheduler: cannot connect to {scheduler!r} ({exc})") from None
    try:
        slots = 2 * max(sum(client.nthreads().values()), 1)
        if plugin is not None:
            client.register_plugin(plugin())
        queue = list(tasks)
        running = as_completed(loop=client.loop)  # this client's loop, not the default one
        keys: dict[str, int] = {}

        def submit() -> None:
            k = queue.pop(0)
            fut = client.submit(fn, *tasks[k], retries=retries, pure=False)
            keys[fut.key] = k
            running.add(fut)

        for _ in range(min(slots, len(queue))):
            submit()
        for fut in running:
            k = keys.pop(fut.key)
            try:
                result = fut.result()
            except KilledWorker as exc:
                raise WrenchSpaceError(f"chunk {k}: its workers kept dying ({exc})") from None
            fut.release()
            yield k, result
            if queue:
                submit()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# ---------------------------------------------------------------------- planning


def _plan_chunk(obj: Any, gripper: Any, params: dict[str, Any]) -> tuple[dict, float]:
    """Plan one object (runs in a worker): its plan as a dict, and seconds."""
    import zlib

    from .planning import plan_grasps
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
        rng=[params["seed"], zlib.crc32(obj.name.encode())],
        patch_method=params["patch"],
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
    patch: str = "csg",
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
    }
    store = ResultsStore(out)
    start = time.perf_counter()
    try:
        store.check_parameters(params)
        done = store.done_rows()
        first = store.next_chunk()
        todo = [i for i in range(len(objects)) if i not in done]
        chunks = {first + j: i for j, i in enumerate(todo)}
        finished = len(done)
        if progress is not None:
            progress(finished, len(objects))
        workers = workers or os.cpu_count() or 1
        tasks = {k: (objects[i], gripper, params) for k, i in chunks.items()}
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
            len(done),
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
