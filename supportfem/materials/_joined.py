"""Several tensile curves evaluated at once, for the laws' inner loops on small arrays."""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray
from ._pieces import _power_sums
from .curves import TensileCurve

__all__ = ["JoinedCurves"]


class JoinedCurves:
    """Several curves evaluated at once (for the laws' inner loops on small arrays).

    :meth:`raw` gives the numbers of ``curves[k].evaluate(parts[k], check=False)``, joined in
    order; plain interpolated curves share one pass of array operations for all parts.
    """

    def __init__(self, curves: tuple[TensileCurve, ...]) -> None:
        self.curves = curves
        self.joined = all(type(cv)._raw is TensileCurve._raw for cv in curves)  # no closed form
        if not self.joined:
            return
        pieces = [cv._pieces() for cv in curves]
        self.orders = tuple(max(k) for k in zip(*(p.orders for p in pieces), strict=True))
        tables = []
        for p in pieces:  # the same layout for every curve (zero-padded: + 0·s^k is exact)
            t = np.zeros((sum(self.orders), p.table.shape[1]))
            src = dst = 0
            for k, kk in zip(p.orders, self.orders, strict=True):
                t[dst:dst + k] = p.table[src:src + k]
                src, dst = src + k, dst + kk
            tables.append(t)
        self.pieces = pieces
        self.table = np.ascontiguousarray(np.concatenate(tables, axis=1))
        self.starts = np.concatenate([p.x[:-1] for p in pieces])
        self.offsets = np.cumsum([0] + [len(p.x) - 1 for p in pieces])[:-1].tolist()

    def raw(self, parts: list[FloatArray]) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(U, N, dN/dε)`` (no range check) of curve ``k`` at ``parts[k]`` (each (n_k,)), joined in order."""
        if not self.joined:
            out = [cv.evaluate(e, check=False) for e, cv in zip(parts, self.curves, strict=True)]
            return (np.concatenate([o[0] for o in out]), np.concatenate([o[1] for o in out]),
                    np.concatenate([o[2] for o in out]))
        insides = [np.minimum(np.maximum(e, 0.0), cv._eps_end) for e, cv in zip(parts, self.curves, strict=True)]
        idx = []
        for inside, p, off in zip(insides, self.pieces, self.offsets, strict=True):
            i = p.interval(inside)
            if off:
                i += off
            idx.append(i)
        i = np.concatenate(idx)
        u, n, dn = _power_sums(self.table, self.orders, i, np.concatenate(insides) - self.starts[i])
        pos = 0
        for e, cv in zip(parts, self.curves, strict=True):
            sl = slice(pos, pos + len(e))
            pos += len(e)
            if e.size == 0:
                continue
            if np.fmax.reduce(e, axis=None) > cv._eps_end:  # linear beyond the data, on those rows only
                rows = np.flatnonzero(e > cv._eps_end) + sl.start
                d = e[rows - sl.start] - cv._eps_end
                u[rows] = cv._u_end + cv._n_end * d + 0.5 * cv._slope_end * d * d
                n[rows] = cv._n_end + cv._slope_end * d
                dn[rows] = cv._slope_end
            if np.fmin.reduce(e, axis=None) <= 0.0:
                rows = np.flatnonzero(e <= 0.0) + sl.start
                u[rows] = 0.0
                n[rows] = 0.0
        return u, n, dn
