"""Suction grasp analysis (Dex-Net 3.0 supplement): seal, ring contact, the four metrics,
robust wrench resistance, target sampling and planning.

- :func:`suction_contact`: the :class:`~wrenchspace.contacts.suction.SuctionRing` (or the
  soft suction baseline) placed at the sealed target, z along the approach;
- :func:`suction_resistance`: wrench resistance against gravity (the QP of Proposition 1),
  ``False`` without a seal;
- :func:`suction_metrics`: the supplement's four metrics for one target:

  - ``pc3d``, planarity-centroid: ``1 / ||p - com||`` when the surface under the cup is
    planar (RMS distance from its plane at most ``planarity_tol``, 0.5 mm), else 0;
  - ``ss``, spring stretch: ``1 - max_stretch / threshold`` (clipped to [0, 1]; 0 without a
    seal), so that a higher value is better as for the others;
  - ``wr``, wrench resistance: 1 if the cup seals and resists the weight, else 0;
  - ``rwr``, robust wrench resistance: the fraction of perturbed samples in which it does
    (:func:`robust_wrench_resistance`).

- :class:`SuctionUncertainty`: the perturbations of the supplement's sec. VI-A, read as
  standard deviations: target point 1 mm and approach rotation 0.1 rad (Lie algebra
  coordinates), object pose 1 mm and 0.1 rad, centre of mass 2.5 mm, friction
  ``N(0.5, 0.1)`` truncated to [0, 1], and 0.01 N of noise per axis on the weight (the
  supplement's weight is that of 1 kg; here the object's own by default). The supplement
  writes them as ``N(0, s I)``; read as variances they would move the target by 3 cm, more
  than the cup's radius, so we read them as standard deviations.
- :func:`suction_targets` samples targets uniformly over the surface with the approach along
  the inward normal; :func:`plan_suction` ranks them per stable pose with any metric,
  suppresses targets within ``min_distance`` of a better one, and keeps the top ``k``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.stats import truncnorm

from . import _validate
from ._validate import RNG
from .constants import GRAVITY
from .contacts.base import Contact, ContactModel
from .contacts.suction import SoftSuction, SuctionRing
from .errors import InvalidInputError, NoContactError
from .geometry import so3_exp
from .grasps import ContactGrasp, SuctionGrasp, weight_wrench
from .grippers import SuctionCup
from .objects import GraspableObject
from .quality import ResistanceResult, wrench_resistance
from .suction_seal import Seal, cup_frame, seal_formation

__all__ = [
    "METRICS",
    "SuctionUncertainty",
    "nearest_surface_normal",
    "plan_suction",
    "robust_wrench_resistance",
    "suction_contact",
    "suction_metrics",
    "suction_resistance",
    "suction_targets",
]

METRICS = ("pc3d", "ss", "wr", "rwr")


def suction_contact(
    seal: Seal, grasp: SuctionGrasp, cup: SuctionCup, mu: float, model: str = "ring"
) -> Contact:
    """The cup's contact at the sealed target: ``"ring"`` (the compliant suction ring) or
    ``"soft"`` (the soft-finger suction baseline, torsion of the ring: ``gamma = r mu``)."""
    _validate.choice("model", model, ("ring", "soft"))
    m: ContactModel
    if model == "ring":
        m = SuctionRing(mu, cup.radius, cup.vacuum, cup.kappa, cup.max_force)
    else:
        m = SoftSuction(mu, cup.radius * mu, cup.vacuum, cup.max_force)
    e1, _ = cup_frame(grasp.approach)
    return Contact.at(m, seal.point, grasp.approach, e1)


def suction_resistance(
    obj: GraspableObject,
    grasp: SuctionGrasp,
    cup: SuctionCup,
    *,
    mass: float | None = None,
    gravity: ArrayLike = GRAVITY,
    mu: float | None = None,
    com: ArrayLike | None = None,
    model: str = "ring",
    seal: Seal | None = None,
) -> tuple[bool, Seal, ResistanceResult | None]:
    """Whether the cup seals and holds the weight (Proposition 1's QP).

    Returns:
        ``(resists, seal, resistance)``; ``resistance`` is ``None`` without a seal.
    """
    seal = seal_formation(obj, grasp, cup) if seal is None else seal
    if not seal.formed:
        return False, seal, None
    mu = obj.mu if mu is None else mu
    m = obj.mass if mass is None else mass
    c = obj.com if com is None else np.asarray(com, dtype=float)
    contact = suction_contact(seal, grasp, cup, mu, model)
    g = ContactGrasp((contact,), c)
    res = wrench_resistance(g, weight_wrench(m, c, c, gravity))
    return res.resists, seal, res


@dataclass(frozen=True)
class SuctionUncertainty:
    """Perturbations of a suction grasp (supplement sec. VI-A; standard deviations, SI).

    Attributes:
        sigma_point: target point per axis, m.
        sigma_approach: approach rotation vector per axis, rad.
        sigma_object_t, sigma_object_r: object pose, m and rad.
        sigma_com: centre of mass per axis, m.
        mu_mean, sigma_mu: friction ``N(mu_mean, sigma_mu)`` truncated to [0, 1].
        sigma_gravity: noise on the weight's force per axis, N.
        mass: the mass whose weight is resisted, kg; ``None`` (the default) takes the
            object's. The supplement used 1 kg for every object: ``mass=1.0``.
    """

    sigma_point: float = 0.001
    sigma_approach: float = 0.1
    sigma_object_t: float = 0.001
    sigma_object_r: float = 0.1
    sigma_com: float = 0.0025
    mu_mean: float = 0.5
    sigma_mu: float = 0.1
    sigma_gravity: float = 0.01
    mass: float | None = None

    def scaled(self, factor: float) -> SuctionUncertainty:
        """All deviations times ``factor`` (friction's mean kept)."""
        f = _validate.real("factor", factor, minimum=0.0)
        return SuctionUncertainty(
            self.sigma_point * f,
            self.sigma_approach * f,
            self.sigma_object_t * f,
            self.sigma_object_r * f,
            self.sigma_com * f,
            self.mu_mean,
            self.sigma_mu * f,
            self.sigma_gravity * f,
            self.mass,
        )


@dataclass(frozen=True, eq=False)
class RobustResult:
    """Answer of :func:`robust_wrench_resistance`: the fraction ``q`` of held samples, the
    95 % Wilson interval, each sample's outcome and seal failure reasons."""

    q: float
    low: float
    high: float
    held: NDArray
    reasons: dict[str, int] = field(default_factory=dict)


def robust_wrench_resistance(
    obj: GraspableObject,
    grasp: SuctionGrasp,
    cup: SuctionCup,
    *,
    n: int = 50,
    uncertainty: SuctionUncertainty = SuctionUncertainty(),
    gravity: ArrayLike = GRAVITY,
    model: str = "ring",
    rng: RNG = 0,
) -> RobustResult:
    """RWR: wrench resistance averaged over ``n`` perturbed samples (seeded)."""
    from .robust import wilson_interval

    n = _validate.integer("n", n, minimum=1)
    rng = np.random.default_rng(rng)
    u = uncertainty
    g = np.asarray(gravity, dtype=float)
    dp = rng.standard_normal((n, 3)) * u.sigma_point
    dR = so3_exp(rng.standard_normal((n, 3)) * u.sigma_approach)
    Ro = so3_exp(rng.standard_normal((n, 3)) * u.sigma_object_r)
    po = rng.standard_normal((n, 3)) * u.sigma_object_t
    dcom = rng.standard_normal((n, 3)) * u.sigma_com
    if u.sigma_mu > 0:
        a, b = (0.0 - u.mu_mean) / u.sigma_mu, (1.0 - u.mu_mean) / u.sigma_mu
        mus = truncnorm.rvs(a, b, loc=u.mu_mean, scale=u.sigma_mu, size=n, random_state=rng)
    else:
        mus = np.full(n, u.mu_mean)
    dg = rng.standard_normal((n, 3)) * u.sigma_gravity
    mass = obj.mass if u.mass is None else u.mass
    held = np.zeros(n, dtype=bool)
    reasons: dict[str, int] = {}
    for i in range(n):
        # Grasp error (about the target), then the object's pose error: x_true = Ro^T (x - po).
        point = Ro[i].T @ (grasp.point + dp[i] - po[i])
        approach = Ro[i].T @ (dR[i] @ grasp.approach)
        weight_dir = Ro[i].T @ (mass * g + dg[i]) / mass
        try:
            ok, seal, _ = suction_resistance(
                obj,
                SuctionGrasp(point, approach),
                cup,
                mass=mass,
                gravity=weight_dir,
                mu=max(float(mus[i]), 1e-6),
                com=obj.com + dcom[i],
                model=model,
            )
        except NoContactError:
            reasons["miss"] = reasons.get("miss", 0) + 1
            continue
        held[i] = ok
        if not seal.formed:
            why = seal.reason or "no seal"
            reasons[why] = reasons.get(why, 0) + 1
    lo, hi = wilson_interval(int(held.sum()), n)
    return RobustResult(float(held.mean()), float(lo), float(hi), held, reasons)


def suction_metrics(
    obj: GraspableObject,
    grasp: SuctionGrasp,
    cup: SuctionCup,
    *,
    metrics: tuple[str, ...] = METRICS,
    mass: float | None = None,
    gravity: ArrayLike = GRAVITY,
    n: int = 50,
    uncertainty: SuctionUncertainty = SuctionUncertainty(),
    planarity_tol: float = 0.0005,
    model: str = "ring",
    rng: RNG = 0,
) -> dict[str, Any]:
    """The requested metrics of one target (see the module docstring), with the seal.

    ``mass`` (default the object's) is the mass whose weight WR and RWR resist; RWR takes
    it as its ``uncertainty.mass``, which, if set, must agree."""
    for m in metrics:
        _validate.choice("metric", m, METRICS)
    if mass is not None:
        mass = _validate.real("mass", mass, minimum=0.0, strict=True)
        if uncertainty.mass is not None and uncertainty.mass != mass:
            raise InvalidInputError(
                f"mass: {mass} kg differs from uncertainty.mass {uncertainty.mass} kg"
            )
        uncertainty = replace(uncertainty, mass=mass)
    seal = seal_formation(obj, grasp, cup)
    out: dict[str, Any] = {"seal": seal.to_dict()}
    if "pc3d" in metrics:
        dist = float(np.linalg.norm(seal.point - obj.com))
        out["pc3d"] = 1.0 / max(dist, 1e-9) if seal.planarity <= planarity_tol else 0.0
    if "ss" in metrics:
        out["ss"] = (
            float(np.clip(1.0 - seal.max_stretch / cup.max_stretch, 0.0, 1.0))
            if seal.formed
            else 0.0
        )
    if "wr" in metrics:
        ok, _, res = suction_resistance(
            obj, grasp, cup, mass=mass, gravity=gravity, model=model, seal=seal
        )
        out["wr"] = float(ok)
        out["residual"] = None if res is None else res.residual
    if "rwr" in metrics:
        r = robust_wrench_resistance(
            obj, grasp, cup, n=n, uncertainty=uncertainty, gravity=gravity, model=model, rng=rng
        )
        out["rwr"] = r.q
        out["rwr_interval"] = [r.low, r.high]
        out["rwr_failures"] = r.reasons
    return out


def nearest_surface_normal(obj: GraspableObject, point: ArrayLike) -> tuple[NDArray, NDArray]:
    """The closest surface point to ``point`` and the inward normal there (all faces
    checked, vectorised)."""
    from trimesh.triangles import closest_point

    p = _validate.vector("point", point, 3)
    tri = obj.mesh.triangles
    q = closest_point(tri, np.broadcast_to(p, (len(tri), 3)))
    i = int(np.argmin(np.linalg.norm(q - p, axis=1)))
    return q[i], -obj.face_normals[i]


def suction_targets(obj: GraspableObject, n: int, rng: RNG = 0) -> list[SuctionGrasp]:
    """``n`` targets uniform over the surface, approaching along the inward normal."""
    rng = np.random.default_rng(rng)
    n = _validate.integer("n", n, minimum=1)
    mesh = obj.mesh
    area = mesh.area_faces / mesh.area_faces.sum()
    faces = rng.choice(len(area), size=n, p=area)
    u = rng.random((n, 2))
    u = np.where(u.sum(axis=1, keepdims=True) > 1.0, 1.0 - u, u)
    tri = mesh.triangles[faces]
    p = tri[:, 0] + u[:, :1] * (tri[:, 1] - tri[:, 0]) + u[:, 1:] * (tri[:, 2] - tri[:, 0])
    return [SuctionGrasp(x, -obj.face_normals[f]) for x, f in zip(p, faces, strict=True)]


def _above_table(grasp: SuctionGrasp, cup: SuctionCup, pose: NDArray, reach: float) -> bool:
    """Whether the cup and a shaft of length ``reach`` behind it stay above the table."""
    s = np.linspace(0.0, reach, 8)[:, None]
    e1, e2 = cup_frame(grasp.approach)
    ring = cup.radius * np.array([e1, -e1, e2, -e2])
    pts = (grasp.point - s * grasp.approach)[:, None, :] + ring[None]
    z = pts.reshape(-1, 3) @ pose[2, :3] + pose[2, 3]
    return bool(np.all(z[4:] > 0.001))


@dataclass(frozen=True, eq=False)
class SuctionPlan:
    """Top targets per stable pose: ``poses`` is a list of ``(transform, probability,
    [(grasp, score), ...])``."""

    object: str
    metric: str
    poses: list[tuple[NDArray, float, list[tuple[SuctionGrasp, float]]]]
    candidates: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values."""
        return {
            "object": self.object,
            "metric": self.metric,
            "candidates": self.candidates,
            "poses": [
                {
                    "probability": p,
                    "transform": T.tolist(),
                    "grasps": [{**g.to_dict(), "score": s} for g, s in top],
                }
                for T, p, top in self.poses
            ],
        }


def plan_suction(
    obj: GraspableObject,
    cup: SuctionCup,
    *,
    metric: str = "rwr",
    poses: int = 3,
    top: int = 3,
    candidates: int = 100,
    n: int = 20,
    min_distance: float = 0.01,
    reach: float = 0.1,
    rng: RNG = 0,
    progress: Callable[[int, int], None] | None = None,
) -> SuctionPlan:
    """Rank suction targets by ``metric`` in each of the ``poses`` most probable stable
    poses (gravity along the table's ``-z``), keeping the cup and a ``reach``-long shaft
    above the table, with non-maximum suppression within ``min_distance``."""
    from .planning import suppress

    _validate.choice("metric", metric, METRICS)
    rng = np.random.default_rng(rng)
    T, prob = obj.stable_poses(max_poses=_validate.integer("poses", poses, minimum=1))
    targets = suction_targets(obj, candidates, rng)
    seeds = rng.integers(0, 2**63, size=len(targets))
    out = []
    done = 0
    for t, pr in zip(T, prob, strict=True):
        g = t[:3, :3].T @ np.array(GRAVITY)
        scores = np.full(len(targets), -1.0)
        for i, tg in enumerate(targets):
            if _above_table(tg, cup, t, reach):
                try:
                    m = suction_metrics(
                        obj, tg, cup, metrics=(metric,), gravity=g, n=n, rng=seeds[i]
                    )
                    scores[i] = m[metric]
                except NoContactError:
                    pass
            done += 1
            if progress is not None:
                progress(done, len(targets) * len(T))
        # The planner's suppression, on positions only (any approach angle is "near").
        proxies = [_Proxy(tg.point, tg.approach) for tg in targets]
        keep = suppress(proxies, scores, top, min_distance, np.pi, rng)
        out.append((t, float(pr), [(targets[i], float(scores[i])) for i in keep]))
    return SuctionPlan(obj.name, metric, out, len(targets))


@dataclass(frozen=True)
class _Proxy:
    center: NDArray
    axis: NDArray
