"""Area contact models of a compliant pad's contact patch (6DFC paper, sec. IV and V-A).

Each model turns a :class:`~wrenchspace.patch.ContactPatch` (with the friction
coefficient and the jaw's largest closing force ``f_C,max``) into placed
:class:`~wrenchspace.contacts.base.Contact` s whose wrench sets every metric consumes:

- :class:`SoftPointFromPatch` ("Point", sec. V-A.1): one soft point contact at the
  pressure centre along the patch's mean normal, normal force up to ``f_C,max``; its
  torsional coefficient ``gamma`` is, by default, the patch's exact pure-spin torque per
  newton of normal force.
- :class:`Reach` (sec. V-A.2, Danielczuk et al.): every patch triangle (or the ``k``
  largest) its own soft point contact with normal force up to its share of ``f_C,max``
  and the torsion of a uniform disc of the triangle's area.
- :class:`MaxForceEllipsoid` (MFE, sec. V-A.3): the 6D friction ellipsoid of the patch at
  the fixed closing force ``f_C,max``, centred at ``f_C,max f_N``.
- :class:`FrictionCone6D` (6DFC, sec. IV-B, eq. IV.2): the cone of ellipsoids
  ``(w - f_C f_N)^T A (w - f_C f_N) <= f_C^2``, ``0 <= f_C <= f_C,max``, linearised by
  tangent planes (sec. IV-C.4) as ``z^T A x_i - f_C (1 + f_N^T A x_i) <= 0``, so that
  the grasp's QP runs over ``[z_1, f_C,1, z_2, f_C,2]`` (eq. IV.3); or exact, as the
  second-order cone ``||A^{1/2} (z - f_C f_N)|| <= f_C``.
- :class:`ExactPatch` ("6dfc-exact"): the 6D friction cone without the fit, the exact
  Coulomb wrench set of the patch that the ellipsoid approximates,
  ``f_C (f_N + sum_t D_t)``, ``0 <= f_C <= f_C,max``, with ``D_t`` triangle ``t``'s
  friction disc of radius ``mu f_N,t`` in its plane at its point: one second-order cone
  per (sub)triangle (:class:`PatchCone`).

The ellipsoid models share :class:`EllipsoidCone`, the placed contact model built from a
fitted :class:`~wrenchspace.limit_surface.LimitSurface`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, ClassVar, Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from .. import _validate
from .._validate import RNG
from ..errors import InvalidInputError
from ..geometry import contact_frame
from ..limit_surface import (
    SAMPLERS,
    LimitSurface,
    PatchFriction,
    conservative_surface,
    fit_support,
    limit_surface,
    plane_inradius,
    tangent_planes,
    tangent_polytope_vertices,
    unit_directions,
)
from ..patch import ContactPatch
from .base import Contact, ContactModel, SecondOrderCone, WrenchSet
from .soft_point import SoftLinearisation, SoftPoint

#: The fitted area models' linearisations: the ellipsoid's tangent planes, or the ellipsoid.
AreaLinearisation = Literal["tangent-planes", "exact"]

__all__ = [
    "AREA_MODELS",
    "PAPER_SETTINGS",
    "AreaLinearisation",
    "AreaModel",
    "AtMaxForce",
    "EllipsoidCone",
    "ExactPatch",
    "FrictionCone6D",
    "MaxForceEllipsoid",
    "PatchCone",
    "Reach",
    "SoftPointFromPatch",
    "area_model",
    "area_models",
    "paper_model",
    "register_model",
]

_VARIABLES = ("fx", "fy", "fz", "tx", "ty", "tz")
#: Smallest torsional coefficient of a soft point made from a patch, metres: the torsion a
#: micrometre-wide contact resists is nil, and a smaller ``gamma`` scales the contact's
#: constraint rows by ``1 / gamma`` beyond what the QP solvers handle.
MIN_GAMMA = 1e-6


class AreaModel(Protocol):
    """What every area contact model offers: contacts for a patch."""

    name: ClassVar[str]

    def contacts(
        self, patch: ContactPatch, mu: float, max_force: float, rng: RNG = 0
    ) -> tuple[Contact, ...]:
        """The placed contacts that model ``patch`` (object frame)."""
        ...


# ------------------------------------------------------------------ ellipsoid cones


@dataclass(frozen=True, eq=False)
class EllipsoidCone:
    """The 6D friction cone (or, with ``fixed_load``, the ellipsoid at ``max_force``) of a
    patch, in the patch frame.

    Attributes:
        surface: the friction ellipsoid ``{w : w^T A w <= 1}`` at unit closing force.
        normal_wrench: ``f_N`` (``(6,)``), the normal pressure's wrench at unit force.
        max_force: ``f_C,max``, newtons.
        fixed_load: MFE (the closing force is ``max_force``) instead of 6DFC.
        planes: number of tangent planes (:func:`~wrenchspace.limit_surface.tangent_planes`).
        linearisation: ``"tangent-planes"`` (outer, the paper's) or ``"exact"``.
    """

    surface: LimitSurface
    normal_wrench: NDArray
    max_force: float
    fixed_load: bool = False
    planes: int = 136
    linearisation: AreaLinearisation = "tangent-planes"

    def __post_init__(self) -> None:
        _validate.choice("linearisation", self.linearisation, ("tangent-planes", "exact"))
        object.__setattr__(
            self, "max_force", _validate.real("max_force", self.max_force, minimum=0, strict=True)
        )

    def wrench_set(self) -> WrenchSet:
        """Variables ``(fx, fy, fz, tx, ty, tz[, fC])``; ``fC`` unless the load is fixed."""
        fN, F = self.normal_wrench, self.max_force
        half = self.surface.sqrt[0]
        points, normals = tangent_planes(self.surface, self.planes)
        inradius = plane_inradius(self.surface, self.planes)
        exact = self.linearisation == "exact"
        if exact:  # V-view: the points on the ellipsoid (inner)
            gens = fN + points
            error, kind = 1.0 - inradius, "exact"
        else:  # V-view = H-view: the tangent-plane polytope's vertices (outer)
            gens = fN + tangent_polytope_vertices(self.surface, self.planes)
            error, kind = 1.0 / inradius - 1.0, "outer"
        if self.fixed_load:
            n = 6
            W = np.eye(6)
            cones: tuple[SecondOrderCone, ...]
            variables: tuple[str, ...]
            if exact:
                C = np.vstack([np.zeros((1, 6)), half])
                d = np.concatenate([[F], -F * (half @ fN)])
                F_, h, cones = np.zeros((0, 6)), np.zeros(0), (SecondOrderCone(C, d),)
            else:
                F_, h, cones = normals, F * (1.0 + normals @ fN), ()
            variables = _VARIABLES
        else:
            n = 7
            W = np.hstack([np.eye(6), np.zeros((6, 1))])
            bounds = np.zeros((2, 7))
            bounds[0, 6], bounds[1, 6] = -1.0, 1.0
            if exact:
                C = np.zeros((7, 7))
                C[0, 6] = 1.0
                C[1:, :6] = half
                C[1:, 6] = -half @ fN
                F_, h = bounds, np.array([0.0, F])
                cones = (SecondOrderCone(C, np.zeros(7)),)
            else:
                rows = np.hstack([normals, -(1.0 + normals @ fN)[:, None]])
                F_ = np.vstack([rows, bounds])
                h = np.concatenate([np.zeros(len(rows)), [0.0, F]])
                cones = ()
            variables = (*_VARIABLES, "fC")
        return WrenchSet(
            W=W,
            F=F_,
            h=h,
            E=np.zeros((0, n)),
            e=np.zeros(0),
            cones=cones,
            generators=gens,
            max_force=F,
            linearisation=kind,
            error=float(error),
            variables=variables,
            fixed_load=self.fixed_load,
            # the tangent points on the ellipsoid (inner; ``planes`` of them), for hulls
            hull_generators=fN + points,
        )

    def exact(self) -> EllipsoidCone:
        """The same cone with its exact (second-order cone) constraint."""
        return replace(self, linearisation="exact")


@dataclass(frozen=True, eq=False)
class PatchCone:
    """The exact frictional wrench cone of a patch, patch frame: wrenches
    ``f_C f_N + sum_t [u_t; p_t x u_t]`` with ``u_t`` in triangle ``t``'s tangent plane,
    ``||u_t|| <= mu f_N,t f_C`` (its Coulomb disc) and ``0 <= f_C <= f_C,max``.

    The pressure keeps its shape as the closing force changes (the 6DFC paper's cone,
    sec. IV-B: every triangle's normal force is ``f_C`` times its share at unit force).
    The set's support function is ``f_C,max max(0, d . f_N + h(d))`` with ``h`` the
    limit surface's (:class:`~wrenchspace.limit_surface.PatchFriction`).

    Attributes:
        friction: the patch's friction at unit closing force (its triangles subdivided,
            :func:`~wrenchspace.limit_surface.refined_patch`).
        normal_wrench: ``f_N`` (``(6,)``).
        max_force: ``f_C,max``, newtons.
        planes: number of directions whose support points make the V-view (inner; its
            shortfall between them is not bounded, so the wrench set's ``error`` is NaN).
    """

    friction: PatchFriction
    normal_wrench: NDArray
    max_force: float
    planes: int = 136

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "max_force", _validate.real("max_force", self.max_force, minimum=0, strict=True)
        )

    def tangent_bases(self) -> tuple[NDArray, NDArray]:
        """``(m, 3)`` twice: each piece's tangent axes (its contact frame's x and y,
        :func:`~wrenchspace.geometry.contact_frame`)."""
        R, _ = contact_frame(self.friction.points, self.friction.normals)
        return R[:, :, 0], R[:, :, 1]

    def wrench_set(self) -> WrenchSet:
        """Variables ``(u_1, v_1, ..., u_m, v_m, fC)``: each piece's friction in its
        tangent basis divided by ``mu f_N,t`` (its disc's radius per newton of closing
        force), then the closing force."""
        import scipy.sparse as sp

        fr, F = self.friction, self.max_force
        m = len(fr.weights)
        b1, b2 = self.tangent_bases()
        p = fr.points
        # Each piece's friction in units of its disc's radius per newton of closing force,
        # (u_t, v_t) = friction / (mu f_N,t), so that every cone reads
        # ||(u_t, v_t)|| <= fC with unit coefficients (pieces of a sliver patch weigh
        # 1e-4 of the patch: unscaled, Clarabel stalls on such grasps).
        wt = fr.weights
        W = np.zeros((6, 2 * m + 1))
        W[:3, 0:-1:2], W[:3, 1:-1:2] = (b1 * wt[:, None]).T, (b2 * wt[:, None]).T
        W[3:, 0:-1:2] = (np.cross(p, b1) * wt[:, None]).T
        W[3:, 1:-1:2] = (np.cross(p, b2) * wt[:, None]).T
        W[:, -1] = self.normal_wrench
        # cone t: (fC, u_t, v_t) in Q^3
        rows = np.concatenate([3 * np.arange(m), 3 * np.arange(m) + 1, 3 * np.arange(m) + 2])
        cols = np.concatenate([np.full(m, 2 * m), 2 * np.arange(m), 2 * np.arange(m) + 1])
        C = sp.csr_matrix((np.ones(3 * m), (rows, cols)), shape=(3 * m, 2 * m + 1))
        bounds = np.zeros((2, 2 * m + 1))
        bounds[0, -1], bounds[1, -1] = -1.0, 1.0
        U, _ = unit_directions(self.planes)
        gens = self.normal_wrench + fr.support_points(U * fr.scaling)
        return WrenchSet(
            W=W,
            F=bounds,
            h=np.array([0.0, F]),
            E=np.zeros((0, 2 * m + 1)),
            e=np.zeros(0),
            cones=(SecondOrderCone(C, np.zeros(3 * m), (3,) * m),),
            generators=gens,
            max_force=F,
            linearisation="exact",
            error=float("nan"),
            variables=(*(f"{c}{t}" for t in range(m) for c in "uv"), "fC"),
        )

    def exact(self) -> PatchCone:
        """Itself: the set is already exact."""
        return self


@dataclass(frozen=True)
class ExactPatch:
    """6DFC without the fit ("6dfc-exact"): each patch as its exact Coulomb cone
    (:class:`PatchCone`), one second-order cone per triangle piece, solved by Clarabel.

    Attributes:
        planes: directions of the V-view's support points (hull metrics).
    """

    planes: int = 136

    name: ClassVar[str] = "6dfc-exact"

    def contacts(
        self, patch: ContactPatch, mu: float, max_force: float, rng: RNG = 0
    ) -> tuple[Contact, ...]:
        """One :class:`PatchCone` at the patch frame."""
        model = PatchCone(
            PatchFriction.from_patch(patch, mu), patch.normal_wrench, max_force, self.planes
        )
        return (Contact(model, patch.R, patch.p),)


@dataclass(frozen=True)
class _EllipsoidRecipe:
    """How the ellipsoid models sample and fit a patch's limit surface.

    Attributes:
        k1, k2: rotations and translations of the 6DFC sampler (sec. IV-C.1).
        r: radius about the pressure centre for the rotation axes, metres (default the
            patch radius).
        sampler: ``"6dfc"``, ``"dense"`` (the twist grid, ``~k1 + k2`` wrenches) or
            ``"xu"`` (Xu et al.'s pipeline: the grid sampled densely, downsampled to
            ``k1 + k2`` wrenches and fitted constrained positive definite;
            :func:`~wrenchspace.limit_surface.sample_xu`).
        calibrate: scale the fitted principal axes to the exact support function
            (:func:`~wrenchspace.limit_surface.fit_ellipsoid`); ``False`` is the paper's
            plain least-squares fit.
        planes: tangent planes of the linearisation.
        linearisation: ``"tangent-planes"`` or ``"exact"``.
        conservative: shrink the ellipsoid until its tangent-plane polytope stays within
            the patch's exact Coulomb set along probe directions
            (:func:`~wrenchspace.limit_surface.conservative_surface`): the model then
            does not claim more than its contact holds, beyond the probes' spacing.
        fit: ``"support"`` (default): the ellipsoid fitted to the exact support function
            in seeded directions (:func:`~wrenchspace.limit_surface.fit_support`; no
            sampler, the same answer whatever ``rng``; on the bundled objects' curved
            patches a median 2 % beyond the exact set where the sampled fit is 8 %, at
            the cost of a flat pad's torsion, 11 % short; benchmarks/README.md);
            ``"samples"``: the paper's sampler and least-squares fit (sec. IV-C.1, 2),
            with ``k1, k2, r, sampler, calibrate``. The support fit is not calibrated:
            scaling its axes to the exact extent brings back the over-reach between them
            (median 8.5 %, measured).
    """

    k1: int = 100
    k2: int = 40
    r: float | None = None
    sampler: str = "6dfc"
    calibrate: bool = True
    planes: int = 136
    linearisation: AreaLinearisation = "tangent-planes"
    conservative: bool = False
    fit: str = "support"

    fixed_load: ClassVar[bool] = False

    def __post_init__(self) -> None:
        _validate.choice("sampler", self.sampler, SAMPLERS)
        _validate.choice("linearisation", self.linearisation, ("tangent-planes", "exact"))
        _validate.integer("planes", self.planes, minimum=12)
        _validate.choice("fit", self.fit, ("samples", "support"))

    def surface(self, patch: ContactPatch, mu: float, rng: RNG = 0) -> LimitSurface:
        """The patch's fitted friction ellipsoid at unit closing force (shrunk to the
        exact set along probe directions if ``conservative``)."""
        if self.fit == "support":
            friction = PatchFriction.from_patch(patch, mu)
            surface = fit_support(friction, calibrate=False)
        else:
            surface, friction = limit_surface(
                patch,
                mu,
                k1=self.k1,
                k2=self.k2,
                r=self.r,
                rng=rng,
                sampler=self.sampler,
                calibrate=self.calibrate,
            )
        if self.conservative:
            surface = conservative_surface(surface, friction, self.planes)
        return surface

    def contacts(
        self, patch: ContactPatch, mu: float, max_force: float, rng: RNG = 0
    ) -> tuple[Contact, ...]:
        """One :class:`EllipsoidCone` at the patch frame."""
        model = EllipsoidCone(
            self.surface(patch, mu, rng),
            patch.normal_wrench,
            max_force,
            fixed_load=self.fixed_load,
            planes=self.planes,
            linearisation=self.linearisation,
        )
        return (Contact(model, patch.R, patch.p),)


@dataclass(frozen=True)
class FrictionCone6D(_EllipsoidRecipe):
    """6DFC: the 6D friction cone of the patch (sec. IV-B, IV-C). Parameters: see
    :class:`_EllipsoidRecipe`."""

    name: ClassVar[str] = "6dfc"


@dataclass(frozen=True)
class MaxForceEllipsoid(_EllipsoidRecipe):
    """MFE: the patch's 6D friction ellipsoid at the fixed closing force ``f_C,max``
    (sec. V-A.3, after Xu et al.)."""

    name: ClassVar[str] = "mfe"
    fixed_load: ClassVar[bool] = True


# ------------------------------------------------------------- soft point baselines


@dataclass(frozen=True)
class SoftPointFromPatch:
    """The "Point" baseline: a soft point contact at the patch's pressure centre.

    Attributes:
        gamma: torsional friction coefficient, metres (``|tau_z| <= gamma f_z``); ``None``
            takes the patch's exact pure-spin torque per newton of closing force.
        linearisation, edges, planes: passed to :class:`~wrenchspace.contacts.SoftPoint`;
            128 tangent planes reach at most 2.6 % beyond the ellipsoid (32 reached 9.5 %
            under a pure tangential force, issue 15).
        at_max_force: the normal force fixed at ``f_C,max``, the ellipsoid "corresponding
            to the maximum normal force" of the 6DFC paper's Point baseline (sec. V-A.1,
            IV-A); by default it may be anything up to it (the 4D cone of sec. IV-A).
    """

    gamma: float | None = None
    linearisation: AreaLinearisation = "tangent-planes"
    edges: int = 8
    planes: int = 128
    at_max_force: bool = False

    name: ClassVar[str] = "point"

    def contacts(
        self, patch: ContactPatch, mu: float, max_force: float, rng: RNG = 0
    ) -> tuple[Contact, ...]:
        """One soft point contact in the patch frame."""
        gamma = self.gamma
        if gamma is None:
            gamma = PatchFriction.from_patch(patch, mu).spin_torque
        # A patch too small to twist (a sliver) still gets a torsion of 1 um: the model's
        # constraint rows scale with 1 / gamma, and QP solvers fail on 1e12.
        soft = SoftPoint(
            mu, max(gamma, MIN_GAMMA), max_force, self.edges, self.linearisation, self.planes
        )
        model: ContactModel = AtMaxForce(soft) if self.at_max_force else soft
        return (Contact(model, patch.R, patch.p),)


@dataclass(frozen=True, eq=False)
class AtMaxForce:
    """A soft point contact whose normal force is fixed at its ``max_force``: the
    section of its cone there (the 6DFC paper's Point baseline, sec. V-A.1)."""

    inner: SoftPoint

    @property
    def max_force(self) -> float:
        return self.inner.max_force

    def wrench_set(self) -> WrenchSet:
        """The inner set with ``f_z = max_force`` (variables ``(f_x, f_y, f_z, tau_z)``)."""
        ws = self.inner.wrench_set()
        E = np.zeros((1, ws.n_vars))
        E[0, ws.variables.index("fz")] = 1.0
        return replace(
            ws, E=np.vstack([ws.E, E]), e=np.concatenate([ws.e, [self.max_force]]), fixed_load=True
        )

    def exact(self) -> AtMaxForce:
        """The same with the inner contact's exact cone."""
        return AtMaxForce(self.inner.exact())


@dataclass(frozen=True)
class Reach:
    """REACH: each patch triangle as its own planar soft point contact.

    Attributes:
        k: keep only the ``k`` largest triangles (their normal forces scaled up so that
            the jaw still carries ``f_C,max`` along its closing direction); ``None`` keeps all.
        linearisation, edges, planes: passed to each :class:`~wrenchspace.contacts.SoftPoint`;
            by default the inner polytope with 16 rim points (at most 2 % short of each
            triangle's ellipsoid under a tangential force; outer tangent planes, one
            set per triangle, would make hundreds of rows per triangle to stay within
            3 % of it).

    Triangle ``t`` pushes with a normal force up to its normal force in the patch at
    ``f_C,max``, at its pressure centroid along its normal, with the torsion of a
    uniform disc of its area: ``gamma_t = (2/3) mu sqrt(A_t / pi)``.
    """

    k: int | None = None
    linearisation: SoftLinearisation = "polytope"
    edges: int = 16
    planes: int = 32

    name: ClassVar[str] = "reach"

    def __post_init__(self) -> None:
        if self.k is not None:
            _validate.integer("k", self.k, minimum=1)

    def contacts(
        self, patch: ContactPatch, mu: float, max_force: float, rng: RNG = 0
    ) -> tuple[Contact, ...]:
        """One soft point contact per kept triangle."""
        idx = np.arange(patch.n_triangles)
        if self.k is not None and self.k < len(idx):
            idx = np.sort(np.argsort(patch.areas)[::-1][: self.k])
        w = patch.weights[idx]
        share = w / (w @ (patch.normals[idx] @ patch.closing))  # kept ones carry f_C,max
        # floored as SoftPointFromPatch's: a sliver triangle carrying a vertex's whole
        # force would give gamma ~ 1e-15 m, on which DAQP, PIQP and Clarabel all fail
        gamma = np.maximum((2.0 / 3.0) * mu * np.sqrt(patch.areas[idx] / np.pi), MIN_GAMMA)
        n = patch.normals[idx]
        x_axis, y_axis = patch.R[:, 0], patch.R[:, 1]
        hint = np.where((np.abs(n @ x_axis) < 0.9)[:, None], x_axis, y_axis)
        R, p = contact_frame(patch.points[idx], n, hint)
        return tuple(
            Contact(
                SoftPoint(mu, g, max_force * s, self.edges, self.linearisation, self.planes),
                Ri,
                pi,
            )
            for g, s, Ri, pi in zip(gamma, share, R, p, strict=True)
        )


#: The area models by name (the CLI's ``--model``).
AREA_MODELS: dict[str, type] = {
    "point": SoftPointFromPatch,
    "reach": Reach,
    "mfe": MaxForceEllipsoid,
    "6dfc": FrictionCone6D,
    "6dfc-exact": ExactPatch,
}


def register_model(cls: type) -> type:
    """Add an area model class to :data:`AREA_MODELS` under its ``name`` (a class
    attribute), so that every workflow, the engine and the command line know it by name;
    usable as a class decorator. The class is built with keyword options
    (:func:`area_model`) and gives ``contacts(patch, mu, max_force, rng)``
    (:class:`AreaModel`)."""
    name = getattr(cls, "name", None)
    if not isinstance(name, str) or not name:
        raise InvalidInputError(f"model: {cls!r} needs a class attribute 'name'")
    if not callable(getattr(cls, "contacts", None)):
        raise InvalidInputError(f"model: {name!r} needs a contacts(patch, mu, max_force, rng)")
    AREA_MODELS[name] = cls
    return cls


def paper_model(name: str) -> AreaModel:
    """The 6DFC paper's model or baseline of that name, as published (sec. V-A): ``point``,
    the soft point ellipsoid at the maximum normal force; ``reach``, the 10 largest
    triangles; ``mfe`` and ``6dfc``, the plain least-squares fit (no calibration). With
    the patches at the pads' largest depth and the commanded pose
    (:data:`PAPER_SETTINGS`), this is the paper's pipeline. The paper gives no sample
    counts (its Fig. 3c varies them); the samplers keep ``k1 = 100, k2 = 40``."""
    name = _validate.choice("model", name, ("point", "reach", "mfe", "6dfc"))
    if name == "point":
        return SoftPointFromPatch(at_max_force=True)
    if name == "reach":
        return Reach(k=10)
    return AREA_MODELS[name](fit="samples", calibrate=False)


#: The 6DFC paper's pipeline settings for :func:`~wrenchspace.jaws.resists_gravity` and
#: :func:`~wrenchspace.robust.reliability`: the object held at the commanded pose, the
#: patch at the pads' largest depth (sec. IV-C.1).
PAPER_SETTINGS = {"settle": "none", "patch_depth": "max"}


def area_models(models: AreaModel | str | Sequence[AreaModel | str]) -> list[AreaModel]:
    """One area model (or name) or several, as a list of models (names by
    :func:`area_model` with default options)."""
    given: list[Any] = list(models) if isinstance(models, (list, tuple)) else [models]
    return [area_model(m) if isinstance(m, str) else m for m in given]


def area_model(name: str, **options) -> AreaModel:
    """An area model by name (``point``, ``reach``, ``mfe``, ``6dfc`` or ``6dfc-exact``)
    with options."""
    cls = AREA_MODELS[_validate.choice("model", name, tuple(AREA_MODELS))]
    return cls(**options)
