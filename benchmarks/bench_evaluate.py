"""Speed of ``wrenchspace evaluate``: four models on a thousand labelled grasps (issue 5).

Run:  python benchmarks/bench_evaluate.py  [--grasps N] [--robust N]

Builds a dataset of antipodal grasps on the bundled objects (``--grasps`` in all, labels
drawn at random: they do not change the time) in a temporary directory, then times reading
it, predicting with point, REACH (10 largest triangles), MFE and 6DFC with ``--robust``
samples per grasp, and the metrics. One BLAS thread (one core).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import wrenchspace as ws  # noqa: E402
from wrenchspace.bundled import bundled, bundled_names  # noqa: E402
from wrenchspace.contacts.area import Reach, area_model  # noqa: E402
from wrenchspace.evaluation import evaluate, predict  # noqa: E402
from wrenchspace.io.dataset import LabelledGrasp, read_dataset, write_dataset  # noqa: E402
from wrenchspace.jaws import warm_up  # noqa: E402
from wrenchspace.sampling import antipodal_grasps  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=1000)
    parser.add_argument("--robust", type=int, default=10)
    args = parser.parse_args()
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"wrenchspace {ws.__version__}, {platform.machine()}, one BLAS thread"
    )
    warm_up()
    rng = np.random.default_rng(0)
    names = bundled_names()
    objects = {n: bundled(n) for n in names}
    rows = []
    for n in names:
        for g in antipodal_grasps(objects[n], ws.YUMI, args.grasps // len(names), rng=rng):
            rows.append(LabelledGrasp(n, g, float(rng.random() < 0.5), np.array([0, 0, -9.81])))
    models = [area_model("point"), Reach(k=10), area_model("mfe"), area_model("6dfc")]
    with tempfile.TemporaryDirectory() as tmp:
        write_dataset(tmp, objects, rows)
        start = time.perf_counter()
        ds = read_dataset(tmp)
        t_read = time.perf_counter() - start
        start = time.perf_counter()
        scores = predict(ds, models, robust=args.robust)
        t_pred = time.perf_counter() - start
        start = time.perf_counter()
        evaluate(ds.labels, scores, ds.object_names, [m.name for m in models])
        t_eval = time.perf_counter() - start
    n = len(ds.grasps)
    print(
        "\n| grasps | models | samples per grasp | read s | predict s | ms per grasp | metrics s |"
    )
    print("|---:|---|---:|---:|---:|---:|---:|")
    print(
        f"| {n} | point, reach k=10, mfe, 6dfc | {args.robust} | {t_read:.1f} | {t_pred:.1f} "
        f"| {1e3 * t_pred / n:.0f} | {t_eval:.2f} |"
    )


if __name__ == "__main__":
    main()
