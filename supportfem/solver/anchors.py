"""Body-material coordinates of points near a triangulated body, and the inverse friction mobilisation.

A point ``x`` near a :class:`~supportfem.bodies.TriangulatedBody` is kept as the face it lies
over and its coordinates ``(s, t, w)`` in that face's frame, ``x = a + s (b − a) + t (c − a) + w n``
(corners ``a, b, c``, unit normal ``n``); on the body with moved vertices (same triangles) the same
coordinates give the point carried by the surface — exactly the rigidly moved point for a rigid motion.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray, IntArray
from ..bodies.triangulated import TriangulatedBody

__all__ = ["inverse_saturation", "material_coordinates", "material_points"]



def _face_frames(body: TriangulatedBody, face: IntArray) -> tuple[FloatArray, FloatArray]:
    """Origin (n, 3) and frame (n, 3, 3) — columns ``b − a``, ``c − a``, unit normal — of faces."""
    tri = body.triangles[face]
    v = body.vertices
    a, b, c = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
    e1, e2 = b - a, c - a
    nrm = np.cross(e1, e2)
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    return a, np.stack([e1, e2, nrm], axis=2)


def material_coordinates(
    body: TriangulatedBody, points: FloatArray, *, hint: IntArray | None = None
) -> tuple[IntArray, FloatArray]:
    """Body-material coordinates of ``points`` (n, 3) [m]: ``(face (n,), coords (n, 3))``.

    ``face`` is the closest triangle, ``coords = (s, t, w)`` with
    ``x = a + s (b − a) + t (c − a) + w n`` in that triangle's corners ``a, b, c`` and unit normal
    ``n`` (``s, t`` dimensionless, ``w`` [m]). ``hint`` (n,) warm-starts the closest-face search.
    """
    x = np.asarray(points, dtype=float)
    face = np.asarray(body.closest_facets(x, hint=hint).face, dtype=np.int64)
    origin, frame = _face_frames(body, face)
    coords = np.linalg.solve(frame, (x - origin)[:, :, None])[:, :, 0]
    return face, np.asarray(coords)


def material_points(body: TriangulatedBody, face: IntArray, coords: FloatArray) -> FloatArray:
    """Points (n, 3) [m] at body-material coordinates ``(face, coords)`` on ``body``
    (the inverse of :func:`material_coordinates` on the body they were taken on)."""
    origin, frame = _face_frames(body, face)
    return np.asarray(origin + np.einsum("nij,nj->ni", frame, coords))


def inverse_saturation(y: FloatArray, delta: float) -> FloatArray:
    """The trial ratio ``r`` whose friction mobilisation is ``φ(r) = y`` (y in [0, 1)) for the
    smoothing ``δ`` of :class:`~.contact.NodalContact`."""
    yy = np.clip(np.asarray(y, dtype=float), 0.0, 1.0 - 1e-15)
    if delta <= 0.0:
        return np.asarray(yy, dtype=float)
    knee = 1.0 - delta
    tail = knee - delta * np.log(np.maximum(1.0 - yy, 1e-300) / delta)
    return np.asarray(np.where(yy <= knee, yy, tail))
