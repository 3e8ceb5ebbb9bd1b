"""Contact models. Each returns a :class:`WrenchSet` in its contact frame."""

from .base import Contact, ContactModel, SecondOrderCone, WrenchSet
from .point import Frictionless, PointWithFriction
from .soft_point import SoftPoint

__all__ = [
    "Contact",
    "ContactModel",
    "Frictionless",
    "PointWithFriction",
    "SecondOrderCone",
    "SoftPoint",
    "WrenchSet",
]
