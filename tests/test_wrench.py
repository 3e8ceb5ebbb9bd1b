"""Grasp map, stacked constraints and GWS construction (wrenchspace.wrench)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

import wrenchspace as ws
from conftest import antipodal
from wrenchspace import wrench


def test_grasp_map_columns_are_forces_and_moments(rng):
    # Brute force: column j of G is the contact's basis wrench, its force rotated to the
    # object frame and its torque the moment (p - com) x f plus the rotated couple.
    com = np.array([0.01, -0.02, 0.03])
    contacts = [
        ws.Contact.at(
            ws.SoftPoint(0.5, 0.01), rng.standard_normal(3) * 0.05, rng.standard_normal(3)
        )
        for _ in range(3)
    ]
    G = ws.ContactGrasp(tuple(contacts), com).grasp_map
    cols = []
    for c in contacts:
        for j in (0, 1, 2, 5):
            e = np.eye(6)[j]
            f, couple = c.R_OC @ e[:3], c.R_OC @ e[3:]
            cols.append(np.concatenate([f, np.cross(c.p_OC - com, f) + couple]))
    np.testing.assert_allclose(G, np.column_stack(cols), atol=1e-15)


@given(st.floats(0.01, 2.0))
def test_two_hard_contacts_have_rank_five(mu):
    # REFERENCES.md / Singh & Ambike 2015 Fig. 1A: torque about the contact line is unresisted.
    G = antipodal(ws.PointWithFriction(mu)).grasp_map
    assert np.linalg.matrix_rank(G) == 5


def test_two_soft_contacts_have_rank_six():
    assert np.linalg.matrix_rank(antipodal(ws.SoftPoint(0.5, 0.004)).grasp_map) == 6


def test_stacked_constraints_are_block_diagonal():
    grasp = ws.ContactGrasp(
        (
            ws.Contact.at(ws.SoftPoint(0.5, 0.01, linearisation="exact"), [0, 0, 0], [0, 0, 1]),
            ws.Contact.at(ws.PointWithFriction(0.3, edges=5), [0, 0, 1], [0, 0, -1]),
        )
    )
    cons = grasp.constraints
    assert cons.slices == (slice(0, 4), slice(4, 7))
    assert cons.F.shape == (2 + 7, 7)
    assert len(cons.cones) == 1 and cons.cones[0].C[:, 4:].sum() == 0


def test_default_torque_scale_is_inverse_max_distance():
    grasp = antipodal(ws.Frictionless(), r=0.04)
    assert grasp.resolved_torque_scale == pytest.approx(25.0)
    assert ws.ContactGrasp(grasp.contacts, torque_scale=3.0).resolved_torque_scale == 3.0


def test_minkowski_sum_matches_all_combinations(rng):
    # Brute force: the hull of every sum of one point per contact set (0 included).
    grasp = ws.ContactGrasp(
        tuple(
            ws.Contact.at(
                ws.PointWithFriction(0.5, float(k + 1), edges=4),
                rng.standard_normal(3) * 0.03,
                rng.standard_normal(3),
            )
            for k in range(3)
        )
    )
    fast = wrench.gws_minkowski(grasp.contacts, grasp.com, 20.0)
    sets = [
        np.vstack([np.zeros((1, 6)), g])
        for g in wrench.contact_generators(grasp.contacts, grasp.com, 20.0, at_max_force=True)
    ]
    brute = np.array([sum(c) for c in itertools.product(*sets)])
    h_fast, h_brute = ConvexHull(fast), ConvexHull(brute)
    assert h_fast.volume == pytest.approx(h_brute.volume, rel=1e-9)
    # Same support function in random directions.
    d = rng.standard_normal((200, 6))
    np.testing.assert_allclose((d @ fast.T).max(axis=1), (d @ brute.T).max(axis=1), rtol=1e-10)


def test_hull_vertices_in_a_subspace():
    # A square in a plane of R^6 plus interior points: the four corners come back.
    square = np.array([[0, 0], [1, 0], [0, 1], [1, 1], [0.5, 0.5], [0.2, 0.7]])
    P = np.zeros((6, 6))
    P[:, [1, 4]] = square
    V = wrench.hull_vertices(P)
    assert len(V) == 4
    line = np.outer(np.array([0.0, 0.3, 1.0, 0.5]), np.ones(6))
    np.testing.assert_allclose(np.sort(wrench.hull_vertices(line)[:, 0]), [0.0, 1.0])


def test_flat_gws_has_no_hull():
    grasp = antipodal(ws.PointWithFriction(0.5))
    assert wrench.gws_hull(wrench.gws_union(grasp.contacts, grasp.com)) is None
