"""Planning many objects (:func:`plan_objects`; see :mod:`wrenchspace.engine`)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import _validate
from ..contacts.area import AREA_MODELS
from ..criteria import get_criterion
from ..errors import InvalidInputError
from ..planning import Plan
from .executors import check_engine, limit_threads, run_dask, run_local
from .store import ResultsStore, mesh_digest, open_existing

__all__ = ["PlansResult", "plan_objects", "read_plans"]


def _plan_chunk(obj: Any, gripper: Any, params: dict[str, Any]) -> tuple[dict, float]:
    """Plan one object (runs in a worker): its plan as a dict, and seconds."""
    from ..planning import object_seed, plan_grasps
    from ..robust import Uncertainty

    limit_threads()
    start = time.perf_counter()
    plan = plan_grasps(
        obj,
        gripper,
        list(params["models"]),
        poses=params["poses"],
        top=params["top"],
        candidates=params["candidates"],
        robust=params["robust"],
        uncertainty=Uncertainty(sigma_r=params["sigma_r"], sigma_rotation=params.get("sigma_rot")),
        rng=object_seed(params["seed"], obj.name),
        patch_method=params["patch"],
        settle=params["settle"],
        lift_accel=params["lift_accel"],
        criterion=params.get("criterion", "resists"),
    )
    return plan.to_dict(), time.perf_counter() - start


@dataclass(frozen=True)
class PlansResult:
    """Answer of :func:`plan_objects`.

    Attributes:
        folder: the results folder.
        plans: object name -> its :class:`~wrenchspace.planning.Plan` (read back from the
            store: the planned grasps, not every candidate), in the order the objects were
            given.
        computed: objects planned by this run.
        skipped: objects already in the store (resumed).
        seconds: wall-clock seconds of this run.
        engine, workers: where it ran.
    """

    folder: Path
    plans: dict[str, Plan]
    computed: int
    skipped: int
    seconds: float
    engine: str
    workers: int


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
    sigma_rot: float | None = None,
    seed: int = 0,
    patch: str = "clip",
    settle: str = "quasi-static",
    lift_accel: float = 0.0,
    criterion: str = "resists",
    engine: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    retries: int = 2,
) -> PlansResult:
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
    from ..grippers import YUMI
    from ..objects import GraspableObject

    check_engine(engine, scheduler)
    _validate.choice("patch", patch, ("csg", "clip"))
    for name, value in (("poses", poses), ("top", top), ("candidates", candidates)):
        _validate.integer(name, value, minimum=1)
    robust = _validate.integer("robust", robust, minimum=1)
    retries = _validate.integer("retries", retries, minimum=0)
    models = list(models)
    known = tuple(AREA_MODELS)  # at call time: models may be registered later
    if not models or any(m not in known for m in models) or len(set(models)) < len(models):
        raise InvalidInputError(
            f"models: expected distinct names from {', '.join(known)}, got {models}"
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
        "objects": [[o.name, mesh_digest(o)] for o in objects],
        "gripper": gripper.to_dict(),
        "models": models,
        "poses": int(poses),
        "top": int(top),
        "candidates": int(candidates),
        "robust": robust,
        "sigma_r": _validate.real("sigma_r", sigma_r, minimum=0.0),
        "seed": _validate.integer("seed", seed, minimum=0),
        "patch": patch,
        "settle": _validate.choice("settle", settle, ("quasi-static", "none")),
        "criterion": get_criterion(criterion).name,
        "lift_accel": _validate.real("lift_accel", lift_accel, minimum=0.0),
    }
    if sigma_rot is not None:  # only when given, so that runs stored without it resume
        params["sigma_rot"] = _validate.real("sigma_rot", sigma_rot, minimum=0.0)
    store = ResultsStore(out)
    start = time.perf_counter()
    try:
        store.lock()
        store.check_parameters(params)
        done = store.done_mask(len(objects))
        first = store.next_chunk()
        todo = [i for i in range(len(objects)) if not done[i]]
        chunks = {first + j: i for j, i in enumerate(todo)}
        finished = int(done.sum())

        def started() -> None:  # the bar appears once the workers are reached
            if progress is not None:
                progress(finished, len(objects))

        workers = workers or os.cpu_count() or 1
        tasks = ((k, (objects[i], gripper, params)) for k, i in chunks.items())
        runner = run_local if engine == "local" else run_dask
        for k, (plan, seconds) in runner(
            _plan_chunk, tasks, workers, scheduler, retries, on_start=started
        ):
            store.commit_plan(k, chunks[k], names[chunks[k]], plan, seconds)
            finished += 1
            if progress is not None:
                progress(finished, len(objects))
        store.check_complete(len(objects), "objects", "objects")
        plans = {name: Plan.from_dict(d) for name, d in store.plans().items()}
        return PlansResult(
            Path(out),
            plans,
            len(todo),
            finished - len(todo),
            time.perf_counter() - start,
            engine,
            workers,
        )
    except BaseException:
        store.forget_unused_parameters()
        raise
    finally:
        store.close()


def read_plans(folder: str | Path) -> dict[str, Plan]:
    """The plans of a stored :func:`plan_objects` run, object name ->
    :class:`~wrenchspace.planning.Plan` (the planned grasps, not every candidate)."""
    store = open_existing(folder)
    try:
        return {name: Plan.from_dict(d) for name, d in store.plans().items()}
    finally:
        store.close()
