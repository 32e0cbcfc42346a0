"""Validation of the arrays that define a :class:`~supportfem.bodies.triangulated.TriangulatedBody`.

Each function returns a private, read-only copy (never the caller's array) or raises
:class:`~supportfem.errors.InvalidInputError` naming the parameter.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._typing import FloatArray, IntArray
from .._validation import check_array, fail

__all__ = ["MAX_COORDINATE", "checked_landmarks", "checked_regions", "checked_thickness", "checked_triangles", "frozen"]


#: Largest vertex coordinate [m] of a body surface: no body lies further than 1000 km from the
#: origin, and beyond it areas and closest-point queries overflow (a corrupt file does).
MAX_COORDINATE = 1e6


def frozen(a: NDArray[Any]) -> NDArray[Any]:
    """A read-only private copy (never touches the caller's array)."""
    out = np.array(a, copy=True, order="C")
    out.setflags(write=False)
    return out


def checked_triangles(triangles: ArrayLike, n_vertices: int) -> IntArray:
    """(m, 3) int64 vertex indices, ``m ≥ 4``, each in ``[0, n_vertices)`` (integral floats accepted)."""
    try:
        t_raw = np.asarray(triangles)
    except (TypeError, ValueError) as exc:
        raise fail("triangles", "an integer array of shape (m, 3)", triangles) from exc
    if t_raw.ndim != 2 or t_raw.shape[1] != 3 or t_raw.shape[0] < 4:
        raise fail("triangles", "an integer array of shape (m, 3) with m >= 4", f"shape {t_raw.shape}")
    if t_raw.dtype.kind not in "iu":
        if t_raw.dtype.kind != "f" or not np.all(np.isfinite(t_raw)) or np.any(t_raw != np.round(t_raw)):
            raise fail("triangles", "integer vertex indices", f"dtype {t_raw.dtype}")
    t = t_raw.astype(np.int64)
    bad = np.flatnonzero(np.any((t < 0) | (t >= n_vertices), axis=1))
    if len(bad):
        raise fail("triangles", f"vertex indices in [0, {n_vertices - 1}]", f"triangle {bad[0]} = {t[bad[0]].tolist()}")
    return t


def checked_landmarks(landmarks: Mapping[str, ArrayLike] | None) -> dict[str, FloatArray]:
    """Named (3,) points [m], frozen."""
    out: dict[str, FloatArray] = {}
    for key, val in (landmarks or {}).items():
        out[str(key)] = frozen(check_array(val, f"landmarks[{key!r}]", shape=(3,)))
    return out


def checked_regions(regions: Mapping[str, ArrayLike] | None, n_vertices: int) -> dict[str, IntArray]:
    """Named (k,) vertex-id sets, each id in ``[0, n_vertices)``, frozen."""
    out: dict[str, IntArray] = {}
    for key, val in (regions or {}).items():
        ids = check_array(val, f"regions[{key!r}]", ndim=1, dtype=np.int64)
        if len(ids) and (ids.min() < 0 or ids.max() >= n_vertices):
            raise fail(f"regions[{key!r}]", f"vertex ids in [0, {n_vertices - 1}]", f"ids {ids.min()}..{ids.max()}")
        out[str(key)] = frozen(ids)
    return out


def checked_thickness(tissue_thickness: ArrayLike, n_vertices: int) -> FloatArray:
    """(n_vertices,) non-negative soft-tissue thickness [m], frozen."""
    tt = check_array(tissue_thickness, "tissue_thickness", shape=(n_vertices,))
    if np.any(tt < 0.0):
        raise fail("tissue_thickness", "non-negative thicknesses [m]", f"minimum {tt.min():g}")
    out: FloatArray = frozen(tt)
    return out
