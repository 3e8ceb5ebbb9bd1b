"""Physics-simulated labels (MuJoCo): obvious cases, determinism, force dependence."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

import wrenchspace as ws
from wrenchspace import cli

pytest.importorskip("mujoco")

from wrenchspace.sim import SimSettings, simulate_grasp, simulate_trials

X = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])


def box(size, mass, mu):
    return ws.GraspableObject.from_mesh(trimesh.creation.box(size), mass=mass, mu=mu)


def test_centred_grasp_on_a_box_face_holds():
    r = simulate_grasp(box([0.03] * 3, 0.2, 0.5), X, ws.YUMI)
    assert r.held and r.translation < 1e-3 and r.contacts > 0


def test_grasp_far_from_the_com_of_a_heavy_slippery_bar_drops_it():
    bar = box([0.03, 0.03, 0.12], 2.0, 0.2)
    off = ws.ParallelJawGrasp([0, 0, 0.05], [1, 0, 0], [0, 1, 0])
    r = simulate_grasp(bar, off, ws.YUMI, gravity=(0, -9.81, 0))
    assert not r.held and r.translation > 0.05


def test_deterministic_and_the_force_threshold_matches_the_closed_form():
    # A 0.2 kg box with mu = 0.5 needs 2 mu f_C >= m g, i.e. f_C >= 1.96 N.
    obj = box([0.03] * 3, 0.2, 0.5)
    a = simulate_grasp(obj, X, ws.YUMI, force=2.5)
    b = simulate_grasp(obj, X, ws.YUMI, force=2.5)
    assert a.held and (a.translation, a.rotation) == (b.translation, b.rotation)
    assert not simulate_grasp(obj, X, ws.YUMI, force=1.5).held


def test_success_rate_falls_with_the_closing_force():
    # m g = 2.94 N: the analytic threshold is f_C = m g / (2 mu) = 2.94 N.
    obj = box([0.03] * 3, 0.3, 0.5)
    rates = [
        simulate_trials(obj, X, ws.YUMI, trials=6, force=f, rng=1)[0] for f in (10.0, 3.5, 2.5)
    ]
    assert rates[0] == 1.0 and rates[-1] == 0.0
    assert rates[0] >= rates[1] >= rates[2]
    again = [simulate_trials(obj, X, ws.YUMI, trials=6, force=3.5, rng=1)[0]]
    assert again == rates[1:2]  # seeded


def test_settings_are_checked():
    with pytest.raises(ws.InvalidInputError, match="timestep"):
        SimSettings(timestep=0)


def test_simulate_then_evaluate(tmp_path, capsys):
    out = tmp_path / "ds"
    code = cli.main(
        ["simulate", "--object", "vase", "--grasps", "6", "--trials", "2", "--out", str(out),
         "--json"]
    )  # fmt: skip
    summary = json.loads(capsys.readouterr().out)
    assert code == 0 and summary["grasps"] == 6 and (out / "grasps.csv").is_file()
    code = cli.main(["evaluate", str(out), "--models", "point", "--robust", "2", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["grasps"] == 6
    labels = np.array(
        [float(r.split(",")[7]) for r in (out / "grasps.csv").read_text().splitlines()[1:]]
    )
    assert np.all((labels >= 0) & (labels <= 1))


def test_simulate_labels_are_the_trials_success_rates():
    # Each job's label is simulate_trials' rate with the seed [seed, job index]; the two
    # forces straddle the analytic threshold m g / (2 mu) = 2.94 N.
    from wrenchspace.sim import simulate_labels

    obj = box([0.03] * 3, 0.3, 0.5)
    g = [0.0, 0.0, -9.81]
    jobs = [("cube", X, g, 10.0), ("cube", X, g, 3.5)]
    rows = simulate_labels({"cube": obj}, jobs, ws.YUMI, trials=4, seed=7)
    expected = [
        simulate_trials(obj, X, ws.YUMI, trials=4, gravity=g, force=f, rng=[7, i])[0]
        for i, (_, _, _, f) in enumerate(jobs)
    ]
    assert [r.label for r in rows] == expected and rows[0].label == 1.0
    assert [r.force for r in rows] == [10.0, 3.5] and {r.object for r in rows} == {"cube"}
    with pytest.raises(ws.InvalidInputError, match=r"jobs\[0\]: no object 'ball'"):
        simulate_labels({"cube": obj}, [("ball", X, g, 10.0)], ws.YUMI)
