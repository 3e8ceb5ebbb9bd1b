"""Throughput of dataset labelling (issue 10): 1 and 2 local workers and a 2-worker Dask
LocalCluster, started by the run (``--engine dask``) or already running (``--scheduler``:
its first run pays the workers' imports, the second finds them warm, as a long-lived
cluster would).

Run:  python benchmarks/bench_engine.py  [--grasps N] [--robust N] [--chunk N]

Antipodal grasps on the bundled objects, robust 6DFC (N_r samples each); grasps per second
for each engine (wall clock of the whole ``label_dataset`` call: pool or cluster start-up,
store and CSV included), and the peak resident memory of the main process.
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
from wrenchspace.io.dataset import LabelledGrasp, write_dataset
from wrenchspace.sampling import antipodal_grasps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=2000)
    parser.add_argument("--robust", type=int, default=10)
    parser.add_argument("--chunk", type=int, default=50)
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
    print(f"{len(rows)} grasps, robust 6DFC with {args.robust} samples, chunks of {args.chunk}\n")
    print("| engine | workers | grasps | seconds | grasps per second | vs local, same workers |")
    print("|---|---:|---:|---:|---:|---:|")
    rate = {}
    with tempfile.TemporaryDirectory() as tmp:
        ds = write_dataset(Path(tmp) / "ds", objects, rows)
        runs = (
            ("local", 1, None, "local"),
            ("local", 2, None, "local"),
            ("dask", 2, None, "dask (LocalCluster started by the run)"),
            ("dask", 2, "cold", "dask (existing cluster, first run)"),
            ("dask", 2, "warm", "dask (existing cluster, second run)"),
        )
        cluster = None
        for engine, workers, existing, name in runs:
            if existing == "cold":
                import dask
                from distributed import LocalCluster

                from wrenchspace.engine import LOCAL_CLUSTER_CONFIG

                t0 = time.perf_counter()
                with dask.config.set(LOCAL_CLUSTER_CONFIG):  # as an existing cluster should be
                    cluster = LocalCluster(
                        n_workers=workers, threads_per_worker=1, dashboard_address=None
                    )
                print(f"(LocalCluster start-up: {time.perf_counter() - t0:.1f} s, not timed)")
            start = time.perf_counter()
            label_dataset(
                ds,
                Path(tmp) / f"{name}-{workers}".replace(" ", "_"),
                models=["6dfc"],
                robust=args.robust,
                engine=engine,
                workers=workers,
                scheduler=cluster.scheduler_address if existing else None,
                chunk_size=args.chunk,
            )
            dt = time.perf_counter() - start
            rate[name, workers] = len(rows) / dt
            ratio = rate[name, workers] / rate["local", workers]
            print(
                f"| {name} | {workers} | {len(rows)} | {dt:.1f} | {len(rows) / dt:.1f} "
                f"| {ratio:.2f} |"
            )
        if cluster is not None:
            cluster.close()
    print(f"\n2 local workers / 1: {rate['local', 2] / rate['local', 1]:.2f}x")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak resident memory of the main process: {peak:.0f} MB")


if __name__ == "__main__":
    main()
