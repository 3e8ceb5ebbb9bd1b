"""Input checks shared by models, file readers and the CLI.

Each check raises :class:`~wrenchspace.errors.InvalidInputError` whose message names the
field and the offending value, and returns the value converted to its working type.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInputError

#: What every stochastic function takes as ``rng`` (``numpy.random.default_rng``'s
#: argument): a seed, a sequence of seeds, a ``SeedSequence``, a ``Generator``, or
#: ``None`` for fresh entropy. The default is ``0`` everywhere, so that results are
#: reproducible unless asked otherwise.
RNG: TypeAlias = int | Sequence[int] | np.random.SeedSequence | np.random.Generator | None


def real(name: str, value: object, *, minimum: float | None = None, strict: bool = False) -> float:
    """A finite real number, optionally ``>= minimum`` (``> minimum`` when ``strict``)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"{name}: expected a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise InvalidInputError(f"{name}: must be finite, got {value!r}")
    if minimum is not None:
        if strict and not x > minimum:
            raise InvalidInputError(f"{name}: must be > {minimum:g}, got {value!r}")
        if not strict and not x >= minimum:
            raise InvalidInputError(f"{name}: must be >= {minimum:g}, got {value!r}")
    return x


def integer(name: str, value: object, *, minimum: int) -> int:
    """An integer ``>= minimum`` (floats with an integral value are accepted)."""
    if isinstance(value, bool):
        raise InvalidInputError(f"{name}: expected an integer, got {value!r}")
    if isinstance(value, (float, np.floating)) and float(value).is_integer():
        value = int(value)
    if not isinstance(value, (int, np.integer)):
        raise InvalidInputError(f"{name}: expected an integer, got {value!r}")
    if value < minimum:
        raise InvalidInputError(f"{name}: must be >= {minimum}, got {value!r}")
    return int(value)


def vector(name: str, value: ArrayLike, size: int, *, nonzero: bool = False) -> NDArray:
    """A finite float vector of the given size, optionally with a non-zero norm."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name}: expected {size} numbers, got {value!r}") from None
    if a.shape != (size,):
        raise InvalidInputError(f"{name}: expected {size} numbers, got {value!r}")
    if not np.all(np.isfinite(a)):
        raise InvalidInputError(f"{name}: must be finite, got {value!r}")
    if nonzero and not np.linalg.norm(a) > 0.0:
        raise InvalidInputError(f"{name}: must be non-zero, got {value!r}")
    return a


def choice(name: str, value: object, options: tuple[str, ...]) -> str:
    """One of the allowed strings."""
    if value not in options:
        raise InvalidInputError(f"{name}: must be one of {', '.join(options)}; got {value!r}")
    return str(value)
