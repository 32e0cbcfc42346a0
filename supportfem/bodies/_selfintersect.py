"""Self-intersection count of a triangle mesh (pairs of triangles sharing no vertex).

Used by :meth:`supportfem.bodies.triangulated.TriangulatedBody.self_intersections`. Lengths in metres.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .._typing import BoolArray, FloatArray, IntArray

__all__ = ["count_self_intersections"]


def _segment_hits_triangle(p: FloatArray, q: FloatArray, a: FloatArray, b: FloatArray, c: FloatArray) -> BoolArray:
    """(P,) whether segment ``p→q`` crosses triangle ``abc`` (Möller–Trumbore; parallel = no)."""
    e1, e2, d = b - a, c - a, q - p
    pv = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, pv)
    scale = np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1) * np.linalg.norm(d, axis=1)
    ok = np.abs(det) > 1e-12 * scale
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = p - a
    u = np.einsum("ij,ij->i", s, pv) * inv
    qv = np.cross(s, e1)
    v = np.einsum("ij,ij->i", d, qv) * inv
    t = np.einsum("ij,ij->i", e2, qv) * inv
    hit: BoolArray = ok & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) & (t >= 0.0) & (t <= 1.0)
    return hit


def _sphere_pairs(cen: FloatArray, rho: FloatArray) -> IntArray:
    """(k, 2) pairs ``i < j`` whose bounding spheres ``(cen, rho)`` may overlap.

    Triangles are grouped in size levels (factor 2 in ``rho``); each pair of levels is searched
    with the kd-trees of both at the sum of their largest radii.
    """
    rmin = max(float(rho.min()), 1e-300)
    level = np.floor(np.log2(np.maximum(rho, rmin) / rmin)).astype(np.int64)
    groups = [np.flatnonzero(level == lev) for lev in np.unique(level)]
    trees = [cKDTree(cen[g]) for g in groups]
    rmax = [float(rho[g].max()) for g in groups]
    out = []
    for p, (ga, ta) in enumerate(zip(groups, trees, strict=True)):
        pr = ta.query_pairs(2.0 * rmax[p], output_type="ndarray")
        out.append(np.column_stack([ga[pr[:, 0]], ga[pr[:, 1]]]) if len(pr) else np.empty((0, 2), np.int64))
        for q in range(p + 1, len(groups)):
            sm = ta.sparse_distance_matrix(trees[q], rmax[p] + rmax[q], output_type="ndarray")
            if len(sm):
                out.append(np.column_stack([ga[sm["i"]], groups[q][sm["j"]]]))
    # every pair comes from exactly one (level, level) search: no duplicates
    return np.sort(np.vstack(out).astype(np.int64), axis=1)


def count_self_intersections(vertices: FloatArray, triangles: IntArray, mask: BoolArray | None = None) -> int:
    """Number of intersecting pairs of triangles that share no vertex.

    Candidate pairs come from kd-trees on the centroids with bounding spheres (by size
    level), then an axis-aligned box test, then six exact segment–triangle tests per pair.
    With ``mask`` only pairs with at least one masked triangle count.
    """
    v, t = vertices, triangles
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    cen = (a + b + c) / 3.0
    rho = np.sqrt(np.max(np.stack([((p - cen) ** 2).sum(1) for p in (a, b, c)]), axis=0))
    pr = _sphere_pairs(cen, rho)
    i, j = pr[:, 0], pr[:, 1]
    keep = i != j
    keep &= np.einsum("ij,ij->i", cen[i] - cen[j], cen[i] - cen[j]) <= (rho[i] + rho[j]) ** 2
    if mask is not None:
        keep &= mask[i] | mask[j]
    i, j = i[keep], j[keep]
    ti, tj = t[i], t[j]
    shared = np.zeros(len(i), dtype=bool)
    for k in range(3):
        for m in range(3):
            shared |= ti[:, k] == tj[:, m]
    i, j = i[~shared], j[~shared]
    lo = np.minimum(np.minimum(a, b), c)
    hi = np.maximum(np.maximum(a, b), c)
    box = np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)
    i, j = i[box], j[box]
    if len(i) == 0:
        return 0
    hit = np.zeros(len(i), dtype=bool)
    tri = (a, b, c)
    for first, second in ((i, j), (j, i)):
        pa, pb, pc = a[second], b[second], c[second]
        for k in range(3):
            p0, p1 = tri[k][first], tri[(k + 1) % 3][first]
            hit |= _segment_hits_triangle(p0, p1, pa, pb, pc)
    return int(hit.sum())
