"""How far each area model's holdable load is from the exact Coulomb limit of its own
patches (issue 15), and what each costs.

Run:  python benchmarks/bench_exact.py  [--grasps N] [--before]

For antipodal grasps on the bundled vase, bottle and bracket (YuMi-like gripper, 20 N),
each closed on the free object (``close_jaws``), and for gravity along six directions in
the hand (the approach, its opposite, and four across it), the load margin of every
model on the same settled patches divided by that of ``6dfc-exact`` (the exact set of
the same patches, one cone per triangle piece): above 1, the model claims more than its
contact can hold. ``--before`` gives the fitted models their patches' triangles as they
are (each triangle's friction at its centroid, as before the friction refinement); the
exact reference is refined either way. Prints Markdown (recorded in
benchmarks/README.md).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import wrenchspace as ws  # noqa: E402
from wrenchspace import limit_surface  # noqa: E402
from wrenchspace.bundled import bundled  # noqa: E402
from wrenchspace.closing import close_jaws  # noqa: E402
from wrenchspace.contacts.area import (  # noqa: E402
    ExactPatch,
    Reach,
    SoftPointFromPatch,
    area_model,
)
from wrenchspace.jaws import jaw_load  # noqa: E402
from wrenchspace.quality import load_margin  # noqa: E402
from wrenchspace.sampling import antipodal_grasps  # noqa: E402

MODELS = (
    "point",
    "reach",
    "mfe",
    "6dfc",
    "6dfc samples",
    "mfe samples",
    "6dfc conservative",
    "mfe conservative",
)
BEFORE = {
    "point": SoftPointFromPatch(planes=32),
    "reach": Reach(linearisation="tangent-planes", edges=8),
}


def make(label: str, before: bool):
    if before and label in BEFORE:
        return BEFORE[label]
    if before and label in ("mfe", "6dfc"):
        return area_model(label, fit="samples")  # the fit before issue 15
    if label.endswith("conservative"):
        return area_model(label.split()[0], conservative=True)
    if label.endswith("samples"):
        return area_model(label.split()[0], fit="samples")
    return area_model(label)


def _six_d(surface, planes):
    """The earlier plane directions: the 6D set whatever the fit's dimension."""
    U, inradius, vertices = limit_surface.planes._unit_set(planes)
    return U, vertices, inradius


CAP = 1e4


def directions(grasp) -> list[np.ndarray]:
    a, x = grasp.approach, grasp.axis
    y = np.cross(a, x)
    return [a, -a, x, -x, y, -y]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=12, help="grasps per object")
    parser.add_argument("--before", action="store_true", help="fitted models unrefined")
    args = parser.parse_args()
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"wrenchspace {ws.__version__}, {platform.machine()}, one BLAS thread\n"
    )
    # the helpers --before swaps, in the modules that look them up
    refine, planes = limit_surface.exact.refined_patch, limit_surface.planes._plane_directions
    ratios: dict[str, list[float]] = {m: [] for m in MODELS}
    zero_claims = dict.fromkeys(MODELS, 0)
    times: dict[str, list[float]] = {m: [] for m in (*MODELS, "6dfc-exact")}
    cases = 0
    for name in ("vase", "bottle", "bracket"):
        obj = bundled(name)
        mu, F = obj.mu, ws.YUMI.max_force
        for g in antipodal_grasps(obj, ws.YUMI, args.grasps, rng=0):
            c = close_jaws(obj, g, ws.YUMI)
            if not c.ok:
                continue
            start = time.perf_counter()
            exact_model = ExactPatch()  # refined either way: made before any --before patch
            ex = ws.ContactGrasp(
                tuple(k for p in c.patches for k in exact_model.contacts(p, mu, F)), obj.com
            )
            loads = [jaw_load(c, 1.0, obj.com, obj.com, 9.81 * d) for d in directions(g)]
            exact = [load_margin(ex, w, cap=CAP).margin for w in loads]
            times["6dfc-exact"].append(time.perf_counter() - start)
            for m in MODELS:
                if args.before and ("conservative" in m or "samples" in m):
                    continue
                if args.before:
                    limit_surface.exact.refined_patch = lambda p, tolerance=0.0: p
                    limit_surface.planes._plane_directions = _six_d
                try:
                    start = time.perf_counter()
                    model = make(m, args.before)
                    contacts = tuple(k for p in c.patches for k in model.contacts(p, mu, F, 0))
                    grasp = ws.ContactGrasp(contacts, obj.com)
                    got = [load_margin(grasp, w, cap=CAP).margin for w in loads]
                    times[m].append(time.perf_counter() - start)
                finally:
                    limit_surface.exact.refined_patch = refine
                    limit_surface.planes._plane_directions = planes
                for e, v in zip(exact, got, strict=True):
                    if e > 1e-9:
                        ratios[m].append(v / e)
                    elif v > 1e-6:
                        zero_claims[m] += 1
            cases += len(loads)
    print(f"{cases} grasp x gravity cases ({'before' if args.before else 'after'})\n")
    print(
        "| model | median | 90th pct | max | share > 1.01 | claims where exact is 0 | "
        "ms per grasp (model, six margins) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|")
    for m in (*MODELS, "6dfc-exact"):
        if not times[m]:  # a model --before leaves out
            continue
        t = 1e3 * float(np.median(times[m]))
        if m == "6dfc-exact":
            print(f"| {m} | 1 | 1 | 1 | 0 | 0 | {t:.1f} |")
            continue
        r = np.array(ratios[m])
        if not len(r):
            continue
        print(
            f"| {m} | {np.median(r):.3f} | {np.quantile(r, 0.9):.3f} | {r.max():.3f} | "
            f"{np.mean(r > 1.01):.2f} | {zero_claims[m]} | {t:.1f} |"
        )


if __name__ == "__main__":
    main()
