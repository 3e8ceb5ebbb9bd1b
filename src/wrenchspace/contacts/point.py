"""Point contacts: frictionless, and hard point contact with Coulomb friction.

- :class:`Frictionless`: a unilateral normal force, ``0 <= f_z <= f_max``.
- :class:`PointWithFriction`: the Coulomb cone ``sqrt(f_x^2 + f_y^2) <= mu f_z``,
  ``0 <= f_z <= f_max`` (Murray, Li & Sastry 1994, sec. 5.2), either exact (a second-order
  cone) or linearised by an ``m``-edge pyramid whose first edge lies along the contact
  frame's +x: *inner* with its edges on the cone (the usual choice; it keeps
  ``mu cos(pi/m)`` of the tangential capacity in its worst direction) or *outer* with its
  faces tangent to the cone (it over-estimates by up to ``1/cos(pi/m)``).

H-view variables are the wrench components ``(f_x, f_y, f_z)`` (Frictionless: ``f_z``);
V-view generators are at unit normal force, ``[mu t_k, 1, 0, 0, 0]``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal, get_args

import numpy as np

from .. import _validate
from .base import SecondOrderCone, Section, WrenchSet, basis, polyhedral_cone

__all__ = ["Frictionless", "PointLinearisation", "PointWithFriction"]

#: The point contact's linearisations: the inscribed cone, the circumscribed one, the cone.
PointLinearisation = Literal["inner", "outer", "exact"]
_POINT_LINEARISATIONS: tuple[str, ...] = get_args(PointLinearisation)


@dataclass(frozen=True)
class Frictionless:
    """A frictionless point contact: only a normal push ``0 <= f_z <= max_force``.

    Args:
        max_force: largest normal force, newtons.
    """

    max_force: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "max_force",
            _validate.real("max_force", self.max_force, minimum=0.0, strict=True),
        )

    def wrench_set(self) -> WrenchSet:
        """``x = (f_z)``, ``W = e_z``, ``0 <= f_z <= max_force``; one generator ``e_z``."""
        W = basis(2)
        return WrenchSet(
            W=W,
            F=np.array([[-1.0], [1.0]]),
            h=np.array([0.0, self.max_force]),
            E=np.zeros((0, 1)),
            e=np.zeros(0),
            cones=(),
            generators=W.T.copy(),
            max_force=self.max_force,
            linearisation="exact",
            error=0.0,
            variables=("fz",),
        )

    def exact(self) -> Frictionless:
        """Frictionless contacts are already exact."""
        return self


def edge_angles(edges: int) -> np.ndarray:
    """Angles ``2 pi k / m`` of the ``m`` pyramid edges, the first along +x."""
    return 2.0 * np.pi * np.arange(edges) / edges


def circle_points(edges: int) -> np.ndarray:
    """``(m, 2)`` unit vectors along the pyramid edges."""
    t = edge_angles(edges)
    return np.column_stack([np.cos(t), np.sin(t)])


@dataclass(frozen=True)
class PointWithFriction:
    """Hard point contact with Coulomb friction.

    Args:
        mu: Coulomb friction coefficient (> 0; use :class:`Frictionless` for 0).
        max_force: largest normal force, newtons.
        edges: number of pyramid edges ``m`` (>= 3) of the linearisation, and of the
            V-view of the exact cone.
        linearisation: ``"inner"`` (edges on the cone), ``"outer"`` (faces tangent to the
            cone) or ``"exact"`` (second-order cone in the H-view).
    """

    mu: float
    max_force: float = 1.0
    edges: int = 8
    linearisation: PointLinearisation = "inner"

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "mu", _validate.friction("mu", self.mu))
        set_(
            self,
            "max_force",
            _validate.real("max_force", self.max_force, minimum=0.0, strict=True),
        )
        set_(self, "edges", _validate.edges("edges", self.edges))
        _validate.choice("linearisation", self.linearisation, _POINT_LINEARISATIONS)

    def _section(self, kind: str) -> Section:
        if kind == "outer":
            face = edge_angles(self.edges) + np.pi / self.edges
            return Section.from_halfspaces(
                np.column_stack([np.cos(face), np.sin(face)]), np.ones(self.edges)
            )
        return Section.from_vertices(circle_points(self.edges))

    def wrench_set(self) -> WrenchSet:
        """The (linearised or exact) friction cone; variables ``(f_x, f_y, f_z)``."""
        kind = "inner" if self.linearisation == "exact" else self.linearisation
        ws = polyhedral_cone(
            self._section(kind),
            W=basis(0, 1, 2),
            normal_index=2,
            tangent_indices=(0, 1),
            scales=(self.mu, self.mu),
            max_force=self.max_force,
            linearisation=kind,
            variables=("fx", "fy", "fz"),
        )
        if self.linearisation != "exact":
            return ws
        # ||(f_x, f_y)|| <= mu f_z  as  (mu f_z, f_x, f_y) in Q^3.
        cone = SecondOrderCone(
            C=np.array([[0.0, 0.0, self.mu], [1.0, 0, 0], [0, 1.0, 0]]), d=np.zeros(3)
        )
        return replace(ws, F=ws.F[-2:], h=ws.h[-2:], cones=(cone,), linearisation="exact")

    def exact(self) -> PointWithFriction:
        """The exact-cone version of this contact."""
        return replace(self, linearisation="exact")
