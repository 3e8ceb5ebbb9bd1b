"""``wrenchspace report``: a self-contained HTML report of a labelling run."""

from __future__ import annotations

import argparse
from typing import Any

from .common import add_json, print_json


def _cmd_report(args: argparse.Namespace) -> int:
    from ..report import write_report

    path = write_report(args.results, args.out, args.threshold, args.worst, args.view)
    if args.json:
        print_json({"report": str(path), **({"view": args.view} if args.view else {})})
    else:
        print(f"report written to {path}")
        if args.view:
            print(f"the worst cases in 3D: {args.view}")
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace report``."""

    rp = sub.add_parser(
        "report",
        help="a self-contained HTML report of a labelling run",
        description="Write one HTML page (figures embedded) for a run stored by "
        "'wrenchspace label': the per-model metrics, precision-recall and success curves, "
        "per-object AP and AR, and pictures of the worst false positives and negatives.",
    )
    rp.add_argument("results", metavar="RESULTS", help="results folder of 'wrenchspace label'")
    rp.add_argument("--out", default="report.html", metavar="FILE", help="the page (report.html)")
    rp.add_argument(
        "--threshold",
        type=float,
        help="decision threshold (default: 0.5 for reliabilities, 1 for load margins)",
    )
    rp.add_argument("--worst", type=int, default=3, help="worst cases shown per kind (3)")
    rp.add_argument(
        "--view",
        metavar="FILE.html",
        help="also write the worst cases as an interactive 3D page (rotate, zoom; offline), "
        "linked from the report",
    )
    add_json(rp)
    rp.set_defaults(func=_cmd_report, fields={"figure": "--out"})
