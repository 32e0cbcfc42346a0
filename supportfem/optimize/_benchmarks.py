"""Analytic test problems of the search (used by its tests, benchmark and gallery example)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_array, check_int, check_positive, fail

__all__ = ["chain_constraints", "hartmann6"]

_A = np.array([[10, 3, 17, 3.5, 1.7, 8], [0.05, 10, 17, 0.1, 8, 14], [3, 3.5, 1.7, 10, 17, 8],
               [17, 8, 0.05, 10, 0.1, 14]], dtype=float)
_P = 1e-4 * np.array([[1312, 1696, 5569, 124, 8283, 5886], [2329, 4135, 8307, 3736, 1004, 9991],
                      [2348, 1451, 3522, 2883, 3047, 6650], [4047, 8828, 8732, 5743, 1091, 381]], dtype=float)
_ALPHA = np.array([1.0, 1.2, 3.0, 3.2])


def hartmann6(x: ArrayLike) -> float:
    """The 6-D Hartmann function ``Σ_i α_i exp(−Σ_j A_ij (x_j − P_ij)²)`` on ``[0, 1]^6`` (to maximise).

    Its unconstrained maximum is 3.32237 at (0.20169, 0.150011, 0.476874, 0.275332, 0.311652, 0.6573).
    """
    xx = check_array(x, "x", shape=(6,))
    return float(np.sum(_ALPHA * np.exp(-np.sum(_A * (xx - _P) ** 2, axis=1))))


def chain_constraints(d: int, delta: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``|x_{i+1} − x_i| ≤ δ`` for ``i = 0 … d−2`` as ``(A_ub, b_ub)``: (2(d−1), d), (2(d−1),).

    The form of the manufacturing limit of eq. 9 on a chain of control levels.
    """
    n = check_int(d, "d", low=2)
    step = check_positive(delta, "delta")
    if not np.isfinite(step):
        raise fail("delta", "a finite step", delta)
    diff = np.zeros((n - 1, n))
    diff[np.arange(n - 1), np.arange(n - 1)] = -1.0
    diff[np.arange(n - 1), np.arange(1, n)] = 1.0
    return np.vstack([diff, -diff]), np.full(2 * (n - 1), step)
