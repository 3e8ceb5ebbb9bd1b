"""Contact patches of compliant pads on a mesh (6DFC paper, sec. IV-C.1; REACH).

For a :class:`~wrenchspace.grasps.ParallelJawGrasp` each pad sweeps, as the jaws close, the
box ``footprint x [-opening/2, opening/2]`` along the closing axis. The constructive solid
geometry intersection of that box with the object (manifold3d) gives the part of the object
surface each pad can reach; it is computed with one Boolean for both jaws, on two thin slabs
of the box that are sure to hold each jaw's first touch and its deepest press (the cost of a
Boolean grows with its output). Jaw ``j`` first touches the object at the extreme point
``s_0`` of that solid along its closing direction (both jaws touch at once, assumption 4 of
the paper) and is then pressed in by a depth ``d``: the pad volume at that depth,
``s <= s_0 + d``, overlaps the object in the **contact patch**, the object triangles that
face the jaw (within :data:`MAX_CONTACT_ANGLE` of its closing direction), clipped at the
plane ``s = s_0 + d``. ``method="clip"`` finds the same surface
without a Boolean, by clipping the faces under the footprint against its four side planes.

Pressure (Winkler or mattress foundation): a surface point at penetration
``delta = s_0 + d - s`` carries the normal pressure ``p = E delta / t`` (assumption 5 of the
paper: the pad pushes normally to the surface). Integrating the linear ``delta`` exactly
over each triangle (REACH's barycentric integration) gives its normal force along its
inward unit normal ``n_t``

    f_N,t = (E / t) A_t (delta_1 + delta_2 + delta_3) / 3

at the point ``p_t = (sum_i delta_i x_i + (sum_i delta_i)(sum_i x_i)) / (4 sum_i delta_i)``,
the centroid of the pressure over the triangle. The jaw's closing force is the patch's
force along the closing direction ``a``, ``sum_t f_N,t (n_t . a)``: on a patch that wraps
around an edge the normal forces add up to more than the closing force, as on a wedge.
The depth ``d`` is the one at which the pad's force along ``a``,
``(E / t) sum_t (n_t . a) integral of delta``, equals the closing force (Newton's method on
the exact integral of the clipped, piecewise linear penetration); when even ``max_depth``
gives less, the pad is saturated (fully pressed), the patch is the one at ``max_depth`` and
its pressures are scaled up to the closing force. The patch frame is at the pressure centre
with z along the force-weighted mean inward normal and x along the approach direction
projected on the tangent plane.

The package: :mod:`~wrenchspace.patch.core` (the patch), :mod:`~wrenchspace.patch.surface`
(the surface under the pads, first touch, the patches of a grasp) and
:mod:`~wrenchspace.patch.pressing` (the pads pressed to their depth).
"""

from .core import MAX_CONTACT_ANGLE, PATCH_DEPTHS, ContactPatch, subdivide_many
from .pressing import (
    Pressed,
    clip_below,
    press,
    press_many,
    pressed_area_integral,
)
from .surface import (
    IN_JAW_0,
    IN_JAW_1,
    NOT_BETWEEN,
    NOT_UNDER,
    OPEN_TOUCH,
    PATCH_METHODS,
    TOUCHED,
    JawCollisionError,
    clip_rect,
    contact_patches,
    first_touch,
    first_touches,
    footprint_surface,
    in_reach,
    pad_surface,
    patches_from_surface,
)

__all__ = [
    "IN_JAW_0",
    "IN_JAW_1",
    "MAX_CONTACT_ANGLE",
    "NOT_BETWEEN",
    "NOT_UNDER",
    "OPEN_TOUCH",
    "PATCH_DEPTHS",
    "PATCH_METHODS",
    "TOUCHED",
    "ContactPatch",
    "JawCollisionError",
    "Pressed",
    "clip_below",
    "clip_rect",
    "contact_patches",
    "first_touch",
    "first_touches",
    "footprint_surface",
    "in_reach",
    "pad_surface",
    "patches_from_surface",
    "press",
    "press_many",
    "pressed_area_integral",
    "subdivide_many",
]
