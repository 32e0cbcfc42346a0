"""Elementary lower-bound helpers of the local certificate (:mod:`supportfem.query._certify`).

Per-pair arrays are (P,) or coordinate-major (3, P); lengths in metres.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray

__all__: list[str] = []


def _edge_ratio_min(sa: FloatArray, sb: FloatArray, ea: FloatArray, eb: FloatArray) -> FloatArray:
    """Minimum of ``(s² + η²)/(2η)`` over ``η > 0`` on segments with affine ``s ≥ 0`` and ``η``.

    ``sa, sb`` and ``ea, eb`` are the values at the two ends (P,); ∞ where ``η ≤ 0`` throughout.
    Writing ``s = α + β η``, the interior stationary point is ``η* = |α| / sqrt(1 + β²)``.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        fa = np.where(ea > 0.0, (sa * sa + ea * ea) / (2.0 * ea), np.inf)
        fb = np.where(eb > 0.0, (sb * sb + eb * eb) / (2.0 * eb), np.inf)
        de = eb - ea
        slope = np.where(de != 0.0, (sb - sa) / np.where(de != 0.0, de, 1.0), 0.0)
        alpha = sa - slope * ea
        star = np.abs(alpha) / np.sqrt(1.0 + slope * slope)
        lo = np.maximum(np.minimum(ea, eb), 0.0)
        hi = np.maximum(ea, eb)
        inner = (de != 0.0) & (star >= lo) & (star <= hi) & (hi > 0.0)
        val = np.where(star > 0.0, ((alpha + slope * star) ** 2 + star * star) / (2.0 * star), 0.0)
        out: FloatArray = np.minimum(np.minimum(fa, fb), np.where(inner, val, np.inf))
    return out


def _limit(energy: FloatArray, eta: FloatArray) -> FloatArray:
    """Largest ``h ≥ 0`` with ``energy − 2 h η ≥ 0`` (0 if ``energy < 0``, ∞ if ``η ≤ 0``)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        out: FloatArray = np.where(energy < 0.0, 0.0, np.where(eta > 0.0, energy / (2.0 * eta), np.inf))
    return out


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """Column-wise dot product of coordinate-major (3, P) arrays: (P,)."""
    return np.asarray(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


def _separation(pt: list[FloatArray], pf: list[FloatArray], u: FloatArray, unit: bool = False) -> FloatArray:
    """(P,) gap ``min u·pt − max u·pf`` along directions ``u`` (3, P) [m] (−∞ for u = 0).

    ``pt`` and ``pf`` are lists of (3, P) corners; the gap, when positive, is a lower bound of
    the distance between their convex hulls.
    """
    if unit:
        un = np.ones(u.shape[1])
    else:
        un = np.sqrt(_dot(u, u))
        u = u / np.where(un > 0.0, un, 1.0)
    lo = _dot(pt[0], u)
    for c in pt[1:]:
        lo = np.minimum(lo, _dot(c, u))
    hi = _dot(pf[0], u)
    for c in pf[1:]:
        hi = np.maximum(hi, _dot(c, u))
    out: FloatArray = np.where(un > 0.0, lo - hi, -np.inf)
    return out
