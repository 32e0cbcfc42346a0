"""Speed of the surrogate search: seconds per round of the surrogate fit + acquisition, and a budget's total.

Runs the default budget 24 + 30 on the 6-D Hartmann function with the chain limit
``|x_{i+1} − x_i| ≤ 0.3`` (the objective costs microseconds, so the time is the search's own),
prints the wall and CPU seconds of the surrogate + acquisition step of every round (the last
round fits 53 points and proposes the 54th), and the total. With ``--solve-seconds S`` it also
prints the projected wall time of the belt search at S seconds per design evaluation.
``--problem belt_standin`` runs the 7-D belt stand-in instead (:func:`supportfem.optimize.belt_standin`:
a revealed limit ``p_max ≤ 1`` and a failing corner), where every round also fits the processes of
the limit and of the failures (up to three Gaussian processes per round).

Usage: ``python benchmarks/bench_optimize.py [--budget 24+30] [--solve-seconds S] [--problem P]``. Timings on
a shared machine vary; quote them with the machine's load.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from supportfem.optimize import (
    BELT_STANDIN_LIMIT,
    belt_standin,
    belt_standin_constraints,
    chain_constraints,
    hartmann6,
    maximize,
)


def main(budget: str = "24+30", solve_seconds: float | None = None, seed: int = 0,
         problem: str = "hartmann") -> dict[str, float]:
    n0, nr = (int(t) for t in budget.split("+"))
    t0, c0 = time.perf_counter(), time.process_time()
    if problem == "hartmann":
        A, b = chain_constraints(6, 0.3)
        res = maximize(hartmann6, np.array([[0.0, 1.0]] * 6), A_ub=A, b_ub=b, n_initial=n0, n_rounds=nr, seed=seed)
    else:
        A, b = belt_standin_constraints()
        res = maximize(belt_standin, np.array([[0.0, 1.0]] * 7), A_ub=A, b_ub=b, n_initial=n0, n_rounds=nr,
                       seed=seed, constraints={"p_max": BELT_STANDIN_LIMIT})
        print(res.message)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    sec, csec = res.acquisition_seconds, res.acquisition_cpu_seconds
    print(f"{problem}: budget {n0}+{nr} = {res.n_evaluations} evaluations; best {res.fun:.5f}; "
          f"load {os.getloadavg()[0]:.1f}")
    for r in (1, nr // 2, nr):
        if 1 <= r <= nr:
            print(f"  round {r:>3} ({n0 + r - 1} points fitted): surrogate + acquisition {sec[r - 1]:.2f} s wall, "
                  f"{csec[r - 1]:.2f} s CPU")
    print(f"surrogate + acquisition: mean {sec.mean():.2f} s, max {sec.max():.2f} s per round (wall); "
          f"mean {csec.mean():.2f} s, max {csec.max():.2f} s (CPU)")
    print(f"total {wall:.1f} s wall, {cpu:.1f} s CPU (Latin hypercube in the polytope, {nr} rounds)")
    out = {"mean_round_s": float(sec.mean()), "last_round_s": float(sec[-1]) if nr else 0.0, "total_s": wall,
           "cpu_s": cpu, "last_round_cpu_s": float(csec[-1]) if nr else 0.0}
    if solve_seconds is not None:
        proj = res.n_evaluations * solve_seconds + float(sec.sum())
        print(f"projected belt search: {res.n_evaluations} x {solve_seconds:g} s + search = {proj / 60:.1f} min")
        out["projected_belt_s"] = proj
    return out


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--budget", default="24+30")
    p.add_argument("--solve-seconds", type=float, default=None)
    p.add_argument("--problem", choices=("hartmann", "belt_standin"), default="hartmann")
    a = p.parse_args()
    main(a.budget, a.solve_seconds, problem=a.problem)
