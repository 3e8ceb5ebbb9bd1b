"""Contact wrench sets: the one object every contact model produces.

A :class:`WrenchSet` is a convex set of 6D wrenches ``[f; tau]`` that a contact can apply
to the object, expressed in the contact frame (z along the inward normal). It has two
views, and each metric takes the one it needs (DESIGN.md, "The one idea"):

- **H-view** (constraints): variables ``x`` (``n``) with ``F x <= h``, ``E x = e``, second
  order cones ``C_j x + d_j in Q`` (``Q = {s | ||s[1:]|| <= s[0]}``) and the wrench basis
  ``W`` (``6 x n``) with ``w = W x``. QPs and LPs use this view.
- **V-view** (generators): ``generators`` (``k x 6``), wrenches at *unit load* (unit normal
  force for point contacts: their normal component is 1). With ``0 <= load <= max_force``
  the set is ``conv({0} U max_force * generators)``; a contact whose load is fixed at
  ``max_force`` (``fixed_load``, e.g. the maximum-force ellipsoid of an area contact) is
  ``conv(max_force * generators)``. Hull metrics use this view.

For polyhedral models the two views describe the same polytope. For exact (conic)
models the H-view is exact and the V-view is the model's inner linearisation, whose
worst-case relative shortfall is ``error``: ``(1 - error) S ⊆ conv(V) ⊆ S``. For outer
(circumscribed) linearisations ``S ⊆ conv(V) = H ⊆ (1 + error) S``.

A :class:`Contact` places a contact model at a frame on the object.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from ..errors import InvalidInputError
from ..geometry import contact_frame
from ..solvers import SecondOrderCone, constraint_violation
from ..tolerances import tol

__all__ = [
    "Contact",
    "ContactModel",
    "Linearisation",
    "SecondOrderCone",
    "Section",
    "WrenchSet",
    "basis",
    "check_bounded",
    "polyhedral_cone",
]

#: How a wrench set's H-view relates to the model's exact set.
Linearisation = str  # "inner" | "outer" | "exact"


@dataclass(frozen=True, eq=False)
class WrenchSet:
    """A convex contact wrench set in the contact frame, with its H- and V-views.

    Attributes:
        W: ``(6, n)`` wrench basis, ``w_C = W x``.
        F, h: ``(r, n)`` and ``(r,)``: inequalities ``F x <= h``.
        E, e: ``(q, n)`` and ``(q,)``: equalities ``E x = e``.
        cones: second-order cone constraints on ``x`` (empty for polyhedral sets).
        generators: ``(k, 6)`` V-view wrenches at unit load.
        max_force: the largest load (normal force of a point contact), newtons.
        linearisation: ``"inner"``, ``"outer"`` or ``"exact"`` (see the module docstring).
        error: relative linearisation error of the V-view (0 when exact).
        variables: names of the components of ``x``.
        fixed_load: the load is ``max_force`` itself rather than anything up to it, so the
            V-view set does not contain 0.
        hull_generators: a smaller inner V-view for the metrics that hull or combine
            generators (Ferrari–Canny, volume, task scale), where ``generators`` is large
            (an outer 6D polytope has thousands of vertices; their Minkowski sum over two
            jaws, millions): points of the set at unit load, whose hull is inside it.
            ``None``: ``generators`` themselves (:attr:`metric_generators`).
    """

    W: NDArray
    F: NDArray
    h: NDArray
    E: NDArray
    e: NDArray
    cones: tuple[SecondOrderCone, ...]
    generators: NDArray
    max_force: float
    linearisation: Linearisation
    error: float
    variables: tuple[str, ...] = field(default=())
    fixed_load: bool = False
    hull_generators: NDArray | None = None

    @property
    def metric_generators(self) -> NDArray:
        """The V-view the hull metrics use: ``hull_generators`` if given, else
        ``generators``."""
        return self.generators if self.hull_generators is None else self.hull_generators

    @property
    def n_vars(self) -> int:
        """Number of H-view variables."""
        return self.W.shape[1]

    @property
    def is_conic(self) -> bool:
        """Whether the H-view has second-order cone constraints."""
        return bool(self.cones)

    def vertices(self) -> NDArray:
        """Points whose hull is the V-view set: ``max_force * generators``, and 0 unless the
        load is fixed."""
        if self.fixed_load:
            return self.max_force * self.generators
        return np.vstack([np.zeros((1, 6)), self.max_force * self.generators])

    def violation(self, x: ArrayLike) -> float:
        """Largest violation of the H-view constraints by the variables ``x`` (0 if feasible)."""
        return constraint_violation(
            np.asarray(x, dtype=float), self.F, self.h, self.E, self.e, self.cones
        )


@runtime_checkable
class ContactModel(Protocol):
    """What every contact model offers: its wrench set in the contact frame."""

    @property
    def max_force(self) -> float:
        """The largest normal force the contact can apply, newtons."""
        ...

    def wrench_set(self) -> WrenchSet:
        """The contact wrench set in the contact frame."""
        ...

    def exact(self) -> ContactModel:
        """The same model with its exact (conic) constraints; polyhedral models return self."""
        ...


@dataclass(frozen=True, eq=False)
class Contact:
    """A contact model placed on the object.

    Attributes:
        model: the contact model.
        R_OC: ``(3, 3)`` rotation of the contact frame in the object frame; its third
            column is the inward normal.
        p_OC: ``(3,)`` contact point in the object frame, metres.
    """

    model: ContactModel
    R_OC: NDArray
    p_OC: NDArray

    @classmethod
    def at(
        cls,
        model: ContactModel,
        position: ArrayLike,
        normal: ArrayLike,
        tangent: ArrayLike | None = None,
    ) -> Contact:
        """Place ``model`` at ``position`` with inward ``normal`` (normalised here).

        ``tangent`` fixes the direction of the frame's x axis (the first cone edge); without
        it :func:`~wrenchspace.geometry.contact_frame` makes a deterministic choice.
        """
        R, p = contact_frame(position, normal, tangent)
        return cls(model, R, p)

    @property
    def position(self) -> NDArray:
        """Contact point in the object frame."""
        return self.p_OC

    @property
    def normal(self) -> NDArray:
        """Unit inward normal in the object frame."""
        return self.R_OC[:, 2]

    @cached_property
    def wrench_set(self) -> WrenchSet:
        """The model's wrench set (contact frame), computed once."""
        return self.model.wrench_set()

    def with_model(self, model: ContactModel) -> Contact:
        """The same frame with another model."""
        return Contact(model, self.R_OC, self.p_OC)


# ----------------------------------------------------------- polyhedral cone sections


@dataclass(frozen=True, eq=False)
class Section:
    """A bounded polytope in normalised tangential coordinates ``u`` at unit load.

    For a point contact, ``u`` are the tangential wrench components divided by their
    exact limits at unit normal force (``fx/mu, fy/mu`` and, for soft contacts,
    ``tz/gamma``), so the exact section is the unit ball. Both representations are kept:

    Attributes:
        vertices: ``(k, d)`` vertices.
        A: ``(r, d)`` unit facet normals and ``b`` (``(r,)``) offsets: ``A u <= b``.
    """

    vertices: NDArray
    A: NDArray
    b: NDArray

    @classmethod
    def from_vertices(cls, U: ArrayLike) -> Section:
        """Hull of the points ``U`` (``(k, d)``, ``d >= 2``); facets from Qhull."""
        U = np.asarray(U, dtype=float)
        hull = ConvexHull(U)
        eq = hull.equations  # a.u + c <= 0 inside, with |a| = 1
        # Triangulated facets repeat coplanar planes: keep each plane once.
        _, keep = np.unique(np.round(eq, 12), axis=0, return_index=True)
        eq = eq[np.sort(keep)]
        return cls(U[np.sort(hull.vertices)], eq[:, :-1], -eq[:, -1])

    @classmethod
    def from_halfspaces(cls, A: ArrayLike, b: ArrayLike) -> Section:
        """Intersection of ``A u <= b`` (``b > 0``, so the origin is interior)."""
        A = np.asarray(A, dtype=float)
        b = np.asarray(b, dtype=float)
        norms = np.linalg.norm(A, axis=1)
        A, b = A / norms[:, None], b / norms
        try:
            hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), np.zeros(A.shape[1]))
        except QhullError as exc:  # pragma: no cover - guarded by callers' checks
            raise InvalidInputError(f"halfspaces: do not bound a polytope ({exc})") from exc
        V = hs.intersections
        if not np.all(np.isfinite(V)):
            raise InvalidInputError("halfspaces: do not bound a polytope")
        _, keep = np.unique(np.round(V, 10), axis=0, return_index=True)
        V = V[keep]
        if V.shape[1] == 2:  # in angle order from +x, so the first edge lies along +x
            angle = np.mod(np.arctan2(V[:, 1], V[:, 0]) + 1e-12, 2 * np.pi)
            V = V[np.argsort(angle)]
        return cls(V, A, b)

    @property
    def inradius(self) -> float:
        """Radius of the largest origin-centred ball inside."""
        return float(np.min(self.b))

    @property
    def circumradius(self) -> float:
        """Radius of the smallest origin-centred ball containing the polytope."""
        return float(np.max(np.linalg.norm(self.vertices, axis=1)))


def polyhedral_cone(
    section: Section,
    *,
    W: NDArray,
    normal_index: int,
    tangent_indices: tuple[int, ...],
    scales: ArrayLike,
    max_force: float,
    linearisation: Linearisation,
    variables: tuple[str, ...],
) -> WrenchSet:
    """The wrench set of a point contact whose section at unit normal force is ``section``.

    With ``x[tangent_indices] = f_n * scales * u`` and ``f_n = x[normal_index]``, the
    section's facets ``a.u <= b`` become the homogeneous rows
    ``sum_j a_j x[t_j] / scales_j - b f_n <= 0``, completed by ``0 <= f_n <= max_force``.
    The generators are ``W x_k`` with ``f_n = 1`` and ``u`` at each vertex.
    """
    scales = np.asarray(scales, dtype=float)
    n = W.shape[1]
    rows = np.zeros((len(section.b), n))
    rows[:, list(tangent_indices)] = section.A / scales
    rows[:, normal_index] = -section.b
    bounds = np.zeros((2, n))
    bounds[0, normal_index] = -1.0
    bounds[1, normal_index] = 1.0
    F = np.vstack([rows, bounds])
    h = np.concatenate([np.zeros(len(section.b)), [0.0, max_force]])
    X = np.zeros((len(section.vertices), n))
    X[:, normal_index] = 1.0
    X[:, list(tangent_indices)] = section.vertices * scales
    error = 1.0 - section.inradius if linearisation == "inner" else section.circumradius - 1.0
    return WrenchSet(
        W=W,
        F=F,
        h=h,
        E=np.zeros((0, n)),
        e=np.zeros(0),
        cones=(),
        generators=X @ W.T,
        max_force=max_force,
        linearisation=linearisation,
        error=max(float(error), 0.0),
        variables=variables,
    )


def basis(*axes: int) -> NDArray:
    """The ``6 x len(axes)`` selection basis of the given wrench components."""
    return np.eye(6)[:, list(axes)]


def check_bounded(normals: NDArray, name: str) -> None:
    """Raise unless the directions positively span their space (a bounded section)."""
    try:
        hull = ConvexHull(normals)
    except QhullError:
        raise InvalidInputError(f"{name}: too few to bound the friction set") from None
    if not np.all(hull.equations[:, -1] < -tol.hull):
        raise InvalidInputError(f"{name}: too few to bound the friction set")
