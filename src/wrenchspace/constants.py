"""Physical constants, defined once.

``STANDARD_GRAVITY`` is the magnitude of gravity every default uses (m/s^2), and
``GRAVITY`` the default gravity vector: along ``-z`` of the frame it is given in (the
object's or mesh's frame, z up, as a mesh usually lies on its table).
"""

from __future__ import annotations

__all__ = ["GRAVITY", "STANDARD_GRAVITY"]

#: Magnitude of gravity, m/s^2 (9.81, the value of the papers' examples).
STANDARD_GRAVITY: float = 9.81
#: The default gravity vector, m/s^2.
GRAVITY: tuple[float, float, float] = (0.0, 0.0, -STANDARD_GRAVITY)
