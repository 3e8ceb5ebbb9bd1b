"""Independent contact regions on a parallelepiped: the paper's section VI (issue 9).

Run:  python benchmarks/bench_icr.py  [--prototypes N] [--depth3 D] [--combinations K]

A 100 x 60 x 40 mm parallelepiped meshed with 1,736 vertices (manifold3d, each edge refined
17 times); random 7-finger form-closure prototypes of frictionless contacts; the TWS a ball
of half the radius of the largest insphere of each prototype's GWS. Prints:

- Table I: for the regions of the parallel-shift method, the EWS of Algorithm 1 and the
  shift method's own approximation against the exact EWS (the intersection of every
  combination's GWS, ``icr.exact_ews``): relative volume error and ``b_min`` (largest
  insphere radius) error, both in percent, mean and standard deviation as in the paper, on
  all prototypes; on those whose regions have at most ``--combinations`` combinations
  (5,000) the exact EWS is checked against the brute force (one hull per combination);
- Table II: sequential growth with Algorithm 1 against the parallel-shift method: points
  per grasp and seconds;
- Table III: five contacts fixed, two regions grown (without a depth limit, as in the
  paper; ``--depth3`` sets one): Algorithm 1 against brute force, equal regions, points
  and seconds, mean and standard deviation.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import itertools  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import manifold3d  # noqa: E402
import numpy as np  # noqa: E402
import trimesh  # noqa: E402
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError  # noqa: E402

import wrenchspace as ws  # noqa: E402
from wrenchspace.icr import (  # noqa: E402
    ContactGraph,
    ews_approximation,
    exact_ews,
    grow_regions,
    grow_regions_brute_force,
    parallel_shift_regions,
    prototype_gws,
    random_prototype,
)


def polytope(A: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Volume and insphere radius about the origin of {w : A w <= b} (|A_i| = 1)."""
    try:
        hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), np.zeros(6))
        vol = ConvexHull(hs.intersections).volume
    except QhullError:
        vol = float("nan")
    return vol, float(np.min(b))


def brute_ews(graph: ContactGraph, regions: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Every combination's hull; each facet kept once, named by its six contacts."""
    facets: dict[tuple[int, ...], np.ndarray] = {}
    for combo in itertools.product(*regions):
        hull = ConvexHull(graph.wrenches[list(combo)])
        for simplex, eq in zip(hull.simplices, hull.equations, strict=True):
            facets.setdefault(tuple(sorted(combo[k] for k in simplex)), eq)
    E = np.array(list(facets.values()))
    return E[:, :6], -E[:, 6]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--prototypes", type=int, default=100)
    parser.add_argument("--depth3", type=int, default=None)
    parser.add_argument("--combinations", type=int, default=5000)
    args = parser.parse_args()
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"wrenchspace {ws.__version__}, {platform.machine()}, one BLAS thread\n"
    )
    m = manifold3d.Manifold.cube([0.1, 0.06, 0.04], True).refine(17).to_mesh64()
    mesh = trimesh.Trimesh(np.asarray(m.vert_properties)[:, :3], np.asarray(m.tri_verts))
    graph = ContactGraph.from_object(ws.GraspableObject(mesh, 1.0))
    rng = np.random.default_rng(0)
    t1, t2, t3, check = [], [], [], []
    for _ in range(args.prototypes):
        proto = random_prototype(graph, 7, rng)
        hull = prototype_gws(graph, proto)
        rho = 0.5 * float(np.min(-hull.equations[:, -1]))
        # Table II
        start = time.perf_counter()
        _, _, info = grow_regions(graph, proto, rho)
        tq = time.perf_counter() - start
        start = time.perf_counter()
        shift = parallel_shift_regions(graph, proto, rho)
        ts = time.perf_counter() - start
        t2.append((info["points"], sum(len(r) for r in shift), tq, ts))
        # Table I: the exact EWS of the shift regions, checked by brute force where small
        start = time.perf_counter()
        vol_true, bmin_true = polytope(*exact_ews(graph, shift))
        te = time.perf_counter() - start
        combos = int(np.prod([len(r) for r in shift]))
        if combos <= args.combinations:
            start = time.perf_counter()
            vol_brute, bmin_brute = polytope(*brute_ews(graph, shift))
            tb = time.perf_counter() - start
            check.append((abs(vol_brute / vol_true - 1), abs(bmin_brute / bmin_true - 1), te, tb))
        app = ews_approximation(graph, proto, shift, rho)
        vol_app, bmin_app = polytope(app.normals, app.offsets)
        a = hull.equations[:, :6]
        vol_shift, bmin_shift = polytope(a, np.full(len(a), rho))
        t1.append(
            (
                100 * abs(vol_app - vol_true) / vol_true,
                100 * abs(bmin_app - bmin_true) / bmin_true,
                100 * abs(vol_shift - vol_true) / vol_true,
                100 * abs(bmin_shift - bmin_true) / bmin_true,
                combos,
                te,
            )
        )
        # Table III
        fixed = {k: [int(proto[k])] for k in range(2, 7)}
        start = time.perf_counter()
        rq, _, _ = grow_regions(graph, proto, rho, fixed=fixed, depth=args.depth3)
        tq3 = time.perf_counter() - start
        start = time.perf_counter()
        rb = grow_regions_brute_force(graph, proto, rho, fixed=fixed, depth=args.depth3)
        tb3 = time.perf_counter() - start
        same = all(set(a.tolist()) == set(b.tolist()) for a, b in zip(rq, rb, strict=True))
        t3.append((same, sum(len(r) for r in rq), tq3, tb3))
    t1, t2, t3 = np.array(t1, float), np.array(t2, float), np.array(t3, float)
    check = np.array(check, float).reshape(-1, 4)
    print(f"{len(graph.points)} vertices, {args.prototypes} prototypes\n")
    print("Table I (parallel-shift regions; errors against the exact EWS, %):\n")
    print("| approximation | ΔVol mean | ΔVol SD | Δb_min mean | Δb_min SD | cases |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, j in (("Algorithm 1", 0), ("parallel shift", 2)):
        v, b = t1[:, j], t1[:, j + 1]
        print(
            f"| {name} | {np.nanmean(v):.1f} | {np.nanstd(v):.1f} | {np.mean(b):.2g} | "
            f"{np.std(b):.2g} | {int(np.isfinite(v).sum())} |"
        )
    print(
        f"\nExact EWS: {int(t1[:, 4].max()):,} combinations at most, "
        f"{t1[:, 5].mean():.3f} s mean, {t1[:, 5].max():.3f} s max; against brute force on "
        f"the {len(check)} prototypes of <= {args.combinations:,} combinations: volume within "
        f"{check[:, 0].max():.1e}, b_min within {check[:, 1].max():.1e} (relative), "
        f"{check[:, 2].sum():.2f} s vs {check[:, 3].sum():.2f} s in all"
    )
    print("\nTable II (sequential growth, mean per grasp):\n")
    print("| method | points | seconds |")
    print("|---|---:|---:|")
    print(f"| Algorithm 1 | {t2[:, 0].mean():.1f} | {t2[:, 2].mean():.3f} |")
    print(f"| parallel shift | {t2[:, 1].mean():.1f} | {t2[:, 3].mean():.4f} |")
    depth = "no depth limit" if args.depth3 is None else f"to depth {args.depth3}"
    print(f"\nTable III (five contacts fixed, two grown, {depth}; mean ± SD):\n")
    print("| same regions as brute force | points | Algorithm 1 s | brute force s |")
    print("|---:|---:|---:|---:|")
    print(
        f"| {100 * t3[:, 0].mean():.0f} % | {t3[:, 1].mean():.1f} ± {t3[:, 1].std():.1f} | "
        f"{t3[:, 2].mean():.3f} ± {t3[:, 2].std():.3f} | {t3[:, 3].mean():.3f} ± "
        f"{t3[:, 3].std():.3f} |"
    )


if __name__ == "__main__":
    main()
