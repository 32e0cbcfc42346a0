"""TriangulatedBody: validation, exact closest points, smoothed contact geometry, sections."""

from __future__ import annotations

import math

import numpy as np
import pytest

from supportfem.bodies.analytic import Body
from supportfem.bodies.triangulated import TriangulatedBody
from supportfem.errors import InvalidInputError
from supportfem.query import point_triangle
from supportfem.query._closest import _dist2  # the distance-only kernel, checked against the same oracle

# ---------------------------------------------------------------------- helpers


def _segment_d2(x: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    d = q - p
    t = np.clip(np.einsum("ij,ij->i", x - p, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    r = x - p - t[:, None] * d
    return np.einsum("ij,ij->i", r, r)


def _reference_d2(x: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Textbook point-triangle distance²: plane if the projection is inside, else the edges."""
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=1)[:, None]
    h = np.einsum("ij,ij->i", x - a, n)
    y = x - h[:, None] * n
    inside = np.ones(len(x), dtype=bool)
    for p, q in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("ij,ij->i", np.cross(q - p, y - p), n) >= 0.0
    edges = np.minimum(np.minimum(_segment_d2(x, a, b), _segment_d2(x, b, c)), _segment_d2(x, c, a))
    return np.where(inside, h * h, edges)


def _brute(body: TriangulatedBody, x: np.ndarray) -> np.ndarray:
    """Distance of each point to every triangle, minimum taken: (n,)."""
    pre = body._index().pre
    out = np.empty(len(x))
    for i, xi in enumerate(x):
        d2, _, _ = point_triangle(np.repeat(xi[:, None], body.n_triangles, axis=1), pre)
        out[i] = d2.min()
    return np.sqrt(out)


def _probe_points(body: TriangulatedBody, n: int, rng: np.random.Generator) -> np.ndarray:
    """Points at distances from 0 to 2 m from random vertices, plus points near the centroid."""
    base = body.vertices[rng.integers(0, body.n_vertices, n)]
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    scale = np.concatenate(
        [
            np.zeros(n // 8),
            rng.uniform(0, 0.003, n // 4),
            rng.uniform(0, 0.03, n // 4),
            rng.uniform(0, 0.3, n // 4),
        ]
    )
    scale = np.concatenate([scale, rng.uniform(0, 2.0, n - len(scale))])
    x = base + d * scale[:, None]
    x[: n // 20] = body.vertices.mean(axis=0) + 1e-3 * rng.normal(size=(n // 20, 3))
    return x


@pytest.fixture(scope="module")
def ellipsoid() -> TriangulatedBody:
    return TriangulatedBody.ellipsoid(0.16, 0.12, 0.30, 10)


@pytest.fixture(scope="module")
def cylinder() -> TriangulatedBody:
    return TriangulatedBody.cylinder(0.15, 0.4, 40, 8)


# ---------------------------------------------------------------------- construction


def test_cylinder_is_a_closed_prism_with_exact_volume_and_area() -> None:
    r, h, n = 0.15, 0.4, 48
    body = TriangulatedBody.cylinder(r, h, n, 10)
    assert isinstance(body, Body)
    assert body.is_watertight() and body.is_oriented()
    # a prism over the inscribed regular n-gon
    poly = 0.5 * n * r * r * math.sin(2 * math.pi / n)
    assert body.volume() == pytest.approx(poly * h, rel=1e-12)
    side = n * 2 * r * math.sin(math.pi / n) * h
    assert body.area() == pytest.approx(side + 2 * poly, rel=1e-12)
    assert body.n_triangles == 2 * n * 10 + 2 * n


def test_ellipsoid_volume_converges_to_the_exact_value() -> None:
    exact = 4.0 / 3.0 * math.pi * 0.16 * 0.12 * 0.30
    errs = [abs(TriangulatedBody.ellipsoid(0.16, 0.12, 0.30, k).volume() - exact) / exact for k in (4, 8, 16)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 5e-3
    # second order in the edge length: halving it divides the error by ~4
    assert errs[1] / errs[2] == pytest.approx(4.0, rel=0.15)


def test_open_cylinder_is_not_watertight() -> None:
    tube = TriangulatedBody.cylinder(0.1, 0.2, 12, 3, capped=False)
    assert not tube.is_watertight()
    assert not tube.is_oriented()


def test_validation_names_the_offending_triangle_or_edge(cylinder: TriangulatedBody) -> None:
    v, t = cylinder.vertices.copy(), cylinder.triangles.copy()
    bad = v.copy()
    bad[3, 1] = np.nan
    with pytest.raises(InvalidInputError, match="vertices"):
        TriangulatedBody(bad, t)
    big = t.copy()
    big[7, 2] = len(v)
    with pytest.raises(InvalidInputError, match="triangle 7"):
        TriangulatedBody(v, big)
    with pytest.raises(InvalidInputError, match="integer"):
        TriangulatedBody(v, t + 0.5)
    deg = t.copy()
    deg[4] = [deg[4, 0], deg[4, 0], deg[4, 1]]
    with pytest.raises(InvalidInputError, match=r"triangle 4 .* degenerate|degenerate.*triangle 4"):
        TriangulatedBody(v, deg)
    with pytest.raises(InvalidInputError, match=r"open surface.*edge"):
        TriangulatedBody(v, t[:-1])
    with pytest.raises(InvalidInputError, match="non-manifold edge"):
        TriangulatedBody(v, np.vstack([t, t[:1]]))
    flipped = t.copy()
    flipped[5] = flipped[5, ::-1]
    with pytest.raises(InvalidInputError, match=r"triangles 5 and \d+ .*edge \(\d+, \d+\).*oriented\(\)"):
        TriangulatedBody(v, flipped)
    with pytest.raises(InvalidInputError, match=r"outward normals.*signed volume"):
        TriangulatedBody(v, t[:, ::-1])


def test_oriented_repairs_flips_and_inward_normals(cylinder: TriangulatedBody) -> None:
    t = cylinder.triangles.copy()
    rng = np.random.default_rng(0)
    flip = rng.random(len(t)) < 0.3
    t[flip] = t[flip][:, ::-1]
    messy = TriangulatedBody(cylinder.vertices, t, check=False)
    assert not messy.is_oriented()
    fixed = messy.oriented()
    assert fixed.is_oriented()
    assert fixed.volume() == pytest.approx(cylinder.volume(), rel=1e-12)
    inward = TriangulatedBody(cylinder.vertices, cylinder.triangles[:, ::-1], check=False).oriented()
    np.testing.assert_array_equal(inward.triangles, cylinder.triangles)


def test_vertex_normals_of_a_sphere_are_radial() -> None:
    s = TriangulatedBody.ellipsoid(0.1, 0.1, 0.1, 8)
    radial = s.vertices / np.linalg.norm(s.vertices, axis=1)[:, None]
    ang = np.degrees(np.arccos(np.clip(np.sum(s.vertex_normals * radial, axis=1), -1, 1)))
    assert ang.max() < 0.5  # the icosphere is not perfectly symmetric at its 12 valence-5 vertices


def test_crease_keeps_cylinder_side_normals_radial(cylinder: TriangulatedBody) -> None:
    side = np.abs(cylinder.face_normals[:, 2]) < 0.5
    cn = cylinder.corner_normals[side]
    corners = cylinder.vertices[cylinder.triangles[side]]
    radial = corners.copy()
    radial[..., 2] = 0.0
    radial /= np.linalg.norm(radial, axis=2)[..., None]
    np.testing.assert_allclose(cn, radial, atol=1e-12)


# ---------------------------------------------------------------------- exact closest points


def test_point_triangle_kernels_agree_with_the_textbook_distance_in_all_regions() -> None:
    rng = np.random.default_rng(2)
    n = 20000
    a, b, c = (rng.normal(size=(n, 3)) for _ in range(3))
    x = (a + b + c) / 3 + 2.0 * rng.normal(size=(n, 3))
    ab, ac = b - a, c - a
    aa, bc, cc = (np.einsum("ij,ij->i", p, q) for p, q in ((ab, ab), (ab, ac), (ac, ac)))
    det = aa * cc - bc * bc
    pre = np.vstack([a.T, ab.T, ac.T, aa, bc, cc, cc / det, -bc / det, aa / det])
    ref = _reference_d2(x, a, b, c)
    d2, v, w = point_triangle(x.T.copy(), pre)
    np.testing.assert_allclose(d2, ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(_dist2(x.T.copy(), pre), ref, rtol=1e-9, atol=1e-12)
    # the returned parameters give a point of the triangle at that distance
    assert np.all((v >= -1e-12) & (w >= -1e-12) & (v + w <= 1 + 1e-12))
    p = a + v[:, None] * ab + w[:, None] * ac
    np.testing.assert_allclose(np.sum((x - p) ** 2, axis=1), ref, rtol=1e-9, atol=1e-12)
    # all seven Voronoi regions were exercised
    on_a = (v < 1e-12) & (w < 1e-12)
    on_b = v > 1 - 1e-12
    on_c = w > 1 - 1e-12
    on_ab = (w < 1e-12) & ~on_a & ~on_b
    on_ac = (v < 1e-12) & ~on_a & ~on_c
    on_bc = (np.abs(v + w - 1) < 1e-12) & ~on_b & ~on_c
    interior = (v > 1e-12) & (w > 1e-12) & (v + w < 1 - 1e-12)
    for region in (on_a, on_b, on_c, on_ab, on_ac, on_bc, interior):
        assert region.sum() > 50


@pytest.mark.parametrize("kind", ["ellipsoid", "cylinder", "graded"])
def test_closest_point_is_exact_against_brute_force(
    kind: str, ellipsoid: TriangulatedBody, cylinder: TriangulatedBody
) -> None:
    rng = np.random.default_rng(7)
    if kind == "ellipsoid":
        body = ellipsoid
    elif kind == "cylinder":  # cap fans: huge triangles of valence 40 at the centres
        body = cylinder
    else:  # strongly graded: one pole squeezed, random jitter
        base = TriangulatedBody.ellipsoid(0.15, 0.15, 0.15, 10)
        v = base.vertices.copy()
        v[:, 2] = np.where(v[:, 2] > 0, v[:, 2] * 3.0, v[:, 2] * 0.4)
        v += 0.002 * rng.normal(size=v.shape)
        body = TriangulatedBody(v, base.triangles)
    x = _probe_points(body, 400, rng)
    hit = body.closest_facets(x)
    exact = _brute(body, x)
    tol = 1e-12 * body.scale
    np.testing.assert_allclose(hit.distance, exact, rtol=0, atol=tol)
    # the returned face and barycentric coordinates reproduce that point
    pts = np.einsum("ni,nik->nk", hit.barycentric, body.vertices[body.triangles[hit.face]])
    np.testing.assert_allclose(pts, hit.point, atol=tol)
    # warm starts, good and absurd, give the same distances
    np.testing.assert_allclose(body.closest_facets(x, hint=hit.face).distance, exact, rtol=0, atol=tol)
    junk = rng.integers(0, body.n_triangles, len(x))
    np.testing.assert_allclose(body.closest_facets(x, hint=junk).distance, exact, rtol=0, atol=tol)


def _offset_points(body: TriangulatedBody, n: int, band: float, rng: np.random.Generator) -> np.ndarray:
    """Points on random facets moved along the facet normal by up to ±band [m], plus jitter."""
    face = rng.integers(0, body.n_triangles, n)
    bary = rng.dirichlet([1.0, 1.0, 1.0], n)
    base = np.einsum("ni,nik->nk", bary, body.vertices[body.triangles[face]])
    off = body.face_normals[face] * rng.uniform(-band, band, n)[:, None]
    return np.asarray(base + off + 0.2 * band * rng.normal(size=(n, 3)))


@pytest.mark.parametrize("kind", ["peanut", "thin_disc", "jitter", "twins"])
def test_local_certificate_is_exact_and_used(kind: str) -> None:
    """Warm-started queries (walk + face ring + cached clearance) equal brute force on hard shapes."""
    rng = np.random.default_rng(11)
    base = TriangulatedBody.ellipsoid(0.16, 0.13, 0.30, 12)
    if kind == "peanut":  # a waist pinched by 45 %: concave outside
        v = base.vertices.copy()
        v[:, :2] *= (1.0 - 0.45 * np.exp(-((v[:, 2] / 0.06) ** 2)))[:, None]
        body = base.with_vertices(v)
    elif kind == "thin_disc":  # 2.4 cm thick: the far side is within the band
        body = TriangulatedBody.ellipsoid(0.2, 0.2, 0.012, 12)
    elif kind == "jitter":  # anisotropic, irregular triangles
        body = TriangulatedBody(base.vertices + 0.004 * rng.normal(size=base.vertices.shape), base.triangles)
    else:  # two spheres 6 mm apart
        a = TriangulatedBody.ellipsoid(0.1, 0.1, 0.1, 8)
        b = TriangulatedBody.ellipsoid(0.1, 0.1, 0.1, 6, center=(0.206, 0.0, 0.0))
        body = TriangulatedBody(
            np.vstack([a.vertices, b.vertices]), np.vstack([a.triangles, b.triangles + a.n_vertices])
        )
    tol = 1e-12 * body.scale
    for band in (0.02, 0.003):
        x = _offset_points(body, 300, band, rng)
        exact = _brute(body, x)
        first = body.closest_facets(x)
        np.testing.assert_allclose(first.distance, exact, rtol=0, atol=tol)
        for _ in range(2):  # Newton-like: the points move a little, the hint is the previous answer
            x = x + 5e-4 * rng.normal(size=x.shape)
            hit = body.closest_facets(x, hint=first.face)
            np.testing.assert_allclose(hit.distance, _brute(body, x), rtol=0, atol=tol)
            first = hit
        # cold queries use the clearances cached by the hinted calls
        np.testing.assert_allclose(body.closest_facets(x).distance, _brute(body, x), rtol=0, atol=tol)
    idx = body._index()
    loc = idx.local()
    assert loc.n_cached > 0
    if kind in ("peanut", "twins"):  # the fast path carries most points
        from supportfem.query._closest import _Best

        xt = np.ascontiguousarray(x.T)
        left = idx._hint_search(_Best(len(x)), xt, first.face, budget=10**6)
        assert len(left) < 0.3 * len(x)


def test_clearance_certifies_the_face_ring() -> None:
    """Points in the prism of a face within its clearance are closest to that face's ring."""
    rng = np.random.default_rng(12)
    base = TriangulatedBody.ellipsoid(0.16, 0.13, 0.30, 10)
    v = base.vertices.copy()
    v[:, :2] *= (1.0 - 0.4 * np.exp(-((v[:, 2] / 0.07) ** 2)))[:, None]
    body = base.with_vertices(v)
    idx = body._index()
    loc = idx.local()
    face = rng.integers(0, body.n_triangles, 400)
    side = rng.integers(0, 2, 400)
    r = loc.clearance(face, side, np.ones(400, dtype=bool), np.full(400, np.inf), budget=10**6)
    assert np.all(np.isfinite(r)) and np.all(r >= 0.0) and np.median(r) > 0.0
    bary = rng.dirichlet([1.0, 1.0, 1.0], 400)
    foot = np.einsum("ni,nik->nk", bary, body.vertices[body.triangles[face]])
    height = r * rng.uniform(0.0, 1.0, 400) * (1.0 - 2.0 * side)
    x = foot + height[:, None] * body.face_normals[face]
    exact = _brute(body, x)
    ring = loc.rings[face]
    pre = idx.pre
    best = np.full(len(x), np.inf)
    for j in range(ring.shape[1]):
        d2, _, _ = point_triangle(np.ascontiguousarray(x.T), np.take(pre, ring[:, j], axis=1))
        best = np.minimum(best, d2)
    np.testing.assert_allclose(np.sqrt(best), exact, rtol=0, atol=1e-12 * body.scale)


def test_closest_point_between_two_nearby_bodies() -> None:
    """Points in a 5 mm slit between two spheres: the nearest vertex is often on the wrong one."""
    a = TriangulatedBody.ellipsoid(0.1, 0.1, 0.1, 8)
    b = TriangulatedBody.ellipsoid(0.1, 0.1, 0.1, 5, center=(0.205, 0.0, 0.0))
    body = TriangulatedBody(np.vstack([a.vertices, b.vertices]), np.vstack([a.triangles, b.triangles + a.n_vertices]))
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.uniform(0.095, 0.11, 300), rng.uniform(-0.03, 0.03, 300), rng.uniform(-0.03, 0.03, 300)])
    hit = body.closest_facets(x)
    np.testing.assert_allclose(hit.distance, _brute(body, x), rtol=0, atol=1e-12)


def test_points_on_vertices_and_edges_have_zero_distance(ellipsoid: TriangulatedBody) -> None:
    t = ellipsoid.triangles[:50]
    v = ellipsoid.vertices
    x = np.vstack([v[t[:, 0]], 0.3 * v[t[:, 1]] + 0.7 * v[t[:, 2]]])
    hit = ellipsoid.closest_facets(x)
    np.testing.assert_allclose(hit.distance, 0.0, atol=1e-15)


def test_query_validates_its_arguments(ellipsoid: TriangulatedBody) -> None:
    with pytest.raises(InvalidInputError, match="points"):
        ellipsoid.query(np.zeros((3, 2)))
    with pytest.raises(InvalidInputError, match="hint"):
        ellipsoid.query(np.zeros((2, 3)), hint=[0, ellipsoid.n_triangles])
    with pytest.raises(InvalidInputError, match="hint"):
        ellipsoid.query(np.zeros((2, 3)), hint=[0])
    empty = ellipsoid.query(np.zeros((0, 3)))
    assert empty.gap.shape == (0,) and empty.normal.shape == (0, 3)


# ---------------------------------------------------------------------- smoothed geometry


def _on_cylinder(radius: float, n: int, rng: np.random.Generator, z: tuple[float, float]) -> tuple[np.ndarray, ...]:
    th = rng.uniform(0, 2 * np.pi, n)
    er = np.column_stack([np.cos(th), np.sin(th), np.zeros(n)])
    et = np.column_stack([-np.sin(th), np.cos(th), np.zeros(n)])
    x = radius * er
    x[:, 2] = rng.uniform(*z, n)
    return x, er, et


def test_phong_gap_reproduces_the_true_cylinder_radius() -> None:
    """R = 0.15 m, facets ~8 mm: the flat facets are off by up to the sag R(1 − cos φ/2)."""
    r, n_around = 0.15, 118
    phi = 2 * np.pi / n_around
    assert 2 * r * math.sin(phi / 2) == pytest.approx(0.008, rel=0.01)
    body = TriangulatedBody.cylinder(r, 0.3, n_around, 38)
    rng = np.random.default_rng(0)
    x, er, _ = _on_cylinder(r, 5000, rng, (0.05, 0.25))
    sag = r * (1 - math.cos(phi / 2))
    flat = body.closest_facets(x).distance
    assert flat.max() == pytest.approx(sag, rel=0.01)  # the flat facets miss the circle by the sag
    for offset in (0.0, 0.01, -0.01):
        q = body.query(x + offset * er)
        err = np.abs(q.gap - offset).max()
        # α = 1/2 makes the patch exact to 4th order in the facet half-angle: |err| ≤ R (φ/2)⁴
        assert err <= r * (phi / 2) ** 4
        assert sag / err > 100.0
    # the literal Phong patch (α = 1) overshoots by the same sag the flat facets undershoot
    full = TriangulatedBody.cylinder(r, 0.3, n_around, 38, phong_factor=1.0).query(x)
    assert np.abs(full.gap).max() == pytest.approx(sag, rel=0.02)


def test_cylinder_normal_and_hessian_approach_the_exact_ones() -> None:
    r = 0.15
    body = TriangulatedBody.cylinder(r, 0.3, 118, 38)
    rng = np.random.default_rng(1)
    x, er, et = _on_cylinder(r, 3000, rng, (0.05, 0.25))
    for offset in (0.0, 0.02, -0.02):
        q = body.query(x + offset * er)
        ang = np.degrees(np.arccos(np.clip(np.sum(q.normal * er, axis=1), -1, 1)))
        assert ang.max() < 0.01  # interpolated radial normals: error O((φ/2)³)
        exact = et[:, :, None] * et[:, None, :] / (r + offset)
        assert q.hessian is not None
        # discrete shape operator 1/(R cos(φ/2))-like: relative error O((φ/2)²) ≈ 7e-4
        assert np.abs(q.hessian - exact).max() * (r + offset) < 2e-3
        np.testing.assert_allclose(q.closest + q.gap[:, None] * q.normal, x + offset * er, atol=1e-15)


def test_sphere_gap_normal_and_curvature() -> None:
    r = 0.15
    body = TriangulatedBody.ellipsoid(r, r, r, 16)  # edges ~11 mm
    rng = np.random.default_rng(2)
    d = rng.normal(size=(4000, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    flat_err = np.abs(body.closest_facets(d * r).distance).max()
    for g in (0.0, 0.02, -0.02):
        q = body.query(d * (r + g))
        assert np.abs(q.gap - g).max() < flat_err / 50.0
        assert np.degrees(np.arccos(np.clip(np.sum(q.normal * d, axis=1), -1, 1))).max() < 0.15
        proj = np.eye(3) - d[:, :, None] * d[:, None, :]
        assert q.hessian is not None
        # icosphere facets are irregular (valence 5/6): a few per cent in the shape operator
        assert np.abs(q.hessian - proj / (r + g)).max() * (r + g) < 0.03
    inside = body.query(0.5 * d[:10] * r)
    assert np.all(inside.gap < 0)


def _fd_geometry(body: TriangulatedBody, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angle [rad] between ∇gap (central differences) and the normal, and ∇n vs H, at n points."""
    rng = np.random.default_rng(5)
    f = rng.integers(0, body.n_triangles, n)
    b = rng.dirichlet([4, 4, 4], n)
    x = np.einsum("ni,nik->nk", b, body.vertices[body.triangles[f]]) + 0.004 * body.face_normals[f]
    q = body.query(x)
    h = 1e-6
    grad = np.zeros_like(x)
    dn = np.zeros((n, 3, 3))
    ok = np.ones(n, dtype=bool)
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        qp, qm = body.query(x + e, hint=q.face), body.query(x - e, hint=q.face)
        ok &= (qp.face == q.face) & (qm.face == q.face)
        grad[:, k] = (qp.gap - qm.gap) / (2 * h)
        dn[:, :, k] = (qp.normal - qm.normal) / (2 * h)
    cos = np.sum(grad * q.normal, axis=1) / np.linalg.norm(grad, axis=1)
    proj = np.eye(3) - q.normal[:, :, None] * q.normal[:, None, :]
    sym = 0.5 * (dn + np.transpose(dn, (0, 2, 1)))
    assert q.hessian is not None
    herr = np.abs(np.einsum("nij,njk,nkl->nil", proj, sym, proj) - q.hessian)
    return np.arccos(np.clip(cos[ok], -1, 1)), herr[ok], np.abs(q.hessian[ok])


def test_gap_gradient_is_the_normal_and_normal_gradient_is_the_hessian() -> None:
    """Finite differences of the smoothed geometry at points 4 mm off the surface.

    ∇g differs from the interpolated normal by the angle between the Phong patch's own normal
    and the interpolated one: second order in the facet angle φ = L·κ_max.
    """
    kappa_max = 0.30 / 0.12**2  # ellipsoid (0.16, 0.12, 0.30): largest curvature c/b²
    worst = []
    for n in (10, 20):
        body = TriangulatedBody.ellipsoid(0.16, 0.12, 0.30, n)
        e = body.topology.edges
        edge = np.linalg.norm(body.vertices[e[:, 0]] - body.vertices[e[:, 1]], axis=1).max()
        ang, herr, hess = _fd_geometry(body, 200)
        assert len(ang) > 150
        assert ang.max() < 0.05 * (edge * kappa_max) ** 2
        worst.append(ang.max())
        # the returned Hessian is the symmetrised ∂n/∂x of the exact foot (measured 3.3e-10 of its
        # largest entry: the central differences' own error, h = 1e-6 m; 2e-3 with the shape-operator
        # estimate W (I + g W)⁻¹ of 0.2)
        assert herr.max() < 1e-8 * hess.max()
    assert worst[0] / worst[1] == pytest.approx(4.0, rel=0.25)  # second order


def test_vertex_field_interpolation_is_exact_for_linear_fields(ellipsoid: TriangulatedBody) -> None:
    rng = np.random.default_rng(4)
    x = _probe_points(ellipsoid, 200, rng)
    c = np.array([0.3, -1.2, 2.0])
    field = ellipsoid.vertices @ c
    hit = ellipsoid.closest_facets(x)
    np.testing.assert_allclose(ellipsoid.vertex_field_at(hit, field), hit.point @ c, atol=1e-14)
    q = ellipsoid.query(x)
    flat_foot = np.einsum("ni,nik->nk", q.barycentric, ellipsoid.vertices[ellipsoid.triangles[q.face]])
    two = np.column_stack([field, 2 * field])
    np.testing.assert_allclose(ellipsoid.vertex_field_at(q, two), np.column_stack([flat_foot @ c, 2 * flat_foot @ c]))
    assert ellipsoid.tissue_thickness_at(q) is None
    with pytest.raises(InvalidInputError, match="values"):
        ellipsoid.vertex_field_at(q, field[:-1])


def test_tissue_thickness_and_landmarks_follow_a_posture() -> None:
    base = TriangulatedBody.ellipsoid(0.16, 0.12, 0.3, 6)
    thick = 0.01 + 0.02 * (base.vertices[:, 2] > 0)
    tip = base.vertices[np.argmax(base.vertices[:, 1])]
    body = TriangulatedBody(
        base.vertices, base.triangles, tissue_thickness=thick, landmarks={"navel": tip}, regions={"top": [0, 1]}
    )
    q = body.query(np.array([[0.0, 0.0, 0.5], [0.0, 0.0, -0.5]]))
    tt = body.tissue_thickness_at(q)
    assert tt is not None
    np.testing.assert_allclose(tt, [0.03, 0.01])
    moved = body.with_vertices(body.vertices * [1.0, 1.5, 1.0])
    np.testing.assert_allclose(moved.landmarks["navel"], tip * [1.0, 1.5, 1.0], atol=1e-12)
    np.testing.assert_array_equal(moved.regions["top"], [0, 1])
    assert moved.tissue_thickness is not None
    with pytest.raises(InvalidInputError, match="new_vertices"):
        body.with_vertices(body.vertices[:-1])
    with pytest.raises(InvalidInputError, match="tissue_thickness"):
        TriangulatedBody(base.vertices, base.triangles, tissue_thickness=-thick)



def test_translated_is_deprecated_and_equals_with_vertices() -> None:
    base = TriangulatedBody.ellipsoid(0.16, 0.12, 0.3, 4)
    tip = base.vertices[np.argmax(base.vertices[:, 1])]
    body = TriangulatedBody(base.vertices, base.triangles, landmarks={"navel": tip})
    shift = np.array([0.01, -0.02, 0.3])
    with pytest.deprecated_call(match="with_vertices"):
        moved = body.translated(shift)
    same = body.with_vertices(body.vertices + shift)
    np.testing.assert_array_equal(moved.vertices, same.vertices)
    # the landmark is carried exactly by the translation, to round-off by with_vertices
    np.testing.assert_allclose(moved.landmarks["navel"], tip + shift, rtol=0.0, atol=1e-15)
    np.testing.assert_allclose(same.landmarks["navel"], tip + shift, rtol=0.0, atol=1e-12)

# ---------------------------------------------------------------------- sections


def test_cylinder_cross_section_starts_at_the_back_and_runs_counter_clockwise() -> None:
    r, n = 0.15, 64
    body = TriangulatedBody.cylinder(r, 0.4, n, 8)
    sec = body.cross_section(0.17, 200)
    assert sec.shape == (200, 2)
    np.testing.assert_allclose(sec[0], [0.0, -r], atol=1e-12)  # the back, −y
    ang = np.unwrap(np.arctan2(sec[:, 1], sec[:, 0]))
    assert np.all(np.diff(ang) > 0)  # counter-clockwise seen from +z
    # equal arclength along the n-gon (chords cut corners by at most the step)
    step = np.linalg.norm(np.diff(np.vstack([sec, sec[:1]]), axis=0), axis=1)
    perimeter = n * 2 * r * math.sin(math.pi / n)
    assert step.max() == pytest.approx(perimeter / 200, rel=1e-9)
    # every point lies on the polygon: between the inscribed radius and R
    rad = np.hypot(sec[:, 0], sec[:, 1])
    assert rad.min() >= r * math.cos(math.pi / n) - 1e-12 and rad.max() <= r + 1e-12


def test_ellipsoid_cross_section_is_the_ellipse() -> None:
    a, b, c, z = 0.16, 0.12, 0.3, 0.1
    body = TriangulatedBody.ellipsoid(a, b, c, 24)
    sec = body.cross_section(z, 256)
    s = math.sqrt(1 - (z / c) ** 2)
    resid = (sec[:, 0] / (a * s)) ** 2 + (sec[:, 1] / (b * s)) ** 2 - 1.0
    assert np.abs(resid).max() < 5e-3  # flat facets: chords inside the ellipse
    assert sec[0, 0] == pytest.approx(0.0, abs=1e-9) and sec[0, 1] < 0
    assert sec[64, 0] > 0  # a quarter turn later: +x
    with pytest.raises(InvalidInputError, match="height"):
        body.cross_section(0.5)


# ---------------------------------------------------------------------- self-intersections


def test_self_intersections() -> None:
    clean = TriangulatedBody.ellipsoid(0.16, 0.12, 0.3, 12)
    assert clean.self_intersections() == 0
    assert TriangulatedBody.cylinder(0.15, 0.4, 40, 8).self_intersections() == 0
    a = TriangulatedBody.ellipsoid(0.1, 0.1, 0.1, 8)
    b = TriangulatedBody.ellipsoid(0.1, 0.1, 0.1, 8, center=(0.15, 0.0, 0.0))
    both = TriangulatedBody(np.vstack([a.vertices, b.vertices]), np.vstack([a.triangles, b.triangles + a.n_vertices]))
    total = both.self_intersections()
    # the two spheres meet along a circle of radius sqrt(0.1² − 0.075²) ≈ 6.6 cm: tens of pairs
    assert 40 < total < 1000
    assert both.self_intersections(region_vertices=np.arange(a.n_vertices)) == total
    far = np.flatnonzero(both.vertices[:, 0] < 0.0)
    assert both.self_intersections(region_vertices=far) == 0
    # a posture that pushes the front through the back
    v = clean.vertices.copy()
    front = (v[:, 1] > 0) & (np.abs(v[:, 2]) < 0.1)
    v[front, 1] -= 0.3 * np.cos(v[front, 2] / 0.1 * np.pi / 2) ** 2
    assert clean.with_vertices(v, check=False).self_intersections() > 0


def test_normal_is_continuous_across_a_convex_edge_for_points_inside() -> None:
    """A point inside the body near a convex edge: the flat closest point jumps between the two
    faces at the bisector, the smoothed foot does not (it solves ``x = S(b) + g n(b)`` exactly).

    The torso's front midline is such an edge (the belt indents the tissue by ~1.4 mm there): with
    two fixed-point updates of the foot, ``n_x`` jumped by 5.5e-5 across it and Newton stalled.
    """
    body = TriangulatedBody.cylinder(0.15, 0.3, 24, 12)
    # a vertex column of the 24-gon at angle 0 is a convex edge; go 1.5 mm inside, on its bisector
    col = np.flatnonzero(np.isclose(body.vertices[:, 1], 0.0) & (body.vertices[:, 0] > 0.1))
    v = body.vertices[col[np.argsort(body.vertices[col, 2])]]
    mid = 0.5 * (v[len(v) // 2] + v[len(v) // 2 + 1])
    x = mid - np.array([0.0015, 0.0, 0.0])
    offsets = np.array([-1e-9, 0.0, 1e-9])
    q = body.query(x[None, :] + offsets[:, None] * np.array([0.0, 1.0, 0.0]))
    assert len(set(q.face.tolist())) >= 2  # the flat search does switch faces here
    # normal and gap are continuous (and mirror-symmetric) across the bisector
    assert np.max(np.abs(q.normal[0, 1] + q.normal[2, 1])) < 1e-12
    assert abs(q.normal[1, 1]) < 1e-12
    # the gap is continuous, mirror-symmetric, and varies only at the rate |∇g − n| (the Phong
    # patches meet at the edge with a crease of second order in the facet angle: 2.2e-3 here)
    assert abs(q.gap[0] - q.gap[2]) < 1e-18
    assert abs(q.gap[0] - q.gap[1]) < 3e-3 * 1e-9


def test_smoothed_query_does_not_depend_on_which_face_of_an_edge_the_search_returns(
    ellipsoid: TriangulatedBody,
) -> None:
    """A point whose flat closest point is on an edge is equally close to both faces; which one
    the search returns depends on its start (the hint). The smoothed gap and normal must not: the
    foot is taken on the patch that holds it. (Before, the foot on the other face's extrapolated
    patch moved the gap by up to 1.8e-5 m on the torso, and the contact force of a belt node at a
    fixed position changed from one evaluation to the next.)"""
    rng = np.random.default_rng(7)
    body = ellipsoid
    topo = body.topology
    f = rng.integers(0, body.n_triangles, 4000)
    k = rng.integers(0, 3, len(f))
    g = topo.neighbors[f, k]
    tri = body.triangles[f]
    a = body.vertices[tri[np.arange(len(f)), (k + 1) % 3]]
    c = body.vertices[tri[np.arange(len(f)), (k + 2) % 3]]
    bis = body.face_normals[f] + body.face_normals[g]
    bis /= np.linalg.norm(bis, axis=1)[:, None]
    # on the bisector of the edge, from 2 mm inside (an indented belt node) to 2 mm outside
    x = a + rng.uniform(0.1, 0.9, (len(f), 1)) * (c - a) + bis * rng.uniform(-2e-3, 2e-3, (len(f), 1))
    q_f, q_g, q_cold = body.query(x, hint=f), body.query(x, hint=g), body.query(x)
    flat_f, flat_g = body.closest_facets(x, hint=f), body.closest_facets(x, hint=g)
    assert np.count_nonzero(flat_f.face != flat_g.face) > 100  # the ties are there
    for q in (q_g, q_cold):
        # round-off of the foot's Newton solve (|F| ≤ 1e-14 of the face size)
        assert np.max(np.abs(q.gap - q_f.gap)) < 1e-14
        assert np.max(np.abs(q.normal - q_f.normal)) < 1e-12
        assert np.max(np.abs(q.closest - q_f.closest)) < 1e-14
