"""``wrenchspace suction``: seal and wrench resistance of a suction grasp (Dex-Net 3.0 model)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ..constants import STANDARD_GRAVITY
from .common import (
    add_json,
    add_seed,
    check_counts,
    load_mesh_object,
    print_json,
    unit_vector,
    warn_sizes,
)


def _cmd_suction(args: argparse.Namespace) -> int:
    from ..grasps import SuctionGrasp
    from ..grippers import BELLOWS_20MM
    from ..io.grippers import read_cup
    from ..suction import METRICS, nearest_surface_normal, suction_metrics

    obj = load_mesh_object(args)
    cup = read_cup(args.cup) if args.cup else BELLOWS_20MM
    warn_sizes(obj, float("inf"), 2 * cup.radius)
    point = np.asarray(args.point, dtype=float) * args.scale
    if args.approach is None:
        approach = nearest_surface_normal(obj, point)[1]
    else:
        approach = np.asarray(args.approach, dtype=float)
    grasp = SuctionGrasp(point, approach)
    metrics = (
        METRICS if args.metric == "all" else (() if args.metric == "seal" else (args.metric,))
    )
    check_counts(args, "samples")
    mass = args.mass if args.mass is not None else obj.mass
    out = suction_metrics(
        obj,
        grasp,
        cup,
        metrics=tuple(metrics),
        mass=mass,
        gravity=args.g * unit_vector(args.gravity_dir),
        n=args.samples,
        model=args.model,
        rng=args.seed,
    )
    out = {"grasp": grasp.to_dict(), "cup": cup.to_dict(), "mass": mass, **out}
    if args.json:
        print_json(out)
        return 0
    seal = out["seal"]
    verdict = "seals" if seal["formed"] else f"does NOT seal ({seal['reason']})"
    stretch = seal["max_stretch"]
    print(
        f"suction at {np.round(1e3 * grasp.point, 2).tolist()} mm along "
        f"{np.round(grasp.approach, 3).tolist()}: the cup {verdict}; largest spring stretch "
        f"{'n/a' if not np.isfinite(stretch) else f'{100 * stretch:.2f} %'} "
        f"(limit {100 * cup.max_stretch:.0f} %)"
    )
    for m in METRICS:
        if m in out:
            extra = ""
            if m == "rwr":
                lo, hi = out["rwr_interval"]
                extra = f"  [{lo:.2f}, {hi:.2f}], {args.samples} samples"
            print(f"  {m}: {out[m]:.4g}{extra}")
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace suction``."""
    from ..bundled import bundled_names

    su = sub.add_parser(
        "suction",
        help="seal and wrench resistance of a suction grasp (Dex-Net 3.0 model)",
        description="Place a suction cup on a mesh at --point along --approach (default: "
        "the inward normal of the nearest face) and report whether it seals (quasi-static "
        "spring model), and the metrics PC3D, SS, WR and RWR of the Dex-Net 3.0 supplement "
        "with the compliant suction ring contact model.",
    )
    su.add_argument("mesh", nargs="?", metavar="MESH", help="object mesh file")
    su.add_argument("--object", choices=bundled_names(), metavar="NAME", help="a bundled object")
    su.add_argument(
        "--point",
        nargs=3,
        type=float,
        required=True,
        metavar=("X", "Y", "Z"),
        help="target point, mesh units (scaled by --scale)",
    )
    su.add_argument(
        "--approach",
        nargs=3,
        type=float,
        metavar=("AX", "AY", "AZ"),
        help="approach direction, into the object",
    )
    su.add_argument("--cup", metavar="FILE", help="cup JSON (default: a 20 mm bellows cup)")
    su.add_argument(
        "--metric",
        choices=("seal", "pc3d", "ss", "wr", "rwr", "all"),
        default="all",
        help="what to compute (default all)",
    )
    su.add_argument(
        "--model",
        choices=("ring", "soft"),
        default="ring",
        help="contact model: suction ring (default) or soft-finger suction",
    )
    su.add_argument("--samples", type=int, default=50, help="RWR samples (50)")
    su.add_argument("--mass", type=float, metavar="M", help="object mass, kg")
    su.add_argument("--mu", type=float, metavar="MU", help="friction coefficient (0.5)")
    su.add_argument(
        "--gravity-dir",
        nargs=3,
        type=float,
        default=[0.0, 0.0, -1.0],
        metavar=("GX", "GY", "GZ"),
        help="gravity direction, mesh frame (-z)",
    )
    su.add_argument("--g", type=float, default=STANDARD_GRAVITY, help="gravity, m/s^2 (9.81)")
    su.add_argument("--scale", type=float, default=1.0, metavar="S", help="mesh units to metres")
    add_seed(su, "seed of the RWR samples")
    add_json(su)
    su.set_defaults(func=_cmd_suction)
