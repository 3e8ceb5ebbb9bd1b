"""Closing the jaws on a free object (wrenchspace.closing): settling by geometry, friction
holding where the squeeze line lies in the friction cones, squeezing out, collisions."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import wrenchspace as ws
from wrenchspace import closing
from wrenchspace.closing import close_jaws, descent, friction, friction_holds, states
from wrenchspace.grippers import ParallelJawGripper
from wrenchspace.objects import GraspableObject
from wrenchspace.patch import JawCollisionError, pad_surface

WIDE = ParallelJawGripper(max_opening=0.1)


def solid(mesh, mu=0.5, mass=0.1) -> GraspableObject:
    return GraspableObject.from_mesh(mesh, mass=mass, mu=mu)


def tilted(deg: float, about_approach: bool = True) -> ws.ParallelJawGrasp:
    """A grasp through the origin whose closing axis is tilted by ``deg`` from +x, in the
    x-z plane; the approach is +y (tilt about the approach) or the axis tilts towards the
    approach (``about_approach=False``: tilt about the pads' width direction)."""
    t = np.radians(deg)
    if about_approach:
        return ws.ParallelJawGrasp([0, 0, 0], [np.cos(t), 0, np.sin(t)], [0, 1, 0])
    return ws.ParallelJawGrasp([0, 0, 0], [np.cos(t), 0, np.sin(t)], [-np.sin(t), 0, np.cos(t)])


def angle_deg(a, b) -> float:
    return float(np.degrees(np.arccos(min(1.0, abs(float(np.dot(a, b)))))))


@pytest.mark.parametrize("deg", [3.0, 12.0, 25.0])
@pytest.mark.parametrize("about_approach", [True, False])
def test_a_tilted_box_settles_flat(deg, about_approach):
    # Geometry: a box 30 mm thick between 20 mm pads with mu = 0.5. At first touch each pad
    # meets the face with one edge, on opposite sides; the squeeze line between the edges
    # leans atan(20 / 30) = 34 deg from the face normal, outside the friction cone
    # (atan 0.5 = 26.6 deg), so the box turns until the pads lie flat: it turns by the
    # tilt, and the settled closing axis is the face normal.
    box = solid(trimesh.creation.box([0.03, 0.06, 0.06]))
    c = close_jaws(box, tilted(deg, about_approach), ws.YUMI)
    assert c.outcome == "settled"
    assert np.degrees(c.turned) == pytest.approx(deg, abs=0.05)
    assert angle_deg(c.grasp.axis, [1, 0, 0]) < 0.05
    assert c.width == pytest.approx(0.03 - sum(p.depth for p in c.patches), abs=1e-5)
    for p in c.patches:  # flat on the face: uniform pressure over the whole pad
        assert p.area == pytest.approx(4e-4, rel=1e-6)
        # flat to within 0.01 deg: the pressure varies by k h theta / (k d) < 1 %
        assert np.ptp(p.pressures) < 1e-2 * p.pressures.max()


def test_friction_holds_a_thick_tilted_box():
    # 80 mm thick: the edge-to-edge squeeze line leans atan(20 / 80) = 14 deg, inside the
    # friction cone, so the box stays where the pads first touch it (not turned), pressed on
    # one edge of each pad.
    box = solid(trimesh.creation.box([0.08, 0.06, 0.06]))
    c = close_jaws(box, tilted(8.0), WIDE)
    assert c.outcome == "held" and c.turned == 0.0 and c.iterations == 0
    assert all(p.area < 0.5 * 4e-4 for p in c.patches)
    # With less friction than the line needs (tan 14 deg = 0.25) it turns flat after all.
    c = close_jaws(solid(box.mesh, mu=0.2), tilted(8.0), WIDE)
    assert c.outcome == "settled" and np.degrees(c.turned) == pytest.approx(8.0, abs=0.05)


@pytest.mark.parametrize("deg", [5.0, 15.0])
def test_a_cylinder_gripped_off_its_cross_section_turns_square(deg):
    # A flat pad meets a cylinder whose axis is tilted out of the pad plane with one edge;
    # the two pads' edges lie 20 mm apart along the cylinder, 30 mm across it (outside the
    # friction cone, as for the box), so it turns until its axis lies in the pad planes:
    # by the tilt; the squeeze line then crosses the cylinder's axis at right angles.
    cyl = solid(trimesh.creation.cylinder(radius=0.015, height=0.1, sections=256))
    c = close_jaws(cyl, tilted(deg), ws.YUMI)
    assert c.outcome == "settled"
    # within 0.15 deg: the first touch is tested at closing.TOUCH_FORCE, where the pressed
    # strip along the cylinder is long enough for friction 0.1 deg short of square
    assert np.degrees(c.turned) == pytest.approx(deg, abs=0.15)
    p0, p1 = c.patches
    line = (p1.p - p0.p) / np.linalg.norm(p1.p - p0.p)
    # square to within 1 deg (the commanded line leaned by the tilt): the 0.1 deg left
    # shifts the pressure centres 0.2 mm along the cylinder, which friction holds
    assert angle_deg(line, [0, 0, 1]) == pytest.approx(90.0, abs=1.0)
    mid = 0.5 * (p0.p + p1.p)
    assert np.linalg.norm(mid[:2]) < 1e-4  # on the cylinder's axis


def test_a_sphere_does_not_turn():
    # Every normal of a sphere passes through its centre: the pads' pressures cannot turn it.
    ball = solid(trimesh.creation.icosphere(4, radius=0.015))
    rng = np.random.default_rng(0)
    for _ in range(8):
        g = ws.ParallelJawGrasp(0.004 * rng.standard_normal(3), rng.standard_normal(3))
        c = close_jaws(ball, g, ws.YUMI)
        assert c.ok and c.turned < np.radians(0.05)


def prism(lean_deg: float, mu: float = 0.5) -> GraspableObject:
    """A prism whose two side faces lean ``lean_deg`` from the planes x = const, narrowing
    towards +z (40 mm at the bottom, 20 mm tall, 40 mm long in y)."""
    t = np.tan(np.radians(lean_deg))
    pts = [
        [sx * w, y, z]
        for w, z in ((0.02, -0.01), (0.02 - 0.02 * t, 0.01))
        for sx in (-1, 1)
        for y in (-0.02, 0.02)
    ]
    return solid(trimesh.convex.convex_hull(np.array(pts)), mu=mu)


@pytest.mark.parametrize("lean", [30.0, 40.0])
def test_a_wedge_steeper_than_the_friction_angle_is_squeezed_out(lean):
    # Each pad pushes along its face's normal, tilted by the lean: a net force 2 F tan(lean)
    # towards the wide end that friction (2 mu F) cannot balance when tan(lean) > mu = 0.5,
    # at any mass (no gravity acts while the jaws close).
    g = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 1, 0])
    c = close_jaws(prism(lean), g, ws.YUMI)
    assert c.outcome == "squeezed_out" and not c.ok and c.patches is None
    assert np.linalg.norm(c.shift) > 0.01  # it slid out, towards the wide end (-z)
    assert (c.grasp.center - g.center)[2] > 0.01


@pytest.mark.parametrize("lean", [10.0, 20.0])
def test_friction_holds_a_wedge_flatter_than_the_friction_angle(lean):
    g = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 1, 0])
    c = close_jaws(prism(lean), g, ws.YUMI)
    assert c.outcome == "held" and c.ok
    # ... until the friction is below tan(lean)
    assert close_jaws(prism(lean, mu=0.8 * np.tan(np.radians(lean))), g, ws.YUMI).outcome == (
        "squeezed_out"
    )


def tee(bar_half_width: float) -> GraspableObject:
    """A 20 mm stem (z in [-30, 30] mm) under a bar 10 mm thick at z in [30, 40] mm,
    written as two touching boxes (not merged: the loader keeps them as written)."""
    stem = trimesh.creation.box([0.02, 0.02, 0.06])
    bar = trimesh.creation.box([2 * bar_half_width, 0.02, 0.01])
    bar.apply_translation([0, 0, 0.035])
    return solid(trimesh.boolean.union([stem, bar], engine="manifold"))


def test_a_finger_that_reaches_the_object_first_is_reported():
    # Top-down on the stem: each finger reaches 30 mm up from its pad's upper edge (z = 10
    # mm), into the bar's height. A bar of half width 17 mm lies between the open fingers
    # (at |x| >= 28 mm) but in the way of the closing ones (|x| in [13, 21] mm).
    g = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, -1])
    c = close_jaws(tee(0.017), g, ws.YUMI)
    assert c.outcome == "finger_collision" and not c.ok
    # A narrower bar (half width 12 mm) stays clear of the fingers.
    assert close_jaws(tee(0.012), g, ws.YUMI).ok
    # A wider one (half width 40 mm) is in the open fingers' way already.
    wide = close_jaws(tee(0.04), g, ws.YUMI)
    assert wide.outcome == "finger_collision" and "before the jaws close" in wide.reason


def test_the_palm_and_misses_and_overlaps():
    tall = solid(trimesh.creation.box([0.02, 0.02, 0.15]))
    # The palm's face is 40 mm behind the pad centres (YuMi: 10 mm + 30 mm of finger).
    top_down = [0, 0, -1]
    assert close_jaws(tall, ws.ParallelJawGrasp([0, 0, 0.04], [1, 0, 0], top_down), ws.YUMI).ok
    c = close_jaws(tall, ws.ParallelJawGrasp([0, 0, 0.0], [1, 0, 0], top_down), ws.YUMI)
    assert c.outcome == "palm_collision"
    # No surface between the pads; an object wider than the opening.
    beside = ws.ParallelJawGrasp([0, 0.05, 0], [1, 0, 0], top_down)
    assert close_jaws(tall, beside, ws.YUMI).outcome == "missed"
    big = solid(trimesh.creation.box([0.06, 0.06, 0.06]))
    assert close_jaws(big, ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0]), ws.YUMI).outcome == (
        "jaw_collision"
    )


def test_settling_off_keeps_the_commanded_pose():
    box = solid(trimesh.creation.box([0.03, 0.06, 0.06]))
    g = tilted(12.0)
    c = close_jaws(box, g, ws.YUMI, settle="none")
    assert c.outcome == "commanded" and c.ok and c.turned == 0.0
    # the same patches as the fixed-object construction
    fixed = ws.contact_patches(box, g, ws.YUMI, method="clip")
    for a, b in zip(c.patches, fixed, strict=True):
        assert a.force == b.force and a.depth == pytest.approx(b.depth)


def test_the_first_touch_limit():
    # The vanishing-force limit: where the turning box and cylinder stop moves by less
    # than 0.05 deg between 1e-4 and 1e-5 of the closing force.
    box = solid(trimesh.creation.box([0.03, 0.06, 0.06]))
    cyl = solid(trimesh.creation.cylinder(radius=0.015, height=0.1, sections=256))
    old = closing.TOUCH_FORCE
    try:
        turned = []
        for f in (1e-4, 1e-5):
            closing.TOUCH_FORCE = f
            turned.append([close_jaws(o, tilted(10.0), ws.YUMI).turned for o in (box, cyl)])
    finally:
        closing.TOUCH_FORCE = old
    assert np.degrees(np.ptp(np.array(turned), axis=0)).max() < 0.05


def test_gravity_stays_in_the_hand():
    box = solid(trimesh.creation.box([0.03, 0.06, 0.06]))
    g = tilted(20.0, about_approach=False)
    c = close_jaws(box, g, ws.YUMI)
    down = -g.approach  # gravity along the approach, in the commanded object frame
    moved = c.load_direction(down)
    # in the hand frame, before and after: the same vector
    np.testing.assert_allclose(
        c.commanded.rotation.T @ down, c.grasp.rotation.T @ moved, atol=1e-12
    )
    assert angle_deg(moved, down) == pytest.approx(20.0, abs=0.05)


def test_stiffness_and_wrench_are_the_energy_derivatives():
    # The pressure wrench is minus the gradient of the pads' energy and the stiffness its
    # Hessian (full contact; central differences, independent of the closed forms).
    box = solid(trimesh.creation.box([0.03, 0.06, 0.06]))
    g = ws.ParallelJawGrasp([0, 0.001, 0.002], [np.cos(0.002), 0, np.sin(0.002)], [0, 1, 0])
    st = states.pressed_state(box, g, ws.YUMI, 20.0, None)
    h = 1e-6
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        plus = states.pressed_state(box, states.moved(g, e), ws.YUMI, 20.0, None)
        minus = states.pressed_state(box, states.moved(g, -e), ws.YUMI, 20.0, None)
        grad = -(plus.energy - minus.energy) / (2 * h)
        assert grad == pytest.approx(st.wrench[k], abs=1e-6 * 20.0)
        column = -(plus.wrench - minus.wrench) / (2 * h)
        np.testing.assert_allclose(st.K[:, k], column, atol=0.02 * np.abs(st.K).max())


def test_friction_holds_agrees_with_the_cone_program():
    # The cheap answers of friction_holds (a separating direction; a feasible least-squares
    # friction) against the cone program alone, on patches of random tilted grasps of a
    # curved object and with random external wrenches: never a different verdict.
    duck = solid(trimesh.creation.capsule(height=0.03, radius=0.015))
    rng = np.random.default_rng(4)
    verdicts = []
    for _ in range(12):
        g = ws.ParallelJawGrasp(0.005 * rng.standard_normal(3), rng.standard_normal(3))
        try:
            patches = ws.contact_patches(duck, g, ws.YUMI, method="clip")
        except ws.NoContactError:
            continue
        for scale in (0.0, 0.5, 2.0):
            w = scale * rng.standard_normal(6) * [1, 1, 1, 0.01, 0.01, 0.01]
            fast = friction_holds(patches, 0.5, g.center, w)
            exact = friction_holds(patches, 0.5, g.center, w, quick=False)
            assert fast == exact
            verdicts.append(exact)
    assert any(verdicts) and not all(verdicts)  # both answers were reached


def test_friction_verdicts_of_many_states_are_each_states_own(monkeypatch):
    # pressed_holds_many (the closings' verdicts of a round, batched) against holds() on
    # each state alone (written apart: its own support test and cells), on pressed
    # states of random poses of a capsule and of a box at the first touch's vanishing
    # force and at the full force, each with two friction coefficients in one batch;
    # both verdicts, and the cell path, must be reached.
    shapes = [
        trimesh.creation.capsule(height=0.03, radius=0.015),
        trimesh.creation.box([0.04, 0.03, 0.05]).subdivide_to_size(0.01),
    ]
    rng = np.random.default_rng(2)
    pressed, mus = [], []
    for shape in shapes:
        o = solid(shape)
        for _ in range(30):
            axis = np.array([1.0, 0.0, 0.0]) + 0.35 * rng.standard_normal(3)
            g = ws.ParallelJawGrasp(0.004 * rng.standard_normal(3), axis)
            for force in (0.02, 20.0):
                try:
                    st = states.pressed_state(o, g, ws.YUMI, force, None)
                except ws.NoContactError:
                    continue
                pressed += [st.pressed, st.pressed]
                mus += [0.15, float(rng.uniform(0.5, 1.0))]
    seen = []  # the cell path's inputs (M, cap, w), in the order the states reach it
    real = friction.reweighted

    def recorded(M, cap, w):
        seen.append((M, cap, w))
        return real(M, cap, w)

    monkeypatch.setattr(friction, "reweighted", recorded)
    one = []
    for p, mu in zip(pressed, mus, strict=True):
        radius = float(np.max(np.linalg.norm(p.points - p.points.mean(axis=0), axis=1)))
        one.append(
            friction.holds(
                p.points, p.normals, p.forces, p.jaw, p.points[:, 1:], mu, None,
                length=max(0.5 * radius, 1e-6), scale=2.0 * p.force,
            )
        )  # fmt: skip
    alone, seen[:] = seen[:], []
    many = friction.pressed_holds_many(pressed, mus)
    assert many == one
    assert any(one) and not all(one) and 0 < len(alone) < len(pressed)
    assert len(seen) == len(alone)
    for a, b in zip(seen, alone, strict=True):  # the same cells, capacities and load
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x, y)
    # the cells of several states (two groups each, one coefficient per group, the
    # triangles in any order) are each state's own, to the bit and in the states' order
    some = pressed[::7]
    perm = [rng.permutation(len(p.forces)) for p in some]
    parts = [
        (p.points[i], p.normals[i], p.forces[i], p.jaw[i], p.points[i, 1:])
        for p, i in zip(some, perm, strict=True)
    ]
    own = [friction.cell_maps(*part, 0.3 + k) for k, part in enumerate(parts)]
    M, cap, of = friction.cell_maps(
        *(np.concatenate([part[c] for part in parts]) for c in (0, 1, 2)),
        np.concatenate([2 * k + part[3] for k, part in enumerate(parts)]),
        np.concatenate([part[4] for part in parts]),
        np.repeat(0.3 + np.arange(len(parts)), 2),
    )
    for k, p in enumerate(some):  # the triangles' order changes only the rounding
        M_k, cap_k, _ = friction.cell_maps(
            p.points, p.normals, p.forces, p.jaw, p.points[:, 1:], 0.3 + k
        )
        np.testing.assert_allclose(own[k][0], M_k, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(own[k][1], cap_k, rtol=1e-12)
    np.testing.assert_array_equal(M, np.hstack([a[0] for a in own]))
    np.testing.assert_array_equal(cap, np.concatenate([a[1] for a in own]))
    np.testing.assert_array_equal(
        of // 2, np.repeat(np.arange(len(own)), [len(a[1]) for a in own])
    )


def test_reweighted_certificates_are_sound_and_decide_near_the_boundary():
    # Random cell maps M (6 x 24) and capacities: a load balanced by a friction at 99.5 %
    # of every disc is inside the set by construction, and 1.01 times a support point of
    # the set (sum_c cap_c M_c M_c^T d / ||M_c^T d||) is outside it. The certificates
    # must never say otherwise, and the reweighting must decide both kinds (the
    # capacity-weighted least squares alone decides 129 of the first and 54 of the
    # second 200; measured).
    rng = np.random.default_rng(0)
    inside, outside = [], []
    for _ in range(200):
        M = rng.standard_normal((6, 24))
        cap = rng.uniform(0.5, 2.0, 12)
        angle = rng.uniform(0.0, 2.0 * np.pi, 12)
        u = (0.995 * cap)[:, None] * np.c_[np.cos(angle), np.sin(angle)]
        inside.append(friction.reweighted(M, cap, -M @ u.ravel()))
        proj = (rng.standard_normal(6) @ M).reshape(-1, 2)
        top = (cap[:, None] * proj / np.linalg.norm(proj, axis=1)[:, None]).ravel()
        outside.append(friction.reweighted(M, cap, -1.01 * (M @ top)))
    assert False not in inside and True not in outside
    assert inside.count(True) >= 195 and outside.count(False) >= 195


@pytest.mark.parametrize("force", [20.0, 0.02, 0.002])
def test_friction_holds_a_flat_pinch_up_to_its_limit_at_any_force(force):
    # Two flat square pads on a cube face pair carry a tangential load up to 2 mu F in any
    # direction of the pad plane (closed form: every triangle slides the same way, as the
    # cells' shared directions can). The cone program must say so at the vanishing force
    # of the first touch too (0.002-0.02 N: a squared-residual objective's gap tolerance
    # there read as a residual above 1e-4 of the load: it refused 16 of the 42 loads below
    # the limit at 0.02 and 0.002 N), and refuse a load 0.1 % above the limit.
    box = GraspableObject.from_mesh(trimesh.creation.box([0.04] * 3), mass=0.1, mu=0.5)
    g = ws.ParallelJawGrasp(np.zeros(3), [1.0, 0.0, 0.0], approach=[0.0, 0.0, 1.0])
    patches = ws.contact_patches(box, g, ws.YUMI, force=force, method="clip")
    limit = 0.5 * sum(p.force for p in patches)
    for angle in np.linspace(0.0, np.pi, 7):
        direction = np.array([0.0, np.sin(angle), np.cos(angle), 0.0, 0.0, 0.0])
        for s in (0.9, 0.99, 0.999):
            assert friction_holds(patches, 0.5, g.center, s * limit * direction, quick=False)
            assert friction_holds(patches, 0.5, g.center, s * limit * direction)
        assert not friction_holds(patches, 0.5, g.center, 1.001 * limit * direction, quick=False)
        assert not friction_holds(patches, 0.5, g.center, 1.001 * limit * direction)


# --------------------------------------------------------------- the examples


def test_the_cereal_box_grasp_holds_once_settled():
    # The dev set's cereal grasp 0 (numbers from its grasps.csv and JSON): a 75 x 22.5 x
    # 112.5 mm box, 0.25 kg, mu 0.5, the closing axis 20 deg off the face normal, 8 N per
    # jaw with the simulator's pads (k = 8 N / (0.4 mm x 400 mm^2)), gravity along the
    # approach plus the lift's 1.8 m/s^2. The simulator holds it (success, settled 20 deg).
    # At the commanded pose the pads press with their edges and the squeeze alone needs
    # more friction than there is; settled, they lie flat and hold 2.4 times the load.
    box = GraspableObject.from_mesh(
        trimesh.creation.box([0.075, 0.0225, 0.1125]), mass=0.25, mu=0.5
    )
    pads = ParallelJawGripper(
        pad_width=0.02, pad_height=0.02, pad_thickness=0.005, modulus=5e7 * 0.005,
        max_depth=0.0025, max_opening=0.1, max_force=8.0, finger_thickness=0.006,
        finger_length=0.06, palm_depth=0.01, palm_width=0.03,
    )  # fmt: skip
    approach = np.array([0.46232963, -0.06072803, 0.88462615])
    grasp = ws.ParallelJawGrasp(
        [-0.00595004, 1.93e-06, -0.01955407], [-0.26986102, 0.94069025, 0.20561342],
        approach, opening=0.04391861,
    )  # fmt: skip
    settled = ws.resists_gravity(box, grasp, pads, "6dfc", gravity=9.81 * approach,
                                 lift_accel=1.8, rng=0)  # fmt: skip
    assert settled.resists and settled.closing.outcome == "settled"
    assert np.degrees(settled.closing.turned) == pytest.approx(20.1, abs=0.5)  # simulated
    assert settled.margin.margin > 2.0
    fixed = ws.resists_gravity(box, grasp, pads, "6dfc", gravity=9.81 * approach,
                               lift_accel=1.8, rng=0, settle="none")  # fmt: skip
    assert not fixed.resists and fixed.margin.margin < 1e-6


def test_a_prism_steeper_than_the_friction_angle_fails_at_any_mass():
    for mass in (1e-6, 0.1):
        wedge = GraspableObject(prism(40.0).mesh, mass, np.zeros(3), 0.5)
        r = ws.resists_gravity(wedge, ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 1, 0]),
                               ws.YUMI, "6dfc")  # fmt: skip
        assert not r.resists and r.closing.outcome == "squeezed_out" and r.margin is None


def test_the_bracket_and_mug_examples():
    from wrenchspace.bundled import bundled

    # A 5 deg tilt on the bracket's plate: not even a micro-gram holds at the commanded
    # pose (the squeeze's own couple exceeds friction); the free bracket turns and holds.
    bracket = GraspableObject(bundled("bracket").mesh, 1e-6, bundled("bracket").com, 0.5)
    g = ws.ParallelJawGrasp([0.0326, 0.0103, 0.003], [0, -0.0872, 0.9962], [-1, 0, 0])
    assert ws.resists_gravity(bracket, g, ws.YUMI, "6dfc", rng=0).resists
    assert not ws.resists_gravity(bracket, g, ws.YUMI, "6dfc", rng=0, settle="none").resists
    # On the mug's wall, with the far wall beyond the inner jaw: jaw 1 closes from its own
    # side onto the inner surface.
    mug = bundled("mug")
    g = ws.ParallelJawGrasp([-0.0205, 0, 0.045], [1, 0, 0], [0, 0, -1])
    c = close_jaws(mug, g, ws.YUMI)
    assert c.ok and c.width < 0.006


def test_the_trust_region_step_is_the_best_step_within_the_radius():
    # Brute force: no random point of the ball does better on the quadratic model, for PSD
    # models with and without flat directions (and gradients along them).
    rng = np.random.default_rng(11)
    for _ in range(200):
        A = rng.standard_normal((6, 6))
        B = A @ A.T * rng.random()
        if rng.random() < 0.5:
            B[:, 0] = B[0, :] = 0.0
        g = rng.standard_normal(6)
        radius = abs(rng.standard_normal()) + 0.01
        x = descent.trust_step(B, g, radius)
        assert np.linalg.norm(x) <= radius * (1 + 1e-8)
        best = g @ x - 0.5 * x @ B @ x
        y = rng.standard_normal((50, 6))
        y *= (radius * rng.random(50) / np.linalg.norm(y, axis=1))[:, None]
        assert np.all(y @ g - 0.5 * np.einsum("ki,ij,kj->k", y, B, y) <= best + 1e-9)


def test_a_pad_that_slides_off_a_ridge_drops_onto_the_surface_beyond():
    # Geometry: a 24 mm block (x in [-12, 12] mm) with a ridge 10 mm tall on its -x face at
    # y in [8, 14] mm, partly under jaw 0's 20 mm pad (y in [-10, 10] mm). Jaw 0 first
    # touches the ridge's top at x = -22 mm, so the faces chosen to settle on (within the
    # pad's depth plus a margin of 5 mm of the touch) leave out the block's -x face at
    # x = -12 mm. Moving the hand 2.2 mm along -y (within the margin's half) takes the
    # ridge out from under the pad: the pad must then land on the block's face, exactly
    # as when all faces are searched (the brute-force answer).
    block = trimesh.creation.box([0.024, 0.06, 0.04])
    ridge = trimesh.creation.box([0.01, 0.006, 0.04])
    ridge.apply_translation([-0.017, 0.011, 0.0])
    obj = solid(trimesh.boolean.union([block, ridge], engine="manifold"))
    g = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
    gripper = ws.YUMI
    F = gripper.max_force
    first = states.pressed_state(obj, g, gripper, F, None)
    assert first.s0 == pytest.approx(-0.022) and first.s1 == pytest.approx(0.012)
    margin = 0.25 * gripper.pad_width
    surface = states.Surface(obj, g, gripper, margin, (first.s0, first.s1))
    moved = ws.ParallelJawGrasp([0, -0.0022, 0], [1, 0, 0], [0, 0, 1])
    jaws, body = states.closing_from(None, g, gripper)  # the open jaws
    assert jaws == (-0.025, 0.025) and body == gripper.jaw_thickness
    assert surface.covers(moved, 0.0) and not surface.misses(g, first.s0, first.s1, jaws, body)
    _, _, s0, s1 = pad_surface(obj, moved, gripper, surface.faces)
    assert s0 == pytest.approx(0.012) and surface.misses(moved, s0, s1, jaws, body)
    state = states.pressed_state(obj, moved, gripper, F, surface)
    truth = states.pressed_state(obj, moved, gripper, F, None)
    assert state.s0 == pytest.approx(-0.012) and state.s0 == pytest.approx(truth.s0)
    np.testing.assert_allclose(state.wrench, truth.wrench, atol=1e-9)
    assert state.energy == pytest.approx(truth.energy)


def test_where_the_jaws_close_from_in_a_batch_is_each_requests_own():
    # closing_from_many over open and settling requests against closing_from one by one,
    # and the closed form of a pure shift of the hand by t: every point of the box
    # between the touches moves by |t|, so the jaws close from |t| plus a body's
    # thickness beyond the touches, within the open faces (a 10 mm block, 50 mm open).
    block = solid(trimesh.creation.box([0.01, 0.04, 0.04]))
    g = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
    near = states.pressed_state(block, g, ws.YUMI, 20.0, None)
    t = np.array([0.0, 0.0012, -0.0005])
    shifted = ws.ParallelJawGrasp(t, [1, 0, 0], [0, 0, 1])
    far = ws.ParallelJawGrasp([0, 0.02, 0], [1, 0, 0], [0, 0, 1], opening=0.04)
    turned = states.moved(g, np.array([0.001, 0.0, 0.0, 0.02, -0.01, 0.03]))
    spun = states.moved(g, np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.05]))  # about the approach
    nears = [None, near, near, None, near, near, near]
    grasps = [g, shifted, turned, turned, g, far, spun]
    jaws, body = states.closing_from_many(nears, grasps, ws.YUMI)
    for k, (st, gk) in enumerate(zip(nears, grasps, strict=True)):
        assert (tuple(jaws[k]), body[k]) == states.closing_from(st, gk, ws.YUMI)
    thick, half = ws.YUMI.jaw_thickness, 0.5 * ws.YUMI.opening_for(g)
    back = np.linalg.norm(t) + thick
    np.testing.assert_allclose(jaws[1], [near.s0 - back, near.s1 + back], rtol=1e-12)
    np.testing.assert_allclose(jaws[4], [near.s0 - thick, near.s1 + thick], rtol=1e-12)
    np.testing.assert_allclose(jaws[[0, 3]], [[-half, half]] * 2)
    np.testing.assert_allclose(jaws[5], [-0.02, 0.02])  # the far grasp's own opening
    # a turn by 0.05 rad about the approach moves a corner at distance r from that axis
    # by 2 r sin(0.025); the farthest is at the wider touch and the pad's half width
    r = np.hypot(max(-near.s0, near.s1), 0.5 * ws.YUMI.pad_width)
    back = 2.0 * r * np.sin(0.025) + thick
    np.testing.assert_allclose(jaws[6], [near.s0 - back, near.s1 + back], rtol=1e-9)
    assert list(body) == [thick, 0.0, 0.0, thick, 0.0, 0.0, 0.0]


def test_a_far_wall_behind_a_closed_jaw_is_behind_it():
    # Geometry: a U channel, a 4 mm wall at x in [-2, 2] mm grasped square by 20 mm pads
    # opening 50 mm (jaw bodies 11 mm thick: the open jaw 0's body spans x in [-36, -25]
    # mm), and a far wall whose face is at x = -36.8 mm, just behind it. Turning the
    # object by 8 deg about the approach tilts the far wall's face over the 20 mm wide
    # footprint by 10 tan 8 deg = 1.4 mm, into where the open jaw's body was; but the jaw
    # has closed onto the near wall at x = -2 mm, so the far wall is behind it and the
    # pads press the near wall alone (the brute-force answer: the channel without the far
    # wall). From the open gripper the same pose is an overlap.
    near_wall = trimesh.creation.box([0.004, 0.06, 0.06])
    far_wall = trimesh.creation.box([0.004, 0.06, 0.06])
    far_wall.apply_translation([-0.0388, 0.0, 0.0])
    base = trimesh.creation.box([0.0428, 0.06, 0.006])
    base.apply_translation([-0.0184, 0.0, -0.033])
    channel = solid(trimesh.boolean.union([near_wall, far_wall, base], engine="manifold"))
    wall = solid(trimesh.boolean.union([near_wall, base], engine="manifold"))
    gripper, F = ws.YUMI, ws.YUMI.max_force
    g = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
    first = states.pressed_state(channel, g, gripper, F, None)
    assert (first.s0, first.s1) == pytest.approx((-0.002, 0.002))
    t = np.radians(8.0)
    turned = ws.ParallelJawGrasp([0, 0, 0], [np.cos(t), np.sin(t), 0], [0, 0, 1])
    with pytest.raises(JawCollisionError):
        states.pressed_state(channel, turned, gripper, F, None)
    state = states.pressed_state(channel, turned, gripper, F, None, first)
    truth = states.pressed_state(wall, turned, gripper, F, None, first)
    assert state.s0 == pytest.approx(truth.s0) and state.s1 == pytest.approx(truth.s1)
    np.testing.assert_allclose(state.wrench, truth.wrench, atol=1e-9)


def test_closing_several_grasps_together_gives_each_its_own_answer():
    # close_jaws_many steps the closings in lockstep and computes each round's pressed
    # states in one batch; each grasp must get exactly what close_jaws gives it alone
    # (independent value: the one-grasp run), whatever the other grasps do. Perturbed
    # copies of sampled mug grasps settle, slide out or hit a finger, so the batch shrinks
    # as closings end at different rounds.
    from wrenchspace.bundled import bundled
    from wrenchspace.closing import close_jaws_many
    from wrenchspace.robust import Uncertainty, perturbed_samples
    from wrenchspace.sampling import antipodal_grasps

    mug = bundled("mug")
    grasps, mus = [], []
    for g in antipodal_grasps(mug, ws.YUMI, 3, rng=0):
        for s in perturbed_samples(mug, g, Uncertainty(sigma_r=0.003, sigma_mu=0.1), 4, 1):
            grasps.append(s.grasp)
            mus.append(s.mu)
    together = close_jaws_many(mug, grasps, ws.YUMI, mu=mus)
    alone = [close_jaws(mug, g, ws.YUMI, mu=m) for g, m in zip(grasps, mus, strict=True)]
    assert len({c.outcome for c in alone}) > 1 and len({c.iterations for c in alone}) > 2
    for a, b in zip(alone, together, strict=True):
        assert (a.outcome, a.iterations, a.reason) == (b.outcome, b.iterations, b.reason)
        assert a.states == b.states
        assert np.array_equal(a.grasp.rotation, b.grasp.rotation)
        assert np.array_equal(a.grasp.center, b.grasp.center)
        if a.ok:
            assert all(
                np.array_equal(p.triangles, q.triangles) and np.array_equal(p.forces, q.forces)
                for p, q in zip(a.patches, b.patches, strict=True)
            )
    with pytest.raises(ws.InvalidInputError, match="mu: expected one per grasp"):
        close_jaws_many(mug, grasps[:2], ws.YUMI, mu=[0.5])


def test_the_bounds_prefilters_change_no_closing(monkeypatch):
    # A round's states clip, and check for faces coming into reach, only the faces whose
    # bounds, kept in their surface's frame and widened by the motion since, can reach
    # the pads (closing.states.widened). Brute force: with the bounds made infinite every face
    # goes through the exact clip and check, and the mug's closings (which turn by tens
    # of degrees and choose their faces again) must come out exactly the same.
    from wrenchspace.bundled import bundled
    from wrenchspace.sampling import antipodal_grasps

    mug = bundled("mug")
    grasps = antipodal_grasps(mug, ws.YUMI, 8, rng=2)
    fast = closing.close_jaws_many(mug, grasps, ws.YUMI)

    def everything(surfaces, grasps, of, lo, hi, radius):
        return np.full_like(lo, -np.inf), np.full_like(hi, np.inf)

    monkeypatch.setattr(states, "widened", everything)
    slow = closing.close_jaws_many(mug, grasps, ws.YUMI)
    for a, b in zip(fast, slow, strict=True):
        assert (a.outcome, a.iterations) == (b.outcome, b.iterations)
        assert np.array_equal(a.grasp.center, b.grasp.center)
        assert np.array_equal(a.grasp.rotation, b.grasp.rotation)
    assert max(c.turned for c in fast if c.ok) > np.radians(10.0)


def test_widened_bounds_hold_the_faces_after_any_motion():
    # closing.states.widened: a face's bounds in the frame its surface was chosen in, widened
    # by theta |l| + |dc|, must contain its bounds in the frame of the moved hand
    # (computed here directly), for turns and shifts of any size.
    from wrenchspace.bundled import bundled
    from wrenchspace.geometry import corner_bounds, so3_exp

    obj = bundled("bracket")
    g = ws.ParallelJawGrasp([0.03, 0.01, 0.003], [0, 0, 1], [-1, 0, 0])
    surface = states.Surface(obj, g, ws.YUMI, 0.01)
    corners = obj.triangles[surface.faces]
    rng = np.random.default_rng(6)
    for scale in (1e-4, 1e-2, 0.3):
        R = so3_exp(scale * rng.normal(size=3)) @ g.rotation
        moved = ws.ParallelJawGrasp._of_rotation(
            R, g.center + scale * 0.01 * rng.normal(size=3), None
        )
        of = np.zeros(len(surface.faces), dtype=int)
        lo, hi = states.widened(
            [surface], [moved], of, surface.face_lo, surface.face_hi, surface.face_radius
        )
        true_lo, true_hi = corner_bounds((corners - moved.center) @ moved.rotation)
        assert np.all(lo <= true_lo) and np.all(true_hi <= hi)


def test_a_closing_counts_its_pressed_states():
    # A cube pinched square is held where the pads first touch it: one state at the
    # vanishing first-touch force, one pressed to the full force (module docstring, steps
    # 1-2); at the commanded pose (settle="none") the one full-force state. A tilted pinch
    # settles: the descent's states come on top.
    cube = GraspableObject.from_mesh(trimesh.creation.box([0.04] * 3), mass=0.1, mu=0.5)
    square = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
    held = close_jaws(cube, square, ws.YUMI)
    assert held.outcome == "held" and held.states == 2 and held.to_dict()["states"] == 2
    assert close_jaws(cube, square, ws.YUMI, settle="none").states == 1
    tilted = ws.ParallelJawGrasp([0, 0, 0], [np.cos(0.2), np.sin(0.2), 0], [0, 0, 1])
    settled = close_jaws(cube, tilted, ws.YUMI)
    assert settled.outcome == "settled" and settled.states > 2 + settled.iterations


def test_turn_angles_of_stacks_match_the_scalar_form():
    # widened's turn angles, computed for all surfaces at once, against turn_angle one by
    # one and against the rotation vectors' norms (scipy), small and large turns alike.
    from scipy.spatial.transform import Rotation

    from wrenchspace.closing.states import turn_angle, turn_angles

    rng = np.random.default_rng(4)
    Ra = Rotation.random(50, random_state=5).as_matrix()
    vec = rng.normal(size=(50, 3))
    vec *= np.concatenate([np.full(25, 1e-7), np.linspace(0.01, 3.1, 25)])[
        :, None
    ] / np.linalg.norm(vec, axis=1, keepdims=True)
    Rb = Ra @ Rotation.from_rotvec(vec).as_matrix()
    got = turn_angles(Ra, Rb)
    np.testing.assert_allclose(
        got, [turn_angle(a, b) for a, b in zip(Ra, Rb, strict=True)], rtol=1e-9, atol=1e-15
    )
    np.testing.assert_allclose(got, np.linalg.norm(vec, axis=1), rtol=1e-7, atol=1e-14)


def test_to_hand_is_each_rows_own_product():
    # to_hand, column by column: d @ R per row (against numpy's matmul of each row alone),
    # and each row's bits are those of the row alone (batch-independence, on which the
    # batched closings' sameness rests), for triangles (v = 3) and normals (v = 1).
    from scipy.spatial.transform import Rotation

    from wrenchspace.closing.states import to_hand

    rng = np.random.default_rng(6)
    R = Rotation.random(40, random_state=7).as_matrix()
    for v in (3, 1):
        d = rng.normal(size=(40, v, 3)) * 0.05
        got = to_hand(d, R)
        assert got.shape == (40, v, 3) and got.flags.c_contiguous
        np.testing.assert_allclose(got, np.stack([d[i] @ R[i] for i in range(40)]), atol=1e-17)
        for i in (0, 17, 39):
            assert np.array_equal(got[i], to_hand(d[i : i + 1], R[i : i + 1])[0])
        # the elementwise order (d0 R0j + d1 R1j) + d2 R2j, written out per element
        j = rng.integers(3)
        expect = (d[:, :, 0] * R[:, 0, j][:, None] + d[:, :, 1] * R[:, 1, j][:, None]) + d[
            :, :, 2
        ] * R[:, 2, j][:, None]
        assert np.array_equal(got[:, :, j], expect)
