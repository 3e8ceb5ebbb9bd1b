"""Hostile input through the command line (issue 20): every case must end with exit code 2
and one line on stderr that names the option, field or file, never a traceback; valid input
in an unusual form (a CSV with a byte-order mark) must be accepted."""

from __future__ import annotations

import itertools
import shutil

import pytest

from wrenchspace import cli


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    root = tmp_path_factory.mktemp("hostile")
    assert cli.main(["examples", "--write-files", str(root)]) == 0
    (root / "folder").mkdir()
    (root / "binary.dat").write_bytes(b"\x00\x01\xff\xfe" * 8)
    (root / "latin1.json").write_bytes('{"name": "été"}'.encode("latin-1"))
    (root / "bomb.json").write_text("[" * 100_000 + "]" * 100_000)
    return root


def _dataset(files, name, edit):
    """A copy of the example dataset with ``edit(folder)`` applied."""
    folder = files / "cases" / name
    shutil.copytree(files / "my-dataset", folder)
    edit(folder)
    return folder


def _rewrite(folder, change):
    csv = folder / "grasps.csv"
    lines = csv.read_text().splitlines()
    csv.write_text("\n".join(change(lines)) + "\n")


def _one_line(capsys, argv, *needles):
    code = cli.main([str(a) for a in argv])
    err = capsys.readouterr().err.strip()
    assert code == 2, (argv, err)
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, (needle, err)


GRASP = ["--center", "0", "0", "0.04", "--axis", "1", "0", "0"]


@pytest.mark.parametrize(
    ("name", "needle"),
    [("folder", "is not a file"), ("binary.dat", "not UTF-8 text (0xff at byte 2)"),
     ("latin1.json", "not UTF-8 text (0xe9 at byte 10)"), ("bomb.json", "nests too deeply"),
     ("missing.json", "no such file")],
)  # fmt: skip
def test_bad_files_for_every_reader(files, capsys, name, needle):
    bad = files / name
    part = files / "part.stl"
    trial = next((files / "my-dataset").glob("*.stl"))
    _one_line(
        capsys, ["grasp", part, "--scale", "0.001", *GRASP, "--gripper", bad], "--gripper", needle
    )
    _one_line(capsys, ["suction", trial, "--point", "0", "0", "0", "--cup", bad], "--cup", needle)
    _one_line(capsys, ["tactile", bad], "SNAPSHOT.json", needle)
    _one_line(capsys, ["quality", bad, "--metric", "volume"], needle)
    if name != "missing.json":
        _one_line(capsys, ["prehension", "--layout", bad, bad], "--layout", needle)


def test_bad_trial_files(files, capsys, tmp_path):
    assert cli.main(["prehension", "--write-example", str(tmp_path / "study")]) == 0
    capsys.readouterr()
    layout = tmp_path / "study" / "handle.json"
    _one_line(
        capsys, ["prehension", "--layout", layout, files / "binary.dat"], "TRIALS.csv", "UTF-8"
    )
    _one_line(
        capsys, ["prehension", "--layout", layout, files / "folder"], "TRIALS.csv", "not a file"
    )


def _extra_value(d):
    _rewrite(d, lambda L: [L[0], L[1] + ",5", *L[2:]])


def _column_twice(d):
    _rewrite(d, lambda L: [L[0] + ",mu"] + [x + ",0.5" for x in L[1:]])


def _object_named(name):
    return lambda d: _rewrite(d, lambda L: [L[0], L[1].replace("mug", name, 1)])


def _huge_header(d):
    _rewrite(d, lambda L: [L[0] + "," + "x" * 200_000, *(x + ",0" for x in L[1:])])


def _gripper_folder(d):
    (d / "gripper.json").unlink()
    (d / "gripper.json").mkdir()


def _binary_csv(d):
    (d / "grasps.csv").write_bytes(b"\xff\xfe\x00" * 50)


def _latin1_csv(d):
    csv = d / "grasps.csv"
    csv.write_bytes(csv.read_bytes().replace(b"mug,", b"m\xe9g,", 1))


def test_bad_dataset_files(files, capsys):
    cases = {
        "extra-value": (_extra_value, "row 1: 22 values for 21 columns"),
        "column-twice": (_column_twice, "column(s) given twice: mu"),
        "huge-field": (_object_named("m" * 200_000), "row 1: field larger than field limit"),
        "huge-header": (_huge_header, "grasps.csv header: field larger than field limit"),
        "outside": (_object_named("../../x/mug"), "object: must be a plain name"),
        "absolute": (_object_named("/etc/mug"), "object: must be a plain name"),
        "gripper-folder": (_gripper_folder, "gripper.json' is not a file"),
        "binary-csv": (_binary_csv, "not UTF-8 text"),
        "latin1-csv": (_latin1_csv, "not UTF-8 text (0xe9 at byte"),
    }
    for name, (edit, needle) in cases.items():
        folder = _dataset(files, name, edit)
        _one_line(capsys, ["evaluate", folder, "--models", "point", "--robust", "1"], needle)


def test_a_dataset_linking_a_mesh_from_outside_is_refused(files, capsys):
    def link(d):
        (d / "mug.stl").unlink()
        (d / "mug.stl").symlink_to(files / "part.stl")

    folder = _dataset(files, "link", link)
    _one_line(capsys, ["evaluate", folder, "--models", "point"], "leads outside the dataset")


def test_a_csv_saved_with_a_byte_order_mark_is_read(files, capsys):
    folder = _dataset(files, "bom", lambda d: (d / "grasps.csv").write_bytes(
        b"\xef\xbb\xbf" + (d / "grasps.csv").read_bytes()))  # fmt: skip
    _rewrite(folder, lambda L: L[:3])
    assert cli.main(["evaluate", str(folder), "--models", "point", "--robust", "1", "--json"]) == 0


def test_numbers_and_sizes_out_of_range(files, capsys, tmp_path):
    ds = files / "my-dataset"
    (tmp_path / "nan.json").write_text("[[NaN, 0, 0, 0, 0, 0]]")
    cases = [
        (["tactile", "--example", "--ellipsoid-samples", "1000000"],
         "--ellipsoid-samples: at most 1,000"),
        (["simulate", "--object", "mug", "--grasps", "2", "--force", "0", "--out",
          tmp_path / "sim"], "--force: must be > 0"),
        (["icr", "--object", "bracket", "--random", "0", "--tws", tmp_path / "nan.json"],
         "--tws: every wrench component must be a finite number"),
        (["label", ds, "--out", tmp_path / "l1", "--scheduler", "tcp://127.0.0.1:8786"],
         "--scheduler: an existing scheduler is for the dask engine"),
        (["label", ds, "--out", tmp_path / "l2", "--engine", "dask", "--scheduler",
          "file:///etc/passwd"], "--scheduler: 'file:///etc/passwd': the scheme must be one of"),
        (["label", ds, "--out", tmp_path / "l3", "--engine", "dask", "--scheduler", "host"],
         "expected tcp://HOST:PORT"),
    ]  # fmt: skip
    for argv, needle in cases:
        _one_line(capsys, argv, needle)
    assert not any((tmp_path / name).exists() for name in ("sim", "l1", "l2", "l3"))


def test_simulate_does_not_overwrite_a_dataset(files, capsys):
    ds = files / "my-dataset"
    before = (ds / "grasps.csv").read_bytes()
    _one_line(capsys, ["simulate", ds, "--out", ds, "--trials", "1"], "already holds a dataset")
    assert (ds / "grasps.csv").read_bytes() == before


def test_report_threshold_must_fit_the_score(files, capsys, tmp_path):
    out = tmp_path / "run"
    argv = ["label", files / "my-dataset", "--out", out, "--models", "point", "--robust", "1"]
    assert cli.main([str(a) for a in argv]) == 0
    capsys.readouterr()
    _one_line(capsys, ["report", out, "--threshold", "2"], "--threshold: a reliability lies in")
    _one_line(capsys, ["report", out, "--out", files / "binary.dat" / "r.html"], "--out:")


def test_json_output_is_strict(files, capsys, tmp_path):
    """A dataset of one class has no ROC AUC: the JSON says null, never a bare NaN."""
    import json

    folder = _dataset(files, "one-class", lambda d: _rewrite(d, lambda L: L[:4]))
    _rewrite(folder, lambda L: [L[0]] + [x.replace(",0.0,", ",1.0,") for x in L[1:]])
    assert cli.main(["evaluate", str(folder), "--models", "point", "--robust", "1", "--json"]) == 0
    text = capsys.readouterr().out
    assert "NaN" not in text
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c}"))


def test_print_json_converts_numpy_paths_and_non_finite_numbers(capsys, tmp_path):
    import json

    import numpy as np

    from wrenchspace.cli.common import print_json

    print_json({"a": np.float64("nan"), "b": np.arange(2), "c": tmp_path, 1: (np.True_, np.inf)})
    assert json.loads(capsys.readouterr().out) == {
        "a": None, "b": [0, 1], "c": str(tmp_path), "1": [True, None]}  # fmt: skip
    with pytest.raises(TypeError):  # an unknown type is a bug to see, not to hide
        print_json({"x": object()})


def test_physical_ranges_of_friction_edges_and_force(files, capsys, tmp_path):
    import json

    from wrenchspace._data import example_path

    can = json.loads(example_path("can_tripod").read_text())
    for key, value, needle in (("mu", 1e308, "contacts[0].mu: must be <= 10"),
                               ("edges", 10**6, "contacts[0].edges: at most 1,024")):  # fmt: skip
        bad = json.loads(json.dumps(can))
        bad["contacts"][0][key] = value
        (tmp_path / f"{key}.json").write_text(json.dumps(bad))
        for metric in ("ferrari-canny", "force-closure"):
            _one_line(capsys, ["quality", tmp_path / f"{key}.json", "--metric", metric], needle)
    mesh = files / "part.stl"
    grasp = ["grasp", mesh, "--scale", "0.001", *GRASP]
    _one_line(capsys, [*grasp, "--mu", "1e308"], "--mu: must be <= 10")
    _one_line(capsys, [*grasp, "--force", "1e308"], "--force: must be <= 100000 N")


def test_more_closing_force_never_holds_less(files, capsys):
    """Issue 20: --force 1e308 answered 'does NOT resist' where 20 N resists. Within the
    physical range, a larger force must hold at least as much (the bracket, its 5 mm
    flange pinched across: 20 N does not hold 0.5 kg, 1000 N does)."""
    import json

    margins = []
    for force in ("20", "1000", "100000"):
        argv = ["grasp", str(files / "part.stl"), "--scale", "0.001", "--center", "32.6",
                "10.3", "3", "--axis", "0", "0", "1", "--approach", "-1", "0", "0", "--mass",
                "0.5", "--force", force, "--json"]  # fmt: skip
        assert cli.main(argv) == 0
        out = json.loads(capsys.readouterr().out)
        margins.append((out["resists"], out["margin"]))
    values = [m for _, m in margins]
    assert all(b >= a - 1e-9 for a, b in itertools.pairwise(values))
    assert not margins[0][0] and margins[1][0] and margins[2][0]


def test_garbage_in_snapshots_trials_and_suction_targets(files, capsys, tmp_path):
    import csv
    import json

    assert cli.main(["tactile", "--example", "--write-example", str(tmp_path / "s.json")]) == 0
    assert cli.main(["prehension", "--write-example", str(tmp_path / "study")]) == 0
    capsys.readouterr()
    snap = json.loads((tmp_path / "s.json").read_text())
    snap["label"] = 2
    (tmp_path / "label2.json").write_text(json.dumps(snap))
    _one_line(capsys, ["tactile", tmp_path / "label2.json"], "label: must be in [0, 1]")
    rows = list(csv.reader((tmp_path / "study" / "control01.csv").open()))
    for k in ("handle_qw", "handle_qx", "handle_qy", "handle_qz"):
        rows[3][rows[0].index(k)] = "0"
    with (tmp_path / "zero.csv").open("w", newline="") as f:
        csv.writer(f).writerows(rows)
    layout = tmp_path / "study" / "handle.json"
    argv = ["prehension", "--layout", layout, tmp_path / "zero.csv"]
    _one_line(capsys, argv, "row 3: handle_qw/qx/qy/qz: a zero quaternion")
    # the mug's inner wall at x = 19 mm, approached along +x: the line meets the far outer
    # wall 41 mm before it (the cup cannot reach the target; it sealed there before)
    mug = next((files / "my-dataset").glob("mug.stl"))
    _one_line(capsys, ["suction", mug, "--point", "0.019", "0", "0.027", "--approach", "1",
                       "0", "0"], "before the target")  # fmt: skip


def test_a_run_is_not_read_against_an_edited_dataset(files, capsys, tmp_path):
    folder = _dataset(files, "edited", lambda d: None)
    out = tmp_path / "run"
    argv = ["label", folder, "--out", out, "--models", "point", "--robust", "1", "--quiet"]
    assert cli.main([str(a) for a in argv]) == 0
    capsys.readouterr()
    _rewrite(folder, lambda L: [L[0], L[1].replace(",1.0,", ",0.0,", 1), *L[2:]])
    needle = "was edited after"
    _one_line(capsys, ["evaluate", folder, "--results", out], "--results:", needle)
    _one_line(capsys, ["export", out, tmp_path / "p.csv"], needle)
    _one_line(capsys, ["report", out, "--out", tmp_path / "r.html"], needle)


def test_a_finely_meshed_round_object_has_stable_poses():
    """Issue 20: a mesh whose hull has 5,120 faces failed in plan with
    ModuleNotFoundError: fast_simplification (trimesh's decimation, now a dependency)."""
    import trimesh

    import wrenchspace as ws

    ball = ws.GraspableObject(trimesh.creation.icosphere(4, 0.03), 0.1)
    assert len(ball.mesh.convex_hull.faces) > 2000
    T, p = ball.stable_poses()
    assert len(T) >= 1 and p.sum() == pytest.approx(1.0)


def test_a_cup_of_ten_million_vertices_is_refused_before_allocating(files, capsys, tmp_path):
    import json

    from wrenchspace.grippers import BELLOWS_20MM

    cup = BELLOWS_20MM.to_dict() | {"vertices": 10**7}
    (tmp_path / "cup.json").write_text(json.dumps(cup))
    mug = files / "my-dataset" / "mug.stl"
    argv = ["suction", mug, "--point", "-0.03", "0", "0.03", "--approach", "1", "0", "0"]
    _one_line(capsys, [*argv, "--cup", tmp_path / "cup.json"], "cup.json: vertices: at most 256")


def test_an_output_under_a_file_is_refused_before_any_work(files, capsys):
    under = files / "binary.dat"
    ds = files / "my-dataset"
    cases = [
        (["tactile", "--example", "--write-example", under / "s.json"], "--write-example"),
        (["prehension", "--write-example", under / "study"], "--write-example"),
        (["evaluate", ds, "--models", "point", "--predictions", under / "p.csv"], "--predictions"),
        (["evaluate", ds, "--models", "point", "--plot", under / "p.png"], "--plot"),
        (["demo", "--out", under / "demo"], "--out"),
        (["label", ds, "--out", under / "run"], "--out"),
        (["plan", "--object", "mug", "--out", under / "plans.json"], "--out"),
        (["objects", "--export", under / "meshes"], "--export"),
    ]
    for argv, flag in cases:
        _one_line(capsys, argv, f"{flag}: cannot write", "is not a folder")
