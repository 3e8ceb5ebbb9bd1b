"""The tail of the QP times (issue 19): capture every QP that robust REACH evaluations pose,
time each back end on each, and check the default routing by problem shape.

Run:  python benchmarks/bench_qp_tails.py  [--grasps N] [--samples N] [--save FILE.npz]

One BLAS thread. For each bundled object, ``--grasps`` antipodal grasps are scored by
:func:`~wrenchspace.robust.reliability` with REACH (every triangle, and ``k = 10``) and
``--samples`` samples under the old routing (DAQP up to 200 variables, PIQP when it
fails); every QP handed to DAQP is captured (the wrench-resistance QPs and the load-margin
LPs posed as QPs). Then each captured problem is solved by DAQP alone, by the old routing,
by the default routing of :func:`~wrenchspace.solvers.solve_qp` (Clarabel above
:data:`~wrenchspace.solvers.DAQP_VARIABLE_LIMIT` variables), by PIQP and by Clarabel: the
table gives the median, 99th percentile and largest time of each, how many take over
50 ms, how many it could not solve, and the largest difference of the optimal values from
the old routing's (relative to the problem's scale). Last, the reliabilities under the
new routing are compared with the old, grasp by grasp.
Recorded in benchmarks/README.md.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402

import numpy as np  # noqa: E402

import wrenchspace.solvers as solvers  # noqa: E402
from wrenchspace.bundled import bundled, bundled_names  # noqa: E402
from wrenchspace.contacts.area import Reach  # noqa: E402
from wrenchspace.grippers import YUMI  # noqa: E402
from wrenchspace.robust import reliability  # noqa: E402
from wrenchspace.sampling import antipodal_grasps  # noqa: E402


def capture(grasps: int, samples: int) -> tuple[list, np.ndarray]:
    """The QPs posed by robust REACH on the bundled objects, and the reliabilities."""
    problems: list = []
    inner = solvers.QP_SOLVERS["daqp"]

    def recording(problem, tolerances):
        problems.append(problem)
        return inner.solve(problem, tolerances)

    solvers.register_qp_solver(replace(inner, solve=recording))
    try:
        q = run(grasps, samples)
    finally:
        solvers.register_qp_solver(inner)
    return problems, q


def run(grasps: int, samples: int) -> np.ndarray:
    """Reliabilities ``(objects * grasps, 2)`` of REACH (all triangles, k = 10)."""
    out = []
    for name in bundled_names():
        obj = bundled(name)
        for i, g in enumerate(antipodal_grasps(obj, YUMI, grasps, rng=1)):
            r = reliability(obj, g, YUMI, [Reach(), Reach(k=10)], n=samples, rng=i)
            out.append(r.q[:, 0])
    return np.array(out)


def timed(solve, problem) -> tuple[float, float | None]:
    """Seconds, and the optimal value (``None`` when the back end found nothing)."""
    start = time.perf_counter()
    x, *_ = solve(problem, solvers.tol)
    seconds = time.perf_counter() - start
    if x is None:
        return seconds, None
    return seconds, float(0.5 * x @ problem.P @ x + problem.q @ x)


def old_routing(problem, tolerances):
    """DAQP, then PIQP when it fails (the routing before issue 19 for these sizes)."""
    x, status, *rest = solvers.QP_SOLVERS["daqp"].solve(problem, tolerances)
    if x is None:
        return solvers.QP_SOLVERS["piqp"].solve(problem, tolerances)
    return x, status, *rest


def new_routing(problem, tolerances):
    """:func:`~wrenchspace.solvers.solve_qp` as it routes by default."""
    try:
        return (solvers.solve_qp(problem, tolerances=tolerances).x,)
    except solvers.SolverError as exc:
        return None, str(exc)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=6, help="grasps per bundled object (6)")
    parser.add_argument("--samples", type=int, default=10, help="samples per grasp (10)")
    parser.add_argument("--save", metavar="FILE.npz", help="keep the captured problems")
    args = parser.parse_args()

    limit = solvers.DAQP_VARIABLE_LIMIT
    solvers.DAQP_VARIABLE_LIMIT = solvers.DENSE_QP_LIMIT  # capture under the old routing
    start = time.perf_counter()
    problems, q_old = capture(args.grasps, args.samples)
    seconds_old = time.perf_counter() - start
    solvers.DAQP_VARIABLE_LIMIT = limit
    print(f"{len(problems)} QPs captured from {len(q_old)} grasps x {args.samples} samples, "
          f"REACH all triangles and k = 10 ({seconds_old:.1f} s)")  # fmt: skip
    sizes = np.array([p.P.shape[0] for p in problems])
    rows = np.array([p.F.shape[0] + p.E.shape[0] for p in problems])
    print(f"variables {sizes.min()}-{sizes.max()} (median {np.median(sizes):.0f}), "
          f"rows {rows.min()}-{rows.max()} (median {np.median(rows):.0f})\n")  # fmt: skip
    if args.save:
        np.savez_compressed(
            args.save,
            **{f"{k}_{i}": getattr(p, k) for i, p in enumerate(problems) for k in "PqFhEe"},
        )

    backends = {
        "daqp alone": solvers.QP_SOLVERS["daqp"].solve,
        "old routing: daqp, piqp if it fails": old_routing,
        f"new routing: clarabel above {limit} variables": new_routing,
        "piqp": solvers.QP_SOLVERS["piqp"].solve,
        "clarabel": solvers.QP_SOLVERS["clarabel"].solve,
    }
    results = {name: [timed(solve, p) for p in problems] for name, solve in backends.items()}
    ref = [v for _, v in results["old routing: daqp, piqp if it fails"]]
    print("| back end | median ms | p99 ms | max ms | over 50 ms | not solved | max value diff |")
    print("|---|---|---|---|---|---|---|")
    for name, rs in results.items():
        t = 1e3 * np.array([s for s, _ in rs])
        diffs = [
            abs(v - r) / max(1.0, float(np.max(np.abs(p.h))) if p.h.size else 1.0)
            for (_, v), r, p in zip(rs, ref, problems, strict=True)
            if v is not None and r is not None
        ]
        missing = sum(v is None for _, v in rs)
        print(f"| {name} | {np.median(t):.2f} | {np.percentile(t, 99):.1f} | {t.max():.1f} | "
              f"{int(np.sum(t > 50))} | {missing} | {max(diffs, default=0):.1e} |")  # fmt: skip

    start = time.perf_counter()
    q_new = run(args.grasps, args.samples)
    seconds_new = time.perf_counter() - start
    same = int(np.sum(np.all(q_new == q_old, axis=1)))
    print(f"\nreliabilities under the new routing: {same} of {len(q_old)} grasps identical "
          f"(both REACH variants); the runs took {seconds_old:.1f} s under the old routing, "
          f"{seconds_new:.1f} s under the new")  # fmt: skip


if __name__ == "__main__":
    main()
