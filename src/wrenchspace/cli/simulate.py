"""``wrenchspace simulate``: label grasps in MuJoCo and write a dataset (extra 'sim')."""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..constants import GRAVITY
from ..errors import InvalidInputError
from .common import (
    add_json,
    add_seed,
    add_sigma_rot,
    check_counts,
    print_json,
    progress_bar,
    uncertainty_of,
    warn_sizes,
)


def _cmd_simulate(args: argparse.Namespace) -> int:

    from .. import _validate
    from ..bundled import bundled
    from ..grippers import YUMI
    from ..io.dataset import LabelledGrasp, read_dataset, write_dataset
    from ..io.grippers import read_gripper
    from ..objects import load_object
    from ..sampling import antipodal_grasps
    from ..sim import SimSettings, simulate_labels

    check_counts(args, "trials", "grasps")
    if (Path(args.out) / "grasps.csv").exists() and not args.overwrite:
        raise InvalidInputError(
            f"--out: {args.out!r} already holds a dataset (grasps.csv); choose another folder "
            "or give --overwrite"
        )
    if args.force is not None:
        _validate.force("--force", args.force)
    source = Path(args.source) if args.source else None
    if bool(source) == bool(args.object):
        raise InvalidInputError("SOURCE/--object: give a mesh, a dataset or --object NAME")
    if source is not None and source.is_dir():
        ds = read_dataset(source)
        objects, gripper = ds.objects, ds.gripper
        rows = [
            replace(
                g,
                mass=g.mass if args.mass is None else args.mass,
                mu=g.mu if args.mu is None else args.mu,
            )
            for g in ds.grasps
        ]
    else:
        obj = (
            bundled(args.object)
            if args.object or source is None
            else load_object(source, scale=args.scale)
        )
        obj = obj.replaced(mass=args.mass, mu=args.mu)
        gripper = read_gripper(args.gripper) if args.gripper else YUMI
        warn_sizes(obj, gripper.max_opening, min(gripper.pad_width, gripper.pad_height),
                   gripper.max_force)  # fmt: skip
        objects = {obj.name: obj}
        grasps = antipodal_grasps(obj, gripper, args.grasps, rng=args.seed)
        g = np.array(GRAVITY)
        rows = [LabelledGrasp(obj.name, x, float("nan"), g, args.force) for x in grasps]
    u = uncertainty_of(args)
    settings = SimSettings(hold_time=args.hold_time)
    bar, task = progress_bar(f"simulating {len(rows)} grasps", len(rows), args.json)
    start = time.perf_counter()
    with bar:
        rows = simulate_labels(
            objects,
            rows,
            gripper,
            trials=args.trials,
            uncertainty=u,
            settings=settings,
            seed=args.seed,
            progress=lambda done, total: bar.update(task, completed=done),
        )
    seconds = time.perf_counter() - start
    try:
        out = write_dataset(args.out, objects, rows, gripper, overwrite=args.overwrite)
    except OSError as exc:
        raise InvalidInputError(f"--out: cannot write {args.out!r} ({exc})") from None
    summary = {
        "out": str(out),
        "grasps": len(rows),
        "trials": args.trials,
        "mean_success": float(np.mean([r.label for r in rows])) if rows else float("nan"),
        "seconds_per_grasp": seconds / max(len(rows), 1),
    }
    if args.json:
        print_json(summary)
    else:
        print(
            f"simulated {summary['grasps']} grasps x {args.trials} trials: mean success "
            f"{summary['mean_success']:.2f}, {summary['seconds_per_grasp']:.2f} s per grasp; "
            f"dataset written to {out}"
        )
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace simulate``."""
    from ..bundled import bundled_names

    si = sub.add_parser(
        "simulate",
        help="label grasps in MuJoCo and write a dataset (extra 'sim')",
        description="Label grasps by simulation: the compliant jaws close on the object "
        "with the closing force, gravity acts, and a trial succeeds if the object stays "
        "(within 5 mm and 10 degrees). Each grasp's label is its success rate over --trials "
        "perturbed trials. SOURCE is a mesh (grasps are sampled: --grasps) or a dataset "
        "directory (its grasps are relabelled). Writes the dataset format that 'evaluate' "
        "reads. MuJoCo collides meshes by their convex hulls.",
    )
    si.add_argument("source", nargs="?", metavar="SOURCE", help="mesh file or dataset folder")
    si.add_argument("--object", choices=bundled_names(), metavar="NAME", help="a bundled object")
    si.add_argument("--out", required=True, metavar="DATASET", help="dataset folder to write")
    si.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the dataset already in --out (refused otherwise; --out may be SOURCE)",
    )
    si.add_argument("--grasps", type=int, default=50, help="antipodal grasps to sample (50)")
    si.add_argument("--trials", type=int, default=5, help="perturbed trials per grasp (5)")
    si.add_argument(
        "--sigma-r",
        type=float,
        default=0.003,
        metavar="M",
        help="grasp position uncertainty per axis, metres (0.003)",
    )
    add_sigma_rot(si)
    si.add_argument("--force", type=float, metavar="F", help="closing force, N")
    si.add_argument(
        "--hold-time", type=float, default=0.5, metavar="S", help="seconds under gravity (0.5)"
    )
    si.add_argument("--gripper", metavar="FILE", help="gripper JSON (default: YuMi-like)")
    si.add_argument(
        "--mass", type=float, metavar="M", help="object mass, kg (written to every row)"
    )
    si.add_argument(
        "--mu", type=float, metavar="MU", help="friction coefficient (0.5; written to every row)"
    )
    si.add_argument("--scale", type=float, default=1.0, metavar="S", help="mesh units to metres")
    add_seed(si)
    add_json(si)
    si.set_defaults(func=_cmd_simulate, fields={"dataset": "--out"})
