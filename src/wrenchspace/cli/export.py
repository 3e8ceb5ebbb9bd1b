"""``wrenchspace export``: write a labelling run's predictions as CSV or Parquet."""

from __future__ import annotations

import argparse
from typing import Any

from .common import add_json, print_json


def _cmd_export(args: argparse.Namespace) -> int:
    from ..engine import export_results

    path = export_results(args.results, args.file)
    if args.json:
        print_json({"export": str(path)})
    else:
        print(f"predictions written to {path}")
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace export``."""

    ex = sub.add_parser(
        "export",
        help="write a labelling run's predictions as CSV or Parquet",
        description="One row per grasp (row, object, label, q_<model> per model) of a run "
        "stored by 'wrenchspace label', finished or not (grasps not yet done are nan or null). "
        "The format follows the file's extension: .csv, or .parquet (extra 'parquet').",
    )
    ex.add_argument("results", metavar="RESULTS", help="results folder of 'wrenchspace label'")
    ex.add_argument("file", metavar="FILE", help="predictions.csv or predictions.parquet")
    add_json(ex)
    ex.set_defaults(func=_cmd_export, fields={"predictions": "FILE"})
