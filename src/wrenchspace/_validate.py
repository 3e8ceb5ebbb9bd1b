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


def integer(name: str, value: object, *, minimum: int, maximum: int | None = None) -> int:
    """An integer ``>= minimum`` (and ``<= maximum``: a size bounded before anything is
    allocated); floats with an integral value are accepted."""
    if isinstance(value, bool):
        raise InvalidInputError(f"{name}: expected an integer, got {value!r}")
    if isinstance(value, (float, np.floating)) and float(value).is_integer():
        value = int(value)
    if not isinstance(value, (int, np.integer)):
        raise InvalidInputError(f"{name}: expected an integer, got {value!r}")
    if value < minimum:
        raise InvalidInputError(f"{name}: must be >= {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise InvalidInputError(f"{name}: at most {maximum:,} is supported, got {value!r}")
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


#: The largest friction coefficient taken (Coulomb's ``mu``; rubber on dry surfaces is about
#: 1-2): beyond it the cones' arithmetic overflows (``mu = 1e308`` gave a Ferrari-Canny
#: epsilon of 0 and a linprog crash) without describing any real contact.
MU_MAX = 10.0

#: The most edges of a linearised friction cone (4-16 in practice; 10^6 made an LP hang).
EDGES_MAX = 1024


def friction(name: str, value: object) -> float:
    """A friction coefficient in ``(0, MU_MAX]``."""
    mu = real(name, value, minimum=0.0, strict=True)
    if mu > MU_MAX:
        raise InvalidInputError(
            f"{name}: must be <= {MU_MAX:g} (a friction coefficient), got {mu:g}"
        )
    return mu


def edges(name: str, value: object) -> int:
    """The edge count of a linearised friction cone, in ``[3, EDGES_MAX]``."""
    return integer(name, value, minimum=3, maximum=EDGES_MAX)


#: The largest closing force taken, N (industrial grippers reach a few kN; 1e308 N
#: overflowed the pad pressure into a failed least-squares solve).
FORCE_MAX = 1e5


def force(name: str, value: object) -> float:
    """A closing force in ``(0, FORCE_MAX]`` N."""
    f = real(name, value, minimum=0.0, strict=True)
    if f > FORCE_MAX:
        raise InvalidInputError(f"{name}: must be <= {FORCE_MAX:g} N, got {f:g}")
    return f
