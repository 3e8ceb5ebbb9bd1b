"""Speed of tactile success prediction (issue 7): q* for three-finger snapshots.

Run:  python benchmarks/bench_tactile.py  [--repeat N]

Synthetic three-finger snapshots on the bundled bottle (6 x 13 distal pads pressed 0.25 to
2 mm in, so from a few to many active taxels), 20 task wrenches on the 20/3 mm circle, 14
ellipsoid samples: the median time of the whole prediction (contact fitting, force limits,
wrench sets, the LPs), one BLAS thread.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import wrenchspace as ws  # noqa: E402
from wrenchspace.quality import task_scale  # noqa: E402
from wrenchspace.tactile import example_snapshot, gravity_tasks, predict_tactile  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200)
    args = parser.parse_args()
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"wrenchspace {ws.__version__}, {platform.machine()}, one BLAS thread\n"
    )
    print(
        "| press mm | active taxels per pad | hull taxels | q* | median ms | p90 ms "
        "| joint LP ms |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for press in (0.00025, 0.0005, 0.001, 0.002):
        s = example_snapshot(press)
        r = predict_tactile(s)  # warm
        times = []
        for _ in range(args.repeat):
            start = time.perf_counter()
            r = predict_tactile(s)
            times.append(time.perf_counter() - start)
        tasks = gravity_tasks(s.mass, s.com, s.gravity)
        start = time.perf_counter()
        for _ in range(10):
            task_scale(r.grasp, tasks, method="joint")
        joint = (time.perf_counter() - start) / 10
        active = int(np.mean([c.active for c in r.contacts]))
        kept = int(np.mean([len(c.model.kept) for c in r.grasp.contacts]))
        print(
            f"| {1e3 * press:.2f} | {active} | {kept} | {r.q:.3g} | "
            f"{1e3 * np.median(times):.2f} | {1e3 * np.percentile(times, 90):.2f} | "
            f"{1e3 * joint:.1f} |"
        )


if __name__ == "__main__":
    main()
