"""wrenchspace: analytic grasp analysis with soft and area contacts.

Every contact model yields a contact wrench set (:class:`~wrenchspace.contacts.WrenchSet`);
every metric in :mod:`wrenchspace.quality` consumes wrench sets.

>>> import wrenchspace as ws
>>> soft = ws.SoftPoint(mu=0.5, gamma=0.004, max_force=10.0)
>>> grasp = ws.ContactGrasp((ws.Contact.at(soft, [0, 0, -0.02], [0, 0, 1]),
...                          ws.Contact.at(soft, [0, 0, 0.02], [0, 0, -1])))
>>> ws.force_closure(grasp).force_closure
True
"""

from importlib.metadata import PackageNotFoundError, version

from .contacts import (
    Contact,
    ContactModel,
    Frictionless,
    PointWithFriction,
    SoftPoint,
    WrenchSet,
)
from .errors import (
    InvalidInputError,
    MissingDependencyError,
    NoContactError,
    SolverError,
    WrenchSpaceError,
)
from .grasps import ContactGrasp
from .quality import (
    ferrari_canny,
    force_closure,
    grasp_caliber,
    grasp_intensity,
    gravity_resistance,
    gws_volume,
    task_scale,
    wrench_resistance,
)
from .tolerances import Tolerances, tol
from .wrench import grasp_map

try:
    __version__ = version("wrenchspace")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"

__all__ = [
    "Contact",
    "ContactGrasp",
    "ContactModel",
    "Frictionless",
    "InvalidInputError",
    "MissingDependencyError",
    "NoContactError",
    "PointWithFriction",
    "SoftPoint",
    "SolverError",
    "Tolerances",
    "WrenchSet",
    "WrenchSpaceError",
    "__version__",
    "ferrari_canny",
    "force_closure",
    "grasp_caliber",
    "grasp_intensity",
    "grasp_map",
    "gravity_resistance",
    "gws_volume",
    "task_scale",
    "tol",
    "wrench_resistance",
]
