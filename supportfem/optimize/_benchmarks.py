"""Analytic test problems of the search (used by its tests, benchmark and gallery example)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_array, check_int, check_positive, fail

__all__ = ["BELT_STANDIN_LIMIT", "belt_standin", "belt_standin_constraints", "chain_constraints", "hartmann6"]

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


BELT_STANDIN_LIMIT = 1.0
"""The limit of the stand-in's outcome ``"p_max"`` (the ``p_lim`` of :func:`belt_standin`)."""


def belt_standin_constraints() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(A_ub, b_ub)`` of :func:`belt_standin`: ``|x_{i+1} − x_i| ≤ 0.3`` on its four levels x[0:4],
    (6, 7) and (6,)."""
    a4, b4 = chain_constraints(4, 0.3)
    a = np.zeros((a4.shape[0], 7))
    a[:, :4] = a4
    return a, b4


def belt_standin(x: ArrayLike) -> tuple[float, dict[str, float]]:
    """A cheap analytic stand-in of a belt search on ``[0, 1]^7`` (to maximise), with the structure of
    the real one: the score rises with the support, the peak pressure rises with it too, so the
    constrained optimum lies on ``p_max = p_lim``, and a corner of the space fails to evaluate.

    ``x[0:4]`` are elastic levels (chain-limited, :func:`belt_standin_constraints`), ``x[4]`` the
    pre-stretch, ``x[5]`` the dip, ``x[6]`` the placement. With ``ā`` the mean level,
    support ``S = x4 (0.4 + 0.6 ā)(1.1 − 0.5 x5)``, peak
    ``p = 0.1 + S (1.3 − 0.6 x5)(1 + 0.3 (a0 − a3)²) + 0.4 (ā − 0.5)²`` and score
    ``Q = 2S − 0.6 (x6 − 0.3)² − 0.3 std(a) − 0.2 x5²``.

    Returns ``(Q, {"p_max": p, "support": S})``; raises :class:`RuntimeError` ("the belt slides")
    where ``x6 > 0.85`` and ``x5 > 0.7`` (a failed solve). Subject to ``p_max ≤ 1``
    (:data:`BELT_STANDIN_LIMIT`) its maximum is 1.59259 (a dense multi-start SLSQP; without the
    limit the score reaches ≈ 2.1 at full pre-stretch, where ``p ≈ 1.6``).
    """
    xx = check_array(x, "x", shape=(7,))
    a, s, dip, place = xx[:4], xx[4], xx[5], xx[6]
    if place > 0.85 and dip > 0.7:
        raise RuntimeError("the belt slides")
    support = s * (0.4 + 0.6 * a.mean()) * (1.1 - 0.5 * dip)
    peak = 0.1 + support * (1.3 - 0.6 * dip) * (1.0 + 0.3 * (a[0] - a[3]) ** 2) + 0.4 * (a.mean() - 0.5) ** 2
    score = 2.0 * support - 0.6 * (place - 0.3) ** 2 - 0.3 * float(np.std(a)) - 0.2 * dip**2
    return float(score), {"p_max": float(peak), "support": float(support)}
