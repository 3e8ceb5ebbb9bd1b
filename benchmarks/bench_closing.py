"""Cost of closing the jaws on a free object (wrenchspace.closing), per grasp, one core.

Run:  python benchmarks/bench_closing.py  [--grasps N] [--simgrasps DIR]

For antipodal grasps on each bundled object (and, with ``--simgrasps``, the grasps of a
simgrasps set with its own gripper): the median and mean milliseconds of
``close_jaws(settle="quasi-static")``, of ``close_jaws(settle="none")`` (the commanded pose:
first touch and patches only) and their difference, what settling adds; the same grasps
closed together by ``close_jaws_many`` (lockstep, each round's pressed states computed in
one batch: what a Monte Carlo run does with a grasp's samples), per grasp; the mean number
of pressed states a settled closing computed (``Closing.states``: the work, whatever the
machine's speed); and how the closings ended. Prints Markdown (recorded in benchmarks/README.md).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import collections  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import wrenchspace as ws  # noqa: E402
from wrenchspace.bundled import bundled, bundled_names  # noqa: E402
from wrenchspace.closing import close_jaws, close_jaws_many  # noqa: E402
from wrenchspace.sampling import antipodal_grasps  # noqa: E402


def timed(obj, grasp, gripper, settle) -> tuple[float, str, int]:
    best = np.inf
    for _ in range(2):
        start = time.perf_counter()
        c = close_jaws(obj, grasp, gripper, settle=settle)
        best = min(best, time.perf_counter() - start)
    return 1e3 * best, c.outcome, c.states


def together(jobs) -> float:
    """Milliseconds per grasp of closing ``jobs`` (one mesh and gripper) together, those
    with the same centre of mass (which the closing uses) in one call each."""
    groups = collections.defaultdict(list)
    for o, g, gr in jobs:
        groups[tuple(o.com)].append((o, g, gr))
    best = np.inf
    for _ in range(2):
        start = time.perf_counter()
        for group in groups.values():
            mus = [o.mu for o, _, _ in group]
            close_jaws_many(group[0][0], [g for _, g, _ in group], group[0][2], mu=mus)
        best = min(best, time.perf_counter() - start)
    return 1e3 * best / len(jobs)


def row(name, faces, jobs) -> None:
    settled = [timed(o, g, gr, "quasi-static") for o, g, gr in jobs]
    fixed = [timed(o, g, gr, "none")[0] for o, g, gr in jobs]
    ms = np.array([t for t, _, _ in settled])
    states = np.array([n for _, _, n in settled])
    added = ms - np.array(fixed)
    outcomes = collections.Counter(out for _, out, _ in settled)
    held = np.array([out == "held" for _, out, _ in settled])
    print(
        f"| {name} | {faces} | {len(jobs)} | {np.median(ms):.1f} / {ms.mean():.1f} | "
        f"{np.median(fixed):.1f} | {np.median(added):.1f} / {added.mean():.1f} | "
        f"{np.median(ms[held]) if held.any() else float('nan'):.1f} | {together(jobs):.1f} | "
        f"{states.mean():.1f} | {', '.join(f'{k} {v}' for k, v in outcomes.most_common())} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=40)
    parser.add_argument("--simgrasps", type=Path, help="also time a simgrasps set's grasps")
    args = parser.parse_args()
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"wrenchspace {ws.__version__}, {platform.machine()}, one BLAS thread\n"
    )
    print(
        "| object | faces | grasps | settled ms (median / mean) | commanded ms | "
        "added by settling | held ms | together ms | states | outcomes |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for name in bundled_names():
        obj = bundled(name)
        jobs = [(obj, g, ws.YUMI) for g in antipodal_grasps(obj, ws.YUMI, args.grasps, rng=0)]
        row(name, len(obj.mesh.faces), jobs)
    if args.simgrasps is not None:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from simgrasps_to_dataset import convert
        from wrenchspace.io.dataset import read_dataset

        with tempfile.TemporaryDirectory() as tmp:
            ds = read_dataset(convert(args.simgrasps, Path(tmp)))
        for name, obj in ds.objects.items():
            jobs = [
                (obj.replaced(mass=lg.mass, com=lg.com, mu=lg.mu), lg.grasp, ds.gripper)
                for lg in ds.grasps
                if lg.object == name
            ]
            row(f"{name} (simgrasps)", len(obj.mesh.faces), jobs)


if __name__ == "__main__":
    main()
