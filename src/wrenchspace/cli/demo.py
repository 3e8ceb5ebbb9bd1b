"""``wrenchspace demo``: plan grasps on the bundled objects with point contacts and 6DFC."""

from __future__ import annotations

import argparse
from typing import Any

from .common import (
    add_json,
    add_seed,
    check_counts,
    print_json,
    progress_bar,
)


def _cmd_demo(args: argparse.Namespace) -> int:
    check_counts(args, "robust", "candidates")
    from ..showcase import demo_rows

    bar, task = progress_bar("demo: planning", 1, args.json)
    with bar:
        rows = demo_rows(
            args.out,
            args.candidates,
            args.robust,
            args.seed,
            progress=lambda done, total: bar.update(task, completed=done, total=total),
        )
    if args.json:
        print_json(rows)
        return 0
    from rich.console import Console
    from rich.table import Table

    def qs(values: list[float]) -> str:
        return " ".join(f"{v:.2f}" for v in values) if values else "-"

    table = Table(
        title="wrenchspace demo: grasps planned on the bundled objects (YuMi-like gripper)",
        caption="p: the stable pose's probability; clear: the candidates sampled for that "
        "pose (a share in proportion to p, each clear of the table); Q: reliability of the "
        "top 3 grasps per pose "
        f"({args.robust} Monte Carlo samples, sigma_r = 3 mm) with soft point contacts "
        "(point) and 6D friction cones (6dfc); '-': no grasp held. Figures in " + str(args.out),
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
