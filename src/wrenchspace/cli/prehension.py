"""``wrenchspace prehension``:
grasp caliber and intensity from six-axis digit sensors (Singh & Ambike).
"""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import InvalidInputError
from .common import add_json, add_plot, print_json


def _cmd_prehension(args: argparse.Namespace) -> int:
    from ..io.prehension import read_layout, read_trial
    from ..prehension import analyse_trial

    if args.write_example:
        from ..prehension import write_example

        files = write_example(args.write_example)
        if args.json:
            print_json({"written": [str(f) for f in files]})
        else:
            print(
                f"wrote {len(files)} files to {args.write_example} (handle.json, trial01.csv, "
                "trial02.csv, control*.csv, fatigue*.csv)"
            )
        return 0
    if not args.trials or not args.layout:
        raise InvalidInputError("TRIALS/--layout: give trial files and --layout LAYOUT.json")
    layout = read_layout(args.layout)
    trials = [read_trial(t, layout) for t in args.trials]
    if args.tare is not None:
        trials = [t.tared(args.tare) for t in trials]
    if args.window is not None:
        trials = [t.window(*args.window) for t in trials]
    results = [analyse_trial(layout, t, args.frame) for t in trials]
    summaries = [
        {"trial": str(t), **r.summary()} for t, r in zip(args.trials, results, strict=True)
    ]
    out: dict[str, Any] = {"layout": str(args.layout), "frame": args.frame, "trials": summaries}
    out["settings"] = {"tare": args.tare, "window": args.window}
    if args.compare is not None:
        out["compare"] = _comparison(args.compare, summaries)
    if args.plot:
        from ..plotting import prehension_figure

        prehension_figure(results[0], args.plot)
        out["plot"] = args.plot
    if args.json:
        print_json(out)
        return 0
    for s in summaries:
        cones = ", ".join(f"{k} {100 * v:.0f} %" for k, v in s["in_cone"].items())
        print(
            f"{s['trial']}: {s['samples']} samples, {args.frame} frame: caliber "
            f"{s['caliber']:.4g}, intensity {s['intensity']:.4g} N, equilibrium residual "
            f"{s['residual']:.3g}, rank {s['rank']}; in the friction cone: {cones}"
        )
        fc = s["force_closure"]
        if fc["checked"]:
            print(
                f"  force closure (eqs. 5a/5b) in {100 * fc['fraction']:.0f} % of "
                f"{fc['checked']} samples checked (every {fc['every']}), smallest margin "
                f"{fc['min_margin']:.3g}"
            )
    for k, c in out.get("compare", {}).get("tests", {}).items():
        print(
            f"{k}: Wilcoxon signed-rank statistic {c['statistic']:.3g}, p = {c['p_value']:.3g}, "
            f"median difference {c['median_difference']:.3g} ({out['compare']['paired']})"
        )
    if args.plot:
        print(f"figure: {args.plot}")
    return 0


def _comparison(spec: str, summaries: list[dict[str, Any]]) -> dict[str, Any]:
    """``--compare``: ``halves`` (the first half of the trials against the second, paired
    in order) or ``A,B`` (two conditions, each subject's mean, paired by subject)."""
    from ..prehension import compare_by_subject, compare_conditions

    keys = ("caliber", "intensity")
    if spec == "halves":
        n = len(summaries) // 2
        if len(summaries) < 4 or len(summaries) % 2:
            raise InvalidInputError(
                "--compare: give an even number of trials, the first half one condition and "
                "the second half the other, paired in order (or --compare A,B with subject "
                "and condition columns)"
            )
        tests = {
            k: compare_conditions([s[k] for s in summaries[:n]], [s[k] for s in summaries[n:]])
            for k in keys
        }
        return {"paired": "by order", "tests": tests}
    names = [x.strip() for x in spec.split(",")]
    if len(names) != 2 or not all(names) or names[0] == names[1]:
        raise InvalidInputError(f"--compare: expected two condition names A,B; got {spec!r}")
    tests = {k: compare_by_subject(summaries, names[0], names[1], k) for k in keys}
    return {"paired": "by subject", "conditions": names, "tests": tests}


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
    pr.add_argument("trials", nargs="*", metavar="TRIALS.csv", help="trial files")
    pr.add_argument("--layout", metavar="LAYOUT.json", help="the handle layout")
    pr.add_argument(
        "--write-example",
        metavar="DIR",
        help="write a synthetic study to try (a layout, trial01/02.csv, control*.csv and "
        "fatigue*.csv of three subjects) and stop",
    )
    pr.add_argument(
        "--tare",
        type=float,
        metavar="S",
        help="subtract each channel's mean over the first S seconds (the sensors' offsets "
        "before the digits touch)",
    )
    pr.add_argument(
        "--window",
        type=float,
        nargs=2,
        metavar=("START", "END"),
        help="analyse only the samples between START and END seconds",
    )
    pr.add_argument(
        "--frame",
        choices=("object", "lab"),
        default="object",
        help="frame of the grasp matrix (default object)",
    )
    pr.add_argument(
        "--compare",
        nargs="?",
        const="halves",
        metavar="A,B",
        help="Wilcoxon signed-rank test of caliber and intensity: A,B compares two "
        "conditions (the trials' condition column), each subject's mean, paired by subject "
        "(the paper's design); without a value, the first half of the trials against the "
        "second, paired in order",
    )
    add_plot(pr, "wrenches and both indices over time")
    add_json(pr)
    pr.set_defaults(func=_cmd_prehension, fields={"window": "--window", "tare": "--tare"})
