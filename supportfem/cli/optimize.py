"""``supportfem optimize``: search the belt design on the parametric torso (needs the ``opt`` extra).

Writes to ``--out``: ``journal.jsonl`` (every evaluation, resumed on a rerun), ``evaluations.csv``
(one row per evaluation: round, status, Q, the named variables, the metrics), ``convergence.png``
(best-so-far Q per round), ``best_field.png`` (the best design's elastic level on the flat
pattern) and ``best_<posture>_pattern.png`` / ``_body.png`` (its pressure maps), and
``best.json`` (the best design's variables and metrics).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["add_parser", "run"]

_POSTURES = ("standing", "walking", "turning", "sitting")


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Register the ``optimize`` subcommand on an argparse subparsers object."""
    p: argparse.ArgumentParser = sub.add_parser(
        "optimize", help="search the belt design (Latin hypercube + Gaussian process + UCB; needs supportfem[opt])",
        description="Search the belt's elastic levels, pre-stretch, front width, dip angle and placement height "
                    "for the largest design score Q (eq. 8) over the postures, with p_max <= p_lim as a "
                    "constraint. Journalled: an interrupted run resumes where it stopped.")
    p.add_argument("--budget", default="24+30", metavar="N0+R",
                   help="initial designs + search rounds (default 24+30); every round evaluates --batch designs")
    p.add_argument("--postures", default=",".join(_POSTURES), help="comma-separated postures (default all four)")
    p.add_argument("--aggregate", default="mean", choices=("mean", "worst"), help="Q over postures (default mean)")
    p.add_argument("--quick", action="store_true", help="coarse setting (belt elements 2.5 cm, torso 1 cm)")
    p.add_argument("--jobs", type=int, default=1, metavar="N",
                   help="worker processes (default 1): with --batch 1 they solve the postures of each design in "
                        "parallel, with --batch Q > 1 the Q designs of a round")
    p.add_argument("--batch", type=int, default=1, metavar="Q",
                   help="designs proposed per round (kriging-believer batches; default 1)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--xi", type=float, default=2.0, help="UCB exploration weight (default 2)")
    p.add_argument("--strategy", default="surrogate", choices=("surrogate", "random"),
                   help="surrogate search or the random-search baseline (default surrogate)")
    p.add_argument("--out", default="supportfem-optimize", metavar="DIR", help="output directory")
    p.add_argument("--fresh", action="store_true", help="start the journal anew")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG files")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


class BadOption(ValueError):
    """A bad command-line option (exit code 2)."""


def _budget(text: str) -> tuple[int, int]:
    try:
        a, b = (int(t) for t in text.split("+"))
    except ValueError:
        raise BadOption(f"--budget must be N0+R (e.g. 24+30). Got {text!r}.") from None
    if a < 2 or b < 0:
        raise BadOption(f"--budget needs N0 >= 2 initial designs and R >= 0 rounds. Got {text!r}.")
    return a, b


def run(args: argparse.Namespace) -> int:
    """Run the subcommand; returns the exit code."""
    from ..optimize import BeltDesignSpace, BeltObjective, maximize

    n0, nr = _budget(args.budget)
    postures = tuple(p.strip() for p in args.postures.split(",") if p.strip())
    if not postures or any(p not in _POSTURES for p in postures):
        raise BadOption(f"--postures must be a comma-separated list of {', '.join(_POSTURES)}. Got {args.postures!r}.")
    if args.jobs < 1:
        raise BadOption(f"--jobs must be at least 1. Got {args.jobs}.")
    if args.batch < 1:
        raise BadOption(f"--batch must be at least 1. Got {args.batch}.")
    h, res = (0.025, 0.01) if args.quick else (0.015, 0.005)
    space = BeltDesignSpace()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    journal = out / "journal.jsonl"
    if args.fresh and journal.exists():
        journal.unlink()
    A, b = space.constraints()
    t0 = time.perf_counter()
    from ..study import process_pool
    from ..study.executors import close_executor

    executor = process_pool(args.jobs) if args.jobs > 1 else None
    # one level of parallelism: the designs of a batch, or else the postures of each design
    per_design = executor if args.batch == 1 else None
    objective = BeltObjective(space, postures=postures, aggregate=args.aggregate, element_size=h, resolution=res,
                              executor=per_design)
    interrupted = True
    try:
        result = maximize(objective, space.bounds(), A_ub=A, b_ub=b, n_initial=n0, n_rounds=nr, xi=args.xi,
                          batch_size=args.batch, executor=None if args.batch == 1 else executor, journal=journal,
                          seed=args.seed,
                          progress=not args.no_progress, strategy=args.strategy)
        interrupted = False
    finally:
        if executor is not None:
            close_executor(executor, executor.shutdown, interrupted=interrupted)
    write_csv(out / "evaluations.csv", space.names, result.history)
    best: dict[str, Any] = {"Q": result.fun, "variables": dict(zip(space.names, result.x.tolist(), strict=True)),
                            "message": result.message, "best_per_round": result.best_per_round.tolist()}
    if result.success:
        top = max((e for e in result.history if e.status == "ok"), key=lambda e: e.value)
        best["metrics"] = dict(top.info)
    from ..journal import atomic_write

    with atomic_write(out / "best.json") as fh:
        json.dump(best, fh, indent=2, default=str)
    n_png = 0
    if not args.no_plots:
        n_png = _plots(out, result, space, objective)
    print(f"supportfem optimize: {result.message}; best Q = {result.fun:.4g}")
    for name, v in best["variables"].items():
        print(f"  {name:<15} {v:.4g}")
    print(f"wrote {out / 'evaluations.csv'}, {out / 'best.json'}, {n_png} PNG files; "
          f"total time {time.perf_counter() - t0:.1f} s")
    return 0 if result.success else 1


def write_csv(path: Path, names: tuple[str, ...], history: Any) -> Path:
    """One row per evaluation: round, index, status, Q, seconds, the variables, then the reported metrics
    (Q is blank for an infeasible design; its computed value stays in the journal's ``info``)."""
    from ..journal import atomic_write

    keys = sorted({k for e in history for k, v in e.info.items() if isinstance(v, (int, float)) and k != "Q"})
    with atomic_write(path) as fh:
        w = csv.writer(fh)
        w.writerow(["round", "index", "status", "Q", "seconds", *names, *keys, "error"])
        for e in history:
            w.writerow([e.round, e.index, e.status, e.value, f"{e.seconds:.2f}", *e.x.tolist(),
                        *[e.info.get(k, "") for k in keys], e.error])
    return path


def _plots(out: Path, result: Any, space: Any, objective: Any) -> int:
    from ..journal import atomic_write

    try:
        from matplotlib.figure import Figure
    except ImportError:
        print("note: no plots (matplotlib missing: pip install supportfem[plot])", file=sys.stderr)
        return 0
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure(figsize=(6, 3.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.plot(np.arange(len(result.best_per_round)), result.best_per_round, "o-", ms=3)
    ax.set_xlabel("round (0 = initial design)")
    ax.set_ylabel("best Q so far")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    with atomic_write(out / "convergence.png", "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    if not result.success:
        return 1
    from ..bodies.torso import PregnantTorso
    from ..plot import save_pressure_maps
    from ..solver.wearing import solve_wearing

    w, h, m = objective.subjects[0]
    torso = PregnantTorso(w, h, m, resolution=objective.resolution)
    design = space.design(result.x, torso)
    fig = Figure(figsize=(8, 2.8))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    pm = design.mesh(0.01).mesh
    lv = design.element_levels(design.mesh(0.01))
    tpc = ax.tripcolor(pm.p[0], pm.p[1], pm.t.T, facecolors=lv, cmap="viridis")
    fig.colorbar(tpc, ax=ax, label="elastic level α")
    ax.set_aspect("equal")
    ax.set_xlabel("u along the loop [m] (0 = back centre)")
    ax.set_ylabel("v [m]")
    ax.set_title("best design: elastic field on the flat pattern")
    fig.tight_layout()
    with atomic_write(out / "best_field.png", "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    n = 2
    for posture in objective.postures:
        body = torso.posed(posture)
        r = solve_wearing(design.pattern, design.fabric, body, element_size=objective.element_size,
                          physics=design.physics(body))
        save_pressure_maps(r, out / f"best_{posture}", body_points=body.vertices, title=f"best design, {posture}")
        n += 2
    return n
