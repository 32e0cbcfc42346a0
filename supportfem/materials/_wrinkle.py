"""The wrinkling strain of a relaxed membrane point: Newton on (β, ψ) from two starts, the minimum test.

The method is described in :mod:`supportfem.materials._tension_field` ("Theory",
"Evaluation"); :func:`wrinkle_directions` is the solve, :func:`~supportfem.materials._tension_field.relax`
its user.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, cast

import numpy as np
from numpy.typing import NDArray

from .._typing import FloatArray
from ._jet import Jet, cauchy_green_jets

__all__ = ["TautEnergy", "wrinkle_directions"]

TautEnergy = Callable[[Jet, Jet, Jet], Jet]


class _FastTaut(Protocol):
    """A taut energy that also evaluates itself on plain arrays (see ``OrthotropicTaut``)."""

    def __call__(self, c1: Jet, c2: Jet, c3: Jet) -> Jet: ...

    def derivatives(self, c: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]: ...

    def line(self, c: FloatArray, m: FloatArray, beta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]: ...


def _fast(taut: TautEnergy) -> _FastTaut | None:
    """``taut`` itself when it has the plain-array evaluations ``derivatives`` and ``line``."""
    if callable(getattr(taut, "derivatives", None)) and callable(getattr(taut, "line", None)):
        return cast(_FastTaut, taut)
    return None


def _m(psi: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    n = len(psi)
    c, s = np.cos(psi), np.sin(psi)
    m, m1, m2 = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    np.multiply(c, c, out=m[:, 0])
    np.multiply(s, s, out=m[:, 1])
    np.multiply(c, s, out=m[:, 2])
    c2 = (c - s) * (c + s)  # cos 2ψ, sin 2ψ without two more trigonometric evaluations
    s2 = 2.0 * m[:, 2]
    np.negative(s2, out=m1[:, 0])
    m1[:, 1] = s2
    m1[:, 2] = c2
    np.multiply(-2.0, c2, out=m2[:, 0])
    np.multiply(2.0, c2, out=m2[:, 1])
    np.multiply(-2.0, s2, out=m2[:, 2])
    return m, m1, m2


def _m0(psi: FloatArray) -> FloatArray:
    """``m(ψ)`` alone (the first array of :func:`_m`)."""
    c, s = np.cos(psi), np.sin(psi)
    m = np.empty((len(psi), 3))
    np.multiply(c, c, out=m[:, 0])
    np.multiply(s, s, out=m[:, 1])
    np.multiply(c, s, out=m[:, 2])
    return m


def _rows(mask: NDArray[np.bool_], *arrays: NDArray[Any]) -> list[NDArray[Any]]:
    """``[a[mask] for a in arrays]`` by one index array and ``take`` (boolean indexing of 2-D arrays is slow)."""
    ix = np.flatnonzero(mask)
    return [a.take(ix, axis=0) for a in arrays]


def _full(taut: TautEnergy, c: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Value (n,), gradient (n, 3) and Hessian (n, 3, 3) of the taut energy at ``c`` (n, 3)."""
    fast = _fast(taut)
    if fast is not None:
        return fast.derivatives(c)
    jet = taut(*cauchy_green_jets(c))
    return jet.val, jet.d, jet.h


def _line(
    taut: TautEnergy, c: FloatArray, m: FloatArray, beta: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``f(β) = W(c + β m)``, ``f_β`` and ``f_ββ`` at ``β`` (each (n,))."""
    fast = _fast(taut)
    if fast is not None:
        return fast.line(c, m, beta)
    n = len(c)
    zero = np.zeros((n, 1, 1))
    comps = [Jet(c[:, k] + beta * m[:, k], m[:, k:k + 1].copy(), zero) for k in range(3)]
    jet = taut(comps[0], comps[1], comps[2])
    return jet.val, jet.d[:, 0], jet.h[:, 0, 0]


def _eval(taut: TautEnergy, c: FloatArray) -> Jet:
    return Jet(*_full(taut, c))


def _eval_line(taut: TautEnergy, c: FloatArray, m: FloatArray, beta: FloatArray) -> Jet:
    """One-variable jet of ``β ↦ W(c + β m)`` at ``β`` (value, ``f_β``, ``f_ββ``): 5× cheaper."""
    val, f1, f2 = _line(taut, c, m, beta)
    return Jet(val, f1[:, None], f2[:, None, None])


def _principal_minor_angle(sym: FloatArray) -> FloatArray:
    """Angle of the minor eigenvector of the symmetric 2×2 tensors given as (n, 3) = (A11, A22, A12)."""
    return 0.5 * np.arctan2(2.0 * sym[:, 2], sym[:, 0] - sym[:, 1]) + 0.5 * np.pi


def _solve_beta(
    taut: TautEnergy, c: FloatArray, psi: FloatArray, beta: FloatArray, tol: float, max_iter: int = 40
) -> FloatArray:
    """``R1(β) = 0`` at fixed ψ by bracketed Newton (``R1(0) < 0`` assumed; β stays ≥ 0)."""
    return _solve_beta_value(taut, c, _m0(psi), beta, tol, max_iter)[0]


def _solve_beta_value(
    taut: TautEnergy,
    c: FloatArray,
    m: FloatArray,
    beta: FloatArray,
    tol: float,
    max_iter: int = 40,
    first: tuple[FloatArray, FloatArray, FloatArray] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """:func:`_solve_beta` along ``m`` (n, 3), with the energy ``W(c + β m)`` at the returned β.

    ``first``: ``(f, f_β, f_ββ)`` at the starting β when already known (saves one evaluation).
    Every point iterates on its own; the working arrays shrink to the points still active.
    """
    beta = beta.copy()
    n = len(c)
    value = np.empty(n)
    idx = np.arange(n)
    ci, mi, b = c, m, beta.copy()
    lo = np.zeros(n)
    hi = np.full(n, np.inf)
    for it in range(max_iter):
        val, r1, a = first if (it == 0 and first is not None) else _line(taut, ci, mi, b)
        lo = np.where(r1 < 0.0, b, lo)
        hi = np.where(r1 > 0.0, b, hi)
        done = (np.abs(r1) <= tol) | ((b == 0.0) & (r1 > 0.0))  # no compression along w: β = 0
        new = b - r1 / np.where(a > 0.0, a, np.inf)
        outside = ~((new > lo) & (new < hi)) | (a <= 0.0)
        bis = np.where(np.isfinite(hi), 0.5 * (lo + hi), 2.0 * b + 1e-3)
        step = np.where(outside, bis, new)
        if done.any():
            fin = np.flatnonzero(done)
            at = idx[fin]
            beta[at] = b[fin]
            value[at] = val[fin]
            if len(fin) == len(idx):
                return beta, value
            idx, ci, mi, b, lo, hi, step = _rows(~done, idx, ci, mi, b, lo, hi, step)
        b = step
    beta[idx] = b
    value[idx] = _line(taut, ci, mi, b)[0]
    return beta, value


def wrinkle_directions(
    taut: TautEnergy,
    c: FloatArray,
    psi0: FloatArray,
    *,
    modulus: float,
    max_iter: int = 40,
    taut_at_c: tuple[FloatArray, FloatArray, FloatArray] | None = None,
) -> tuple[FloatArray, FloatArray, Jet, NDArray[np.bool_]]:
    """Solve ``R1 = R2 = 0`` for ``(β, ψ)`` at every row of ``c`` (m, 3); see the module docstring.

    Starts from the wrinkle angle ``psi0`` with ``β`` from a bracketed 1-D solve of ``R1 = 0``;
    points that the joint Newton iteration does not converge are restarted from the best
    angle of a 36-point scan of the reduced energy ``g(ψ) = min_β W(c + β m(ψ))``.
    ``taut_at_c``: the taut energy, gradient and Hessian at ``c`` when already evaluated.
    Returns ``β`` (m,), ``ψ`` (m,), the taut-energy jet at ``c' = c + β m(ψ)`` and a mask of
    the points that converged.
    """
    tol = 1e-12 * modulus
    n = len(c)
    # two candidate starts: the minor direction of the taut stress (right near the taut
    # boundary) and of C (right near slackness); keep the one with the lower reduced energy.
    # Both are solved in one batch (each point iterates on its own: the same numbers).
    ps = np.concatenate([np.asarray(psi0, dtype=float), _principal_minor_angle(c)])
    ms = _m0(ps)
    at_zero = None
    if taut_at_c is not None:  # the 1-D solves start at β = 0, i.e. at c itself
        v0, d0, h0 = (np.concatenate([a, a]) for a in taut_at_c)
        at_zero = (v0, np.einsum("ni,ni->n", d0, ms), np.einsum("ni,nij,nj->n", ms, h0, ms))
    bs, gs = _solve_beta_value(taut, np.concatenate([c, c]), ms, np.zeros(2 * n), 1e-6 * modulus, first=at_zero)
    first = gs[:n] <= gs[n:]
    beta = np.where(first, bs[:n], bs[n:])
    psi = np.where(first, ps[:n], ps[n:])
    beta, psi, ok, (val, d, h) = _joint_newton(taut, c, beta, psi, tol, 15)
    ok &= _is_minimum_at(beta, psi, d, h)  # a saddle of W(c + β m(ψ)) is not the relaxed state
    if not np.all(ok):
        bad = np.flatnonzero(~ok)
        grid = np.linspace(0.0, np.pi, 36, endpoint=False)
        cc = np.repeat(c[bad], len(grid), axis=0)
        pp = np.tile(grid, len(bad))
        mp = _m0(pp)
        r10 = _line(taut, cc, mp, np.zeros(len(cc)))[1]
        bb = np.where(r10 < 0.0, _solve_beta(taut, cc, pp, np.zeros(len(cc)), 1e-6 * modulus), 0.0)
        g = _line(taut, cc, mp, bb)[0].reshape(len(bad), len(grid))
        best = np.argmin(g, axis=1)
        rows = np.arange(len(bad)) * len(grid) + best
        b2, p2, ok2, (v2, d2, h2) = _joint_newton(taut, c[bad], bb[rows], pp[rows], tol, 2 * max_iter)
        ok2 &= _is_minimum_at(b2, p2, d2, h2)
        beta[bad], psi[bad], ok[bad] = b2, p2, ok2
        val[bad], d[bad], h[bad] = v2, d2, h2
    # (val, d, h) are the taut energy at c' = c + β m(ψ), evaluated where (β, ψ) were accepted
    return beta, psi, Jet(val, d, h), ok


def _is_minimum(taut: TautEnergy, c: FloatArray, beta: FloatArray, psi: FloatArray) -> NDArray[np.bool_]:
    """Whether ``(β, ψ)`` is a local minimum: the reduced Hessian ``X`` of the module docstring is PD."""
    _, d, h = _full(taut, c + beta[:, None] * _m0(psi))
    return _is_minimum_at(beta, psi, d, h)


def _is_minimum_at(beta: FloatArray, psi: FloatArray, d: FloatArray, h: FloatArray) -> NDArray[np.bool_]:
    """:func:`_is_minimum` from the taut gradient ``d`` and Hessian ``h`` at ``c + β m(ψ)``."""
    m, m1, m2 = _m(psi)
    hm = np.einsum("nij,nj->ni", h, m)
    x11 = np.einsum("ni,ni->n", m, hm)
    x12 = np.einsum("ni,nij,nj->n", m1, h, m)
    x22 = np.einsum("ni,nij,nj->n", m1, h, m1) + np.einsum("ni,ni->n", d, m2) / np.maximum(beta, 1e-300)
    return np.asarray((x11 > 0.0) & (x11 * x22 - x12 * x12 > -1e-12 * np.abs(x11 * x22)), dtype=bool)


def _joint_newton(
    taut: TautEnergy, c: FloatArray, beta: FloatArray, psi: FloatArray, tol: float, max_iter: int
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_], tuple[FloatArray, FloatArray, FloatArray]]:
    """Newton's method on ``(R1, R2)`` with backtracking on ``|R|``; one energy evaluation per step.

    Also returns the taut energy, gradient and Hessian at the final ``c + β m(ψ)``. Every point
    iterates on its own; the working arrays shrink to the points still iterating, and what a
    step computes at the accepted point (``m(ψ)``, the residuals) is carried to the next step.
    """
    n = len(c)
    ok = np.zeros(n, dtype=bool)
    beta_out, psi_out = beta.copy(), psi.copy()
    m, m1, m2 = _m(psi)
    val, d, h = _full(taut, c + beta[:, None] * m)
    val_out, d_out, h_out = val.copy(), d.copy(), h.copy()
    r1 = np.einsum("ni,ni->n", d, m)
    r2 = np.einsum("ni,ni->n", d, m1)
    norm = np.hypot(r1, r2)
    idx, ci, b, p = np.arange(n), c, beta, psi
    tail = np.zeros(n, dtype=np.int64)

    def store(rows: NDArray[np.intp] | slice) -> None:
        at = idx[rows]
        beta_out[at], psi_out[at] = b[rows], p[rows]
        val_out[at], d_out[at], h_out[at] = val[rows], d[rows], h[rows]

    for _ in range(max_iter):
        done = norm <= tol
        tail = tail + done
        finished = done & (tail >= 2)  # one extra step after reaching tol
        if finished.any():
            fin = np.flatnonzero(finished)
            store(fin)
            ok[idx[fin]] = True
            if len(fin) == len(idx):
                return beta_out, psi_out, ok, (val_out, d_out, h_out)
            idx, ci, b, p, m, m1, m2, val, d, h, r1, r2, norm, tail = _rows(
                ~finished, idx, ci, b, p, m, m1, m2, val, d, h, r1, r2, norm, tail)
        hm = np.einsum("nij,nj->ni", h, m)
        hm1 = np.einsum("nij,nj->ni", h, m1)
        a11 = np.einsum("ni,ni->n", m, hm)
        a12 = b * np.einsum("ni,ni->n", m, hm1) + r2
        a21 = np.einsum("ni,ni->n", m1, hm)
        a22 = b * np.einsum("ni,ni->n", m1, hm1) + np.einsum("ni,ni->n", d, m2)
        det = a11 * a22 - a12 * a21
        sing = np.abs(det) <= 1e-14 * np.abs(a11 * a22) + 1e-300
        det = np.where(sing, 1.0, det)
        db = np.where(sing, -r1 / np.where(a11 > 0.0, a11, 1.0), -(a22 * r1 - a12 * r2) / det)
        dp = np.where(sing, -np.sign(r2) * 0.05, -(-a21 * r1 + a11 * r2) / det)
        dp = np.clip(dp, -0.4, 0.4)
        db = np.where(b + db < 0.1 * b, -0.9 * b, db)  # keep β > 0
        # backtracking on the points still searching (``sel``: their rows in the working arrays)
        sel, cs, bs, ps, dbs, dps, ns, t = None, ci, b, p, db, dp, norm, 1.0
        for _ls in range(12):
            tb, tp = bs + t * dbs, ps + t * dps
            mt, mt1, mt2 = _m(tp)
            vt, dt, ht = _full(taut, cs + tb[:, None] * mt)
            q1, q2 = np.einsum("ni,ni->n", dt, mt), np.einsum("ni,ni->n", dt, mt1)
            nt = np.hypot(q1, q2)
            good = np.ones(len(tb), dtype=bool) if _ls == 11 else nt <= (1.0 - 1e-4 * t) * ns + tol
            if sel is None and good.all():  # the full step everywhere: take the arrays as they are
                b, p, m, m1, m2, val, d, h, r1, r2, norm = tb, tp, mt, mt1, mt2, vt, dt, ht, q1, q2, nt
                break
            if sel is None:
                sel = np.arange(len(tb))
                b, p, m, m1, m2, val, d, h, r1, r2, norm = (
                    b.copy(), p.copy(), m.copy(), m1.copy(), m2.copy(), val.copy(), d.copy(), h.copy(),
                    r1.copy(), r2.copy(), norm.copy())
            gi = np.flatnonzero(good)
            at = sel[gi]
            b[at], p[at], m[at], m1[at], m2[at] = tb[gi], tp[gi], mt[gi], mt1[gi], mt2[gi]
            val[at], d[at], h[at], r1[at], r2[at], norm[at] = vt[gi], dt[gi], ht[gi], q1[gi], q2[gi], nt[gi]
            if len(gi) == len(good):
                break
            sel, cs, bs, ps, dbs, dps, ns = _rows(~good, sel, cs, bs, ps, dbs, dps, ns)
            t *= 0.5
    store(slice(None))
    return beta_out, psi_out, ok, (val_out, d_out, h_out)
