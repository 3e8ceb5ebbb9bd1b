"""Numerical back ends: conic QPs and LPs, registered by name.

Metrics build one problem and hand it here; which solver runs it is a registry lookup,
not an ``if/elif`` chain in the metric (STYLE.md, after qpsolvers).

QPs have the form (``cones`` optional)::

    minimise    1/2 x^T P x + q^T x
    subject to  F x <= h,   E x = e,   C_j x + d_j in Q^{k_j}

with ``Q^k = {s | ||s[1:]|| <= s[0]}``, or positive semidefinite cones
``C x + d in S^n_+`` (:class:`PSDCone`, Clarabel only). Registered back ends:

- ``"daqp"`` (default for polyhedral problems): dense active-set solver, through qpsolvers.
  It takes a positive *semi*-definite ``P`` as it is.
- ``"piqp"``: proximal interior point, through qpsolvers; the fallback when DAQP fails.
- ``"clarabel"`` (default, and required, for problems with cones): interior-point conic
  solver, called directly because qpsolvers passes only linear constraints.

LPs (``minimise c^T x`` subject to ``A_ub x <= b_ub``, ``A_eq x = b_eq``, bounds) go to
HiGHS through :func:`scipy.optimize.linprog`, with a time limit.

Every answer is checked: a reported solution whose constraint violation exceeds
``tol.feasibility`` (relative to the problem's bounds) raises
:class:`~wrenchspace.errors.SolverError`, as does a failed solve.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.optimize import linprog

from .errors import InvalidInputError, SolverError
from .tolerances import Tolerances, tol

__all__ = [
    "QP_SOLVERS",
    "LPSolution",
    "PSDCone",
    "QPProblem",
    "QPSolution",
    "register_qp_solver",
    "smat",
    "solve_lp",
    "solve_qp",
    "solve_qp_or_infeasible",
    "solve_qp_or_infeasible_cone",
    "stack_rows",
    "svec",
    "svec_indices",
    "with_columns",
]


@dataclass(frozen=True, eq=False)
class SecondOrderCone:
    """The constraint ``C x + d in Q^k``, ``Q^k = {s in R^k | ||s[1:]||_2 <= s[0]}``, or,
    with ``sizes``, a product of such cones: the rows of ``C x + d`` taken in blocks of
    ``sizes`` (``sum(sizes) = k``), each block in its own cone (an area contact's one
    cone per triangle, given as one sparse matrix rather than hundreds of objects).

    Attributes:
        C: ``(k, n)`` matrix, dense or :mod:`scipy.sparse`.
        d: ``(k,)`` offset.
        sizes: the blocks' sizes, or ``None`` for one cone of size ``k``.
    """

    C: NDArray | sp.spmatrix
    d: NDArray
    sizes: tuple[int, ...] | None = None

    @property
    def block_sizes(self) -> tuple[int, ...]:
        """The sizes of the cones (one entry unless ``sizes`` is given)."""
        return (self.C.shape[0],) if self.sizes is None else self.sizes

    def margins(self, x: NDArray) -> NDArray:
        """Per cone ``||s[1:]|| - s[0]`` at ``x`` (``<= 0`` inside)."""
        s = np.asarray(self.C @ x).reshape(-1) + self.d
        sizes = self.block_sizes
        if len(set(sizes)) == 1:
            b = s.reshape(-1, sizes[0])
            return np.sqrt(np.einsum("ci,ci->c", b[:, 1:], b[:, 1:])) - b[:, 0]
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        return np.array(
            [np.linalg.norm(s[a + 1 : a + k]) - s[a] for a, k in zip(starts, sizes, strict=True)]
        )

    def padded(self, before: int, after: int) -> SecondOrderCone:
        """The same cone on ``before + n + after`` variables, ``x`` in the middle."""
        if sp.issparse(self.C):
            C = sp.coo_matrix(self.C)
            shape = (C.shape[0], before + C.shape[1] + after)
            C = sp.csr_matrix((C.data, (C.row, C.col + before)), shape=shape)
        else:
            k = self.C.shape[0]
            C = np.hstack([np.zeros((k, before)), self.C, np.zeros((k, after))])
        return SecondOrderCone(C, self.d, self.sizes)


def svec(M: NDArray) -> NDArray:
    """A symmetric ``(n, n)`` matrix as Clarabel's PSD cone vector: its upper triangle by
    columns, the off-diagonal entries times ``sqrt(2)`` (so that ``svec(A) . svec(B)``
    is ``trace(A B)``)."""
    M = np.asarray(M, dtype=float)
    rows, cols = svec_indices(M.shape[0])
    return M[rows, cols] * np.where(rows == cols, 1.0, np.sqrt(2.0))


def smat(v: NDArray, n: int) -> NDArray:
    """The symmetric ``(n, n)`` matrix of the vector ``v`` (the inverse of :func:`svec`)."""
    rows, cols = svec_indices(n)
    vals = np.asarray(v, dtype=float) * np.where(rows == cols, 1.0, 1.0 / np.sqrt(2.0))
    M = np.zeros((n, n))
    M[rows, cols] = vals
    M[cols, rows] = vals
    return M


def svec_indices(n: int) -> tuple[NDArray, NDArray]:
    """Row and column of each entry of :func:`svec`'s order: ``(0,0), (0,1), (1,1), (0,2),
    ...``."""
    cols, rows = np.nonzero(
        np.tril(np.ones((n, n), dtype=bool))
    )  # lower by rows = upper by columns
    return rows, cols


@dataclass(frozen=True, eq=False)
class PSDCone:
    """The constraint ``smat(C x + d)`` positive semidefinite (``C x + d`` in the order
    and scaling of :func:`svec`): a matrix inequality, for fits that must stay
    ellipsoids. Only the conic back end (Clarabel) takes it.

    Attributes:
        C: ``(n (n + 1) / 2, m)`` matrix; d: its offset; n: the matrix size.
    """

    C: NDArray
    d: NDArray
    n: int

    def margins(self, x: NDArray) -> NDArray:
        """``-lambda_min`` of the matrix at ``x`` (``<= 0`` inside), as a ``(1,)`` array."""
        M = smat(np.asarray(self.C @ x).reshape(-1) + self.d, self.n)
        return np.array([-float(np.linalg.eigvalsh(M)[0])])


def with_columns(M: NDArray | sp.spmatrix, after: int) -> NDArray | sp.spmatrix:
    """``M`` with ``after`` zero columns appended, dense or sparse as it is."""
    if sp.issparse(M):
        return sp.hstack([M, sp.csr_matrix((M.shape[0], after))], format="csr")
    return np.hstack([M, np.zeros((M.shape[0], after))])


def stack_rows(blocks: Sequence[NDArray | sp.spmatrix]) -> NDArray | sp.spmatrix:
    """The blocks one above the other: sparse if any of them is, else dense."""
    if any(sp.issparse(b) for b in blocks):
        return sp.vstack([sp.csr_matrix(b) for b in blocks], format="csr")
    return np.vstack(blocks)


def constraint_violation(
    x: NDArray,
    F: NDArray,
    h: NDArray,
    E: NDArray,
    e: NDArray,
    cones: Sequence[SecondOrderCone | PSDCone] = (),
) -> float:
    """Largest violation of ``F x <= h``, ``E x = e`` and the cones by ``x`` (0 if feasible)."""
    v = 0.0
    if F.shape[0]:
        v = max(v, float(np.max(F @ x - h)))
    if E.shape[0]:
        v = max(v, float(np.max(np.abs(E @ x - e))))
    for cone in cones:
        v = max(v, float(np.max(cone.margins(x))))
    return v


@dataclass(frozen=True, eq=False)
class QPProblem:
    """A convex QP with optional second-order cones (see the module docstring).

    Attributes:
        P: ``(n, n)`` symmetric PSD matrix (dense, or :mod:`scipy.sparse` for the conic
            back end); q: ``(n,)``.
        F, h: inequalities ``F x <= h``; E, e: equalities ``E x = e``.
        cones: second-order (or positive semidefinite) cones on ``x``.
    """

    P: NDArray | sp.spmatrix
    q: NDArray
    F: NDArray
    h: NDArray
    E: NDArray
    e: NDArray
    cones: tuple[SecondOrderCone | PSDCone, ...] = ()

    def violation(self, x: NDArray) -> float:
        """Largest constraint violation of ``x``."""
        return constraint_violation(x, self.F, self.h, self.E, self.e, self.cones)


@dataclass(frozen=True, eq=False)
class QPSolution:
    """A QP answer and how it was obtained; ``dual_bound``, where the back end gives one
    (Clarabel: its dual objective), is a lower bound on the optimal objective, so that
    ``[dual_bound, objective at x]`` brackets the optimum; ``failures`` names each back end
    that failed before ``solver`` answered (a fallback is recorded, never hidden)."""

    x: NDArray
    solver: str
    status: str
    solve_time: float
    violation: float
    dual_bound: float | None = None
    failures: tuple[str, ...] = ()  # the back ends that failed before this one, and why


@dataclass(frozen=True)
class QPBackend:
    """A registered QP back end."""

    name: str
    solve: Callable[[QPProblem, Tolerances], tuple]  # (x or None, status[, dual bound])
    conic: bool
    fallback: str | None = None


QP_SOLVERS: dict[str, QPBackend] = {}


def register_qp_solver(backend: QPBackend) -> None:
    """Add (or replace) a QP back end in the registry."""
    QP_SOLVERS[backend.name] = backend


def _numerical_failures() -> tuple[type[BaseException], ...]:
    import qpsolvers

    return (qpsolvers.SolverError, ArithmeticError, np.linalg.LinAlgError)


def _qpsolvers_backend(
    name: str, settings: Callable[[QPProblem], dict] | None = None
) -> Callable[[QPProblem, Tolerances], tuple]:
    def solve(problem: QPProblem, tolerances: Tolerances) -> tuple[NDArray | None, str]:
        import qpsolvers

        E = problem.E if problem.E.size else None
        e = problem.e if problem.E.size else None
        qp = qpsolvers.Problem(problem.P, problem.q, problem.F, problem.h, E, e)
        kwargs = settings(problem) if settings else {}
        try:
            sol = qpsolvers.solve_problem(qp, solver=name, **kwargs)
        except _numerical_failures() as exc:  # the solver's own failure: the next one's turn
            return None, f"{type(exc).__name__}: {exc}"
        # anything else (a misspelt option is a qpsolvers ParamError, a malformed problem
        # a ProblemError, a TypeError ...) is a defect, raised rather than handed on
        if not sol.found or sol.x is None:
            return None, "not found"
        return np.asarray(sol.x, dtype=float), "optimal"

    return solve


def _clarabel_solve(
    problem: QPProblem, tolerances: Tolerances
) -> tuple[NDArray | None, str, float | None]:
    import clarabel

    blocks, rhs, cones = [], [], []
    if problem.E.shape[0]:
        blocks.append(problem.E)
        rhs.append(problem.e)
        cones.append(clarabel.ZeroConeT(problem.E.shape[0]))
    if problem.F.shape[0]:
        blocks.append(problem.F)
        rhs.append(problem.h)
        cones.append(clarabel.NonnegativeConeT(problem.F.shape[0]))
    for cone in problem.cones:
        # Clarabel: A x + s = b, s in K.  With s = C x + d: A = -C, b = d.
        blocks.append(-cone.C)
        rhs.append(cone.d)
        if isinstance(cone, PSDCone):
            cones.append(clarabel.PSDTriangleConeT(cone.n))
        else:
            cones.extend(clarabel.SecondOrderConeT(k) for k in cone.block_sizes)
    if any(sp.issparse(blk) for blk in blocks):  # an area contact's cones: stay sparse
        A = sp.vstack([sp.csr_matrix(blk) for blk in blocks], format="csc")
    else:  # small dense problems: one dense stack, one conversion
        A = sp.csc_matrix(np.vstack(blocks))
    b = np.concatenate(rhs)
    P = sp.triu(sp.csc_matrix(problem.P), format="csc")
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = tolerances.conic_gap
    settings.tol_gap_rel = tolerances.conic_gap
    settings.tol_feas = tolerances.conic_gap
    sol = clarabel.DefaultSolver(P, problem.q, A, b, cones, settings).solve()
    status = str(sol.status)
    if status not in ("Solved", "AlmostSolved"):
        return None, status, None
    return np.asarray(sol.x, dtype=float), status, float(sol.obj_val_dual)


def _daqp_settings(problem: QPProblem) -> dict:
    # Wrench-resistance Hessians 2 G^T G are singular (rank <= 6). DAQP's proximal-point
    # iterations (eps_prox > 0), run to a tight proximal tolerance (eta_prox), converge
    # to the exact minimiser of such a QP; without them its answer carries residuals of
    # ~1e-13 N^2 where the true minimum is 0 (measured; tests/test_quality.py). The
    # proximal weight is scaled to the Hessian so the iterations behave alike in any units.
    scale = float(np.max(np.abs(np.diag(problem.P)))) if problem.P.size else 0.0
    if scale == 0.0:  # an LP (P = 0): the proximal iterations are what solve it
        return {"eps_prox": LP_PROXIMAL_WEIGHT, "eta_prox": 1e-12}
    return {"eps_prox": 1e-6 * scale, "eta_prox": 1e-12}


#: DAQP's proximal weight for LPs given as QPs with ``P = 0`` (any positive weight
#: converges to an LP optimum; this one solved the load-margin LPs of 6DFC grasps, 15
#: variables and 276 rows, in 0.13 ms against 1.5 ms for Clarabel and 2.8 ms for HiGHS).
LP_PROXIMAL_WEIGHT = 1e-2


register_qp_solver(
    QPBackend("daqp", _qpsolvers_backend("daqp", _daqp_settings), conic=False, fallback="piqp")
)
register_qp_solver(QPBackend("piqp", _qpsolvers_backend("piqp"), conic=False, fallback="clarabel"))
register_qp_solver(QPBackend("clarabel", _clarabel_solve, conic=True))


#: Above this many variables the default QP back end is Clarabel, not DAQP. DAQP, a dense
#: active-set method, is the fastest for the small QPs of most grasps but slows sharply
#: past a few hundred variables and thousands of rows (a REACH grasp of 2 x 154 triangles,
#: 1,232 variables and 10,472 rows: DAQP 46 s, PIQP 5.3 s, Clarabel 1.8 s, measured).
DENSE_QP_LIMIT = 200

#: Above this many variables a polyhedral QP goes to Clarabel, not DAQP. Every QP of the
#: patch models (point, mfe, 6dfc: at most 15 variables and 284 rows) takes DAQP a
#: fraction of a millisecond; REACH's (20-189 variables, 170-1,606 rows) have a heavy tail
#: under DAQP: on 1,026 captured problems median 3.8 ms but 63 over 50 ms and up to 2.5 s
#: (its own time limit does not stop the worst), and 127 failures handed to PIQP, itself up
#: to 1 s; Clarabel solved all, median 5.8 ms, at most 104 ms, with the same reliabilities
#: (benchmarks/bench_qp_tails.py).
DAQP_VARIABLE_LIMIT = 40


def solve_qp(
    problem: QPProblem, solver: str | None = None, tolerances: Tolerances = tol
) -> QPSolution:
    """Solve a QP with a registered back end.

    Args:
        problem: the QP.
        solver: a name in :data:`QP_SOLVERS`; default ``"clarabel"`` when the problem
            has cones or more than :data:`DAQP_VARIABLE_LIMIT` variables, else ``"daqp"``
            (falling back to ``"piqp"``, then ``"clarabel"``, if it fails).
        tolerances: the feasibility check applied to the answer.

    Raises:
        InvalidInputError: unknown solver, or a polyhedral-only solver given cones.
        SolverError: the solver (and its fallback) failed, or returned an infeasible x.
    """
    large = problem.P.shape[0] > DAQP_VARIABLE_LIMIT
    name = solver or ("clarabel" if problem.cones or large else "daqp")
    if name not in QP_SOLVERS:
        raise InvalidInputError(f"solver: must be one of {', '.join(QP_SOLVERS)}; got {name!r}")
    backend: QPBackend | None = QP_SOLVERS[name]
    if problem.cones and not QP_SOLVERS[name].conic:
        raise InvalidInputError(f"solver: {name!r} cannot solve second-order cone constraints")
    scale = max(1.0, float(np.max(np.abs(problem.h)))) if problem.h.size else 1.0
    failures: list[str] = []
    while backend is not None:
        start = time.perf_counter()
        x, status, *dual = backend.solve(problem, tolerances)
        elapsed = time.perf_counter() - start
        if x is not None:
            violation = problem.violation(x)
            if violation <= tolerances.feasibility * scale:
                bound = dual[0] if dual else None
                return QPSolution(
                    x, backend.name, status, elapsed, violation, bound, tuple(failures)
                )
            status = f"infeasible answer (violation {violation:.3g})"
        failures.append(f"{backend.name}: {status}")
        backend = QP_SOLVERS.get(backend.fallback) if backend.fallback else None
    raise SolverError("QP failed: " + "; ".join(failures))


def solve_qp_or_infeasible_cone(
    problem: QPProblem, tolerances: Tolerances = tol
) -> QPSolution | None:
    """:func:`solve_qp`, but ``None`` when the problem (equalities and cones allowed) has
    no feasible point, as Clarabel certifies; a failure without that certificate is still
    a :class:`~wrenchspace.errors.SolverError`."""
    try:
        return solve_qp(problem, tolerances=tolerances)
    except SolverError:
        _, status, _ = _clarabel_solve(problem, tolerances)
        if status == "PrimalInfeasible":
            return None
        raise


def solve_qp_or_infeasible(problem: QPProblem, tolerances: Tolerances = tol) -> QPSolution | None:
    """Solve an inequality-constrained QP whose infeasibility is an answer, not a failure
    (e.g. "are these two point sets linearly separable?").

    DAQP is called directly (its exit flag is what qpsolvers hides); an infeasibility it
    reports is confirmed by Clarabel's primal-infeasibility certificate before it counts
    (DAQP can misreport on badly conditioned problems), and Clarabel also answers when DAQP
    does not. Returns ``None`` when the QP is certified infeasible.

    Raises:
        SolverError: neither back end answered.
    """
    import daqp

    if problem.E.size or problem.cones:
        raise InvalidInputError("problem: solve_qp_or_infeasible takes inequalities only")
    start = time.perf_counter()
    blower = np.full(len(problem.h), -1e30)
    x, _, exitflag, _ = daqp.solve(
        np.ascontiguousarray(problem.P, dtype=float),
        np.ascontiguousarray(problem.q, dtype=float),
        np.ascontiguousarray(problem.F, dtype=float),
        np.ascontiguousarray(problem.h, dtype=float),
        blower,
        np.zeros(len(problem.h), dtype=np.int32),
    )
    elapsed = time.perf_counter() - start
    scale = max(1.0, float(np.max(np.abs(problem.h)))) if problem.h.size else 1.0
    if exitflag >= 1:
        x = np.asarray(x, dtype=float)
        violation = problem.violation(x)
        if violation <= tolerances.feasibility * scale:
            return QPSolution(x, "daqp", "optimal", elapsed, violation)
    x, status, _ = _clarabel_solve(problem, tolerances)
    if status == "PrimalInfeasible":
        return None
    if x is not None and problem.violation(x) <= tolerances.feasibility * scale:
        return QPSolution(x, "clarabel", status, time.perf_counter() - start, problem.violation(x))
    raise SolverError(f"QP failed: daqp exit flag {exitflag}; clarabel: {status}")


@dataclass(frozen=True, eq=False)
class LPSolution:
    """An LP answer: ``status`` is ``"optimal"``, ``"infeasible"`` or ``"unbounded"``."""

    x: NDArray | None
    objective: float
    status: str
    solver: str = "highs"
    solve_time: float = 0.0
    message: str = field(default="")


_LP_STATUS = {0: "optimal", 2: "infeasible", 3: "unbounded"}


def solve_lp(
    c: NDArray,
    A_ub=None,
    b_ub=None,
    A_eq=None,
    b_eq=None,
    bounds: Sequence | tuple = (0, None),
    time_limit: float = 60.0,
) -> LPSolution:
    """Solve ``min c^T x`` with HiGHS (:func:`scipy.optimize.linprog`).

    Infeasible and unbounded problems are answers (``status``); an iteration or time
    limit, or numerical trouble, raises :class:`~wrenchspace.errors.SolverError`.
    """
    start = time.perf_counter()
    res = linprog(
        c,
        A_ub=A_ub,
        b_ub=b_ub,
        A_eq=A_eq,
        b_eq=b_eq,
        bounds=bounds,
        method="highs",
        options={"time_limit": time_limit},
    )
    elapsed = time.perf_counter() - start
    status = _LP_STATUS.get(res.status)
    if status is None:  # HiGHS could not decide (numerical trouble): Clarabel's turn
        fallback = _clarabel_lp(c, A_ub, b_ub, A_eq, b_eq, bounds)
        if fallback is not None:
            return fallback
        raise SolverError(
            f"LP failed (HiGHS status {res.status}: {res.message}; Clarabel undecided too)"
        )
    x = np.asarray(res.x, dtype=float) if status == "optimal" else None
    objective = float(res.fun) if status == "optimal" else float("nan")
    return LPSolution(x, objective, status, "highs", elapsed, str(res.message))


def _clarabel_lp(c, A_ub, b_ub, A_eq, b_eq, bounds) -> LPSolution | None:
    """The LP of :func:`solve_lp` by Clarabel's interior point (bounds as rows): its answer
    where it decides (solved, or a certificate of infeasibility), else ``None``."""
    import clarabel

    start = time.perf_counter()
    n = len(c)
    lo, hi = (
        np.broadcast_to(np.asarray(bounds, dtype=object), (n, 2))
        if isinstance(bounds, tuple)
        else np.asarray(bounds, dtype=object)
    ).T
    rows, rhs, cones = [], [], []
    if A_eq is not None:
        rows.append(sp.csr_matrix(A_eq))
        rhs.append(np.asarray(b_eq, dtype=float))
        cones.append(clarabel.ZeroConeT(rows[-1].shape[0]))
    ineq, ineq_rhs = [], []
    if A_ub is not None:
        ineq.append(sp.csr_matrix(A_ub))
        ineq_rhs.append(np.asarray(b_ub, dtype=float))
    has_lo = np.array([v is not None for v in lo])
    has_hi = np.array([v is not None for v in hi])
    if has_lo.any():  # x >= lo  as  -x <= -lo
        ineq.append(-sp.identity(n, format="csr")[np.flatnonzero(has_lo)])
        ineq_rhs.append(-np.array([float(v) for v in lo[has_lo]]))
    if has_hi.any():
        ineq.append(sp.identity(n, format="csr")[np.flatnonzero(has_hi)])
        ineq_rhs.append(np.array([float(v) for v in hi[has_hi]]))
    if ineq:
        rows.append(sp.vstack(ineq))
        rhs.append(np.concatenate(ineq_rhs))
        cones.append(clarabel.NonnegativeConeT(rows[-1].shape[0]))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    A = sp.vstack(rows, format="csc")
    sol = clarabel.DefaultSolver(
        sp.csc_matrix((n, n)), np.asarray(c, dtype=float), A, np.concatenate(rhs), cones, settings
    ).solve()
    status = str(sol.status)
    elapsed = time.perf_counter() - start
    if status in ("Solved", "AlmostSolved"):
        x = np.asarray(sol.x, dtype=float)
        return LPSolution(x, float(c @ x), "optimal", "clarabel", elapsed, status)
    if status in ("PrimalInfeasible", "AlmostPrimalInfeasible"):
        return LPSolution(None, float("nan"), "infeasible", "clarabel", elapsed, status)
    if status in ("DualInfeasible", "AlmostDualInfeasible"):
        return LPSolution(None, float("nan"), "unbounded", "clarabel", elapsed, status)
    return None
