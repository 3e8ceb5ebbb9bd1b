"""The wrenchspace command line: outputs, JSON, and one-line errors with exit status 2."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import trimesh

import wrenchspace as ws
from wrenchspace import __version__, cli


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"wrenchspace {__version__}"


@pytest.mark.parametrize("metric", list(cli.METRICS))
def test_every_metric_prints_json(capsys, metric):
    code, out, _ = run(
        capsys,
        "quality",
        "--example",
        "golf_ball_soft",
        "--metric",
        metric,
        "--gravity",
        "0.046",
        "--json",
    )
    assert code == 0
    payload = json.loads(out)
    assert payload["metric"] == metric
    assert ("value" in payload) or ("resists" in payload and "residual" in payload)
    assert payload["settings"]["cone"] == "linear"


@pytest.mark.parametrize("metric", list(cli.METRICS))
def test_every_metric_prints_one_line_of_text(capsys, metric):
    code, out, _ = run(
        capsys, "quality", "--example", "can_tripod", "--metric", metric, "--gravity", "0.35"
    )
    assert code == 0 and out.startswith(f"{metric}") and len(out.strip().splitlines()) == 1


def test_resistance_on_a_file(tmp_path, capsys):
    path = tmp_path / "pinch.json"
    path.write_text(
        json.dumps(
            {
                "contacts": [
                    {
                        "position": [0, 0, -0.04],
                        "normal": [0, 0, 1],
                        "model": "soft_point",
                        "mu": 0.5,
                        "gamma": 0.004,
                        "max_force": 10.0,
                    },
                    {
                        "position": [0, 0, 0.04],
                        "normal": [0, 0, -1],
                        "model": "soft_point",
                        "mu": 0.5,
                        "gamma": 0.004,
                        "max_force": 10.0,
                    },
                ]
            }
        ),
        encoding="utf-8",
    )
    # 2 mu f_max = 10 N of tangential capacity along an edge (the default +x tangent).
    for F, expected in ((9.9, True), (10.1, False)):
        code, out, _ = run(
            capsys,
            "quality",
            str(path),
            "--metric",
            "resistance",
            "--wrench",
            str(F),
            "0",
            "0",
            "0",
            "0",
            "0",
            "--cone",
            "exact",
            "--json",
        )
        assert code == 0 and json.loads(out)["resists"] is expected
    code, out, _ = run(capsys, "quality", str(path), "--metric", "force-closure")
    assert code == 0 and "force closure" in out and "NOT" not in out


def test_golf_ball_thimbles_are_not_force_closure(capsys):
    code, out, _ = run(
        capsys, "quality", "--example", "golf_ball_thimbles", "--metric", "force-closure", "--json"
    )
    payload = json.loads(out)
    assert code == 0 and payload["value"] is False and payload["result"]["rank"] == 5


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["quality", "missing.json", "--metric", "caliber"], "no such file"),
        (["quality", "--metric", "caliber"], "CONTACTS"),
        (["quality", "--example", "golf_ball_soft", "--metric", "resistance"], "--gravity"),
        (["quality", "--example", "golf_ball_soft", "--metric", "nope"], "invalid choice"),
        (
            [
                "quality",
                "--example",
                "golf_ball_soft",
                "--metric",
                "resistance",
                "--wrench",
                "nan",
                "0",
                "0",
                "0",
                "0",
                "0",
            ],
            "must be finite",
        ),
    ],
)
def test_user_errors_are_one_line_with_status_2(capsys, argv, needle):
    try:
        code = cli.main(argv)
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_bad_file_field_from_the_console_script(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(
        json.dumps(
            {
                "contacts": [
                    {"position": [0, 0, 0], "normal": [0, 0, 1], "model": "point", "mu": -1}
                ]
            }
        ),
        encoding="utf-8",
    )
    proc = subprocess.run(
        [sys.executable, "-m", "wrenchspace.cli", "quality", str(path), "--metric", "caliber"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == "wrenchspace: error: contacts[0].mu: must be > 0, got -1"


def test_python_dash_m():
    proc = subprocess.run(
        [sys.executable, "-m", "wrenchspace", "--version"], capture_output=True, text=True
    )
    assert proc.returncode == 0 and proc.stdout.split() == ["wrenchspace", __version__]
    proc = subprocess.run([sys.executable, "-m", "wrenchspace", "grasp"], capture_output=True)
    assert proc.returncode == 2


def test_examples(capsys):
    code, out, _ = run(capsys, "examples", "--json")
    rows = {r["example"]: r for r in json.loads(out)}
    assert code == 0
    assert rows["golf_ball_soft"]["force_closure"]
    assert not rows["golf_ball_thimbles"]["force_closure"]
    assert not rows["box_frictionless"]["force_closure"] and rows["can_tripod"]["holds_weight"]
    code, out, _ = run(capsys, "examples")
    assert code == 0 and "golf_ball_soft" in out


# ------------------------------------------------------------------------ grasp


@pytest.fixture
def ball_mm(tmp_path):
    """A 20 mm radius ball saved in millimetres, as CAD exports often are."""
    import trimesh

    path = tmp_path / "ball.stl"
    trimesh.creation.icosphere(3, radius=20.0).export(path)
    return path


@pytest.mark.parametrize("model", ["point", "reach", "mfe", "6dfc"])
def test_grasp_json_every_model(capsys, ball_mm, model):
    argv = ["grasp", str(ball_mm), "--center", "0", "0", "0", "--axis", "1", "0", "0"]
    argv += ["--scale", "0.001", "--mass", "0.2", "--model", model, "--json"]
    code, out, _ = run(capsys, *argv)
    assert code == 0
    d = json.loads(out)
    assert d["resists"] is True and d["model"] == model
    assert d["object"]["mass"] == 0.2
    assert [j["jaw"] for j in d["jaws"]] == [0, 1]
    assert all(j["triangles"] > 0 and j["area"] > 0 for j in d["jaws"])
    assert set(d["timings_ms"]) == {"patch", "model", "solve", "total", "setup"}


def test_grasp_text_gripper_file_and_plot(capsys, ball_mm, tmp_path):
    gripper = tmp_path / "gripper.json"
    gripper.write_text(json.dumps({"max_force": 2.0, "pad_width": 0.015}))
    figure = tmp_path / "patch.png"
    code, out, _ = run(
        capsys, "grasp", str(ball_mm), "--center", "0", "0", "0", "--axis", "1", "0", "0",
        "--scale", "0.001", "--mass", "0.5", "--gripper", str(gripper), "--plot", str(figure),
    )  # fmt: skip
    assert code == 0
    assert "does NOT resist" in out  # 2 N of closing force cannot hold 0.5 kg
    assert "jaw 0:" in out and "time: closing and patches" in out and "closing:" in out
    assert figure.stat().st_size > 10_000


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--center", "0", "0", "90"], "miss the object"),
        (["--center", "0", "0", "0", "--gripper", "nope.json"], "gripper: no such file"),
        (["--center", "0", "0", "0", "--mu", "-1"], "mu: must be > 0"),
        (["--center", "0", "0", "0", "--gravity-dir", "0", "0", "0"], "--gravity-dir"),
        (["--center", "0", "0", "0", "--scale", "0"], "scale"),
    ],
)
def test_grasp_errors_are_one_line(capsys, ball_mm, extra, message):
    # The last --scale wins, so the case "--scale 0" overrides the millimetres.
    code, _, err = run(
        capsys, "grasp", str(ball_mm), "--axis", "1", "0", "0", "--scale", "0.001", *extra
    )
    assert code == 2
    assert message in err and len(err.strip().splitlines()) == 1


def test_grasp_missing_mesh_file(capsys, tmp_path):
    argv = ["grasp", str(tmp_path / "x.stl"), "--center", "0", "0", "0", "--axis", "1", "0", "0"]
    code, _, err = run(capsys, *argv)
    assert code == 2 and "no such file" in err


# --------------------------------------------------------------- plan, demo, objects


def test_plan_bundled_object_json_and_plot(capsys, tmp_path):
    figure = tmp_path / "plan.png"
    code, out, _ = run(
        capsys, "plan", "--object", "vase", "--model", "point,6dfc", "--candidates", "30",
        "--robust", "3", "--poses", "2", "--plot", str(figure), "--json",
    )  # fmt: skip
    assert code == 0
    d = json.loads(out)
    assert d["object"] == "vase" and d["models"] == ["point", "6dfc"]
    assert len(d["poses"]) == 2 and d["settings"]["robust"] == 3
    for pose in d["poses"]:
        for grasps in pose["grasps"].values():
            assert all(0 < g["q"] <= 1 and g["low"] <= g["q"] <= g["high"] for g in grasps)
    assert figure.stat().st_size > 10_000


def test_plan_mesh_text(capsys, ball_mm):
    # on a 20 mm ball few candidates keep the jaws above the table: sample enough
    code, out, _ = run(
        capsys, "plan", str(ball_mm), "--scale", "0.001", "--mass", "0.1", "--candidates",
        "60", "--robust", "2", "--poses", "1",
    )  # fmt: skip
    assert code == 0
    assert "pose 0" in out and "6dfc #1: Q = " in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plan"], "MESH/--object"),
        (["plan", "--object", "vase", "--model", "point,hard"], "--model"),
        (["plan", "--object", "vase", "--robust", "0"], "--robust: must be >= 1"),
        (["demo", "--candidates", "0"], "--candidates: must be >= 1"),
        (["plan", "--object", "vase", "--sigma-r", "-1"], "--sigma-r: must be >= 0"),
        (["plan", "--object", "vase", "--sigma-rot", "-0.1"], "--sigma-rot: must be >= 0"),
    ],
)
def test_plan_errors_are_one_line(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_demo_small(capsys, tmp_path):
    code, out, _ = run(
        capsys, "demo", "--out", str(tmp_path / "demo"), "--candidates", "8", "--robust", "2",
        "--json",
    )  # fmt: skip
    assert code == 0
    rows = json.loads(out)
    assert {r["object"] for r in rows} == {"bottle", "mug", "vase", "bracket"}
    assert all(set(r) >= {"point", "6dfc", "figures"} for r in rows)
    assert (tmp_path / "demo" / "vase_plan.png").is_file()


def test_objects_export(capsys, tmp_path):
    code, out, _ = run(capsys, "objects", "--export", str(tmp_path), "--json")
    assert code == 0
    rows = json.loads(out)
    assert [r["name"] for r in rows] == ["bottle", "mug", "vase", "bracket"]
    import trimesh

    mesh = trimesh.load(tmp_path / "mug.stl")
    assert mesh.is_watertight


def test_a_closed_pipe_ends_quietly(tmp_path):
    # `wrenchspace ... | head`: the reader goes away before the output is written; the
    # command stops with the shell's SIGPIPE status, without a traceback.
    import subprocess
    import sys

    import trimesh

    path = tmp_path / "cube.stl"
    trimesh.creation.box([0.04] * 3).export(path)
    code = "import sys; from wrenchspace.cli import main; sys.exit(main(sys.argv[1:]))"
    args = ["grasp", str(path), "--center", "0", "0", "0", "--axis", "1", "0", "0"]
    proc = subprocess.Popen(
        [sys.executable, "-c", code, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    proc.stdout.close()  # before the command has printed anything
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 141
    assert b"Traceback" not in err


def test_ctrl_c_ends_with_one_line(tmp_path):
    # Issue 20: Ctrl-C (SIGINT) during a long command prints one line and exits 130, the
    # shell's status for it, without a KeyboardInterrupt traceback.
    import signal
    import subprocess
    import sys
    import time

    code = "import sys; from wrenchspace.cli import main; sys.exit(main(sys.argv[1:]))"
    args = ["plan", "--object", "vase", "--candidates", "300", "--quiet"]
    proc = subprocess.Popen(
        [sys.executable, "-c", code, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    time.sleep(6)  # past the imports, into the planning (about a minute in all)
    assert proc.poll() is None
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err.decode().strip() == "wrenchspace: interrupted"


def test_library_errors_name_fields_and_the_cli_names_its_flags(tmp_path, capsys):
    # The library names its own fields (a Python caller has no MESH or --out); the command
    # line says which of its arguments was wrong.
    from wrenchspace.engine import read_run

    missing = str(tmp_path / "missing.stl")
    with pytest.raises(ws.InvalidInputError, match=r"^mesh: no such file"):
        ws.load_object(missing)
    with pytest.raises(ws.InvalidInputError, match=r"^results: no results store"):
        read_run(tmp_path)
    cases = [
        (["grasp", missing, "--center", "0", "0", "0", "--axis", "1", "0", "0"], "MESH: "),
        (["report", str(tmp_path)], "RESULTS: no results store"),
        (["export", str(tmp_path), str(tmp_path / "x.csv")], "RESULTS: no results store"),
    ]
    for argv, needle in cases:
        code = cli.main(argv)
        err = capsys.readouterr().err
        assert code == 2 and err.startswith(f"wrenchspace: error: {needle}"), err
    code = cli.main(["label", str(tmp_path / "ds"), "--out", str(tmp_path / "out")])
    assert code == 2 and "error: DATASET: no grasps.csv" in capsys.readouterr().err
    from wrenchspace.io.dataset import LabelledGrasp, write_dataset

    box = ws.GraspableObject.from_mesh(trimesh.creation.box([0.04] * 3), mass=0.1)
    g = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, -1])
    write_dataset(tmp_path / "ds", {"box": box}, [LabelledGrasp("box", g, 1.0, [0, 0, -9.81])])
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "notes.txt").write_text("mine")
    code = cli.main(["label", str(tmp_path / "ds"), "--out", str(tmp_path / "out")])
    assert code == 2 and "error: --out: " in capsys.readouterr().err
    code = cli.main(["evaluate", str(tmp_path / "ds"), "--results", str(tmp_path / "out")])
    assert code == 2 and "error: --results: no results store" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["grasp", "x.stl", "--center", "0", "0", "0", "--axis", "1", "0", "0"],
        ["plan", "--object", "vase"],
        ["demo"],
        ["label", "ds", "--out", "r"],
        ["icr", "--object", "vase", "--random"],
    ],
)
def test_a_negative_seed_is_one_line(capsys, argv):
    # numpy refuses negative seeds deep inside a run; the shared --seed option refuses it
    # up front (issue: a ValueError traceback in grasp, plan, demo and label).
    with pytest.raises(SystemExit) as exc:
        cli.main([*argv, "-1"] if argv[-1] == "--random" else [*argv, "--seed", "-1"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "expected an integer >= 0, got -1" in err
    assert len(err.strip().splitlines()) == 1


def test_messages_say_what_they_mean(tmp_path, capsys):
    # Each wording the user study found wrong (issue 18), with the text it gives now.
    import json

    import numpy as np

    from wrenchspace.io.tactile import snapshot_to_dict
    from wrenchspace.tactile import example_snapshot

    # a negative number in scientific notation is a number, not an option
    args = cli.build_parser().parse_args(
        ["grasp", "m.stl", "--center", "-1e-06", "0", "2.5E-3", "--axis", "0", "0", "1"]
    )
    assert args.center == [-1e-06, 0.0, 0.0025]
    # tactile: a failing grasp's reason is q* <= 1; the help has no doubled percent sign
    heavy = snapshot_to_dict(example_snapshot())
    heavy["mass"] = 50.0
    (tmp_path / "heavy.json").write_text(json.dumps(heavy))
    assert cli.main(["tactile", str(tmp_path / "heavy.json")]) == 0
    assert "does NOT hold (q* <= 1)" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        cli.main(["tactile", "--help"])
    assert "%%" not in capsys.readouterr().out
    # examples: the box of frictionless contacts holds, its fixed-force q* is 0, released 5.1
    assert cli.main(["examples"]) == 0
    out = capsys.readouterr().out
    assert "0 / 5.1" in out and "free to push less" in out
    # plan --quiet draws no progress bar
    assert cli.main(["plan", "--object", "vase", "--candidates", "4", "--robust", "1",
                     "--poses", "1", "--quiet"]) == 0  # fmt: skip
    assert "planning" not in capsys.readouterr().err
    # read_results numbers rows as grasps.csv does (1 = the first grasp)
    from wrenchspace.engine import label_dataset, read_results
    from wrenchspace.io.dataset import LabelledGrasp, write_dataset

    vase = ws.bundled.bundled("vase")
    rows = [LabelledGrasp("vase", ws.ParallelJawGrasp([0, 0, 0.04], [1, 0, 0], [0, 1, 0]), 1.0,
                          np.array([0, 0, -9.81]))] * 2  # fmt: skip
    ds = write_dataset(tmp_path / "ds", {"vase": vase}, rows)
    label_dataset(ds, tmp_path / "res", models=["point"], robust=1, workers=1)
    assert sorted(read_results(tmp_path / "res")[1]["point"]) == [1, 2]
    # a plan run is not a labelling run: the report says which it is
    from wrenchspace.engine import plan_objects
    from wrenchspace.report import write_report

    plan_objects([vase], tmp_path / "plans", candidates=4, robust=1, poses=1, workers=1)
    with pytest.raises(ws.InvalidInputError, match="holds a plan run"):
        write_report(tmp_path / "plans", tmp_path / "r.html")


def test_units_that_look_wrong_are_named(tmp_path, capsys):
    # A mesh in millimetres read as metres: the warning names the fix; scaled, none. A mass
    # in grams read as kilograms likewise. --com is in the mesh's units, like --center.
    import trimesh

    vase = ws.bundled.bundled("vase").mesh.copy()
    vase.apply_scale(1000.0)
    vase.export(tmp_path / "vase_mm.stl")
    base = ["plan", str(tmp_path / "vase_mm.stl"), "--candidates", "3", "--robust", "1",
            "--poses", "1", "--quiet"]  # fmt: skip
    cli.main(base)
    err = capsys.readouterr().err
    assert "--scale: the object spans 80 m" in err and "scale it by 0.001" in err
    assert cli.main([*base, "--scale", "0.001"]) == 0
    assert "warning" not in capsys.readouterr().err
    mesh = tmp_path / "box.stl"
    trimesh.creation.box([0.03] * 3).export(mesh)
    grasp = ["grasp", str(mesh), "--center", "0", "0", "0", "--axis", "1", "0", "0", "--json"]
    assert cli.main([*grasp, "--mass", "200"]) == 0
    assert "--mass: 200 kg weighs more than ten times" in capsys.readouterr().err
    # --com in mesh units: 10 mm as 10 with --scale 0.001 (the mesh in millimetres)
    trimesh.creation.box([30.0] * 3).export(tmp_path / "box_mm.stl")
    mm = ["grasp", str(tmp_path / "box_mm.stl"), "--scale", "0.001", "--center", "0", "0", "0",
          "--axis", "1", "0", "0", "--com", "0", "0", "10", "--json"]  # fmt: skip
    assert cli.main(mm) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["object"]["com"] == pytest.approx([0, 0, 0.01])
    # a bundled object takes --mass too
    assert cli.main(["suction", "--object", "vase", "--point", "0", "0", "0.08", "--mass", "0.5",
                     "--metric", "wr", "--json"]) == 0  # fmt: skip
    assert json.loads(capsys.readouterr().out)["mass"] == 0.5
