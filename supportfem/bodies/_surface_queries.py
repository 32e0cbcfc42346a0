"""The smoothed closest-point queries of a triangulated body (see :mod:`supportfem.bodies.triangulated`).

:class:`SurfaceQueries` adds to the mesh geometry the exact closest point on the flat facets
(:mod:`supportfem.query._closest`), the smoothed contact query on the Phong patch
(:mod:`supportfem.query._smooth`) and the interpolation of vertex data (regions, tissue thickness)
at the feet of a query.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._typing import FloatArray, IntArray
from .._validation import check_array, fail
from ..query._closest import ClosestPointIndex, FacetHit
from ..query._smooth import barycentric_gradients, smooth_query
from ._meshinput import frozen as _frozen
from ._surface_geometry import SurfaceGeometry
from .analytic import SurfaceQuery

__all__ = ["SurfaceQueries"]


class SurfaceQueries(SurfaceGeometry):
    """Closest-point and smoothed contact queries on a triangle mesh (a base of
    :class:`~supportfem.bodies.triangulated.TriangulatedBody`)."""

    phong_factor: float
    regions: dict[str, IntArray]
    tissue_thickness: FloatArray | None

    def _index(self) -> ClosestPointIndex:
        if "index" not in self._cache:
            # the sample topology of a body with the same triangles (with_vertices) is taken over
            # when the subdivision levels agree
            self._cache["index"] = ClosestPointIndex(self.vertices, self.triangles, self.topology.neighbors,
                                                     samples=self._cache.get("sample_topology"))
        idx: ClosestPointIndex = self._cache["index"]
        return idx

    def _bary_gradients(self) -> FloatArray:
        """(n_triangles, 3, 3) in-plane gradient of each barycentric coordinate [1/m]."""
        if "bgrad" not in self._cache:
            self._cache["bgrad"] = _frozen(barycentric_gradients(*self._corners()))
        out: FloatArray = self._cache["bgrad"]
        return out

    # ------------------------------------------------------------------ queries
    def closest_facets(self, points: ArrayLike, *, hint: ArrayLike | None = None) -> FacetHit:
        """Exact closest point of each of ``points`` (n, 3) [m] on the flat facets.

        ``hint`` (n,) are faces of a previous call (warm start; the answer stays exact).
        """
        x = check_array(points, "points", shape=(None, 3))
        h = self._checked_hint(hint, len(x))
        if len(x) == 0:
            e = np.empty((0, 3))
            return FacetHit(np.empty(0, dtype=np.int64), e, e.copy(), np.empty(0))
        return self._index().query(x, h)

    def _checked_hint(self, hint: ArrayLike | None, n: int) -> NDArray[np.int64] | None:
        """``hint`` as (n,) face indices of this body, or ``None``."""
        if hint is None:
            return None
        h: NDArray[np.int64] = check_array(hint, "hint", shape=(n,), dtype=np.int64)
        if len(h) and (h.min() < 0 or h.max() >= self.n_triangles):
            raise fail("hint", f"face indices in [0, {self.n_triangles - 1}]", f"{h.min()}..{h.max()}")
        return h

    def query(self, points: ArrayLike, *, hint: ArrayLike | None = None, curvature: bool = True) -> SurfaceQuery:
        """Smoothed closest-point query (see the module docstring).

        Parameters
        ----------
        points
            (n, 3) query points [m].
        hint
            (n,) faces returned by a previous call for nearby points (warm start; the answer
            stays exact). A call at the same points as the previous call reuses its work when
            that gives the same numbers: with the same hint it returns (a copy of) the previous
            answer without searching again; with another hint the flat search is repeated, and
            where it finds the same facets the smoothed answer is taken over (where a closest
            point on a facet edge is found on the other face, the smoothed foot is computed
            again: it agrees with the previous one to round-off only). Either way only if the
            previous call computed the curvature or this one does not need it.
        curvature
            Compute ``hessian`` (n, 3, 3) [1/m]; ``False`` saves time and returns ``None``.

        Returns
        -------
        SurfaceQuery
            ``gap`` (n,) [m] to the smoothed surface (> 0 outside), ``normal`` (n, 3) the
            interpolated unit normal, ``closest`` = ``x − gap·normal`` (n, 3) [m] (the foot on the
            smoothed surface), ``hessian``, ``face`` (n,) and ``barycentric`` (n, 3) of the foot.
        """
        pts = check_array(points, "points", shape=(None, 3))
        h = self._checked_hint(hint, len(pts))
        key, hint_key = pts.tobytes(), None if h is None else h.tobytes()
        last: tuple[bytes, bytes | None, FacetHit, SurfaceQuery] | None = self._cache.get("last_query")
        if last is not None and (last[0] != key or (curvature and last[3].hessian is None)):
            last = None
        if last is not None and last[1] == hint_key:
            return _copied(last[3], curvature)
        hit = self.closest_facets(pts, hint=h)
        if last is not None and np.array_equal(hit.face, last[2].face) and np.array_equal(hit.barycentric,
                                                                                           last[2].barycentric):
            # the smoothed answer is a function of the points and the flat hit alone
            self._cache["last_query"] = (key, hint_key, hit, last[3])
            return _copied(last[3], curvature)
        x = np.ascontiguousarray(pts.T)
        gap, nrm, closest, hess, bary, face, jn, jfoot = smooth_query(
            x, hit, self._coordinate_major(), self.triangles, self.phong_factor, self._phong_iterations, curvature,
            self.topology.neighbors,
        )
        out = SurfaceQuery(
            gap=gap,
            normal=nrm,
            closest=closest,
            hessian=hess,
            face=face,
            barycentric=bary,
            normal_jacobian=jn,
            foot_jacobian=jfoot,
        )
        # a solver asks again at the same state (a line search's accepted trial, the commit of a
        # converged step; the start of the next Newton solve, with the faces of the last answer as
        # the hint): the last call's hit and answer are kept, the answer handed out as a copy
        self._cache["last_query"] = (key, hint_key, hit, _copied(out))
        return out

    _phong_iterations = 6

    def _coordinate_major(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Vertices (3, n_vertices), corner normals (3 corners, 3, m), barycentric gradients (3, 3, m)."""
        if "cmajor" not in self._cache:
            vt = np.ascontiguousarray(self.vertices.T)
            cnt = np.ascontiguousarray(np.transpose(self.corner_normals, (1, 2, 0)))
            bgt = np.ascontiguousarray(np.transpose(self._bary_gradients(), (1, 2, 0)))
            self._cache["cmajor"] = (vt, cnt, bgt)
        out: tuple[FloatArray, FloatArray, FloatArray] = self._cache["cmajor"]
        return out

    def vertex_field_at(self, query: SurfaceQuery | FacetHit, values: ArrayLike) -> FloatArray:
        """Barycentric interpolation of a per-vertex field at the feet of a query.

        Parameters
        ----------
        query
            A result of :meth:`query` (or :meth:`closest_facets`).
        values
            (n_vertices,) or (n_vertices, k) values at the vertices.

        Returns
        -------
        (n,) or (n, k) interpolated values.
        """
        face, bary = query.face, query.barycentric
        if face is None or bary is None:
            raise fail("query", "a query of this triangulated body (with face and barycentric)", "face=None")
        vals = check_array(values, "values")
        if vals.ndim not in (1, 2) or vals.shape[0] != self.n_vertices:
            raise fail("values", f"an array of shape ({self.n_vertices},) or ({self.n_vertices}, k)", vals.shape)
        if len(face) and (face.min() < 0 or face.max() >= self.n_triangles):
            raise fail("query", "faces of this body", f"face indices up to {face.max()}")
        picked = vals[self.triangles[face]]  # (n, 3) or (n, 3, k)
        if vals.ndim == 1:
            return np.asarray(np.einsum("ni,ni->n", bary, picked))
        return np.asarray(np.einsum("ni,nik->nk", bary, picked))

    def nearest_vertices(self, points: ArrayLike) -> NDArray[np.int64]:
        """(n,) id of the vertex nearest each of ``points`` (n, 3) [m] (Euclidean, a k-d tree)."""
        x = check_array(points, "points", shape=(None, 3))
        if "kdtree" not in self._cache:
            from scipy.spatial import cKDTree

            self._cache["kdtree"] = cKDTree(self.vertices)
        _, nearest = self._cache["kdtree"].query(x)
        return np.asarray(nearest, dtype=np.int64)

    def regions_at(self, points: ArrayLike) -> dict[str, NDArray[np.bool_]]:
        """Region membership of ``points`` (n, 3) [m]: ``{region: (n,) bool}``.

        A point is in a region when its nearest vertex (:meth:`nearest_vertices`) is; empty for a
        body without regions.
        """
        if not self.regions:
            return {}
        nearest = self.nearest_vertices(points)
        return {name: np.isin(nearest, ids) for name, ids in self.regions.items()}

    def tissue_thickness_at(self, query: SurfaceQuery) -> FloatArray | None:
        """(n,) tissue thickness [m] at the feet of ``query``, or ``None`` without thickness data."""
        if self.tissue_thickness is None:
            return None
        return self.vertex_field_at(query, self.tissue_thickness)

    def tissue_thickness_gradient(self, query: SurfaceQuery) -> FloatArray | None:
        """(n, 3) gradient [m/m] of :meth:`tissue_thickness_at` with respect to the query points
        (through the feet's barycentric coordinates), or ``None`` without thickness data or
        without the query's ``foot_jacobian``; zero at focal points."""
        if self.tissue_thickness is None or query.foot_jacobian is None or query.face is None:
            return None
        t = np.asarray(self.tissue_thickness, dtype=float)[self.triangles[query.face]]  # (n, 3)
        jb = np.nan_to_num(query.foot_jacobian[:, :2, :])  # ∂b1/∂x, ∂b2/∂x (n, 2, 3)
        return np.asarray((t[:, 1] - t[:, 0])[:, None] * jb[:, 0] + (t[:, 2] - t[:, 0])[:, None] * jb[:, 1])


def _copied(q: SurfaceQuery, curvature: bool = True) -> SurfaceQuery:
    """A copy of ``q`` whose arrays share no memory with it (without the Hessian if not ``curvature``)."""
    return SurfaceQuery(
        gap=q.gap.copy(), normal=q.normal.copy(), closest=q.closest.copy(),
        hessian=None if q.hessian is None or not curvature else q.hessian.copy(),
        face=None if q.face is None else q.face.copy(),
        barycentric=None if q.barycentric is None else q.barycentric.copy(),
        normal_jacobian=None if q.normal_jacobian is None or not curvature else q.normal_jacobian.copy(),
        foot_jacobian=None if q.foot_jacobian is None or not curvature else q.foot_jacobian.copy(),
    )
