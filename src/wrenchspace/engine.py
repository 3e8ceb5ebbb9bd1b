"""Dataset-scale runs: one interface from a laptop to a cluster, with results that survive
crashes.

:func:`label_dataset` predicts the reliability of every grasp of a labelled dataset
(:mod:`wrenchspace.evaluation`) under one or more models, in chunks of consecutive rows:

- **Engines**: ``"local"``, a process pool over the machine's cores (each worker limited to
  one BLAS thread), or ``"dask"``, Dask distributed: a ``LocalCluster`` or an existing
  scheduler by address. Workers read the dataset (meshes, gripper) once and keep it; a task
  carries only its row range.
- **Determinism**: every grasp's random stream comes from the run's seed and the grasp's
  row (:func:`~wrenchspace.evaluation.predict`), so results are the same whatever the
  engine, the number of workers and the chunk size.
- **Results store**: an SQLite database in WAL mode, ``RESULTS/results.sqlite``. SQLite
  because one file holds the run's parameters, the finished chunks and the results, each
  chunk is committed in one transaction (a killed run loses at most the chunks in flight),
  and readers (``evaluate --results``) can read while a run writes; Parquet files would need
  a rename per chunk and a separate manifest. Re-running the same command resumes and skips
  finished chunks; a resumed run with other parameters is refused; a file that is not a
  wrenchspace results store is refused. A chunk whose worker dies is retried.
"""

from __future__ import annotations

import json
import os
import sqlite3
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__, _validate
from .errors import InvalidInputError, WrenchSpaceError

__all__ = ["ResultsStore", "label_dataset", "read_results"]

_MAGIC = "wrenchspace-results-1"
_WORKER_CACHE: dict[str, Any] = {}


class ResultsStore:
    """The SQLite results store of a run (see the module docstring)."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InvalidInputError(f"--out: cannot create {str(self.folder)!r} ({exc})") from None
        self.path = self.folder / "results.sqlite"
        existed = self.path.exists()
        try:
            self.db = sqlite3.connect(self.path)
            self.db.execute("PRAGMA journal_mode=WAL")
            if existed:
                rows = dict(self.db.execute("SELECT key, value FROM run").fetchall())
                if rows.get("magic") != _MAGIC:
                    raise sqlite3.DatabaseError("no wrenchspace marker")
            else:
                with self.db:
                    self.db.executescript(
                        """
                        CREATE TABLE run (key TEXT PRIMARY KEY, value TEXT);
                        CREATE TABLE chunks (chunk INTEGER PRIMARY KEY, rows TEXT, seconds REAL);
                        CREATE TABLE results (row INTEGER, model TEXT, q REAL,
                                              PRIMARY KEY (row, model));
                        """
                    )
                    self.db.execute("INSERT INTO run VALUES ('magic', ?)", (_MAGIC,))
        except sqlite3.DatabaseError as exc:
            raise InvalidInputError(
                f"--out: {str(self.path)!r} is not a wrenchspace results store ({exc})"
            ) from None

    def check_parameters(self, params: dict[str, Any]) -> None:
        """Store the run's parameters, or check them against the stored ones."""
        text = json.dumps(params, sort_keys=True)
        row = self.db.execute("SELECT value FROM run WHERE key = 'params'").fetchone()
        if row is None:
            with self.db:
                self.db.execute("INSERT INTO run VALUES ('params', ?)", (text,))
                self.db.execute("INSERT INTO run VALUES ('version', ?)", (__version__,))
            return
        if row[0] != text:
            stored = json.loads(row[0])
            diff = sorted(k for k in set(stored) | set(params) if stored.get(k) != params.get(k))
            raise InvalidInputError(
                f"--out: {str(self.path)!r} holds a run with other parameters "
                f"({', '.join(diff)} differ); use another folder or the same parameters"
            )

    def done(self) -> set[int]:
        """The finished chunks."""
        return {r[0] for r in self.db.execute("SELECT chunk FROM chunks")}

    def commit(
        self, chunk: int, rows: Sequence[int], names: Sequence[str], q: np.ndarray, seconds: float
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
                "INSERT INTO chunks VALUES (?, ?, ?)",
                (chunk, json.dumps(list(map(int, rows))), seconds),
            )

    def results(self) -> dict[str, dict[int, float]]:
        """model -> row -> reliability."""
        out: dict[str, dict[int, float]] = {}
        for row, model, q in self.db.execute("SELECT row, model, q FROM results"):
            out.setdefault(model, {})[row] = q
        return out

    def close(self) -> None:
        self.db.close()


def read_results(folder: str | Path) -> tuple[dict[str, Any], dict[str, dict[int, float]]]:
    """The parameters and the results of a stored run."""
    path = Path(folder) / "results.sqlite"
    if not path.is_file():
        raise InvalidInputError(f"--results: no results store in {str(folder)!r}")
    store = ResultsStore(folder)
    try:
        row = store.db.execute("SELECT value FROM run WHERE key = 'params'").fetchone()
        return (json.loads(row[0]) if row else {}), store.results()
    finally:
        store.close()


# ---------------------------------------------------------------------- workers


def _limit_threads() -> None:
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:  # pragma: no cover - threadpoolctl comes with scikit-learn
        pass


def _load(root: str) -> Any:
    """The dataset, read once per worker process."""
    from .evaluation import read_dataset

    ds = _WORKER_CACHE.get(root)
    if ds is None:
        ds = _WORKER_CACHE[root] = read_dataset(root)
    return ds


def _run_chunk(
    root: str, rows: list[int], params: dict[str, Any]
) -> tuple[list[int], np.ndarray, float]:
    """Predict one chunk of rows (runs in a worker)."""
    from .contacts.area import Reach, area_model
    from .evaluation import Dataset, predict
    from .robust import Uncertainty

    _limit_threads()
    start = time.perf_counter()
    ds = _load(root)
    sub = Dataset(ds.root, ds.gripper, ds.objects, [ds.grasps[i] for i in rows])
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
    )
    return rows, q, time.perf_counter() - start


@dataclass(frozen=True)
class LabelResult:
    """Summary of a labelling run."""

    folder: Path
    grasps: int
    chunks: int
    computed: int
    skipped: int
    seconds: float
    engine: str
    workers: int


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
    engine: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    chunk_size: int = 100,
    progress: Callable[[int, int], None] | None = None,
    retries: int = 2,
) -> LabelResult:
    """Label a dataset (see the module docstring); results go to ``out/results.sqlite``
    and, at the end, ``out/predictions.csv``.

    Raises:
        InvalidInputError: a bad dataset, parameters that differ from a stored run, or a
            results file that is not a wrenchspace store.
        WrenchSpaceError: a chunk failed ``retries`` times.
    """
    from .evaluation import read_dataset, write_predictions

    _validate.choice("engine", engine, ("local", "dask"))
    robust = _validate.integer("robust", robust, minimum=1)
    chunk_size = _validate.integer("chunk_size", chunk_size, minimum=1)
    root = str(Path(dataset).resolve())
    ds = read_dataset(root)  # validates the dataset before any work
    n = len(ds.grasps)
    params = {
        "dataset": root,
        "grasps": n,
        "models": list(models),
        "robust": robust,
        "sigma_r": float(sigma_r),
        "seed": int(seed),
        "reach_k": int(reach_k),
        "patch": patch,
    }
    store = ResultsStore(out)
    start = time.perf_counter()
    try:
        store.check_parameters(params)
        chunks = {
            k: list(range(a, min(a + chunk_size, n)))
            for k, a in enumerate(range(0, n, chunk_size))
        }
        done = store.done()
        todo = {k: r for k, r in chunks.items() if k not in done}
        finished = len(chunks) - len(todo)
        if progress is not None:
            progress(finished, len(chunks))
        workers = workers or os.cpu_count() or 1
        runner = _run_local if engine == "local" else _run_dask
        for k, rows, q, seconds in runner(root, todo, params, workers, scheduler, retries):
            store.commit(k, rows, list(models), q, seconds)
            finished += 1
            if progress is not None:
                progress(finished, len(chunks))
        results = store.results()
        scores = np.array([[results[m][i] for m in models] for i in range(n)])
        write_predictions(Path(out) / "predictions.csv", ds, list(models), scores)
        return LabelResult(
            Path(out),
            n,
            len(chunks),
            len(todo),
            len(chunks) - len(todo),
            time.perf_counter() - start,
            engine,
            workers,
        )
    finally:
        store.close()


def _run_local(root, todo, params, workers, scheduler, retries):
    """Chunks on a local process pool; a pool broken by a dead worker is rebuilt and the
    unfinished chunks resubmitted (up to ``retries`` times each)."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    pending = dict(todo)
    attempts = {k: 0 for k in pending}
    while pending:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {
                pool.submit(_run_chunk, root, rows, params): k for k, rows in pending.items()
            }
            try:
                for fut in as_completed(futures):
                    k = futures[fut]
                    rows, q, seconds = fut.result()
                    del pending[k]
                    yield k, rows, q, seconds
            except BrokenProcessPool:
                for k in pending:
                    attempts[k] += 1
                    if attempts[k] > retries:
                        raise WrenchSpaceError(
                            f"chunk {k}: its worker died {attempts[k]} times"
                        ) from None


def _run_dask(root, todo, params, workers, scheduler, retries):
    """Chunks on Dask distributed (a LocalCluster, or the scheduler at ``scheduler``);
    Dask retries a task whose worker dies."""
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        from .errors import MissingDependencyError

        raise MissingDependencyError(
            "the dask engine needs Dask: pip install 'wrenchspace[distributed]'"
        ) from None
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
    try:
        futures = {
            client.submit(_run_chunk, root, rows, params, retries=retries, pure=False): k
            for k, rows in todo.items()
        }
        for fut in as_completed(list(futures)):
            rows, q, seconds = fut.result()
            yield futures[fut], rows, q, seconds
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
