"""Grasp quality metrics. Each takes a grasp and returns a small frozen result dataclass.

The metrics never ask which contact model made a wrench set: the QP and LP metrics use
the H-view (or, for :func:`task_scale`, the V-view as in Krug et al. 2016), the hull
metrics the V-view.

- :func:`wrench_resistance`: ``min ||G x + w||^2`` over the H-views (Dex-Net 3.0
  supplement, Proposition 1); the grasp resists ``w`` iff the minimum is 0.
- :func:`gravity_resistance`: the same for the weight of the object at its COM.
- :func:`load_margin`: the largest factor by which ``w`` can be scaled and still be
  resisted (an LP over the same H-views).
- :func:`task_scale`: largest ``q`` with every ``q t_j`` producible (Krug et al. 2016, eq. 8).
- :func:`ferrari_canny`: radius of the largest origin-centred ball in the GWS (Ferrari &
  Canny 1992), read off the hull's facet equations in one pass.
- :func:`gws_volume`: volume of the GWS hull.
- :func:`force_closure`: origin strictly inside the GWS (LP or hull), with ``rank(G)``.
- :func:`grasp_caliber`: smallest singular value of ``G`` (Singh & Ambike 2015).
- :func:`grasp_intensity`: ``||lambda||`` of the internal wrench ``f_H = null(G) lambda``
  (Singh & Ambike 2015, eqs. 11-12).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any, Literal

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import null_space

from . import _validate
from .constants import GRAVITY
from .contacts.base import Contact
from .errors import InvalidInputError, SolverError
from .grasps import ContactGrasp, as_grasp, weight_wrench
from .solvers import (
    QPProblem,
    solve_lp,
    solve_qp,
    solve_qp_or_infeasible_cone,
    stack_rows,
    with_columns,
)
from .tolerances import Tolerances, tol
from .wrench import contact_generators, contact_transforms, gws_hull, gws_minkowski, gws_union

__all__ = [
    "LOAD_MARGIN_CAP",
    "CaliberResult",
    "FerrariCannyResult",
    "ForceClosureResult",
    "IntensityResult",
    "MarginResult",
    "ResistanceResult",
    "TaskScaleResult",
    "VolumeResult",
    "ferrari_canny",
    "force_closure",
    "grasp_caliber",
    "grasp_intensity",
    "gravity_resistance",
    "gws_volume",
    "holds_by_margin",
    "load_margin",
    "task_scale",
    "wrench_resistance",
]

GraspLike = ContactGrasp | Sequence[Contact]
Norm = Literal["L1", "Linf"]


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


@dataclass(frozen=True, eq=False)
class Result:
    """Base of metric results: ``to_dict()`` gives plain JSON-ready values."""

    def to_dict(self) -> dict[str, Any]:
        """The fields as JSON-ready Python values (arrays become lists)."""
        return {f.name: _jsonable(getattr(self, f.name)) for f in fields(self)}


# ------------------------------------------------------------ wrench resistance


@dataclass(frozen=True, eq=False)
class ResistanceResult(Result):
    """Answer of :func:`wrench_resistance`.

    Attributes:
        resists: whether ``-w`` is in the grasp's wrench set (``residual`` within tolerance).
        residual: ``min ||G x + w||^2`` (N^2 with torques in N m).
        relative_residual: ``residual / ||w||^2`` (0 for ``w = 0``).
        tolerance: the relative tolerance used (``tol.resistance``).
        wrench: the external wrench ``w`` about the COM.
        contact_wrenches: ``(n, 6)`` wrenches the contacts apply, each in its contact frame.
        object_wrenches: ``(n, 6)`` the same wrenches in the object frame about the COM.
        x: the optimal stacked H-view variables.
        exact: whether exact cones were used.
        solver: the back end that solved the QP; solve_time its time in seconds.
    """

    resists: bool
    residual: float
    relative_residual: float
    tolerance: float
    wrench: NDArray
    contact_wrenches: NDArray
    object_wrenches: NDArray
    x: NDArray
    exact: bool
    solver: str
    solve_time: float


def wrench_resistance(
    grasp: GraspLike,
    w: ArrayLike,
    *,
    solver: str | None = None,
    tolerances: Tolerances = tol,
) -> ResistanceResult:
    """Whether the grasp resists the external wrench ``w`` (Dex-Net 3.0 supp., Prop. 1).

    Solves ``min_x ||G x + w||^2`` subject to every contact's H-view (``F x <= h``,
    ``E x = e`` and, for exact models, second-order cones). The grasp resists ``w`` iff
    the minimum is 0, tested as ``residual <= tol.resistance * ||w||^2``.

    Args:
        grasp: a :class:`ContactGrasp` (or contacts, COM at the origin).
        w: ``(6,)`` external wrench ``[f; tau]`` on the object, about the COM, object axes.
        solver: a QP back end name (:data:`wrenchspace.solvers.QP_SOLVERS`); by default
            DAQP for polyhedral sets and Clarabel for exact cones.
        tolerances: numerical tolerances.

    Raises:
        SolverError: the QP could not be solved (never reported as ``resists=False``).
    """
    grasp = as_grasp(grasp)
    w = _validate.vector("w", w, 6)
    G = grasp.grasp_map
    cons = grasp.constraints
    if cons.cones or sp.issparse(cons.F):
        # Conic or large sets (exact area contacts: one cone per triangle; REACH: one
        # contact per triangle, thousands of variables): the residual r = G x + w as its
        # own variables, so that the Hessian is 2 I on r and sparse, not the dense
        # 2 G^T G over every variable.
        n = G.shape[1]
        P = sp.diags(np.concatenate([np.zeros(n), np.full(6, 2.0)]), format="csc")
        E = stack_rows([with_columns(cons.E, 6), np.hstack([G, -np.eye(6)])])
        problem = QPProblem(
            P=P,
            q=np.zeros(n + 6),
            F=with_columns(cons.F, 6),
            h=cons.h,
            E=E,
            e=np.concatenate([cons.e, -w]),
            cones=tuple(c.padded(0, 6) for c in cons.cones),
        )
    else:
        problem = QPProblem(
            P=2.0 * G.T @ G,
            q=2.0 * G.T @ w,
            F=cons.F,
            h=cons.h,
            E=cons.E,
            e=cons.e,
            cones=cons.cones,
        )
    sol = solve_qp(problem, solver=solver, tolerances=tolerances)
    x = sol.x[: G.shape[1]]
    r = G @ x + w
    residual = float(r @ r)
    w2 = float(w @ w)
    resists = residual <= tolerances.resistance * w2 + tolerances.resistance_abs
    per_contact = np.stack(
        [c.wrench_set.W @ x[s] for c, s in zip(grasp.contacts, cons.slices, strict=True)]
    )
    X = contact_transforms(grasp.contacts, grasp.com)
    return ResistanceResult(
        resists=bool(resists),
        residual=residual,
        relative_residual=residual / w2 if w2 > 0 else 0.0,
        tolerance=tolerances.resistance,
        wrench=w,
        contact_wrenches=per_contact,
        object_wrenches=np.einsum("nij,nj->ni", X, per_contact),
        x=x,
        exact=grasp.is_conic,
        solver=sol.solver,
        solve_time=sol.solve_time,
    )


def gravity_resistance(
    grasp: GraspLike,
    mass: float,
    com: ArrayLike | None = None,
    g: ArrayLike = GRAVITY,
    **kwargs: Any,
) -> ResistanceResult:
    """Whether the grasp holds the object's weight ``m g`` acting at ``com``.

    Args:
        grasp: the grasp; its wrenches are about ``grasp.com``.
        mass: object mass, kg.
        com: where the weight acts (object frame); default ``grasp.com``.
        g: gravity in the object frame, m/s^2.
        **kwargs: passed to :func:`wrench_resistance`.
    """
    grasp = as_grasp(grasp)
    com = grasp.com if com is None else com
    return wrench_resistance(grasp, weight_wrench(mass, com, grasp.com, g), **kwargs)


#: Load margins are reported up to this factor (a grasp that holds ten times its load
#: is as good as one that holds a hundred, for ranking and for reading).
LOAD_MARGIN_CAP = 10.0


@dataclass(frozen=True, eq=False)
class MarginResult(Result):
    """Answer of :func:`load_margin`.

    Attributes:
        margin: the largest ``s <= cap`` such that the grasp resists ``s w`` (0: not even
            an arbitrarily small ``w``; ``>= 1``: it resists ``w``).
        capped: whether ``margin`` reached ``cap``.
        cap: the cap.
        wrench: ``w``.
        solver: the back end; solve_time its time in seconds.
        bracket: ``(lower, upper)`` bounds on the margin where the back end certifies
            them (Clarabel: the primal solution's ``s`` and its dual objective), else
            ``None``.
    """

    margin: float
    capped: bool
    cap: float
    wrench: NDArray
    solver: str
    solve_time: float
    bracket: tuple[float, float] | None = None


def load_margin(
    grasp: GraspLike,
    w: ArrayLike,
    *,
    cap: float = LOAD_MARGIN_CAP,
    solver: str | None = None,
    tolerances: Tolerances = tol,
) -> MarginResult:
    """The load margin: ``max s`` subject to ``G x + s w = 0``, the H-views, ``0 <= s <= cap``.

    The wrenches a grasp resists form a convex set that contains 0, so the grasp resists
    ``t w`` for every ``t`` in ``[0, margin]`` and for no larger ``t``; ``margin >= 1`` is
    :func:`wrench_resistance`'s verdict for ``w`` (up to its tolerance). An LP for
    polyhedral sets (DAQP's proximal iterations), a second-order cone program for exact
    cones (Clarabel). When not even ``s = 0`` is feasible (contacts whose load is fixed,
    as MFE's, pressing with a net wrench that friction cannot balance) the margin is 0,
    on Clarabel's certificate of infeasibility.

    Args:
        grasp: a :class:`ContactGrasp` (or contacts).
        w: ``(6,)`` external wrench about the COM.
        cap: the largest margin reported.
        solver: a QP back end name (default as :func:`wrench_resistance`).

    Raises:
        SolverError: the program could not be solved.
    """
    grasp = as_grasp(grasp)
    w = _validate.vector("w", w, 6)
    cap = _validate.real("cap", cap, minimum=0.0, strict=True)
    G = grasp.grasp_map
    cons = grasp.constraints
    n = G.shape[1]
    if not np.any(w):
        return MarginResult(cap, True, cap, w, "none", 0.0)
    bounds = np.zeros((2, n + 1))
    bounds[0, -1], bounds[1, -1] = 1.0, -1.0  # 0 <= s <= cap
    F = stack_rows([with_columns(cons.F, 1), bounds])
    h = np.concatenate([cons.h, [cap, 0.0]])
    E = stack_rows([np.hstack([G, w[:, None]]), with_columns(cons.E, 1)])
    e = np.concatenate([np.zeros(6), cons.e])
    cones = tuple(c.padded(0, 1) for c in cons.cones)
    q = np.zeros(n + 1)
    q[-1] = -1.0
    sparse = bool(cones) or sp.issparse(F)
    P = sp.csc_matrix((n + 1, n + 1)) if sparse else np.zeros((n + 1, n + 1))
    problem = QPProblem(P, q, F, h, E, e, cones)
    start = time.perf_counter()
    try:
        if solver is None:
            sol = solve_qp_or_infeasible_cone(problem, tolerances)
            if sol is None:
                return MarginResult(0.0, False, cap, w, "clarabel (infeasible)", 0.0)
        else:
            sol = solve_qp(problem, solver=solver, tolerances=tolerances)
    except SolverError:
        # A program on the edge of infeasibility (a squeeze that friction only just
        # balances) can defeat the LP back ends; the resistance QP is always feasible.
        margin = _margin_by_bisection(grasp, w, cap, solver, tolerances)
        seconds = time.perf_counter() - start
        return MarginResult(margin, margin >= cap, cap, w, "bisection on the QP", seconds)
    margin = float(np.clip(sol.x[-1], 0.0, cap))
    bracket = None
    if sol.dual_bound is not None:  # min -s >= dual bound: s <= -dual bound
        bracket = (margin, float(np.clip(-sol.dual_bound, margin, cap)))
    return MarginResult(
        margin, margin >= cap * (1 - 1e-9), cap, w, sol.solver, sol.solve_time, bracket
    )


#: A load is held when its margin is at least 1 up to this (the conic program's
#: accuracy is far finer).
MARGIN_HOLDS = 1.0 - 1e-9


def holds_by_margin(margin: MarginResult) -> bool:
    """The verdict from a load margin: held iff the load fits at scale 1. For exact
    (conic) sets this is the verdict: one conic program, monotone in the load, without
    the resistance QP's residual tolerance (which compares forces and torques in one
    norm)."""
    return margin.margin >= MARGIN_HOLDS


def _margin_by_bisection(
    grasp: ContactGrasp, w: NDArray, cap: float, solver: str | None, tolerances: Tolerances
) -> float:
    """The load margin by bisection on :func:`wrench_resistance` (to 1e-6 of ``cap``)."""

    def holds(s: float) -> bool:
        return wrench_resistance(grasp, s * w, solver=solver, tolerances=tolerances).resists

    if holds(cap):
        return cap
    lo, hi = 0.0, cap
    if not holds(1e-6 * cap):
        return 0.0
    while hi - lo > 1e-6 * cap:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if holds(mid) else (lo, mid)
    return lo


# -------------------------------------------------------------------- task scale


@dataclass(frozen=True, eq=False)
class TaskScaleResult(Result):
    """Answer of :func:`task_scale`.

    Attributes:
        q: the largest scaling ``q*`` (0 when even ``q = 0`` is infeasible).
        feasible: whether the LP had a solution (the contacts can balance each other).
        n_tasks: number of task wrenches.
        release: whether contacts could push less than their maximum (``<= 1`` rows).
        solver, solve_time: the LP back end and its time in seconds.
    """

    q: float
    feasible: bool
    n_tasks: int
    release: bool
    solver: str
    solve_time: float


def task_scale(
    grasp: GraspLike,
    task_wrenches: ArrayLike,
    *,
    release: bool = False,
    method: str = "per-task",
) -> TaskScaleResult:
    """Largest task scaling ``q*`` (Krug et al. 2016, eq. 8), LPs solved by HiGHS.

    ``max q`` over ``q >= 0`` and ``lambda_ij >= 0`` subject to
    ``sum_i W_i lambda_ij = q t_j`` and ``||lambda_ij||_1 = 1`` for every contact ``i``
    and task wrench ``t_j``, where ``W_i`` are contact ``i``'s V-view generators at its
    ``max_force`` in the object frame about the COM. ``q* > 1`` means every task wrench
    can be produced (Krug et al. use it as the success boundary).

    The tasks share only ``q``, so the LP splits into one small LP per task and
    ``q* = min_j q_j``: ``method="per-task"`` (the default) solves them on one HiGHS model,
    changing only the column of ``q`` between tasks and keeping the basis (warm starts);
    ``method="joint"`` solves eq. 8 as written, as one LP (the tests check they agree).

    Args:
        grasp: the grasp.
        task_wrenches: ``(m, 6)`` (or ``(6,)``) wrenches the grasp must *apply*: the mirror
            images of the disturbances (for gravity, minus the weight).
        release: use ``||lambda_ij||_1 <= 1`` instead of ``= 1``, letting each contact push
            with less than its maximum force.
        method: ``"per-task"`` or ``"joint"``.
    """
    grasp = as_grasp(grasp)
    _validate.choice("method", method, ("per-task", "joint"))
    T = np.atleast_2d(np.asarray(task_wrenches, dtype=float))
    if T.ndim != 2 or T.shape[1] != 6 or len(T) == 0:
        raise InvalidInputError(f"task_wrenches: expected shape (m, 6), got {T.shape}")
    if not np.all(np.isfinite(T)):
        raise InvalidInputError("task_wrenches: must be finite")
    if not np.any(np.abs(T) > tol.zero):
        raise InvalidInputError("task_wrenches: at least one must be non-zero")
    gens = contact_generators(grasp.contacts, grasp.com, at_max_force=True)
    V = np.vstack(gens).T  # (6, L)
    sizes = [len(g) for g in gens]
    if method == "per-task":
        return _task_scale_per_task(V, sizes, T, release)
    m, L = len(T), V.shape[1]
    ones = sp.block_diag([np.ones((1, k)) for k in sizes])  # (n_c, L)
    eye = sp.identity(m, format="csr")
    # Variables: (lambda_1, ..., lambda_m, q); lambda_j is (L,).
    wrench_rows = sp.hstack([sp.kron(eye, sp.csr_matrix(V)), sp.csr_matrix(-T.reshape(-1, 1))])
    sum_rows = sp.hstack([sp.kron(eye, ones), sp.csr_matrix((m * len(sizes), 1))])
    c = np.zeros(m * L + 1)
    c[-1] = -1.0
    kw = {"A_eq": wrench_rows, "b_eq": np.zeros(6 * m)}
    if release:
        kw.update(A_ub=sum_rows, b_ub=np.ones(sum_rows.shape[0]))
    else:
        kw.update(
            A_eq=sp.vstack([wrench_rows, sum_rows]),
            b_eq=np.concatenate([np.zeros(6 * m), np.ones(sum_rows.shape[0])]),
        )
    sol = solve_lp(c, bounds=(0, None), **kw)
    if sol.status == "unbounded":  # cannot happen with bounded lambda; report it if it does
        raise InvalidInputError("task_wrenches: the task scale is unbounded")
    # Clamp solver round-off below 0 (and -0.0) to 0.
    q = max(float(sol.x[-1]), 0.0) + 0.0 if sol.status == "optimal" and sol.x is not None else 0.0
    return TaskScaleResult(
        q=q,
        feasible=sol.status == "optimal",
        n_tasks=m,
        release=release,
        solver=sol.solver,
        solve_time=sol.solve_time,
    )


_HIGHS: list = []


def _highs() -> Any:
    """One HiGHS instance per process, made with the process's stdout silenced: HiGHS
    prints a banner when an instance is made, which would corrupt ``--json`` output."""
    if not _HIGHS:
        import highspy

        sys.stdout.flush()
        saved, devnull = os.dup(1), os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, 1)
            h = highspy.Highs()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
            os.close(devnull)
        h.setOptionValue("output_flag", False)
        h.setOptionValue("time_limit", 60.0)
        # The per-task LPs are tiny and solved warm: presolve only costs time.
        h.setOptionValue("presolve", "off")
        _HIGHS.append(h)
    return _HIGHS[0]


def _task_scale_per_task(
    V: NDArray, sizes: list[int], T: NDArray, release: bool
) -> TaskScaleResult:
    """``q* = min_j q_j``, each ``q_j`` the LP of eq. 8 for task ``j`` alone, on one warm
    HiGHS model (only the ``q`` column changes between tasks)."""
    import highspy

    start = time.perf_counter()
    L, nc = V.shape[1], len(sizes)
    A = np.zeros((6 + nc, L + 1))
    A[:6, :L] = V
    A[:6, L] = -T[0]
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    for i in range(nc):
        A[6 + i, offsets[i] : offsets[i + 1]] = 1.0
    Ac = sp.csc_matrix(A)
    inf = highspy.kHighsInf
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = L + 1, 6 + nc
    lp.col_cost_ = np.concatenate([np.zeros(L), [-1.0]])
    lp.col_lower_ = np.zeros(L + 1)
    lp.col_upper_ = np.full(L + 1, inf)
    lp.row_lower_ = np.concatenate([np.zeros(6), np.full(nc, -inf if release else 1.0)])
    lp.row_upper_ = np.concatenate([np.zeros(6), np.ones(nc)])
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = Ac.indptr
    lp.a_matrix_.index_ = Ac.indices
    lp.a_matrix_.value_ = Ac.data
    h = _highs()
    h.clearModel()
    h.passModel(lp)
    q = float("inf")
    feasible = True
    for j, t in enumerate(T):
        if j:
            for r in range(6):
                h.changeCoeff(r, L, -float(t[r]))
        h.run()
        status = h.getModelStatus()
        if status == highspy.HighsModelStatus.kInfeasible:
            feasible, q = False, 0.0
            break
        if status == highspy.HighsModelStatus.kUnbounded:
            raise InvalidInputError("task_wrenches: the task scale is unbounded")
        if status != highspy.HighsModelStatus.kOptimal:
            raise SolverError(f"LP failed (HiGHS model status {h.modelStatusToString(status)})")
        q = min(q, -float(h.getInfo().objective_function_value))
    return TaskScaleResult(
        q=max(q, 0.0) + 0.0,
        feasible=feasible,
        n_tasks=len(T),
        release=release,
        solver="highs",
        solve_time=time.perf_counter() - start,
    )


# ------------------------------------------------------------------ hull metrics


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


# ----------------------------------------------------------------- force closure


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


# ------------------------------------------------------- caliber and intensity


def _wrench_basis_map(grasp: ContactGrasp, metric: str) -> NDArray:
    for i, c in enumerate(grasp.contacts):
        W = c.wrench_set.W
        if not np.allclose(W.T @ W, np.eye(W.shape[1])):
            raise InvalidInputError(
                f"contacts[{i}]: {metric} needs a wrench-basis contact model "
                "(H-view variables that are wrench components)"
            )
    return grasp.grasp_map


@dataclass(frozen=True, eq=False)
class CaliberResult(Result):
    """Answer of :func:`grasp_caliber`: ``caliber = s_6``, the smallest of the six
    singular values of ``G`` (0 when ``G`` has fewer than six columns or rank < 6)."""

    caliber: float
    singular_values: NDArray


def grasp_caliber(grasp: GraspLike) -> CaliberResult:
    """Grasp caliber (Singh & Ambike 2015, "Grasp caliber as a measure of grasp planning").

    The smallest singular value ``s_n`` of the grasp map ``G`` (6 x m) built from the
    contacts' wrench bases about the COM: the distance of the grasp from a rank-deficient
    (unstable) one. It depends on the frame and units of ``G`` (metres here).
    """
    G = _wrench_basis_map(as_grasp(grasp), "grasp_caliber")
    s = np.zeros(6)
    sv = np.linalg.svd(G, compute_uv=False)
    s[: min(6, len(sv))] = sv[:6]
    return CaliberResult(caliber=float(s[5]), singular_values=s)


@dataclass(frozen=True, eq=False)
class IntensityResult(Result):
    """Answer of :func:`grasp_intensity`.

    Attributes:
        intensity: ``||lambda||``.
        lam: ``lambda = null(G)^T f_C`` in an orthonormal null-space basis.
        f_particular: ``f_P = -G^+ w``, the part of ``f_C`` that balances ``w``.
        f_internal: ``f_H = null(G) lambda``, the squeeze that ``G`` does not see.
        equilibrium_residual: ``||G f_C + w||`` (0 for consistent data).
    """

    intensity: float
    lam: NDArray
    f_particular: NDArray
    f_internal: NDArray
    equilibrium_residual: float


def grasp_intensity(
    grasp: GraspLike, contact_forces: ArrayLike, w: ArrayLike | None = None
) -> IntensityResult:
    """Grasp intensity (Singh & Ambike 2015, eqs. 11-12).

    The contact wrench vector splits as ``f_C = f_P + f_H`` with ``f_P = -G^+ w`` in the
    row space of ``G`` (``G^+ = G^T (G G^T)^-1``, the right inverse) and
    ``f_H = null(G) lambda`` in its null space; the intensity is ``||lambda||``. With
    an orthonormal null-space basis ``N``, ``lambda = N^T f_C`` in the least-squares sense
    whatever ``w`` is, so ``w`` only sets ``f_P``.

    Args:
        grasp: the grasp (wrench-basis contact models).
        contact_forces: stacked ``f_C`` (``n_vars``), or one array per contact.
        w: external wrench about the COM; default ``-G f_C`` (equilibrium).
    """
    grasp = as_grasp(grasp)
    G = _wrench_basis_map(grasp, "grasp_intensity")
    if (
        isinstance(contact_forces, (list, tuple))
        and len(contact_forces) == len(grasp.contacts)
        and all(np.ndim(f) == 1 for f in contact_forces)
    ):
        f = np.concatenate([np.asarray(v, dtype=float) for v in contact_forces])
    else:
        f = np.asarray(contact_forces, dtype=float).ravel()
    if f.shape != (G.shape[1],) or not np.all(np.isfinite(f)):
        raise InvalidInputError(
            f"contact_forces: expected {G.shape[1]} finite numbers, got shape {f.shape}"
        )
    w = -G @ f if w is None else _validate.vector("w", w, 6)
    N = null_space(G)
    lam = N.T @ f
    f_P = -np.linalg.pinv(G) @ w
    return IntensityResult(
        intensity=float(np.linalg.norm(lam)),
        lam=lam,
        f_particular=f_P,
        f_internal=N @ lam,
        equilibrium_residual=float(np.linalg.norm(G @ f + w)),
    )
