"""Smoothed contact geometry of a triangle mesh: crease-aware normals, Phong gap, Hessian.

The formulas are those of :mod:`supportfem.bodies.triangulated` (see its docstring): the normal
is the normalised barycentric interpolation ``m/|m|``, ``m = Σ b_i N_i``, of corner normals,
the gap is measured to the Phong patch ``S(b) = p(b) − α Σ_i b_i ((p(b) − v_i)·N_i) N_i`` along
the smooth normal (the foot solves ``x = S(b) + g n(b)`` exactly) and the Hessian is the
symmetrised ``∂n/∂x`` of the normal carried by that foot (the shape-operator estimate
``W (I + g W)⁻¹`` of :func:`distance_hessian` only where the foot's Jacobian is singular).
All per-point arrays are coordinate-major (3, n); lengths in metres.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray, IntArray
from ._closest import FacetHit

__all__ = ["barycentric_gradients", "corner_pairs", "distance_hessian", "phong_foot", "smooth_query", "vertex_normals"]


Triple = tuple[FloatArray, FloatArray, FloatArray]


#: barycentric tolerance below which a foot lies outside its face (the patch of the face across
#: that edge is tried instead); on the edge itself both patches give the same foot
_OUTSIDE = 1e-9

#: how often a foot may move on to a neighbouring patch (a foot near a vertex may need two moves)
_PATCH_MOVES = 3


def _foot_on(
    x: FloatArray, face: IntArray, b1: FloatArray, b2: FloatArray, arrays: Triple, triangles: IntArray,
    alpha: float, iterations: int, curvature: bool,
) -> tuple[FloatArray, FloatArray, FloatArray, Triple, FloatArray | None, FloatArray | None, Triple,
           tuple[FloatArray, FloatArray]]:
    """:func:`phong_foot` of ``x`` (3, n) on the patches of ``face`` (n,), from ``(b1, b2)``."""
    vt, cnt, bgt = arrays
    tri = triangles[face]
    corners = (np.take(vt, tri[:, 0], axis=1), np.take(vt, tri[:, 1], axis=1), np.take(vt, tri[:, 2], axis=1))
    normals = (np.take(cnt[0], face, axis=1), np.take(cnt[1], face, axis=1), np.take(cnt[2], face, axis=1))
    grads = (np.take(bgt[1], face, axis=1), np.take(bgt[2], face, axis=1))
    gap, nrm, mlen, bary, dndx, jinv = phong_foot(x, corners, normals, grads, b1, b2, alpha, iterations, curvature)
    return gap, nrm, mlen, bary, dndx, jinv, normals, grads


def smooth_query(
    x: FloatArray,
    hit: FacetHit,
    arrays: Triple,
    triangles: IntArray,
    alpha: float,
    iterations: int,
    curvature: bool,
    neighbors: IntArray | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray | None, FloatArray, IntArray, FloatArray | None,
           FloatArray | None]:
    """Smoothed gap, normal, foot and Hessian at the flat closest points ``hit`` of ``x`` (3, n).

    ``arrays`` are the coordinate-major vertices (3, n_vertices), corner normals
    (3 corners, 3, m) and barycentric gradients (3, 3, m) [1/m]. Returns ``gap`` (n,) [m],
    ``normal`` (n, 3), ``closest`` (n, 3) [m], ``hessian`` (n, 3, 3) [1/m] or ``None``, the
    barycentric coordinates (n, 3) of the foot, the face (n,) whose patch holds it, the
    unsymmetrised ``∂n/∂x`` (n, 3, 3) [1/m] and the foot Jacobian ``∂(b1, b2, g)/∂x`` (n, 3, 3)
    (NaN rows at focal points), the last two ``None`` without ``curvature``.

    With ``neighbors`` (m, 3) (the face across the edge opposite each corner), a foot that falls
    outside the face it was computed on is recomputed on the patch across that edge and kept if
    it lies further inside. The answer is then that of the patch which holds the foot, whichever
    face of an edge the flat search returned: a point whose flat closest point is *on* an edge is
    equally close to both faces, and which one the search returns depends on where it started
    (the faces of the previous call). Keeping the patch that holds the foot makes the gap, and so
    the contact force, a function of the position alone, independent of the search history; the
    Coulomb fixed point of a solve needs two evaluations at the same state to agree.
    """
    vt, _, bgt = arrays
    face = np.array(hit.face, dtype=np.int64)
    b1 = np.ascontiguousarray(hit.barycentric[:, 1])
    b2 = np.ascontiguousarray(hit.barycentric[:, 2])
    gap, nrm, mlen, (b0, b1, b2), dndx, jinv, normals, grads = _foot_on(x, face, b1, b2, arrays, triangles, alpha,
                                                                  iterations, curvature)
    if neighbors is not None:
        for _ in range(_PATCH_MOVES):
            bs = np.stack([b0, b1, b2])
            low = np.argmin(bs, axis=0)
            bmin = bs[low, np.arange(len(face))]
            across = neighbors[face, low]
            sel = np.flatnonzero((bmin < -_OUTSIDE) & (across >= 0))
            if len(sel) == 0:
                break
            f2 = across[sel]
            xs = np.ascontiguousarray(x[:, sel])
            v0 = np.take(vt, triangles[f2, 0], axis=1)
            # start from the flat projection of x on the neighbouring face
            s1 = _dot(np.take(bgt[1], f2, axis=1), xs - v0)
            s2 = _dot(np.take(bgt[2], f2, axis=1), xs - v0)
            g_, n_, m_, (c0, c1, c2), d_, j_, nn_, gg_ = _foot_on(xs, f2, s1, s2, arrays, triangles, alpha,
                                                                iterations, curvature)
            better = np.minimum(np.minimum(c0, c1), c2) > bmin[sel]
            if not np.any(better):
                break
            idx, keep = sel[better], better
            face[idx] = f2[keep]
            gap[idx], mlen[idx] = g_[keep], m_[keep]
            if dndx is not None and d_ is not None:
                dndx[idx] = d_[keep]
            if jinv is not None and j_ is not None:
                jinv[idx] = j_[keep]
            nrm[:, idx] = n_[:, keep]
            b0[idx], b1[idx], b2[idx] = c0[keep], c1[keep], c2[keep]
            for full, part in zip((*normals, *grads), (*nn_, *gg_), strict=True):
                full[:, idx] = part[:, keep]
    n0, n1, n2 = normals
    g1, g2 = grads
    bary = np.clip(np.stack([b0, b1, b2], axis=1), 0.0, None)
    bary /= bary.sum(axis=1, keepdims=True)
    closest = np.ascontiguousarray((x - gap * nrm).T)
    hess = jn = None
    if dndx is not None:
        # ∂n/∂x of the normal carried by the exact foot, symmetrised (the interpolated normal field
        # is not a gradient); the shape-operator estimate W (I + g W)⁻¹ only near focal points
        hess = 0.5 * (dndx + np.transpose(dndx, (0, 2, 1)))
        bad = ~np.all(np.isfinite(hess), axis=(1, 2))
        if np.any(bad):
            sel = np.flatnonzero(bad)
            hess[sel] = distance_hessian(nrm[:, sel], mlen[sel], (n0[:, sel], n1[:, sel], n2[:, sel]),
                                         (g1[:, sel], g2[:, sel]), gap[sel])
        jn = np.where(bad[:, None, None], hess, dndx)
    return gap, np.ascontiguousarray(nrm.T), closest, hess, bary, face, jn, jinv


def barycentric_gradients(a: FloatArray, b: FloatArray, c: FloatArray) -> FloatArray:
    """(m, 3, 3) in-plane gradient of each barycentric coordinate of triangles ``abc`` [1/m]."""
    ab, ac = b - a, c - a
    aa = np.einsum("ij,ij->i", ab, ab)
    bc = np.einsum("ij,ij->i", ab, ac)
    cc = np.einsum("ij,ij->i", ac, ac)
    det = (aa * cc - bc * bc)[:, None]
    gv = (cc[:, None] * ab - bc[:, None] * ac) / det
    gw = (aa[:, None] * ac - bc[:, None] * ab) / det
    return np.stack([-gv - gw, gv, gw], axis=1)


def phong_foot(
    x: FloatArray,
    corners: Triple,
    normals: Triple,
    grads: tuple[FloatArray, FloatArray],
    b1: FloatArray,
    b2: FloatArray,
    alpha: float,
    iterations: int,
    curvature: bool = True,
) -> tuple[FloatArray, FloatArray, FloatArray, Triple, FloatArray | None, FloatArray | None]:
    """Foot of each point on the Phong patch of its face: ``x = S(b) + g n(b)`` solved by Newton.

    The foot is the point of the patch whose smooth normal line passes through ``x``: the three
    equations ``F(b1, b2, g) = S(b) + g n(b) − x = 0`` (``b0 = 1 − b1 − b2``) are solved by
    Newton's method with the exact 3×3 Jacobian ``[∂S/∂b1 + g ∂n/∂b1, ∂S/∂b2 + g ∂n/∂b2, n]``,
    started from the flat closest point, until ``|F|`` reaches round-off. The exact foot makes the
    smooth normal continuous across facet edges — both faces of an edge give the same foot on it —
    also for points *inside* the body near a convex edge, where soft-tissue contact indents by
    millimetres. Feet are kept within
    ``b ∈ [−0.5, 1.5]`` (the patch extrapolated past its face by half a face at most).

    Parameters
    ----------
    x
        (3, n) query points [m].
    corners, normals
        (3, n) corner positions ``v_i`` [m] and corner normals ``N_i`` of each point's face.
    grads
        (3, n) in-plane gradients ``∇b_1``, ``∇b_2`` of the barycentric coordinates [1/m].
    b1, b2
        (n,) starting barycentric coordinates (the flat closest point).
    alpha
        Phong shape factor.
    iterations
        Largest number of Newton updates (3 suffice from the flat foot: the start is within
        ``|g| κ`` of the answer and the rate is quadratic).
    curvature
        Compute ``dndx``; ``False`` returns ``None`` in its place (the foot, gap and normal are
        the same numbers).

    Returns
    -------
    gap, nrm, mlen, bary, dndx, jinv
        (n,) gap [m], (3, n) unit normal, (n,) ``|m|``, the barycentric coordinates
        ``(b0, b1, b2)`` of the foot, each (n,), (n, 3, 3) ``∂n/∂x`` [1/m] of the normal
        carried by the foot, ``Σ_k ∂n/∂b_k ⊗ ∂b_k/∂x``, and (n, 3, 3) ``J⁻¹ = ∂(b1, b2, g)/∂x``
        (rows ∂b1/∂x [1/m], ∂b2/∂x [1/m], ∂g/∂x; implicit function theorem on ``F = 0``); both NaN
        where ``J`` is singular (a focal point), or both ``None`` without ``curvature``.
    """
    v0, v1, v2 = corners
    n0, n1, n2 = normals
    e1, e2 = v1 - v0, v2 - v0
    dn1, dn2 = n1 - n0, n2 - n0
    size = np.sqrt(np.maximum(_dot(e1, e1), _dot(e2, e2)))
    # the face constants e_k·N_i of ∂S/∂b_k, once for all Newton updates
    en = [(_dot(ek, n0), _dot(ek, n1), _dot(ek, n2)) for ek in (e1, e2)]
    b1 = np.array(b1, dtype=float)
    b2 = np.array(b2, dtype=float)
    gap = np.zeros(len(b1))
    active = np.ones(len(b1), dtype=bool)
    def jacobian(b0: FloatArray, b1: FloatArray, b2: FloatArray, c: Triple, nrm: FloatArray, mlen: FloatArray,
                 gap: FloatArray) -> tuple[FloatArray, list[FloatArray]]:
        """(n, 3, 3) ``J = [∂S/∂b1 + g ∂n/∂b1, ∂S/∂b2 + g ∂n/∂b2, n]`` and the two ``∂n/∂b_k`` (3, n)."""
        c0, c1, c2 = c
        cols, dns = [], []
        for ek, ck, nk, dm, (e0k, e1k, e2k) in ((e1, c1, n1, dn1, en[0]), (e2, c2, n2, dn2, en[1])):
            # ∂S/∂b_k = e_k − α Σ_i [(δ_ik − δ_i0) c_i + b_i (e_k·N_i)] N_i
            d = ek - alpha * (ck * nk - c0 * n0 + b0 * e0k * n0 + b1 * e1k * n1 + b2 * e2k * n2)
            dnk = (dm - _dot(dm, nrm) * nrm) / mlen
            cols.append(d + gap * dnk)
            dns.append(dnk)
        jac = np.stack([cols[0], cols[1], nrm], axis=-1)  # (3, n, 3): row i, point, column j
        return np.ascontiguousarray(np.transpose(jac, (1, 0, 2))), dns

    for it in range(iterations + 1):
        b0 = 1.0 - b1 - b2
        p = b0 * v0 + b1 * v1 + b2 * v2
        # Phong: S = p − α Σ b_i c_i N_i,  c_i = (p − v_i)·N_i
        c0, c1, c2 = _dot(p - v0, n0), _dot(p - v1, n1), _dot(p - v2, n2)
        s = p - alpha * (b0 * c0 * n0 + b1 * c1 * n1 + b2 * c2 * n2)
        m = b0 * n0 + b1 * n1 + b2 * n2
        mlen = np.sqrt(_dot(m, m))
        nrm = m / mlen
        if it == 0:
            gap = _dot(x - s, nrm)
        f = s + gap * nrm - x
        if it == iterations:
            break
        active &= np.sqrt(_dot(f, f)) > 1e-14 * size
        if not np.any(active):
            break
        jac, _ = jacobian(b0, b1, b2, (c0, c1, c2), nrm, mlen, gap)
        step = np.linalg.solve(jac[active], -f.T[active][:, :, None])[:, :, 0]
        b1[active] = np.clip(b1[active] + step[:, 0], -0.5, 1.5)
        b2[active] = np.clip(b2[active] + step[:, 1], -0.5, 1.5)
        gap[active] += step[:, 2]
    b0 = 1.0 - b1 - b2
    dndx = jfull = None
    if curvature:
        jac, dns = jacobian(b0, b1, b2, (c0, c1, c2), nrm, mlen, gap)
        det = np.linalg.det(jac)
        scale3 = np.abs(np.linalg.det(np.stack([e1, e2, nrm], axis=-1).transpose(1, 0, 2)))
        regular = np.abs(det) > 1e-3 * scale3
        dndx = np.full((len(b1), 3, 3), np.nan)
        jfull = np.full((len(b1), 3, 3), np.nan)
        if np.any(regular):
            jinv = np.linalg.inv(jac[regular])  # rows: ∂b1/∂x, ∂b2/∂x, ∂g/∂x
            jfull[regular] = jinv
            dndx[regular] = (dns[0].T[regular][:, :, None] * jinv[:, 0, None, :]
                             + dns[1].T[regular][:, :, None] * jinv[:, 1, None, :])
    # the gap of the final foot along its normal (= the Newton gap to round-off where converged)
    gap = _dot(x - s, nrm)
    return gap, nrm, mlen, (b0, b1, b2), dndx, jfull


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """Column-wise dot product of coordinate-major (3, n) arrays: (n,)."""
    return np.asarray(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


def distance_hessian(
    nrm: FloatArray,
    mlen: FloatArray,
    corner_normals: tuple[FloatArray, FloatArray, FloatArray],
    grads: tuple[FloatArray, FloatArray],
    gap: FloatArray,
) -> FloatArray:
    """(n, 3, 3) Hessian of the signed distance to the smoothed surface [1/m].

    The discrete shape operator ``W = sym(P ∇n P)`` of the interpolated normal field
    ``n = m/|m|``, ``m = Σ b_i N_i``, restricted to the tangent plane ``(t1, t2)``:
    ``W_ab = Σ_i [(t_a·N_i)(∇b_i·t_b) + (t_b·N_i)(∇b_i·t_a)] / (2|m|)``; its principal
    curvatures ``κ`` become ``κ / (1 + g κ)`` at the query point (denominator ≥ 0.05).
    Inputs are coordinate-major (3, n); ``grads`` are ``∇b_1, ∇b_2`` (``∇b_0 = −∇b_1 − ∇b_2``).
    """
    use_x = np.abs(nrm[0]) < 0.9
    ref = np.zeros_like(nrm)
    ref[0] = use_x
    ref[1] = ~use_x
    t1 = np.cross(nrm, ref, axis=0)
    t1 /= np.sqrt(_dot(t1, t1))
    t2 = np.cross(nrm, t1, axis=0)
    g1, g2 = grads
    w11 = np.zeros(nrm.shape[1])
    w12 = np.zeros(nrm.shape[1])
    w22 = np.zeros(nrm.shape[1])
    for ni, gi in zip(corner_normals, (-g1 - g2, g1, g2), strict=True):
        a1, a2 = _dot(t1, ni), _dot(t2, ni)
        c1, c2 = _dot(gi, t1), _dot(gi, t2)
        w11 += a1 * c1
        w22 += a2 * c2
        w12 += 0.5 * (a1 * c2 + a2 * c1)
    w11, w12, w22 = w11 / mlen, w12 / mlen, w22 / mlen
    half = 0.5 * (w11 + w22)
    rad = np.sqrt(0.25 * (w11 - w22) ** 2 + w12**2)
    k1, k2 = half + rad, half - rad
    ang = 0.5 * np.arctan2(2.0 * w12, w11 - w22)
    c, s = np.cos(ang), np.sin(ang)
    e1 = c * t1 + s * t2
    e2 = c * t2 - s * t1
    h1 = k1 / np.maximum(1.0 + gap * k1, 0.05)
    h2 = k2 / np.maximum(1.0 + gap * k2, 0.05)
    out = np.empty((3, 3, nrm.shape[1]))
    for i in range(3):
        a1, a2 = h1 * e1[i], h2 * e2[i]
        for j in range(i, 3):
            out[i, j] = a1 * e1[j] + a2 * e2[j]
            out[j, i] = out[i, j]
    return np.ascontiguousarray(np.transpose(out, (2, 0, 1)))


def corner_pairs(triangles: IntArray, n_vertices: int) -> tuple[IntArray, IntArray]:
    """Every ordered pair of corners at the same vertex, itself included: ``(me, other)``, each (k,).

    Corner ``3 f + i`` is corner ``i`` of triangle ``f``. Depends on the triangles only (a mesh
    on moved vertices keeps it).
    """
    corner_v = triangles.ravel()
    order = np.argsort(corner_v, kind="stable")
    cnt = np.bincount(corner_v, minlength=n_vertices)
    start = np.concatenate([[0], np.cumsum(cnt)])[corner_v[order]]
    size = cnt[corner_v[order]]
    rep = np.repeat(np.arange(len(corner_v)), size)
    off = np.arange(len(rep)) - np.repeat(np.cumsum(size) - size, size)
    return order[rep], order[start[rep] + off]


def vertex_normals(
    vertices: FloatArray, triangles: IntArray, face_normals: FloatArray, crease_angle: float,
    pairs: tuple[IntArray, IntArray] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Angle-weighted vertex normals (n_vertices, 3) and crease-aware corner normals (m, 3, 3).

    ``pairs`` is :func:`corner_pairs` of the triangles (computed when not given).
    """
    v, t = vertices, triangles
    m = len(t)
    corner_v = t.ravel()
    p = v[t]  # (m, 3, 3)
    e1 = np.roll(p, -1, axis=1) - p
    e2 = np.roll(p, 1, axis=1) - p
    cosang = np.einsum("mij,mij->mi", e1, e2) / (np.linalg.norm(e1, axis=2) * np.linalg.norm(e2, axis=2))
    angle = np.arccos(np.clip(cosang, -1.0, 1.0)).ravel()  # (3m,)
    fn = np.repeat(face_normals, 3, axis=0)  # normal of each corner's face
    nv = len(v)
    vn: FloatArray = np.stack(
        [np.bincount(corner_v, weights=angle * fn[:, k], minlength=nv).astype(float) for k in range(3)], axis=1
    )
    ln = np.linalg.norm(vn, axis=1)
    vn = vn / np.where(ln > 0, ln, 1.0)[:, None]
    # corner normals: average over the corners at the same vertex whose face is within the crease
    me, other = corner_pairs(t, nv) if pairs is None else pairs
    cos_c = np.cos(np.radians(crease_angle))
    ok = np.einsum("ij,ij->i", fn[me], fn[other]) >= cos_c - 1e-12
    me, other = me[ok], other[ok]
    w = angle[other]
    cn: FloatArray = np.stack(
        [np.bincount(me, weights=w * fn[other, k], minlength=3 * m).astype(float) for k in range(3)], axis=1
    )
    cn /= np.linalg.norm(cn, axis=1)[:, None]
    return vn, cn.reshape(m, 3, 3)
