"""Vertex and triangle arrays of the test bodies: capped cylinder and geodesic (ico)sphere.

Used by :meth:`supportfem.bodies.triangulated.TriangulatedBody.cylinder` and
:meth:`~supportfem.bodies.triangulated.TriangulatedBody.ellipsoid` (which validate the arguments).
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray, IntArray
from ._topology import merge_vertices

__all__ = ["cylinder_mesh"]


def cylinder_mesh(
    radius: float, height: float, n_around: int, n_along: int, capped: bool, bottom: float
) -> tuple[FloatArray, IntArray]:
    """Vertices (k, 3) [m] and outward triangles (m, 3) of a cylinder about the z axis.

    ``n_around`` facets around, ``n_along`` rows from ``z = bottom`` to ``bottom + height``;
    ``capped`` closes both ends with fans about a centre vertex.
    """
    r, h, na, nz, z0 = radius, height, n_around, n_along, bottom
    th = 2.0 * np.pi * np.arange(na) / na
    zs = z0 + h * np.arange(nz + 1) / nz
    ring = np.stack([r * np.cos(th), r * np.sin(th)], axis=1)
    verts = np.concatenate([np.column_stack([ring, np.full(na, zk)]) for zk in zs])
    k, j = np.meshgrid(np.arange(nz), np.arange(na), indexing="ij")
    p00 = (k * na + j).ravel()
    p01 = (k * na + (j + 1) % na).ravel()
    p10 = ((k + 1) * na + j).ravel()
    p11 = ((k + 1) * na + (j + 1) % na).ravel()
    tris = [np.stack([p00, p01, p11], 1), np.stack([p00, p11, p10], 1)]
    if capped:
        cb, ct = len(verts), len(verts) + 1
        verts = np.vstack([verts, [[0.0, 0.0, z0], [0.0, 0.0, z0 + h]]])
        jj = np.arange(na)
        tris.append(np.stack([np.full(na, cb), (jj + 1) % na, jj], 1))
        top = nz * na
        tris.append(np.stack([np.full(na, ct), top + jj, top + (jj + 1) % na], 1))
    return verts, np.concatenate(tris)


def _icosphere(freq: int) -> tuple[FloatArray, IntArray]:
    """Unit geodesic sphere: every icosahedron edge split into ``freq`` segments."""
    phi = 0.5 * (1.0 + 5.0**0.5)
    ico = np.array(
        [[-1, phi, 0], [1, phi, 0], [-1, -phi, 0], [1, -phi, 0], [0, -1, phi], [0, 1, phi],
         [0, -1, -phi], [0, 1, -phi], [phi, 0, -1], [phi, 0, 1], [-phi, 0, -1], [-phi, 0, 1]],
        dtype=float,
    )  # fmt: skip
    faces = np.array(
        [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
         [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
         [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]],
        dtype=np.int64,
    )  # fmt: skip
    n = freq
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    keep = i + j <= n
    ii, jj = i[keep], j[keep]
    local = -np.ones((n + 1, n + 1), dtype=np.int64)
    local[ii, jj] = np.arange(len(ii))
    up_i, up_j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    up = up_i + up_j <= n - 1
    a0 = local[up_i[up], up_j[up]]
    tri_local = [np.stack([a0, local[up_i[up] + 1, up_j[up]], local[up_i[up], up_j[up] + 1]], 1)]
    dn = up_i + up_j <= n - 2
    tri_local.append(
        np.stack([local[up_i[dn] + 1, up_j[dn]], local[up_i[dn] + 1, up_j[dn] + 1], local[up_i[dn], up_j[dn] + 1]], 1)
    )
    tl = np.concatenate(tri_local)
    pts, tris = [], []
    for k, (fa, fb, fc) in enumerate(faces):
        A, B, C = ico[fa], ico[fb], ico[fc]
        pts.append(A + (ii[:, None] / n) * (B - A) + (jj[:, None] / n) * (C - A))
        tris.append(tl + k * len(ii))
    allp = np.concatenate(pts)
    merged, inv = merge_vertices(allp, 1e-9)
    tri = inv[np.concatenate(tris)]
    merged /= np.linalg.norm(merged, axis=1)[:, None]
    a, b, c = merged[tri[:, 0]], merged[tri[:, 1]], merged[tri[:, 2]]
    outward = np.einsum("ij,ij->i", np.cross(b - a, c - a), a + b + c) > 0
    tri[~outward] = tri[~outward][:, ::-1]
    return merged, tri
