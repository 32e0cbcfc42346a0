"""The face ring of every triangle and the bounds that skip most of a ring.

The *face ring* ``N(f)`` of a face ``f`` is every triangle with a corner among the three corners
of ``f`` (:mod:`supportfem.query._certify` proves when the best distance over it is exact).
:meth:`FaceRings.minimum` evaluates it for many points at once: a ring triangle is evaluated
only when a lower bound of its distance is below the distance to ``f`` itself — the distance
to its plane, and, for points in the prism of ``f``, that distance combined with one edge
half-plane (two affine functions of the point's height and plane parameters per ring slot,
:meth:`FaceRings.fill_slot_bounds`, kept in float32).
"""

from __future__ import annotations

import numpy as np

from .._typing import BoolArray, FloatArray, IntArray
from ._bounds import _dot
from ._index_data import IndexData
from ._kernels import _dist2

__all__ = ["FaceRings"]

_SLOT_TOL = 1e-5  # relative allowance for the float32 ring-slot bounds


class FaceRings:
    """The (m, P) face rings of a closest-point index and their per-slot lower bounds.

    Parameters
    ----------
    index
        The index (triangles, samples and their rings, precomputed triangle data).
    normal, offset
        (3, m) unit normals and (m,) plane offsets ``n·a`` [m] of the triangles.
    centroid, rho
        (3, m) centroids [m] and (m,) largest centroid–corner distances [m].
    vertices_t
        (3, n_vertices) vertex positions [m].

    ``rings`` (m, P) lists each face's ring padded with the face itself; ``complete`` (m,) says
    where the ring is whole (no sample's triangle list overflowed, P wide enough); both depend on
    the index's :class:`~supportfem.query._sampling.SampleTopology` only and are kept there, so an
    index of the same triangles on moved vertices (same samples) reads them instead of sorting
    again. The slot bounds are filled per face on first use (:meth:`fill_slot_bounds`).
    """

    def __init__(
        self,
        index: IndexData,
        *,
        normal: FloatArray,
        offset: FloatArray,
        centroid: FloatArray,
        rho: FloatArray,
        vertices_t: FloatArray,
    ) -> None:
        self.index = index
        self.normal, self.offset, self.centroid, self.rho = normal, offset, centroid, rho
        self.vertices_t = vertices_t
        m = index.n_triangles
        st = index.sample_topology
        shared = st.face_rings  # integer arrays of the samples' topology: kept there for moved meshes
        if shared is None:
            shared = _face_rings(index)
            st.face_rings = shared
        self.rings: IntArray = shared[0]
        self.complete: BoolArray = shared[1]
        self.planes = np.ascontiguousarray(np.column_stack([normal.T, offset]))  # (m, 4)
        # (8, m, P) float32 ring-slot bounds, filled per face on first use (np.zeros: pages untouched)
        self.slot_coef = np.zeros((8, *self.rings.shape), dtype=np.float32)
        self.ring_below = np.zeros((2, m), dtype=bool)  # per side: the whole ring on the far side

    def minimum(
        self,
        x: FloatArray,
        pts: IntArray,
        face: IntArray,
        d2: FloatArray,
        prism: tuple[FloatArray, FloatArray, FloatArray] | None = None,
    ) -> tuple[FloatArray, IntArray]:
        """Best squared distance [m²] and face over the face ring of ``face`` for points ``pts``.

        ``d2`` (k,) is the squared distance to ``face`` itself. Ring triangles whose lower
        bound is not below ``sqrt(d2)`` are skipped: the plane distance, and, for points in the
        prism given by ``prism = (h, v, w)`` (signed height [m] and plane parameters, (k,) each),
        the plane distance combined with one edge half-plane (:meth:`fill_slot_bounds`).
        """
        best_d2 = d2.copy()
        best_f = face.copy()
        if prism is None:
            sub = np.arange(len(pts))
            rings = self.rings[face]  # (k, P)
            xp = x[:, pts]
            pl = self.planes[rings]  # (k, P, 4): unit normal, offset
            pd = pl[:, :, 0] * xp[0][:, None] + pl[:, :, 1] * xp[1][:, None] + pl[:, :, 2] * xp[2][:, None]
            pd -= pl[:, :, 3]
            lim = np.sqrt(np.maximum(d2, 0.0)) * (1.0 + _SLOT_TOL)
            cand = (pd * pd < (lim * lim)[:, None]) & (rings != face[:, None])
        else:
            # a ring entirely on the far side of the plane cannot come closer than the face
            sub = np.flatnonzero(~self.ring_below[(prism[0] < 0.0).astype(np.int64), face])
            fs = face[sub]
            rings = self.rings[fs]
            h, v, w = (q[sub].astype(np.float32)[:, None] for q in prism)
            co = self.slot_coef[:, fs]  # (8, k, P) float32
            pd = co[0] * h + co[1] * v + co[2] * w + co[3]
            ed = co[4] * h + co[5] * v + co[6] * w + co[7]
            np.minimum(ed, 0.0, out=ed)
            lim = np.sqrt(np.maximum(d2[sub], 0.0)) + _SLOT_TOL * (np.abs(prism[0][sub]) + 4.0 * self.rho[fs])
            cand = pd * pd + ed * ed < (lim * lim).astype(np.float32)[:, None]
        row, col = np.nonzero(cand)
        if len(row):
            tri = rings[row, col]
            p = sub[row]
            dd = _dist2(x[:, pts[p]], np.take(self.index.pre, tri, axis=1))
            low = best_d2.copy()
            np.minimum.at(low, p, dd)
            win = np.flatnonzero((dd == low[p]) & (dd < best_d2[p]))[::-1]  # the first in ring order wins
            best_d2[p[win]] = dd[win]
            best_f[p[win]] = tri[win]
        return best_d2, best_f

    def fill_slot_bounds(self, face: IntArray) -> None:
        """Fill ``slot_coef`` for ``face``: per ring slot, two affine functions of ``(h, v, w)``.

        For ``x = a + v ab + w ac + h n`` (``n``, ``a``, ``ab``, ``ac`` of the face) and a ring
        triangle ``T``, ``pd = n_T·x − o_T`` is the signed distance to its plane and
        ``ed = μ·(x − u)`` the signed in-plane distance inside one of its edges (``u`` on the
        edge, ``μ`` the inward unit edge normal in the plane of ``T``, the edge chosen to
        separate ``T`` from the face centroid the most), so ``dist(x, T)² ≥ pd² + min(ed, 0)²``.
        Own-face slots get ``pd = 10¹⁸`` (never candidates). Stored in float32; the rounding is
        covered by the tolerance in :meth:`minimum`.
        """
        idx = self.index
        rings = self.rings[face]  # (k, P)
        pre = idx.pre[:, face][:, :, None]  # (15, k, 1)
        nf = self.normal[:, face][:, :, None]
        a, ab, ac = pre[0:3], pre[3:6], pre[6:9]
        nt = self.normal[:, rings]  # (3, k, P)
        coef = np.empty((8, *rings.shape))
        for j, vec in enumerate((nf, ab, ac)):
            coef[j] = _dot(nt, vec)
        coef[3] = _dot(nt, a) - self.offset[rings]
        corners = self.vertices_t[:, idx.triangles[rings]]  # (3, k, P, 3)
        cen = self.centroid[:, face][:, :, None]
        best = np.full(rings.shape, np.inf)
        for e in range(3):
            u1, u2, u3 = corners[..., (e + 1) % 3], corners[..., (e + 2) % 3], corners[..., e]
            eu = u2 - u1
            mu = np.stack([nt[1] * eu[2] - nt[2] * eu[1], nt[2] * eu[0] - nt[0] * eu[2], nt[0] * eu[1] - nt[1] * eu[0]])
            mu /= np.sqrt(_dot(mu, mu))
            mu *= np.where(_dot(mu, u3 - u1) < 0.0, -1.0, 1.0)
            at_c = _dot(mu, cen - u1)
            pick = at_c < best
            best = np.where(pick, at_c, best)
            for j, vec in enumerate((nf, ab, ac)):
                coef[4 + j] = np.where(pick, _dot(mu, vec), coef[4 + j])
            coef[7] = np.where(pick, _dot(mu, a - u1), coef[7])
        own = rings == face[:, None]
        coef[3][own] = 1e18
        coef[4:, own] = 0.0
        self.slot_coef[:, face] = coef.astype(np.float32)
        hts = _dot(nf[:, :, :, None], corners - a[:, :, :, None])  # (k, P, 3) corner heights
        self.ring_below[0, face] = np.all(hts <= 0.0, axis=(1, 2))
        self.ring_below[1, face] = np.all(hts >= 0.0, axis=(1, 2))


def _face_rings(idx: IndexData) -> tuple[IntArray, BoolArray]:
    """(m, P) ring of each face (the triangles at the samples of its corners, each once, padded
    with the face) and (m,) whether it is whole."""
    m = idx.n_triangles
    cs = idx.sample_of_vertex[idx.triangles]  # (m, 3) sample of each corner
    rp = np.sort(idx.ring_pad[cs].reshape(m, -1), axis=1)
    dup = np.zeros(rp.shape, dtype=bool)
    dup[:, 1:] = rp[:, 1:] == rp[:, :-1]
    rp[dup] = m
    rp.sort(axis=1)
    count = np.sum(rp < m, axis=1)
    width = int(min(count.max(), max(np.quantile(count, 0.999), 1)))
    rings = rp[:, :width]
    own = np.broadcast_to(np.arange(m)[:, None], rings.shape)
    rings = np.ascontiguousarray(np.where(rings == m, own, rings))
    complete = (count <= width) & ~np.any(idx.has_overflow[cs], axis=1)
    return rings, complete
