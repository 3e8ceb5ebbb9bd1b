"""The engines: a local process pool or Dask distributed, with the run's shared data sent
to each worker once (see :mod:`wrenchspace.engine`)."""

from __future__ import annotations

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


def _init_worker(key: str, shared: Any) -> None:
    """Keep a run's shared data (gripper and objects) in the worker process."""
    WORKER_CACHE[key] = shared


def run_local(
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
    a dead worker is rebuilt and its unfinished chunks resubmitted (``retries`` times each),
    the task being submitted when the break is noticed included.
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
        from ..errors import MissingDependencyError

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
