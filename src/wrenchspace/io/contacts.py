"""File formats: contacts JSON.

A contacts file describes a grasp as contacts on an object (object frame, SI units)::

    {"com": [0, 0, 0], "torque_scale": null, "mass": 0.046,
     "contacts": [{"position": [0, 0, -0.04], "normal": [0, 0, 1], "model": "soft_point",
                   "mu": 0.5, "gamma": 0.004, "max_force": 10.0, "edges": 8,
                   "tangent": [1, 0, 0]}]}

Top level: ``contacts`` (required, non-empty); ``com`` (metres, default the origin);
``torque_scale`` (1/m, default ``1 / (largest distance from the COM to a contact)``);
``mass`` (kg, optional: the weight that ``--gravity`` defaults to); ``name`` and
``description`` (optional text).

Per contact: ``position`` (m) and ``normal`` (inward, normalised on load) are required;
``model`` is one of :data:`CONTACT_MODELS` and its parameters are the fields of that model's
class (``mu``, ``gamma``, ``max_force`` (N, default 1), ``edges`` (default 8),
``linearisation``, ``planes``; the suction models' ``radius``, ``vacuum``, ``kappa``);
``tangent`` (optional) fixes the direction of the first cone edge. Unknown fields are
errors, so a typo does not silently fall back to a default. Area, tactile and exact contacts
have no file form: they are built from patches or readings.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import _validate
from .._data import example_names, example_path
from ..contacts import Contact, Frictionless, PointWithFriction, SoftPoint
from ..contacts.suction import SoftSuction, SuctionRing
from ..errors import InvalidInputError
from ..grasps import ContactGrasp
from .files import read_json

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

#: Contact model names in files, and the classes they build.
CONTACT_MODELS: dict[str, type] = {
    "frictionless": Frictionless,
    "point": PointWithFriction,
    "soft_point": SoftPoint,
    "suction_ring": SuctionRing,
    "soft_suction": SoftSuction,
}
_MODEL_NAMES = {cls: name for name, cls in CONTACT_MODELS.items()}
_PLACEMENT = ("position", "normal", "tangent", "model")
_TOP_LEVEL = ("contacts", "com", "torque_scale", "mass", "name", "description")


@dataclass(frozen=True, eq=False)
class GraspFile:
    """A parsed contacts file: the grasp and the file's optional extras."""

    grasp: ContactGrasp
    mass: float | None = None
    name: str | None = None
    description: str | None = None
    source: str = "<data>"


def _parse_contact(i: int, item: Any) -> Contact:
    where = f"contacts[{i}]"
    if not isinstance(item, dict):
        raise InvalidInputError(f"{where}: expected an object, got {item!r}")
    model_name = item.get("model")
    if model_name is None:
        raise InvalidInputError(f"{where}.model: missing (one of {', '.join(CONTACT_MODELS)})")
    if model_name not in CONTACT_MODELS:
        raise InvalidInputError(
            f"{where}.model: unknown model {model_name!r} (one of {', '.join(CONTACT_MODELS)})"
        )
    cls = CONTACT_MODELS[model_name]
    params = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(item) - set(params) - set(_PLACEMENT))
    if unknown:
        raise InvalidInputError(f"{where}.{unknown[0]}: unknown field for model {model_name!r}")
    for name, f in params.items():
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if required and name not in item:
            raise InvalidInputError(f"{where}.{name}: missing (required by model {model_name!r})")
    for name in ("position", "normal"):
        if name not in item:
            raise InvalidInputError(f"{where}.{name}: missing")
    position = _validate.vector(f"{where}.position", item["position"], 3)
    normal = _validate.vector(f"{where}.normal", item["normal"], 3, nonzero=True)
    tangent = item.get("tangent")
    if tangent is not None:
        tangent = _validate.vector(f"{where}.tangent", tangent, 3, nonzero=True)
    try:
        model = cls(**{k: v for k, v in item.items() if k in params})
        return Contact.at(model, position, normal, tangent)
    except InvalidInputError as exc:
        raise InvalidInputError(f"{where}.{exc}") from None


def parse_contacts(data: Any, source: str = "<data>") -> GraspFile:
    """Build a :class:`GraspFile` from the decoded JSON of a contacts file.

    Raises:
        InvalidInputError: naming the offending field (``contacts[1].mu: ...``).
    """
    if not isinstance(data, dict):
        raise InvalidInputError(f"{source}: expected a JSON object at the top level")
    unknown = sorted(set(data) - set(_TOP_LEVEL))
    if unknown:
        raise InvalidInputError(f"{unknown[0]}: unknown top-level field")
    items = data.get("contacts")
    if not isinstance(items, list) or not items:
        raise InvalidInputError(f"contacts: expected a non-empty list, got {items!r}")
    contacts = tuple(_parse_contact(i, item) for i, item in enumerate(items))
    com = _validate.vector("com", data.get("com", [0.0, 0.0, 0.0]), 3)
    torque_scale = data.get("torque_scale")
    if torque_scale is not None:
        torque_scale = _validate.real("torque_scale", torque_scale, minimum=0.0, strict=True)
    mass = data.get("mass")
    if mass is not None:
        mass = _validate.real("mass", mass, minimum=0.0)
    for key in ("name", "description"):
        if data.get(key) is not None and not isinstance(data[key], str):
            raise InvalidInputError(f"{key}: expected text, got {data[key]!r}")
    return GraspFile(
        ContactGrasp(contacts, com, torque_scale),
        mass,
        data.get("name"),
        data.get("description"),
        source,
    )


def read_contacts(path: str | Path) -> GraspFile:
    """Read a contacts JSON file (see the module docstring for the format)."""
    return parse_contacts(read_json(path, "contacts"), str(path))


def grasp_to_dict(grasp: ContactGrasp, mass: float | None = None) -> dict[str, Any]:
    """The contacts-file form of a grasp (normals and tangents from the contact frames)."""
    contacts = []
    for i, c in enumerate(grasp.contacts):
        name = _MODEL_NAMES.get(type(c.model))
        if name is None:
            raise InvalidInputError(
                f"grasp.contacts[{i}]: a {type(c.model).__name__} contact has no contacts-file "
                f"form (the file's models: {', '.join(CONTACT_MODELS)}); area, tactile and "
                "exact contacts are built from their patches or readings, not from parameters"
            )
        entry: dict[str, Any] = {
            "position": c.p_OC.tolist(),
            "normal": c.normal.tolist(),
            "tangent": c.R_OC[:, 0].tolist(),
            "model": name,
        }
        params: Any = c.model  # one of CONTACT_MODELS' dataclasses
        entry.update(dataclasses.asdict(params))
        contacts.append(entry)
    out: dict[str, Any] = {
        "com": grasp.com.tolist(),
        "torque_scale": grasp.torque_scale,
        "contacts": contacts,
    }
    if mass is not None:
        out["mass"] = float(mass)
    return out


def write_contacts(grasp: ContactGrasp, path: str | Path, mass: float | None = None) -> None:
    """Write a grasp as a contacts JSON file that :func:`read_contacts` reads back."""
    Path(path).write_text(
        json.dumps(grasp_to_dict(grasp, mass), indent=2) + "\n", encoding="utf-8"
    )
