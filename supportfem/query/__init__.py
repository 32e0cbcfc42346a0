"""The closest-point query engine of triangulated bodies (internal).

A :class:`ClosestPointIndex` answers "which point of this triangle mesh is nearest to x" for many
points at once: a hint grid (:mod:`._hintgrid`) proposes candidate facets, vectorised
point–triangle kernels (:mod:`._kernels`) measure them, box bounds (:mod:`._bounds`) and a
certificate (:mod:`._certify`) prove the answer exact, and :mod:`._smooth` turns the piecewise-flat
answer into the smooth surface (normals, gradients) the contact solver differentiates. It depends
on numpy only; :class:`~supportfem.bodies.TriangulatedBody` is its one user.
"""

from ._closest import ClosestPointIndex, FacetHit, point_triangle

__all__ = ["ClosestPointIndex", "FacetHit", "point_triangle"]
