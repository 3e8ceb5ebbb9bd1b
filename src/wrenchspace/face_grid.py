"""A spatial index over a mesh's faces: which faces may meet a box of another frame.

Every question the jaws ask of the mesh (the surface under the pads, the faces near them
while the object settles, a finger or the palm on the object) is about an oriented box:
``lo <= (x - c) @ R <= hi`` for the hand's pose ``(R, c)`` in the object frame, with
bounds that may be infinite (the pads' footprint, unbounded along the closing axis).
Scanning every face makes each question cost the mesh; :class:`FaceGrid`, built once per
object, answers it in time that grows with the faces near the box.

The faces are binned by the centre of their bounding box into a uniform grid of
about :data:`FACES_PER_CELL` faces per occupied cell, and each occupied cell keeps the
bounding box of its faces' corners (which may reach beyond the cell: a long face stays in
one cell). A cell can hold a face that meets the box only if their projections overlap on
each of the box's three axes (the separating-axis test on those axes: the cell's box of
half-sizes ``e`` projects on the axis ``R[:, k]`` to a half-width ``sum_j |R[j, k]| e_j``).
The answer is a superset of the faces that meet the box, in increasing order, so that the
exact test that follows on them keeps exactly the faces, in the order, that it keeps on
the whole mesh.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .geometry import corner_bounds

#: The grid is sized for about this many faces per occupied cell (a surface in a grid of
#: ``n^3`` cells occupies about ``n^2`` of them): the box test is per cell and the exact
#: test per face, and at this size neither dominates on meshes of 10^4 to 10^6 faces.
FACES_PER_CELL = 64

#: :meth:`FaceGrid.near_box` sorts an answer of fewer than this fraction of the mesh's
#: faces (a cost of the answer's size) and marks a larger one on a mask of every face.
SORT_FRACTION = 16

#: The cells' bounds are widened by this much (metres, plus the same relative to the
#: mesh's size) so that rounding in the frame change never drops a face on a box's edge.
SLACK = 1e-9


class FaceGrid:
    """The faces of a mesh (``triangles``, ``(F, 3, 3)``) binned in a uniform grid."""

    def __init__(self, triangles: NDArray):
        tris = np.asarray(triangles, dtype=float)
        self.n_faces = len(tris)
        lo, hi = corner_bounds(tris)
        if not self.n_faces:
            self._mid = self._half = np.zeros((0, 3))
            self._order = np.zeros(0, dtype=np.int64)
            self._start = np.zeros(1, dtype=np.int64)
            return
        box_lo, box_hi = lo.min(axis=0), hi.max(axis=0)
        size = np.maximum(box_hi - box_lo, 0.0)
        n = int(np.clip(np.ceil(np.sqrt(self.n_faces / FACES_PER_CELL)), 1, 1024))
        step = max(float(size.max()) / n, 1e-300)
        shape = np.maximum(np.ceil(size / step).astype(np.int64), 1)
        ijk = np.minimum(((0.5 * (lo + hi) - box_lo) / step).astype(np.int64), shape - 1)
        key = (ijk[:, 0] * shape[1] + ijk[:, 1]) * shape[2] + ijk[:, 2]
        order = np.argsort(key, kind="stable")
        k = key[order]
        first = np.flatnonzero(np.r_[True, k[1:] != k[:-1]])
        cell_lo = np.minimum.reduceat(lo[order], first, axis=0)
        cell_hi = np.maximum.reduceat(hi[order], first, axis=0)
        slack = SLACK * (1.0 + float(np.abs(np.r_[box_lo, box_hi]).max()))
        self._mid = 0.5 * (cell_lo + cell_hi)
        self._half = 0.5 * (cell_hi - cell_lo) + slack
        self._order = order
        self._start = np.r_[first, self.n_faces].astype(np.int64)

    @property
    def n_cells(self) -> int:
        """The occupied cells."""
        return len(self._mid)

    def near_box(self, R: NDArray, c: NDArray, lo: ArrayLike, hi: ArrayLike) -> NDArray:
        """The faces that may meet the box ``lo <= (x - c) @ R <= hi`` (``lo``, ``hi``:
        ``(3,)``, infinite bounds allowed), a superset of those that do, as increasing
        face indices."""
        lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        q = (self._mid - c) @ R
        r = self._half @ np.abs(R)
        ok = (q[:, 0] + r[:, 0] >= lo[0]) & (q[:, 0] - r[:, 0] <= hi[0])
        ok &= (q[:, 1] + r[:, 1] >= lo[1]) & (q[:, 1] - r[:, 1] <= hi[1])
        ok &= (q[:, 2] + r[:, 2] >= lo[2]) & (q[:, 2] - r[:, 2] <= hi[2])
        return self._faces_of(np.flatnonzero(ok))

    def _faces_of(self, cells: NDArray) -> NDArray:
        start = self._start[cells]
        counts = self._start[cells + 1] - start
        total = int(counts.sum())
        if not total:
            return np.zeros(0, dtype=np.int64)
        # the faces of the cells, by position in the order: runs start[i] .. start[i] + n_i
        at = np.repeat(start - np.cumsum(counts) + counts, counts) + np.arange(total)
        faces = self._order[at]
        if total * SORT_FRACTION < self.n_faces:  # few: sorting them beats a mesh-wide mask
            return np.sort(faces)
        mask = np.zeros(self.n_faces, dtype=bool)
        mask[faces] = True
        return np.flatnonzero(mask)


#: Faces per block in :func:`bounds_in_frame` (bounds its temporary corners).
BLOCK = 1 << 16


def bounds_in_frame(
    triangles: NDArray, faces: NDArray, R: NDArray, c: NDArray
) -> tuple[NDArray, NDArray]:
    """``(lo, hi)``, ``(m, 3)``: the bounds of the faces ``faces`` (of ``triangles``,
    ``(F, 3, 3)``) in the frame with rotation ``R`` and origin ``c``, corners
    ``(x - c) @ R``, computed in blocks of :data:`BLOCK` faces."""
    lo, hi = np.empty((len(faces), 3)), np.empty((len(faces), 3))
    for i in range(0, len(faces), BLOCK):
        lo[i : i + BLOCK], hi[i : i + BLOCK] = corner_bounds(
            (np.take(triangles, faces[i : i + BLOCK], axis=0) - c) @ R
        )
    return lo, hi
