"""The interactive 3D views (:mod:`wrenchspace.view`): what a page holds, that it is one
self-contained file, and that headless Chromium draws the object, the pads and the patches
(issue 18), with controls that show the picture comes from the page's own renderer."""

from __future__ import annotations

import base64
import json
import re

import numpy as np
import pytest
import trimesh

import wrenchspace as ws
from conftest import require_browser, screenshot
from wrenchspace.closing import close_jaws
from wrenchspace.planning import plan_grasps
from wrenchspace.view import grasp_view, plan_view, write_view

SIZE = (1200, 760)


@pytest.fixture(scope="module")
def cube_view(tmp_path_factory):
    """A 30 mm cube squeezed across x, its closing and its page."""
    obj = ws.GraspableObject.from_mesh(trimesh.creation.box([0.03] * 3), mass=0.1, mu=0.8)
    grasp = ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, -1])
    closing = close_jaws(obj, grasp, ws.YUMI)
    page = grasp_view(obj, grasp, ws.YUMI, tmp_path_factory.mktemp("view") / "g.html", closing)
    return obj, closing, page


def _data(page) -> dict:
    text = re.search(r'id="ws-data">(.*?)</script>', page.read_text(), re.S).group(1)
    return json.loads(text.replace("<\\/", "</"))


def _floats(b64: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(b64), dtype="<f4")


def test_a_grasp_page_holds_its_layers_and_nothing_from_elsewhere(cube_view):
    obj, closing, page = cube_view
    text = page.read_text()
    assert text.startswith("<!DOCTYPE html>") and "http://" not in text and "https://" not in text
    layers = {layer["name"]: layer for layer in _data(page)["scenes"][0]["layers"]}
    assert list(layers) == [
        "object",
        "gripper: commanded (open)",
        "gripper: settled (closed)",
        "gripper: contact patches (pressure)",
    ]
    tri = _floats(layers["object"]["tri"]).reshape(-1, 3, 3)
    np.testing.assert_allclose(tri, obj.mesh.triangles, atol=1e-7)  # float32 of the mesh
    # the settled pads: 5 boxes (2 pads, 2 fingers, palm) of 12 triangles and 12 edges
    assert _floats(layers["gripper: settled (closed)"]["tri"]).size == 5 * 12 * 9
    assert _floats(layers["gripper: commanded (open)"]["lines"]).size == 5 * 12 * 6
    # the patches' colours are the pressure map of their pressures (a flat face pressed by
    # a flat pad: one uniform pressure, the peak, so every triangle is the map's top)
    col = np.frombuffer(
        base64.b64decode(layers["gripper: contact patches (pressure)"]["col"]), "u1"
    )
    n = sum(p.n_triangles for p in closing.patches)
    assert col.size == 3 * n
    top = np.round(255 * np.array(ws.plotting.pyplot().get_cmap("inferno")(1.0)[:3]))
    np.testing.assert_allclose(col.reshape(-1, 3), np.tile(top, (n, 1)), atol=1)
    peak = max(float(p.pressures.max()) for p in closing.patches)
    assert _data(page)["scenes"][0]["pressure"] == pytest.approx([0.0, peak])


def test_bad_view_inputs_are_named(tmp_path):
    with pytest.raises(ws.InvalidInputError, match=r"view: expected an \.html file"):
        write_view([], tmp_path / "v.png", "x")
    with pytest.raises(ws.InvalidInputError, match="nothing to show"):
        write_view([], tmp_path / "v.html", "x")


def test_a_plan_page_has_a_scene_per_pose_and_model_on_the_table(tmp_path):
    from wrenchspace.bundled import bundled

    obj = bundled("vase")
    plan = plan_grasps(obj, ws.YUMI, ["point", "6dfc"], poses=2, candidates=12, robust=1, rng=0)
    data = _data(plan_view(plan, obj, ws.YUMI, tmp_path / "p.html"))
    titles = [s["title"] for s in data["scenes"]]
    assert titles == [
        f"vase, pose {p.index} (p = {p.probability:.2f}): {m}"
        for p in plan.poses
        for m in plan.models
    ]
    for scene, (pose, model) in zip(
        data["scenes"], [(p, m) for p in plan.poses for m in plan.models], strict=True
    ):
        names = [layer["name"] for layer in scene["layers"]]
        assert names[0] == "object" and names[-1] == "table z = 0"
        ranks = {n.split(":")[0] for n in names[1:-1]}
        assert ranks == {f"#{r} Q = {x.q:.2f}" for r, x in enumerate(pose.grasps[model], 1)}
        # the object rests on the table: its lowest point at z = 0 in the pose's frame
        tri = _floats(scene["layers"][0]["tri"]).reshape(-1, 3)
        assert tri[:, 2].min() == pytest.approx(0.0, abs=1e-6)


def _colour_counts(img: np.ndarray) -> tuple[int, int]:
    """Pixels of the object (neutral greys, darker than the background) and of the settled
    gripper (red: its translucent boxes and edges) on the canvas (860 x 640 px at the
    page's top left, below the title; the legend and colour bar are beside it)."""
    img = img[70:690, 20:860]
    r, g, b = (img[..., k].astype(int) for k in range(3))
    grey = (abs(r - g) <= 6) & (abs(g - b) <= 6) & (r >= 80) & (r <= 200)
    red = (r - g > 30) & (r - b > 30)
    return int(grey.sum()), int(red.sum())


def _with_hidden(page, tmp_path, names: set[str], out: str):
    """The page with the layers ``names`` hidden when it opens."""
    data = _data(page)
    for layer in data["scenes"][0]["layers"]:
        if layer["name"] in names:
            layer["visible"] = False
    text = re.sub(
        r'(id="ws-data">)(.*?)(</script>)',
        lambda m: m.group(1) + json.dumps(data).replace("</", "<\\/") + m.group(3),
        page.read_text(),
        flags=re.S,
    )
    path = tmp_path / out
    path.write_text(text)
    return path


def test_the_view_renders_in_headless_chromium(cube_view, tmp_path):
    browser = require_browser()
    _, _, page = cube_view
    shot = screenshot(browser, page, tmp_path / "view.png", tmp_path, SIZE)
    assert shot.shape == (SIZE[1], SIZE[0], 3)
    grey, red = _colour_counts(shot)
    assert grey > 20_000 and red > 5_000  # the cube fills ~1/4 of the canvas, the pads less
    # controls: without the gripper the red goes, without the object the grey goes, so
    # the counts above see what the page's renderer drew from its data
    gripper = {"gripper: settled (closed)", "gripper: contact patches (pressure)"}
    bare = screenshot(browser, _with_hidden(page, tmp_path, gripper, "a.html"), tmp_path / "a.png",
                      tmp_path, SIZE)  # fmt: skip
    assert _colour_counts(bare)[1] < 50 and _colour_counts(bare)[0] > 20_000
    empty = screenshot(browser, _with_hidden(page, tmp_path, {"object"}, "b.html"),
                       tmp_path / "b.png", tmp_path, SIZE)  # fmt: skip
    assert _colour_counts(empty)[0] < 0.2 * grey and _colour_counts(empty)[1] > 5_000


def test_cli_view_options(tmp_path, capsys):
    from wrenchspace import cli

    mesh = tmp_path / "box.stl"
    trimesh.creation.box([0.03] * 3).export(mesh)
    page = tmp_path / "g.html"
    argv = ["grasp", str(mesh), "--center", "0", "0", "0", "--axis", "1", "0", "0"]
    assert cli.main([*argv, "--view", str(page), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["view"] == str(page)
    assert [s["title"] for s in _data(page)["scenes"]] == ["box: grasp at [0.0, 0.0, 0.0] mm"]
    small = ["--candidates", "8", "--robust", "1", "--poses", "1", "--quiet"]
    assert cli.main(["plan", "--object", "vase", *small, "--view", str(tmp_path / "p.html")]) == 0
    assert "3D view:" in capsys.readouterr().out
    assert _data(tmp_path / "p.html")["scenes"][0]["title"].startswith("vase, pose 0")
    # a suction plan on a light 60 mm cube (flat faces seal away from their edges: of
    # twenty targets some hold, so one is drawn, whatever the machine's rounding)
    cube = tmp_path / "cube.stl"
    trimesh.creation.box([0.06] * 3).export(cube)
    suction = ["plan", str(cube), "--gripper", "suction", "--mass", "0.01", "--candidates",
               "20", "--robust", "1", "--poses", "1", "--quiet"]  # fmt: skip
    assert cli.main([*suction, "--view", str(tmp_path / "s.html")]) == 0
    layers = _data(tmp_path / "s.html")["scenes"][0]["layers"]
    assert any(layer["name"].endswith("cup ring and approach") for layer in layers)
    capsys.readouterr()
    # --plot on a suction plan names the option that shows one
    assert cli.main([*suction, "--plot", str(tmp_path / "s.png")]) == 2
    assert "show a suction plan with --view FILE.html" in capsys.readouterr().err
    assert not (tmp_path / "s.png").exists()
    out = ["--out", str(tmp_path / "plans.json"), "--view", str(tmp_path / "x.html")]
    assert cli.main(["plan", "--object", "vase", *small, *out]) == 2
    assert "--view: shows one plan; not with --out FILE.json|.csv" in capsys.readouterr().err
    assert cli.main([*argv, "--view", str(tmp_path / "g.png")]) == 2
    assert "view: expected an .html file" in capsys.readouterr().err


def test_a_fine_mesh_is_shown_decimated(tmp_path, monkeypatch):
    """A page draws at most VIEW_MAX_TRIANGLES object triangles (display only): a finer
    mesh is decimated by vertex clustering, keeping its shape (a sphere stays a sphere of
    the same radius and area) and saying so in the legend."""
    import wrenchspace.view as view

    mesh = trimesh.creation.icosphere(6, radius=0.02)  # 81,920 faces
    tri = view.display_triangles(mesh.vertices, mesh.faces, 20_000)
    assert 5_000 < len(tri) <= 20_000
    r = np.linalg.norm(tri.reshape(-1, 3), axis=1)
    assert np.all(np.abs(r - 0.02) < 0.02 * 0.01)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    assert area.sum() == pytest.approx(4 * np.pi * 0.02**2, rel=0.02)
    small = view.display_triangles(mesh.vertices, mesh.faces, 10**6)
    np.testing.assert_array_equal(small, mesh.triangles)  # below the limit: as it is
    obj = ws.GraspableObject.from_mesh(mesh, mass=0.1)
    monkeypatch.setattr(view, "VIEW_MAX_TRIANGLES", 20_000)
    page = grasp_view(obj, ws.ParallelJawGrasp([0, 0, 0], [1, 0, 0]), ws.YUMI, tmp_path / "v.html")
    name = _data(page)["scenes"][0]["layers"][0]["name"]
    assert name.startswith("object (shown with ") and "of its 81,920 triangles" in name
