"""Plane sections of a triangle mesh: closed section loops, polygon area, arclength resampling.

Used by :meth:`supportfem.bodies.triangulated.TriangulatedBody.cross_section`. Lengths in metres.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray, IntArray

__all__ = ["polygon_area", "resample_from_back", "section_loops"]


def section_loops(vertices: FloatArray, edges: IntArray, face_edges: IntArray, z: float) -> list[FloatArray]:
    """Closed loops (each (k, 2) ``(x, y)`` [m]) of the section of a mesh by the plane ``z``.

    A vertex exactly on the plane counts as above it (symbolic perturbation), so every
    crossing edge has one intersection point and every cut triangle one segment.
    """
    above = vertices[:, 2] >= z
    cross = above[edges[:, 0]] != above[edges[:, 1]]
    if not np.any(cross):
        return []
    e0, e1 = vertices[edges[:, 0]], vertices[edges[:, 1]]
    za, zb = e0[:, 2] - z, e1[:, 2] - z
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(cross, za / (za - zb), 0.0)
    pts = (e0 + u[:, None] * (e1 - e0))[:, :2]
    fc = cross[face_edges]
    cut = np.flatnonzero(fc.sum(axis=1) == 2)
    pair = face_edges[cut][fc[cut]].reshape(-1, 2)  # the two crossing edges of each cut face
    src = np.concatenate([pair[:, 0], pair[:, 1]])
    dst = np.concatenate([pair[:, 1], pair[:, 0]])
    order = np.argsort(src, kind="stable")
    src, dst = src[order], dst[order]
    first = np.searchsorted(src, np.flatnonzero(cross))
    deg = np.bincount(src, minlength=len(edges))
    nb0 = np.full(len(edges), -1, dtype=np.int64)
    nb1 = np.full(len(edges), -1, dtype=np.int64)
    ce = np.flatnonzero(cross)
    nb0[ce] = dst[np.minimum(first, len(dst) - 1)]
    two = ce[deg[ce] == 2]
    nb1[two] = dst[np.searchsorted(src, two) + 1]
    seen = np.zeros(len(edges), dtype=bool)
    loops: list[FloatArray] = []
    for start in two:
        if seen[start]:
            continue
        chain = [int(start)]
        seen[start] = True
        prev, cur = int(start), int(nb0[start])
        closed = False
        while cur >= 0 and deg[cur] == 2:
            if cur == start:
                closed = True
                break
            if seen[cur]:
                break
            seen[cur] = True
            chain.append(cur)
            nxt = int(nb0[cur]) if int(nb0[cur]) != prev else int(nb1[cur])
            prev, cur = cur, nxt
        if closed and len(chain) >= 3:
            loops.append(pts[np.array(chain)])
    return loops


def polygon_area(loop: FloatArray) -> float:
    """Signed area of a closed polygon (k, 2) [m²] (positive counter-clockwise)."""
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def resample_from_back(loop: FloatArray, n: int) -> FloatArray:
    """``n`` points at equal arclength on a CCW loop, starting below (−y of) its centroid."""
    x, y = loop[:, 0], loop[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    crossx = x * yn - xn * y
    area = 0.5 * crossx.sum()
    cx = float(np.sum((x + xn) * crossx) / (6.0 * area))
    cy = float(np.sum((y + yn) * crossx) / (6.0 * area))
    hit = ((x - cx) * (xn - cx) <= 0.0) & (x != xn)
    start_edge, start_u = int(np.argmin(y)), 0.0
    if np.any(hit):
        idx = np.flatnonzero(hit)
        u = (cx - x[idx]) / (xn[idx] - x[idx])
        yy = y[idx] + u * (yn[idx] - y[idx])
        below = yy < cy
        if np.any(below):
            k = int(np.argmin(np.where(below, yy, np.inf)))
            start_edge, start_u = int(idx[k]), float(u[k])
    p0 = loop[start_edge] + start_u * (loop[(start_edge + 1) % len(loop)] - loop[start_edge])
    ring = np.vstack([p0, np.roll(loop, -(start_edge + 1), axis=0), p0])
    seg = np.linalg.norm(np.diff(ring, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    target = s[-1] * np.arange(n) / n
    return np.column_stack([np.interp(target, s, ring[:, 0]), np.interp(target, s, ring[:, 1])])
