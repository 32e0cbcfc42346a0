"""Surface-calculus and argument helpers shared by the metric modules (private).

Everything here works on a triangulated surface in 3-D: ``positions`` (n, 3) [m] and
``triangles`` (m, 3) node indices. The pressure field is the P1 (piecewise-linear)
interpolant of nodal values; on each flat triangle its surface gradient is a constant
vector lying in the triangle's plane.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._typing import BoolArray, FloatArray, IntArray
from .._validation import check_array, fail

__all__ = [
    "as_mask",
    "as_nodal",
    "as_positions",
    "as_triangles",
    "as_vectors",
    "lift_direction",
    "lumped_areas",
    "node_zone_weights",
    "triangle_areas",
    "triangle_gradients",
]


# -- argument checks ---------------------------------------------------------------------
def as_positions(value: ArrayLike, name: str = "positions") -> FloatArray:
    """(n, 3) float array of points [m]."""
    return np.asarray(check_array(value, name, shape=(None, 3)), dtype=np.float64)


def as_vectors(value: ArrayLike, name: str, n: int | None) -> FloatArray:
    """(n, 3) float array of vectors (normals, forces, displacements); ``n = None``: any length."""
    return np.asarray(check_array(value, name, shape=(n, 3)), dtype=np.float64)


def as_nodal(value: ArrayLike, name: str, n: int | None, *, nonnegative: bool = False) -> FloatArray:
    """(n,) float array of nodal values (``n = None``: any length); ``nonnegative`` rejects negative entries."""
    arr = np.asarray(check_array(value, name, shape=(n,)), dtype=np.float64)
    if nonnegative and arr.size and float(arr.min()) < 0.0:
        raise fail(name, "non-negative everywhere", f"a minimum of {float(arr.min()):g}")
    return arr


def as_triangles(value: ArrayLike, n_nodes: int, name: str = "triangles") -> IntArray:
    """(m, 3) int array of node indices, each in ``[0, n_nodes)``."""
    raw = np.asarray(value)
    if raw.size == 0:
        raw = raw.reshape(0, 3)
    if raw.dtype.kind == "f":
        if not np.all(np.isfinite(raw)) or not np.all(raw == np.round(raw)):
            raise fail(name, "an integer array of node indices", "non-integer values")
    elif raw.dtype.kind not in "iu":
        raise fail(name, "an integer array of node indices", f"dtype {raw.dtype}")
    tri = np.asarray(check_array(raw, name, shape=(None, 3), dtype=np.int64), dtype=np.int64)
    if tri.size and (int(tri.min()) < 0 or int(tri.max()) >= n_nodes):
        raise fail(name, f"node indices in [0, {n_nodes})", f"indices in [{int(tri.min())}, {int(tri.max())}]")
    return tri


def as_mask(value: ArrayLike | None, name: str, n: int) -> BoolArray:
    """(n,) boolean mask; ``None`` means every node."""
    if value is None:
        return np.ones(n, dtype=bool)
    raw = np.asarray(value)
    if raw.dtype != np.bool_:
        raise fail(name, f"a boolean mask of shape ({n},)", f"an array of dtype {raw.dtype}")
    if raw.shape != (n,):
        raise fail(name, f"a boolean mask of shape ({n},)", f"shape {raw.shape}")
    return np.asarray(raw, dtype=bool)


def lift_direction(value: ArrayLike, name: str = "lift_direction") -> FloatArray:
    """The unit vector along ``value`` (3,); a zero vector is rejected."""
    d = np.asarray(check_array(value, name, shape=(3,)), dtype=np.float64)
    norm = float(np.linalg.norm(d))
    if norm == 0.0:
        raise fail(name, "a non-zero 3-vector", value)
    return d / norm


# -- surface calculus --------------------------------------------------------------------
def triangle_areas(positions: FloatArray, triangles: IntArray) -> FloatArray:
    """(m,) areas of the flat triangles [m²]: ``|(x1 − x0) × (x2 − x0)| / 2``."""
    x0 = positions[triangles[:, 0]]
    cross = np.cross(positions[triangles[:, 1]] - x0, positions[triangles[:, 2]] - x0)
    return np.asarray(0.5 * np.linalg.norm(cross, axis=1), dtype=np.float64)


def lumped_areas(positions: FloatArray, triangles: IntArray) -> FloatArray:
    """(n,) lumped nodal areas ``a_i = Σ_{T ∋ i} |T| / 3`` [m²] (the row sums of the P1 mass matrix)."""
    areas = triangle_areas(positions, triangles)
    out = np.zeros(len(positions))
    for k in range(3):
        np.add.at(out, triangles[:, k], areas / 3.0)
    return out


def triangle_gradients(positions: FloatArray, triangles: IntArray, values: FloatArray) -> FloatArray:
    """(m, 3) surface gradient of the P1 interpolant of nodal ``values`` on each triangle.

    With edges ``e1 = x1 − x0``, ``e2 = x2 − x0`` and value increments ``δ1 = v1 − v0``,
    ``δ2 = v2 − v0``, the gradient is the unique vector ``g = α e1 + β e2`` of the triangle
    plane with ``g·e1 = δ1`` and ``g·e2 = δ2``, i.e. ``[α, β] = M⁻¹ [δ1, δ2]`` with the Gram
    matrix ``M = [[e1·e1, e1·e2], [e1·e2, e2·e2]]``. Units: [values]/m. Degenerate triangles
    (``det M = 0``) get a zero gradient.
    """
    x0 = positions[triangles[:, 0]]
    e1 = positions[triangles[:, 1]] - x0
    e2 = positions[triangles[:, 2]] - x0
    d1 = values[triangles[:, 1]] - values[triangles[:, 0]]
    d2 = values[triangles[:, 2]] - values[triangles[:, 0]]
    m11 = np.einsum("ij,ij->i", e1, e1)
    m12 = np.einsum("ij,ij->i", e1, e2)
    m22 = np.einsum("ij,ij->i", e2, e2)
    det = m11 * m22 - m12 * m12
    ok = det > 1e-14 * np.maximum(m11 * m22, np.finfo(float).tiny)
    safe = np.where(ok, det, 1.0)
    alpha = np.where(ok, (m22 * d1 - m12 * d2) / safe, 0.0)
    beta = np.where(ok, (m11 * d2 - m12 * d1) / safe, 0.0)
    return np.asarray(alpha[:, None] * e1 + beta[:, None] * e2, dtype=np.float64)


def node_zone_weights(
    positions: FloatArray, triangles: IntArray, element_zones: IntArray, n_zones: int
) -> FloatArray:
    """(n, n_zones) share of each node's lumped area that lies in each zone.

    ``w[i, z] = Σ_{T ∋ i, zone(T) = z} |T| / Σ_{T ∋ i} |T|``; the rows sum to one for every
    node that touches a non-degenerate triangle (else the row is zero), so ``a_i w[i, z]``
    splits any nodal area ``a_i`` between the zones and zone sums add up to the belt total.
    """
    areas = triangle_areas(positions, triangles)
    share = np.zeros((len(positions), n_zones))
    for k in range(3):
        np.add.at(share, (triangles[:, k], element_zones), areas)
    total = share.sum(axis=1, keepdims=True)
    return np.asarray(np.divide(share, total, out=np.zeros_like(share), where=total > 0.0), dtype=np.float64)

