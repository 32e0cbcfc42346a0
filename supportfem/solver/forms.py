"""scikit-fem weak forms of the membrane energy — the reference the fast kernel is tested against.

The unknown is the position field ``x : Ω₀ → ℝ³`` over the flat pattern, discretised with
``ElementVector(ElementTriP1(), dim=3)``; ``grad(x)`` is the 3×2 deformation gradient ``F``.
With ``c = (C11, C22, C12)`` of ``C = FᵀF`` and a membrane law ``W(c)``:

    Π(x)    = ∫ e W(c) dA                                            (Functional)
    r(x; v) = ∫ e ∂W/∂c · δc[v] dA                                     (LinearForm)
    a(x; u, v) = ∫ e (δc[u]ᵀ ∂²W/∂c² δc[v] + ∂W/∂c · δ²c[u, v]) dA     (BilinearForm)

with ``δc[v] = (2 F₁·∇₁v, 2 F₂·∇₂v, F₁·∇₂v + F₂·∇₁v)`` and ``δ²c[u, v] = (2 ∇₁u·∇₁v,
2 ∇₂u·∇₂v, ∇₁u·∇₂v + ∇₂u·∇₁v)``. P1 gradients are constant per triangle, so a single
quadrature point (the centroid, passed explicitly — ``intorder`` would give three) is exact.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from skfem import Basis, BilinearForm, ElementTriP1, ElementVector, Functional, LinearForm, MeshTri1DG
from skfem.helpers import grad

from .._typing import FloatArray
from ..design.mesh import PatternMesh
from ..materials.membrane import MembraneLaw

__all__ = ["assemble_reference", "membrane_basis", "membrane_forms"]


_CENTROID = (np.array([[1.0 / 3.0], [1.0 / 3.0]]), np.array([0.5]))


def _law_at(law: MembraneLaw, f: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Evaluate the law on a (3, 2, nel, nqp) gradient field; outputs shaped (nel, nqp, ...)."""
    f1, f2 = f[:, 0], f[:, 1]
    c = np.stack([np.sum(f1 * f1, 0), np.sum(f2 * f2, 0), np.sum(f1 * f2, 0)], axis=-1)
    shape = c.shape[:-1]
    w, dw, ddw = law.energy_derivatives(c.reshape(-1, 3))
    return w.reshape(shape), dw.reshape(*shape, 3), ddw.reshape(*shape, 3, 3)


def _dc(f: FloatArray, g: FloatArray) -> list[FloatArray]:
    f1, f2, g1, g2 = f[:, 0], f[:, 1], g[:, 0], g[:, 1]
    return [2.0 * np.sum(f1 * g1, 0), 2.0 * np.sum(f2 * g2, 0), np.sum(f1 * g2, 0) + np.sum(f2 * g1, 0)]


def membrane_forms(law: MembraneLaw) -> tuple[Functional, LinearForm, BilinearForm]:
    """Energy, residual and tangent forms; they read the field ``x`` and the level ``e`` from ``w``."""

    @Functional  # type: ignore[untyped-decorator]
    def energy(w: Any) -> FloatArray:
        e = w["e"]
        wv, _, _ = _law_at(law, grad(w["x"]))
        return np.asarray(e * wv)

    @LinearForm  # type: ignore[untyped-decorator]
    def residual(v: Any, w: Any) -> FloatArray:
        f = grad(w["x"])
        _, dw, _ = _law_at(law, f)
        dcv = _dc(f, grad(v))
        return np.asarray(w["e"] * sum(dw[..., k] * dcv[k] for k in range(3)))

    @BilinearForm  # type: ignore[untyped-decorator]
    def tangent(u: Any, v: Any, w: Any) -> FloatArray:
        f = grad(w["x"])
        gu, gv = grad(u), grad(v)
        _, dw, ddw = _law_at(law, f)
        dcu, dcv = _dc(f, gu), _dc(f, gv)
        mat = sum(ddw[..., k, l] * dcu[k] * dcv[l] for k in range(3) for l in range(3))
        second = _dc(gu, gv)  # δ²c[u, v] has the same bilinear structure as δc
        geo = dw[..., 0] * second[0] + dw[..., 1] * second[1] + dw[..., 2] * second[2]
        return np.asarray(w["e"] * (mat + geo))

    return energy, residual, tangent


def membrane_basis(pattern: PatternMesh) -> tuple[Basis, NDArray[np.int64]]:
    """The vector P1 basis of the pattern (periodic for a loop) and the map to kernel dofs.

    Returns ``(basis, to_kernel)`` where ``to_kernel[j]`` is the kernel dof (``3 node + comp``) of
    the basis dof ``j``.
    """
    mesh = pattern.mesh
    drop = np.zeros(0, dtype=np.int64)
    if pattern.closed:
        nm = pattern.node_map
        # eliminate every vertex that is not the first copy of its unique node
        _, first = np.unique(nm, return_index=True)
        drop = np.setdiff1d(np.arange(mesh.nvertices), first)
        keep = first[nm[drop]]
        mesh = MeshTri1DG.periodic(mesh, drop, keep)
    basis = Basis(mesh, ElementVector(ElementTriP1(), 3), quadrature=_CENTROID)
    nodal = basis.nodal_dofs  # (3, n_vertices of the (periodic) mesh topology)
    to_kernel = np.empty(basis.N, dtype=np.int64)
    # the periodic mesh numbers the kept vertices consecutively in their original order
    kept = np.setdiff1d(np.arange(pattern.mesh.nvertices), drop) if pattern.closed else np.arange(mesh.nvertices)
    ids = pattern.node_map[kept]
    for comp in range(3):
        to_kernel[nodal[comp]] = 3 * ids + comp
    return basis, to_kernel


def assemble_reference(
    pattern: PatternMesh, law: MembraneLaw, x: FloatArray, level: FloatArray | None = None
) -> tuple[float, FloatArray, sp.csr_matrix]:
    """Energy, residual (3n,) and tangent (3n, 3n) from the scikit-fem forms, in kernel dof order."""
    basis, to_kernel = membrane_basis(pattern)
    xk = np.asarray(x, dtype=float).ravel()
    xb = xk[to_kernel]
    e = np.ones(pattern.mesh.nelements) if level is None else np.asarray(level, dtype=float)
    energy_f, residual_f, tangent_f = membrane_forms(law)
    fields = {"x": basis.interpolate(xb), "e": e[:, None]}
    energy = float(energy_f.assemble(basis, **fields))
    r_b = residual_f.assemble(basis, **fields)
    k_b = tangent_f.assemble(basis, **fields).tocoo()
    n = len(xk)
    r = np.zeros(n)
    np.add.at(r, to_kernel, r_b)
    k = sp.csr_matrix((k_b.data, (to_kernel[k_b.row], to_kernel[k_b.col])), shape=(n, n))
    return energy, r, k
