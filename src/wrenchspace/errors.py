"""The one exception hierarchy of wrenchspace.

Every error the library raises on purpose is a :class:`WrenchSpaceError`, so a caller
(and the CLI) can tell the library's own, explained failures from programming errors.

- :class:`InvalidInputError` (also a ``ValueError``): bad input, raised early, with a
  message that names the field and the offending value.
- :class:`NoContactError`: a gripper or pad does not touch the object.
- :class:`SolverError` (also a ``RuntimeError``): a numerical back end failed. A solver
  failure is always reported as this error, never turned into a ``False``.
- :class:`MissingDependencyError` (also an ``ImportError``): an optional dependency that a
  feature needs is not installed; the message says which extra provides it.
"""

from __future__ import annotations

__all__ = [
    "InvalidInputError",
    "MissingDependencyError",
    "NoContactError",
    "SolverError",
    "WrenchSpaceError",
]


class WrenchSpaceError(Exception):
    """Base class of all errors raised by wrenchspace."""


class InvalidInputError(WrenchSpaceError, ValueError):
    """Input that cannot be used; the message names the field and the value."""


class NoContactError(WrenchSpaceError):
    """A gripper, pad or cup does not touch the object."""


class SolverError(WrenchSpaceError, RuntimeError):
    """A QP, LP, conic or hull back end failed to produce an answer."""


class MissingDependencyError(WrenchSpaceError, ImportError):
    """An optional dependency needed by a feature is not installed."""
