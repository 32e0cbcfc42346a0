"""The feasible set of a search: a box with linear inequalities, sampled and kept feasible.

The search works in the *unit box* ``z = (x − lower) / (upper − lower)``; the polytope there is
``D = {z ∈ [0, 1]^d : G z ≤ h}`` with ``G = A_ub · diag(upper − lower)`` and
``h = b_ub − A_ub · lower`` (the same set, so feasibility in ``z`` is feasibility in ``x``).

* :attr:`Polytope.centre` — the *analytic centre*, the minimiser of the log barrier
  ``φ(z) = −Σ_i log(b_i − a_i·z)`` over all faces ``A z ≤ b`` (box included), found by damped
  Newton (step ``1/(1 + λ)`` with the Newton decrement ``λ``, which stays feasible because ``φ``
  is self-concordant) from the Chebyshev centre (the centre of the largest inscribed ball, a
  linear program, which also proves ``D`` has an interior). Unlike the Chebyshev centre, which
  is any point of an optimal face of its LP (for the box with the step limits of eq. 9 a corner
  at ``z_i ≈ δ/√2``), the analytic centre is unique and central: on a polytope symmetric about
  a point it is that point.
* :meth:`Polytope.uniform` — uniform samples of ``D`` by hit-and-run on the *rounded* polytope:
  64 chains start at the centre; each step draws a direction ``L g/‖L g‖`` (``g`` standard
  normal, ``L Lᵀ = H⁻¹`` with ``H = ∇²φ`` at the centre, the axes of the Dikin ellipsoid, which
  lies inside ``D`` while ``D`` lies inside it scaled by the number of faces) and moves to a
  uniform point of the exact chord through the chain's point in that direction. The direction
  law is symmetric (``±`` equally likely), so the kernel is symmetric and the uniform law of
  ``D`` is its stationary law; drawing the directions in the Dikin metric makes a thin polytope
  (a tube along the diagonal, as the step limits make it) as easy to cross as a ball, so a short
  burn-in mixes (the tests compare the samples with exact marginals of thin and skewed
  polytopes).
* :meth:`Polytope.latin_hypercube` — a space-filling design of exactly ``n`` feasible points:
  a large uniform sample of ``D`` is moved to the *quantile space* of ``D`` (each coordinate
  replaced by its empirical marginal CDF, so every coordinate is uniform on [0, 1] over ``D``);
  a :class:`scipy.stats.qmc.LatinHypercube` of ``n`` points is drawn in that space and, in the
  order of the Latin-hypercube points, each takes the unused sample that occupies the fewest
  quantile strata ``[k/n, (k+1)/n)`` already taken (over all coordinates), the nearest to it among
  those. The chosen points are samples of ``D`` — feasible by construction — whose marginal
  quantiles are stratified like a Latin hypercube's as far as the shape of ``D`` allows (a thin
  polytope correlates its coordinates, so not every pairing of strata exists); in the box without
  constraints it is a Latin hypercube up to the sample's resolution.
* :meth:`Polytope.pull_inside` — a point (e.g. from a local optimiser, feasible only to its
  tolerance) moved onto the segment to the centre, to the last point of it inside ``D`` (a convex
  set: the segment from an interior point leaves it once at most).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog
from scipy.stats import qmc

from .._typing import FloatArray
from .._validation import fail

SAMPLER = "hit-and-run, Dikin-rounded directions, from the analytic centre"
"""The name of the sampling scheme (part of a search journal's key: another scheme draws other points)."""
_CHAINS = 64
_NEWTON = 100  # damped-Newton iterations for the analytic centre (quadratic once λ < 1/4: ~10-30 in practice)


class Polytope:
    """``{z ∈ [0, 1]^d : G z ≤ h}`` (see the module docstring). ``G`` (m, d), ``h`` (m,)."""

    def __init__(self, G: FloatArray, h: FloatArray) -> None:
        self.G = np.asarray(G, dtype=float).reshape(-1, G.shape[1] if np.ndim(G) == 2 else 0)
        self.h = np.asarray(h, dtype=float).ravel()
        self.dim = int(self.G.shape[1])
        # all faces, box included: A z <= b
        eye = np.eye(self.dim)
        self.A = np.vstack([self.G, eye, -eye])
        self.b = np.concatenate([self.h, np.ones(self.dim), np.zeros(self.dim)])
        cheb, self.radius = self._chebyshev()  # (d,) unit-box coordinates, radius of the inscribed ball
        self.centre, hessian = self._analytic_centre(cheb)
        self._directions = np.linalg.cholesky(np.linalg.inv(hessian))  # L, L Lᵀ = H⁻¹

    # -------------------------------------------------------------------------------------- centre
    def _chebyshev(self) -> tuple[FloatArray, float]:
        norms = np.linalg.norm(self.A, axis=1)
        c = np.zeros(self.dim + 1)
        c[-1] = -1.0
        res = linprog(c, A_ub=np.column_stack([self.A, norms]), b_ub=self.b,
                      bounds=[(0.0, 1.0)] * self.dim + [(0.0, None)], method="highs")
        if res.status != 0 or res.x is None or -res.fun <= 1e-9:
            raise fail("A_ub", "constraints A_ub x <= b_ub that leave a feasible set with an interior within "
                       "the bounds", "an empty or flat feasible set" if res.status in (0, 2) else res.message)
        return np.asarray(res.x[:-1], dtype=float), float(res.x[-1])

    def _analytic_centre(self, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The minimiser of ``φ`` from the interior point ``z`` and the Hessian ``∇²φ`` there."""
        for _ in range(_NEWTON):
            s = self.b - self.A @ z  # > 0
            g = self.A.T @ (1.0 / s)
            H = self.A.T @ (self.A / s[:, None] ** 2)
            dz = -np.linalg.solve(H, g)
            lam = float(np.sqrt(max(-g @ dz, 0.0)))  # Newton decrement
            z = z + dz / (1.0 + lam) if lam > 0.25 else z + dz
            if lam < 1e-10:
                break
        s = self.b - self.A @ z
        if np.any(s <= 0.0):  # cannot happen in exact arithmetic (self-concordance); guard round-off
            raise fail("A_ub", "constraints A_ub x <= b_ub that leave a feasible set with an interior within "
                       "the bounds", "a feasible set too thin to centre a point in (slack <= 0 at the centre)")
        return z, self.A.T @ (self.A / s[:, None] ** 2)

    def violation(self, z: FloatArray) -> FloatArray:
        """(n,) largest ``max(A z − b)`` of each row of ``z`` (n, d) (≤ 0 inside)."""
        zz = np.atleast_2d(np.asarray(z, dtype=float))
        return np.asarray(np.max(zz @ self.A.T - self.b, axis=1), dtype=float)

    # -------------------------------------------------------------------------------------- sampling
    def uniform(self, n: int, rng: np.random.Generator, *, burn: int = 200, thin: int | None = None) -> FloatArray:
        """(n, d) approximately uniform points of the polytope (rounded hit-and-run, see the module docstring).

        ``burn`` steps of every chain are discarded, then every ``thin``-th point of each chain is
        kept (default ``max(4, 2 d)``).
        """
        d = self.dim
        thin = thin if thin is not None else max(4, 2 * d)
        z = np.repeat(self.centre[None, :], _CHAINS, axis=0)
        out: list[FloatArray] = []
        steps = burn + thin * int(np.ceil(n / _CHAINS))
        for k in range(steps):
            u = rng.standard_normal((_CHAINS, d)) @ self._directions.T
            u /= np.linalg.norm(u, axis=1, keepdims=True)
            au = u @ self.A.T  # (chains, m)
            slack = self.b[None, :] - z @ self.A.T  # >= 0
            slack = np.maximum(slack, 0.0)
            with np.errstate(divide="ignore", invalid="ignore"):
                t = slack / au
            t_hi = np.min(np.where(au > 1e-14, t, np.inf), axis=1)
            t_lo = np.max(np.where(au < -1e-14, t, -np.inf), axis=1)
            s = t_lo + rng.random(_CHAINS) * (t_hi - t_lo)
            z = z + s[:, None] * u
            if k >= burn and (k - burn) % thin == thin - 1:
                out.append(z.copy())
        pts = np.concatenate(out, axis=0)[:n]
        return self.pull_inside(pts)

    def latin_hypercube(self, n: int, rng: np.random.Generator) -> FloatArray:
        """(n, d) space-filling feasible points (see the module docstring)."""
        m = max(200 * n, 4000)
        cand = self.uniform(m, rng)
        ranks = (np.argsort(np.argsort(cand, axis=0), axis=0) + 0.5) / m  # empirical marginal CDF
        strata = np.minimum((ranks * n).astype(np.int64), n - 1)  # (m, d) stratum of every coordinate
        lhs = qmc.LatinHypercube(d=self.dim, rng=rng).random(n)
        occupied = np.zeros((self.dim, n), dtype=np.int64)
        used = np.zeros(m, dtype=bool)
        chosen = np.empty(n, dtype=np.int64)
        cols = np.arange(self.dim)
        for i in range(n):
            # fewest strata already taken first, then the nearest to the i-th Latin-hypercube point
            conflicts = occupied[cols[None, :], strata].sum(axis=1).astype(float)
            dist = np.sum((ranks - lhs[i]) ** 2, axis=1)
            score = conflicts * self.dim + dist
            score[used] = np.inf
            j = int(np.argmin(score))
            used[j] = True
            chosen[i] = j
            occupied[cols, strata[j]] += 1
        return cand[chosen]

    def pull_inside(self, z: FloatArray) -> FloatArray:
        """(n, d) points moved toward the centre until inside (points inside are returned unchanged)."""
        zz = np.atleast_2d(np.asarray(z, dtype=float)).copy()
        c = self.centre
        for i in np.flatnonzero(self.violation(zz) > 0.0):
            step = zz[i] - c
            ad = self.A @ step
            slack = self.b - self.A @ c  # > 0
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(ad > 0.0, slack / ad, np.inf)
            frac = min(1.0, float(np.min(t))) * (1.0 - 1e-12)
            zz[i] = c + frac * step
        return np.asarray(np.clip(zz, 0.0, 1.0), dtype=float)
