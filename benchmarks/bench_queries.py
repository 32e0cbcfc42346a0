"""Closest-point query speed and exactness on a ~100k-triangle closed body.

Builds a fine ellipsoid (convex, torso-sized: semi-axes 0.16 × 0.13 × 0.30 m, 100 820
triangles) and a non-convex "peanut" made from it (a waist pinched by 30 %), places query
points uniformly on random facets (sorted by facet, i.e. spatially coherent like the nodes of
a belt mesh) and offsets them along the facet normal by up to ±2 cm (the brief's band) or
±2 mm (a contact band). Prints the median time of several calls of

* ``closest_facets``: the exact flat closest point only,
* ``query``: the full smoothed answer (Phong gap, interpolated normal, Hessian),

each without and with the warm start ``hint=faces of the previous call``, the largest
distance error against brute force (every triangle) on a subset of the points (cold and
hinted), and the first cold and first hinted ``closest_facets`` call on a fresh index of the
same mesh (the local certificate caches per-face clearances lazily, a bounded number per call,
so the first calls of a sequence cost more; see :mod:`supportfem.query._certify`). The
medians are taken after warm-up hinted calls that fill the cache (their count and time are
printed), i.e. they are the per-iteration cost of a Newton sequence once started.

Run: ``python benchmarks/bench_queries.py [--points 50000] [--repeat 5] [--check 200]``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from supportfem.bodies.triangulated import TriangulatedBody
from supportfem.query._closest import point_triangle


def _median_ms(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def _brute_distance(body: TriangulatedBody, x: np.ndarray) -> np.ndarray:
    pre = body._index().pre
    out = np.empty(len(x))
    for i, xi in enumerate(x):
        d2, _, _ = point_triangle(np.repeat(xi[:, None], body.n_triangles, axis=1), pre)
        out[i] = np.sqrt(d2.min())
    return out


def _points(body: TriangulatedBody, n: int, band: float, rng: np.random.Generator) -> np.ndarray:
    face = np.sort(rng.integers(0, body.n_triangles, n))
    bary = rng.dirichlet([1.0, 1.0, 1.0], n)
    base = np.einsum("ni,nik->nk", bary, body.vertices[body.triangles[face]])
    return np.asarray(base + body.face_normals[face] * rng.uniform(-band, band, n)[:, None])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", type=int, default=50_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--check", type=int, default=200, help="points checked against brute force")
    args = parser.parse_args()
    rng = np.random.default_rng(0)

    convex = TriangulatedBody.ellipsoid(0.16, 0.13, 0.30, 71, name="ellipsoid")
    v = convex.vertices.copy()
    pinch = 1.0 - 0.3 * np.exp(-((v[:, 2] / 0.08) ** 2))
    v[:, :2] *= pinch[:, None]
    peanut = convex.with_vertices(v)
    peanut.name = "peanut"

    print(f"{'body':10s} {'triangles':>9s} {'build [s]':>9s}  (index + hull + rings + grid + normals, once per body)")
    for body in (convex, peanut):
        t0 = time.perf_counter()
        body._index()
        body._index().hull_facets()
        body._index().local()
        body._index().grid()
        body._coordinate_major()
        print(f"{body.name:10s} {body.n_triangles:9d} {time.perf_counter() - t0:9.2f}")
    print()
    head = (
        f"{'body':10s} {'band':>6s} {'points':>7s} | {'facets':>8s} {'facets+hint':>11s} | "
        f"{'query':>8s} {'query+hint':>10s} | {'max err vs brute [m]':>20s} | {'1st cold':>8s} {'1st hint':>8s} "
        f"{'warm-up':>12s}"
    )
    print(head)
    print("-" * len(head))
    for body in (convex, peanut):
        for band in (0.02, 0.002):
            x = _points(body, args.points, band, rng)
            hint = body.closest_facets(x).face
            # warm-up: hinted calls until the clearance cache stops growing (cost reported below)
            t0 = time.perf_counter()
            warm, cached = 0, -1
            while warm < 12 and body._index().local().n_cached != cached:
                cached = body._index().local().n_cached
                body.closest_facets(x, hint=hint)
                warm += 1
            t_warm = time.perf_counter() - t0
            t_f, t_fh, t_q, t_qh = (
                _median_ms(lambda b=body, x=x, kw=kw, fn=fn: getattr(b, fn)(x, **kw), args.repeat)
                for fn in ("closest_facets", "query")
                for kw in ({}, {"hint": hint})
            )
            sub = rng.choice(len(x), size=min(args.check, len(x)), replace=False)
            exact = _brute_distance(body, x[sub])
            err = max(
                float(np.abs(body.closest_facets(x[sub], hint=hint[sub]).distance - exact).max()),
                float(np.abs(body.closest_facets(x[sub]).distance - exact).max()),
            )
            fresh = TriangulatedBody(body.vertices, body.triangles, check=False)
            fresh._index()
            t0 = time.perf_counter()
            first_hint = fresh.closest_facets(x).face
            t1 = time.perf_counter()
            fresh.closest_facets(x, hint=first_hint)
            t2 = time.perf_counter()
            print(
                f"{body.name:10s} {band * 100:5.1f}cm {len(x):7d} | {t_f:6.1f}ms {t_fh:9.1f}ms | "
                f"{t_q:6.1f}ms {t_qh:8.1f}ms | {err:20.2e} | {1e3 * (t1 - t0):6.0f}ms {1e3 * (t2 - t1):6.0f}ms "
                f"{warm:2d} / {t_warm:5.2f}s"
            )
    print()
    print("times: median of", args.repeat, "calls; 'hint' = faces of the previous call for the same points;")
    print("'1st': the first cold, then the first hinted call on a fresh index (clearance cache empty);")
    print("'warm-up': hinted calls (and their total time) until the cache stopped growing, before the medians.")


if __name__ == "__main__":
    main()
