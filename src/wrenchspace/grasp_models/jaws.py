"""The parallel-jaw grasp model: the jaws close on the free object, which settles.

In each sample the jaws close along the perturbed grasp on the object, which floats and
turns into the pads until the squeeze is balanced (:func:`~wrenchspace.closing.close_jaws`;
``settle="none"`` keeps the commanded pose fixed), all samples' closings computed together;
the pads' patches on the settled pose are what every area contact model
(:mod:`wrenchspace.contacts.area`) turns into contacts. A sample in which the jaws do not
close on the object (squeezed out, a finger or the palm hits it, a pad misses it) is a
failed engagement with the closing's outcome (:data:`~wrenchspace.closing.OUTCOMES`). The
load is the weight, fixed in the hand, on the settled object
(:func:`~wrenchspace.jaws.jaw_load`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _validate
from ..closing import SETTLE_MODES, Closing
from ..contacts.area import AreaModel, area_models
from ..grasps import ContactGrasp, ParallelJawGrasp
from ..grippers import ParallelJawGripper
from ..objects import GraspableObject
from ..patch import PATCH_DEPTHS
from ..uncertainty import DEFAULT_UNCERTAINTY, Sample

__all__ = ["ParallelJaws"]


@dataclass(frozen=True)
class ParallelJaws:
    """A parallel-jaw gripper as a grasp model (module docstring).

    Attributes:
        gripper: the gripper.
        settle: ``"quasi-static"`` (the object settles) or ``"none"`` (the commanded pose).
        patch_method: ``"clip"`` or ``"csg"`` (:func:`~wrenchspace.jaws.settled_patches`).
        patch_depth: ``"force"`` or ``"max"`` (the 6DFC paper's patch).
        force: the closing force per jaw, newtons (``None``: the gripper's largest).
    """

    gripper: ParallelJawGripper
    settle: str = "quasi-static"
    patch_method: str = "clip"
    patch_depth: str = "force"
    force: float | None = None

    kind = "jaws"
    default_models = ("6dfc",)
    min_distance = 0.005
    min_angle = float(np.radians(20.0))
    default_uncertainty = DEFAULT_UNCERTAINTY

    def __post_init__(self) -> None:
        _validate.choice("settle", self.settle, SETTLE_MODES)
        _validate.choice("patch_method", self.patch_method, ("clip", "csg"))
        _validate.choice("patch_depth", self.patch_depth, PATCH_DEPTHS)
        if self.force is not None:
            value = _validate.force("force", self.force)
            object.__setattr__(self, "force", value)

    @property
    def closing_force(self) -> float:
        """The closing force per jaw, newtons."""
        return self.gripper.max_force if self.force is None else float(self.force)

    def with_force(self, force: float | None) -> ParallelJaws:
        return self if force is None else replace(self, force=force)

    def contact_models(self, models: Any) -> list[AreaModel]:
        return area_models(models)

    def engage(self, obj: GraspableObject, samples: Sequence[Sample]) -> list[Closing]:
        """The closings of all samples, computed together
        (:func:`~wrenchspace.jaws.settled_patches_many`), with the friction models'
        refined patches of all of them in one pass."""
        from ..jaws import settled_patches_many
        from ..limit_surface import refined_patches

        closings = settled_patches_many(
            obj,
            [s.grasp for s in samples],
            self.gripper,
            self.closing_force,
            mu=[s.mu for s in samples],
            settle=self.settle,
            patch_depth=self.patch_depth,
            patch_method=self.patch_method,
        )
        refined_patches([p for c in closings if c.patches is not None for p in c.patches])
        return closings

    def contact_grasp(
        self, obj: GraspableObject, engagement: Closing, model: AreaModel, mu: float, rng: Any
    ) -> ContactGrasp:
        patches = engagement.patches
        assert patches is not None  # a closing that is ok carries its patches
        F = self.closing_force
        contacts = tuple(c for p in patches for c in model.contacts(p, mu, F, rng))
        cg = ContactGrasp(contacts, obj.com, 1.0 / max(obj.extent, 1e-9))
        _ = cg.grasp_map, cg.constraints
        return cg

    def load(
        self,
        obj: GraspableObject,
        engagement: Closing,
        sample: Sample,
        gravity: NDArray,
        lift_accel: float,
    ) -> NDArray:
        from ..jaws import jaw_load

        return jaw_load(engagement, sample.mass, sample.com, obj.com, gravity, lift_accel)

    def candidates(
        self, obj: GraspableObject, n: int, rng: Any, pose: NDArray | None = None
    ) -> list[ParallelJawGrasp]:
        """Antipodal candidates (:func:`~wrenchspace.sampling.antipodal_grasps`), clear of
        the table in ``pose`` when one is given (then with more sampling rounds: the table
        rules out most of a lying object's grasps)."""
        from ..sampling import antipodal_grasps

        rounds = 10 if pose is None else 25
        return antipodal_grasps(obj, self.gripper, n, rng=rng, pose=pose, max_rounds=rounds)

    def blocked(self, grasps: list[ParallelJawGrasp], pose: NDArray) -> NDArray:
        from ..sampling import collides_with_table

        return collides_with_table(grasps, self.gripper, pose)

    def row_grasp(self, row: Any, obj: GraspableObject) -> ParallelJawGrasp:
        return row.grasp

    def describe(self) -> str:
        settled = "settled" if self.settle == "quasi-static" else "commanded pose"
        return f"gripper {self.gripper.name} ({settled}, {self.patch_method} patches)"
