"""Surrogate search against random search on a constrained 6-D test function
==========================================================================

:func:`supportfem.optimize.maximize` — a Latin hypercube mapped into the feasible polytope, a
Gaussian process with an anisotropic Matérn 5/2 kernel, and UCB maximised over the polytope —
on the 6-D Hartmann function with the chain limit ``|x_{i+1} − x_i| ≤ 0.3`` (the form of the
manufacturing limit of eq. 9 on the belt's control levels). The reference maximum comes from a
dense constrained multi-start SLSQP. The same budget spent on uniform random feasible points
(``strategy="random"``) is the baseline. Cheap: the objective costs microseconds.

Run ``python examples/plot_optimizer_convergence.py``; :func:`main` returns the numbers
(asserted by ``tests/test_example_optimizer.py``).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import LinearConstraint, minimize

from supportfem.optimize import chain_constraints, hartmann6, maximize

A, B = chain_constraints(6, 0.3)
BOX = np.array([[0.0, 1.0]] * 6)


def constrained_maximum(n_starts: int = 100, seed: int = 1) -> float:
    """The constrained Hartmann maximum from ``n_starts`` feasible SLSQP starts."""
    rng = np.random.default_rng(seed)
    starts: list[np.ndarray] = []
    while len(starts) < n_starts:
        x = rng.random((2048, 6))
        starts.extend(x[np.all(x @ A.T <= B, axis=1)])
    best = -np.inf
    for x0 in starts[:n_starts]:
        r = minimize(lambda x: -hartmann6(x), x0, method="SLSQP", bounds=[(0.0, 1.0)] * 6,
                     constraints=LinearConstraint(A, -np.inf, B), options={"ftol": 1e-12, "maxiter": 300})
        if np.all(A @ r.x <= B + 1e-9):
            best = max(best, -float(r.fun))
    return best


def main(*, n_initial: int = 16, n_rounds: int = 24, seed: int = 0, plot: bool = True) -> dict[str, float]:
    """Run both searches; return the best values, the reference maximum and the largest constraint violation."""
    kw = {"A_ub": A, "b_ub": B, "n_initial": n_initial, "n_rounds": n_rounds, "seed": seed}
    gp = maximize(hartmann6, BOX, **kw)
    rnd = maximize(hartmann6, BOX, strategy="random", **kw)
    ref = constrained_maximum()
    x = np.array([e.x for e in gp.history + rnd.history])
    out = {"search_best": gp.fun, "random_best": rnd.fun, "reference_max": ref,
           "search_gap": ref - gp.fun, "random_gap": ref - rnd.fun,
           "max_violation": float(np.max(x @ A.T - B)), "evaluations": float(gp.n_evaluations)}
    if plot:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 3.5))
        for res, label in ((gp, "GP + UCB"), (rnd, "random feasible points")):
            ax.plot(n_initial + np.arange(n_rounds + 1), res.best_per_round, "o-", ms=3, label=label)
        ax.axhline(ref, color="k", lw=0.8, ls="--", label="constrained maximum")
        ax.set_xlabel("evaluations")
        ax.set_ylabel("best value so far")
        ax.legend()
        fig.tight_layout()
    for k, v in out.items():
        print(f"{k:>15}: {v:.6g}")
    return out


if __name__ == "__main__":
    main()
