"""wrenchspace: analytic grasp analysis with soft and area contacts.

Every contact model yields a contact wrench set (:class:`~wrenchspace.contacts.WrenchSet`);
every metric in :mod:`wrenchspace.quality` consumes wrench sets.

>>> import wrenchspace as ws
>>> soft = ws.SoftPoint(mu=0.5, gamma=0.004, max_force=10.0)
>>> grasp = ws.ContactGrasp((ws.Contact.at(soft, [0, 0, -0.02], [0, 0, 1]),
...                          ws.Contact.at(soft, [0, 0, 0.02], [0, 0, -1])))
>>> ws.force_closure(grasp).force_closure
True

Every workflow is reachable from here: the contact models and metrics above, the rest
(closing the jaws, reliability, planning, suction, tactile, prehension, ICR, evaluation,
dataset runs, simulation) and the submodules themselves (``ws.closing``, ``ws.suction``,
...) are imported when first used, so that ``import wrenchspace`` (and the command line's
``--help``) imports no scipy, trimesh or solver.
"""

from typing import TYPE_CHECKING, Any

from .constants import GRAVITY, STANDARD_GRAVITY
from .errors import (
    InvalidInputError,
    MissingDependencyError,
    NoContactError,
    SolverError,
    WrenchSpaceError,
)
from .tolerances import Tolerances, tol

if TYPE_CHECKING:  # what the names below are, for type checkers (imported on first use)
    from .contacts import (
        Contact,
        ContactModel,
        Frictionless,
        PointWithFriction,
        SoftPoint,
        WrenchSet,
    )
    from .contacts.area import FrictionCone6D, MaxForceEllipsoid, Reach, SoftPointFromPatch
    from .grasps import ContactGrasp, ParallelJawGrasp
    from .grippers import YUMI, ParallelJawGripper
    from .io.grippers import read_gripper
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
    from .wrench import grasp_map

#: Names imported on first use (``ws.NAME``), and the module each comes from.
_LAZY = {
    # the core: contact models, grasps, grippers, patches and metrics (``import wrenchspace``
    # imports none of them, so that the command line starts fast)
    **dict.fromkeys(
        ["Contact", "ContactModel", "Frictionless", "PointWithFriction", "SoftPoint", "WrenchSet"],
        "contacts",
    ),
    **dict.fromkeys(
        ["FrictionCone6D", "MaxForceEllipsoid", "Reach", "SoftPointFromPatch"], "contacts.area"
    ),
    **dict.fromkeys(["ContactGrasp", "ParallelJawGrasp"], "grasps"),
    **dict.fromkeys(["YUMI", "ParallelJawGripper"], "grippers"),
    "read_gripper": "io.grippers",
    **dict.fromkeys(["jaw_contacts", "resists_gravity"], "jaws"),
    **dict.fromkeys(["GraspableObject", "load_object"], "objects"),
    **dict.fromkeys(["ContactPatch", "contact_patches"], "patch"),
    **dict.fromkeys(
        [
            "ferrari_canny",
            "force_closure",
            "grasp_caliber",
            "grasp_intensity",
            "gravity_resistance",
            "gws_volume",
            "task_scale",
            "wrench_resistance",
        ],
        "quality",
    ),
    "grasp_map": "wrench",
    **dict.fromkeys(["Closing", "close_jaws", "close_jaws_many"], "closing"),
    "reliability": "robust",
    "reliability_many": "robust",
    "Reliability": "robust",
    **dict.fromkeys(
        ["DEFAULT_UNCERTAINTY", "NOMINAL", "SUCTION_UNCERTAINTY", "Uncertainty"], "uncertainty"
    ),
    **dict.fromkeys(["GRASP_MODELS", "GraspModel", "grasp_model"], "grasp_models"),
    "ParallelJaws": "grasp_models.jaws",
    "SuctionCupModel": "grasp_models.suction",
    **dict.fromkeys(["CRITERIA", "register_criterion"], "criteria"),
    **dict.fromkeys(["Plan", "plan_grasps"], "planning"),
    "antipodal_grasps": "sampling",
    **dict.fromkeys(["JawContacts", "exact_load_margin"], "jaws"),
    "bundled_names": "bundled",  # the objects themselves: ws.bundled.bundled(name)
    **dict.fromkeys(["ExactPatch", "area_model"], "contacts.area"),
    "SuctionGrasp": "grasps",
    **dict.fromkeys(["BELLOWS_20MM", "SuctionCup"], "grippers"),
    "read_cup": "io.grippers",
    **dict.fromkeys(["SoftSuction", "SuctionRing"], "contacts.suction"),
    "seal_formation": "suction_seal",
    **dict.fromkeys(["suction_metrics", "suction_resistance", "suction_targets"], "suction"),
    "TactileContact": "contacts.tactile",
    **dict.fromkeys(
        [
            "Hand",
            "TactilePad",
            "TactileSnapshot",
            "evaluate_predictions",
            "predict_tactile",
            "three_finger_hand",
        ],
        "tactile",
    ),
    "read_snapshot": "io.tactile",
    **dict.fromkeys(["Digit", "Layout", "analyse_trial", "compare_conditions"], "prehension"),
    **dict.fromkeys(["read_layout", "read_trial"], "io.prehension"),
    **dict.fromkeys(["ContactGraph", "ews_approximation", "grow_regions", "prototype_gws"], "icr"),
    **dict.fromkeys(["cross_validate", "evaluate", "predict"], "evaluation"),
    **dict.fromkeys(["Dataset", "LabelledGrasp", "read_dataset", "write_dataset"], "io.dataset"),
    **dict.fromkeys(["export_results", "label_dataset", "plan_objects", "read_run"], "engine"),
    "write_report": "report",
    **dict.fromkeys(
        ["SimSettings", "simulate_grasp", "simulate_labels", "simulate_trials"], "sim"
    ),
    **dict.fromkeys(["demo_rows", "example_rows"], "showcase"),
    **dict.fromkeys(["read_contacts", "write_contacts"], "io"),
}

#: Submodules reachable as attributes (``ws.closing``), imported on first use.
_SUBMODULES = (
    "bundled",
    "closing",
    "contacts",
    "criteria",
    "engine",
    "evaluation",
    "geometry",
    "grasp_models",
    "grasps",
    "grippers",
    "icr",
    "io",
    "jaws",
    "limit_surface",
    "patch",
    "planning",
    "plotting",
    "prehension",
    "quality",
    "report",
    "robust",
    "sampling",
    "showcase",
    "sim",
    "suction",
    "suction_seal",
    "tactile",
    "uncertainty",
)


def __getattr__(name: str):
    """PEP 562: the lazily imported names and submodules."""
    from importlib import import_module

    value: Any
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("wrenchspace")
        except PackageNotFoundError:  # pragma: no cover - running from a source tree
            value = "0.0.0+unknown"
    elif name in _LAZY:
        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
    elif name in _SUBMODULES:
        value = import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY, *_SUBMODULES})


__all__ = [
    "GRAVITY",
    "STANDARD_GRAVITY",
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
    *sorted(_LAZY),
]
