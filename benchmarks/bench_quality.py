"""Speed of the core metrics: wrench resistance, Ferrari-Canny, task scale, force closure.

Run:  python benchmarks/bench_quality.py  [--repeat N]

Prints a Markdown table; the recorded results are in benchmarks/README.md. Times are per
call, median (and 90th percentile) over ``--repeat`` calls after a warm-up, on random
wrenches; the grasp map and stacked constraints are built once per grasp (cached), as in a
Monte Carlo loop over wrenches.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

import wrenchspace as ws


def soft_pinch(edges: int, linearisation: str = "polytope", r: float = 0.02):
    model = ws.SoftPoint(0.5, 0.004, 10.0, edges=edges, linearisation=linearisation)
    return ws.ContactGrasp(
        (
            ws.Contact.at(model, [0, 0, -r], [0, 0, 1], [1, 0, 0]),
            ws.Contact.at(model, [0, 0, r], [0, 0, -1], [1, 0, 0]),
        )
    )


def ring(n: int, edges: int, r: float = 0.03):
    """n soft contacts evenly around a circle, normals inward, tilted slightly up."""
    t = 2 * np.pi * np.arange(n) / n
    model = ws.SoftPoint(0.5, 0.004, 10.0, edges=edges)
    return ws.ContactGrasp(
        tuple(
            ws.Contact.at(
                model,
                [r * np.cos(a), r * np.sin(a), 0.005 * (-1) ** k],
                [-np.cos(a), -np.sin(a), 0.2 * (-1) ** (k + 1)],
            )
            for k, a in enumerate(t)
        )
    )


def timeit(fn, repeat: int) -> tuple[float, float]:
    fn()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times)) * 1e3, float(np.percentile(times, 90)) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=500)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    rows = []
    for edges in (8, 12, 16):
        grasp = soft_pinch(edges)
        W = rng.standard_normal((args.repeat + 1, 6)) * [5, 5, 5, 0.05, 0.05, 0.05]
        it = iter(W)
        med, p90 = timeit(lambda g=grasp, it=it: ws.wrench_resistance(g, next(it)), args.repeat)
        rows.append((f"wrench_resistance, 2 soft contacts, {edges} edges", "daqp", med, p90))
    grasp = soft_pinch(8).exact()
    it = iter(rng.standard_normal((args.repeat + 1, 6)) * [5, 5, 5, 0.05, 0.05, 0.05])
    med, p90 = timeit(lambda: ws.wrench_resistance(grasp, next(it)), args.repeat)
    rows.append(("wrench_resistance, 2 soft contacts, exact cones", "clarabel", med, p90))
    for n in (2, 3, 4):
        for edges in (8, 16):
            grasp = ring(n, edges) if n > 2 else soft_pinch(edges)
            med, p90 = timeit(lambda g=grasp: ws.ferrari_canny(g), max(20, args.repeat // 10))
            k = n * (edges + 2)
            rows.append(
                (
                    f"ferrari_canny L1, {n} soft contacts x {edges} edges ({k} points)",
                    "qhull",
                    med,
                    p90,
                )
            )
    grasp = soft_pinch(8)
    med, p90 = timeit(lambda: ws.ferrari_canny(grasp, "Linf"), 10)
    rows.append(("ferrari_canny Linf, 2 soft contacts x 8 edges", "qhull QJ", med, p90))
    med, p90 = timeit(lambda: ws.task_scale(grasp, rng.standard_normal((8, 6))), 50)
    rows.append(("task_scale, 2 soft contacts x 8 edges, 8 task wrenches", "highs", med, p90))
    med, p90 = timeit(lambda: ws.force_closure(grasp), 50)
    rows.append(("force_closure (LP), 2 soft contacts x 8 edges", "highs", med, p90))

    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"wrenchspace {ws.__version__}, {platform.machine()}\n"
    )
    print("| call | solver | median ms | p90 ms |")
    print("|---|---|---:|---:|")
    for name, solver, med, p90 in rows:
        print(f"| {name} | {solver} | {med:.3f} | {p90:.3f} |")


if __name__ == "__main__":
    main()
