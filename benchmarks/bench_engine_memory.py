"""Peak memory of labelling runs of growing size (issue 10): it must stay flat, because
results are streamed to the store chunk by chunk and at most two chunks per worker are in
flight.

Run:  python benchmarks/bench_engine_memory.py  [--sizes 2000,5000,20000] [--workers 2]

Each size runs in a fresh process: 2,000 antipodal grasps on the bundled objects, tiled to
the size (every row is computed on its own), labelled with the point-contact model and one
sample per grasp (the fast model, so the run measures the engine rather than the QPs).
Reports the resident memory of the main process after reading the dataset, its peak over
the run, and the peak of the largest worker process.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def one(n: int, workers: int) -> dict:
    import wrenchspace as ws
    from wrenchspace.bundled import bundled, bundled_names
    from wrenchspace.engine import label_dataset
    from wrenchspace.evaluation import LabelledGrasp, read_dataset, write_dataset
    from wrenchspace.sampling import antipodal_grasps

    rng = np.random.default_rng(0)
    objects = {name: bundled(name) for name in bundled_names()}
    base = [
        LabelledGrasp(name, g, 1.0, np.array([0, 0, -9.81]))
        for name, o in objects.items()
        for g in antipodal_grasps(o, ws.YUMI, 500, rng=rng)
    ]
    rows = [base[i % len(base)] for i in range(n)]
    with tempfile.TemporaryDirectory() as tmp:
        root = write_dataset(Path(tmp) / "ds", objects, rows)
        del rows, base
        read_dataset(root)
        after_read = _rss_mb()
        start = time.perf_counter()
        label_dataset(
            root, Path(tmp) / "out", models=["point"], robust=1, workers=workers, chunk_size=100
        )
        seconds = time.perf_counter() - start
    return {
        "grasps": n,
        "seconds": seconds,
        "after_read_mb": after_read,
        "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "worker_peak_mb": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="2000,5000,20000")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(one(args.one, args.workers)))
        return
    import wrenchspace as ws

    print(f"Python {platform.python_version()}, wrenchspace {ws.__version__}\n")
    print(f"point model, 1 sample per grasp, {args.workers} local workers, chunks of 100\n")
    print(
        "| grasps | seconds | grasps/s | main after reading (MB) | main peak (MB) "
        "| largest worker peak (MB) |"
    )
    print("|---:|---:|---:|---:|---:|---:|")
    for n in map(int, args.sizes.split(",")):
        out = subprocess.run(
            [sys.executable, __file__, "--one", str(n), "--workers", str(args.workers)],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        r = json.loads(out.strip().splitlines()[-1])
        print(
            f"| {n} | {r['seconds']:.1f} | {n / r['seconds']:.0f} | {r['after_read_mb']:.0f} "
            f"| {r['peak_mb']:.0f} | {r['worker_peak_mb']:.0f} |"
        )


if __name__ == "__main__":
    main()
