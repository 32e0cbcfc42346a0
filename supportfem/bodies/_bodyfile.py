"""Reading a body surface from a mesh file into a checked, oriented triangulated body.

:meth:`~supportfem.bodies.triangulated.TriangulatedBody.from_file` is :func:`read_body_file`
with the class as ``make``; the file itself is read by :mod:`supportfem.bodies._meshfile`.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Protocol, TypeVar

import numpy as np

from .._typing import FloatArray, IntArray
from .._validation import check_choice, check_positive, fail
from ..errors import InvalidInputError, MeshReadError
from ..materials.tissue import SoftTissueContact
from ._meshfile import UNITS, read_surface
from ._topology import Topology

__all__ = ["read_body_file"]


class _FileSurface(Protocol):
    """What the file checks read of a body."""

    topology: Topology
    triangles: IntArray

    def degenerate_triangles(self) -> str: ...
    def volume(self) -> float: ...
    def is_oriented(self) -> bool: ...
    def oriented(self) -> _FileSurface: ...


B = TypeVar("B", bound=_FileSurface)


def read_body_file(
    make: Callable[..., B],
    path: str | Path,
    *,
    units: str,
    check: bool,
    orient: bool,
    merge_tolerance: float | None,
    file_format: str | None,
    thickness_field: str,
    tissue_thickness: float | None,
    tissue: SoftTissueContact | None,
    name: str | None,
) -> B:
    """The body ``make(vertices, triangles, tissue_thickness=, tissue=, name=, check=)`` of a mesh file.

    The parameters are those of :meth:`~supportfem.bodies.triangulated.TriangulatedBody.from_file`.
    """
    check_choice(units, "units", UNITS)
    if tissue_thickness is not None:
        check_positive(tissue_thickness, "tissue_thickness")
    if tissue is not None and not isinstance(tissue, SoftTissueContact):
        raise fail("tissue", "a SoftTissueContact or None", type(tissue).__name__)
    p = Path(path)
    pts, tri, thickness = read_surface(
        p, units=units, check=check, merge_tolerance=merge_tolerance, file_format=file_format,
        thickness_field=thickness_field, tissue_thickness=tissue_thickness)
    label = p.stem if name is None else str(name)
    if not check:
        return _file_body(make, p, pts, tri, thickness, tissue, label)
    body: _FileSurface = _file_body(make, p, pts, tri, thickness, tissue, label)
    _check_file_surface(body, p, orient)
    if not body.is_oriented():
        body = body.oriented()
    try:
        return make(pts, body.triangles, tissue_thickness=thickness, tissue=tissue, name=label, check=True)
    except InvalidInputError as exc:
        raise MeshReadError(f"Could not use the surface file '{p}': {exc}") from exc


def _file_body(
    make: Callable[..., B],
    path: Path,
    pts: FloatArray,
    tri: IntArray,
    thickness: FloatArray | None,
    tissue: SoftTissueContact | None,
    label: str,
) -> B:
    try:
        return make(pts, tri, tissue_thickness=thickness, tissue=tissue, name=label, check=False)
    except InvalidInputError as exc:
        raise MeshReadError(f"Could not use the surface file '{path}': {exc}") from exc


def _check_file_surface(body: _FileSurface, path: Path, orient: bool) -> None:
    topo = body.topology
    if np.any(topo.edge_count > 2) or np.any(topo.edge_count == 1):
        raise MeshReadError(f"Could not use the surface file '{path}': {topo.first_problem()}")
    degenerate = body.degenerate_triangles()
    if degenerate:
        raise MeshReadError(f"Could not use the surface file '{path}': a degenerate triangle: {degenerate}.")
    if not orient and not body.is_oriented():
        why = topo.first_problem() or f"the normals point inward (signed volume {body.volume():.4g} m³)."
        raise MeshReadError(
            f"Could not use the surface file '{path}' with orient=False: {why} Pass orient=True to repair it."
        )
