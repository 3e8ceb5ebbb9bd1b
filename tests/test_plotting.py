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
