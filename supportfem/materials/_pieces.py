"""Piecewise-cubic tables: the interval search and the power sums of a monotone cubic interpolant."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .._typing import FloatArray

__all__ = ["_Pieces", "_power_sums"]


class _Pieces:
    """Breakpoints and coefficient tables of piecewise polynomials sharing them (scipy ``PPoly``).

    :meth:`evaluate` gives the same numbers as calling the ``PPoly`` objects (the same interval
    search and the same power sums, from the constant term up), with one interval search and one
    power sum for all of them and without scipy's per-call overhead.
    """

    #: from this many points on the interval is found from a uniform bucket table, not by bisection
    BUCKETS_FROM = 2000

    def __init__(self, x: FloatArray, coefs: tuple[FloatArray, ...]) -> None:
        self.x = np.ascontiguousarray(x, dtype=float)
        self.orders = tuple(int(c.shape[0]) for c in coefs)
        # table[r, i]: one row per coefficient (each polynomial's in ascending powers), one column per interval
        self.table = np.ascontiguousarray(np.concatenate([np.asarray(c, dtype=float)[::-1] for c in coefs]))
        self.last = len(self.x) - 2
        self.interior = self.x[1:-1].copy()
        span = float(self.x[-1] - self.x[0])
        h = float(np.min(np.diff(self.x)))
        nb = math.ceil(span / h) + 1 if h > 0.0 else 0
        self.inv_width = 0.0
        self.lookup = np.zeros(1, dtype=np.intp)
        if 0 < nb <= 8192:
            # bucket b = floor((ε − x0) / h) holds at most one breakpoint: its interval is that of the
            # bucket's start or the next one (the comparisons below make the result exact)
            self.inv_width = 1.0 / h
            starts = self.x[0] + h * np.arange(nb + 2)
            self.lookup = np.clip(np.searchsorted(self.x, starts, side="right") - 1, 0, self.last).astype(np.intp)

    def interval(self, e: FloatArray) -> NDArray[np.intp]:
        """Index ``i`` with ``x[i] <= e < x[i + 1]`` (the last interval closed) for ``e`` (n,) in [x0, x_end]."""
        x = self.x
        if self.inv_width > 0.0 and e.size >= self.BUCKETS_FROM:
            with np.errstate(invalid="ignore"):  # NaN rows: any bucket (the result stays NaN)
                b = ((e - x[0]) * self.inv_width).astype(np.intp)
            i: NDArray[np.intp] = np.asarray(self.lookup.take(b, mode="clip"), dtype=np.intp)
            np.subtract(i, e < x.take(i), out=i)
            np.add(i, e >= x.take(i + 1, mode="clip"), out=i)
            np.minimum(i, self.last, out=i)
            np.maximum(i, 0, out=i)
            return i
        # the count of interior breakpoints ≤ e: in [0, last] already (below x0: 0, at x_end: last)
        return np.searchsorted(self.interior, e, side="right")

    def evaluate(self, e: FloatArray) -> list[FloatArray]:
        """The polynomials at ``e`` (n,) within the breakpoints."""
        i = self.interval(e)
        return _power_sums(self.table, self.orders, i, e - self.x[i])


def _power_sums(table: FloatArray, orders: tuple[int, ...], i: NDArray[np.intp], s: FloatArray) -> list[FloatArray]:
    """``Σ_k c_k s^k`` of each polynomial (rows of ``table`` by ``orders``) on the intervals ``i``.

    Summed from the constant term up with ``s^k`` by repeated products, as scipy's ``PPoly``.
    """
    g: FloatArray = np.take(table, i, axis=1)
    powers = [s]
    for _ in range(max(orders) - 2):
        powers.append(powers[-1] * s)
    out = []
    row = 0
    for k in orders:
        res: FloatArray = g[row]
        for kp in range(1, k):
            res = res + g[row + kp] * powers[kp - 1]
        out.append(res)
        row += k
    return out
