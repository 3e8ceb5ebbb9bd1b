"""The 6D friction limit surface of an area contact (6DFC paper, sec. IV-C).

A patch is a set of triangles ``t`` with (patch frame) force points ``p_t``, inward unit
normals ``n_t`` and normal forces ``f_N,t`` (at unit closing force). Under Coulomb friction
with coefficient ``mu`` a sliding twist ``(v, omega)`` moves the point ``p_t`` with velocity
``v + omega x p_t``, whose projection ``v_t`` on the triangle's plane the friction force
``-mu f_N,t v_t / ||v_t||`` opposes. Summed, this gives a wrench on the friction limit
surface (sec. IV-C.1)::

    w = - sum_t mu f_N,t Ad_t v_hat_t.

- :func:`sample_6dfc`: the paper's sampler, ``k1`` rotations about unit axes ``omega_i``
  through centres ``c_i`` within a radius ``r`` of the pressure centre (large torques) and
  ``k2`` pure translations (large forces);
- :func:`sample_dense`: the baseline in the manner of Xu et al. (6DLS): evenly spread
  rotation axes at many distances, the product of axis directions and axis positions;
  :func:`sample_xu` samples it densely and :func:`downsample` s it, for the convex fit
  (``fit_ellipsoid(..., convex=True)``), Xu et al.'s pipeline as the paper describes it;
- :func:`fit_ellipsoid`: ``A* = argmin sum_i (w_i^T A w_i - 1)^2`` by linear least squares
  (sec. IV-C.2) in the principal subspace of the samples (PCA), the missing axes filled with
  a small ``eps``; a fit that is not positive definite (a hyperboloid) is detected and
  replaced by the moment ellipsoid, and the result says so;
- :func:`fit_support`: this library's default fit, the ellipsoid whose support function
  best matches the exact ``h`` in seeded directions (no sampler, no seed);
- :func:`tangent_planes`: even resampling on the ellipsoid and the tangent-plane
  linearisation ``{z : z^T A* x_i <= 1}`` (sec. IV-C.3), the planes spread over the
  fitted subspace; :func:`conservative_surface` shrinks an ellipsoid until its planes stay
  within ``h`` along probe directions;
- :func:`refined_patch`: the patch's triangles subdivided so that each piece's friction at
  its own point integrates the facet's (coarse meshes otherwise lose torsion);
- :class:`PatchFriction`: the **exact** frictional wrench set of the patch, the Minkowski
  sum of the triangles' friction discs, with support function
  ``h(d) = sum_t mu f_N,t ||P_t (d_f + d_tau x p_t)||`` (``P_t = I - n_t n_t^T``). The
  sampled wrench of the twist ``(v, omega)`` is ``-`` the support point in direction
  ``d = (v, omega)``; :func:`ellipsoid_error` compares a fit with ``h``.

Forces and torques are compared after dividing torques by a length (the patch radius), so
the fit and the PCA do not depend on the unit of length.
"""

from __future__ import annotations

import itertools
import weakref
from dataclasses import dataclass
from functools import cache, cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull

from . import _validate
from ._validate import RNG
from .errors import InvalidInputError
from .geometry import sample_unit_vectors
from .patch import ContactPatch, subdivide_many

__all__ = [
    "LimitSurface",
    "PatchFriction",
    "conservative_surface",
    "downsample",
    "ellipsoid_error",
    "fit_ellipsoid",
    "fit_support",
    "limit_surface",
    "plane_inradius",
    "refined_patch",
    "refined_patches",
    "sample_6dfc",
    "sample_dense",
    "sample_xu",
    "tangent_planes",
    "unit_directions",
]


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
        mu = _validate.real("mu", mu, minimum=0.0, strict=True)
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
        return _scaling(self.length)

    @cached_property
    def _maps(self) -> tuple[NDArray, NDArray]:
        """``M`` (``(3m, 6)``), the stacked ``M_t = P_t [I, -[p_t]x]`` with
        ``M_t d = P_t (d_f + d_tau x p_t)``, and ``M`` with rows weighted by ``mu f_N,t``.
        The wrench of unit tangential directions ``u_t`` is ``sum_t w_t M_t^T u_t`` (as
        ``P_t u_t = u_t``), so samplers are two matrix products."""
        from .geometry import skew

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
        return self._tangential(d)[1] @ self.weights

    def support_points(self, d: ArrayLike) -> NDArray:
        """``(k, 6)`` the wrenches of the exact set that maximise ``d . w``:
        ``sum_t mu f_N,t [u_t; p_t x u_t]`` with ``u_t`` the unit tangential direction."""
        d = np.atleast_2d(np.asarray(d, dtype=float))
        u, norm = self._tangential(d)
        norm[norm == 0.0] = np.inf  # no sliding at that triangle: no friction force
        u /= norm[:, None, :]
        return u.reshape(len(d), -1) @ self._maps[1]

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
        _REFINED.setdefault(patch, {})[edge] = refined
    return [_REFINED[patch][edge] for patch in patches]


#: :func:`refined_patch`'s answers, per patch while it is alive.
_REFINED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def sample_6dfc(
    friction: PatchFriction,
    k1: int = 100,
    k2: int = 40,
    r: float | None = None,
    rng: RNG = 0,
) -> NDArray:
    """The 6DFC sampler (sec. IV-C.1): ``(k1 + k2, 6)`` wrenches on the limit surface.

    Args:
        friction: the patch's friction.
        k1: rotations: axis ``omega_i`` uniform on the sphere, through ``c_i`` uniform in the
            ball of radius ``r`` about the pressure centre.
        k2: translations: unit velocities uniform on the sphere.
        r: the ball's radius, metres; default the patch radius.
        rng: generator, seed or ``None`` (default 0).
    """
    rng = np.random.default_rng(rng)
    k1 = _validate.integer("k1", k1, minimum=0)
    k2 = _validate.integer("k2", k2, minimum=0)
    r = friction.length if r is None else _validate.real("r", r, minimum=0.0)
    omega = sample_unit_vectors(k1, rng)
    c = sample_unit_vectors(k1, rng) * (r * rng.random(k1) ** (1.0 / 3.0))[:, None]
    v = sample_unit_vectors(k2, rng)
    # Rotation about the axis (c, omega): velocity omega x (p - c) = (c x omega) + omega x p.
    lin = np.vstack([np.cross(c, omega), v])
    ang = np.vstack([omega, np.zeros((k2, 3))])
    return friction.twist_wrenches(lin, ang)


def sample_dense(
    friction: PatchFriction,
    n_axes: int = 14,
    n_positions: int = 14,
    r: float | None = None,
    decades: float = 3.0,
) -> NDArray:
    """The dense baseline (after Xu et al.'s 6DLS): every pair of an evenly spread axis
    direction (``n_axes``, a Fibonacci lattice) and an axis position (``n_positions``
    points: evenly spread directions at distances log-spaced from ``r 10^-decades/2`` to
    ``r 10^decades/2``, the far ones approaching translations). ``(n_axes n_positions, 6)``.
    """
    from .geometry import fibonacci_sphere

    r = friction.length if r is None else _validate.real("r", r, minimum=0.0, strict=True)
    omega = fibonacci_sphere(_validate.integer("n_axes", n_axes, minimum=1))
    n_positions = _validate.integer("n_positions", n_positions, minimum=1)
    dist = r * np.logspace(-decades / 2, decades / 2, n_positions)
    c = fibonacci_sphere(n_positions) * dist[:, None]
    W, C = np.repeat(omega, n_positions, axis=0), np.tile(c, (len(omega), 1))
    return friction.twist_wrenches(np.cross(C, W), W)


def downsample(W: ArrayLike, k: int, length: float = 1.0) -> NDArray:
    """``k`` of the wrenches ``W`` spread over the set they sample: farthest-point
    sampling in the scaled space (torques divided by ``length``), from the wrench of
    largest norm, each next the one farthest from those kept. Deterministic; returns the
    wrenches (all of them if ``k >= len(W)``)."""
    W = np.asarray(W, dtype=float)
    k = _validate.integer("k", k, minimum=1)
    if k >= len(W):
        return W.copy()
    X = W * _scaling(length)
    keep = [int(np.argmax(np.einsum("ij,ij->i", X, X)))]
    gap = np.full(len(X), np.inf)
    for _ in range(k - 1):
        diff = X - X[keep[-1]]
        gap = np.minimum(gap, np.einsum("ij,ij->i", diff, diff))
        keep.append(int(np.argmax(gap)))
    return W[keep]


#: Dense wrenches per kept one in :func:`sample_xu` (its downsampling factor).
XU_DENSITY = 4


def sample_xu(
    friction: PatchFriction, k: int = 140, r: float | None = None, density: int = XU_DENSITY
) -> NDArray:
    """Xu et al.'s sampler as the 6DFC paper describes it (sec. II: "densely sampling body
    twists and ... the downsampled wrenches"): :func:`sample_dense` with about
    ``density k`` twists, then :func:`downsample` to ``k`` wrenches. Fitted with
    ``fit_ellipsoid(..., convex=True)`` (their "ellipsoid via convex optimization"), it is
    the paper's baseline of Fig. 3c, ``sampler="xu"`` in :func:`limit_surface`. The paper
    gives neither the density nor the downsampling; both are this library's choice."""
    k = _validate.integer("k", k, minimum=1)
    density = _validate.integer("density", density, minimum=1)
    side = max(int(np.ceil(np.sqrt(density * k))), 1)
    return downsample(sample_dense(friction, side, side, r), k, friction.length)


@dataclass(frozen=True, eq=False)
class LimitSurface:
    """A fitted friction ellipsoid ``{w : w^T A w <= 1}`` at unit closing force.

    Attributes:
        A: ``(6, 6)`` symmetric positive definite matrix (patch frame, SI units).
        dim: dimension of the samples' principal subspace that was fitted.
        eps: the axis length given to the missing dimensions, in scaled units (torques
            divided by ``length``).
        length: the torque length used for scaling, metres.
        method: ``"least-squares"`` (the paper's fit), ``"moment"`` (the fallback when the
            least-squares quadric was not an ellipsoid), ``"convex"`` (the least squares
            constrained positive definite) or ``"support"`` (:func:`fit_support`), with
            ``"+calibrated"`` when the principal axes were scaled to the exact support
            function.
        residual: RMS of ``w_i^T A w_i - 1`` over the samples.
    """

    A: NDArray
    dim: int
    eps: float
    length: float
    method: str
    residual: float

    @cached_property
    def sqrt(self) -> tuple[NDArray, NDArray]:
        """``(A^{1/2}, A^{-1/2})``. ``A`` is positive definite by construction; an
        eigenvalue that rounding leaves at or below zero is lifted to ``1e-15`` of the
        largest."""
        lam, Q = np.linalg.eigh(self.A)
        lam = np.maximum(lam, 1e-15 * lam[-1])
        return (Q * np.sqrt(lam)) @ Q.T, (Q / np.sqrt(lam)) @ Q.T

    def support(self, d: ArrayLike) -> NDArray:
        """Support function ``sqrt(d^T A^-1 d)`` for directions ``(k, 6)``."""
        d = np.atleast_2d(np.asarray(d, dtype=float))
        y = d @ self.sqrt[1]
        return np.linalg.norm(y, axis=1)

    def value(self, w: ArrayLike) -> NDArray:
        """``w^T A w`` for wrenches ``(k, 6)`` (<= 1 inside)."""
        w = np.atleast_2d(np.asarray(w, dtype=float))
        return np.einsum("ki,ij,kj->k", w, self.A, w)

    @cached_property
    def whitened_subspace(self) -> tuple[NDArray, NDArray]:
        """Orthonormal bases ``(6, dim)`` and ``(6, 6 - dim)`` of the fitted subspace and
        of the ``eps`` axes, in whitened coordinates ``u = A^{1/2} x``: the eigenvectors
        of the torque-scaled matrix with the ``dim`` smallest eigenvalues (the fitted
        axes; the ``eps`` axes have the largest), mapped by ``A^{1/2}`` (the two are
        ``A``-orthogonal, so their images are orthogonal)."""
        S = _scaling(self.length)
        _, V = np.linalg.eigh(self.A / np.outer(S, S))
        X = V / S[:, None]  # the axes in SI coordinates
        half = self.sqrt[0]
        B, _ = np.linalg.qr(half @ X[:, : self.dim])
        Bp, _ = np.linalg.qr(half @ X[:, self.dim :])
        return B, Bp

    def semi_axes(self) -> NDArray:
        """The ellipsoid's semi-axis lengths (ascending), SI units mixed."""
        return 1.0 / np.sqrt(np.linalg.eigvalsh(self.A))[::-1]


def _scaling(length: float) -> NDArray:
    return np.concatenate([np.ones(3), np.full(3, 1.0 / length)])


def fit_ellipsoid(
    samples: ArrayLike,
    length: float = 1.0,
    *,
    friction: PatchFriction | None = None,
    eps: float = 1e-3,
    dim_tol: float = 1e-8,
    convex: bool = False,
) -> LimitSurface:
    """Fit ``w^T A w = 1`` to wrench samples (sec. IV-C.2).

    The samples (torques divided by ``length``) are rotated to their principal axes (PCA of
    the second moment, since the ellipsoid is centred at the origin); directions whose
    variance is below ``dim_tol`` times the largest are dropped, the quadric is fitted in
    the rest by linear least squares, and the dropped axes get the length ``eps`` times the
    longest fitted axis. A fitted quadric that is not positive definite (a hyperboloid,
    from too few or badly spread samples) is replaced by the moment ellipsoid, the inverse
    second moment scaled so the samples average ``w^T A w = 1``, and ``method`` says so.
    With ``convex`` the least-squares problem is solved with the matrix constrained
    positive definite instead (a semidefinite program, Clarabel: ``B >= 1e-6 lambda_max``
    of the moment ellipsoid's matrix), Xu et al.'s fit "via convex optimization", which
    never needs the fallback (``method`` ``"convex"``).

    With ``friction``, each principal semi-axis of the fit is then scaled to the exact
    support ``h`` in its direction. This calibration is this library's addition to the
    paper's fit: a least-squares ellipsoid through samples of a surface that is not an
    ellipsoid falls 3-6 % short of its extreme points, while calibrated, a flat disc's
    ellipsoid has exactly ``|f_t| = mu N`` and ``tau_max = 2/3 mu N a``.

    Raises:
        InvalidInputError: fewer samples than unknowns of the fit, or all samples zero.
    """
    W = np.asarray(samples, dtype=float)
    if W.ndim != 2 or W.shape[1] != 6:
        raise InvalidInputError(f"samples: expected (k, 6) wrenches, got shape {W.shape}")
    S = _scaling(length)
    Ws = W * S
    lam, V = np.linalg.eigh(Ws.T @ Ws / len(Ws))
    lam, V = lam[::-1], V[:, ::-1]
    if not lam[0] > 0:
        raise InvalidInputError("samples: all wrenches are zero (no friction)")
    dim = int(np.sum(lam > dim_tol * lam[0]))
    n_unknown = dim * (dim + 1) // 2
    if len(W) < n_unknown:
        raise InvalidInputError(
            f"samples: {len(W)} wrenches cannot fit a {dim}D ellipsoid ({n_unknown} unknowns)"
        )
    Y = Ws @ V[:, :dim]
    iu, ju = np.triu_indices(dim)
    design = Y[:, iu] * Y[:, ju] * np.where(iu == ju, 1.0, 2.0)
    if convex:
        B, method = _convex_fit(Y), "convex"
    else:
        coef, *_ = np.linalg.lstsq(design, np.ones(len(Y)), rcond=None)
        B = np.zeros((dim, dim))
        B[iu, ju] = coef
        B[ju, iu] = coef
        method = "least-squares"
        if np.linalg.eigvalsh(B)[0] <= 0.0:
            B, method = _moment_matrix(Y), "moment"
    if friction is not None:
        # Calibrate: keep the fitted orientation and shape, and scale each principal axis
        # to the exact support in its direction, so that the ellipsoid touches the exact
        # set's extreme points there (Howe & Cutkosky's construction, generalised).
        _, Qb = np.linalg.eigh(B)
        h = friction.support((V[:, :dim] @ Qb).T * S)
        if np.all(h > 0):
            B = (Qb / h**2) @ Qb.T
            method += "+calibrated"
    longest = float(1.0 / np.sqrt(np.linalg.eigvalsh(B)[0]))
    e = eps * longest
    As = V[:, :dim] @ B @ V[:, :dim].T + V[:, dim:] @ V[:, dim:].T / (e * e)
    A = S[:, None] * As * S[None, :]
    A = 0.5 * (A + A.T)
    r = np.einsum("ki,ij,kj->k", W, A, W) - 1.0
    return LimitSurface(A, dim, e, float(length), method, float(np.sqrt(np.mean(r * r))))


def _moment_matrix(Y: NDArray) -> NDArray:
    """The inverse second moment of the samples ``Y``, scaled so that they average
    ``y^T B y = 1``."""
    B = np.linalg.inv(Y.T @ Y / len(Y))
    return B / np.mean(np.einsum("ki,ij,kj->k", Y, B, Y))


def _convex_fit(Y: NDArray) -> NDArray:
    """``argmin_B sum_i (y_i^T B y_i - 1)^2`` subject to ``B - delta I`` positive
    semidefinite, ``delta`` 1e-6 of the moment matrix's largest eigenvalue: a quadratic
    objective over :func:`~wrenchspace.solvers.svec` ``(B)``, one PSD cone (Clarabel).

    Raises:
        SolverError: the program failed.
    """
    from .solvers import PSDCone, QPProblem, smat, solve_qp, svec_indices

    n = Y.shape[1]
    rows, cols = svec_indices(n)
    # y^T B y = sum_k D_k svec(B)_k: y_i^2 on the diagonal, sqrt(2) y_i y_j off it
    D = Y[:, rows] * Y[:, cols] * np.where(rows == cols, 1.0, np.sqrt(2.0))
    m = D.shape[1]
    delta = 1e-6 * float(np.linalg.eigvalsh(_moment_matrix(Y))[-1])
    offset = np.where(rows == cols, delta, 0.0)  # svec(delta I)
    cone = PSDCone(np.eye(m), -offset, n)
    prob = QPProblem(
        P=2.0 * D.T @ D,
        q=-2.0 * D.T @ np.ones(len(D)),
        F=np.zeros((0, m)),
        h=np.zeros(0),
        E=np.zeros((0, m)),
        e=np.zeros(0),
        cones=(cone,),
    )
    return smat(solve_qp(prob, solver="clarabel").x, n)


@cache
def _unit_set(n: int) -> tuple[NDArray, float, NDArray]:
    """The unit directions, their hull's inradius and the tangent polytope's vertices (the
    polar of the hull: facet ``a.u + b = 0`` gives the vertex ``a / -b``), from one Qhull
    call, cached."""
    eye = np.eye(6)
    axes = np.vstack([eye, -eye])
    if n == 136:
        pairs = [
            (a * eye[i] + b * eye[j]) / np.sqrt(2)
            for i, j in itertools.combinations(range(6), 2)
            for a, b in itertools.product((1, -1), repeat=2)
        ]
        corners = np.array(list(itertools.product((1, -1), repeat=6))) / np.sqrt(6)
        U = np.vstack([axes, pairs, corners])
    else:
        U = np.vstack([axes, sample_unit_vectors(n - 12, np.random.default_rng(6), dim=6)])
    eq = ConvexHull(U).equations
    return U, float(-np.max(eq[:, -1])), eq[:, :-1] / (-eq[:, -1:])


def unit_directions(n: int = 136) -> tuple[NDArray, float]:
    """Evenly spread unit vectors of R^6 and the inradius of their hull.

    ``n = 136`` (the default) is the structured set of the 12 axes, the 60 normalised
    ``+-e_i +- e_j`` and the 64 normalised ``(+-1, ..., +-1)``, whose hull has inradius
    0.789 (tangent planes at these points over-reach the sphere by at most 27 %). Other
    ``n`` take the 12 axes and ``n - 12`` seeded uniform directions. Computed once (Qhull,
    about 60 ms for 136) and cached.
    """
    U, inradius, _ = _unit_set(_validate.integer("planes", n, minimum=12))
    return U, inradius


@cache
def _subspace_set(k: int, n: int) -> tuple[NDArray, float, NDArray]:
    """For a fitted subspace of dimension ``k < 6``: ``n - 2 (6 - k)`` evenly spread unit
    vectors of R^k (a circle, the Fibonacci sphere, or for 4 and 5 the structured set of
    :func:`unit_directions` in k dimensions filled up with seeded uniform directions),
    their hull's inradius and its polar's vertices. Cached."""
    from .geometry import fibonacci_sphere

    m = n - 2 * (6 - k)
    if k == 1:
        C = np.array([[1.0], [-1.0]])
    elif k == 2:
        t = 2 * np.pi * np.arange(m) / m
        C = np.column_stack([np.cos(t), np.sin(t)])
    elif k == 3:
        C = fibonacci_sphere(m)
    else:
        # the structured set of unit_directions in k dimensions, then a seeded fill
        eye = np.eye(k)
        pairs = [
            (a * eye[i] + b * eye[j]) / np.sqrt(2)
            for i, j in itertools.combinations(range(k), 2)
            for a, b in itertools.product((1, -1), repeat=2)
        ]
        corners = np.array(list(itertools.product((1, -1), repeat=k))) / np.sqrt(k)
        C = np.vstack([eye, -eye, pairs, corners])
        if m > len(C):
            fill = sample_unit_vectors(m - len(C), np.random.default_rng(6), dim=k)
            C = np.vstack([C, fill])
    if k == 1:
        return C, 1.0, C.copy()
    eq = ConvexHull(C).equations
    return C, float(-np.max(eq[:, -1])), eq[:, :-1] / (-eq[:, -1:])


def _plane_directions(surface: LimitSurface, planes: int) -> tuple[NDArray, NDArray, float]:
    """The unit ``u_i`` of :func:`tangent_planes` (whitened coordinates, ``x = A^{-1/2} u``),
    the vertices of the polar of their hull, and its inradius in the fitted subspace.

    A fit of full dimension takes :func:`unit_directions`. A fit of a flat patch spans
    3 of the 6 dimensions (``f_x, f_y, tau_z``; the others are the fit's ``eps`` axes):
    spreading all the planes over 6D puts few of them in that 3D slice, and between them
    the polytope reaches 8 % beyond the ellipsoid there (a tangential load between the
    planes). So the planes go where the set lives: ``planes - 2 (6 - k)`` evenly spread
    over the ``k``-dimensional subspace (its image under ``A^{1/2}``, orthogonal to the
    ``eps`` axes), and one each way along the ``eps`` axes. The polytope is then the
    subspace polytope times a box along the ``eps`` axes."""
    k = surface.dim
    if k >= 6:
        U, inradius, vertices = _unit_set(planes)
        return U, vertices, inradius
    C, inradius, Pv = _subspace_set(k, planes)
    B, Bp = surface.whitened_subspace
    corners = np.array(list(itertools.product((1.0, -1.0), repeat=6 - k)))
    U = np.vstack([C @ B.T, Bp.T, -Bp.T])
    vertices = (Pv @ B.T)[:, None, :] + (corners @ Bp.T)[None, :, :]
    return U, vertices.reshape(-1, 6), inradius


def tangent_planes(surface: LimitSurface, planes: int = 136) -> tuple[NDArray, NDArray]:
    """Even resampling and tangent planes (sec. IV-C.3).

    Points ``x_i = A^{-1/2} u_i`` for evenly spread unit ``u_i`` (even in the ellipsoid's
    own metric, so the result does not depend on its shape or units; spread over the
    fitted subspace, :func:`_plane_directions`) and their outward normals ``A x_i``;
    ``{z : z^T A x_i <= 1}`` contains the ellipsoid.

    Returns:
        ``(points, normals)``, each ``(planes, 6)``.
    """
    U, _, _ = _plane_directions(surface, _validate.integer("planes", planes, minimum=12))
    half, inv_half = surface.sqrt
    return U @ inv_half, U @ half


def tangent_polytope_vertices(surface: LimitSurface, planes: int = 136) -> NDArray:
    """Vertices of the tangent-plane polytope of :func:`tangent_planes` (patch frame)."""
    _, vertices, _ = _plane_directions(surface, _validate.integer("planes", planes, minimum=12))
    return vertices @ surface.sqrt[1]


def plane_inradius(surface: LimitSurface, planes: int = 136) -> float:
    """The inradius of the plane directions' hull in the fitted subspace: the tangent
    polytope reaches at most ``1 / inradius`` times the ellipsoid there."""
    return _plane_directions(surface, _validate.integer("planes", planes, minimum=12))[2]


def limit_surface(
    patch: ContactPatch,
    mu: float,
    *,
    k1: int = 100,
    k2: int = 40,
    r: float | None = None,
    rng: RNG = 0,
    sampler: str = "6dfc",
    calibrate: bool = True,
) -> tuple[LimitSurface, PatchFriction]:
    """Sample and fit the friction ellipsoid of ``patch`` (unit closing force).

    ``calibrate=False`` gives the paper's plain least-squares fit (sec. IV-C.2);
    ``sampler`` is one of :data:`SAMPLERS` (``"xu"``: ``k1 + k2`` wrenches kept, fitted
    with the positive definite constraint)."""
    friction = PatchFriction.from_patch(patch, mu)
    sampler = _validate.choice("sampler", sampler, SAMPLERS)
    if sampler == "6dfc":
        W = sample_6dfc(friction, k1, k2, r, rng)
    elif sampler == "dense":
        side = max(int(np.ceil(np.sqrt(k1 + k2))), 1)
        W = sample_dense(friction, side, side, r)
    else:
        W = sample_xu(friction, k1 + k2, r)
    cal = friction if calibrate else None
    return fit_ellipsoid(W, friction.length, friction=cal, convex=sampler == "xu"), friction


#: :func:`limit_surface`'s samplers: the paper's (sec. IV-C.1), the dense twist grid, and
#: Xu et al.'s dense-then-downsampled wrenches with their convex fit (:func:`sample_xu`).
SAMPLERS = ("6dfc", "dense", "xu")


#: Directions on which :func:`conservative_surface` checks a linearisation against the
#: exact support function (seeded, so the result does not depend on the caller's rng).
CONSERVATIVE_PROBES = 400


def _exact_subspace(friction: PatchFriction, n: int, rng) -> tuple[NDArray, NDArray]:
    """An orthonormal basis ``(k, 6)`` of the subspace the exact set spans (torques scaled
    by the patch's length), and unit directions in it, in that basis (``(n + j, k)``):
    ``n`` seeded uniform ones and the patch frame's force and scaled torque axes both
    ways (``j <= 12``; those orthogonal to the subspace left out).

    The set is the image of the pieces' unit friction discs under
    ``(u_t) -> sum_t w_t M_t^T u_t``, so it spans the range of
    ``G = sum_t w_t^2 M_t^T M_t`` (scaled): its eigenvectors, largest first, whose
    eigenvalues exceed 1e-12 of the largest (extents above 1e-6 of the longest). The
    directions are 6-D ones projected into the subspace (a uniform 6-D direction projects
    to a uniform one of the subspace), so they do not depend on which basis ``eigh``
    picks where ``G`` has equal eigenvalues, as a symmetric patch's has: the fits are
    then the same whatever the patch's pose."""
    rng = np.random.default_rng(rng)
    S = friction.scaling
    Mw = friction._maps[1] * S  # rows w_t M_t, columns scaled
    lam, vecs = np.linalg.eigh(Mw.T @ Mw)
    lam, vecs = lam[::-1], vecs[:, ::-1]
    basis = vecs[:, lam > 1e-12 * max(float(lam[0]), 1e-300)].T
    d = np.vstack([sample_unit_vectors(n, rng, dim=6), np.eye(6), -np.eye(6)])
    q = d @ basis.T
    norm = np.sqrt(np.einsum("ij,ij->i", q, q))
    keep = np.ones(len(q), dtype=bool)
    keep[n:] = norm[n:] > 1e-6  # an axis orthogonal to the subspace
    return basis, q[keep] / norm[keep, None]


def _exact_subspace_directions(friction: PatchFriction, n: int, rng) -> NDArray:
    """Raw-wrench directions, uniform (torques scaled by the patch's length) in the
    subspace the exact set spans, plus the patch frame's axes projected into it, both ways
    (:func:`_exact_subspace`)."""
    basis, q = _exact_subspace(friction, n, rng)
    return (q @ basis) * friction.scaling


#: Directions of the exact support function that :func:`fit_support` fits (seeded).
SUPPORT_DIRECTIONS = 400


def fit_support(
    friction: PatchFriction, eps: float = 1e-3, calibrate: bool = False
) -> LimitSurface:
    """The ellipsoid whose support function best matches the exact one: ``M = A^{-1}``
    (torques scaled by the patch's length) minimising ``sum_i (d_i^T M d_i - h(d_i)^2)^2``
    over :data:`SUPPORT_DIRECTIONS` seeded unit directions ``d_i`` of the subspace the
    exact set spans and its axes both ways, a linear least-squares problem in the
    entries of ``M``; the axes outside the subspace get ``eps`` of the longest.

    This library's alternative to the paper's fit (sec. IV-C.2 fits points sampled on
    the surface): the support function is known exactly (:meth:`PatchFriction.support`),
    so the fit needs no random sampler, does not depend on a seed, and weighs every
    direction of the set alike. With ``calibrate`` each principal axis is then scaled to
    the exact support along it, as :func:`fit_ellipsoid` does (a flat pad's ellipsoid is
    then the soft point's, ``mu`` and the exact pure-spin torque; but the over-reach
    between the axes comes back, so the area models do not). ``method`` is
    ``"support"`` (``"+clamped"`` when an eigenvalue of the fit had to be lifted to keep it
    an ellipsoid, ``"+calibrated"``)."""
    S = friction.scaling
    basis, q = _exact_subspace(friction, SUPPORT_DIRECTIONS, 17)
    h = friction.support((q @ basis) * S)
    k = len(basis)
    iu, ju = np.triu_indices(k)
    design = q[:, iu] * q[:, ju] * np.where(iu == ju, 1.0, 2.0)
    coef, *_ = np.linalg.lstsq(design, h * h, rcond=None)
    M = np.zeros((k, k))
    M[iu, ju] = coef
    M[ju, iu] = coef
    lam, Q = np.linalg.eigh(M)
    method = "support"
    if lam[0] <= 1e-6 * lam[-1]:
        lam = np.maximum(lam, 1e-6 * lam[-1])
        method += "+clamped"
    if calibrate:  # each principal axis (q = Q[:, i]) to the exact support along it
        axis_h = friction.support((Q.T @ basis) * S)
        if np.all(axis_h > 0):
            lam = axis_h * axis_h
            method += "+calibrated"
    B = (Q / lam) @ Q.T  # the ellipsoid's matrix in the subspace
    e = eps * float(np.sqrt(lam[-1]))
    rest = np.eye(6) - basis.T @ basis
    As = basis.T @ B @ basis + rest / (e * e)
    A = S[:, None] * As * S[None, :]
    A = 0.5 * (A + A.T)
    fitted = np.sqrt(np.einsum("ki,ij,kj->k", q, (Q * lam) @ Q.T, q))
    ratio = fitted / np.maximum(h, 1e-300)
    return LimitSurface(
        A, k, e, float(friction.length), method, float(np.sqrt(np.mean((ratio - 1.0) ** 2)))
    )


def conservative_surface(
    surface: LimitSurface, friction: PatchFriction, planes: int = 136
) -> LimitSurface:
    """``surface`` shrunk so that its tangent-plane polytope (:func:`tangent_planes`,
    ``planes`` of them, what the QP uses) reaches no further than the exact set along
    :data:`CONSERVATIVE_PROBES` seeded directions of the exact set's subspace and its
    axes: the ellipsoid times ``c = min(1, min_d h(d) / h_P(d))``, ``h_P`` the
    polytope's support (its largest vertex along ``d``). Along the axes the exact set
    does not span (a flat patch's tangent torques) the polytope keeps the fit's
    ``eps``. ``method`` records ``c``."""
    d = _exact_subspace_directions(friction, CONSERVATIVE_PROBES, 15)
    vertices = tangent_polytope_vertices(surface, planes)
    reach = np.max(d @ vertices.T, axis=1)
    h = friction.support(d)
    c = float(min(1.0, np.min(h / np.maximum(reach, 1e-300))))
    return LimitSurface(
        surface.A / (c * c),
        surface.dim,
        surface.eps,
        surface.length,
        f"{surface.method}+conservative({c:.4f})",
        surface.residual,
    )


def ellipsoid_error(
    surface: LimitSurface, friction: PatchFriction, n: int = 2000, rng: RNG = 0
) -> dict[str, float]:
    """How far the fitted ellipsoid is from the exact set, in support-function terms.

    Over ``n`` directions uniform in the (torque-scaled) principal subspace of the exact
    set, the ratio ``sqrt(d^T A^-1 d) / h(d)``: 1 where they agree, above 1 where the
    ellipsoid over-reaches. Returns its min, max and RMS deviation from 1.
    """
    d = _exact_subspace_directions(friction, n, rng)
    ratio = surface.support(d) / friction.support(d)
    return {
        "min_ratio": float(ratio.min()),
        "max_ratio": float(ratio.max()),
        "rms": float(np.sqrt(np.mean((ratio - 1.0) ** 2))),
    }
