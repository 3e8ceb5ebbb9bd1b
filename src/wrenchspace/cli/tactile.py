"""``wrenchspace tactile``: predict grasp success from tactile snapshots (Krug et al. 2016, q*)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .common import (
    add_json,
    add_plot,
    print_json,
)


def _cmd_tactile(args: argparse.Namespace) -> int:
    from .. import _validate
    from ..contacts.tactile import MAX_ELLIPSOID_SAMPLES
    from ..io.tactile import read_snapshot, write_snapshot
    from ..tactile import evaluate_predictions, example_snapshot, plot_snapshot, predict_tactile

    _validate.integer(
        "--ellipsoid-samples", args.ellipsoid_samples, minimum=5, maximum=MAX_ELLIPSOID_SAMPLES
    )
    if args.task_wrenches < 0:
        raise InvalidInputError(f"--task-wrenches: must be >= 0, got {args.task_wrenches}")
    if args.sigma < 0:
        raise InvalidInputError(f"--sigma: must be >= 0, got {args.sigma}")
    for flag, value in (
        ("--active-above", args.active_above),
        ("--active-fraction", args.active_fraction),
    ):
        if not value >= 0:  # NaN too
            raise InvalidInputError(f"{flag}: must be >= 0, got {value}")
    if args.write_examples:
        from ..tactile_study import write_examples

        files = write_examples(args.write_examples)
        if args.json:
            print_json({"written": [str(f) for f in files]})
        else:
            print(f"wrote {len(files)} labelled snapshots to {args.write_examples}")
        return 0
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
            release=args.release,
            threshold=args.active_above,
            fraction=args.active_fraction,
        )
        for s in snapshots
    ]
    out: dict[str, Any] = {
        "settings": {
            "sigma": args.sigma,
            "task_wrenches": args.task_wrenches,
            "ellipsoid_samples": args.ellipsoid_samples,
            "form": "released" if args.release else "fixed force",
            "active_above": args.active_above,
            "active_fraction": args.active_fraction,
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
    options = {
        "sigma": args.sigma,
        "task_wrenches": args.task_wrenches,
        "release": args.release,
        "threshold": args.active_above,
        "fraction": args.active_fraction,
    }
    if args.study:
        from ..tactile_study import study, study_figure

        out["study"] = study(snapshots, **options)
        if args.plot:
            out["plot"] = str(study_figure(out["study"], args.plot))
    elif args.plot:
        out["plot"] = str(plot_snapshot(results[0], snapshots[0], args.plot))
    if args.sensitivity:
        from ..tactile import sensitivity

        out["sensitivity"] = sensitivity(snapshots[0])
    if args.json:
        print_json(out)
    else:
        _print_tactile(out, snapshots, results)
    return 0


def _print_tactile(out: dict[str, Any], snapshots: list, results: list) -> None:
    """The predictions as text."""
    for s, r in zip(snapshots, results, strict=True):
        verdict = "holds (q* > 1)" if r.success else "does NOT hold (q* <= 1)"
        t = {k: 1e3 * v for k, v in r.timings.items()}
        print(
            f"{s.name}: q* = {r.q:.4g} ({r.form}), predicted: the grasp {verdict}  "
            f"[contacts {t['contacts']:.2f} ms, LP {t['lp']:.2f} ms]"
        )
        for c in r.contacts:
            print(
                f"  {c.pad}: {c.active} active taxels, centre "
                f"{np.round(1e3 * c.center, 1).tolist()} mm, normal "
                f"{np.round(c.normal, 3).tolist()}, g* {c.g_star:.4g} N, "
                f"tau* {c.tau_star:.4g} N m"
            )
    if "evaluation" in out:
        e = out["evaluation"]
        print(
            f"labelled snapshots: {e['n']}, accuracy {e['accuracy']:.3f}, TPR {e['tpr']:.3f}, "
            f"TNR {e['tnr']:.3f}"
            + (
                f", ROC AUC {e['roc_auc']:.3f}; at {100 * e['fpr_at_fpr']:.0f} % false "
                f"positives (q* >= {e['threshold_at_fpr']:.3g}): success rate "
                f"{e['success_rate_at_fpr']:.2f} (TPR / (TPR + FPR), the paper's), TPR "
                f"{e['tpr_at_fpr']:.2f}, TNR {e['tnr_at_fpr']:.2f}, accuracy "
                f"{e['accuracy_at_fpr']:.2f}"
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
    if "study" in out:
        _print_study(out["study"])
    if "plot" in out:
        print(f"figure: {out['plot']}")


def _print_study(st: dict[str, Any]) -> None:
    """The dataset-level evaluations as text."""
    print(f"study of {st['n']} labelled snapshots ({st['successes']} successes)")
    print("Table II (accuracy / TPR / TNR), rows: mass offset, columns: friction offset")
    for row in st["table2"]:
        cells = "  ".join(f"{c['accuracy']:.2f}/{c['tpr']:.2f}/{c['tnr']:.2f}" for c in row)
        print(f"  {row[0]['mass_offset']:+.1f} kg: {cells}")
    s = st["samples"]
    curve = ", ".join(
        f"{k}: {m:.3g}±{d:.2g}" for k, m, d in zip(s["k"], s["mean"], s["sd"], strict=True)
    )
    print(f"Fig. 8, q* vs ellipsoid vertices: {curve}")
    sg = st["sigma"]
    rates = ", ".join(
        f"{1e3 * x:.1f} mm: {a:.2f}" for x, a in zip(sg["sigma"], sg["accuracy"], strict=True)
    )
    print(f"Fig. 12, accuracy vs sigma: {rates}")
    for name, o in st["objects"].items():
        print(
            f"  {name} ({o['n']} grasps): accuracy {o['accuracy']:.2f}, TPR {o['tpr']:.2f}, "
            f"TNR {o['tnr']:.2f}, ROC AUC {o['roc_auc']:.2f}"
        )


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace tactile``."""

    ta = sub.add_parser(
        "tactile",
        help="predict grasp success from tactile snapshots (Krug et al. 2016, q*)",
        description="From a snapshot of a multi-finger hand's tactile pads (poses, "
        "readings, Jacobians, joint torque limits; JSON, see the README), fit each contact, "
        "compute its force limits g* (eq. 5) and tau* (eq. 6), and the task scale q* of the "
        "gravity task augmented by --task-wrenches wrenches on a circle of radius --sigma "
        "(eq. 8): the grasp is predicted to hold when q* > 1. Several labelled snapshots "
        "also give accuracy, TPR, TNR, ROC AUC and the success rate at 5 percent false positives.",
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
    ta.add_argument(
        "--active-above",
        type=float,
        default=0.0,
        metavar="G",
        help="a taxel is active when it reads more than G (the readings' unit; default 0: "
        "any reading, as in the paper; set it to your sensor's noise floor)",
    )
    ta.add_argument(
        "--active-fraction",
        type=float,
        default=0.0,
        metavar="F",
        help="... and more than F times its pad's largest reading (default 0)",
    )
    ta.add_argument(
        "--study",
        action="store_true",
        help="labelled snapshots: Table II (mass +-0.3 kg, friction +-0.2), Fig. 8 (q* "
        "against the ellipsoid vertices), Fig. 12 (rates against sigma) and per-object "
        "rates; --plot draws them",
    )
    ta.add_argument(
        "--write-examples",
        metavar="DIR",
        help="write a labelled synthetic set of snapshots to try --study on, and stop",
    )
    ta.add_argument(
        "--release",
        action="store_true",
        help="let each contact push with less than its g* (||lambda||_1 <= 1); the paper's "
        "q* keeps every contact at its g*, which can drop to 0 where the forces cannot "
        "balance",
    )
    add_plot(ta, "the tactile images with the contact frames")
    ta.add_argument(
        "--sensitivity",
        action="store_true",
        help="q* of the first snapshot against the ellipsoid samples, sigma, "
        "and mass and friction offsets (the paper's Figs. 8, 12, Table II)",
    )
    add_json(ta)
    ta.set_defaults(func=_cmd_tactile)
