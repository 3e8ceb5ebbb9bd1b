"""Independent contact regions: Algorithm 1 against brute force, conservativeness, growth
and the baselines (Krug et al., prioritized ICR)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import wrenchspace as ws
from wrenchspace.icr import (
    ContactGraph,
    brute_force_valid,
    ews_approximation,
    exact_ews,
    grow_regions,
    grow_regions_brute_force,
    parallel_shift_regions,
    prototype_gws,
    remove_restrictive,
)


@pytest.fixture(scope="module")
def graph():
    import manifold3d
    import trimesh

    m = manifold3d.Manifold.cube([0.1, 0.06, 0.04], True).refine(8).to_mesh64()
    mesh = trimesh.Trimesh(np.asarray(m.vert_properties)[:, :3], np.asarray(m.tri_verts))
    return ContactGraph.from_object(ws.GraspableObject(mesh, 1.0))


@pytest.fixture(scope="module")
def prototype(graph):
    rng = np.random.default_rng(3)
    while True:
        idx = rng.choice(len(graph.points), 7, replace=False)
        try:
            hull = prototype_gws(graph, idx)
        except ws.InvalidInputError:
            continue
        return idx, 0.5 * float(np.min(-hull.equations[:, -1]))  # half the insphere


def _sample_grasps_hold(graph, regions, rho, rng, n=300):
    for _ in range(n):
        combo = [int(rng.choice(r)) for r in regions]
        try:
            hull = prototype_gws(graph, combo)
        except ws.InvalidInputError:
            return False
        if np.any(hull.equations[:, -1] + rho > 1e-12):
            return False
    return True


def test_wrenches_are_scale_invariant(graph):
    assert np.allclose(np.linalg.norm(graph.wrenches[:, :3], axis=1), 1.0)
    assert np.max(np.linalg.norm(graph.wrenches[:, 3:], axis=1)) <= 1.0 + 1e-12


def test_prototype_alone_is_valid_and_non_closure_is_refused(graph, prototype):
    idx, rho = prototype
    res = ews_approximation(graph, idx, [[i] for i in idx], rho)
    assert res.valid
    hull = prototype_gws(graph, idx)
    # With single points each B_h is its facet simplex, and the max-margin hyperplane lies
    # at the distance from the origin to that simplex: at least the facet plane's offset,
    # equal when the origin's foot on the plane falls inside the facet.
    facet_offsets = -hull.equations[:, -1]
    assert np.all(res.offsets >= facet_offsets - 1e-9)
    assert np.any(np.isclose(res.offsets, facet_offsets, rtol=1e-6))
    with pytest.raises(ws.InvalidInputError, match=r"form closure|span"):
        prototype_gws(graph, idx[:3])


def test_grown_regions_are_conservative(graph, prototype):
    idx, rho = prototype
    regions, res, info = grow_regions(graph, idx, rho, depth=3)
    assert res.valid and info["points"] > len(idx)
    assert _sample_grasps_hold(graph, regions, rho, np.random.default_rng(0))


def test_algorithm1_growth_equals_brute_force_with_fixed_contacts(graph, prototype):
    # Table III's setting in small: five regions fixed at their contacts, two grown to depth
    # 2; growing with Algorithm 1 and growing with the brute-force check give the same regions.
    idx, rho = prototype
    fixed = {k: [int(idx[k])] for k in range(2, 7)}
    regions, _, _ = grow_regions(graph, idx, rho, fixed=fixed, depth=2)
    brute = grow_regions_brute_force(graph, idx, rho, fixed=fixed, depth=2)
    for a, b in zip(regions, brute, strict=True):
        assert set(a.tolist()) == set(b.tolist())
    assert brute_force_valid(graph, regions, rho)


def test_parallel_shift_baseline_is_valid_and_smaller(graph, prototype):
    idx, rho = prototype
    shift = parallel_shift_regions(graph, idx, rho)
    assert ews_approximation(graph, idx, shift, rho).valid
    assert _sample_grasps_hold(graph, shift, rho, np.random.default_rng(1))
    grown, _, _ = grow_regions(graph, idx, rho)
    assert sum(len(r) for r in grown) > sum(len(r) for r in shift)


def test_restrictive_points_are_removed(graph, prototype):
    idx, rho = prototype
    # Predefined regions by BFS to depth 3 around each contact (Fig. 1), usually too big.
    regions = []
    for v in idx:
        seen, frontier = {int(v)}, [int(v)]
        for _ in range(3):
            frontier = [
                int(u) for w in frontier for u in graph.neighbours[w] if int(u) not in seen
            ]
            seen.update(frontier)
        regions.append(np.array(sorted(seen)))
    kept, res, _ = remove_restrictive(graph, idx, regions, rho)
    assert res.valid
    assert all(int(v) in set(r.tolist()) for v, r in zip(idx, kept, strict=True))
    assert _sample_grasps_hold(graph, kept, rho, np.random.default_rng(2))


def test_exact_ews_is_the_intersection_of_every_combinations_gws(graph, prototype):
    # Independent value: each combination's hull by Qhull, and a wrench is in the EWS when
    # it is inside all of them (eq. 4). exact_ews uses the regions' extreme wrenches only;
    # regions grown to depth 2 on the faces have interior points, so the pruning is reached.
    idx, rho = prototype
    fixed = {k: [int(idx[k])] for k in range(3, 7)}
    regions, _, _ = grow_regions(graph, idx, rho, fixed=fixed, depth=2)
    A, b = exact_ews(graph, regions)
    assert len(A) < sum(
        np.prod([len(r) for j, r in enumerate(regions) if j != i]) for i in range(7)
    )  # interior region points were dropped
    rng = np.random.default_rng(5)
    X = rng.dirichlet(np.ones(7), 4000) @ graph.wrenches[idx]  # inside the prototype's GWS
    inside, bmin = np.ones(len(X), bool), np.inf
    for combo in itertools.product(*regions):
        hull = ConvexHull(graph.wrenches[list(combo)])
        inside &= np.all(X @ hull.equations[:, :6].T + hull.equations[:, 6] <= 1e-12, axis=1)
        bmin = min(bmin, float(np.min(-hull.equations[:, 6])))
    assert 0.05 < inside.mean() < 0.95  # both verdicts reached
    in_exact = np.all(X @ A.T - b <= 1e-12, axis=1)
    assert np.array_equal(in_exact, inside)
    assert np.min(b) == pytest.approx(bmin, rel=1e-9)  # the inscribed ball (Table I's b_min)


def test_exact_ews_refuses_regions_without_form_closure(graph, prototype):
    idx, _ = prototype
    regions = [[int(v)] for v in idx]
    regions[1] = [int(idx[1]), int(idx[0])]  # a grasp with contact 0 twice: no closure
    with pytest.raises(ws.InvalidInputError, match="regions"):
        exact_ews(graph, regions)


def test_icr_cli(capsys, tmp_path):
    import json

    from wrenchspace import cli

    code = cli.main(
        [
            "icr",
            "--object",
            "bracket",
            "--random",
            "0",
            "--json",
            "--plot",
            str(tmp_path / "r.png"),
        ]
    )
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["valid"] and d["points"] >= 7 and len(d["regions"]) == 7
    code = cli.main(["icr", "--object", "bracket", "--contacts", "0", "1", "--json"])
    assert code == 2 and "form-closure" in capsys.readouterr().err


def test_default_tws_is_the_inscribed_ball(graph, prototype, rng):
    prototype, half = prototype
    # Independently of the hull's facets: Qhull's Delaunay triangulation of the prototype's
    # wrenches (and the origin) says whether a point is in their convex hull. The whole ball
    # of the inradius is inside; just past it, in the direction of the nearest facet, not.
    from scipy.spatial import ConvexHull, Delaunay

    from wrenchspace.icr import default_tws

    r = default_tws(graph, prototype, fraction=1.0)
    assert default_tws(graph, prototype) == pytest.approx(0.5 * r) == pytest.approx(half)
    W = graph.wrenches[prototype]
    tri = Delaunay(W)
    u = rng.standard_normal((500, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    assert np.all(tri.find_simplex(0.999 * r * u) >= 0)
    eq = ConvexHull(W).equations
    nearest = eq[np.argmin(-eq[:, -1]), :6]
    assert tri.find_simplex(1.001 * r * nearest) < 0
    with pytest.raises(ws.InvalidInputError, match="fraction"):
        default_tws(graph, prototype, fraction=0.0)


def test_icr_cli_takes_points_given_regions_and_writes_coordinates(capsys, tmp_path):
    # The prototype by coordinates (off the vertices by up to 0.5 mm: snapped, reported),
    # the regions out as points and as a PLY cloud; given regions checked by Algorithm 1
    # and, too big, shrunk by the removal heuristic (Fig. 5) until valid.
    import json

    import trimesh

    from wrenchspace import cli

    argv = ["icr", "--object", "bracket", "--random", "0", "--json"]
    assert cli.main(argv) == 0
    grown = json.loads(capsys.readouterr().out)
    pts = np.asarray(grown["prototype_points"])
    jitter = np.random.default_rng(1).uniform(-3e-4, 3e-4, pts.shape)
    xyz = [f"{v:.7f}" for v in (pts + jitter).ravel()]  # argparse: no "-1e-05" (an option)
    argv = ["icr", "--object", "bracket", "--points", *xyz,
            "--ply", str(tmp_path / "r.ply"), "--json"]  # fmt: skip
    assert cli.main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["prototype"] == grown["prototype"] and max(d["snap"]) <= np.sqrt(3) * 3e-4
    assert d["regions"] == grown["regions"] and d["valid"]
    np.testing.assert_allclose(
        np.vstack(d["region_points"]), trimesh.load(tmp_path / "r.ply").vertices
    )
    # given regions: every region the whole bracket near its contact (2 cm), points in metres
    region_pts = [
        [p.tolist() for p in np.vstack(d["region_points"]) if np.linalg.norm(p - c) < 0.02] + [c]
        for c in pts.tolist()
    ]
    (tmp_path / "given.json").write_text(json.dumps(region_pts))
    base = ["icr", "--object", "bracket", "--contacts", *map(str, grown["prototype"]),
            "--tws-radius", str(grown["tws"]), "--regions", str(tmp_path / "given.json"),
            "--json"]  # fmt: skip
    assert cli.main(base) == 0
    checked = json.loads(capsys.readouterr().out)
    assert cli.main([*base, "--remove"]) == 0
    shrunk = json.loads(capsys.readouterr().out)
    assert shrunk["method"] == "given" and shrunk["valid"]
    assert shrunk["points"] == checked["points"] - len(shrunk["removed"])
    assert not checked["valid"] and shrunk["removed"]  # 2 cm regions are too big
    # a COM of its own changes the torques and so the regions' scale and validity check
    assert cli.main([*argv[:-1], "--com", "0", "0", "0.01", "--json"]) == 0
    moved = json.loads(capsys.readouterr().out)
    assert moved["com"] == [0.0, 0.0, 0.01] and moved["scale"] != d["scale"]


def test_the_readme_icr_commands_run_as_written(readme):
    # The README's ICR block on the bundled bracket (run once for every README test): the
    # points are the random prototype's vertices (to 0.01 mm), so they snap back onto it.
    import json

    grown = json.loads((readme.folder / "icr.json").read_text())
    snapped = readme.output("wrenchspace icr --object bracket --points")
    assert f"prototype {grown['prototype']}" in snapped and "mm away" in snapped
    assert (readme.folder / "regions.ply").is_file() and (readme.folder / "regions.png").is_file()
    last = readme.output("wrenchspace icr --object bracket --random 0 --regions icr.json")
    assert "given: " in last and "valid" in last
