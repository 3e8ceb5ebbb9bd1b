"""Grasp caliber and intensity (Singh & Ambike 2015, eqs. 11-12)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import null_space

from .. import _validate
from ..errors import InvalidInputError
from ..grasps import ContactGrasp, as_grasp
from .base import GraspLike, Result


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
