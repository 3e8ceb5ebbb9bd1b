"""``wrenchspace quality``: compute one quality metric of a grasp given as contacts."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._data import example_names, example_path
from ..constants import GRAVITY
from ..errors import InvalidInputError
from .common import (
    add_json,
    print_json,
)

if TYPE_CHECKING:  # the library is imported when a metric runs, not for --help
    from ..io import GraspFile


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
        from ..grasps import weight_wrench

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
    from ..quality import wrench_resistance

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
    from ..quality import task_scale

    tasks = -np.stack(_need_wrenches(job, "task-scale"))
    r = task_scale(job.data.grasp, tasks, release=job.release)
    note = "" if r.feasible else "  (the contacts cannot even balance each other)"
    text = f"task-scale: q* = {r.q:.6g}  ({r.n_tasks} task wrenches){note}"
    return {"value": r.q, "detail": r.to_dict(), "text": text}


def _ferrari_canny(job: _Job) -> dict[str, Any]:
    from ..quality import ferrari_canny

    r = ferrari_canny(job.data.grasp, job.norm, job.torque_scale)
    d = r.to_dict()
    return {
        "value": r.epsilon,
        "detail": d,
        "text": _hull_text("ferrari-canny", "epsilon", r.epsilon, d),
    }


def _volume(job: _Job) -> dict[str, Any]:
    from ..quality import gws_volume

    r = gws_volume(job.data.grasp, job.norm, job.torque_scale)
    d = r.to_dict()
    return {"value": r.volume, "detail": d, "text": _hull_text("volume", "volume", r.volume, d)}


def _force_closure(job: _Job) -> dict[str, Any]:
    from ..quality import force_closure

    r = force_closure(job.data.grasp)
    verdict = "force closure" if r.force_closure else "NOT force closure"
    text = f"force-closure: {verdict}  (rank(G) = {r.rank}, LP margin {r.margin:.3g})"
    return {"value": r.force_closure, "detail": r.to_dict(), "text": text}


def _caliber(job: _Job) -> dict[str, Any]:
    from ..quality import grasp_caliber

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
    from ..io import GraspFile, read_contacts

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
        print_json(payload)
    else:
        print(out["text"])
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace quality``."""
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
        default=list(GRAVITY),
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
    add_json(q)
    q.set_defaults(func=_cmd_quality)
