"""The topology of the surface samples of a closest-point index: what a moved mesh can keep.

:class:`~supportfem.query._closest.ClosestPointIndex` samples a triangle mesh at its used vertices
plus the nodes of an ``ℓ``-fold uniform subdivision of each triangle whose subdivision level ``ℓ``
is above 1 (triangles much larger than the median). Which triangles each sample touches (the CSR
*ring* of a sample, its padded copy, the overflow flags) depends only on the triangles and on the
levels, not on where the vertices are. :class:`SampleTopology` holds those integer arrays; an index
of the same triangles on moved vertices whose levels did not change takes them over instead of
sorting them again (the arrays are the same, so are the answers). It also keeps the *face rings*
of the local certificate (:mod:`supportfem.query._rings`), which depend on nothing else. When the
levels did change (a posed body: a few of the oversized triangles cross a level), the vertex part
(:class:`VertexIncidence`: the vertex samples and their triangles) and the face rings are still
taken over; only the subdivision nodes are appended anew.
"""

from __future__ import annotations

import numpy as np

from .._typing import BoolArray, IntArray

__all__ = ["SampleTopology", "VertexIncidence", "subdivision_nodes"]


def subdivision_nodes(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Parameters ``(v, w)`` (k,) of the nodes of an ``m``-fold uniform subdivision, corners excluded."""
    i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="ij")
    corner = ((i == 0) & (j == 0)) | ((i == m) & (j == 0)) | ((i == 0) & (j == m))
    keep = (i + j <= m) & ~corner
    return i[keep] / m, j[keep] / m


class VertexIncidence:
    """The vertex samples of a triangle mesh and their triangles: the part of
    :class:`SampleTopology` that depends on the triangles only (shared by every level pattern).

    Parameters
    ----------
    triangles
        (m, 3) vertex indices.
    n_vertices
        Number of vertices (used or not).
    """

    def __init__(self, triangles: IntArray, n_vertices: int) -> None:
        t = triangles
        self.triangles = t
        self.n_vertices = int(n_vertices)
        self.used = np.flatnonzero(np.bincount(t.ravel(), minlength=n_vertices) > 0)
        vid = np.full(n_vertices, -1, dtype=np.int64)
        vid[self.used] = np.arange(len(self.used))
        self.sample_of_vertex = vid
        self.rows = vid[t.ravel()]  # (3m,) sample of each corner
        self.cols = np.repeat(np.arange(len(t)), 3)
        self.ring = self.cols[np.argsort(self.rows, kind="stable")]
        self.counts = np.bincount(self.rows, minlength=len(self.used))
        #: face rings of :class:`~supportfem.query._rings.FaceRings` per ring width ``P`` (they read
        #: the padded rings of vertex samples only)
        self.face_rings: dict[int, tuple[IntArray, BoolArray]] = {}

    def same_triangles(self, triangles: IntArray, n_vertices: int) -> bool:
        """Whether ``triangles`` on ``n_vertices`` vertices are the mesh of this incidence."""
        same = triangles is self.triangles or np.array_equal(triangles, self.triangles)
        return bool(same and n_vertices == self.n_vertices)


class SampleTopology:
    """Sample ↔ triangle incidence of an index (integer arrays only; read-only once built).

    Parameters
    ----------
    triangles
        (m, 3) vertex indices.
    n_vertices
        Number of vertices (used or not).
    level
        (m,) subdivision level of each triangle (1: the triangle adds no sample).
    base
        The sample topology of the same triangles with other levels, whose vertex part
        (:class:`VertexIncidence`) is taken over.

    Attributes
    ----------
    vertex_part
        The :class:`VertexIncidence` (vertex samples first, each sample's corners in triangle order).
    used
        (n_used,) the vertices that are corners of some triangle (the first samples, in order).
    sample_of_vertex
        (n_vertices,) sample of each vertex (−1 for an unused one).
    sample_vertex
        (n_samples,) vertex of each sample (−1 for a subdivision node).
    rows, cols
        (3m + k,) sample and triangle of each incidence (corners first, then subdivision nodes).
    ring, ring_ptr
        CSR lists of the triangles at each sample, (3m + k,) and (n_samples + 1,).
    pad, ring_pad, has_overflow
        Ring width ``P`` (≤ 8), the (n_samples, P) padded rings (short rings repeat their first
        entry) and (n_samples,) whether a ring is longer than ``P``.
    face_rings
        ``(rings, complete)`` of :class:`~supportfem.query._rings.FaceRings`, set by the first
        local certificate built on samples of this vertex part and width ``P`` (``None`` before).

    Notes
    -----
    A subdivision node is a sample of one triangle only, and its row follows every vertex
    row, so the CSR ring is the vertex part's ring followed by the owners of the nodes, the
    same arrays as a stable sort of all incidences.
    """

    def __init__(self, triangles: IntArray, n_vertices: int, level: IntArray,
                 base: SampleTopology | None = None) -> None:
        t = triangles
        self.triangles = t
        self.level = level
        vp: VertexIncidence = VertexIncidence(t, n_vertices) if base is None else base.vertex_part
        if base is not None and not vp.same_triangles(t, n_vertices):
            vp = VertexIncidence(t, n_vertices)
        self.vertex_part: VertexIncidence = vp
        self.used = vp.used
        self.sample_of_vertex = vp.sample_of_vertex
        owner = [np.empty(0, dtype=np.int64)]
        for lev in np.unique(level[level > 1]):
            big = np.flatnonzero(level == lev)
            owner.append(np.repeat(big, len(subdivision_nodes(int(lev))[0])))
        own = np.concatenate(owner)
        nu = len(self.used)
        self.n_samples = nu + len(own)
        self.sample_vertex = np.concatenate([self.used, np.full(self.n_samples - nu, -1, dtype=np.int64)])
        self.rows = np.concatenate([vp.rows, nu + np.arange(len(own))])
        self.cols = np.concatenate([vp.cols, own])
        self.ring = np.concatenate([vp.ring, own])
        counts = np.concatenate([vp.counts, np.ones(len(own), dtype=vp.counts.dtype)])
        self.ring_ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.pad = int(np.clip(np.quantile(counts, 0.97), 1, 8))
        take = np.minimum(np.arange(self.pad)[None, :], np.maximum(counts - 1, 0)[:, None])
        self.ring_pad = self.ring[self.ring_ptr[:-1, None] + take]
        self.has_overflow: BoolArray = counts > self.pad

    @property
    def face_rings(self) -> tuple[IntArray, BoolArray] | None:
        """The face rings of these samples (see the class docstring), or ``None`` before they are built."""
        return self.vertex_part.face_rings.get(self.pad)

    @face_rings.setter
    def face_rings(self, value: tuple[IntArray, BoolArray]) -> None:
        self.vertex_part.face_rings[self.pad] = value

    def fits(self, triangles: IntArray, level: IntArray) -> bool:
        """Whether an index of ``triangles`` with subdivision levels ``level`` has these samples."""
        same = triangles is self.triangles or np.array_equal(triangles, self.triangles)
        return bool(same and np.array_equal(level, self.level))
