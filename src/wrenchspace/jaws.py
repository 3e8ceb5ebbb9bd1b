"""Parallel-jaw grasp analysis: object + gripper + grasp pose -> contacts -> resistance.

:func:`jaw_contacts` computes both contact patches (:mod:`wrenchspace.patch`) and models
each with an area contact model (:mod:`wrenchspace.contacts.area`), giving a
:class:`~wrenchspace.grasps.ContactGrasp` about the object's centre of mass.
:func:`resists_gravity` then asks the QP of the 6DFC paper (eq. IV.3) whether the contacts
can balance the object's weight, and reports the patches and a timing breakdown.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import _validate
from .contacts.area import AreaModel, area_model
from .grasps import ContactGrasp, ParallelJawGrasp, weight_wrench
from .grippers import ParallelJawGripper
from .objects import GraspableObject
from .patch import ContactPatch, contact_patches
from .quality import ResistanceResult, wrench_resistance

__all__ = ["JawContacts", "JawResult", "jaw_contacts", "resists_gravity", "warm_up"]


def warm_up(planes: int = 136) -> float:
    """Build the one-off tables (the tangent-plane directions and their polytope) and load
    the QP back ends, so that later timings are per grasp. Returns the seconds spent."""
    import qpsolvers  # noqa: F401  (imported here: its first import is slow)

    from .limit_surface import _unit_set

    start = time.perf_counter()
    _unit_set(planes)
    return time.perf_counter() - start


@dataclass(frozen=True, eq=False)
class JawContacts:
    """Both jaws' patches and their modelled contacts.

    Attributes:
        patches: the two contact patches.
        grasp: the contacts as a :class:`ContactGrasp` about the object's COM.
        model: the area model used.
        force: the closing force the patches carry, newtons.
        timings: seconds spent on ``patch`` and on ``model`` (limit surfaces, wrench sets).
    """

    patches: tuple[ContactPatch, ContactPatch]
    grasp: ContactGrasp
    model: AreaModel
    force: float
    timings: dict[str, float]


def _as_model(model: AreaModel | str) -> AreaModel:
    return area_model(model) if isinstance(model, str) else model


def jaw_contacts(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    model: AreaModel | str = "6dfc",
    *,
    force: float | None = None,
    mu: float | None = None,
    rng=None,
    patch_method: str = "csg",
) -> JawContacts:
    """Patches and contacts of a parallel-jaw grasp.

    Args:
        obj: the object (mesh frame).
        grasp: the grasp pose in the mesh frame.
        gripper: the gripper.
        model: an area model or its name (``point``, ``reach``, ``mfe``, ``6dfc``).
        force: the largest closing force ``f_C,max`` (default the gripper's); the patches
            are computed at this force.
        mu: friction coefficient (default the object's).
        rng: generator or seed for the limit-surface sampler.
        patch_method: ``"csg"`` (manifold3d) or ``"clip"`` (numpy), see
            :func:`~wrenchspace.patch.contact_patches`.

    Raises:
        NoContactError: a pad misses the object (see :func:`~wrenchspace.patch.contact_patches`).
    """
    model = _as_model(model)
    rng = np.random.default_rng(rng)
    mu = obj.mu if mu is None else _validate.real("mu", mu, minimum=0.0, strict=True)
    F = (
        gripper.max_force
        if force is None
        else _validate.real("force", force, minimum=0, strict=True)
    )
    t0 = time.perf_counter()
    patches = contact_patches(obj, grasp, gripper, F, method=patch_method)
    t1 = time.perf_counter()
    contacts = tuple(c for p in patches for c in model.contacts(p, mu, F, rng))
    cgrasp = ContactGrasp(contacts, obj.com, 1.0 / max(obj.extent, 1e-9))
    for c in contacts:  # build the wrench sets now, so that their time is the model's
        _ = c.wrench_set
    t2 = time.perf_counter()
    return JawContacts(patches, cgrasp, model, F, {"patch": t1 - t0, "model": t2 - t1})


@dataclass(frozen=True, eq=False)
class JawResult:
    """Answer of :func:`resists_gravity`.

    Attributes:
        resists: whether the contacts can hold the weight.
        resistance: the QP's answer (residual, contact wrenches, solver).
        contacts: the patches and the contacts.
        timings: seconds for ``patch``, ``model``, ``solve`` and ``total``.
    """

    resists: bool
    resistance: ResistanceResult
    contacts: JawContacts
    timings: dict[str, float]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary."""
        r = self.resistance
        return {
            "resists": self.resists,
            "residual": r.residual,
            "relative_residual": r.relative_residual,
            "wrench": r.wrench.tolist(),
            "model": self.contacts.model.name,
            "force": self.contacts.force,
            "solver": r.solver,
            "jaws": [
                {
                    "jaw": p.jaw,
                    "triangles": p.n_triangles,
                    "area": p.area,
                    "normal_force": p.force,
                    "depth": p.depth,
                    "saturated": p.saturated,
                    "center": p.p.tolist(),
                    "normal": p.normal.tolist(),
                }
                for p in self.contacts.patches
            ],
            "timings_ms": {k: 1e3 * v for k, v in self.timings.items()},
        }


def resists_gravity(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    model: AreaModel | str = "6dfc",
    *,
    gravity: ArrayLike = (0.0, 0.0, -9.81),
    force: float | None = None,
    mu: float | None = None,
    exact: bool = False,
    solver: str | None = None,
    rng=None,
    patch_method: str = "csg",
) -> JawResult:
    """Whether a parallel-jaw grasp holds the object's weight (6DFC paper, eq. IV.3).

    Args:
        obj, grasp, gripper, model, force, mu, rng, patch_method: as for
            :func:`jaw_contacts`.
        gravity: gravity in the mesh frame, m/s^2.
        exact: use each contact model's exact cone (Clarabel) instead of its linearisation.
        solver: the QP back end (default DAQP, or Clarabel for exact cones).

    Raises:
        NoContactError: a pad misses the object.
        SolverError: the QP failed (never reported as not resisting).
    """
    t0 = time.perf_counter()
    jc = jaw_contacts(
        obj, grasp, gripper, model, force=force, mu=mu, rng=rng, patch_method=patch_method
    )
    g = _validate.vector("gravity", gravity, 3)
    cgrasp = jc.grasp.exact() if exact else jc.grasp
    t1 = time.perf_counter()
    res = wrench_resistance(cgrasp, weight_wrench(obj.mass, obj.com, obj.com, g), solver=solver)
    t2 = time.perf_counter()
    timings = {**jc.timings, "solve": t2 - t1, "total": t2 - t0}
    return JawResult(res.resists, res, jc, timings)
