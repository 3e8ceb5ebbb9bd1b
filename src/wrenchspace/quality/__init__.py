"""Grasp quality metrics. Each takes a grasp and returns a small frozen result dataclass.

The metrics never ask which contact model made a wrench set: the QP and LP metrics use
the H-view (or, for :func:`task_scale`, the V-view as in Krug et al. 2016), the hull
metrics the V-view.

- :func:`wrench_resistance`: ``min ||G x + w||^2`` over the H-views (Dex-Net 3.0
  supplement, Proposition 1); the grasp resists ``w`` iff the minimum is 0.
- :func:`gravity_resistance`: the same for the weight of the object at its COM.
- :func:`load_margin`: the largest factor by which ``w`` can be scaled and still be
  resisted (an LP over the same H-views).
- :func:`resists_load`: the verdict and the margin together, with the resistance QP only
  where the margin does not decide the verdict.
- :func:`task_scale`: largest ``q`` with every ``q t_j`` producible (Krug et al. 2016, eq. 8).
- :func:`ferrari_canny`: radius of the largest origin-centred ball in the GWS (Ferrari &
  Canny 1992), read off the hull's facet equations in one pass.
- :func:`gws_volume`: volume of the GWS hull.
- :func:`force_closure`: origin strictly inside the GWS (LP or hull), with ``rank(G)``.
- :func:`grasp_caliber`: smallest singular value of ``G`` (Singh & Ambike 2015).
- :func:`grasp_intensity`: ``||lambda||`` of the internal wrench ``f_H = null(G) lambda``
  (Singh & Ambike 2015, eqs. 11-12).

The package: :mod:`~wrenchspace.quality.resistance`, :mod:`~wrenchspace.quality.scaling`,
:mod:`~wrenchspace.quality.hull`, :mod:`~wrenchspace.quality.caliber`.
"""

from .base import Result
from .caliber import CaliberResult, IntensityResult, grasp_caliber, grasp_intensity
from .hull import (
    FerrariCannyResult,
    ForceClosureResult,
    VolumeResult,
    epsilon_from_hull_equations,
    ferrari_canny,
    force_closure,
    grasp_map_rank,
    gws_volume,
)
from .resistance import (
    LOAD_MARGIN_CAP,
    MARGIN_HOLDS,
    MARGIN_SURE,
    MarginResult,
    ResistanceResult,
    gravity_resistance,
    holds_by_margin,
    load_margin,
    resists_load,
    wrench_resistance,
)
from .scaling import TaskScaleResult, task_scale

__all__ = [
    "LOAD_MARGIN_CAP",
    "MARGIN_HOLDS",
    "MARGIN_SURE",
    "CaliberResult",
    "FerrariCannyResult",
    "ForceClosureResult",
    "IntensityResult",
    "MarginResult",
    "ResistanceResult",
    "Result",
    "TaskScaleResult",
    "VolumeResult",
    "epsilon_from_hull_equations",
    "ferrari_canny",
    "force_closure",
    "grasp_caliber",
    "grasp_intensity",
    "grasp_map_rank",
    "gravity_resistance",
    "gws_volume",
    "holds_by_margin",
    "load_margin",
    "resists_load",
    "task_scale",
    "wrench_resistance",
]
