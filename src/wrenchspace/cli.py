"""The ``wrenchspace`` command line.

Commands:

- ``wrenchspace quality CONTACTS.json --metric M``: one metric of a grasp given as
  contacts (format: :mod:`wrenchspace.io`); ``--example NAME`` uses a bundled file.
- ``wrenchspace grasp MESH --center X Y Z --axis AX AY AZ --model M``: whether a
  parallel-jaw grasp on a mesh holds the object's weight, with area contact models
  (point, REACH, MFE, 6DFC), the patches and a timing breakdown.
- ``wrenchspace plan MESH``: the most reliable grasps in the object's most probable
  stable poses.
- ``wrenchspace demo``: plans grasps on the bundled objects with the point model and with
  6DFC, prints a comparison and writes figures (the README's main job).
- ``wrenchspace objects``: the bundled objects (``--export DIR`` writes them as STL).
- ``wrenchspace examples``: every metric on every bundled example grasp, as a table.

User errors print one line and exit with status 2; a solver failure prints one line and
exits with status 1. Nothing here is imported by the library.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, NoReturn

import numpy as np

from . import __version__
from .errors import InvalidInputError, SolverError, WrenchSpaceError
from .grasps import weight_wrench
from .io import GraspFile, example_names, example_path, read_contacts
from .quality import (
    ferrari_canny,
    force_closure,
    grasp_caliber,
    gws_volume,
    task_scale,
    wrench_resistance,
)

STANDARD_GRAVITY = (0.0, 0.0, -9.81)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (and exit status 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


@dataclass(frozen=True)
class _Job:
    """What a metric needs, resolved from the arguments and the file."""

    data: GraspFile
    norm: Literal["L1", "Linf"]
    torque_scale: float | None
    wrenches: tuple[np.ndarray, ...]  # external wrenches to resist (about the COM)
    solver: str | None
    release: bool = False


def _external_wrenches(args: argparse.Namespace, data: GraspFile) -> tuple[np.ndarray, ...]:
    wrenches = [np.asarray(w, dtype=float) for w in (args.wrench or [])]
    for w in wrenches:
        if not np.all(np.isfinite(w)):
            raise InvalidInputError(f"--wrench: must be finite, got {w.tolist()}")
    if args.gravity is not None:
        grasp = data.grasp
        wrenches.append(weight_wrench(args.gravity, grasp.com, grasp.com, args.g))
    return tuple(wrenches)


def _need_wrenches(job: _Job, metric: str) -> tuple[np.ndarray, ...]:
    if not job.wrenches:
        hint = (
            f" (the file gives mass {job.data.mass} kg: add --gravity {job.data.mass})"
            if job.data.mass is not None
            else ""
        )
        raise InvalidInputError(
            f"--wrench/--gravity: metric {metric!r} needs an external wrench{hint}"
        )
    return job.wrenches


def _hull_text(metric: str, unit: str, value: float, d: dict[str, Any]) -> str:
    return (
        f"{metric} ({d['norm']}): {unit} = {value:.6g}  "
        f"(torques scaled by {d['torque_scale']:.6g} 1/m)"
    )


def _resistance(job: _Job) -> dict[str, Any]:
    wrenches = _need_wrenches(job, "resistance")
    r = wrench_resistance(job.data.grasp, np.sum(wrenches, axis=0), solver=job.solver)
    verdict = "resists" if r.resists else "does NOT resist"
    text = (
        f"resistance: the grasp {verdict} the wrench {np.round(r.wrench, 6).tolist()}"
        f"  (residual {r.residual:.3g}, relative {r.relative_residual:.3g}, "
        f"tolerance {r.tolerance:.0e}, solver {r.solver})"
    )
    return {"resists": r.resists, "residual": r.residual, "detail": r.to_dict(), "text": text}


def _task_scale(job: _Job) -> dict[str, Any]:
    tasks = -np.stack(_need_wrenches(job, "task-scale"))
    r = task_scale(job.data.grasp, tasks, release=job.release)
    note = "" if r.feasible else "  (the contacts cannot even balance each other)"
    text = f"task-scale: q* = {r.q:.6g}  ({r.n_tasks} task wrenches){note}"
    return {"value": r.q, "detail": r.to_dict(), "text": text}


def _ferrari_canny(job: _Job) -> dict[str, Any]:
    r = ferrari_canny(job.data.grasp, job.norm, job.torque_scale)
    d = r.to_dict()
    return {
        "value": r.epsilon,
        "detail": d,
        "text": _hull_text("ferrari-canny", "epsilon", r.epsilon, d),
    }


def _volume(job: _Job) -> dict[str, Any]:
    r = gws_volume(job.data.grasp, job.norm, job.torque_scale)
    d = r.to_dict()
    return {"value": r.volume, "detail": d, "text": _hull_text("volume", "volume", r.volume, d)}


def _force_closure(job: _Job) -> dict[str, Any]:
    r = force_closure(job.data.grasp)
    verdict = "force closure" if r.force_closure else "NOT force closure"
    text = f"force-closure: {verdict}  (rank(G) = {r.rank}, LP margin {r.margin:.3g})"
    return {"value": r.force_closure, "detail": r.to_dict(), "text": text}


def _caliber(job: _Job) -> dict[str, Any]:
    r = grasp_caliber(job.data.grasp)
    text = (
        f"caliber: s_6 = {r.caliber:.6g}  (singular values of G: "
        f"{np.round(r.singular_values, 6).tolist()})"
    )
    return {"value": r.caliber, "detail": r.to_dict(), "text": text}


#: Metric name -> (runner, one-line description).
METRICS: dict[str, tuple[Callable[[_Job], dict[str, Any]], str]] = {
    "ferrari-canny": (_ferrari_canny, "radius of the largest ball in the GWS (Ferrari-Canny)"),
    "force-closure": (_force_closure, "origin strictly inside the GWS (LP), with rank(G)"),
    "resistance": (_resistance, "QP: can the grasp resist --wrench/--gravity? (Dex-Net 3.0)"),
    "task-scale": (_task_scale, "largest q with q * (task wrenches) producible (Krug 2016)"),
    "volume": (_volume, "volume of the GWS hull"),
    "caliber": (_caliber, "smallest singular value of G (Singh & Ambike 2015)"),
}


def _load(args: argparse.Namespace) -> GraspFile:
    if args.contacts and args.example:
        raise InvalidInputError("CONTACTS/--example: give one, not both")
    if not args.contacts and not args.example:
        raise InvalidInputError(
            f"CONTACTS: give a contacts file or --example NAME ({', '.join(example_names())})"
        )
    data = read_contacts(args.contacts or example_path(args.example))
    if args.cone == "exact":
        data = GraspFile(data.grasp.exact(), data.mass, data.name, data.description, data.source)
    return data


def _cmd_quality(args: argparse.Namespace) -> int:
    data = _load(args)
    job = _Job(
        data,
        args.norm,
        args.torque_scale,
        _external_wrenches(args, data),
        args.solver,
        args.release,
    )
    out = METRICS[args.metric][0](job)
    if args.json:
        payload = {
            "metric": args.metric,
            **{k: v for k, v in out.items() if k not in ("detail", "text")},
            "settings": {
                "contacts": data.source,
                "cone": args.cone,
                "norm": args.norm,
                "torque_scale": out["detail"].get("torque_scale", args.torque_scale),
                "solver": out["detail"].get("solver", args.solver),
                "wrenches": [w.tolist() for w in job.wrenches],
            },
            "result": out["detail"],
        }
        print(json.dumps(payload))
    else:
        print(out["text"])
    return 0


def _closing_text(c: dict[str, Any]) -> str:
    """One line on what happened while the jaws closed."""
    if c["outcome"] == "commanded":
        return "  closing: the object held at the commanded pose (--settle none)"
    if c["outcome"] == "held":
        return (
            f"  closing: friction holds the object where the pads first touch it; jaw width "
            f"{1e3 * c['width']:.4g} mm"
        )
    if c["outcome"] == "settled":
        shift = np.asarray(c["shift"]) * 1e3
        return (
            f"  closing: the object turned {c['turned_deg']:.3g} deg and moved "
            f"[{shift[0]:.2f}, {shift[1]:.2f}, {shift[2]:.2f}] mm in the hand into the pads' "
            f"equilibrium ({c['iterations']} step{'' if c['iterations'] == 1 else 's'}); "
            f"jaw width {1e3 * c['width']:.4g} mm"
        )
    return f"  closing: {c['outcome'].replace('_', ' ')}: {c['reason']}"


def _grasp_text(out: dict[str, Any], obj: Any, model: str) -> str:
    if "residual" not in out:
        return "\n".join(
            [
                f"{model}: the grasp does NOT hold the object of {obj.mass:.4g} kg: the jaws "
                "do not close on it",
                _closing_text(out["closing"]),
            ]
        )
    verdict = "resists" if out["resists"] else "does NOT resist"
    capped = "+" if out["margin_capped"] else ""
    lines = [
        f"{model}: the grasp {verdict} the load of {obj.mass:.4g} kg "
        f"(load margin {out['margin']:.3g}{capped}; residual {out['residual']:.3g}, relative "
        f"{out['relative_residual']:.3g}, solver {out['solver']}; closing force up to "
        f"{out['force']:.4g} N per jaw)",
        _closing_text(out["closing"]),
    ]
    if "exact_margin" in out:
        em = out["exact_margin"]
        lo, hi = out["exact_margin_bracket"] or (em, em)
        held = "holds" if out["exact_resists"] else "does NOT hold"
        claim = (
            f"{model} claims {out['margin'] / em:.3f} times it"
            if em > 0
            else f"{model}'s margin is {out['margin']:.3g}"
        )
        lines.append(
            f"  exact Coulomb limit of these patches: load margin {em:.4g} (certified "
            f"{lo:.6g} to {hi:.6g}): the load {held}; {claim}"
        )
    for j in out["jaws"]:
        sat = ", pad fully pressed" if j["saturated"] else ""
        lines.append(
            f"  jaw {j['jaw']}: {j['triangles']} triangles, area {1e6 * j['area']:.4g} mm^2, "
            f"normal force {j['normal_force']:.4g} N, depth {1e3 * j['depth']:.3g} mm{sat}"
        )
    t = out["timings_ms"]
    exact_ms = f", exact check {t['exact']:.2f} ms" if "exact" in t else ""
    lines.append(
        f"  time: closing and patches {t['patch']:.2f} ms, model {t['model']:.2f} ms, "
        f"solve {t['solve']:.2f} ms{exact_ms}, total {t['total']:.2f} ms "
        f"(one-off set-up {t['setup']:.0f} ms)"
    )
    return "\n".join(lines)


def _add_closing_args(p: argparse.ArgumentParser) -> None:
    """``--settle`` and ``--lift-accel``, for every command that judges parallel jaws."""
    p.add_argument(
        "--settle",
        choices=("quasi-static", "none"),
        default="quasi-static",
        help="quasi-static (default): the jaws close on the free object, which turns and "
        "slides into the pads before the grasp is judged; none: judge the commanded pose "
        "with the object held fixed (the 6DFC paper's assumption)",
    )
    p.add_argument(
        "--lift-accel",
        type=float,
        default=0.0,
        metavar="A",
        help="acceleration of the lift, m/s^2, added to gravity in the load (default 0)",
    )


def _add_score_arg(p: argparse.ArgumentParser) -> None:
    """``--score``: what a grasp's prediction is (for ranking: AP, ROC, Spearman)."""
    p.add_argument(
        "--score",
        choices=("reliability", "margin"),
        default="reliability",
        help="reliability (default): the fraction of samples that hold, a grasp predicted "
        "to hold at >= --threshold; margin: the mean load margin over the samples (how "
        "many times the load the grasp holds, capped at 10), predicted to hold at >= 1",
    )


def _cmd_grasp(args: argparse.Namespace) -> int:
    from .contacts.area import PAPER_SETTINGS, area_model, paper_model
    from .grasps import ParallelJawGrasp
    from .grippers import YUMI, read_gripper
    from .jaws import resists_gravity, warm_up
    from .objects import DEFAULT_MU, load_object

    gripper = read_gripper(args.gripper) if args.gripper else YUMI
    obj = load_object(
        args.mesh,
        scale=args.scale,
        mass=args.mass,
        com=args.com,
        mu=DEFAULT_MU if args.mu is None else args.mu,
        density=args.density,
    )
    grasp = ParallelJawGrasp(
        np.asarray(args.center) * args.scale, args.axis, args.approach, args.opening
    )
    options = {"k": args.reach_k} if args.model == "reach" else {}
    if args.paper:
        if args.model == "6dfc-exact" or args.conservative or args.reach_k is not None:
            raise InvalidInputError(
                "--paper: the 6DFC paper's models are point, reach, mfe and 6dfc as "
                "published; leave out --conservative and --reach-k"
            )
        args.settle = PAPER_SETTINGS["settle"]
    if args.conservative:
        if args.model not in ("6dfc", "mfe"):
            raise InvalidInputError(
                f"--conservative: applies to the fitted models 6dfc and mfe, not {args.model}"
            )
        options["conservative"] = True
    setup = time.perf_counter()
    warm_up()
    _ = obj.manifold  # the mesh's solid, built once per object
    setup = time.perf_counter() - setup
    g = np.asarray(args.gravity_dir, dtype=float)
    if not np.all(np.isfinite(g)) or not np.linalg.norm(g) > 0:
        raise InvalidInputError(f"--gravity-dir: must be a non-zero direction, got {g.tolist()}")
    result = resists_gravity(
        obj,
        grasp,
        gripper,
        paper_model(args.model) if args.paper else area_model(args.model, **options),
        gravity=args.g * g / np.linalg.norm(g),
        lift_accel=args.lift_accel,
        force=args.force,
        exact=args.exact,
        solver=args.solver,
        rng=args.seed,
        patch_method=args.patch,
        settle=args.settle,
        check_exact=args.check_exact,
        patch_depth=PAPER_SETTINGS["patch_depth"] if args.paper else "force",
    )
    if result.closing.outcome in ("missed", "jaw_collision"):
        raise InvalidInputError(result.closing.reason)
    out = result.to_dict()
    out["timings_ms"]["setup"] = 1e3 * setup
    if args.plot:
        from .plotting import grasp_figure

        out["plot"] = str(grasp_figure(result, obj.mesh, args.plot, gripper))
    if args.json:
        payload = {
            "mesh": str(args.mesh),
            "grasp": grasp.to_dict(),
            "gripper": gripper.to_dict(),
            "object": {"mass": obj.mass, "com": obj.com.tolist(), "mu": obj.mu},
            "exact": args.exact,
            "seed": args.seed,
            **out,
        }
        print(json.dumps(payload))
    else:
        print(_grasp_text(out, obj, args.model))
        if args.plot:
            print(f"  figure: {out['plot']}")
    return 0


def example_rows() -> list[dict[str, Any]]:
    """Every metric on every bundled example grasp (the ``examples`` command's data)."""
    rows = []
    for name in example_names():
        data = read_contacts(example_path(name))
        grasp = data.grasp
        fc = force_closure(grasp)
        row: dict[str, Any] = {
            "example": name,
            "contacts": len(grasp.contacts),
            "force_closure": fc.force_closure,
            "rank": fc.rank,
            "ferrari_canny_L1": ferrari_canny(grasp).epsilon,
            "caliber": grasp_caliber(grasp).caliber,
            "mass": data.mass,
        }
        if data.mass is not None:
            w = weight_wrench(data.mass, grasp.com, grasp.com, STANDARD_GRAVITY)
            row["holds_weight"] = wrench_resistance(grasp, w).resists
            row["holds_weight_exact"] = wrench_resistance(grasp.exact(), w).resists
            row["task_scale_weight"] = task_scale(grasp, -w).q
        rows.append(row)
    return rows


def _cmd_examples(args: argparse.Namespace) -> int:
    rows = example_rows()
    if args.json:
        print(json.dumps(rows))
        return 0
    from rich.console import Console
    from rich.table import Table

    def yes(flag: bool) -> str:
        return "yes" if flag else "no"

    table = Table(
        title="wrenchspace examples: the bundled example grasps",
        caption="closure: force closure (LP); eps: Ferrari-Canny L1; caliber: "
        "s_6 of G; holds: resists its weight, linear / exact cones; "
        "q*: task scale of the weight with every contact at its "
        "max_force (Krug 2016 eq. 8; > 1 holds)",
    )
    for col in ("example", "contacts", "closure", "rank G", "eps", "caliber", "holds", "q*"):
        table.add_column(col, no_wrap=True)
    for r in rows:
        weighed = r["mass"] is not None
        table.add_row(
            r["example"],
            str(r["contacts"]),
            yes(r["force_closure"]),
            str(r["rank"]),
            f"{r['ferrari_canny_L1']:.4f}",
            f"{r['caliber']:.4g}",
            f"{yes(r['holds_weight'])} / {yes(r['holds_weight_exact'])}" if weighed else "n/a",
            f"{r['task_scale_weight'] + 0.0:.3g}" if weighed else "n/a",
        )
    Console(width=max(Console().width, 110)).print(table)
    return 0


# ------------------------------------------------------------ planning and the demo


def _models(text: str) -> list[str]:
    from .contacts.area import AREA_MODELS

    names = [m.strip() for m in text.split(",") if m.strip()]
    bad = [m for m in names if m not in AREA_MODELS]
    if not names or bad:
        raise InvalidInputError(
            f"--model: expected names from {', '.join(AREA_MODELS)} separated by commas, "
            f"got {text!r}"
        )
    return names


def _check_counts(args: argparse.Namespace, *names: str) -> None:
    """Counts must be >= 1; checked before any work starts, with the option's name."""
    from . import _validate

    for name in names:
        _validate.integer(f"--{name.replace('_', '-')}", getattr(args, name), minimum=1)


def _plan_text(plan: dict[str, Any]) -> str:
    """A plan (:meth:`~wrenchspace.planning.Plan.to_dict`) as text."""
    lines = [
        f"{plan['object']}: {plan['candidates']} antipodal candidates, "
        f"{plan['settings']['robust']} samples each"
    ]
    for pose in plan["poses"]:
        lines.append(
            f"  pose {pose['index']} (probability {pose['probability']:.3f}, "
            f"{pose['candidates']} candidates clear of the table)"
        )
        for model, grasps in pose["grasps"].items():
            if not grasps:
                lines.append(f"    {model}: no grasp holds")
            for rank, x in enumerate(grasps, 1):
                c = np.round(1e3 * np.asarray(x["center"]), 1).tolist()
                a = np.round(np.asarray(x["axis"]), 3).tolist()
                lines.append(
                    f"    {model} #{rank}: Q = {x['q']:.2f} [{x['low']:.2f}, {x['high']:.2f}]  "
                    f"centre {c} mm  axis {a}"
                )
    return "\n".join(lines)


def _progress(description: str, total: int, quiet: bool, unit: str = "it"):
    """A rich progress bar on stderr (nothing with ``quiet``): count, mean rate in ``unit``
    per second since the bar started (work done before it, e.g. resumed, is not counted),
    elapsed time and the ETA at that rate."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        ProgressColumn,
        TimeElapsedColumn,
    )
    from rich.text import Text

    def rate(task: Any) -> float | None:
        done = task.completed - task.fields.get("initial", 0)
        return done / task.elapsed if task.elapsed and done > 0 else None

    class Rate(ProgressColumn):
        def render(self, task: Any) -> Text:
            r = rate(task)
            return Text(f"{r:.1f} {unit}/s" if r else f"- {unit}/s", style="cyan")

    class Eta(ProgressColumn):
        def render(self, task: Any) -> Text:
            r = rate(task)
            if task.total is None or not r:
                return Text("eta -:--:--", style="cyan")
            left = int(max(task.total - task.completed, 0) / r)
            return Text(f"eta {left // 3600}:{left // 60 % 60:02d}:{left % 60:02d}", style="cyan")

    bar = Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        Rate(),
        TimeElapsedColumn(),
        Eta(),
        console=Console(stderr=True),
        disable=quiet,
        transient=False,
    )
    task = bar.add_task(description, total=total, initial=0)
    return bar, task


def _plan_inputs(args: argparse.Namespace) -> list[Any]:
    """The objects of ``plan``: bundled names (``--object A,B`` or ``all``) and mesh files."""
    from .bundled import bundled, bundled_names
    from .objects import DEFAULT_MU, load_object

    names = [n.strip() for n in (args.object or "").split(",") if n.strip()]
    if names == ["all"]:
        names = bundled_names()
    bad = [n for n in names if n not in bundled_names()]
    if bad:
        raise InvalidInputError(
            f"--object: expected names from {', '.join(bundled_names())} (or 'all'), "
            f"got {', '.join(map(repr, bad))}"
        )
    if not names and not args.mesh:
        raise InvalidInputError("MESH/--object: give mesh files or --object NAME[,NAME...]")
    mu = DEFAULT_MU if args.mu is None else args.mu
    return [bundled(n) for n in names] + [
        load_object(m, scale=args.scale, mass=args.mass, mu=mu) for m in args.mesh
    ]


def _demo_progress(bar: Any, task: Any, offset: int, size: int, done: int, total: int) -> None:
    """One object's share ``size`` of the demo's bar, starting at ``offset``."""
    bar.update(task, completed=offset + done * size / max(total, 1))


def _scaled_progress(bar: Any, task: Any, scale: int, done: int, total: int) -> None:
    bar.update(task, completed=done * scale)


class _LazyBar:
    """A progress bar (:func:`_progress`) that appears at the first update, so that errors
    found before any work are not printed under an empty bar."""

    def __init__(self, description: str, quiet: bool, unit: str) -> None:
        self.args = (description, 1, quiet, unit)
        self.bar: Any = None  # the rich Progress, once shown
        self.task: Any = None

    def update(self, done: int, total: int) -> None:
        if self.bar is None:
            self.bar, self.task = _progress(*self.args)
            self.bar.update(self.task, completed=done, total=total, initial=done)
            self.bar.start()
        self.bar.update(self.task, completed=done, total=total)

    def __enter__(self) -> _LazyBar:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.bar.stop()


def _cmd_plan(args: argparse.Namespace) -> int:
    from .grippers import YUMI, read_gripper
    from .planning import object_seed, plan_grasps
    from .robust import Uncertainty

    _check_counts(args, "top", "poses", "robust", "candidates")
    objects = _plan_inputs(args)
    if len(objects) > 1 or args.out:
        return _plan_batch(args, objects)
    obj = objects[0]
    if args.gripper == "suction":
        return _plan_suction(args, obj)
    gripper = read_gripper(args.gripper) if args.gripper else YUMI
    models = _models(args.model)
    uncertainty = Uncertainty(sigma_r=args.sigma_r)
    bar, task = _progress(f"planning {obj.name}", args.candidates, args.json)
    with bar:
        plan = plan_grasps(
            obj,
            gripper,
            models,
            poses=args.poses,
            top=args.top,
            candidates=args.candidates,
            robust=args.robust,
            uncertainty=uncertainty,
            rng=object_seed(args.seed, obj.name),
            patch_method=args.patch,
            settle=args.settle,
            lift_accel=args.lift_accel,
            progress=lambda done, total: bar.update(task, completed=done, total=total),
        )
    out = plan.to_dict()
    if args.plot:
        from .plotting import plan_figure

        out["plot"] = str(plan_figure(plan, obj.mesh, gripper, args.plot, obj))
    if args.json:
        print(json.dumps(out))
    else:
        print(_plan_text(plan.to_dict()))
        if args.plot:
            print(f"  figure: {out['plot']}")
    return 0


def _plan_batch(args: argparse.Namespace, objects: list[Any]) -> int:
    """``plan`` on several objects: the engine, its store, one plan per object."""
    from .engine import plan_objects
    from .grippers import read_gripper

    if not args.out:
        raise InvalidInputError("--out: several objects need a results folder (--out RESULTS)")
    if args.gripper == "suction":
        raise InvalidInputError("--gripper suction: plans one object at a time, without --out")
    if args.plot:
        raise InvalidInputError("--plot: draws one object's plan, without --out")
    quiet = args.quiet or args.json
    with _LazyBar(f"planning {len(objects)} objects", quiet, "objects") as bar:
        run = plan_objects(
            objects,
            args.out,
            gripper=read_gripper(args.gripper) if args.gripper else None,
            models=_models(args.model),
            poses=args.poses,
            top=args.top,
            candidates=args.candidates,
            robust=args.robust,
            sigma_r=args.sigma_r,
            seed=args.seed,
            patch=args.patch,
            settle=args.settle,
            lift_accel=args.lift_accel,
            engine=args.engine,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=bar.update,
        )
    if args.json:
        print(
            json.dumps(
                {
                    "out": str(run.folder),
                    "computed": run.computed,
                    "skipped": run.skipped,
                    "seconds": run.seconds,
                    "engine": run.engine,
                    "workers": run.workers,
                    "plans": run.plans,
                }
            )
        )
    elif not args.quiet:
        for plan in run.plans.values():
            print(_plan_text(plan))
        print(
            f"planned {len(run.plans)} objects ({run.computed} computed, {run.skipped} already "
            f"done) with {run.engine} x {run.workers} in {run.seconds:.1f} s; plans in "
            f"{run.folder}"
        )
    return 0


def demo_rows(
    out_dir: Any, candidates: int, robust: int, quiet: bool, seed: int = 0
) -> list[dict[str, Any]]:
    """Plan on every bundled object with the point model and 6DFC (the ``demo`` data);
    figures go to ``out_dir``."""
    from pathlib import Path

    from .bundled import bundled, bundled_names
    from .grippers import YUMI
    from .jaws import ClosingFailed, jaw_contacts, warm_up
    from .planning import plan_grasps
    from .plotting import grasp_figure, plan_figure

    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(f"--out: cannot create {str(out)!r} ({exc})") from None
    warm_up()
    names = bundled_names()
    rows = []
    bar, task = _progress("demo: planning", candidates * len(names), quiet)
    with bar:
        for k, name in enumerate(names):
            obj = bundled(name)
            start = time.perf_counter()
            plan = plan_grasps(
                obj,
                YUMI,
                ["point", "6dfc"],
                poses=3,
                top=3,
                candidates=candidates,
                robust=robust,
                rng=seed,
                progress=functools.partial(_demo_progress, bar, task, k * candidates, candidates),
            )
            seconds = time.perf_counter() - start
            figures = [str(plan_figure(plan, obj.mesh, YUMI, out / f"{name}_plan.png", obj))]
            best = [p.grasps["6dfc"][0] for p in plan.poses if p.grasps["6dfc"]]
            if best:
                top = max(best, key=lambda x: (x.q, x.margin))
                try:
                    jc = jaw_contacts(obj, top.grasp, YUMI, "6dfc", rng=seed)
                except ClosingFailed:  # held in some samples, not at the nominal grasp
                    jc = None
                if jc is not None:
                    figure = grasp_figure(jc, obj.mesh, out / f"{name}_patch.png", YUMI)
                    figures.append(str(figure))
            for pose in plan.poses:
                rows.append(
                    {
                        "object": name,
                        "mass": obj.mass,
                        "pose": pose.index,
                        "probability": pose.probability,
                        "candidates": pose.candidates,
                        "point": [x.q for x in pose.grasps["point"]],
                        "6dfc": [x.q for x in pose.grasps["6dfc"]],
                        "seconds": seconds,
                        "figures": figures,
                    }
                )
    return rows


def _cmd_demo(args: argparse.Namespace) -> int:
    _check_counts(args, "robust", "candidates")
    rows = demo_rows(args.out, args.candidates, args.robust, args.json, args.seed)
    if args.json:
        print(json.dumps(rows))
        return 0
    from rich.console import Console
    from rich.table import Table

    def qs(values: list[float]) -> str:
        return " ".join(f"{v:.2f}" for v in values) if values else "-"

    table = Table(
        title="wrenchspace demo: grasps planned on the bundled objects (YuMi-like gripper)",
        caption=f"Q: reliability of the top 3 grasps per stable pose ({args.robust} Monte "
        "Carlo samples, sigma_r = 3 mm) with soft point contacts (point) and 6D friction "
        "cones (6dfc); '-': no grasp held. Figures in " + str(args.out),
    )
    for col in ("object", "mass g", "pose", "p", "clear", "point Q", "6dfc Q"):
        table.add_column(col, no_wrap=True)
    for r in rows:
        table.add_row(
            r["object"],
            f"{1e3 * r['mass']:.0f}",
            str(r["pose"]),
            f"{r['probability']:.2f}",
            str(r["candidates"]),
            qs(r["point"]),
            qs(r["6dfc"]),
        )
    Console(width=max(Console().width, 100)).print(table)
    return 0


def _cmd_objects(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .bundled import bundled, bundled_names

    rows = []
    for name in bundled_names():
        obj = bundled(name)
        row = {
            "name": name,
            "faces": len(obj.mesh.faces),
            "mass": obj.mass,
            "mu": obj.mu,
            "size": obj.mesh.extents.tolist(),
        }
        if args.export:
            path = Path(args.export)
            try:
                path.mkdir(parents=True, exist_ok=True)
                obj.mesh.export(path / f"{name}.stl")
            except OSError as exc:
                raise InvalidInputError(
                    f"--export: cannot write to {str(path)!r} ({exc})"
                ) from None
            row["file"] = str(path / f"{name}.stl")
        rows.append(row)
    if args.json:
        print(json.dumps(rows))
    else:
        for r in rows:
            size = " x ".join(f"{1e3 * v:.0f}" for v in r["size"])
            extra = f"  -> {r['file']}" if "file" in r else ""
            print(
                f"{r['name']:<8} {size} mm, {1e3 * r['mass']:.0f} g, mu {r['mu']}, "
                f"{r['faces']} faces{extra}"
            )
    return 0


def _floats(name: str, text: str | None) -> list[float]:
    if not text:
        return []
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InvalidInputError(
            f"{name}: expected numbers separated by commas, got {text!r}"
        ) from None
    if not values or not all(np.isfinite(values)) or min(values) <= 0:
        raise InvalidInputError(f"{name}: expected positive numbers, got {text!r}")
    return values


def _eval_models(args: argparse.Namespace) -> list[Any]:
    from .contacts.area import Reach, area_model

    return [Reach(k=args.reach_k) if n == "reach" else area_model(n) for n in _models(args.models)]


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from .evaluation import (
        cross_validate,
        cv_predictions,
        evaluate,
        parameter_grid,
        predict,
        read_dataset,
        score_thresholds,
        write_predictions,
    )
    from .robust import Uncertainty

    _check_counts(args, "robust")
    if args.reach_k is not None and args.reach_k < 1:
        raise InvalidInputError(f"--reach-k: must be >= 1, got {args.reach_k}")
    if args.results:
        return _evaluate_stored(args, read_dataset(args.dataset))
    if args.gripper == "suction":
        return _evaluate_suction(args)
    models = _eval_models(args)
    names = [m.name for m in models]
    grid = parameter_grid(
        _floats("--cv-mu", args.cv_mu),
        _floats("--cv-modulus", args.cv_modulus),
        _floats("--cv-sigma-r", args.cv_sigma_r),
    )
    dataset = read_dataset(args.dataset)
    n = len(dataset.grasps)
    threshold, ar_t = score_thresholds(args.score)
    if args.threshold is not None:
        threshold = args.threshold
    bar, task = _progress(f"evaluating {n} grasps", n, args.json)
    with bar:
        scores = predict(
            dataset,
            models,
            robust=args.robust,
            uncertainty=Uncertainty(sigma_r=args.sigma_r),
            rng=args.seed,
            patch_method=args.patch,
            settle=args.settle,
            lift_accel=args.lift_accel,
            score=args.score,
            progress=lambda done, total: bar.update(task, completed=done),
        )
        cv = {}
        if args.cv:
            for m in models:
                task_cv = bar.add_task(f"cross-validating {m.name}", total=len(grid) * n)
                preds = cv_predictions(
                    dataset,
                    m,
                    grid,
                    robust=args.robust,
                    rng=args.seed,
                    patch_method=args.patch,
                    settle=args.settle,
                    lift_accel=args.lift_accel,
                    score=args.score,
                    progress=functools.partial(_scaled_progress, bar, task_cv, n),
                )
                cv[m.name] = cross_validate(dataset.labels, dataset.object_names, preds, threshold)
    metrics = evaluate(
        dataset.labels, scores, dataset.object_names, names, threshold, ar_thresholds=ar_t
    )
    out: dict[str, Any] = {
        "dataset": str(args.dataset),
        "grasps": n,
        "objects": sorted(dataset.objects),
        "successes": int(np.sum(dataset.labels >= 0.5)),
        "settings": {
            "robust": args.robust,
            "sigma_r": args.sigma_r,
            "seed": args.seed,
            "threshold": threshold,
            "reach_k": args.reach_k,
            "settle": args.settle,
            "lift_accel": args.lift_accel,
            "score": args.score,
        },
        "metrics": metrics,
    }
    if cv:
        out["cross_validation"] = {
            name: {
                "chosen": {o: list(p) for o, p in c.chosen.items()},
                "mAP": c.metrics["mAP"],
                "mAR": c.metrics["mAR"],
                "grid": [list(g) for g in grid],
            }
            for name, c in cv.items()
        }
    if args.predictions:
        rows = zip(dataset.grasps, scores, strict=True)
        out["predictions"] = str(write_predictions(args.predictions, rows, names))
    if args.plot:
        from .plotting import evaluation_figure

        out["plot"] = str(evaluation_figure(dataset.labels, scores, names, metrics, args.plot))
    if args.json:
        print(json.dumps(out))
        return 0
    print(
        f"{n} grasps on {len(dataset.objects)} objects, {out['successes']} successes; "
        f"{args.robust} samples per grasp; settling {args.settle}, lift acceleration "
        f"{args.lift_accel:g} m/s^2; score: {args.score}, holds at >= {threshold:g}"
    )
    width = max(8, *(len(name) for name in metrics))
    print(
        f"{'model':<{width}} {'mAP':>6} {'mAR':>6} {'prec':>6} {'recall':>6} {'acc':>6} "
        f"{'ROC AUC':>8} {'Spearman':>9}"
    )
    for name, m in metrics.items():
        print(
            f"{name:<{width}} {m['mAP']:6.3f} {m['mAR']:6.3f} {m['precision']:6.3f} "
            f"{m['recall']:6.3f} {m['accuracy']:6.3f} {m['roc_auc']:8.3f} {m['spearman']:9.3f}"
        )
    for name, c in cv.items():
        print(f"cross-validated {name}: mAP {c.metrics['mAP']:.3f}, mAR {c.metrics['mAR']:.3f}")
        for o, p in c.chosen.items():
            print(f"  without {o}: mu {p[0]}, modulus {p[1]}, sigma_r {p[2]}")
    for key in ("predictions", "plot"):
        if key in out:
            print(f"{key}: {out[key]}")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .bundled import bundled
    from .evaluation import LabelledGrasp, read_dataset, write_dataset
    from .grippers import YUMI, read_gripper
    from .objects import DEFAULT_MU, load_object
    from .robust import Uncertainty
    from .sampling import antipodal_grasps
    from .sim import SimSettings, simulate_trials

    _check_counts(args, "trials", "grasps")
    source = Path(args.source) if args.source else None
    if bool(source) == bool(args.object):
        raise InvalidInputError("SOURCE/--object: give a mesh, a dataset or --object NAME")
    if source is not None and source.is_dir():
        ds = read_dataset(source)
        objects, gripper = ds.objects, ds.gripper
        jobs = [(g.object, g.grasp, g.gravity, g.force) for g in ds.grasps]
    else:
        obj = (
            bundled(args.object)
            if args.object or source is None
            else load_object(
                source,
                scale=args.scale,
                mass=args.mass,
                mu=DEFAULT_MU if args.mu is None else args.mu,
            )
        )
        gripper = read_gripper(args.gripper) if args.gripper else YUMI
        objects = {obj.name: obj}
        grasps = antipodal_grasps(obj, gripper, args.grasps, rng=args.seed)
        g = np.array([0.0, 0.0, -9.81])
        jobs = [(obj.name, x, g, args.force) for x in grasps]
    u = Uncertainty(sigma_r=args.sigma_r)
    settings = SimSettings(hold_time=args.hold_time)
    rows = []
    bar, task = _progress(f"simulating {len(jobs)} grasps", len(jobs), args.json)
    start = time.perf_counter()
    with bar:
        for i, (name, grasp, g, force) in enumerate(jobs):
            rate, _ = simulate_trials(
                objects[name],
                grasp,
                gripper,
                trials=args.trials,
                uncertainty=u,
                gravity=g,
                force=force,
                settings=settings,
                rng=[args.seed, i],
            )
            rows.append(LabelledGrasp(name, grasp, rate, np.asarray(g, dtype=float), force))
            bar.update(task, completed=i + 1)
    seconds = time.perf_counter() - start
    try:
        out = write_dataset(args.out, objects, rows, gripper)
    except OSError as exc:
        raise InvalidInputError(f"--out: cannot write {args.out!r} ({exc})") from None
    summary = {
        "out": str(out),
        "grasps": len(rows),
        "trials": args.trials,
        "mean_success": float(np.mean([r.label for r in rows])) if rows else float("nan"),
        "seconds_per_grasp": seconds / max(len(rows), 1),
    }
    if args.json:
        print(json.dumps(summary))
    else:
        print(
            f"simulated {summary['grasps']} grasps x {args.trials} trials: mean success "
            f"{summary['mean_success']:.2f}, {summary['seconds_per_grasp']:.2f} s per grasp; "
            f"dataset written to {out}"
        )
    return 0


def _load_mesh_object(args: argparse.Namespace) -> Any:
    from .bundled import bundled
    from .objects import DEFAULT_MU, load_object

    if bool(getattr(args, "mesh", None)) == bool(getattr(args, "object", None)):
        raise InvalidInputError("MESH/--object: give a mesh file or --object NAME, not both")
    if args.object:
        return bundled(args.object)
    return load_object(
        args.mesh, scale=args.scale, mass=args.mass, mu=DEFAULT_MU if args.mu is None else args.mu
    )


def _cmd_suction(args: argparse.Namespace) -> int:
    from .grasps import SuctionGrasp
    from .grippers import BELLOWS_20MM, read_cup
    from .suction import METRICS, nearest_surface_normal, suction_metrics

    obj = _load_mesh_object(args)
    cup = read_cup(args.cup) if args.cup else BELLOWS_20MM
    point = np.asarray(args.point, dtype=float) * args.scale
    if args.approach is None:
        approach = nearest_surface_normal(obj, point)[1]
    else:
        approach = np.asarray(args.approach, dtype=float)
    grasp = SuctionGrasp(point, approach)
    metrics = (
        METRICS if args.metric == "all" else (() if args.metric == "seal" else (args.metric,))
    )
    _check_counts(args, "samples")
    mass = args.mass if args.mass is not None else obj.mass
    out = suction_metrics(
        obj,
        grasp,
        cup,
        metrics=tuple(metrics),
        mass=mass,
        gravity=args.g * _unit(args.gravity_dir),
        n=args.samples,
        model=args.model,
        rng=args.seed,
    )
    out = {"grasp": grasp.to_dict(), "cup": cup.to_dict(), "mass": mass, **out}
    if args.json:
        print(json.dumps(out, default=float))
        return 0
    seal = out["seal"]
    verdict = "seals" if seal["formed"] else f"does NOT seal ({seal['reason']})"
    stretch = seal["max_stretch"]
    print(
        f"suction at {np.round(1e3 * grasp.point, 2).tolist()} mm along "
        f"{np.round(grasp.approach, 3).tolist()}: the cup {verdict}; largest spring stretch "
        f"{'n/a' if not np.isfinite(stretch) else f'{100 * stretch:.2f} %'} "
        f"(limit {100 * cup.max_stretch:.0f} %)"
    )
    for m in METRICS:
        if m in out:
            extra = ""
            if m == "rwr":
                lo, hi = out["rwr_interval"]
                extra = f"  [{lo:.2f}, {hi:.2f}], {args.samples} samples"
            print(f"  {m}: {out[m]:.4g}{extra}")
    return 0


def _unit(v: Any) -> np.ndarray:
    g = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(g)) or not np.linalg.norm(g) > 0:
        raise InvalidInputError(f"--gravity-dir: must be a non-zero direction, got {g.tolist()}")
    return g / np.linalg.norm(g)


def _plan_suction(args: argparse.Namespace, obj: Any) -> int:
    from .grippers import BELLOWS_20MM, read_cup
    from .suction import plan_suction

    cup = read_cup(args.cup) if args.cup else BELLOWS_20MM
    metric = args.metric
    bar, task = _progress(f"planning suction on {obj.name}", args.candidates, args.json)
    with bar:
        plan = plan_suction(
            obj,
            cup,
            metric=metric,
            poses=args.poses,
            top=args.top,
            candidates=args.candidates,
            n=args.robust,
            rng=args.seed,
            progress=lambda done, total: bar.update(task, completed=done, total=total),
        )
    out = plan.to_dict()
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{obj.name}: {plan.candidates} suction targets ranked by {metric}")
    for k, (_, prob, top) in enumerate(plan.poses):
        print(f"  pose {k} (probability {prob:.3f})")
        if not top:
            print("    no target scores above 0")
        for rank, (g, score) in enumerate(top, 1):
            print(
                f"    #{rank}: {metric} = {score:.3g}  point "
                f"{np.round(1e3 * g.point, 1).tolist()} mm  approach "
                f"{np.round(g.approach, 3).tolist()}"
            )
    return 0


def _evaluate_stored(args: argparse.Namespace, dataset: Any) -> int:
    from .engine import read_results
    from .evaluation import evaluate, score_thresholds

    params, results = read_results(args.results)
    names = [m for m in params.get("models", []) if m in results]
    missing = [r for m in names for r in range(len(dataset.grasps)) if r not in results[m]]
    if not names or missing or params.get("grasps") != len(dataset.grasps):
        raise InvalidInputError(
            f"--results: {args.results!r} does not hold every grasp of this dataset "
            "(run 'wrenchspace label' to completion first)"
        )
    scores = np.array([[results[m][i] for m in names] for i in range(len(dataset.grasps))])
    threshold, ar_t = score_thresholds(params.get("score", "reliability"))
    threshold = threshold if args.threshold is None else args.threshold
    metrics = evaluate(
        dataset.labels, scores, dataset.object_names, names, threshold, ar_thresholds=ar_t
    )
    out = {
        "dataset": str(args.dataset),
        "results": args.results,
        "grasps": len(scores),
        "settings": params,
        "metrics": metrics,
    }
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{len(scores)} grasps, stored predictions from {args.results}")
    for name, m in metrics.items():
        print(f"{name:<8} mAP {m['mAP']:.3f}  mAR {m['mAR']:.3f}  ROC AUC {m['roc_auc']:.3f}")
    return 0


def _evaluate_suction(args: argparse.Namespace) -> int:
    from .evaluation import evaluate, predict_suction, read_dataset, write_predictions
    from .grippers import BELLOWS_20MM, read_cup
    from .suction import METRICS

    names = [m.strip() for m in args.models.split(",") if m.strip()]
    if args.models == "point,reach,mfe,6dfc":
        names = list(METRICS)
    bad = [m for m in names if m not in METRICS]
    if not names or bad:
        raise InvalidInputError(
            f"--models: suction metrics are {', '.join(METRICS)}; got {args.models!r}"
        )
    cup = read_cup(args.cup) if args.cup else BELLOWS_20MM
    dataset = read_dataset(args.dataset)
    n = len(dataset.grasps)
    bar, task = _progress(f"evaluating {n} suction grasps", n, args.json)
    with bar:
        scores = predict_suction(
            dataset,
            names,
            cup,
            robust=args.robust,
            rng=args.seed,
            progress=lambda done, total: bar.update(task, completed=done),
        )
    threshold = 0.5 if args.threshold is None else args.threshold
    metrics = evaluate(dataset.labels, scores, dataset.object_names, names, threshold)
    out = {"dataset": str(args.dataset), "grasps": n, "gripper": "suction", "metrics": metrics}
    if args.predictions:
        rows = zip(dataset.grasps, scores, strict=True)
        out["predictions"] = str(write_predictions(args.predictions, rows, names))
    if args.plot:
        from .plotting import evaluation_figure

        out["plot"] = str(evaluation_figure(dataset.labels, scores, names, metrics, args.plot))
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{n} suction grasps on {len(dataset.objects)} objects")
    print(f"{'metric':<8} {'mAP':>6} {'mAR':>6} {'acc':>6} {'ROC AUC':>8} {'Spearman':>9}")
    for name, m in metrics.items():
        print(
            f"{name:<8} {m['mAP']:6.3f} {m['mAR']:6.3f} {m['accuracy']:6.3f} "
            f"{m['roc_auc']:8.3f} {m['spearman']:9.3f}"
        )
    return 0


def _cmd_tactile(args: argparse.Namespace) -> int:
    from .tactile import (
        evaluate_predictions,
        example_snapshot,
        plot_snapshot,
        predict_tactile,
        read_snapshot,
        write_snapshot,
    )

    _check_counts(args, "ellipsoid_samples")
    if args.task_wrenches < 0:
        raise InvalidInputError(f"--task-wrenches: must be >= 0, got {args.task_wrenches}")
    if args.sigma < 0:
        raise InvalidInputError(f"--sigma: must be >= 0, got {args.sigma}")
    if bool(args.snapshots) == bool(args.example):
        raise InvalidInputError("SNAPSHOT/--example: give snapshot files or --example")
    snapshots = (
        [example_snapshot()] if args.example else [read_snapshot(p) for p in args.snapshots]
    )
    if args.write_example:
        write_snapshot(snapshots[0], args.write_example)
    results = [
        predict_tactile(
            s,
            sigma=args.sigma,
            task_wrenches=args.task_wrenches,
            samples=args.ellipsoid_samples,
        )
        for s in snapshots
    ]
    out: dict[str, Any] = {
        "settings": {
            "sigma": args.sigma,
            "task_wrenches": args.task_wrenches,
            "ellipsoid_samples": args.ellipsoid_samples,
        },
        "snapshots": [
            {"name": s.name, "label": s.label, **r.to_dict()}
            for s, r in zip(snapshots, results, strict=True)
        ],
    }
    labelled = [
        (r.q, s.label) for s, r in zip(snapshots, results, strict=True) if s.label is not None
    ]
    if len(labelled) >= 2:
        q, y = zip(*labelled, strict=True)
        out["evaluation"] = evaluate_predictions(q, y)
    if args.plot:
        out["plot"] = str(plot_snapshot(results[0], snapshots[0], args.plot))
    if args.sensitivity:
        from .tactile import sensitivity

        out["sensitivity"] = sensitivity(snapshots[0])
    if args.json:
        print(json.dumps(out))
        return 0
    for s, r in zip(snapshots, results, strict=True):
        verdict = "holds" if r.success else "does NOT hold"
        t = {k: 1e3 * v for k, v in r.timings.items()}
        print(
            f"{s.name}: q* = {r.q:.4g}, predicted: the grasp {verdict} (q* > 1)  "
            f"[contacts {t['contacts']:.2f} ms, LP {t['lp']:.2f} ms]"
        )
        for c in r.contacts:
            print(
                f"  {c.pad}: {c.active} active taxels, centre "
                f"{np.round(1e3 * c.centre, 1).tolist()} mm, normal "
                f"{np.round(c.normal, 3).tolist()}, g* {c.g_star:.4g} N, "
                f"tau* {c.tau_star:.4g} N m"
            )
    if "evaluation" in out:
        e = out["evaluation"]
        print(
            f"labelled snapshots: {e['n']}, accuracy {e['accuracy']:.3f}, TPR {e['tpr']:.3f}, "
            f"TNR {e['tnr']:.3f}"
            + (
                f", ROC AUC {e['roc_auc']:.3f}, success {e['tpr_at_fpr']:.2f} at 5 % false "
                f"positives (q* > {e['threshold_at_fpr']:.3g})"
                if "roc_auc" in e
                else ""
            )
        )
    if "sensitivity" in out:
        names = {
            "samples": "ellipsoid samples",
            "sigma": "sigma (m)",
            "mass": "mass offset",
            "mu": "friction offset",
        }
        for key, rows in out["sensitivity"].items():
            cells = ", ".join(f"{x:g}: {q:.3g}" for x, q in rows)
            print(f"q* vs {names[key]}: {cells}")
    if args.plot:
        print(f"figure: {out['plot']}")
    return 0


def _cmd_prehension(args: argparse.Namespace) -> int:
    from .prehension import analyse_trial, compare_conditions, read_layout, read_trial

    layout = read_layout(args.layout)
    results = [analyse_trial(layout, read_trial(t, layout), args.frame) for t in args.trials]
    summaries = [
        {"trial": str(t), **r.summary()} for t, r in zip(args.trials, results, strict=True)
    ]
    out: dict[str, Any] = {"layout": str(args.layout), "frame": args.frame, "trials": summaries}
    if args.compare:
        n = len(results) // 2
        if len(results) < 4 or len(results) % 2:
            raise InvalidInputError(
                "--compare: give an even number of trials, the first half one condition and "
                "the second half the other, paired in order"
            )
        out["compare"] = {
            k: compare_conditions([s[k] for s in summaries[:n]], [s[k] for s in summaries[n:]])
            for k in ("caliber", "intensity")
        }
    if args.plot:
        from .plotting import _pyplot

        plt = _pyplot()
        r = results[0]
        fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
        for name, w in r.wrenches.items():
            axes[0].plot(r.time, w[:, 2], label=f"{name} f_z")
        axes[0].set(ylabel="normal force (N)")
        axes[0].legend(fontsize=7, ncol=3)
        axes[1].plot(r.time, r.caliber)
        axes[1].set(ylabel="grasp caliber")
        axes[2].plot(r.time, r.intensity)
        axes[2].set(ylabel="grasp intensity (N)", xlabel="time (s)")
        fig.tight_layout()
        try:
            fig.savefig(args.plot, dpi=130)
        except (OSError, ValueError) as exc:
            raise InvalidInputError(f"--plot: cannot write {args.plot!r} ({exc})") from None
        finally:
            plt.close(fig)
        out["plot"] = args.plot
    if args.json:
        print(json.dumps(out))
        return 0
    for s in summaries:
        cones = ", ".join(f"{k} {100 * v:.0f} %" for k, v in s["in_cone"].items())
        print(
            f"{s['trial']}: {s['samples']} samples, {args.frame} frame: caliber "
            f"{s['caliber']:.4g}, intensity {s['intensity']:.4g} N, equilibrium residual "
            f"{s['residual']:.3g}, rank {s['rank']}; in the friction cone: {cones}"
        )
    for k, c in out.get("compare", {}).items():
        print(f"{k}: Wilcoxon signed-rank statistic {c['statistic']:.3g}, p = {c['p_value']:.3g}")
    if args.plot:
        print(f"figure: {args.plot}")
    return 0


def _cmd_icr(args: argparse.Namespace) -> int:
    from .icr import (
        ContactGraph,
        ews_approximation,
        grow_regions,
        grow_regions_brute_force,
        parallel_shift_regions,
        prototype_gws,
        random_prototype,
    )

    obj = _load_mesh_object(args)
    graph = ContactGraph.from_object(obj)
    if (args.contacts is None) == (args.random is None):
        raise InvalidInputError(
            "--contacts/--random: give the prototype's vertices or --random SEED"
        )
    if args.contacts is not None:
        bad = [v for v in args.contacts if not 0 <= v < len(graph.points)]
        if bad:
            raise InvalidInputError(
                f"--contacts: vertex indices must be in 0..{len(graph.points) - 1}, got {bad}"
            )
        proto = np.asarray(args.contacts, dtype=np.int64)
    else:
        proto = random_prototype(graph, args.fingers, args.random)
    hull = prototype_gws(graph, proto)
    if args.tws is not None:
        try:
            tws: Any = np.asarray(json.loads(Path(args.tws).read_text()), dtype=float)
        except (OSError, ValueError) as exc:
            raise InvalidInputError(f"--tws: cannot read {args.tws!r} ({exc})") from None
        if tws.ndim != 2 or tws.shape[1] != 6:
            raise InvalidInputError(f"--tws: expected a JSON list of 6-vectors, got {tws.shape}")
    else:
        insphere = float(np.min(-hull.equations[:, -1]))
        tws = 0.5 * insphere if args.tws_radius is None else args.tws_radius
    order = None if args.grow is None else [int(x) for x in args.grow.split(",")]
    fixed = {int(k): [int(proto[int(k)])] for k in (args.fixed or [])}
    start = time.perf_counter()
    if args.method == "qp":
        regions, _, info = grow_regions(
            graph, proto, tws, order=order, fixed=fixed, depth=args.depth
        )
    elif args.method == "shift":
        regions = parallel_shift_regions(graph, proto, tws, depth=args.depth)
        info = {}
    else:
        regions = grow_regions_brute_force(
            graph,
            proto,
            tws,
            order=order,
            fixed=fixed,
            depth=1 if args.depth is None else args.depth,
        )
        info = {}
    seconds = time.perf_counter() - start
    check = ews_approximation(graph, proto, regions, tws)
    out = {
        "object": obj.name,
        "vertices": len(graph.points),
        "method": args.method,
        "prototype": proto.tolist(),
        "tws": tws if np.isscalar(tws) else np.asarray(tws).tolist(),
        "regions": [r.tolist() for r in regions],
        "sizes": [len(r) for r in regions],
        "points": int(sum(len(r) for r in regions)),
        "valid": bool(check.valid),
        "seconds": seconds,
        **info,
    }
    if args.plot:
        from .plotting import _pyplot

        plt = _pyplot()
        fig = plt.figure(figsize=(6, 5))
        ax = fig.add_subplot(projection="3d")
        V = graph.points
        ax.scatter(*V.T, s=1, c="0.8")
        cmap = plt.get_cmap("tab10")
        for k, r in enumerate(regions):
            ax.scatter(*V[r].T, s=8, color=cmap(k % 10), label=f"region {k} ({len(r)})")
            ax.scatter(*V[proto[k]], s=40, color=cmap(k % 10), edgecolor="k")
        ax.legend(fontsize=7, loc="upper left")
        ax.set_title(f"independent contact regions ({args.method}): {out['points']} points")
        fig.tight_layout()
        try:
            fig.savefig(args.plot, dpi=130)
        except (OSError, ValueError) as exc:
            raise InvalidInputError(f"--plot: cannot write {args.plot!r} ({exc})") from None
        finally:
            plt.close(fig)
        out["plot"] = args.plot
    if args.json:
        print(json.dumps(out, default=float))
        return 0
    tws_text = (
        f"ball of radius {tws:.4g}" if isinstance(tws, (int, float)) else f"{len(tws)} wrenches"
    )
    print(f"{obj.name}: {len(graph.points)} vertices, prototype {proto.tolist()}, TWS {tws_text}")
    print(
        f"{args.method}: {out['points']} points in {len(regions)} regions {out['sizes']}, "
        f"{seconds:.3f} s; Algorithm 1 on the result: {'valid' if check.valid else 'INVALID'}"
    )
    if args.plot:
        print(f"figure: {args.plot}")
    return 0


def _cmd_label(args: argparse.Namespace) -> int:
    from .engine import label_dataset
    from .grippers import read_cup

    _check_counts(args, "robust")
    if args.chunk_size is not None:
        _check_counts(args, "chunk_size")
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    with _LazyBar(f"labelling {args.dataset}", args.quiet or args.json, "grasps") as bar:
        result = label_dataset(
            args.dataset,
            args.out,
            models=models,
            robust=args.robust,
            sigma_r=args.sigma_r,
            seed=args.seed,
            reach_k=args.reach_k,
            patch=args.patch,
            settle=args.settle,
            lift_accel=args.lift_accel,
            score=args.score,
            cup=read_cup(args.cup) if args.cup else None,
            engine=args.engine,
            workers=args.workers,
            scheduler=args.scheduler,
            chunk_size=args.chunk_size,
            progress=bar.update,
        )
    out = {
        "out": str(result.folder),
        "grasps": result.grasps,
        "computed": result.computed,
        "skipped": result.skipped,
        "chunks": result.chunks,
        "seconds": result.seconds,
        "engine": result.engine,
        "workers": result.workers,
        "grasps_per_second": result.grasps_per_second,
    }
    if args.json:
        print(json.dumps(out))
    elif not args.quiet:
        print(
            f"labelled {result.grasps} grasps ({result.computed} computed in {result.chunks} "
            f"chunks, {result.skipped} already done) with {result.engine} x "
            f"{result.workers} in {result.seconds:.1f} s "
            f"({result.grasps_per_second:.1f} grasps/s); results in {result.folder}"
        )
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from .engine import export_results

    path = export_results(args.results, args.file)
    if args.json:
        print(json.dumps({"export": str(path)}))
    else:
        print(f"predictions written to {path}")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from .report import write_report

    path = write_report(args.results, args.out, args.threshold, args.worst)
    if args.json:
        print(json.dumps({"report": str(path)}))
    else:
        print(f"report written to {path}")
    return 0


def _add_engine_options(parser: argparse.ArgumentParser, when: str = "") -> None:
    """--engine, --workers, --scheduler and --quiet of the commands run by the engine."""
    parser.add_argument(
        "--engine",
        choices=("local", "dask"),
        default="local",
        help=f"local process pool, or Dask distributed (extra 'distributed'){when} (local)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes, local or LocalCluster (all cores)",
    )
    parser.add_argument(
        "--scheduler", metavar="ADDR", help="an existing Dask scheduler, e.g. tcp://HOST:8786"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")


def _add_plan_parsers(sub: Any) -> None:
    from .bundled import bundled_names

    pl = sub.add_parser(
        "plan",
        help="the most reliable parallel-jaw grasps in each stable pose",
        description="Sample antipodal grasps on an object, rank them by Monte Carlo "
        "reliability (grasp pose perturbed by --sigma-r) in each of its most probable "
        "stable poses, suppress near-duplicates and print the best (6DFC paper, sec. V-C).",
    )
    pl.add_argument("mesh", nargs="*", metavar="MESH", help="object mesh file(s)")
    pl.add_argument(
        "--object",
        metavar="NAME[,NAME]",
        help=f"bundled object(s): {', '.join(bundled_names())}, or all",
    )
    pl.add_argument(
        "--model",
        default="6dfc",
        help="contact model(s), comma separated: point, reach, mfe, 6dfc",
    )
    pl.add_argument("--top", type=int, default=3, help="grasps per pose and model (3)")
    pl.add_argument("--poses", type=int, default=3, help="most probable stable poses (3)")
    pl.add_argument(
        "--robust",
        type=int,
        default=10,
        metavar="N",
        help="Monte Carlo samples per grasp (10, the paper's N_r)",
    )
    pl.add_argument("--candidates", type=int, default=200, help="antipodal candidates (200)")
    pl.add_argument(
        "--sigma-r",
        type=float,
        default=0.003,
        metavar="M",
        help="grasp position uncertainty per axis, metres (0.003)",
    )
    pl.add_argument(
        "--gripper",
        metavar="FILE|suction",
        help="gripper JSON (default: YuMi-like parallel jaws), or 'suction' to plan suction "
        "targets with --cup",
    )
    pl.add_argument("--cup", metavar="FILE", help="suction cup JSON (with --gripper suction)")
    pl.add_argument(
        "--metric",
        choices=("pc3d", "ss", "wr", "rwr"),
        default="rwr",
        help="suction: the metric that ranks targets (default rwr)",
    )
    pl.add_argument("--mass", type=float, metavar="M", help="object mass, kg")
    pl.add_argument("--mu", type=float, metavar="MU", help="friction coefficient (0.5)")
    pl.add_argument("--scale", type=float, default=1.0, metavar="S", help="mesh units to metres")
    pl.add_argument("--patch", choices=("csg", "clip"), default="clip", help="patch route (clip)")
    _add_closing_args(pl)
    pl.add_argument("--seed", type=int, default=0, help="seed (sampling, perturbations, ties)")
    pl.add_argument("--plot", metavar="FILE", help="save the top grasps per pose as a figure")
    pl.add_argument("--json", action="store_true", help="print one JSON object")
    pl.add_argument(
        "--out",
        metavar="RESULTS",
        help="plan through the engine into a results folder (needed for several objects; "
        "resumable)",
    )
    _add_engine_options(pl, " (with --out)")
    pl.set_defaults(func=_cmd_plan, fields={"results": "--out"})

    d = sub.add_parser(
        "demo",
        help="plan grasps on the bundled objects with point contacts and 6DFC",
        description="The main job: on each bundled object, plan parallel-jaw grasps in its "
        "three most probable stable poses with soft point contacts and with 6D friction "
        "cones, print the reliabilities side by side and write figures (top grasps per "
        "pose, the best 6DFC grasp's patch and cone) to --out.",
    )
    d.add_argument(
        "--out",
        default="wrenchspace-demo",
        metavar="DIR",
        help="folder for the figures (default ./wrenchspace-demo)",
    )
    d.add_argument("--candidates", type=int, default=100, help="candidates per object (100)")
    d.add_argument("--robust", type=int, default=10, metavar="N", help="samples per grasp (10)")
    d.add_argument("--seed", type=int, default=0, help="seed")
    d.add_argument("--json", action="store_true", help="print one JSON list")
    d.set_defaults(func=_cmd_demo)

    su = sub.add_parser(
        "suction",
        help="seal and wrench resistance of a suction grasp (Dex-Net 3.0 model)",
        description="Place a suction cup on a mesh at --point along --approach (default: "
        "the inward normal of the nearest face) and report whether it seals (quasi-static "
        "spring model), and the metrics PC3D, SS, WR and RWR of the Dex-Net 3.0 supplement "
        "with the compliant suction ring contact model.",
    )
    su.add_argument("mesh", nargs="?", metavar="MESH", help="object mesh file")
    su.add_argument("--object", choices=bundled_names(), metavar="NAME", help="a bundled object")
    su.add_argument(
        "--point",
        nargs=3,
        type=float,
        required=True,
        metavar=("X", "Y", "Z"),
        help="target point, mesh units (scaled by --scale)",
    )
    su.add_argument(
        "--approach",
        nargs=3,
        type=float,
        metavar=("AX", "AY", "AZ"),
        help="approach direction, into the object",
    )
    su.add_argument("--cup", metavar="FILE", help="cup JSON (default: a 20 mm bellows cup)")
    su.add_argument(
        "--metric",
        choices=("seal", "pc3d", "ss", "wr", "rwr", "all"),
        default="all",
        help="what to compute (default all)",
    )
    su.add_argument(
        "--model",
        choices=("ring", "soft"),
        default="ring",
        help="contact model: suction ring (default) or soft-finger suction",
    )
    su.add_argument("--samples", type=int, default=50, help="RWR samples (50)")
    su.add_argument("--mass", type=float, metavar="M", help="object mass, kg")
    su.add_argument("--mu", type=float, metavar="MU", help="friction coefficient (0.5)")
    su.add_argument(
        "--gravity-dir",
        nargs=3,
        type=float,
        default=[0.0, 0.0, -1.0],
        metavar=("GX", "GY", "GZ"),
        help="gravity direction, mesh frame (-z)",
    )
    su.add_argument("--g", type=float, default=9.81, help="gravity, m/s^2 (9.81)")
    su.add_argument("--scale", type=float, default=1.0, metavar="S", help="mesh units to metres")
    su.add_argument("--seed", type=int, default=0, help="seed of the RWR samples")
    su.add_argument("--json", action="store_true", help="print one JSON object")
    su.set_defaults(func=_cmd_suction)

    ta = sub.add_parser(
        "tactile",
        help="predict grasp success from tactile snapshots (Krug et al. 2016, q*)",
        description="From a snapshot of a multi-finger hand's tactile pads (poses, "
        "readings, Jacobians, joint torque limits; JSON, see the README), fit each contact, "
        "compute its force limits g* (eq. 5) and tau* (eq. 6), and the task scale q* of the "
        "gravity task augmented by --task-wrenches wrenches on a circle of radius --sigma "
        "(eq. 8): the grasp is predicted to hold when q* > 1. Several labelled snapshots "
        "also give accuracy, TPR, TNR, ROC AUC and the success rate at 5 %% false positives.",
    )
    ta.add_argument("snapshots", nargs="*", metavar="SNAPSHOT.json", help="snapshot files")
    ta.add_argument(
        "--example",
        action="store_true",
        help="use a synthetic three-finger snapshot on the bundled bottle",
    )
    ta.add_argument(
        "--write-example",
        metavar="FILE",
        help="write the (first) snapshot as JSON, e.g. to see the format",
    )
    ta.add_argument(
        "--sigma",
        type=float,
        default=0.02 / 3,
        metavar="S",
        help="radius of the COM uncertainty circle, m (20/3 mm, the paper's)",
    )
    ta.add_argument(
        "--task-wrenches",
        type=int,
        default=20,
        metavar="N",
        help="task wrenches on that circle (20)",
    )
    ta.add_argument(
        "--ellipsoid-samples",
        type=int,
        default=14,
        metavar="K",
        help="vertices of each friction ellipsoid (14)",
    )
    ta.add_argument("--plot", metavar="FILE", help="the tactile images with the contact frames")
    ta.add_argument(
        "--sensitivity",
        action="store_true",
        help="q* of the first snapshot against the ellipsoid samples, sigma, "
        "and mass and friction offsets (the paper's Figs. 8, 12, Table II)",
    )
    ta.add_argument("--json", action="store_true", help="print one JSON object")
    ta.set_defaults(func=_cmd_tactile)

    pr = sub.add_parser(
        "prehension",
        help="grasp caliber and intensity from six-axis digit sensors (Singh & Ambike)",
        description="For each sample of a trial (CSV: time, per digit NAME_fx ... NAME_mz in "
        "the sensor frame, the handle pose handle_x/y/z and handle_qw/qx/qy/qz in the lab), "
        "find each digit's point of wrench application and soft-contact wrench, build the "
        "grasp matrix in the object or the lab frame and compute the grasp caliber (smallest "
        "singular value) and grasp intensity (the squeeze beyond what the load needs). The "
        "layout JSON gives each sensor's pose on the handle, its surface, contact model and "
        "friction, and the handle's mass and COM (see the README).",
    )
    pr.add_argument("trials", nargs="+", metavar="TRIALS.csv", help="trial files")
    pr.add_argument("--layout", required=True, metavar="LAYOUT.json", help="the handle layout")
    pr.add_argument(
        "--frame",
        choices=("object", "lab"),
        default="object",
        help="frame of the grasp matrix (default object)",
    )
    pr.add_argument(
        "--compare",
        action="store_true",
        help="Wilcoxon signed-rank test: first half of the trials vs second half",
    )
    pr.add_argument("--plot", metavar="FILE", help="wrenches and both indices over time")
    pr.add_argument("--json", action="store_true", help="print one JSON object")
    pr.set_defaults(func=_cmd_prehension)

    ic = sub.add_parser(
        "icr",
        help="independent contact regions for form-closure grasps (Krug et al.)",
        description="Grow, around a prototype form-closure grasp of frictionless contacts at "
        "mesh vertices, one region per contact such that any choice of one point per region "
        "resists the task wrench space: qp (Algorithm 1, prioritised growth), shift (the "
        "parallel-shift baseline) or brute (every combination checked; small regions).",
    )
    ic.add_argument("mesh", nargs="?", metavar="MESH", help="object mesh file")
    ic.add_argument("--object", choices=bundled_names(), metavar="NAME", help="a bundled object")
    ic.add_argument(
        "--contacts",
        nargs="+",
        type=int,
        metavar="I",
        help="vertex indices of the prototype's contacts",
    )
    ic.add_argument(
        "--random",
        type=int,
        metavar="SEED",
        help="a random form-closure prototype instead (with --fingers)",
    )
    ic.add_argument("--fingers", type=int, default=7, help="contacts of a random prototype (7)")
    ic.add_argument(
        "--tws-radius",
        type=float,
        metavar="R",
        help="TWS ball radius (default half the prototype's GWS insphere)",
    )
    ic.add_argument("--tws", metavar="FILE", help="TWS as a JSON list of 6-vectors")
    ic.add_argument(
        "--method",
        choices=("qp", "shift", "brute"),
        default="qp",
        help="region method (default qp)",
    )
    ic.add_argument("--depth", type=int, metavar="D", help="largest BFS depth from each contact")
    ic.add_argument("--grow", metavar="ORDER", help="priority order, e.g. 3,0,1,2,4,5,6")
    ic.add_argument(
        "--fixed", nargs="+", type=int, metavar="K", help="regions kept at their prototype contact"
    )
    ic.add_argument("--mass", type=float, help=argparse.SUPPRESS)
    ic.add_argument("--mu", type=float, help=argparse.SUPPRESS)
    ic.add_argument("--scale", type=float, default=1.0, metavar="S", help="mesh units to metres")
    ic.add_argument("--plot", metavar="FILE", help="the regions on the mesh")
    ic.add_argument("--json", action="store_true", help="print one JSON object")
    ic.set_defaults(func=_cmd_icr)

    lb = sub.add_parser(
        "label",
        help="predict every grasp of a dataset in parallel, resumably (local pool or Dask)",
        description="Predict the reliability of every grasp of a labelled dataset under the "
        "models, in chunks on a local process pool (all cores) or on Dask distributed "
        "(--engine dask: a LocalCluster, or --scheduler tcp://HOST:8786). Each finished chunk "
        "is committed to RESULTS/results.sqlite; running the same command again resumes. "
        "Results do not depend on the engine, the workers or the chunking.",
    )
    lb.add_argument("dataset", metavar="DATASET", help="dataset directory")
    lb.add_argument("--out", required=True, metavar="RESULTS", help="results folder")
    lb.add_argument(
        "--models",
        default="6dfc",
        help="comma separated: parallel-jaw models point, reach, mfe, 6dfc, or suction "
        "metrics pc3d, ss, wr, rwr (rows read as suction targets and approaches) (6dfc)",
    )
    lb.add_argument(
        "--robust", type=int, default=10, metavar="N", help="samples per grasp (10; RWR too)"
    )
    lb.add_argument("--cup", metavar="FILE", help="suction cup JSON (suction metrics)")
    lb.add_argument(
        "--sigma-r",
        type=float,
        default=0.003,
        metavar="M",
        help="grasp position uncertainty per axis, metres (0.003)",
    )
    lb.add_argument(
        "--reach-k",
        type=int,
        default=10,
        metavar="K",
        help="REACH: the K largest triangles of each patch (10)",
    )
    lb.add_argument(
        "--patch",
        choices=("csg", "clip"),
        default="clip",
        help="contact patches by clipping in numpy or by manifold3d CSG (clip)",
    )
    _add_closing_args(lb)
    _add_score_arg(lb)
    _add_engine_options(lb)
    lb.add_argument(
        "--chunk-size",
        type=int,
        metavar="N",
        help="grasps per chunk, committed together (up to 100, at least 4 chunks per worker)",
    )
    lb.add_argument(
        "--seed", type=int, default=0, help="seed; each grasp's samples come from it and its row"
    )
    lb.add_argument("--json", action="store_true", help="print one JSON object")
    lb.set_defaults(func=_cmd_label, fields={"results": "--out", "predictions": "--out"})

    ex = sub.add_parser(
        "export",
        help="write a labelling run's predictions as CSV or Parquet",
        description="One row per grasp (row, object, label, q_<model> per model) of a run "
        "stored by 'wrenchspace label', finished or not (grasps not yet done are nan or null). "
        "The format follows the file's extension: .csv, or .parquet (extra 'parquet').",
    )
    ex.add_argument("results", metavar="RESULTS", help="results folder of 'wrenchspace label'")
    ex.add_argument("file", metavar="FILE", help="predictions.csv or predictions.parquet")
    ex.add_argument("--json", action="store_true", help="print one JSON object")
    ex.set_defaults(func=_cmd_export, fields={"predictions": "FILE"})

    rp = sub.add_parser(
        "report",
        help="a self-contained HTML report of a labelling run",
        description="Write one HTML page (figures embedded) for a run stored by "
        "'wrenchspace label': the per-model metrics, precision-recall and success curves, "
        "per-object AP and AR, and pictures of the worst false positives and negatives.",
    )
    rp.add_argument("results", metavar="RESULTS", help="results folder of 'wrenchspace label'")
    rp.add_argument("--out", default="report.html", metavar="FILE", help="the page (report.html)")
    rp.add_argument(
        "--threshold",
        type=float,
        help="decision threshold (default: 0.5 for reliabilities, 1 for load margins)",
    )
    rp.add_argument("--worst", type=int, default=3, help="worst cases shown per kind (3)")
    rp.add_argument("--json", action="store_true", help="print one JSON object")
    rp.set_defaults(func=_cmd_report)

    ev = sub.add_parser(
        "evaluate",
        help="score contact models against a labelled grasp dataset (AP, AR, ROC ...)",
        description="Predict the reliability of every grasp of a labelled dataset (a "
        "directory with grasps.csv, the meshes and gripper.json; see the README) with each "
        "model, and report per-object average precision and recall and their means (mAP, "
        "mAR, as in the 6DFC paper's Table I), precision, recall and accuracy at "
        "--threshold, ROC AUC and Spearman's rank correlation. --cv chooses friction, pad "
        "modulus and sigma_r by leave-one-object-out cross-validation over the given lists.",
    )
    ev.add_argument("dataset", metavar="DATASET", help="dataset directory")
    ev.add_argument(
        "--models",
        default="point,reach,mfe,6dfc",
        help="models, comma separated (default point,reach,mfe,6dfc)",
    )
    ev.add_argument("--robust", type=int, default=10, metavar="N", help="samples per grasp (10)")
    ev.add_argument(
        "--sigma-r",
        type=float,
        default=0.003,
        metavar="M",
        help="grasp position uncertainty per axis, metres (0.003)",
    )
    ev.add_argument(
        "--threshold",
        type=float,
        help="score at or above which a grasp is predicted to hold (reliability: 0.5, margin: 1)",
    )
    ev.add_argument(
        "--reach-k",
        type=int,
        default=10,
        metavar="K",
        help="REACH keeps the K largest triangles per patch (10, as in the paper)",
    )
    ev.add_argument(
        "--predictions",
        metavar="FILE.csv",
        help="write one row per grasp with its reliability under each model",
    )
    ev.add_argument("--plot", metavar="FILE", help="save precision-recall and success curves")
    ev.add_argument(
        "--results",
        metavar="RESULTS",
        help="use the predictions stored by 'wrenchspace label' instead of computing",
    )
    ev.add_argument("--cv", action="store_true", help="leave-one-object-out cross-validation")
    ev.add_argument(
        "--cv-mu", metavar="LIST", help="friction values to choose from, e.g. 0.3,0.5,0.8"
    )
    ev.add_argument("--cv-modulus", metavar="LIST", help="pad moduli to choose from, Pa")
    ev.add_argument("--cv-sigma-r", metavar="LIST", help="sigma_r values to choose from, m")
    ev.add_argument("--patch", choices=("csg", "clip"), default="clip", help="patch route (clip)")
    _add_closing_args(ev)
    _add_score_arg(ev)
    ev.add_argument(
        "--gripper",
        choices=("jaws", "suction"),
        default="jaws",
        help="jaws (parallel-jaw models, default) or suction (rows are suction grasps; "
        "--models then names metrics: pc3d, ss, wr, rwr)",
    )
    ev.add_argument("--cup", metavar="FILE", help="suction cup JSON (with --gripper suction)")
    ev.add_argument("--seed", type=int, default=0, help="seed")
    ev.add_argument("--json", action="store_true", help="print one JSON object")
    ev.set_defaults(func=_cmd_evaluate, fields={"results": "--results"})

    si = sub.add_parser(
        "simulate",
        help="label grasps in MuJoCo and write a dataset (extra 'sim')",
        description="Label grasps by simulation: the compliant jaws close on the object "
        "with the closing force, gravity acts, and a trial succeeds if the object stays "
        "(within 5 mm and 10 degrees). Each grasp's label is its success rate over --trials "
        "perturbed trials. SOURCE is a mesh (grasps are sampled: --grasps) or a dataset "
        "directory (its grasps are relabelled). Writes the dataset format that 'evaluate' "
        "reads. MuJoCo collides meshes by their convex hulls.",
    )
    si.add_argument("source", nargs="?", metavar="SOURCE", help="mesh file or dataset folder")
    si.add_argument("--object", choices=bundled_names(), metavar="NAME", help="a bundled object")
    si.add_argument("--out", required=True, metavar="DATASET", help="dataset folder to write")
    si.add_argument("--grasps", type=int, default=50, help="antipodal grasps to sample (50)")
    si.add_argument("--trials", type=int, default=5, help="perturbed trials per grasp (5)")
    si.add_argument(
        "--sigma-r",
        type=float,
        default=0.003,
        metavar="M",
        help="grasp position uncertainty per axis, metres (0.003)",
    )
    si.add_argument("--force", type=float, metavar="F", help="closing force, N")
    si.add_argument(
        "--hold-time", type=float, default=0.5, metavar="S", help="seconds under gravity (0.5)"
    )
    si.add_argument("--gripper", metavar="FILE", help="gripper JSON (default: YuMi-like)")
    si.add_argument("--mass", type=float, metavar="M", help="object mass, kg")
    si.add_argument("--mu", type=float, metavar="MU", help="friction coefficient (0.5)")
    si.add_argument("--scale", type=float, default=1.0, metavar="S", help="mesh units to metres")
    si.add_argument("--seed", type=int, default=0, help="seed")
    si.add_argument("--json", action="store_true", help="print one JSON object")
    si.set_defaults(func=_cmd_simulate, fields={"dataset": "--out"})

    o = sub.add_parser(
        "objects",
        help="the bundled test objects",
        description="List the bundled objects; --export writes them as STL.",
    )
    o.add_argument("--export", metavar="DIR", help="write each object as DIR/NAME.stl")
    o.add_argument("--json", action="store_true", help="print one JSON list")
    o.set_defaults(func=_cmd_objects)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``wrenchspace`` command."""
    parser = _Parser(
        prog="wrenchspace",
        description="Analytic grasp analysis with soft and area contacts: contact wrench "
        "sets, grasp wrench spaces and quality metrics.",
    )
    parser.add_argument("--version", action="version", version=f"wrenchspace {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    metrics_help = "; ".join(f"{k}: {v[1]}" for k, v in METRICS.items())
    q = sub.add_parser(
        "quality",
        help="compute one quality metric of a grasp given as contacts",
        description="Compute a quality metric of a grasp given as a contacts JSON file. "
        "Units are SI; wrenches are [fx fy fz tx ty tz] in the object frame "
        "about the centre of mass. Metrics: " + metrics_help + ".",
    )
    q.add_argument(
        "contacts",
        nargs="?",
        metavar="CONTACTS.json",
        help="contacts file (see the README for its format)",
    )
    q.add_argument(
        "--example",
        choices=example_names(),
        metavar="NAME",
        help=f"use a bundled contacts file instead: {', '.join(example_names())}",
    )
    q.add_argument(
        "--metric",
        required=True,
        choices=list(METRICS),
        metavar="METRIC",
        help=f"one of: {', '.join(METRICS)}",
    )
    q.add_argument(
        "--wrench",
        nargs=6,
        type=float,
        action="append",
        metavar="W",
        help="external wrench to resist, FX FY FZ TX TY TZ (N, N m); task-scale takes several",
    )
    q.add_argument(
        "--gravity",
        type=float,
        metavar="MASS",
        help="add the weight of MASS kg at the COM to the wrenches to resist",
    )
    q.add_argument(
        "--g",
        nargs=3,
        type=float,
        default=list(STANDARD_GRAVITY),
        metavar=("GX", "GY", "GZ"),
        help="gravity in the object frame, m/s^2 (default 0 0 -9.81)",
    )
    q.add_argument(
        "--cone",
        choices=("linear", "exact"),
        default="linear",
        help="linear: each contact's linearisation from the file (default); "
        "exact: second-order cones (resistance only; hull metrics and "
        "task-scale use the V-view)",
    )
    q.add_argument(
        "--norm",
        choices=("L1", "Linf"),
        default="L1",
        help="GWS for ferrari-canny and volume: L1 (sum of normal forces <= 1, "
        "default) or Linf (each normal force <= its max_force)",
    )
    q.add_argument(
        "--torque-scale",
        type=float,
        metavar="S",
        help="factor (1/m) applied to torques by hull metrics (default: the "
        "file's, else 1 / largest COM-to-contact distance)",
    )
    q.add_argument(
        "--solver", metavar="NAME", help="QP back end for resistance: daqp, piqp or clarabel"
    )
    q.add_argument(
        "--release",
        action="store_true",
        help="task-scale: let contacts push with less than max_force "
        "(default: every contact at max_force, as in Krug 2016 eq. 8)",
    )
    q.add_argument("--json", action="store_true", help="print one JSON object")
    q.set_defaults(func=_cmd_quality)

    gp = sub.add_parser(
        "grasp",
        help="does a parallel-jaw grasp on a mesh hold the object? (area contacts)",
        description="Compute the contact patches of a compliant parallel-jaw gripper "
        "closing on a mesh along --axis through --center, model them with an area contact "
        "model and solve the QP of the 6DFC paper (eq. IV.3): can the jaws hold the "
        "object's weight? Models: point (soft point at the patch centre), reach (every "
        "patch triangle a soft contact), mfe (6D friction ellipsoid at the largest "
        "closing force), 6dfc (6D friction cone). Units: metres after --scale, newtons, "
        "kilograms.",
    )
    gp.add_argument("mesh", metavar="MESH", help="object mesh (STL, OBJ, PLY, OFF, GLB ...)")
    gp.add_argument(
        "--center",
        nargs=3,
        type=float,
        required=True,
        metavar=("X", "Y", "Z"),
        help="grasp centre in mesh units (scaled by --scale)",
    )
    gp.add_argument(
        "--axis",
        nargs=3,
        type=float,
        required=True,
        metavar=("AX", "AY", "AZ"),
        help="closing axis (jaw 0 moves along +axis, jaw 1 along -axis)",
    )
    gp.add_argument(
        "--approach",
        nargs=3,
        type=float,
        metavar=("PX", "PY", "PZ"),
        help="approach direction (the pads' height runs along it; default: the mesh axis "
        "least aligned with --axis)",
    )
    gp.add_argument(
        "--model",
        choices=("point", "reach", "mfe", "6dfc", "6dfc-exact"),
        default="6dfc",
        help="contact model (default 6dfc; 6dfc-exact: the patches' exact Coulomb "
        "wrench sets, one cone per triangle piece, solved by Clarabel)",
    )
    gp.add_argument("--gripper", metavar="FILE", help="gripper JSON (default: YuMi-like)")
    gp.add_argument(
        "--force",
        type=float,
        metavar="F",
        help="largest closing force per jaw, N (default: the gripper's max_force)",
    )
    gp.add_argument("--mu", type=float, metavar="MU", help="friction coefficient (default 0.5)")
    gp.add_argument(
        "--mass",
        type=float,
        metavar="M",
        help="object mass, kg (default: --density times the mesh volume)",
    )
    gp.add_argument(
        "--density",
        type=float,
        default=1240.0,
        metavar="RHO",
        help="density for the default mass, kg/m^3 (default 1240, PLA)",
    )
    gp.add_argument(
        "--com",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        help="centre of mass in metres, mesh frame (default: the solid's centroid)",
    )
    gp.add_argument(
        "--gravity-dir",
        nargs=3,
        type=float,
        default=[0.0, 0.0, -1.0],
        metavar=("GX", "GY", "GZ"),
        help="direction of gravity in the mesh frame (default -z)",
    )
    gp.add_argument("--g", type=float, default=9.81, help="gravity, m/s^2 (default 9.81)")
    gp.add_argument(
        "--scale",
        type=float,
        default=1.0,
        metavar="S",
        help="mesh units to metres (0.001 for millimetres); applies to --center too",
    )
    gp.add_argument(
        "--exact",
        action="store_true",
        help="exact conic constraints (Clarabel) instead of the linearisations",
    )
    gp.add_argument(
        "--paper",
        action="store_true",
        help="the 6DFC paper's pipeline as published: the commanded pose (--settle none), "
        "the patch at the pads' largest depth, and the model as published (point: the "
        "ellipsoid at the maximum normal force; reach: the 10 largest triangles; mfe, "
        "6dfc: the plain least-squares fit)",
    )
    gp.add_argument(
        "--conservative",
        action="store_true",
        help="6dfc, mfe: shrink the fitted ellipsoid until its tangent planes stay within "
        "the patch's exact Coulomb set along probe directions (never claims more than the "
        "contact holds; 4-15 %% under it on flat pads, more on curved ones)",
    )
    gp.add_argument(
        "--check-exact",
        action="store_true",
        help="also solve the same patches' exact Coulomb wrench sets (6dfc-exact) and "
        "report their load margin with its certified bracket, and how far the model's "
        "claim is from it",
    )
    gp.add_argument("--reach-k", type=int, metavar="K", help="reach: keep the K largest triangles")
    gp.add_argument(
        "--patch",
        choices=("csg", "clip"),
        default="clip",
        help="how patches are cut from the mesh: clip (numpy clipping of the faces under "
        "the pads, default) or csg (manifold3d Boolean at the settled grasp; same patches)",
    )
    gp.add_argument(
        "--opening",
        type=float,
        metavar="W",
        help="jaw opening before closing, m (default: the gripper's max_opening)",
    )
    _add_closing_args(gp)
    gp.add_argument("--seed", type=int, default=0, help="seed of the limit-surface sampler")
    gp.add_argument("--solver", metavar="NAME", help="QP back end: daqp, piqp or clarabel")
    gp.add_argument("--plot", metavar="FILE", help="save the pressure map and cone projection")
    gp.add_argument("--json", action="store_true", help="print one JSON object")
    gp.set_defaults(func=_cmd_grasp)

    e = sub.add_parser(
        "examples",
        help="every metric on the bundled example grasps (contacts files)",
        description="Evaluate force closure, Ferrari-Canny, caliber and "
        "gravity resistance on each bundled example grasp.",
    )
    e.add_argument("--json", action="store_true", help="print one JSON list")
    e.set_defaults(func=_cmd_examples)

    _add_plan_parsers(sub)
    return parser


#: The command-line names of the library's file and folder fields, for its error messages
#: (the library names its own fields: ``mesh: no such file ...``; a command whose flag for
#: a field differs sets ``fields`` in its parser's defaults).
_FIELDS = {
    "mesh": "MESH",
    "dataset": "DATASET",
    "results": "RESULTS",
    "trials": "TRIALS.csv",
    "snapshot": "SNAPSHOT.json",
    "layout": "--layout",
    "figure": "--plot",
    "predictions": "--predictions",
    "scheduler": "--scheduler",
    "report": "--out",
}


def _in_cli_terms(message: str, fields: dict[str, str]) -> str:
    """``message`` with its leading library field named as the command line names it."""
    field, sep, rest = message.partition(": ")
    names = {**_FIELDS, **fields}
    return f"{names[field]}: {rest}" if sep and field in names else message


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``wrenchspace`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    fields = getattr(args, "fields", {})
    try:
        return args.func(args)
    except SolverError as exc:
        print(f"wrenchspace: solver error: {_in_cli_terms(str(exc), fields)}", file=sys.stderr)
        return 1
    except WrenchSpaceError as exc:
        print(f"wrenchspace: error: {_in_cli_terms(str(exc), fields)}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (``| head``): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the exit's flush does not fail
        return 141


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
