"""Reading, writing and orienting body scans.

:func:`read_body` (= :meth:`TriangulatedBody.from_file
<supportfem.bodies.triangulated.TriangulatedBody.from_file>`) turns a surface file (OBJ, STL,
PLY, VTU, ... anything meshio reads) into a checked
:class:`~supportfem.bodies.triangulated.TriangulatedBody` in metres: duplicate vertices (STL
stores three per facet) are merged, the surface must be closed and manifold, its orientation is
repaired on request, and a body whose size is implausible for the declared units is refused with
a suggestion. Every failure of the file itself raises :class:`~supportfem.errors.MeshReadError`
(an :class:`OSError`) naming the path and the cause; meshio's own messages (and its ``sys.exit``
on malformed files) are captured, never printed (:mod:`supportfem.bodies._meshfile`).

:func:`align_scan` puts a scan in the body frame used everywhere in supportfem: ``z`` up,
front (belly) towards ``+y``, origin on the floor below the body axis.
:func:`define_region` selects vertex sets for regions and landmarks.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray, IntArray
from .._validation import check_array, check_positive, check_real, fail
from .triangulated import TriangulatedBody

__all__ = ["align_scan", "define_region", "principal_axes", "read_body", "write_body"]


#: Read a closed body surface from a mesh file: :meth:`TriangulatedBody.from_file
#: <supportfem.bodies.triangulated.TriangulatedBody.from_file>` (same parameters).
read_body = TriangulatedBody.from_file


def write_body(
    body: TriangulatedBody, path: str | Path, *, file_format: str | None = None, binary: bool = False
) -> None:
    """Write ``body`` (coordinates in metres) to ``path``: :meth:`TriangulatedBody.to_file
    <supportfem.bodies.triangulated.TriangulatedBody.to_file>`."""
    if not isinstance(body, TriangulatedBody):
        raise fail("body", "a TriangulatedBody", type(body).__name__)
    body.to_file(path, file_format=file_format, binary=binary)


# ---------------------------------------------------------------------- orientation helpers
def principal_axes(body: TriangulatedBody) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Principal axes of the surface (area-weighted second moments of the triangles).

    Returns
    -------
    centroid
        (3,) area centroid of the surface [m].
    axes
        (3, 3) unit axes as rows, from the largest to the smallest extent.
    extents
        (3,) extent of the vertices along each axis [m].
    """
    a, b, c = (body.vertices[body.triangles[:, k]] for k in range(3))
    area = body.face_areas
    cen_t = (a + b + c) / 3.0
    centroid = np.sum(area[:, None] * cen_t, axis=0) / area.sum()
    # exact second moment of each triangle about the centroid: A/12 (Σ p_i p_iᵀ + s sᵀ), s = Σ p_i
    pa, pb, pc = a - centroid, b - centroid, c - centroid
    s = pa + pb + pc
    cov = sum(np.einsum("n,ni,nj->ij", area / 12.0, q, q) for q in (pa, pb, pc, s))
    _, vecs = np.linalg.eigh(cov)
    axes = vecs[:, ::-1].T.copy()
    proj = (body.vertices - centroid) @ axes.T
    extents = np.ptp(proj, axis=0)
    order = np.argsort(-extents, kind="stable")
    return centroid, axes[order], extents[order]


def _unit(v: ArrayLike, name: str) -> FloatArray:
    u = check_array(v, name, shape=(3,))
    n = float(np.linalg.norm(u))
    if n == 0.0:
        raise fail(name, "a non-zero 3-vector", v)
    unit: FloatArray = u / n
    return unit


def align_scan(
    body: TriangulatedBody, *, up: ArrayLike | None = None, front: ArrayLike | None = None
) -> TriangulatedBody:
    """Rotate and shift a scan into the body frame: ``z`` up, front towards ``+y``.

    Parameters
    ----------
    body
        The scan.
    up
        (3,) vertical direction in the scan's coordinates; default: the longest principal axis,
        signed to agree with the scan axis it is closest to.
    front
        (3,) front direction; default: the direction in which the section at mid-height sticks
        out most from the principal axis compared with the opposite side (the belly of a
        pregnant torso).

    Returns
    -------
    TriangulatedBody
        The same surface (and landmarks) rigidly moved: ``z`` up, front ``+y``, origin on the
        floor (lowest vertex) below the principal axis.
    """
    if not isinstance(body, TriangulatedBody):
        raise fail("body", "a TriangulatedBody", type(body).__name__)
    centroid, axes, _ = principal_axes(body)
    if up is None:
        ez = axes[0]
        k = int(np.argmax(np.abs(ez)))
        ez = ez if ez[k] > 0 else -ez
    else:
        ez = _unit(up, "up")
    if front is None:
        h = (body.vertices - centroid) @ ez
        mid = 0.5 * (h.min() + h.max())
        temp = _frame(ez, axes[1])
        moved = (body.vertices - centroid) @ temp.T
        tmp = body.with_vertices(moved, check=False)
        section = tmp.cross_section(mid, 720)
        fdir = _protrusion(section) @ temp[:2]
    else:
        fdir = _unit(front, "front")
    fdir = fdir - (fdir @ ez) * ez
    if float(np.linalg.norm(fdir)) < 1e-9:
        raise fail("front", "a direction not parallel to up", front)
    rot = _frame(ez, fdir / np.linalg.norm(fdir))
    v = (body.vertices - centroid) @ rot.T
    v[:, 2] -= v[:, 2].min()
    return body.with_vertices(v)


def _protrusion(section: FloatArray) -> FloatArray:
    """(2,) unit direction in which a section sticks out most from the axis ``(0, 0)``.

    Maximises the front–back asymmetry ``r(θ) − r(θ + π)`` of the section radius about the
    axis (smoothed over ±15°), which ignores symmetric width (hips, shoulders).
    """
    th = np.arctan2(section[:, 1], section[:, 0])
    r = np.hypot(section[:, 0], section[:, 1])
    order = np.argsort(th)
    grid = np.linspace(-np.pi, np.pi, 360, endpoint=False)
    rg = np.interp(grid, th[order], r[order], period=2.0 * np.pi)
    asym = rg - np.roll(rg, 180)
    kernel = np.ones(31) / 31.0
    smooth = np.convolve(np.concatenate([asym[-15:], asym, asym[:15]]), kernel, mode="valid")
    t = grid[int(np.argmax(smooth))]
    return np.array([math.cos(t), math.sin(t)])


def _frame(ez: FloatArray, ey: FloatArray) -> FloatArray:
    """Rows ``(ex, ey, ez)`` of a right-handed frame with the given ``ez`` and (projected) ``ey``."""
    ey = ey - (ey @ ez) * ez
    ey = ey / np.linalg.norm(ey)
    ex = np.cross(ey, ez)
    return np.vstack([ex, ey, ez])


def define_region(
    body: TriangulatedBody,
    *,
    z_min: float,
    z_max: float,
    direction: ArrayLike | None = None,
    max_angle: float | None = None,
) -> IntArray:
    """Vertex ids of an aligned body with ``z_min ≤ z ≤ z_max`` [m].

    With ``direction`` (3,) only vertices whose horizontal position about the ``z`` axis is
    within ``max_angle`` [deg] (default 90) of the horizontal part of ``direction`` are kept,
    e.g. ``direction=(0, 1, 0), max_angle=60`` for the belly of an aligned scan.
    """
    if not isinstance(body, TriangulatedBody):
        raise fail("body", "a TriangulatedBody", type(body).__name__)
    lo = check_real(z_min, "z_min")
    hi = check_real(z_max, "z_max")
    if hi < lo:
        raise fail("z_max", f"at least z_min = {lo:g}", z_max)
    v = body.vertices
    keep = (v[:, 2] >= lo) & (v[:, 2] <= hi)
    if direction is not None:
        d = _unit(direction, "direction")
        dh = np.array([d[0], d[1]])
        if float(np.linalg.norm(dh)) < 1e-9:
            raise fail("direction", "a direction with a horizontal component", direction)
        dh /= np.linalg.norm(dh)
        limit = 90.0 if max_angle is None else check_positive(max_angle, "max_angle")
        r = np.hypot(v[:, 0], v[:, 1])
        cosang = (v[:, 0] * dh[0] + v[:, 1] * dh[1]) / np.where(r > 0, r, 1.0)
        keep &= cosang >= math.cos(math.radians(min(limit, 180.0))) - 1e-12
    elif max_angle is not None:
        raise fail("max_angle", "given only together with direction", max_angle)
    return np.flatnonzero(keep).astype(np.int64)
