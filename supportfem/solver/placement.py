"""Initial placement of a flat pattern on a body (the starting guess of the first wrap).

A closed loop is laid on the **convex hull** of the body's horizontal sections (a band bridges
concavities; it cannot follow them unless pressed in): node ``(u, v)`` goes to height
``z = height + v`` at the fraction ``u / L`` of the hull's perimeter, measured
counter-clockwise from the back (−y from the section's centroid). The band therefore starts
uniformly stretched around the body at its worn girth and unstretched across its width.
An open band is laid along the section the same way, starting at ``start_fraction`` of the
perimeter, with stretch ``stretch``.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from .._typing import FloatArray
from .._validation import check_int, check_positive, check_real
from ..bodies.analytic import Body
from ..design.mesh import PatternMesh

__all__ = ["place_on_body", "section_hull"]

#: tolerance on an edge parameter for the back crossing at a hull vertex (see :func:`section_hull`)
VERTEX_SLACK = 1e-9


def section_hull(body: Body, height: float, n_points: int = 512) -> FloatArray:
    """The convex hull of the body's section at ``z = height`` resampled at equal arclength.

    Returns (n_points + 1, 2) points, counter-clockwise from the back, the first repeated last.
    """
    sec = np.asarray(body.cross_section(height, n_points), dtype=float)
    hull = ConvexHull(sec)
    pts = sec[hull.vertices]  # counter-clockwise for 2-D hulls
    centre = pts.mean(axis=0)
    # start exactly where the ray from the centre in −y crosses the hull: on a mirror-symmetric
    # body that is the symmetry plane even where the hull bridges a concavity (the spine), so the
    # placement — and the worn belt — keep the body's symmetry
    nxt = np.roll(pts, -1, axis=0)
    dx = nxt[:, 0] - pts[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (centre[0] - pts[:, 0]) / dx
    y = pts[:, 1] + t * (nxt[:, 1] - pts[:, 1])
    ok = (dx != 0.0) & (t >= 0.0) & (t < 1.0) & (y < centre[1])
    if not np.any(ok):
        # the ray passes through a hull vertex (one on the symmetry plane) and the parameters of
        # both edges meeting there rounded to just outside [0, 1): the centre's x equals the
        # vertex's up to round-off, so take the edges within VERTEX_SLACK, clipped to them
        near = (dx != 0.0) & (t >= -VERTEX_SLACK) & (t <= 1.0 + VERTEX_SLACK)
        t = np.clip(np.where(near, t, 0.0), 0.0, 1.0)
        y = pts[:, 1] + t * (nxt[:, 1] - pts[:, 1])
        ok = near & (y < centre[1])
    if np.any(ok):
        e = int(np.flatnonzero(ok)[np.argmin(y[ok])])
        cross = np.array([centre[0], y[e]])
        pts = np.vstack([cross, pts[e + 1:], pts[: e + 1]])
        if np.allclose(pts[1], cross, rtol=0.0, atol=1e-12 * float(np.ptp(sec))):
            pts = np.delete(pts, 1, axis=0)  # the crossing was a hull vertex
    closed = np.vstack([pts, pts[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    target = np.linspace(0.0, s[-1], n_points + 1)
    return np.stack([np.interp(target, s, closed[:, 0]), np.interp(target, s, closed[:, 1])], axis=1)


def _perimeter(curve: FloatArray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(curve, axis=0), axis=1)))


def place_on_body(
    pattern: PatternMesh,
    body: Body,
    *,
    height: float = 0.0,
    n_levels: int = 9,
    stretch: float = 1.0,
    start_fraction: float = 0.0,
) -> FloatArray:
    """Initial positions (n_nodes, 3) [m] of the pattern's nodes on ``body`` (see module docstring).

    Parameters
    ----------
    pattern
        The triangulated flat pattern.
    body
        The body.
    height
        Height [m] of the pattern's ``v = 0`` line.
    n_levels
        Number of horizontal sections sampled across the band (interpolated linearly between).
    stretch
        Open bands only: stretch along ``u`` at which the band is laid down.
    start_fraction
        Open bands only: where ``u = 0`` starts, as a fraction of the section perimeter from the back.
    """
    h = check_real(height, "height")
    nl = check_int(n_levels, "n_levels", low=2)
    lam = check_positive(stretch, "stretch")
    start = check_real(start_fraction, "start_fraction", low=0.0, high=1.0)
    uv = pattern.points
    vmin, vmax = float(uv[:, 1].min()), float(uv[:, 1].max())
    levels = np.linspace(h + vmin, h + vmax, nl)
    curves = [section_hull(body, float(z)) for z in levels]
    out = np.empty((len(uv), 3))
    z = h + uv[:, 1]
    pos = np.clip((z - levels[0]) / (levels[-1] - levels[0]) * (nl - 1), 0.0, nl - 1 - 1e-12)
    lo = np.floor(pos).astype(int)
    w = pos - lo
    for j in range(nl - 1):
        sel = lo == j
        if not np.any(sel):
            continue
        xy = np.zeros((int(sel.sum()), 2))
        for weight, curve in ((1.0 - w[sel], curves[j]), (w[sel], curves[j + 1])):
            per = _perimeter(curve)
            if pattern.closed:
                frac = uv[sel, 0] / pattern.length
            else:
                frac = (start + lam * uv[sel, 0] / per) % 1.0
            s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
            t = frac * per
            xy += weight[:, None] * np.stack([np.interp(t, s, curve[:, 0]), np.interp(t, s, curve[:, 1])], axis=1)
        out[sel, :2] = xy
    out[:, 2] = z
    return out
