"""The package's bundled data files, found without importing anything heavy (the command
line lists them in its ``--help``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from .errors import InvalidInputError

__all__ = ["example_names", "example_path"]


def example_names() -> list[str]:
    """Names of the contacts files bundled with the package."""
    folder = resources.files("wrenchspace") / "data" / "examples"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".json"))


def example_path(name: str) -> Path:
    """Path of a bundled contacts file by name (see :func:`example_names`)."""
    names = example_names()
    if name not in names:
        raise InvalidInputError(f"example: unknown example {name!r} (one of {', '.join(names)})")
    return Path(str(resources.files("wrenchspace") / "data" / "examples" / f"{name}.json"))
