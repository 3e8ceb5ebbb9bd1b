"""The 6D friction limit surface of an area contact (6DFC paper, sec. IV-C).

A patch is a set of triangles ``t`` with (patch frame) force points ``p_t``, inward unit
normals ``n_t`` and normal forces ``f_N,t`` (at unit closing force). Under Coulomb friction
with coefficient ``mu`` a sliding twist ``(v, omega)`` moves the point ``p_t`` with velocity
``v + omega x p_t``, whose projection ``v_t`` on the triangle's plane the friction force
``-mu f_N,t v_t / ||v_t||`` opposes. Summed, this gives a wrench on the friction limit
surface (sec. IV-C.1)::

    w = - sum_t mu f_N,t Ad_t v_hat_t.

- :func:`sample_6dfc`: the paper's sampler, ``k1`` rotations about unit axes ``omega_i``
  through centres ``c_i`` within a radius ``r`` of the pressure centre (large torques) and
  ``k2`` pure translations (large forces);
- :func:`sample_dense`: the baseline in the manner of Xu et al. (6DLS): evenly spread
  rotation axes at many distances, the product of axis directions and axis positions;
  :func:`sample_xu` samples it densely and :func:`downsample` s it, for the convex fit
  (``fit_ellipsoid(..., convex=True)``), Xu et al.'s pipeline as the paper describes it;
- :func:`fit_ellipsoid`: ``A* = argmin sum_i (w_i^T A w_i - 1)^2`` by linear least squares
  (sec. IV-C.2) in the principal subspace of the samples (PCA), the missing axes filled with
  a small ``eps``; a fit that is not positive definite (a hyperboloid) is detected and
  replaced by the moment ellipsoid, and the result says so;
- :func:`fit_support`: this library's default fit, the ellipsoid whose support function
  best matches the exact ``h`` in seeded directions (no sampler, no seed);
- :func:`tangent_planes`: even resampling on the ellipsoid and the tangent-plane
  linearisation ``{z : z^T A* x_i <= 1}`` (sec. IV-C.3), the planes spread over the
  fitted subspace; :func:`conservative_surface` shrinks an ellipsoid until its planes stay
  within ``h`` along probe directions;
- :func:`refined_patch`: the patch's triangles subdivided so that each piece's friction at
  its own point integrates the facet's (coarse meshes otherwise lose torsion);
- :class:`PatchFriction`: the **exact** frictional wrench set of the patch, the Minkowski
  sum of the triangles' friction discs, with support function
  ``h(d) = sum_t mu f_N,t ||P_t (d_f + d_tau x p_t)||`` (``P_t = I - n_t n_t^T``). The
  sampled wrench of the twist ``(v, omega)`` is ``-`` the support point in direction
  ``d = (v, omega)``; :func:`ellipsoid_error` compares a fit with ``h``.

Forces and torques are compared after dividing torques by a length (the patch radius), so
the fit and the PCA do not depend on the unit of length.

The package: :mod:`~wrenchspace.limit_surface.exact`, :mod:`~wrenchspace.limit_surface.sampling`,
:mod:`~wrenchspace.limit_surface.fit`, :mod:`~wrenchspace.limit_surface.planes`.
"""

from .exact import PatchFriction, refined_patch, refined_patches
from .fit import (
    SAMPLERS,
    LimitSurface,
    conservative_surface,
    ellipsoid_error,
    fit_ellipsoid,
    fit_support,
    limit_surface,
)
from .planes import plane_inradius, tangent_planes, tangent_polytope_vertices, unit_directions
from .sampling import downsample, sample_6dfc, sample_dense, sample_xu

__all__ = [
    "SAMPLERS",
    "LimitSurface",
    "PatchFriction",
    "conservative_surface",
    "downsample",
    "ellipsoid_error",
    "fit_ellipsoid",
    "fit_support",
    "limit_surface",
    "plane_inradius",
    "refined_patch",
    "refined_patches",
    "sample_6dfc",
    "sample_dense",
    "sample_xu",
    "tangent_planes",
    "tangent_polytope_vertices",
    "unit_directions",
]
