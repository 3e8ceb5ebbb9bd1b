"""The results' common base (:class:`Result`) and the types the metrics take."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any, Literal

import numpy as np

from ..contacts.base import Contact
from ..grasps import ContactGrasp

GraspLike = ContactGrasp | Sequence[Contact]


Norm = Literal["L1", "Linf"]


def jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    return value


@dataclass(frozen=True, eq=False)
class Result:
    """Base of metric results: ``to_dict()`` gives plain JSON-ready values."""

    def to_dict(self) -> dict[str, Any]:
        """The fields as JSON-ready Python values (arrays become lists)."""
        return {f.name: jsonable(getattr(self, f.name)) for f in fields(self)}
