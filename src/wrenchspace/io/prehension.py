"""The prehension files: the handle layout (JSON: the digit sensors poses and contact
surfaces) and the trials (CSV: per-digit forces and moments and the tracked handle pose);
formats in the README and :mod:`wrenchspace.prehension`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from .. import _validate
from ..constants import GRAVITY
from ..errors import InvalidInputError
from ..prehension import (
    SURFACE_KINDS,
    Digit,
    Layout,
    Surface,
    Trial,
)
from ..prehension.trials import POSE_COLUMNS, reading_columns
from .files import csv_records, read_json

__all__ = ["read_layout", "read_trial"]


_LAYOUT_FIELDS = ("mass", "com", "gravity", "digits")


_DIGIT_FIELDS = ("name", "rotation", "position", "model", "mu", "gamma", "surface")


_SURFACE_FIELDS = ("type", "offset", "radius", "extent", "file", "scale")


def _fields(where: str, value: Any, known: tuple[str, ...], required: tuple[str, ...] = ()):
    """``value`` as a JSON object with only ``known`` fields and all ``required`` ones."""
    if not isinstance(value, dict):
        raise InvalidInputError(f"{where}: expected an object, got {type(value).__name__}")
    unknown = sorted(set(value) - set(known))
    if unknown:
        raise InvalidInputError(f"{where}.{unknown[0]}: unknown field (known: {', '.join(known)})")
    for name in required:
        if name not in value:
            raise InvalidInputError(f"{where}.{name}: missing")
    return value


def _surface_from_json(where: str, s: Any, root: Path) -> Surface:
    s = _fields(where, s, _SURFACE_FIELDS)
    kind = _validate.choice(f"{where}.type", s.get("type", "flat"), SURFACE_KINDS)
    mesh = None
    if kind == "mesh":
        import trimesh

        f = root / str(s.get("file", ""))
        if "file" not in s or not f.is_file():
            raise InvalidInputError(f"{where}.file: no such mesh file: {str(f)!r}")
        try:
            mesh = trimesh.load(f, force="mesh")
        except Exception as exc:  # trimesh raises many kinds on a bad file
            raise InvalidInputError(f"{where}.file: cannot read {str(f)!r} ({exc})") from None
        mesh.apply_scale(
            _validate.real(f"{where}.scale", s.get("scale", 1.0), minimum=0, strict=True)
        )
    try:
        return Surface(
            kind,
            _validate.real(f"{where}.offset", s.get("offset", 0.0)),
            _validate.real(f"{where}.radius", s.get("radius", 0.0), minimum=0),
            _validate.real(f"{where}.extent", s.get("extent", 0.02), minimum=0, strict=True),
            mesh,
        )
    except InvalidInputError as exc:  # the surface's own checks name "surface.*"
        raise InvalidInputError(f"{where.rsplit('.', 1)[0]}.{exc}") from None


def read_layout(path: str | Path) -> Layout:
    """Read a layout JSON file (format in the README). Unknown fields are errors; a mesh
    surface's ``file`` is relative to the layout file."""
    path = Path(path)
    data = read_json(path, "layout")
    try:
        data = _fields("layout", data, _LAYOUT_FIELDS, ("mass", "digits"))
        if not isinstance(data["digits"], list) or not data["digits"]:
            raise InvalidInputError("digits: expected a non-empty list of digits")
        digits = []
        for i, d in enumerate(data["digits"]):
            where = f"digits[{i}]"
            d = _fields(where, d, _DIGIT_FIELDS, ("name", "position"))
            try:
                R = np.asarray(d.get("rotation", np.eye(3)), dtype=float)
            except (TypeError, ValueError):
                R = np.zeros(0)
            if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-6):
                raise InvalidInputError(f"{where}.rotation: expected a rotation matrix")
            digits.append(
                Digit(
                    str(d["name"]),
                    R,
                    _validate.vector(f"{where}.position", d["position"], 3),
                    _surface_from_json(f"{where}.surface", d.get("surface", {}), path.parent),
                    _validate.choice(f"{where}.model", d.get("model", "soft"), ("soft", "hard")),
                    _validate.real(f"{where}.mu", d.get("mu", 1.0), minimum=0, strict=True),
                    _validate.real(f"{where}.gamma", d.get("gamma", 0.005), minimum=0),
                )
            )
        names = [d.name for d in digits]
        if len(set(names)) != len(names):
            raise InvalidInputError(f"digits: names must differ, got {names}")
        return Layout(
            tuple(digits),
            _validate.real("mass", data["mass"], minimum=0, strict=True),
            _validate.vector("com", data.get("com", [0, 0, 0]), 3),
            _validate.vector("gravity", data.get("gravity", list(GRAVITY)), 3),
        )
    except InvalidInputError as exc:
        raise InvalidInputError(f"{path.name}: {exc}") from None


#: The trial CSV's text columns.
_TRIAL_LABELS = ("subject", "condition")


def read_trial(path: str | Path, layout: Layout) -> Trial:
    """Read a trial CSV: ``time``, per digit ``NAME_fx, NAME_fy, NAME_fz, NAME_mx, NAME_my,
    NAME_mz`` (N, N m, sensor frame), and the handle pose ``handle_x, handle_y, handle_z``
    (m) and ``handle_qw, handle_qx, handle_qy, handle_qz`` (unit quaternion); optionally
    ``subject`` and ``condition`` (text, the same on every row), which pair trials for
    :func:`~wrenchspace.prehension.compare_by_subject`."""
    path = Path(path)
    with csv_records(path, "trials") as (header, records):
        rows = [values for _, values in records]
    need = ["time", *POSE_COLUMNS, *reading_columns([d.name for d in layout.digits])]
    missing = [c for c in need if c not in header]
    if missing:
        raise InvalidInputError(f"{path.name}: missing column(s) {', '.join(missing)}")
    labels: dict[str, str | None] = {}
    for name in _TRIAL_LABELS:
        if name not in header:
            labels[name] = None
            continue
        k = header.index(name)
        values = {r[k].strip() for r in rows if r and len(r) > k}
        if len(values) != 1:
            raise InvalidInputError(
                f"{path.name}: {name}: expected one value for the whole trial, got "
                f"{sorted(values)[:3]}"
            )
        labels[name] = values.pop()
    numeric = [i for i, h in enumerate(header) if h not in _TRIAL_LABELS]
    try:
        A = np.array([[float(r[i]) for i in numeric] for r in rows if r], dtype=float)
    except (ValueError, IndexError) as exc:
        raise InvalidInputError(f"{path.name}: {exc}") from None
    header = [header[i] for i in numeric]
    if A.ndim != 2 or not len(A):
        raise InvalidInputError(f"{path.name}: no samples")
    bad = np.argwhere(~np.isfinite(A))
    if len(bad):
        r, c = bad[0]
        raise InvalidInputError(f"{path.name} row {r + 1}: {header[c]}: not a finite number")
    col = {h: A[:, i] for i, h in enumerate(header)}
    q = np.column_stack([col["handle_qx"], col["handle_qy"], col["handle_qz"], col["handle_qw"]])
    norm = np.linalg.norm(q, axis=1)
    if not np.all(norm > 1e-6):
        r = int(np.argmax(~(norm > 1e-6)))
        raise InvalidInputError(
            f"{path.name} row {r + 1}: handle_qw/qx/qy/qz: a zero quaternion is no rotation"
        )
    R = Rotation.from_quat(q / norm[:, None]).as_matrix()
    p = np.column_stack([col["handle_x"], col["handle_y"], col["handle_z"]])
    # The object frame sits at the COM: move the tracked point to it.
    p = p + np.einsum("nij,j->ni", R, layout.com)
    force = {
        d.name: np.column_stack([col[f"{d.name}_f{c}"] for c in "xyz"]) for d in layout.digits
    }
    moment = {
        d.name: np.column_stack([col[f"{d.name}_m{c}"] for c in "xyz"]) for d in layout.digits
    }
    return Trial(
        col["time"], force, moment, R, p, path.stem, labels["subject"], labels["condition"]
    )
