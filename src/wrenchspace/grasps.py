"""Grasp types. A grasp is a set of placed contacts on an object.

:class:`ContactGrasp` is the general one: contacts given directly (from a file, a
planner, measured sensors). Later grasp types (parallel jaws, suction) produce contacts and
hand them to the same metrics.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .contacts.base import Contact
from .errors import InvalidInputError
from .wrench import StackedConstraints, default_torque_scale, grasp_map, stack_constraints

__all__ = ["ContactGrasp", "as_grasp", "weight_wrench"]


@dataclass(frozen=True, eq=False)
class ContactGrasp:
    """Contacts on an object, with the object's centre of mass.

    Attributes:
        contacts: the placed contacts (object frame).
        com: ``(3,)`` centre of mass in the object frame, metres; torques of the grasp
            map and of every metric are taken about it.
        torque_scale: factor (1/m) applied to torques by hull metrics; ``None`` uses
            ``1 / (largest distance from the COM to a contact)``.
    """

    contacts: tuple[Contact, ...]
    com: NDArray = field(default_factory=lambda: np.zeros(3))
    torque_scale: float | None = None

    def __post_init__(self) -> None:
        contacts = tuple(self.contacts)
        if not contacts:
            raise InvalidInputError("contacts: a grasp needs at least one contact, got none")
        for i, c in enumerate(contacts):
            if not isinstance(c, Contact):
                raise InvalidInputError(f"contacts[{i}]: expected a Contact, got {c!r}")
        object.__setattr__(self, "contacts", contacts)
        object.__setattr__(self, "com", _validate.vector("com", self.com, 3))
        if self.torque_scale is not None:
            object.__setattr__(
                self,
                "torque_scale",
                _validate.real("torque_scale", self.torque_scale, minimum=0.0, strict=True),
            )

    @cached_property
    def grasp_map(self) -> NDArray:
        """``G`` (``6 x n_vars``) about the COM."""
        return grasp_map(self.contacts, self.com)

    @cached_property
    def constraints(self) -> StackedConstraints:
        """The stacked H-view constraints of all contacts."""
        return stack_constraints([c.wrench_set for c in self.contacts])

    @property
    def n_vars(self) -> int:
        """Number of stacked H-view variables."""
        return self.grasp_map.shape[1]

    @property
    def resolved_torque_scale(self) -> float:
        """``torque_scale``, or its default when it is ``None``."""
        if self.torque_scale is not None:
            return self.torque_scale
        return default_torque_scale(self.contacts, self.com)

    @property
    def is_conic(self) -> bool:
        """Whether any contact's H-view is an exact (second-order) cone."""
        return any(c.wrench_set.is_conic for c in self.contacts)

    def exact(self) -> ContactGrasp:
        """The same grasp with every contact model's exact cone."""
        return ContactGrasp(
            tuple(c.with_model(c.model.exact()) for c in self.contacts),
            self.com,
            self.torque_scale,
        )


def as_grasp(grasp: ContactGrasp | Sequence[Contact]) -> ContactGrasp:
    """A :class:`ContactGrasp`, from itself or from contacts (COM at the origin)."""
    if isinstance(grasp, ContactGrasp):
        return grasp
    if isinstance(grasp, Contact):
        return ContactGrasp((grasp,))
    return ContactGrasp(tuple(grasp))


def weight_wrench(
    mass: float, com: ArrayLike, reference: ArrayLike, g: ArrayLike = (0.0, 0.0, -9.81)
) -> NDArray:
    """The weight ``[m g; (com - reference) x m g]`` of a body, about ``reference``."""
    f = _validate.real("mass", mass, minimum=0.0) * _validate.vector("g", g, 3)
    r = _validate.vector("com", com, 3) - np.asarray(reference, dtype=float)
    return np.concatenate([f, np.cross(r, f)])
