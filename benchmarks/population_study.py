"""Benchmark: the four reference schemes over a sampled population of pregnant subjects.

Runs :func:`supportfem.study.compare_population` at the quick setting (belt elements 2.5 cm,
torso meshed at 1 cm) over ``--subjects`` subjects (default 36, the published cohort: 24–34
weeks, 1.55–1.72 m, 54–76 kg) in the four postures, prints the summary (mean ± SD over the
subjects × postures), the convergence report and the run time, and writes ``docs/population.md``
with the table beside the published one (Table 3 of the reference paper), the spread over the
subjects, every failure and the run time. The run resumes from ``--out`` (its journal) when
interrupted; the time written is that of the last invocation that computed solves (kept in
``--out/benchmark_time.json``, so that the page can be rewritten from a finished run).

    python benchmarks/population_study.py [--subjects 36] [--seed 0] [--out population-quick]
        [--jobs N | --scheduler tcp://HOST:8786] [--docs docs/population.md] [--fresh]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from pathlib import Path
from typing import Any

PUBLISHED = {  # Table 3 of the reference paper: means over 36 subjects x 4 postures (144 instances)
    "uniform": (28.6, 6.8, 0.31, 3.7, 0.611),
    "front_enhanced": (34.8, 8.3, 0.35, 4.1, 0.596),
    "three_zone": (36.7, 6.0, 0.24, 3.0, 0.726),
    "gradient": (39.4, 4.9, 0.18, 2.3, 0.813),
}
QUICK: dict[str, Any] = {"element_size": 0.025, "torso_resolution": 0.01}


def _cell(row: dict[str, Any], metric: str, digits: int = 3) -> str:
    mean, sd = row[metric], row[f"{metric}_sd"]
    if math.isfinite(sd) and sd <= 1e-9 * abs(mean):
        sd = 0.0  # round-off of equal values
    if not math.isfinite(mean):
        return "–"
    return f"{mean:.{digits}g} ± {sd:.2g}" if math.isfinite(sd) else f"{mean:.{digits}g}"


def _page(table: Any, args: argparse.Namespace, seconds: float, ran: int, subjects: list[Any],
          load: float | None = None) -> str:
    from supportfem.io import SUMMARY_METRICS

    summary = table.summary(spread=True)
    n_cases = sum(r["n_cases"] for r in summary)
    n_used = sum(r["n_used"] for r in summary)
    bad = table.convergence()
    full = args.subjects == 36
    lines = [
        "# The four schemes over a population of pregnant subjects",
        "",
        f"> **Run:** {args.subjects} subject(s) (seed {args.seed}) × {len(table.postures)} postures × "
        f"{len(table.schemes)} schemes = {n_cases} solves at the quick setting (belt elements "
        f"{QUICK['element_size'] * 100:g} cm, torso meshed at {QUICK['torso_resolution'] * 1000:g} mm); "
        f"**{n_used} of {n_cases} converged** ({100.0 * n_used / max(n_cases, 1):.1f} %). "
        + ("" if full else f"**This is not the 36-subject study** of the published comparison: only "
           f"{args.subjects} subject(s) were run (machine time); `python benchmarks/population_study.py` "
           "runs all 36 and rewrites this page.")
        + f" Written by `benchmarks/population_study.py` with supportfem {_version()}.",
        "",
        "The published comparison averages each scheme over 36 subjects in the second and third trimester "
        "(24–34 weeks, 1.55–1.72 m, 54–76 kg) in four postures: 144 posture instances per scheme. This page "
        "does the same with `sample_population` (a Latin hypercube over the published ranges) and the parametric "
        "`PregnantTorso`: each subject wears the four reference schemes cut for her girth at the belt line "
        "(pre-stretch 0.15, `power_net`). The published numbers are quoted as they are; nothing was tuned to them.",
        "",
        "## How to regenerate",
        "",
        "```bash",
        "supportfem compare --population 36 --seed 0 --quick --out population-quick      # on this machine",
        "python benchmarks/population_study.py --subjects 36                               # and this page",
        "# on a dask.distributed cluster (pip install 'supportfem[distributed]' on every machine):",
        "dask scheduler                                   # on the scheduler machine, prints tcp://HOST:8786",
        "dask worker tcp://HOST:8786 --nthreads 1         # on each worker machine (one thread per solve)",
        "supportfem compare --population 36 --quick --scheduler tcp://HOST:8786 --out population-quick",
        "```",
        "",
        "The journal `results.jsonl` is written by the command (the client), not by the workers: an "
        "interrupted run resumes from it on the client machine, whatever cluster ran the solves. From Python:",
        "",
        "```python",
        "from distributed import Client",
        "from supportfem.study import compare_population",
        "",
        "with Client(\"tcp://HOST:8786\") as client:        # or Client(LocalCluster(...)), or no executor at all",
        "    table = compare_population(36, seed=0, element_size=0.025, torso_resolution=0.01,",
        "                               executor=client.get_executor(), out_dir=\"population-quick\")",
        "print(table.format_summary(spread=True)); print(table.format_convergence())",
        "```",
        "",
        "## Results: mean ± standard deviation over the converged solves",
        "",
        "Bold: supportfem (mean ± SD over subjects × postures, converged solves only); in brackets: the published "
        "mean (no spread published).",
        "",
        "| scheme | " + " | ".join(h for _, h in SUMMARY_METRICS) + " | solves in the mean |",
        "|---|" + "---|" * (len(SUMMARY_METRICS) + 1),
    ]
    for row in summary:
        pub = PUBLISHED.get(row["scheme"])
        cells = [f"**{_cell(row, m)}**" + (f" ({pub[k]:g})" if pub else "") for k, (m, _) in enumerate(SUMMARY_METRICS)]
        lines.append(f"| {row['scheme']} | " + " | ".join(cells) + f" | {row['n_used']}/{row['n_cases']} |")
    ours = sorted(summary, key=lambda r: -r["support_force_N"] if math.isfinite(r["support_force_N"]) else 0.0)
    theirs = sorted(PUBLISHED, key=lambda k: -PUBLISHED[k][0])
    lines += ["", "Ranking by support force: supportfem " + " > ".join(r["scheme"] for r in ours)
              + "; published " + " > ".join(theirs) + ". docs/comparison.md discusses, on the 30-week torso, why "
              "the magnitudes and the ranking differ from the published ones (the schemes here are the documented "
              "hand designs, not the paper's optimised field)."]
    lines += ["", "## Spread over the subjects", "",
              "Each subject's mean over the postures (converged solves) of the support force [N] and the peak "
              "pressure [kPa]:", "",
              "| subject | week | height [m] | mass [kg] | " + " | ".join(
                  f"{s}: force / peak" for s in table.schemes) + " |",
              "|---|---|---|---|" + "---|" * len(table.schemes)]
    wide = table.wide()
    for label, subj in zip(table.subjects, subjects, strict=False):
        cells = []
        for scheme in table.schemes:
            rows = [r for r in wide if r["subject"] == label and r["scheme"] == scheme
                    and r["status"] in ("converged", "no contact")]
            f = [r["support_force_N"] for r in rows if math.isfinite(r["support_force_N"])]
            p = [r["peak_pressure_kPa"] for r in rows if math.isfinite(r["peak_pressure_kPa"])]
            cells.append(f"{sum(f) / len(f):.3g} / {sum(p) / len(p):.3g}" if f and p else "–")
        lines.append(f"| {label} | {subj.gestational_week:.1f} | {subj.height:.3f} | {subj.mass:.1f} | "
                     + " | ".join(cells) + " |")
    lines += ["", "## Convergence", "", "```", table.format_convergence(), "```", ""]
    if bad:
        lines += _failures(bad, wide, n_cases)
    if not bad:
        lines += ["Every solve converged (status `converged` or `no contact`); none is left out of the means.", ""]
    per_task = [t.get("seconds") for t in table.tasks if isinstance(t.get("seconds"), (int, float))]
    lines += [
        "## Run time", "",
        f"{ran} solve(s) computed in {seconds:.0f} s wall time "
        f"({seconds / max(ran, 1):.1f} s per solve) on {os.cpu_count()} core(s) "
        f"({args.jobs or os.cpu_count()} worker process(es)" + (f", scheduler {args.scheduler}" if args.scheduler
                                                                   else "") + f"; {platform.machine()}, Python "
        f"{platform.python_version()}); mean time of one solve in its worker: "
        + (f"{sum(per_task) / len(per_task):.1f} s" if per_task else "–")
        + ". The machine was shared with other jobs during the run"
        + (f" (load average {load:.0f} on {os.cpu_count()} cores at its end)" if load is not None else "")
        + ", so the times are indicative only.",
        "",
    ]
    return "\n".join(lines)


def _span(values: list[float], fmt: str) -> str:
    v = sorted(x for x in values if isinstance(x, (int, float)) and math.isfinite(x))
    if not v:
        return "–"
    return format(v[0], fmt) if v[0] == v[-1] else f"{v[0]:{fmt}}–{v[-1]:{fmt}}"


def _failures(bad: list[dict[str, Any]], wide: list[dict[str, Any]], n_cases: int) -> list[str]:
    """What the solves that did not converge have in common, from their diagnostics and metrics."""
    from collections import Counter

    from supportfem.solver.options import ACCEPT_RTOL, MAX_BISECTIONS, SLIDE_FRACTION

    def count(key: str) -> str:
        return ", ".join(f"{k} {n}" for k, n in sorted(Counter(b[key] for b in bad).items()))

    rows = {(r["subject"], r["posture"], r["scheme"]): r for r in wide}
    subjects = sorted({b["subject"] for b in bad}, key=lambda s: (len(s), s))
    out = [f"**{len(bad)} of {n_cases} solves did not converge** ({100.0 * len(bad) / max(n_cases, 1):.1f} %), "
           f"on {len(subjects)} subject(s) ({', '.join(subjects)}). By status: {count('status')}; by posture: "
           f"{count('posture')}; by scheme: {count('scheme')}. They are left out of the means (the last column "
           "of the results table counts the solves in each mean).", ""]
    sliding = [b for b in bad if b["status"] == "sliding"]
    if sliding:
        diag = [b["diagnostics"] for b in sliding]
        met = [rows.get((b["subject"], b["posture"], b["scheme"]), {}) for b in sliding]
        out += [
            f"`sliding` ({len(sliding)}): the last release step found no static equilibrium after "
            f"{MAX_BISECTIONS} bisections while at least {SLIDE_FRACTION:.0%} of the touching nodes were at the "
            "Coulomb limit (or the contact zone drifted by more than half the band's width). Here the states "
            f"ended with a residual of {_span([d.get('final_residual') for d in diag], '.1e')} of the force scale "
            f"(a converged solve: ≤ {ACCEPT_RTOL:g}), after {_span([d.get('iterations') for d in diag], '.0f')} "
            f"Newton iterations, with a mean slip of {_span([m.get('slip_mm') for m in met], '.1f')} mm, support "
            f"{_span([m.get('support_force_N') for m in met], '.2f')} N and peak "
            f"{_span([m.get('peak_pressure_kPa') for m in met], '.2f')} kPa. Such a belt is near an equilibrium "
            "with most of its contact at the friction limit, on the verge of sliding down the bump, and the "
            "quasi-static solve does not decide between sticking and sliding. These states are not shown to "
            "be equilibria and are not used.", ""]
    return out


def _version() -> str:
    from supportfem import __version__

    return __version__


def main(argv: list[str] | None = None) -> int:
    from supportfem.bodies import sample_population
    from supportfem.study import compare_population, dask_executor, process_pool

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--subjects", type=int, default=36)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="population-quick")
    ap.add_argument("--jobs", type=int, default=None)
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--docs", default=str(Path(__file__).resolve().parents[1] / "docs" / "population.md"))
    ap.add_argument("--fresh", action="store_true")
    args = ap.parse_args(argv)

    close = None
    executor: Any = None
    if args.scheduler:
        executor, close = dask_executor(args.scheduler)
    elif args.jobs:
        pool = process_pool(args.jobs)
        executor, close = pool, pool.shutdown
    ran = [0]

    def progress(event: str, info: dict[str, Any]) -> None:
        if event == "start":
            ran[0] = info["running"]
            print(f"{info['total']} solves, {info['skipped']} already in {args.out}, {info['running']} to run",
                  flush=True)
        else:
            print(f"[{info['finished']}/{info['total']}] {info['subject']} {info['scheme']} / {info['posture']}: "
                  f"{info['status']} in {info.get('seconds', 0.0):.1f} s", flush=True)

    t0 = time.perf_counter()
    try:
        table = compare_population(args.subjects, seed=args.seed, executor=executor, out_dir=args.out,
                                   resume=not args.fresh, progress=progress, **QUICK)
    finally:
        if close is not None:
            close()
    seconds = time.perf_counter() - t0
    print(table.format_summary(spread=True))
    print(table.format_convergence())
    print(f"{ran[0]} solves in {seconds:.1f} s")
    timing = Path(args.out) / "benchmark_time.json"
    if ran[0] > 0:  # the time of the invocation that computed the solves, kept for a page rewritten later
        load: float | None = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
        timing.write_text(json.dumps({"seconds": seconds, "solves": ran[0], "jobs": args.jobs,
                                      "scheduler": args.scheduler, "load": load}), encoding="utf-8")
    elif timing.exists():
        kept = json.loads(timing.read_text(encoding="utf-8"))
        seconds, ran[0], args.jobs, args.scheduler = kept["seconds"], kept["solves"], kept["jobs"], kept["scheduler"]
        load = kept.get("load")
    else:
        load = None
    table.save(Path(args.out) / "comparison.csv")
    subjects = sample_population(args.subjects, seed=args.seed)
    Path(args.docs).write_text(_page(table, args, seconds, ran[0], subjects, load), encoding="utf-8")
    print(f"wrote {args.docs}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
