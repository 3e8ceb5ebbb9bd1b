"""Dataset-scale runs: identical results across engines, workers and chunks; resuming
after SIGKILL; refused parameter changes and foreign stores."""

from __future__ import annotations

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
from wrenchspace.evaluation import LabelledGrasp, write_dataset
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
    assert a.grasps == 24 and a.computed == 1
    qa, qb, qc = _q(tmp_path / "a"), _q(tmp_path / "b"), _q(tmp_path / "c")
    assert qa == qb == qc
    assert (tmp_path / "a" / "predictions.csv").read_text().count("\n") == 25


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
    resumed = label_dataset(dataset, out, workers=1, chunk_size=2, **KW)
    assert resumed.skipped == kept and resumed.computed == resumed.chunks - kept
    assert _q(out) == _q(ref)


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
    assert code == 0 and d["grasps"] == 24
    code = cli.main(["evaluate", str(dataset), "--results", str(tmp_path / "s"), "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and set(d["metrics"]) == {"point"}
