"""A patch's exact friction: the pressure-weighted Coulomb discs of its (refined) triangle
pieces (:class:`PatchFriction`, :func:`refined_patch`), and its exact support function."""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..patch import ContactPatch, subdivide_many


def torque_scaling(length: float) -> NDArray:
    """``(6,)`` the scaling ``(1, 1, 1, 1/l, 1/l, 1/l)`` that makes torques about a patch of
    torque length ``l`` comparable with forces."""
    return np.concatenate([np.ones(3), np.full(3, 1.0 / length)])


#: Largest number of entries (direction x component x triangle) of the tangential
#: directions that :class:`PatchFriction` holds at once: 2^21 doubles, 16 MB (400
#: directions on a 33,000-triangle patch were 317 MB at once).
SUPPORT_BLOCK = 1 << 21


#: Smallest torque length (m) of a patch's friction (:class:`PatchFriction`): torques
#: are divided by the patch radius, but by no less than this.
MIN_TORQUE_LENGTH = 1e-4


@dataclass(frozen=True, eq=False)
class PatchFriction:
    """The frictional data of a patch in its own frame, at unit closing force.

    Attributes:
        points: ``(m, 3)`` force points ``p_t``, patch frame.
        normals: ``(m, 3)`` inward unit normals ``n_t``, patch frame.
        weights: ``(m,)`` ``mu f_N,t`` per unit closing force (newtons per newton).
        length: the torque length (patch radius), metres.
    """

    points: NDArray
    normals: NDArray
    weights: NDArray
    length: float

    @classmethod
    def from_patch(cls, patch: ContactPatch, mu: float, refine: bool = True) -> PatchFriction:
        """The friction of ``patch`` with coefficient ``mu``, its triangles subdivided
        (:func:`refined_patch`) unless ``refine`` is false."""
        mu = _validate.friction("mu", mu)
        if refine:
            patch = refined_patch(patch)
        return cls(
            patch.local_points,
            patch.local_normals,
            mu * patch.weights,
            # a patch pressed on a vertex can be a sliver a nanometre across: a torque
            # scale that small would leave its fit's matrix with entries 1e24 apart
            max(patch.radius, MIN_TORQUE_LENGTH),
        )

    @property
    def scaling(self) -> NDArray:
        """``(6,)`` the factors that divide torques by :attr:`length` (``[1, 1, 1, 1/L,
        1/L, 1/L]``): a wrench ``w`` becomes ``scaling * w``, in the units the fits use."""
        return torque_scaling(self.length)

    @cached_property
    def _maps(self) -> tuple[NDArray, NDArray]:
        """``M`` (``(3m, 6)``), the stacked ``M_t = P_t [I, -[p_t]x]`` with
        ``M_t d = P_t (d_f + d_tau x p_t)``, and ``M`` with rows weighted by ``mu f_N,t``.
        The wrench of unit tangential directions ``u_t`` is ``sum_t w_t M_t^T u_t`` (as
        ``P_t u_t = u_t``), so samplers are two matrix products."""
        from ..geometry import skew

        n, p = self.normals, self.points
        P = np.eye(3) - n[:, :, None] * n[:, None, :]
        # Component-major rows (all x, then all y, then all z): contiguous (k, m) slices.
        M = np.concatenate([P, -P @ skew(p)], axis=2).transpose(1, 0, 2).reshape(-1, 6)
        return M, M * np.tile(self.weights, 3)[:, None]

    def _tangential(self, d: NDArray) -> tuple[NDArray, NDArray]:
        """``(k, 3, m)`` tangential directions ``P_t (d_f + d_tau x p_t)`` and their norms."""
        u = (d @ self._maps[0].T).reshape(len(d), 3, -1)
        return u, np.sqrt(np.einsum("kcm,kcm->km", u, u))

    def support(self, d: ArrayLike) -> NDArray:
        """Exact support function ``h(d)`` for directions ``d`` (``(k, 6)``)."""
        d = np.atleast_2d(np.asarray(d, dtype=float))
        out = [self._tangential(block)[1] @ self.weights for block in self._blocks(d)]
        return np.concatenate(out) if out else np.zeros(0)

    def support_points(self, d: ArrayLike) -> NDArray:
        """``(k, 6)`` the wrenches of the exact set that maximise ``d . w``:
        ``sum_t mu f_N,t [u_t; p_t x u_t]`` with ``u_t`` the unit tangential direction."""
        d = np.atleast_2d(np.asarray(d, dtype=float))
        out = []
        for block in self._blocks(d):
            u, norm = self._tangential(block)
            norm[norm == 0.0] = np.inf  # no sliding at that triangle: no friction force
            u /= norm[:, None, :]
            out.append(u.reshape(len(block), -1) @ self._maps[1])
        return np.concatenate(out) if out else np.zeros((0, 6))

    def _blocks(self, d: NDArray) -> list[NDArray]:
        """``d`` in blocks of rows whose ``(k, 3, m)`` tangential directions stay within
        :data:`SUPPORT_BLOCK` entries (memory bounded on large patches; the same numbers)."""
        step = max(1, SUPPORT_BLOCK // (3 * max(1, len(self.weights))))
        return [d[i : i + step] for i in range(0, len(d), step)]

    def twist_wrenches(self, v: ArrayLike, omega: ArrayLike) -> NDArray:
        """The friction wrenches ``-sum_t mu f_N,t Ad_t v_hat_t`` of twists ``(v, omega)``
        (``(k, 3)`` each): point ``p`` slides with ``v + omega x p``."""
        return -self.support_points(np.hstack([np.atleast_2d(v), np.atleast_2d(omega)]))

    @property
    def spin_torque(self) -> float:
        """Largest torque about the patch normal (pure spin), N m per N of closing force."""
        return float(self.support(np.array([[0, 0, 0, 0, 0, 1.0]]))[0])


#: A patch's friction is integrated over its triangles by subdividing them
#: (:func:`refined_patch`) until no edge is longer than this fraction of the patch's
#: radius. Measured on the closed-form pads and 40 patches of the bundled objects (the
#: friction of eleven rotations, against pieces of a fortieth of the radius): at most
#: 0.8 % off, median 0.6 % (at 0.35: 1.8 %; at 0.5: 2.9 %).
FRICTION_EDGE = 0.25


#: :func:`refined_patch` makes at most about this many pieces (a patch that would need
#: more is cut coarser; the cost of every friction model grows with them).
MAX_FRICTION_PIECES = 2048


def refined_patch(patch: ContactPatch, edge: float = FRICTION_EDGE) -> ContactPatch:
    """``patch`` with its triangles subdivided so that its friction, each piece's force
    at its own point, is that of the continuous pressure over the facets.

    A triangle's friction acts at its pressure centroid, so a coarse facet loses the
    torsion of its own area: the two triangles of a plain box's face give 0.62 of the
    closed-form torsion of the pad's square, and a disc meshed as a fan of thin sectors
    puts all its friction on a ring at two thirds of its radius (the right pure spin,
    the wrong resistance to a force and a torque at once). The patch is split by
    :meth:`~wrenchspace.patch.ContactPatch.subdivided` until no edge exceeds ``edge``
    times its radius (:data:`FRICTION_EDGE`), or coarser if that would make more than
    about :data:`MAX_FRICTION_PIECES` pieces; a fine mesh comes back as it is. Computed
    once per patch (every model of a patch asks for it)."""
    return refined_patches([patch], edge)[0]


def refined_patches(
    patches: list[ContactPatch] | tuple[ContactPatch, ...], edge: float = FRICTION_EDGE
) -> list[ContactPatch]:
    """:func:`refined_patch` of several patches, those not yet refined in one pass
    (:func:`~wrenchspace.patch.subdivide_many`: the same pieces as one at a time); a
    Monte Carlo run refines all its samples' patches so before its models ask."""
    edge = _validate.real("edge", edge, minimum=0.0, strict=True)
    todo, limits, seen = [], [], set()
    for patch in patches:
        if edge in _REFINED.get(patch, {}) or id(patch) in seen:
            continue
        seen.add(id(patch))
        max_edge = edge * max(patch.radius, 1e-12)
        V = patch.triangles
        lengths = np.linalg.norm(V[:, [1, 2, 0]] - V, axis=-1).max(axis=1)
        # pieces of longest-edge bisection: about (length / max_edge)^2 per triangle
        estimate = float(np.sum(np.maximum(lengths / max_edge, 1.0) ** 2))
        if estimate > MAX_FRICTION_PIECES:
            max_edge *= np.sqrt(estimate / MAX_FRICTION_PIECES)
        todo.append(patch)
        limits.append(max_edge)
    for patch, refined in zip(todo, subdivide_many(todo, limits), strict=True):
        # a patch that needs no split is its own answer: kept as None, as a value that
        # is its key would keep the key alive (and so every patch of a fine mesh, for ever)
        _REFINED.setdefault(patch, {})[edge] = None if refined is patch else refined
    answers = [_REFINED[patch][edge] for patch in patches]
    return [p if r is None else r for p, r in zip(patches, answers, strict=True)]


#: :func:`refined_patch`'s answers, per patch while it is alive (``None``: the patch
#: itself).
_REFINED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
