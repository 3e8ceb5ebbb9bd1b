"""Dataset-scale runs: identical results across engines, workers and chunks; resuming
after SIGKILL; workers killed mid-run (local pool and Dask); refused parameter changes,
damaged, edited and foreign stores; CSV and Parquet export; suction metrics."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pytest

import wrenchspace as ws
from wrenchspace.bundled import bundled
from wrenchspace.engine import label_dataset, read_results
from wrenchspace.io.dataset import LabelledGrasp, write_dataset
from wrenchspace.sampling import antipodal_grasps


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("ds")
    vase = bundled("vase")
    rng = np.random.default_rng(0)
    rows = [
        LabelledGrasp("vase", g, float(rng.random() < 0.5), np.array([0, 0, -9.81]))
        for g in antipodal_grasps(vase, ws.YUMI, 24, rng=1)
    ]
    return write_dataset(root / "vase", {"vase": vase}, rows)


def _q(folder):
    _, res = read_results(folder)
    return {m: [res[m][i] for i in sorted(res[m])] for m in res}


KW = {"models": ["point", "6dfc"], "robust": 2}


def test_same_results_whatever_the_engine_workers_and_chunks(dataset, tmp_path):
    a = label_dataset(dataset, tmp_path / "a", workers=1, chunk_size=24, **KW)
    label_dataset(dataset, tmp_path / "b", workers=2, chunk_size=5, **KW)
    label_dataset(dataset, tmp_path / "c", engine="dask", workers=2, chunk_size=7, **KW)
    assert a.grasps == 24 and a.computed == 24 and a.chunks == 1
    qa, qb, qc = _q(tmp_path / "a"), _q(tmp_path / "b"), _q(tmp_path / "c")
    assert qa == qb == qc
    assert (tmp_path / "a" / "predictions.csv").read_text().count("\n") == 25


def test_no_progress_before_an_unreachable_scheduler(dataset, tmp_path, monkeypatch):
    # The progress bar appears once the workers are reached: a scheduler that cannot be
    # reached gives its error alone (it printed an empty bar first). The connection is
    # refused at once here, where a real one times out after 30 s.
    import distributed

    def refuse(*args, **kwargs):
        raise OSError("connection refused")

    monkeypatch.setattr(distributed, "Client", refuse)
    calls = []
    with pytest.raises(ws.InvalidInputError, match=r"cannot connect to 'tcp://127\.0\.0\.1:1'"):
        label_dataset(dataset, tmp_path / "x", engine="dask", scheduler="tcp://127.0.0.1:1",
                      progress=lambda done, n: calls.append(done), **KW)  # fmt: skip
    assert calls == []
    res = label_dataset(dataset, tmp_path / "y", workers=1, progress=lambda d, n: calls.append(d),
                        **KW)  # fmt: skip
    assert calls[0] == 0 and calls[-1] == res.grasps == 24


def test_resume_after_sigkill(dataset, tmp_path):
    ref = tmp_path / "ref"
    label_dataset(dataset, ref, workers=1, chunk_size=2, **KW)
    out = tmp_path / "killed"
    cmd = [
        sys.executable,
        "-m",
        "wrenchspace.cli",
        "label",
        str(dataset),
        "--out",
        str(out),
        "--models",
        "point,6dfc",
        "--robust",
        "2",
        "--chunk-size",
        "2",
        "--workers",
        "1",
        "--quiet",
    ]
    proc = subprocess.Popen(cmd, start_new_session=True)
    db = out / "results.sqlite"
    deadline = time.time() + 120
    done = 0
    while time.time() < deadline and proc.poll() is None:
        if db.exists():
            try:
                done = sqlite3.connect(db).execute("SELECT COUNT(*) FROM chunks").fetchone()[0]
            except sqlite3.Error:
                done = 0
            if done >= 2:
                break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert done >= 2
    kept = sqlite3.connect(db).execute("SELECT COUNT(*) FROM chunks").fetchone()[0]
    # resumed with another chunk size: only the missing grasps are computed
    resumed = label_dataset(dataset, out, workers=1, chunk_size=3, **KW)
    assert resumed.skipped == 2 * kept and resumed.computed == 24 - 2 * kept
    assert _q(out) == _q(ref)
    again = label_dataset(dataset, out, workers=1, chunk_size=3, **KW)
    assert again.computed == 0 and again.chunks == 0


def test_changed_parameters_and_foreign_files_are_refused(dataset, tmp_path):
    label_dataset(dataset, tmp_path / "r", workers=1, chunk_size=24, **KW)
    with pytest.raises(ws.InvalidInputError, match="robust differ"):
        label_dataset(
            dataset, tmp_path / "r", workers=1, chunk_size=24, models=["point", "6dfc"], robust=3
        )
    foreign = tmp_path / "f"
    foreign.mkdir()
    (foreign / "results.sqlite").write_text("not a database")
    with pytest.raises(ws.InvalidInputError, match="not a wrenchspace results store"):
        label_dataset(dataset, foreign, **KW)
    other = tmp_path / "o"
    other.mkdir()
    sqlite3.connect(other / "results.sqlite").execute("CREATE TABLE t (x)").connection.commit()
    with pytest.raises(ws.InvalidInputError, match="not a wrenchspace results store"):
        label_dataset(dataset, other, **KW)


def test_label_and_evaluate_stored_cli(dataset, tmp_path, capsys):
    import json

    from wrenchspace import cli

    code = cli.main(
        [
            "label",
            str(dataset),
            "--out",
            str(tmp_path / "s"),
            "--models",
            "point",
            "--robust",
            "2",
            "--workers",
            "1",
            "--json",
        ]
    )
    d = json.loads(capsys.readouterr().out)
    # automatic chunks: at least four per worker, so 24 grasps on 1 worker make 4 of 6
    assert code == 0 and d["grasps"] == 24 and d["chunks"] == 4
    code = cli.main(["evaluate", str(dataset), "--results", str(tmp_path / "s"), "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and set(d["metrics"]) == {"point"}


def test_damaged_edited_and_foreign_folders_are_refused(dataset, tmp_path):
    good = tmp_path / "g"
    label_dataset(dataset, good, workers=1, chunk_size=24, models=["point"], robust=1)
    # a result deleted behind the store's back: results no longer match the chunks
    db = sqlite3.connect(good / "results.sqlite")
    with db:
        db.execute("DELETE FROM results WHERE row = 3")
    db.close()
    with pytest.raises(ws.InvalidInputError, match="inconsistent: 23 results for 24"):
        label_dataset(dataset, good, workers=1, chunk_size=24, models=["point"], robust=1)
    # bytes overwritten inside the database file
    bad = tmp_path / "b"
    label_dataset(dataset, bad, workers=1, chunk_size=24, models=["point"], robust=1)
    path = bad / "results.sqlite"
    data = bytearray(path.read_bytes())
    page = 4096
    data[page : 3 * page] = b"\xa5" * (2 * page)
    path.write_bytes(bytes(data))
    with pytest.raises(ws.InvalidInputError, match="not a wrenchspace results store"):
        read_results(bad)
    # a folder of someone else's files, without a store
    other = tmp_path / "o"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(ws.InvalidInputError, match=r"holds other files \(notes.txt\)"):
        label_dataset(dataset, other, models=["point"], robust=1)


def _kill_one_child_after(killed, after):
    import multiprocessing

    def progress(done, total):
        if done > after and not killed:
            children = multiprocessing.active_children()
            assert children
            os.kill(children[0].pid, signal.SIGKILL)
            killed.append(children[0].pid)

    return progress


@pytest.mark.parametrize("which", [0, 1])
def test_a_worker_killed_after_the_last_chunk_does_not_hang_the_run(dataset, tmp_path, which):
    # Killed once every result is in, an idle worker may hold the task queue's lock (the
    # workers wait for tasks under it): the other worker then waits for it for ever, and
    # a pool shut down by waiting for its workers hung with it. Either worker is killed
    # (one of them holds the lock); the run must end, complete, leaving no worker.
    import multiprocessing
    import threading

    def progress(done, total):
        if done == total:
            children = sorted(multiprocessing.active_children(), key=lambda p: p.pid)
            os.kill(children[which].pid, signal.SIGKILL)

    out = {}

    def run():
        out["res"] = label_dataset(
            dataset, tmp_path / "k", workers=2, chunk_size=2, progress=progress, **KW
        )

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout=120)
    assert not thread.is_alive(), "the run hung after its last chunk"
    assert out["res"].computed == 24
    assert sorted(_rows_stored(tmp_path / "k")) == [("6dfc", 24, 24), ("point", 24, 24)]
    assert multiprocessing.active_children() == []


def _rows_stored(folder):
    """(rows, distinct rows) per model in the store: each grasp must be there exactly once."""
    with sqlite3.connect(folder / "results.sqlite") as db:
        return db.execute(
            "SELECT model, COUNT(*), COUNT(DISTINCT row) FROM results GROUP BY model"
        ).fetchall()


@pytest.mark.parametrize("after", [0, 10, 20])  # early, mid-run, with the last chunks
def test_local_worker_killed_mid_run_is_retried(dataset, tmp_path, after):
    ref = label_dataset(dataset, tmp_path / "ref", workers=1, chunk_size=24, **KW)
    killed: list[int] = []
    res = label_dataset(
        dataset,
        tmp_path / "k",
        workers=2,
        chunk_size=2,
        progress=_kill_one_child_after(killed, after),
        **KW,
    )
    assert killed and res.computed == 24
    assert _q(tmp_path / "k") == _q(ref.folder)
    assert sorted(_rows_stored(tmp_path / "k")) == [("6dfc", 24, 24), ("point", 24, 24)]
    # the broken pool's other worker was killed with it, not left waiting
    import multiprocessing

    assert multiprocessing.active_children() == []


@pytest.mark.parametrize("after", [0, 12])  # after the first chunk, and mid-run
def test_dask_worker_killed_mid_run_completes(dataset, tmp_path, after):
    distributed = pytest.importorskip("distributed")
    ref = label_dataset(dataset, tmp_path / "ref", workers=1, chunk_size=24, **KW)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        killed: list[int] = []

        def progress(done, total):
            if done > after and not killed:
                busy = [w for w, keys in client.processing().items() if keys]
                pids = client.run(os.getpid)
                victim = pids[busy[0]] if busy else next(iter(pids.values()))
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)

        res = label_dataset(
            dataset,
            tmp_path / "d",
            engine="dask",
            scheduler=cluster.scheduler_address,
            chunk_size=2,
            progress=progress,
            **KW,
        )
    assert killed and res.computed == 24
    assert _q(tmp_path / "d") == _q(ref.folder)
    assert sorted(_rows_stored(tmp_path / "d")) == [("6dfc", 24, 24), ("point", 24, 24)]


def test_export_csv_and_parquet(dataset, tmp_path):
    from wrenchspace.engine import export_results

    label_dataset(dataset, tmp_path / "r", workers=1, chunk_size=24, **KW)
    q = _q(tmp_path / "r")
    csv_path = export_results(tmp_path / "r", tmp_path / "p.csv")
    lines = csv_path.read_text().splitlines()
    assert lines[0] == "row,object,label,q_point,q_6dfc" and len(lines) == 25
    assert float(lines[5].split(",")[4]) == pytest.approx(q["6dfc"][4], abs=1e-6)
    pq = pytest.importorskip("pyarrow.parquet")
    table = pq.read_table(export_results(tmp_path / "r", tmp_path / "p.parquet"))
    assert table.column_names == ["row", "object", "label", "q_point", "q_6dfc"]
    assert table.column("q_6dfc").to_pylist() == q["6dfc"]
    assert b"wrenchspace" in table.schema.metadata
    with pytest.raises(ws.InvalidInputError, match=r"expected a .csv or .parquet file"):
        export_results(tmp_path / "r", tmp_path / "p.xlsx")


def test_suction_metrics_are_labelled_like_predict(tmp_path):
    import trimesh

    from wrenchspace.evaluation import predict
    from wrenchspace.grippers import BELLOWS_20MM
    from wrenchspace.io.dataset import read_dataset
    from wrenchspace.suction import metric_options

    # suction targets on a 60 x 50 x 40 mm box, approaching along the inward face normal
    box = ws.GraspableObject.from_mesh(trimesh.creation.box([0.06, 0.05, 0.04]), mass=0.2)
    pts, faces = trimesh.sample.sample_surface(box.mesh, 12, seed=3)
    inward = -box.mesh.face_normals[faces]
    rng = np.random.default_rng(3)
    rows = [
        LabelledGrasp(
            "box",
            ws.ParallelJawGrasp(p, np.cross(n, [0.6, 0.8, 0.0]) + np.cross(n, [0, 0, 1.0]), n),
            float(rng.random() < 0.5),
            np.array([0, 0, -9.81]),
        )
        for p, n in zip(pts, inward, strict=True)
    ]
    root = write_dataset(tmp_path / "s", {"box": box}, rows)
    models = ["pc3d", "wr", "rwr"]
    a = label_dataset(root, tmp_path / "a", models=models, robust=5, workers=1, chunk_size=12)
    label_dataset(root, tmp_path / "b", models=models, robust=5, workers=2, chunk_size=5)
    ds = read_dataset(root)
    direct = np.column_stack(
        [
            predict(ds, ["ring"], gripper=BELLOWS_20MM, rng=0, **metric_options(m, 5))
            for m in models
        ]
    )
    assert a.computed == 12
    qa = _q(tmp_path / "a")
    for j, m in enumerate(models):
        assert qa[m] == _q(tmp_path / "b")[m] == list(direct[:, j])
    # targets away from the box's edges seal and hold, those near an edge do not
    assert 0 < sum(v > 0 for v in qa["wr"]) < 12
    # the supplement's setting, one mass for every grasp: 2 kg weigh more than V = 18.85 N
    label_dataset(root, tmp_path / "kg", models=["wr"], robust=1, workers=1, mass=2.0)
    params, results = read_results(tmp_path / "kg")
    assert params["mass"] == 2.0 and not any(results["wr"].values())
    with pytest.raises(ws.InvalidInputError, match="models: expected distinct names"):
        label_dataset(root, tmp_path / "c", models=["6dfc", "wr"])


def _dicts(run):
    return {name: plan.to_dict() for name, plan in run.plans.items()}


PLAN_KW = {"models": ["point", "6dfc"], "candidates": 16, "robust": 2, "poses": 2, "top": 2}


def test_plan_objects_same_on_every_engine_and_equal_to_plan_grasps(tmp_path):
    import zlib

    from conftest import nested_close
    from wrenchspace.engine import plan_objects, read_plans
    from wrenchspace.planning import Plan, plan_grasps, plan_rows
    from wrenchspace.robust import Uncertainty

    objects = [bundled("vase"), bundled("bracket")]
    a = plan_objects(objects, tmp_path / "a", workers=1, seed=4, **PLAN_KW)
    b = plan_objects(objects[::-1], tmp_path / "b", workers=2, seed=4, **PLAN_KW)
    c = plan_objects(objects, tmp_path / "c", engine="dask", workers=2, seed=4, **PLAN_KW)
    assert list(a.plans) == ["vase", "bracket"] and a.computed == 2
    assert all(isinstance(p, Plan) for p in a.plans.values())  # one Plan type (issue 18)
    assert _dicts(a) == _dicts(c) and _dicts(a) == {k: _dicts(b)[k] for k in a.plans}
    # (read back from the store: equal to the plan's dict but for the axes' renormalising)
    direct = plan_grasps(
        objects[1],
        ws.YUMI,
        ["point", "6dfc"],
        candidates=16,
        robust=2,
        poses=2,
        top=2,
        uncertainty=Uncertainty(sigma_r=0.003),
        rng=[4, zlib.crc32(b"bracket")],
    )
    assert nested_close(_dicts(a)["bracket"], json.loads(json.dumps(direct.to_dict())))
    # the rows a robot gets are the same from the stored plan as from the direct one
    stored, live = plan_rows(a.plans["bracket"]), plan_rows(direct)
    assert len(stored) == len(live) > 0
    for x, y in zip(stored, live, strict=True):
        assert np.allclose(x["T_table"], y["T_table"]) and x["q"] == y["q"]
    assert any(p.grasps["6dfc"] for p in a.plans["vase"].poses)
    again = plan_objects(objects, tmp_path / "a", workers=1, seed=4, **PLAN_KW)
    assert again.computed == 0 and again.skipped == 2 and _dicts(again) == _dicts(a)
    assert {k: p.to_dict() for k, p in read_plans(tmp_path / "a").items()} == _dicts(a)
    with pytest.raises(ws.InvalidInputError, match="seed differ"):
        plan_objects(objects, tmp_path / "a", workers=1, seed=5, **PLAN_KW)
    with pytest.raises(ws.InvalidInputError, match="repeated: vase"):
        plan_objects([objects[0], objects[0]], tmp_path / "d", **PLAN_KW)


def test_plan_cli_several_objects(tmp_path, capsys):
    from wrenchspace import cli

    args = ["plan", "--object", "vase,mug", "--candidates", "8", "--robust", "1", "--poses", "1"]
    code = cli.main([*args, "--out", str(tmp_path / "p"), "--workers", "2", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and list(d["plans"]) == ["vase", "mug"] and d["computed"] == 2
    one = ["plan", "--object", "mug", "--candidates", "8", "--robust", "1", "--poses", "1"]
    assert cli.main([*one, "--json"]) == 0
    single = json.loads(capsys.readouterr().out)
    assert single == d["plans"]["mug"]  # the same seed gives the same plan, engine or not
    code = cli.main(args)
    err = capsys.readouterr().err
    assert code == 2 and "--out: several objects need a results folder" in err
    code = cli.main(["plan", "--object", "vase,teapot", "--out", str(tmp_path / "q")])
    assert code == 2 and "--object: expected names from" in capsys.readouterr().err


def test_scan_runs_and_chunk_ranges(tmp_path):
    """Chunks are ranges of consecutive rows on one object, skipping finished rows; the
    dataset is checked in one streaming pass (expected values written out by hand)."""
    from wrenchspace.engine.label import _ranges
    from wrenchspace.io.dataset import read_dataset, scan_dataset

    vase, mug = bundled("vase"), bundled("mug")
    gv = antipodal_grasps(vase, ws.YUMI, 4, rng=0)
    gm = antipodal_grasps(mug, ws.YUMI, 2, rng=0)
    g = np.array([0, 0, -9.81])
    order = [("vase", gv[0]), ("vase", gv[1]), ("vase", gv[2]), ("mug", gm[0]), ("mug", gm[1])]
    order.append(("vase", gv[3]))
    rows = [LabelledGrasp(n, x, 1.0, g) for n, x in order]
    root = write_dataset(tmp_path / "d", {"vase": vase, "mug": mug}, rows)
    index = scan_dataset(root)
    assert index.n == 6 and index.runs == [("vase", 0, 3), ("mug", 3, 5), ("vase", 5, 6)]
    streamed = list(index.grasps())
    read = read_dataset(root).grasps
    assert [x.row for x in streamed] == [x.row for x in read] == [1, 2, 3, 4, 5, 6]
    assert all(
        np.allclose(a.grasp.center, b.grasp.center) for a, b in zip(streamed, read, strict=True)
    )
    done = np.array([False, True, False, False, False, False])
    assert list(_ranges(index.runs, done, 2)) == [(0, 1), (2, 3), (3, 5), (5, 6)]
    assert list(_ranges(index.runs, np.zeros(6, bool), 2)) == [(0, 2), (2, 3), (3, 5), (5, 6)]
    a = label_dataset(root, tmp_path / "a", models=["point"], robust=2, workers=1, chunk_size=1)
    b = label_dataset(root, tmp_path / "b", models=["point"], robust=2, workers=2, chunk_size=4)
    assert a.chunks == 6 and b.chunks == 3
    assert _q(tmp_path / "a") == _q(tmp_path / "b")
    # an edited dataset is not resumed into the old results
    edited = (tmp_path / "d" / "grasps.csv").read_text().replace(",1.0,", ",0.0,", 1)
    (tmp_path / "d" / "grasps.csv").write_text(edited)
    with pytest.raises(ws.InvalidInputError, match="checksum differ"):
        label_dataset(root, tmp_path / "a", models=["point"], robust=2, workers=1, chunk_size=1)
    bad = (tmp_path / "d" / "grasps.csv").read_text().replace(",0.0,", ",1.5,", 1)
    (tmp_path / "d" / "grasps.csv").write_text(bad)
    with pytest.raises(ws.InvalidInputError, match=r"row 1: label: must be in \[0, 1\]"):
        label_dataset(root, tmp_path / "c", models=["point"], robust=1)


def test_the_rotation_noise_is_a_stored_setting_of_its_own(dataset, tmp_path):
    # --sigma-rot reaches the workers: without rotation noise the samples differ from the
    # default's (rotation tied to sigma_r), and the setting is stored, so a resume with
    # another value is refused
    from wrenchspace import cli
    from wrenchspace.evaluation import predict
    from wrenchspace.io.dataset import read_dataset
    from wrenchspace.uncertainty import Uncertainty

    argv = ["label", str(dataset), "--models", "point", "--robust", "3", "--workers", "1",
            "--quiet"]  # fmt: skip
    assert cli.main([*argv, "--out", str(tmp_path / "r"), "--sigma-rot", "0"]) == 0
    params, results = read_results(tmp_path / "r")
    assert params["sigma_rot"] == 0.0
    u = Uncertainty(sigma_r=0.003, sigma_rotation=0.0)
    direct = predict(read_dataset(dataset), ["point"], robust=3, uncertainty=u, rng=0)[:, 0]
    assert [results["point"][i] for i in sorted(results["point"])] == list(direct)
    tied = predict(read_dataset(dataset), ["point"], robust=3, rng=0)[:, 0]
    assert np.any(tied != direct)
    assert cli.main([*argv, "--out", str(tmp_path / "r"), "--sigma-rot", "0.1"]) == 2


def test_unlabelled_grasps_are_scored_not_evaluated(tmp_path, capsys):
    # A grasps.csv without a label column: label scores every grasp (predictions.csv with
    # an empty label), evaluate refuses before any work and says what to run instead.
    from wrenchspace import cli
    from wrenchspace.io.dataset import read_dataset

    vase = bundled("vase")
    rows = [LabelledGrasp("vase", g, np.nan, np.array([0, 0, -9.81]))
            for g in antipodal_grasps(vase, ws.YUMI, 4, rng=1)]  # fmt: skip
    root = write_dataset(tmp_path / "ds", {"vase": vase}, rows)
    text = (root / "grasps.csv").read_text().splitlines()
    head = text[0].split(",")
    k = head.index("label")
    (root / "grasps.csv").write_text(
        "\n".join(",".join(c for j, c in enumerate(r.split(",")) if j != k) for r in text) + "\n"
    )
    assert "label" not in (root / "grasps.csv").read_text().splitlines()[0]
    ds = read_dataset(root)
    assert np.all(np.isnan(ds.labels))
    run = label_dataset(root, tmp_path / "out", models=["point"], robust=1, workers=1)
    assert run.computed == 4
    pred = (tmp_path / "out" / "predictions.csv").read_text().splitlines()
    assert pred[1].split(",")[2] == "" and len(pred) == 5
    assert cli.main(["evaluate", str(root), "--models", "point", "--robust", "1"]) == 2
    assert "4 of 4 grasps have no label" in capsys.readouterr().err


def _die_once(k: int, folder: str) -> int:
    """Task ``k``; the first run of task 3 waits until the consumer has taken a result
    (``go``) and then kills its worker (``died`` records it)."""
    from pathlib import Path

    go, died = Path(folder) / "go", Path(folder) / "died"
    if k == 3 and not died.exists():
        for _ in range(1000):
            if go.exists():
                break
            time.sleep(0.01)
        died.write_text("died")
        os.kill(os.getpid(), signal.SIGKILL)
    return 10 * k


def test_a_task_taken_while_the_pool_breaks_is_not_lost(tmp_path):
    """Issue 20: when the broken pool is noticed at ``submit`` (the consumer was busy while
    a worker died), the task just taken from the source was dropped: 'all computed' with
    rows missing. Here task 3 kills its worker while the consumer holds its first result
    for half a second; every task must still come back, exactly once."""
    from wrenchspace.engine.executors import run_local

    tasks = ((k, (k, str(tmp_path))) for k in range(12))
    seen = []
    for k, result in run_local(_die_once, tasks, 2, None, retries=2):
        seen.append(k)
        assert result == 10 * k
        if not (tmp_path / "go").exists():
            (tmp_path / "go").write_text("go")
            time.sleep(0.5)  # a slow consumer: the pool breaks before the next submit
    assert (tmp_path / "died").exists() and sorted(seen) == list(range(12))


_LOCKED_SCRIPT = """
import threading
from wrenchspace.engine.executors import run_local

LOCK = threading.Lock()


def needs_lock(k):
    with LOCK:
        return 2 * k


if __name__ == "__main__":
    with LOCK:  # held while the pool starts, as a library's worker thread may hold one
        results = dict(run_local(needs_lock, ((k, (k,)) for k in range(4)), 2, None, 0))
    print(sorted(results.values()))
"""


def _run_script(path):
    """Run a script in a process group of its own; on a hang, kill the group (its workers
    included) and fail."""
    proc = subprocess.Popen(
        [sys.executable, str(path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        stdout, stderr = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"{path.name} hung")
    return proc.returncode, stdout, stderr


def test_local_workers_do_not_inherit_the_callers_locks(tmp_path):
    """A worker forked from the caller inherits every lock another thread holds at that
    moment and waits for it for ever: a plan's worker hung in manifold3d (TBB's pool) after
    the parent had run Booleans. Here the lock is Python's own, held by the caller, so a
    forked worker hangs every time; workers from a clean server process do not."""
    script = tmp_path / "locked.py"
    script.write_text(_LOCKED_SCRIPT)
    rc, stdout, stderr = _run_script(script)
    assert rc == 0, stderr
    assert stdout.strip() == "[0, 2, 4, 6]"


def test_a_script_without_the_main_guard_gets_one_clear_error(tmp_path):
    script = tmp_path / "unguarded.py"
    script.write_text(
        "from wrenchspace.engine.executors import run_local\n"
        "print(list(run_local(abs, [(0, (-1,))], 2, None, 2)))\n"
    )
    rc, _, stderr = _run_script(script)
    assert rc != 0
    assert 'if __name__ == "__main__":' in stderr.splitlines()[-1]
    assert "every worker process died while starting" in stderr


class _Refusing:
    """An area model that refuses every patch inside the workers (a refusal met only
    once the run has started)."""

    name = "refusing"

    def contacts(self, patch, mu, max_force, rng=0):
        raise ws.InvalidInputError("refusing: no patch is good enough")


def test_a_run_refused_before_any_result_leaves_the_folder_usable(dataset, tmp_path):
    """Issue 20: a run refused after its parameters were stored (here inside the workers)
    kept them, and the next valid run on that folder was refused as 'other parameters'."""
    from wrenchspace.contacts.area import AREA_MODELS, register_model

    out = tmp_path / "out"
    with pytest.raises(ws.InvalidInputError, match="sigma_r"):
        label_dataset(dataset, out, models=["point"], robust=1, sigma_r=-1)
    register_model(_Refusing)
    try:
        with pytest.raises(ws.InvalidInputError, match="refusing"):
            label_dataset(dataset, out, models=["refusing"], robust=1, workers=1)
    finally:
        AREA_MODELS.pop("refusing")
    run = label_dataset(dataset, out, models=["point"], robust=1, workers=1)
    assert run.computed == 24


def test_a_second_run_on_a_folder_in_use_is_refused(dataset, tmp_path):
    from wrenchspace.engine.store import ResultsStore

    out = tmp_path / "out"
    label_dataset(dataset, out, models=["point"], robust=1, workers=1, chunk_size=12)
    holder = ResultsStore(out)
    holder.lock()  # as a run in progress holds it
    try:
        with pytest.raises(ws.InvalidInputError, match="in use by another run"):
            label_dataset(dataset, out, models=["point"], robust=1, workers=1)
    finally:
        holder.close()
    _, results = read_results(out)  # the refused run changed nothing
    assert len(results["point"]) == 24
    assert label_dataset(dataset, out, models=["point"], robust=1, workers=1).skipped == 24


_SLEEPY_SCRIPT = """
import os, sys, time
from pathlib import Path
from wrenchspace.engine.executors import run_local


def sleepy(k, folder):
    (Path(folder) / f"{os.getpid()}.pid").write_text("")
    time.sleep(60)
    return k


if __name__ == "__main__":
    for _ in run_local(sleepy, ((k, (k, sys.argv[1])) for k in range(4)), 2, None, 0):
        pass
"""


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] not in "ZX"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads process states from /proc")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_no_worker_outlives_a_killed_run(tmp_path, sig):
    """Issue 20: after SIGKILL or SIGTERM of the main process its workers stayed alive,
    holding the pipes of ``label | tee`` open; now each exits within seconds."""
    script = tmp_path / "sleepy.py"
    script.write_text(_SLEEPY_SCRIPT)
    proc = subprocess.Popen([sys.executable, str(script), str(tmp_path)], start_new_session=True)
    try:
        deadline = time.time() + 60
        while len(list(tmp_path.glob("*.pid"))) < 2 and time.time() < deadline:
            time.sleep(0.1)
        pids = [int(p.stem) for p in tmp_path.glob("*.pid")]
        assert len(pids) == 2 and all(_alive(p) for p in pids)
        proc.send_signal(sig)
        proc.wait(timeout=30)
        deadline = time.time() + 10
        while any(_alive(p) for p in pids) and time.time() < deadline:
            time.sleep(0.2)
        assert not any(_alive(p) for p in pids)
    finally:
        for p in tmp_path.glob("*.pid"):
            if _alive(int(p.stem)):
                os.kill(int(p.stem), signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()


def test_a_run_that_ends_with_grasps_missing_is_an_error(dataset, tmp_path, monkeypatch):
    """Issue 20: a run that lost rows reported 'all computed' and exited 0; whatever loses
    a chunk, the run must end with an error that names the missing rows."""
    from wrenchspace.engine.store import ResultsStore

    commit = ResultsStore.commit

    def losing(self, k, first_row, *args, **kwargs):
        if first_row != 6:  # the chunk of rows 7-12 never reaches the store
            commit(self, k, first_row, *args, **kwargs)

    monkeypatch.setattr(ResultsStore, "commit", losing)
    with pytest.raises(ws.WrenchSpaceError, match=r"6 grasps missing .*rows 7, 8, 9, 10, 11"):
        label_dataset(dataset, tmp_path / "out", models=["point"], robust=1, chunk_size=6)
