"""Speed of suction analysis (issue 6).

Run:  python benchmarks/bench_suction.py  [--targets N]

On a sphere of 20,480 faces (radius 50 mm) and on the bundled objects: seal formation plus
wrench resistance (WR) for one target, median over ``--targets`` random targets, and RWR
with 50 samples (the one reliability, a cup for the gripper). One BLAS thread.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import trimesh  # noqa: E402

import wrenchspace as ws  # noqa: E402
from wrenchspace.bundled import bundled, bundled_names  # noqa: E402
from wrenchspace.grippers import BELLOWS_20MM as CUP  # noqa: E402
from wrenchspace.jaws import warm_up  # noqa: E402
from wrenchspace.robust import reliability  # noqa: E402
from wrenchspace.suction import suction_resistance, suction_targets  # noqa: E402
from wrenchspace.uncertainty import SUCTION_UNCERTAINTY  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=100)
    args = parser.parse_args()
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, trimesh "
        f"{trimesh.__version__}, wrenchspace {ws.__version__}, {platform.machine()}, "
        "one BLAS thread\n"
    )
    warm_up()
    objects = {"sphere (20,480 faces)": ws.GraspableObject.from_mesh(
        trimesh.creation.icosphere(5, radius=0.05), mass=0.3)}  # fmt: skip
    objects.update({n: bundled(n) for n in bundled_names()})
    print("| object | faces | seal + WR median ms | sealed | RWR (50 samples) median ms |")
    print("|---|---:|---:|---:|---:|")
    for name, obj in objects.items():
        targets = suction_targets(obj, args.targets, rng=0)
        for g in targets:  # builds the ray engine's tree once (a target inside a mug's
            try:  # wall, approached through the wall, is refused: the next one then)
                suction_resistance(obj, g, CUP)
                break
            except ws.NoContactError:
                continue
        t, sealed = [], []
        for g in targets:
            start = time.perf_counter()
            try:
                _, seal, _ = suction_resistance(obj, g, CUP)
                sealed.append(seal.formed)
            except ws.NoContactError:
                sealed.append(False)
            t.append(time.perf_counter() - start)
        r = []
        for i, g in enumerate(targets[:10]):
            start = time.perf_counter()
            reliability(obj, g, CUP, n=50, uncertainty=SUCTION_UNCERTAINTY, rng=i)
            r.append(time.perf_counter() - start)
        print(
            f"| {name} | {len(obj.mesh.faces)} | {1e3 * np.median(t):.2f} | "
            f"{np.mean(sealed):.2f} | {1e3 * np.median(r):.0f} |"
        )


if __name__ == "__main__":
    main()
