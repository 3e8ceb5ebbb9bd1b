"""Does friction hold the object where it is? The exact Coulomb test of the pads' pressure
distributions (:func:`friction_holds`), with cheap certificates first (see
:mod:`wrenchspace.closing`, step 2)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..geometry import cross
from ..patch import (
    ContactPatch,
    Pressed,
)

#: Friction cells per pad side in :func:`friction_holds`.
FRICTION_CELLS = 5


def friction_holds(
    patches: tuple[ContactPatch, ...] | list[ContactPatch],
    mu: float,
    reference: ArrayLike,
    wrench: ArrayLike | None = None,
    *,
    quick: bool = True,
) -> bool:
    """Whether the pads' Coulomb friction can balance their net normal pressure wrench.

    Each patch triangle ``t`` can carry a friction force ``|u_t| <= mu f_N,t`` in its plane
    at its pressure centroid; the question is whether ``-w_N`` (plus ``-wrench``, an
    external wrench about ``reference``, if given) lies in the Minkowski sum of those
    discs' wrenches. Triangles are grouped into :data:`FRICTION_CELLS` x
    :data:`FRICTION_CELLS` cells per patch over its extent; within a cell the friction is
    one shared direction in the cell's mean tangent plane, projected onto each triangle's
    plane and split in proportion to the normal forces, which is inside the exact set
    (so the answer errs only towards "does not hold"). The second-order cone program
    ``min t`` over ``||M u + w|| <= t``, ``||u_c|| <= mu F_c`` is solved by Clarabel
    (:mod:`wrenchspace.solvers`); the object is held when ``t <= 1e-4 ||w||``.

    Args:
        patches: the pads' patches (object frame).
        mu: friction coefficient.
        reference: ``(3,)`` the point torques are taken about, object frame.
        wrench: ``(6,)`` an external wrench on the object about ``reference``.
        quick: try cheap certificates before the cone program (a direction in which
            the wrench exceeds the set's support: no; a reweighted least-squares
            friction inside every disc that balances it: yes; :func:`reweighted`);
            ``False``: the cone program only.

    Raises:
        SolverError: the cone program failed.
    """
    mu = _validate.friction("mu", mu)
    ref = np.asarray(reference, dtype=float)
    patches = list(patches)
    points = np.concatenate([pt.points for pt in patches]) - ref
    group = np.repeat(np.arange(len(patches)), [pt.n_triangles for pt in patches])
    uv = np.concatenate([pt.local_points[:, :2] for pt in patches])
    extra = None if wrench is None else _validate.vector("wrench", wrench, 6)
    return holds(
        points,
        np.concatenate([pt.normals for pt in patches]),
        np.concatenate([pt.forces for pt in patches]),
        group,
        uv,
        mu,
        extra,
        length=max(max(pt.radius for pt in patches), 1e-6),
        scale=sum(pt.force for pt in patches),
        quick=quick,
    )


def holds(points, normals, forces, group, uv, mu, extra, length, scale, quick=True) -> bool:
    """:func:`friction_holds` on arrays: per triangle its point (about the reference),
    inward normal, normal force, patch (``group``) and 2D coordinates ``uv`` in its
    patch's plane (for the cells)."""
    n, f = normals, forces
    total = np.concatenate([f @ n, f @ cross(points, n)])
    if extra is not None:
        total = total + extra
    S = np.concatenate([np.ones(3), np.full(3, 1.0 / length)])  # torques / length
    w = S * total
    if np.linalg.norm(w) <= 1e-9 * max(scale, 1e-12):
        return True
    if quick:  # the exact set's support along -w, before any cells: not held if below
        d = -S * w  # the direction -w of the scaled space, in raw wrench coordinates
        u = d[:3] + cross(np.broadcast_to(d[3:], points.shape), points)
        u -= np.einsum("mi,mi->m", u, n)[:, None] * n  # P_t (d_f + d_tau x p_t)
        if w @ w > 1.0001 * mu * float(f @ np.sqrt(np.einsum("mi,mi->m", u, u))):
            return False
    M, cap, _ = cell_maps(points, n, f, group, uv, mu)
    M = S[:, None] * M  # (6, 2 C)
    if quick:
        verdict = reweighted(M, cap, w)
        if verdict is not None:
            return verdict
    return _cone_holds(M, cap, w)


def _cone_holds(M: NDArray, cap: NDArray, w: NDArray) -> bool:
    """:func:`holds`' decision by the cone program, in its scaled space (``M``: the cells'
    maps, ``cap``: their capacities, ``w``: the scaled load)."""
    from ..solvers import QPProblem, SecondOrderCone, solve_qp

    # The cone program: min t over ||M u + w|| <= t and one cone (cap_c, u_c) per cell,
    # as one block of cones; t is the distance itself, so the solver's gap tolerance
    # bounds it directly (a squared objective would blur distances below its square root).
    nv, n_cells = M.shape[1], len(cap)
    C = np.zeros((7 + 3 * n_cells, nv + 1))
    C[0, nv], C[1:7, :nv] = 1.0, M
    rows = 7 + 3 * np.arange(n_cells)
    C[rows + 1, 2 * np.arange(n_cells)] = 1.0
    C[rows + 2, 2 * np.arange(n_cells) + 1] = 1.0
    d = np.zeros(7 + 3 * n_cells)
    d[1:7], d[rows] = w, cap
    q = np.zeros(nv + 1)
    q[nv] = 1.0
    prob = QPProblem(
        P=np.zeros((nv + 1, nv + 1)),
        q=q,
        F=np.zeros((0, nv + 1)),
        h=np.zeros(0),
        E=np.zeros((0, nv + 1)),
        e=np.zeros(0),
        cones=(SecondOrderCone(C, d, (7,) + (3,) * n_cells),),
    )
    sol = solve_qp(prob, solver="clarabel")
    residual = float(np.linalg.norm(M @ sol.x[:nv] + w))
    return residual <= 1e-4 * float(np.linalg.norm(w))


#: Reweighting rounds of :func:`reweighted` before the cone program decides.
REWEIGHT_ROUNDS = 30


def reweighted(M: NDArray, cap: NDArray, w: NDArray) -> bool | None:
    """Cheap certificates for :func:`friction_holds` in its scaled space: ``True`` with a
    friction ``u`` inside every cell's disc ``||u_c|| <= cap_c`` that balances ``w``
    (``||M u + w|| <= 1e-6 ||w||``), ``False`` with a direction ``d`` along which ``-w``
    lies beyond the set's support ``h(d) = sum_c cap_c ||M_c^T d||``, ``None`` when
    neither is found.

    The frictions tried are weighted least squares, ``u = -D M^T (M D M^T)^-1 w``: first
    with ``D_c = cap_c^2`` (the capacity-weighted one), then reweighted towards the
    minimax friction ``min_u max_c ||u_c|| / cap_c`` by ``D_c <- D_c cap_c / ||u_c||``
    (a cell that carries nothing gains at most a thousandfold a round)
    (at that optimum every loaded cell carries ``u_c = -D_c M_c^T lam`` at one common
    ratio, so ``D_c`` is proportional to ``cap_c / ||M_c^T lam||``: a fixed point of the
    update; Lawson's iteration for minimax fits, C. L. Lawson, PhD thesis, UCLA, 1961),
    for :data:`REWEIGHT_ROUNDS` rounds; each round's multiplier ``-lam`` is the
    direction tried. The first round's directions (``-w`` and ``-lam``) count when the
    load exceeds the support by more than 1e-4 of it, the later ones when ``-w`` lies
    more than ``1e-4 ||w||`` from the set, the cone program's own tolerance, so that
    either answer is one the cone program would give."""
    D = np.repeat(cap * cap, 2)
    norm_w = float(np.sqrt(w @ w))
    for it in range(REWEIGHT_ROUNDS + 1):
        lam = np.linalg.lstsq((M * D) @ M.T, w, rcond=1e-12)[0]
        for d in (-w, -lam) if it == 0 else (-lam,):
            proj = (d @ M).reshape(-1, 2)
            support = float(cap @ np.sqrt(np.einsum("ci,ci->c", proj, proj)))
            if it == 0 and -d @ w > 1.0001 * support:
                return False
            if it > 0 and -d @ w - support > 1e-4 * norm_w * float(np.sqrt(d @ d)):
                return False
        u = -(D * (lam @ M))
        uu = u.reshape(-1, 2)
        load = np.sqrt(np.einsum("ci,ci->c", uu, uu))
        if np.linalg.norm(M @ u + w) > 1e-6 * norm_w:
            return None  # the weighted friction does not balance w: leave it to the program
        if np.all(load <= cap * (1.0 + 1e-9)):
            return True
        ratio = np.repeat(load / cap, 2)
        D = D / np.maximum(ratio, 1e-3 * float(ratio.max()))
        D = D / float(D.max())
    return None


def pressed_holds(p: Pressed, mu: float) -> bool:
    """:func:`friction_holds` of the pressed pads (hand frame, about its origin)."""
    return pressed_holds_many([p], [mu])[0]


def pressed_holds_many(pressed: Sequence[Pressed], mus: Sequence[float]) -> list[bool]:
    """:func:`pressed_holds` of several pressed states (each with its friction
    coefficient), the same verdicts: the loads and the support test of all of them in one
    pass, then the cells of those it leaves open in one pass (:func:`cell_maps`); the
    reweighted certificates and, where they decide nothing, the cone program per state.
    Each state's lengths, loads and cells are computed as :func:`holds` does for it alone,
    so only a load within rounding of the support test's bound could be answered
    otherwise."""
    n = len(pressed)
    out = [True] * n
    if not n:
        return out
    counts = np.array([len(p.forces) for p in pressed])
    of = np.repeat(np.arange(n), counts)
    P = np.concatenate([p.points for p in pressed])
    N = np.concatenate([p.normals for p in pressed])
    f = np.concatenate([p.forces for p in pressed])
    jaw = np.concatenate([p.jaw for p in pressed])
    mu = np.asarray(mus, dtype=float)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    # the torque scale: half the pads' radius about their points' mean
    mean = np.stack([p.points.mean(axis=0) for p in pressed])
    radius = np.maximum.reduceat(np.linalg.norm(P - mean[of], axis=1), starts)
    S = np.ones((n, 6))
    S[:, 3:] = (1.0 / np.maximum(0.5 * radius, 1e-6))[:, None]
    w = S * np.stack([p.wrench for p in pressed])
    scale = np.array([2.0 * p.force for p in pressed])
    ww = np.einsum("ni,ni->n", w, w)
    moving = np.sqrt(ww) > 1e-9 * np.maximum(scale, 1e-12)
    # the exact set's support along -w (holds' quick test), all states at once
    d = (-S * w)[of]
    u = d[:, :3] + cross(d[:, 3:], P)
    u -= np.einsum("mi,mi->m", u, N)[:, None] * N
    support = mu * np.bincount(of, weights=f * np.sqrt(np.einsum("mi,mi->m", u, u)), minlength=n)
    below = moving & (ww > 1.0001 * support)
    for k in np.flatnonzero(below):
        out[k] = False
    open_ = np.flatnonzero(moving & ~below)
    if not len(open_):
        return out
    rank = np.full(n, -1)
    rank[open_] = np.arange(len(open_))
    sel = rank[of] >= 0
    group = 2 * rank[of[sel]] + jaw[sel]
    Ps = np.compress(sel, P, axis=0)
    M, cap, cell_group = cell_maps(
        Ps, np.compress(sel, N, axis=0), f[sel], group, Ps[:, 1:], np.repeat(mu[open_], 2)
    )
    bounds = np.searchsorted(cell_group // 2, np.arange(len(open_) + 1))
    for r, k in enumerate(open_):
        a, b = bounds[r], bounds[r + 1]
        Mk, capk = S[k][:, None] * M[:, 2 * a : 2 * b], cap[a:b]
        verdict = reweighted(Mk, capk, w[k])
        out[k] = _cone_holds(Mk, capk, w[k]) if verdict is None else verdict
    return out


def cell_maps(
    p: NDArray, n: NDArray, f: NDArray, group: NDArray, uv: NDArray, mu: float | NDArray
) -> tuple[NDArray, NDArray, NDArray]:
    """``M`` (``(6, 2 C)``) mapping each cell's tangential force (2 coordinates in its
    mean tangent plane) to the wrench of its triangles, each cell's capacity
    ``mu F_c`` (``mu`` one coefficient or one per group) and its group; cells are
    :data:`FRICTION_CELLS` squared per group over its ``uv`` extent, in increasing order
    of group."""
    g = FRICTION_CELLS
    groups = int(group.max()) + 1
    order = np.argsort(group, kind="stable")
    first = np.flatnonzero(np.diff(group[order], prepend=-1))
    lo = np.zeros((groups, 2))
    hi = np.zeros((groups, 2))
    present = group[order][first]
    lo[present] = np.minimum.reduceat(uv[order], first, axis=0)
    hi[present] = np.maximum.reduceat(uv[order], first, axis=0)
    lo, hi = lo[group], hi[group]
    cell_uv = np.minimum((g * (uv - lo) / np.maximum(hi - lo, 1e-12)).astype(int), g - 1)
    cell = (group * g + cell_uv[:, 0]) * g + cell_uv[:, 1]
    used, cell = np.unique(cell, return_inverse=True)
    C = len(used)
    Fc = np.bincount(cell, weights=f, minlength=C)

    def sums(values: NDArray) -> NDArray:
        """``(C, k)``: the per-cell sums of ``values`` (``(m, k)``), one bincount for all
        columns (each bin adds its triangles in their order, as one bincount per column)."""
        k = values.shape[1]
        at = (cell[:, None] * k + np.arange(k)).ravel()
        return np.bincount(at, weights=values.ravel(), minlength=C * k).reshape(C, k)

    nbar = sums(f[:, None] * n)
    nbar = nbar / np.sqrt(np.einsum("ci,ci->c", nbar, nbar))[:, None]
    helper = np.where(np.abs(nbar[:, :1]) < 0.9, np.eye(3)[0], np.eye(3)[1])
    b1 = cross(nbar, helper)
    b1 /= np.sqrt(np.einsum("ci,ci->c", b1, b1))[:, None]
    b2 = cross(nbar, b1)
    share = (f / Fc[cell])[:, None]
    M = np.zeros((6, 2 * C))
    for k, b in enumerate((b1, b2)):
        bt = b[cell]  # the cell's tangent direction at each triangle
        pb = share * (bt - np.einsum("mi,mi->m", n, bt)[:, None] * n)  # share * P_t b
        M[:, k::2] = sums(np.hstack([pb, cross(p, pb)])).T
    cell_group = used // (g * g)
    mu_c = mu if np.ndim(mu) == 0 else np.asarray(mu)[cell_group]
    return M, mu_c * Fc, cell_group
