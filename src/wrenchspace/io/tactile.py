"""The tactile snapshot file (JSON): the hand, its pads' poses and taxel readings, the
finger Jacobians and joint torque limits, the object's mass and friction (format in the
README and :mod:`wrenchspace.tactile`)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from .. import _validate
from ..constants import GRAVITY
from ..errors import InvalidInputError
from ..grippers import TactilePad
from ..tactile import (
    PadReading,
    TactileSnapshot,
)
from .files import read_json

__all__ = ["parse_snapshot", "read_snapshot", "snapshot_to_dict", "write_snapshot"]


def _pad_from_json(i: int, d: Any) -> PadReading:
    where = f"pads[{i}]"
    if not isinstance(d, dict):
        raise InvalidInputError(f"{where}: expected an object")
    known = {"name", "rows", "cols", "pitch", "radius", "pose", "readings", "jacobian",
             "joints", "torque_limits"}  # fmt: skip
    unknown = sorted(set(d) - known)
    if unknown:
        raise InvalidInputError(f"{where}: unknown field(s) {', '.join(unknown)}")
    try:
        pad = TactilePad(
            str(d.get("name", f"pad{i}")),
            d["rows"],
            d["cols"],
            tuple(d.get("pitch", (0.0034, 0.0034))),
            d.get("radius", 0.0),
        )
        pose = d.get("pose", {})
        R = np.asarray(pose.get("rotation", np.eye(3)), dtype=float)
        if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-6):
            raise InvalidInputError("pose.rotation: expected a 3 x 3 rotation matrix")
        p = _validate.vector("pose.position", pose.get("position", [0, 0, 0]), 3)
        g = np.asarray(d["readings"], dtype=float)
        if g.shape != (pad.rows, pad.cols):
            raise InvalidInputError(
                f"readings: expected {pad.rows} x {pad.cols} values, got shape {g.shape}"
            )
        if not np.all(np.isfinite(g)) or np.any(g < 0):
            raise InvalidInputError("readings: must be finite and >= 0")
        if ("jacobian" in d) == ("joints" in d):
            raise InvalidInputError("jacobian/joints: give the pad's joints or its Jacobian")
        J, joints = None, None
        if "joints" in d:
            joints = _joints_from_json(d["joints"])
            k = len(joints)
        else:
            J = np.asarray(d["jacobian"], dtype=float)
            if J.ndim != 2 or J.shape[0] != 3 or not np.all(np.isfinite(J)):
                raise InvalidInputError(f"jacobian: expected 3 x k numbers, got shape {J.shape}")
            k = J.shape[1]
        tau = _validate.vector("torque_limits", d["torque_limits"], k)
    except KeyError as exc:
        raise InvalidInputError(f"{where}: missing field {exc.args[0]!r}") from None
    except InvalidInputError as exc:
        raise InvalidInputError(f"{where}: {exc}") from None
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{where}: {exc}") from None
    return PadReading(pad, R, p, g, J, tau, joints)


def _joints_from_json(value: Any) -> np.ndarray:
    """``joints``: a list of ``{"axis": [x, y, z], "position": [x, y, z]}`` (hand frame)."""
    if not isinstance(value, list) or not value:
        raise InvalidInputError("joints: expected a non-empty list of {axis, position}")
    rows = []
    for k, j in enumerate(value):
        if not isinstance(j, dict) or set(j) != {"axis", "position"}:
            raise InvalidInputError(f"joints[{k}]: expected {{'axis': [...], 'position': [...]}}")
        axis = _validate.vector(f"joints[{k}].axis", j["axis"], 3, nonzero=True)
        rows.append([*axis, *_validate.vector(f"joints[{k}].position", j["position"], 3)])
    return np.asarray(rows, dtype=float)


def _label(value: Any) -> float:
    """A snapshot's outcome: 1 held, 0 dropped (or a success rate in ``[0, 1]``)."""
    label = _validate.real("label", value, minimum=0)
    if label > 1:
        raise InvalidInputError(f"label: must be in [0, 1] (1 held, 0 dropped), got {label:g}")
    return label


def parse_snapshot(data: Any, name: str = "snapshot") -> TactileSnapshot:
    """A snapshot from its JSON object (format in the README)."""
    if not isinstance(data, dict):
        raise InvalidInputError(f"{name}: expected a JSON object")
    known = {"pads", "mass", "com", "mu", "gravity", "label", "name", "object"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise InvalidInputError(f"{name}: unknown field(s) {', '.join(unknown)}")
    for key in ("pads", "mass", "com", "mu"):
        if key not in data:
            raise InvalidInputError(f"{name}: missing field {key!r}")
    if not isinstance(data["pads"], list) or not data["pads"]:
        raise InvalidInputError(f"{name}: pads: expected a non-empty list")
    try:
        label = data.get("label")
        return TactileSnapshot(
            pads=[_pad_from_json(i, d) for i, d in enumerate(data["pads"])],
            mass=_validate.real("mass", data["mass"], minimum=0, strict=True),
            com=_validate.vector("com", data["com"], 3),
            mu=_validate.friction("mu", data["mu"]),
            gravity=_validate.vector(
                "gravity", data.get("gravity", list(GRAVITY)), 3, nonzero=True
            ),
            label=None if label is None else _label(label),
            name=str(data.get("name", name)),
            object=None if data.get("object") is None else str(data["object"]),
        )
    except InvalidInputError as exc:
        msg = str(exc)
        raise InvalidInputError(msg if msg.startswith(name) else f"{name}: {msg}") from None


def read_snapshot(path: str | Path) -> TactileSnapshot:
    """Read a snapshot JSON file."""
    path = Path(path)
    return parse_snapshot(read_json(path, "snapshot"), path.name)


def snapshot_to_dict(s: TactileSnapshot) -> dict[str, Any]:
    """The JSON object of a snapshot."""
    return {
        "name": s.name,
        "mass": s.mass,
        "com": s.com.tolist(),
        "mu": s.mu,
        "gravity": s.gravity.tolist(),
        **({} if s.label is None else {"label": s.label}),
        **({} if s.object is None else {"object": s.object}),
        "pads": [
            {
                "name": r.pad.name,
                "rows": r.pad.rows,
                "cols": r.pad.cols,
                "pitch": list(r.pad.pitch),
                "radius": r.pad.radius,
                "pose": {"rotation": r.R.tolist(), "position": r.p.tolist()},
                "readings": r.readings.tolist(),
                **(
                    {"jacobian": r.jacobian.tolist()}
                    if r.joints is None and r.jacobian is not None
                    else {
                        "joints": [
                            {"axis": j[:3].tolist(), "position": j[3:].tolist()}
                            for j in np.asarray(r.joints)
                        ]
                    }
                ),
                "torque_limits": r.torque_limits.tolist(),
            }
            for r in s.pads
        ],
    }


def write_snapshot(s: TactileSnapshot, path: str | Path) -> Path:
    """Write a snapshot JSON file."""
    path = Path(path)
    path.write_text(json.dumps(snapshot_to_dict(s)))
    return path
