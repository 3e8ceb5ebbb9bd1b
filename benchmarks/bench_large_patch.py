"""Time and memory of one 6DFC grasp as the mesh and its patch grow (issue 19).

Run:  python benchmarks/bench_large_patch.py  [--subdivisions 6 7 8]

One BLAS thread. A 20 mm icosphere subdivided ``s`` times (81,920 faces at 6, 1.3 million
at 8) is squeezed by a soft pad (modulus 0.2 MPa: patches of thousands of triangles) at
the commanded pose (``settle="none"``); each size runs in its own process, which reports
the stage timings and its peak resident memory before and after the grasp (the mesh, its
solid and caches are the "before"). Recorded in benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

CHILD = """
import os, resource, sys, time
import trimesh
import wrenchspace as ws
sub = int(sys.argv[1])
mesh = trimesh.creation.icosphere(sub, radius=0.02)
obj = ws.GraspableObject.from_mesh(mesh, mass=0.1)
_ = obj.manifold
grasp = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
soft = ws.ParallelJawGripper(modulus=2e5)
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
res = ws.resists_gravity(obj, grasp, soft, ws.FrictionCone6D(), settle="none")
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
t = {k: 1e3 * v for k, v in res.timings.items()}
print(f"| {len(mesh.faces):,} | {res.contacts.patches[0].n_triangles:,} | {t['patch']:.0f} | "
      f"{t['model']:.0f} | {t['solve']:.0f} | {before:.0f} | {after:.0f} |")
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--subdivisions", type=int, nargs="+", default=[6, 7, 8])
    args = parser.parse_args()
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    print("| faces | patch triangles | patch ms | model ms | solve ms | RSS before MB | "
          "peak RSS MB |\n|---|---|---|---|---|---|---|")  # fmt: skip
    for s in args.subdivisions:
        subprocess.run([sys.executable, "-c", CHILD, str(s)], check=True, env=env)


if __name__ == "__main__":
    main()
