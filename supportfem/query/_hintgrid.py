"""A uniform grid that proposes a nearby face for any point (the start of a cold query).

Each cell holds a triangle whose centroid lies in it; empty cells take the triangle of the
nearest non-empty cell (Euclidean distance transform). Points outside the grid use the
nearest boundary cell. The proposal is only a starting face for the walk of
:class:`supportfem.query._closest.ClosestPointIndex`: exactness never depends on it.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import distance_transform_edt

from .._typing import FloatArray, IntArray

__all__ = ["HintGrid"]


_MAX_CELLS = 300_000


class HintGrid:
    """Face proposals on a uniform grid.

    Parameters
    ----------
    centroids
        (m, 3) triangle centroids [m].
    cell
        Requested cell size [m] (enlarged to keep at most 300 000 cells).
    margin
        Extent of the grid beyond the bounding box of the centroids [m].
    """

    def __init__(self, centroids: FloatArray, cell: float, margin: float) -> None:
        lo = centroids.min(axis=0) - margin
        hi = centroids.max(axis=0) + margin
        span = hi - lo
        cell = max(cell, float(np.prod(span) / _MAX_CELLS) ** (1.0 / 3.0))
        shape = np.maximum(np.ceil(span / cell).astype(np.int64), 1)
        ijk = np.minimum(((centroids - lo) / cell).astype(np.int64), shape - 1)
        flat = np.ravel_multi_index(tuple(ijk.T), tuple(shape))
        face = np.full(int(np.prod(shape)), -1, dtype=np.int64)
        face[flat] = np.arange(len(centroids))
        empty = (face < 0).reshape(tuple(shape))
        if np.any(empty):
            near = distance_transform_edt(empty, return_distances=False, return_indices=True)
            src = np.ravel_multi_index(tuple(near), tuple(shape)).ravel()
            face = face[src]
        self.lo = lo
        self.cell = cell
        self.shape = shape
        self.face = face

    def propose(self, x: FloatArray) -> IntArray:
        """(n,) a face near each of the points ``x`` (3, n) [m]."""
        ijk = ((x.T - self.lo) / self.cell).astype(np.int64)
        np.clip(ijk, 0, self.shape - 1, out=ijk)
        flat = (ijk[:, 0] * self.shape[1] + ijk[:, 1]) * self.shape[2] + ijk[:, 2]
        out: IntArray = self.face[flat]
        return out
