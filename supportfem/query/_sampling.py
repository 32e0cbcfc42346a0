"""The topology of the surface samples of a closest-point index: what a moved mesh can keep.

:class:`~supportfem.query._closest.ClosestPointIndex` samples a triangle mesh at its used vertices
plus the nodes of an ``ℓ``-fold uniform subdivision of each triangle whose subdivision level ``ℓ``
is above 1 (triangles much larger than the median). Which triangles each sample touches (the CSR
*ring* of a sample, its padded copy, the overflow flags) depends only on the triangles and on the
levels, not on where the vertices are. :class:`SampleTopology` holds those integer arrays; an index
of the same triangles on moved vertices whose levels did not change takes them over instead of
sorting them again (the arrays are the same, so are the answers). It also keeps the *face rings*
of the local certificate (:mod:`supportfem.query._rings`), which depend on nothing else.
"""

from __future__ import annotations

import numpy as np

from .._typing import BoolArray, IntArray

__all__ = ["SampleTopology", "subdivision_nodes"]


def subdivision_nodes(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Parameters ``(v, w)`` (k,) of the nodes of an ``m``-fold uniform subdivision, corners excluded."""
    i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="ij")
    corner = ((i == 0) & (j == 0)) | ((i == m) & (j == 0)) | ((i == 0) & (j == m))
    keep = (i + j <= m) & ~corner
    return i[keep] / m, j[keep] / m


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

    Attributes
    ----------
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
        local certificate built on these samples (``None`` before).
    """

    def __init__(self, triangles: IntArray, n_vertices: int, level: IntArray) -> None:
        t = triangles
        self.triangles = t
        self.level = level
        self.used = np.flatnonzero(np.bincount(t.ravel(), minlength=n_vertices) > 0)
        vid = np.full(n_vertices, -1, dtype=np.int64)
        vid[self.used] = np.arange(len(self.used))
        owner = [np.empty(0, dtype=np.int64)]
        for lev in np.unique(level[level > 1]):
            big = np.flatnonzero(level == lev)
            owner.append(np.repeat(big, len(subdivision_nodes(int(lev))[0])))
        own = np.concatenate(owner)
        nu = len(self.used)
        self.n_samples = nu + len(own)
        self.sample_of_vertex = vid
        self.sample_vertex = np.concatenate([self.used, np.full(self.n_samples - nu, -1, dtype=np.int64)])
        self.rows = np.concatenate([vid[t.ravel()], nu + np.arange(len(own))])
        self.cols = np.concatenate([np.repeat(np.arange(len(t)), 3), own])
        order = np.argsort(self.rows, kind="stable")
        self.ring = self.cols[order]
        counts = np.bincount(self.rows, minlength=self.n_samples)
        self.ring_ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.pad = int(np.clip(np.quantile(counts, 0.97), 1, 8))
        take = np.minimum(np.arange(self.pad)[None, :], np.maximum(counts - 1, 0)[:, None])
        self.ring_pad = self.ring[self.ring_ptr[:-1, None] + take]
        self.has_overflow: BoolArray = counts > self.pad
        self.face_rings: tuple[IntArray, BoolArray] | None = None

    def fits(self, triangles: IntArray, level: IntArray) -> bool:
        """Whether an index of ``triangles`` with subdivision levels ``level`` has these samples."""
        same = triangles is self.triangles or np.array_equal(triangles, self.triangles)
        return bool(same and np.array_equal(level, self.level))
