"""The discrete pieces of a wearing problem: the meshed pattern, its element levels, the end conditions."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from .._typing import BoolArray, FloatArray
from .._validation import check_array, fail
from ..bodies.triangulated import TriangulatedBody
from ..design.mesh import Band, PatternMesh
from ..design.wearing import Clamp, ElasticFieldLike, EndCondition, EndLoad

__all__ = ["PatternLike", "element_levels", "end_conditions", "pattern_mesh", "same_triangulation"]


class PatternLike(Protocol):
    """A belt pattern: something with ``mesh(element_size) -> PatternMesh``."""

    def mesh(self, element_size: float) -> PatternMesh: ...


def pattern_mesh(band: Band | PatternMesh | PatternLike, element_size: float) -> PatternMesh:
    """The meshed pattern of ``band``: a :class:`PatternMesh` as it is, else ``band.mesh(element_size)``."""
    if isinstance(band, PatternMesh):
        return band
    if not hasattr(band, "mesh"):
        raise fail("band", "a Band, a belt pattern or a PatternMesh", type(band).__name__)
    pattern = band.mesh(element_size)
    if not isinstance(pattern, PatternMesh):
        raise fail("band", "an object whose mesh(element_size) returns a PatternMesh", type(pattern).__name__)
    return pattern


def element_levels(pattern: PatternMesh, elastic_field: ElasticFieldLike | None) -> FloatArray | None:
    """(n_elements,) levels of ``elastic_field`` at the element centroids, or ``None`` without a field.

    Raises :class:`InvalidInputError` for a field without ``evaluate`` or with a level that is not
    finite and positive on every element.
    """
    if elastic_field is None:
        return None
    if not callable(getattr(elastic_field, "evaluate", None)):
        raise fail("elastic_field", "an ElasticField (an object with evaluate(uv))", type(elastic_field).__name__)
    m = pattern.mesh
    centroids = m.p[:, m.t].mean(axis=1).T
    level = np.asarray(elastic_field.evaluate(centroids), dtype=float)
    if level.shape != (m.nelements,) or not np.all(np.isfinite(level)) or np.any(level <= 0.0):
        bad = int(np.argmin(level)) if level.shape == (m.nelements,) else -1
        raise fail("elastic_field", "a field with finite levels > 0 on every element", f"level {level.ravel()[bad]:g}")
    return level


def check_ends(pattern: PatternMesh, ends: Sequence[EndCondition] | None) -> None:
    """A closed band takes no end conditions, an open band two."""
    if pattern.closed:
        if ends is not None:
            raise fail("ends", "None for a closed band", ends)
    elif ends is None or len(ends) != 2:
        raise fail("ends", "two end conditions (EndLoad or Clamp) for an open band", ends)


def _end_tangent(x0: FloatArray, pattern: PatternMesh, nodes: NDArray[np.int64], outward_sign: float) -> FloatArray:
    uv = pattern.points
    u_end = float(np.mean(uv[nodes, 0]))
    h = np.max(np.diff(np.unique(np.round(uv[:, 0], 12))))
    near = np.flatnonzero(np.abs(uv[:, 0] - (u_end - outward_sign * h)) < 0.5 * h)
    d = np.mean(x0[nodes], axis=0) - np.mean(x0[near], axis=0)
    return np.asarray(d / np.linalg.norm(d))


def end_conditions(
    pattern: PatternMesh, x0: FloatArray, ends: Sequence[EndCondition] | None
) -> tuple[BoolArray, FloatArray]:
    """``(free, f_ext)`` of the end conditions: (3n,) free dofs and (3n,) dead loads [N].

    ``x0`` (n, 3) [m] is the start; a :class:`Clamp`'s displacement is added to its end nodes in
    place. An :class:`EndLoad` without a direction pulls along the outward tangent of ``x0`` at its
    end; its force is spread over the end edge by lumped edge length.
    """
    n = len(x0)
    free = np.ones(3 * n, dtype=bool)
    f_ext = np.zeros(3 * n)
    check_ends(pattern, ends)
    if ends is None:
        return free, f_ext
    for which, cond, sign in (("start", ends[0], -1.0), ("end", ends[1], 1.0)):
        nodes = pattern.node_sets[which]
        if isinstance(cond, Clamp):
            disp = check_array(cond.displacement, "displacement", shape=(3,))
            x0[nodes] += disp
            for k in range(3):
                free[3 * nodes + k] = False
        elif isinstance(cond, EndLoad):
            d = (
                _end_tangent(x0, pattern, nodes, sign)
                if cond.direction is None
                else np.asarray(cond.direction, float) / np.linalg.norm(cond.direction)
            )
            v = pattern.points[nodes, 1]
            order = np.argsort(v)
            vs = v[order]
            wts = np.zeros(len(nodes))
            seg = np.diff(vs)
            wts[order[:-1]] += 0.5 * seg
            wts[order[1:]] += 0.5 * seg
            wts /= wts.sum()
            for k in range(3):
                f_ext[3 * nodes + k] += cond.force * d[k] * wts
        else:
            raise fail("ends", "EndLoad or Clamp instances", type(cond).__name__)
    return free, f_ext


def same_triangulation(body: Any, reference: TriangulatedBody, name: str) -> TriangulatedBody:
    """``body`` if it is a :class:`TriangulatedBody` with the triangles of ``reference``."""
    if not isinstance(body, TriangulatedBody):
        raise fail(name, "a TriangulatedBody (a moving body shares one triangulation)", type(body).__name__)
    if body.triangles.shape != reference.triangles.shape or not np.array_equal(body.triangles, reference.triangles):
        raise fail(name, f"a body with the triangulation of the first frame ({reference.n_vertices} vertices, "
                   f"{reference.n_triangles} triangles)",
                   f"{body.n_vertices} vertices, {body.n_triangles} triangles"
                   + ("" if body.triangles.shape != reference.triangles.shape else " with other triangles"))
    return body
