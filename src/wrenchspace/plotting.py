"""Figures (matplotlib): contact patches and projections of 6D friction cones.

- :func:`plot_patches`: the pressure map of contact patches on the object mesh, as in
  Fig. 1(b) of the 6DFC paper (warmer is higher pressure);
- :func:`plot_friction_cone`: a 3D projection of a 6D friction cone, its ellipsoids at
  several closing forces, each centred at ``f_C f_N`` (Fig. 2(c));
- :func:`grasp_figure`: both, for a :class:`~wrenchspace.jaws.JawResult`, saved to a file;
- :func:`plot_grasps` and :func:`plan_figure`: planned grasps on the object in its stable
  poses, the open gripper drawn as boxes, labelled with their reliability;
- :func:`evaluation_figure`: precision-recall curves and the success-vs-attempt curve of
  each model on a labelled dataset.

matplotlib is imported only when a figure is made, with the non-interactive Agg back end
when no other has been chosen.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInputError, MissingDependencyError
from .limit_surface import LimitSurface
from .patch import ContactPatch

__all__ = [
    "evaluation_figure",
    "grasp_figure",
    "icr_figure",
    "plan_figure",
    "plot_closing",
    "plot_friction_cone",
    "plot_grasp",
    "plot_grasps",
    "plot_patches",
    "plot_suction",
    "prehension_figure",
    "pyplot",
    "save_figure",
]

_LABELS = (
    "$f_x$ (N)",
    "$f_y$ (N)",
    "$f_z$ (N)",
    r"$\tau_x$ (N m)",
    r"$\tau_y$ (N m)",
    r"$\tau_z$ (N m)",
)


def pyplot() -> Any:
    """``matplotlib.pyplot``, on the non-interactive Agg back end unless pyplot is already
    in use (figures are written to files)."""
    try:
        import matplotlib
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        raise MissingDependencyError("figures need matplotlib: pip install matplotlib") from None
    if "matplotlib.pyplot" not in __import__("sys").modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str | Path, dpi: int = 130) -> Path:
    """Write ``fig`` to ``path`` and close it; an unwritable path is an
    :class:`~wrenchspace.errors.InvalidInputError` naming the figure."""
    path = Path(path)
    try:
        fig.savefig(path, dpi=dpi)
    except (OSError, ValueError) as exc:
        raise InvalidInputError(f"figure: cannot write {str(path)!r} ({exc})") from None
    finally:
        pyplot().close(fig)
    return path


def _draw_mesh(ax: Any, tri: NDArray, alpha: float) -> None:
    """Draw ``(m, 3, 3)`` triangles in light grey on a 3D axes."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax.add_collection3d(
        Poly3DCollection(tri, facecolor="0.8", edgecolor="0.55", linewidth=0.1, alpha=alpha)
    )


def _equal_axes(
    ax: Any, lo: NDArray, hi: NDArray, margin: float = 0.0, floor: bool = False
) -> None:
    """Equal scales on a 3D axis around the box ``[lo, hi]`` (plus ``margin``), in metres;
    ``floor`` starts z at ``lo[2]`` when the cube would reach below it (a table)."""
    centre = 0.5 * (lo + hi)
    half = 0.5 * float(np.max(hi - lo)) + margin
    z0 = max(centre[2] - half, lo[2]) if floor else centre[2] - half
    ax.set(
        xlim=(centre[0] - half, centre[0] + half),
        ylim=(centre[1] - half, centre[1] + half),
        zlim=(z0, centre[2] + half),
        xlabel="x (m)",
        ylabel="y (m)",
        zlabel="z (m)",
    )


def plot_patches(
    mesh: Any, patches: Sequence[ContactPatch], ax: Any = None, margin: float = 0.3
) -> Any:
    """Draw the object faces near the patches (grey) and the patches coloured by pressure.

    Args:
        mesh: the object's ``trimesh.Trimesh``.
        patches: contact patches on it (one, for a close-up as in Fig. 1(b)).
        ax: a 3D matplotlib axes (one is made if ``None``).
        margin: how much of the surroundings to show, as a fraction of the patches' size.

    Returns:
        The axes.
    """
    plt = pyplot()
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if ax is None:
        ax = plt.figure().add_subplot(projection="3d")
    pts = np.vstack([p.triangles.reshape(-1, 3) for p in patches])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    margin = margin * max(float(np.max(hi - lo)), 1e-4)
    tri = np.asarray(mesh.triangles)
    near = np.any(np.all((tri >= lo - margin) & (tri <= hi + margin), axis=2), axis=1)
    ax.add_collection3d(
        Poly3DCollection(tri[near], facecolor="0.85", edgecolor="0.6", linewidth=0.2, alpha=0.3)
    )
    pressure = np.concatenate([p.pressures for p in patches]) / 1e3
    norm = plt.Normalize(0.0, float(pressure.max()))
    cmap = plt.get_cmap("inferno")
    # Lift each patch a hair along its normals so that it is drawn over the mesh.
    lifted = np.vstack([p.triangles - 1e-2 * margin * p.normals[:, None, :] for p in patches])
    ax.add_collection3d(Poly3DCollection(lifted, facecolor=cmap(norm(pressure)), edgecolor="none"))
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    ax.figure.colorbar(sm, ax=ax, shrink=0.6, label="pressure (kPa)")
    _equal_axes(ax, lo, hi, margin)
    jaws = ", ".join(str(p.jaw) for p in patches)
    title = f"jaw {jaws}: contact patch pressure"
    full = [p for p in patches if p.saturated]
    if full:  # the pad is fully pressed: its elastic pressure is scaled up to the force
        p = full[0]
        elastic = float(p.pressures.max()) * p.elastic_force / p.force / 1e3
        title += (
            f"\npad saturated (pressed {1e3 * p.depth:.3g} mm): the elastic pad makes "
            f"{p.elastic_force:.3g} of {p.force:.3g} N\n(at most {elastic:.3g} kPa); "
            f"pressures shown scaled up to the closing force"
        )
    ax.set_title(title, fontsize=9)
    return ax


def plot_friction_cone(
    surface: LimitSurface,
    normal_wrench: NDArray,
    max_force: float,
    axes: tuple[int, int, int] = (0, 2, 5),
    forces: Sequence[float] = (0.25, 0.5, 0.75, 1.0),
    ax: Any = None,
    title: str = "6D friction cone",
) -> Any:
    """A 3D projection of the 6D friction cone ``(w - f f_N)^T A (w - f f_N) <= f^2``, in
    the patch frame (origin at the pressure centre, z along the inward normal).

    The projection of an ellipsoid ``{w : w^T A w <= 1}`` onto the components ``axes`` is
    the ellipsoid ``{y : y^T (S A^-1 S^T)^-1 y <= 1}``; it is drawn at the closing forces
    ``forces`` (fractions of ``max_force``), centred at ``f S f_N``, each named in the
    legend.
    """
    if len(set(axes)) != 3 or not all(0 <= a < 6 for a in axes):
        raise InvalidInputError(f"axes: expected 3 distinct wrench components 0-5, got {axes}")
    plt = pyplot()
    if ax is None:
        ax = plt.figure().add_subplot(projection="3d")
    sel = list(axes)
    cov = np.linalg.inv(surface.A)[np.ix_(sel, sel)]
    lam, Q = np.linalg.eigh(0.5 * (cov + cov.T))
    L = Q * np.sqrt(np.maximum(lam, 0.0))
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 30), np.linspace(0, np.pi, 15))
    sphere = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], axis=-1)
    from matplotlib.lines import Line2D

    cmap = plt.get_cmap("viridis")
    handles = []
    for frac in forces:
        f = frac * max_force
        pts = f * sphere @ L.T + f * np.asarray(normal_wrench)[sel]
        colour = cmap(0.85 * (1.0 - frac))  # dark to light as the force drops
        ax.plot_wireframe(
            pts[..., 0], pts[..., 1], pts[..., 2], color=colour, linewidth=0.4, alpha=0.8
        )
        handles.append(Line2D([], [], color=colour, linewidth=2, label=f"$f_C$ = {f:.3g} N"))
    ax.set(xlabel=_LABELS[axes[0]], ylabel=_LABELS[axes[1]], zlabel=_LABELS[axes[2]])
    ax.legend(
        handles=handles, loc="upper left", fontsize=7, title="closing force", title_fontsize=7
    )
    ax.set_title(f"{title}\nprojected on its patch frame (z: inward normal)", fontsize=9)
    return ax


def grasp_figure(result: Any, mesh: Any, path: str | Path, gripper: Any = None) -> Path:
    """Save the closing (with ``gripper``: the commanded and the settled gripper), a patch's
    pressure map (jaw 0's, or a saturated pad's) and, for ellipsoid models, jaw 0's cone
    projection.

    Args:
        result: a :class:`~wrenchspace.jaws.JawResult` (or :class:`~wrenchspace.jaws.JawContacts`).
        mesh: the object's mesh.
        path: an image file (its suffix picks the format: .png, .pdf, .svg ...).
        gripper: the gripper, to draw the closing panel.
    """
    from .contacts.area import EllipsoidCone

    plt = pyplot()
    jc = getattr(result, "contacts", result)
    closing = getattr(result, "closing", None) or getattr(jc, "closing", None)
    panels = []
    if gripper is not None and closing is not None:
        panels.append("closing")
    if jc is not None:
        panels.append("patch")
        cone = next(
            (c.model for c in jc.grasp.contacts if isinstance(c.model, EllipsoidCone)), None
        )
        if cone is not None:
            panels.append("cone")
    fig = plt.figure(figsize=(5.5 * max(len(panels), 1), 5))
    for k, panel in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), k + 1, projection="3d")
        if panel == "closing":
            plot_closing(mesh, closing, gripper, ax)
        elif panel == "patch":
            shown = next((p for p in jc.patches if p.saturated), jc.patches[0])
            plot_patches(mesh, [shown], ax)
        elif cone is not None:
            plot_friction_cone(
                cone.surface, cone.normal_wrench, cone.max_force, ax=ax, title="jaw 0: 6D cone"
            )
    fig.tight_layout()
    return save_figure(fig, path, 150)


#: Corner index pairs of a box's 12 edges (corners as :func:`gripper_box_corners` orders
#: them).
BOX_EDGES = np.array(
    [(0, 1), (0, 2), (1, 3), (2, 3), (4, 5), (4, 6), (5, 7), (6, 7), (0, 4), (1, 5), (2, 6),
     (3, 7)]
)  # fmt: skip


def plot_grasps(
    mesh: Any,
    grasps: Sequence[Any],
    gripper: Any,
    transform: NDArray | None = None,
    labels: Sequence[str] | None = None,
    ax: Any = None,
    closings: Sequence[Any] | None = None,
    empty: str = "no grasp",
) -> Any:
    """Draw the object (placed by ``transform``, e.g. a stable pose, with the table
    ``z = 0`` then drawn) and each grasp's open gripper as wire boxes with its closing axis
    and its pad centres, best first in warmer colours, named in the legend by rank and
    ``labels``. With ``closings`` (:class:`~wrenchspace.closing.Closing`, one per grasp),
    the commanded gripper is dashed, the hand where it ends up once the object has settled
    solid, and the settled contact patches filled. Without grasps, ``empty`` is written
    across the panel."""
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    plt = pyplot()
    if ax is None:
        ax = plt.figure().add_subplot(projection="3d")
    T = np.eye(4) if transform is None else np.asarray(transform, dtype=float)
    R, t = T[:3, :3], T[:3, 3]
    tri = np.asarray(mesh.triangles) @ R.T + t
    _draw_mesh(ax, tri, 0.5)
    pts = [tri.reshape(-1, 3)]
    cmap = plt.get_cmap("autumn")
    handles = []
    for i, g in enumerate(grasps):
        colour = cmap(i / max(len(grasps) - 1, 1))
        closing = None if closings is None else closings[i]
        opening = gripper.opening_for(g)
        edges = _gripper_edges(gripper, g, opening) @ R.T + t
        style = "--" if closing is not None else "-"
        for a, b in edges:
            ax.plot(*zip(a, b, strict=True), color=colour, linewidth=0.7, linestyle=style)
        pts.append(edges.reshape(-1, 3))
        c, axis = R @ g.center + t, R @ g.axis
        pads = c + np.outer([-0.5 * opening, 0.5 * opening], axis)  # the open pad faces
        if closing is not None and closing.pads is not None:
            x0, x1 = closing.pads
            settled = _gripper_edges(gripper, closing.grasp, x1 - x0, 0.5 * (x0 + x1))
            for a, b in settled @ R.T + t:
                ax.plot(*zip(a, b, strict=True), color=colour, linewidth=1.0)
            gs = closing.grasp
            pads = (gs.center + np.outer([x0, x1], gs.axis)) @ R.T + t
            for p in closing.patches or ():
                ax.add_collection3d(
                    Poly3DCollection(p.triangles @ R.T + t, facecolor=colour, edgecolor="k",
                                     linewidth=0.2)
                )  # fmt: skip
        ax.plot(*zip(pads[0], pads[1], strict=True), color=colour, linewidth=1.5)
        ax.scatter(*pads.T, color=colour, edgecolor="k", s=14, depthshade=False)
        name = f"#{i + 1}" + ("" if labels is None else f" {labels[i]}")
        handles.append(Line2D([], [], color=colour, marker="o", markeredgecolor="k", label=name))
    if closings is not None and len(grasps):
        handles.append(Line2D([], [], color="0.4", linestyle="--", linewidth=0.7,
                              label="commanded"))  # fmt: skip
        handles.append(Line2D([], [], color="0.4", linewidth=1.0, label="settled"))
    P = np.vstack(pts)
    _equal_axes(ax, P.min(axis=0), P.max(axis=0), floor=transform is not None)
    if transform is not None:  # the table the object rests on
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        table = [[(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)]]
        ax.add_collection3d(Poly3DCollection(table, facecolor="tab:brown", alpha=0.15))
        handles.append(Line2D([], [], color="tab:brown", alpha=0.4, linewidth=4,
                              label="table z = 0"))  # fmt: skip
    if not len(grasps):
        ax.text2D(0.5, 0.5, empty, transform=ax.transAxes, ha="center", fontsize=8)
    if handles:
        ax.legend(handles=handles, loc="upper left", fontsize=6)
    return ax


def gripper_box_corners(gripper: Any, grasp: Any, opening: float, offset: float = 0.0) -> NDArray:
    """``(k, 8, 3)`` the corners of the gripper's boxes (``named_boxes`` at ``opening``,
    shifted ``offset`` along the axis) in the object frame of ``grasp``, ordered by the
    bits of (x, y, z) (:data:`BOX_EDGES` indexes them)."""
    corners = []
    for lo, hi in gripper.named_boxes(opening).values():
        shift = np.array([offset, 0.0, 0.0])
        lo, hi = lo + shift, hi + shift
        corners.append(
            [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
    return np.asarray(corners) @ grasp.rotation.T + grasp.center


def _gripper_edges(gripper: Any, grasp: Any, opening: float, offset: float = 0.0) -> NDArray:
    """``(k, 2, 3)`` the edges of the gripper's boxes at ``opening`` (shifted ``offset``
    along the axis) in the object frame of ``grasp``."""
    return gripper_box_corners(gripper, grasp, opening, offset)[:, BOX_EDGES].reshape(-1, 2, 3)


def plot_closing(mesh: Any, closing: Any, gripper: Any, ax: Any = None) -> Any:
    """Draw the object with the gripper as commanded (open, dashed grey) and where the hand
    ends up once the jaws have closed and the object has settled (solid; pads at their
    closed positions), both in the object frame, with the settled patches."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    plt = pyplot()
    if ax is None:
        ax = plt.figure().add_subplot(projection="3d")
    tri = np.asarray(mesh.triangles)
    _draw_mesh(ax, tri, 0.4)
    pts = [tri.reshape(-1, 3)]
    g0 = closing.commanded
    for a, b in _gripper_edges(gripper, g0, gripper.opening_for(g0)):
        ax.plot(*zip(a, b, strict=True), color="0.45", linewidth=0.7, linestyle="--")
    label = f"{closing.outcome}, turned {np.degrees(closing.turned):.1f} deg"
    if closing.pads is not None:
        x0, x1 = closing.pads
        edges = _gripper_edges(gripper, closing.grasp, x1 - x0, 0.5 * (x0 + x1))
        for a, b in edges:
            ax.plot(*zip(a, b, strict=True), color="tab:red", linewidth=0.9)
        pts.append(edges.reshape(-1, 3))
        for p in closing.patches:
            ax.add_collection3d(
                Poly3DCollection(p.triangles, facecolor="tab:orange", edgecolor="none")
            )
    ax.plot([], [], color="0.45", linestyle="--", label="commanded (open)")
    ax.plot([], [], color="tab:red", label="settled (closed)")
    ax.legend(loc="upper left", fontsize=7)
    ax.set_title(f"closing: {label}", fontsize=9)
    P = np.vstack(pts)
    _equal_axes(ax, P.min(axis=0), P.max(axis=0))
    return ax


def plot_grasp(model: Any, obj: Any, grasp: Any, ax: Any = None) -> Any:
    """Draw one grasp of a grasp model (:mod:`wrenchspace.grasp_models`) on its object: a
    suction target's cup and approach (:func:`plot_suction`), or the open parallel-jaw
    gripper (:func:`plot_grasps`)."""
    from .grasps import SuctionGrasp

    if isinstance(grasp, SuctionGrasp):
        return plot_suction(obj.mesh, grasp.point, grasp.approach, model.cup, ax=ax)
    return plot_grasps(obj.mesh, [grasp], model.gripper, ax=ax)


def plot_suction(
    mesh: Any, point: ArrayLike, approach: ArrayLike, cup: Any, ax: Any = None
) -> Any:
    """Draw the object, a suction target (the cup's ring of radius ``cup.radius`` at
    ``point``, normal to ``approach``) and the approach line, one cup height long."""

    from .geometry import contact_frame

    plt = pyplot()
    if ax is None:
        ax = plt.figure().add_subplot(projection="3d")
    tri = np.asarray(mesh.triangles)
    _draw_mesh(ax, tri, 0.5)
    p = np.asarray(point, dtype=float)
    a = np.asarray(approach, dtype=float)
    a = a / np.linalg.norm(a)
    R, _ = contact_frame(p, a)
    t = np.linspace(0.0, 2 * np.pi, 49)
    ring = p + cup.radius * (np.cos(t)[:, None] * R[:, 0] + np.sin(t)[:, None] * R[:, 1])
    ax.plot(*ring.T, color="tab:red", linewidth=1.5)
    ax.plot(*zip(p - 2 * cup.height * a, p, strict=True), color="tab:red", linewidth=1.0)
    P = np.vstack([tri.reshape(-1, 3), ring])
    _equal_axes(ax, P.min(axis=0), P.max(axis=0))
    return ax


def plan_figure(plan: Any, mesh: Any, gripper: Any, path: str | Path, obj: Any = None) -> Path:
    """Save a grid of the plan's top grasps: a row per stable pose, a column per model;
    with the object ``obj`` each grasp is also drawn where the hand ends up once the jaws
    have closed on it (:func:`~wrenchspace.closing.close_jaws`, at its nominal pose)."""
    plt = pyplot()
    closing = None
    if obj is not None:
        from .closing import close_jaws

        settings = getattr(plan, "settings", {}) or {}

        def closing(g: Any) -> Any:
            return close_jaws(obj, g, gripper, settle=settings.get("settle", "quasi-static"))

    rows, cols = len(plan.poses), len(plan.models)
    fig = plt.figure(figsize=(4.2 * cols, 3.8 * max(rows, 1)))
    for r, pose in enumerate(plan.poses):
        for c, model in enumerate(plan.models):
            ax = fig.add_subplot(rows, cols, r * cols + c + 1, projection="3d")
            top = pose.grasps[model]
            empty = (
                "no candidate clear of the table"
                if pose.candidates == 0
                else f"no grasp holds here\n(Q = 0 on {pose.candidates} candidates)"
            )
            plot_grasps(
                mesh,
                [x.grasp for x in top],
                gripper,
                pose.transform,
                [f"Q = {x.q:.2f} [{x.low:.2f}, {x.high:.2f}]" for x in top],
                ax,
                None if closing is None else [closing(x.grasp) for x in top],
                empty,
            )
            ax.set_title(
                f"{plan.object}, pose {pose.index} (p={pose.probability:.2f}): {model}",
                fontsize=9,
            )
    fig.tight_layout()
    return save_figure(fig, path, 110)


def evaluation_figure(
    labels: NDArray, scores: NDArray, names: Sequence[str], metrics: dict, path: str | Path
) -> Path:
    """Save each model's precision-recall curve (all grasps) and success-vs-attempt curve."""
    from sklearn.metrics import precision_recall_curve

    plt = pyplot()
    y = np.asarray(labels) >= 0.5
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for m, name in enumerate(names):
        if y.any():
            p, r, _ = precision_recall_curve(y, scores[:, m])
            a.step(r, p, where="post", label=f"{name} (mAP {metrics[name]['mAP']:.2f})")
        curve = metrics[name]["success_curve"]
        b.plot(np.arange(1, len(curve) + 1) / len(curve), curve, label=name)
    a.set(
        xlabel="recall",
        ylabel="precision",
        xlim=(0, 1),
        ylim=(0, 1.02),
        title="precision-recall (all grasps)",
    )
    b.axhline(float(np.mean(y)), color="0.5", linestyle="--", linewidth=0.8, label="base rate")
    b.set(
        xlabel="fraction of grasps attempted (most reliable first)",
        ylabel="success rate of those attempted",
        xlim=(0, 1),
        ylim=(0, 1.02),
        title="success vs fraction attempted (Dex-Net 3.0)",
    )
    a.legend(fontsize=8)
    b.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path, 130)


def icr_figure(
    points: NDArray,
    regions: Sequence[NDArray],
    prototype: NDArray,
    path: str | Path,
    title: str,
    mesh: Any = None,
    com: NDArray | None = None,
) -> Path:
    """The contact regions on the mesh's vertices (``points``, object frame, metres): the
    object's surface (``mesh``) in light grey, each region in its colour with its size in
    the legend, its prototype contact ringed in black, the centre of mass ``com`` as a
    cross."""
    plt = pyplot()
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    if mesh is not None:
        _draw_mesh(ax, np.asarray(mesh.triangles), 0.15)
    else:
        ax.scatter(*points.T, s=1, c="0.8")
    cmap = plt.get_cmap("tab10")
    for k, r in enumerate(regions):
        ax.scatter(
            *points[r].T,
            s=8,
            color=cmap(k % 10),
            label=f"region {k + 1}: {len(r)} " + ("vertex" if len(r) == 1 else "vertices"),
        )
        ax.scatter(*points[prototype[k]], s=60, color=cmap(k % 10), edgecolor="k", zorder=5)
    ax.scatter([], [], s=60, color="w", edgecolor="k", label="prototype contact")
    if com is not None:
        ax.scatter(
            *np.asarray(com, dtype=float), marker="x", s=60, color="k", label="centre of mass"
        )
    ax.legend(fontsize=7, loc="upper left")
    _equal_axes(ax, points.min(axis=0), points.max(axis=0))
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, 130)


def prehension_figure(analysis: Any, path: str | Path) -> Path:
    """A trial's digit normal forces, grasp caliber and grasp intensity over time
    (:class:`~wrenchspace.prehension.TrialAnalysis`; Singh and Ambike, Figs. 5-6)."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for name, w in analysis.wrenches.items():
        axes[0].plot(analysis.time, w[:, 2], label=f"{name} f_z")
    axes[0].set(ylabel="normal force (N)")
    axes[0].legend(fontsize=7, ncol=3)
    axes[1].plot(analysis.time, analysis.caliber)
    axes[1].set(ylabel="grasp caliber (m)")
    axes[2].plot(analysis.time, analysis.intensity)
    axes[2].set(ylabel="grasp intensity (N)", xlabel="time (s)")
    fig.tight_layout()
    return save_figure(fig, path, 130)
