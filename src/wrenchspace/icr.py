"""Independent contact regions (Krug et al., "Prioritized independent contact regions for
form closure grasps").

The object is a graph: mesh vertices with inward unit normals, neighbours along mesh edges.
A frictionless point contact at vertex ``p`` with inward normal ``n`` applies the wrench
``w = (n, (p - com) x n / lambda)``, ``lambda = max ||p - com||`` (scale invariance). A
prototype grasp of ``N`` contacts (form closure: the origin strictly inside the hull of
their wrenches, the GWS of eq. 2) is grown into regions ``C_1 ... C_N``; every choice of one
point per region must still resist the task wrench space (TWS): the TWS must lie in the
exertable wrench space EWS, the intersection of all those grasps' GWS (eq. 4).

- :func:`ews_approximation` (Algorithm 1): for each facet ``h`` of the prototype's GWS,
  spanned by the contacts ``xi_h``, the union ``W_xi_h`` of their regions' wrenches
  (eq. 5), and the maximum-margin hyperplane separating its hull ``B_h`` from the TWS (the
  SVM QP of eq. 6), moved to touch ``B_h`` (eq. 7). The interior half-spaces of these
  hyperplanes approximate the EWS from inside (``EWS_app``); the regions are invalid as
  soon as some ``B_h`` is not separable. A TWS given as a ball of radius ``rho`` about the
  origin is handled as the paper says: the zero wrench in the QP, then every hyperplane's
  offset checked against ``rho``.
- :func:`grow_regions`: sequential growth in a priority order, each region by breadth-first
  search over the mesh graph, a candidate point kept when Algorithm 1 still succeeds (a
  point that satisfies every affected hyperplane's margin keeps the solution optimal and
  needs no QP), optionally with some regions fixed and up to a depth.
- :func:`remove_restrictive`: the heuristic of Fig. 5: when ``B_h`` is not separable, drop
  the region point whose wrench lies deepest inside the prototype facet, and retry.
- Baselines: :func:`parallel_shift_regions` (the facets of the prototype GWS shifted to touch
  the TWS, search zones, BFS; Fig. 2) and :func:`brute_force_valid` (every combination's
  GWS checked directly; small problems only).
- :func:`exact_ews`: the EWS of eq. 4 itself, as half-spaces, from the extreme wrenches of
  each region only (the reference of Table I, at any number of combinations).
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull, QhullError

from . import _validate
from ._validate import RNG
from .errors import InvalidInputError
from .objects import GraspableObject
from .solvers import QPProblem, solve_lp, solve_qp_or_infeasible

#: Most half-spaces :func:`exact_ews` forms (each a 6 x 6 solve; 7 doubles kept).
EXACT_EWS_LIMIT = 5_000_000
_BLOCK = 100_000  # combinations per batched solve

__all__ = [
    "ContactGraph",
    "EWSResult",
    "brute_force_valid",
    "default_tws",
    "ews_approximation",
    "exact_ews",
    "grow_regions",
    "grow_regions_brute_force",
    "parallel_shift_regions",
    "prototype_gws",
    "random_prototype",
    "remove_restrictive",
]


@dataclass(frozen=True, eq=False)
class ContactGraph:
    """Mesh vertices as frictionless contact candidates.

    Attributes:
        points: ``(V, 3)`` vertex positions; normals: ``(V, 3)`` inward unit normals.
        wrenches: ``(V, 6)`` ``(n, (p - com) x n / lambda)``.
        neighbours: per vertex, the indices of its neighbours along mesh edges.
        scale: ``lambda``, metres.
    """

    points: NDArray
    normals: NDArray
    wrenches: NDArray
    neighbours: list[NDArray]
    scale: float

    @classmethod
    def from_object(cls, obj: GraspableObject) -> ContactGraph:
        """The graph of an object's mesh about its COM."""
        mesh = obj.mesh
        p = np.asarray(mesh.vertices, dtype=float)
        n = -np.asarray(mesh.vertex_normals, dtype=float)
        r = p - obj.com
        lam = float(np.max(np.linalg.norm(r, axis=1)))
        w = np.hstack([n, np.cross(r, n) / lam])
        nb = [np.asarray(x, dtype=np.int64) for x in mesh.vertex_neighbors]
        return cls(p, n, w, nb, lam)

    def nearest(self, points: ArrayLike) -> tuple[NDArray, NDArray]:
        """The vertex nearest each point (``(k, 3)``, object frame) and its distance: a
        contact given by coordinates (from another tool, whose mesh may number its vertices
        differently) snapped to this graph."""
        from scipy.spatial import cKDTree

        P = np.asarray(points, dtype=float).reshape(-1, 3)
        if not np.all(np.isfinite(P)):
            raise InvalidInputError("points: must be finite coordinates")
        dist, idx = cKDTree(self.points).query(P)
        return np.asarray(idx, dtype=np.int64), np.asarray(dist, dtype=float)


def prototype_gws(graph: ContactGraph, contacts: ArrayLike) -> ConvexHull:
    """The prototype grasp's GWS (eq. 2): the hull of its contact wrenches; raises unless it
    is form closure (the origin strictly inside)."""
    idx = np.asarray(contacts, dtype=np.int64)
    try:
        hull = ConvexHull(graph.wrenches[idx])
    except QhullError:
        raise InvalidInputError(
            "contacts: their wrenches do not span R^6 (not a form-closure grasp)"
        ) from None
    if not np.all(hull.equations[:, -1] < -1e-12):
        raise InvalidInputError("contacts: the origin is not inside their GWS (not form closure)")
    return hull


def default_tws(graph: ContactGraph, contacts: ArrayLike, fraction: float = 0.5) -> float:
    """A task wrench space for a prototype: the ball of ``fraction`` of its GWS's inscribed
    radius about the origin (the command line's default; the paper chooses the TWS per
    task). The regions then keep that share of the prototype's wrench margin."""
    fraction = _validate.real("fraction", fraction, minimum=0.0, strict=True)
    hull = prototype_gws(graph, contacts)
    return fraction * float(np.min(-hull.equations[:, -1]))


@dataclass(frozen=True, eq=False)
class EWSResult:
    """Answer of :func:`ews_approximation`.

    Attributes:
        valid: whether every ``B_h`` is separable from the TWS (and, for a ball TWS, every
            offset reaches its radius): every grasp from the regions resists the TWS.
        normals: ``(H, 6)`` unit outward normals of the confining hyperplanes.
        offsets: ``(H,)`` their offsets: ``EWS_app = {w : normals w <= offsets}``.
        svm: ``(H, 7)`` each facet's SVM solution ``(n_h, b_h)`` (eq. 6).
        failed: the facet that failed, or ``None``.
    """

    valid: bool
    normals: NDArray
    offsets: NDArray
    svm: NDArray
    failed: int | None = None
    facets: NDArray = field(default_factory=lambda: np.zeros((0, 6), dtype=int))

    def contains(self, w: ArrayLike) -> NDArray:
        """Whether wrenches ``(k, 6)`` lie in ``EWS_app``."""
        w = np.atleast_2d(np.asarray(w, dtype=float))
        return np.all(w @ self.normals.T <= self.offsets + 1e-12, axis=1)


def _tws_points(tws: ArrayLike | float) -> tuple[NDArray, float]:
    if np.isscalar(tws):
        rho = _validate.real("tws radius", tws, minimum=0.0)
        return np.zeros((1, 6)), rho
    T = np.atleast_2d(np.asarray(tws, dtype=float))
    if T.shape[1] != 6:
        raise InvalidInputError(f"tws: expected (k, 6) wrenches or a radius, got {T.shape}")
    return T, 0.0


def _separate(B: NDArray, T: NDArray) -> NDArray | None:
    """The SVM QP of eq. 6: ``min |n|^2 / 2`` with ``n.w - b >= 1`` on ``B`` and
    ``n.t - b <= -1`` on the TWS; ``None`` when they are not linearly separable."""
    F = np.vstack([np.hstack([-B, np.ones((len(B), 1))]), np.hstack([T, -np.ones((len(T), 1))])])
    # The offset b is free in eq. 6; a small weight keeps P definite (1e-9 made DAQP
    # misreport infeasibility; the constraints, not this weight, fix b at the optimum).
    P = np.diag([1.0] * 6 + [1e-4])
    prob = QPProblem(P, np.zeros(7), F, -np.ones(len(F)), np.zeros((0, 7)), np.zeros(0), ())
    sol = solve_qp_or_infeasible(prob)
    return None if sol is None else sol.x


def ews_approximation(
    graph: ContactGraph,
    prototype: ArrayLike,
    regions: Sequence[ArrayLike],
    tws: ArrayLike | float,
    hull: ConvexHull | None = None,
) -> EWSResult:
    """Algorithm 1: the hyperplanes of ``EWS_app`` for the regions (vertex index sets, one
    per prototype contact, each containing its contact), or the first facet that fails."""
    proto = np.asarray(prototype, dtype=np.int64)
    hull = prototype_gws(graph, proto) if hull is None else hull
    T, rho = _tws_points(tws)
    regs = [np.asarray(r, dtype=np.int64) for r in regions]
    if len(regs) != len(proto):
        raise InvalidInputError("regions: give one region per prototype contact")
    H = len(hull.simplices)
    normals, offsets, svm = np.zeros((H, 6)), np.zeros(H), np.zeros((H, 7))
    for h, facet in enumerate(hull.simplices):
        B = graph.wrenches[np.concatenate([regs[k] for k in facet])]
        x = _separate(B, T)
        if x is None:
            return EWSResult(False, normals[:h], offsets[:h], svm[:h], h, hull.simplices)
        n, b = x[:6], x[6]
        norm = float(np.linalg.norm(n))
        normals[h], offsets[h], svm[h] = n / norm, (1.0 + b) / norm, x
        if offsets[h] < rho:
            return EWSResult(
                False, normals[: h + 1], offsets[: h + 1], svm[: h + 1], h, hull.simplices
            )
    return EWSResult(True, normals, offsets, svm, None, hull.simplices)


def remove_restrictive(
    graph: ContactGraph,
    prototype: ArrayLike,
    regions: Sequence[ArrayLike],
    tws: ArrayLike | float,
    max_removals: int = 1000,
) -> tuple[list[NDArray], EWSResult, list[int]]:
    """Fig. 5's heuristic: while Algorithm 1 fails on a facet, remove the region point whose
    wrench lies deepest inside that facet of the prototype GWS (never a prototype contact).
    Returns the regions, the final result and the removed vertices."""
    proto = np.asarray(prototype, dtype=np.int64)
    hull = prototype_gws(graph, proto)
    regs = [np.asarray(r, dtype=np.int64) for r in regions]
    removed: list[int] = []
    for _ in range(max_removals):
        res = ews_approximation(graph, proto, regs, tws, hull)
        if res.valid:
            return regs, res, removed
        h = res.failed
        a, c = hull.equations[h, :6], hull.equations[h, 6]
        best, where = None, None
        for k in hull.simplices[h]:
            cand = regs[k][regs[k] != proto[k]]
            if not len(cand):
                continue
            depth = graph.wrenches[cand] @ a + c  # < 0 inside the facet's half-space
            i = int(np.argmin(depth))
            if best is None or depth[i] < best:
                best, where = depth[i], (k, int(cand[i]))
        if where is None:
            return regs, res, removed
        k, v = where
        regs[k] = regs[k][regs[k] != v]
        removed.append(v)
    return regs, ews_approximation(graph, proto, regs, tws, hull), removed


def _order_and_fixed(
    N: int, order: ArrayLike | None, fixed: Mapping[int, ArrayLike] | None
) -> tuple[list[int], dict[int, NDArray]]:
    """The growth's priority order (default ``0, 1, ...``) and its fixed regions."""
    ranks = list(range(N)) if order is None else [int(i) for i in np.asarray(order).ravel()]
    kept = {} if fixed is None else {int(k): np.asarray(v, np.int64) for k, v in fixed.items()}
    return ranks, kept


def grow_regions(
    graph: ContactGraph,
    prototype: ArrayLike,
    tws: ArrayLike | float,
    *,
    order: ArrayLike | None = None,
    fixed: Mapping[int, ArrayLike] | None = None,
    depth: int | None = None,
    max_points: int | None = None,
) -> tuple[list[NDArray], EWSResult, dict[str, Any]]:
    """Sequential region growth with Algorithm 1 (sec. V-B): regions in priority ``order``
    (default ``0, 1, ...``), each grown by breadth-first search from its contact (up to
    ``depth`` edges), every candidate re-checked; ``fixed`` regions (index -> vertices) are
    kept as given. Returns the regions, the final ``EWS_app`` and counts."""
    proto = np.asarray(prototype, dtype=np.int64)
    hull = prototype_gws(graph, proto)
    T, rho = _tws_points(tws)
    N = len(proto)
    ranks, kept = _order_and_fixed(N, order, fixed)
    regions = [kept.get(k, np.array([proto[k]], dtype=np.int64)) for k in range(N)]
    res = ews_approximation(graph, proto, regions, tws, hull)
    if not res.valid:
        raise InvalidInputError("prototype/fixed regions: Algorithm 1 fails before growing")
    normals, offsets, svm = res.normals.copy(), res.offsets.copy(), res.svm.copy()
    facets_of = [np.flatnonzero(np.any(hull.simplices == k, axis=1)) for k in range(N)]
    qps = 0
    for k in ranks:
        if k in kept:
            continue
        members = set(regions[k].tolist())
        queue = deque((int(v), 0) for v in regions[k])
        seen = set(members)
        while queue:
            v, dist = queue.popleft()
            if depth is not None and dist >= depth:
                continue
            for u in graph.neighbours[v]:
                u = int(u)
                if u in seen:
                    continue
                seen.add(u)
                if max_points is not None and len(members) >= max_points:
                    break
                w = graph.wrenches[u]
                # Adding w keeps each affected facet's SVM optimum if w meets its margin.
                ok, new = True, {}
                for h in facets_of[k]:
                    n, b = svm[h, :6], svm[h, 6]
                    if w @ n - b >= 1.0 - 1e-9:
                        continue
                    B = graph.wrenches[
                        np.concatenate(
                            [
                                regions[j] if j != k else np.append(regions[k], u)
                                for j in hull.simplices[h]
                            ]
                        )
                    ]
                    x = _separate(B, T)
                    qps += 1
                    if x is None:
                        ok = False
                        break
                    nn = float(np.linalg.norm(x[:6]))
                    if (1.0 + x[6]) / nn < rho:
                        ok = False
                        break
                    new[h] = x
                if not ok:
                    continue
                for h, x in new.items():
                    nn = float(np.linalg.norm(x[:6]))
                    svm[h], normals[h], offsets[h] = x, x[:6] / nn, (1.0 + x[6]) / nn
                regions[k] = np.append(regions[k], u)
                members.add(u)
                queue.append((u, dist + 1))
    res = EWSResult(True, normals, offsets, svm, None, hull.simplices)
    return regions, res, {"points": int(sum(len(r) for r in regions)), "qps": qps}


def parallel_shift_regions(
    graph: ContactGraph, prototype: ArrayLike, tws: ArrayLike | float, depth: int | None = None
) -> list[NDArray]:
    """The state-of-the-art baseline (Fig. 2): each facet of the prototype GWS is shifted
    parallel towards the origin until it touches the TWS; contact ``k``'s search zone is the
    set of wrenches beyond every shifted facet that ``k``'s wrench spans; its region is the
    breadth-first component of search-zone points around it."""
    proto = np.asarray(prototype, dtype=np.int64)
    hull = prototype_gws(graph, proto)
    T, rho = _tws_points(tws)
    a = hull.equations[:, :6]  # outward unit facet normals
    reach = np.max(T @ a.T, axis=0) + rho  # the TWS's extent along each facet normal
    regions = []
    for k in range(len(proto)):
        facets = np.flatnonzero(np.any(hull.simplices == k, axis=1))
        zone = np.all(graph.wrenches @ a[facets].T >= reach[facets] - 1e-12, axis=1)
        region, queue = [int(proto[k])], deque([(int(proto[k]), 0)])
        seen = {int(proto[k])}
        while queue:
            v, d = queue.popleft()
            if depth is not None and d >= depth:
                continue
            for u in graph.neighbours[v]:
                u = int(u)
                if u not in seen and zone[u]:
                    seen.add(u)
                    region.append(u)
                    queue.append((u, d + 1))
        regions.append(np.array(region, dtype=np.int64))
    return regions


def grow_regions_brute_force(
    graph: ContactGraph,
    prototype: ArrayLike,
    tws: ArrayLike | float,
    *,
    order: ArrayLike | None = None,
    fixed: Mapping[int, ArrayLike] | None = None,
    depth: int | None = 1,
    limit: int = 200_000,
) -> list[NDArray]:
    """The brute-force baseline of the growth: the same breadth-first order as
    :func:`grow_regions`, each candidate accepted when every combination's GWS contains the
    TWS (:func:`brute_force_valid`). The regions stay valid as they grow, so a candidate
    ``u`` for region ``k`` only adds the combinations that hold ``u``: those alone are
    checked (exactly the same regions as checking all). Exponential in the number of
    regions that grow: small problems only."""
    proto = np.asarray(prototype, dtype=np.int64)
    N = len(proto)
    ranks, kept = _order_and_fixed(N, order, fixed)
    regions = [kept.get(k, np.array([proto[k]], dtype=np.int64)) for k in range(N)]
    if not brute_force_valid(graph, regions, tws, limit):
        raise InvalidInputError("prototype/fixed regions: not every grasp holds before growing")
    for k in ranks:
        if k in kept:
            continue
        queue, seen = deque([(int(proto[k]), 0)]), {int(proto[k])}
        while queue:
            v, d = queue.popleft()
            if depth is not None and d >= depth:
                continue
            for u in graph.neighbours[v]:
                u = int(u)
                if u in seen:
                    continue
                seen.add(u)
                new = [*regions[:k], np.array([u], dtype=np.int64), *regions[k + 1 :]]
                if brute_force_valid(graph, new, tws, limit):  # the new combinations only
                    regions = [*regions[:k], np.append(regions[k], u), *regions[k + 1 :]]
                    queue.append((u, d + 1))
    return regions


def random_prototype(
    graph: ContactGraph, n: int = 7, rng: RNG = 0, tries: int = 10_000
) -> NDArray:
    """``n`` random vertices whose frictionless contacts are in form closure."""
    rng = np.random.default_rng(rng)
    for _ in range(tries):
        idx = rng.choice(len(graph.points), n, replace=False)
        try:
            prototype_gws(graph, idx)
        except InvalidInputError:
            continue
        return idx
    raise InvalidInputError(f"contacts: no {n}-contact form-closure grasp in {tries} draws")


def brute_force_valid(
    graph: ContactGraph, regions: Sequence[ArrayLike], tws: ArrayLike | float, limit: int = 200_000
) -> bool:
    """Whether every grasp with one point per region contains the TWS in its GWS (each
    combination's hull checked directly; at most ``limit`` combinations)."""
    T, rho = _tws_points(tws)
    regs = [np.asarray(r, dtype=np.int64) for r in regions]
    count = int(np.prod([len(r) for r in regs]))
    if count > limit:
        raise InvalidInputError(f"regions: {count} combinations exceed the limit {limit}")
    for combo in itertools.product(*regs):
        try:
            hull = ConvexHull(graph.wrenches[list(combo)])
        except QhullError:
            return False
        a, c = hull.equations[:, :6], hull.equations[:, 6]
        if np.any(T @ a.T + c + rho > 1e-12):
            return False
    return True


def _extreme_rows(W: NDArray) -> NDArray:
    """Indices of the rows of ``W`` that are not convex combinations of the other rows
    (one feasibility LP each): the vertices of their hull, at any affine dimension."""
    keep = []
    for a in range(len(W)):
        others = np.delete(W, a, axis=0)
        if len(others):
            A_eq = np.vstack([others.T, np.ones(len(others))])
            lp = solve_lp(np.zeros(len(others)), A_eq=A_eq, b_eq=np.append(W[a], 1.0))
            if lp.status == "optimal":
                continue
        keep.append(a)
    return np.array(keep, dtype=np.int64)


def _combinations(sets: Sequence[NDArray]) -> Iterator[NDArray]:
    """Every choice of one index per set, as ``(k, len(sets))`` blocks of at most _BLOCK."""
    sizes = [len(s) for s in sets]
    total = int(np.prod(sizes))
    for start in range(0, total, _BLOCK):
        flat = np.arange(start, min(total, start + _BLOCK))
        yield np.stack([s[i] for s, i in zip(sets, np.unravel_index(flat, sizes), strict=True)], 1)


def exact_ews(
    graph: ContactGraph, regions: Sequence[ArrayLike], limit: int = EXACT_EWS_LIMIT
) -> tuple[NDArray, NDArray]:
    """The exact EWS of eq. 4, the intersection of the GWS of every grasp with one point
    per region, as ``{w : normals w <= offsets}`` (unit normals; redundant rows kept).

    With frictionless contacts each grasp's GWS is the 6-simplex of its seven wrenches, and
    ``x`` lies in it when its barycentric coordinates ``D_j(x) / D`` are non-negative: ``D``
    the determinant of the homogeneous wrenches ``(w_k, 1)``, ``D_j(x)`` the same with column
    ``j`` replaced by ``(x, 1)``. Both are affine in each other column, so where ``D`` keeps
    its sign and the origin is strictly inside at every combination of the regions' extreme
    wrenches (checked), the conditions hold over the product of the regions' hulls as soon
    as they hold at those combinations. The EWS is therefore the intersection of the
    half-spaces through every six extreme wrenches of six regions, on the origin's side:
    ``sum_i prod_{j != i} |V_j|`` of them (``V_j`` the extreme wrenches of region ``j``)
    instead of a hull per combination.
    """
    W = graph.wrenches
    regs = [np.asarray(r, dtype=np.int64) for r in regions]
    if len(regs) != W.shape[1] + 1 or any(r.size == 0 for r in regs):
        raise InvalidInputError(f"regions: give {W.shape[1] + 1} non-empty regions")
    V = [r[_extreme_rows(W[r])] for r in regs]
    sizes = np.array([len(v) for v in V], dtype=float)
    count = float(np.sum(np.prod(sizes) / sizes))
    if count > limit:
        raise InvalidInputError(f"regions: {count:.3g} half-spaces exceed the limit {limit}")
    sign = None
    for combo in _combinations(V):  # D's sign and the origin's barycentric coordinates
        H = np.concatenate([W[combo], np.ones((*combo.shape, 1))], axis=2)
        D = np.linalg.det(H)
        s = np.sign(D)
        if sign is None:
            sign = s[0]
        if np.any(s != sign) or np.any(np.abs(D) < 1e-14):
            raise InvalidInputError("regions: some grasps' wrenches do not span R^6 alike")
        e7 = np.zeros((len(combo), 7, 1))
        e7[:, 6] = 1.0
        lam = np.linalg.solve(np.swapaxes(H, 1, 2), e7)[..., 0]
        if np.any(lam <= 1e-12):
            raise InvalidInputError("regions: the origin is not inside every grasp's GWS")
    rows = []
    for i in range(len(V)):
        for combo in _combinations(V[:i] + V[i + 1 :]):
            rows.append(np.linalg.solve(W[combo], np.ones((len(combo), 6, 1)))[..., 0])
    n = np.unique(np.vstack(rows), axis=0)  # n.w = 1 through the six wrenches
    norm = np.linalg.norm(n, axis=1)
    return n / norm[:, None], 1.0 / norm
