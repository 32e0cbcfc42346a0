"""SuperLU for the Newton systems, the fill-reducing ordering computed once per sparsity pattern.

``"superlu"`` (the default install's solver): scipy's SuperLU in symmetric mode (the Newton
matrix ``K + c M`` is symmetric) with the ``MMD_AT_PLUS_A`` ordering of ``A + Aᵀ``, computed at the
first factorisation of a pattern and reused afterwards (``permc_spec="NATURAL"`` on the
pre-permuted matrix, whose CSC data is gathered from ``A.data`` through a precomputed index map).
From :data:`ND_MIN_DOFS` unknowns on (``ordering="auto"``) it orders instead by
:func:`~supportfem.solver.ordering.nested_dissection_ordering` (computed from the graph of ``A``
alone, on the 3-dof node graph): on wrap matrices (belt rings) it gives less fill than MMD from
about that size on, and the gap grows with the mesh, while below it MMD's cheaper ordering wins.

A new pattern of :data:`~supportfem.solver.performance.LARGE_PROBLEM_DOFS` unknowns or more,
factorised while pypardiso is not installed, emits one
:class:`~supportfem.solver.performance.PerformanceWarning` per process naming the ``fast`` extra.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from .._typing import FloatArray, IntArray
from .._validation import check_choice, check_real
from ._linear import LinearSolveError, PatternCache, check_solution
from ._sparse import as_canonical_csr
from .ordering import nested_dissection_ordering
from .pardiso import pardiso_available
from .performance import LARGE_PROBLEM_DOFS, warn_once

__all__ = ["ND_MIN_DOFS", "ORDERINGS", "Ordering", "SuperLUSolver"]

#: fill-reducing orderings of :class:`SuperLUSolver`
ORDERINGS = ("auto", "mmd", "nd")

#: the name of a fill-reducing ordering (one of :data:`ORDERINGS`)
Ordering = Literal["auto", "mmd", "nd"]

#: ``ordering="auto"`` takes the nested dissection from this many unknowns on (on the wrap
#: matrices it factorises faster than MMD from about this size on, slower below it)
ND_MIN_DOFS = 20_000


def _warn_if_large(n: int) -> None:
    """The once-per-process warning of a large problem on SuperLU while PARDISO could be had."""
    if n >= LARGE_PROBLEM_DOFS and not pardiso_available():
        warn_once(
            "superlu-large",
            f"A linear system of {n} unknowns is factorised by SuperLU, the default install's solver, whose "
            f"cost grows as about N^1.66 (PARDISO's as N^1.26): from {LARGE_PROBLEM_DOFS} unknowns on a solve "
            "takes two to five times longer than with PARDISO. Install the 'fast' extra "
            "(pip install supportfem[fast], which brings pypardiso) and keep linear_solver='auto'.",
            stacklevel=5,
        )


class SuperLUSolver:
    """SuperLU (symmetric mode) with the fill-reducing ordering reused while the pattern is unchanged.

    Parameters
    ----------
    diag_pivot_thresh
        SuperLU's threshold for preferring the diagonal pivot (``0.01``: the diagonal unless it
        is 100× smaller than the column's largest entry — no pivoting on the positive definite
        Newton matrices, partial pivoting where the shifted tangent is indefinite).
    ordering
        The fill-reducing ordering: ``"mmd"`` (SuperLU's ``MMD_AT_PLUS_A``), ``"nd"``
        (:func:`~supportfem.solver.ordering.nested_dissection_ordering` of the node graph; less
        fill on large wrap matrices, see the module docstring) or ``"auto"`` (default: ND from
        :data:`ND_MIN_DOFS` unknowns on).

    Notes
    -----
    The first factorisation of a pattern computes the ordering — SuperLU's ``MMD_AT_PLUS_A``
    inside the factorisation, or the nested dissection before it; the column permutation
    (post-ordered by SuperLU) ``p`` is kept with an index map from ``A.data`` to the CSC data of
    ``A[p][:, p]``; later matrices with the same pattern are gathered through the map and
    factorised with ``permc_spec="NATURAL"`` (same fill, no ordering cost, no CSR→CSC
    conversion). The counters ``factorizations`` and ``orderings`` count the calls and the
    orderings computed. Call signature: ``solver(A, b) -> x``.
    """

    def __init__(self, *, diag_pivot_thresh: float = 0.01, ordering: Ordering = "auto") -> None:
        self.diag_pivot_thresh = check_real(diag_pivot_thresh, "diag_pivot_thresh", low=0.0, high=1.0)
        self.ordering = check_choice(ordering, "ordering", ORDERINGS)
        self._pattern = PatternCache()
        self._perm: IntArray | None = None  # new → old dof
        self._gather: IntArray | None = None  # CSC data of A[p][:, p] = A.data[gather]
        self._csc_indptr: NDArray[np.int32] | None = None
        self._csc_indices: NDArray[np.int32] | None = None
        self.factorizations = 0
        self.orderings = 0

    def _factor(self, a: sp.csc_matrix, permc_spec: str) -> Any:
        try:
            return spla.splu(
                a,
                permc_spec=permc_spec,
                diag_pivot_thresh=self.diag_pivot_thresh,
                options={"SymmetricMode": True},
            )
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise LinearSolveError(str(exc)) from exc

    def _analyse(self, a: sp.csr_matrix) -> Any:
        """Order ``a`` (a new pattern); keep the permutation and the gather map.

        Returns the factorisation when the ordering came with one (MMD), else ``None``.
        """
        _warn_if_large(a.shape[0])
        lu: Any = None
        ordering = self.ordering
        if ordering == "auto":
            ordering = "nd" if a.shape[0] >= ND_MIN_DOFS else "mmd"
        if ordering == "mmd":
            lu = self._factor(a.tocsc(), "MMD_AT_PLUS_A")
            # SuperLU's Pc moves column j to position perm_c[j]: the reordered matrix is A[p][:, p]
            p = np.argsort(np.asarray(lu.perm_c)).astype(np.int64)
        else:
            p = nested_dissection_ordering(a)
        self.orderings += 1
        template = sp.csr_matrix(
            (np.arange(a.nnz, dtype=float), a.indices, a.indptr), shape=a.shape
        )
        permuted = template[p][:, p].tocsc()
        permuted.sort_indices()
        self._perm = p
        self._gather = np.rint(permuted.data).astype(np.int64)
        self._csc_indptr = permuted.indptr.astype(np.int32)
        self._csc_indices = permuted.indices.astype(np.int32)
        self._pattern.store(a)
        return lu

    def __call__(self, a: sp.csr_matrix, b: FloatArray) -> FloatArray:
        """Solve ``a x = b`` for ``x`` (n,); :class:`LinearSolveError` if singular or inaccurate."""
        a = as_canonical_csr(a)
        b = np.asarray(b, dtype=float)
        self.factorizations += 1
        if not self._pattern.same(a):
            lu = self._analyse(a)
            if lu is not None:
                x = np.asarray(lu.solve(b))
                return check_solution(a, b, x)
        assert self._perm is not None and self._gather is not None
        ap = sp.csc_matrix((a.data[self._gather], self._csc_indices, self._csc_indptr), shape=a.shape)
        lu = self._factor(ap, "NATURAL")
        p = self._perm
        x = np.empty_like(b)
        x[p] = lu.solve(b[p])
        return check_solution(a, b, x)
