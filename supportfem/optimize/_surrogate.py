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
polytope (:meth:`Polytope.pull_inside`), so every proposed point is feasible to round-off.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import LinearConstraint, minimize

from ._polytope import Polytope

FloatArray = NDArray[np.float64]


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
    """``μ + ξσ`` of a fitted process and its gradient, in closed form for the kernel of :func:`fit_gp`.

    ``σ`` is the latent (noise-free) standard deviation ``sqrt(c − k*ᵀ K⁻¹ k*)``.
    """

    def __init__(self, gp: Any, xi: float) -> None:
        k = gp.kernel_
        self.c = float(k.k1.k1.constant_value)
        self.ell = np.asarray(k.k1.k2.length_scale, dtype=float) * np.ones(gp.X_train_.shape[1])
        self.Z = np.asarray(gp.X_train_, dtype=float)
        self.alpha = np.asarray(gp.alpha_, dtype=float).ravel()
        self.L = np.asarray(gp.L_, dtype=float)
        self.xi = xi

    def _k(self, z: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        diff = (z[None, :] - self.Z) / self.ell  # (n, d)
        r = np.sqrt(np.sum(diff * diff, axis=1))
        e = np.exp(-np.sqrt(5.0) * r)
        kv = self.c * (1.0 + np.sqrt(5.0) * r + 5.0 / 3.0 * r * r) * e
        dk = (-5.0 / 3.0 * self.c * (1.0 + np.sqrt(5.0) * r) * e)[:, None] * diff / self.ell  # (n, d)
        return kv, dk, r

    def values(self, zs: FloatArray) -> FloatArray:
        """(m,) ``μ + ξσ`` at the rows of ``zs`` (m, d)."""
        from scipy.linalg import solve_triangular

        diff = (zs[:, None, :] - self.Z[None, :, :]) / self.ell
        r = np.sqrt(np.sum(diff * diff, axis=2))
        kv = self.c * (1.0 + np.sqrt(5.0) * r + 5.0 / 3.0 * r * r) * np.exp(-np.sqrt(5.0) * r)  # (m, n)
        mu = kv @ self.alpha
        v = solve_triangular(self.L, kv.T, lower=True)
        var = np.maximum(self.c - np.sum(v * v, axis=0), 1e-300)
        return np.asarray(mu + self.xi * np.sqrt(var), dtype=float)

    def negative(self, z: FloatArray) -> tuple[float, FloatArray]:
        """``−(μ + ξσ)`` at ``z`` (d,) and its gradient (d,)."""
        from scipy.linalg import cho_solve

        kv, dk, _ = self._k(z)
        mu = float(kv @ self.alpha)
        dmu = dk.T @ self.alpha
        w = cho_solve((self.L, True), kv)
        var = self.c - float(kv @ w)
        if var <= 1e-14 * self.c or self.xi == 0.0:
            return -mu, -dmu
        sd = np.sqrt(var)
        dsd = -(dk.T @ w) / sd
        return -(mu + self.xi * sd), -(dmu + self.xi * dsd)


def maximise_ucb(
    gp: Any, poly: Polytope, z_seen: FloatArray, y_seen: FloatArray, xi: float, rng: np.random.Generator,
    *, n_best: int = 4, n_random: int = 6, min_distance: float = 1e-6,
) -> FloatArray:
    """(d,) the feasible point maximising ``μ + ξσ`` found from ``n_best`` + ``n_random`` starts,
    at least ``min_distance`` (unit box) from every point in ``z_seen``."""
    pred = _Predictor(gp, xi)
    order = np.argsort(-y_seen)
    starts = [z_seen[i] for i in order[:n_best]]
    randoms = poly.uniform(max(n_random, 1) * 32, rng)
    # the random starts: the best of a cheap screen of uniform feasible points
    starts += list(randoms[np.argsort(-pred.values(randoms))[:n_random]])
    cons = LinearConstraint(poly.G, -np.inf, poly.h) if poly.G.shape[0] else ()

    def f(zv: FloatArray) -> float:
        return pred.negative(zv)[0]
    best_z, best_v = None, np.inf
    candidates: list[tuple[float, FloatArray]] = []
    for z0 in starts:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(pred.negative, z0, jac=True, method="SLSQP", bounds=[(0.0, 1.0)] * poly.dim,
                           constraints=cons, options={"maxiter": 100, "ftol": 1e-9})
        zc = poly.pull_inside(np.asarray(res.x, dtype=float))[0]
        candidates.append((f(zc), zc))
    candidates.sort(key=lambda t: t[0])
    for v, zc in candidates:
        if np.min(np.linalg.norm(z_seen - zc, axis=1)) > min_distance and v < best_v:
            best_z, best_v = zc, v
            break
    if best_z is None:  # every local optimum is an evaluated point: take the best random feasible point
        fresh = [r for r in randoms if np.min(np.linalg.norm(z_seen - r, axis=1)) > min_distance]
        best_z = fresh[0] if fresh else randoms[0]
    return np.asarray(best_z, dtype=float)
