"""``wrenchspace grasp``: does a parallel-jaw grasp on a mesh hold the object? (area contacts)."""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from ..constants import STANDARD_GRAVITY
from ..errors import InvalidInputError
from .common import (
    add_closing_args,
    add_json,
    add_plot,
    add_seed,
    add_view,
    print_json,
    warn_sizes,
)


def _closing_text(c: dict[str, Any]) -> str:
    """One line on what happened while the jaws closed."""
    if c["outcome"] == "commanded":
        return "  closing: the object held at the commanded pose (--settle none)"
    if c["outcome"] == "held":
        return (
            f"  closing: friction holds the object where the pads first touch it; jaw width "
            f"{1e3 * c['width']:.4g} mm"
        )
    if c["outcome"] == "settled":
        shift = np.asarray(c["shift"]) * 1e3
        return (
            f"  closing: the object turned {c['turned_deg']:.3g} deg and moved "
            f"[{shift[0]:.2f}, {shift[1]:.2f}, {shift[2]:.2f}] mm in the hand into the pads' "
            f"equilibrium ({c['iterations']} step{'' if c['iterations'] == 1 else 's'}); "
            f"jaw width {1e3 * c['width']:.4g} mm"
        )
    return f"  closing: {c['outcome'].replace('_', ' ')}: {c['reason']}"


def _grasp_text(out: dict[str, Any], obj: Any, model: str) -> str:
    if "residual" not in out:
        return "\n".join(
            [
                f"{model}: the grasp does NOT hold the object of {obj.mass:.4g} kg: the jaws "
                "do not close on it",
                _closing_text(out["closing"]),
            ]
        )
    verdict = "resists" if out["resists"] else "does NOT resist"
    capped = "+" if out["margin_capped"] else ""
    lines = [
        f"{model}: the grasp {verdict} the load of {obj.mass:.4g} kg "
        f"(load margin {out['margin']:.3g}{capped}; residual {out['residual']:.3g}, relative "
        f"{out['relative_residual']:.3g}, solver {out['solver']}; closing force up to "
        f"{out['force']:.4g} N per jaw)",
        _closing_text(out["closing"]),
    ]
    if "exact_margin" in out:
        em = out["exact_margin"]
        lo, hi = out["exact_margin_bracket"] or (em, em)
        held = "holds" if out["exact_resists"] else "does NOT hold"
        claim = (
            f"{model} claims {out['margin'] / em:.3f} times it"
            if em > 0
            else f"{model}'s margin is {out['margin']:.3g}"
        )
        lines.append(
            f"  exact Coulomb limit of these patches: load margin {em:.4g} (certified "
            f"{lo:.6g} to {hi:.6g}): the load {held}; {claim}"
        )
    for j in out["jaws"]:
        sat = ", pad fully pressed" if j["saturated"] else ""
        lines.append(
            f"  jaw {j['jaw']}: {j['triangles']} triangles, area {1e6 * j['area']:.4g} mm^2, "
            f"normal force {j['normal_force']:.4g} N, depth {1e3 * j['depth']:.3g} mm{sat}"
        )
    t = out["timings_ms"]
    exact_ms = f", exact check {t['exact']:.2f} ms" if "exact" in t else ""
    lines.append(
        f"  time: closing and patches {t['patch']:.2f} ms, model {t['model']:.2f} ms, "
        f"solve {t['solve']:.2f} ms{exact_ms}, total {t['total']:.2f} ms "
        f"(one-off set-up {t['setup']:.0f} ms)"
    )
    return "\n".join(lines)


def _cmd_grasp(args: argparse.Namespace) -> int:
    from ..contacts.area import PAPER_SETTINGS, area_model, paper_model
    from ..grasps import ParallelJawGrasp
    from ..grippers import YUMI
    from ..io.grippers import read_gripper
    from ..jaws import resists_gravity, warm_up
    from ..objects import DEFAULT_MU, load_object

    gripper = read_gripper(args.gripper) if args.gripper else YUMI
    obj = load_object(
        args.mesh,
        scale=args.scale,
        mass=args.mass,
        com=None if args.com is None else np.asarray(args.com, dtype=float) * args.scale,
        mu=DEFAULT_MU if args.mu is None else args.mu,
        density=args.density,
    )
    warn_sizes(obj, gripper.max_opening, min(gripper.pad_width, gripper.pad_height),
               gripper.max_force)  # fmt: skip
    grasp = ParallelJawGrasp(
        np.asarray(args.center) * args.scale, args.axis, args.approach, args.opening
    )
    options = {"k": args.reach_k} if args.model == "reach" else {}
    if args.paper:
        if args.model == "6dfc-exact" or args.conservative or args.reach_k is not None:
            raise InvalidInputError(
                "--paper: the 6DFC paper's models are point, reach, mfe and 6dfc as "
                "published; leave out --conservative and --reach-k"
            )
        args.settle = PAPER_SETTINGS["settle"]
    if args.conservative:
        if args.model not in ("6dfc", "mfe"):
            raise InvalidInputError(
                f"--conservative: applies to the fitted models 6dfc and mfe, not {args.model}"
            )
        options["conservative"] = True
    setup = time.perf_counter()
    warm_up()
    _ = obj.face_grid  # the index of the mesh's faces, built once per object
    if args.patch == "csg":
        _ = obj.manifold  # and its solid, for the Booleans
    setup = time.perf_counter() - setup
    g = np.asarray(args.gravity_dir, dtype=float)
    if not np.all(np.isfinite(g)) or not np.linalg.norm(g) > 0:
        raise InvalidInputError(f"--gravity-dir: must be a non-zero direction, got {g.tolist()}")
    result = resists_gravity(
        obj,
        grasp,
        gripper,
        paper_model(args.model) if args.paper else area_model(args.model, **options),
        gravity=args.g * g / np.linalg.norm(g),
        lift_accel=args.lift_accel,
        force=args.force,
        exact=args.exact,
        solver=args.solver,
        rng=args.seed,
        patch_method=args.patch,
        settle=args.settle,
        check_exact=args.check_exact,
        patch_depth=PAPER_SETTINGS["patch_depth"] if args.paper else "force",
    )
    if result.closing.outcome in ("missed", "jaw_collision"):
        raise InvalidInputError(result.closing.reason)
    out = result.to_dict()
    out["timings_ms"]["setup"] = 1e3 * setup
    if args.plot:
        from ..plotting import grasp_figure

        out["plot"] = str(grasp_figure(result, obj.mesh, args.plot, gripper))
    if args.view:
        from ..view import grasp_view

        out["view"] = str(grasp_view(obj, grasp, gripper, args.view, result.closing))
    if args.json:
        payload = {
            "mesh": str(args.mesh),
            "grasp": grasp.to_dict(),
            "gripper": gripper.to_dict(),
            "object": {"mass": obj.mass, "com": obj.com.tolist(), "mu": obj.mu},
            "exact": args.exact,
            "seed": args.seed,
            **out,
        }
        print_json(payload)
    else:
        print(_grasp_text(out, obj, args.model))
        if args.plot:
            print(f"  figure: {out['plot']}")
        if args.view:
            print(f"  3D view: {out['view']}")
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace grasp``."""
    gp = sub.add_parser(
        "grasp",
        help="does a parallel-jaw grasp on a mesh hold the object? (area contacts)",
        description="Compute the contact patches of a compliant parallel-jaw gripper "
        "closing on a mesh along --axis through --center, model them with an area contact "
        "model and solve the QP of the 6DFC paper (eq. IV.3): can the jaws hold the "
        "object's weight? Models: point (soft point at the patch centre), reach (every "
        "patch triangle a soft contact), mfe (6D friction ellipsoid at the largest "
        "closing force), 6dfc (6D friction cone). Units: metres after --scale, newtons, "
        "kilograms.",
    )
    gp.add_argument("mesh", metavar="MESH", help="object mesh (STL, OBJ, PLY, OFF, GLB ...)")
    gp.add_argument(
        "--center",
        nargs=3,
        type=float,
        required=True,
        metavar=("X", "Y", "Z"),
        help="grasp centre in mesh units (scaled by --scale)",
    )
    gp.add_argument(
        "--axis",
        nargs=3,
        type=float,
        required=True,
        metavar=("AX", "AY", "AZ"),
        help="closing axis (jaw 0 moves along +axis, jaw 1 along -axis)",
    )
    gp.add_argument(
        "--approach",
        nargs=3,
        type=float,
        metavar=("PX", "PY", "PZ"),
        help="approach direction (the pads' height runs along it; default: the mesh axis "
        "least aligned with --axis)",
    )
    gp.add_argument(
        "--model",
        choices=("point", "reach", "mfe", "6dfc", "6dfc-exact"),
        default="6dfc",
        help="contact model (default 6dfc; 6dfc-exact: the patches' exact Coulomb "
        "wrench sets, one cone per triangle piece, solved by Clarabel)",
    )
    gp.add_argument("--gripper", metavar="FILE", help="gripper JSON (default: YuMi-like)")
    gp.add_argument(
        "--force",
        type=float,
        metavar="F",
        help="largest closing force per jaw, N (default: the gripper's max_force)",
    )
    gp.add_argument("--mu", type=float, metavar="MU", help="friction coefficient (default 0.5)")
    gp.add_argument(
        "--mass",
        type=float,
        metavar="M",
        help="object mass, kg (default: --density times the mesh volume)",
    )
    gp.add_argument(
        "--density",
        type=float,
        default=1240.0,
        metavar="RHO",
        help="density for the default mass, kg/m^3 (default 1240, PLA)",
    )
    gp.add_argument(
        "--com",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        help="centre of mass, mesh units like --center (scaled by --scale; default: the "
        "solid's centroid)",
    )
    gp.add_argument(
        "--gravity-dir",
        nargs=3,
        type=float,
        default=[0.0, 0.0, -1.0],
        metavar=("GX", "GY", "GZ"),
        help="direction of gravity in the mesh frame (default -z)",
    )
    gp.add_argument(
        "--g", type=float, default=STANDARD_GRAVITY, help="gravity, m/s^2 (default 9.81)"
    )
    gp.add_argument(
        "--scale",
        type=float,
        default=1.0,
        metavar="S",
        help="mesh units to metres (0.001 for millimetres); applies to --center too",
    )
    gp.add_argument(
        "--exact",
        action="store_true",
        help="exact conic constraints (Clarabel) instead of the linearisations",
    )
    gp.add_argument(
        "--paper",
        action="store_true",
        help="the 6DFC paper's pipeline as published: the commanded pose (--settle none), "
        "the patch at the pads' largest depth, and the model as published (point: the "
        "ellipsoid at the maximum normal force; reach: the 10 largest triangles; mfe, "
        "6dfc: the plain least-squares fit)",
    )
    gp.add_argument(
        "--conservative",
        action="store_true",
        help="6dfc, mfe: shrink the fitted ellipsoid until its tangent planes stay within "
        "the patch's exact Coulomb set along probe directions (never claims more than the "
        "contact holds; 4-15 %% under it on flat pads, more on curved ones)",
    )
    gp.add_argument(
        "--check-exact",
        action="store_true",
        help="also solve the same patches' exact Coulomb wrench sets (6dfc-exact) and "
        "report their load margin with its certified bracket, and how far the model's "
        "claim is from it",
    )
    gp.add_argument("--reach-k", type=int, metavar="K", help="reach: keep the K largest triangles")
    gp.add_argument(
        "--patch",
        choices=("csg", "clip"),
        default="clip",
        help="how patches are cut from the mesh: clip (numpy clipping of the faces under "
        "the pads, default) or csg (manifold3d Boolean at the settled grasp; same patches)",
    )
    gp.add_argument(
        "--opening",
        type=float,
        metavar="W",
        help="jaw opening before closing, m (default: the gripper's max_opening)",
    )
    add_closing_args(gp)
    add_seed(gp, "seed of the limit-surface sampler")
    gp.add_argument("--solver", metavar="NAME", help="QP back end: daqp, piqp or clarabel")
    add_plot(gp, "save the pressure map and cone projection")
    add_view(gp, "the object, the commanded and settled gripper and the patches")
    add_json(gp)
    gp.set_defaults(func=_cmd_grasp)
