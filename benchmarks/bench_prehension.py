"""Speed of prehension analysis (issue 8): a 5 s trial at 1 kHz with five digits.

Run:  python benchmarks/bench_prehension.py

Five sensors around a handle, flat or spherical (radius 15 mm) contact surfaces, 5,000
samples: the whole analysis (PWAs, wrenches, grasp matrices in the object and the lab
frame, caliber and intensity), vectorised over the samples. One BLAS thread.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

import wrenchspace as ws  # noqa: E402
from wrenchspace.prehension import Digit, Layout, Surface, Trial, analyse_trial  # noqa: E402


def main() -> None:
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"wrenchspace {ws.__version__}, {platform.machine()}, one BLAS thread\n"
    )
    rng = np.random.default_rng(0)
    n, names = 5000, ["thumb", "index", "middle", "ring", "little"]
    print("| surface | samples | digits | frame | seconds |")
    print("|---|---:|---:|---|---:|")
    for surface in (Surface("flat", 0.002), Surface("sphere", 0.002, 0.015)):
        digits = []
        for name, a in zip(names, np.linspace(0, 2 * np.pi, 6)[:-1], strict=True):
            normal = np.array([np.cos(a), np.sin(a), 0.0])
            R = np.column_stack([np.cross([0, 0, 1.0], normal), [0, 0, 1.0], normal])
            digits.append(Digit(name, R, 0.03 * normal, surface))
        layout = Layout(tuple(digits), 0.914)
        f = {
            k: np.column_stack([rng.normal(scale=0.3, size=(n, 2)), -rng.uniform(2, 4, n)])
            for k in names
        }
        r = {
            k: np.column_stack([rng.uniform(-3e-3, 3e-3, (n, 2)), np.full(n, 0.002)])
            for k in names
        }
        m = {k: np.cross(r[k], f[k]) for k in names}
        R = Rotation.from_euler("x", rng.normal(scale=0.05, size=(n, 1))).as_matrix()
        trial = Trial(np.arange(n) / 1000, f, m, R, np.tile([0.1, 0.0, 0.8], (n, 1)))
        for frame in ("object", "lab"):
            start = time.perf_counter()
            analyse_trial(layout, trial, frame)
            print(f"| {surface.kind} | {n} | 5 | {frame} | {time.perf_counter() - start:.3f} |")


if __name__ == "__main__":
    main()
