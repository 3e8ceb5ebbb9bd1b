"""Figures: the projection of a friction ellipsoid, and the patch and cone plots."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from wrenchspace.errors import InvalidInputError
from wrenchspace.grasps import ParallelJawGrasp
from wrenchspace.grippers import YUMI
from wrenchspace.jaws import jaw_contacts
from wrenchspace.limit_surface import LimitSurface
from wrenchspace.objects import GraspableObject
from wrenchspace.plotting import grasp_figure, plot_friction_cone, plot_patches, pyplot

plt = pyplot()  # the Agg back end unless one was chosen


def test_cone_projection_extents_match_the_ellipsoid():
    # A diagonal ellipsoid with semi-axes s: its projection onto (f_x, f_z, tau_z) at
    # closing force f spans f * (c_i +- s_i) on each axis.
    s = np.array([0.5, 0.4, 0.3, 0.002, 0.003, 0.004])
    ls = LimitSurface(np.diag(1 / s**2), 6, 1e-3, 0.01, "least-squares", 0.0)
    fN = np.array([0, 0, 1.0, 0, 0, 0])
    ax = plot_friction_cone(ls, fN, 10.0, axes=(0, 2, 5), forces=(1.0,))
    lines = np.concatenate([np.asarray(seg) for seg in ax.collections[0]._segments3d])
    np.testing.assert_allclose(lines.min(axis=0), [-5.0, 7.0, -0.04], rtol=0.02, atol=1e-3)
    np.testing.assert_allclose(lines.max(axis=0), [5.0, 13.0, 0.04], rtol=0.02, atol=1e-3)
    plt.close("all")
    with pytest.raises(InvalidInputError, match="axes"):
        plot_friction_cone(ls, fN, 10.0, axes=(0, 0, 5))


def test_patch_plot_and_grasp_figure(tmp_path):
    obj = GraspableObject.from_mesh(trimesh.creation.icosphere(3, radius=0.015), mass=0.1)
    jc = jaw_contacts(obj, ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1]), YUMI, rng=0)
    ax = plot_patches(obj.mesh, jc.patches[:1])
    assert len(ax.collections) == 2  # the mesh around the patch, and the patch
    plt.close("all")
    path = grasp_figure(jc, obj.mesh, tmp_path / "f.png")
    assert path.stat().st_size > 10_000
    with pytest.raises(InvalidInputError, match="cannot write"):
        grasp_figure(jc, obj.mesh, tmp_path / "missing" / "f.png")


def test_figures_say_what_a_reader_needs(tmp_path, monkeypatch):
    """Issue 18: each figure names what it shows (the texts below are its legends, titles
    and labels)."""
    import wrenchspace.plotting as plotting
    from wrenchspace.bundled import bundled
    from wrenchspace.grippers import ParallelJawGripper
    from wrenchspace.planning import plan_grasps

    # the cone projection names its closing forces and its frame
    s = np.array([0.5, 0.4, 0.3, 0.002, 0.003, 0.004])
    ls = LimitSurface(np.diag(1 / s**2), 6, 1e-3, 0.01, "least-squares", 0.0)
    ax = plot_friction_cone(ls, np.array([0, 0, 1.0, 0, 0, 0]), 20.0)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == ["$f_C$ = 5 N", "$f_C$ = 10 N", "$f_C$ = 15 N", "$f_C$ = 20 N"]
    assert "patch frame" in ax.get_title()
    # a saturated pad's patch says so, with what the elastic pad makes
    soft = ParallelJawGripper(modulus=1e4, max_force=20.0)
    ball = GraspableObject.from_mesh(trimesh.creation.icosphere(3, radius=0.015), mass=0.1)
    jc = jaw_contacts(ball, ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1]), soft, rng=0)
    assert jc.patches[0].saturated
    title = plot_patches(ball.mesh, jc.patches[:1]).get_title()
    assert "pad saturated" in title and f"{jc.patches[0].elastic_force:.3g} of 20 N" in title
    assert "pad saturated" not in plot_patches(ball.mesh, [_unsaturated(ball)]).get_title()
    plt.close("all")
    # plan panels: rank, Q and interval in the legend, the table, and a note when empty
    saved = []
    monkeypatch.setattr(plotting, "save_figure", lambda fig, path, dpi=0: saved.append(fig))
    obj = bundled("vase")
    plan = plan_grasps(obj, YUMI, "6dfc", poses=2, candidates=12, robust=1, rng=0)
    plotting.plan_figure(plan, obj.mesh, YUMI, tmp_path / "p.png", obj)
    for ax, pose in zip(saved[-1].axes, plan.poses, strict=True):
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        top = pose.grasps["6dfc"]
        want = [f"#{r} Q = {x.q:.2f} [{x.low:.2f}, {x.high:.2f}]" for r, x in enumerate(top, 1)]
        assert texts[: len(top)] == want and texts[-1] == "table z = 0"
    ax = plotting.plot_grasps(obj.mesh, [], YUMI, plan.poses[0].transform, empty="none holds")
    assert "none holds" in [t.get_text() for t in ax.texts]
    # the evaluation's x axis is a fraction of the grasps attempted
    y = np.array([1.0, 0.0, 1.0, 1.0])
    scores = np.array([[0.9], [0.2], [0.7], [0.4]])
    metrics = {"m": {"mAP": 1.0, "success_curve": np.array([1.0, 1.0, 1.0, 0.75])}}
    plotting.evaluation_figure(y, scores, ["m"], metrics, tmp_path / "e.png")
    assert saved[-1].axes[1].get_xlabel() == "fraction of grasps attempted (most reliable first)"
    # ICR: the surface, the prototype and the centre of mass are in the legend
    pts = np.asarray(ball.mesh.vertices)
    plotting.icr_figure(pts, [np.array([0, 1]), np.array([2])], np.array([0, 2]),
                        tmp_path / "i.png", "t", ball.mesh, ball.com)  # fmt: skip
    texts = [t.get_text() for t in saved[-1].axes[0].get_legend().get_texts()]
    assert texts == ["region 1: 2 vertices", "region 2: 1 vertex", "prototype contact",
                     "centre of mass"]  # fmt: skip


def _unsaturated(obj):
    jc = jaw_contacts(obj, ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1]), YUMI, rng=0)
    assert not jc.patches[0].saturated
    return jc.patches[0]
