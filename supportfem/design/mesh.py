"""The flat belt pattern and its triangulation.

The pattern lives in the plane of the unstretched fabric with coordinates ``(u, v)`` [m]:
``u`` runs along the band (around the body), ``v`` across it (up, once worn), the mid-line at
``v = 0``. A closed loop identifies the seam ``u = L`` with ``u = 0``.

:class:`PatternMesh` is the contract between pattern generators (:class:`Band` here, the
belt patterns of :mod:`supportfem.design`) and the solver: a scikit-fem ``MeshTri`` of the
unrolled pattern plus the map that merges seam nodes.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from skfem import MeshTri

from .._typing import FloatArray, IntArray
from .._validation import check_positive, fail
from ..errors import InvalidInputError

__all__ = ["BYTES_PER_ELEMENT", "MAX_PATTERN_ELEMENTS", "Band", "PatternMesh", "check_mesh_size"]


#: Largest pattern triangulation :meth:`Band.mesh` and :meth:`BeltPattern.mesh` build. A solve
#: needs about :data:`BYTES_PER_ELEMENT` per triangle, so the limit (~8 GB) keeps a solve on a
#: workstation; ``element_size=1e-4`` on a 10 cm band (~17 million triangles, ~270 GB) is refused
#: before anything is allocated instead of running the machine out of memory.
MAX_PATTERN_ELEMENTS = 500_000

#: Estimated peak memory of :func:`supportfem.solve_wearing` per pattern triangle [bytes]: the
#: resident-set growth measured on a 0.85 × 0.10 m band on a cylinder was 8.4 kB (1,700
#: triangles), 8.7 kB (6,800) and 12.9 kB (27,200) per triangle (it grows with the fill of the
#: sparse factorisation); rounded up.
BYTES_PER_ELEMENT = 16_000


def check_mesh_size(n_elements: float, element_size: float, *, area: float, what: str) -> None:
    """Refuse a pattern mesh of more than :data:`MAX_PATTERN_ELEMENTS` triangles.

    ``n_elements`` is the (estimated) triangle count at ``element_size`` [m] — a float, so an
    absurd element size cannot overflow it; ``area`` [m²] is the area the triangles cover
    (``n ≈ 2 area / h²`` gives the smallest element size within the limit) and ``what`` names
    the pattern in the message.
    """
    if n_elements <= MAX_PATTERN_ELEMENTS:
        return
    memory = n_elements * BYTES_PER_ELEMENT
    h_min = math.sqrt(2.0 * area / MAX_PATTERN_ELEMENTS)
    if not math.isfinite(n_elements):
        count, need = "more than 1e308", "more memory than any computer has"
    else:
        count = f"{n_elements:,.0f}" if n_elements < 1e15 else f"{n_elements:.3g}"
        need = f"about {_bytes(memory)} of memory"
    limit_gb = MAX_PATTERN_ELEMENTS * BYTES_PER_ELEMENT / 1e9
    raise InvalidInputError(
        f"The 'element_size' parameter must give at most {MAX_PATTERN_ELEMENTS:,} triangles on {what} "
        f"(supportfem.design.mesh.MAX_PATTERN_ELEMENTS, about {limit_gb:.0f} GB for a solve). "
        f"Got element_size={element_size:g} m instead, which makes about {count} triangles and "
        f"needs {need}. Use element_size >= {h_min:.2g} m (pressure maps are usually "
        "computed at 5-15 mm)."
    )


def ceil_count(x: float) -> float:
    """``ceil(x)`` as a float; ``x`` itself when it is too large (or infinite) to round."""
    return float(math.ceil(x)) if x < 1e15 else x


def _bytes(n: float) -> str:
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n / 1e3:.3g} kB"


@dataclass(frozen=True)
class PatternMesh:
    """A triangulated flat pattern.

    Attributes
    ----------
    mesh
        The unrolled scikit-fem ``MeshTri`` (seam nodes duplicated), coordinates ``(u, v)`` [m].
    node_map
        (mesh.nvertices,) index of each mesh vertex among the unique nodes (seam merged).
    closed
        Whether the pattern is a closed loop.
    length
        Unstretched length along ``u`` [m] (the loop length when closed).
    node_sets
        Named sets of unique node indices: ``"lower"``, ``"upper"`` edges, and for open
        patterns ``"start"`` (u = 0) and ``"end"`` (u = length).
    element_zones
        (n_elements,) integer zone id of every triangle; ``zone_names[id]`` names it.
    zone_names
        Names of the zones.
    """

    mesh: MeshTri
    node_map: IntArray
    closed: bool
    length: float
    node_sets: Mapping[str, IntArray] = field(default_factory=dict)
    element_zones: IntArray | None = None
    zone_names: tuple[str, ...] = ("band",)

    @property
    def n_nodes(self) -> int:
        """Number of unique nodes."""
        return int(self.node_map.max()) + 1

    @property
    def triangles(self) -> IntArray:
        """(n_elements, 3) triangles as unique node indices."""
        return np.asarray(self.node_map[self.mesh.t.T], dtype=np.int64)

    @property
    def points(self) -> FloatArray:
        """(n_nodes, 2) pattern coordinates ``(u, v)`` of the unique nodes [m]."""
        _, first = np.unique(self.node_map, return_index=True)
        return np.asarray(self.mesh.p.T[first], dtype=float)

    @property
    def zones(self) -> IntArray:
        """(n_elements,) zone ids (all zero when the pattern has one zone)."""
        if self.element_zones is None:
            return np.zeros(self.mesh.nelements, dtype=np.int64)
        return self.element_zones


def _structured(length: float, width: float, element_size: float) -> MeshTri:
    nu = max(3, int(np.ceil(length / element_size - 1e-9)))
    nv = max(1, int(np.ceil(width / element_size - 1e-9)))
    us = np.linspace(0.0, length, nu + 1)
    vs = np.linspace(-0.5 * width, 0.5 * width, nv + 1)
    return MeshTri.init_tensor(us, vs)


def mapped_loop_mesh(u: FloatArray, lower: FloatArray, width: FloatArray, rows: int,
                     length: float) -> tuple[MeshTri, IntArray]:
    """Structured triangulation of a band of varying width over the columns ``u`` (k,) [m].

    Column ``j`` runs from ``lower[j]`` to ``lower[j] + width[j]`` [m] in ``rows`` equal
    divisions. Each quad is split along its shorter diagonal (ties: the diagonal mirrored about
    ``u = length/2``). Returns the mesh (not seam-merged) and the (k, rows + 1) node numbers of
    the grid.
    """
    nu, nv, L = len(u) - 1, rows, length
    lo, wid = lower, width
    t = np.arange(nv + 1) / nv
    uu = np.repeat(u, nv + 1)
    vv = (lo[:, None] + wid[:, None] * t[None, :]).ravel()
    node = np.arange((nu + 1) * (nv + 1)).reshape(nu + 1, nv + 1)
    a, b = node[:-1, :-1].ravel(), node[1:, :-1].ravel()
    c, d = node[1:, 1:].ravel(), node[:-1, 1:].ravel()
    len_ac = np.hypot(uu[c] - uu[a], vv[c] - vv[a])
    len_bd = np.hypot(uu[d] - uu[b], vv[d] - vv[b])
    left = 0.5 * (uu[a] + uu[b]) < 0.5 * L
    tie = np.abs(len_ac - len_bd) <= 1e-9 * np.maximum(len_ac, len_bd)
    use_ac = np.where(tie, left, len_ac < len_bd)
    tri1 = np.where(use_ac[:, None], np.stack([a, b, c], 1), np.stack([a, b, d], 1))
    tri2 = np.where(use_ac[:, None], np.stack([a, c, d], 1), np.stack([b, c, d], 1))
    tris = np.empty((2 * len(a), 3), dtype=np.int64)
    tris[0::2], tris[1::2] = tri1, tri2
    m = MeshTri(np.vstack([uu, vv]), np.ascontiguousarray(tris.T))
    return m, node


def mirrored_columns(d: FloatArray, length: float) -> FloatArray:
    """The u [m] at the distances ``d`` (k,) (sorted, from 0) from the front centre, on both sides.

    ``u = L/2 ∓ d`` for a loop of ``length`` L: (2k − 1,) sorted values, ``u = L/2`` once.
    """
    c = 0.5 * length
    return np.concatenate([c - d[::-1], c + d[1:]])


def mirrored_loop_mesh(
    *,
    length: float,
    element_size: float,
    widest: float,
    required_breaks: FloatArray,
    all_breaks: FloatArray,
    lower_edge: Callable[[FloatArray], FloatArray],
    width_at: Callable[[FloatArray], FloatArray],
    zone_ids: Callable[[FloatArray], IntArray],
    zone_names: tuple[str, ...],
) -> PatternMesh:
    """The mapped triangulation of a loop pattern mirror-symmetric about ``u = L/2``, seam merged.

    Columns, as distances from the front centre in [0, L/2]: ``required_breaks`` (sorted, the
    profile's section and closure ends), those of ``all_breaks`` farther than ``h/2`` from every
    required one, and a uniform subdivision with spacing ≤ ``h = element_size`` [m] between them;
    mirrored to both sides by :func:`mirrored_columns`. Rows: ``ceil(widest / h)`` equal divisions
    of ``[lower_edge(u), lower_edge(u) + width_at(u)]`` (callables of (k,) u [m] → (k,) [m]) in
    every column (:func:`mapped_loop_mesh`). ``element_zones`` are ``zone_ids`` of the element
    centroids' ``u``; ``node_sets`` the ``"lower"`` (row 0) and ``"upper"`` (last row) edges. The
    size is checked by :func:`check_mesh_size` before anything is built.
    """
    h, L = element_size, length
    # columns: L/h plus at most two extra per section boundary; rows: widest/h
    columns = ceil_count(L / h) + 2.0 * len(all_breaks)
    check_mesh_size(2.0 * columns * ceil_count(widest / h - 1e-9), h, area=L * widest,
                    what=f"a belt pattern of loop length {L:g} m and width up to {widest:g} m")
    optional = np.setdiff1d(all_breaks, required_breaks)
    keep = [x for x in optional if np.min(np.abs(required_breaks - x)) > 0.5 * h]
    breaks = np.unique(np.concatenate([required_breaks, np.asarray(keep, dtype=float)]))
    cols = [np.array([0.0])]
    for lo, hi in itertools.pairwise(breaks):
        n = max(1, math.ceil((hi - lo) / h - 1e-9))
        cols.append(np.linspace(lo, hi, n + 1)[1:])
    u = mirrored_columns(np.concatenate(cols), L)
    nv = max(1, math.ceil(widest / h - 1e-9))
    m, node = mapped_loop_mesh(u, lower_edge(u), width_at(u), nv, L)
    node_map = merge_seam(m, L)
    centroid_u = m.p[0, m.t].mean(axis=0)
    lower = np.unique(node_map[node[:, 0]])
    upper = np.unique(node_map[node[:, -1]])
    return PatternMesh(
        mesh=m,
        node_map=node_map,
        closed=True,
        length=L,
        node_sets={"lower": lower, "upper": upper},
        element_zones=zone_ids(centroid_u),
        zone_names=zone_names,
    )


def merge_seam(mesh: MeshTri, length: float) -> IntArray:
    """Node map that identifies vertices at ``u = length`` with those at ``u = 0`` (same ``v``)."""
    p = mesh.p
    scale = max(float(np.ptp(p[1])), length) * 1e-9
    left = np.flatnonzero(np.abs(p[0]) < scale)
    right = np.flatnonzero(np.abs(p[0] - length) < scale)
    if len(left) != len(right):
        raise fail("pattern", "a mesh with matching nodes on both seam edges", f"{len(left)} vs {len(right)} nodes")
    order_l = left[np.argsort(p[1, left])]
    order_r = right[np.argsort(p[1, right])]
    if np.max(np.abs(p[1, order_l] - p[1, order_r]), initial=0.0) > scale:
        raise fail("pattern", "seam nodes at matching v", "mismatched seam nodes")
    target = np.arange(mesh.nvertices)
    target[order_r] = order_l
    keep = np.setdiff1d(np.arange(mesh.nvertices), order_r)
    renum = np.full(mesh.nvertices, -1, dtype=np.int64)
    renum[keep] = np.arange(len(keep))
    return np.asarray(renum[target], dtype=np.int64)


def edge_node_sets(mesh: MeshTri, node_map: IntArray, length: float, closed: bool) -> dict[str, IntArray]:
    """The ``lower``/``upper`` boundary nodes (and ``start``/``end`` for open patterns)."""
    bnodes = np.unique(mesh.facets[:, mesh.boundary_facets()].ravel())
    p = mesh.p
    tol = 1e-9 * max(length, 1.0)
    sets: dict[str, IntArray] = {}
    at_start = np.abs(p[0, bnodes]) < tol
    at_end = np.abs(p[0, bnodes] - length) < tol
    interior_u = ~(at_start | at_end) if not closed else np.ones(len(bnodes), bool)
    # lower / upper: boundary nodes below / above the local mid-line (v < 0 / v > 0)
    lower = bnodes[(p[1, bnodes] < 0.0) & interior_u]
    upper = bnodes[(p[1, bnodes] > 0.0) & interior_u]
    sets["lower"] = np.unique(node_map[lower])
    sets["upper"] = np.unique(node_map[upper])
    if not closed:
        sets["start"] = np.unique(node_map[bnodes[at_start]])
        sets["end"] = np.unique(node_map[bnodes[at_end]])
    return sets


@dataclass(frozen=True)
class Band:
    """A rectangular band: unstretched ``length`` × ``width`` [m].

    ``closed=True`` (default) makes a loop whose seam joins ``u = length`` to ``u = 0``; an open
    band has two ends, each clamped or loaded (see :func:`supportfem.solve_wearing`).
    """

    length: float
    width: float
    closed: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", check_positive(self.length, "length"))
        object.__setattr__(self, "width", check_positive(self.width, "width"))
        if not isinstance(self.closed, bool):
            raise fail("closed", "a bool", self.closed)

    def mesh(self, element_size: float) -> PatternMesh:
        """Triangulate the band with right triangles of leg ≈ ``element_size`` [m]."""
        h = check_positive(element_size, "element_size")
        if h > self.width:
            raise fail("element_size", f"at most the band width {self.width:g} m", element_size)
        if h > self.length / 3.0:
            raise fail("element_size", f"at most a third of the band length ({self.length / 3:g} m)", element_size)
        estimate = 2.0 * max(3.0, ceil_count(self.length / h - 1e-9)) * max(1.0, ceil_count(self.width / h - 1e-9))
        check_mesh_size(estimate, h, area=self.length * self.width, what=f"a {self.length:g} m x {self.width:g} m band")
        m = _structured(self.length, self.width, h)
        if self.closed:
            node_map = merge_seam(m, self.length)
        else:
            node_map = np.arange(m.nvertices, dtype=np.int64)
        return PatternMesh(
            mesh=m,
            node_map=node_map,
            closed=self.closed,
            length=self.length,
            node_sets=edge_node_sets(m, node_map, self.length, self.closed),
        )
