"""Evaluation: metrics against scikit-learn and hand computations, cross-validation
without leaks, the dataset format and its errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh
from sklearn.metrics import average_precision_score, recall_score, roc_auc_score

import wrenchspace as ws
from wrenchspace import cli
from wrenchspace.errors import InvalidInputError
from wrenchspace.evaluation import AR_THRESHOLDS, average_recall, cross_validate, evaluate, predict
from wrenchspace.io.dataset import LabelledGrasp, read_dataset, write_dataset


def test_per_object_averages_by_hand():
    # Object A: labels 1 0 1 at scores .9 .8 .1: AP = 0.5 * 1 + 0.5 * 2/3 = 5/6. Object B:
    # labels 0 1 at .2 .7: AP = 1. mAP = 11/12 (pooled, the AP would be lower).
    # AR over t = .05 ... .95 (19 thresholds): A recalls both positives for t <= .1 (2
    # thresholds), one for .15 <= t <= .9 (16): 10/19; B recalls its one for t <= .7 (14):
    # 14/19; mAR = 12/19.
    labels = np.array([1, 0, 1, 0, 1])
    scores = np.array([[0.9, 0.8, 0.1, 0.2, 0.7]]).T
    objects = np.array(["A", "A", "A", "B", "B"])
    m = evaluate(labels, scores, objects, ["m"])["m"]
    assert m["AP"] == pytest.approx({"A": 5 / 6, "B": 1.0})
    assert m["mAP"] == pytest.approx(11 / 12)
    assert m["AR"] == pytest.approx({"A": 10 / 19, "B": 14 / 19})
    assert m["mAR"] == pytest.approx(12 / 19)
    assert average_precision_score(labels, scores[:, 0]) < 11 / 12
    # Threshold metrics at 0.5: predicted positives .9 .8 .7 -> precision 2/3, recall 2/3.
    assert m["precision"] == pytest.approx(2 / 3) and m["recall"] == pytest.approx(2 / 3)
    assert m["accuracy"] == pytest.approx(3 / 5)
    # Success vs attempts: the most reliable grasps in order .9 .8 .7 .2 .1 -> 1 0 1 0 1.
    np.testing.assert_allclose(m["success_curve"], [1, 1 / 2, 2 / 3, 2 / 4, 3 / 5])


def test_metrics_agree_with_scikit_learn(rng):
    labels = (rng.random(200) < 0.4).astype(float)
    scores = np.clip(labels[:, None] * 0.3 + rng.random((200, 2)) * 0.7, 0, 1)
    objects = rng.choice(["a", "b", "c", "d"], 200)
    out = evaluate(labels, scores, objects, ["x", "y"])
    for m, name in enumerate(("x", "y")):
        for o in "abcd":
            sel = objects == o
            ref_ap = average_precision_score(labels[sel], scores[sel, m])
            ref_ar = np.mean(
                [recall_score(labels[sel], scores[sel, m] >= t) for t in AR_THRESHOLDS]
            )
            assert out[name]["AP"][o] == pytest.approx(ref_ap)
            assert out[name]["AR"][o] == pytest.approx(ref_ar)
        assert out[name]["roc_auc"] == pytest.approx(roc_auc_score(labels, scores[:, m]))
    assert np.isnan(average_recall(np.zeros(3), np.ones(3)))


def test_cross_validation_never_sees_the_held_out_labels():
    # Parameters p1 and p2. On objects B and C, p1 ranks the grasps right and p2 wrong; on
    # A it is the other way round. Choosing for A from B and C gives p1, which scores A
    # badly; a leak of A's labels would choose p2 and score A perfectly.
    objects = np.array(["A"] * 4 + ["B"] * 4 + ["C"] * 4)
    labels = np.array([1, 1, 0, 0] * 3, dtype=float)
    good = np.array([0.9, 0.8, 0.2, 0.1])
    bad = good[::-1]
    p1 = np.concatenate([bad, good, good])
    p2 = np.concatenate([good, bad, bad])
    cv = cross_validate(labels, objects, {("p1",): p1, ("p2",): p2})
    assert cv.chosen == {"A": ("p1",), "B": ("p1",), "C": ("p1",)}
    np.testing.assert_array_equal(cv.scores[:4], bad)
    assert cv.metrics["AP"]["A"] < 1.0 and cv.metrics["AP"]["B"] == 1.0
    # one object leaves nothing to choose from: a clear error (was a numpy traceback)
    with pytest.raises(ws.InvalidInputError, match="needs two objects or more"):
        cross_validate(labels[:4], objects[:4], {("p1",): p1[:4]})


@pytest.fixture
def dataset(tmp_path):
    box = ws.GraspableObject.from_mesh(trimesh.creation.box([0.03] * 3), mass=0.2, mu=0.5)
    ball = ws.GraspableObject.from_mesh(trimesh.creation.icosphere(2, 0.015), mass=0.1)
    x = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
    off = ws.ParallelJawGrasp([0, 0, 0.05], [1, 0, 0], [0, 0, 1])  # misses
    rows = [
        LabelledGrasp("box", x, 1.0, np.array([0, 0, -9.81])),
        LabelledGrasp("box", off, 0.0, np.array([0, 0, -9.81])),
        LabelledGrasp("ball", x, 1.0, np.array([0, -9.81, 0])),
        LabelledGrasp("ball", off, 0.0, np.array([0, 0, -9.81]), mass=0.3),
    ]
    return write_dataset(tmp_path / "ds", {"box": box, "ball": ball}, rows)


def test_dataset_roundtrip_and_predictions(dataset):
    from wrenchspace.robust import Uncertainty

    ds = read_dataset(dataset)
    assert [g.object for g in ds.grasps] == ["box", "box", "ball", "ball"]
    np.testing.assert_allclose(ds.grasps[2].gravity, [0, -9.81, 0])
    assert ds.grasps[3].mass == 0.3 and ds.grasps[0].mass is None
    # Shifts only: tilted jaws on a flat face touch it near opposite pad edges, and the
    # squeeze itself then makes a couple that friction may not balance.
    shift = Uncertainty(sigma_r=0.003, rotation_per_metre=0.0)
    q = predict(ds, ["point", "6dfc"], robust=4, uncertainty=shift)
    np.testing.assert_array_equal(q[[1, 3]], 0.0)  # the pads miss
    np.testing.assert_array_equal(q[[0, 2]], 1.0)
    # A grasp's prediction does not depend on the others evaluated with it.
    sub = ws.io.dataset.Dataset(ds.root, ds.gripper, ds.objects, ds.grasps[2:])
    q_sub = predict(sub, ["point", "6dfc"], robust=4, uncertainty=shift)
    np.testing.assert_array_equal(q_sub, q[2:])


def test_predictions_batched_equal_one_row_at_a_time(monkeypatch):
    # reliabilities scores consecutive rows of one object together (their closings in
    # lockstep): the same scores, margins and failures as one row at a time; the rows
    # here change object, mass and friction, so that batches end where they must.
    from wrenchspace import evaluation
    from wrenchspace.bundled import bundled
    from wrenchspace.io.dataset import Dataset
    from wrenchspace.sampling import antipodal_grasps

    objects = {"mug": bundled("mug"), "bracket": bundled("bracket")}
    g = [0, 0, -9.81]
    rows = [
        LabelledGrasp("mug", x, 1.0, g)
        for x in antipodal_grasps(objects["mug"], ws.YUMI, 5, rng=2)
    ]
    rows += [LabelledGrasp("mug", rows[1].grasp, 1.0, g, mu=0.2)]  # its own friction
    rows += [LabelledGrasp("bracket", x, 0.0, g, mass=0.05)
             for x in antipodal_grasps(objects["bracket"], ws.YUMI, 4, rng=2)]  # fmt: skip
    ds = Dataset(None, ws.YUMI, objects, rows)
    runs = list(evaluation.reliabilities(ds, ["point", "6dfc"], robust=3))
    monkeypatch.setattr(evaluation, "BATCH_GRASPS", 1)
    single = list(evaluation.reliabilities(ds, ["point", "6dfc"], robust=3))
    for a, b in zip(runs, single, strict=True):
        np.testing.assert_array_equal(a.margins, b.margins)
        np.testing.assert_array_equal(a.held, b.held)
        assert a.failures == b.failures
    assert len({float(r.q[1, 0]) for r in runs}) > 1  # not all the same answer
    assert runs[5].margins.sum() != runs[1].margins.sum()  # the friction row is its own


def _rewrite(path, old, new):
    text = (path / "grasps.csv").read_text()
    (path / "grasps.csv").write_text(text.replace(old, new, 1))


def _set_label(path, value):
    """Set the label of the first grasp."""
    lines = (path / "grasps.csv").read_text().splitlines()
    cells = lines[1].split(",")
    cells[7] = value  # object, centre x y z, axis x y z, label
    lines[1] = ",".join(cells)
    (path / "grasps.csv").write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        # label is optional (unlabelled grasps are scored), so a misspelt one is unknown
        (lambda p: _rewrite(p, "label,", "lable,"), "unknown column(s) lable"),
        (lambda p: _rewrite(p, "center_x,", "centre_x,"), "missing column(s) center_x"),
        (lambda p: _rewrite(p, "\nbox,", "\ncrate,"), "object 'crate': no mesh"),
        (lambda p: _set_label(p, "nan"), "row 1: label: must be finite"),
        (lambda p: _set_label(p, "2"), "row 1: label: must be in [0, 1]"),
        (lambda p: _set_label(p, "yes"), "row 1: label: expected a number, got 'yes'"),
        (lambda p: (p / "box.stl").write_text("not a mesh"), "box.stl"),
        (lambda p: (p / "grasps.csv").unlink(), "no grasps.csv"),
    ],
)
def test_malformed_datasets(dataset, edit, message):
    edit(dataset)
    with pytest.raises(InvalidInputError) as exc:
        read_dataset(dataset)
    assert message in str(exc.value)


def test_evaluate_cli(dataset, tmp_path, capsys):
    pred = tmp_path / "pred.csv"
    code = cli.main(
        ["evaluate", str(dataset), "--models", "point,6dfc", "--robust", "3", "--predictions",
         str(pred), "--plot", str(tmp_path / "pr.png"), "--cv", "--cv-mu", "0.3,0.6", "--json"]
    )  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["grasps"] == 4
    assert set(out["metrics"]) == {"point", "6dfc"}
    assert out["metrics"]["6dfc"]["mAP"] == pytest.approx(1.0)
    assert set(out["cross_validation"]["6dfc"]["chosen"]) == {"box", "ball"}
    assert pred.read_text().splitlines()[0] == "row,object,label,q_point,q_6dfc"
    _rewrite(dataset, "\nbox,", "\ncrate,")
    code = cli.main(["evaluate", str(dataset)])
    err = capsys.readouterr().err
    assert code == 2 and "crate" in err and len(err.strip().splitlines()) == 1


def test_the_opening_column(tmp_path):
    # An optional per-row opening (the jaws' opening before they close), in metres; one
    # wider than the dataset's gripper opens is an error naming the row.
    import trimesh

    from wrenchspace.io.dataset import read_dataset, write_dataset

    box = ws.GraspableObject.from_mesh(trimesh.creation.box([0.02] * 3), mass=0.1)
    rows = [
        LabelledGrasp(
            "box",
            ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1], o),
            1.0,
            np.array([0, 0, -9.81]),
        )
        for o in (0.03, None)
    ]
    ds = read_dataset(write_dataset(tmp_path / "ok", {"box": box}, rows))
    assert [g.grasp.opening for g in ds.grasps] == [0.03, None]
    wide = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1], 0.2)
    bad = [LabelledGrasp("box", wide, 1.0, np.array([0, 0, -9.81]))]
    with pytest.raises(InvalidInputError, match="row 1: opening: must be <="):
        read_dataset(write_dataset(tmp_path / "bad", {"box": box}, bad))


def test_cross_validation_keeps_the_runs_other_settings():
    # A grid entry without sigma_r keeps the run's own uncertainty (here none at all), and
    # the mass every grasp holds reaches the folds too: the same numbers as predict with
    # those settings (the folds used the 3 mm default and the rows' masses before).
    from wrenchspace.bundled import bundled
    from wrenchspace.evaluation import cv_predictions
    from wrenchspace.io.dataset import Dataset
    from wrenchspace.sampling import antipodal_grasps
    from wrenchspace.uncertainty import NOMINAL

    vase = bundled("vase")
    rows = [LabelledGrasp("vase", g, 1.0, np.array([0, 0, -9.81]), row=i + 1)
            for i, g in enumerate(antipodal_grasps(vase, ws.YUMI, 6, rng=4))]  # fmt: skip
    ds = Dataset(None, ws.YUMI, {"vase": vase}, rows)
    kw = {"robust": 2, "score": "margin", "mass": 0.5}
    got = cv_predictions(ds, ws.area_model("point"), [(None, None, None)], uncertainty=NOMINAL,
                         **kw)[(None, None, None)]  # fmt: skip
    np.testing.assert_array_equal(got, predict(ds, ["point"], uncertainty=NOMINAL, **kw)[:, 0])
    assert not np.array_equal(got, predict(ds, ["point"], robust=2, score="margin")[:, 0])
