"""Interactive 3D views: one self-contained HTML page per grasp, plan or set of cases.

The page holds its geometry (float32 triangles and segments, base64) and a small canvas
renderer of its own (painter's algorithm, flat shading, orthographic camera), so that it
works offline and without WebGL: drag to rotate, wheel to zoom, double-click to reset;
each layer (the object, the commanded and the settled gripper, the contact patches
coloured by pressure, the table) is shown or hidden from the legend, and a menu picks the
scene when there are several (a plan's poses and models, a report's cases).

- :func:`grasp_view`: a parallel-jaw grasp and its closing (``wrenchspace grasp --view``);
- :func:`plan_view`: a plan's top grasps in each stable pose, on the table
  (``wrenchspace plan --view``);
- :func:`cases_view`: grasps of a grasp model with a title each, jaws or suction cups
  (``wrenchspace report --view``: the worst cases);
- :func:`write_view`: any :class:`Scene` list.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidInputError

__all__ = ["Layer", "Scene", "cases_view", "grasp_view", "plan_view", "write_view"]

#: Colours of the layers (RGB in [0, 1]).
OBJECT_COLOUR = (0.72, 0.72, 0.72)
COMMANDED_COLOUR = (0.35, 0.45, 0.6)
TABLE_COLOUR = (0.6, 0.45, 0.3)
RANK_COLOURS = ((0.84, 0.15, 0.16), (1.0, 0.5, 0.05), (0.17, 0.63, 0.17), (0.58, 0.4, 0.74))
PRESSURE_MAP = "inferno"


@dataclass
class Layer:
    """What a scene draws, toggled as one from the legend.

    Attributes:
        name: the legend's entry.
        triangles: ``(m, 3, 3)`` filled triangles, metres (or ``None``).
        colours: ``(m, 3)`` one colour per triangle, or ``(3,)`` one for all (RGB, 0-1).
        alpha: the triangles' opacity.
        lines: ``(k, 2, 3)`` segments (or ``None``); line_colour their colour.
        dashed: draw the segments dashed.
        visible: shown when the page opens.
    """

    name: str
    triangles: NDArray | None = None
    colours: Any = OBJECT_COLOUR
    alpha: float = 1.0
    lines: NDArray | None = None
    line_colour: Sequence[float] = (0.2, 0.2, 0.2)
    dashed: bool = False
    visible: bool = True


@dataclass
class Scene:
    """One view: a title, its layers, a note under it, and the pressure range (pascals) of
    its coloured patches (``None``: no colour bar)."""

    title: str
    layers: list[Layer] = field(default_factory=list)
    note: str = ""
    pressure: tuple[float, float] | None = None


def _b64(a: NDArray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype=dtype).tobytes()).decode("ascii")


def _hex(rgb: Any) -> str:
    r, g, b = (round(255 * float(np.clip(c, 0, 1))) for c in rgb[:3])
    return f"#{r:02x}{g:02x}{b:02x}"


def _layer_data(layer: Layer) -> dict[str, Any]:
    out: dict[str, Any] = {
        "name": layer.name,
        "alpha": float(layer.alpha),
        "visible": bool(layer.visible),
        "dashed": bool(layer.dashed),
        "line": _hex(layer.line_colour),
    }
    if layer.triangles is not None and len(layer.triangles):
        tri = np.asarray(layer.triangles, dtype=float).reshape(-1, 3, 3)
        if not np.all(np.isfinite(tri)):
            raise InvalidInputError(f"view: layer {layer.name!r} has non-finite triangles")
        out["tri"] = _b64(tri, "<f4")
        col = np.asarray(layer.colours, dtype=float)
        if col.ndim == 1:
            out["colour"] = _hex(col)
            swatch = col
        else:
            out["col"] = _b64(np.round(255 * np.clip(col, 0, 1)), "u1")
            swatch = col.mean(axis=0)
        out["swatch"] = _hex(swatch)
    if layer.lines is not None and len(layer.lines):
        out["lines"] = _b64(np.asarray(layer.lines, dtype=float).reshape(-1, 2, 3), "<f4")
        out.setdefault("swatch", _hex(layer.line_colour))
    return out


def write_view(scenes: Sequence[Scene], path: str | Path, title: str) -> Path:
    """Write ``scenes`` as one self-contained interactive HTML page (no network, no WebGL).

    Raises:
        InvalidInputError: no scene, a path that is not ``.html``/``.htm`` or cannot be
            written.
    """
    path = Path(path)
    if path.suffix.lower() not in (".html", ".htm"):
        raise InvalidInputError(f"view: expected an .html file, got {str(path)!r}")
    if not scenes:
        raise InvalidInputError("view: nothing to show (no scene)")
    from .plotting import pyplot

    cmap = pyplot().get_cmap(PRESSURE_MAP)
    data = {
        "scenes": [
            {
                "title": s.title,
                "note": s.note,
                "layers": [_layer_data(layer) for layer in s.layers],
                "pressure": None if s.pressure is None else [float(v) for v in s.pressure],
            }
            for s in scenes
        ],
        "gradient": [_hex(cmap(x)) for x in np.linspace(0, 1, 9)],
    }
    text = json.dumps(data).replace("</", "<\\/")
    page = _PAGE.replace("@TITLE@", html.escape(title)).replace("@DATA@", text)
    page = page.replace("@SCRIPT@", _SCRIPT)
    try:
        path.write_text(page, encoding="utf-8")
    except OSError as exc:
        raise InvalidInputError(f"view: cannot write {str(path)!r} ({exc})") from None
    return path


# ------------------------------------------------------------------ layers of a grasp


def _boxes(gripper: Any, grasp: Any, opening: float, offset: float, T: NDArray) -> NDArray:
    """``(k, 8, 3)`` the corners of the gripper's boxes
    (:func:`~wrenchspace.plotting.gripper_box_corners`), placed by ``T``."""
    from .plotting import gripper_box_corners

    return gripper_box_corners(gripper, grasp, opening, offset) @ T[:3, :3].T + T[:3, 3]


#: Corner indices of a box's 12 triangles (corners as the edges' :data:`~wrenchspace.
#: plotting.BOX_EDGES` order them).
_FACES = np.array(
    [
        (0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
        (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3),
    ]
)  # fmt: skip


#: The most object triangles a page draws; a finer mesh is shown decimated (display only:
#: the analysis uses every face), so that the page stays small and turns smoothly.
VIEW_MAX_TRIANGLES = 60_000


def display_triangles(vertices: NDArray, faces: NDArray, limit: int) -> NDArray:
    """``(m, 3, 3)`` the mesh's triangles, or, past ``limit`` faces, those of the mesh
    decimated by vertex clustering: vertices merged within cubic cells (each cell's mean),
    faces that collapse dropped, the cell size grown until at most ``limit`` remain."""
    v, f = np.asarray(vertices, dtype=float), np.asarray(faces, dtype=np.int64)
    if len(f) <= limit:
        return v[f]
    lo, span = v.min(axis=0), float(np.ptp(v, axis=0).max())
    cells = max(2, int(np.sqrt(limit / 2.0)))  # a closed surface of n^2 cells: ~2 n^2 faces
    while True:
        key = np.floor((v - lo) / (span / cells) - 1e-12).astype(np.int64)
        _, cell, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        cell = cell.reshape(-1)
        centre = np.zeros((len(counts), 3))
        np.add.at(centre, cell, v)
        centre /= counts[:, None]
        merged = cell[f]  # each face's corners as cells
        keep = (merged[:, 0] != merged[:, 1]) & (merged[:, 1] != merged[:, 2])
        keep &= merged[:, 0] != merged[:, 2]
        merged = merged[keep]
        first = np.unique(np.sort(merged, axis=1), axis=0, return_index=True)[1]
        kept = merged[np.sort(first)]  # one face per triple of cells, in mesh order
        if len(kept) <= limit or cells <= 2:
            return centre[kept]
        cells = int(cells * np.sqrt(limit / len(kept)) * 0.95)


def _object_layer(mesh: Any, T: NDArray, name: str = "object") -> Layer:
    tri = display_triangles(mesh.vertices, mesh.faces, VIEW_MAX_TRIANGLES)
    if len(tri) < len(mesh.faces):
        name = f"{name} (shown with {len(tri):,} of its {len(mesh.faces):,} triangles)"
    return Layer(name, tri @ T[:3, :3].T + T[:3, 3], OBJECT_COLOUR)


def _pressure_colours(patches: Sequence[Any], vmax: float) -> list[NDArray]:
    from .plotting import pyplot

    cmap = pyplot().get_cmap(PRESSURE_MAP)
    return [cmap(np.clip(p.pressures / vmax, 0, 1))[:, :3] for p in patches]


def _jaw_layers(
    gripper: Any, grasp: Any, closing: Any, T: NDArray, name: str, colour: Sequence[float],
    vmax: float, lift: float, commanded: Sequence[float] = COMMANDED_COLOUR,
) -> list[Layer]:  # fmt: skip
    """The commanded open gripper (dashed edges), the settled gripper (translucent boxes)
    and its contact patches coloured by pressure (up to ``vmax`` Pa), placed by ``T``."""
    from .plotting import BOX_EDGES

    boxes = _boxes(gripper, grasp, gripper.opening_for(grasp), 0.0, T)
    layers = [
        Layer(f"{name}: commanded (open)", lines=boxes[:, BOX_EDGES].reshape(-1, 2, 3),
              line_colour=commanded, dashed=True)
    ]  # fmt: skip
    if closing is None or closing.pads is None:
        return layers
    x0, x1 = closing.pads
    settled = _boxes(gripper, closing.grasp, x1 - x0, 0.5 * (x0 + x1), T)
    layers.append(
        Layer(f"{name}: settled (closed)", settled[:, _FACES].reshape(-1, 3, 3), colour,
              alpha=0.3, lines=settled[:, BOX_EDGES].reshape(-1, 2, 3), line_colour=colour)
    )  # fmt: skip
    if closing.patches:
        R, t = T[:3, :3], T[:3, 3]
        tri = [(p.triangles - lift * p.normals[:, None, :]) @ R.T + t for p in closing.patches]
        cols = _pressure_colours(closing.patches, vmax)
        layers.append(
            Layer(f"{name}: contact patches (pressure)", np.vstack(tri), np.vstack(cols))
        )
    return layers


def _suction_layers(cup: Any, grasp: Any, T: NDArray, name: str, colour: Sequence[float]) -> Layer:
    from .geometry import contact_frame

    R, _ = contact_frame(grasp.point, grasp.approach)
    t = np.linspace(0.0, 2 * np.pi, 49)
    ring = grasp.point + cup.radius * (np.outer(np.cos(t), R[:, 0]) + np.outer(np.sin(t), R[:, 1]))
    segs = np.stack([ring[:-1], ring[1:]], axis=1)
    stem = np.array([[grasp.point - 2 * cup.height * grasp.approach, grasp.point]])
    segs = np.vstack([segs, stem]) @ T[:3, :3].T + T[:3, 3]
    return Layer(f"{name}: cup ring and approach", lines=segs, line_colour=colour)


def _table_layer(points: NDArray) -> Layer:
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = 0.15 * float(np.max(hi - lo))
    (x0, y0), (x1, y1) = lo[:2] - pad, hi[:2] + pad
    quad = np.array(
        [[[x0, y0, 0], [x1, y0, 0], [x1, y1, 0]], [[x0, y0, 0], [x1, y1, 0], [x0, y1, 0]]]
    )
    return Layer("table z = 0", quad, TABLE_COLOUR, alpha=0.25)


def _peak(closings: Sequence[Any]) -> float:
    ps = [
        float(p.pressures.max())
        for c in closings
        if c is not None and c.patches
        for p in c.patches
    ]
    return max(ps) if ps else 1.0


def _lift(mesh: Any) -> float:
    return 2e-3 * float(np.max(np.ptp(np.asarray(mesh.vertices), axis=0)))


def _closing_note(closing: Any) -> str:
    if closing is None:
        return ""
    turned = np.degrees(closing.turned)
    return f"closing: {closing.outcome}, turned {turned:.1f} deg ({closing.reason})"


def grasp_view(
    obj: Any, grasp: Any, gripper: Any, path: str | Path, closing: Any = None, title: str = ""
) -> Path:
    """Write a parallel-jaw grasp on ``obj`` as an interactive page: the object, the
    commanded open gripper, and where the hand ends up once the jaws have closed on the
    free object with the patches coloured by pressure (``closing``, a
    :class:`~wrenchspace.closing.Closing`; closed here with the default settling if
    ``None``)."""
    if closing is None:
        from .closing import close_jaws

        closing = close_jaws(obj, grasp, gripper)
    T = np.eye(4)
    vmax = _peak([closing])
    scene = Scene(
        title or f"{obj.name}: grasp at {np.round(1e3 * grasp.center, 1).tolist()} mm",
        [_object_layer(obj.mesh, T), *_jaw_layers(gripper, grasp, closing, T, "gripper",
                                                   RANK_COLOURS[0], vmax, _lift(obj.mesh))],
        _closing_note(closing) + " - object frame, metres",
        (0.0, vmax) if closing.patches else None,
    )  # fmt: skip
    return write_view([scene], path, scene.title)


def plan_view(plan: Any, obj: Any, gripper: Any, path: str | Path) -> Path:
    """Write a :class:`~wrenchspace.planning.Plan` as an interactive page: a scene per
    stable pose and model, the object on its table with the top grasps in rank colours,
    each commanded and settled (closed with the plan's ``settle``); for a suction cup
    (``gripper``), each target's ring and approach."""
    from .closing import close_jaws
    from .grasps import SuctionGrasp

    settle = plan.settings.get("settle", "quasi-static")
    lift = _lift(obj.mesh)
    scenes = []
    for pose in plan.poses:
        for model in plan.models:
            top = pose.grasps[model]
            T = np.asarray(pose.transform, dtype=float)
            layers = [_object_layer(obj.mesh, T)]
            closings = [
                None
                if isinstance(x.grasp, SuctionGrasp)
                else close_jaws(obj, x.grasp, gripper, settle=settle)
                for x in top
            ]
            vmax = _peak(closings)
            for rank, (x, c) in enumerate(zip(top, closings, strict=True), 1):
                colour = RANK_COLOURS[(rank - 1) % len(RANK_COLOURS)]
                name = f"#{rank} Q = {x.q:.2f}"
                if isinstance(x.grasp, SuctionGrasp):
                    layers.append(_suction_layers(gripper, x.grasp, T, name, colour))
                else:
                    layers += _jaw_layers(gripper, x.grasp, c, T, name, colour, vmax, lift, colour)
            layers.append(_table_layer(np.asarray(obj.mesh.vertices) @ T[:3, :3].T + T[:3, 3]))
            note = "table frame, metres" if top else "no grasp holds in this pose"
            scenes.append(
                Scene(
                    f"{plan.object}, pose {pose.index} (p = {pose.probability:.2f}): {model}",
                    layers,
                    note,
                    (0.0, vmax) if any(c is not None and c.patches for c in closings) else None,
                )
            )
    return write_view(scenes, path, f"{plan.object}: planned grasps")


def cases_view(cases: Sequence[tuple[str, Any, Any, Any]], path: str | Path, title: str) -> Path:
    """Write grasps of grasp models as an interactive page, a scene each: ``cases`` holds
    ``(title, model, obj, grasp)`` with a :mod:`~wrenchspace.grasp_models` model (its jaw
    gripper closes on the object; a suction cup's ring and approach are drawn)."""
    from .grasps import SuctionGrasp

    scenes = []
    for name, model, obj, grasp in cases:
        T = np.eye(4)
        layers = [_object_layer(obj.mesh, T)]
        if isinstance(grasp, SuctionGrasp):
            layers.append(_suction_layers(model.cup, grasp, T, "suction", RANK_COLOURS[0]))
            scenes.append(Scene(name, layers, "object frame, metres"))
            continue
        from .closing import close_jaws

        c = close_jaws(obj, grasp, model.gripper)
        vmax = _peak([c])
        layers += _jaw_layers(model.gripper, grasp, c, T, "gripper", RANK_COLOURS[0], vmax,
                              _lift(obj.mesh))  # fmt: skip
        scenes.append(Scene(name, layers, _closing_note(c), (0.0, vmax) if c.patches else None))
    if not scenes:
        raise InvalidInputError("view: no case to show")
    return write_view(scenes, path, title)


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>@TITLE@</title>
<style>
body { font-family: sans-serif; margin: 12px; color: #222; background: #fff; }
#ws-main { display: flex; gap: 14px; align-items: flex-start; }
#ws-canvas { border: 1px solid #ccc; background: #f7f7f7; cursor: grab; }
#ws-side { width: 300px; font-size: 13px; }
#ws-side label { display: block; margin: 3px 0; }
.sw { display: inline-block; width: 12px; height: 12px; margin-right: 5px;
      vertical-align: middle; border: 1px solid #888; }
#ws-bar { height: 12px; margin-top: 4px; border: 1px solid #888; }
h1 { font-size: 17px; margin: 0 0 4px 0; }
#ws-note, .help { color: #555; font-size: 12px; margin: 2px 0 8px 0; }
</style></head><body>
<h1 id="ws-title"></h1>
<p id="ws-note"></p>
<div id="ws-main">
<canvas id="ws-canvas" width="860" height="640"></canvas>
<div id="ws-side">
<select id="ws-scene"></select>
<div id="ws-layers"></div>
<div id="ws-scale"></div>
<p class="help">Drag to rotate, wheel to zoom, double-click to reset the view.</p>
</div></div>
<script type="application/json" id="ws-data">@DATA@</script>
<script>@SCRIPT@</script>
</body></html>
"""

_SCRIPT = r"""
(function () {
  "use strict";
  var DATA = JSON.parse(document.getElementById("ws-data").textContent);
  var canvas = document.getElementById("ws-canvas");
  var ctx = canvas.getContext("2d");
  function bytes(b64) {
    var s = atob(b64), u = new Uint8Array(s.length);
    for (var i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
    return u;
  }
  function floats(b64) { return new Float32Array(bytes(b64).buffer); }
  function rgb(hex) {
    return [parseInt(hex.substr(1, 2), 16), parseInt(hex.substr(3, 2), 16),
            parseInt(hex.substr(5, 2), 16)];
  }
  var scenes = DATA.scenes.map(function (s) {
    return {title: s.title, note: s.note, pressure: s.pressure,
      layers: s.layers.map(function (l) {
        return {name: l.name, alpha: l.alpha, visible: l.visible, dashed: l.dashed,
          line: l.line, swatch: l.swatch, tri: l.tri ? floats(l.tri) : null,
          col: l.col ? bytes(l.col) : null, colour: l.colour ? rgb(l.colour) : null,
          lines: l.lines ? floats(l.lines) : null};
      })};
  });
  var scene = null, yaw = -0.7, pitch = 0.45, zoom = 1, centre = [0, 0, 0], radius = 1;

  function fit() {
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    scene.layers.forEach(function (l) {
      [l.tri, l.lines].forEach(function (a) {
        if (!a) return;
        for (var i = 0; i < a.length; i += 3)
          for (var k = 0; k < 3; k++) {
            lo[k] = Math.min(lo[k], a[i + k]); hi[k] = Math.max(hi[k], a[i + k]);
          }
      });
    });
    centre = [0, 1, 2].map(function (k) { return 0.5 * (lo[k] + hi[k]); });
    radius = 0.5 * Math.max(1e-9, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
  }
  function project(a) {  // world (z up) to screen x, y and depth (larger: nearer)
    var cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    var s = zoom * Math.min(canvas.width, canvas.height) / (2.1 * radius);
    var n = a.length / 3, out = new Float32Array(3 * n);
    for (var i = 0; i < n; i++) {
      var x = a[3 * i] - centre[0], y = a[3 * i + 1] - centre[1], z = a[3 * i + 2] - centre[2];
      var u = cy * x - sy * y, w0 = -(sy * x + cy * y);
      var v = cp * z - sp * w0, w = sp * z + cp * w0;
      out[3 * i] = 0.5 * canvas.width + s * u;
      out[3 * i + 1] = 0.5 * canvas.height - s * v;
      out[3 * i + 2] = w;
    }
    return out;
  }
  function draw() {
    ctx.fillStyle = "#f7f7f7";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    var items = [];
    scene.layers.forEach(function (l) {
      if (!l.visible || !l.tri) return;
      var p = project(l.tri);
      for (var t = 0; t < p.length / 9; t++) items.push([l, p, t]);
    });
    function depth(it) {
      var p = it[1], o = 9 * it[2];
      return p[o + 2] + p[o + 5] + p[o + 8];
    }
    items.forEach(function (it) { it.push(depth(it)); });
    items.sort(function (a, b) { return a[3] - b[3]; });
    items.forEach(function (it) {
      var l = it[0], p = it[1], t = it[2], o = 9 * t;
      var ax = p[o + 3] - p[o], ay = p[o + 4] - p[o + 1], az = p[o + 5] - p[o + 2];
      var bx = p[o + 6] - p[o], by = p[o + 7] - p[o + 1], bz = p[o + 8] - p[o + 2];
      var nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
      var shade = 0.45 + 0.55 * Math.abs(nz) / (Math.hypot(nx, ny, nz) || 1);
      var c = l.col ? [l.col[3 * t], l.col[3 * t + 1], l.col[3 * t + 2]] : l.colour;
      var style = "rgba(" + Math.round(c[0] * shade) + "," + Math.round(c[1] * shade) + "," +
        Math.round(c[2] * shade) + "," + l.alpha + ")";
      ctx.beginPath();
      ctx.moveTo(p[o], p[o + 1]); ctx.lineTo(p[o + 3], p[o + 4]); ctx.lineTo(p[o + 6], p[o + 7]);
      ctx.closePath();
      ctx.fillStyle = style;
      ctx.fill();
      if (l.alpha >= 1) { ctx.strokeStyle = style; ctx.lineWidth = 0.6; ctx.stroke(); }
    });
    scene.layers.forEach(function (l) {
      if (!l.visible || !l.lines) return;
      var p = project(l.lines);
      ctx.strokeStyle = l.line;
      ctx.lineWidth = 1.4;
      ctx.setLineDash(l.dashed ? [5, 4] : []);
      ctx.beginPath();
      for (var i = 0; i < p.length; i += 6) {
        ctx.moveTo(p[i], p[i + 1]); ctx.lineTo(p[i + 3], p[i + 4]);
      }
      ctx.stroke();
    });
    ctx.setLineDash([]);
  }
  function legend() {
    var box = document.getElementById("ws-layers");
    box.innerHTML = "";
    scene.layers.forEach(function (l) {
      var label = document.createElement("label"), check = document.createElement("input");
      check.type = "checkbox"; check.checked = l.visible;
      check.onchange = function () { l.visible = check.checked; draw(); };
      var sw = document.createElement("span");
      sw.className = "sw"; sw.style.background = l.swatch || "#fff";
      label.appendChild(check); label.appendChild(sw);
      label.appendChild(document.createTextNode(l.name));
      box.appendChild(label);
    });
    var scale = document.getElementById("ws-scale");
    scale.innerHTML = "";
    if (scene.pressure) {
      scale.innerHTML = "<p>contact pressure (kPa)</p><div id='ws-bar'></div>" +
        "<span>" + (scene.pressure[0] / 1e3).toPrecision(3) + "</span>" +
        "<span style='float:right'>" + (scene.pressure[1] / 1e3).toPrecision(3) + "</span>";
      document.getElementById("ws-bar").style.background =
        "linear-gradient(to right," + DATA.gradient.join(",") + ")";
    }
  }
  function show(k) {
    scene = scenes[k];
    document.getElementById("ws-title").textContent = scene.title;
    document.getElementById("ws-note").textContent = scene.note;
    fit(); legend(); draw();
  }
  var pick = document.getElementById("ws-scene");
  scenes.forEach(function (s, k) {
    var o = document.createElement("option"); o.value = k; o.textContent = s.title;
    pick.appendChild(o);
  });
  pick.style.display = scenes.length > 1 ? "block" : "none";
  pick.onchange = function () { show(+pick.value); };
  var drag = null;
  canvas.onmousedown = function (e) { drag = [e.clientX, e.clientY]; };
  window.onmouseup = function () { drag = null; };
  window.onmousemove = function (e) {
    if (!drag) return;
    yaw -= 0.01 * (e.clientX - drag[0]);
    pitch = Math.max(-1.57, Math.min(1.57, pitch + 0.01 * (e.clientY - drag[1])));
    drag = [e.clientX, e.clientY];
    draw();
  };
  canvas.onwheel = function (e) {
    e.preventDefault();
    zoom *= Math.exp(-0.0015 * e.deltaY);
    draw();
  };
  canvas.ondblclick = function () { yaw = -0.7; pitch = 0.45; zoom = 1; draw(); };
  show(0);
})();
"""
