"""Each area model's holdable load on the closed-form cases of issue 15, over the limit.

Run:  python benchmarks/bench_closed_forms.py

Two YuMi-like pads (20 mm square, 20 N) on a 40 mm cube (mu = 0.5), at the commanded pose:
a tangential force at 0, 11.25, 22.5 and 45 deg from the approach (limit ``2 mu F``) and a
torque about the closing axis (limit ``2 c mu F s``, ``c = (sqrt 2 + ln(1 + sqrt 2)) / 6``
for a uniform square of side ``s``; REFERENCES.md), on the 12-face box and on one meshed at
2 mm. The same cases as ``tests/test_exact.py::test_no_model_claims_more_than_the_closed_forms``,
which asserts each model's stated tolerance; this prints the ratios (Markdown, recorded in
benchmarks/README.md).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import platform  # noqa: E402

import numpy as np  # noqa: E402
import trimesh  # noqa: E402

import wrenchspace as ws  # noqa: E402
from wrenchspace.contacts.area import area_model  # noqa: E402
from wrenchspace.jaws import jaw_contacts  # noqa: E402
from wrenchspace.quality import load_margin  # noqa: E402

MU = 0.5
ANGLES = (0.0, 11.25, 22.5, 45.0)
SQUARE = (np.sqrt(2) + np.log(1 + np.sqrt(2))) / 6
MODELS = {
    "point": lambda: "point",
    "reach": lambda: "reach",
    "mfe": lambda: "mfe",
    "6dfc": lambda: "6dfc",
    "6dfc samples": lambda: area_model("6dfc", fit="samples"),
    "6dfc conservative": lambda: area_model("6dfc", conservative=True),
    "6dfc-exact": lambda: "6dfc-exact",
}


def main() -> None:
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"wrenchspace {ws.__version__}, {platform.machine()}\n"
    )
    F = ws.YUMI.max_force
    grasp = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
    head = " | ".join(f"{a:g}°" for a in ANGLES)
    print(f"| mesh | model | {head} | torsion |")
    print("|---|---|" + "---:|" * (len(ANGLES) + 1))
    for label, fine in (("12 faces", False), ("fine (2 mm)", True)):
        mesh = trimesh.creation.box([0.04] * 3)
        if fine:
            mesh = mesh.subdivide_to_size(0.002)
        obj = ws.GraspableObject.from_mesh(mesh, mass=0.1, mu=MU)
        for name, make in MODELS.items():
            jc = jaw_contacts(obj, grasp, ws.YUMI, make(), rng=0, settle="none")
            cells = []
            for angle in ANGLES:
                a = np.radians(angle)
                w = np.array([0, np.sin(a), -np.cos(a), 0, 0, 0])
                cells.append(load_margin(jc.grasp, w, cap=1e6).margin / (2 * MU * F))
            torque = load_margin(jc.grasp, np.array([0, 0, 0, 1.0, 0, 0]), cap=1e6).margin
            cells.append(torque / (2 * SQUARE * MU * F * 0.02))
            print(f"| {label} | {name} | " + " | ".join(f"{v:.3f}" for v in cells) + " |")


if __name__ == "__main__":
    main()
