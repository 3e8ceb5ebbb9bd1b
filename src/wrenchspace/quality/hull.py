"""Hull metrics and force closure: Ferrari-Canny, the GWS volume, force closure (LP or
hull) with ``rank(G)``."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .. import _validate
from ..grasps import ContactGrasp, as_grasp
from ..solvers import (
    solve_lp,
)
from ..tolerances import Tolerances, tol
from ..wrench import gws_hull, gws_minkowski, gws_union
from .base import GraspLike, Norm, Result


def _gws_points(grasp: ContactGrasp, norm: str, torque_scale: float | None) -> tuple:
    _validate.choice("norm", norm, ("L1", "Linf"))
    scale = (
        grasp.resolved_torque_scale
        if torque_scale is None
        else _validate.real("torque_scale", torque_scale, minimum=0.0, strict=True)
    )
    build = gws_union if norm == "L1" else gws_minkowski
    return build(grasp.contacts, grasp.com, scale), scale


@dataclass(frozen=True, eq=False)
class FerrariCannyResult(Result):
    """Answer of :func:`ferrari_canny`.

    Attributes:
        epsilon: radius of the largest origin-centred ball in the GWS (torques scaled);
            0 when the origin is not strictly inside.
        inside: whether the origin is strictly inside the GWS.
        norm: ``"L1"`` or ``"Linf"``; torque_scale: the factor applied to torques (1/m).
        n_points, n_facets: size of the hull; time: seconds.
    """

    epsilon: float
    inside: bool
    norm: str
    torque_scale: float
    n_points: int
    n_facets: int
    time: float


def epsilon_from_hull_equations(equations: NDArray, tolerance: float = tol.hull) -> float:
    """Ferrari–Canny epsilon from Qhull facet equations ``n.x + c <= 0`` (``|n| = 1``).

    The distance from the origin to facet ``k``'s hyperplane is ``-c_k``; with the origin
    strictly inside every one is positive and the smallest is the radius of the largest
    inscribed origin-centred ball (which equals the distance to the nearest facet simplex).
    """
    offsets = -equations[:, -1]
    eps = float(np.min(offsets))
    return eps if eps > tolerance else 0.0


def ferrari_canny(
    grasp: GraspLike, norm: Norm = "L1", torque_scale: float | None = None
) -> FerrariCannyResult:
    """Ferrari–Canny epsilon quality of the grasp's GWS (one pass over the hull facets).

    Args:
        grasp: the grasp.
        norm: ``"L1"`` (sum of normal forces <= 1) or ``"Linf"`` (each normal force
            within its ``max_force``); see :mod:`wrenchspace.wrench`.
        torque_scale: factor (1/m) applied to torques; default ``grasp.torque_scale``,
            else ``1 / (largest distance from the COM to a contact)``.
    """
    grasp = as_grasp(grasp)
    start = time.perf_counter()
    points, scale = _gws_points(grasp, norm, torque_scale)
    hull = gws_hull(points, joggle=norm == "Linf")
    eps = 0.0 if hull is None else epsilon_from_hull_equations(hull.equations)
    return FerrariCannyResult(
        epsilon=eps,
        inside=eps > 0.0,
        norm=norm,
        torque_scale=scale,
        n_points=len(points),
        n_facets=0 if hull is None else len(hull.equations),
        time=time.perf_counter() - start,
    )


@dataclass(frozen=True, eq=False)
class VolumeResult(Result):
    """Answer of :func:`gws_volume`: the 6D volume of the GWS hull (0 when flat)."""

    volume: float
    norm: str
    torque_scale: float


def gws_volume(
    grasp: GraspLike, norm: Norm = "L1", torque_scale: float | None = None
) -> VolumeResult:
    """Volume of the GWS hull (torques scaled; N^6 in scaled units)."""
    grasp = as_grasp(grasp)
    points, scale = _gws_points(grasp, norm, torque_scale)
    hull = gws_hull(points, joggle=norm == "Linf")
    return VolumeResult(
        volume=0.0 if hull is None else float(hull.volume), norm=norm, torque_scale=scale
    )


@dataclass(frozen=True, eq=False)
class ForceClosureResult(Result):
    """Answer of :func:`force_closure`.

    Attributes:
        force_closure: whether the origin is strictly inside the GWS.
        rank: rank of the grasp map ``G`` (6 is necessary).
        margin: ``method="lp"``: ``N max min_k lambda_k`` over convex weights of the
            ``N`` generators that sum to the zero wrench (1 for uniform weights, 0 on the
            boundary); ``method="hull"``: the L1 Ferrari–Canny epsilon.
        method: ``"lp"`` or ``"hull"``.
    """

    force_closure: bool
    rank: int
    margin: float
    method: str


def grasp_map_rank(G: NDArray, tolerances: Tolerances = tol) -> int:
    """Numerical rank of ``G`` (singular values above ``tol.rank`` times the largest)."""
    s = np.linalg.svd(G, compute_uv=False)
    return int(np.sum(s > tolerances.rank * max(float(s[0]), tolerances.zero))) if s.size else 0


def force_closure(
    grasp: GraspLike, method: Literal["lp", "hull"] = "lp", tolerances: Tolerances = tol
) -> ForceClosureResult:
    """Whether the grasp is force closure: the origin strictly inside its GWS.

    ``method="lp"``: the generators ``g_k`` positively span R^6 iff they span it and
    some strictly positive weights give ``sum_k lambda_k g_k = 0``; the LP
    ``max s`` subject to ``sum lambda_k g_k = 0``, ``sum lambda_k = 1``, ``lambda_k >= s``
    decides the second part. ``method="hull"``: the L1 Ferrari–Canny epsilon is positive.
    Exact cones are judged by their V-view (inner) linearisation.
    """
    grasp = as_grasp(grasp)
    _validate.choice("method", method, ("lp", "hull"))
    rank = grasp_map_rank(grasp.grasp_map, tolerances)
    if method == "hull":
        eps = ferrari_canny(grasp, "L1").epsilon
        return ForceClosureResult(rank == 6 and eps > 0.0, rank, eps, method)
    if rank < 6:
        return ForceClosureResult(False, rank, 0.0, method)
    P = gws_union(grasp.contacts, grasp.com, grasp.resolved_torque_scale)  # (N, 6)
    N = len(P)
    # With lambda_k = s + m_k, m_k >= 0, the LP has 7 equality rows and no inequality rows
    # whatever N (rich area-contact V-views have thousands of generators).
    c = np.zeros(N + 1)
    c[-1] = -1.0
    A_eq = np.vstack([np.hstack([P.T, P.sum(axis=0)[:, None]]), np.append(np.ones(N), float(N))])
    b_eq = np.append(np.zeros(6), 1.0)
    bounds = [(0, None)] * N + [(None, None)]
    sol = solve_lp(c, A_eq=A_eq, b_eq=b_eq, bounds=bounds)
    margin = float(sol.x[-1]) * N if sol.status == "optimal" and sol.x is not None else 0.0
    return ForceClosureResult(margin > tolerances.closure_margin, rank, max(margin, 0.0), method)
