"""The HTML report of a labelling run: its content, that it is one self-contained file, and
that it renders in a real browser (headless Chromium) with the tables and figures shown."""

from __future__ import annotations

import re

import numpy as np
import pytest

import wrenchspace as ws
from conftest import count_pixels, require_browser, screenshot
from wrenchspace.bundled import bundled
from wrenchspace.engine import label_dataset
from wrenchspace.io.dataset import LabelledGrasp, write_dataset
from wrenchspace.report import write_report
from wrenchspace.sampling import antipodal_grasps

# The report's table-header background and matplotlib's second colour (the 6dfc curve).
HEADER = (221, 232, 243)
ORANGE = (255, 127, 14)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    rng = np.random.default_rng(0)
    objects = {n: bundled(n) for n in ("vase", "mug")}
    rows = [
        LabelledGrasp(n, g, float(rng.random() < 0.5), np.array([0, 0, -9.81]))
        for n, o in objects.items()
        for g in antipodal_grasps(o, ws.YUMI, 10, rng=1)
    ]
    ds = write_dataset(tmp / "ds", objects, rows)
    label_dataset(ds, tmp / "res", models=["point", "6dfc"], robust=2, workers=1)
    return write_report(tmp / "res", tmp / "report.html", worst=2)


def test_report_content_is_self_contained(report):
    page = report.read_text()
    assert page.startswith("<!DOCTYPE html>")
    assert re.findall(r"<td>(point|6dfc)</td>", page) == ["point", "6dfc"]
    for header in ("mAP", "mAR", "ROC AUC", "ms / grasp", "AP 6dfc", "AR point"):
        assert f"<th>{header}</th>" in page
    assert "<td>mug</td>" in page and "<td>vase</td>" in page
    # every image is embedded; nothing is fetched from elsewhere
    srcs = re.findall(r'src="([^"]*)"', page)
    assert len(srcs) >= 2 and all(s.startswith("data:image/png;base64,") for s in srcs)
    assert "http://" not in page and "https://" not in page
    assert page.count("worst false positives") == 2 and page.count("worst false negatives") == 2


def test_incomplete_or_missing_runs_are_refused(tmp_path):
    with pytest.raises(ws.InvalidInputError, match="no results store"):
        write_report(tmp_path, tmp_path / "r.html")


def test_report_renders_in_headless_chromium(report, tmp_path):
    browser = require_browser()
    shot = screenshot(browser, report, tmp_path / "page.png", tmp_path)
    assert shot.shape == (1400, 1200, 3)
    # the metrics and per-object tables: header rows in their background colour (two
    # header rows of ~600 x 30 px each at least)
    assert count_pixels(shot, HEADER, 0) > 10_000
    # the embedded curves: the orange 6dfc curves of the PR and success-vs-attempt plots
    assert count_pixels(shot, ORANGE, 20) > 500
    # control: the same page with its images removed shows the tables and no curves, so
    # the check above sees the figures and not something else on the page
    bare = tmp_path / "bare.html"
    bare.write_text(re.sub(r'src="data:image/png;base64,[^"]*"', 'src=""', report.read_text()))
    control = screenshot(browser, bare, tmp_path / "bare.png", tmp_path)
    assert count_pixels(control, HEADER, 0) > 10_000
    assert count_pixels(control, ORANGE, 20) == 0


def test_cli_report_export_and_errors(report, tmp_path, capsys):
    import json

    from wrenchspace import cli

    results = report.parent / "res"
    code = cli.main(["report", str(results), "--out", str(tmp_path / "r.html"), "--json"])
    assert code == 0 and json.loads(capsys.readouterr().out)["report"].endswith("r.html")
    assert (tmp_path / "r.html").read_text().count("<table") == 2
    code = cli.main(["export", str(results), str(tmp_path / "p.csv")])
    assert code == 0 and (tmp_path / "p.csv").read_text().count("\n") == 21
    code = cli.main(["export", str(results), str(tmp_path / "p.txt")])
    err = capsys.readouterr().err
    assert code == 2 and "expected a .csv or .parquet file" in err and "Traceback" not in err
    code = cli.main(
        [
            "label",
            str(report.parent / "ds"),
            "--out",
            str(tmp_path / "x"),
            "--models",
            "6dfc,bogus",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and "models: expected distinct names" in err


def test_suction_report_draws_the_cup(tmp_path):
    box = bundled("bracket")
    rng = np.random.default_rng(5)
    rows = [
        LabelledGrasp(
            "bracket",
            ws.ParallelJawGrasp(p, [1.0, 0, 0]),
            float(rng.random() < 0.5),
            np.array([0, 0, -9.81]),
        )
        for p in box.mesh.sample(8, seed=5)
    ]
    ds = write_dataset(tmp_path / "s", {"bracket": box}, rows)
    label_dataset(ds, tmp_path / "res", models=["pc3d", "wr"], robust=1, workers=1)
    page = write_report(tmp_path / "res", tmp_path / "s.html", worst=1).read_text()
    assert "suction cup" in page and re.findall(r"<td>(pc3d|wr)</td>", page) == ["pc3d", "wr"]
    # the run's settings are the cup's: no parallel-jaw settings in the sentence
    assert "suction cup bellows-20mm, 1 Monte Carlo samples per grasp" in page
    assert "sigma r" not in page and "clip patches" not in page


def test_report_view_shows_the_worst_cases_in_3d(report, tmp_path, capsys):
    import json

    from wrenchspace import cli

    page, view = tmp_path / "r.html", tmp_path / "worst.html"
    argv = ["report", str(report.parent / "res"), "--out", str(page), "--worst", "1"]
    assert cli.main([*argv, "--view", str(view), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["view"] == str(view)
    text = view.read_text()
    data = json.loads(re.search(r'id="ws-data">(.*?)</script>', text, re.S).group(1))
    titles = [s["title"] for s in data["scenes"]]
    # one scene per picture of the report, in its order, with the same title
    pictures = re.findall(r'<img alt="grasp (\d+)"', page.read_text())
    assert len(titles) == len(pictures) > 0
    assert all(re.search(r"row \d+: Q = [\d.]+, label [01]", t) for t in titles)
    assert '<a href="worst.html">' in page.read_text()
    assert "http://" not in text and "https://" not in text
