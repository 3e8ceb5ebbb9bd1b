"""Pressing the pads: the depth that carries the closing force, the pressed pieces of each
triangle (:func:`press`, :func:`press_many`) and their pressures (:class:`Pressed`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from .. import _validate
from ..errors import NoContactError
from ..geometry import corner_bounds, cross
from ..grasps import ParallelJawGrasp
from ..grippers import ParallelJawGripper
from .core import (
    FACING,
    PATCH_DEPTHS,
    ContactPatch,
    triangle_areas,
)


def pressed_area_integral(a: NDArray, presorted: bool = False) -> tuple[NDArray, NDArray]:
    """Per triangle with linear ``a`` of corner values ``a`` (``(m, 3)``): the exact
    ``(1/A) * integral of max(a, 0)`` and the area fraction where ``a > 0`` (the first
    one's derivative with respect to a constant added to ``a``). Closed form: the clipped
    corner is a triangle similar to the whole.

    ``presorted``: the rows of ``a`` are already in ascending order (adding a constant to
    every corner, as the depth search does, keeps that order)."""
    s = a if presorted else np.sort(a, axis=1)
    a1, a2, a3 = s[:, 0], s[:, 1], s[:, 2]
    mean = (a1 + a2 + a3) / 3.0
    value = np.where(a1 >= 0.0, mean, 0.0)
    frac = np.where(a1 >= 0.0, 1.0, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        one_out = (a1 < 0.0) & (a2 >= 0.0)
        cut = a1 * a1 / ((a1 - a2) * (a1 - a3))  # area fraction of the cut-off corner
        value = np.where(one_out, mean - cut * a1 / 3.0, value)
        frac = np.where(one_out, 1.0 - cut, frac)
        two_out = (a2 < 0.0) & (a3 > 0.0)
        kept = a3 * a3 / ((a3 - a1) * (a3 - a2))  # area fraction of the pressed corner
        value = np.where(two_out, kept * a3 / 3.0, value)
        frac = np.where(two_out, kept, frac)
    return value, frac


def depths_for_force(
    pad_area: NDArray,
    base: NDArray,
    seg: NDArray,
    force: NDArray,
    max_depth: float,
    guess: NDArray | None = None,
) -> tuple[NDArray, NDArray]:
    """Each pad's depth ``d_j`` at which ``sum_{t in j} pad_area_t *
    pressed_area_integral(base_t + d_j) = force_j``, and whether it is saturated (even
    ``max_depth`` gives less; ``d_j = max_depth``); all pads (``seg``: each triangle's pad,
    ``0 .. len(force) - 1``) at once.

    The pad force is convex and increasing in ``d`` (an integral of positive parts of
    functions linear in ``d``), so Newton's method started above the root (at
    ``max_depth``) descends monotonically onto it; one started below (at ``guess``, a
    nearby pose's depth) lands above it in one step. Bisection guards the steps where the
    derivative vanishes."""
    n = len(force)
    s = np.sort(base, axis=1)
    lo, hi = np.zeros(n), np.full(n, max_depth)
    d = np.full(n, max_depth)
    if guess is not None:
        g = np.asarray(guess, dtype=float)
        d = np.where((g > 0.0) & (g < max_depth), g, max_depth)
    checked = np.zeros(n, dtype=bool)
    saturated = np.zeros(n, dtype=bool)
    done = np.zeros(n, dtype=bool)
    # Only the triangles of the pads still searching are evaluated (a pad's sums are
    # over its own triangles in their order: the same bits as over all of them).
    seg_a, area_a = seg, pad_area
    for _ in range(60):
        value, frac = pressed_area_integral(s + d[seg_a][:, None], presorted=True)
        excess = np.bincount(seg_a, weights=area_a * value, minlength=n) - force
        slope = np.bincount(seg_a, weights=area_a * frac, minlength=n)
        at_max = d == max_depth
        full = at_max & (excess <= 0.0) & ~done
        saturated |= full & (excess < -1e-9 * force)
        newly = ~done & (full | (np.abs(excess) <= 1e-10 * force))
        done |= newly
        checked |= at_max
        if done.all():
            break
        if newly.any():
            keep = ~done[seg_a]
            s, seg_a, area_a = np.compress(keep, s, axis=0), seg_a[keep], area_a[keep]
        lo = np.where(excess < 0.0, d, lo)
        hi = np.where(excess > 0.0, d, hi)
        mid = 0.5 * (lo + hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(slope > 0.0, d - excess / slope, mid)
        step = np.where(step >= hi, np.where(~checked & (hi == max_depth), max_depth, mid), step)
        step = np.where(step > lo, step, mid)
        d = np.where(done, d, step)
    return d, saturated


def clip_below(tris: NDArray, a: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Clip triangles to the half-space where the linear function ``a >= 0``.

    Args:
        tris: ``(m, 3, 3)`` triangles; a: ``(m, 3)`` the function at their corners.

    Returns:
        ``(triangles, values, source)``: the clipped triangles (winding kept), the function
        at their corners and the index of the input triangle each came from.
    """
    inside = a > 0.0
    count = inside[:, 0].astype(np.int8) + inside[:, 1] + inside[:, 2]
    full = np.flatnonzero(count == 3)
    cut = np.flatnonzero((count == 1) | (count == 2))
    if not len(cut):  # nothing to cut (the common case on a fine mesh)
        return np.take(tris, full, axis=0), np.take(a, full, axis=0), full
    # Roll each cut triangle so that its odd corner (the one inside when one is, the one
    # outside when two are) comes first; the two edges from it cross a = 0 at q1, q2.
    one = count[cut] == 1
    odd = np.where(one[:, None], inside[cut], ~inside[cut])
    order = (np.argmax(odd, axis=1)[:, None] + np.arange(3)) % 3
    corner = (3 * cut[:, None] + order).ravel()  # the rolled corners, as flat indices
    v = np.take(tris.reshape(-1, 3), corner, axis=0).reshape(-1, 3, 3)
    f = np.take(a.reshape(-1), corner).reshape(-1, 3)
    t = f[:, :1] / (f[:, :1] - f[:, 1:])  # (k, 2)
    q1 = v[:, 0] + t[:, :1] * (v[:, 1] - v[:, 0])
    q2 = v[:, 0] + t[:, 1:] * (v[:, 2] - v[:, 0])
    i1, i2 = np.flatnonzero(one), np.flatnonzero(~one)
    n3, n1, n2 = len(full), len(i1), len(i2)
    out_t = np.empty((n3 + n1 + 2 * n2, 3, 3))
    out_a = np.zeros((n3 + n1 + 2 * n2, 3))
    np.take(tris, full, axis=0, out=out_t[:n3])
    np.take(a, full, axis=0, out=out_a[:n3])
    b, c = n3 + n1, n3 + n1 + n2
    out_t[n3:b, 0], out_t[n3:b, 1], out_t[n3:b, 2] = v[i1, 0], q1[i1], q2[i1]
    out_a[n3:b, 0] = f[i1, 0]
    out_t[b:c, 0], out_t[b:c, 1], out_t[b:c, 2] = v[i2, 1], v[i2, 2], q2[i2]
    out_a[b:c, 0], out_a[b:c, 1] = f[i2, 1], f[i2, 2]
    out_t[c:, 0], out_t[c:, 1], out_t[c:, 2] = v[i2, 1], q2[i2], q1[i2]
    out_a[c:, 0] = f[i2, 1]
    return out_t, out_a, np.concatenate([full, cut[i1], cut[i2], cut[i2]])


@dataclass(frozen=True, eq=False)
class Pressed:
    """Both pads pressed into the surface, in the grasp frame (x: the closing axis; jaw 0
    closes along +x, jaw 1 along -x). Per pressed (clipped) triangle ``t``:

    Attributes:
        jaw: ``(m,)`` 0 or 1.
        triangles: ``(m, 3, 3)`` corners; depths: ``(m, 3)`` the pad's penetration there.
        areas, forces: ``(m,)`` area and normal force; points, normals: ``(m, 3)`` the
            pressure centroid and the inward unit normal.
        cos: ``(m,)`` the normal's component along its jaw's closing direction.
        source: ``(m,)`` the mesh face each came from.
        force: the closing force per jaw; depth, elastic, saturated: ``(2,)`` per jaw.
        s0, s1: the jaws' first touches along x.
    """

    jaw: NDArray
    triangles: NDArray
    depths: NDArray
    areas: NDArray
    forces: NDArray
    points: NDArray
    normals: NDArray
    cos: NDArray
    source: NDArray
    force: float
    depth: NDArray
    elastic: NDArray
    saturated: NDArray
    s0: float
    s1: float

    @cached_property
    def wrench(self) -> NDArray:
        """``(6,)`` the net normal-pressure wrench on the object, grasp frame, about its
        origin: ``sum_t f_t [n_t; p_t x n_t]``."""
        f, n = self.forces, self.normals
        return np.concatenate([f @ n, f @ cross(self.points, n)])

    def patches(self, grasp: ParallelJawGrasp) -> tuple[ContactPatch, ContactPatch]:
        """The two :class:`ContactPatch` es in the object frame."""
        R, c = grasp.rotation, grasp.center
        out = []
        for j in (0, 1):
            sel = self.jaw == j
            tris = self.triangles[sel] @ R.T + c
            normals = self.normals[sel] @ R.T
            points = self.points[sel] @ R.T + c
            forces = self.forces[sel]
            a_dir = grasp.closing_direction(j)
            centre = forces @ points / forces.sum()
            z = forces @ normals
            z = z / np.sqrt(z @ z)
            hint = (
                grasp.approach
                if abs(grasp.approach @ z) < 0.99
                else np.cross(a_dir, grasp.approach)
            )
            x = hint - (hint @ z) * z
            x = x / np.sqrt(x @ x)
            frame = np.column_stack([x, np.cross(z, x), z])  # contact_frame's, unchecked
            out.append(
                ContactPatch(
                    jaw=j,
                    triangles=tris,
                    normals=normals,
                    areas=self.areas[sel],
                    depths=self.depths[sel],
                    points=points,
                    forces=forces,
                    force=self.force,
                    depth=float(self.depth[j]),
                    elastic_force=float(self.elastic[j]),
                    saturated=bool(self.saturated[j]),
                    closing=a_dir,
                    R=frame,
                    p=centre,
                )
            )
        return out[0], out[1]


def press(
    local: NDArray,
    source: NDArray,
    normals: NDArray,
    s0: float,
    s1: float,
    gripper: ParallelJawGripper,
    force: float,
    depths: NDArray | None = None,
    depth: str = "force",
) -> Pressed:
    """Press both pads into the surface until each carries ``force`` (module docstring).

    Args:
        local: ``(m, 3, 3)`` the surface in the pads' reach, grasp frame
            (:func:`pad_surface`); source: its mesh faces.
        normals: ``(m, 3)`` their inward unit normals, grasp frame.
        s0: jaw 0's first touch along x.
        s1: jaw 1's first touch along x.
        gripper: pads' stiffness and largest depth.
        force: closing force per jaw, newtons.
        depths: guesses of the two depths (a nearby pose's), or ``None``.
        depth: ``"force"``: each pad pressed to the depth at which it carries ``force``;
            ``"max"``: each pad at its largest depth with its pressures scaled to
            ``force`` (the 6DFC paper's patch, sec. IV-C.1: the pad "at its maximum
            depth of deformation"; larger on curved surfaces).

    Raises:
        NoContactError: a pad touches no surface facing it, or carries no force.
    """
    out = press_many(
        local,
        source,
        normals,
        np.zeros(len(local), dtype=np.int64),
        np.array([s0]),
        np.array([s1]),
        gripper,
        np.array([float(force)]),
        None if depths is None else np.asarray(depths, dtype=float)[None, :],
        depth,
    )[0]
    if isinstance(out, NoContactError):
        raise out
    return out


def press_many(
    local: NDArray,
    source: NDArray,
    normals: NDArray,
    req: NDArray,
    s0: NDArray,
    s1: NDArray,
    gripper: ParallelJawGripper,
    forces: NDArray,
    depths: NDArray | None = None,
    depth: str = "force",
) -> list[Pressed | NoContactError]:
    """:func:`press` for several grasps at once, one vectorised pass: ``req`` gives each
    triangle's grasp, ``s0, s1, forces`` (and ``depths``, ``(n, 2)`` guesses) are per grasp.
    Returns a :class:`Pressed` per grasp, or the :class:`NoContactError` that grasp met."""
    depth_rule = _validate.choice("depth", depth, PATCH_DEPTHS)
    n = len(forces)
    s = local[:, :, 0]
    c = normals[:, 0]
    dmax = gripper.max_depth
    base0, base1 = s0[req][:, None] - s, s - s1[req][:, None]  # penetration at depth 0
    i0 = np.flatnonzero((c > FACING) & (corner_bounds(base0)[1] + dmax > 0.0))
    i1 = np.flatnonzero((-c > FACING) & (corner_bounds(base1)[1] + dmax > 0.0))
    idx = np.concatenate([i0, i1])
    jaw = np.repeat(np.array([0, 1]), [len(i0), len(i1)])
    seg = 2 * req[idx] + jaw  # one segment per grasp and jaw
    errors: list[NoContactError | None] = [None] * n
    facing = np.bincount(seg, minlength=2 * n).reshape(n, 2)
    for k in np.flatnonzero((facing == 0).any(axis=1)):
        j = int(np.argmin(facing[k]))
        errors[k] = NoContactError(f"jaw {j}: the pad touches no surface facing it")
    tris = np.take(local, idx, axis=0)
    base = np.concatenate([np.take(base0, i0, axis=0), np.take(base1, i1, axis=0)])
    cos = np.concatenate([c[i0], -c[i1]])
    k_pad = gripper.stiffness
    pad_area = k_pad * cos * triangle_areas(tris)
    seg_force = np.repeat(np.asarray(forces, dtype=float), 2)
    guess = None if depths is None else np.asarray(depths, dtype=float).reshape(-1)
    if depth_rule == "force":
        pad_depth, saturated = depths_for_force(pad_area, base, seg, seg_force, dmax, guess)
    else:  # the pad at its largest depth, its pressures scaled to the force below
        pad_depth = np.full(2 * n, dmax)
    ctris, delta, src = clip_below(tris, base + pad_depth[seg][:, None])
    areas = triangle_areas(ctris)
    dsum = delta.sum(axis=1)
    fn = k_pad * areas * dsum / 3.0
    ok = (fn > 0.0) & (areas > 0.0)
    ctris, delta, src, areas, dsum, fn = (x[ok] for x in (ctris, delta, src, areas, dsum, fn))
    seg, jaw, cos = seg[src], jaw[src], cos[src]
    elastic = np.bincount(seg, weights=fn * cos, minlength=2 * n)  # along each closing dir
    if depth_rule == "max":  # saturated as for "force": even max_depth carries less
        saturated = elastic < seg_force * (1.0 - 1e-9)
    for k in np.flatnonzero((elastic.reshape(n, 2) <= 0.0).any(axis=1)):
        if errors[k] is None:
            j = int(np.argmin(elastic.reshape(n, 2)[k]))
            errors[k] = NoContactError(f"jaw {j}: the pad carries no force on the object")
    with np.errstate(divide="ignore", invalid="ignore"):
        fn = fn * (seg_force / elastic)[seg]
    points = (np.einsum("mi,mij->mj", delta, ctris) + dsum[:, None] * ctris.sum(axis=1)) / (
        4.0 * dsum[:, None]
    )
    which = seg // 2
    order = np.argsort(which, kind="stable")
    bounds = np.concatenate([[0], np.cumsum(np.bincount(which, minlength=n))])
    kept = idx[src]
    out: list[Pressed | NoContactError] = []
    for i in range(n):
        err = errors[i]
        if err is not None:
            out.append(err)
            continue
        sel = order[bounds[i] : bounds[i + 1]]
        out.append(
            Pressed(
                jaw=jaw[sel],
                triangles=ctris[sel],
                depths=delta[sel],
                areas=areas[sel],
                forces=fn[sel],
                points=points[sel],
                normals=normals[kept[sel]],
                cos=cos[sel],
                source=source[kept[sel]],
                force=float(forces[i]),
                depth=pad_depth[2 * i : 2 * i + 2],
                elastic=elastic[2 * i : 2 * i + 2],
                saturated=saturated[2 * i : 2 * i + 2],
                s0=float(s0[i]),
                s1=float(s1[i]),
            )
        )
    return out
