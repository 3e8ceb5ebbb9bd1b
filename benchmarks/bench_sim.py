"""Seconds per simulated grasp trial in MuJoCo (issue 5).

Run:  python benchmarks/bench_sim.py  [--grasps N]

Antipodal grasps on each bundled object, one trial each with the default settings
(0.3 s closing and 0.5 s holding at a 0.5 ms step), median wall time per trial.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

import wrenchspace as ws
from wrenchspace.bundled import bundled, bundled_names
from wrenchspace.sampling import antipodal_grasps
from wrenchspace.sim import simulate_grasp


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=20)
    args = parser.parse_args()
    import mujoco

    print(
        f"Python {platform.python_version()}, mujoco {mujoco.__version__}, "
        f"wrenchspace {ws.__version__}, {platform.machine()}\n"
    )
    print("| object | faces | trials | median s per trial | held |")
    print("|---|---:|---:|---:|---:|")
    for name in bundled_names():
        obj = bundled(name)
        grasps = antipodal_grasps(obj, ws.YUMI, args.grasps, rng=0)
        times, held = [], []
        for g in grasps:
            start = time.perf_counter()
            held.append(simulate_grasp(obj, g, ws.YUMI).held)
            times.append(time.perf_counter() - start)
        print(
            f"| {name} | {len(obj.mesh.faces)} | {len(grasps)} | {np.median(times):.3f} | "
            f"{np.mean(held):.2f} |"
        )


if __name__ == "__main__":
    main()
