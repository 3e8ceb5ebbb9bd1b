"""Throughput of dataset labelling (issue 10): 1 and 2 local workers and a 2-worker Dask
LocalCluster.

Run:  python benchmarks/bench_engine.py  [--grasps N] [--robust N]

Antipodal grasps on the bundled objects, robust 6DFC (N_r samples each), chunks of 50;
grasps per second for each engine, and the peak resident memory of the main process.
"""

from __future__ import annotations

import argparse
import platform
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

import wrenchspace as ws
from wrenchspace.bundled import bundled, bundled_names
from wrenchspace.engine import label_dataset
from wrenchspace.evaluation import LabelledGrasp, write_dataset
from wrenchspace.sampling import antipodal_grasps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=2000)
    parser.add_argument("--robust", type=int, default=10)
    args = parser.parse_args()
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"wrenchspace {ws.__version__}, {platform.machine()}\n"
    )
    rng = np.random.default_rng(0)
    objects = {n: bundled(n) for n in bundled_names()}
    rows = []
    for n, o in objects.items():
        for g in antipodal_grasps(o, ws.YUMI, args.grasps // len(objects), rng=rng):
            rows.append(LabelledGrasp(n, g, 1.0, np.array([0, 0, -9.81])))
    print("| engine | workers | grasps | seconds | grasps per second |")
    print("|---|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        ds = write_dataset(Path(tmp) / "ds", objects, rows)
        for engine, workers in (("local", 1), ("local", 2), ("dask", 2)):
            start = time.perf_counter()
            label_dataset(
                ds,
                Path(tmp) / f"{engine}{workers}",
                models=["6dfc"],
                robust=args.robust,
                engine=engine,
                workers=workers,
                chunk_size=50,
            )
            dt = time.perf_counter() - start
            print(f"| {engine} | {workers} | {len(rows)} | {dt:.1f} | {len(rows) / dt:.1f} |")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak resident memory of the main process: {peak:.0f} MB")


if __name__ == "__main__":
    main()
