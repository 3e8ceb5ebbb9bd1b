"""File formats, one module each: :mod:`~wrenchspace.io.contacts` (a grasp as contacts,
JSON), :mod:`~wrenchspace.io.dataset` (labelled grasp datasets and the predictions CSV),
:mod:`~wrenchspace.io.grippers` (gripper and suction cup JSON),
:mod:`~wrenchspace.io.tactile` (tactile snapshots) and :mod:`~wrenchspace.io.prehension`
(handle layouts and trials). The results store of dataset runs is
:mod:`wrenchspace.engine.store`. Each reader names the field and the value in its errors,
never a command-line flag (the CLI adds its own names)."""

from .contacts import (
    CONTACT_MODELS,
    GraspFile,
    example_names,
    example_path,
    grasp_to_dict,
    parse_contacts,
    read_contacts,
    write_contacts,
)

__all__ = [
    "CONTACT_MODELS",
    "GraspFile",
    "example_names",
    "example_path",
    "grasp_to_dict",
    "parse_contacts",
    "read_contacts",
    "write_contacts",
]
