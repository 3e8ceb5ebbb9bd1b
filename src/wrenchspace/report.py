"""A self-contained HTML report of a labelling run (``wrenchspace report``).

From a results store (:mod:`wrenchspace.engine`) and its dataset: the per-model metrics table
(mAP, mAR, ROC AUC, precision and recall at the threshold, accuracy, Spearman, the run's
time per grasp), precision-recall and success-vs-attempt-rate curves, a per-object table of
AP and AR, and the worst false positives and false negatives of each model with a picture of
each grasp on its object. Figures are PNGs embedded as base64, so the page is one file.
"""

from __future__ import annotations

import base64
import html
import io
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidInputError

__all__ = ["write_report"]


def _png(fig: Any) -> str:
    from .plotting import pyplot

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight", pad_inches=0.15)
    pyplot().close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _table(header: list[str], rows: list[list[Any]], cls: str = "") -> str:
    def cell(v: Any) -> str:
        if isinstance(v, float):
            return "&ndash;" if not np.isfinite(v) else f"{v:.3f}"
        return html.escape(str(v))

    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in r) + "</tr>" for r in rows)
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def write_report(
    results: str | Path,
    out: str | Path,
    threshold: float | None = None,
    worst: int = 3,
    view: str | Path | None = None,
) -> Path:
    """Write the report of the run stored in ``results`` to ``out`` (an ``.html`` file);
    ``threshold`` defaults to the stored score's (0.5 for reliabilities, 1 for margins).
    With ``view`` (an ``.html`` file), the worst cases are also written there as an
    interactive 3D page (:func:`~wrenchspace.view.cases_view`), linked from the report."""
    from .engine import read_run
    from .engine.label import run_predictions
    from .engine.store import check_unchanged
    from .evaluation import evaluate, score_thresholds
    from .io.dataset import read_dataset
    from .plotting import evaluation_figure

    run = read_run(results)
    params, stored = run.params, run.results
    if params.get("kind") == "plan":
        raise InvalidInputError(
            f"results: {str(results)!r} holds a plan run (plan --out), not a labelled dataset: "
            "a report scores a 'label' run against its labels; read the plans with "
            "wrenchspace.engine.read_plans"
        )
    if not params or "dataset" not in params:
        raise InvalidInputError(f"results: {str(results)!r} holds no finished labelling run")
    ds = read_dataset(params["dataset"])
    check_unchanged(params, ds, results)
    names = [m for m in params["models"] if m in stored]
    n = len(ds.grasps)
    if not names or any(len(stored[m]) < n for m in names):
        raise InvalidInputError(f"results: {str(results)!r} is not complete; run 'label' again")
    scores = np.array([[stored[m][i + 1] for m in names] for i in range(n)])
    score = params.get("score", "reliability")
    threshold, ar_thresholds = score_thresholds(score, threshold)
    metrics = evaluate(
        ds.labels, scores, ds.object_names, names, threshold, ar_thresholds=ar_thresholds
    )
    tmp = Path(out).with_suffix(".curves.png")
    evaluation_figure(ds.labels, scores, names, metrics, tmp)
    curves = "data:image/png;base64," + base64.b64encode(tmp.read_bytes()).decode("ascii")
    tmp.unlink()
    main, per_obj, shared = _metric_tables(ds, names, metrics, run.timings, threshold)
    model, _ = run_predictions(params, ds.gripper)
    cases, shown = _worst_cases(ds, names, scores, threshold, worst, model)
    if view is not None:
        from .view import cases_view

        if not shown:
            raise InvalidInputError("--view: the report has no worst case to show")
        cases_view(shown, view, f"worst cases of {params['dataset']}")
        rel = os.path.relpath(Path(view).resolve(), Path(out).resolve().parent)
        cases.insert(
            0, f'<p>The same cases in 3D: <a href="{html.escape(rel)}">{html.escape(rel)}</a></p>'
        )
    page = _PAGE.format(
        dataset=html.escape(str(params["dataset"])),
        n=n,
        objects=len(ds.objects),
        successes=int(np.sum(ds.labels >= 0.5)),
        models=", ".join(names),
        settings=_settings_text(params, model),
        seed=params["seed"],
        version=html.escape(run.version),
        main=main,
        shared=shared,
        score=score,
        threshold=threshold,
        curves=curves,
        per_obj=per_obj,
        cases="".join(cases),
    )
    out = Path(out)
    try:
        out.write_text(page)
    except OSError as exc:
        raise InvalidInputError(f"report: cannot write {str(out)!r} ({exc})") from None
    return out


def _settings_text(params: dict, model: Any) -> str:
    """The run's settings in a sentence."""
    text = f"{html.escape(model.describe())}, {params['robust']} Monte Carlo samples per grasp"
    for key, unit in (
        ("sigma_r", " m"),
        ("lift_accel", " m/s^2"),
        ("score", ""),
        ("criterion", ""),
    ):
        if key in params:
            text += f", {key.replace('_', ' ')} {html.escape(str(params[key]))}{unit}"
    return text


def _metric_tables(
    ds: Any, names: list[str], metrics: dict, timings: dict, threshold: float
) -> tuple[str, str, str]:
    """The metrics table, the per-object table and the sentence on the workers' time."""
    per_grasp = 1e3 / max(timings["grasps"], 1.0)  # seconds summed -> ms per grasp
    labels, objects = ds.labels, ds.object_names
    keys = ("mAP", "mAR", "roc_auc", "precision", "recall", "accuracy", "spearman")
    rows = [
        [m, *(metrics[m][k] for k in keys), timings[m] * per_grasp if m in timings else np.nan]
        for m in names
    ]
    head = ["model", "mAP", "mAR", "ROC AUC", f"precision@{threshold}", f"recall@{threshold}"]
    main = _table([*head, "accuracy", "Spearman", "ms / grasp"], rows, "metrics")
    shared = f"Worker time {timings['total'] * per_grasp:.1f} ms per grasp in all" + (
        f", of which {timings['patch'] * per_grasp:.1f} ms on engaging the object (closing "
        "the jaws and their patches, or forming the cup's seal), which the models share (the "
        "table's times are each model's contacts and QPs)."
        if "patch" in timings
        else "."
    )
    per_obj = _table(
        ["object", "grasps", "successes"]
        + [f"AP {m}" for m in names]
        + [f"AR {m}" for m in names],
        [
            [o, int(np.sum(objects == o)), int(np.sum(labels[objects == o] >= 0.5))]
            + [metrics[m]["AP"].get(o, float("nan")) for m in names]
            + [metrics[m]["AR"].get(o, float("nan")) for m in names]
            for o in sorted(ds.objects)
        ],
        "objects",
    )
    return main, per_obj, shared


def _worst_cases(
    ds: Any, names: list[str], scores: NDArray, threshold: float, worst: int, model: Any
) -> tuple[list[str], list[tuple[str, Any, Any, Any]]]:
    """Pictures of each model's ``worst`` false positives and false negatives, and the
    cases themselves (title, grasp model, object, grasp)."""
    from .plotting import plot_grasp, pyplot

    plt = pyplot()
    cases = []
    shown = []
    y = ds.labels >= 0.5
    for j, m in enumerate(names):
        q = scores[:, j]
        for kind, sel, order in (
            ("false positives", ~y & (q >= threshold), -q),
            ("false negatives", y & (q < threshold), q),
        ):
            idx = np.flatnonzero(sel)
            idx = idx[np.argsort(order[idx])][:worst]
            imgs = []
            for i in idx:
                lg = ds.grasps[i]
                fig = plt.figure(figsize=(3.2, 3.0))
                ax = fig.add_subplot(projection="3d")
                obj = ds.objects[lg.object]
                grasp = model.row_grasp(lg, obj)
                plot_grasp(model, obj, grasp, ax=ax)
                title = f"{lg.object}, row {lg.row}: Q = {q[i]:.2f}, label {lg.label:g}"
                ax.set_title(title, fontsize=7)
                shown.append((f"{m}, {kind[:-1]}: {title}", model, obj, grasp))
                imgs.append(f'<figure><img alt="grasp {lg.row}" src="{_png(fig)}"></figure>')
            body = "".join(imgs) if imgs else "<p>none</p>"
            cases.append(f"<h3>{html.escape(m)}: worst {kind}</h3><div class='cases'>{body}</div>")
    return cases, shown


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>wrenchspace report</title>
<style>
body {{ font-family: sans-serif; margin: 2em; color: #222; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
th, td {{ border: 1px solid #bbb; padding: 4px 10px; text-align: right; }}
th:first-child, td:first-child {{ text-align: left; }}
thead {{ background: #dde8f3; }}
.cases {{ display: flex; flex-wrap: wrap; gap: 8px; }}
figure {{ margin: 0; }}
img {{ max-width: 100%; height: auto; }}
</style></head><body>
<h1>wrenchspace report</h1>
<p>Dataset <code>{dataset}</code>: {n} grasps on
{objects} objects, {successes} successes. Models {models}; {settings};
seed {seed}; wrenchspace {version}.</p>
<h2>Metrics</h2>{main}
<p>{shared} Precision and recall at {score} {threshold}; mAP and mAR are the means of the
per-object average precision and recall (the 6DFC paper's Table I).</p>
<img id="curves" alt="precision-recall and success curves" src="{curves}">
<h2>Per object</h2>{per_obj}
<h2>Worst cases</h2>{cases}
</body></html>
"""
