"""Shared builders for the tests: small grasps whose answers are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

import wrenchspace as ws


def antipodal(model, r: float = 0.02, axis: int = 2, tangent=(1.0, 0.0, 0.0)) -> ws.ContactGrasp:
    """Two contacts at -r and +r along ``axis``, normals pointing at the centre (the COM)."""
    e = np.eye(3)[axis]
    t = np.asarray(tangent, dtype=float)
    return ws.ContactGrasp(
        (ws.Contact.at(model, -r * e, e, t), ws.Contact.at(model, r * e, -e, t))
    )


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261214)
