"""Reading, writing and orienting body scans.

:func:`read_body` turns a surface file (OBJ, STL, PLY, VTU, ... anything meshio reads) into a
checked :class:`~supportfem.bodies.triangulated.TriangulatedBody` in metres: duplicate vertices
(STL stores three per facet) are merged, the surface must be closed and manifold, its
orientation is repaired on request, and a body whose size is implausible for the declared
units is refused with a suggestion. Every failure of the file itself raises
:class:`~supportfem.errors.MeshReadError` (an :class:`OSError`) naming the path and the cause;
meshio's own messages (and its ``sys.exit`` on malformed files) are captured, never printed.

:func:`align_scan` puts a scan in the body frame used everywhere in supportfem: ``z`` up,
front (belly) towards ``+y``, origin on the floor below the body axis.
:func:`define_region` selects vertex sets for regions and landmarks.
"""

from __future__ import annotations

import contextlib
import io
import math
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_array, check_choice, check_positive, check_real, fail
from ..errors import InvalidInputError, MeshReadError
from ..materials.tissue import SoftTissueContact
from ._filecheck import file_problem
from ._topology import Topology
from .triangulated import MAX_COORDINATE, TriangulatedBody, merge_vertices

__all__ = ["align_scan", "define_region", "principal_axes", "read_body", "write_body"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
T = TypeVar("T")

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
PLAUSIBLE_EXTENT = (0.2, 3.0)  # [m] largest bounding-box side of a torso / whole body


@contextlib.contextmanager
def _quiet() -> Iterator[io.StringIO]:
    """Capture what meshio prints (rich on stderr, print on stdout) and the warnings it emits."""
    sink = io.StringIO()
    with (
        warnings.catch_warnings(record=True) as caught,
        contextlib.redirect_stdout(sink),
        contextlib.redirect_stderr(sink),
    ):
        warnings.simplefilter("always")
        yield sink
    for w in caught:
        sink.write(f" {w.category.__name__}: {w.message}")


def _call_meshio(path: Path, action: str, fn: Callable[[], T]) -> T:
    with _quiet() as sink:
        try:
            return fn()
        except SystemExit as exc:  # meshio calls sys.exit(1) on malformed files
            cause: BaseException = exc
        except (KeyboardInterrupt, GeneratorExit):
            raise
        except BaseException as exc:
            cause = exc
    said = " ".join(sink.getvalue().split())
    detail = f"{type(cause).__name__}: {cause}" if not isinstance(cause, SystemExit) else "meshio gave up"
    if said:
        detail += f" (meshio said: {said[:300]})"
    raise MeshReadError(f"Could not {action} the surface file '{path}': {detail}.") from cause


def read_body(
    path: str | Path,
    *,
    units: str = "m",
    check: bool = True,
    orient: bool = True,
    merge_tolerance: float | None = None,
    file_format: str | None = None,
    thickness_field: str = "tissue_thickness",
    tissue_thickness: float | None = None,
    tissue: SoftTissueContact | None = None,
    name: str | None = None,
) -> TriangulatedBody:
    """Read a closed body surface from a mesh file.

    Parameters
    ----------
    path
        File to read (format from the extension unless ``file_format`` is given).
    units
        Length unit of the file: ``"m"``, ``"cm"`` or ``"mm"``; coordinates are scaled to metres.
    check
        Check the surface (closed, manifold, oriented, no degenerate triangle, plausible size).
    orient
        Repair an inconsistent or inward orientation instead of refusing it.
    merge_tolerance
        Vertices closer than this [m, after scaling] are merged; default ``1e-9`` × the
        bounding-box diagonal. Vertex order (first occurrences) is preserved.
    file_format
        meshio format name, to override the extension.
    thickness_field
        Name of a point-data field read as ``tissue_thickness`` [file units] if present.
    tissue_thickness
        A uniform skin + subcutaneous-fat thickness [m] under the whole scan (used instead of the
        file's field). A scan with a thickness, from either, is soft: its
        :attr:`~supportfem.bodies.triangulated.TriangulatedBody.tissue` is the default contact law
        of :func:`supportfem.solve_wearing`; without one it is rigid.
    tissue
        The soft-tissue law of that layer (default
        :class:`~supportfem.materials.tissue.SoftTissueContact`); needs a thickness.
    name
        Body name (default: the file stem).

    Raises
    ------
    MeshReadError
        The file is missing, malformed, holds no triangles, non-finite coordinates, or a
        surface that is open, non-manifold, degenerate or (with ``orient=False``) misoriented.
    InvalidInputError
        Bad arguments, or a body size implausible for ``units``.
    """
    import meshio

    unit = check_choice(units, "units", UNITS)
    uniform = None if tissue_thickness is None else check_positive(tissue_thickness, "tissue_thickness")
    if tissue is not None and not isinstance(tissue, SoftTissueContact):
        raise fail("tissue", "a SoftTissueContact or None", type(tissue).__name__)
    p = Path(path)
    if not p.is_file():
        raise MeshReadError(f"Could not read the surface file '{p}': no such file.")
    if p.stat().st_size == 0:
        raise MeshReadError(f"Could not read the surface file '{p}': the file is empty.")
    problem = file_problem(p, file_format)
    if problem:
        raise MeshReadError(f"Could not read the surface file '{p}': {problem}.")
    mesh = _call_meshio(p, "read", lambda: meshio.read(p, file_format=file_format))
    blocks = [np.asarray(c.data) for c in mesh.cells if c.type == "triangle"]
    if not blocks:
        found = ", ".join(f"{c.type} ({len(c.data)})" for c in mesh.cells) or "no cells at all"
        raise MeshReadError(
            f"Could not use the surface file '{p}': it holds no triangles (found {found}); "
            "triangulate the surface first."
        )
    pts = np.asarray(mesh.points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise MeshReadError(f"Could not use the surface file '{p}': expected 3-D points, got shape {pts.shape}.")
    bad = np.flatnonzero(~np.all(np.isfinite(pts), axis=1))
    if len(bad):
        raise MeshReadError(
            f"Could not use the surface file '{p}': vertex {bad[0]} has non-finite coordinates "
            f"{pts[bad[0]].tolist()} ({len(bad)} such vertices)."
        )
    tri = np.concatenate(blocks).astype(np.int64)
    if tri.min() < 0 or tri.max() >= len(pts):
        raise MeshReadError(f"Could not use the surface file '{p}': triangle indices out of range.")
    pts = pts * UNITS[unit]
    far = np.flatnonzero(np.max(np.abs(pts), axis=1) > MAX_COORDINATE)
    if len(far):
        raise MeshReadError(
            f"Could not use the surface file '{p}': vertex {far[0]} has coordinates {pts[far[0]].tolist()} m, beyond "
            f"{MAX_COORDINATE:g} m from the origin ({len(far)} such vertices): the file is corrupt."
        )
    thickness = None
    if thickness_field in mesh.point_data:
        thickness = np.asarray(mesh.point_data[thickness_field], dtype=float).reshape(len(pts), -1)[:, 0]
        thickness = thickness * UNITS[unit]
    diag = float(np.linalg.norm(np.ptp(pts, axis=0)))
    tol = 1e-9 * diag if merge_tolerance is None else check_real(merge_tolerance, "merge_tolerance", low=0.0)
    pts, inverse = merge_vertices(pts, tol)
    tri = inverse[tri]
    if thickness is not None:
        first = np.full(len(pts), -1, dtype=np.int64)
        first[inverse[::-1]] = np.arange(len(inverse))[::-1]
        thickness = thickness[first]
    if uniform is not None:
        thickness = np.full(len(pts), uniform)
    label = p.stem if name is None else str(name)
    if check or len(tri) < 4:
        _check_closed(tri, len(pts), p)
    if not check:
        return _body(p, pts, tri, thickness, tissue, label)
    _check_extent(pts, unit)
    body = _body(p, pts, tri, thickness, tissue, label)
    _check_surface(body, p, orient)
    if not body.is_oriented():
        body = body.oriented()
    try:
        return TriangulatedBody(pts, body.triangles, tissue_thickness=thickness, tissue=tissue, name=label,
                                check=True)
    except InvalidInputError as exc:
        raise MeshReadError(f"Could not use the surface file '{p}': {exc}") from exc


def _body(
    path: Path,
    pts: FloatArray,
    tri: IntArray,
    thickness: FloatArray | None,
    tissue: SoftTissueContact | None,
    label: str,
) -> TriangulatedBody:
    try:
        return TriangulatedBody(pts, tri, tissue_thickness=thickness, tissue=tissue, name=label, check=False)
    except InvalidInputError as exc:
        raise MeshReadError(f"Could not use the surface file '{path}': {exc}") from exc


def _check_closed(tri: IntArray, n_vertices: int, path: Path) -> None:
    """Refuse an open or non-manifold surface, saying which and how many edges."""
    topo = Topology(tri, n_vertices)
    over = np.flatnonzero(topo.edge_count > 2)
    boundary = np.flatnonzero(topo.edge_count == 1)
    if len(boundary):
        e = int(boundary[0])
        a, b = (int(i) for i in topo.edges[e])
        raise MeshReadError(
            f"Could not use the surface file '{path}': it is an open surface ({len(boundary)} boundary "
            f"edges, e.g. edge ({a}, {b}) of triangle {topo.edge_triangles(e)[0]}, that belong to one triangle "
            f"only; {len(tri)} triangles in all). A body must be a closed surface: fill the holes in the scan "
            "(e.g. close the cut ends with caps) before reading it."
        )
    if len(over):
        raise MeshReadError(f"Could not use the surface file '{path}': {topo.first_problem()}")
    if len(tri) < 4:
        raise MeshReadError(
            f"Could not use the surface file '{path}': it holds {len(tri)} triangle(s); a closed surface has at "
            "least 4 (a tetrahedron)."
        )


def _check_extent(pts: FloatArray, unit: str) -> None:
    lo, hi = PLAUSIBLE_EXTENT
    extent = float(np.max(np.ptp(pts, axis=0)))
    if lo <= extent <= hi:
        return
    raw = extent / UNITS[unit]
    hints = [u for u, f in UNITS.items() if u != unit and lo <= raw * f <= hi]
    hint = f"; did you mean units={hints[0]!r}?" if hints else "."
    raise InvalidInputError(
        f"The 'units' parameter must make the body {lo:g}–{hi:g} m large. Got units={unit!r}, "
        f"which makes its largest extent {extent:.4g} m instead{hint}"
    )


def _check_surface(body: TriangulatedBody, path: Path, orient: bool) -> None:
    topo = body.topology
    if np.any(topo.edge_count > 2) or np.any(topo.edge_count == 1):
        raise MeshReadError(f"Could not use the surface file '{path}': {topo.first_problem()}")
    areas = body.face_areas
    tiny = np.flatnonzero(areas <= 1e-12 * body.scale**2)
    if len(tiny):
        f = int(tiny[0])
        raise MeshReadError(
            f"Could not use the surface file '{path}': triangle {f} = {body.triangles[f].tolist()} is "
            f"degenerate (area {areas[f]:.3g} m², {len(tiny)} such triangles)."
        )
    if not orient and not body.is_oriented():
        why = topo.first_problem() or f"the normals point inward (signed volume {body.volume():.4g} m³)."
        raise MeshReadError(
            f"Could not use the surface file '{path}' with orient=False: {why} Pass orient=True to repair it."
        )


def write_body(
    body: TriangulatedBody, path: str | Path, *, file_format: str | None = None, binary: bool = False
) -> None:
    """Write ``body`` (coordinates in metres) to ``path``; the format follows the extension.

    ``tissue_thickness`` is written as point data for formats that keep it (VTU, VTK). STL is
    written as ASCII (full precision) unless ``binary=True`` (single precision, ~1e-8 relative).
    """
    import meshio

    if not isinstance(body, TriangulatedBody):
        raise fail("body", "a TriangulatedBody", type(body).__name__)
    p = Path(path)
    point_data: dict[str, Any] = {}
    if body.tissue_thickness is not None and p.suffix.lower() in (".vtu", ".vtk"):
        point_data["tissue_thickness"] = np.asarray(body.tissue_thickness)
    tri = np.asarray(body.triangles, dtype=np.int32 if p.suffix.lower() == ".ply" else np.int64)

    extra: dict[str, Any] = {"binary": bool(binary)} if (file_format or p.suffix.lower().lstrip(".")) == "stl" else {}

    def _write() -> None:
        meshio.write_points_cells(
            p, np.asarray(body.vertices), [("triangle", tri)], point_data=point_data, file_format=file_format, **extra
        )

    _call_meshio(p, "write", _write)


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
