"""``wrenchspace plan``: the most reliable parallel-jaw grasps in each stable pose."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .common import (
    LazyBar,
    add_closing_args,
    add_criterion,
    add_engine_options,
    add_json,
    add_plot,
    add_seed,
    add_sigma_rot,
    add_view,
    check_counts,
    parse_models,
    print_json,
    progress_bar,
    uncertainty_of,
    warn_sizes,
)


def _plan_text(plan: Any) -> str:
    """A :class:`~wrenchspace.planning.Plan` as text (parallel-jaw grasps or suction
    targets)."""
    from ..grasps import SuctionGrasp

    total = sum(p.candidates for p in plan.poses)
    robust = plan.settings["robust"]
    suction = plan.settings.get("gripper") == "suction"
    kind = "suction targets" if suction else "antipodal candidates"
    lines = [f"{plan.object}: {total} {kind}, {robust} samples each"]
    for pose in plan.poses:
        lines.append(
            f"  pose {pose.index} (probability {pose.probability:.3f}, "
            f"{pose.candidates} candidates clear of the table)"
        )
        for model, grasps in pose.grasps.items():
            if not grasps:
                lines.append(f"    {model}: no grasp holds")
            for rank, x in enumerate(grasps, 1):
                g = x.grasp
                c = np.round(1e3 * g.center, 1).tolist()
                ap = np.round(g.approach, 3).tolist()
                where = (
                    f"point {c} mm  approach {ap}"
                    if isinstance(g, SuctionGrasp)
                    else f"centre {c} mm  axis {np.round(g.axis, 3).tolist()}  approach {ap}"
                )
                lines.append(
                    f"    {model} #{rank}: Q = {x.q:.2f} [{x.low:.2f}, {x.high:.2f}]  "
                    f"{where} (object frame)"
                )
    return "\n".join(lines)


def _plan_inputs(args: argparse.Namespace) -> list[Any]:
    """The objects of ``plan``: bundled names (``--object A,B`` or ``all``) and mesh files."""
    from ..bundled import bundled, bundled_names
    from ..objects import DEFAULT_MU, load_object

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


def _cmd_plan(args: argparse.Namespace) -> int:
    from ..grippers import YUMI
    from ..io.grippers import read_gripper

    check_counts(args, "top", "poses", "robust", "candidates")
    objects = _plan_inputs(args)
    gripper = None
    if args.gripper != "suction":
        gripper = read_gripper(args.gripper) if args.gripper else YUMI
        for obj in objects:
            warn_sizes(obj, gripper.max_opening, min(gripper.pad_width, gripper.pad_height),
                       gripper.max_force)  # fmt: skip
    if args.out and Path(args.out).suffix.lower() in (".json", ".csv"):
        return _plan_export(args, objects, gripper)
    if len(objects) > 1 or args.out:
        return _plan_batch(args, objects)
    obj = objects[0]
    if gripper is None:
        return _plan_suction(args, obj)
    plan = _plan_jaws(args, obj, gripper)
    out = plan.to_dict()
    if args.plot:
        from ..plotting import plan_figure

        out["plot"] = str(plan_figure(plan, obj.mesh, gripper, args.plot, obj))
    if args.view:
        from ..view import plan_view

        out["view"] = str(plan_view(plan, obj, gripper, args.view))
    if args.json:
        print_json(out)
    else:
        print(_plan_text(plan))
        if args.plot:
            print(f"  figure: {out['plot']}")
        if args.view:
            print(f"  3D view: {out['view']}")
    return 0


def _plan_jaws(args: argparse.Namespace, obj: Any, gripper: Any) -> Any:
    """One object's parallel-jaw plan, with a progress bar."""
    from ..planning import object_seed, plan_grasps

    models = parse_models(args.model)  # before the bar: a bad input is one line
    uncertainty = uncertainty_of(args)
    bar, task = progress_bar(f"planning {obj.name}", args.candidates, args.json or args.quiet)
    with bar:
        return plan_grasps(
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
            criterion=args.criterion,
            progress=lambda done, total: bar.update(task, completed=done, total=total),
        )


def _plan_export(args: argparse.Namespace, objects: list[Any], gripper: Any) -> int:
    """``plan --out FILE.json|.csv``: every object planned, the plans written as rows with
    the gripper's poses (:func:`~wrenchspace.planning.plan_rows`)."""
    from ..io.plans import write_plans
    from ..planning import plan_rows

    if args.plot or args.view:
        option = "--plot" if args.plot else "--view"
        raise InvalidInputError(f"{option}: shows one plan; not with --out FILE.json|.csv")
    rows = []
    for obj in objects:
        plan = (
            _plan_jaws(args, obj, gripper) if gripper is not None else _suction_plan(args, obj)[0]
        )
        rows += plan_rows(plan, obj, gripper)
        if not args.json and not args.quiet:
            print(_plan_text(plan))
    path = write_plans(args.out, rows)
    if args.json:
        print_json({"out": str(path), "grasps": len(rows), "objects": len(objects)})
    elif not args.quiet:
        print(f"{len(rows)} planned grasps of {len(objects)} objects, with their poses, in {path}")
    return 0


def _plan_batch(args: argparse.Namespace, objects: list[Any]) -> int:
    """``plan`` on several objects: the engine, its store, one plan per object."""
    from ..engine import plan_objects
    from ..io.grippers import read_gripper

    if not args.out:
        raise InvalidInputError("--out: several objects need a results folder (--out RESULTS)")
    if args.gripper == "suction":
        raise InvalidInputError("--gripper suction: plans one object at a time, without --out")
    if args.plot or args.view:
        option = "--plot" if args.plot else "--view"
        raise InvalidInputError(f"{option}: shows one object's plan, without --out")
    quiet = args.quiet or args.json
    with LazyBar(f"planning {len(objects)} objects", quiet, "objects") as bar:
        run = plan_objects(
            objects,
            args.out,
            gripper=read_gripper(args.gripper) if args.gripper else None,
            models=parse_models(args.model),
            poses=args.poses,
            top=args.top,
            candidates=args.candidates,
            robust=args.robust,
            sigma_r=args.sigma_r,
            sigma_rot=args.sigma_rot,
            seed=args.seed,
            patch=args.patch,
            settle=args.settle,
            lift_accel=args.lift_accel,
            criterion=args.criterion,
            engine=args.engine,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=bar.update,
        )
    if args.json:
        print_json(
            {
                "out": str(run.folder),
                "computed": run.computed,
                "skipped": run.skipped,
                "seconds": run.seconds,
                "engine": run.engine,
                "workers": run.workers,
                "plans": {k: p.to_dict() for k, p in run.plans.items()},
            }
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


def _cup(args: argparse.Namespace) -> Any:
    """The suction cup of ``--cup`` (default a 20 mm bellows cup)."""
    from ..grippers import BELLOWS_20MM
    from ..io.grippers import read_cup

    return read_cup(args.cup) if args.cup else BELLOWS_20MM


def _suction_plan(args: argparse.Namespace, obj: Any) -> tuple[Any, dict[str, Any]]:
    """One object's suction plan (the cup's grasp model, ranked by one of the supplement's
    metrics: :func:`~wrenchspace.suction.metric_options`) and the metric's options."""
    from ..planning import object_seed, plan_grasps
    from ..suction import metric_options

    cup = _cup(args)
    options = metric_options(args.metric, args.robust)
    bar, task = progress_bar(
        f"planning suction on {obj.name}", args.candidates, args.json or args.quiet
    )
    with bar:
        plan = plan_grasps(
            obj,
            cup,
            "ring",
            poses=args.poses,
            top=args.top,
            candidates=args.candidates,
            robust=options["robust"],
            uncertainty=options["uncertainty"],
            criterion=options["criterion"],
            rng=object_seed(args.seed, obj.name),
            lift_accel=args.lift_accel,
            progress=lambda done, total: bar.update(task, completed=done, total=total),
        )
    return plan, options


def _plan_suction(args: argparse.Namespace, obj: Any) -> int:
    """``plan --gripper suction`` on one object, printed."""
    if args.plot:
        raise InvalidInputError(
            "--plot: draws parallel-jaw plans; show a suction plan with --view FILE.html"
        )
    plan, options = _suction_plan(args, obj)
    metric = args.metric
    out = {**plan.to_dict(), "metric": metric}
    if args.view:
        from ..view import plan_view

        out["view"] = str(plan_view(plan, obj, _cup(args), args.view))
    if args.json:
        print_json(out)
        return 0
    key = "q" if options["score"] == "reliability" else "margin"
    total = sum(p.candidates for p in plan.poses)
    print(f"{obj.name}: {total} suction targets ranked by {metric}")
    for pose in plan.poses:
        print(
            f"  pose {pose.index} (probability {pose.probability:.3f}), {pose.candidates} "
            "targets clear of the table"
        )
        top = pose.grasps["ring"]
        if not top:
            print("    no target scores above 0")
        for rank, g in enumerate(top, 1):
            print(
                f"    #{rank}: {metric} = {getattr(g, key):.3g}  point "
                f"{np.round(1e3 * g.grasp.point, 1).tolist()} mm  approach "
                f"{np.round(g.grasp.approach, 3).tolist()}"
            )
    if args.view:
        print(f"  3D view: {out['view']}")
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace plan``."""
    from ..bundled import bundled_names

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
    add_sigma_rot(pl)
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
    add_closing_args(pl)
    add_seed(pl, "seed (sampling, perturbations, ties)")
    add_criterion(pl)
    add_plot(pl, "save the top grasps per pose as a figure")
    add_view(pl, "the top grasps of each pose and model, on the table")
    add_json(pl)
    pl.add_argument(
        "--out",
        metavar="RESULTS|FILE",
        help="FILE.json or FILE.csv: write every planned grasp with its rank, scores and "
        "the gripper's 4x4 pose in the object frame, the table frame and once settled; "
        "else a results folder: plan through the engine (several objects; resumable)",
    )
    add_engine_options(pl, " (with --out)")
    pl.set_defaults(func=_cmd_plan, fields={"results": "--out", "plans": "--out"})
