"""The grasp dataset files: reading, scanning and writing a dataset, and the predictions
CSV.

**Dataset format.** A directory with

- ``grasps.csv``: one row per grasp. Required columns ``object, center_x, center_y,
  center_z, axis_x, axis_y, axis_z``; optional ``label`` (a grasp without one is scored by
  ``label`` and :func:`~wrenchspace.evaluation.predict` but cannot be evaluated),
  ``approach_x/y/z`` (default: the mesh
  axis least aligned with the closing axis), ``gravity_x/y/z`` (the direction of gravity in
  the object frame for that grasp, default ``0 0 -1``; normalised and scaled to 9.81 m/s^2),
  ``force`` (closing force, N; default the gripper's), ``mu``, ``mass`` (kg), ``com_x/y/z``
  (metres), ``scale`` (mesh units to metres, one value per object), ``opening`` (the
  jaws' opening before they close, metres; default the gripper's ``max_opening``).
  ``label`` is 1 (held)
  or 0 (dropped), or an empirical success rate in ``[0, 1]`` (a grasp counts as a success
  for the classification metrics when ``label >= 0.5``). Centres are in mesh units (scaled
  like the mesh); empty optional cells take the default.
- the object meshes: ``NAME.stl`` (or ``.obj``, ``.ply``, ``.off``, ``.glb``) for each
  ``object`` named in the CSV, in the directory or in its ``meshes/`` folder;
- ``gripper.json`` (:mod:`wrenchspace.grippers`); the YuMi-like default when absent.

For suction grasps (:func:`~wrenchspace.evaluation.predict` with a
:class:`~wrenchspace.grippers.SuctionCup`) a row's ``center`` is the target point and its
``approach`` the approach direction; ``axis`` is required by the format but not used (any
direction not parallel to the approach).
"""

from __future__ import annotations

import csv
import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..constants import STANDARD_GRAVITY
from ..errors import InvalidInputError, WrenchSpaceError
from ..grasps import ParallelJawGrasp
from ..grippers import YUMI, ParallelJawGripper
from ..io.grippers import read_gripper
from ..objects import DEFAULT_MU, GraspableObject, load_object
from .files import csv_records

__all__ = [
    "Dataset",
    "DatasetIndex",
    "LabelledGrasp",
    "read_dataset",
    "scan_dataset",
    "write_dataset",
    "write_predictions",
]


REQUIRED = (
    "object",
    "center_x",
    "center_y",
    "center_z",
    "axis_x",
    "axis_y",
    "axis_z",
)


OPTIONAL = (
    "label",
    "approach_x",
    "approach_y",
    "approach_z",
    "gravity_x",
    "gravity_y",
    "gravity_z",
    "force",
    "mu",
    "mass",
    "com_x",
    "com_y",
    "com_z",
    "scale",
    "opening",
)


MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".glb")


@dataclass(frozen=True, eq=False)
class LabelledGrasp:
    """One row of a dataset.

    Attributes:
        object: the object's name.
        grasp: the grasp, object frame, metres.
        label: 1 held, 0 dropped, or a success rate in ``[0, 1]``.
        gravity: gravity in the object frame, m/s^2.
        force: closing force, N, or ``None`` for the gripper's.
        mu, mass, com: overrides of the object's values, or ``None``.
        row: the CSV row number (1 = the first grasp), for messages.
    """

    object: str
    grasp: ParallelJawGrasp
    label: float
    gravity: NDArray
    force: float | None = None
    mu: float | None = None
    mass: float | None = None
    com: NDArray | None = None
    row: int = 0
    approach: NDArray | None = None


@dataclass(frozen=True, eq=False)
class Dataset:
    """A labelled grasp dataset: objects, a gripper and grasps."""

    root: Path
    gripper: ParallelJawGripper
    objects: dict[str, GraspableObject]
    grasps: list[LabelledGrasp]

    @property
    def labels(self) -> NDArray:
        """``(n,)`` the labels."""
        return np.array([g.label for g in self.grasps], dtype=float)

    @property
    def object_names(self) -> NDArray:
        """``(n,)`` each grasp's object."""
        return np.array([g.object for g in self.grasps])


def _number(row: dict[str, str], key: str, where: str, default: float | None = None):
    text = (row.get(key) or "").strip()
    if not text:
        if default is None and key in REQUIRED:
            raise InvalidInputError(f"{where}: {key}: missing value")
        return default
    try:
        value = float(text)
    except ValueError:
        raise InvalidInputError(f"{where}: {key}: expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise InvalidInputError(f"{where}: {key}: must be finite, got {text!r}")
    return value


def _vector(row, prefix, where, default=None):
    vals = [_number(row, f"{prefix}_{c}", where, None) for c in "xyz"]
    if all(v is None for v in vals):
        return default
    if any(v is None for v in vals):
        raise InvalidInputError(f"{where}: {prefix}_x/y/z: give all three or none")
    return np.array(vals, dtype=float)


def _find_mesh(root: Path, name: str) -> Path:
    for folder in (root, root / "meshes"):
        for suffix in MESH_SUFFIXES:
            path = folder / f"{name}{suffix}"
            if path.is_file():
                if not path.resolve().is_relative_to(root.resolve()):
                    raise InvalidInputError(
                        f"{root / 'grasps.csv'}: object {name!r}: {path} leads outside the "
                        "dataset folder (a link); copy the mesh in"
                    )
                return path
    raise InvalidInputError(
        f"{root / 'grasps.csv'}: object {name!r}: no mesh {name}.stl/.obj/.ply/.off/.glb in "
        f"{root} or {root / 'meshes'}"
    )


@contextmanager
def _csv_rows(root: Path) -> Iterator[tuple[Path, Iterator[tuple[int, dict[str, str]]]]]:
    """The CSV's path and its rows ``(number, row)``, numbered from 1, after the column
    checks; read as they are consumed (:func:`~wrenchspace.io.files.csv_records`)."""
    csv_path = root / "grasps.csv"
    if not csv_path.is_file():
        raise InvalidInputError(f"dataset: no grasps.csv in {str(root)!r}")
    with csv_records(csv_path, "dataset") as (columns, records):
        missing = [c for c in REQUIRED if c not in columns]
        if missing:
            raise InvalidInputError(f"{csv_path}: missing column(s) {', '.join(missing)}")
        unknown = [c for c in columns if c not in REQUIRED + OPTIONAL]
        if unknown:
            raise InvalidInputError(
                f"{csv_path}: unknown column(s) {', '.join(unknown)}; known: "
                f"{', '.join(REQUIRED + OPTIONAL)}"
            )
        yield csv_path, ((i, dict(zip(columns, values, strict=True))) for i, values in records)


def _row_scale(r: dict[str, str], where: str, scales: dict[str, float]) -> str:
    """Check a row's object and scale against the earlier rows'; its object's name."""
    name = (r.get("object") or "").strip()
    if not name:
        raise InvalidInputError(f"{where}: object: missing value")
    if "/" in name or "\\" in name or name in (".", "..") or ":" in name:
        raise InvalidInputError(
            f"{where}: object: must be a plain name (the mesh file's stem in the dataset "
            f"folder or its meshes/), got {name!r}"
        )
    s = _number(r, "scale", where, 1.0)
    if scales.setdefault(name, s) != s:
        raise InvalidInputError(
            f"{where}: scale: object {name!r} has scale {scales[name]} in an earlier row, {s} here"
        )
    return name


def _parse_row(r: dict[str, str], i: int, where: str, scale: float) -> LabelledGrasp:
    """One CSV row as a labelled grasp (the message of a bad value names row and column)."""
    name = r["object"].strip()
    try:
        center = _vector(r, "center", where) * scale
        g = _vector(r, "gravity", where, np.array([0.0, 0.0, -1.0]))
        if not np.linalg.norm(g) > 0:
            raise InvalidInputError(f"{where}: gravity_x/y/z: must not be zero")
        label = _number(r, "label", where, None)
        if label is None:  # an unlabelled grasp: scored, not evaluated
            label = float("nan")
        elif not 0.0 <= label <= 1.0:
            raise InvalidInputError(f"{where}: label: must be in [0, 1], got {label}")
        approach = _vector(r, "approach", where)
        force = _number(r, "force", where, None)
        if force is not None and not force > 0:
            raise InvalidInputError(f"{where}: force: must be > 0, got {force}")
        opening = _number(r, "opening", where, None)
        if opening is not None and not opening > 0:
            raise InvalidInputError(f"{where}: opening: must be > 0, got {opening}")
        grasp = ParallelJawGrasp(center, _vector(r, "axis", where), approach, opening)
        return LabelledGrasp(
            object=name,
            grasp=grasp,
            label=label,
            gravity=STANDARD_GRAVITY * g / np.linalg.norm(g),
            force=force,
            mu=_number(r, "mu", where, None),
            mass=_number(r, "mass", where, None),
            com=_vector(r, "com", where),
            row=i,
            approach=approach,
        )
    except InvalidInputError as exc:
        msg = str(exc)
        raise InvalidInputError(msg if msg.startswith(where) else f"{where}: {msg}") from None


def _load_objects(root: Path, scales: dict[str, float]) -> dict[str, GraspableObject]:
    objects = {}
    for name, scale in scales.items():
        mesh = _find_mesh(root, name)
        try:
            objects[name] = load_object(mesh, scale=scale, mu=DEFAULT_MU)
        except WrenchSpaceError as exc:
            raise InvalidInputError(f"{mesh}: {exc}") from None
    return objects


def _gripper(root: Path) -> ParallelJawGripper:
    path = root / "gripper.json"
    return read_gripper(path) if path.exists() or path.is_symlink() else YUMI


def read_dataset(path: str | Path) -> Dataset:
    """Read a dataset directory (format in the module docstring).

    Raises:
        InvalidInputError: a missing file or column, an unknown object, a bad value (the
            message names the row and the column), or a mesh that does not load.
    """
    root = Path(path)
    gripper = _gripper(root)
    with _csv_rows(root) as (csv_path, reader):
        rows = list(reader)
    if not rows:
        raise InvalidInputError(f"{csv_path}: no grasps")
    scales: dict[str, float] = {}
    for i, r in rows:
        _row_scale(r, f"{csv_path} row {i}", scales)
    objects = _load_objects(root, scales)
    grasps = [
        _parse_row(r, i, f"{csv_path} row {i}", scales[r["object"].strip()]) for i, r in rows
    ]
    for lg in grasps:
        _check_opening(lg, gripper, f"{csv_path} row {lg.row}")
    return Dataset(root, gripper, objects, grasps)


def _check_opening(lg: LabelledGrasp, gripper: ParallelJawGripper, where: str) -> None:
    """A row's opening must fit the dataset's gripper."""
    opening = lg.grasp.opening
    if opening is not None and opening > gripper.max_opening * (1 + 1e-12):
        raise InvalidInputError(
            f"{where}: opening: must be <= the gripper's max_opening "
            f"({gripper.max_opening:g} m), got {opening:g}"
        )


@dataclass(frozen=True, eq=False)
class DatasetIndex:
    """A dataset read without keeping its grasps (:func:`scan_dataset`), for runs over
    datasets larger than memory.

    Attributes:
        root: the directory.
        gripper: its gripper.
        objects: name -> object (meshes loaded).
        scales: name -> the mesh scale of its rows.
        n: number of grasps.
        runs: ``(object, start, stop)`` for each run of consecutive rows on one object
            (0-based, ``stop`` excluded), in file order.
    """

    root: Path
    gripper: ParallelJawGripper
    objects: dict[str, GraspableObject]
    scales: dict[str, float]
    n: int
    runs: list[tuple[str, int, int]]

    def grasps(self, start: int = 0) -> Iterator[LabelledGrasp]:
        """The grasps from index ``start`` on, parsed as they are read."""
        with _csv_rows(self.root) as (csv_path, reader):
            for i, r in itertools.islice(reader, start, None):
                yield _parse_row(r, i, f"{csv_path} row {i}", self.scales[r["object"].strip()])


def scan_dataset(path: str | Path) -> DatasetIndex:
    """Check every row of a dataset (as :func:`read_dataset`) in one streaming pass, load
    its objects and gripper, and index its runs of rows per object; memory does not grow
    with the number of grasps."""
    root = Path(path)
    gripper = _gripper(root)
    scales: dict[str, float] = {}
    runs: list[tuple[str, int, int]] = []
    n = 0
    with _csv_rows(root) as (csv_path, reader):
        for i, r in reader:
            where = f"{csv_path} row {i}"
            name = _row_scale(r, where, scales)
            _check_opening(_parse_row(r, i, where, scales[name]), gripper, where)
            if runs and runs[-1][0] == name:
                runs[-1] = (name, runs[-1][1], i)
            else:
                runs.append((name, i - 1, i))
            n = i
    if n == 0:
        raise InvalidInputError(f"{csv_path}: no grasps")
    return DatasetIndex(root, gripper, _load_objects(root, scales), scales, n, runs)


def write_dataset(
    path: str | Path,
    objects: dict[str, GraspableObject],
    grasps: Sequence[LabelledGrasp],
    gripper: ParallelJawGripper = YUMI,
    *,
    overwrite: bool = False,
) -> Path:
    """Write a dataset directory: ``NAME.stl`` per object (metres, so ``scale`` is 1),
    ``gripper.json`` and ``grasps.csv`` (each row's overrides, the centre of mass included,
    where it has them). A folder that already holds a ``grasps.csv`` is refused unless
    ``overwrite``."""
    import json

    root = Path(path)
    if (root / "grasps.csv").exists() and not overwrite:
        raise InvalidInputError(
            f"dataset: {str(root)!r} already holds a dataset (grasps.csv); choose another "
            "folder or overwrite it explicitly"
        )
    root.mkdir(parents=True, exist_ok=True)
    for name, obj in objects.items():
        obj.mesh.export(root / f"{name}.stl")
    (root / "gripper.json").write_text(json.dumps(gripper.to_dict(), indent=2))
    columns = [*REQUIRED, "label", "approach_x", "approach_y", "approach_z"]
    columns += ["gravity_x", "gravity_y", "gravity_z", "force", "mu", "mass", "opening"]
    columns += ["com_x", "com_y", "com_z"]
    with (root / "grasps.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for lg in grasps:
            g = lg.grasp
            gdir = lg.gravity / np.linalg.norm(lg.gravity)
            opt = [lg.force, lg.mu, lg.mass, g.opening]
            com = ["", "", ""] if lg.com is None else list(lg.com)
            label = "" if math.isnan(lg.label) else lg.label
            w.writerow(
                [lg.object, *g.center, *g.axis, label, *g.approach, *gdir]
                + ["" if v is None else v for v in opt]
                + com
            )
    return root


def write_predictions(
    path: str | Path,
    rows: Iterable[tuple[LabelledGrasp, Sequence[float]]],
    names: Sequence[str],
) -> Path:
    """The predictions CSV (the one writer of it: ``evaluate --predictions``, ``label``'s
    ``predictions.csv`` and ``export``): one row per grasp, its row number, object, label
    and score per model (``q_<name>``; ``nan`` where there is none). ``rows``: ``(grasp,
    scores)`` pairs, e.g. ``zip(dataset.grasps, scores)``; streamed, not kept."""
    path = Path(path)
    try:
        with path.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["row", "object", "label", *(f"q_{n}" for n in names)])
            for lg, q in rows:
                label = "" if math.isnan(lg.label) else lg.label
                w.writerow([lg.row, lg.object, label, *(f"{v:.6g}" for v in q)])
    except OSError as exc:
        raise InvalidInputError(f"predictions: cannot write {str(path)!r} ({exc})") from None
    return path
