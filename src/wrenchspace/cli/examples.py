"""``wrenchspace examples``: every metric on the bundled example grasps (contacts files)."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ..grasps import weight_wrench
from ..io import example_names, example_path, read_contacts
from ..quality import (
    ferrari_canny,
    force_closure,
    grasp_caliber,
    task_scale,
    wrench_resistance,
)
from .common import (
    STANDARD_GRAVITY,
    add_json,
)


def example_rows() -> list[dict[str, Any]]:
    """Every metric on every bundled example grasp (the ``examples`` command's data)."""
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
            w = weight_wrench(data.mass, grasp.com, grasp.com, STANDARD_GRAVITY)
            row["holds_weight"] = wrench_resistance(grasp, w).resists
            row["holds_weight_exact"] = wrench_resistance(grasp.exact(), w).resists
            row["task_scale_weight"] = task_scale(grasp, -w).q
        rows.append(row)
    return rows


def _cmd_examples(args: argparse.Namespace) -> int:
    rows = example_rows()
    if args.json:
        print(json.dumps(rows))
        return 0
    from rich.console import Console
    from rich.table import Table

    def yes(flag: bool) -> str:
        return "yes" if flag else "no"

    table = Table(
        title="wrenchspace examples: the bundled example grasps",
        caption="closure: force closure (LP); eps: Ferrari-Canny L1; caliber: "
        "s_6 of G; holds: resists its weight, linear / exact cones; "
        "q*: task scale of the weight with every contact at its "
        "max_force (Krug 2016 eq. 8; > 1 holds)",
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
            f"{r['task_scale_weight'] + 0.0:.3g}" if weighed else "n/a",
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
    add_json(e, "list")
    e.set_defaults(func=_cmd_examples)
