"""Grasp success prediction from tactile images (Krug et al. 2016, ICRA).

A **snapshot** is what a hand knows after closing on an object: for each finger pad its pose
in the hand frame (from the hand's forward kinematics), its taxel readings, the hand Jacobian
``J_i`` (3 x k) at the pad and the joint torque limits ``tau_bar`` (k), plus the object's
mass, centre of mass, friction and gravity, all in the hand frame. From it:

1. **Contact parametrisation** (sec. III-A): fit a 3D normal distribution to the centres of
   the taxels with non-zero readings; the contact normal is the eigenvector of the smallest
   eigenvalue, oriented into the object (along the pad's outward normal); the taxel centres
   are projected onto the plane through the mean with that normal, and the pressure centre
   ``p_i`` is the first-order moment of the tactile image (readings as weights).
2. **Force limits**: ``g*_i``, the largest normal force with ``-tau_bar <= J_i^T n_i g <=
   tau_bar`` (the LP of eq. 5, whose optimum is ``min_k tau_bar_k / |(J_i^T n_i)_k|``), and
   ``tau*_i = mu g*_i / a sum_k g_k ||c_k - p_i||`` (eq. 6, ``a`` the sum of readings).
3. **Contacts** (:class:`~wrenchspace.contacts.tactile.TactileContact`): the friction
   ellipsoid at ``g*_i`` in 14 vertices at every active taxel (eqs. 1-3).
4. **Task and quality**: gravity ``[-h, o x -h]`` (``h = m g``) and ``m`` more wrenches with
   the weight moved to a horizontal circle of radius ``sigma`` about the COM (Fig. 5; the
   paper: 20 wrenches, ``sigma = 20/3`` mm); ``q*`` is the LP of eq. 8
   (:func:`~wrenchspace.quality.task_scale`, HiGHS); the grasp is predicted to hold when
   ``q* > 1``.

:func:`synthetic_snapshot` makes realistic snapshots from a mesh and pad poses (readings
from each taxel's penetration into the object, linear-elastic), for tests and for users
without a hand. The snapshot JSON format is documented in the README.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .constants import GRAVITY
from .contacts.base import Contact
from .contacts.tactile import TactileContact
from .errors import InvalidInputError
from .geometry import contact_frame
from .grasps import ContactGrasp
from .grippers import Hand, TactilePad, three_finger_hand
from .quality import task_scale

__all__ = [
    "ContactEstimate",
    "Hand",
    "TactilePad",
    "TactileResult",
    "TactileSnapshot",
    "estimate_contact",
    "evaluate_predictions",
    "example_snapshot",
    "fit_plane",
    "gravity_tasks",
    "max_normal_force",
    "max_torsion",
    "plot_snapshot",
    "predict_tactile",
    "sensitivity",
    "synthetic_snapshot",
    "three_finger_hand",
]


@dataclass(frozen=True, eq=False)
class PadReading:
    """One pad in a snapshot: its geometry, pose in the hand frame, readings (``rows x
    cols``), the joints that move it and their torque limits (``k``).

    The joints are either ``joints`` (``(k, 6)``: each revolute joint's unit axis and a
    point on it, hand frame, in the current configuration), from which the Jacobian is
    formed at the contact itself (eq. 5: ``J_i(p_i)``, column ``k`` the axis times ``p_i``
    less the point), or a fixed ``jacobian`` (``3 x k``) taken for any contact on the pad.
    """

    pad: TactilePad
    R: NDArray
    p: NDArray
    readings: NDArray
    jacobian: NDArray | None
    torque_limits: NDArray
    joints: NDArray | None = None

    def __post_init__(self) -> None:
        if (self.jacobian is None) == (self.joints is None):
            raise InvalidInputError("jacobian/joints: give the pad's joints or a fixed Jacobian")
        k = len(self.torque_limits)
        if self.joints is not None:
            j = np.asarray(self.joints, dtype=float)
            if j.shape != (k, 6) or not np.all(np.isfinite(j)):
                raise InvalidInputError(
                    f"joints: expected {k} joints (axis, point), one per torque limit, got "
                    f"shape {j.shape}"
                )
            axes = np.linalg.norm(j[:, :3], axis=1)
            if np.any(axes <= 0):
                raise InvalidInputError("joints: every axis must be non-zero")
            j = np.column_stack([j[:, :3] / axes[:, None], j[:, 3:]])
            object.__setattr__(self, "joints", j)

    def jacobian_at(self, point: ArrayLike) -> NDArray:
        """``J(p)`` (``3 x k``): the linear velocity of ``point`` (hand frame) per unit
        joint rate, ``axis_k x (p - o_k)`` for revolute joint ``k``; the fixed Jacobian
        where the pad has one."""
        if self.joints is None:
            assert self.jacobian is not None
            return self.jacobian
        p = np.asarray(point, dtype=float)
        return np.cross(self.joints[:, :3], p - self.joints[:, 3:]).T

    def taxels(self) -> tuple[NDArray, NDArray]:
        """Taxel centres and outward normals in the hand frame."""
        P, N = self.pad.local_taxels()
        return P @ self.R.T + self.p, N @ self.R.T


@dataclass(frozen=True, eq=False)
class TactileSnapshot:
    """A grasp as the hand senses it (hand frame, SI units); see the module docstring."""

    pads: list[PadReading]
    mass: float
    com: NDArray
    mu: float
    gravity: NDArray = field(default_factory=lambda: np.array(GRAVITY))
    label: float | None = None
    name: str = "snapshot"
    object: str | None = None  # the grasped object's name, for per-object results


@dataclass(frozen=True, eq=False)
class ContactEstimate:
    """A contact parametrised from one pad's tactile image (sec. III-A, eqs. 5-6)."""

    pad: str
    center: NDArray
    normal: NDArray
    R: NDArray
    taxels: NDArray  # (k, 2) active taxel centres in the contact plane (frame axes)
    weights: NDArray  # (k,) their readings
    g_star: float
    tau_star: float
    normal_from: str = "fit"  # "fit" (the taxels' plane) or "pad" (too few to span one)

    @property
    def active(self) -> int:
        """Number of active taxels."""
        return len(self.weights)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values."""
        return {
            "pad": self.pad,
            "center": self.center.tolist(),
            "normal": self.normal.tolist(),
            "g_star": self.g_star,
            "tau_star": self.tau_star,
            "active_taxels": self.active,
            "normal_from": self.normal_from,
        }


def max_normal_force(jacobian: ArrayLike, normal: ArrayLike, torque_limits: ArrayLike) -> float:
    """``g*``: the largest ``g >= 0`` with ``-tau_bar <= J^T n g <= tau_bar`` (eq. 5).

    The LP has one variable; its optimum is ``min_k tau_bar_k / |(J^T n)_k|`` over the joints
    the force loads. Raises if no joint is loaded (the hand could push without limit).
    """
    J = np.asarray(jacobian, dtype=float)
    if J.ndim != 2 or J.shape[0] != 3:
        raise InvalidInputError(f"jacobian: expected shape (3, k), got {J.shape}")
    tau = _validate.vector("torque_limits", torque_limits, J.shape[1])
    if np.any(tau < 0):
        raise InvalidInputError(f"torque_limits: must be >= 0, got {tau.tolist()}")
    load = np.abs(J.T @ np.asarray(normal, dtype=float))
    loaded = load > 1e-12 * max(1.0, float(np.max(load, initial=0.0)))
    if not np.any(loaded):
        raise InvalidInputError(
            "jacobian: no joint resists a force along the contact normal, so the normal "
            "force has no limit"
        )
    return float(np.min(tau[loaded] / load[loaded]))


def max_torsion(mu: float, g_star: float, readings: NDArray, distances: NDArray) -> float:
    """``tau* = mu g* / a * sum_k g_k ||c_k - p||`` (eq. 6; readings as weights)."""
    a = float(np.sum(readings))
    return float(mu * g_star / a * np.sum(readings * distances)) if a > 0 else 0.0


def fit_plane(points: NDArray, outward: NDArray) -> tuple[NDArray, NDArray, NDArray | None]:
    """Mean, unit normal and main tangent of points (sec. III-A): the normal is the
    eigenvector of the smallest eigenvalue of their covariance, turned to point along
    ``outward`` (into the object). With fewer than 3 points, or collinear ones, the normal is
    ``outward`` itself."""
    c = np.asarray(points, dtype=float)
    mean = c.mean(axis=0)
    out = np.asarray(outward, dtype=float) / np.linalg.norm(outward)
    if len(c) < 3:
        return mean, out, None
    d = c - mean
    lam, V = np.linalg.eigh(d.T @ d / len(c))
    if lam[1] <= 1e-12 * max(lam[2], 1e-30):  # collinear: no plane to fit
        return mean, out, V[:, 2]
    normal = V[:, 0] if V[:, 0] @ out >= 0 else -V[:, 0]
    return mean, normal, V[:, 2]


def spans_a_plane(active: NDArray, pad: TactilePad) -> bool:
    """Whether the active taxels (a mask over the pad's grid, row-major) span a plane of
    the pad's grid: at least three, not all on one line of it (one row, one column or one
    diagonal). On a curved pad a single active row is a curve in space, whose best plane
    is the plane of the curve, at right angles to the pad's surface: no contact plane can
    be fitted to it."""
    rows, cols = np.divmod(np.flatnonzero(active), pad.cols)
    if len(rows) < 3:
        return False
    grid = np.column_stack([cols * pad.pitch[0], rows * pad.pitch[1]])
    s = np.linalg.svd(grid - grid.mean(axis=0), compute_uv=False)
    return bool(s[1] > 1e-9 * s[0])


def estimate_contact(
    reading: PadReading, mu: float, *, threshold: float = 0.0, fraction: float = 0.0
) -> ContactEstimate | None:
    """The contact on one pad, or ``None`` when no taxel is active.

    A taxel is active when it reads more than ``threshold`` (the readings' unit) and more
    than ``fraction`` of the pad's largest reading; by default any reading above 0 (the
    paper's "non-zero readings"), which a sensor's noise floor makes every taxel: set one
    of them to the noise floor. Where the active taxels do not span a plane of the pad's
    grid (:func:`spans_a_plane`: a single row or column), the normal is the pad's own
    surface normal under them, not a fit (``normal_from="pad"``)."""
    g = np.asarray(reading.readings, dtype=float).ravel()
    C, N = reading.taxels()
    threshold = _validate.real("threshold", threshold, minimum=0.0)
    fraction = _validate.real("fraction", fraction, minimum=0.0)
    active = g > max(threshold, fraction * float(np.max(g, initial=0.0)))
    if not np.any(active):
        return None
    c, w = C[active], g[active]
    outward = N[active].mean(axis=0)
    if spans_a_plane(active, reading.pad):
        mean, normal, tangent = fit_plane(c, outward)
        source = "fit"
    else:
        mean, normal, tangent, source = (
            c.mean(axis=0),
            outward / np.linalg.norm(outward),
            None,
            "pad",
        )
    proj = c - np.outer((c - mean) @ normal, normal)
    center = w @ proj / w.sum()
    R, p = contact_frame(center, normal, tangent)
    local = (proj - p) @ R
    g_star = max_normal_force(reading.jacobian_at(p), normal, reading.torque_limits)
    tau_star = max_torsion(mu, g_star, w, np.linalg.norm(local[:, :2], axis=1))
    return ContactEstimate(
        reading.pad.name, p, normal, R, local[:, :2], w, g_star, tau_star, source
    )


def gravity_tasks(
    mass: float,
    com: ArrayLike,
    gravity: ArrayLike = GRAVITY,
    sigma: float = 0.02 / 3,
    count: int = 20,
) -> NDArray:
    """``(count + 1, 6)`` task wrenches (eq. 7, Fig. 5): the wrench that balances the weight
    at the COM, and ``count`` more with the weight moved to a circle of radius ``sigma``
    about the COM in the horizontal plane (normal to gravity); torques about the COM."""
    com = _validate.vector("com", com, 3)
    g = _validate.vector("gravity", gravity, 3, nonzero=True)
    sigma = _validate.real("sigma", sigma, minimum=0)
    count = _validate.integer("count", count, minimum=0)
    z = g / np.linalg.norm(g)
    e1 = np.cross(z, np.eye(3)[int(np.argmin(np.abs(z)))])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(z, e1)
    th = 2 * np.pi * np.arange(count) / max(count, 1)
    offsets = np.vstack(
        [np.zeros((1, 3)), sigma * (np.outer(np.cos(th), e1) + np.outer(np.sin(th), e2))]
    )
    h = mass * g  # the weight, acting at com + offset; the grasp must apply its opposite
    return np.hstack([np.broadcast_to(-h, offsets.shape), np.cross(offsets, -h)])


@dataclass(frozen=True, eq=False)
class TactileResult:
    """Answer of :func:`predict_tactile`."""

    q: float
    success: bool
    contacts: list[ContactEstimate]
    grasp: ContactGrasp | None
    timings: dict[str, float]
    release: bool = False

    @property
    def form(self) -> str:
        """Which ``q*``: ``"fixed force"`` (eq. 8 as published, every contact at its
        ``g*``) or ``"released"`` (each contact at most its ``g*``)."""
        return "released" if self.release else "fixed force"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values."""
        return {
            "q": self.q,
            "form": self.form,
            "success": self.success,
            "contacts": [c.to_dict() for c in self.contacts],
            "timings_ms": {k: 1e3 * v for k, v in self.timings.items()},
        }


def predict_tactile(
    snapshot: TactileSnapshot,
    *,
    sigma: float = 0.02 / 3,
    task_wrenches: int = 20,
    samples: int = 14,
    mass: float | None = None,
    mu: float | None = None,
    release: bool = False,
    threshold: float = 0.0,
    fraction: float = 0.0,
) -> TactileResult:
    """``q*`` of a snapshot and the prediction ``q* > 1`` (see the module docstring).

    Args:
        snapshot: the sensed grasp.
        sigma: radius of the COM uncertainty circle, metres (the paper: 20/3 mm).
        task_wrenches: wrenches on that circle (the paper: 20).
        samples: vertices of each friction ellipsoid (the paper: 14).
        mass: overrides the snapshot's, kg (for sensitivity studies, Table II).
        mu: overrides the snapshot's friction coefficient (Table II).
        release: ``||lambda_i||_1 <= 1`` instead of the published ``= 1``
            (:func:`~wrenchspace.quality.task_scale`): with every contact at its full
            ``g*`` (as published) ``q*`` can fall to 0 where the forces cannot balance
            (two opposed pads whose ``g*`` differ, under a slightly tilted gravity),
            where each contact pushing less holds.
        threshold, fraction: the taxel activity threshold, absolute and as a fraction of
            each pad's largest reading (:func:`estimate_contact`; default any reading > 0).
    """
    t0 = time.perf_counter()
    mu = snapshot.mu if mu is None else _validate.friction("mu", mu)
    mass = snapshot.mass if mass is None else _validate.real("mass", mass, minimum=0)
    found = (
        estimate_contact(r, mu, threshold=threshold, fraction=fraction) for r in snapshot.pads
    )
    estimates = [e for e in found if e is not None]
    t1 = time.perf_counter()
    if not estimates:
        return TactileResult(0.0, False, [], None, {"contacts": t1 - t0, "lp": 0.0}, bool(release))
    contacts = tuple(
        Contact(TactileContact(mu, e.g_star, e.tau_star, e.taxels, samples), e.R, e.center)
        for e in estimates
    )
    grasp = ContactGrasp(contacts, snapshot.com)
    tasks = gravity_tasks(mass, snapshot.com, snapshot.gravity, sigma, task_wrenches)
    q = task_scale(grasp, tasks, release=bool(release)).q
    t2 = time.perf_counter()
    timings = {"contacts": t1 - t0, "lp": t2 - t1}
    return TactileResult(q, q > 1.0, estimates, grasp, timings, bool(release))


# ------------------------------------------------------------------------ files


# ------------------------------------------------------------- synthetic snapshots


def synthetic_snapshot(
    obj: Any,
    pads: list[tuple[TactilePad, NDArray, NDArray]],
    *,
    stiffness: float = 1.0e9,
    jacobians: list[NDArray] | None = None,
    torque_limits: list[NDArray] | None = None,
    gravity: ArrayLike = GRAVITY,
    name: str = "synthetic",
    joints: list[NDArray] | None = None,
) -> TactileSnapshot:
    """Tactile readings from pads pressed into a mesh (hand frame = object frame).

    Each taxel reads ``stiffness * delta * A`` (newtons; ``A`` its pitch area), ``delta``
    its penetration into the object along its outward normal: a ray from outside along the
    normal finds where the object's surface is (Embree ray casts, all taxels at once).

    Args:
        obj: a :class:`~wrenchspace.objects.GraspableObject`.
        pads: ``(pad, R, p)``: each pad and its pose in the object frame.
        stiffness: taxel stiffness per area, Pa/m.
        jacobians: per pad; by default a one-joint finger whose joint, 0.05 m behind the
            pad, resists the normal force (so ``g* = 32 N`` with the default limit).
        torque_limits: per pad, N m; by default 1.6 N m.
        joints: per pad, ``(k, 6)`` joint axes and points (instead of ``jacobians``: the
            Jacobian is then formed at each contact, :class:`PadReading`).
    """
    readings = []
    far = 2.0 * obj.extent
    for pad, R, p in pads:
        P, N = pad.local_taxels()
        C, Nw = P @ np.asarray(R).T + p, N @ np.asarray(R).T
        origins = C - far * Nw
        loc, ray, _ = obj.first_hits(origins, Nw)
        depth = np.zeros(len(C))
        hit = np.linalg.norm(loc - origins[ray], axis=1)
        depth[ray] = np.maximum(far - hit, 0.0)  # the pad surface is inside by this much
        a = pad.pitch[0] * pad.pitch[1]
        readings.append((stiffness * depth * a).reshape(pad.rows, pad.cols))
    out = []
    for i, ((pad, R, p), g) in enumerate(zip(pads, readings, strict=True)):
        R = np.asarray(R, dtype=float)
        tau = torque_limits[i] if torque_limits is not None else np.array([1.6])
        if joints is not None:
            tau_i, joints_i = np.asarray(tau, float), np.asarray(joints[i], float)
            out.append(PadReading(pad, R, np.asarray(p, float), g, None, tau_i, joints_i))
            continue
        J = (
            jacobians[i]
            if jacobians is not None
            else 0.05 * R[:, 2:3]  # one joint: torque = 0.05 m x the normal force
        )
        out.append(
            PadReading(
                pad, R, np.asarray(p, float), g, np.asarray(J, float), np.asarray(tau, float)
            )
        )
    return TactileSnapshot(out, obj.mass, obj.com, obj.mu, np.asarray(gravity, float), None, name)


# ------------------------------------------------------------------- evaluation


def evaluate_predictions(q: ArrayLike, labels: ArrayLike, fpr_target: float = 0.05) -> dict:
    """Classification quality of ``q*`` against success labels (the paper's Figs. 10-11):
    accuracy, true positive and negative rates at ``q* > 1``, the ROC curve and its AUC
    (scikit-learn), and, at the threshold that gives ``fpr_target`` false positives (5 %),
    the paper's **success rate** ``TPR / (TPR + FPR)`` ("the ratio of true positive rate to
    the sum of true positive and false positive rates", sec. V: 90 % on its data), with the
    true positive and negative rates and the accuracy there beside it."""
    from sklearn.metrics import roc_auc_score, roc_curve

    q = np.asarray(q, dtype=float)
    y = np.asarray(labels, dtype=float) >= 0.5
    pred = q > 1.0
    both = y.any() and (~y).any()
    out: dict[str, Any] = {
        "n": len(q),
        "accuracy": float(np.mean(pred == y)),
        "tpr": float(np.mean(pred[y])) if y.any() else float("nan"),
        "tnr": float(np.mean(~pred[~y])) if (~y).any() else float("nan"),
    }
    if both:
        fpr, tpr, thr = roc_curve(y, q)
        ok = fpr <= fpr_target + 1e-12
        k = int(np.flatnonzero(ok)[-1])
        at = q >= thr[k]  # roc_curve's thresholds predict "holds" at q >= threshold
        rate = float(tpr[k] / (tpr[k] + fpr[k])) if tpr[k] + fpr[k] > 0 else float("nan")
        out.update(
            roc_auc=float(roc_auc_score(y, q)),
            roc={"fpr": fpr.tolist(), "tpr": tpr.tolist()},
            success_rate_at_fpr=rate,
            tpr_at_fpr=float(tpr[k]),
            fpr_at_fpr=float(fpr[k]),
            tnr_at_fpr=float(1.0 - fpr[k]),
            accuracy_at_fpr=float(np.mean(at == y)),
            threshold_at_fpr=float(thr[k]),
            fpr_target=fpr_target,
        )
    return out


def sensitivity(
    snapshot: TactileSnapshot,
    *,
    samples: Sequence[int] = (6, 8, 10, 14, 20, 26, 38, 50, 98),
    sigmas: Sequence[float] = (0.0, 0.0033, 0.0067, 0.01, 0.0133, 0.02),
    mass_offsets: Sequence[float] = (-0.2, -0.1, 0.0, 0.1, 0.2),
    mu_offsets: Sequence[float] = (-0.2, -0.1, 0.0, 0.1, 0.2),
) -> dict[str, list[tuple[float, float]]]:
    """``q*`` against the ellipsoid samples (Fig. 8), the task radius ``sigma`` (Fig. 12)
    and relative offsets of mass and friction (Table II)."""
    return {
        "samples": [(int(k), predict_tactile(snapshot, samples=int(k)).q) for k in samples],
        "sigma": [(float(s), predict_tactile(snapshot, sigma=float(s)).q) for s in sigmas],
        "mass": [
            (float(d), predict_tactile(snapshot, mass=snapshot.mass * (1 + d)).q)
            for d in mass_offsets
        ],
        "mu": [
            (float(d), predict_tactile(snapshot, mu=snapshot.mu * (1 + d)).q) for d in mu_offsets
        ],
    }


def example_snapshot(press: float = 0.0005, name: str = "bottle-three-fingers") -> TactileSnapshot:
    """A synthetic three-finger snapshot on the bundled bottle: distal pads (6 x 13, flat
    here) 120 degrees apart around its body at mid height, pressed ``press`` metres in, with
    one-joint fingers limited to 1.1 N m at 0.05 m (the paper's distal torque limit)."""
    from .bundled import bundled

    obj = bundled("bottle")
    r, z = 0.020, 0.035
    pads = []
    for k in range(3):
        a = 2 * np.pi * k / 3
        facing = -np.array([np.cos(a), np.sin(a), 0.0])  # the pad's +z, towards the axis
        x = np.array([0.0, 0.0, 1.0])  # columns run up the bottle
        R = np.column_stack([x, np.cross(facing, x), facing])
        p = np.array([0.0, 0.0, z]) - facing * (r - press)
        pads.append((TactilePad(f"finger{k + 1}_distal", 13, 6), R, p))
    return synthetic_snapshot(obj, pads, torque_limits=[np.array([1.1])] * 3, name=name)


def plot_snapshot(result: TactileResult, snapshot: TactileSnapshot, path: str | Path) -> Path:
    """The tactile images with each contact's pressure centre and frame (the paper's
    Fig. 2), one panel per pad."""
    from .plotting import pyplot, save_figure

    plt = pyplot()
    pads = snapshot.pads
    fig, axes = plt.subplots(1, len(pads), figsize=(2.6 * len(pads), 4.2), squeeze=False)
    by_pad = {c.pad: c for c in result.contacts}
    for ax, r in zip(axes[0], pads, strict=True):
        img = ax.imshow(r.readings, origin="lower", cmap="viridis")
        fig.colorbar(img, ax=ax, shrink=0.7, label="taxel reading (sensor units)")
        c = by_pad.get(r.pad.name)
        if c is not None:
            # Pressure centre and frame axes, from the hand frame to pad pixel coordinates.
            def to_pad(x, r=r):
                return (x - r.p) @ r.R

            px = np.array(r.pad.pitch)
            origin = np.array([0.5 * (r.pad.cols - 1), 0.5 * (r.pad.rows - 1)])
            ctr = to_pad(c.center)[:2] / px + origin
            ax.plot(*ctr, "r+", markersize=12)
            for axis, colour in ((0, "r"), (1, "w")):
                tip = to_pad(c.center + 2 * px[0] * c.R[:, axis])[:2] / px + origin
                ax.annotate("", tip, ctr, arrowprops={"arrowstyle": "->", "color": colour})
            ax.set_title(
                f"{r.pad.name}\ng* {c.g_star:.3g} N, tau* {c.tau_star:.2g} N m", fontsize=7
            )
        else:
            ax.set_title(f"{r.pad.name}\n(no contact)", fontsize=7)
        ax.set_xticks([])
        ax.set_yticks([])
    verdict = "holds" if result.success else "does not hold"
    fig.suptitle(f"{snapshot.name}: q* = {result.q:.3g} ({result.form}): {verdict}", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, 130)
