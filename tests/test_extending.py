"""Extending the library: a contact model and a success criterion, each one registration,
usable by name in reliability, planning and dataset labelling (docs/guide/extending.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

import wrenchspace as ws
from wrenchspace import cli
from wrenchspace.bundled import bundled
from wrenchspace.contacts.area import AREA_MODELS, SoftPointFromPatch, register_model
from wrenchspace.criteria import CRITERIA, get_criterion, register_criterion
from wrenchspace.engine import label_dataset, read_results
from wrenchspace.io.dataset import LabelledGrasp, write_dataset
from wrenchspace.quality import load_margin
from wrenchspace.sampling import antipodal_grasps


@dataclass(frozen=True)
class HalfFriction:
    """A toy model: the soft point contact of the patch with half the friction."""

    name: ClassVar[str] = "half-mu"

    def contacts(self, patch, mu, max_force, rng=0):
        return SoftPointFromPatch().contacts(patch, 0.5 * mu, max_force, rng)


def twice_the_load(grasp, load):
    """A toy criterion: the grasp must hold twice the load; scored by the load margin."""
    m = load_margin(grasp, load).margin
    return m >= 2.0, m


@pytest.fixture
def registered():
    register_model(HalfFriction)
    register_criterion("twice", twice_the_load, "holds twice the load")
    try:
        yield
    finally:
        AREA_MODELS.pop("half-mu", None)
        CRITERIA.pop("twice", None)


def test_a_registered_model_and_criterion_run_everywhere(registered, tmp_path):
    # 0.7 kg: the point model's load margins on these grasps lie around 2 (0.6-0.8 at 2 kg)
    obj = bundled("vase").replaced(mass=0.7)
    grasps = antipodal_grasps(obj, ws.YUMI, 6, rng=2)
    # reliability, by name: a sample holds by the toy criterion exactly where the default
    # criterion's score (the load margin) reaches 2, and half the friction holds no more
    stricter = 0
    for g in grasps[:3]:
        r = ws.reliability(obj, g, ws.YUMI, ["point", "half-mu"], n=4, criterion="twice")
        base = ws.reliability(obj, g, ws.YUMI, ["point", "half-mu"], n=4)
        assert r.models == ("point", "half-mu")
        np.testing.assert_allclose(r.margins, base.margins)  # the same score: the margin
        np.testing.assert_array_equal(r.held, base.margins >= 2.0)
        assert np.all(r.margins[1] <= r.margins[0] + 1e-9)
        stricter += int(np.sum(base.held & ~r.held))
    assert stricter > 0  # the draw reaches grasps that hold the load but not twice it
    # planning
    plan = ws.plan_grasps(
        obj, ws.YUMI, "half-mu", poses=1, top=2, candidates=12, robust=2, criterion="twice"
    )
    assert set(plan.poses[0].grasps) == {"half-mu"}
    # labelling a dataset, in worker processes
    rows = [LabelledGrasp("vase", g, 1.0, np.array([0, 0, -9.81])) for g in grasps]
    ds = write_dataset(tmp_path / "ds", {"vase": obj}, rows)
    run = label_dataset(
        ds, tmp_path / "out", models=["half-mu"], criterion="twice", robust=2, workers=2
    )
    params, results = read_results(tmp_path / "out")
    assert run.computed == 6 and params["criterion"] == "twice"
    assert len(results["half-mu"]) == 6
    assert "q_half-mu" in (tmp_path / "out" / "predictions.csv").read_text()
    # and the command line
    argv = ["plan", "--object", "vase", "--model", "half-mu", "--criterion", "twice",
            "--candidates", "6", "--robust", "2", "--poses", "1", "--json"]  # fmt: skip
    assert cli.main(argv) == 0
    assert cli.main([*argv[:5], "--criterion", "nope", *argv[7:]]) == 2


def test_unknown_names_are_refused():
    with pytest.raises(ws.InvalidInputError, match="criterion: must be one of resists"):
        get_criterion("nope")
    with pytest.raises(ws.InvalidInputError, match="criterion"):
        ws.reliability(bundled("vase"), ws.ParallelJawGrasp([0, 0, 0.04], [1, 0, 0]), ws.YUMI,
                       criterion="nope")  # fmt: skip
    with pytest.raises(ws.InvalidInputError, match="needs a class attribute 'name'"):
        register_model(type("Nameless", (), {"contacts": lambda self: ()}))


@pytest.mark.parametrize("name", sorted(CRITERIA))
def test_every_built_in_criterion_judges_a_pinch(name):
    # A centred pinch of the vase's body holds its weight, is force closure and has a
    # positive epsilon: every built-in criterion accepts it, with a positive score.
    obj = bundled("vase")
    grasp = ws.ParallelJawGrasp([0, 0, 0.04], [1, 0, 0], [0, 1, 0])  # from the side
    r = ws.reliability(obj, grasp, ws.YUMI, "6dfc", n=1, uncertainty=ws.robust.NOMINAL,
                       criterion=name)  # fmt: skip
    assert r.q[0, 0] == 1.0 and r.margins[0, 0, 0] > 0.0
