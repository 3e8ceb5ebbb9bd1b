"""``wrenchspace demo``: plan grasps on the bundled objects with point contacts and 6DFC."""

from __future__ import annotations

import argparse
import functools
import json
import time
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError
from .common import (
    _check_counts,
    _progress,
    add_json,
    add_seed,
)


def _demo_progress(bar: Any, task: Any, offset: int, size: int, done: int, total: int) -> None:
    """One object's share ``size`` of the demo's bar, starting at ``offset``."""
    bar.update(task, completed=offset + done * size / max(total, 1))


def demo_rows(
    out_dir: Any, candidates: int, robust: int, quiet: bool, seed: int = 0
) -> list[dict[str, Any]]:
    """Plan on every bundled object with the point model and 6DFC (the ``demo`` data);
    figures go to ``out_dir``."""

    from ..bundled import bundled, bundled_names
    from ..grippers import YUMI
    from ..jaws import ClosingFailed, jaw_contacts, warm_up
    from ..planning import plan_grasps
    from ..plotting import grasp_figure, plan_figure

    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(f"--out: cannot create {str(out)!r} ({exc})") from None
    warm_up()
    names = bundled_names()
    rows = []
    bar, task = _progress("demo: planning", candidates * len(names), quiet)
    with bar:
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
                progress=functools.partial(_demo_progress, bar, task, k * candidates, candidates),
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


def _cmd_demo(args: argparse.Namespace) -> int:
    _check_counts(args, "robust", "candidates")
    rows = demo_rows(args.out, args.candidates, args.robust, args.json, args.seed)
    if args.json:
        print(json.dumps(rows))
        return 0
    from rich.console import Console
    from rich.table import Table

    def qs(values: list[float]) -> str:
        return " ".join(f"{v:.2f}" for v in values) if values else "-"

    table = Table(
        title="wrenchspace demo: grasps planned on the bundled objects (YuMi-like gripper)",
        caption=f"Q: reliability of the top 3 grasps per stable pose ({args.robust} Monte "
        "Carlo samples, sigma_r = 3 mm) with soft point contacts (point) and 6D friction "
        "cones (6dfc); '-': no grasp held. Figures in " + str(args.out),
    )
    for col in ("object", "mass g", "pose", "p", "clear", "point Q", "6dfc Q"):
        table.add_column(col, no_wrap=True)
    for r in rows:
        table.add_row(
            r["object"],
            f"{1e3 * r['mass']:.0f}",
            str(r["pose"]),
            f"{r['probability']:.2f}",
            str(r["candidates"]),
            qs(r["point"]),
            qs(r["6dfc"]),
        )
    Console(width=max(Console().width, 100)).print(table)
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace demo``."""

    d = sub.add_parser(
        "demo",
        help="plan grasps on the bundled objects with point contacts and 6DFC",
        description="The main job: on each bundled object, plan parallel-jaw grasps in its "
        "three most probable stable poses with soft point contacts and with 6D friction "
        "cones, print the reliabilities side by side and write figures (top grasps per "
        "pose, the best 6DFC grasp's patch and cone) to --out.",
    )
    d.add_argument(
        "--out",
        default="wrenchspace-demo",
        metavar="DIR",
        help="folder for the figures (default ./wrenchspace-demo)",
    )
    d.add_argument("--candidates", type=int, default=100, help="candidates per object (100)")
    d.add_argument("--robust", type=int, default=10, metavar="N", help="samples per grasp (10)")
    add_seed(d)
    add_json(d, "list")
    d.set_defaults(func=_cmd_demo)
