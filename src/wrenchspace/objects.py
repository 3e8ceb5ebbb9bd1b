"""Graspable objects: a rigid mesh with mass, centre of mass and friction.

A :class:`GraspableObject` wraps a ``trimesh.Trimesh`` in SI units (metres). Loading
cleans the mesh so that the contact-patch CSG (:mod:`wrenchspace.patch`) can trust it:
duplicate vertices are merged, degenerate faces dropped, holes filled where trimesh can,
and the faces wound consistently with outward normals (an inverted mesh is flipped). A mesh
that is still not watertight after repair is refused with a clear error.

The manifold3d solid of the mesh (20-40 ms to build for a 20k-face mesh) is built once per
object and cached.
"""

from __future__ import annotations

import gc
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .errors import InvalidInputError

if TYPE_CHECKING:
    from .face_grid import FaceGrid

__all__ = [
    "DEFAULT_DENSITY",
    "DEFAULT_MU",
    "GraspableObject",
    "clean_mesh",
    "load_object",
    "size_warnings",
]

#: Density used for the mass when none is given: PLA, the usual 3D-printing plastic, kg/m^3.
DEFAULT_DENSITY = 1240.0
#: Friction coefficient used when none is given (rubber-like pad on plastic).
DEFAULT_MU = 0.5


def clean_mesh(mesh: Any, name: str = "mesh", *, copy: bool = True) -> Any:
    """A watertight copy of ``mesh`` with outward normals, or an :class:`InvalidInputError`
    (``copy=False``: ``mesh`` itself may be changed on the way, which saves its memory).

    A mesh that is watertight as written (every edge shared by exactly two faces, by vertex
    index) is kept as it is: merging its coincident vertices could glue two parts that
    only touch along an edge or at a vertex, as a union of convex parts often does, into a
    non-manifold mesh. Otherwise vertices equal to the bit are joined (how an STL file's
    facets share their corners), which keeps a mesh it closes with consistent winding;
    failing that, trimesh merges duplicate vertices; if that does not close
    the mesh (a triangle soup of such parts, as an STL file holds it), manifold3d's merge,
    which joins coincident vertices only where the result stays manifold, is tried; failing
    both, degenerate and duplicate faces are removed and the holes trimesh can fill are
    filled. The winding is then made consistent; a mesh of
    negative volume (inward normals) is inverted.
    """
    return _cleaned(mesh, name, copy)[0]


def _cleaned(mesh: Any, name: str, copy: bool) -> tuple[Any, float, NDArray]:
    """:func:`clean_mesh` with the solid's volume and centre of mass
    (:func:`solid_properties`), computed once on the way."""
    import trimesh

    if not isinstance(mesh, trimesh.Trimesh):
        raise InvalidInputError(f"{name}: expected a triangle mesh, got {type(mesh).__name__}")
    if len(mesh.faces) == 0:
        raise InvalidInputError(f"{name}: the mesh has no faces")
    finite = np.isfinite(np.asarray(mesh.vertices, dtype=float)).all(axis=1)
    if not finite.all():
        bad = int(np.flatnonzero(~finite)[0])
        raise InvalidInputError(
            f"{name}: vertex {bad} is not a finite point "
            f"({np.asarray(mesh.vertices)[bad].tolist()}; {int((~finite).sum())} such vertices)"
        )
    if _closed_and_consistent(mesh.faces):  # the common case, in less memory
        m = mesh.copy() if copy else mesh
    else:
        # a triangle soup (an STL file) or split vertices: closed by joining the copies
        # that are equal to the bit, it needs no repairs
        V, F = _exactly_merged(mesh.vertices, mesh.faces)
        if _closed_and_consistent(F):
            m = trimesh.Trimesh(V, F, process=False)
        else:
            del V, F
            m = _repaired(mesh, name)  # always a copy: the repairs need the original
    # A fresh mesh: the checks' caches (edges, their groups, ...) cost more than the mesh.
    m = trimesh.Trimesh(m.vertices, m.faces, process=False)
    volume, com = solid_properties(m.vertices, m.faces)
    if volume < 0:  # inward normals (the centre of mass is the same)
        m.invert()
        volume = -volume
    if not volume > 0:
        raise InvalidInputError(f"{name}: the mesh encloses no volume")
    return m, volume, com


def _repaired(mesh: Any, name: str) -> Any:
    """A copy of a mesh that is not closed as written, closed by :func:`clean_mesh`'s
    repairs and consistently wound, or an :class:`InvalidInputError`."""
    import trimesh

    m = mesh.copy()
    if not m.is_watertight:  # watertight but wound inconsistently: no merge (see above)
        m.merge_vertices()
        if not m.is_watertight:  # e.g. parts glued at a pinch vertex by the merge
            m = _manifold_merge(mesh) or m
    if not m.is_watertight:
        # Degenerate and repeated faces only matter to an open mesh (dropping a sliver
        # from a closed one would open it): remove them, then try to close the holes.
        m.update_faces(m.nondegenerate_faces())
        m.update_faces(m.unique_faces())
        m.remove_unreferenced_vertices()
        trimesh.repair.fill_holes(m)
    if not m.is_watertight:
        raise InvalidInputError(
            f"{name}: the mesh is not watertight ({len(m.faces)} faces) and trimesh could "
            "not repair it; close its holes first"
        )
    if not m.is_winding_consistent:
        trimesh.repair.fix_winding(m)
    return m


def _exactly_merged(vertices: ArrayLike, faces: ArrayLike) -> tuple[NDArray, NDArray]:
    """The vertices with equal coordinates joined (equal to the bit, ``-0.0`` as ``0.0``),
    in the order each first occurs, and the faces on them: how an STL file's facets share
    their corners. Unlike trimesh's merge (coordinates rounded to a tolerance, on
    hashes of every vertex), it costs a sort of the vertices' bytes."""
    V = np.array(vertices)  # a copy in the file's precision (an STL file's float32)
    if V.dtype.kind != "f":
        V = V.astype(float)
    V += 0.0  # -0.0 + 0.0 is 0.0
    key = V.reshape(-1, 3).view(np.dtype((np.void, V.itemsize * 3))).ravel()
    _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    del key
    order = np.argsort(first)  # unique rows by first occurrence
    rank = np.empty(len(first), dtype=np.int64)
    rank[order] = np.arange(len(first))
    joined = V[first[order]].astype(float)
    return joined, rank[inverse.ravel()][np.asarray(faces, dtype=np.int64)]


def _closed_and_consistent(faces: NDArray) -> bool:
    """Whether every edge of ``faces`` is shared by exactly two faces that run along it in
    opposite directions (watertight with consistent winding, by vertex index): each
    directed edge ``(a, b)``, ``a != b``, occurs once and so does ``(b, a)``."""
    f = np.asarray(faces, dtype=np.int64)
    if not len(f):
        return False
    a, b = f.ravel(), f[:, [1, 2, 0]].ravel()
    if np.any(a == b):
        return False
    n = int(f.max()) + 1
    key = np.sort(a * n + b)
    if np.any(key[1:] == key[:-1]):
        return False
    return bool(np.array_equal(key, np.sort(b * n + a)))


#: Faces per block in :func:`solid_properties` (bounds its temporary arrays).
_BLOCK = 1 << 18


def solid_properties(vertices: ArrayLike, faces: ArrayLike) -> tuple[float, NDArray]:
    """The signed volume and the centre of mass (uniform density) of a closed mesh: the
    sum over faces of the tetrahedra they span with a reference point ``o`` (the
    vertices' mean, for accuracy), ``v_t = (a - o) . ((b - o) x (c - o)) / 6`` with
    centroids ``(o + a + b + c) / 4``, in blocks of faces. Positive for outward normals."""
    V = np.asarray(vertices, dtype=float)
    F = np.asarray(faces, dtype=np.int64)
    o = V.mean(axis=0) if len(V) else np.zeros(3)
    vol, moment = 0.0, np.zeros(3)
    for i in range(0, len(F), _BLOCK):
        t = V[F[i : i + _BLOCK]] - o
        a, b, c = t[:, 0], t[:, 1], t[:, 2]
        v = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
        vol += float(v.sum())
        moment += v @ (a + b + c) / 4.0
    com = o + moment / vol if vol != 0 else o
    return vol, com


def _manifold_errors(manifold3d: Any) -> tuple[type[Exception], ...]:
    """The exception manifold3d raises for a mesh that is not a solid (4.0 and later;
    earlier versions report it in ``status()`` only)."""
    error = getattr(manifold3d, "ManifoldError", None)
    return (error,) if isinstance(error, type) else ()


def _manifold_merge(mesh: Any) -> Any | None:
    """``mesh``'s triangles joined by manifold3d's vertex merge, or ``None`` when they do
    not make a manifold solid that way."""
    import manifold3d
    import trimesh

    corners = np.array(mesh.triangles, dtype=np.float64).reshape(-1, 3)  # a plain array
    soup = manifold3d.Mesh64(
        vert_properties=corners,
        tri_verts=np.arange(len(corners), dtype=np.uint64).reshape(-1, 3),
    )
    soup.merge()
    try:
        solid = manifold3d.Manifold(soup)
    except _manifold_errors(manifold3d):  # manifold3d >= 4 raises where 3 set a status
        return None
    if solid.status() != manifold3d.Error.NoError or solid.is_empty():
        return None
    out = solid.to_mesh64()
    merged = trimesh.Trimesh(
        np.asarray(out.vert_properties, dtype=float)[:, :3],
        np.asarray(out.tri_verts, dtype=np.int64),
        process=False,
    )
    return merged if merged.is_watertight else None


def _read_only(a: ArrayLike, dtype: Any) -> NDArray:
    """``a`` as a plain numpy array of ``dtype`` (a view where it already is one), not
    writable."""
    out = np.asarray(a, dtype=dtype).view(np.ndarray)
    out.flags.writeable = False
    return out


#: The cached properties that depend on the mesh alone (shared by :meth:`replaced`).
_MESH_CACHES = (
    "manifold",
    "face_normals",
    "max_edge",
    "extent",
    "vertices",
    "faces",
    "triangles",
    "face_grid",
)


@dataclass(frozen=True, eq=False)
class GraspableObject:
    """A rigid object to grasp.

    Attributes:
        mesh: a watertight ``trimesh.Trimesh`` with outward normals, metres (see
            :func:`clean_mesh`; :func:`load_object` applies it).
        mass: kg.
        com: ``(3,)`` centre of mass, metres, mesh frame.
        mu: Coulomb friction coefficient between the object and the pads.
        name: a label for reports.
    """

    mesh: Any
    mass: float
    com: NDArray = field(default_factory=lambda: np.zeros(3))
    mu: float = DEFAULT_MU
    name: str = "object"

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "mass", _validate.real("mass", self.mass, minimum=0.0, strict=True))
        set_(self, "com", _validate.vector("com", self.com, 3))
        set_(self, "mu", _validate.friction("mu", self.mu))

    @classmethod
    def from_mesh(
        cls,
        mesh: Any,
        *,
        mass: float | None = None,
        com: ArrayLike | None = None,
        mu: float = DEFAULT_MU,
        density: float = DEFAULT_DENSITY,
        name: str = "object",
        copy: bool = True,
    ) -> GraspableObject:
        """An object from a mesh, cleaned (:func:`clean_mesh`; ``copy=False`` lets it
        change ``mesh`` instead of a copy); mass from ``density`` and COM from the solid
        (uniform density) unless given."""
        m, volume, centre = _cleaned(mesh, name, copy)
        if mass is None:
            mass = _validate.real("density", density, minimum=0.0, strict=True) * volume
        if com is not None:
            centre = _validate.vector("com", com, 3)
        return cls(m, mass, centre, mu, name)

    def __getstate__(self) -> dict[str, Any]:
        # The manifold3d solid does not pickle; it is rebuilt on first use (worker processes).
        state = dict(self.__dict__)
        for derived in ("manifold", "vertices", "faces", "triangles", "face_grid"):
            state.pop(derived, None)
        return state

    @cached_property
    def manifold(self) -> Any:
        """The mesh as a ``manifold3d.Manifold`` (built once), for CSG."""
        import manifold3d

        mesh = manifold3d.Mesh64(
            vert_properties=np.array(self.vertices, dtype=np.float64),  # writable copies
            tri_verts=np.array(self.faces, dtype=np.uint64),
            # Source face ids survive Booleans: patch triangles keep their face's normal.
            face_id=np.arange(len(self.mesh.faces), dtype=np.uint64),
        )
        try:
            solid = manifold3d.Manifold(mesh)  # not as_original(): it renumbers the face ids
        except _manifold_errors(manifold3d) as exc:
            raise InvalidInputError(
                f"{self.name}: manifold3d rejects the mesh as a solid ({exc})"
            ) from None
        if solid.status() != manifold3d.Error.NoError:
            raise InvalidInputError(
                f"{self.name}: manifold3d rejects the mesh as a solid ({solid.status().name})"
            )
        return solid

    @cached_property
    def face_normals(self) -> NDArray:
        """``(F, 3)`` outward unit face normals (double precision; zero for a face of no
        area), as trimesh computes them but from :attr:`triangles`, without trimesh's
        cached copies of the corners and cross products."""
        from trimesh.triangles import normals as unit_normals

        normals, valid = unit_normals(triangles=self.triangles)
        if valid.all():
            return _read_only(normals, float)
        padded = np.zeros((len(valid), 3))
        padded[valid] = normals
        return _read_only(padded, float)

    @cached_property
    def vertices(self) -> NDArray:
        """``(V, 3)`` the mesh vertices as a plain, read-only array (the mesh's own
        memory), metres."""
        return _read_only(self.mesh.vertices, float)

    @cached_property
    def faces(self) -> NDArray:
        """``(F, 3)`` the mesh faces (vertex indices) as a plain, read-only array."""
        return _read_only(self.mesh.faces, np.int64)

    @cached_property
    def triangles(self) -> NDArray:
        """``(F, 3, 3)`` the faces' corners, metres."""
        return self.vertices[self.faces]

    @cached_property
    def face_grid(self) -> FaceGrid:
        """The faces binned in a grid (built once): which faces may meet a box of the
        hand (:class:`~wrenchspace.face_grid.FaceGrid`)."""
        from .face_grid import FaceGrid

        return FaceGrid(self.triangles)

    def faces_near_box(self, R: NDArray, c: NDArray, lo: ArrayLike, hi: ArrayLike) -> NDArray:
        """The faces (increasing indices) that may meet the box ``lo <= (x - c) @ R <= hi``
        of the frame with rotation ``R`` and origin ``c`` (infinite bounds allowed): a
        superset of those that do, found through :attr:`face_grid`."""
        return self.face_grid.near_box(R, c, lo, hi)

    @cached_property
    def max_edge(self) -> float:
        """Longest mesh edge, metres (bounds how far a face reaches from its corners)."""
        tris, longest = self.triangles, 0.0
        for i in range(0, len(tris), _BLOCK):  # every face's edges: each edge twice
            t = tris[i : i + _BLOCK]
            d = t - t[:, [1, 2, 0]]
            longest = max(longest, float(np.sqrt(np.einsum("fvi,fvi->fv", d, d).max())))
        return longest

    @cached_property
    def extent(self) -> float:
        """Largest distance from the COM to a vertex, metres (the default torque length)."""
        return float(np.max(np.linalg.norm(self.mesh.vertices - self.com, axis=1)))

    def replaced(
        self, *, mass: float | None = None, com: ArrayLike | None = None, mu: float | None = None
    ) -> GraspableObject:
        """The object with another mass, centre of mass or friction (``None``: keep this
        one's), sharing the mesh and everything computed from it (the solid, normals,
        bounds), so that a dataset's many variants of one object cost nothing."""
        new = GraspableObject(
            self.mesh,
            self.mass if mass is None else mass,
            self.com if com is None else _validate.vector("com", com, 3),
            self.mu if mu is None else mu,
            self.name,
        )
        for key in _MESH_CACHES:
            if key in self.__dict__:
                object.__setattr__(new, key, self.__dict__[key])
        return new

    def first_hits(self, origins: ArrayLike, directions: ArrayLike) -> tuple[NDArray, ...]:
        """The first hit ahead of each ray's origin on the mesh (object frame): the hit
        points ``(k, 3)``, the indices of the rays that hit ``(k,)`` and of the faces they
        hit ``(k,)``. Through the mesh's ray engine: Embree where ``embreex`` is installed
        (x86-64), else trimesh's own (with ``rtree``), which also reports a face at or just
        behind the origin, so there every hit is taken and the nearest one ahead kept."""
        from trimesh import ray

        starts = np.asarray(origins, dtype=float)
        dirs = np.broadcast_to(np.asarray(directions, dtype=float), starts.shape)
        engine = self.mesh.ray
        embree = ray.has_embree and isinstance(engine, ray.ray_pyembree.RayMeshIntersector)
        loc, hit_ray, tri = engine.intersects_location(starts, dirs, multiple_hits=not embree)
        loc = np.asarray(loc, dtype=float).reshape(-1, 3)
        hit_ray = np.asarray(hit_ray, dtype=np.intp).reshape(-1)
        tri = np.asarray(tri, dtype=np.intp).reshape(-1)
        if embree:
            return loc, hit_ray, tri
        t = np.einsum("ij,ij->i", loc - starts[hit_ray], dirs[hit_ray])
        ahead = np.flatnonzero(t > 0.0)
        order = ahead[np.lexsort((t[ahead], hit_ray[ahead]))]
        if len(order):
            order = order[np.r_[True, hit_ray[order][1:] != hit_ray[order][:-1]]]
        return loc[order], hit_ray[order], tri[order]

    def stable_poses(
        self,
        max_poses: int | None = None,
        min_probability: float = 0.0,
        merge_angle: float = float(np.radians(10.0)),
    ) -> tuple[NDArray, NDArray]:
        """The object's stable resting poses on a table, most probable first.

        trimesh's quasi-static algorithm after Goldberg et al. (1999): each face of the
        convex hull on which the COM projects inside is a stable pose, with the probability
        of the solid angle that drains into it (no sampling, so it is deterministic).
        Hulls of more than 2,000 faces are simplified first.

        Faceted curved surfaces give families of near-identical poses (a 48-sided bottle
        lies on any of its 48 sides, each of probability 2 %, while it lies on its side
        with probability 95 %). Poses whose directions of gravity in the object frame are
        within ``merge_angle`` (radians) of another pose of the family are merged (single
        linkage): the family's probability is the sum of its members', and its transform
        is that of its most probable member. ``merge_angle=0`` keeps every hull face.

        Returns:
            ``(transforms, probabilities)``: ``(k, 4, 4)`` transforms that place the object
            on the table ``z = 0`` and their probabilities.
        """
        import trimesh
        from scipy.sparse.csgraph import connected_components

        merge_angle = _validate.real("merge_angle", merge_angle, minimum=0.0)
        hull = self.mesh.convex_hull
        if len(hull.faces) > 2000:
            hull = hull.simplify_quadric_decimation(face_count=2000)
        T, prob = trimesh.poses.compute_stable_poses(hull, center_mass=self.com)
        order = np.argsort(-prob, kind="stable")
        T, prob = T[order], prob[order]
        if merge_angle > 0 and len(T) > 1:
            down = -T[:, 2, :3]  # gravity (0, 0, -1) in the object frame: -R^T e_z
            near = down @ down.T >= np.cos(merge_angle)
            _, family = connected_components(near, directed=False)
            total = np.bincount(family, weights=prob)
            _, first = np.unique(family, return_index=True)  # most probable member (sorted)
            T, prob = T[first], total[family[first]]
            order = np.argsort(-prob, kind="stable")
            T, prob = T[order], prob[order]
        keep = prob >= min_probability
        T, prob = T[keep], prob[keep]
        if max_poses is not None:
            T, prob = T[:max_poses], prob[:max_poses]
        return T, prob

    def transformed(self, R: ArrayLike, p: ArrayLike) -> GraspableObject:
        """The same object moved rigidly by ``x -> R x + p``."""
        R = np.asarray(R, dtype=float)
        p = np.asarray(p, dtype=float)
        m = self.mesh.copy()
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, p
        m.apply_transform(T)
        return GraspableObject(m, self.mass, R @ self.com + p, self.mu, self.name)


def size_warnings(
    obj: GraspableObject, opening: float, pad: float, max_force: float | None = None
) -> list[str]:
    """What looks wrong about an object's units for a gripper that opens to ``opening``
    with pads of size ``pad`` (metres) and squeezes with ``max_force`` (N): a mesh more than
    20 times the opening across (millimetres read as metres?), one smaller than the pad
    (metres read as millimetres?), and a mass the gripper could not hold by any friction
    below 1 (``2 F / g``, more than 10 times over: grams read as kilograms?). Each warning
    names the field (``scale``, ``mass``) and the likely fix."""
    out = []
    size = float(np.max(obj.mesh.extents))
    if size > 20 * opening:
        out.append(
            f"scale: the object spans {size:.4g} m, more than 20 times the gripper's "
            f"{opening:g} m opening: if the mesh is in millimetres, scale it by 0.001"
        )
    elif size < pad:
        out.append(
            f"scale: the object spans {size:.4g} m, less than the gripper's {pad:g} m pad: if "
            "the mesh is in metres but was scaled as millimetres, drop the 0.001"
        )
    if max_force is not None and obj.mass * 9.81 > 10 * 2.0 * max_force:
        out.append(
            f"mass: {obj.mass:g} kg weighs more than ten times what {max_force:g} N jaws can "
            "hold with friction 1 (2 F / g): if the mass is in grams, divide by 1000"
        )
    return out


def _read_mesh(path: Path) -> Any:
    """The mesh in a file, read by trimesh. An STL file's facets come with their corners
    joined where equal to the bit (:func:`_exactly_merged`) when that closes them with
    consistent winding (else as the soup, for :func:`clean_mesh`'s repairs): trimesh's
    general loader would hold the soup in float64 and check its facet normals, 570 MB
    for 1.3M facets against 140 MB for its STL reader."""
    import trimesh

    if path.suffix.lower() == ".stl":
        from trimesh.exchange.stl import load_stl

        try:
            with path.open("rb") as f:
                kw = load_stl(f)
        except Exception as exc:  # trimesh's text decoding of a binary file fails oddly
            raise ValueError(
                "neither a binary STL (an 80-byte header, the facet count, 50 bytes a "
                "facet) nor an ASCII one"
            ) from exc
        if "vertices" in kw and len(kw["faces"]):  # one solid (else: trimesh's loader)
            V, F = _exactly_merged(kw["vertices"], kw["faces"])
            if _closed_and_consistent(F):
                return trimesh.Trimesh(V, F, process=False)
            del V, F
            return trimesh.Trimesh(np.asarray(kw["vertices"], float), kw["faces"], process=False)
    return trimesh.load(path, force="mesh", process=False)


def load_object(
    path: str | Path,
    *,
    scale: float = 1.0,
    mass: float | None = None,
    com: ArrayLike | None = None,
    mu: float = DEFAULT_MU,
    density: float = DEFAULT_DENSITY,
) -> GraspableObject:
    """Read a mesh file (STL, OBJ, PLY, OFF, GLB ... anything trimesh reads).

    Args:
        path: the mesh file.
        scale: factor to metres applied at load time (0.001 for a mesh in millimetres).
        mass: kg; default ``density * volume``.
        com: centre of mass in the scaled mesh frame; default the solid's centroid.
        mu: friction coefficient.
        density: kg/m^3, used only when ``mass`` is not given.
    """
    import trimesh

    path = Path(path)
    if not path.is_file():
        raise InvalidInputError(f"mesh: no such file: {str(path)!r}")
    scale = _validate.real("scale", scale, minimum=0.0, strict=True)
    try:
        mesh = _read_mesh(path)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise InvalidInputError(f"mesh: cannot read {str(path)!r} as a mesh ({exc})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InvalidInputError(f"mesh: {str(path)!r} holds no triangles")
    mesh.apply_scale(scale)
    obj = GraspableObject.from_mesh(
        mesh, mass=mass, com=com, mu=mu, density=density, name=path.stem, copy=False
    )
    del mesh
    gc.collect()  # the loader's objects hold cycles: their arrays go now, not at random
    return obj
