"""The results store: one SQLite file per run folder (see :mod:`wrenchspace.engine`)."""

from __future__ import annotations

import itertools
import json
import sqlite3
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import InvalidInputError, WrenchSpaceError

__all__ = ["ResultsStore", "StoredRun", "export_results", "read_results", "read_run"]

_MAGIC = "wrenchspace-results-3"
_STORE = "results.sqlite"
#: Files a results folder may hold besides the store.
_OWN = {_STORE, _STORE + "-wal", _STORE + "-shm", "predictions.csv"}


class ResultsStore:
    """The SQLite results store of a run (see the module docstring)."""

    def __init__(self, folder: str | Path) -> None:
        self._lock: Any = None  # the open store file while :meth:`lock` holds it
        self._held = False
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

    def check_complete(self, n: int, what: str, unit: str) -> None:
        """At the end of a run every item must be in the store: a lost chunk is an error
        (a ``WrenchSpaceError``, a non-zero exit), not a gap shown later as NaN."""
        missing = np.flatnonzero(~self.done_mask(n)) + 1
        if len(missing):
            listed = ", ".join(str(int(i)) for i in missing[:5])
            raise WrenchSpaceError(
                f"results: {len(missing)} {what} missing from the store ({unit} {listed}"
                f"{', ...' if len(missing) > 5 else ''}); run again on the same folder to "
                "compute them"
            )

    def lock(self) -> None:
        """Hold the store for this process's run until :meth:`close`: a second run on the
        same folder is refused with a clear message (an advisory ``flock`` on the store
        file, apart from SQLite's own locks; where ``fcntl`` is missing, no lock)."""
        try:
            import fcntl
        except ImportError:  # pragma: no cover - Windows
            self._held = True
            return
        self._lock = self.path.open("rb")
        try:
            fcntl.flock(self._lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lock.close()
            self._lock = None
            raise InvalidInputError(
                f"results: {str(self.folder)!r} is in use by another run; wait for it to "
                "finish (it resumes from there) or use another folder"
            ) from None
        self._held = True

    def forget_unused_parameters(self) -> None:
        """Remove the stored parameters of a run that finished no chunk (one refused or
        stopped before any result), so that the folder takes any run again; only by the
        run that holds the store (:meth:`lock`)."""
        if not self._held:
            return
        if self.db.execute("SELECT COUNT(*) FROM chunks").fetchone()[0] == 0:
            with self.db:
                self.db.execute("DELETE FROM run WHERE key IN ('params', 'version')")

    def close(self) -> None:
        self.db.close()
        if self._lock is not None:
            self._lock.close()  # releases the flock
            self._lock = None


def read_results(folder: str | Path) -> tuple[dict[str, Any], dict[str, dict[int, float]]]:
    """The parameters and the results (model -> row -> score) of a run; rows are numbered as
    in ``grasps.csv``, ``predictions.csv`` and the report (1 = the first grasp)."""
    store = open_existing(folder)
    try:
        return store.parameters, _numbered(store.results())
    finally:
        store.close()


@dataclass(frozen=True)
class StoredRun:
    """Everything a results store holds (:func:`read_run`).

    Attributes:
        params: the run's parameters.
        results: model -> row (1 = the first grasp, as in grasps.csv) -> score.
        timings: worker seconds (:meth:`ResultsStore.timings`).
        version: the wrenchspace version that started the run.
    """

    params: dict[str, Any]
    results: dict[str, dict[int, float]]
    timings: dict[str, float]
    version: str


def read_run(folder: str | Path) -> StoredRun:
    """The parameters, results, timings and code version of a stored run."""
    store = open_existing(folder)
    try:
        row = store.db.execute("SELECT value FROM run WHERE key = 'version'").fetchone()
        return StoredRun(
            store.parameters,
            _numbered(store.results()),
            store.timings(),
            row[0] if row else "unknown",
        )
    finally:
        store.close()


def _numbered(results: dict[str, dict[int, float]]) -> dict[str, dict[int, float]]:
    """The store's 0-based rows as the dataset's row numbers (1-based)."""
    return {m: {row + 1: q for row, q in rows.items()} for m, rows in results.items()}


def open_existing(folder: str | Path) -> ResultsStore:
    if not (Path(folder) / _STORE).is_file():
        raise InvalidInputError(f"results: no results store in {str(folder)!r}")
    return ResultsStore(folder)


def prediction_rows(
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
        from ..errors import MissingDependencyError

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
    from ..io.dataset import scan_dataset, write_predictions

    path = Path(path)
    fmt = path.suffix.lower()
    if fmt not in (".csv", ".parquet"):
        raise InvalidInputError(f"export: expected a .csv or .parquet file, got {str(path)!r}")
    store = open_existing(folder)
    try:
        params = store.parameters
        if params.get("kind") != "label":
            raise InvalidInputError(f"results: {str(folder)!r} holds no labelling run")
        names = params["models"]
        index = scan_dataset(params["dataset"])
        check_unchanged(params, index, folder)
        rows = prediction_rows(store, index, names)
        if fmt == ".csv":
            write_predictions(path, rows, names)
        else:
            try:
                _write_parquet(path, rows, names, {"version": __version__, "params": params})
            except OSError as exc:
                raise InvalidInputError(f"export: cannot write {str(path)!r} ({exc})") from None
    finally:
        store.close()
    return path


def dataset_checksum(dataset: Any) -> str:
    """SHA-1 of a dataset's contents (grasps.csv, the gripper and the loaded objects; a
    :class:`~wrenchspace.io.dataset.Dataset` or its index), stored with a labelling run so
    that a run is not resumed, evaluated or exported on a dataset edited in between."""
    import hashlib

    h = hashlib.sha1()
    with (Path(dataset.root) / "grasps.csv").open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    h.update(json.dumps(dataset.gripper.to_dict(), sort_keys=True).encode())
    for name in sorted(dataset.objects):
        h.update(f"{name}:{mesh_digest(dataset.objects[name])}".encode())
    return h.hexdigest()


def check_unchanged(params: dict[str, Any], dataset: Any, folder: str | Path) -> None:
    """Refuse a stored labelling run whose dataset was edited after it was labelled."""
    stored = params.get("checksum")
    if stored is not None and stored != dataset_checksum(dataset):
        raise InvalidInputError(
            f"results: the dataset {params.get('dataset')!r} was edited after {str(folder)!r} "
            "was labelled (its checksum differs); label it again into a new folder"
        )


def mesh_digest(obj: Any) -> str:
    import hashlib

    h = hashlib.sha1(np.ascontiguousarray(obj.mesh.vertices, dtype=float).tobytes())
    h.update(np.ascontiguousarray(obj.mesh.faces, dtype=np.int64).tobytes())
    h.update(np.array([obj.mass, *obj.com, obj.mu]).tobytes())
    return h.hexdigest()[:16]
