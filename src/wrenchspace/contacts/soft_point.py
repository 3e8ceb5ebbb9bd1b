"""Soft point contact: the Howe–Cutkosky friction ellipsoid.

A soft finger pressed with normal force ``f_z`` can transmit a tangential force and a
torsional moment about the normal bounded by the ellipsoid (Howe & Cutkosky 1996; Krug et
al. 2016, eq. 1; Dex-Net 3.0 supplement, sec. IV-C)::

    (f_x^2 + f_y^2) / mu^2 + tau_z^2 / gamma^2 <= f_z^2,    0 <= f_z <= f_max

with ``gamma`` the torsional friction coefficient in metres (``|tau_z| <= gamma f_z`` under
pure spin). In normalised coordinates ``u = (f_x/mu, f_y/mu, tau_z/gamma) / f_z`` the
section at unit normal force is the unit ball, linearised by

- ``"polytope"`` (inner): the two apices ``(0, 0, +-1)`` and ``edges`` equidistant points on
  the base circle; ``edges = 12`` is the 14-vertex polytope of Krug et al. 2016 (Fig. 3);
- ``"box"`` (inner): the box inscribed in the ellipsoid, ``sqrt(3)|f_x| <= mu f_z``,
  ``sqrt(3)|f_y| <= mu f_z``, ``sqrt(3)|tau_z| <= gamma f_z`` (Dex-Net 3.0 supplement,
  sec. IV-B);
- ``"tangent-planes"`` (outer): ``planes`` planes tangent to the ellipsoid at points spread
  evenly (a Fibonacci lattice) over it;
- ``"exact"``: the second-order cone ``(f_z, f_x/mu, f_y/mu, tau_z/gamma) in Q^4``; its
  V-view is the ``"polytope"`` linearisation.

H-view variables are ``(f_x, f_y, f_z, tau_z)``, the soft-contact wrench basis of
Singh & Ambike 2015 and of the Dex-Net 3.0 supplement.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cache
from typing import Literal

import numpy as np

from .. import _validate
from ..geometry import fibonacci_sphere
from .base import SecondOrderCone, Section, WrenchSet, basis, check_bounded, polyhedral_cone
from .point import circle_points

__all__ = ["SoftLinearisation", "SoftPoint"]

#: The soft point's linearisations (``inner`` and ``outer`` are aliases of ``polytope``
#: and ``tangent-planes``).
SoftLinearisation = Literal["polytope", "box", "tangent-planes", "exact", "inner", "outer"]
_SOFT_LINEARISATIONS = ("polytope", "box", "tangent-planes", "exact")
_ALIASES = {"inner": "polytope", "outer": "tangent-planes"}
_KIND = {"polytope": "inner", "box": "inner", "tangent-planes": "outer"}


@cache
def _soft_section(name: str, edges: int, planes: int) -> Section:
    """The unit section of a linearisation (built once per shape: area models place
    hundreds of soft contacts with the same one)."""
    if name == "box":
        corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
        return Section.from_vertices(corners / np.sqrt(3.0))
    if name == "tangent-planes":
        normals = fibonacci_sphere(planes)
        check_bounded(normals, "planes")
        return Section.from_halfspaces(normals, np.ones(planes))
    rim = np.column_stack([circle_points(edges), np.zeros(edges)])
    return Section.from_vertices(np.vstack([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], rim]))


@dataclass(frozen=True)
class SoftPoint:
    """Soft point contact (Howe–Cutkosky ellipsoid).

    Args:
        mu: Coulomb friction coefficient (> 0).
        gamma: torsional friction coefficient, metres (> 0): ``|tau_z| <= gamma f_z``.
        max_force: largest normal force, newtons.
        edges: points on the base circle of the ``"polytope"`` linearisation (>= 3).
        linearisation: ``"polytope"``, ``"box"``, ``"tangent-planes"`` or ``"exact"``
            (``"inner"`` and ``"outer"`` are accepted for ``"polytope"`` and
            ``"tangent-planes"``).
        planes: number of tangent planes of the ``"tangent-planes"`` linearisation (>= 6).
    """

    mu: float
    gamma: float
    max_force: float = 1.0
    edges: int = 8
    linearisation: SoftLinearisation = "polytope"
    planes: int = 32

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "mu", _validate.friction("mu", self.mu))
        set_(self, "gamma", _validate.real("gamma", self.gamma, minimum=0.0, strict=True))
        set_(
            self,
            "max_force",
            _validate.real("max_force", self.max_force, minimum=0.0, strict=True),
        )
        set_(self, "edges", _validate.edges("edges", self.edges))
        set_(self, "planes", _validate.integer("planes", self.planes, minimum=6))
        lin = _ALIASES.get(self.linearisation, self.linearisation)
        set_(self, "linearisation", _validate.choice("linearisation", lin, _SOFT_LINEARISATIONS))

    def _section(self, name: str) -> Section:
        return _soft_section(name, self.edges if name == "polytope" else 0, self.planes)

    def wrench_set(self) -> WrenchSet:
        """The (linearised or exact) ellipsoid cone; variables ``(f_x, f_y, f_z, tau_z)``."""
        name = "polytope" if self.linearisation == "exact" else self.linearisation
        ws = polyhedral_cone(
            self._section(name),
            W=basis(0, 1, 2, 5),
            normal_index=2,
            tangent_indices=(0, 1, 3),
            scales=(self.mu, self.mu, self.gamma),
            max_force=self.max_force,
            linearisation=_KIND[name],
            variables=("fx", "fy", "fz", "tz"),
        )
        if self.linearisation == "tangent-planes":
            # for hull metrics, the tangent points on the ellipsoid (inner) rather than
            # the circumscribed polytope's vertices (two per plane, and degenerate hulls)
            u = fibonacci_sphere(self.planes) * np.array([self.mu, self.mu, self.gamma])
            X = np.zeros((len(u), 4))
            X[:, [0, 1, 3]] = u
            X[:, 2] = 1.0
            ws = replace(ws, hull_generators=X @ basis(0, 1, 2, 5).T)
        if self.linearisation != "exact":
            return ws
        C = np.zeros((4, 4))
        C[0, 2] = 1.0
        C[1, 0] = C[2, 1] = 1.0 / self.mu
        C[3, 3] = 1.0 / self.gamma
        cone = SecondOrderCone(C=C, d=np.zeros(4))
        return replace(ws, F=ws.F[-2:], h=ws.h[-2:], cones=(cone,), linearisation="exact")

    def exact(self) -> SoftPoint:
        """The exact-cone version of this contact."""
        return replace(self, linearisation="exact")
