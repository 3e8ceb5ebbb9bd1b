"""From contact wrench sets to the grasp: grasp map, stacked constraints, the GWS.

- :func:`grasp_map`: ``G = [X_1 W_1, ..., X_n W_n]`` (``6 x sum n_i``) with ``X_i`` the
  wrench transform (:func:`wrenchspace.geometry.wrench_transform`) of contact ``i``'s frame
  relative to the reference point (the COM), so ``w_O = G x`` is the total wrench on the
  object about the reference point (Murray, Li & Sastry 1994, sec. 5.2; Singh & Ambike
  2015, eq. 1 with ``-w = G f_C``).
- :func:`stack_constraints`: the contacts' H-views side by side (block diagonal).
- The grasp wrench space from the V-views, torques multiplied by ``torque_scale`` (1/m):

  - :func:`gws_union` (L1): ``conv(U_i V_i)`` with unit-normal-force generators, i.e. the
    sum of the normal forces is at most 1 (Ferrari & Canny 1992, ``W_L1``);
  - :func:`gws_minkowski` (L-infinity): ``sum_i conv({0} U max_force_i V_i)``, each contact's
    normal force independently in ``[0, max_force_i]`` (Ferrari & Canny's ``W_Linf``,
    here with the contacts free to push less than their maximum).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import block_diag
from scipy.spatial import ConvexHull, QhullError

from .contacts.base import Contact, WrenchSet
from .errors import InvalidInputError
from .geometry import wrench_transform
from .solvers import DENSE_QP_LIMIT, SecondOrderCone
from .tolerances import tol

__all__ = [
    "MAX_MINKOWSKI_POINTS",
    "StackedConstraints",
    "contact_generators",
    "contact_transforms",
    "default_torque_scale",
    "grasp_map",
    "gws_hull",
    "gws_minkowski",
    "gws_union",
    "hull_vertices",
    "scale_torques",
    "stack_constraints",
]


def contact_transforms(contacts: Sequence[Contact], reference: ArrayLike) -> NDArray:
    """``(n, 6, 6)`` wrench transforms from each contact frame to the reference point."""
    R = np.stack([c.R_OC for c in contacts])
    p = np.stack([c.p_OC for c in contacts]) - np.asarray(reference, dtype=float)
    return wrench_transform(R, p)


def grasp_map(contacts: Sequence[Contact], reference: ArrayLike = (0.0, 0.0, 0.0)) -> NDArray:
    """The grasp map ``G`` (``6 x sum n_i``) about ``reference`` (object frame axes)."""
    X = contact_transforms(contacts, reference)
    return np.hstack([X[i] @ c.wrench_set.W for i, c in enumerate(contacts)])


@dataclass(frozen=True, eq=False)
class StackedConstraints:
    """All contacts' H-view constraints on the stacked variables ``x = (x_1, ..., x_n)``.

    Attributes:
        F, h, E, e: block-diagonal ``F x <= h`` and ``E x = e``.
        cones: second-order cones over the stacked variables.
        slices: the variables of each contact.
    """

    F: NDArray
    h: NDArray
    E: NDArray
    e: NDArray
    cones: tuple[SecondOrderCone, ...]
    slices: tuple[slice, ...]


def stack_constraints(sets: Sequence[WrenchSet]) -> StackedConstraints:
    """Place each wrench set's H-view on its own block of the stacked variables."""
    sizes = [s.n_vars for s in sets]
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    n = int(offsets[-1])
    # Many contacts (REACH: one per triangle): sparse blocks, or the block diagonal alone
    # takes gigabytes (2 x 2,440 triangle contacts: 26 GB dense).
    large = n > DENSE_QP_LIMIT
    cones = []
    for s, start in zip(sets, offsets[:-1], strict=True):
        for cone in s.cones:
            if large and not sp.issparse(cone.C):
                cone = SecondOrderCone(sp.csr_matrix(cone.C), cone.d, cone.sizes)
            cones.append(cone.padded(int(start), int(n - start - s.n_vars)))
    if large:
        F = sp.block_diag([s.F for s in sets], format="csr")
        E = sp.block_diag([s.E for s in sets], format="csr")
    else:
        F = block_diag(*[s.F for s in sets])
        E = block_diag(*[s.E for s in sets]) if any(s.E.size for s in sets) else np.zeros((0, n))
    return StackedConstraints(
        F=F,
        h=np.concatenate([s.h for s in sets]),
        E=E,
        e=np.concatenate([s.e for s in sets]),
        cones=tuple(cones),
        slices=tuple(slice(int(a), int(b)) for a, b in pairwise(offsets)),
    )


def default_torque_scale(contacts: Sequence[Contact], reference: ArrayLike) -> float:
    """``1 / max_i ||p_i - reference||`` (1/m); 1 when every contact is at the reference."""
    p = np.stack([c.p_OC for c in contacts]) - np.asarray(reference, dtype=float)
    r = float(np.max(np.linalg.norm(p, axis=1)))
    return 1.0 / r if r > tol.zero else 1.0


def scale_torques(w: ArrayLike, torque_scale: float) -> NDArray:
    """Wrenches ``(..., 6)`` with their torques multiplied by ``torque_scale``."""
    w = np.array(w, dtype=float)
    w[..., 3:] *= torque_scale
    return w


def contact_generators(
    contacts: Sequence[Contact],
    reference: ArrayLike,
    torque_scale: float = 1.0,
    at_max_force: bool = False,
) -> list[NDArray]:
    """Each contact's V-view generators in the object frame, ``(k_i, 6)`` each.

    Args:
        contacts: the contacts.
        reference: point about which torques are taken (the COM).
        torque_scale: factor applied to the torques (1/m).
        at_max_force: scale each contact's generators by its ``max_force``.
    """
    X = contact_transforms(contacts, reference)
    out = []
    for Xi, c in zip(X, contacts, strict=True):
        g = c.wrench_set.metric_generators @ Xi.T
        if at_max_force:
            g = g * c.wrench_set.max_force
        out.append(scale_torques(g, torque_scale))
    return out


def gws_union(
    contacts: Sequence[Contact], reference: ArrayLike, torque_scale: float = 1.0
) -> NDArray:
    """Points whose hull is the L1 GWS: the union of unit-normal-force generators."""
    return np.vstack(contact_generators(contacts, reference, torque_scale))


def hull_vertices(points: ArrayLike) -> NDArray:
    """The vertices of the hull of ``points`` (``(k, d)``), in their affine hull.

    Points that lie in a lower-dimensional affine subspace (a single contact's set, a
    planar grasp) are hulled in that subspace, so the result is exact whatever the rank.
    """
    P = np.asarray(points, dtype=float)
    if len(P) <= 2:
        return P
    centred = P - P.mean(axis=0)
    _, s, Vt = np.linalg.svd(centred, full_matrices=False)
    rank = int(np.sum(s > tol.rank * max(s[0], tol.zero)))
    if rank == 0:
        return P[:1]
    Y = centred @ Vt[:rank].T
    if rank == 1:
        return P[[int(np.argmin(Y[:, 0])), int(np.argmax(Y[:, 0]))]]
    try:
        # Joggled: Minkowski sums are degenerate and Qhull's merging is slow on them.
        return P[ConvexHull(Y, qhull_options="QJ").vertices]
    except QhullError:  # pragma: no cover - joggling failed too: keep every point
        return P


#: The largest Minkowski sum :func:`gws_minkowski` builds (the product of the contacts'
#: generator counts, each with 0 unless its load is fixed; 6 floats a point).
MAX_MINKOWSKI_POINTS = 2_000_000


def gws_minkowski(
    contacts: Sequence[Contact], reference: ArrayLike, torque_scale: float = 1.0
) -> NDArray:
    """Vertices of the L-infinity GWS ``sum_i conv({0} U max_force_i V_i)``
    (without the ``{0}`` for contacts of fixed load).

    Summed one contact at a time, keeping only the hull vertices of each partial sum; the
    last sum is returned whole (its hull is the caller's). The size grows with the
    product of the contacts' vertex counts: prefer L1, or few generators, for many
    contacts with rich linearisations.
    """
    gens = contact_generators(contacts, reference, torque_scale, at_max_force=True)
    sizes = [len(g) + (not c.wrench_set.fixed_load) for c, g in zip(contacts, gens, strict=True)]
    digits = float(np.sum(np.log10(np.array(sizes, dtype=float))))  # of the product
    if digits > np.log10(MAX_MINKOWSKI_POINTS):
        raise InvalidInputError(
            f"norm: the L-infinity GWS of {len(sizes)} contacts with {min(sizes)} to "
            f"{max(sizes)} generators each is a Minkowski sum of up to 1e{digits:.1f} "
            f"points (more than "
            f"{MAX_MINKOWSKI_POINTS:.3g}, about {8 * 6 * MAX_MINKOWSKI_POINTS / 2**30:.1f} "
            "GiB): use norm='L1', or contacts with fewer generators"
        )
    total = np.zeros((1, 6))
    for i, (c, g) in enumerate(zip(contacts, gens, strict=True)):
        pts = g if c.wrench_set.fixed_load else np.vstack([np.zeros((1, 6)), g])
        total = (total[:, None, :] + pts[None, :, :]).reshape(-1, 6)
        if i < len(gens) - 1:
            total = hull_vertices(total)
    return total


def gws_hull(points: ArrayLike, joggle: bool = False) -> ConvexHull | None:
    """The 6D hull of GWS points, or ``None`` when they do not span 6D (a flat GWS).

    Args:
        points: ``(N, 6)`` points.
        joggle: hull the joggled input (Qhull ``QJ``) straight away. Minkowski sums are
            massively degenerate (many coplanar facets) and Qhull's facet merging can
            spend seconds on them before failing; joggled input gives simplicial facets
            whose offsets match the exact support function to the joggle size (about
            1e-6 relative, checked in the tests). Without ``joggle``, ``QJ`` is the
            fallback when the default options fail.
    """
    P = np.asarray(points, dtype=float)
    if len(P) < 7 or np.linalg.matrix_rank(P - P.mean(axis=0), tol=None) < 6:
        return None
    for options in ("QJ",) if joggle else (None, "QJ"):
        try:
            return ConvexHull(P, qhull_options=options)
        except QhullError:
            continue
    return None
