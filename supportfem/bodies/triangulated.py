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

import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray, IntArray
from .._validation import check_array, check_int, check_positive, check_real, fail
from ..errors import InvalidInputError
from ..materials.tissue import SoftTissueContact
from ..query._smooth import corner_pairs
from ._bodyfile import read_body_file
from ._meshfile import write_surface
from ._meshinput import MAX_COORDINATE, checked_landmarks, checked_regions, checked_thickness, checked_triangles
from ._meshinput import frozen as _frozen
from ._primitives import _icosphere, cylinder_mesh
from ._surface_queries import SurfaceQueries
from ._topology import Topology, _orient, merge_vertices

__all__ = ["MAX_COORDINATE", "Topology", "TriangulatedBody", "merge_vertices"]


class TriangulatedBody(SurfaceQueries):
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

    Notes
    -----
    ``_shared`` is internal (:meth:`with_vertices`): the data of a body with the same triangles
    that depend on the triangles only — :attr:`topology`, the corner pairs of the vertex normals,
    the sample topology of the closest-point index and its face rings — taken over instead of
    computed again; everything that depends on the vertex positions is computed for the new body.
    """

    #: cache entries that depend on the triangles only (carried to a body on moved vertices)
    _TOPOLOGY_KEYS = ("corner_pairs", "sample_topology")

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
        _shared: Mapping[str, Any] | None = None,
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
        shared = {} if _shared is None else dict(_shared)
        topology = shared.pop("topology", None)
        self.topology = topology if isinstance(topology, Topology) else Topology(t, len(v))
        self._cache.update({k: shared[k] for k in self._TOPOLOGY_KEYS if k in shared})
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
    def _check(self) -> None:
        degenerate = self.degenerate_triangles()
        if degenerate:
            raise InvalidInputError(
                f"The 'triangles' parameter must contain no degenerate triangle. Got {degenerate} instead.")
        problem = self.topology.first_problem()
        if problem:
            raise InvalidInputError(f"The 'triangles' parameter must describe a closed surface. {problem}")
        vol = self.volume()
        if vol <= 0.0:
            raise InvalidInputError(
                "The 'triangles' parameter must be oriented with outward normals (positive signed volume). "
                f"Got a signed volume of {vol:.6g} m³ instead; build with check=False and call .oriented()."
            )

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

    # ------------------------------------------------------------------ derived bodies
    def with_vertices(self, new_vertices: ArrayLike, *, check: bool = True) -> TriangulatedBody:
        """Same topology and metadata on moved vertices (a new posture).

        Landmarks are carried along: each keeps its barycentric position on its closest
        triangle and its offset along that triangle's normal. What depends on the triangles only
        (the edge topology, the vertex-normal corner pairs, the sample topology and face rings of
        the closest-point index) is taken over, not recomputed; the answers of the new body's
        queries are those of a body built from scratch on the same vertices.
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
        return self._replace(vertices=v, landmarks=marks, check=check, _shared=self._topology_data())

    def _topology_data(self) -> dict[str, Any]:
        """The data of this body that depend on its triangles only (see :meth:`with_vertices`)."""
        if "corner_pairs" not in self._cache:  # built once here, then shared by every moved copy
            self._cache["corner_pairs"] = tuple(_frozen(a) for a in corner_pairs(self.triangles, self.n_vertices))
        data: dict[str, Any] = {k: self._cache[k] for k in self._TOPOLOGY_KEYS if k in self._cache}
        if "index" in self._cache:
            data["sample_topology"] = self._cache["index"].sample_topology
        data["topology"] = self.topology
        return data

    def translated(self, shift: ArrayLike) -> TriangulatedBody:
        """Deprecated: the body moved by ``shift`` (3,) [m]; use :meth:`with_vertices`.

        ``body.with_vertices(body.vertices + shift)`` gives the same body (its landmarks follow the
        surface). Emits a :class:`DeprecationWarning`; will be removed in a later release.
        """
        warnings.warn("TriangulatedBody.translated is deprecated; use body.with_vertices(body.vertices + shift).",
                      DeprecationWarning, stacklevel=2)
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

