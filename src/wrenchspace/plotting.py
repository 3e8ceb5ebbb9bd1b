"""Figures (matplotlib): contact patches and projections of 6D friction cones.

- :func:`plot_patches`: the pressure map of contact patches on the object mesh, as in
  Fig. 1(b) of the 6DFC paper (warmer is higher pressure);
- :func:`plot_friction_cone`: a 3D projection of a 6D friction cone, its ellipsoids at
  several closing forces, each centred at ``f_C f_N`` (Fig. 2(c));
- :func:`grasp_figure`: both, for a :class:`~wrenchspace.jaws.JawResult`, saved to a file.

matplotlib is imported only when a figure is made, with the non-interactive Agg back end
when no other has been chosen.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidInputError, MissingDependencyError
from .limit_surface import LimitSurface
from .patch import ContactPatch

__all__ = ["grasp_figure", "plot_friction_cone", "plot_patches"]

_LABELS = (
    "$f_x$ (N)",
    "$f_y$ (N)",
    "$f_z$ (N)",
    r"$\tau_x$ (N m)",
    r"$\tau_y$ (N m)",
    r"$\tau_z$ (N m)",
)


def _pyplot() -> Any:
    try:
        import matplotlib
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        raise MissingDependencyError("figures need matplotlib: pip install matplotlib") from None
    if "matplotlib.pyplot" not in __import__("sys").modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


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
    plt = _pyplot()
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
    centre = 0.5 * (lo + hi)
    half = 0.5 * float(np.max(hi - lo)) + margin
    ax.set(
        xlim=(centre[0] - half, centre[0] + half),
        ylim=(centre[1] - half, centre[1] + half),
        zlim=(centre[2] - half, centre[2] + half),
        xlabel="x (m)",
        ylabel="y (m)",
        zlabel="z (m)",
    )
    ax.set_title("contact patch: pressure" if len(patches) == 1 else "contact patches: pressure")
    return ax


def plot_friction_cone(
    surface: LimitSurface,
    normal_wrench: NDArray,
    max_force: float,
    axes: tuple[int, int, int] = (0, 2, 5),
    forces: Sequence[float] = (0.25, 0.5, 0.75, 1.0),
    ax: Any = None,
) -> Any:
    """A 3D projection of the 6D friction cone ``(w - f f_N)^T A (w - f f_N) <= f^2``.

    The projection of an ellipsoid ``{w : w^T A w <= 1}`` onto the components ``axes`` is
    the ellipsoid ``{y : y^T (S A^-1 S^T)^-1 y <= 1}``; it is drawn at the closing forces
    ``forces`` (fractions of ``max_force``), centred at ``f S f_N``.
    """
    if len(set(axes)) != 3 or not all(0 <= a < 6 for a in axes):
        raise InvalidInputError(f"axes: expected 3 distinct wrench components 0-5, got {axes}")
    plt = _pyplot()
    if ax is None:
        ax = plt.figure().add_subplot(projection="3d")
    sel = list(axes)
    cov = np.linalg.inv(surface.A)[np.ix_(sel, sel)]
    lam, Q = np.linalg.eigh(0.5 * (cov + cov.T))
    L = Q * np.sqrt(np.maximum(lam, 0.0))
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 30), np.linspace(0, np.pi, 15))
    sphere = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], axis=-1)
    cmap = plt.get_cmap("coolwarm")
    for frac in forces:
        f = frac * max_force
        pts = f * sphere @ L.T + f * np.asarray(normal_wrench)[sel]
        ax.plot_wireframe(
            pts[..., 0], pts[..., 1], pts[..., 2], color=cmap(frac), linewidth=0.4, alpha=0.8
        )
    ax.set(xlabel=_LABELS[axes[0]], ylabel=_LABELS[axes[1]], zlabel=_LABELS[axes[2]])
    ax.set_title("6D friction cone (projection)")
    return ax


def grasp_figure(result: Any, mesh: Any, path: str | Path) -> Path:
    """Save jaw 0's patch pressure map and, for ellipsoid models, its cone projection.

    Args:
        result: a :class:`~wrenchspace.jaws.JawResult` (or :class:`~wrenchspace.jaws.JawContacts`).
        mesh: the object's mesh.
        path: an image file (its suffix picks the format: .png, .pdf, .svg ...).
    """
    from .contacts.area import EllipsoidCone

    plt = _pyplot()
    jc = getattr(result, "contacts", result)
    cone = next((c.model for c in jc.grasp.contacts if isinstance(c.model, EllipsoidCone)), None)
    fig = plt.figure(figsize=(11 if cone else 6, 5))
    plot_patches(mesh, jc.patches[:1], fig.add_subplot(1, 2 if cone else 1, 1, projection="3d"))
    if cone is not None:
        plot_friction_cone(
            cone.surface,
            cone.normal_wrench,
            cone.max_force,
            ax=fig.add_subplot(1, 2, 2, projection="3d"),
        )
    fig.tight_layout()
    path = Path(path)
    try:
        fig.savefig(path, dpi=150)
    except (OSError, ValueError) as exc:
        raise InvalidInputError(f"--plot: cannot write {str(path)!r} ({exc})") from None
    finally:
        plt.close(fig)
    return path
