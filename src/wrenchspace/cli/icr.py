"""``wrenchspace icr``: independent contact regions for form-closure grasps (Krug et al.)."""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .common import (
    add_json,
    add_plot,
    load_mesh_object,
    print_json,
    seed_arg,
)


def _cmd_icr(args: argparse.Namespace) -> int:
    from ..icr import ContactGraph, ews_approximation

    obj = load_mesh_object(args)
    if args.com is not None:
        obj = obj.replaced(com=np.asarray(args.com, dtype=float) * args.scale)
    graph = ContactGraph.from_object(obj)
    given = [x is not None for x in (args.contacts, args.points, args.random)]
    if sum(given) != 1:
        raise InvalidInputError(
            "--contacts/--points/--random: give the prototype's vertices, its points or "
            "--random SEED"
        )
    proto, snapped, tws = _prototype_and_tws(args, graph)
    start = time.perf_counter()
    regions, info = _regions(args, graph, proto, tws)
    seconds = time.perf_counter() - start
    check = ews_approximation(graph, proto, regions, tws)
    out = {
        "object": obj.name,
        "vertices": len(graph.points),
        "com": obj.com.tolist(),
        "scale": graph.scale,
        "method": args.method if args.regions is None else "given",
        "prototype": proto.tolist(),
        "prototype_points": graph.points[proto].tolist(),
        **snapped,
        "tws": tws if np.isscalar(tws) else np.asarray(tws).tolist(),
        "regions": [r.tolist() for r in regions],
        "region_points": [graph.points[r].tolist() for r in regions],
        "sizes": [len(r) for r in regions],
        "points": int(sum(len(r) for r in regions)),
        "valid": bool(check.valid),
        "seconds": seconds,
        **info,
    }
    if args.ply:
        out["ply"] = str(_write_ply(args.ply, graph, regions))
    if args.plot:
        from ..plotting import icr_figure

        title = f"independent contact regions ({out['method']}): {out['points']} points"
        icr_figure(graph.points, regions, proto, args.plot, title, obj.mesh, obj.com)
        out["plot"] = args.plot
    if args.json:
        print_json(out)
        return 0
    _print_icr(out, check.valid)
    return 0


def _regions(
    args: argparse.Namespace, graph: Any, proto: Any, tws: Any
) -> tuple[list[Any], dict[str, Any]]:
    """The regions: grown by the chosen method, or given (``--regions``) and, with
    ``--remove``, shrunk by the removal heuristic (Fig. 5) until Algorithm 1 accepts them."""
    from ..icr import (
        grow_regions,
        grow_regions_brute_force,
        parallel_shift_regions,
        remove_restrictive,
    )

    order = None if args.grow is None else [int(x) for x in args.grow.split(",")]
    fixed = {int(k): [int(proto[int(k)])] for k in (args.fixed or [])}
    if args.regions is not None:
        regions = _read_regions(args.regions, graph, proto)
        if not args.remove:
            return regions, {}
        regions, _, removed = remove_restrictive(graph, proto, regions, tws)
        return regions, {"removed": removed}
    if args.remove:
        raise InvalidInputError("--remove: shrinks given regions; use it with --regions FILE")
    if args.method == "qp":
        regions, _, info = grow_regions(
            graph, proto, tws, order=order, fixed=fixed, depth=args.depth
        )
        return regions, info
    if args.method == "shift":
        return parallel_shift_regions(graph, proto, tws, depth=args.depth), {}
    depth = 1 if args.depth is None else args.depth
    return grow_regions_brute_force(graph, proto, tws, order=order, fixed=fixed, depth=depth), {}


def _read_regions(path: str, graph: Any, proto: Any) -> list[Any]:
    """``--regions``: a JSON list with one region per prototype contact (or this command's
    ``--json`` output), each a list of vertex indices or of ``[x, y, z]`` points (metres,
    snapped to the nearest vertex); every region must hold its prototype contact."""
    from ..io.files import read_json

    data = read_json(path, "--regions")
    if isinstance(data, dict) and "regions" in data:  # the command's own --json output
        data = data["regions"]
    if not isinstance(data, list) or len(data) != len(proto):
        raise InvalidInputError(
            f"--regions: expected a list of {len(proto)} regions (one per contact)"
        )
    regions = []
    for k, region in enumerate(data):
        try:
            values = np.asarray(region, dtype=float)
        except (TypeError, ValueError):
            raise InvalidInputError(f"--regions[{k}]: expected numbers") from None
        if values.ndim == 2 and values.shape[1] == 3:
            idx, _ = graph.nearest(values)
        elif values.ndim == 1 and len(values) and np.all(values == np.round(values)):
            idx = values.astype(np.int64)
            if np.any((idx < 0) | (idx >= len(graph.points))):
                raise InvalidInputError(f"--regions[{k}]: vertex indices out of range")
        else:
            raise InvalidInputError(f"--regions[{k}]: expected vertex indices or [x, y, z] points")
        if int(proto[k]) not in idx:
            raise InvalidInputError(f"--regions[{k}]: must hold its contact, vertex {proto[k]}")
        regions.append(np.unique(idx))
    return regions


def _write_ply(path: str, graph: Any, regions: list[Any]) -> Any:
    """The regions' points as a coloured PLY point cloud (one colour per region)."""
    from pathlib import Path

    import trimesh

    pts = np.vstack([graph.points[r] for r in regions])
    k = np.concatenate([np.full(len(r), i) for i, r in enumerate(regions)])
    colours = np.array([np.sin(k * 2.4 + c) for c in (0.0, 2.1, 4.2)]).T * 110 + 140
    rgba = np.column_stack([colours, np.full(len(k), 255)]).astype(np.uint8)
    try:
        trimesh.PointCloud(pts, colors=rgba).export(path)
    except OSError as exc:
        raise InvalidInputError(f"--ply: cannot write {path!r} ({exc})") from None
    return Path(path)


def _print_icr(out: dict[str, Any], valid: bool) -> None:
    """The text output."""
    tws = out["tws"]
    tws_text = f"ball of radius {tws:.4g}" if isinstance(tws, float) else f"{len(tws)} wrenches"
    print(
        f"{out['object']}: {out['vertices']} vertices, prototype {out['prototype']}, TWS "
        f"{tws_text} (forces in unit contact forces, torques divided by {out['scale']:.4g} m)"
    )
    if "snap" in out:
        for p, i, d in zip(out["given_points"], out["prototype"], out["snap"], strict=True):
            print(f"  point {p} -> vertex {i} ({1e3 * d:.3g} mm away)")
    removed = f", {len(out['removed'])} points removed" if "removed" in out else ""
    print(
        f"{out['method']}: {out['points']} points in {len(out['sizes'])} regions "
        f"{out['sizes']}{removed}, {out['seconds']:.3f} s; Algorithm 1 on the result: "
        f"{'valid' if valid else 'INVALID'}"
    )
    if "plot" in out:
        print(f"figure: {out['plot']}")


def _prototype_and_tws(args: argparse.Namespace, graph: Any) -> tuple[Any, dict, Any]:
    """The prototype's vertices (given as indices or as points snapped to the nearest
    vertices, or a random form-closure grasp), what the snapping did, and the task wrench
    space (a file of wrenches, a ball's radius, or the default ball)."""
    from ..icr import default_tws, prototype_gws, random_prototype

    snapped: dict[str, Any] = {}
    if args.points is not None:
        if len(args.points) % 3:
            raise InvalidInputError(f"--points: expected x y z triples, got {len(args.points)}")
        given = np.asarray(args.points, dtype=float).reshape(-1, 3) * args.scale
        proto, dist = graph.nearest(given)
        snapped = {"given_points": given.tolist(), "snap": dist.tolist()}
    elif args.contacts is not None:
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
        if not np.all(np.isfinite(tws)):
            raise InvalidInputError("--tws: every wrench component must be a finite number")
    else:
        prototype_gws(graph, proto)  # refuses a prototype that is not form closure
        tws = default_tws(graph, proto) if args.tws_radius is None else args.tws_radius
    return proto, snapped, tws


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
        "--points",
        nargs="+",
        type=float,
        metavar="X",
        help="the prototype's contacts as points (x y z per contact, mesh units), snapped to "
        "the nearest vertices (reported): vertex numbers differ between tools",
    )
    ic.add_argument(
        "--com",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        help="the centre of mass, mesh units (default the mesh's, uniform density)",
    )
    ic.add_argument(
        "--regions",
        metavar="FILE",
        help="check given regions (JSON: one list of vertex indices or [x, y, z] points in "
        "metres per contact, or this command's --json output) with Algorithm 1 instead of "
        "growing them",
    )
    ic.add_argument(
        "--remove",
        action="store_true",
        help="with --regions: drop the most restrictive points (Fig. 5) until they are valid",
    )
    ic.add_argument("--ply", metavar="FILE", help="write the regions' points as a PLY cloud")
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
    ic.add_argument(
        "--tws",
        metavar="FILE",
        help="TWS as a JSON list of 6-vectors (f; tau / lambda): forces in units of one "
        "contact's unit normal force, torques about the COM divided by lambda, the largest "
        "vertex distance from the COM (reported as 'scale')",
    )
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
