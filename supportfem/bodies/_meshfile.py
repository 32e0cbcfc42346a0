"""The file side of a body surface: meshio reads and writes, the checks a file's arrays must pass.

:func:`read_surface` returns the arrays of a closed surface in metres (duplicate vertices merged,
closed and manifold, a size plausible for the declared units) and :func:`write_surface` writes
them; :meth:`~supportfem.bodies.triangulated.TriangulatedBody.from_file` and
:meth:`~supportfem.bodies.triangulated.TriangulatedBody.to_file` build the body on top. Every
failure of the file itself raises :class:`~supportfem.errors.MeshReadError` naming the path and the
cause; meshio's own messages (and its ``sys.exit`` on malformed files) are captured, never printed.
"""

from __future__ import annotations

import contextlib
import io
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from .._typing import FloatArray, IntArray
from .._validation import check_choice, check_positive, check_real
from ..errors import InvalidInputError, MeshReadError
from ._filecheck import file_problem
from ._meshinput import MAX_COORDINATE
from ._topology import Topology, merge_vertices

__all__ = ["PLAUSIBLE_EXTENT", "UNITS", "read_surface", "write_surface"]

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
        except SystemExit as exc:  # meshio exits the interpreter on some malformed files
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


def read_surface(
    path: str | Path,
    *,
    units: str,
    check: bool,
    merge_tolerance: float | None,
    file_format: str | None,
    thickness_field: str,
    tissue_thickness: float | None,
) -> tuple[FloatArray, IntArray, FloatArray | None]:
    """(vertices (n, 3) [m], triangles (m, 3), tissue thickness (n,) [m] or ``None``) of a surface file.

    The options are those of :meth:`~supportfem.bodies.triangulated.TriangulatedBody.from_file`;
    with ``check`` the surface must be closed and manifold and its size plausible for ``units``.
    """
    import meshio

    unit = check_choice(units, "units", UNITS)
    uniform = None if tissue_thickness is None else check_positive(tissue_thickness, "tissue_thickness")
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
    if check or len(tri) < 4:
        _check_closed(tri, len(pts), p)
    if check:
        _check_extent(pts, unit)
    return pts, tri, thickness


def write_surface(
    path: str | Path,
    vertices: FloatArray,
    triangles: IntArray,
    tissue_thickness: FloatArray | None,
    *,
    file_format: str | None = None,
    binary: bool = False,
) -> None:
    """Write a surface (vertices (n, 3) [m], triangles (m, 3)); the format follows the extension.

    ``tissue_thickness`` (n,) [m] is written as point data for formats that keep it (VTU, VTK).
    STL is written as ASCII (full precision) unless ``binary=True`` (single precision).
    """
    import meshio

    p = Path(path)
    point_data: dict[str, Any] = {}
    if tissue_thickness is not None and p.suffix.lower() in (".vtu", ".vtk"):
        point_data["tissue_thickness"] = np.asarray(tissue_thickness)
    tri = np.asarray(triangles, dtype=np.int32 if p.suffix.lower() == ".ply" else np.int64)

    extra: dict[str, Any] = {"binary": bool(binary)} if (file_format or p.suffix.lower().lstrip(".")) == "stl" else {}

    def _write() -> None:
        meshio.write_points_cells(
            p, np.asarray(vertices), [("triangle", tri)], point_data=point_data, file_format=file_format, **extra
        )

    _call_meshio(p, "write", _write)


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
