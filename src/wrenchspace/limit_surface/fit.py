"""The fitted limit surface (:class:`LimitSurface`): the ellipsoid fits (least squares on
samples, convex, or to the exact support function), the conservative variant and the
fit's error against the exact set."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from .._validate import RNG
from ..errors import InvalidInputError
from ..geometry import sample_unit_vectors
from ..patch import ContactPatch
from .exact import (
    PatchFriction,
    torque_scaling,
)
from .planes import (
    tangent_polytope_vertices,
)
from .sampling import sample_6dfc, sample_dense, sample_xu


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
        S = torque_scaling(self.length)
        _, V = np.linalg.eigh(self.A / np.outer(S, S))
        # An eigenvector's sign is arbitrary (LAPACK's can flip with a change in the last
        # digit), and the plane directions of a subspace are not symmetric under every
        # reflection (the Fibonacci sphere of a flat patch's 3D set): fix each sign (the
        # largest entry positive) and take the QR factors with a positive diagonal, so
        # that the planes depend on A alone. Without it two triangulations of one patch
        # gave A equal to 1e-6 and load margins 9 % apart.
        V = V * np.where(V[np.argmax(np.abs(V), axis=0), np.arange(6)] < 0, -1.0, 1.0)
        X = V / S[:, None]  # the axes in SI coordinates
        half = self.sqrt[0]
        # The eps axes share one eigenvalue by construction (and a symmetric pad's fitted
        # axes can), so eigh's basis of them is any rotation of another: take the frame's
        # own axes instead (each SI axis, torque scaled, in order, as it lies in the
        # subspace; a flat patch's are f_x, f_y, tau_z and f_z, tau_x, tau_y), completed
        # by the eigenvectors if they do not span it.
        axes = half / S[None, :]
        B0 = _qr_positive(half @ X[:, : self.dim])
        Bp0 = _qr_positive(half @ X[:, self.dim :])
        return _canonical_basis(B0, axes, B0), _canonical_basis(Bp0, axes, Bp0)

    def semi_axes(self) -> NDArray:
        """The ellipsoid's semi-axis lengths (ascending), SI units mixed."""
        return 1.0 / np.sqrt(np.linalg.eigvalsh(self.A))[::-1]


def _canonical_basis(basis: NDArray, axes: NDArray, fallback: NDArray) -> NDArray:
    """An orthonormal basis of the span of ``basis`` (orthonormal columns) made of the
    columns of ``axes`` projected on it, in order, each kept if at least a tenth of it lies
    in the span beyond the axes already kept (Gram-Schmidt); ``fallback``'s columns fill
    in if the axes do not span it. The same subspace gives the same basis, whatever
    ``basis`` it came as."""
    k = basis.shape[1]
    kept: list[NDArray] = []
    for v in [*axes.T, *fallback.T]:
        if len(kept) == k:
            break
        r = basis @ (basis.T @ v)
        for q in kept:
            r = r - (q @ r) * q
        n = float(np.linalg.norm(r))
        if n > 0.1 * float(np.linalg.norm(v)):
            kept.append(r / n)
    return np.column_stack(kept) if kept else basis[:, :0]


def _qr_positive(M: NDArray) -> NDArray:
    """The orthonormal factor ``Q`` of ``M = Q R`` with ``R``'s diagonal non-negative (the
    Gram-Schmidt basis of ``M``'s columns, unique where they are independent)."""
    Q, R = np.linalg.qr(M)
    return Q * np.where(np.diag(R) < 0, -1.0, 1.0)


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
    S = torque_scaling(length)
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
    from ..solvers import PSDCone, QPProblem, smat, solve_qp, svec_indices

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


def _directions(n: int, rng: np.random.Generator) -> NDArray:
    """``n`` uniform unit 6-D directions from ``rng``, then the six axes both ways."""
    return np.vstack([sample_unit_vectors(n, rng, dim=6), np.eye(6), -np.eye(6)])


@lru_cache(maxsize=16)
def _seeded_directions(n: int, seed: int) -> NDArray:
    """:func:`_directions` of a seed, computed once (read-only; the fixed seeds of the fits
    and probes, and a few of the callers')."""
    d = _directions(n, np.random.default_rng(seed))
    d.flags.writeable = False
    return d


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
    S = friction.scaling
    Mw = friction._maps[1] * S  # rows w_t M_t, columns scaled
    lam, vecs = np.linalg.eigh(Mw.T @ Mw)
    lam, vecs = lam[::-1], vecs[:, ::-1]
    basis = vecs[:, lam > 1e-12 * max(float(lam[0]), 1e-300)].T
    if isinstance(rng, int):  # the fits' and probes' fixed seeds: drawn once
        d = _seeded_directions(n, rng)
    else:
        d = _directions(n, np.random.default_rng(rng))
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
