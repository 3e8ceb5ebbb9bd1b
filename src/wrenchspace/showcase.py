"""The bundled showcases: the demo (grasps planned on the bundled objects, the README's
main job), the examples table (every metric on the bundled contacts files) and the example
files the README's commands use (:func:`write_example_files`)."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .constants import GRAVITY
from .errors import InvalidInputError
from .grasps import weight_wrench
from .io import example_names, example_path, read_contacts
from .quality import ferrari_canny, force_closure, grasp_caliber, task_scale, wrench_resistance

__all__ = ["EXAMPLE_FILES", "demo_rows", "example_rows", "write_example_files"]

#: What :func:`write_example_files` writes, and what each is.
EXAMPLE_FILES = {
    "part.stl": "the bundled bracket in millimetres (read it with --scale 0.001)",
    "parts/": "two meshes in metres: block.stl (50 x 30 x 60 mm) and can.stl (40 mm x 80 mm)",
    "my-dataset/": "24 parallel-jaw grasps on the mug and the bracket (0.3 kg, friction 0.3), "
    "labelled by the MuJoCo simulation (wrenchspace simulate, 3 trials each)",
    "my-suction-dataset/": "12 suction targets on an 80 x 60 x 20 mm slab (0.1 kg), labelled "
    "by construction: 1 where the 20 mm cup lies on the top face near the centre of mass, 0 "
    "where its ring overhangs an edge (no seal)",
}


def example_rows() -> list[dict[str, Any]]:
    """Every metric on every bundled example grasp (``wrenchspace examples``): force
    closure and rank, Ferrari-Canny L1, caliber, and for the grasps with a mass whether they
    hold its weight (linear and exact cones) and its task scale."""
    rows = []
    for name in example_names():
        data = read_contacts(example_path(name))
        grasp = data.grasp
        fc = force_closure(grasp)
        row: dict[str, Any] = {
            "example": name,
            "contacts": len(grasp.contacts),
            "force_closure": fc.force_closure,
            "rank": fc.rank,
            "ferrari_canny_L1": ferrari_canny(grasp).epsilon,
            "caliber": grasp_caliber(grasp).caliber,
            "mass": data.mass,
        }
        if data.mass is not None:
            w = weight_wrench(data.mass, grasp.com, grasp.com, GRAVITY)
            row["holds_weight"] = wrench_resistance(grasp, w).resists
            row["holds_weight_exact"] = wrench_resistance(grasp.exact(), w).resists
            row["task_scale_weight"] = task_scale(grasp, -w).q
            row["task_scale_weight_released"] = task_scale(grasp, -w, release=True).q
        rows.append(row)
    return rows


def demo_rows(
    out_dir: str | Path,
    candidates: int = 100,
    robust: int = 10,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> list[dict[str, Any]]:
    """The README's main job (``wrenchspace demo``): on every bundled object, plan
    parallel-jaw grasps (YuMi-like gripper) in its three most probable stable poses with
    the point model and with 6DFC (:func:`~wrenchspace.planning.plan_grasps`, ``robust``
    samples per grasp), and write the figures to ``out_dir``: the top grasps per pose
    (``NAME_plan.png``) and the best 6DFC grasp's patch and cone (``NAME_patch.png``).
    Returns one row per object and pose; ``progress(done, total)`` counts candidates."""

    from .bundled import bundled, bundled_names
    from .grippers import YUMI
    from .jaws import ClosingFailed, jaw_contacts, warm_up
    from .planning import plan_grasps
    from .plotting import grasp_figure, plan_figure

    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(f"out_dir: cannot create {str(out)!r} ({exc})") from None
    warm_up()
    names = bundled_names()
    rows = []
    total = candidates * len(names)

    def share(k: int) -> Callable[[int, int], None] | None:
        """Object ``k``'s share of the candidates, for ``progress``."""
        if progress is None:
            return None
        report = progress
        return lambda done, n: report(k * candidates + done * candidates // max(n, 1), total)

    for k, name in enumerate(names):
        obj = bundled(name)
        start = time.perf_counter()
        plan = plan_grasps(
            obj,
            YUMI,
            ["point", "6dfc"],
            poses=3,
            top=3,
            candidates=candidates,
            robust=robust,
            rng=seed,
            progress=share(k),
        )
        seconds = time.perf_counter() - start
        figures = [str(plan_figure(plan, obj.mesh, YUMI, out / f"{name}_plan.png", obj))]
        best = [p.grasps["6dfc"][0] for p in plan.poses if p.grasps["6dfc"]]
        if best:
            top = max(best, key=lambda x: (x.q, x.margin))
            try:
                jc = jaw_contacts(obj, top.grasp, YUMI, "6dfc", rng=seed)
            except ClosingFailed:  # held in some samples, not at the nominal grasp
                jc = None
            if jc is not None:
                figure = grasp_figure(jc, obj.mesh, out / f"{name}_patch.png", YUMI)
                figures.append(str(figure))
        for pose in plan.poses:
            rows.append(
                {
                    "object": name,
                    "mass": obj.mass,
                    "pose": pose.index,
                    "probability": pose.probability,
                    "candidates": pose.candidates,
                    "point": [x.q for x in pose.grasps["point"]],
                    "6dfc": [x.q for x in pose.grasps["6dfc"]],
                    "seconds": seconds,
                    "figures": figures,
                }
            )
    return rows


def write_example_files(folder: str | Path) -> list[Path]:
    """Write the example files of the README's commands into ``folder``
    (:data:`EXAMPLE_FILES`); returns the paths written.

    ``my-dataset/grasps.csv`` is shipped with the package: it is the output of
    ``wrenchspace simulate --object mug --grasps 12 --trials 3 --seed 1 --mass 0.3 --mu 0.3``
    followed by the same for the bracket with ``--seed 2`` (MuJoCo 3), so that the
    examples neither wait for the simulator nor depend on its version.
    """
    import json
    import shutil
    from importlib.resources import files

    import numpy as np
    import trimesh

    from .bundled import bundled
    from .grasps import ParallelJawGrasp
    from .grippers import YUMI
    from .io.dataset import LabelledGrasp, write_dataset
    from .objects import GraspableObject

    root = Path(folder)
    try:
        (root / "parts").mkdir(parents=True, exist_ok=True)
        (root / "my-dataset").mkdir(exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(f"folder: cannot write to {str(folder)!r} ({exc})") from None
    part = bundled("bracket").mesh.copy()
    part.apply_scale(1000.0)
    written = [root / "part.stl", root / "parts" / "block.stl", root / "parts" / "can.stl"]
    part.export(written[0])
    trimesh.creation.box([0.05, 0.03, 0.06]).export(written[1])
    trimesh.creation.cylinder(radius=0.02, height=0.08, sections=48).export(written[2])
    ds = root / "my-dataset"
    for name in ("mug", "bracket"):
        bundled(name).mesh.export(ds / f"{name}.stl")
    (ds / "gripper.json").write_text(json.dumps(YUMI.to_dict(), indent=2))
    shipped = files("wrenchspace").joinpath("data/example-files/my-dataset.csv")
    with shipped.open("rb") as src, (ds / "grasps.csv").open("wb") as dst:
        shutil.copyfileobj(src, dst)
    written.append(ds)
    slab = GraspableObject.from_mesh(
        trimesh.creation.box([0.08, 0.06, 0.02]), mass=0.1, mu=0.5, name="slab"
    )
    # the top face spans |x| <= 40 mm, |y| <= 30 mm; the cup's ring has a 10 mm radius. A
    # light slab (0.1 kg: at most 0.013 N m about a target 13 mm from the centre of mass,
    # well within the cup's 0.022 N m) so that a target on the face holds by any account.
    inside = [
        (0, 0),
        (0.008, 0),
        (-0.008, 0.004),
        (0.004, -0.008),
        (0.012, 0.006),
        (-0.01, -0.006),
    ]
    over = [
        (0.036, 0),
        (-0.036, 0.01),
        (0.02, 0.026),
        (-0.015, -0.027),
        (0.037, 0.027),
        (-0.038, -0.02),
    ]
    rows = [
        LabelledGrasp(
            "slab",
            ParallelJawGrasp(np.array([x, y, 0.01]), np.eye(3)[0], -np.eye(3)[2]),
            label,
            np.array([0, 0, -9.81]),
            mass=0.1,
        )
        for points, label in ((inside, 1.0), (over, 0.0))
        for x, y in points
    ]
    written.append(
        write_dataset(root / "my-suction-dataset", {"slab": slab}, rows, overwrite=True)
    )
    return written
