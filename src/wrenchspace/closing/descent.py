"""The settling descent: a trust-region Newton method on the pads' energy that stops where
friction holds the object (:func:`descend`; see :mod:`wrenchspace.closing`, step 3)."""

from __future__ import annotations

from collections.abc import Generator

import numpy as np
from numpy.typing import NDArray

from ..errors import NoContactError
from ..patch import (
    Pressed,
)
from .states import (
    Request,
    State,
    Surface,
    moved,
    residual,
)

#: Convergence: net pressure force below this fraction of ``F``, torque below it times
#: ``F`` times the pad's half diagonal.
RESIDUAL = 2e-3


#: A settling object is at rest when four steps lower the pads' energy by less than this
#: fraction of ``F`` times the pad's half diagonal (a minimum where the energy has a kink).
REST_ENERGY = 1e-6


#: Largest step of the settling descent: a rotation (rad), or a translation of this many
#: pad half diagonals.
MAX_STEP_ROTATION = 0.15


#: A settling object is at rest when the descent's trust region, cut back by steps that
#: do not lower the energy as predicted, is smaller than this rotation (rad) or this many
#: pad half diagonals of translation: a kink of the energy (a pad on an edge of the
#: mesh) or the rim where a pad leaves the surface.
MIN_STEP = 1e-6


#: Pressed normals within 1 deg of their mean make a flat patch (:func:`flat_step`).
FLAT_PATCH = float(np.cos(np.radians(1.0)))


def trust_step(B: NDArray, g: NDArray, radius: float) -> NDArray:
    """The step ``x`` that maximises ``g . x - x^T B x / 2`` over ``||x|| <= radius``
    (``B`` symmetric PSD): the Newton step if it is short enough, else the boundary point
    ``x = (B + sigma I)^-1 g``, ``sigma > 0`` from Newton's method on the secular equation
    ``1 / ||x(sigma)|| = 1 / radius`` (Moré and Sorensen 1983), which is concave in
    ``sigma`` and so converges from below."""
    vals, vecs = np.linalg.eigh(0.5 * (B + B.T))
    vals = np.maximum(vals, 0.0)
    gp = vecs.T @ g
    top = max(float(vals[-1]), 1e-300)
    curved = vals > 1e-9 * top
    flat_g = float(np.max(np.abs(gp[~curved]))) if np.any(~curved) else 0.0
    if flat_g <= 1e-12 * max(float(np.max(np.abs(gp))), 1e-300):
        newton = np.where(curved, gp / np.where(curved, vals, 1.0), 0.0)
        if float(np.sqrt(newton @ newton)) <= radius:
            return vecs @ newton
    live = gp != 0.0
    g2, lam = gp[live] * gp[live], vals[live]
    # ||x(sigma)|| >= radius at this start, and falls as sigma grows
    sigma = max(float(np.sqrt(g2.sum())) / radius - top, 1e-12 * top)
    for _ in range(50):
        d = lam + sigma
        q = g2 / (d * d)
        norm = float(np.sqrt(q.sum()))
        if abs(norm - radius) <= 1e-10 * radius:
            break
        dnorm = -float((q / d).sum()) / norm  # d||x|| / d sigma
        # Newton on phi(sigma) = 1 / ||x|| - 1 / radius, phi' = -dnorm / ||x||^2
        sigma = max(sigma + (1.0 / norm - 1.0 / radius) * norm * norm / dnorm, 1e-300)
    x = np.zeros_like(gp)
    x[live] = gp[live] / (lam + sigma)
    return vecs @ x


def descend(obj, commanded, gripper, force, stuck, state, surface, margin, length, budget):
    """Trust-region Newton descent of the pads' energy at ``force`` (module docstring,
    step 3), in coordinates where rotations are arcs of the pad's half diagonal, until
    friction holds the object (``stuck(state)``, a generator that asks for the verdict)
    or the pressures balance; a generator of the pressed states and verdicts it needs,
    as :func:`_closing`.

    While it lowers the energy, each step first tries :func:`flat_step` (the turn that
    lays the pressed faces flat). A step that passes the minimum along its direction (the
    pressure wrench turns against it) is cut back to the minimum of the energy's cubic
    fit along it, so that the object does not jump over its equilibrium; a step that ends
    stuck is bisected back to the first stuck pose along it (three halvings), where the
    turning object would stop.

    Returns:
        ``(state, status, steps, surface)`` with status ``"stuck"``, ``"balanced"``,
        ``"rest"`` (a minimum of the energy where it is not smooth: a pad on an edge or a
        vertex of the mesh, or at the rim where it leaves the surface, where no step
        longer than :data:`MIN_STEP` lowers it, or four lower it by less than
        :data:`REST_ENERGY` of ``F`` times the pad's half diagonal),
        ``"escaped"`` (it slid more than two pad half diagonals from the commanded pose)
        or ``"stalled"`` (the budget of steps is spent while the object still moves).
    """
    S = np.concatenate([np.ones(3), np.full(3, 1.0 / length)])
    start_com = (obj.com - commanded.center) @ commanded.rotation
    radius = MAX_STEP_ROTATION * length

    def at(base: State, step: NDArray) -> Generator[Request, State, State | None]:
        nonlocal surface
        grasp = moved(base.grasp, S * step)
        if not surface.covers(grasp, length + 0.5 * (base.s1 - base.s0)):
            surface = Surface(obj, grasp, gripper, margin, (base.s0, base.s1))
        try:
            return (yield Request(grasp, force, surface, base))
        except NoContactError:
            return None

    energies = [state.energy]
    probing = True
    secant = None  # (unit direction, curvature) measured along the last accepted step
    for it in range(budget):
        if residual(state.wrench, force, length) <= RESIDUAL:
            return state, "balanced", it, surface
        if len(energies) > 4 and energies[-5] - energies[-1] < REST_ENERGY * force * length:
            return state, "rest", it, surface
        g = S * state.wrench
        trial = None
        if probing:  # first try turning the pressed faces flat against their pads
            flat = flat_step(state.pressed)
            step = np.zeros(6) if flat is None else flat / S
            probing = float(np.linalg.norm(step[3:])) > 1e-6 * length
            if probing:
                trial = yield from at(state, step)
                probing = trial is not None and trial.energy < state.energy
                trial = trial if probing else None
        if trial is None:
            B = S[:, None] * state.K * S[None, :]
            if secant is not None:  # the curvature the last step met, where K missed it
                u, curv = secant
                B = B + (curv - float(u @ B @ u)) * np.outer(u, u)
            step = trust_step(B, g, radius)
            predicted = float(g @ step - 0.5 * step @ B @ step)
            trial = yield from at(state, step)
            if trial is None:
                radius *= 0.25
                continue
            ratio = (state.energy - trial.energy) / max(predicted, 1e-300)
            if ratio > 0.75 and np.linalg.norm(step) > 0.99 * radius:
                radius = min(2.0 * radius, MAX_STEP_ROTATION * length)
            elif ratio < 0.25:
                radius *= 0.25
            if ratio <= 0.05:
                if radius < MIN_STEP * length:
                    return state, "rest", it + 1, surface
                continue
        d0, d1 = float(g @ step), float((S * trial.wrench) @ step)
        if d1 < 0.0:  # past the minimum along the step: go back to it
            t = cubic_minimum(state.energy, trial.energy, -d0, -d1)
            back = yield from at(state, t * step)
            if back is not None and back.energy < trial.energy:
                trial, step = back, t * step
        B = S[:, None] * state.K * S[None, :]
        secant = None if d1 < 0.0 else along_step(g, S * trial.wrench, step, B)
        previous, state = state, trial
        energies.append(state.energy)
        now_com = (obj.com - state.grasp.center) @ state.grasp.rotation
        if np.linalg.norm((now_com - start_com)[1:]) > 2.0 * length:
            return state, "escaped", it + 1, surface
        if (yield from stuck(state)):
            lo, hi = 0.0, 1.0
            for _ in range(3):
                mid = yield from at(previous, 0.5 * (lo + hi) * step)
                if mid is not None and (yield from stuck(mid)):
                    hi, state = 0.5 * (lo + hi), mid
                else:
                    lo = 0.5 * (lo + hi)
            return state, "stuck", it + 1, surface
    return state, "stalled", budget, surface


def along_step(g: NDArray, g_new: NDArray, step: NDArray, B: NDArray) -> tuple | None:
    """The curvature of the energy along an accepted ``step``, from the change of its
    gradient (``-w``, scaled: ``g`` before, ``g_new`` after), for a step that did not
    pass the minimum: ``(unit direction, curvature)``, the curvature clipped to between 1 % and all
    of the model ``B``'s along it (where the pressed area grows as the object turns, the
    energy curves well below ``K``'s); ``None`` for a zero step."""
    length = float(np.linalg.norm(step))
    if length == 0.0:
        return None
    u = step / length
    model = float(u @ B @ u)
    return u, float(np.clip((g - g_new) @ u / length, 0.01 * model, model))


def flat_step(p: Pressed) -> NDArray | None:
    """The object's rotation (a hand-frame twist about its origin) that turns the pads'
    pressed faces onto their closing directions, both jaws' rotations averaged: one step
    onto the equilibrium of a pair of flat faces, whatever the tilt. ``None`` unless each
    pad presses one plane (normals within 1 deg): on a curved patch the pressed normals
    move as the object turns, and Newton's steps do better."""
    omega = np.zeros(3)
    for j, target in ((0, np.array([1.0, 0.0, 0.0])), (1, np.array([-1.0, 0.0, 0.0]))):
        sel = p.jaw == j
        nbar = p.forces[sel] @ p.normals[sel]
        nbar = nbar / np.linalg.norm(nbar)
        if float(np.min(p.normals[sel] @ nbar)) < FLAT_PATCH:
            return None
        axis = np.cross(nbar, target)
        sin = float(np.linalg.norm(axis))
        if sin > 1e-12:
            omega += 0.5 * axis / sin * float(np.arctan2(sin, nbar @ target))
    return np.concatenate([np.zeros(3), omega])


def cubic_minimum(e0: float, e1: float, d0: float, d1: float) -> float:
    """Where on ``[0, 1]`` the cubic with values ``e0, e1`` and slopes ``d0 < 0 < d1`` at
    the ends is least (Hermite interpolation), kept within ``[0.05, 0.95]``."""
    # e(t) = e0 + d0 t + b t^2 + c t^3 with e(1) = e1, e'(1) = d1.
    c = d0 + d1 - 2.0 * (e1 - e0)
    b = (e1 - e0) - d0 - c
    if abs(c) < 1e-14 * max(abs(b), 1e-300):
        t = -d0 / (2.0 * b) if b > 0 else 0.5
    else:
        disc = max(b * b - 3.0 * c * d0, 0.0)
        t = (-b + np.sqrt(disc)) / (3.0 * c)
    return float(np.clip(t, 0.05, 0.95))
