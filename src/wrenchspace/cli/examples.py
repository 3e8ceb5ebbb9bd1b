"""``wrenchspace examples``: every metric on the bundled example grasps (contacts files)."""

from __future__ import annotations

import argparse
from typing import Any

from .common import (
    add_json,
    print_json,
)


def _cmd_examples(args: argparse.Namespace) -> int:
    from ..showcase import EXAMPLE_FILES, example_rows, write_example_files

    if args.write_files:
        paths = write_example_files(args.write_files)
        if args.json:
            print_json({"written": [str(p) for p in paths]})
        else:
            print(f"example files written to {args.write_files}:")
            for name, what in EXAMPLE_FILES.items():
                print(f"  {name}: {what}")
        return 0

    rows = example_rows()
    if args.json:
        print_json(rows)
        return 0
    from rich.console import Console
    from rich.table import Table

    def yes(flag: bool) -> str:
        return "yes" if flag else "no"

    table = Table(
        title="wrenchspace examples: the bundled example grasps",
        caption="closure: force closure (LP); eps: Ferrari-Canny L1; caliber: "
        "s_6 of G; holds: resists its weight, linear / exact cones; "
        "q*: task scale of the weight (Krug 2016 eq. 8; > 1 holds) with every contact at "
        "its max_force / free to push less: six frictionless contacts on a box cannot all "
        "push at full force and balance, so its fixed-force q* is 0 while it holds",
    )
    for col in ("example", "contacts", "closure", "rank G", "eps", "caliber", "holds", "q*"):
        table.add_column(col, no_wrap=True)
    for r in rows:
        weighed = r["mass"] is not None
        table.add_row(
            r["example"],
            str(r["contacts"]),
            yes(r["force_closure"]),
            str(r["rank"]),
            f"{r['ferrari_canny_L1']:.4f}",
            f"{r['caliber']:.4g}",
            f"{yes(r['holds_weight'])} / {yes(r['holds_weight_exact'])}" if weighed else "n/a",
            f"{r['task_scale_weight'] + 0.0:.3g} / {r['task_scale_weight_released'] + 0.0:.3g}"
            if weighed
            else "n/a",
        )
    Console(width=max(Console().width, 110)).print(table)
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace examples``."""
    e = sub.add_parser(
        "examples",
        help="every metric on the bundled example grasps (contacts files)",
        description="Evaluate force closure, Ferrari-Canny, caliber and "
        "gravity resistance on each bundled example grasp.",
    )
    e.add_argument(
        "--write-files",
        metavar="DIR",
        help="instead, write the example files that the README's commands use (part.stl in "
        "millimetres, parts/, my-dataset/ with simulated labels, my-suction-dataset/) to DIR",
    )
    add_json(e, "list")
    e.set_defaults(func=_cmd_examples)
