"""Nested-dissection fill-reducing ordering of a sparse symmetric pattern (for SuperLU).

:func:`nested_dissection_ordering` works on the graph of ``A`` alone: the pattern is compressed to
3-dof nodes when it consists of full 3 × 3 blocks (the membrane's node blocks), separators are
levels of breadth-first distances (from a pseudo-peripheral node, from each free edge of a strip,
and along a ring after the first cut — for a closed belt a level is two short columns), every
subdomain of a depth is split in one vectorised pass at its smallest balanced level, and leaves
of up to ``leaf`` nodes keep their natural order. On belt rings (long, narrow, closed strips)
these level separators are short, so the factor has little fill.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

from .._typing import IntArray
from ._sparse import as_canonical_csr

__all__ = ["nested_dissection_ordering"]


def _node_graph(a: sp.csr_matrix, block: int = 3) -> tuple[sp.csr_matrix, int]:
    """The adjacency (symmetric, no diagonal) of ``a``'s pattern compressed to ``block``-dof nodes.

    ``a`` is canonical CSR. The compression (dof ``i`` belongs to node ``i // block``) is used only
    when the pattern is made of full ``block × block`` blocks; otherwise the dof graph is
    returned with ``block = 1``.
    """
    n = a.shape[0]
    indptr = a.indptr.astype(np.int64)
    indices = a.indices.astype(np.int64)
    full = block > 1 and n % block == 0 and n > 0
    if full:
        length = np.diff(indptr)
        nrow = length.reshape(-1, block)
        full = bool(np.all(nrow == nrow[:, :1]) and np.all(length % block == 0))
    if full:
        runs = indices.reshape(-1, block)
        full = bool(np.all(runs[:, 0] % block == 0) and np.all(runs - runs[:, :1] == np.arange(block)))
    if full:
        rows = np.repeat(np.arange(n, dtype=np.int64) % block, length)
        head = indices[rows == 0]
        full = all(np.array_equal(head, indices[rows == r]) for r in range(1, block))
    if full:
        g = sp.csr_matrix(
            (np.ones(len(head) // block), head[::block] // block, indptr[::block] // (block * block)),
            shape=(n // block, n // block),
        )
    else:
        block = 1
        g = sp.csr_matrix((np.ones(len(indices)), indices, indptr), shape=(n, n))
    g = sp.csr_matrix(g + g.T)  # the pattern of a + aᵀ
    g.setdiag(0)
    g.eliminate_zeros()
    g.sort_indices()
    g.data[:] = 1.0
    return g, block


def _bfs_levels(g: sp.csr_matrix, sources: IntArray) -> IntArray:
    """Breadth-first distance of every vertex of ``g`` from the set ``sources`` (−1: unreachable)."""
    n = g.shape[0]
    k = len(sources)
    if k == 1:
        h, root = g, int(sources[0])
    else:  # a super-source n with arcs to the sources (g is symmetric: a directed search suffices)
        h = sp.csr_matrix(
            (np.ones(g.nnz + k), np.concatenate([g.indices, sources]), np.concatenate([g.indptr, [g.nnz + k]])),
            shape=(n + 1, n + 1),
        )
        root = n
    order, pred = csgraph.breadth_first_order(h, root, directed=True, return_predecessors=True)
    dist = np.full(h.shape[0], -1, dtype=np.int64)
    # in BFS order the position of a vertex's predecessor never decreases: levels are runs
    pos = np.empty(h.shape[0], dtype=np.int64)
    pos[order] = np.arange(len(order))
    ppos = pos[pred[order[1:]]]
    level, start, end = 0, 0, 1
    while start < len(order):
        dist[order[start:end]] = level
        nxt = 1 + int(np.searchsorted(ppos, end, side="left"))
        start, end, level = end, nxt, level + 1
    out = dist[:n]
    return out - 1 if k > 1 else out


def _pseudo_peripheral(g: sp.csr_matrix, deg: IntArray, start: int) -> IntArray:
    """BFS levels from a pseudo-peripheral vertex of ``start``'s component (George–Liu)."""
    d = _bfs_levels(g, np.array([start]))
    for _ in range(5):
        ecc = int(d.max())
        last = np.flatnonzero(d == ecc)
        cand = int(last[np.argmin(deg[last])])
        d2 = _bfs_levels(g, np.array([cand]))
        if int(d2.max()) <= ecc:
            break
        d = d2
    return d


def _level_functions(g: sp.csr_matrix) -> list[IntArray]:
    """Breadth-first distance functions whose level sets are the candidate separators.

    From a pseudo-peripheral vertex; from each connected run of boundary vertices (degree below
    the median: the free edges of a membrane); and, in the graph without the middle level of the
    first function, from each side of that level (for a ring: the distance along the ring).
    """
    n = g.shape[0]
    deg = np.diff(g.indptr).astype(np.int64)
    rows = np.repeat(np.arange(n, dtype=np.int64), deg)
    funcs: list[IntArray] = []
    d0 = _pseudo_peripheral(g, deg, int(np.argmin(deg)))
    funcs.append(d0)
    low = np.flatnonzero(deg < np.median(deg))
    if len(low) > 2:
        nc, lab = csgraph.connected_components(g[low][:, low], directed=False)
        sizes = np.bincount(lab, minlength=nc)
        for c in np.argsort(-sizes)[:4]:
            if sizes[c] > 2:
                funcs.append(_bfs_levels(g, low[lab == c]))
    reach = d0 >= 0
    if reach.all() and int(d0.max()) >= 2:
        cnt = np.bincount(d0)
        k = int(np.searchsorted(np.cumsum(cnt), n / 2))
        sep = d0 == k
        keep = np.flatnonzero(~sep)
        new = np.full(n, -1, dtype=np.int64)
        new[keep] = np.arange(len(keep))
        h = g[keep][:, keep]
        near = np.zeros(n, dtype=bool)
        near[g.indices[sep[rows]]] = True
        near &= ~sep
        side = np.flatnonzero(near)
        nc, lab = csgraph.connected_components(g[side][:, side], directed=False)
        for c in range(min(nc, 4)):
            dk = _bfs_levels(h, new[side[lab == c]])
            f = np.full(n, -1, dtype=np.int64)
            f[keep] = dk
            # -1 (unusable) on the removed level: only valid on subsets of the graph without it
            funcs.append(f)
    return funcs


def _nested_dissection(g: sp.csr_matrix, *, leaf: int = 8, window: float = 0.3) -> IntArray:
    """A nested-dissection ordering (new → old vertex) of the symmetric graph ``g``.

    Level-synchronous: every subdomain of one generation is split at once (numpy segment
    operations) by the level set of one of the distance functions of :func:`_level_functions`
    (a level set of a breadth-first distance is a vertex separator of every vertex subset) that
    minimises ``|S| / (4 |A| |B| / (|A| + |B|)²)`` with ``|A|, |B| ≥ (1/2 − window)·n``. The parts
    are numbered first, the separator last; subdomains of at most ``leaf`` vertices keep their
    natural order.
    """
    n = g.shape[0]
    perm = np.empty(n, dtype=np.int64)
    if n == 0:
        return perm
    funcs = np.array(_level_functions(g), dtype=np.int64)
    # active vertices sorted by subdomain; each subdomain owns positions [lo, lo + size)
    act = np.arange(n, dtype=np.int64)
    sid = np.zeros(n, dtype=np.int64)
    lo = np.zeros(1, dtype=np.int64)
    fresh = np.zeros(n, dtype=bool)  # subdomain got a local function last round
    while len(act):
        m = len(lo)
        k = funcs.shape[0]
        size = np.bincount(sid, minlength=m)
        starts = np.concatenate([[0], np.cumsum(size)[:-1]])
        rank = np.arange(len(act)) - starts[sid]  # rank of a vertex within its subdomain
        small = size <= leaf
        # segments: (function, subdomain) pairs, levels of each segment in a contiguous run
        f = funcs[:, act]
        fmin = np.minimum.reduceat(f, starts, axis=1).ravel()
        fmax = np.maximum.reduceat(f, starts, axis=1).ravel()
        valid = (fmin >= 0) & np.tile(~small, k)
        rng = np.where(valid, fmax - fmin + 1, 1)
        off = np.concatenate([[0], np.cumsum(rng)[:-1]])
        segv = (np.arange(k)[:, None] * m + sid[None, :]).ravel()
        fv = f.ravel()
        okv = valid[segv]
        key = off[segv[okv]] + fv[okv] - fmin[segv[okv]]
        cnt = np.bincount(key, minlength=int(off[-1] + rng[-1]))
        seg = np.repeat(np.arange(k * m), rng)
        before = np.cumsum(cnt) - cnt
        na = before - before[off][seg]
        ns = np.tile(size, k)[seg]
        nb = ns - na - cnt
        tot = np.maximum(na + nb, 1).astype(float)
        bal = 4.0 * na * nb / tot**2
        inside = (na >= (0.5 - window) * ns) & (nb >= (0.5 - window) * ns)
        cost = np.where(inside, cnt / np.maximum(bal, 1e-300), 1e12 + np.abs(na - nb))
        cost = np.where((na > 0) & (nb > 0) & valid[seg], cost, np.inf)
        segmin = np.minimum.reduceat(cost, off).reshape(k, m)
        bfun = np.argmin(segmin, axis=0)
        best = segmin[bfun, np.arange(m)]
        bseg = bfun * m + np.arange(m)
        hit = np.flatnonzero(cost == segmin.ravel()[seg])
        hs, hi = np.unique(seg[hit], return_index=True)
        first = np.zeros(k * m, dtype=np.int64)
        first[hs] = hit[hi]
        blev = first[bseg] - off[bseg] + fmin[bseg]
        stuck = ~small & ~np.isfinite(best)
        # stuck twice (a local function did not split it either): a leaf
        retry = stuck & ~np.bincount(sid, weights=fresh[act], minlength=m).astype(bool)
        # vertex part: 0 left, 1 right, 2 separator, 3 leaf (small or stuck), 4 retry
        part = np.full(len(act), 3, dtype=np.int64)
        vs = np.isfinite(best)[sid]
        fvert = f[bfun[sid], np.arange(len(act))]
        lv = blev[sid]
        part = np.where(vs, np.where(fvert < lv, 0, np.where(fvert > lv, 1, 2)), part)
        part[retry[sid]] = 4
        # sizes of the parts and their position ranges
        ca = np.bincount(sid, weights=part == 0, minlength=m).astype(np.int64)
        cb = np.bincount(sid, weights=part == 1, minlength=m).astype(np.int64)
        # finished vertices: leaves (rank order) and separators (after both parts)
        done_leaf = part == 3
        perm[lo[sid[done_leaf]] + rank[done_leaf]] = act[done_leaf]
        is_sep = part == 2
        if is_sep.any():
            # rank within the separator, stable
            srt = np.flatnonzero(is_sep)
            ssid = sid[srt]
            sstart = np.concatenate([[0], np.cumsum(np.bincount(ssid, minlength=m))[:-1]])
            srank = np.arange(len(srt)) - sstart[ssid]
            perm[lo[ssid] + ca[ssid] + cb[ssid] + srank] = act[srt]
        # new subdomains: left (2s), right (2s+1), retry (2s, whole subdomain)
        keep = (part == 0) | (part == 1) | (part == 4)
        child = 2 * sid + (part == 1)
        new_lo_full = np.where(part == 1, lo[sid] + ca[sid], lo[sid])
        nact = act[keep]
        nchild = child[keep]
        nlo_v = new_lo_full[keep]
        nretry = part[keep] == 4
        order = np.argsort(nchild, kind="stable")
        nact, nchild, nlo_v, nretry = nact[order], nchild[order], nlo_v[order], nretry[order]
        _, first_idx, inv = np.unique(nchild, return_index=True, return_inverse=True)
        act = nact
        sid = inv.astype(np.int64)
        lo = nlo_v[first_idx]
        fresh = np.zeros(n, dtype=bool)
        if nretry.any():
            # a local breadth-first function for each stuck subdomain (from a pseudo-peripheral vertex)
            local = np.full(n, -1, dtype=np.int64)
            for s in np.unique(sid[nretry]):
                verts = act[sid == s]
                sub = g[verts][:, verts]
                sdeg = np.diff(sub.indptr).astype(np.int64)
                d = _pseudo_peripheral(sub, sdeg, int(np.argmin(sdeg)))
                d[d < 0] = int(d.max()) + 2  # other components: split off by an empty level
                local[verts] = d
                fresh[verts] = True
            local[local < 0] = 0
            funcs = np.vstack([funcs, local[None, :]])
    return perm


def nested_dissection_ordering(a: sp.csr_matrix, *, leaf: int = 8) -> IntArray:
    """A nested-dissection fill-reducing ordering of the symmetric pattern of ``a`` (new → old dof).

    The pattern is compressed to 3-dof nodes when it is made of full 3 × 3 blocks (the membrane's
    node blocks; dof ``i`` of node ``i // 3``) and the node ordering is expanded keeping each
    node's dofs adjacent. See :func:`_nested_dissection` for the separators.
    """
    a = as_canonical_csr(a)
    g, block = _node_graph(a)
    order = _nested_dissection(g, leaf=leaf)
    if block == 1:
        return order
    return (block * order[:, None] + np.arange(block, dtype=np.int64)).ravel()
