"""``wrenchspace icr``: independent contact regions for form-closure grasps (Krug et al.)."""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .common import (
    add_json,
    add_plot,
    load_mesh_object,
    seed_arg,
)


def _cmd_icr(args: argparse.Namespace) -> int:
    from ..icr import (
        ContactGraph,
        ews_approximation,
        grow_regions,
        grow_regions_brute_force,
        parallel_shift_regions,
    )

    obj = load_mesh_object(args)
    graph = ContactGraph.from_object(obj)
    if (args.contacts is None) == (args.random is None):
        raise InvalidInputError(
            "--contacts/--random: give the prototype's vertices or --random SEED"
        )
    proto, tws = _prototype_and_tws(args, graph)
    order = None if args.grow is None else [int(x) for x in args.grow.split(",")]
    fixed = {int(k): [int(proto[int(k)])] for k in (args.fixed or [])}
    start = time.perf_counter()
    if args.method == "qp":
        regions, _, info = grow_regions(
            graph, proto, tws, order=order, fixed=fixed, depth=args.depth
        )
    elif args.method == "shift":
        regions = parallel_shift_regions(graph, proto, tws, depth=args.depth)
        info = {}
    else:
        regions = grow_regions_brute_force(
            graph,
            proto,
            tws,
            order=order,
            fixed=fixed,
            depth=1 if args.depth is None else args.depth,
        )
        info = {}
    seconds = time.perf_counter() - start
    check = ews_approximation(graph, proto, regions, tws)
    out = {
        "object": obj.name,
        "vertices": len(graph.points),
        "method": args.method,
        "prototype": proto.tolist(),
        "tws": tws if np.isscalar(tws) else np.asarray(tws).tolist(),
        "regions": [r.tolist() for r in regions],
        "sizes": [len(r) for r in regions],
        "points": int(sum(len(r) for r in regions)),
        "valid": bool(check.valid),
        "seconds": seconds,
        **info,
    }
    if args.plot:
        from ..plotting import icr_figure

        title = f"independent contact regions ({args.method}): {out['points']} points"
        icr_figure(graph.points, regions, proto, args.plot, title)
        out["plot"] = args.plot
    if args.json:
        print(json.dumps(out, default=float))
        return 0
    tws_text = (
        f"ball of radius {tws:.4g}" if isinstance(tws, (int, float)) else f"{len(tws)} wrenches"
    )
    print(f"{obj.name}: {len(graph.points)} vertices, prototype {proto.tolist()}, TWS {tws_text}")
    print(
        f"{args.method}: {out['points']} points in {len(regions)} regions {out['sizes']}, "
        f"{seconds:.3f} s; Algorithm 1 on the result: {'valid' if check.valid else 'INVALID'}"
    )
    if args.plot:
        print(f"figure: {args.plot}")
    return 0


def _prototype_and_tws(args: argparse.Namespace, graph: Any) -> tuple[Any, Any]:
    """The prototype's vertices (given, or a random form-closure grasp) and the task
    wrench space (a file of wrenches, a ball's radius, or the default ball)."""
    from ..icr import default_tws, prototype_gws, random_prototype

    if args.contacts is not None:
        bad = [v for v in args.contacts if not 0 <= v < len(graph.points)]
        if bad:
            raise InvalidInputError(
                f"--contacts: vertex indices must be in 0..{len(graph.points) - 1}, got {bad}"
            )
        proto = np.asarray(args.contacts, dtype=np.int64)
    else:
        proto = random_prototype(graph, args.fingers, args.random)
    if args.tws is not None:
        from ..io.files import read_json

        try:
            tws: Any = np.asarray(read_json(args.tws, "--tws"), dtype=float)
        except ValueError as exc:  # ragged or not numbers
            raise InvalidInputError(f"--tws: expected a JSON list of 6-vectors ({exc})") from None
        if tws.ndim != 2 or tws.shape[1] != 6:
            raise InvalidInputError(f"--tws: expected a JSON list of 6-vectors, got {tws.shape}")
    else:
        prototype_gws(graph, proto)  # refuses a prototype that is not form closure
        tws = default_tws(graph, proto) if args.tws_radius is None else args.tws_radius
    return proto, tws


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace icr``."""
    from ..bundled import bundled_names

    ic = sub.add_parser(
        "icr",
        help="independent contact regions for form-closure grasps (Krug et al.)",
        description="Grow, around a prototype form-closure grasp of frictionless contacts at "
        "mesh vertices, one region per contact such that any choice of one point per region "
        "resists the task wrench space: qp (Algorithm 1, prioritised growth), shift (the "
        "parallel-shift baseline) or brute (every combination checked; small regions).",
    )
    ic.add_argument("mesh", nargs="?", metavar="MESH", help="object mesh file")
    ic.add_argument("--object", choices=bundled_names(), metavar="NAME", help="a bundled object")
    ic.add_argument(
        "--contacts",
        nargs="+",
        type=int,
        metavar="I",
        help="vertex indices of the prototype's contacts",
    )
    ic.add_argument(
        "--random",
        type=seed_arg,
        metavar="SEED",
        help="a random form-closure prototype instead (with --fingers)",
    )
    ic.add_argument("--fingers", type=int, default=7, help="contacts of a random prototype (7)")
    ic.add_argument(
        "--tws-radius",
        type=float,
        metavar="R",
        help="TWS ball radius (default half the prototype's GWS insphere)",
    )
    ic.add_argument("--tws", metavar="FILE", help="TWS as a JSON list of 6-vectors")
    ic.add_argument(
        "--method",
        choices=("qp", "shift", "brute"),
        default="qp",
        help="region method (default qp)",
    )
    ic.add_argument("--depth", type=int, metavar="D", help="largest BFS depth from each contact")
    ic.add_argument("--grow", metavar="ORDER", help="priority order, e.g. 3,0,1,2,4,5,6")
    ic.add_argument(
        "--fixed", nargs="+", type=int, metavar="K", help="regions kept at their prototype contact"
    )
    ic.add_argument("--mass", type=float, help=argparse.SUPPRESS)
    ic.add_argument("--mu", type=float, help=argparse.SUPPRESS)
    ic.add_argument("--scale", type=float, default=1.0, metavar="S", help="mesh units to metres")
    add_plot(ic, "the regions on the mesh")
    add_json(ic)
    ic.set_defaults(func=_cmd_icr)
