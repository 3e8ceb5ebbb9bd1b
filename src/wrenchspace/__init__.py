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
from .contacts.area import FrictionCone6D, MaxForceEllipsoid, Reach, SoftPointFromPatch
from .errors import (
    InvalidInputError,
    MissingDependencyError,
    NoContactError,
    SolverError,
    WrenchSpaceError,
)
from .grasps import ContactGrasp, ParallelJawGrasp
from .grippers import YUMI, ParallelJawGripper, read_gripper
from .jaws import jaw_contacts, resists_gravity
from .objects import GraspableObject, load_object
from .patch import ContactPatch, contact_patches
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
    "YUMI",
    "Contact",
    "ContactGrasp",
    "ContactModel",
    "ContactPatch",
    "FrictionCone6D",
    "Frictionless",
    "GraspableObject",
    "InvalidInputError",
    "MaxForceEllipsoid",
    "MissingDependencyError",
    "NoContactError",
    "ParallelJawGrasp",
    "ParallelJawGripper",
    "PointWithFriction",
    "Reach",
    "SoftPoint",
    "SoftPointFromPatch",
    "SolverError",
    "Tolerances",
    "WrenchSet",
    "WrenchSpaceError",
    "__version__",
    "contact_patches",
    "ferrari_canny",
    "force_closure",
    "grasp_caliber",
    "grasp_intensity",
    "grasp_map",
    "gravity_resistance",
    "gws_volume",
    "jaw_contacts",
    "load_object",
    "read_gripper",
    "resists_gravity",
    "task_scale",
    "tol",
    "wrench_resistance",
]
