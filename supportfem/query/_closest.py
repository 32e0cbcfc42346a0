"""Exact closest points on a closed triangle mesh, vectorised over many query points.

The engine behind :meth:`supportfem.bodies.triangulated.TriangulatedBody.query`; the distance
kernels are in :mod:`supportfem.query._kernels`.

Algorithm
---------
Candidates come from a :class:`scipy.spatial.cKDTree` on *samples* of the surface: the used
mesh vertices plus, for the few triangles much larger than the median (cylinder cap fans),
the nodes of a uniform sub-division of that triangle. Each sample ``s`` carries a weight
``w_s``, the largest squared enclosing radius of the (sub-)triangles it is a corner of. For a
query point ``x`` the triangles incident to its first samples in order of the *power
distance* ``π_s(x) = |x − s|² − w_s`` are evaluated with the exact point–triangle distance
(all seven Voronoi regions), and the answer is *certified*: writing the closest point ``p``
of a triangle ``T`` as a convex combination ``Σ λ_i s_i`` of the corners of its
(sub-)triangle of enclosing radius ``R``,

    Σ λ_i |x − s_i|² = |x − p|² + Σ λ_i |s_i − p|²  ≤  |x − p|² + R²,

so ``dist(x, T)² ≥ min_i π_{s_i}(x)``. Once the ``J``-th sample has ``π_J ≥ d_best²``, no
triangle without a corner among the first ``J`` samples can beat ``d_best``: the answer is
exact. Power order is plain nearest-neighbour order in 4-D after lifting the samples to
``(s, sqrt(W − w_s))`` (``W = max w``) and querying at ``(x, 0)``. Points not certified by the
first neighbours are retried with more, and finally with a ball search (always exact).

A *hint* (the faces of a previous call) avoids the tree for most points: walk on the mesh
from the hinted face to the face ``f`` whose normal prism contains ``x`` (or nearly, within a
small in-plane ``δ₀``). If ``f`` is a facet of the convex hull and ``x`` lies on its outer side,
the plane distance is exact. Otherwise, if the height of ``x`` over ``f`` is within the cached
*clearance* of ``f`` on that side, the best distance over the face ring of ``f`` (the
triangles sharing a corner with it) is exact (see :mod:`supportfem.query._certify`); a
lower-bound filter skips most ring triangles. Everything else goes through the tree, starting
from the distance to ``f`` as an upper bound. Clearances are computed lazily by hinted calls
(a bounded number per call) and cached; a cold query (no hint) starts the walk from a grid
proposal (:mod:`supportfem.query._hintgrid`) and uses only the clearances already cached.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .._typing import BoolArray, FloatArray, IntArray
from ._certify import LocalCertificate
from ._hintgrid import HintGrid
from ._kernels import _dist2, point_triangle, workers
from ._sampling import SampleTopology, subdivision_nodes

__all__ = ["ClosestPointIndex", "FacetHit", "point_triangle"]


_COLD_STEPS = 10  # walk steps from the grid's proposal
_MIN_BUDGET = 2048  # new clearances per hinted call: at least this, or 1/4 of the points
_CHUNK = 8192  # pairs per kernel call (keeps the temporaries in cache)


@dataclass(frozen=True)
class FacetHit:
    """Exact closest point of each query point on the flat triangle mesh.

    Attributes
    ----------
    face
        (n,) index of the closest triangle.
    barycentric
        (n, 3) barycentric coordinates of the closest point in ``face`` (each in [0, 1]).
    point
        (n, 3) closest point on the flat mesh [m].
    distance
        (n,) unsigned distance ``|x − point|`` [m].
    """

    face: IntArray
    barycentric: FloatArray
    point: FloatArray
    distance: FloatArray


def _enclosing_radius(a: FloatArray, b: FloatArray, c: FloatArray) -> FloatArray:
    """(m,) radius of the smallest circle enclosing each triangle [m]."""
    la = np.einsum("ij,ij->i", b - c, b - c)
    lb = np.einsum("ij,ij->i", c - a, c - a)
    lc = np.einsum("ij,ij->i", a - b, a - b)
    longest = np.maximum(np.maximum(la, lb), lc)
    obtuse = 2.0 * longest >= la + lb + lc  # the longest side squared ≥ the sum of the others
    area2 = np.linalg.norm(np.cross(b - a, c - a), axis=1)  # twice the area
    circum = np.sqrt(la * lb * lc) / np.maximum(2.0 * area2, 1e-300)
    out: FloatArray = np.where(obtuse, 0.5 * np.sqrt(longest), circum)
    return out


_subdivision_nodes = subdivision_nodes  # its former name here


def _csr_expand(ptr: IntArray, sel: IntArray) -> tuple[IntArray, IntArray]:
    """For CSR rows ``sel``: (position in ``sel``, flat index into the CSR data) of every entry."""
    cnt = ptr[sel + 1] - ptr[sel]
    rep = np.repeat(np.arange(len(sel)), cnt)
    off = np.arange(len(rep)) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    return rep, ptr[sel[rep]] + off


class ClosestPointIndex:
    """Search structure for exact closest points on a triangle mesh.

    Parameters
    ----------
    vertices
        (n_vertices, 3) vertex positions [m].
    triangles
        (n_triangles, 3) vertex indices.
    neighbors
        (n_triangles, 3) triangle across the edge opposite each corner (-1 on a boundary).
    samples
        The :attr:`sample_topology` of an index of the same triangles (on other vertex positions):
        taken over when the subdivision levels agree (the same integer arrays, so the same
        answers), else built anew on its vertex part.

    Notes
    -----
    The tree holds the samples lifted to 4-D, ``(s, sqrt(W − w_s))`` with ``w_s`` the largest
    squared enclosing radius of the (sub-)triangles at sample ``s``: the 4-D distance from
    ``(x, 0)`` is ``π_s(x) + W`` with the power distance ``π_s = |x − s|² − w_s``, and every
    triangle without a sample among the first ``J`` (in power order) is at least
    ``sqrt(π_J)`` away. This uses the local triangle size, so graded scans stay efficient.
    """

    def __init__(
        self, vertices: FloatArray, triangles: IntArray, neighbors: IntArray, *, samples: SampleTopology | None = None
    ) -> None:
        v = np.ascontiguousarray(vertices, dtype=float)
        t = np.ascontiguousarray(triangles, dtype=np.int64)
        self.vertices = v
        self.triangles = t
        self.neighbors = np.asarray(neighbors, dtype=np.int64)
        a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
        ab, ac = b - a, c - a
        aa = np.einsum("ij,ij->i", ab, ab)
        bc = np.einsum("ij,ij->i", ab, ac)
        cc = np.einsum("ij,ij->i", ac, ac)
        det = aa * cc - bc * bc
        self.pre = np.ascontiguousarray(np.vstack([a.T, ab.T, ac.T, aa, bc, cc, cc / det, -bc / det, aa / det]))
        nrm = np.cross(ab, ac)
        self.unit_normal = nrm / np.linalg.norm(nrm, axis=1)[:, None]
        self.scale = float(np.linalg.norm(np.ptp(v, axis=0)))
        self.tol2 = (1e-12 * self.scale) ** 2
        self.n_triangles = len(t)
        # --- samples: used vertices + sub-division nodes of oversized triangles
        radius = _enclosing_radius(a, b, c)
        r_big = 2.5 * float(np.median(radius))
        level = np.maximum(1, np.ceil(radius / r_big - 1e-9)).astype(np.int64)
        sub_r2 = (radius / level) ** 2
        st = samples if samples is not None and samples.fits(t, level) else SampleTopology(t, len(v), level, samples)
        self.sample_topology = st
        pts = [v[st.used]]
        for lev in np.unique(level[level > 1]):
            big = np.flatnonzero(level == lev)
            sv, sw = subdivision_nodes(int(lev))
            sub = a[big, None, :] + sv[None, :, None] * ab[big, None, :] + sw[None, :, None] * ac[big, None, :]
            pts.append(sub.reshape(-1, 3))
        self.samples = np.vstack(pts)
        self.n_samples = st.n_samples
        self.sample_of_vertex = st.sample_of_vertex
        self.median_radius = float(np.median(radius))
        self.sample_vertex = st.sample_vertex
        # sample -> incident triangles (CSR) and sample weights
        self.ring, self.ring_ptr = st.ring, st.ring_ptr
        weight = np.zeros(self.n_samples)
        np.maximum.at(weight, st.rows, sub_r2[st.cols])
        self.weight = weight
        # padded rings (n_samples, pad); short rings repeat their first entry, long ones overflow
        self.pad, self.ring_pad, self.has_overflow = st.pad, st.ring_pad, st.has_overflow
        self.lift_w = float(weight.max())
        lifted = np.column_stack([self.samples, np.sqrt(np.maximum(self.lift_w - weight, 0.0))])
        self.tree = cKDTree(lifted)
        self._hull: BoolArray | None = None
        self._local: LocalCertificate | None = None
        self._grid: HintGrid | None = None

    # ------------------------------------------------------------------ evaluation
    def _pairs_d2(self, x: FloatArray, pid: IntArray, tid: IntArray) -> FloatArray:
        out = np.empty(len(pid))
        for s in range(0, len(pid), _CHUNK):
            p, t = pid[s : s + _CHUNK], tid[s : s + _CHUNK]
            out[s : s + _CHUNK] = _dist2(x[:, p], np.take(self.pre, t, axis=1))
        return out

    def _offer(self, best: _Best, pts: IntArray, d2: FloatArray, face: IntArray) -> None:
        """Candidates ``(d2, face)`` for points ``pts`` (a point may repeat)."""
        if len(pts) == 0:
            return
        cur = best.d2.copy()
        np.minimum.at(cur, pts, d2)
        win = np.flatnonzero((d2 == cur[pts]) & (d2 < best.d2[pts]))
        best.d2[pts[win]] = d2[win]
        best.face[pts[win]] = face[win]

    def _eval_rings(self, best: _Best, x: FloatArray, pts: IntArray, smp: IntArray) -> None:
        """Evaluate the incident triangles of sample ``smp[i]`` for point ``pts[i]`` (distinct points)."""
        tid = self.ring_pad[smp]
        d2 = self._pairs_d2(x, np.repeat(pts, self.pad), tid.ravel()).reshape(-1, self.pad)
        j = np.argmin(d2, axis=1)
        r = np.arange(len(pts))
        dj = d2[r, j]
        better = dj < best.d2[pts]
        best.d2[pts[better]] = dj[better]
        best.face[pts[better]] = tid[r[better], j[better]]
        big = self.has_overflow[smp]
        if np.any(big):
            pp, ss = pts[big], smp[big]
            rep, flat = _csr_expand(self.ring_ptr, ss)
            extra = flat - self.ring_ptr[ss[rep]] >= self.pad
            rep, tri = rep[extra], self.ring[flat[extra]]
            self._offer(best, pp[rep], self._pairs_d2(x, pp[rep], tri), tri)

    # ------------------------------------------------------------------ tree search
    def _tree_search(self, best: _Best, x: FloatArray, todo: IntArray, k: int) -> IntArray:
        """Refine and certify ``todo`` with the ``k`` first samples in power order; return the rest."""
        k = min(k, self.n_samples)
        q = np.zeros((len(todo), 4))
        q[:, :3] = x[:, todo].T
        dist, smp = self.tree.query(q, k=k, workers=workers(len(q)))
        power = (dist.reshape(len(todo), k) ** 2) - self.lift_w
        smp = smp.reshape(len(todo), k)
        complete = k == self.n_samples
        alive = np.ones(len(todo), dtype=bool)
        for j in range(k):
            alive &= power[:, j] < best.d2[todo] + self.tol2
            if not np.any(alive) or (j == k - 1 and not complete):
                break
            idx = np.flatnonzero(alive)
            self._eval_rings(best, x, todo[idx], smp[idx, j])
        if complete:
            return np.empty(0, dtype=np.int64)
        return todo[alive]

    def _ball_search(self, best: _Best, x: FloatArray, todo: IntArray) -> None:
        """Exact fallback: every sample with power distance below ``d_best²``."""
        q = np.zeros((len(todo), 4))
        q[:, :3] = x[:, todo].T
        rad = np.sqrt(best.d2[todo] + self.tol2 + self.lift_w) * (1.0 + 1e-12)
        lists = self.tree.query_ball_point(q, rad, workers=workers(len(q)))
        counts = np.array([len(item) for item in lists], dtype=np.int64)
        if counts.sum() == 0:
            return
        smp = np.concatenate([np.asarray(item, dtype=np.int64) for item in lists])
        pts = np.repeat(todo, counts)
        rep, flat = _csr_expand(self.ring_ptr, smp)
        tri = self.ring[flat]
        self._offer(best, pts[rep], self._pairs_d2(x, pts[rep], tri), tri)

    # ------------------------------------------------------------------ hint path
    def hull_facets(self) -> BoolArray:
        """(n_triangles,) whether each triangle is a facet of the convex hull of the vertices."""
        if self._hull is None:
            from scipy.spatial import ConvexHull, QhullError

            nv = len(self.vertices)
            try:
                used = np.flatnonzero(np.bincount(self.triangles.ravel(), minlength=nv) > 0)
                hull = ConvexHull(self.vertices[used])
            except (QhullError, ValueError):
                self._hull = np.zeros(self.n_triangles, dtype=bool)
                return self._hull
            key_h = np.sort(used[hull.simplices], axis=1).astype(np.int64)
            key_t = np.sort(self.triangles, axis=1)
            code_h = (key_h[:, 0] * nv + key_h[:, 1]) * nv + key_h[:, 2]
            code_t = (key_t[:, 0] * nv + key_t[:, 1]) * nv + key_t[:, 2]
            order = np.argsort(code_h)
            pos = np.clip(np.searchsorted(code_h[order], code_t), 0, len(code_h) - 1)
            match = code_h[order][pos] == code_t
            agree = np.einsum("ij,ij->i", self.unit_normal, hull.equations[order[pos], :3]) > 0.5
            self._hull = match & agree
        return self._hull

    def _walk(self, x: FloatArray, face: IntArray, steps: int = 4) -> tuple[IntArray, BoolArray, FloatArray]:
        """Walk from ``face`` towards the face whose normal prism contains each point.

        Returns the faces, whether each point is in the prism of its face, and the (2, n)
        parameters ``(v, w)`` of its projection ``a + v ab + w ac`` on the plane of that face.
        """
        face = face.copy()
        inside = np.zeros(len(face), dtype=bool)
        vw = np.empty((2, len(face)))
        act = np.arange(len(face))
        for _ in range(steps + 1):
            f = face[act]
            pre = np.take(self.pre, f, axis=1)
            px = x[0, act] - pre[0]
            py = x[1, act] - pre[1]
            pz = x[2, act] - pre[2]
            d1 = pre[3] * px + pre[4] * py + pre[5] * pz
            d2 = pre[6] * px + pre[7] * py + pre[8] * pz
            v = pre[12] * d1 + pre[13] * d2
            w = pre[13] * d1 + pre[14] * d2
            vw[0, act] = v
            vw[1, act] = w
            u = 1.0 - v - w
            worst = np.where((u <= v) & (u <= w), 0, np.where(v <= w, 1, 2))  # np.argmin order
            ok = np.minimum(np.minimum(u, v), w) >= 0.0
            inside[act[ok]] = True
            nxt = self.neighbors[f, worst]
            move = ~ok & (nxt >= 0)
            face[act[move]] = nxt[move]
            act = act[move]
            if len(act) == 0:
                break
        return face, inside, vw

    def local(self) -> LocalCertificate:
        """The face rings and clearances of the local certificate (built on first use)."""
        if self._local is None:
            self._local = LocalCertificate(self, self.median_radius)
        return self._local

    def grid(self) -> HintGrid:
        """The grid proposing start faces for cold queries (built on first use)."""
        if self._grid is None:
            cen = self.vertices[self.triangles].mean(axis=1)
            self._grid = HintGrid(cen, 3.0 * self.median_radius, self.local().reach)
        return self._grid

    def _hint_search(self, best: _Best, x: FloatArray, hint: IntArray, budget: int, steps: int = 4) -> IntArray:
        """Certify what the hint allows; return the points left for the tree.

        At most ``budget`` missing face clearances are computed (and cached) by this call.

        After the walk, a point above a convex-hull facet whose prism contains it has the
        plane distance; any other point within the clearance of its face (see
        :mod:`supportfem.query._certify`) has the best distance over the face ring.
        """
        face, inside, vw = self._walk(x, hint, steps)
        loc = self.local()
        d2 = _dist2(x, np.take(self.pre, face, axis=1))
        nr = loc.normal[:, face]
        h = nr[0] * x[0] + nr[1] * x[1] + nr[2] * x[2] - loc.offset[face]
        done = self.hull_facets()[face] & inside & (h > 0.0)
        cand = np.flatnonzero(~done)
        fc, hc = face[cand], h[cand]
        r = loc.clearance(fc, (hc < 0.0).astype(np.int64), inside[cand], np.abs(hc), budget)
        lateral2 = np.maximum(d2[cand] - hc * hc, 0.0)
        near = inside[cand] | (lateral2 <= (loc.delta0[fc] * (1.0 - 1e-6)) ** 2)
        ok = near & (np.abs(hc) <= r)
        c = cand[ok]
        best.d2[:] = d2  # the walk's face: exact on hull facets, an upper bound elsewhere
        best.face[:] = face
        ci = inside[c]
        for sel, prism in ((c[ci], True), (c[~ci], False)):
            best.d2[sel], best.face[sel] = loc.ring.minimum(
                x, sel, face[sel], d2[sel], (h[sel], vw[0, sel], vw[1, sel]) if prism else None
            )
        done[c] = True
        return np.flatnonzero(~done)

    # ------------------------------------------------------------------ public
    def query(self, points: FloatArray, hint: IntArray | None = None) -> FacetHit:
        """Exact closest points of ``points`` (n, 3) [m]; ``hint`` (n,) faces of a previous call."""
        x = np.ascontiguousarray(np.asarray(points, dtype=float).T)
        n = x.shape[1]
        best = _Best(n)
        todo = np.arange(n)
        if hint is not None:
            budget = max(_MIN_BUDGET, n // 4)
            todo = self._hint_search(best, x, np.asarray(hint, dtype=np.int64), budget=budget)
        elif self._local is not None and self._local.n_cached:
            # cold: start from the grid's proposal; only clearances cached by hinted calls are used
            todo = self._hint_search(best, x, self.grid().propose(x), budget=0, steps=_COLD_STEPS)
        for k in (4, 16, 64):
            if len(todo) == 0:
                break
            todo = self._tree_search(best, x, todo, k)
        if len(todo):
            self._ball_search(best, x, todo)
        _, v, w = point_triangle(x, np.take(self.pre, best.face, axis=1))
        bary = np.clip(np.stack([1.0 - v - w, v, w], axis=1), 0.0, 1.0)
        bary /= bary.sum(axis=1, keepdims=True)
        pts = np.einsum("ij,ijk->ik", bary, self.vertices[self.triangles[best.face]])
        return FacetHit(face=best.face, barycentric=bary, point=pts, distance=np.linalg.norm(x.T - pts, axis=1))


class _Best:
    """Running minimum per query point."""

    def __init__(self, n: int) -> None:
        self.d2 = np.full(n, np.inf)
        self.face = np.zeros(n, dtype=np.int64)
