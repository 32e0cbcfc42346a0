"""Local certificate for warm-started closest-point queries (no tree search).

Used by :class:`supportfem.query._closest.ClosestPointIndex` when a hint is given; the face rings
it certifies, and their evaluation, are :mod:`supportfem.query._rings`.

Certificate
-----------
Let ``x = p' + σ h n`` with ``n`` the unit normal of a face ``f``, ``σ = ±1`` the side,
``h ≥ 0`` the height above the plane of ``f`` and ``p'`` the projection of ``x`` on that plane,
at in-plane distance ``δ`` from ``f`` (``δ = 0`` when ``x`` is in the normal prism of ``f``),
so that ``dist(x, f)² = h² + δ²``. The triangles evaluated are the *face ring* ``N(f)``, every
triangle with a corner among the three corners of ``f``. With the samples ``s`` and weights
``w_s`` of the index (see :mod:`supportfem.query._closest`), every other triangle has only
corners ``s`` with ``|x − s|² − w_s`` bounding its squared distance from below, so the best
distance in ``N(f)`` is exact as soon as

    |x − s|² − w_s ≥ h² + δ²    for every sample s other than the corners of f.

Writing ``L_s`` for the in-plane distance of the projection of ``s`` from ``f`` and ``η_s`` for
its height on side ``σ``, ``|x − s|² − h² − δ² ≥ max(L_s − δ, 0)² − δ² + η_s² − 2 h η_s``: the
condition is linear in ``h``, so it holds for all ``h ≤ r`` with the *clearance*

    r = min_s E_s / (2 η_s)  over η_s > 0,   E_s = max(L_s − δ₀, 0)² − δ₀² + η_s² − w_s,

provided ``E_s ≥ 0`` for every ``s`` (else ``r = 0``) and ``δ ≤ δ₀``. The clearance is
computed per face and side, for ``δ₀ = 0`` (points in the prism) and for a small
``δ₀ = 0.15 ρ_f`` (``ρ_f`` the largest centroid–corner distance; points just outside the prism,
e.g. over a convex edge), up to a cap ``R``. Only samples near the *tangent ball* of radius
``R`` on side ``σ`` can restrict it: a sample at lifted 4-D distance at least

    max(ρ' + sqrt(R² + W + δ₀²), sqrt(ρ'² + R²) + sqrt(W + δ₀²)),   ρ' = ρ_f + δ₀,

from ``(c + σ R n, 0)`` (``c`` the centroid, ``W`` the largest weight) satisfies the condition
for every ``h ≤ R`` (triangle inequality in the lifted space, convex in ``h``), so the ``K``
nearest lifted samples of that point decide (``K`` = 64, then 192, then a ball of radius
``R/2``; if still not covered the clearance is 0 and the tree decides).

Where a sample's bound falls short of ``R`` (its weight ``w_s`` is the largest squared
enclosing radius of its triangles, loose on stretched meshes), the triangles at that sample
are bounded directly instead: with ``s`` the separation from ``f`` along an in-plane unit
direction (a lower bound of ``L``), ``|x − y|² − h² ≥ s(y)² + η(y)² − 2 h η(y)`` on ``T``,
whose smallest ``(s² + η²)/(2η)`` lies on an edge of ``T`` (closed form per edge), and a
coarser bound off the prism. A point is certified by the largest of the valid bounds.

Clearances are computed lazily by hinted calls, at most a budget per call (the most used
faces first), and cached: belt nodes move little between Newton iterations, so later calls
reuse them. Everything here is a lower bound on distances; a point that is not certified
goes to the tree, so the answers stay exact whatever the mesh.
"""

from __future__ import annotations

import numpy as np

from .._typing import BoolArray, FloatArray, IntArray
from ._bounds import _dot, _edge_ratio_min, _limit, _separation
from ._index_data import IndexData
from ._kernels import _dist2, workers
from ._rings import FaceRings

__all__ = ["IndexData", "LocalCertificate"]


# (tangent-ball radius in units of the cap, lifted samples inspected) per attempt
_ATTEMPTS = ((1.0, 64), (1.0, 192), (0.5, 192))
_ATTEMPTS_SMALL = ((1.0, 24), (1.0, 64), (0.5, 64))
_REACH = 12.0  # clearance cap R in median enclosing radii of the triangles
_REACH_SMALL = 2.0  # level-1 cap R₁ (same unit)
_DELTA = 0.15  # in-plane tolerance δ₀ off the prism, in units of ρ_f
_BLOCK = 1024  # faces per block (keeps the (block, K) temporaries in cache)
_SAFETY = 1.0 - 1e-9  # relative margin on the clearance (rounding)


class LocalCertificate:
    """Cached clearances of a closest-point index (:class:`IndexData`) over its face rings (:attr:`ring`).

    Parameters
    ----------
    index
        The index whose samples, weights, lifted tree and triangle data are used.
    median_radius
        Median enclosing radius of the triangles [m] (sets the cap ``R``).
    """

    def __init__(self, index: IndexData, median_radius: float) -> None:
        self.index = index
        m = index.n_triangles
        v, t = index.vertices, index.triangles
        corners = v[t]  # (m, 3, 3)
        centroid = corners.mean(axis=1)
        self.centroid = np.ascontiguousarray(centroid.T)
        self.rho = np.sqrt(np.max(np.sum((corners - centroid[:, None, :]) ** 2, axis=2), axis=1))
        self.delta0 = _DELTA * self.rho
        self.reach = _REACH * median_radius
        self.reach_small = _REACH_SMALL * median_radius
        self.normal = np.ascontiguousarray(index.unit_normal.T)  # (3, m)
        self.offset = np.einsum("ij,ij->i", index.unit_normal, corners[:, 0, :])  # (m,) n·a [m]
        edge = np.roll(corners, -1, axis=1) - np.roll(corners, 1, axis=1)  # the edge opposite each corner
        out = np.cross(edge, index.unit_normal[:, None, :])
        out /= np.linalg.norm(out, axis=2)[:, :, None]
        inward = np.einsum("mkj,mkj->mk", out, corners - np.roll(corners, -1, axis=1)) > 0.0
        # (3, 3 edges, m) in-plane outward unit normal of the edge opposite each corner
        self.edge_normal = np.ascontiguousarray(np.transpose(np.where(inward[:, :, None], -out, out), (2, 1, 0)))
        self.edge_offset = np.einsum("jkm,mkj->km", self.edge_normal, np.roll(corners, -1, axis=1))  # (3, m)
        self.vertices_t = np.ascontiguousarray(v.T)
        self.samples_t = np.ascontiguousarray(index.samples.T)
        # clearance [m] per side (0: along +n, 1: along −n) for δ₀ = 0 and δ₀ = 0.15 ρ_f; NaN = not yet
        self.clear_in = np.full((2, m), np.nan)
        self.clear_off = np.full((2, m), np.nan)
        self.n_cached = 0  # clearances computed so far
        self.level = np.zeros((2, m), dtype=np.int8)  # 0: none, 1: cap R₁, 2: cap R
        self.ring = FaceRings(index, normal=self.normal, offset=self.offset, centroid=self.centroid, rho=self.rho,
                              vertices_t=self.vertices_t)
        self.rings, self.complete = self.ring.rings, self.ring.complete

    def clearance(
        self, face: IntArray, side: IntArray, inside: BoolArray, need: FloatArray, budget: int
    ) -> FloatArray:
        """(k,) clearance [m] of ``face`` on ``side`` (in the prism or within ``δ₀`` of it).

        Two levels: a cheap one with a small tangent ball (cap ``R₁``, enough for contact
        bands), and, where a point at height ``need`` (k,) [m] is above a capped level-1 value,
        the full one (cap ``R``). At most ``budget`` ``(face, side)`` pairs are computed per
        call (the most used first); the others read as 0 this time (their points go to the tree)
        and are computed by later calls, so a one-off query does not pay for the whole cache.
        """
        for lev in (1, 2):
            if budget <= 0:
                break
            if lev == 1:
                todo = self.level[side, face] == 0
            else:
                capped = self.clear_in[side, face] >= self.reach_small * _SAFETY * (1.0 - 1e-9)
                todo = (self.level[side, face] == 1) & capped & (need > self.reach_small * _SAFETY)
            if not np.any(todo):
                continue
            keys, count = np.unique(face[todo] * 2 + side[todo], return_counts=True)
            if len(keys) > budget:
                keys = np.sort(keys[np.argsort(-count, kind="stable")[:budget]])
            budget -= len(keys)
            if lev == 1:
                new = np.unique(keys // 2)
                new = new[np.all(self.level[:, new] == 0, axis=0)]
                for start in range(0, len(new), _BLOCK):
                    self.ring.fill_slot_bounds(new[start : start + _BLOCK])
            attempts = _ATTEMPTS_SMALL if lev == 1 else _ATTEMPTS
            cap = self.reach_small if lev == 1 else self.reach
            for start in range(0, len(keys), _BLOCK):
                key = keys[start : start + _BLOCK]
                self.n_cached += len(key)
                self.level[key % 2, key // 2] = lev
                # where k samples do not cover the tangent ball: more samples, then a smaller ball
                for reach, k in attempts:
                    short = self._compute(key // 2, key % 2, reach * cap, k)
                    key = key[short]
                    if len(key) == 0:
                        break
        out: FloatArray = np.where(inside, self.clear_in[side, face], self.clear_off[side, face])
        return np.nan_to_num(out, nan=0.0)

    def _compute(self, face: IntArray, side: IntArray, big_r: float, k: int) -> BoolArray:
        """Fill the clearances (cap ``big_r`` [m]) of the distinct pairs ``(face, side)``.

        Returns where the ``k`` nearest lifted samples did not cover the tangent ball.
        """
        idx = self.index
        sg: FloatArray = (1.0 - 2.0 * side).astype(np.float64)
        nrm = self.normal[:, face]
        d0 = self.delta0[face]
        rp = self.rho[face] + d0
        wd = idx.lift_w + d0 * d0
        thr = np.maximum(rp + np.sqrt(big_r * big_r + wd), np.sqrt(rp * rp + big_r * big_r) + np.sqrt(wd))
        thr *= 1.0 + 1e-9
        q = np.zeros((len(face), 4))
        q[:, :3] = (self.centroid[:, face] + sg * big_r * nrm).T
        k = min(k, idx.n_samples)
        dist, smp = idx.tree.query(q, k=k, distance_upper_bound=float(thr.max()),
                                   workers=workers(len(q)))
        dist = dist.reshape(len(face), k)
        smp = smp.reshape(len(face), k)
        near = dist < thr[:, None]
        covered = (k == idx.n_samples) | ~near[:, -1]
        complete = covered & self.complete[face]
        cs = idx.sample_of_vertex[idx.triangles[face]]
        for j in range(3):
            near &= smp != cs[:, j : j + 1]
        # (1) sample bound |x − s|² − w_s ≥ h² + δ², on the (k, K) block
        lim_in, lim_off = self._sample_limits(face, sg, d0, np.where(near, smp, 0), big_r)
        lim_in[~near] = np.inf
        lim_off[~near] = np.inf
        # (2) where it is short of the cap, the triangles at the sample (outside the face ring)
        row, col = np.nonzero(lim_in < big_r)
        if len(row):
            ws = smp[row, col]
            complete[row[idx.has_overflow[ws]]] = False
            tri = idx.ring_pad[ws].ravel()  # short rings repeat an entry
            wr = np.repeat(row, idx.pad)
            # each (face, triangle) pair once: a triangle is at up to three weak samples
            pair, inv = np.unique(wr * idx.n_triangles + tri, return_inverse=True)
            pr, pt = pair // idx.n_triangles, pair % idx.n_triangles
            fr = face[pr]
            corner = idx.triangles[pt]
            outside = np.ones(len(pt), dtype=bool)
            for j in range(3):
                c = idx.triangles[fr, j]
                outside &= (corner[:, 0] != c) & (corner[:, 1] != c) & (corner[:, 2] != c)
            t_in, t_off = self._triangle_limits(fr, sg[pr], d0[pr], pt)
            alt_in = np.where(outside, t_in, np.inf)[inv].reshape(-1, idx.pad).min(axis=1)
            alt_off = np.where(outside, t_off, np.inf)[inv].reshape(-1, idx.pad).min(axis=1)
            lim_in[row, col] = np.maximum(lim_in[row, col], alt_in)
            lim_off[row, col] = np.maximum(lim_off[row, col], alt_off)
        for lim, store in ((lim_in, self.clear_in), (lim_off, self.clear_off)):
            r = np.minimum(lim.min(axis=1), big_r)
            # several levels are each valid (for heights up to their value): keep the largest
            store[side, face] = np.fmax(store[side, face], np.where(complete, r * _SAFETY, 0.0))
        short: BoolArray = ~covered
        return short

    def _sample_limits(
        self, face: IntArray, sg: FloatArray, d0: FloatArray, s: IntArray, big_r: float
    ) -> tuple[FloatArray, FloatArray]:
        """(k, K) largest ``h`` [m] keeping ``|x − s|² − w_s ≥ h² + δ²`` (δ = 0, δ ≤ δ₀).

        ``face``, ``sg``, ``d0`` are (k,) and the samples ``s`` (k, K).
        """
        idx = self.index
        pos = self.samples_t[:, s]  # (3, k, K)
        nf = self.normal[:, face][:, :, None]
        height = pos[0] * nf[0] + pos[1] * nf[1] + pos[2] * nf[2] - self.offset[face][:, None]
        eta = sg[:, None] * height
        # in-plane distance L from the edge half-planes (a lower bound, exact off the corners)
        lat = np.zeros(s.shape)
        for k in range(3):
            m = self.edge_normal[:, k, face][:, :, None]
            np.maximum(lat, pos[0] * m[0] + pos[1] * m[1] + pos[2] * m[2] - self.edge_offset[k, face][:, None], out=lat)
        plane2 = lat * lat
        base = eta * eta - idx.weight[s]
        # exact L where the bound is short of the cap
        row, col = np.nonzero(plane2 + base < 2.0 * np.maximum(eta, 0.0) * big_r)
        if len(row):
            f = face[row]
            p = pos[:, row, col]
            hh = height[row, col]
            plane2[row, col] = np.maximum(_dist2(p - hh * self.normal[:, f], np.take(idx.pre, f, axis=1)), 0.0)
        e_in = plane2 + base
        dd = d0[:, None]
        e_off = np.maximum(np.sqrt(plane2) - dd, 0.0) ** 2 - dd * dd + base
        return _limit(e_in, eta), _limit(e_off, eta)

    def _triangle_limits(
        self, face: IntArray, sg: FloatArray, d0: FloatArray, tri: IntArray
    ) -> tuple[FloatArray, FloatArray]:
        """Largest ``h`` [m] for which triangle ``tri`` stays at least ``sqrt(h² + δ²)`` away.

        Uses separations along unit directions (the in-plane outward edge normals of ``face``,
        the in-plane and full centroid directions, the normal): lower bounds ``L_T`` of the
        in-plane and ``D_T`` of the full distance between the triangles, then
        ``|x − y|² − h² − δ² ≥ D_T² − 2 h η_max`` (δ = 0) or
        ``max(L_T − δ₀, 0)² − δ₀² − 2 h η_max`` (δ ≤ δ₀), ``η_max`` the largest corner height.
        """
        vt = self.vertices_t
        pt = [vt[:, c] for c in self.index.triangles[tri].T]  # 3 × (3, P) corners of the other triangle
        pf = [vt[:, c] for c in self.index.triangles[face].T]
        nf = self.normal[:, face]
        hts = [sg * _dot(c - pf[0], nf) for c in pt]
        eta_max = np.maximum(np.maximum(hts[0], hts[1]), hts[2])
        eta_min = np.minimum(np.minimum(hts[0], hts[1]), hts[2])
        lat = np.full(len(tri), -np.inf)
        for k in range(3):
            m = self.edge_normal[:, k, face]  # (3, P) in-plane outward normal of the edge opposite corner k
            lat = np.maximum(lat, _separation(pt, [pf[(k + 1) % 3]], m, unit=True))
        dc = (pt[0] + pt[1] + pt[2] - pf[0] - pf[1] - pf[2]) / 3.0
        lat = np.maximum(lat, _separation(pt, pf, dc - _dot(dc, nf) * nf))
        full = np.maximum(np.maximum(lat, _separation(pt, pf, dc)), np.maximum(eta_min, -eta_max))
        lat = np.maximum(lat, 0.0)
        full = np.maximum(full, 0.0)
        e_in = full * full
        e_off = np.maximum(lat - d0, 0.0) ** 2 - d0 * d0
        e_off = np.where(eta_max <= 0.0, e_off + eta_max * eta_max, e_off)
        # in the prism: min over T of (s² + η²)/(2η) for each in-plane direction separating T
        # from the face (s ≥ 0 on all of T); each gives a valid bound, keep the largest
        ratio = np.zeros(len(tri))
        dirs = [(self.edge_normal[:, k, face], [pf[(k + 1) % 3]]) for k in range(3)]
        dirs.append((dc - _dot(dc, nf) * nf, pf))
        for u, ref in dirs:
            un = np.sqrt(_dot(u, u))
            unit = u / np.where(un > 0.0, un, 1.0)
            hi = _dot(ref[0], unit)
            for c in ref[1:]:
                hi = np.maximum(hi, _dot(c, unit))
            sep = [_dot(c, unit) - hi for c in pt]
            ok = (un > 0.0) & (np.minimum(np.minimum(sep[0], sep[1]), sep[2]) >= 0.0)
            r_u = np.full(len(tri), np.inf)
            for i, j in ((0, 1), (1, 2), (2, 0)):
                r_u = np.minimum(r_u, _edge_ratio_min(sep[i], sep[j], hts[i], hts[j]))
            ratio = np.maximum(ratio, np.where(ok, r_u, 0.0))
        lim_in = np.maximum(_limit(e_in, eta_max), ratio)
        return lim_in, _limit(e_off, eta_max)
