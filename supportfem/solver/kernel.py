"""Vectorised membrane element kernel on P1 triangles of the flat pattern.

The unknown is the 3D position ``x`` of every pattern node (dof ``3 i + k`` is component ``k``
of node ``i``). On a P1 triangle the deformation gradient ``F = Σ_a x_a ⊗ ∇N_a`` (3×2) is
constant, so one quadrature point is exact and

    Π_m(x) = Σ_e A_e e_e W(c(F_e)),     c = (F₁·F₁, F₂·F₂, F₁·F₂) = (C11, C22, C12)

with ``A_e`` the reference area and ``e_e`` the elastic level of the element. Residual and
tangent follow from ``∂c/∂x`` (linear in ``F``) and ``∂²c/∂x²`` (constant): the tangent is
``A e (Bᵀ W_cc B + Σ_k W_c,k ∂²c_k/∂x²)``. The sparse pattern is built once and the element
matrices are summed into it with one ``bincount``; :mod:`supportfem.solver.forms` holds the
scikit-fem weak forms of the same energy, which the tests use as the reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .._typing import FloatArray, IntArray
from ..design.mesh import PatternMesh
from ..materials.membrane import MembraneLaw

__all__ = ["MembraneKernel"]


_CHUNK = 2048  # elements per block of the tangent computation (its temporaries stay in cache)


@dataclass
class MembraneEvaluation:
    """Per-element quantities of one evaluation (m elements)."""

    energy: float
    residual: FloatArray  # (3 n,)
    tangent: sp.csr_matrix | None
    force_scale: FloatArray  # (3 n,) assembled |element force| — a scale for tolerances
    c: FloatArray  # (m, 3)
    dw: FloatArray  # (m, 3) level-scaled ∂W/∂c


def _cauchy_green_of(f: FloatArray) -> FloatArray:
    """(m, 3) ``(C11, C22, C12) = (F₁·F₁, F₂·F₂, F₁·F₂)`` of deformation gradients ``f`` (m, 3, 2)."""
    f1, f2 = f[:, :, 0], f[:, :, 1]
    return np.stack([np.einsum("mi,mi->m", f1, f1), np.einsum("mi,mi->m", f2, f2), np.einsum("mi,mi->m", f1, f2)], 1)


class MembraneKernel:
    """Energy, residual and tangent of the membrane on a :class:`PatternMesh`.

    Parameters
    ----------
    pattern
        The triangulated flat pattern.
    law
        The membrane law.
    level
        (m,) elastic level of each element (1 = the base fabric), or ``None``.
    """

    def __init__(self, pattern: PatternMesh, law: MembraneLaw, level: FloatArray | None = None) -> None:
        mesh = pattern.mesh
        self.pattern = pattern
        self.law = law
        self.n_nodes = pattern.n_nodes
        self.n_dofs = 3 * self.n_nodes
        self.elements: IntArray = pattern.triangles  # (m, 3) unique node ids
        m = len(self.elements)
        p = mesh.p.T[mesh.t.T]  # (m, 3, 2) reference coordinates of element vertices
        d1 = p[:, 1] - p[:, 0]
        d2 = p[:, 2] - p[:, 0]
        det = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
        self.area: FloatArray = 0.5 * np.abs(det)
        # gradients of the barycentric shape functions: G (m, 3 nodes, 2)
        inv = np.empty((m, 2, 2))
        inv[:, 0, 0] = d2[:, 1] / det
        inv[:, 0, 1] = -d2[:, 0] / det
        inv[:, 1, 0] = -d1[:, 1] / det
        inv[:, 1, 1] = d1[:, 0] / det
        g = np.zeros((m, 3, 2))
        g[:, 1] = inv[:, 0]
        g[:, 2] = inv[:, 1]
        g[:, 0] = -g[:, 1] - g[:, 2]
        self.grad: FloatArray = g
        self._grad_t: FloatArray = np.ascontiguousarray(g.transpose(0, 2, 1))  # (m, 2, 3)
        self._g0x2: FloatArray = np.ascontiguousarray(2.0 * g[:, :, 0])  # (m, 3)
        self._g1x2: FloatArray = np.ascontiguousarray(2.0 * g[:, :, 1])
        self.level: FloatArray = np.ones(m) if level is None else np.asarray(level, dtype=float)
        # lumped reference nodal areas (n,)
        self.node_area: FloatArray = np.bincount(
            self.elements.ravel(), weights=np.repeat(self.area / 3.0, 3), minlength=self.n_nodes
        ).astype(float)
        # element dofs (m, 9) and the CSR pattern with the scatter map
        self.edofs: IntArray = (3 * self.elements[:, :, None] + np.arange(3)[None, None, :]).reshape(m, 9)
        self._scatter, self._indices, self._indptr = self._block_pattern()
        self.nnz = len(self._indices)
        self._diag_block_pos: NDArray[np.int64] | None = None
        self._edofs_flat: IntArray = self.edofs.ravel()
        self._scatter_iso: IntArray | None = None  # scatter of the δ_ij node-block entries (built on use)
        # small-strain taut material tangent (the predictor for relaxed elements)
        self._ddw_ref = law.energy_derivatives(np.array([[1.0 + 2e-6, 1.0 + 2e-6, 0.0]]))[2][0]
        # the last law evaluation: Newton evaluates the accepted line-search point a second time
        # (with the tangent), and the solver once more after convergence — same c, same answer
        self._last_c: FloatArray | None = None
        self._last_derivatives: tuple[FloatArray, FloatArray, FloatArray] | None = None
        self._last_law: MembraneLaw | None = None

    def _block_pattern(self) -> tuple[IntArray, NDArray[np.int32], NDArray[np.int32]]:
        """The CSR pattern of the 3×3 node blocks and the scatter map of the (m, 81) element entries.

        Built from the node graph (9 node pairs per element, not 81 dof pairs): node ``a`` with
        sorted neighbours ``nidx[nptr[a]:nptr[a+1]]`` (itself included, degree ``d_a``) owns dof rows
        ``3a + i`` of ``3 d_a`` entries each, starting at ``9 nptr[a] + 3 d_a i``; entry
        ``(3a + i, 3b + j)`` sits ``3 (position of b in the row) + j`` further. Same pattern (sorted
        columns) as ``np.unique`` over all dof pairs, at a ninth of the sorting work.

        Returns
        -------
        scatter
            (81 m,) position in the CSR data of element entry ``(e, 9 p + q)``.
        indices, indptr
            The CSR column indices (nnz,) and row pointers (3 n + 1,), int32.
        """
        el = self.elements
        m, n = len(el), self.n_nodes
        a_nodes = np.repeat(el, 3, axis=1).ravel()  # (9 m,) node pair (a, b) of element e, a-major
        b_nodes = np.tile(el, (1, 3)).ravel()
        uniq, pair = np.unique(a_nodes * n + b_nodes, return_inverse=True)
        pair = pair.reshape(m, 3, 3)  # position of (a, b) among all node pairs
        nidx = uniq % n
        nptr = np.searchsorted(uniq // n, np.arange(n + 1))
        deg = np.diff(nptr)
        # dof rows 3a + i: start 9 nptr[a] + 3 deg[a] i, length 3 deg[a]
        starts = (9 * nptr[:-1, None] + 3 * deg[:, None] * np.arange(3)[None, :]).ravel()
        indptr = np.append(starts, 9 * nptr[-1]).astype(np.int32)
        indices = np.empty(9 * int(nptr[-1]), dtype=np.int32)
        for i in range(3):
            # row 3a + i lists, for each neighbour b (sorted), the columns 3b, 3b + 1, 3b + 2
            pos = (9 * np.repeat(nptr[:-1], deg) + 3 * np.repeat(deg, deg) * i
                   + 3 * (np.arange(int(nptr[-1])) - np.repeat(nptr[:-1], deg)))
            for j in range(3):
                indices[pos + j] = 3 * nidx + j
        # element entry (a_local, i, b_local, j) → 9 nptr[a] + 3 deg[a] i + 3 (pair − nptr[a]) + j
        a_glob = el[:, :, None]  # (m, 3, 1)
        base = 9 * nptr[a_glob] + 3 * (pair - nptr[a_glob])  # (m, 3 a, 3 b)
        ii = np.arange(3)
        scatter = (base[:, :, None, :, None] + 3 * deg[a_glob][:, :, None, :, None] * ii[None, None, :, None, None]
                   + ii[None, None, None, None, :])  # (m, a, i, b, j)
        return scatter.reshape(-1).astype(np.int64), indices, indptr

    def law_derivatives(self, c: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``law.energy_derivatives(c)`` for (m, 3) ``c``, reusing the previous call for identical ``c``.

        The returned arrays are shared with the cache: do not modify them in place.
        """
        if (self._last_law is self.law and self._last_c is not None and self._last_derivatives is not None
                and np.array_equal(self._last_c, c)):
            return self._last_derivatives
        w, dw, ddw = self.law.energy_derivatives(c)
        self._last_c = np.array(c, dtype=float)
        self._last_law = self.law
        self._last_derivatives = (np.asarray(w), np.asarray(dw), np.asarray(ddw))
        return self._last_derivatives

    # -- kinematics -------------------------------------------------------------------
    def deformation_gradient(self, x: FloatArray) -> FloatArray:
        """(m, 3, 2) deformation gradient of each element for nodal positions ``x`` (n, 3)."""
        xe = x[self.elements]  # (m, 3, 3): node, component
        return np.asarray(np.matmul(xe.transpose(0, 2, 1), self.grad), dtype=float)

    def cauchy_green(self, x: FloatArray) -> FloatArray:
        """(m, 3) ``(C11, C22, C12)`` of each element."""
        return _cauchy_green_of(self.deformation_gradient(x))

    def energy(self, x: FloatArray) -> float:
        """Membrane energy Π_m [J] at nodal positions ``x`` (n, 3)."""
        c = self.cauchy_green(x)
        w, _, _ = self.law_derivatives(c)
        return float(np.sum(self.area * self.level * w))

    def evaluate(self, x: FloatArray, *, tangent: bool = True, predictor: bool = False) -> MembraneEvaluation:
        """Energy, residual ``∂Π_m/∂x`` (3n,) and (optionally) tangent ``∂²Π_m/∂x²``.

        ``predictor=True`` replaces the material tangent of wrinkled and slack elements by the
        small-strain taut one (the residual is unchanged): from a slack start (a band laid on a
        curved body is slightly compressed along its chords) the first step of a load step then
        stretches the band by the right amount instead of overshooting along the residual stiffness.
        """
        f = self.deformation_gradient(x)
        c = _cauchy_green_of(f)
        w, dw, ddw = self.law_derivatives(c)
        if tangent and predictor:
            relaxed = self.law.state(c) != 0
            if np.any(relaxed):
                ddw = ddw.copy()
                ddw[relaxed] = self._ddw_ref
        m = len(c)
        scale = self.area * self.level
        dw = dw * self.level[:, None]
        # element forces r[a, i] = A Σ_αβ G[a, α] S[α, β] F[i, β] with S = 2 ∂W/∂C (m, 2, 2)
        s2 = np.empty((m, 2, 2))
        s2[:, 0, 0] = 2.0 * dw[:, 0]
        s2[:, 1, 1] = 2.0 * dw[:, 1]
        s2[:, 0, 1] = dw[:, 2]
        s2[:, 1, 0] = dw[:, 2]
        s2 *= self.area[:, None, None]
        gs = np.matmul(self.grad, s2)  # (m, 3 nodes, 2)
        re = np.matmul(gs, f.transpose(0, 2, 1)).reshape(m, 9)  # (m, 9): node a, component i
        residual = np.asarray(np.bincount(self._edofs_flat, weights=re.ravel(), minlength=self.n_dofs), dtype=float)
        fscale = np.asarray(np.bincount(self._edofs_flat, weights=np.abs(re).ravel(), minlength=self.n_dofs),
                            dtype=float)
        k = None
        if tangent:
            ke = self._element_tangents(f, ddw * scale[:, None, None], np.matmul(gs, self._grad_t))
            k = self.assemble(ke)
        return MembraneEvaluation(float(np.sum(scale * w)), residual, k, fscale, c, dw)

    def _element_tangents(self, f: FloatArray, ddw_s: FloatArray, geo: FloatArray) -> FloatArray:
        """(m, 81) element tangents ``Bᵀ (A e W_cc) B + (G S Gᵀ) ⊗ I``, computed in cache-sized chunks.

        ``f`` (m, 3, 2) deformation gradients, ``ddw_s`` (m, 3, 3) area- and level-scaled ``∂²W/∂c²``,
        ``geo`` (m, 3, 3) the geometric node coupling ``G S Gᵀ`` (area- and level-scaled).
        """
        m = len(f)
        out = np.empty((m, 81))
        g0x2, g1x2 = self._g0x2, self._g1x2
        g0, g1 = self.grad[:, :, 0], self.grad[:, :, 1]
        for lo in range(0, m, _CHUNK):
            hi = min(lo + _CHUNK, m)
            fc = f[lo:hi]
            # B[m, k, a, i] = ∂c_k / ∂x_{a,i}: 2 g0⊗f1, 2 g1⊗f2, g0⊗f2 + g1⊗f1 (einsum: the fastest outer products)
            b4 = np.empty((hi - lo, 3, 3, 3))
            np.einsum("ma,mi->mai", g0x2[lo:hi], fc[:, :, 0], out=b4[:, 0])
            np.einsum("ma,mi->mai", g1x2[lo:hi], fc[:, :, 1], out=b4[:, 1])
            np.einsum("ma,mi->mai", g0[lo:hi], fc[:, :, 1], out=b4[:, 2])
            b4[:, 2] += np.einsum("ma,mi->mai", g1[lo:hi], fc[:, :, 0])
            b = b4.reshape(hi - lo, 3, 9)
            ke = out[lo:hi].reshape(hi - lo, 9, 9)
            np.matmul(b.transpose(0, 2, 1), np.matmul(ddw_s[lo:hi], b), out=ke)
            k5 = ke.reshape(hi - lo, 3, 3, 3, 3)
            for i in range(3):
                k5[:, :, i, :, i] += geo[lo:hi]
        return out

    def assemble(self, element_matrices: FloatArray, node_blocks: FloatArray | None = None) -> sp.csr_matrix:
        """Sum element matrices into the CSR pattern.

        Parameters
        ----------
        element_matrices
            (m, 81) element matrices, row-major 9×9 over the element dofs ``3 a + i``.
        node_blocks
            Optional (m, 3, 3) matrices ``g[a, b]`` added as ``g[a, b] δ_ij`` (an isotropic
            coupling of nodes ``a`` and ``b``, e.g. the geometric stiffness), or ``None``.

        Returns
        -------
        scipy.sparse.csr_matrix
            (3 n, 3 n) with the kernel's fixed sparsity pattern (sorted indices).
        """
        data = np.bincount(self._scatter, weights=element_matrices.ravel(), minlength=self.nnz)
        if node_blocks is not None:
            if self._scatter_iso is None:
                m = len(self.elements)
                sc = self._scatter.reshape(m, 3, 3, 3, 3)  # element node a, component i, node b, component j
                self._scatter_iso = np.stack([sc[:, :, i, :, i] for i in range(3)], axis=-1).reshape(-1)
            blocks = np.broadcast_to(np.asarray(node_blocks, dtype=float)[..., None], (*node_blocks.shape, 3))
            data += np.bincount(self._scatter_iso, weights=blocks.ravel(), minlength=self.nnz)
        out = sp.csr_matrix((data, self._indices, self._indptr), shape=(self.n_dofs, self.n_dofs))
        out.has_sorted_indices = True
        return out

    def add_node_blocks(self, k: sp.csr_matrix, blocks: FloatArray, nodes: NDArray[np.int64] | None = None) -> None:
        """Add (m, 3, 3) ``blocks`` to the diagonal node blocks of ``nodes`` (default: all) of ``k`` in place.

        ``k`` must have the kernel's sparsity pattern (a matrix from :meth:`assemble`); the node
        blocks of the contact tangent go straight into its data instead of a sparse matrix sum
        (which rebuilds the pattern). The donning hold, which couples the nodes of a pattern
        column, is added as a sparse matrix instead.
        """
        if self._diag_block_pos is None:
            rows = np.repeat(np.arange(self.n_dofs), np.diff(self._indptr))
            node_r, node_c = rows // 3, self._indices // 3
            on = np.flatnonzero(node_r == node_c)  # entries of the diagonal node blocks, row-major
            pos = on.reshape(self.n_nodes, 3, 3)  # sorted CSR: each block row holds its 3 columns in order
            self._diag_block_pos = pos
        pos = self._diag_block_pos if nodes is None else self._diag_block_pos[nodes]
        np.add.at(k.data, pos.ravel(), np.asarray(blocks, dtype=float).ravel())

    def current_node_area(self, x: FloatArray) -> FloatArray:
        """(n,) lumped nodal area of the deformed membrane [m²] (one third of each current triangle)."""
        xe = x[self.elements]
        cr = np.cross(xe[:, 1] - xe[:, 0], xe[:, 2] - xe[:, 0])
        a = 0.5 * np.linalg.norm(cr, axis=1)
        return np.bincount(self.elements.ravel(), weights=np.repeat(a / 3.0, 3), minlength=self.n_nodes).astype(float)

    def principal_response(self, x: FloatArray) -> tuple[FloatArray, FloatArray, IntArray]:
        """Principal stretches (m, 2), principal Cauchy tensions per current width (m, 2) [N/m], states (m,)."""
        c = self.cauchy_green(x)
        _, dw, _ = self.law_derivatives(c)
        dw = dw * self.level[:, None]
        cm = np.empty((len(c), 2, 2))
        cm[:, 0, 0], cm[:, 1, 1] = c[:, 0], c[:, 1]
        cm[:, 0, 1] = cm[:, 1, 0] = c[:, 2]
        s = np.empty_like(cm)
        s[:, 0, 0], s[:, 1, 1] = 2.0 * dw[:, 0], 2.0 * dw[:, 1]
        s[:, 0, 1] = s[:, 1, 0] = dw[:, 2]
        lam = np.sqrt(np.clip(np.linalg.eigvalsh(cm)[:, ::-1], 0.0, None))
        j = lam[:, 0] * lam[:, 1]
        sc = np.einsum("mij,mjk->mik", s, cm) / j[:, None, None]
        tr = sc[:, 0, 0] + sc[:, 1, 1]
        det = sc[:, 0, 0] * sc[:, 1, 1] - sc[:, 0, 1] * sc[:, 1, 0]
        disc = np.sqrt(np.maximum(0.25 * tr * tr - det, 0.0))
        tension = np.stack([0.5 * tr + disc, 0.5 * tr - disc], axis=1)
        return lam, tension, self.law.state(c)
