"""Support-force transfer trajectories: field lines of the major membrane tension on a worn belt.

On each taut triangle the Cauchy tension ``σ = F S Fᵀ / J`` has a major principal direction ``n``
on the body. Writing ``n = F a`` with ``a`` a direction on the flat pattern, ``σ n = t n`` is
``(S C / J) a = t a``: ``a`` is the major right eigenvector of ``S C`` (``S = 2 ∂W/∂C``,
``C = FᵀF``), computed here from the fabric's law at the worn state. The trajectories are the
curves on the pattern tangent to ``a`` everywhere — mapped onto the body they are tangent to
the major tension — traced through a continuous field: the line tensors ``t a âᵀ`` (``â`` the
unit ``a``) averaged to the nodes by area, interpolated linearly, and their major eigenvector
followed with a midpoint (RK2) step. Along each line the major tension [N/m] is interpolated
from the nodes in the same way.

* :func:`major_tension_directions` — per-triangle unit directions on the pattern and the body;
* :func:`tension_trajectories` — the polylines (:class:`TensionTrajectory`) for your own plots;
* :func:`unwrapped_triangles`, :func:`zone_boundary_segments` — the closed loop's triangles
  with the seam unwrapped and the zone outlines, as drawn by :mod:`supportfem.plot`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._typing import FloatArray, IntArray
from ._validation import check_array, check_int, check_positive, fail
from .solver.result import WearingResult

__all__ = [
    "TensionTrajectory",
    "major_tension_directions",
    "tension_trajectories",
    "unwrapped_triangles",
    "zone_boundary_segments",
]


def unwrapped_triangles(pattern_coords: ArrayLike, triangles: ArrayLike) -> tuple[FloatArray, float]:
    """Corner coordinates (m, 3, 2) [m] of the pattern triangles with the seam unwrapped, and the loop length [m].

    The nodes of a closed loop's seam sit at ``u = 0``; a triangle straddling the seam gets
    ``u + L`` for those corners, so every triangle is a flat triangle in ``[u₀, u₀ + L]``.
    ``L`` is 0 for an open band (nothing is unwrapped).
    """
    uv = np.asarray(pattern_coords, dtype=float)
    tri = np.asarray(triangles, dtype=np.int64)
    u = uv[tri, 0].copy()
    cols = np.unique(np.round(uv[:, 0], 11))
    positive = cols[cols > cols[0]]
    loop = float(cols[-1] + (positive[0] - cols[0])) if positive.size else 0.0
    wrap = (u.max(axis=1) - u.min(axis=1)) > 0.5 * loop
    if not np.any(wrap):  # an open band
        return np.stack([u, uv[tri, 1]], axis=-1), 0.0
    u[wrap] = np.where(u[wrap] < 0.5 * loop, u[wrap] + loop, u[wrap])
    return np.stack([u, uv[tri, 1]], axis=-1), loop


def _edges(tri: IntArray) -> tuple[IntArray, IntArray]:
    """Unique undirected edges (e, 2) and, per edge, the two triangles sharing it (−1 on the boundary)."""
    m = len(tri)
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    owner = np.tile(np.arange(m), 3)
    key = np.sort(e, axis=1)
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    inv = inv.ravel()
    order = np.argsort(inv, kind="stable")
    counts = np.bincount(inv, minlength=len(uniq))
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    pair = np.full((len(uniq), 2), -1, dtype=np.int64)
    pair[:, 0] = owner[order[start]]
    two = counts > 1
    pair[two, 1] = owner[order[start[two] + 1]]
    return uniq.astype(np.int64), pair


def zone_boundary_segments(
    pattern_coords: ArrayLike, triangles: ArrayLike, zones: ArrayLike,
) -> tuple[FloatArray, FloatArray]:
    """Edges of the pattern outline and of the zone boundaries as (k, 2, 2) segments [m] (seam unwrapped).

    Returns ``(outline, boundaries)``: the edges on the pattern's border, and the interior
    edges between triangles of different zones.
    """
    tri = np.asarray(triangles, dtype=np.int64)
    z = np.asarray(zones)
    corners, _ = unwrapped_triangles(pattern_coords, tri)
    edges, pair = _edges(tri)
    # coordinates of each edge as seen from its first triangle (unwrapped consistently)
    local = np.empty((len(edges), 2, 2))
    t0 = pair[:, 0]
    for k in range(2):
        hit = tri[t0] == edges[:, k][:, None]  # (e, 3)
        local[:, k] = corners[t0, np.argmax(hit, axis=1)]
    border = pair[:, 1] < 0
    between = ~border & (z[pair[:, 0]] != z[np.maximum(pair[:, 1], 0)])
    return local[border], local[between]


def _law(fabric: Any) -> Any:
    law = getattr(fabric, "law", fabric)
    if not callable(getattr(law, "energy_derivatives", None)):
        raise fail("fabric", "a Fabric or a MembraneLaw (the fabric the belt was solved with)", type(fabric).__name__)
    return law


def major_tension_directions(result: WearingResult, fabric: Any) -> tuple[FloatArray, FloatArray]:
    """Unit major-tension directions of each triangle: (m, 2) on the pattern and (m, 3) on the body.

    Parameters
    ----------
    result
        The solved state.
    fabric
        The :class:`~supportfem.materials.fabric.Fabric` (or its membrane law) the belt was solved
        with; the direction of an orthotropic fabric's tension is not that of its stretch.

    Returns
    -------
    pattern_dirs, body_dirs
        ``a / |a|`` on the flat pattern and ``F a / |F a|`` on the worn belt; slack triangles (no
        tension) get the major stretch direction.
    """
    if not isinstance(result, WearingResult):
        raise fail("result", "a WearingResult", type(result).__name__)
    law = _law(fabric)
    corners, _ = unwrapped_triangles(result.pattern_coords, result.triangles)
    x = np.asarray(result.positions)[np.asarray(result.triangles)]  # (m, 3, 3)
    d_ref = np.stack([corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]], axis=2)  # (m, 2, 2)
    d_cur = np.stack([x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]], axis=2)  # (m, 3, 2)
    f = np.matmul(d_cur, np.linalg.inv(d_ref))  # (m, 3, 2)
    cm = np.matmul(f.transpose(0, 2, 1), f)
    c = np.stack([cm[:, 0, 0], cm[:, 1, 1], cm[:, 0, 1]], axis=1)
    _, dw, _ = law.energy_derivatives(c)
    s = np.empty_like(cm)
    s[:, 0, 0], s[:, 1, 1] = 2.0 * dw[:, 0], 2.0 * dw[:, 1]
    s[:, 0, 1] = s[:, 1, 0] = dw[:, 2]
    sc = np.matmul(s, cm)
    val, vec = np.linalg.eig(sc)
    major = np.argmax(val.real, axis=1)
    a = vec.real[np.arange(len(sc)), :, major]  # (m, 2)
    slack = np.max(np.abs(s.reshape(-1, 4)), axis=1) <= 0.0
    if np.any(slack):
        _, cvec = np.linalg.eigh(cm[slack])
        a[slack] = cvec[:, :, -1]
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    fa = np.einsum("mij,mj->mi", f, a)
    return a, fa / np.maximum(np.linalg.norm(fa, axis=1, keepdims=True), 1e-300)


@dataclass(frozen=True)
class TensionTrajectory:
    """One field line of the major tension.

    Attributes
    ----------
    uv
        (k, 2) points on the flat pattern [m]; ``u`` is continuous along the line (it may run
        past the loop length; take it modulo the loop to compare with ``pattern_coords``).
    xyz
        (k, 3) the same points on the worn belt [m].
    tension
        (k,) major principal tension along the line [N/m].
    closed
        True when the line went once round the loop.
    """

    uv: FloatArray
    xyz: FloatArray
    tension: FloatArray
    closed: bool


class _Field:
    """Point location and linear interpolation of the nodal line-tensor field on the unwrapped pattern."""

    def __init__(self, result: WearingResult, pattern_dirs: FloatArray) -> None:
        from scipy.spatial import cKDTree

        self.tri = np.asarray(result.triangles, dtype=np.int64)
        self.corners, self.loop = unwrapped_triangles(result.pattern_coords, self.tri)
        n = len(result.pattern_coords)
        t = np.maximum(np.asarray(result.element_tension)[:, 0], 0.0)
        d1 = self.corners[:, 1] - self.corners[:, 0]
        d2 = self.corners[:, 2] - self.corners[:, 0]
        area = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
        q = (t * area)[:, None, None] * np.einsum("mi,mj->mij", pattern_dirs, pattern_dirs)
        w = np.bincount(self.tri.ravel(), weights=np.repeat(area, 3), minlength=n)
        self.q = np.stack([np.bincount(self.tri.ravel(), weights=np.repeat(q[:, i, j], 3), minlength=n)
                           for i, j in ((0, 0), (1, 1), (0, 1))], axis=1) / w[:, None]  # (n, 3)
        self.t = np.bincount(self.tri.ravel(), weights=np.repeat(t * area, 3), minlength=n) / w
        self.x = np.asarray(result.positions, dtype=float)
        cen = self.corners.mean(axis=1)
        self.u0 = float(self.corners[:, :, 0].min())
        self.tree = cKDTree(cen)
        inv = np.linalg.inv(np.stack([d1, d2], axis=2))  # (m, 2, 2)
        self.inv = inv
        self.size = float(np.sqrt(np.median(area) * 2.0))

    def locate(self, p: FloatArray) -> tuple[int, FloatArray] | None:
        """The triangle holding ``p`` (u taken modulo the loop) and its barycentric coordinates, or None."""
        q = p.copy()
        if self.loop > 0.0:
            q[0] = self.u0 + (q[0] - self.u0) % self.loop
        _, cand = self.tree.query(q, k=min(12, len(self.tri)))
        for e in np.atleast_1d(cand):
            lam = self.inv[e] @ (q - self.corners[e, 0])
            b = np.array([1.0 - lam[0] - lam[1], lam[0], lam[1]])
            if np.all(b >= -1e-9):
                return int(e), b
        return None

    def direction(self, e: int, b: FloatArray) -> FloatArray:
        q = b @ self.q[self.tri[e]]
        theta = 0.5 * np.arctan2(2.0 * q[2], q[0] - q[1])
        return np.array([np.cos(theta), np.sin(theta)])

    def sample(self, e: int, b: FloatArray) -> tuple[FloatArray, float]:
        nodes = self.tri[e]
        return b @ self.x[nodes], float(b @ self.t[nodes])


def _trace(fld: _Field, seed: FloatArray, sign: float, step: float, reach: float, max_steps: int) -> list[FloatArray]:
    """Points from ``seed`` along ±the field until the line leaves the pattern or has advanced ``reach`` in u."""
    pts = [seed.copy()]
    loc = fld.locate(seed)
    if loc is None:
        return pts
    prev = sign * fld.direction(*loc)
    if prev[0] * sign < 0.0:
        prev = -prev
    p = seed.copy()
    for _ in range(max_steps):
        loc = fld.locate(p)
        if loc is None:
            break
        d = fld.direction(*loc)
        d = d if d @ prev >= 0.0 else -d
        mid = fld.locate(p + 0.5 * step * d)
        if mid is None:
            break
        dm = fld.direction(*mid)
        dm = dm if dm @ d >= 0.0 else -dm
        nxt = p + step * dm
        if fld.locate(nxt) is None:
            break
        p, prev = nxt, dm
        pts.append(p.copy())
        if abs(p[0] - seed[0]) >= reach:
            break
    return pts


def tension_trajectories(
    result: WearingResult, fabric: Any, *, seeds: ArrayLike | None = None, n_lines: int = 5,
    step: float | None = None,
) -> list[TensionTrajectory]:
    """Field lines of the major membrane tension of a worn belt (support-force transfer paths).

    Parameters
    ----------
    result
        The solved state.
    fabric
        The fabric (or membrane law) the belt was solved with (:func:`major_tension_directions`).
    seeds
        (k, 2) start points ``(u, v)`` on the pattern [m]; default ``n_lines`` points spread
        across the belt's width at the front centre (``u = u₀ + L/2`` of a loop, the middle of an
        open band).
    n_lines
        Number of default seeds.
    step
        Integration step [m] along the pattern (default half the element size).

    Returns
    -------
    list of TensionTrajectory
        One line per seed, traced both ways from it: round a closed loop until the two halves
        have each advanced half the loop in ``u`` (from the front round to the back), else
        until the line leaves the pattern.
    """
    if not isinstance(result, WearingResult):
        raise fail("result", "a WearingResult", type(result).__name__)
    dirs, _ = major_tension_directions(result, fabric)
    fld = _Field(result, dirs)
    h = 0.5 * fld.size if step is None else check_positive(step, "step")
    umin, umax = float(fld.corners[:, :, 0].min()), float(fld.corners[:, :, 0].max())
    span = fld.loop if fld.loop > 0.0 else umax - umin
    if seeds is None:
        k = check_int(n_lines, "n_lines", low=1)
        uc = umin + 0.5 * span
        near = np.abs(fld.corners[:, :, 0] - uc) < 1.5 * fld.size
        vs = fld.corners[:, :, 1][near]
        lo, hi = float(vs.min()), float(vs.max())
        inset = 0.5 * (hi - lo) / k
        start = np.column_stack([np.full(k, uc), np.linspace(lo + inset, hi - inset, k)])
    else:
        start = check_array(seeds, "seeds", ndim=2)
        if start.shape[1] != 2:
            raise fail("seeds", "an array of (u, v) points of shape (k, 2)", f"shape {start.shape}")
    reach = 0.5 * span if fld.loop > 0.0 else span
    max_steps = int(4.0 * span / h) + 10
    out = []
    for seed in start:
        if fld.locate(seed) is None:
            raise fail("seeds", "points on the pattern", f"({seed[0]:g}, {seed[1]:g})")
        back = _trace(fld, seed, -1.0, h, reach, max_steps)
        fwd = _trace(fld, seed, 1.0, h, reach, max_steps)
        uv = np.array(back[::-1] + fwd[1:])
        xyz, ten = [], []
        for p in uv:
            loc = fld.locate(p)
            assert loc is not None
            xi, ti = fld.sample(*loc)
            xyz.append(xi)
            ten.append(ti)
        closed = fld.loop > 0.0 and float(uv[-1, 0] - uv[0, 0]) >= fld.loop - 1.01 * h
        out.append(TensionTrajectory(uv, np.array(xyz), np.array(ten), bool(closed)))
    return out
