"""What every sparse linear solver of the Newton systems shares: its call signature, its failure,
the check of its result and the cache of the sparsity pattern its reusable state was built for.

A solver is a callable ``solve(A, b) -> x`` (``A`` a square CSR matrix (n, n), ``b`` and ``x``
(n,)) raising :class:`LinearSolveError` when ``A`` is singular or the solve failed (Newton then
raises its shift). Every direct solve checks its result with :func:`check_solution`: a non-finite
``x`` or a relative residual ``|A x − b| / |b|`` above :data:`RESIDUAL_TOLERANCE` (backward-stable
factorisations give ~1e-14; PARDISO's perturbed pivots of a singular matrix do not) is a failure.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .._typing import FloatArray

__all__ = ["RESIDUAL_TOLERANCE", "LinearSolveError", "LinearSolver", "PatternCache", "check_solution"]

#: ``solve(A, b) -> x``: ``A`` (n, n) CSR, ``b`` and ``x`` (n,)
LinearSolver = Callable[[sp.csr_matrix, FloatArray], FloatArray]

#: relative residual ``|A x − b| / |b|`` above which a solve is reported as failed
RESIDUAL_TOLERANCE = 1e-8


class LinearSolveError(RuntimeError):
    """The linear system was singular or the solver failed (caught by Newton, which shifts)."""


def check_solution(a: sp.csr_matrix, b: FloatArray, x: FloatArray) -> FloatArray:
    """``x`` if it is finite and solves ``a x = b`` to :data:`RESIDUAL_TOLERANCE`, else raise."""
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)):
        raise LinearSolveError("non-finite solution")
    bn = float(np.linalg.norm(b))
    rn = float(np.linalg.norm(a @ x - b))
    if rn > RESIDUAL_TOLERANCE * bn:
        raise LinearSolveError(f"inaccurate solution: relative residual {rn / max(bn, 1e-300):.1e}")
    return x


class PatternCache:
    """The sparsity pattern (indptr, indices) a solver's pattern-dependent state was built for."""

    def __init__(self) -> None:
        self.indptr: NDArray[np.int32] | None = None
        self.indices: NDArray[np.int32] | None = None

    def same(self, a: sp.csr_matrix) -> bool:
        return (
            self.indptr is not None
            and self.indices is not None
            and len(self.indptr) == len(a.indptr)
            and len(self.indices) == len(a.indices)
            and np.array_equal(self.indptr, a.indptr)
            and np.array_equal(self.indices, a.indices)
        )

    def store(self, a: sp.csr_matrix) -> None:
        self.indptr = a.indptr.copy()
        self.indices = a.indices.copy()
