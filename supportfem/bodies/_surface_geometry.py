"""The geometry of a closed triangle mesh: counts, areas, normals, volume, sections, self-intersections.

:class:`SurfaceGeometry` is the base of :class:`~supportfem.bodies.triangulated.TriangulatedBody`
that reads only its ``vertices`` (n_vertices, 3) [m], ``triangles`` (n_triangles, 3), ``topology``
and ``crease_angle`` [deg]; the derived arrays are computed once and kept read-only in ``_cache``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray, IntArray
from .._validation import check_array, check_int, check_real, fail
from ..query._smooth import corner_pairs, vertex_normals
from ._meshinput import frozen as _frozen
from ._sections import polygon_area, resample_from_back, section_loops
from ._selfintersect import count_self_intersections
from ._topology import Topology

__all__ = ["DEGENERATE_AREA", "SurfaceGeometry"]

#: A triangle is degenerate when its area is at most this fraction of the squared bounding-box diagonal.
DEGENERATE_AREA = 1e-12


class SurfaceGeometry:
    """Geometry of a closed triangle mesh (the base of :class:`~supportfem.bodies.triangulated.TriangulatedBody`)."""

    vertices: FloatArray
    triangles: IntArray
    topology: Topology
    crease_angle: float
    _cache: dict[str, Any]

    @property
    def scale(self) -> float:
        """Diagonal of the bounding box [m]."""
        return float(np.linalg.norm(np.ptp(self.vertices, axis=0)))

    def degenerate_triangles(self) -> str:
        """``""`` when no triangle is degenerate, else a description of the first one and their number.

        Degenerate: area at most :data:`DEGENERATE_AREA` times the square of :attr:`scale` (such a
        triangle has no reliable normal, so the contact geometry is undefined on it).
        """
        areas = self.face_areas
        tiny = np.flatnonzero(areas <= DEGENERATE_AREA * self.scale**2)
        if not len(tiny):
            return ""
        f = int(tiny[0])
        return (f"triangle {f} = {self.triangles[f].tolist()} with area {areas[f]:.3g} m² "
                f"({len(tiny)} such triangle{'s' if len(tiny) > 1 else ''})")

    def is_watertight(self) -> bool:
        """Every edge belongs to exactly two triangles."""
        return self.topology.closed

    def is_oriented(self) -> bool:
        """Consistent orientation (each edge traversed once each way) with outward normals."""
        return self.topology.closed and self.topology.consistent and self.volume() > 0.0

    # ------------------------------------------------------------------ basic geometry
    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return len(self.vertices)

    @property
    def n_triangles(self) -> int:
        """Number of triangles."""
        return len(self.triangles)

    def _corners(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        v, t = self.vertices, self.triangles
        return v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]

    @property
    def face_areas(self) -> FloatArray:
        """(n_triangles,) triangle areas [m²]."""
        if "areas" not in self._cache:
            a, b, c = self._corners()
            self._cache["areas"] = _frozen(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1))
        out: FloatArray = self._cache["areas"]
        return out

    @property
    def face_normals(self) -> FloatArray:
        """(n_triangles, 3) outward unit normals of the flat facets."""
        if "fnormals" not in self._cache:
            a, b, c = self._corners()
            nrm = np.cross(b - a, c - a)
            ln = np.linalg.norm(nrm, axis=1)
            self._cache["fnormals"] = _frozen(nrm / np.where(ln > 0, ln, 1.0)[:, None])
        out: FloatArray = self._cache["fnormals"]
        return out

    def area(self) -> float:
        """Surface area [m²]."""
        return float(self.face_areas.sum())

    def volume(self) -> float:
        """Signed enclosed volume [m³] (positive for outward normals)."""
        a, b, c = self._corners()
        return float(np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0)

    def _normals(self) -> None:
        """Fill the vertex and corner normals of the cache (one pass computes both)."""
        if "corner_pairs" not in self._cache:  # topology only: a body on moved vertices keeps it
            self._cache["corner_pairs"] = tuple(_frozen(a) for a in corner_pairs(self.triangles, self.n_vertices))
        vn, cn = vertex_normals(self.vertices, self.triangles, self.face_normals, self.crease_angle,
                                self._cache["corner_pairs"])
        self._cache["vnormals"] = _frozen(vn)
        self._cache["cnormals"] = _frozen(cn)

    @property
    def vertex_normals(self) -> FloatArray:
        """(n_vertices, 3) angle-weighted unit vertex normals (cached)."""
        if "vnormals" not in self._cache:
            self._normals()
        out: FloatArray = self._cache["vnormals"]
        return out

    @property
    def corner_normals(self) -> FloatArray:
        """(n_triangles, 3, 3) normal of each triangle corner, averaged only across non-crease edges."""
        if "cnormals" not in self._cache:
            self._normals()
        out: FloatArray = self._cache["cnormals"]
        return out

    def cross_section(self, height: float, n_points: int = 256) -> FloatArray:
        """Outer loop of the section by the plane ``z = height``.

        Returns (n_points, 2) ``(x, y)`` [m] at equal arclength, counter-clockwise seen from
        +z, starting where the ray from the loop centroid towards −y leaves the loop (the back).
        """
        z = check_real(height, "height")
        n = check_int(n_points, "n_points", low=8)
        t = self.topology
        loops = section_loops(self.vertices, t.edges, t.face_edges, z)
        if not loops:
            lo, hi = float(self.vertices[:, 2].min()), float(self.vertices[:, 2].max())
            raise fail("height", f"a height that cuts the body (z in ({lo:.4g}, {hi:.4g}) m)", height)
        areas = [polygon_area(loop) for loop in loops]
        k = int(np.argmax(np.abs(areas)))
        loop = loops[k] if areas[k] > 0 else loops[k][::-1]
        return resample_from_back(loop, n)

    def self_intersections(self, region_vertices: ArrayLike | None = None) -> int:
        """Number of intersecting pairs of triangles that share no vertex.

        ``region_vertices`` restricts the count to pairs in which at least one triangle has a
        vertex in the given set. Coplanar overlaps are not counted.
        """
        mask = None
        if region_vertices is not None:
            ids = check_array(region_vertices, "region_vertices", ndim=1, dtype=np.int64)
            if len(ids) and (ids.min() < 0 or ids.max() >= self.n_vertices):
                raise fail("region_vertices", f"vertex ids in [0, {self.n_vertices - 1}]", f"{ids.min()}..{ids.max()}")
            flag = np.zeros(self.n_vertices, dtype=bool)
            flag[ids] = True
            mask = np.any(flag[self.triangles], axis=1)
        return count_self_intersections(self.vertices, self.triangles, mask)
