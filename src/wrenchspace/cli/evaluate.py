"""``wrenchspace evaluate``:
score contact models against a labelled grasp dataset (AP, AR, ROC ...).
"""

from __future__ import annotations

import argparse
import functools
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .common import (
    add_closing_args,
    add_criterion,
    add_json,
    add_load_mass,
    add_plot,
    add_score_arg,
    add_seed,
    add_sigma_rot,
    check_counts,
    parse_floats,
    parse_models,
    print_json,
    progress_bar,
    uncertainty_of,
)


def _scaled_progress(bar: Any, task: Any, scale: int, done: int, total: int) -> None:
    bar.update(task, completed=done * scale)


def _eval_models(args: argparse.Namespace) -> list[Any]:
    from ..contacts.area import Reach, area_model

    return [
        Reach(k=args.reach_k) if n == "reach" else area_model(n) for n in parse_models(args.models)
    ]


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from ..evaluation import (
        evaluate,
        parameter_grid,
        predict,
        score_thresholds,
    )
    from ..io.dataset import read_dataset

    check_counts(args, "robust")
    if args.reach_k is not None and args.reach_k < 1:
        raise InvalidInputError(f"--reach-k: must be >= 1, got {args.reach_k}")
    if args.results:
        return _evaluate_stored(args, read_dataset(args.dataset))
    if args.gripper == "suction":
        return _evaluate_suction(args)
    models = _eval_models(args)
    names = [m.name for m in models]
    grid = parameter_grid(
        parse_floats("--cv-mu", args.cv_mu),
        parse_floats("--cv-modulus", args.cv_modulus),
        parse_floats("--cv-sigma-r", args.cv_sigma_r),
    )
    dataset = read_dataset(args.dataset)
    n = len(dataset.grasps)
    _require_labels(dataset)
    if args.cv and len(dataset.objects) < 2:  # before any work
        raise InvalidInputError(
            f"--cv: leave-one-object-out needs two objects or more, got {sorted(dataset.objects)}"
        )
    threshold, ar_t = score_thresholds(args.score, args.threshold)
    bar, task = progress_bar(f"evaluating {n} grasps", n, args.json)
    with bar:
        scores = predict(
            dataset,
            models,
            robust=args.robust,
            uncertainty=uncertainty_of(args),
            rng=args.seed,
            patch_method=args.patch,
            settle=args.settle,
            lift_accel=args.lift_accel,
            criterion=args.criterion,
            score=args.score,
            mass=args.load_mass,
            progress=lambda done, total: bar.update(task, completed=done),
        )
        cv = _cross_validations(args, dataset, models, grid, threshold, bar) if args.cv else {}
    metrics = evaluate(
        dataset.labels, scores, dataset.object_names, names, threshold, ar_thresholds=ar_t
    )
    out = _summary(args, dataset, metrics, cv, grid, threshold)
    _write_outputs(args, dataset, scores, names, metrics, out)
    if args.json:
        print_json(out)
    else:
        _print_evaluation(args, out, metrics, cv, threshold)
    return 0


def _write_outputs(
    args: argparse.Namespace, dataset: Any, scores: Any, names: list, metrics: dict, out: dict
) -> None:
    """``--predictions`` and ``--plot``, their paths added to ``out``."""
    from ..io.dataset import write_predictions

    if args.predictions:
        rows = zip(dataset.grasps, scores, strict=True)
        out["predictions"] = str(write_predictions(args.predictions, rows, names))
    if args.plot:
        from ..plotting import evaluation_figure

        out["plot"] = str(evaluation_figure(dataset.labels, scores, names, metrics, args.plot))


def _summary(
    args: argparse.Namespace,
    dataset: Any,
    metrics: dict,
    cv: dict,
    grid: list,
    threshold: float,
) -> dict[str, Any]:
    """The evaluation's JSON object: the dataset, the settings, the metrics and the
    cross-validations."""
    n = len(dataset.grasps)
    out: dict[str, Any] = {
        "dataset": str(args.dataset),
        "grasps": n,
        "objects": sorted(dataset.objects),
        "successes": int(np.sum(dataset.labels >= 0.5)),
        "settings": {
            "robust": args.robust,
            "sigma_r": args.sigma_r,
            "sigma_rot": args.sigma_rot,
            "seed": args.seed,
            "threshold": threshold,
            "reach_k": args.reach_k,
            "settle": args.settle,
            "lift_accel": args.lift_accel,
            "score": args.score,
            "criterion": args.criterion,
            "load_mass": args.load_mass,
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
    return out


def _cross_validations(
    args: argparse.Namespace, dataset: Any, models: list, grid: list, threshold: float, bar: Any
) -> dict[str, Any]:
    """Each model's leave-one-object-out cross-validation over ``grid``, on ``bar``."""
    from ..evaluation import cross_validate, cv_predictions

    n = len(dataset.grasps)
    cv = {}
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
            criterion=args.criterion,
            score=args.score,
            uncertainty=uncertainty_of(args),
            mass=args.load_mass,
            progress=functools.partial(_scaled_progress, bar, task_cv, n),
        )
        cv[m.name] = cross_validate(dataset.labels, dataset.object_names, preds, threshold)
    return cv


def _print_evaluation(
    args: argparse.Namespace, out: dict[str, Any], metrics: dict, cv: dict, threshold: float
) -> None:
    """The evaluation as text."""
    print(
        f"{out['grasps']} grasps on {len(out['objects'])} objects, {out['successes']} successes; "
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
            chosen = ", ".join(
                f"{k} {v}"
                for k, v in zip(("mu", "modulus", "sigma_r"), p, strict=True)
                if v is not None
            )
            print(f"  without {o}: {chosen or 'the defaults'}")
    for key in ("predictions", "plot"):
        if key in out:
            print(f"{key}: {out[key]}")


def _evaluate_stored(args: argparse.Namespace, dataset: Any) -> int:
    from ..engine import read_results
    from ..engine.store import check_unchanged
    from ..evaluation import evaluate, score_thresholds

    params, results = read_results(args.results)
    check_unchanged(params, dataset, args.results)
    names = [m for m in params.get("models", []) if m in results]
    n = len(dataset.grasps)
    missing = [r for m in names for r in range(1, n + 1) if r not in results[m]]
    if not names or missing or params.get("grasps") != len(dataset.grasps):
        raise InvalidInputError(
            f"--results: {args.results!r} does not hold every grasp of this dataset "
            "(run 'wrenchspace label' to completion first)"
        )
    scores = np.array([[results[m][i] for m in names] for i in range(1, n + 1)])
    threshold, ar_t = score_thresholds(params.get("score", "reliability"), args.threshold)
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
        print_json(out)
        return 0
    print(f"{len(scores)} grasps, stored predictions from {args.results}")
    for name, m in metrics.items():
        print(f"{name:<8} mAP {m['mAP']:.3f}  mAR {m['mAR']:.3f}  ROC AUC {m['roc_auc']:.3f}")
    return 0


def _require_labels(dataset: Any) -> None:
    """Refuse, before any work, a dataset with unlabelled grasps (``label`` scores them)."""
    missing = np.flatnonzero(np.isnan(dataset.labels))
    if len(missing):
        raise InvalidInputError(
            f"DATASET: {len(missing)} of {len(dataset.labels)} grasps have no label (the "
            f"first: row {missing[0] + 1}); 'wrenchspace label' scores unlabelled grasps"
        )


def _column_progress(bar: Any, task: Any, column: int, columns: int) -> Any:
    """A progress callback for one of ``columns`` passes over the dataset."""

    def update(done: int, total: int) -> None:
        bar.update(task, completed=(column * total + done) / columns)

    return update


def _evaluate_suction(args: argparse.Namespace) -> int:
    from ..evaluation import evaluate, predict
    from ..grippers import BELLOWS_20MM
    from ..io.dataset import read_dataset
    from ..io.grippers import read_cup
    from ..suction import METRICS, metric_columns, rank_metrics_only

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
    _require_labels(dataset)
    n = len(dataset.grasps)
    bar, task = progress_bar(f"evaluating {n} suction grasps", n, args.json)
    columns = metric_columns(names, args.robust)
    with bar:
        scores = np.column_stack(
            [
                predict(
                    dataset,
                    models,
                    gripper=cup,
                    rng=args.seed,
                    mass=args.load_mass,
                    progress=_column_progress(bar, task, j, len(columns)),
                    **options,
                )
                for j, (models, options) in enumerate(columns)
            ]
        )
    threshold = 0.5 if args.threshold is None else args.threshold
    metrics = evaluate(dataset.labels, scores, dataset.object_names, names, threshold)
    metrics = rank_metrics_only(metrics)  # PC3D is in 1/m: no threshold means anything
    out = {
        "dataset": str(args.dataset),
        "grasps": n,
        "gripper": "suction",
        "load_mass": args.load_mass,
        "metrics": metrics,
    }
    _write_outputs(args, dataset, scores, names, metrics, out)
    if args.json:
        print_json(out)
        return 0
    print(f"{n} suction grasps on {len(dataset.objects)} objects")
    print(f"{'metric':<8} {'mAP':>6} {'mAR':>6} {'acc':>6} {'ROC AUC':>8} {'Spearman':>9}")
    for name, m in metrics.items():
        mar, acc = (
            f"{m[k]:6.3f}" if m[k] is not None else f"{'-':>6}" for k in ("mAR", "accuracy")
        )
        print(f"{name:<8} {m['mAP']:6.3f} {mar} {acc} {m['roc_auc']:8.3f} {m['spearman']:9.3f}")
    if any(m["accuracy"] is None for m in metrics.values()):
        print("(pc3d is an inverse distance in 1/m: rank metrics only)")
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace evaluate``."""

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
    add_sigma_rot(ev)
    ev.add_argument(
        "--threshold",
        type=float,
        help="score at or above which a grasp is predicted to hold (reliability: 0.5, margin: 1)",
    )
    ev.add_argument(
        "--reach-k",
        type=int,
        metavar="K",
        help="REACH: only the K largest triangles of each patch (default all; the 6DFC "
        "paper's baseline used 10)",
    )
    ev.add_argument(
        "--predictions",
        metavar="FILE.csv",
        help="write one row per grasp with its reliability under each model",
    )
    add_plot(ev, "save precision-recall and success curves")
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
    add_closing_args(ev)
    add_score_arg(ev)
    add_load_mass(ev)
    ev.add_argument(
        "--gripper",
        choices=("jaws", "suction"),
        default="jaws",
        help="jaws (parallel-jaw models, default) or suction (rows are suction grasps; "
        "--models then names metrics: pc3d, ss, wr, rwr)",
    )
    ev.add_argument("--cup", metavar="FILE", help="suction cup JSON (with --gripper suction)")
    add_seed(ev)
    add_criterion(ev)
    add_json(ev)
    ev.set_defaults(
        func=_cmd_evaluate,
        fields={"results": "--results", "mass": "--load-mass", "gripper": "DATASET"},
    )
