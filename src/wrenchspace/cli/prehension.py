"""``wrenchspace prehension``:
grasp caliber and intensity from six-axis digit sensors (Singh & Ambike).
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from ..errors import InvalidInputError
from .common import add_json, add_plot


def _cmd_prehension(args: argparse.Namespace) -> int:
    from ..io.prehension import read_layout, read_trial
    from ..prehension import analyse_trial, compare_conditions

    layout = read_layout(args.layout)
    results = [analyse_trial(layout, read_trial(t, layout), args.frame) for t in args.trials]
    summaries = [
        {"trial": str(t), **r.summary()} for t, r in zip(args.trials, results, strict=True)
    ]
    out: dict[str, Any] = {"layout": str(args.layout), "frame": args.frame, "trials": summaries}
    if args.compare:
        n = len(results) // 2
        if len(results) < 4 or len(results) % 2:
            raise InvalidInputError(
                "--compare: give an even number of trials, the first half one condition and "
                "the second half the other, paired in order"
            )
        out["compare"] = {
            k: compare_conditions([s[k] for s in summaries[:n]], [s[k] for s in summaries[n:]])
            for k in ("caliber", "intensity")
        }
    if args.plot:
        from ..plotting import prehension_figure

        prehension_figure(results[0], args.plot)
        out["plot"] = args.plot
    if args.json:
        print(json.dumps(out))
        return 0
    for s in summaries:
        cones = ", ".join(f"{k} {100 * v:.0f} %" for k, v in s["in_cone"].items())
        print(
            f"{s['trial']}: {s['samples']} samples, {args.frame} frame: caliber "
            f"{s['caliber']:.4g}, intensity {s['intensity']:.4g} N, equilibrium residual "
            f"{s['residual']:.3g}, rank {s['rank']}; in the friction cone: {cones}"
        )
    for k, c in out.get("compare", {}).items():
        print(f"{k}: Wilcoxon signed-rank statistic {c['statistic']:.3g}, p = {c['p_value']:.3g}")
    if args.plot:
        print(f"figure: {args.plot}")
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace prehension``."""

    pr = sub.add_parser(
        "prehension",
        help="grasp caliber and intensity from six-axis digit sensors (Singh & Ambike)",
        description="For each sample of a trial (CSV: time, per digit NAME_fx ... NAME_mz in "
        "the sensor frame, the handle pose handle_x/y/z and handle_qw/qx/qy/qz in the lab), "
        "find each digit's point of wrench application and soft-contact wrench, build the "
        "grasp matrix in the object or the lab frame and compute the grasp caliber (smallest "
        "singular value) and grasp intensity (the squeeze beyond what the load needs). The "
        "layout JSON gives each sensor's pose on the handle, its surface, contact model and "
        "friction, and the handle's mass and COM (see the README).",
    )
    pr.add_argument("trials", nargs="+", metavar="TRIALS.csv", help="trial files")
    pr.add_argument("--layout", required=True, metavar="LAYOUT.json", help="the handle layout")
    pr.add_argument(
        "--frame",
        choices=("object", "lab"),
        default="object",
        help="frame of the grasp matrix (default object)",
    )
    pr.add_argument(
        "--compare",
        action="store_true",
        help="Wilcoxon signed-rank test: first half of the trials vs second half",
    )
    add_plot(pr, "wrenches and both indices over time")
    add_json(pr)
    pr.set_defaults(func=_cmd_prehension)
