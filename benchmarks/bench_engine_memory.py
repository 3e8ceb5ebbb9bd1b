"""Peak memory of labelling runs of growing size (issue 10): it must stay flat, because
results are streamed to the store chunk by chunk and at most two chunks per worker are in
flight.

Run:  python benchmarks/bench_engine_memory.py  [--sizes 2000,5000,20000] [--workers 2]

Each size is written by one process and labelled by a fresh one: 500 antipodal grasps per
bundled object, tiled to the size with the rows grouped by object (every row is computed
on its own), labelled with the point-contact model and one sample per grasp (the fast
model, so the run measures the engine rather than the QPs). Reports the resident memory of
the labelling process after checking the dataset (meshes loaded), its peak over the run,
and the peak of the largest worker process.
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


def make(n: int, root: str) -> None:
    """Write the dataset (in its own process, so its memory is not counted)."""
    import wrenchspace as ws
    from wrenchspace.bundled import bundled, bundled_names
    from wrenchspace.io.dataset import LabelledGrasp, write_dataset
    from wrenchspace.sampling import antipodal_grasps

    rng = np.random.default_rng(0)
    objects = {name: bundled(name) for name in bundled_names()}
    base = {
        name: [
            LabelledGrasp(name, g, 1.0, np.array([0, 0, -9.81]))
            for g in antipodal_grasps(o, ws.YUMI, 500, rng=rng)
        ]
        for name, o in objects.items()
    }
    per = n // len(objects)  # rows grouped by object, as datasets usually are
    rows = [base[name][i % len(base[name])] for name in objects for i in range(per)]
    write_dataset(root, objects, rows)


def one(root: str, workers: int) -> dict:
    from wrenchspace.engine import label_dataset
    from wrenchspace.io.dataset import scan_dataset

    scan_dataset(root)
    after_scan = _rss_mb()
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        res = label_dataset(
            root, Path(tmp) / "out", models=["point"], robust=1, workers=workers, chunk_size=100
        )
        seconds = time.perf_counter() - start
    return {
        "grasps": res.grasps,
        "seconds": seconds,
        "after_read_mb": after_scan,
        "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "worker_peak_mb": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="2000,5000,20000")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--make", nargs=2, metavar=("N", "DIR"), help=argparse.SUPPRESS)
    parser.add_argument("--one", metavar="DIR", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.make:
        make(int(args.make[0]), args.make[1])
        return
    if args.one:
        print(json.dumps(one(args.one, args.workers)))
        return
    import wrenchspace as ws

    print(f"Python {platform.python_version()}, wrenchspace {ws.__version__}\n")
    print(f"point model, 1 sample per grasp, {args.workers} local workers, chunks of 100\n")
    print(
        "| grasps | seconds | grasps/s | main after the check (MB) | main peak (MB) "
        "| largest worker peak (MB) |"
    )
    print("|---:|---:|---:|---:|---:|---:|")
    for n in map(int, args.sizes.split(",")):
        with tempfile.TemporaryDirectory() as tmp:
            root = str(Path(tmp) / "ds")
            subprocess.run([sys.executable, __file__, "--make", str(n), root], check=True)
            out = subprocess.run(
                [sys.executable, __file__, "--one", root, "--workers", str(args.workers)],
                check=True,
                capture_output=True,
                text=True,
            ).stdout
        r = json.loads(out.strip().splitlines()[-1])
        n = r["grasps"]
        print(
            f"| {n} | {r['seconds']:.1f} | {n / r['seconds']:.0f} | {r['after_read_mb']:.0f} "
            f"| {r['peak_mb']:.0f} | {r['worker_peak_mb']:.0f} |"
        )


if __name__ == "__main__":
    main()
