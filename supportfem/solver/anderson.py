"""Anderson acceleration of a fixed-point iteration ``y ← G(y)`` (here: the Coulomb limits).

For the fixed point of a map ``G`` with residual ``f = G(y) − y``, Anderson's method (type II,
Anderson 1965, J. ACM 12:547; Walker & Ni 2011, SIAM J. Numer. Anal. 49:1715) combines the last
``depth`` iterates: with the differences ``ΔF``, ``ΔG`` of the stored residuals and map values,
``γ = argmin |f_k − ΔF γ|`` and the next iterate is ``G(y_k) − ΔG γ``. For a linearly
convergent iteration it is a multisecant (quasi-Newton) method on ``f`` and converges much faster;
for an affine contraction it is equivalent to GMRES.

Safeguards, because the map here is only piecewise smooth (contact and stick/slip sets change):
the history is cleared whenever the residual did not fall below ``restart`` times the previous
one (the step then is the plain ``G(y_k)``), and the iterate is projected onto ``y ≥ lower``.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray
from .._validation import check_int, check_real

__all__ = ["AndersonAcceleration"]


class AndersonAcceleration:
    """Stateful Anderson mixer: call :meth:`step` with ``y_k`` and ``G(y_k)``, get ``y_{k+1}``.

    Parameters
    ----------
    depth
        Number of previous iterates combined (0 = the plain iteration ``y ← G(y)``).
    lower
        Lower bound of every component (the Coulomb limits are ≥ 0); ``None`` = unbounded.
    restart
        Clear the history when ``|f_k| > restart · |f_{k−1}|`` (max norms).
    """

    def __init__(self, *, depth: int = 4, lower: float | None = 0.0, restart: float = 1.0) -> None:
        self.depth = check_int(depth, "depth", low=0)
        self.lower = None if lower is None else check_real(lower, "lower")
        self.restart = check_real(restart, "restart", low=0.0, low_inclusive=False)
        self._g: list[FloatArray] = []
        self._f: list[FloatArray] = []
        self.restarts = 0

    def step(self, y: FloatArray, gy: FloatArray) -> FloatArray:
        """The next iterate from ``y`` (n,) and ``G(y)`` (n,)."""
        f = np.asarray(gy, dtype=float) - np.asarray(y, dtype=float)
        g = np.array(gy, dtype=float)
        if self._f and np.max(np.abs(f), initial=0.0) > self.restart * np.max(np.abs(self._f[-1]), initial=0.0):
            self._g.clear()
            self._f.clear()
            self.restarts += 1
        self._g.append(g)
        self._f.append(f)
        del self._g[: -(self.depth + 1)]
        del self._f[: -(self.depth + 1)]
        if len(self._f) < 2 or self.depth == 0:
            out = g
        else:
            df = np.stack([self._f[j + 1] - self._f[j] for j in range(len(self._f) - 1)], axis=1)
            dg = np.stack([self._g[j + 1] - self._g[j] for j in range(len(self._g) - 1)], axis=1)
            gamma, *_ = np.linalg.lstsq(df, f, rcond=1e-12)
            out = g - dg @ gamma
        if self.lower is not None:
            out = np.maximum(out, self.lower)
        return np.asarray(out, dtype=float)
