"""Wrench resistance, gravity resistance and the load margin (Dex-Net 3.0 supplement,
Proposition 1; the margin: an LP over the same H-views)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..constants import GRAVITY
from ..errors import SolverError
from ..grasps import ContactGrasp, as_grasp, weight_wrench
from ..solvers import (
    QPProblem,
    solve_qp,
    solve_qp_or_infeasible_cone,
    stack_rows,
    with_columns,
)
from ..tolerances import Tolerances, tol
from ..wrench import contact_transforms
from .base import GraspLike, Result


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


#: A polyhedral set that resists a load at this margin or more resists the load itself
#: (:func:`resists_load`): far above the margin program's accuracy.
MARGIN_SURE = 1.0 + 1e-6


def resists_load(
    grasp: GraspLike,
    w: ArrayLike,
    *,
    solver: str | None = None,
    tolerances: Tolerances = tol,
) -> tuple[bool, MarginResult]:
    """:func:`wrench_resistance`'s verdict on ``w`` and :func:`load_margin` of ``w``, with
    as few programs as the answer needs (what a Monte Carlo sample asks).

    The margin comes first. For exact (conic) sets it is the verdict
    (:func:`holds_by_margin`). For polyhedral sets, a margin of at least
    :data:`MARGIN_SURE` decides it when the variables ``x = 0`` satisfy the H-view (the
    set holds the zero wrench): the resisted wrenches are then a convex set that holds
    ``0`` and ``margin * w``, so it holds ``w`` exactly, which the resistance QP would
    find with a zero residual. Otherwise (a lower margin, whose verdict the QP's
    tolerance decides; a fixed load, whose set need not hold ``0``, so that ``s w``
    may be resisted for a range of ``s`` above 1 only) the QP answers, as before. REACH's
    samples, one contact per triangle, are two conic programs each without this.

    Returns:
        ``(resists, margin)``.

    Raises:
        SolverError: a program could not be solved.
    """
    grasp = as_grasp(grasp)
    margin = load_margin(grasp, w, solver=solver, tolerances=tolerances)
    if grasp.is_conic:
        return holds_by_margin(margin), margin
    cons = grasp.constraints
    holds_zero = bool(np.all(cons.h >= 0.0)) and not np.any(cons.e)
    if holds_zero and margin.margin >= MARGIN_SURE:
        return True, margin
    return wrench_resistance(grasp, w, solver=solver, tolerances=tolerances).resists, margin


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
