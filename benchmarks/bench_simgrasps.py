"""Agreement with independent physics: score a simgrasps set with every parallel-jaw model.

Run:  python benchmarks/bench_simgrasps.py SIMGRASPS_DIR [--robust 10] [--models ...]
      (models by name; ``6dfc+samples``, ``6dfc+conservative`` for those options)
      [--settle quasi-static,none] [--lift-accel 1.8] [--out DIR]

The simgrasps set (MuJoCo labels made by a simulator that is not ours; its README) is
converted to the dataset format (``benchmarks/simgrasps_to_dataset.py``) and every grasp is
scored with each model, settled (the jaws close on the free object,
:mod:`wrenchspace.closing`) and not (the commanded pose held fixed, as in the 6DFC paper),
nominally (one sample, no perturbation) and robustly (``--robust`` samples with the grasp
pose perturbed by the simulator's own noise, 2.5 mm and 4 degrees, against the success
rate of its perturbed repeats).

Printed (Markdown, for ``benchmarks/README.md``): per model and setting, mAP over the
objects with both outcomes (scikit-learn's average precision of the score within each
object), accuracy, precision and recall of "holds" (reliability >= 0.5) against the
simulator's outcome (success, or success rate >= 0.5), the same for the load margin, and
the closing model's agreement with the simulator: how far the object turned while the jaws
closed, predicted against simulated (median absolute error), the closing outcomes, and the
false positives and negatives by simulated failure mode. Nothing here is fitted: the
gripper, friction, masses and closing force come from the set's description.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import collections  # noqa: E402
import csv  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from sklearn.metrics import average_precision_score  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from simgrasps_to_dataset import convert  # noqa: E402
from wrenchspace.contacts.area import Reach, area_model  # noqa: E402
from wrenchspace.evaluation import reliabilities  # noqa: E402
from wrenchspace.io.dataset import read_dataset  # noqa: E402
from wrenchspace.jaws import warm_up  # noqa: E402
from wrenchspace.robust import NOMINAL, Uncertainty  # noqa: E402


def mean_ap(y: np.ndarray, score: np.ndarray, objects: np.ndarray) -> float:
    """Mean over objects with both outcomes of the average precision within the object."""
    aps = [
        average_precision_score(y[objects == o], score[objects == o])
        for o in np.unique(objects)
        if 0 < y[objects == o].sum() < (objects == o).sum()
    ]
    return float(np.mean(aps))


def classification(y: np.ndarray, pred: np.ndarray) -> tuple[float, float, float]:
    tp = float(np.sum(pred & y))
    precision = tp / max(float(pred.sum()), 1.0)
    recall = tp / max(float(y.sum()), 1.0)
    return float(np.mean(pred == y)), precision, recall


def model_of(name: str):
    """A model by name; ``reach`` keeps 10 triangles (the paper's); ``6dfc+samples`` (the
    paper's sampled fit), ``6dfc+support`` and ``6dfc+conservative`` (also for ``mfe``)
    set that option of the fitted models."""
    if name == "reach":
        return Reach(k=10)
    base, _, option = name.partition("+")
    if option in ("support", "samples"):
        return area_model(base, fit=option)
    if option == "conservative":
        return area_model(base, conservative=True)
    return area_model(name)


def run(ds, models, settle, n, uncertainty, lift_accel, seed=0):
    """Every grasp's reliability and mean margin per model, and (one sample) how far the
    object turned while the jaws closed and how the closing ended; seconds in all."""
    q = np.zeros((len(ds.grasps), len(models)))
    margin = np.zeros_like(q)
    turned = np.full(len(ds.grasps), np.nan)
    outcomes = []
    start = time.perf_counter()
    runs = reliabilities(
        ds, models, robust=n, uncertainty=uncertainty, rng=seed, settle=settle,
        lift_accel=lift_accel,
    )  # fmt: skip
    for i, r in enumerate(runs):
        q[i], margin[i] = r.q[:, 0], r.margin[:, 0]
        if n == 1:
            turned[i] = r.turned[0]
            outcomes.append(next(iter(r.failures), "ok"))
    return q, margin, turned, outcomes, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("src", type=Path, help="a simgrasps directory")
    parser.add_argument("--robust", type=int, default=10, help="samples per grasp (10)")
    parser.add_argument("--models", default="point,reach,mfe,6dfc")
    parser.add_argument("--settle", default="quasi-static,none")
    parser.add_argument("--lift-accel", type=float, default=1.8, help="m/s^2 (1.8)")
    parser.add_argument("--no-robust", action="store_true", help="nominal scores only")
    args = parser.parse_args()
    warm_up()
    names = args.models.split(",")
    models = [model_of(m) for m in names]
    with tempfile.TemporaryDirectory() as tmp:
        nominal_ds = read_dataset(convert(args.src, Path(tmp) / "nominal", "nominal"))
        rate_ds = read_dataset(convert(args.src, Path(tmp) / "rate", "rate"))
        settled = list(csv.DictReader((Path(tmp) / "nominal" / "settled.csv").open()))
    sim_turn = np.array([float(r["turned_deg"] or "nan") for r in settled])
    modes = np.array([r["fail_mode"] or "success" for r in settled])
    objects = nominal_ds.object_names
    y_nom = nominal_ds.labels >= 0.5
    y_rate = rate_ds.labels >= 0.5
    robust_u = Uncertainty(sigma_r=0.0025, rotation_per_metre=np.radians(4.0) / 0.0025)
    print(
        f"{len(y_nom)} grasps on {len(np.unique(objects))} objects; "
        f"{y_nom.mean():.2f} succeed nominally, {y_rate.mean():.2f} robustly; "
        f"lift acceleration {args.lift_accel} m/s^2\n"
    )
    print("| setting | model | score | mAP | accuracy | precision | recall | s per grasp |")
    print("|---|---|---|---:|---:|---:|---:|---:|")
    acc, prec, rec = classification(y_nom, np.ones_like(y_nom))
    print(f"| nominal | always holds | - | - | {acc:.3f} | {prec:.3f} | {rec:.3f} | - |")
    analyses = {}
    for settle in args.settle.split(","):
        settings = [("nominal", 1, NOMINAL, nominal_ds, y_nom)]
        if not args.no_robust:
            settings.append((f"robust {args.robust}", args.robust, robust_u, rate_ds, y_rate))
        for label, n, u, ds, y in settings:
            q, margin, turned, outcomes, secs = run(ds, models, settle, n, u, args.lift_accel)
            if n == 1:
                analyses[settle] = (q, margin, turned, outcomes)
            for k, name in enumerate(names):
                for score_name, score, pred in (
                    ("reliability", q[:, k], q[:, k] >= 0.5),
                    ("margin", margin[:, k], margin[:, k] >= 1.0 if n == 1 else q[:, k] >= 0.5),
                ):
                    acc, prec, rec = classification(y, pred)
                    m_ap = mean_ap(y, score + 1e-9 * margin[:, k], objects)
                    print(
                        f"| {settle}, {label} | {name} | {score_name} | {m_ap:.3f} | {acc:.3f} "
                        f"| {prec:.3f} | {rec:.3f} | {secs / len(y):.3f} |"
                    )
    for settle, (q, _, turned, outcomes) in analyses.items():
        ok = np.isfinite(turned) & np.isfinite(sim_turn)
        err = np.abs(np.degrees(turned[ok]) - sim_turn[ok])
        print(
            f"\n**{settle}**: closing outcomes {dict(collections.Counter(outcomes))}; "
            f"turned while closing, |predicted - simulated|: median {np.median(err):.2f} deg, "
            f"90th percentile {np.percentile(err, 90):.2f} deg (simulated median "
            f"{np.median(sim_turn):.2f} deg)"
        )
        for k, name in enumerate(names):
            pred = q[:, k] >= 0.5
            fp = collections.Counter(str(m) for m in modes[pred & ~y_nom])
            fn = collections.Counter(str(o) for o in np.array(outcomes)[~pred & y_nom])
            print(
                f"- {name}: false positives by simulated failure {dict(fp)}; "
                f"false negatives by predicted closing {dict(fn)}"
            )


if __name__ == "__main__":
    main()
