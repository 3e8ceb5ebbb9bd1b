"""The 6DFC paper's pipeline as published (issue 15, item 3): the Point baseline at the
maximum normal force, the patch at the pads' largest depth, the plain least-squares fit,
the paper's reading of the grasp-rotation perturbation, and ``grasp --paper``."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from wrenchspace.contacts.area import (
    PAPER_SETTINGS,
    AtMaxForce,
    FrictionCone6D,
    Reach,
    SoftPointFromPatch,
    paper_model,
)
from wrenchspace.errors import InvalidInputError
from wrenchspace.grasps import ParallelJawGrasp
from wrenchspace.grippers import YUMI
from wrenchspace.jaws import jaw_contacts
from wrenchspace.objects import GraspableObject
from wrenchspace.patch import contact_patches
from wrenchspace.quality import load_margin
from wrenchspace.robust import Uncertainty, perturbed_samples

X = ParallelJawGrasp([0, 0, 0], [1, 0, 0], [0, 0, 1])
MU = 0.5


def test_paper_models_by_name():
    assert isinstance(paper_model("point"), SoftPointFromPatch)
    assert paper_model("point").at_max_force
    assert paper_model("reach") == Reach(k=10)
    assert paper_model("6dfc") == FrictionCone6D(fit="samples", calibrate=False)
    assert not paper_model("mfe").calibrate and paper_model("mfe").name == "mfe"
    with pytest.raises(InvalidInputError, match="model"):
        paper_model("6dfc-exact")
    assert PAPER_SETTINGS == {"settle": "none", "patch_depth": "max"}


def test_point_at_the_maximum_normal_force_cannot_give_way_along_the_axis():
    # Sec. V-A.1: the ellipsoid of the maximum normal force. Both pads push f_C,max, so a
    # load along the closing axis (which the 4D cone holds by one pad pushing less, up to
    # f_C,max) is not held at all; a tangential one still is, up to 2 mu f_C,max.
    obj = GraspableObject.from_mesh(trimesh.creation.box([0.04] * 3), mass=0.1, mu=MU)
    for at_max, axial in ((False, YUMI.max_force), (True, 0.0)):
        jc = jaw_contacts(obj, X, YUMI, SoftPointFromPatch(at_max_force=at_max), settle="none")
        assert isinstance(jc.grasp.contacts[0].model, AtMaxForce) == at_max
        got = load_margin(jc.grasp, np.array([1.0, 0, 0, 0, 0, 0]), cap=1e3).margin
        assert got == pytest.approx(axial, abs=1e-6)
        shear = load_margin(jc.grasp, np.array([0, 0, -1.0, 0, 0, 0]), cap=1e3).margin
        assert shear == pytest.approx(2 * MU * YUMI.max_force, rel=0.03)
        exact = load_margin(jc.grasp.exact(), np.array([1.0, 0, 0, 0, 0, 0]), cap=1e3)
        assert exact.margin == pytest.approx(axial, abs=1e-6)


def test_patch_at_the_largest_depth_is_the_papers():
    # Sec. IV-C.1: the pad "at its maximum depth of deformation". On a sphere of radius R
    # the pressed disc then has radius sqrt(2 R d_max) (here 1.5 mm deep: 7.7 mm), against
    # the 1 mm that carries 20 N; the pressures still add up to the closing force.
    R = 0.02
    obj = GraspableObject.from_mesh(trimesh.creation.icosphere(5, radius=R), mass=0.1)
    force = contact_patches(obj, X, YUMI)[0]
    deepest = contact_patches(obj, X, YUMI, depth="max")[0]
    # not saturated: at its largest depth the pad's springs push more than the force,
    # and the pressures are scaled down to it
    assert deepest.depth == pytest.approx(YUMI.max_depth) and not deepest.saturated
    assert deepest.elastic_force > YUMI.max_force
    # a force the full depth cannot carry: saturated, as when pressed to carry it
    assert contact_patches(obj, X, YUMI, 1e5, depth="max")[0].saturated
    assert contact_patches(obj, X, YUMI, 1e5)[0].saturated
    assert force.depth < YUMI.max_depth
    rim = np.max(np.linalg.norm(deepest.local_points[:, :2], axis=1))
    assert rim == pytest.approx(np.sqrt(2 * R * YUMI.max_depth), rel=0.03)
    assert deepest.area / force.area == pytest.approx(YUMI.max_depth / force.depth, rel=0.05)
    along = deepest.forces @ (deepest.normals @ deepest.closing)
    assert along == pytest.approx(YUMI.max_force, rel=1e-9)
    with pytest.raises(InvalidInputError, match="depth"):
        contact_patches(obj, X, YUMI, depth="deep")


def test_paper_rotation_is_a_random_axis_at_an_angle_growing_with_sigma_squared():
    # Sec. V-D.1: "a uniformly random 3D rotation with angle theta proportional to
    # sigma_r^2": doubling sigma_r quadruples the angle, whatever the axis.
    obj = GraspableObject.from_mesh(trimesh.creation.box([0.04] * 3), mass=0.1)
    for sigma in (0.003, 0.006):
        u = Uncertainty(sigma_r=sigma, rotation_per_square_metre=3333.0)
        samples = perturbed_samples(obj, X, u, 50, 0)
        cos = [(np.trace(X.rotation.T @ s.grasp.rotation) - 1) / 2 for s in samples]
        angles = np.arccos(np.clip(cos, -1, 1))
        np.testing.assert_allclose(angles, 3333.0 * sigma**2, rtol=1e-9)
    with pytest.raises(InvalidInputError, match="rotation_per_square_metre"):
        Uncertainty(rotation_per_square_metre=-1.0)


def test_cli_grasp_paper(tmp_path, capsys):
    from wrenchspace.cli import main

    path = tmp_path / "ball.stl"
    trimesh.creation.icosphere(4, radius=20.0).export(path)
    args = ["grasp", str(path), "--scale", "0.001", "--center", "0", "0", "0"]
    args += ["--axis", "1", "0", "0", "--approach", "0", "0", "-1", "--mass", "0.15"]
    assert main([*args, "--paper", "--model", "point"]) == 0
    out = capsys.readouterr().out
    assert "the object held at the commanded pose" in out and "depth 1.5 mm" in out
    assert "fully pressed" not in out
    assert main([*args, "--paper", "--model", "6dfc-exact"]) == 2
    assert "--paper: the 6DFC paper's models" in capsys.readouterr().err
