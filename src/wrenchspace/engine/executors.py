"""The engines: a local process pool or Dask distributed, with the run's shared data sent
to each worker once (see :mod:`wrenchspace.engine`)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from ..errors import InvalidInputError, WrenchSpaceError

WORKER_CACHE: dict[str, Any] = {}


def limit_threads() -> None:
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:  # pragma: no cover - threadpoolctl comes with scikit-learn
        pass


def _registries() -> tuple[tuple[str, dict[str, Any], str | None], ...]:
    """The extensible registries: name, the registry, and the attribute of an entry that
    says where it was defined (the entry itself where ``None``)."""
    from ..contacts.area import AREA_MODELS
    from ..criteria import CRITERIA
    from ..grasp_models import GRASP_MODELS
    from ..solvers import QP_SOLVERS

    return (
        ("criteria", CRITERIA, "judge"),
        ("area models", AREA_MODELS, None),
        ("grasp models", GRASP_MODELS, None),
        ("QP solvers", QP_SOLVERS, "solve"),
    )


def extensions() -> dict[str, dict[str, Any]]:
    """The entries of the extensible registries (criteria, area models, grasp models, QP
    back ends) defined outside this package: a worker process started fresh imports the
    package's own entries and is given these (they must be picklable: module-level)."""

    def foreign(value: Any, attribute: str | None) -> bool:
        defining = getattr(value, attribute) if attribute else value
        return not str(getattr(defining, "__module__", "")).startswith("wrenchspace")

    return {
        name: {k: v for k, v in registry.items() if foreign(v, attribute)}
        for name, registry, attribute in _registries()
    }


def _install(found: dict[str, dict[str, Any]]) -> None:
    targets = {name: registry for name, registry, _ in _registries()}
    for name, entries in found.items():
        targets[name].update(entries)


#: Seconds between a worker's checks that the process that started the run is alive.
CALLER_POLL = 1.0


def _exit_with(caller: int) -> None:
    """End this worker soon after the process ``caller`` is gone (killed by SIGKILL or
    SIGTERM, it cannot stop its pool): an orphan would hold the pipes of ``label | tee``
    open and its memory for nothing."""
    import time

    while True:
        time.sleep(CALLER_POLL)
        try:
            os.kill(caller, 0)
        except ProcessLookupError:
            os._exit(1)
        except PermissionError:  # pragma: no cover - the pid was reused by another user
            os._exit(1)


def _init_worker(
    key: str | None, shared: Any, found: dict[str, dict[str, Any]], started: Any, caller: int
) -> None:
    """Keep a run's shared data (gripper and objects) in the worker process, register the
    parent's own extensions there, watch the caller, and say that a worker came up."""
    import threading

    _install(found)
    if key is not None:
        WORKER_CACHE[key] = shared
    threading.Thread(target=_exit_with, args=(caller,), daemon=True).start()
    started.set()


#: Why every worker of a pool can die before it starts.
NEVER_STARTED = (
    "local workers: every worker process died while starting; a script that starts a run "
    'must do so under `if __name__ == "__main__":` (worker processes import the main '
    "script; the error it met there is printed above)"
)


#: What a worker needs, imported once by the fork server (about 2 s of CPU saved per worker).
_PRELOAD = (
    "wrenchspace.engine.label",
    "wrenchspace.engine.plan",
    "wrenchspace.planning",
    "wrenchspace.evaluation",
    "wrenchspace.closing",
    "wrenchspace.patch",
    "wrenchspace.contacts.area",
    "scipy.optimize",
    "scipy.spatial",
    "trimesh",
    "manifold3d",
    "qpsolvers",
)


def _pool_context() -> Any:  # a multiprocessing context
    """Worker processes forked from a clean server process, never from the caller: a fork of
    a process with threads (manifold3d's task pool, a Dask client's event loop, a notebook)
    can copy a held lock into the child, which then waits for ever (it did: a plan's worker
    hung in manifold3d after the parent had run Booleans). Windows has only ``spawn``."""
    import multiprocessing

    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")  # pragma: no cover - Windows
    ctx = multiprocessing.get_context("forkserver")
    # Imported once in the server, so that each worker starts in milliseconds (not the main
    # script, which each worker imports by itself as Python's spawn rules say).
    ctx.set_forkserver_preload(list(_PRELOAD))
    return ctx


def _worker_arguments(shared: tuple[str, Any] | None, started: Any) -> tuple:
    import pickle

    found = extensions()
    for name, entries in found.items():
        for k, v in entries.items():
            try:
                pickle.dumps(v)
            except Exception as exc:  # pickle raises several types; all mean the same here
                raise InvalidInputError(
                    f"{name}: {k!r} is registered in this process but cannot be sent to "
                    f"worker processes ({exc}); define it at module level in a module"
                ) from None
    key, data = shared if shared else (None, None)
    return key, data, found, started, os.getpid()


#: The address schemes Dask's communication layer documents (``distributed.comm``).
DASK_SCHEMES = ("tcp", "tls", "inproc", "ucx", "ws", "wss")


def check_engine(engine: str, scheduler: str | None) -> None:
    """A run's engine (``local`` or ``dask``) and, with ``dask`` only, an existing
    scheduler's address (:func:`check_scheduler`), checked before any work."""
    from .. import _validate

    _validate.choice("engine", engine, ("local", "dask"))
    if scheduler is not None:
        if engine != "dask":
            raise InvalidInputError(
                "scheduler: an existing scheduler is for the dask engine (--engine dask)"
            )
        check_scheduler(scheduler)


def check_scheduler(address: str) -> str:
    """A Dask scheduler address, ``[SCHEME://]HOST:PORT`` with one of
    :data:`DASK_SCHEMES` (none: tcp), checked before connecting."""
    if not isinstance(address, str) or not address.strip():
        raise InvalidInputError(f"scheduler: expected an address, got {address!r}")
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    if scheme not in DASK_SCHEMES:
        raise InvalidInputError(
            f"scheduler: {address!r}: the scheme must be one of {', '.join(DASK_SCHEMES)}"
        )
    host, colon, port = rest.rpartition(":")
    if scheme != "inproc" and not (colon and host and port.isdigit() and 0 < int(port) < 65536):
        raise InvalidInputError(
            f"scheduler: {address!r}: expected {scheme}://HOST:PORT, e.g. tcp://10.0.0.5:8786"
        )
    return address


def run_local(
    fn: Callable[..., Any],
    tasks: Iterable[tuple[int, tuple]],
    workers: int,
    scheduler: str | None,
    retries: int,
    shared: tuple[str, Any] | None = None,
    on_start: Callable[[], None] | None = None,
) -> Iterator[tuple[int, Any]]:
    """``fn(*args)`` for every ``(k, args)`` of ``tasks`` (consumed lazily) on a local
    process pool, at most two per worker in flight, yielding ``(k, result)`` as they finish.
    ``shared = (key, data)`` goes to each worker process once, at its start. A pool broken by
    a dead worker is rebuilt and its unfinished chunks resubmitted (``retries`` times each),
    the task being submitted when the break is noticed included. Workers start from a
    clean server process (:func:`_pool_context`), with this process's registered
    extensions (:func:`extensions`). ``on_start`` is called once, when the pool is up.
    """
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    source = iter(tasks)
    retry: list[tuple[int, tuple]] = []
    attempts: dict[int, int] = {}
    context = _pool_context()
    started = context.Event()
    initargs = _worker_arguments(shared, started)
    exhausted = False
    while True:
        pool = ProcessPoolExecutor(
            max_workers=workers, mp_context=context, initializer=_init_worker, initargs=initargs
        )
        broken = False
        try:
            if on_start is not None:
                on_start()
                on_start = None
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
                        try:
                            future = pool.submit(fn, *task[1])
                        except BrokenProcessPool:  # noticed here: the task is not lost
                            retry.insert(0, task)
                            raise
                        running[future] = task
                    if not running:
                        return
                    finished, _ = wait(running, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        result = fut.result()  # may raise BrokenProcessPool
                        yield running.pop(fut)[0], result
            except BrokenProcessPool:
                broken = True
                if not started.is_set():
                    raise WrenchSpaceError(NEVER_STARTED) from None
                lost = sorted(running.values(), key=lambda t: t[0])
                for k, _ in lost:
                    attempts[k] = attempts.get(k, 0) + 1
                    if attempts[k] > retries:
                        raise WrenchSpaceError(
                            f"chunk {k}: its worker died {attempts[k]} times"
                        ) from None
                retry = lost + retry
        finally:
            _close(pool, broken)


#: Seconds a finished pool's workers get to end before they are killed (:func:`_close`).
CLOSE_TIMEOUT = 10.0


def _close(pool: Any, broken: bool) -> None:
    """Shut a pool down without waiting on it. A worker that dies while it waits for work
    takes the task queue's lock with it (the workers read the queue under a shared lock),
    and the others then wait for that lock for ever: so does ``shutdown(wait=True)``, which
    waits for them (seen here: the worker-kill test hung there when the kill came with the
    last chunks, the pool not yet noticed broken; and, in Python versions without the fix
    of CPython gh-125451, 3.11 among them, waiting can also deadlock while the pool's own
    threads still handle a break). The pool is told to shut down, its workers are given
    :data:`CLOSE_TIMEOUT` to end (none when it is broken or a worker has died: every
    result is in, so nothing is lost) and the rest are killed."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=broken)
    dead = broken or any(p.exitcode is not None for p in processes)
    deadline = time.monotonic() + (0.0 if dead else CLOSE_TIMEOUT)
    for process in processes:
        process.join(timeout=max(0.0, deadline - time.monotonic()))
    for process in processes:
        if process.is_alive():
            process.kill()
    for process in processes:
        process.join(timeout=5)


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
            from wrenchspace.engine import executors

            executors.WORKER_CACHE[self.key] = self.data

        def teardown(self, worker: Any) -> None:
            from wrenchspace.engine import executors

            executors.WORKER_CACHE.pop(self.key, None)

    return SharedData()


def run_dask(
    fn: Callable[..., Any],
    tasks: Iterable[tuple[int, tuple]],
    workers: int,
    scheduler: str | None,
    retries: int,
    shared: tuple[str, Any] | None = None,
    on_start: Callable[[], None] | None = None,
) -> Iterator[tuple[int, Any]]:
    """``fn(*args)`` for every ``(k, args)`` of ``tasks`` (consumed lazily) on Dask
    distributed (a LocalCluster, or the scheduler at ``scheduler``), at most two per worker
    thread in flight, yielding ``(k, result)`` as they finish. ``shared = (key, data)`` goes
    to every worker once, in a worker plugin. Dask reruns a task whose worker died (up to
    its ``allowed-failures``). ``on_start`` is called once the cluster is reached."""
    try:
        from distributed import Client, LocalCluster, as_completed
        from distributed.scheduler import KilledWorker
    except ImportError:
        from ..errors import MissingDependencyError

        raise MissingDependencyError(
            "the dask engine needs Dask: pip install 'wrenchspace[distributed]'"
        ) from None
    cluster = None
    try:
        if scheduler:
            client = Client(check_scheduler(scheduler), timeout=30)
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
        if on_start is not None:
            on_start()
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
