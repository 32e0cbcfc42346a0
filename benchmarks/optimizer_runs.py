"""Summarise belt-optimizer runs for docs/optimize.md, beside the reference schemes and the published curve.

Usage::

    python benchmarks/optimizer_runs.py [--references REF.json] [--plot PNG] DIR [DIR ...]

Every ``DIR`` is the output directory of a ``supportfem optimize --out DIR`` run (its
``journal.jsonl`` is read, finished or not). Printed per run, as Markdown: the strategy and seed;
the evaluations with their status counts; seconds per design (median, mean, max, sum); the best
feasible Q after 1, 8, 24, 34, 39, 44 and 54 evaluations; the best design's variables and its
metrics in every posture. Then the four reference schemes on the same subject path and setting
(``SubjectParameters(30, 1.63, 65)``, quick: belt elements 2.5 cm, torso 1 cm), solved once and
cached in ``REF.json`` (default ``optimizer_references.json`` in the first ``DIR``'s parent).

``--plot PNG`` draws the convergence figure: the best feasible Q per search round (round 0 = after
the initial design, or the first ``n_initial`` random points) of every run, and the published
curve of the framework (0.612 → 0.731 after 10 rounds, 0.764 at 15, 0.792 at 30). The two Q are
not on one scale (the published normalisations are not given); the figure compares shapes.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

import numpy as np

from supportfem.optimize import BeltDesignSpace

POSTURES = ("standing", "walking", "turning", "sitting")
PUBLISHED = ((0, 0.612), (10, 0.731), (15, 0.764), (30, 0.792))  # (round, best score), sec. 3.2
METRICS = ("design_score", "support_force_N", "peak_pressure_kPa", "pressure_fluctuation_kPa",
           "coordination_error_mm", "manufacturing_complexity", "iterations")


def load(run: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The journal's search settings and its evaluations in (round, index) order."""
    lines = [json.loads(line) for line in (run / "journal.jsonl").read_text().splitlines() if line.strip()]
    settings = lines[0]["settings"]["search"]
    ev = sorted((r for r in lines[1:] if "x" in r), key=lambda r: (r["round"], r["index"]))
    return settings, ev


def best_after(ev: list[dict[str, Any]]) -> list[float]:
    """Best feasible Q after each evaluation (−inf before the first feasible one)."""
    best, out = -np.inf, []
    for r in ev:
        if r["status"] == "ok" and r["value"] is not None:
            best = max(best, float(r["value"]))
        out.append(best)
    return out


def best_per_round(ev: list[dict[str, Any]], n_initial: int) -> list[float]:
    """Best feasible Q after round 0 (the initial design) and after every later round that finished."""
    curve = best_after(ev)
    rounds = sorted({r["round"] for r in ev})
    out = []
    for k in rounds:
        last = max(i for i, r in enumerate(ev) if r["round"] == k)
        if k == 0 and last + 1 < n_initial:
            break
        out.append(curve[last])
    return out


def summarise(run: Path, names: tuple[str, ...]) -> dict[str, Any]:
    settings, ev = load(run)
    strategy = settings.get("strategy", "surrogate")
    secs = [float(r["seconds"]) for r in ev]
    stat = {s: sum(r["status"] == s for r in ev) for s in ("ok", "infeasible", "failed")}
    curve = best_after(ev)
    print(f"### {run.name}: {strategy}, seed {settings['seed']}, {len(ev)} of "
          f"{settings['n_initial'] + settings['n_rounds'] * settings['batch_size']} evaluations, {stat}")
    if secs:
        print(f"- seconds per design: median {statistics.median(secs):.0f}, mean {statistics.mean(secs):.0f}, "
              f"max {max(secs):.0f}, sum {sum(secs):.0f}")
    marks = [k for k in (1, 8, 24, 34, 39, 44, 54) if k <= len(curve)]
    print("- best feasible Q after n evaluations: " + ", ".join(f"{k}: {curve[k - 1]:.3f}" for k in marks))
    ok = [r for r in ev if r["status"] == "ok"]
    if not ok:
        return {"name": run.name, "strategy": strategy, "seed": settings["seed"], "rounds": []}
    b = max(ok, key=lambda r: r["value"])
    print(f"- best: evaluation {ev.index(b) + 1} (round {b['round']}), Q {b['value']:.3f}, "
          f"max peak {b['info'].get('max_peak_kPa', np.nan):.2f} kPa")
    print("- variables: " + ", ".join(f"{k} {v:.4g}" for k, v in zip(names, b["x"], strict=True)))
    for m in METRICS:
        vals = [b["info"].get(f"subject0/{p}/{m}", np.nan) for p in POSTURES]
        print(f"  - {m}: " + ", ".join(f"{p} {v:.3g}" for p, v in zip(POSTURES, vals, strict=True)))
    over = [r for r in ev if r["status"] == "infeasible"]
    if over:
        print(f"- over p_lim: {len(over)}; their pre-stretch mean "
              f"{np.mean([r['x'][names.index('prestretch')] for r in over]):.3f}")
    xs = np.array([r["x"] for r in ev])
    lv = [i for i, n in enumerate(names) if n.startswith("alpha")]
    print(f"- mean of the evaluated points: level {xs[:, lv].mean():.3f}, pre-stretch "
          f"{xs[:, names.index('prestretch')].mean():.3f}")
    return {"name": run.name, "strategy": strategy, "seed": settings["seed"],
            "rounds": best_per_round(ev, int(settings["n_initial"]))}


def references(path: Path) -> list[dict[str, Any]]:
    """The four reference schemes in the four postures (quick, subject path), cached at ``path``."""
    if path.exists():
        rows: list[dict[str, Any]] = json.loads(path.read_text())
        return rows
    from supportfem.bodies.population import SubjectParameters
    from supportfem.study import compare_schemes

    table = compare_schemes([SubjectParameters(30, 1.63, 65, index=0)], None, list(POSTURES), element_size=0.025,
                            torso_resolution=0.01, zones=False, executor="serial")
    rows = [{k: v for k, v in r.items() if isinstance(v, (str, int, float)) or v is None} for r in table.wide()]
    path.write_text(json.dumps(rows, indent=1))
    return rows


def print_references(rows: list[dict[str, Any]]) -> None:
    print("### reference schemes (quick, subject path)")
    for s in ("uniform", "front_enhanced", "three_zone", "gradient"):
        rr = [r for r in rows if r["scheme"] == s]
        q = [float(r["design_score"]) for r in rr]
        print(f"- {s}: Q mean {np.mean(q):.3f} min {min(q):.3f}; support " + " / ".join(
            f"{float(r['support_force_N']):.2f}" for r in rr) + f" N; peak max "
            f"{max(float(r['peak_pressure_kPa']) for r in rr):.2f} kPa; Π mean "
            f"{np.mean([float(r['pressure_fluctuation_kPa']) for r in rr]):.3f} kPa; Δ mean "
            f"{np.mean([float(r['coordination_error_mm']) for r in rr]):.2f} mm; "
            f"R {float(rr[0]['manufacturing_complexity']):.3f}")


def plot(runs: list[dict[str, Any]], png: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.2))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    for r in runs:
        y = np.array(r["rounds"], dtype=float)
        if not len(y):
            continue
        surrogate = r["strategy"] == "surrogate"
        ax.step(np.arange(len(y)), np.where(np.isfinite(y), y, np.nan), where="post",
                lw=2.2 if surrogate else 1.2, ls="-" if surrogate else "--",
                label=f"{'GP + UCB' if surrogate else 'random search'}, seed {r['seed']}")
    pr, pq = zip(*PUBLISHED, strict=True)
    ax.plot(pr, pq, "ko:", label="published (its own Q scale)")
    ax.set_xlabel("search round (0 = after the 24 initial designs)")
    ax.set_ylabel("best feasible Q so far")
    ax.set_title("Belt search, quick setting, four postures, mean Q, p_max ≤ p_lim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(png, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--references", type=Path, default=None)
    ap.add_argument("--plot", type=Path, default=None)
    args = ap.parse_args()
    names = BeltDesignSpace().names
    runs = [summarise(r, names) for r in args.runs]
    ref = args.references or args.runs[0].resolve().parent / "optimizer_references.json"
    print_references(references(ref))
    if args.plot is not None:
        plot(runs, args.plot)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
