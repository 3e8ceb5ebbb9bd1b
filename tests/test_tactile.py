"""Tactile success prediction (Krug et al. 2016): eq. 5 and 6, plane fitting, q* scaling and
closed forms, discretisation convergence, the snapshot format and the command."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import trimesh

import wrenchspace as ws
from wrenchspace import cli
from wrenchspace.io.tactile import parse_snapshot, snapshot_to_dict
from wrenchspace.quality import task_scale
from wrenchspace.solvers import solve_lp
from wrenchspace.tactile import (
    PadReading,
    TactilePad,
    TactileSnapshot,
    estimate_contact,
    evaluate_predictions,
    example_snapshot,
    fit_plane,
    gravity_tasks,
    max_normal_force,
    predict_tactile,
    synthetic_snapshot,
)


def test_g_star_is_the_lp_of_eq_5(rng):
    for _ in range(20):
        J = rng.normal(size=(3, 4))
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        tau = rng.uniform(0.5, 2.0, 4)
        a = J.T @ n
        # max g s.t. -tau <= a g <= tau, g >= 0, by HiGHS (written differently).
        A = np.concatenate([a, -a])[:, None]
        sol = solve_lp(
            np.array([-1.0]), A_ub=A, b_ub=np.concatenate([tau, tau]), bounds=[(0, None)]
        )
        assert max_normal_force(J, n, tau) == pytest.approx(sol.x[0], rel=1e-9)
    with pytest.raises(ws.InvalidInputError, match="no joint"):
        max_normal_force(np.zeros((3, 2)), [0, 0, 1], [1, 1])


def test_eq_6_on_a_uniform_disc_tends_to_two_thirds():
    # tau* = mu g* / a * sum g_k ||c_k - p||: for uniform readings on a disc of radius a
    # the mean distance is 2a/3, so tau* -> 2/3 mu g* a as the grid is refined.
    mu, a = 0.5, 0.01
    errors = []
    for pitch in (0.002, 0.001, 0.0005):
        n = int(2 * a / pitch) + 3
        pad = TactilePad("disc", n, n, (pitch, pitch))
        P, _ = pad.local_taxels()
        readings = (np.linalg.norm(P[:, :2], axis=1) <= a).astype(float).reshape(n, n)
        r = PadReading(pad, np.eye(3), np.zeros(3), readings, np.array([[0.0], [0.0], [0.1]]),
                       np.array([1.0]))  # fmt: skip
        c = estimate_contact(r, mu)
        assert c.g_star == pytest.approx(10.0)  # 1 N m at 0.1 m
        errors.append(abs(c.tau_star / (2 / 3 * mu * c.g_star * a) - 1))
    assert errors[-1] < 0.01 and errors[0] > errors[-1]


def test_plane_fit_recovers_a_noisy_plane(rng):
    n_true = np.array([0.2, -0.3, 0.93])
    n_true /= np.linalg.norm(n_true)
    e1 = np.cross(n_true, [1, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n_true, e1)
    uv = rng.uniform(-0.01, 0.01, (60, 2))
    pts = uv[:, :1] * e1 + uv[:, 1:] * e2 + rng.normal(scale=1e-4, size=(60, 1)) * n_true
    _, n, _ = fit_plane(pts, n_true + 0.5 * e1)  # the outward hint only orients it
    assert np.degrees(np.arccos(n @ n_true)) < 1.0
    _, n_flip, _ = fit_plane(pts, -n_true)
    np.testing.assert_allclose(n_flip, -n, atol=1e-12)


def _three_fingers(mass=0.5, mu=0.5, torque=1.6, press=0.0005):
    cyl = ws.GraspableObject.from_mesh(trimesh.creation.cylinder(0.03, 0.15, sections=128),
                                       mass=mass, mu=mu)  # fmt: skip
    pads = []
    for k in range(3):
        a = 2 * np.pi * k / 3
        facing = -np.array([np.cos(a), np.sin(a), 0.0])
        x = np.array([0.0, 0.0, 1.0])
        R = np.column_stack([x, np.cross(facing, x), facing])
        pads.append((TactilePad(f"f{k}", 13, 6), R, -facing * (0.03 - press)))
    return synthetic_snapshot(cyl, pads, torque_limits=[np.array([torque])] * 3)


def test_symmetric_three_finger_grasp_closed_form():
    # Three contacts 120 degrees apart, each pushing g* = 1.6 N m / 0.05 m = 32 N: friction
    # can carry 3 mu g* upwards, so without the COM circle q* = 3 mu g* / (m g) exactly.
    s = _three_fingers()
    q0 = predict_tactile(s, sigma=0.0, task_wrenches=0).q
    assert q0 == pytest.approx(3 * 0.5 * 32.0 / (0.5 * 9.81), rel=1e-9)
    heavy = TactileSnapshot(s.pads, 1.2 * 3 * 0.5 * 32.0 / 9.81, s.com, s.mu)
    light = TactileSnapshot(s.pads, 0.8 * 3 * 0.5 * 32.0 / 9.81, s.com, s.mu)
    assert predict_tactile(heavy).q < 1 < predict_tactile(light).q


def test_fixed_force_q_of_a_pinch_drops_to_zero_under_a_tilt_and_release_holds():
    # Two opposed pads at equal g*: their full normal forces cancel, so with every contact
    # at its g* (eq. 8 as published) no axial load can be balanced, and gravity tilted
    # 2.9 degrees towards the pinch axis gives q* = 0; letting one pad push less (release)
    # balances it, and q* stays near the untilted value.
    cyl = ws.GraspableObject.from_mesh(trimesh.creation.cylinder(0.03, 0.15, sections=128),
                                       mass=0.5, mu=0.5)  # fmt: skip
    pads = []
    for k, facing in enumerate(([-1.0, 0, 0], [1.0, 0, 0])):
        facing = np.array(facing)
        x = np.array([0.0, 0.0, 1.0])
        R = np.column_stack([x, np.cross(facing, x), facing])
        pads.append((TactilePad(f"f{k}", 13, 6), R, -facing * (0.03 - 0.0005)))
    s = synthetic_snapshot(cyl, pads, torque_limits=[np.array([1.6])] * 2)
    t = np.radians(2.9)
    tilted = TactileSnapshot(
        s.pads, s.mass, s.com, s.mu, 9.81 * np.array([np.sin(t), 0, -np.cos(t)])
    )
    upright = predict_tactile(s)
    fixed, released = predict_tactile(tilted), predict_tactile(tilted, release=True)
    assert upright.q > 1 and fixed.q == 0.0 and fixed.form == "fixed force"
    assert released.form == "released" and 0.9 * upright.q < released.q <= upright.q * 1.01


def test_a_single_row_on_a_curved_pad_takes_the_pads_normal():
    # One active row along the curved direction of a pad of radius 10 mm is an arc in
    # space: its best plane is the plane of the arc, at right angles to the pad. The
    # normal must be the pad's there (+z by symmetry of the row), and g* the torque
    # limit over the lever along it: 1.1 N m / 0.04 m = 27.5 N.
    from wrenchspace.tactile import PadReading, estimate_contact

    pad = TactilePad("curved", 5, 9, radius=0.01)
    readings = np.zeros((5, 9))
    readings[2, 1:8] = 1.0  # the middle row, along x (the bending direction)
    J = np.array([[0.0], [0.0], [0.04]])  # a joint whose torque is 0.04 m x f_z
    r = PadReading(pad, np.eye(3), np.zeros(3), readings, J, np.array([1.1]))
    e = estimate_contact(r, 0.5)
    assert e.normal_from == "pad"
    np.testing.assert_allclose(e.normal, [0, 0, 1], atol=1e-12)
    assert e.g_star == pytest.approx(1.1 / 0.04)
    readings[1:4, 3:6] = 1.0  # a 3 x 3 patch spans a plane: fitted
    assert estimate_contact(r, 0.5).normal_from == "fit"


def test_g_star_with_the_jacobian_at_the_contact():
    # A two-joint planar finger (axes along z at the origin and at x = 0.05 m), its distal
    # pad along x from 0.06 to 0.1 m pressing along -y. The normal force's lever about joint
    # k is the distance along x from joint k to the contact, so g* = min_k tau_k / (x - o_k)
    # changes along the pad, where a fixed Jacobian (taken at the pad's centre) does not.
    from wrenchspace.tactile import PadReading, estimate_contact

    pad = TactilePad("distal", 3, 12, pitch=(0.0034, 0.0034))
    R = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])  # pad x along x, facing -y
    centre = np.array([0.08, 0.0, 0.0])
    joints = np.array([[0, 0, 1.0, 0, 0, 0], [0, 0, 1.0, 0.05, 0, 0]])
    tau = np.array([1.6, 1.1])
    fixed_J = np.cross(joints[:, :3], centre - joints[:, 3:]).T
    got = {}
    for cols in (slice(0, 3), slice(4, 8), slice(9, 12)):  # the pad's near end, middle, far end
        g = np.zeros((3, 12))
        g[:, cols] = 1.0
        at = estimate_contact(PadReading(pad, R, centre, g, None, tau, joints), 0.5)
        x = at.center[0]
        expected = min(tau[0] / x, tau[1] / (x - 0.05))
        assert at.g_star == pytest.approx(expected, rel=1e-9)
        fixed = estimate_contact(PadReading(pad, R, centre, g, fixed_J, tau), 0.5)
        assert fixed.g_star == pytest.approx(min(1.6 / 0.08, 1.1 / 0.03), rel=1e-9)
        got[cols.start] = at.g_star
    assert got[0] > got[4] > got[9]  # the nearer the joints, the stronger
    # the snapshot file carries the joints (axis and position), and reads them back
    snap = TactileSnapshot([PadReading(pad, R, centre, g, None, tau, joints)], 0.3,
                           np.zeros(3), 0.5)  # fmt: skip
    data = snapshot_to_dict(snap)
    assert data["pads"][0]["joints"][1] == {"axis": [0, 0, 1.0], "position": [0.05, 0, 0]}
    back = parse_snapshot(json.loads(json.dumps(data)))
    np.testing.assert_array_equal(back.pads[0].joints, joints)
    data["pads"][0]["jacobian"] = fixed_J.tolist()
    with pytest.raises(ws.InvalidInputError, match=r"pads\[0\]: jacobian/joints"):
        parse_snapshot(data)
    with pytest.raises(ws.InvalidInputError, match="jacobian/joints"):
        PadReading(pad, R, centre, np.zeros((3, 12)), fixed_J, tau, joints)


def test_a_noise_floor_is_cut_by_the_activity_threshold():
    # 0.2 % of the peak on every silent taxel makes them all active and widens each
    # contact (its taxels span the whole pad, tau* grows): with the weight 20 mm off the
    # COM, where the torsion limits q*, q* rises by 22 %; a threshold at 1 % of each
    # pad's peak gives back the clean q* exactly.
    s = _three_fingers()
    peak = max(float(np.max(p.readings)) for p in s.pads)
    noisy = TactileSnapshot(
        [replace(p, readings=np.where(p.readings > 0, p.readings, 0.002 * peak)) for p in s.pads],
        s.mass, s.com, s.mu,
    )  # fmt: skip
    clean = predict_tactile(s, sigma=0.02).q
    assert predict_tactile(noisy, sigma=0.02).q > 1.2 * clean
    assert predict_tactile(noisy, sigma=0.02, fraction=0.01).q == pytest.approx(clean, rel=1e-12)
    cut = predict_tactile(noisy, sigma=0.02, threshold=0.005 * peak).q
    assert cut == pytest.approx(clean, rel=1e-12)


def test_q_scales_with_mass_and_normal_force():
    s = _three_fingers()
    q = predict_tactile(s).q
    assert predict_tactile(s, mass=2 * s.mass).q == pytest.approx(q / 2, rel=1e-9)
    stronger = _three_fingers(torque=3.2)  # g* doubles
    assert predict_tactile(stronger).q == pytest.approx(2 * q, rel=1e-6)


def test_q_converges_with_the_ellipsoid_samples():
    # Tilt gravity so that the load does not line up with an ellipsoid vertex.
    s = _three_fingers()
    tilted = TactileSnapshot(s.pads, s.mass, s.com, s.mu, np.array([0.3, 0.7, -9.7]))
    qs = {k: predict_tactile(tilted, samples=k).q for k in (6, 8, 14, 26, 50, 98)}
    ref = qs[98]
    assert abs(qs[14] / ref - 1) < 0.035  # within 1 - cos(pi / 12) of the converged value
    errs = [abs(qs[k] / ref - 1) for k in (6, 8, 14, 26)]
    assert errs[0] >= errs[-1] and errs[-1] < 0.01


def test_per_task_and_joint_lps_agree(rng):
    s = _three_fingers()
    g = predict_tactile(s).grasp
    for _ in range(3):
        tasks = gravity_tasks(rng.uniform(0.2, 2.0), s.com, rng.normal(size=3), 0.01, 8)
        a = task_scale(g, tasks, method="per-task")
        b = task_scale(g, tasks, method="joint")
        assert a.q == pytest.approx(b.q, rel=1e-7)


def test_gravity_tasks_lie_on_the_circle():
    t = gravity_tasks(1.0, [0, 0, 0.1], [0, 0, -9.81], sigma=0.01, count=8)
    assert t.shape == (9, 6)
    np.testing.assert_allclose(t[:, :3], [[0, 0, 9.81]] * 9)
    np.testing.assert_allclose(np.linalg.norm(t[1:, 3:], axis=1), 9.81 * 0.01)
    np.testing.assert_allclose(t[0, 3:], 0.0, atol=1e-15)


@pytest.mark.parametrize("samples", [6, 14, 26])
def test_the_reported_linearisation_error_is_the_bicone_worst_shortfall(samples):
    # In the coordinates (f_x / (mu g*), f_y / (mu g*), tau_z / tau*) the ellipsoid of eq. 1
    # is the unit ball; the discretisation's hull (Qhull) comes nearest the origin at its
    # closest facet, which is where it falls furthest short of the ball (14 vertices: 0.305,
    # where the rim polygon's 1 - cos(pi/12) = 0.034 would understate it nine times).
    from scipy.spatial import ConvexHull

    from wrenchspace.contacts.tactile import TactileContact, ellipsoid_vertices

    mu, g, tau = 0.5, 20.0, 0.03
    v = ellipsoid_vertices(mu, g, tau, samples)
    unit = np.column_stack([v[:, 0] / (mu * g), v[:, 1] / (mu * g), v[:, 3] / tau])
    nearest = float(np.min(-ConvexHull(unit).equations[:, -1]))
    c = TactileContact(mu, g, tau, np.zeros((1, 2)), samples)
    assert c.wrench_set().error == pytest.approx(1.0 - nearest, rel=1e-9)
    if samples == 14:
        assert c.wrench_set().error == pytest.approx(0.305, abs=5e-4)


def test_evaluation_rates():
    q = np.array([0.5, 0.8, 1.2, 1.5, 2.0, 0.9, 1.1])
    y = np.array([0, 0, 1, 1, 1, 1, 0])
    e = evaluate_predictions(q, y)
    assert e["accuracy"] == pytest.approx(5 / 7)  # wrong: the 0.9 success, the 1.1 failure
    assert e["tpr"] == pytest.approx(3 / 4) and e["tnr"] == pytest.approx(2 / 3)
    # by hand: 11 of the 12 (success, failure) pairs are ordered right (only 0.9 < 1.1)
    assert e["roc_auc"] == pytest.approx(11 / 12)
    # no false positive at q* >= 1.2, where 3 of the 4 successes are caught: the paper's
    # success rate TPR / (TPR + FPR) is 1, the TPR 0.75, the accuracy there 6/7
    assert e["threshold_at_fpr"] == pytest.approx(1.2) and e["fpr_at_fpr"] == 0.0
    assert e["success_rate_at_fpr"] == 1.0 and e["tpr_at_fpr"] == pytest.approx(0.75)
    assert e["tnr_at_fpr"] == 1.0 and e["accuracy_at_fpr"] == pytest.approx(6 / 7)
    # 20 failures, 10 successes, one failure above them all: at 5 % false positives
    # (1 of 20) every success is caught, TPR 1 and success rate 1 / (1 + 0.05) = 0.952
    q = np.r_[np.linspace(0.1, 0.9, 19), 3.0, np.linspace(1.1, 2.0, 10)]
    y = np.r_[np.zeros(20), np.ones(10)]
    e = evaluate_predictions(q, y)
    assert e["fpr_at_fpr"] == pytest.approx(0.05) and e["tpr_at_fpr"] == 1.0
    assert e["success_rate_at_fpr"] == pytest.approx(1 / 1.05)


def test_snapshot_json_roundtrip_and_errors(tmp_path):
    s = example_snapshot()
    d = snapshot_to_dict(s)
    back = parse_snapshot(json.loads(json.dumps(d)))
    assert predict_tactile(back).q == pytest.approx(predict_tactile(s).q, rel=1e-12)
    bad = json.loads(json.dumps(d))
    bad["pads"][0]["readings"] = [[1.0]]
    with pytest.raises(ws.InvalidInputError, match=r"pads\[0\]: readings: expected 13 x 6"):
        parse_snapshot(bad, "s.json")
    bad = json.loads(json.dumps(d))
    del bad["mass"]
    with pytest.raises(ws.InvalidInputError, match="missing field 'mass'"):
        parse_snapshot(bad)


def test_tactile_cli(tmp_path, capsys):
    path = tmp_path / "snap.json"
    code = cli.main(["tactile", "--example", "--write-example", str(path), "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["snapshots"][0]["q"] > 1
    data = json.loads(path.read_text())
    data["label"] = 1
    (tmp_path / "a.json").write_text(json.dumps(data))
    data["label"], data["mass"] = 0, 50.0
    (tmp_path / "b.json").write_text(json.dumps(data))
    code = cli.main(["tactile", str(tmp_path / "a.json"), str(tmp_path / "b.json"),
                     "--plot", str(tmp_path / "t.png")])  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0 and "accuracy 1.000" in out and (tmp_path / "t.png").is_file()
    assert "(fixed force)" in out and "success rate 1.00 (TPR / (TPR + FPR)" in out
    code = cli.main(["tactile", "--example", "--release", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["settings"]["form"] == d["snapshots"][0]["form"] == "released"
    code = cli.main(["tactile", "--example", "--active-fraction", "0.5", "--json"])
    d = json.loads(capsys.readouterr().out)
    full = cli.main(["tactile", "--example", "--json"]), json.loads(capsys.readouterr().out)
    fewer = [c["active_taxels"] for c in d["snapshots"][0]["contacts"]]
    every = [c["active_taxels"] for c in full[1]["snapshots"][0]["contacts"]]
    assert code == 0 and all(a < b for a, b in zip(fewer, every, strict=True))
    assert cli.main(["tactile", "--example", "--active-above", "-1"]) == 2
    assert "--active-above: must be >= 0" in capsys.readouterr().err
    code = cli.main(["tactile", str(tmp_path / "missing.json")])
    assert code == 2 and "no such file" in capsys.readouterr().err


def test_a_study_over_labelled_snapshots(tmp_path):
    # The dataset-level evaluations agree with the per-snapshot ones written differently:
    # Table II's centre cell and Fig. 12 at the default sigma are the plain prediction's
    # rates (evaluate_predictions), Fig. 8 at 14 vertices is the mean q*, and the objects'
    # grasps add up.
    from wrenchspace.io.tactile import read_snapshot
    from wrenchspace.tactile_study import study, write_examples

    snaps = [read_snapshot(p) for p in write_examples(tmp_path, n=10, seed=3)]
    assert len(snaps) == 10 and {s.object for s in snaps} == {"bottle", "vase"}
    labels = np.array([s.label for s in snaps])
    assert 0 < labels.sum() < 10  # both outcomes in the set
    r = study(snaps, samples=(6, 14), sigmas=(0.0, 0.02 / 3))
    q = np.array([predict_tactile(s).q for s in snaps])
    e = evaluate_predictions(q, labels)
    for got in (r["overall"], r["table2"][1][1], {k: v[1] for k, v in r["sigma"].items()}):
        assert got["accuracy"] == pytest.approx(e["accuracy"])
        assert got["tpr"] == pytest.approx(e["tpr"]) and got["tnr"] == pytest.approx(e["tnr"])
    assert r["samples"]["mean"][1] == pytest.approx(q.mean())
    assert sum(o["n"] for o in r["objects"].values()) == 10
    # a heavier object can only lower the rate of predicted successes
    heavier = [sum(c["tpr"] * r["successes"] for c in row) for row in r["table2"]]
    assert heavier[0] >= heavier[1] >= heavier[2]
    with pytest.raises(ws.InvalidInputError, match="two labelled snapshots"):
        study(snaps[:1])


def test_the_readme_tactile_commands_run_as_written(readme):
    study = readme.output("wrenchspace tactile labelled/*.json --study")
    assert "Table II" in study and (readme.folder / "study.png").is_file()
