"""``wrenchspace label``:
predict every grasp of a dataset in parallel, resumably (local pool or Dask).
"""

from __future__ import annotations

import argparse
from typing import Any

from .common import (
    LazyBar,
    add_closing_args,
    add_criterion,
    add_engine_options,
    add_json,
    add_load_mass,
    add_score_arg,
    add_seed,
    add_sigma_rot,
    check_counts,
    print_json,
)


def _cmd_label(args: argparse.Namespace) -> int:
    from ..engine import label_dataset
    from ..io.grippers import read_cup

    check_counts(args, "robust")
    if args.chunk_size is not None:
        check_counts(args, "chunk_size")
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    with LazyBar(f"labelling {args.dataset}", args.quiet or args.json, "grasps") as bar:
        result = label_dataset(
            args.dataset,
            args.out,
            models=models,
            robust=args.robust,
            sigma_r=args.sigma_r,
            sigma_rot=args.sigma_rot,
            seed=args.seed,
            reach_k=args.reach_k,
            patch=args.patch,
            settle=args.settle,
            lift_accel=args.lift_accel,
            criterion=args.criterion,
            score=args.score,
            cup=read_cup(args.cup) if args.cup else None,
            mass=args.load_mass,
            engine=args.engine,
            workers=args.workers,
            scheduler=args.scheduler,
            chunk_size=args.chunk_size,
            progress=bar.update,
        )
    out = {
        "out": str(result.folder),
        "grasps": result.grasps,
        "computed": result.computed,
        "skipped": result.skipped,
        "chunks": result.chunks,
        "seconds": result.seconds,
        "engine": result.engine,
        "workers": result.workers,
        "grasps_per_second": result.grasps_per_second,
    }
    if args.json:
        print_json(out)
    elif not args.quiet:
        print(
            f"labelled {result.grasps} grasps ({result.computed} computed in {result.chunks} "
            f"chunks, {result.skipped} already done) with {result.engine} x "
            f"{result.workers} in {result.seconds:.1f} s "
            f"({result.grasps_per_second:.1f} grasps/s); results in {result.folder}"
        )
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace label``."""

    lb = sub.add_parser(
        "label",
        help="predict every grasp of a dataset in parallel, resumably (local pool or Dask)",
        description="Predict the reliability of every grasp of a labelled dataset under the "
        "models, in chunks on a local process pool (all cores) or on Dask distributed "
        "(--engine dask: a LocalCluster, or --scheduler tcp://HOST:8786). Each finished chunk "
        "is committed to RESULTS/results.sqlite; running the same command again resumes. "
        "Results do not depend on the engine, the workers or the chunking.",
    )
    lb.add_argument("dataset", metavar="DATASET", help="dataset directory")
    lb.add_argument("--out", required=True, metavar="RESULTS", help="results folder")
    lb.add_argument(
        "--models",
        default="6dfc",
        help="comma separated: parallel-jaw models point, reach, mfe, 6dfc, or suction "
        "metrics pc3d, ss, wr, rwr (rows read as suction targets and approaches) (6dfc)",
    )
    lb.add_argument(
        "--robust", type=int, default=10, metavar="N", help="samples per grasp (10; RWR too)"
    )
    lb.add_argument("--cup", metavar="FILE", help="suction cup JSON (suction metrics)")
    lb.add_argument(
        "--sigma-r",
        type=float,
        default=0.003,
        metavar="M",
        help="grasp position uncertainty per axis, metres (0.003)",
    )
    add_sigma_rot(lb)
    lb.add_argument(
        "--reach-k",
        type=int,
        metavar="K",
        help="REACH: only the K largest triangles of each patch (default all; the 6DFC "
        "paper's baseline used 10)",
    )
    lb.add_argument(
        "--patch",
        choices=("csg", "clip"),
        default="clip",
        help="contact patches by clipping in numpy or by manifold3d CSG (clip)",
    )
    add_closing_args(lb)
    add_score_arg(lb)
    add_load_mass(lb)
    add_engine_options(lb)
    lb.add_argument(
        "--chunk-size",
        type=int,
        metavar="N",
        help="grasps per chunk, committed together (up to 100, at least 4 chunks per worker)",
    )
    add_seed(lb, "seed; each grasp's samples come from it and the grasp itself, not its row")
    add_criterion(lb)
    add_json(lb)
    lb.set_defaults(
        func=_cmd_label,
        fields={
            "results": "--out",
            "predictions": "--out",
            "mass": "--load-mass",
            "gripper": "DATASET",
        },
    )
