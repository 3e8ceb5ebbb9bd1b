"""Suction contact models (Dex-Net 3.0 supplement, sec. IV).

:class:`SuctionRing`, the compliant suction ring (sec. IV-B). The cup touches the object
along a ring of radius ``r``; the vacuum pulls with a constant ``V`` along the contact z
axis (into the cup), the arm can push or pull with ``f_z``, and the cup material presses
the ring with ``f_N = f_z + V`` through a linear pressure ``p(theta) = p_0 + p_x cos(theta) +
p_y sin(theta)`` (so ``f_N = 2 pi p_0``, ``tau_x = pi r p_y``, ``tau_y = pi r p_x``). The
contact wrench ``w = (f_x, f_y, f_z, tau_x, tau_y, tau_z)`` (contact frame, z along the
inward normal) satisfies

- friction (the box inscribed in the limit-surface ellipsoid
  ``||f_t||^2 / (mu f_N)^2 + tau_z^2 / (r mu f_N)^2 <= 1``):
  ``sqrt(3)|f_x| <= mu f_N``, ``sqrt(3)|f_y| <= mu f_N``, ``sqrt(3)|tau_z| <= r mu f_N``;
- material (elastic restoring torques, ``||tau_e|| <= pi r kappa``, inscribed square):
  ``sqrt(2)|tau_x| <= pi r kappa``, ``sqrt(2)|tau_y| <= pi r kappa``;
- suction: ``f_z >= -V``; and here also ``f_z <= max_force``, the arm's push, so that
  the set is bounded.

``linearisation="exact"`` uses the ellipsoid and the disc themselves (second-order cones).

:class:`SoftSuction`, the common soft-finger suction model (sec. IV-C), as the supplement
prints it: the basis ``(f_x, f_y, f_z, tau_z)`` only, with Coulomb friction on a disc,
``sqrt(f_x^2 + f_y^2) <= mu f_z``, and torsion ``|tau_z| <= gamma |f_z|``. The disc
makes ``f_z >= 0``: as printed, the model cannot pull, whatever the supplement's remark that
``f_z`` may be negative. ``vacuum=V`` (this project's addition, 0 by default) adds the
vacuum to the normal force in both constraints, ``f_N = f_z + V`` as for the ring, so that
the cup can pull up to ``V``. Either way the model has no basis wrench for torques about
tangent axes, so a single such contact cannot resist them (Proposition 2).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from .. import _validate
from .base import SecondOrderCone, WrenchSet, basis

__all__ = ["SoftSuction", "SuctionRing"]

_S3, _S2 = np.sqrt(3.0), np.sqrt(2.0)


def _bounds_rows(n: int, index: int, low: float, high: float) -> tuple[np.ndarray, np.ndarray]:
    F = np.zeros((2, n))
    F[0, index], F[1, index] = -1.0, 1.0
    return F, np.array([-low, high])


@dataclass(frozen=True)
class SuctionRing:
    """The compliant suction ring contact (see the module docstring).

    Args:
        mu: friction coefficient.
        radius: ring radius ``r``, metres.
        vacuum: vacuum force ``V``, newtons.
        kappa: material constant, newtons.
        max_force: the arm's largest push along the approach, newtons.
        linearisation: ``"box"`` (the supplement's linear constraints) or ``"exact"``.
    """

    mu: float
    radius: float
    vacuum: float
    kappa: float
    max_force: float = 50.0
    linearisation: Literal["box", "exact"] = "box"

    def __post_init__(self) -> None:
        for f in ("mu", "radius", "vacuum", "kappa", "max_force"):
            object.__setattr__(
                self, f, _validate.real(f, getattr(self, f), minimum=0, strict=True)
            )
        _validate.choice("linearisation", self.linearisation, ("box", "exact"))

    @property
    def torque_limit(self) -> float:
        """``pi r kappa``: the largest elastic restoring torque, N m."""
        return float(np.pi * self.radius * self.kappa)

    def wrench_set(self) -> WrenchSet:
        """Variables ``(fx, fy, fz, tx, ty, tz)`` (``W = I``)."""
        mu, r, V, F = self.mu, self.radius, self.vacuum, self.max_force
        T = self.torque_limit
        rows, rhs = [], []
        # sqrt(3) |x_k| - c mu (f_z + V) <= 0 for the friction components.
        for k, c in ((0, 1.0), (1, 1.0), (5, r)):
            for sign in (1.0, -1.0):
                row = np.zeros(6)
                row[k], row[2] = sign * _S3, -c * mu
                rows.append(row)
                rhs.append(c * mu * V)
        for k in (3, 4):  # material
            for sign in (1.0, -1.0):
                row = np.zeros(6)
                row[k] = sign * _S2
                rows.append(row)
                rhs.append(T)
        Fz, hz = _bounds_rows(6, 2, -V, F)
        F_box, h_box = np.vstack([*rows, Fz]), np.concatenate([rhs, hz])
        # V-view: the polytope's vertices. At f_z = -V friction vanishes; at f_z = F the
        # friction box is widest; the material square is the same at every f_z.
        t = T / _S2
        verts = []
        for fz in (-V, F):
            s = mu * (fz + V) / _S3
            for a, b, c, d, e in itertools.product((-1, 1), repeat=5):
                verts.append([a * s, b * s, fz, d * t, e * t, c * r * s])
        gens = np.unique(np.round(np.array(verts), 15), axis=0) / F
        ws = WrenchSet(
            W=np.eye(6),
            F=F_box,
            h=h_box,
            E=np.zeros((0, 6)),
            e=np.zeros(0),
            cones=(),
            generators=gens,
            max_force=F,
            linearisation="inner",
            error=float(1.0 - 1.0 / _S3),
            variables=("fx", "fy", "fz", "tx", "ty", "tz"),
            fixed_load=True,
        )
        if self.linearisation == "box":
            return ws
        # Exact: (mu (f_z + V), f_x, f_y, tau_z / r) in Q^4 and (pi r kappa, tau_x, tau_y) in Q^3.
        C1 = np.zeros((4, 6))
        C1[0, 2], C1[1, 0], C1[2, 1], C1[3, 5] = mu, 1.0, 1.0, 1.0 / r
        C2 = np.zeros((3, 6))
        C2[1, 3], C2[2, 4] = 1.0, 1.0
        cones = (
            SecondOrderCone(C1, np.array([mu * V, 0.0, 0.0, 0.0])),
            SecondOrderCone(C2, np.array([T, 0.0, 0.0])),
        )
        return replace(ws, F=Fz, h=hz, cones=cones, linearisation="exact")

    def exact(self) -> SuctionRing:
        """The same contact with the exact ellipsoid and material disc."""
        return replace(self, linearisation="exact")


@dataclass(frozen=True)
class SoftSuction:
    """The soft-finger suction contact of the supplement's sec. IV-C (the baseline; see
    the module docstring).

    Args:
        mu: friction coefficient; gamma: torsional coefficient, metres.
        vacuum: ``V`` added to the normal force, newtons (0: the model as printed).
        max_force: the largest ``f_z``, the arm's push, newtons.
        edges: vertices of the polygon inscribed in the friction disc (``"inner"``).
        linearisation: ``"inner"`` (the inscribed polygon, for QPs and hulls) or
            ``"exact"`` (the disc, a second-order cone).
    """

    mu: float
    gamma: float
    vacuum: float = 0.0
    max_force: float = 50.0
    edges: int = 8
    linearisation: Literal["inner", "exact"] = "inner"

    def __post_init__(self) -> None:
        for f in ("mu", "gamma", "max_force"):
            object.__setattr__(
                self, f, _validate.real(f, getattr(self, f), minimum=0, strict=True)
            )
        object.__setattr__(self, "vacuum", _validate.real("vacuum", self.vacuum, minimum=0))
        object.__setattr__(self, "edges", _validate.edges("edges", self.edges))
        _validate.choice("linearisation", self.linearisation, ("inner", "exact"))

    def wrench_set(self) -> WrenchSet:
        """Variables ``(fx, fy, fz, tz)``: the friction polygon (or disc) and the torsion
        bound on ``f_N = f_z + V``, and ``-V <= f_z <= max_force``."""
        mu, g, V, F, m = self.mu, self.gamma, self.vacuum, self.max_force, self.edges
        # polygon with vertices on the circle of radius mu f_N: faces at the half angles
        face = 2.0 * np.pi * (np.arange(m) + 0.5) / m
        c = float(np.cos(np.pi / m))
        rows = [[np.cos(a), np.sin(a), -mu * c, 0.0] for a in face]
        rhs = [mu * c * V] * m
        rows += [[0.0, 0.0, -g, 1.0], [0.0, 0.0, -g, -1.0]]  # |tau_z| <= gamma f_N
        rhs += [g * V, g * V]
        Fz, hz = _bounds_rows(4, 2, -V, F)
        ring = 2.0 * np.pi * np.arange(m) / m
        top = mu * (F + V)
        # V-view (6D wrenches): the apex f_z = -V, where f_N = 0, and the polygon's
        # vertices at f_z = max_force with either torsion bound
        verts = [[0.0, 0.0, -V, 0.0, 0.0, 0.0]] + [
            [top * np.cos(a), top * np.sin(a), F, 0.0, 0.0, sign * g * (F + V)]
            for a in ring
            for sign in (1.0, -1.0)
        ]
        gens = np.array(verts) / F
        ws = WrenchSet(
            W=basis(0, 1, 2, 5),
            F=np.vstack([np.array(rows), Fz]),
            h=np.concatenate([rhs, hz]),
            E=np.zeros((0, 4)),
            e=np.zeros(0),
            cones=(),
            generators=gens,
            max_force=F,
            linearisation="inner",
            error=float(1.0 - c),
            variables=("fx", "fy", "fz", "tz"),
            fixed_load=True,
        )
        if self.linearisation == "inner":
            return ws
        # ||(f_x, f_y)|| <= mu (f_z + V)  as  (mu f_z + mu V, f_x, f_y) in Q^3
        C = np.array([[0.0, 0.0, mu, 0.0], [1.0, 0, 0, 0], [0, 1.0, 0, 0]])
        cone = SecondOrderCone(C, np.array([mu * V, 0.0, 0.0]))
        return replace(ws, F=ws.F[m:], h=ws.h[m:], cones=(cone,), linearisation="exact", error=0.0)

    def exact(self) -> SoftSuction:
        """The same contact with the friction disc itself."""
        return replace(self, linearisation="exact")
