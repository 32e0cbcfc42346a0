"""Vectorised point–triangle distance kernels (coordinate-major, one triangle per pair).

Both kernels take the query points as a (3, P) array and the triangle data as the rows of a
(≥ 12, P) array ``pre`` (see :class:`supportfem.query._closest.ClosestPointIndex`): ``a``
(3 rows), ``ab`` (3), ``ac`` (3), ``ab·ab``, ``ab·ac``, ``ac·ac`` and, for :func:`_dist2`, the
inverse Gram matrix ``(g11, g12, g22)`` of ``(ab, ac)`` (3 more rows). Lengths in metres.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray

__all__ = ["point_triangle"]


def point_triangle(x: FloatArray, pre: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Closest points on triangles, pairwise (Ericson's Voronoi-region walk, vectorised).

    Parameters
    ----------
    x
        (3, P) query points [m] (coordinate-major).
    pre
        (≥ 12, P) triangle data per pair: rows ``a`` (3), ``ab`` (3), ``ac`` (3), ``ab·ab``,
        ``ab·ac``, ``ac·ac``.

    Returns
    -------
    d2, v, w
        (P,) squared distance [m²] and the parameters of the closest point
        ``a + v ab + w ac`` (barycentric ``(1 − v − w, v, w)``).
    """
    apx = x[0] - pre[0]
    apy = x[1] - pre[1]
    apz = x[2] - pre[2]
    aa, bc, cc = pre[9], pre[10], pre[11]
    d1 = pre[3] * apx + pre[4] * apy + pre[5] * apz
    d2 = pre[6] * apx + pre[7] * apy + pre[8] * apz
    d3 = d1 - aa
    d4 = d2 - bc
    d5 = d1 - bc
    d6 = d2 - cc
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        den = va + vb + vc
        v = vb / den
        w = vc / den
        e43 = d4 - d3
        e56 = d5 - d6
        m = (va <= 0.0) & (e43 >= 0.0) & (e56 >= 0.0)  # edge BC
        t = e43 / (e43 + e56)
        v = np.where(m, 1.0 - t, v)
        w = np.where(m, t, w)
        m = (vb <= 0.0) & (d2 >= 0.0) & (d6 <= 0.0)  # edge AC
        v = np.where(m, 0.0, v)
        w = np.where(m, d2 / cc, w)
        m = (d6 >= 0.0) & (d5 <= d6)  # vertex C
        v = np.where(m, 0.0, v)
        w = np.where(m, 1.0, w)
        m = (vc <= 0.0) & (d1 >= 0.0) & (d3 <= 0.0)  # edge AB
        v = np.where(m, d1 / aa, v)
        w = np.where(m, 0.0, w)
        m = (d3 >= 0.0) & (d4 <= d3)  # vertex B
        v = np.where(m, 1.0, v)
        w = np.where(m, 0.0, w)
        m = (d1 <= 0.0) & (d2 <= 0.0)  # vertex A
        v = np.where(m, 0.0, v)
        w = np.where(m, 0.0, w)
    rx = apx - v * pre[3] - w * pre[6]
    ry = apy - v * pre[4] - w * pre[7]
    rz = apz - v * pre[5] - w * pre[8]
    return rx * rx + ry * ry + rz * rz, v, w


def _dist2(x: FloatArray, pre: FloatArray) -> FloatArray:
    """(P,) squared point–triangle distance only (face, three clamped edges); ``pre`` has 15 rows.

    Rows 12–14 hold the inverse Gram matrix ``(g11, g12, g22)`` of ``(ab, ac)``.
    """
    apx = x[0] - pre[0]
    apy = x[1] - pre[1]
    apz = x[2] - pre[2]
    ap2 = apx * apx + apy * apy + apz * apz
    d1 = pre[3] * apx + pre[4] * apy + pre[5] * apz
    d2 = pre[6] * apx + pre[7] * apy + pre[8] * apz
    aa, bc, cc = pre[9], pre[10], pre[11]
    v = pre[12] * d1 + pre[13] * d2
    w = pre[13] * d1 + pre[14] * d2
    inside = (v >= 0.0) & (w >= 0.0) & (v + w <= 1.0)
    plane = ap2 - v * d1 - w * d2
    t = np.minimum(np.maximum(d1 / aa, 0.0), 1.0)
    best = ap2 - t * (2.0 * d1 - t * aa)
    t = np.minimum(np.maximum(d2 / cc, 0.0), 1.0)
    np.minimum(best, ap2 - t * (2.0 * d2 - t * cc), out=best)
    num = d2 - d1 + aa - bc
    q = aa - 2.0 * bc + cc
    t = np.minimum(np.maximum(num / q, 0.0), 1.0)
    np.minimum(best, ap2 - 2.0 * d1 + aa - t * (2.0 * num - t * q), out=best)
    out: FloatArray = np.where(inside, plane, best)
    return out


_PARALLEL = 4096  # query points from which a tree search uses every core (below, the threads cost more)


def workers(n: int) -> int:
    """Threads for a k-d tree search of ``n`` points (the answers do not depend on it)."""
    return -1 if n >= _PARALLEL else 1
