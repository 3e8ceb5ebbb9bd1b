"""Agreement with our own simulator: label grasps on the bundled objects with
``wrenchspace simulate`` (MuJoCo) and score them with every model, settled and not.

Run:  python benchmarks/bench_simulate_agreement.py [--grasps 50] [--trials 5] [--robust 10]

Per bundled object, ``--grasps`` antipodal grasps (seeded) are simulated ``--trials``
times each with the default perturbation (3 mm; :mod:`wrenchspace.sim`): the label is the
success rate, a grasp "succeeds" at a rate >= 0.5. Every grasp is then scored with each
parallel-jaw model, settled (:mod:`wrenchspace.closing`) and at the commanded pose, nominally
and with ``--robust`` samples of the same perturbation, and the table of
``bench_simgrasps.py`` is printed (mAP over the objects with both outcomes, accuracy,
precision, recall). Our simulator, like the independent one, lets the object float while
the jaws close and then switches gravity on (fixed in the hand), without a lift.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import collections  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import wrenchspace as ws  # noqa: E402
from bench_simgrasps import classification, mean_ap, run  # noqa: E402
from wrenchspace.bundled import bundled, bundled_names  # noqa: E402
from wrenchspace.contacts.area import Reach, area_model  # noqa: E402
from wrenchspace.io.dataset import Dataset, LabelledGrasp  # noqa: E402
from wrenchspace.jaws import warm_up  # noqa: E402
from wrenchspace.robust import NOMINAL, Uncertainty  # noqa: E402
from wrenchspace.sampling import antipodal_grasps  # noqa: E402
from wrenchspace.sim import simulate_trials  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=50, help="grasps per object (50)")
    parser.add_argument("--trials", type=int, default=5, help="simulated trials per grasp (5)")
    parser.add_argument("--robust", type=int, default=10, help="samples per grasp (10)")
    parser.add_argument("--models", default="point,reach,mfe,6dfc")
    args = parser.parse_args()
    warm_up()
    names = args.models.split(",")
    models = [Reach(k=10) if m == "reach" else area_model(m) for m in names]
    u = Uncertainty()
    objects, rows = {}, []
    start = time.perf_counter()
    for name in bundled_names():
        obj = bundled(name)
        objects[name] = obj
        g = np.array([0.0, 0.0, -9.81])
        for i, grasp in enumerate(antipodal_grasps(obj, ws.YUMI, args.grasps, rng=0)):
            rate, _ = simulate_trials(obj, grasp, ws.YUMI, trials=args.trials, uncertainty=u,
                                      gravity=g, rng=[0, i])  # fmt: skip
            rows.append(LabelledGrasp(name, grasp, rate, g, row=len(rows) + 1))
    sim_seconds = time.perf_counter() - start
    ds = Dataset(Path("."), ws.YUMI, objects, rows)
    y = ds.labels >= 0.5
    obj_names = ds.object_names
    print(
        f"{len(rows)} grasps on {len(objects)} bundled objects, {args.trials} simulated trials "
        f"each ({sim_seconds:.0f} s); {y.mean():.2f} succeed (rate >= 0.5)\n"
    )
    print("| setting | model | mAP | accuracy | precision | recall | s per grasp |")
    print("|---|---|---:|---:|---:|---:|---:|")
    acc, prec, rec = classification(y, np.ones_like(y))
    print(f"| - | always holds | - | {acc:.3f} | {prec:.3f} | {rec:.3f} | - |")
    notes = []
    for settle in ("quasi-static", "none"):
        for label, n, unc in (("nominal", 1, NOMINAL), (f"robust {args.robust}", args.robust, u)):
            q, margin, _, outcomes, secs = run(ds, models, settle, n, unc, 0.0)
            if n == 1:
                k6 = names.index("6dfc") if "6dfc" in names else 0
                fn = collections.Counter(
                    str(o)
                    for o, p, t in zip(outcomes, q[:, k6] >= 0.5, y, strict=True)
                    if t and not p
                )
                notes.append(f"- {settle}: {names[k6]}'s false negatives by closing {dict(fn)}")
            for k, name in enumerate(names):
                acc, prec, rec = classification(y, q[:, k] >= 0.5)
                m_ap = mean_ap(y, q[:, k] + 1e-9 * margin[:, k], obj_names)
                print(
                    f"| {settle}, {label} | {name} | {m_ap:.3f} | {acc:.3f} | {prec:.3f} "
                    f"| {rec:.3f} | {secs / len(y):.3f} |"
                )
    print()
    print("\n".join(notes))


if __name__ == "__main__":
    main()
