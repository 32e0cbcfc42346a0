"""The wearer's hold at donning: the mean height of every pattern column, held by a stiff penalty.

:func:`pattern_columns` numbers the columns of a pattern mesh (its distinct ``u``);
:class:`ColumnHold` is the hold's energy, force and (constant) tangent. Used by
:func:`supportfem.solve_wearing` while a closed band settles around the body (``donning="held"``).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .._typing import FloatArray

__all__ = ["ColumnHold", "pattern_columns"]


class ColumnHold:
    """The wearer's hands at donning: the mean height of every pattern column held at its placement.

    Column ``c`` (the nodes ``J_c`` of one pattern coordinate ``u``) has the area-weighted mean
    height ``s_c = Σ_{j∈J_c} w_j (x_j − a_j)·d`` with ``w_j = A_j / Σ_{J_c} A``, held by the energy
    ``½ Σ_c K_c s_c²`` with ``K_c = k_h Σ_{J_c} A`` (``k_h`` [Pa/m] per unit area). The holding force
    ``f_j = −K_c s_c w_j d`` is a *uniform traction* over the column, so the hold is a smooth load,
    as a hand spread over the band is. Holding one node per column would be a line load along the
    band's midline, whose contact pressure is a ridge that grows under mesh refinement and that
    friction locks in when the band is let go; the uniform traction converges under refinement.
    Only the column's mean is held: the band is free to slide around the body, to contract
    across its width and to tilt.

    The tangent ``Bᵀ diag(K) B`` (``s = B x − a``) is constant (the hold is linear in ``x``): it
    couples the nodes of a column densely and is added to the membrane tangent as one sparse matrix.
    """

    def __init__(self, columns: NDArray[np.int64], area: FloatArray, direction: FloatArray, x0: FloatArray,
                 stiffness: float) -> None:
        ncol = int(columns.max()) + 1
        col_area = np.bincount(columns, weights=area, minlength=ncol)
        self.columns = columns
        self.w = area / col_area[columns]
        self.d = direction
        self.k = stiffness * col_area  # (ncol,) K_c [N/m]
        self.anchor = np.bincount(columns, weights=self.w * (x0 @ direction), minlength=ncol)
        # s = B x − anchor with B (ncol, 3n), B[c, 3j + a] = w_j d_a for the nodes j of column c
        n = len(columns)
        dofs = 3 * np.arange(n)[:, None] + np.arange(3)[None, :]
        b = sp.csr_matrix(((self.w[:, None] * direction[None, :]).ravel(), (np.repeat(columns, 3), dofs.ravel())),
                          shape=(ncol, 3 * n))
        self.matrix = (b.T @ sp.diags(self.k) @ b).tocsr()

    def mean_offsets(self, x: FloatArray) -> FloatArray:
        """(ncol,) ``s_c`` [m]: each column's mean height along ``d`` above its placement."""
        mean = np.bincount(self.columns, weights=self.w * (x @ self.d), minlength=len(self.k))
        return np.asarray(mean - self.anchor, dtype=np.float64)

    def forces(self, x: FloatArray) -> tuple[float, FloatArray]:
        """Energy [J] and (n_nodes, 3) forces [N] of the hold on the band at positions ``x``."""
        s = self.mean_offsets(x)
        f = -(self.k[self.columns] * s[self.columns] * self.w)[:, None] * self.d[None, :]
        return 0.5 * float(np.sum(self.k * s * s)), f


def pattern_columns(points: FloatArray, triangles: NDArray[np.int64]) -> NDArray[np.int64]:
    """(n,) column index of every node of a pattern mesh, numbered along ``u`` from 0.

    Columns are the distinct ``u`` of a structured (mapped) pattern mesh, else bins of the median
    edge length along ``u``. ``points`` (n, 2) pattern coordinates [m], ``triangles`` (m, 3).
    """
    u = points[:, 0]
    col = np.unique(np.round(u, 9), return_inverse=True)[1].ravel()
    if col.max() + 1 > 0.5 * len(u):  # unstructured: bin by the typical edge length
        e = points[triangles[:, [1, 2, 0]]] - points[triangles]
        h = float(np.median(np.linalg.norm(e, axis=2)))
        col = np.floor((u - u.min()) / h).astype(np.int64)
        col = np.unique(col, return_inverse=True)[1].ravel()  # no empty bins
    return np.asarray(col, dtype=np.int64)
