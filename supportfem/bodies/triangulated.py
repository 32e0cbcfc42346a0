"""A closed triangulated body surface (a body scan) with smoothed contact geometry.

:class:`TriangulatedBody` implements the :class:`~supportfem.bodies.analytic.Body` protocol on
a watertight, outward-oriented triangle mesh:

* the closest point on the flat facets is exact (see :mod:`supportfem.query._closest`);
* the contact geometry is *smoothed* so that facets do not imprint on the pressure: the
  normal is the normalised barycentric interpolation of (angle-weighted, crease-aware) vertex
  normals, and the gap is measured to the Phong-tessellated curved patch

      S(b) = p(b) − α Σ_i b_i ((p(b) − v_i)·N_i) N_i,   x = S(b) + gap · n_s(b),

  the foot ``b`` solved exactly by Newton's method from the flat closest point (so both faces of
  an edge give the same foot on it, also for points inside the body), with shape factor
  ``α = 1/2`` (the value for which a circular arc, and a sphere, are reproduced to fourth order
  in the facet angle; ``α = 1`` overshoots by the flat sag);
* ``hessian`` is the symmetrised ``∂n_s/∂x`` of the normal carried by that foot (implicit
  function theorem), the counterpart of the Hessian of the signed distance the analytic bodies
  return; ``∇gap`` itself differs from ``n_s`` by the angle between the Phong patch's own normal
  and the interpolated one, second order in the facet angle.

Coordinates are in metres. Test bodies: :meth:`TriangulatedBody.cylinder`,
:meth:`TriangulatedBody.ellipsoid`. Scans: :meth:`TriangulatedBody.from_file` (see
:mod:`supportfem.bodies.scans`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._typing import FloatArray, IntArray
from .._validation import check_array, check_int, check_positive, check_real, fail
from ..errors import InvalidInputError
from ..materials.tissue import SoftTissueContact
from ..query._closest import ClosestPointIndex, FacetHit
from ..query._smooth import barycentric_gradients, smooth_query, vertex_normals
from ._bodyfile import read_body_file
from ._meshfile import write_surface
from ._meshinput import MAX_COORDINATE, checked_landmarks, checked_regions, checked_thickness, checked_triangles
from ._meshinput import frozen as _frozen
from ._primitives import _icosphere, cylinder_mesh
from ._sections import polygon_area, resample_from_back, section_loops
from ._selfintersect import count_self_intersections
from ._topology import Topology, _orient, merge_vertices
from .analytic import SurfaceQuery

__all__ = ["MAX_COORDINATE", "Topology", "TriangulatedBody", "merge_vertices"]


class TriangulatedBody:
    """A closed, outward-oriented triangle mesh used as a rigid body surface.

    Parameters
    ----------
    vertices
        (n_vertices, 3) vertex positions [m].
    triangles
        (n_triangles, 3) vertex indices, counter-clockwise seen from outside.
    landmarks
        Named points ``{name: (3,) [m]}`` (e.g. ``"navel"``); they follow the surface in
        :meth:`with_vertices`.
    regions
        Named vertex sets ``{name: (k,) int}``.
    tissue_thickness
        (n_vertices,) soft-tissue thickness under each vertex [m], or ``None``.
    tissue
        The soft-tissue law of the layer of thickness ``tissue_thickness`` (default
        :class:`~supportfem.materials.tissue.SoftTissueContact` with its documented parameters when
        a thickness is given); :attr:`tissue` is what :func:`supportfem.solve_wearing` presses the
        belt into by default. Needs ``tissue_thickness``.
    name
        Free label.
    check
        Validate the mesh (finite, indices in range, no degenerate triangle, watertight,
        consistently and outward oriented). Use ``check=False`` + :meth:`oriented` to repair.
    crease_angle
        Dihedral angle [deg] above which an edge is a crease: the normals on either side are
        not averaged (keeps the side of a capped cylinder exactly radial).
    phong_factor
        Shape factor ``α`` of the Phong patch (0 = flat facets).
    """

    def __init__(
        self,
        vertices: ArrayLike,
        triangles: ArrayLike,
        *,
        landmarks: Mapping[str, ArrayLike] | None = None,
        regions: Mapping[str, ArrayLike] | None = None,
        tissue_thickness: ArrayLike | None = None,
        tissue: SoftTissueContact | None = None,
        name: str = "",
        check: bool = True,
        crease_angle: float = 60.0,
        phong_factor: float = 0.5,
    ) -> None:
        v = check_array(vertices, "vertices", shape=(None, 3), min_len=4)
        far = np.flatnonzero(np.max(np.abs(v), axis=1) > MAX_COORDINATE)
        if len(far):
            raise fail("vertices", f"coordinates [m] within ±{MAX_COORDINATE:g}",
                       f"vertex {int(far[0])} at {v[far[0]].tolist()} ({len(far)} such vertices)")
        t = checked_triangles(triangles, len(v))
        self.vertices: FloatArray = _frozen(v.astype(float))
        self.triangles: IntArray = _frozen(t)
        self.name = str(name)
        self.crease_angle = check_real(crease_angle, "crease_angle", low=0.0, high=180.0)
        self.phong_factor = check_real(phong_factor, "phong_factor", low=0.0, high=1.0)
        self.landmarks: dict[str, FloatArray] = checked_landmarks(landmarks)
        self.regions: dict[str, IntArray] = checked_regions(regions, len(v))
        self.tissue_thickness: FloatArray | None = None
        if tissue_thickness is not None:
            self.tissue_thickness = checked_thickness(tissue_thickness, len(v))
        if tissue is not None and not isinstance(tissue, SoftTissueContact):
            raise fail("tissue", "a SoftTissueContact or None", type(tissue).__name__)
        if tissue is not None and self.tissue_thickness is None:
            raise fail("tissue", "None for a body without tissue_thickness (give the layer's thickness too)",
                       tissue)
        self._tissue = tissue
        self._cache: dict[str, Any] = {}
        self.topology = Topology(t, len(v))
        if check:
            self._check()

    @property
    def tissue(self) -> SoftTissueContact | None:
        """What the body is made of under its surface: the soft-tissue law of its layer, or ``None`` (rigid).

        A body with a ``tissue_thickness`` is soft (the law given at construction, else
        :class:`~supportfem.materials.tissue.SoftTissueContact` with its documented parameters);
        without one it is rigid. :func:`supportfem.solve_wearing` uses this law as the contact law
        when none is given (a rigid body gets the penalty law).
        """
        if self.tissue_thickness is None:
            return None
        return SoftTissueContact() if self._tissue is None else self._tissue

    # ------------------------------------------------------------------ validation
    @property
    def scale(self) -> float:
        """Diagonal of the bounding box [m]."""
        return float(np.linalg.norm(np.ptp(self.vertices, axis=0)))

    def _check(self) -> None:
        areas = self.face_areas
        tiny = np.flatnonzero(areas <= 1e-12 * self.scale**2)
        if len(tiny):
            f = int(tiny[0])
            raise InvalidInputError(
                f"The 'triangles' parameter must contain no degenerate triangle. Got triangle {f} = "
                f"{self.triangles[f].tolist()} with area {areas[f]:.3g} m² instead."
            )
        problem = self.topology.first_problem()
        if problem:
            raise InvalidInputError(f"The 'triangles' parameter must describe a closed surface. {problem}")
        vol = self.volume()
        if vol <= 0.0:
            raise InvalidInputError(
                "The 'triangles' parameter must be oriented with outward normals (positive signed volume). "
                f"Got a signed volume of {vol:.6g} m³ instead; build with check=False and call .oriented()."
            )

    def is_watertight(self) -> bool:
        """Every edge belongs to exactly two triangles."""
        return self.topology.closed

    def is_oriented(self) -> bool:
        """Consistent orientation (each edge traversed once each way) with outward normals."""
        return self.topology.closed and self.topology.consistent and self.volume() > 0.0

    def oriented(self) -> TriangulatedBody:
        """A copy with consistent, outward orientation (each connected component separately)."""
        tri = _orient(self.vertices, self.triangles, self.topology)
        return self._replace(triangles=tri, check=True)

    def _replace(self, **changes: Any) -> TriangulatedBody:
        kwargs: dict[str, Any] = {
            "vertices": self.vertices,
            "triangles": self.triangles,
            "landmarks": self.landmarks,
            "regions": self.regions,
            "tissue_thickness": self.tissue_thickness,
            "tissue": self._tissue,
            "name": self.name,
            "check": True,
            "crease_angle": self.crease_angle,
            "phong_factor": self.phong_factor,
        }
        kwargs.update(changes)
        v = kwargs.pop("vertices")
        t = kwargs.pop("triangles")
        return TriangulatedBody(v, t, **kwargs)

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

    @property
    def vertex_normals(self) -> FloatArray:
        """(n_vertices, 3) angle-weighted unit vertex normals (cached)."""
        if "vnormals" not in self._cache:
            nrm, _ = vertex_normals(self.vertices, self.triangles, self.face_normals, self.crease_angle)
            self._cache["vnormals"] = _frozen(nrm)
        out: FloatArray = self._cache["vnormals"]
        return out

    @property
    def corner_normals(self) -> FloatArray:
        """(n_triangles, 3, 3) normal of each triangle corner, averaged only across non-crease edges."""
        if "cnormals" not in self._cache:
            _, cn = vertex_normals(self.vertices, self.triangles, self.face_normals, self.crease_angle)
            self._cache["cnormals"] = _frozen(cn)
        out: FloatArray = self._cache["cnormals"]
        return out

    def _index(self) -> ClosestPointIndex:
        if "index" not in self._cache:
            self._cache["index"] = ClosestPointIndex(self.vertices, self.triangles, self.topology.neighbors)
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
        h = None
        if hint is not None:
            h = check_array(hint, "hint", shape=(len(x),), dtype=np.int64)
            if len(h) and (h.min() < 0 or h.max() >= self.n_triangles):
                raise fail("hint", f"face indices in [0, {self.n_triangles - 1}]", f"{h.min()}..{h.max()}")
        if len(x) == 0:
            e = np.empty((0, 3))
            return FacetHit(np.empty(0, dtype=np.int64), e, e.copy(), np.empty(0))
        return self._index().query(x, h)

    def query(self, points: ArrayLike, *, hint: ArrayLike | None = None, curvature: bool = True) -> SurfaceQuery:
        """Smoothed closest-point query (see the module docstring).

        Parameters
        ----------
        points
            (n, 3) query points [m].
        hint
            (n,) faces returned by a previous call for nearby points (warm start).
        curvature
            Compute ``hessian`` (n, 3, 3) [1/m]; ``False`` saves time and returns ``None``.

        Returns
        -------
        SurfaceQuery
            ``gap`` (n,) [m] to the smoothed surface (> 0 outside), ``normal`` (n, 3) the
            interpolated unit normal, ``closest`` = ``x − gap·normal`` (n, 3) [m] (the foot on the
            smoothed surface), ``hessian``, ``face`` (n,) and ``barycentric`` (n, 3) of the foot.
        """
        hit = self.closest_facets(points, hint=hint)
        x = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 3).T)
        gap, nrm, closest, hess, bary, face = smooth_query(
            x, hit, self._coordinate_major(), self.triangles, self.phong_factor, self._phong_iterations, curvature,
            self.topology.neighbors,
        )
        return SurfaceQuery(
            gap=gap,
            normal=nrm,
            closest=closest,
            hessian=hess,
            face=face,
            barycentric=bary,
        )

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

    # ------------------------------------------------------------------ derived bodies
    def with_vertices(self, new_vertices: ArrayLike, *, check: bool = True) -> TriangulatedBody:
        """Same topology and metadata on moved vertices (a new posture).

        Landmarks are carried along: each keeps its barycentric position on its closest
        triangle and its offset along that triangle's normal.
        """
        v = check_array(new_vertices, "new_vertices", shape=(self.n_vertices, 3))
        marks: dict[str, FloatArray] = {}
        if self.landmarks:
            names = list(self.landmarks)
            pts = np.array([self.landmarks[k] for k in names])
            hit = self.closest_facets(pts)
            offset = np.einsum("ij,ij->i", pts - hit.point, self.face_normals[hit.face])
            tri = self.triangles[hit.face]
            a, b, c = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
            nrm = np.cross(b - a, c - a)
            nrm /= np.linalg.norm(nrm, axis=1)[:, None]
            new = np.einsum("ni,nik->nk", hit.barycentric, v[tri]) + offset[:, None] * nrm
            marks = {k: new[i] for i, k in enumerate(names)}
        return self._replace(vertices=v, landmarks=marks, check=check)

    def translated(self, shift: ArrayLike) -> TriangulatedBody:
        """The body moved by ``shift`` (3,) [m]."""
        d = check_array(shift, "shift", shape=(3,))
        marks = {k: val + d for k, val in self.landmarks.items()}
        return self._replace(vertices=self.vertices + d, landmarks=marks, check=False)

    # ------------------------------------------------------------------ files
    @classmethod
    def from_file(
        cls,
        path: str | Path,
        *,
        units: str = "m",
        check: bool = True,
        orient: bool = True,
        merge_tolerance: float | None = None,
        file_format: str | None = None,
        thickness_field: str = "tissue_thickness",
        tissue_thickness: float | None = None,
        tissue: SoftTissueContact | None = None,
        name: str | None = None,
    ) -> TriangulatedBody:
        """Read a closed body surface from a mesh file.

        Parameters
        ----------
        path
            File to read (format from the extension unless ``file_format`` is given).
        units
            Length unit of the file: ``"m"``, ``"cm"`` or ``"mm"``; coordinates are scaled to metres.
        check
            Check the surface (closed, manifold, oriented, no degenerate triangle, plausible size).
        orient
            Repair an inconsistent or inward orientation instead of refusing it.
        merge_tolerance
            Vertices closer than this [m, after scaling] are merged; default ``1e-9`` × the
            bounding-box diagonal. Vertex order (first occurrences) is preserved.
        file_format
            meshio format name, to override the extension.
        thickness_field
            Name of a point-data field read as ``tissue_thickness`` [file units] if present.
        tissue_thickness
            A uniform skin + subcutaneous-fat thickness [m] under the whole scan (used instead of the
            file's field). A scan with a thickness, from either, is soft: its
            :attr:`~supportfem.bodies.triangulated.TriangulatedBody.tissue` is the default contact law
            of :func:`supportfem.solve_wearing`; without one it is rigid.
        tissue
            The soft-tissue law of that layer (default
            :class:`~supportfem.materials.tissue.SoftTissueContact`); needs a thickness.
        name
            Body name (default: the file stem).

        Raises
        ------
        MeshReadError
            The file is missing, malformed, holds no triangles, non-finite coordinates, or a
            surface that is open, non-manifold, degenerate or (with ``orient=False``) misoriented.
        InvalidInputError
            Bad arguments, or a body size implausible for ``units``.
        """
        return read_body_file(
            TriangulatedBody, path, units=units, check=check, orient=orient, merge_tolerance=merge_tolerance,
            file_format=file_format, thickness_field=thickness_field, tissue_thickness=tissue_thickness,
            tissue=tissue, name=name)

    def to_file(self, path: str | Path, *, file_format: str | None = None, binary: bool = False) -> None:
        """Write the surface (coordinates in metres) to ``path``; the format follows the extension.

        ``tissue_thickness`` is written as point data for formats that keep it (VTU, VTK). STL is
        written as ASCII (full precision) unless ``binary=True`` (single precision, ~1e-8 relative).
        """
        write_surface(path, self.vertices, self.triangles, self.tissue_thickness, file_format=file_format,
                      binary=binary)

    # ------------------------------------------------------------------ test bodies
    @classmethod
    def cylinder(
        cls,
        radius: float,
        height: float,
        n_around: int,
        n_along: int,
        capped: bool = True,
        *,
        bottom: float = 0.0,
        **kwargs: Any,
    ) -> TriangulatedBody:
        """Circular cylinder about the z axis from ``z = bottom`` to ``bottom + height`` [m].

        ``n_around`` facets around, ``n_along`` rows; ``capped=True`` closes both ends with
        fans (watertight). An open (uncapped) tube is built with ``check=False``.
        """
        r = check_positive(radius, "radius")
        h = check_positive(height, "height")
        na = check_int(n_around, "n_around", low=3)
        nz = check_int(n_along, "n_along", low=1)
        z0 = check_real(bottom, "bottom")
        verts, tris = cylinder_mesh(r, h, na, nz, bool(capped), z0)
        kwargs.setdefault("name", "cylinder")
        if not capped:
            kwargs["check"] = False
        return cls(verts, tris, **kwargs)

    @classmethod
    def ellipsoid(
        cls,
        a: float,
        b: float,
        c: float,
        n: int,
        *,
        center: ArrayLike = (0.0, 0.0, 0.0),
        **kwargs: Any,
    ) -> TriangulatedBody:
        """Ellipsoid with semi-axes ``a, b, c`` [m] along x, y, z from a geodesic icosphere.

        Every icosahedron edge is split into ``n`` segments: ``20 n²`` triangles,
        ``10 n² + 2`` vertices.
        """
        sa, sb, sc = (check_positive(val, name) for val, name in ((a, "a"), (b, "b"), (c, "c")))
        freq = check_int(n, "n", low=1)
        ctr = check_array(center, "center", shape=(3,))
        verts, tris = _icosphere(freq)
        kwargs.setdefault("name", "ellipsoid")
        return cls(verts * np.array([sa, sb, sc]) + ctr, tris, **kwargs)

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return f"TriangulatedBody{label}({self.n_vertices} vertices, {self.n_triangles} triangles)"

