"""Grasp trials in MuJoCo: close the compliant jaws on the object, let gravity act, and see
whether the object stays.

The scene is built in the grasp frame (x: closing axis, z: approach). The object is a free
body with its mass and its inertia about its centre of mass (from the mesh at uniform
density). MuJoCo collides a mesh through its **convex hull**, which would fill a mug's
inside; so a concave object (volume under 90 % of its hull's) is split into convex parts
by V-HACD (``vhacdx``, installed with the ``sim`` extra; up to 24 parts, once per mesh),
and its collision shape is their union (``SimSettings.collision``). The gripper is a fixed
(mocap) palm with two fingers on slide joints, each with a box pad of the gripper's size in
front of a rigid finger box, and the palm box behind (the gripper's ``named_boxes``, at the
grasp's opening); a motor on each finger pushes it with the closing force. Pad contacts
are soft (MuJoCo's ``solref``/``solimp``: penetration grows with force, the analogue of the
compliant layer) with ``condim = 6``: sliding friction ``mu``, torsional friction (a
length: the spin torque of a uniform disc of the pad's area per newton,
``2/3 mu sqrt(A / pi)``) and a small rolling friction.

A trial (:func:`simulate_grasp`):

1. without gravity, the fingers close with the closing force, ramped up over ``ramp``
   seconds, at a limited speed, and settle for ``close_time`` seconds in all (the object
   floats, so it turns and slides into the pads, as in :mod:`wrenchspace.closing`);
2. gravity is switched on, along the row's direction in the object frame, for
   ``hold_time`` seconds, with the gripper held still (a slow lift);
3. the grasp **holds** if the object moved less than ``max_translation`` and turned less
   than ``max_rotation`` relative to the gripper during step 2.

What it does not capture: the Winkler pressure distribution of the analytic patches (MuJoCo
resolves a contact as few points with soft constraints), concave detail finer than the
convex decomposition (whose parts overlap and over-fill by a few tens of percent of the
volume), dynamic effects of a real lift (acceleration, jaw bowing), pad wear and sensor
noise. Labels are deterministic: the same grasp and settings give the same result; trials
perturb the grasp with a seed (:func:`simulate_trials`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from .._validate import RNG
from ..constants import GRAVITY
from ..errors import InvalidInputError, MissingDependencyError
from ..grasps import ParallelJawGrasp
from ..grippers import ParallelJawGripper
from ..objects import GraspableObject

__all__ = ["SimResult", "SimSettings", "simulate_grasp", "simulate_labels", "simulate_trials"]


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError:
        raise MissingDependencyError(
            "simulation needs MuJoCo: pip install 'wrenchspace[sim]'"
        ) from None
    return mujoco


@dataclass(frozen=True)
class SimSettings:
    """Simulation settings (SI units).

    Attributes:
        timestep: integration step, s.
        ramp: time over which the closing force rises to its value, s.
        close_speed: the fingers' speed under the full closing force before they touch
            (their joint damping is ``force / close_speed``), m/s: fast fingers would knock
            the floating object about.
        close_time: closing phase (no gravity), s.
        hold_time: holding phase (gravity on), s.
        max_translation: largest motion of the object for a success, m.
        max_rotation: largest rotation of the object for a success, rad.
        finger_mass: mass of each finger, kg.
        solref: MuJoCo's contact time constant and damping ratio for the pads.
        rolling: rolling friction coefficient, m.
        collision: ``"auto"`` (convex parts for a concave object, else its hull),
            ``"hull"`` or ``"decompose"``.
    """

    timestep: float = 0.0005
    ramp: float = 0.05
    close_speed: float = 0.2
    close_time: float = 0.3
    hold_time: float = 0.5
    max_translation: float = 0.005
    max_rotation: float = float(np.radians(10.0))
    finger_mass: float = 0.05
    solref: tuple[float, float] = (0.004, 1.0)
    rolling: float = 1e-4
    collision: str = "auto"

    def __post_init__(self) -> None:
        _validate.choice("collision", self.collision, ("auto", "hull", "decompose"))
        for name in (
            "timestep",
            "close_speed",
            "close_time",
            "hold_time",
            "max_translation",
            "max_rotation",
        ):
            object.__setattr__(
                self, name, _validate.real(name, getattr(self, name), minimum=0, strict=True)
            )


@dataclass(frozen=True, eq=False)
class SimResult:
    """One trial: whether the object stayed, how far it moved and turned, the time taken."""

    held: bool
    translation: float
    rotation: float
    seconds: float
    contacts: int = 0
    details: dict[str, Any] = field(default_factory=dict)


_PARTS: dict[str, list] = {}


def _collision_parts(mesh: Any, mode: str) -> list:
    """The convex pieces that stand for ``mesh`` in MuJoCo (cached per mesh)."""
    if mode == "hull" or (mode == "auto" and mesh.volume >= 0.9 * mesh.convex_hull.volume):
        return [mesh]
    key = mesh.identifier_hash
    if key not in _PARTS:
        try:
            import vhacdx  # noqa: F401  (trimesh's convex decomposition backend)
        except ImportError:
            if mode == "decompose":
                raise MissingDependencyError(
                    "convex decomposition needs vhacdx: pip install 'wrenchspace[sim]'"
                ) from None
            return [mesh]
        parts = mesh.convex_decomposition(maxConvexHulls=24, resolution=100000)
        # Flat slivers have no volume for MuJoCo's inertia computation; they add nothing.
        _PARTS[key] = [p for p in parts if abs(p.volume) > 1e-6 * mesh.volume] or [mesh]
    return _PARTS[key]


def _fmt(a: ArrayLike) -> str:
    return " ".join(f"{float(x):.9g}" for x in np.ravel(a))


def _scene(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    mu: float,
    settings: SimSettings,
    force: float,
) -> str:
    """MJCF of the object (in the grasp frame) between the open jaws."""
    R, c = grasp.rotation, grasp.center
    com = (obj.com - c) @ R
    mesh = obj.mesh
    parts = _collision_parts(mesh, settings.collision)
    # Inertia about the COM at the object's mass, in the grasp frame.
    J = R.T @ (mesh.moment_inertia * (obj.mass / max(mesh.mass, 1e-12))) @ R
    full = [J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]]
    o, t = 0.5 * gripper.opening_for(grasp), gripper.pad_thickness
    w, h = 0.5 * gripper.pad_width, 0.5 * gripper.pad_height
    torsion = (2.0 / 3.0) * mu * np.sqrt(gripper.pad_width * gripper.pad_height / np.pi)
    friction = f"{mu:.6g} {torsion:.6g} {settings.rolling:.6g}"
    solref = f"{settings.solref[0]:.6g} {settings.solref[1]:.6g}"
    # The fingers behind the pads and the palm (ParallelJawGripper.named_boxes) collide
    # with the object too; they are rigid, with the pads' friction.
    f = gripper.finger_thickness
    f_lo, f_hi = -h - gripper.finger_length, h + gripper.finger_tip
    pw = 0.5 * (gripper.pad_width if gripper.palm_width is None else gripper.palm_width)
    palm_lo = -gripper.palm_face - gripper.palm_depth
    fingers = []
    for j, sign in enumerate((-1.0, 1.0)):
        fingers.append(
            f"""
      <body name="finger{j}" pos="{sign * (o + 0.5 * t):.9g} 0 0">
        <joint name="slide{j}" type="slide" axis="{-sign:.0f} 0 0" range="0 {o:.9g}"
               damping="{max(force, 1e-3) / settings.close_speed:.6g}"/>
        <geom name="pad{j}" type="box" size="{0.5 * t:.9g} {w:.9g} {h:.9g}"
              mass="{settings.finger_mass:.6g}" condim="6" friction="{friction}"
              solref="{solref}" solimp="0.95 0.99 0.001" priority="1"/>
        <geom name="fingerbox{j}" type="box" size="{0.5 * f:.9g} {w:.9g} {0.5 * (f_hi - f_lo):.9g}"
              pos="{sign * (0.5 * t + 0.5 * f):.9g} 0 {0.5 * (f_lo + f_hi):.9g}" mass="0"
              condim="3" friction="{mu:.6g}"/>
      </body>"""
        )
    palm = (
        f"""
      <geom name="palmbox" type="box" size="{o + t + f:.9g} {pw:.9g} """
        f"""{0.5 * gripper.palm_depth:.9g}" pos="0 0 {palm_lo + 0.5 * gripper.palm_depth:.9g}" """
        f"""condim="3" friction="{mu:.6g}"/>"""
    )
    assets = "".join(
        f"""
    <mesh name="part{i}" vertex="{_fmt((p.vertices - c) @ R)}" face="{_fmt(p.faces)}"/>"""
        for i, p in enumerate(parts)
    )
    geoms = "".join(
        f"""      <geom name="part{i}" type="mesh" mesh="part{i}" condim="6" """
        f"""friction="{friction}" mass="0"/>
"""
        for i in range(len(parts))
    )
    return f"""<mujoco model="wrenchspace-grasp">
  <compiler angle="radian" boundmass="1e-6" boundinertia="1e-12"/>
  <option timestep="{settings.timestep:.6g}" gravity="0 0 0" cone="elliptic"
          impratio="10" integrator="implicitfast"/>
  <asset>{assets}
  </asset>
  <worldbody>
    <body name="object" pos="0 0 0">
      <freejoint name="object"/>
      <inertial pos="{_fmt(com)}" mass="{obj.mass:.9g}" fullinertia="{_fmt(full)}"/>
{geoms}
    </body>
    <body name="palm" mocap="true" pos="0 0 0">{palm}{"".join(fingers)}
    </body>
  </worldbody>
  <actuator>
    <motor name="close0" joint="slide0" gear="1"/>
    <motor name="close1" joint="slide1" gear="1"/>
  </actuator>
</mujoco>"""


def _rotation_angle(q0: NDArray, q1: NDArray) -> float:
    """Angle between two unit quaternions (w, x, y, z), radians."""
    d = abs(float(np.dot(q0, q1)))
    return float(2.0 * np.arccos(min(1.0, d)))


def simulate_grasp(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    *,
    gravity: ArrayLike = GRAVITY,
    force: float | None = None,
    mu: float | None = None,
    settings: SimSettings = SimSettings(),
) -> SimResult:
    """One simulated trial of ``grasp`` (object frame); see the module docstring.

    Args:
        obj: the object (mesh, mass, COM, friction).
        grasp: the grasp pose.
        gripper: the gripper (pad size, opening, ``max_force``).
        gravity: gravity in the object frame, m/s^2.
        force: closing force, N (default the gripper's ``max_force``).
        mu: friction (default the object's).
        settings: time steps, phases and success thresholds.
    """
    mujoco = _mujoco()
    F = gripper.max_force if force is None else _validate.force("force", force)
    mu = obj.mu if mu is None else _validate.friction("mu", mu)
    g = _validate.vector("gravity", gravity, 3)
    start = time.perf_counter()
    try:
        model = mujoco.MjModel.from_xml_string(_scene(obj, grasp, gripper, mu, settings, F))
    except ValueError as exc:  # MuJoCo reports bad models as ValueError
        raise InvalidInputError(f"{obj.name}: MuJoCo rejects the scene ({exc})") from None
    data = mujoco.MjData(model)
    ramp_steps = max(1, round(settings.ramp / settings.timestep))
    close_steps = max(ramp_steps, round(settings.close_time / settings.timestep))
    hold_steps = round(settings.hold_time / settings.timestep)
    for k in range(close_steps):
        data.ctrl[:] = F * min(1.0, (k + 1) / ramp_steps)
        mujoco.mj_step(model, data)
    body = model.body("object").id
    p0 = data.xpos[body].copy()
    q0 = data.xquat[body].copy()
    closed_contacts = int(data.ncon)
    model.opt.gravity[:] = grasp.rotation.T @ g
    for _ in range(hold_steps):
        mujoco.mj_step(model, data)
    dp = float(np.linalg.norm(data.xpos[body] - p0))
    dr = _rotation_angle(q0, data.xquat[body])
    held = bool(
        np.all(np.isfinite(data.qpos))
        and closed_contacts > 0
        and dp <= settings.max_translation
        and dr <= settings.max_rotation
    )
    return SimResult(
        held, dp, dr, time.perf_counter() - start, closed_contacts, {"force": F, "mu": mu}
    )


def simulate_trials(
    obj: GraspableObject,
    grasp: ParallelJawGrasp,
    gripper: ParallelJawGripper,
    *,
    trials: int = 10,
    uncertainty: Any = None,
    gravity: ArrayLike = GRAVITY,
    force: float | None = None,
    settings: SimSettings = SimSettings(),
    rng: RNG = 0,
) -> tuple[float, list[SimResult]]:
    """The empirical success rate of ``trials`` perturbed trials (the perturbations of
    :class:`~wrenchspace.uncertainty.Uncertainty`: grasp and object pose, friction, mass, COM).

    Returns:
        ``(rate, results)``.
    """
    from ..robust import DEFAULT_UNCERTAINTY, perturbed_samples

    trials = _validate.integer("trials", trials, minimum=1)
    u = DEFAULT_UNCERTAINTY if uncertainty is None else uncertainty
    g = _validate.vector("gravity", gravity, 3)
    results = []
    for s in perturbed_samples(obj, grasp, u, trials, rng):
        o = obj.replaced(mass=s.mass, com=s.com, mu=s.mu)
        results.append(
            simulate_grasp(
                o, s.grasp, gripper, gravity=s.gravity(g), force=force, settings=settings
            )
        )
    return float(np.mean([r.held for r in results])), results


def simulate_labels(
    objects: Mapping[str, GraspableObject],
    rows: Sequence[Any],
    gripper: ParallelJawGripper,
    *,
    trials: int = 5,
    uncertainty: Any = None,
    settings: SimSettings = SimSettings(),
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> list[Any]:
    """Labels by simulation (``wrenchspace simulate``): each row (a
    :class:`~wrenchspace.io.dataset.LabelledGrasp`: the object's name, the grasp, gravity,
    closing force and the row's mass, friction and centre of mass, its label unused) is
    simulated as it stands and returned with the success rate of its ``trials``
    (:func:`simulate_trials`, seeded by ``seed`` and the row's index) as its label and
    every value the simulation used written in (mass, friction, centre of mass: the row's,
    else the object's), ready for :func:`~wrenchspace.io.dataset.write_dataset`.
    ``progress(done, total)`` is called after each row."""
    out = []
    for i, row in enumerate(rows):
        if row.object not in objects:
            raise InvalidInputError(f"rows[{i}]: no object {row.object!r}")
        obj = objects[row.object].replaced(mass=row.mass, com=row.com, mu=row.mu)
        rate, _ = simulate_trials(
            obj,
            row.grasp,
            gripper,
            trials=trials,
            uncertainty=uncertainty,
            gravity=row.gravity,
            force=row.force,
            settings=settings,
            rng=[seed, i],
        )
        out.append(replace(row, label=rate, mass=obj.mass, mu=obj.mu, com=obj.com))
        if progress is not None:
            progress(i + 1, len(rows))
    return out
