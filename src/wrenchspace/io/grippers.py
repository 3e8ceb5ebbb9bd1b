"""The gripper files (JSON): a parallel-jaw gripper (:func:`read_gripper`; its fields are
:class:`~wrenchspace.grippers.ParallelJawGripper`'s) and a suction cup
(:func:`read_cup`; :class:`~wrenchspace.grippers.SuctionCup`'s). Unknown fields are errors."""

from __future__ import annotations

from dataclasses import asdict, fields
from pathlib import Path
from typing import Any

from .. import _validate
from ..errors import InvalidInputError
from ..grippers import (
    BELLOWS_20MM,
    YUMI,
    ParallelJawGripper,
    SuctionCup,
)
from .files import read_json

__all__ = ["parse_gripper", "read_cup", "read_gripper"]


#: The gripper file's fields: the gripper's own, and ``stiffness`` (per depth, Pa/m) as an
#: alternative to ``modulus``.
_FIELDS = {f.name for f in fields(ParallelJawGripper)} | {"stiffness"}


def parse_gripper(data: Any, source: str = "<data>") -> ParallelJawGripper:
    """A gripper from the JSON object of a gripper file; missing fields take YuMi's."""
    if not isinstance(data, dict):
        raise InvalidInputError(f"{source}: expected a JSON object, got {type(data).__name__}")
    unknown = sorted(set(data) - _FIELDS)
    if unknown:
        raise InvalidInputError(
            f"{source}: unknown field(s) {', '.join(unknown)}; known: {', '.join(sorted(_FIELDS))}"
        )
    kwargs = {k: v for k, v in data.items() if k != "stiffness"}
    if "stiffness" in data:
        if "modulus" in data:
            raise InvalidInputError(f"{source}: give modulus or stiffness, not both")
        t = data.get("pad_thickness", YUMI.pad_thickness)
        k = _validate.real("stiffness", data["stiffness"], minimum=0, strict=True)
        kwargs["modulus"] = k * _validate.real("pad_thickness", t, minimum=0, strict=True)
    if "name" in kwargs and not isinstance(kwargs["name"], str):
        raise InvalidInputError(f"name: expected a string, got {kwargs['name']!r}")
    try:
        return ParallelJawGripper(**{**asdict(YUMI), "name": source, **kwargs})
    except InvalidInputError as exc:
        raise InvalidInputError(f"{source}: {exc}") from None


def read_gripper(path: str | Path) -> ParallelJawGripper:
    """Read a gripper JSON file (format in the module docstring)."""
    path = Path(path)
    return parse_gripper(read_json(path, "gripper"), path.name)


def read_cup(path: str | Path) -> SuctionCup:
    """Read a suction cup JSON file; missing fields take :data:`BELLOWS_20MM`'s."""
    path = Path(path)
    data = read_json(path, "cup")
    if not isinstance(data, dict):
        raise InvalidInputError(f"{path.name}: expected a JSON object")
    known = set(asdict(BELLOWS_20MM))
    unknown = sorted(set(data) - known)
    if unknown:
        raise InvalidInputError(
            f"{path.name}: unknown field(s) {', '.join(unknown)}; "
            f"known: {', '.join(sorted(known))}"
        )
    try:
        return SuctionCup(**{**asdict(BELLOWS_20MM), "name": path.stem, **data})
    except InvalidInputError as exc:
        raise InvalidInputError(f"{path.name}: {exc}") from None
