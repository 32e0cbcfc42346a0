"""The vectorised Phong foot against a plain per-point reference.

:func:`~supportfem.query._smooth.phong_foot` (all points at once, the face constants out of the
Newton loop, the ``∂n/∂x`` block only with curvature) finds the foot of a reference Newton
iteration written for one point with plain vectors (a central-difference Jacobian, one
``numpy.linalg.solve`` per step), and its ``∂n/∂x`` is that reference's ``∂n/∂b J⁻¹``.
"""

from __future__ import annotations

import numpy as np
import pytest

from supportfem.bodies import TriangulatedBody
from supportfem.query._smooth import phong_foot


def _patch(corners: list[np.ndarray], normals: list[np.ndarray], b: np.ndarray, alpha: float) -> tuple[np.ndarray, ...]:
    """Phong patch point S(b), unit normal n(b) and |m| at one point (plain 3-vectors)."""
    w = np.array([1.0 - b[0] - b[1], b[0], b[1]])
    p = sum(wi * vi for wi, vi in zip(w, corners, strict=True))
    s = p - alpha * sum(wi * float((p - vi) @ ni) * ni for wi, vi, ni in zip(w, corners, normals, strict=True))
    m = sum(wi * ni for wi, ni in zip(w, normals, strict=True))
    return s, m / np.linalg.norm(m), np.linalg.norm(m)


def _reference_foot(x: np.ndarray, corners: list[np.ndarray], normals: list[np.ndarray], b: np.ndarray,
                    alpha: float) -> tuple[np.ndarray, float, np.ndarray]:
    """Newton on F(b1, b2, g) = S(b) + g n(b) − x with a central-difference Jacobian refined by
    LAPACK solves, to round-off; returns (b1, b2), g and J⁻¹ at the foot."""
    s, nrm, _ = _patch(corners, normals, b, alpha)
    g = float((x - s) @ nrm)
    y = np.array([b[0], b[1], g])

    def residual(y: np.ndarray) -> np.ndarray:
        s, nrm, _ = _patch(corners, normals, y[:2], alpha)
        return s + y[2] * nrm - x

    def jacobian(y: np.ndarray) -> np.ndarray:
        h = 1e-6
        return np.stack([(residual(y + h * e) - residual(y - h * e)) / (2 * h) for e in np.eye(3)], axis=1)

    for _ in range(30):
        f = residual(y)
        if np.linalg.norm(f) < 1e-16:
            break
        y = y - np.linalg.solve(jacobian(y), f)
    return y[:2], float(y[2]), np.linalg.inv(jacobian(y))


@pytest.mark.parametrize("alpha", [0.0, 0.75])
def test_phong_foot_equals_a_reference_newton(alpha: float) -> None:
    body = TriangulatedBody.ellipsoid(0.16, 0.12, 0.30, 10)
    rng = np.random.default_rng(1)
    n = 40
    ids = rng.integers(0, body.n_vertices, n)
    pts = body.vertices[ids] + rng.uniform(-0.01, 0.01, (n, 1)) * body.vertex_normals[ids] + rng.normal(0, 2e-3, (n, 3))
    hit = body.closest_facets(pts)
    tri = body.triangles[hit.face]
    corners = tuple(np.ascontiguousarray(body.vertices[tri[:, i]].T) for i in range(3))
    normals = tuple(np.ascontiguousarray(body.corner_normals[hit.face, i].T) for i in range(3))
    bg = body._bary_gradients()[hit.face]
    grads = (np.ascontiguousarray(bg[:, 1].T), np.ascontiguousarray(bg[:, 2].T))
    b1, b2 = hit.barycentric[:, 1].copy(), hit.barycentric[:, 2].copy()
    gap, nrm, _, (_, f1, f2), dndx, jfoot = phong_foot(np.ascontiguousarray(pts.T), corners, normals, grads, b1,
                                                         b2, alpha, 12)
    assert dndx is not None and jfoot is not None
    flat = phong_foot(np.ascontiguousarray(pts.T), corners, normals, grads, b1, b2, alpha, 12, curvature=False)
    assert flat[4] is None and flat[5] is None
    np.testing.assert_array_equal(flat[0], gap)  # the same foot without the ∂n/∂x block
    edge = float(np.max(np.linalg.norm(corners[1] - corners[0], axis=0)))
    for k in range(n):
        cs = [corners[i][:, k] for i in range(3)]
        ns = [normals[i][:, k] for i in range(3)]
        (r1, r2), g, jinv = _reference_foot(pts[k], cs, ns, np.array([b1[k], b2[k]]), alpha)
        assert abs(f1[k] - r1) < 1e-12 and abs(f2[k] - r2) < 1e-12
        assert abs(gap[k] - g) < 1e-13 * edge
        assert np.linalg.norm(nrm[:, k] - _patch(cs, ns, np.array([r1, r2]), alpha)[1]) < 1e-12
        # ∂n/∂x = Σ_k ∂n/∂b_k ⊗ (J⁻¹)_k; ∂n/∂b_k by central differences of the reference patch
        h = 1e-6
        dn = [(_patch(cs, ns, np.array([r1, r2]) + h * e, alpha)[1] - _patch(cs, ns, np.array([r1, r2]) - h * e,
                                                                                alpha)[1]) / (2 * h)
              for e in np.eye(2)]
        ref = np.outer(dn[0], jinv[0]) + np.outer(dn[1], jinv[1])
        np.testing.assert_allclose(dndx[k], ref, rtol=0.0, atol=1e-6 * np.abs(ref).max())
        # the reference J is by central differences
        np.testing.assert_allclose(jfoot[k], jinv, rtol=0.0, atol=1e-6 * np.abs(jinv).max())
