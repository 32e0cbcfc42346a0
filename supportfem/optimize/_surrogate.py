"""The Gaussian-process surrogate and the UCB acquisition of :func:`supportfem.optimize.maximize`.

Inputs are the unit-box coordinates ``z`` (see :mod:`._polytope`); outputs are standardised
(``(y − mean) / std``). The kernel is ``C · Matern(ℓ_1..ℓ_d, ν = 5/2) + White(σ_n²)``: an
anisotropic Matérn 5/2 (twice differentiable sample paths, one length scale per variable, in
``[0.01, 20]`` unit-box lengths) times a signal variance in ``[1e-2, 1e2]``, plus a white-noise
level in ``[1e-8, 0.1]`` (solver round-off and mesh noise of a simulated objective). The
hyperparameters maximise the log marginal likelihood (L-BFGS-B, 2 restarts from random
starts drawn from the round's random stream).

The acquisition is UCB, ``a(z) = μ(z) + ξ σ(z)`` (eq. 10), maximised over the polytope by SLSQP
with the polytope's faces as a :class:`scipy.optimize.LinearConstraint`, from several starts:
the best evaluated points and random feasible points; each result is pulled inside the
polytope (:meth:`Polytope.pull_inside`), so every proposed point is feasible to round-off. With
revealed constraints or failures the acquisition is weighted by the probability of feasibility
(:class:`Acquisition`); :func:`propose` builds the processes of a round from the evaluations so far
(see :mod:`._search`, "Constraints an evaluation reveals, and failures").
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import LinearConstraint, minimize

from .._typing import FloatArray
from ._evaluations import Evaluation
from ._polytope import Polytope


def fit_gp(z: FloatArray, y: FloatArray, rng: np.random.Generator, *, kernel: Any = None) -> Any:
    """A fitted :class:`~sklearn.gaussian_process.GaussianProcessRegressor` on ``z`` (n, d), ``y`` (n,)
    standardised; with ``kernel`` (an already fitted kernel) the hyperparameters are kept fixed."""
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

    d = z.shape[1]
    if kernel is None:
        k = (ConstantKernel(1.0, (1e-2, 1e2)) * Matern(length_scale=np.full(d, 0.3), length_scale_bounds=(1e-2, 20.0),
                                                        nu=2.5)
             + WhiteKernel(1e-4, (1e-8, 1e-1)))
        gp = GaussianProcessRegressor(k, normalize_y=False, n_restarts_optimizer=2,
                                      random_state=int(rng.integers(2**31 - 1)))
    else:
        gp = GaussianProcessRegressor(kernel, normalize_y=False, optimizer=None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        gp.fit(z, y)
    return gp


class _Predictor:
    """Latent mean ``μ``, standard deviation ``σ`` and their gradients of a process fitted by
    :func:`fit_gp`, in closed form for its kernel (``σ = sqrt(c − k*ᵀ K⁻¹ k*)``, the noise-free one)."""

    def __init__(self, gp: Any) -> None:
        k = gp.kernel_
        self.c = float(k.k1.k1.constant_value)
        self.ell = np.asarray(k.k1.k2.length_scale, dtype=float) * np.ones(gp.X_train_.shape[1])
        self.Z = np.asarray(gp.X_train_, dtype=float)
        self.alpha = np.asarray(gp.alpha_, dtype=float).ravel()
        self.L = np.asarray(gp.L_, dtype=float)
        self.noise = float(k.k2.noise_level)

    def many(self, zs: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(μ, σ)``, both (m,), at the rows of ``zs`` (m, d)."""
        from scipy.linalg import solve_triangular

        diff = (zs[:, None, :] - self.Z[None, :, :]) / self.ell
        r = np.sqrt(np.sum(diff * diff, axis=2))
        kv = self.c * (1.0 + np.sqrt(5.0) * r + 5.0 / 3.0 * r * r) * np.exp(-np.sqrt(5.0) * r)  # (m, n)
        mu = kv @ self.alpha
        v = solve_triangular(self.L, kv.T, lower=True)
        var = np.maximum(self.c - np.sum(v * v, axis=0), 0.0)
        return np.asarray(mu, dtype=float), np.asarray(np.sqrt(var), dtype=float)

    def one(self, z: FloatArray) -> tuple[float, float, FloatArray, FloatArray]:
        """``(μ, σ, ∇μ, ∇σ)`` at ``z`` (d,); the gradients (d,) (``∇σ = 0`` where ``σ`` vanishes)."""
        from scipy.linalg import cho_solve

        diff = (z[None, :] - self.Z) / self.ell  # (n, d)
        r = np.sqrt(np.sum(diff * diff, axis=1))
        e = np.exp(-np.sqrt(5.0) * r)
        kv = self.c * (1.0 + np.sqrt(5.0) * r + 5.0 / 3.0 * r * r) * e
        dk = (-5.0 / 3.0 * self.c * (1.0 + np.sqrt(5.0) * r) * e)[:, None] * diff / self.ell  # (n, d)
        mu = float(kv @ self.alpha)
        dmu = dk.T @ self.alpha
        w = cho_solve((self.L, True), kv)
        var = self.c - float(kv @ w)
        if var <= 1e-14 * self.c:
            return mu, 0.0, dmu, np.zeros_like(dmu)
        sd = float(np.sqrt(var))
        return mu, sd, dmu, -(dk.T @ w) / sd


@dataclass(frozen=True)
class Feasibility:
    """A process of an outcome that must stay at or below ``limit`` (both in the process's
    standardised units): ``P(feasible) = Φ((limit − μ) / s)`` with ``s² = σ² + σ_n²`` (the
    fitted noise included, so a probability never jumps from 0 to 1 at an evaluated point)."""

    gp: Any
    limit: float


class Acquisition:
    """The feasibility-weighted UCB ``a(z) = (μ(z) + ξ σ(z) − f₀) · Π_k P_k(feasible | z)``.

    ``μ, σ`` are the score process's (fitted to every point whose score is known, feasible or
    not); ``f₀`` is the lowest standardised score seen (so the first factor is the optimism above
    the worst design, ≥ 0 wherever the model is not pessimistic beyond its data); the product runs
    over the feasibility processes (each outcome constraint, and the ±1 label of "evaluation
    failed" when any failed). Without feasibility processes ``a`` is UCB shifted by ``f₀`` (the same
    maximiser as eq. 10).
    """

    def __init__(self, gp: Any, xi: float, floor: float, feasibility: tuple[Feasibility, ...] = ()) -> None:
        self.score = _Predictor(gp)
        self.xi = xi
        self.floor = floor
        self.cons = tuple((_Predictor(f.gp), f.limit) for f in feasibility)

    def values(self, zs: FloatArray) -> FloatArray:
        """(m,) ``a`` at the rows of ``zs`` (m, d)."""
        from scipy.special import ndtr

        mu, sd = self.score.many(zs)
        a = mu + self.xi * sd - self.floor
        for pred, lim in self.cons:
            m, s = pred.many(zs)
            a = a * ndtr((lim - m) / np.sqrt(s * s + pred.noise))
        return np.asarray(a, dtype=float)

    def negative(self, z: FloatArray) -> tuple[float, FloatArray]:
        """``−a`` at ``z`` (d,) and its gradient (d,)."""
        from scipy.special import ndtr

        mu, sd, dmu, dsd = self.score.one(z)
        u = mu + self.xi * sd - self.floor
        du = dmu + self.xi * dsd
        p, dp = 1.0, np.zeros_like(du)
        for pred, lim in self.cons:
            m, s, dm, ds = pred.one(z)
            st = float(np.sqrt(s * s + pred.noise))
            t = (lim - m) / st
            pk = float(ndtr(t))
            dt = -dm / st - t * (s / (st * st)) * ds
            dpk = np.exp(-0.5 * t * t) / np.sqrt(2.0 * np.pi) * dt
            dp = dp * pk + p * dpk
            p *= pk
        return -(u * p), -(du * p + u * dp)


def maximise_acquisition(
    acq: Acquisition, poly: Polytope, z_seen: FloatArray, z_best: FloatArray, rng: np.random.Generator,
    *, n_random: int = 6, n_screen: int = 192, min_distance: float = 1e-6,
) -> FloatArray:
    """(d,) the feasible point maximising ``acq`` found by SLSQP from the rows of ``z_best`` (the best
    feasible points) and the ``n_random`` best of ``n_screen`` uniform feasible points, at least
    ``min_distance`` (unit box) from every point in ``z_seen``."""
    randoms = poly.uniform(max(n_screen, n_random, 1), rng)
    starts = list(z_best) + list(randoms[np.argsort(-acq.values(randoms))[:n_random]])
    cons = LinearConstraint(poly.G, -np.inf, poly.h) if poly.G.shape[0] else ()
    candidates: list[tuple[float, FloatArray]] = []
    for z0 in starts:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(acq.negative, z0, jac=True, method="SLSQP", bounds=[(0.0, 1.0)] * poly.dim,
                           constraints=cons, options={"maxiter": 100, "ftol": 1e-9})
        zc = poly.pull_inside(np.asarray(res.x, dtype=float))[0]
        candidates.append((acq.negative(zc)[0], zc))
    candidates.sort(key=lambda t: t[0])
    for _, zc in candidates:
        if np.min(np.linalg.norm(z_seen - zc, axis=1)) > min_distance:
            return np.asarray(zc, dtype=float)
    # every local optimum is an evaluated point: the best fresh random feasible point
    fresh = [r for r in randoms if np.min(np.linalg.norm(z_seen - r, axis=1)) > min_distance]
    return np.asarray(fresh[0] if fresh else randoms[0], dtype=float)


# ---------------------------------------------------------------------------------------------- a round's proposal
def _standardise(y: FloatArray) -> tuple[FloatArray, float, float]:
    mean, sd = float(np.mean(y)), float(np.std(y))
    sd = sd if sd > 1e-12 * max(1.0, abs(mean)) else 1.0
    return (y - mean) / sd, mean, sd


def _feasibility(history: list[Evaluation], z: FloatArray, limits: tuple[float, ...], rng: np.random.Generator,
                 ) -> tuple[Feasibility, ...]:
    """The feasibility processes: one per outcome constraint (fitted where the outcome is known) and,
    when some evaluation failed, or was infeasible with every reported outcome within its limit
    (e.g. a belt that slides), a ±1 label process of those points."""
    out: list[Feasibility] = []
    explained = np.zeros(len(history), dtype=bool)
    for k, lim in enumerate(limits):
        c = np.array([e.constraints[k] if e.constraints.size > k else math.nan for e in history], dtype=float)
        known = np.isfinite(c)
        explained |= known & (c > lim)  # an infeasible point this outcome explains
        if np.count_nonzero(known) >= 2:
            cs, mean, sd = _standardise(c[known])
            out.append(Feasibility(fit_gp(z[known], cs, rng), (lim - mean) / sd))
    bad = np.array([e.status == "failed" or (e.status == "infeasible" and not explained[i])
                    for i, e in enumerate(history)])
    if bad.any():
        label = np.where(bad, 1.0, -1.0)  # the outcome "failed" must stay ≤ 0
        out.append(Feasibility(fit_gp(z, label, rng), 0.0))
    return tuple(out)


def propose(history: list[Evaluation], poly: Polytope, lower: FloatArray, span: FloatArray, q: int, xi: float,
             rng: np.random.Generator, done: Mapping[tuple[int, int], Mapping[str, Any]], r: int,
             to_x: Callable[[FloatArray], FloatArray], limits: tuple[float, ...] = ()) -> list[FloatArray]:
    """The ``q`` points of round ``r`` (journalled ones are kept as evaluated)."""
    z_all = np.array([(e.x - lower) / span for e in history], dtype=float)
    known = np.array([math.isfinite(e.score) for e in history])
    if np.count_nonzero(known) < 2:
        zs = poly.uniform(q, rng)
        return [np.asarray(done[(r, j)]["x"], dtype=float) if (r, j) in done else to_x(zs[j]) for j in range(q)]
    z = z_all[known]
    ys, _, _ = _standardise(np.array([e.score for e in history], dtype=float)[known])
    gp = fit_gp(z, ys, rng)
    feas = _feasibility(history, z_all, limits, rng)
    ok = np.array([e.status == "ok" for e in history])
    order = np.argsort(-np.array([e.value if e.status == "ok" else -np.inf for e in history]))
    z_best = z_all[order[: min(4, int(np.count_nonzero(ok)))]]
    floor = float(np.min(ys))
    xs: list[FloatArray] = []
    for j in range(q):
        if j > 0:  # kriging believer: the previous point's prediction taken as its value
            zb = (xs[-1] - lower) / span
            z = np.vstack([z, zb])
            z_all = np.vstack([z_all, zb])
            ys = np.append(ys, gp.predict(zb[None, :])[0])
            gp = fit_gp(z, ys, rng, kernel=gp.kernel_)
        zj = maximise_acquisition(Acquisition(gp, xi, floor, feas), poly, z_all, z_best, rng)
        xs.append(np.asarray(done[(r, j)]["x"], dtype=float) if (r, j) in done else to_x(zj))
    return xs
