"""Small sparse-matrix helpers shared by the linear solvers and the orderings."""

from __future__ import annotations

import scipy.sparse as sp

__all__ = ["as_canonical_csr"]


def as_canonical_csr(a: sp.spmatrix | sp.sparray) -> sp.csr_matrix:
    """``a`` as a CSR matrix with sorted indices and no duplicates (a copy only if needed)."""
    out = a if isinstance(a, sp.csr_matrix) else sp.csr_matrix(a)
    if not out.has_canonical_format:
        out = out.copy()
        out.sum_duplicates()
    return out
