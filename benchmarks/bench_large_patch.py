"""Time and memory of one 6DFC grasp as the mesh and its patch grow (issue 19).

Run:  python benchmarks/bench_large_patch.py  [--subdivisions 6 7 8] [--modulus 1e6]
      [--format ply|stl]

One BLAS thread. Two shapes, each an icosphere subdivided ``s`` times (81,920 faces at 6,
1.3 million at 8): a 20 mm sphere, which the pads' footprint and the closing's search
margin cover almost entirely, and an ellipsoid 300 mm long and 30 mm thick grasped across
its middle, where they cover a small part. Each mesh is written as a PLY file (or an STL
file, a triangle soup) and read in a process of its own through ``load_object`` (what a
user's file costs); the process
reports the face index's one-off build, the stage timings of the grasp (the median of
three after a first), settled (the default) and at the commanded pose, and its resident
memory: after reading the mesh and at its peak. Recorded in benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

CHILD = """
import resource, sys, time
import numpy as np
import wrenchspace as ws
from wrenchspace.objects import load_object
path, shape, modulus = sys.argv[1], sys.argv[2], float(sys.argv[3])
def rss():
    return int(open("/proc/self/statm").read().split()[1]) * 4096 / 2**20
obj = load_object(path, mass=0.1)
loaded = rss()
t0 = time.perf_counter()
if hasattr(type(obj), "face_grid"):  # (a checkout from before the index scans the mesh)
    _ = obj.face_grid
index_ms = 1e3 * (time.perf_counter() - t0)
grasp = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
gripper = ws.ParallelJawGripper(modulus=modulus)
cells = []
for settle in ("quasi-static", "none"):
    runs = []
    for _ in range(4):
        res = ws.resists_gravity(obj, grasp, gripper, ws.FrictionCone6D(), settle=settle)
        runs.append([1e3 * res.timings[k] for k in ("patch", "model", "solve")])
    patch, model, solve = np.median(np.array(runs[1:]), axis=0)
    cells.append(f"{patch:.0f} / {model:.0f} / {solve:.1f}")
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
tris = res.contacts.patches[0].n_triangles
print(f"| {shape} | {len(obj.faces):,} | {tris:,} | {index_ms:.0f} | {cells[0]} | {cells[1]} | "
      f"{loaded:.0f} | {peak:.0f} |", flush=True)
"""


MAKE = """
import sys
import trimesh
path, s, sx, sy, sz = sys.argv[1], int(sys.argv[2]), *map(float, sys.argv[3:6])
mesh = trimesh.creation.icosphere(s, radius=0.02)
mesh.vertices = mesh.vertices * [sx, sy, sz]
mesh.export(path)
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--subdivisions", type=int, nargs="+", default=[6, 7, 8])
    parser.add_argument("--modulus", type=float, default=1.0e6, help="pad modulus, Pa")
    parser.add_argument(
        "--format", choices=("ply", "stl"), default="ply", help="file the mesh is read from"
    )
    args = parser.parse_args()
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    print(
        "| shape | faces | patch triangles | index ms | settled: patch / model / solve ms | "
        "commanded pose: patch / model / solve ms | RSS after reading MB | peak RSS MB |\n"
        "|---|---|---|---|---|---|---|---|",
        flush=True,
    )
    # Each mesh is made in a process of its own, and this one stays small: a child's peak
    # memory counts from its parent's at the fork.
    with tempfile.TemporaryDirectory() as tmp:
        # the ellipsoid's long axis along y, across the closing axis x and the approach z
        for shape, scale in (("sphere", (1.0, 1.0, 1.0)), ("ellipsoid", (0.75, 7.5, 0.75))):
            for s in args.subdivisions:
                path = str(Path(tmp) / f"{shape}{s}.{args.format}")
                make = [sys.executable, "-c", MAKE, path, str(s), *map(str, scale)]
                subprocess.run(make, check=True, env=env)
                code = [sys.executable, "-c", CHILD, path, shape, str(args.modulus)]
                subprocess.run(code, check=True, env=env)


if __name__ == "__main__":
    main()
