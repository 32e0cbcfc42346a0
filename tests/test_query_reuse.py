"""What a contact evaluation may skip or reuse gives the numbers of the full computation.

* A query without curvature finds the same foot (gap, normal, face, barycentric coordinates) as
  one with it, bit for bit: only the Hessian block is left out.
* A repeated query at the same points returns the previous answer whatever its hint; searched
  afresh from the other hint the answer agrees to round-off (a foot on a facet edge reached from
  the other face), so the reuse changes nothing beyond round-off.
* Curvature asked for after a query without it is computed, and is that of a fresh query.
"""

from __future__ import annotations

import numpy as np
import pytest

from supportfem.bodies import TriangulatedBody
from supportfem.errors import InvalidInputError


def _bodies() -> list[TriangulatedBody]:
    # an ellipsoid and a capped cylinder (creases and cap fans: feet that move across facet edges)
    return [TriangulatedBody.ellipsoid(0.15, 0.12, 0.2, 8), TriangulatedBody.cylinder(0.14, 0.3, 40, 10)]


def _points(body: TriangulatedBody, seed: int, n: int = 500) -> np.ndarray:
    """Points within ±2 cm of the surface along the vertex normals, jittered by 3 mm."""
    rng = np.random.default_rng(seed)
    ids = rng.integers(0, body.n_vertices, n)
    return np.asarray(body.vertices[ids] + rng.uniform(-0.02, 0.02, (n, 1)) * body.vertex_normals[ids]
                      + rng.normal(0.0, 0.003, (n, 3)))


@pytest.mark.parametrize("which", [0, 1])
def test_query_without_curvature_finds_the_same_foot(which: int) -> None:
    pts = _points(_bodies()[which], 1)
    full = _bodies()[which].query(pts)
    flat = _bodies()[which].query(pts, curvature=False)
    assert full.hessian is not None and np.all(np.isfinite(full.hessian))
    assert flat.hessian is None
    for name in ("gap", "normal", "closest", "face", "barycentric"):
        np.testing.assert_array_equal(getattr(flat, name), getattr(full, name), err_msg=name)


@pytest.mark.parametrize("which", [0, 1])
def test_repeated_query_with_another_hint_reuses_the_answer(which: int) -> None:
    body = _bodies()[which]
    pts = _points(body, 2)
    first = body.query(pts)
    assert first.face is not None
    # a hint from elsewhere on the body: the search starts far from the answer
    other = np.asarray(np.random.default_rng(3).integers(0, body.n_triangles, len(pts)), dtype=np.int64)
    again = body.query(pts, hint=other)
    assert again.hessian is not None and first.hessian is not None
    for a, b in ((again.gap, first.gap), (again.normal, first.normal), (again.hessian, first.hessian),
                 (again.face, first.face)):
        np.testing.assert_array_equal(a, b)
    # what the search from that hint finds: the same foot up to round-off
    fresh = _bodies()[which].query(pts, hint=other)
    np.testing.assert_allclose(fresh.gap, first.gap, rtol=0.0, atol=1e-14 * body.scale)
    np.testing.assert_allclose(fresh.normal, first.normal, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("which", [0, 1])
def test_curvature_after_a_query_without_it_is_computed(which: int) -> None:
    body = _bodies()[which]
    pts = _points(body, 4)
    assert body.query(pts, curvature=False).hessian is None
    q = body.query(pts)
    reference = _bodies()[which].query(pts)
    assert q.hessian is not None and reference.hessian is not None
    np.testing.assert_array_equal(q.hessian, reference.hessian)
    np.testing.assert_array_equal(q.gap, reference.gap)


def test_a_bad_hint_is_rejected_also_for_a_repeated_query() -> None:
    body = _bodies()[0]
    pts = _points(body, 5, n=20)
    body.query(pts)
    with pytest.raises(InvalidInputError, match="hint"):
        body.query(pts, hint=np.full(len(pts), body.n_triangles, dtype=np.int64))
