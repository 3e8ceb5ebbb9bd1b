"""The project's own test objects: non-planar shapes of a few centimetres, made in code.

Procedural, so the repository carries no mesh files: each is built with manifold3d
(revolutions, extrusions and Booleans) when first asked for, then cached.

========== ========================================================= ======= ====
name       shape                                                     mass    mu
========== ========================================================= ======= ====
bottle     40 mm body, rounded shoulder, 16 mm neck, 95 mm tall      from    0.5
mug        44 mm cup with 3 mm walls and a loop handle, 55 mm tall   PLA     0.5
vase       wavy surface of revolution, 29-47 mm across, 80 mm tall   density 0.5
bracket    L-bracket, 6 mm thick, rounded corner, a boss and a hole  (1240   0.5
                                                                     kg/m^3)
========== ========================================================= ======= ====

Units are metres; each sits with its base on ``z = 0``. ``wrenchspace objects --export DIR``
writes them as STL files.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np

from .errors import InvalidInputError
from .objects import DEFAULT_DENSITY, DEFAULT_MU, GraspableObject

__all__ = ["BUNDLED", "bundled", "bundled_names"]

_SEGMENTS = 48


def _revolve(profile: np.ndarray):
    """A solid of revolution about z from a closed (r, z) profile, metres."""
    import manifold3d

    return manifold3d.Manifold.revolve(manifold3d.CrossSection([profile]), _SEGMENTS)


def _to_trimesh(solid):
    import trimesh

    mesh = solid.to_mesh64()
    return trimesh.Trimesh(
        np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts), process=True
    )


def _bottle():
    z = np.linspace(0.0, 1.0, 13)
    shoulder = [(0.020 - 0.012 * (1 - np.cos(np.pi * t)) / 2, 0.060 + 0.015 * t) for t in z]
    profile = np.array(
        [(0.0, 0.0), (0.018, 0.0), (0.020, 0.002), (0.020, 0.060), *shoulder[1:],
         (0.008, 0.092), (0.009, 0.093), (0.009, 0.095), (0.0, 0.095)]
    )  # fmt: skip
    return _revolve(profile)


def _mug():
    import manifold3d

    outer = _revolve(np.array([(0.0, 0.0), (0.022, 0.0), (0.022, 0.055), (0.0, 0.055)]))
    inner = _revolve(np.array([(0.0, 0.004), (0.019, 0.004), (0.019, 0.06), (0.0, 0.06)]))
    ring = np.array(
        [
            (0.012 + 0.004 * np.cos(a), 0.004 * np.sin(a))
            for a in np.linspace(0, 2 * np.pi, 17)[:-1]
        ]
    )
    handle = manifold3d.Manifold.revolve(manifold3d.CrossSection([ring]), _SEGMENTS)
    handle = handle.rotate([90.0, 0.0, 0.0]).translate([0.030, 0.0, 0.028])
    return (outer + handle) - inner


def _vase():
    z = np.linspace(0.0, 0.08, 33)
    r = 0.017 + 0.004 * np.sin(z / 0.08 * 2.5 * np.pi) + 0.03 * z
    profile = np.vstack([[0.0, 0.0], np.column_stack([r, z]), [0.0, 0.08]])
    return _revolve(profile)


def _bracket():
    import manifold3d

    t, a, b, depth, rc = 0.006, 0.040, 0.030, 0.025, 0.010
    corner = [(rc - rc * np.cos(p), rc - rc * np.sin(p)) for p in np.linspace(0, np.pi / 2, 9)]
    # L profile in (x, y): a leg along x and one along y, the outer corner rounded.
    profile = np.array([*corner, (a, 0.0), (a, t), (t, t), (t, b), (0.0, b)])
    plate = manifold3d.Manifold.extrude(manifold3d.CrossSection([profile]), depth)
    # Stand it up: y becomes z (the long leg lies on the table), centred in y.
    plate = plate.rotate([90.0, 0.0, 0.0]).translate([0.0, 0.5 * depth, 0.0])
    boss = manifold3d.Manifold.cylinder(0.009, 0.006, 0.006, _SEGMENTS)
    boss = boss.translate([0.028, 0.0, t - 0.001])
    hole = manifold3d.Manifold.cylinder(0.02, 0.003, 0.003, _SEGMENTS, True)
    hole = hole.rotate([0.0, 90.0, 0.0]).translate([0.5 * t, 0.0, 0.02])
    return (plate + boss) - hole


#: name -> builder of the manifold3d solid.
BUNDLED: dict[str, Callable] = {
    "bottle": _bottle,
    "mug": _mug,
    "vase": _vase,
    "bracket": _bracket,
}


def bundled_names() -> list[str]:
    """The bundled objects' names."""
    return list(BUNDLED)


@cache
def bundled(name: str) -> GraspableObject:
    """A bundled object (mass from PLA's density, COM of the uniform solid, mu 0.5)."""
    if name not in BUNDLED:
        raise InvalidInputError(f"object: must be one of {', '.join(BUNDLED)}; got {name!r}")
    mesh = _to_trimesh(BUNDLED[name]())
    return GraspableObject.from_mesh(mesh, mu=DEFAULT_MU, density=DEFAULT_DENSITY, name=name)
