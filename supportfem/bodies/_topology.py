"""Edge structure, orientation repair and vertex merging of triangle meshes.

Used by :class:`supportfem.bodies.triangulated.TriangulatedBody` (re-exported there).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray, IntArray
from ..errors import InvalidInputError

__all__ = ["Topology", "merge_vertices"]


class Topology:
    """Edge structure of a triangle mesh.

    Half-edge ``k`` of triangle ``f`` is the edge opposite corner ``k``, from corner
    ``k + 1`` to corner ``k + 2`` (mod 3).

    Attributes
    ----------
    edges
        (n_edges, 2) sorted vertex pairs of the unique edges.
    edge_count
        (n_edges,) number of triangles using each edge.
    face_edges
        (n_triangles, 3) edge id of each half-edge.
    neighbors
        (n_triangles, 3) triangle across each half-edge (-1 unless the edge has exactly 2).
    same_direction
        (n_edges,) for edges with two triangles: both traverse it the same way (inconsistent).
    """

    def __init__(self, triangles: IntArray, n_vertices: int) -> None:
        t = np.asarray(triangles, dtype=np.int64)
        m = len(t)
        src = t[:, [1, 2, 0]].ravel()
        dst = t[:, [2, 0, 1]].ravel()
        lo, hi = np.minimum(src, dst), np.maximum(src, dst)
        key = lo * np.int64(n_vertices) + hi
        order = np.argsort(key, kind="stable")
        ks = key[order]
        # sort-based unique (np.unique is very slow on large integer arrays in numpy 2.4)
        start = np.flatnonzero(np.concatenate([[True], ks[1:] != ks[:-1]]))
        uniq = ks[start]
        counts = np.diff(np.append(start, len(ks)))
        eid = np.empty(3 * m, dtype=np.int64)
        eid[order] = np.repeat(np.arange(len(uniq)), counts)
        self.n_vertices = int(n_vertices)
        self.edges = np.column_stack([uniq // n_vertices, uniq % n_vertices]).astype(np.int64)
        self.edge_count = counts.astype(np.int64)
        self.face_edges = eid.reshape(m, 3)
        self._order, self._start, self._src = order, start, src
        two = np.flatnonzero(counts == 2)
        h1, h2 = order[start[two]], order[start[two] + 1]
        nb = np.full(3 * m, -1, dtype=np.int64)
        nb[h1] = h2 // 3
        nb[h2] = h1 // 3
        self.neighbors = nb.reshape(m, 3)
        self.same_direction = np.zeros(len(uniq), dtype=bool)
        self.same_direction[two] = src[h1] == src[h2]
        self.closed = bool(np.all(counts == 2))
        self.consistent = bool(np.all(counts <= 2) and not np.any(self.same_direction))

    def edge_triangles(self, edge: int) -> list[int]:
        """Triangles that use edge ``edge``."""
        s = int(self._start[edge])
        return [int(h // 3) for h in self._order[s : s + int(self.edge_count[edge])]]

    def _edge_text(self, e: int) -> str:
        return f"({int(self.edges[e, 0])}, {int(self.edges[e, 1])})"

    def first_problem(self) -> str:
        """A sentence naming the first non-manifold, boundary or inconsistent edge ('' if none)."""
        over = np.flatnonzero(self.edge_count > 2)
        if len(over):
            e = int(over[0])
            tris = ", ".join(str(f) for f in self.edge_triangles(e))
            return f"Got a non-manifold edge {self._edge_text(e)} shared by triangles {tris} instead."
        open_ = np.flatnonzero(self.edge_count == 1)
        if len(open_):
            e = int(open_[0])
            return (
                f"Got an open surface instead: edge {self._edge_text(e)} belongs only to triangle "
                f"{self.edge_triangles(e)[0]} ({len(open_)} boundary edges in total)."
            )
        bad = np.flatnonzero(self.same_direction)
        if len(bad):
            e = int(bad[0])
            f1, f2 = self.edge_triangles(e)
            return (
                f"Got inconsistently oriented triangles {f1} and {f2} instead: both traverse edge "
                f"{self._edge_text(e)} in the same direction; build with check=False and call .oriented()."
            )
        return ""


def _orient(vertices: FloatArray, triangles: IntArray, topo: Topology) -> IntArray:
    """Triangles flipped to a consistent orientation, each component with positive volume."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    over = np.flatnonzero(topo.edge_count > 2)
    if len(over):
        raise InvalidInputError(
            "The 'triangles' parameter must describe a manifold surface to be oriented. " + topo.first_problem()
        )
    m = len(triangles)
    two = np.flatnonzero(topo.edge_count == 2)
    h1 = topo._order[topo._start[two]]
    h2 = topo._order[topo._start[two] + 1]
    f1, f2 = h1 // 3, h2 // 3
    rel = topo.same_direction[two].astype(np.int64) + 1  # 1: consistent, 2: must differ in flip
    graph = coo_matrix(
        (np.concatenate([rel, rel]), (np.concatenate([f1, f2]), np.concatenate([f2, f1]))), shape=(m, m)
    ).tocsr()
    n_comp, labels = connected_components(graph, directed=False)
    flip = np.zeros(m, dtype=bool)
    for comp in range(n_comp):
        root = int(np.flatnonzero(labels == comp)[0])
        order, pred = breadth_first_order(graph, root, directed=False, return_predecessors=True)
        kids = order[1:]
        r = np.asarray(graph[pred[kids], kids]).ravel() == 2
        for node, parent, differ in zip(kids.tolist(), pred[kids].tolist(), r.tolist(), strict=True):
            flip[node] = flip[parent] ^ differ
    tri = np.array(triangles, dtype=np.int64)
    tri[flip] = tri[flip][:, ::-1]
    if not Topology(tri, topo.n_vertices).consistent:
        raise InvalidInputError(
            "The 'triangles' parameter must describe an orientable surface. Got a non-orientable "
            "(Möbius-like) surface instead."
        )
    a, b, c = vertices[tri[:, 0]], vertices[tri[:, 1]], vertices[tri[:, 2]]
    vol = np.bincount(labels, weights=np.einsum("ij,ij->i", a, np.cross(b, c)), minlength=n_comp)
    inward = vol[labels] < 0.0
    tri[inward] = tri[inward][:, ::-1]
    return tri


def merge_vertices(points: ArrayLike, tol: float) -> tuple[FloatArray, IntArray]:
    """Merge points closer than ``tol`` [m] (transitively).

    Returns the kept points (in order of first occurrence, each the first of its group) and
    the (n,) index of every input point among them.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    x = np.asarray(points, dtype=float)
    n = len(x)
    pairs = cKDTree(x).query_pairs(tol, output_type="ndarray") if tol > 0 else np.empty((0, 2), dtype=np.int64)
    if len(pairs) == 0:
        return x.copy(), np.arange(n, dtype=np.int64)
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(g, directed=False)
    first = np.full(labels.max() + 1, n, dtype=np.int64)
    np.minimum.at(first, labels, np.arange(n))
    rank = np.empty(len(first), dtype=np.int64)
    order = np.argsort(first)
    rank[order] = np.arange(len(first))
    return x[first[order]], rank[labels]
