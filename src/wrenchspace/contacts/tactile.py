"""Tactile soft area contacts (Krug et al. 2016, eqs. 1-3).

A contact seen by a tactile pad has a pressure centre ``p`` (the frame's origin), an inward
normal (z), a normal force ``g*`` and a largest torsion ``tau*``. Its generalised friction
forces ``f = (f_x, f_y, f_z, tau_z)`` lie on the Howe-Cutkosky ellipsoid at that normal
force (eq. 1),

    f_x^2 + f_y^2 + (mu f_z tau_z / tau*)^2 <= (mu f_z)^2,   f_z = g*,   |tau_z| <= tau*,

discretised into ``samples`` vertices (two apices ``tau_z = +-tau*`` and ``samples - 2``
equidistant points on the base circle ``|f_t| = mu g*``; Krug et al. use 14), and applied at
every active taxel centre ``c`` of the contact (eqs. 2-3): ``w = [f_t + f_z e_z;
c x (f_t + f_z e_z) + tau_z e_z]``. The set is the convex hull of those wrenches. Since the
wrench is linear in ``c`` for each ``f``, only the taxels on the 2D convex hull of the
active taxel centres contribute vertices: the others are kept out (exactly, not as an
approximation), which keeps the LP of eq. 8 small.

The H-view has one weight per generator: ``x >= 0``, ``sum x = 1``, ``w = W x``; the normal
force is fixed at ``g*`` (``fixed_load``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from .. import _validate
from ..errors import InvalidInputError
from .base import WrenchSet

__all__ = ["TactileContact", "bicone_shortfall", "ellipsoid_vertices", "hull_taxels"]


def ellipsoid_vertices(mu: float, g: float, tau: float, samples: int = 14) -> NDArray:
    """``(samples, 4)`` vertices ``(f_x, f_y, f_z, tau_z)`` of eq. 1's discretisation: two
    apices and ``samples - 2`` points on the base circle, the first along +x."""
    samples = _validate.integer("samples", samples, minimum=5)
    k = samples - 2
    th = 2 * np.pi * np.arange(k) / k
    rim = np.column_stack([mu * g * np.cos(th), mu * g * np.sin(th), np.full(k, g), np.zeros(k)])
    apices = np.array([[0.0, 0.0, g, tau], [0.0, 0.0, g, -tau]])
    return np.vstack([apices, rim])


def bicone_shortfall(samples: int) -> float:
    """The worst relative shortfall of eq. 1's ``samples``-vertex discretisation from the
    ellipsoid, in its normalised coordinates ``(f_t / (mu g*), tau_z / tau*)``, where the
    ellipsoid is the unit ball: the polytope is a double cone over a ``k``-gon (``k =
    samples - 2``) inscribed in the unit circle, whose surface comes nearest the origin on
    the segment from an apex to the middle of a rim edge (at ``c = cos(pi / k)`` from the
    axis), at ``c / sqrt(1 + c^2)``: the shortfall is ``1 - c / sqrt(1 + c^2)``, 0.305 for
    the paper's 14 vertices (the rim polygon alone would be ``1 - c``, 0.034)."""
    c = float(np.cos(np.pi / (_validate.integer("samples", samples, minimum=5) - 2)))
    return 1.0 - c / float(np.sqrt(1.0 + c * c))


def hull_taxels(points: NDArray) -> NDArray:
    """Indices of the points (``(k, 2)``) on their 2D convex hull (all if fewer than 3 or
    collinear)."""
    if len(points) < 3:
        return np.arange(len(points))
    try:
        return np.sort(ConvexHull(points).vertices)
    except QhullError:  # collinear: the two extremes along the line carry everything
        d = points - points.mean(axis=0)
        _, _, Vt = np.linalg.svd(d, full_matrices=False)
        t = d @ Vt[0]
        return np.unique([int(np.argmin(t)), int(np.argmax(t))])


#: The most vertices a friction ellipsoid may have: the task-scale LP grows with the square
#: of the vertices (1,000 on the three-finger example: 0.5 GB peak, 9 s; 10^6 asked for 116
#: TiB). The paper uses 14, its Fig. 8 at most 98.
MAX_ELLIPSOID_SAMPLES = 1000


@dataclass(frozen=True, eq=False)
class TactileContact:
    """A tactile soft area contact in its frame (see the module docstring).

    Attributes:
        mu: friction coefficient.
        g_star: normal force ``g*``, newtons.
        tau_star: largest torsion ``tau*``, N m.
        taxels: ``(k, 2)`` active taxel centres in the contact plane, metres (frame axes).
        samples: vertices of the ellipsoid's discretisation (14 in the paper).
    """

    mu: float
    g_star: float
    tau_star: float
    taxels: NDArray
    samples: int = 14
    kept: NDArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "mu", _validate.friction("mu", self.mu))
        object.__setattr__(
            self, "g_star", _validate.real("g_star", self.g_star, minimum=0, strict=True)
        )
        object.__setattr__(self, "tau_star", _validate.real("tau_star", self.tau_star, minimum=0))
        c = np.asarray(self.taxels, dtype=float).reshape(-1, 2)
        if not len(c) or not np.all(np.isfinite(c)):
            raise InvalidInputError("taxels: need at least one finite active taxel centre")
        object.__setattr__(self, "taxels", c)
        object.__setattr__(self, "kept", hull_taxels(c))
        _validate.integer("samples", self.samples, minimum=5, maximum=MAX_ELLIPSOID_SAMPLES)

    @property
    def max_force(self) -> float:
        """The (fixed) normal force ``g*``."""
        return self.g_star

    def wrench_set(self) -> WrenchSet:
        """Generators: each ellipsoid vertex at each hull taxel; ``x`` are their weights."""
        f = ellipsoid_vertices(self.mu, self.g_star, self.tau_star, self.samples)
        c = np.column_stack([self.taxels[self.kept], np.zeros(len(self.kept))])  # (k, 3)
        F3 = f[:, :3]
        tau = np.cross(c[:, None, :], F3[None, :, :]) + np.array([0, 0, 1.0]) * f[None, :, 3:4]
        W = np.concatenate([np.broadcast_to(F3, tau.shape), tau], axis=2).reshape(-1, 6)
        n = len(W)
        return WrenchSet(
            W=W.T.copy(),
            F=-np.eye(n),
            h=np.zeros(n),
            E=np.ones((1, n)),
            e=np.ones(1),
            cones=(),
            generators=W / self.g_star,
            max_force=self.g_star,
            linearisation="inner",
            error=bicone_shortfall(self.samples),
            variables=tuple(f"l{i}" for i in range(n)),
            fixed_load=True,
        )

    def exact(self) -> TactileContact:
        """Polyhedral by construction (the paper's discretisation): itself."""
        return self
