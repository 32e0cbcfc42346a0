"""A body on moved vertices (``with_vertices``) takes over the triangles-only data and answers as a fresh build.

Exact equality throughout: the carried structures are the same integer arrays, so every query
(faces, feet, gaps, normals, Hessians) must agree bit for bit with a body built from scratch on
the same vertices, and a body moved back to its old vertices must answer as the original.
"""

from __future__ import annotations

import numpy as np
import pytest

from supportfem.bodies import TriangulatedBody


def _bodies() -> list[TriangulatedBody]:
    # an ellipsoid (no oversized triangle) and a capped cylinder (cap fans: subdivision samples)
    return [TriangulatedBody.ellipsoid(0.15, 0.12, 0.2, 8), TriangulatedBody.cylinder(0.14, 0.3, 40, 10)]


def _moved(body: TriangulatedBody, rng: np.random.Generator, amount: float) -> np.ndarray:
    """Vertices moved randomly by up to ``amount`` × the mean edge length, then rotated a little."""
    v = body.vertices
    edge = float(np.mean(np.linalg.norm(v[body.triangles[:, 1]] - v[body.triangles[:, 0]], axis=1)))
    c, s = np.cos(0.1), np.sin(0.1)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return np.asarray((v + amount * edge * rng.uniform(-1.0, 1.0, v.shape)) @ rot.T + [0.01, -0.02, 0.03])


def _points(body: TriangulatedBody, rng: np.random.Generator, n: int = 400) -> np.ndarray:
    """Points near the surface, inside and outside (within ±2 cm along the vertex normals)."""
    ids = rng.integers(0, body.n_vertices, n)
    return np.asarray(body.vertices[ids] + rng.uniform(-0.02, 0.02, (n, 1)) * body.vertex_normals[ids]
                      + rng.normal(0.0, 0.003, (n, 3)))


def _answers(body: TriangulatedBody, pts: np.ndarray, rng: np.random.Generator) -> list[np.ndarray]:
    """A cold query, then hinted ones on jittered points (as a Newton solve asks), all fields."""
    out: list[np.ndarray] = []
    hint = None
    for k in range(4):
        x = pts + (0.0 if k == 0 else 1e-3) * rng.normal(size=pts.shape)
        q = body.query(x, hint=hint)
        hint = q.face
        assert q.hessian is not None and q.face is not None and q.barycentric is not None
        out += [q.gap, q.normal, q.closest, q.hessian, q.face, q.barycentric]
        hit = body.closest_facets(x, hint=hint)
        out += [hit.face, hit.barycentric, hit.point, hit.distance]
    return out


def _same(a: list[np.ndarray], b: list[np.ndarray]) -> None:
    assert len(a) == len(b)
    for u, w in zip(a, b, strict=True):
        assert u.shape == w.shape
        np.testing.assert_array_equal(u, w)


@pytest.mark.parametrize("which", [0, 1])
@pytest.mark.parametrize("amount", [0.05, 0.3])
def test_moved_body_answers_as_a_fresh_build(which: int, amount: float) -> None:
    body = _bodies()[which]
    body.query(_points(body, np.random.default_rng(1)))  # the original's index exists (as in a motion)
    for seed in range(3):
        rng = np.random.default_rng(10 + seed)
        v = _moved(body, rng, amount)
        moved = body.with_vertices(v, check=False)
        fresh = TriangulatedBody(v, body.triangles, check=False)
        pts = _points(fresh, np.random.default_rng(seed))
        _same(_answers(moved, pts, np.random.default_rng(seed)), _answers(fresh, pts, np.random.default_rng(seed)))
        np.testing.assert_array_equal(moved.vertex_normals, fresh.vertex_normals)
        np.testing.assert_array_equal(moved.corner_normals, fresh.corner_normals)
        np.testing.assert_array_equal(moved.face_normals, fresh.face_normals)
        assert moved.topology is body.topology  # taken over, not rebuilt


def test_topology_only_data_is_taken_over() -> None:
    body = _bodies()[1]
    body.query(_points(body, np.random.default_rng(2)))
    moved = body.with_vertices(_moved(body, np.random.default_rng(3), 0.05), check=False)
    moved.query(_points(moved, np.random.default_rng(4)))
    # the samples keep their levels under a small move: the same integer arrays are used
    assert moved._cache["index"].sample_topology is body._cache["index"].sample_topology
    assert moved._cache["corner_pairs"] is body._cache["corner_pairs"]


def test_levels_that_change_give_a_new_sample_topology() -> None:
    body = TriangulatedBody.cylinder(0.14, 0.3, 40, 10)
    body.query(_points(body, np.random.default_rng(5)))
    v = np.array(body.vertices)
    v[:, :2] *= 1.8  # the cap fans grow relative to the median triangle: more subdivision samples
    moved = body.with_vertices(v)
    fresh = TriangulatedBody(v, body.triangles)
    pts = _points(fresh, np.random.default_rng(6))
    _same(_answers(moved, pts, np.random.default_rng(7)), _answers(fresh, pts, np.random.default_rng(7)))
    assert moved._cache["index"].n_samples == fresh._cache["index"].n_samples
    st_old, st_new = body._cache["index"].sample_topology, moved._cache["index"].sample_topology
    assert st_new is not st_old and st_new.vertex_part is st_old.vertex_part  # only the nodes are new


@pytest.mark.parametrize("which", [0, 1])
def test_body_moved_back_equals_the_original(which: int) -> None:
    original = _bodies()[which]
    pts = _points(original, np.random.default_rng(8))
    reference = _answers(_bodies()[which], pts, np.random.default_rng(9))
    original.query(pts)
    away = original.with_vertices(_moved(original, np.random.default_rng(11), 0.2), check=False)
    away.query(_points(away, np.random.default_rng(12)))
    back = away.with_vertices(original.vertices)
    np.testing.assert_array_equal(back.vertices, original.vertices)
    _same(_answers(back, pts, np.random.default_rng(9)), reference)


def test_repeated_query_returns_an_independent_copy_of_the_same_answer() -> None:
    body = _bodies()[0]
    pts = _points(body, np.random.default_rng(13))
    first = body.query(pts)
    again = body.query(pts.copy())
    assert again.face is not None and first.face is not None
    for a, b in ((first.gap, again.gap), (first.normal, again.normal), (first.face, again.face)):
        np.testing.assert_array_equal(a, b)
    again.gap[:] = 1.0  # the caller's arrays are its own
    third = body.query(pts)
    np.testing.assert_array_equal(third.gap, first.gap)
    # another hint: searched again, the same answer up to the round-off of a foot on an edge
    # reached from the other face (1e-15 relative); no curvature: the same answer without the Hessian
    hinted = body.query(pts, hint=first.face)
    np.testing.assert_allclose(hinted.gap, first.gap, rtol=0.0, atol=1e-14 * body.scale)
    flat = body.query(pts, curvature=False)
    assert flat.hessian is None
    np.testing.assert_allclose(flat.gap, first.gap, rtol=0.0, atol=1e-14 * body.scale)
