"""Prehension analysis (Singh & Ambike 2015): PWAs, bases, frames, caliber and intensity."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from wrenchspace.errors import InvalidInputError
from wrenchspace.prehension import (
    PWA,
    Digit,
    Layout,
    Surface,
    Trial,
    analyse_trial,
    compare_conditions,
    grasp_matrices,
    in_friction_cone,
    indices,
    point_of_wrench_application,
)


def test_flat_pwa_is_the_centre_of_pressure(rng):
    h = 0.004
    r = np.column_stack([rng.uniform(-0.01, 0.01, (20, 2)), np.full(20, h)])
    f = np.column_stack([rng.normal(size=(20, 2)), -rng.uniform(1, 5, 20)])  # pushes
    mz = rng.normal(scale=0.01, size=20)
    q = np.cross(r, f) + mz[:, None] * [0, 0, 1.0]
    w = point_of_wrench_application(f, q, Surface("flat", h))
    # Centre of pressure of a force plate at height h (Zatsiorsky 2002), written out.
    cop_x = (h * f[:, 0] - q[:, 1]) / f[:, 2]
    cop_y = (q[:, 0] + h * f[:, 1]) / f[:, 2]
    np.testing.assert_allclose(w.point[:, :2], np.column_stack([cop_x, cop_y]), atol=1e-15)
    np.testing.assert_allclose(w.point, r, atol=1e-15)
    np.testing.assert_allclose(-w.wrench[:, 3], mz, atol=1e-14)  # z into the sensor
    assert w.ok.all() and np.all(w.wrench[:, 2] > 0)
    # the same readings with the force reversed would have the digit pull on the sensor
    assert not point_of_wrench_application(-f, -q, Surface("flat", h)).ok.any()


@pytest.mark.parametrize("kind", ["sphere", "cylinder"])
def test_curved_surface_reading_is_inverted(kind, rng):
    surf = Surface(kind, 0.003, 0.015)
    a = rng.uniform(-0.4, 0.4, 10)
    b = rng.uniform(-0.4, 0.4, 10) if kind == "sphere" else np.zeros(10)
    n = np.column_stack([np.sin(a) * np.cos(b), np.sin(b), np.cos(a) * np.cos(b)])
    P = np.array([0, 0, 0.003 - 0.015]) + 0.015 * n
    if kind == "cylinder":
        P[:, 1] = rng.uniform(-0.005, 0.005, 10)
    f = -n * rng.uniform(2, 4, (10, 1)) + rng.normal(scale=0.3, size=(10, 3))
    mz = rng.normal(scale=0.005, size=10)
    q = np.cross(P, f) + mz[:, None] * n
    w = point_of_wrench_application(f, q, surf)
    assert w.ok.all()
    np.testing.assert_allclose(w.point, P, atol=1e-8)
    np.testing.assert_allclose(-w.wrench[:, 3], mz, atol=1e-9)


@pytest.mark.parametrize("kind", ["sphere", "cylinder"])
def test_curved_pwa_never_reports_the_back_side_solution(kind):
    # The line of a force crosses a curved surface twice; at the second point the digit
    # would pull. 4,000 readings made from known pushing PWAs with large tangential
    # forces: every PWA reported ok is the true one and pushes; the few the solver cannot
    # bring back to the front are reported as failures, not as answers (the previous
    # Gauss-Newton alone gave 2.3 % wrong ones here, reported ok).
    from wrenchspace.prehension.contact import _surface_point

    rng = np.random.default_rng(0)
    surf = Surface(kind, offset=0.01, radius=0.02, extent=0.02)
    n = 4000
    P, N = _surface_point(surf, rng.uniform(-0.012, 0.012, (n, 2)))
    t = rng.normal(size=(n, 3))
    t -= np.sum(t * N, axis=1, keepdims=True) * N
    f = -N * rng.uniform(1, 10, (n, 1)) + 3.0 * t
    q = np.cross(P, f) + rng.normal(scale=0.01, size=(n, 1)) * N
    w = point_of_wrench_application(f, q, surf)
    assert w.ok.mean() > 0.97
    np.testing.assert_allclose(w.point[w.ok], P[w.ok], atol=1e-7)
    assert np.all(np.sum(f[w.ok] * w.normal[w.ok], axis=1) < 0)
    assert np.all(w.wrench[w.ok, 2] > 0)  # f_z into the sensor: a push


def test_no_pwa_on_the_surface_is_reported():
    # A pure moment about a tangent axis has no point on a flat pad where it is a free
    # moment along the normal.
    w = point_of_wrench_application([[0.0, 0.0, 0.0]], [[0.1, 0, 0]], Surface("flat", 0.0))
    assert not w.ok[0]
    far = point_of_wrench_application([[0, 0, 1.0]], [[0.1, 0, 0]], Surface("flat", 0.0))
    assert not far.ok[0]  # the centre of pressure would be 10 cm away


def test_friction_cones():
    assert in_friction_cone([0.3, 0.4, 1.0], 0.5) and not in_friction_cone([0.3, 0.5, 1], 0.5)
    assert not in_friction_cone([0, 0, -1.0], 0.5)
    assert in_friction_cone([0, 0, 1.0, 0.004], 0.5, 0.005)
    assert not in_friction_cone([0, 0, 1.0, 0.006], 0.5, 0.005)


def _pwa_at(points, normals):
    """PWAs given in the sensor frame = object frame (identity mounting)."""
    P = np.asarray(points, float)[None]
    z = -np.asarray(normals, float)[None]
    from wrenchspace.geometry import contact_frame

    R, _ = contact_frame(P[0], z[0], [1.0, 0, 0] if abs(z[0][0]) < 0.9 else [0, 1.0, 0])
    return PWA(
        P,
        np.asarray(normals, float)[None],
        R[None],
        np.zeros((1, 4)),
        np.ones(1, bool),
        np.zeros(1),
    )


def _two_digits(pa, na, pb, nb, model="soft"):
    d = [
        Digit("a", np.eye(3), np.zeros(3), model=model),
        Digit("b", np.eye(3), np.zeros(3), model=model),
    ]
    return Layout(tuple(d), 0.1), [_pwa_at(pa, na), _pwa_at(pb, nb)]


def test_golf_ball_hard_rank_5_soft_rank_6():
    # Fig. 1A: a ball pinched along x by thimbles (hard) cannot be held against spin about x.
    r = 0.021
    for model, rank in (("hard", 5), ("soft", 6)):
        lay, pwa = _two_digits([-r, 0, 0], [-1, 0, 0], [r, 0, 0], [1, 0, 0], model)
        G = grasp_matrices(lay, pwa)
        assert np.linalg.matrix_rank(G[0]) == rank


def test_fig3_caliber_ordering():
    # Fig. 3 (unit cube, digits along x): A opposing at the face centres, C the same pair
    # moved to the top edges, B non-opposing on adjacent faces: caliber A > C > B. (A's
    # singular values are all sqrt(2); the paper's sqrt(2) ratio between A and C could not
    # be reconstructed from the text alone; see the README.)
    cal = {}
    for key, (pa, na, pb, nb) in {
        "A": ([-1, 0, 0], [-1, 0, 0], [1, 0, 0], [1, 0, 0]),
        "C": ([-1, 0, 1], [-1, 0, 0], [1, 0, 1], [1, 0, 0]),
        "B": ([-1, 0, 0], [-1, 0, 0], [0, -1, 0], [0, -1, 0]),
    }.items():
        lay, pwa = _two_digits(pa, na, pb, nb)
        G = grasp_matrices(lay, pwa)
        cal[key] = indices(G, np.zeros((1, 8)), np.zeros((1, 6)))["caliber"][0]
    assert cal["A"] > cal["C"] > cal["B"]
    assert cal["A"] == pytest.approx(np.sqrt(2))


def test_object_frame_matrices_match_while_lab_ones_differ():
    # Fig. 2B/2C: the same grasp on an upright and on a tilted handle.
    lay, pwa = _two_digits([-0.03, 0, 0], [-1, 0, 0], [0.03, 0, 0], [1, 0, 0])
    upright = (np.eye(3)[None], np.array([[0.1, 0.2, 0.9]]))
    tilted = (Rotation.from_euler("y", 40, degrees=True).as_matrix()[None], upright[1])
    Go = [grasp_matrices(lay, pwa, "object")]
    Gl = [grasp_matrices(lay, pwa, "lab", *h) for h in (upright, tilted)]
    np.testing.assert_allclose(Go[0], grasp_matrices(lay, pwa, "object"))
    assert not np.allclose(Gl[0], Gl[1])


def test_intensity_and_caliber():
    lay, pwa = _two_digits([-0.03, 0, 0], [-1, 0, 0], [0.03, 0, 0], [1, 0, 0])
    G = grasp_matrices(lay, pwa)
    w = np.array([[0, 0, -0.98, 0, 0, 0]])
    fP = -np.linalg.pinv(G[0]) @ w[0]
    base = indices(G, fP[None], w)
    assert base["intensity"][0] == pytest.approx(0.0, abs=1e-12)
    assert base["residual"][0] == pytest.approx(0.0, abs=1e-12)
    squeeze = np.zeros(8)
    squeeze[[2, 6]] = 5.0  # both normal forces up by 5 N: an internal wrench
    more = indices(G, (fP + squeeze)[None], w)
    assert more["intensity"][0] == pytest.approx(np.linalg.norm(squeeze))
    assert more["caliber"][0] == base["caliber"][0]


def test_trial_vectorised_and_compare(rng):
    # Five digits on flat sensors around a handle, 5000 samples (5 s at 1 kHz).
    n, names = 5000, ["th", "in", "mi", "ri", "li"]
    angles = np.linspace(0, 2 * np.pi, 6)[:-1]
    digits = []
    for nm, a in zip(names, angles, strict=True):
        normal = np.array([np.cos(a), np.sin(a), 0.0])  # the sensor faces out of the handle
        R = np.column_stack([np.cross([0, 0, 1.0], normal), [0, 0, 1.0], normal])
        digits.append(Digit(nm, R, 0.03 * normal, Surface("flat", 0.0)))
    lay = Layout(tuple(digits), 0.9)
    f = {
        nm: np.column_stack([rng.normal(scale=0.2, size=(n, 2)), -rng.uniform(2, 4, n)])
        for nm in names
    }
    # Pressing on the sensor surface (-z in sensor frame is into the sensor).
    moment = {
        nm: np.cross(np.column_stack([rng.uniform(-3e-3, 3e-3, (n, 2)), np.zeros(n)]), f[nm])
        for nm in names
    }
    trial = Trial(np.arange(n) / 1000, f, moment, np.tile(np.eye(3), (n, 1, 1)), np.zeros((n, 3)))
    res = analyse_trial(lay, trial, "object")  # its speed: benchmarks/bench_prehension.py
    assert res.caliber.shape == (n,) and np.all(res.rank == 6)
    assert all(v.all() for v in res.pwa_ok.values())
    c = compare_conditions(rng.normal(1, 0.1, 8), rng.normal(1.3, 0.1, 8))
    assert c["p_value"] < 0.05 and c["n"] == 8
    # identical conditions: no evidence of a difference (scipy's variance would be 0)
    same = compare_conditions([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
    assert same["p_value"] == 1.0 and same["median_difference"] == 0.0


def _write_trial(path, digits, n, rng, squeeze=3.0):
    """A synthetic trial: each digit presses its flat sensor at the centre."""
    import csv

    cols = [
        "time",
        "handle_x",
        "handle_y",
        "handle_z",
        "handle_qw",
        "handle_qx",
        "handle_qy",
        "handle_qz",
    ] + [f"{d}_{c}" for d in digits for c in ("fx", "fy", "fz", "mx", "my", "mz")]
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for i in range(n):
            row = [i / 1000, 0.1, 0.0, 0.8, 1.0, 0.0, 0.0, 0.0]
            for _ in digits:
                fz = -(squeeze + rng.normal(scale=0.1))
                row += [0.0, 0.0, fz, 0.0, 0.0, 0.0]
            w.writerow(row)


def test_prehension_cli(tmp_path, capsys, rng):
    import json

    from wrenchspace import cli

    layout = {
        "mass": 0.914,
        "digits": [
            {
                "name": "th",
                "rotation": [[0, 0, -1], [0, 1, 0], [1, 0, 0]],
                "position": [-0.03, 0, 0],
                "surface": {"type": "flat", "offset": 0.0},
                "mu": 1.0,
                "gamma": 0.005,
            },
            {
                "name": "in",
                "rotation": [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
                "position": [0.03, 0, 0],
            },
        ],
    }
    (tmp_path / "layout.json").write_text(json.dumps(layout))
    files = []
    for k, sq in enumerate((3.0, 3.2, 5.0, 5.5)):
        p = tmp_path / f"t{k}.csv"
        _write_trial(p, ["th", "in"], 50, rng, sq)
        files.append(str(p))
    code = cli.main(
        [
            "prehension",
            *files,
            "--layout",
            str(tmp_path / "layout.json"),
            "--compare",
            "--json",
            "--plot",
            str(tmp_path / "p.png"),
        ]
    )
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and len(d["trials"]) == 4
    assert d["trials"][2]["intensity"] > d["trials"][0]["intensity"]
    assert d["trials"][0]["caliber"] == pytest.approx(d["trials"][3]["caliber"])
    assert "compare" in d and (tmp_path / "p.png").is_file()
    code = cli.main(["prehension", files[0], "--layout", str(tmp_path / "missing.json")])
    assert code == 2 and "no such file" in capsys.readouterr().err


def test_mesh_surface_pwa_and_force_closure(rng):
    import trimesh

    from wrenchspace.prehension import force_closure_conditions

    # A dome: the top of an icosphere of radius 15 mm, as a mesh surface.
    sphere = trimesh.creation.icosphere(3, radius=0.015)
    surf = Surface("mesh", 0.0, 0.0, 0.02, sphere)
    k = rng.choice(np.flatnonzero(sphere.face_normals[:, 2] > 0.8), 5, replace=False)
    P = sphere.triangles_center[k]
    n = sphere.face_normals[k]
    f = -n * 3.0 + rng.normal(scale=0.2, size=(5, 3))
    mz = rng.normal(scale=0.003, size=5)
    q = np.cross(P, f) + mz[:, None] * n
    w = point_of_wrench_application(f, q, surf)
    assert w.ok.all()
    np.testing.assert_allclose(w.point, P, atol=1e-9)
    np.testing.assert_allclose(-w.wrench[:, 3], mz, atol=1e-9)
    # Two soft digits pinching across: force closure; two hard ones: rank 5, not.
    for model, closure, rank in (("soft", True, 6), ("hard", False, 5)):
        lay, pwa = _two_digits([-0.02, 0, 0], [-1, 0, 0], [0.02, 0, 0], [1, 0, 0], model)
        lay = Layout(
            tuple(Digit(d.name, d.R, d.p, model=model, mu=0.8, gamma=0.005) for d in lay.digits),
            0.1,
        )
        fc = force_closure_conditions(lay, pwa)
        assert fc["force_closure"] == [closure] and fc["rank"] == [rank]


def test_force_closure_is_checked_on_every_sample_with_the_eq_5b_cone():
    # Two soft digits 40 mm apart on parallel faces, the second sliding sideways over the
    # trial: the pinch is force closure while the line between the PWAs stays inside both
    # friction cones, |d| / 0.04 < mu = 0.8 (|d| < 32 mm), and not beyond.
    from wrenchspace.geometry import contact_frame
    from wrenchspace.prehension import force_closure_conditions

    d = np.linspace(0.0, 0.04, 21)
    n = len(d)
    Ra, _ = contact_frame([-0.02, 0, 0], [1.0, 0, 0], [0, 1.0, 0])
    Rb, _ = contact_frame([0.02, 0, 0], [-1.0, 0, 0], [0, 1.0, 0])
    a = PWA(np.tile([-0.02, 0, 0], (n, 1)), np.tile([-1.0, 0, 0], (n, 1)),
            np.tile(Ra, (n, 1, 1)), np.zeros((n, 4)), np.ones(n, bool), np.zeros(n))  # fmt: skip
    b = PWA(np.column_stack([np.full(n, 0.02), d, np.zeros(n)]), np.tile([1.0, 0, 0], (n, 1)),
            np.tile(Rb, (n, 1, 1)), np.zeros((n, 4)), np.ones(n, bool), np.zeros(n))  # fmt: skip
    digits = tuple(Digit(k, np.eye(3), np.zeros(3), mu=0.8, gamma=0.005) for k in "ab")
    fc = force_closure_conditions(Layout(digits, 0.1), [a, b])
    assert fc["samples"] == list(range(n))
    np.testing.assert_array_equal(fc["force_closure"], d / 0.04 < 0.8)
    assert fc["fraction"] == pytest.approx(np.mean(d / 0.04 < 0.8))
    one = force_closure_conditions(Layout(digits, 0.1), [a, b], samples=20)
    assert one["samples"] == [20] and one["force_closure"] == [False]


def test_layout_file_fields(tmp_path):
    import json

    import trimesh

    from wrenchspace.errors import InvalidInputError
    from wrenchspace.io.prehension import read_layout

    digit = {"name": "th", "position": [0, 0, 0]}

    def layout(data) -> str:
        (tmp_path / "l.json").write_text(json.dumps(data))
        return str(tmp_path / "l.json")

    bad = [
        (
            {"mass": 1, "digits": [{**digit, "mu_torsion": 0.01}]},
            r"digits\[0\]\.mu_torsion: unknown",
        ),
        ([digit], "layout: expected an object, got list"),
        ({"mass": 1, "digits": []}, "digits: expected a non-empty list"),
        ({"mass": 1}, r"layout\.digits: missing"),
        ({"mass": 1, "digits": [{**digit, "surface": "flat"}]}, r"surface: expected an object"),
        ({"mass": 1, "digits": [{**digit, "surface": {"type": "sphere"}}]}, r"surface\.radius"),
        ({"mass": 1, "digits": [{**digit, "rotation": "I"}]}, r"rotation: expected a rotation"),
        ({"mass": 1, "digits": [digit, digit]}, "names must differ"),
        ({"mass": 1, "digits": [{**digit, "surface": {"type": "mesh"}}]}, "no such mesh file"),
    ]
    for data, message in bad:
        with pytest.raises(InvalidInputError, match=message):
            read_layout(layout(data))
    (tmp_path / "sub").mkdir()
    with pytest.raises(InvalidInputError, match="is not a file"):
        read_layout(tmp_path / "sub")
    # A mesh surface, its file relative to the layout and scaled from millimetres.
    trimesh.creation.icosphere(2, radius=15.0).export(tmp_path / "dome.stl")
    lay = read_layout(
        layout(
            {
                "mass": 1,
                "digits": [
                    {**digit, "surface": {"type": "mesh", "file": "dome.stl", "scale": 0.001}}
                ],
            }
        )
    )
    assert lay.digits[0].surface.kind == "mesh"
    assert lay.digits[0].surface.mesh.extents == pytest.approx([0.03] * 3, rel=0.05)


def test_the_shipped_study_runs_as_the_readme_says(readme):
    # The README's prehension commands, as written, on the example study (three subjects
    # whose squeeze falls by 20 % with fatigue): the comparison pairs the trials by subject
    # and finds the intensity lower during fatigue, the caliber (the same PWAs) unchanged.
    import json

    out = json.loads(readme.output("wrenchspace prehension control*.csv fatigue*.csv"))
    tests = out["compare"]["tests"]
    assert out["compare"]["paired"] == "by subject" and tests["intensity"]["subjects"] == [
        "s1", "s2", "s3"]  # fmt: skip
    pairs = zip(tests["intensity"]["control"], tests["intensity"]["fatigue"], strict=True)
    assert all(b < 0.9 * a for a, b in pairs)
    assert tests["caliber"]["median_difference"] == pytest.approx(0.0, abs=1e-6)
    first = out["trials"][0]
    assert first["force_closure"]["fraction"] == 1.0 and first["pwa_ok"]["thumb"] == 1.0
    assert (readme.folder / "t1.png").is_file()


def test_tare_window_and_the_lab_frame_caliber(tmp_path):
    from wrenchspace.io.prehension import read_layout, read_trial
    from wrenchspace.prehension import write_example

    write_example(tmp_path)
    lay = read_layout(tmp_path / "handle.json")
    trial = read_trial(tmp_path / "control01.csv", lay)
    assert trial.subject == "s1" and trial.condition == "control"
    # 0.2 N of offset before the digits touch (t <= 0.2 s): tared, the unloaded samples
    # read the noise alone
    before = trial.time <= 0.2
    assert np.mean(trial.force["thumb"][before, 2]) == pytest.approx(-0.2, abs=0.02)
    tared = trial.tared(0.2)
    assert np.mean(tared.force["thumb"][before, 2]) == pytest.approx(0.0, abs=1e-12)
    held = tared.window(0.3, 2.0)
    assert held.time.min() >= 0.3 and len(held.time) < len(trial.time)
    with pytest.raises(InvalidInputError, match="window: no sample"):
        trial.window(5.0, 6.0)
    # the lab-frame caliber depends on where the lab's origin is; the object frame's not
    moved = replace(held, handle_p=held.handle_p + np.array([2.0, 0, 0]))
    lab = [analyse_trial(lay, t, "lab").summary()["caliber"] for t in (held, moved)]
    obj = [analyse_trial(lay, t, "object").summary()["caliber"] for t in (held, moved)]
    assert lab[0] != pytest.approx(lab[1], rel=0.05) and obj[0] == pytest.approx(obj[1])
