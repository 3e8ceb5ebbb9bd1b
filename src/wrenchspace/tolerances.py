"""Numerical tolerances, kept in one place (as ``trimesh.constants.tol`` does).

Change them for a whole session with :func:`dataclasses.replace` on :data:`tol` and pass
the result where a function takes ``tolerances=``; nothing in the library hard-codes a
tolerance literal.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Tolerances", "tol"]


@dataclass(frozen=True)
class Tolerances:
    """Tolerances used across wrenchspace.

    Attributes:
        zero: magnitudes below this are treated as zero (normals, tangents, wrenches).
        resistance: a grasp resists ``w`` when the optimal QP residual
            ``||G x + w||^2`` is at most ``resistance * ||w||^2`` (a relative residual
            norm of ``sqrt(resistance)``), or at most ``resistance_abs`` in absolute terms.
        resistance_abs: absolute floor of the residual test, in N^2 (for ``w`` near 0).
        feasibility: largest constraint violation accepted in a solver's answer before it
            is reported as a :class:`~wrenchspace.errors.SolverError`, relative to the
            largest bound (maximum force) of the problem.
        hull: facet offsets (distances of the origin to hull facets) at or below this are
            "on the boundary": the origin is not strictly inside.
        rank: relative singular-value threshold for the rank of a grasp map.
        closure_margin: smallest LP margin that counts as force closure (relative).
        conic_gap: relative and absolute gap tolerance given to the conic solver.
    """

    zero: float = 1e-12
    resistance: float = 1e-8
    resistance_abs: float = 1e-18
    feasibility: float = 1e-6
    hull: float = 1e-10
    rank: float = 1e-9
    closure_margin: float = 1e-9
    conic_gap: float = 1e-10


tol = Tolerances()
