"""Speed of parallel-jaw grasp analysis with area contacts (the shape of the 6DFC paper's
Fig. 3(c, d)).

Run:  python benchmarks/bench_area.py  [--grasps N] [--quick] [--plot FILE]

One BLAS thread (one core). Three tables, in Markdown (recorded in benchmarks/README.md):

1. per-grasp time of each model (patches, limit surfaces / wrench sets, QP) against the
   number of patch triangles, on spheres of radius 20 mm meshed ever finer, for random
   grasps through the centre (median over ``--grasps`` grasps);
2. the 6DFC sampler against the dense twist grid and Xu et al.'s pipeline (the grid sampled
   four times as densely, downsampled, fitted positive definite) at equal numbers of
   wrenches: time to sample, and the fitted ellipsoid's RMS support-function error;
3. the QP stage of 6DFC against REACH with every triangle, on the same patches.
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
from wrenchspace.contacts.area import FrictionCone6D, Reach, area_model  # noqa: E402
from wrenchspace.geometry import sample_unit_vectors  # noqa: E402
from wrenchspace.grasps import ParallelJawGrasp, weight_wrench  # noqa: E402
from wrenchspace.grippers import YUMI  # noqa: E402
from wrenchspace.jaws import jaw_contacts, resists_gravity  # noqa: E402
from wrenchspace.limit_surface import (  # noqa: E402
    PatchFriction,
    ellipsoid_error,
    fit_ellipsoid,
    sample_6dfc,
    sample_dense,
    sample_xu,
)
from wrenchspace.objects import GraspableObject  # noqa: E402
from wrenchspace.patch import contact_patches  # noqa: E402
from wrenchspace.quality import wrench_resistance  # noqa: E402


def grasps(n: int, rng) -> list[ParallelJawGrasp]:
    axes = sample_unit_vectors(n, rng)
    hints = sample_unit_vectors(n, rng)
    return [ParallelJawGrasp([0, 0, 0], a, h) for a, h in zip(axes, hints, strict=True)]


def per_model(n_grasps: int, quick: bool) -> list[tuple[float, str, float]]:
    rng = np.random.default_rng(0)
    gs = grasps(n_grasps, rng)
    # name -> (model, exact cones, patch route)
    models = {
        "point": (area_model("point"), False, "csg"),
        "reach k=10": (Reach(k=10), False, "csg"),
        "mfe": (area_model("mfe"), False, "csg"),
        "6dfc": (area_model("6dfc"), False, "csg"),
        "6dfc, exact cones": (area_model("6dfc"), True, "csg"),
        "6dfc, clipped patches": (area_model("6dfc"), False, "clip"),
    }
    print(
        "| mesh faces | patch triangles (per jaw) | model | patch ms | model ms | QP ms "
        "| total ms |"
    )
    print("|---:|---:|---|---:|---:|---:|---:|")
    rows = []
    for sub in (2, 3, 4) if quick else (2, 3, 4, 5):
        obj = GraspableObject.from_mesh(
            trimesh.creation.icosphere(sub, radius=0.02), mass=0.2, mu=0.5
        )
        tris = np.median([contact_patches(obj, g, YUMI)[0].n_triangles for g in gs])
        for name, (m, exact, route) in models.items():
            kw = {"rng": 0, "exact": exact, "patch_method": route}
            resists_gravity(obj, gs[0], YUMI, m, **kw)  # warm the caches
            t = [resists_gravity(obj, g, YUMI, m, **kw).timings for g in gs]
            med = {k: 1e3 * float(np.median([x[k] for x in t])) for k in t[0]}
            print(
                f"| {len(obj.mesh.faces)} | {tris:.0f} | {name} | {med['patch']:.2f} | "
                f"{med['model']:.2f} | {med['solve']:.2f} | {med['total']:.2f} |"
            )
            rows.append((float(tris), name, med["total"]))
    return rows


def plot(rows: list[tuple[float, str, float]], path: str) -> None:
    """Per-grasp time against patch triangles, one line per model (cf. Fig. 3d)."""
    from wrenchspace.plotting import pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for name in dict.fromkeys(r[1] for r in rows):
        pts = sorted((t, ms) for t, n, ms in rows if n == name)
        ax.plot(*zip(*pts, strict=True), marker="o", label=name)
    ax.axhline(10.0, color="0.5", linestyle="--", linewidth=0.8, label="10 ms target")
    ticks = sorted({r[0] for r in rows})
    ax.set_xscale("log")
    ax.set_xticks(ticks, [f"{t:.0f}" for t in ticks])
    ax.minorticks_off()
    ax.set(
        xlabel="patch triangles per jaw",
        ylabel="median ms per grasp (one core)",
        title="parallel-jaw grasp analysis, per model",
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    print(f"\nfigure: {path}")


def samplers(quick: bool) -> None:
    obj = GraspableObject.from_mesh(trimesh.creation.icosphere(5, radius=0.02), mass=0.2)
    patch = contact_patches(obj, ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1]), YUMI)[0]
    fr = PatchFriction.from_patch(patch, 0.5)
    print(f"\npatch: {patch.n_triangles} triangles (sphere, 20,480 faces)\n")
    print(
        "| wrenches | 6DFC sampler ms | dense sampler ms | Xu sampler ms | "
        "6DFC rms (calibrated / LS) | dense rms (calibrated / LS) | "
        "Xu rms (calibrated / convex) | convex fit ms |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for side in (8, 12, 16, 24) if quick else (8, 12, 16, 24, 32):
        k = side * side
        k2 = k // 4
        reps = 20
        start = time.perf_counter()
        for i in range(reps):
            W6 = sample_6dfc(fr, k - k2, k2, rng=i)
        t6 = (time.perf_counter() - start) / reps
        start = time.perf_counter()
        for _ in range(reps):
            Wd = sample_dense(fr, side, side)
        td = (time.perf_counter() - start) / reps
        start = time.perf_counter()
        for _ in range(reps):
            Wx = sample_xu(fr, k)  # XU_DENSITY times as many twists, downsampled to k
        tx = (time.perf_counter() - start) / reps
        start = time.perf_counter()
        fit_ellipsoid(Wx, fr.length, convex=True)
        tf = time.perf_counter() - start
        err = [
            ellipsoid_error(fit_ellipsoid(W, fr.length, friction=cal, convex=cvx), fr)["rms"]
            for W, cvx in ((W6, False), (Wd, False), (Wx, True))
            for cal in (fr, None)
        ]
        print(
            f"| {k} | {1e3 * t6:.2f} | {1e3 * td:.2f} | {1e3 * tx:.2f} | "
            f"{err[0]:.3f} / {err[1]:.3f} | {err[2]:.3f} / {err[3]:.3f} | "
            f"{err[4]:.3f} / {err[5]:.3f} | {1e3 * tf:.1f} |"
        )


def qp_stage(quick: bool) -> None:
    obj = GraspableObject.from_mesh(
        trimesh.creation.icosphere(3 if quick else 4, radius=0.02), mass=0.2, mu=0.5
    )
    g = ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
    w = weight_wrench(obj.mass, obj.com, obj.com, (0, 0, -9.81))
    rows = []
    for name, model in (("6dfc", FrictionCone6D()), ("reach (all triangles)", Reach())):
        jc = jaw_contacts(obj, g, YUMI, model, rng=0)
        _ = jc.grasp.grasp_map, jc.grasp.constraints
        reps = 50 if name == "6dfc" else 3
        start = time.perf_counter()
        for _ in range(reps):
            r = wrench_resistance(jc.grasp, w)
        rows.append((name, jc, (time.perf_counter() - start) / reps, r.solver))
    tri = rows[0][1].patches[0].n_triangles
    print(f"\npatches: 2 x {tri} triangles (sphere, {len(obj.mesh.faces)} faces)\n")
    print("| model | variables | inequality rows | solver | QP ms |")
    print("|---|---:|---:|---|---:|")
    for name, jc, t, solver in rows:
        c = jc.grasp.constraints
        print(f"| {name} | {jc.grasp.n_vars} | {c.F.shape[0]} | {solver} | {1e3 * t:.2f} |")
    print(f"\nQP stage: 6DFC is {rows[1][2] / rows[0][2]:.0f}x faster than REACH")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=50)
    parser.add_argument("--quick", action="store_true", help="smaller meshes, fewer sizes")
    parser.add_argument("--plot", metavar="FILE", help="save time vs triangles as a figure")
    args = parser.parse_args()
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, trimesh "
        f"{trimesh.__version__}, wrenchspace {ws.__version__}, {platform.machine()}, "
        "one BLAS thread\n"
    )
    rows = per_model(args.grasps, args.quick)
    samplers(args.quick)
    qp_stage(args.quick)
    if args.plot:
        plot(rows, args.plot)


if __name__ == "__main__":
    main()
