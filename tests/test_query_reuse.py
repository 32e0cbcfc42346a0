"""What a contact evaluation may skip or reuse gives the numbers of the full computation.

* A query without curvature finds the same foot (gap, normal, face, barycentric coordinates) as
  one with it, bit for bit: only the Hessian block is left out.
* A repeated query at the same points reuses the previous work only where that gives the numbers
  of a full search: the answer itself for the same hint; with another hint, the smoothed answer
  where the flat search finds the same facets (else it is computed again: bit for bit what a
  full search from that hint gives).
* Curvature asked for after a query without it is computed, and is that of a fresh query.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from supportfem.bodies import SurfaceQuery, TriangulatedBody, _surface_queries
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


def _searched_afresh(body: TriangulatedBody, pts: np.ndarray, hint: np.ndarray | None) -> SurfaceQuery:
    """``body.query(pts, hint=hint)`` computed in full (the last answer forgotten)."""
    body._cache.pop("last_query", None)
    return body.query(pts, hint=hint)


@pytest.mark.parametrize("which", [0, 1])
@pytest.mark.parametrize("hint", ["answer", "elsewhere"])
def test_repeated_query_with_another_hint_gives_the_numbers_of_a_full_search(which: int, hint: str) -> None:
    body, reference = _bodies()[which], _bodies()[which]
    pts = _points(body, 2)
    first = body.query(pts)
    assert first.face is not None
    np.testing.assert_array_equal(_searched_afresh(reference, pts, None).gap, first.gap)
    # the faces of the answer (as a solver's next call), or faces from elsewhere on the body
    other = first.face if hint == "answer" else np.asarray(
        np.random.default_rng(3).integers(0, body.n_triangles, len(pts)), dtype=np.int64)
    again = body.query(pts, hint=other)
    full = _searched_afresh(reference, pts, other)
    assert again.hessian is not None and full.hessian is not None
    for name in ("gap", "normal", "closest", "hessian", "face", "barycentric"):
        np.testing.assert_array_equal(getattr(again, name), getattr(full, name), err_msg=name)


def test_a_repeated_query_takes_over_the_smoothed_answer_when_the_search_agrees(monkeypatch: pytest.MonkeyPatch
                                                                                ) -> None:
    calls = []
    original = _surface_queries.smooth_query

    def counted(*args: Any, **kwargs: Any) -> Any:
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(_surface_queries, "smooth_query", counted)
    taken_over = 0
    for seed in range(8):
        body = _bodies()[0]
        pts = _points(body, 10 + seed, n=12)
        first = body.query(pts)
        assert first.face is not None
        kept = body._cache["last_query"][2]  # the flat hit of that call
        # where the search from the answer's faces finds the same facets, no second smoothing
        hit = body.closest_facets(pts, hint=first.face)
        agrees = bool(np.array_equal(hit.face, kept.face) and np.array_equal(hit.barycentric, kept.barycentric))
        before = len(calls)
        again = body.query(pts, hint=first.face)
        assert len(calls) - before == (0 if agrees else 1)
        taken_over += agrees
        if agrees:
            np.testing.assert_array_equal(again.gap, first.gap)
    assert taken_over > 0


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
