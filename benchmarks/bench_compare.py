"""Benchmark: the 16 solves of ``supportfem compare`` side by side with a stored baseline.

Runs the comparison exactly as the command line does (its settings, torso and reference designs
from :mod:`supportfem.cli.options`, the solves through :func:`supportfem.study.compare_schemes`,
one process by default) and prints, per solve, the Newton iterations and seconds of this run
beside the baseline's with their ratios; then the median iterations per solve, the total time,
the change of each scheme's mean metrics against the baseline (issue #17's goal: ≤ 1 %), and the
mirror asymmetry of the standing solves (the torso and the belt are mirror-symmetric about
``x = 0``: the largest difference of a node's mirrored position from its mirror partner's [m],
and of their pressures relative to the peak pressure).

    python benchmarks/bench_compare.py [--quick] [--jobs 1] [--baseline PATH] [--write-baseline]
        [--residual-stiffness K] [--wrinkle-smoothing DELTA]

``--residual-stiffness`` / ``--wrinkle-smoothing`` rebuild the designs' fabric laws with another
tension-field regularisation (the sensitivity table of docs/guide/metrics.md); their changes are then
measured against the baseline of the reference laws. ``--write-baseline`` stores this run as the
baseline (a JSON file: per-solve status, iterations, seconds and the five summary metrics, the scheme
means, the asymmetries, and the machine, commit and package version it was measured on). The default baseline is
``benchmarks/baseline_compare_0.2.json`` (``..._quick.json`` with ``--quick``). Timings on a
shared machine vary: compare the ratios, and rerun the baseline in the same session when the
figures matter.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
FORMAT = "supportfem-bench-compare/1"
METRICS = ("support_force_N", "peak_pressure_kPa", "dispersion", "coordination_error_mm", "comfort_index")
GOAL_METRIC_CHANGE = 0.01  # issue #17: the means within 1 %
GOAL_MEDIAN_ITERATIONS = 40


# ---------------------------------------------------------------------------------------------- the record
@dataclass(frozen=True)
class Solve:
    """One solve of the comparison: ``key`` is ``subject/posture/scheme``."""

    key: str
    scheme: str
    posture: str
    status: str
    iterations: int | None
    seconds: float
    metrics: dict[str, float]


@dataclass(frozen=True)
class Run:
    """A whole comparison run (this one, or the stored baseline)."""

    settings: dict[str, Any]
    solves: list[Solve]
    means: dict[str, dict[str, float]]  # scheme -> metric -> mean over the usable solves
    asymmetry: dict[str, dict[str, float]] = field(default_factory=dict)  # key -> {"positions", "pressure"}
    total_seconds: float = math.nan  # wall time of all solves
    machine: dict[str, Any] = field(default_factory=dict)
    commit: str = ""
    version: str = ""
    measured: str = ""

    def by_key(self) -> dict[str, Solve]:
        return {s.key: s for s in self.solves}

    def median_iterations(self) -> float:
        its = [s.iterations for s in self.solves if s.iterations is not None]
        return float(statistics.median(its)) if its else math.nan


class BaselineError(ValueError):
    """The baseline file is missing, not JSON, or not a bench_compare baseline."""


def _need(data: dict[str, Any], name: str, kind: type | tuple[type, ...], where: str) -> Any:
    if name not in data:
        raise BaselineError(f"{where}: missing {name!r}")
    value = data[name]
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
        raise BaselineError(f"{where}: {name!r} must be {kind}, got {type(value).__name__}")
    return value


def _number(value: Any) -> float:
    return math.nan if value is None else float(value)


def run_from_json(data: Any, where: str = "baseline") -> Run:
    """The :class:`Run` a baseline's JSON data holds; :class:`BaselineError` naming what is wrong."""
    if not isinstance(data, dict):
        raise BaselineError(f"{where}: expected a JSON object, got {type(data).__name__}")
    if data.get("format") != FORMAT:
        raise BaselineError(f"{where}: format must be {FORMAT!r}, got {data.get('format')!r}")
    solves = []
    for k, raw in enumerate(_need(data, "solves", list, where)):
        w = f"{where}: solves[{k}]"
        if not isinstance(raw, dict):
            raise BaselineError(f"{w}: expected an object")
        its = raw.get("iterations")
        metrics = _need(raw, "metrics", dict, w)
        solves.append(Solve(
            key=_need(raw, "key", str, w), scheme=_need(raw, "scheme", str, w), posture=_need(raw, "posture", str, w),
            status=_need(raw, "status", str, w), iterations=None if its is None else int(its),
            seconds=float(_need(raw, "seconds", (int, float), w)),
            metrics={str(m): _number(v) for m, v in metrics.items()}))
    if not solves:
        raise BaselineError(f"{where}: no solves")
    means = {str(s): {str(m): _number(v) for m, v in row.items()}
             for s, row in _need(data, "means", dict, where).items()}
    asym = {str(k): {str(m): _number(v) for m, v in row.items()} for k, row in data.get("asymmetry", {}).items()}
    return Run(settings=dict(_need(data, "settings", dict, where)), solves=solves, means=means, asymmetry=asym,
               total_seconds=_number(data.get("total_seconds")), machine=dict(data.get("machine", {})),
               commit=str(data.get("commit", "")), version=str(data.get("version", "")),
               measured=str(data.get("measured", "")))


def run_to_json(run: Run) -> dict[str, Any]:
    """The JSON data of ``run`` (NaN written as ``null``)."""

    def num(v: float) -> float | None:
        return None if not math.isfinite(v) else float(v)

    return {
        "format": FORMAT, "measured": run.measured, "version": run.version, "commit": run.commit,
        "machine": run.machine, "settings": run.settings, "total_seconds": num(run.total_seconds),
        "median_iterations": num(run.median_iterations()),
        "solves": [{"key": s.key, "scheme": s.scheme, "posture": s.posture, "status": s.status,
                    "iterations": s.iterations, "seconds": round(s.seconds, 3),
                    "metrics": {m: num(v) for m, v in s.metrics.items()}} for s in run.solves],
        "means": {s: {m: num(v) for m, v in row.items()} for s, row in run.means.items()},
        "asymmetry": {k: {m: num(v) for m, v in row.items()} for k, row in run.asymmetry.items()},
    }


def read_baseline(path: str | Path) -> Run:
    """The baseline stored at ``path`` by ``--write-baseline``."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise BaselineError(f"cannot read the baseline {p}: {exc}") from exc
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise BaselineError(f"{p} is not JSON: {exc}") from exc
    return run_from_json(data, str(p))


def default_baseline(quick: bool) -> Path:
    return HERE / ("baseline_compare_0.2_quick.json" if quick else "baseline_compare_0.2.json")


# ---------------------------------------------------------------------------------------------- measuring
def _machine() -> dict[str, Any]:
    import scipy

    from supportfem.solver.linsolve import pardiso_available

    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover - platforms without it
        load = []
    return {"node": platform.node(), "processor": platform.processor() or platform.machine(),
            "cpus": os.cpu_count(), "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "pypardiso": pardiso_available(), "loadavg_at_start": load}


def _commit() -> str:
    """The commit of the supportfem package that runs (``+dirty`` if its files differ from it)."""
    import supportfem

    where = Path(supportfem.__file__).resolve().parent
    try:
        sha = subprocess.run(["git", "--no-optional-locks", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                             text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "--no-optional-locks", "status", "--porcelain", "--", "."], cwd=where,
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return sha + ("+dirty" if dirty else "")


def mirror_asymmetry(result: Any, loop_length: float) -> dict[str, float]:
    """How far a solved state is from mirror symmetry about ``x = 0`` (see the module docstring).

    Nodes are paired with their mirror partners through the pattern coordinates ``(u, v)``
    (``u ↦ L − u`` on a loop of length ``L``). Returns ``positions_m`` (max |x_mirrored − x_partner|
    [m]) and ``pressure`` (max |p − p_partner| / max p); NaN when the mesh has no mirror pairing.
    """
    from scipy.spatial import cKDTree

    uv = np.asarray(result.pattern_coords, dtype=float)
    mirror = np.c_[np.mod(loop_length - uv[:, 0], loop_length), uv[:, 1]]
    mirror[np.isclose(mirror[:, 0], loop_length)] = 0.0
    dist, partner = cKDTree(uv).query(mirror)
    if dist.max() > 1e-9:
        return {"positions_m": math.nan, "pressure": math.nan}
    x = np.asarray(result.positions, dtype=float)
    p = np.asarray(result.pressure, dtype=float)
    return {"positions_m": float(np.max(np.abs(x * [-1.0, 1.0, 1.0] - x[partner]))),
            "pressure": float(np.max(np.abs(p - p[partner])) / max(float(p.max()), 1e-300))}


def with_regularisation(designs: dict[str, Any], *, residual_stiffness: float | None = None,
                        wrinkle_smoothing: float | None = None) -> dict[str, Any]:
    """``designs`` (name -> :class:`~supportfem.BeltDesign`) with their fabric laws rebuilt with another
    ``residual_stiffness`` ``k`` and/or ``wrinkle_smoothing`` ``δ`` (``None``: the law's own); the tensile
    curves, Poisson ratios, shear and orientation are the law's. For the sensitivity of the metrics
    to the tension-field regularisation (docs/guide/metrics.md)."""
    from dataclasses import replace

    from supportfem.materials.membrane import IsotropicCurveLaw
    from supportfem.materials.orthotropic import OrthotropicCurveLaw

    out = {}
    for name, design in designs.items():
        law = design.fabric.law
        k = law.residual_stiffness if residual_stiffness is None else residual_stiffness
        d = law.wrinkle_smoothing if wrinkle_smoothing is None else wrinkle_smoothing
        if isinstance(law, OrthotropicCurveLaw):
            new: Any = OrthotropicCurveLaw(law.wale, law.course, shear=law.shear, poisson=law.poisson,
                                           orientation=law.orientation, residual_stiffness=k, wrinkle_smoothing=d)
        elif isinstance(law, IsotropicCurveLaw):
            new = IsotropicCurveLaw(law.curve, poisson=law.poisson, residual_stiffness=k, wrinkle_smoothing=d)
        else:
            raise TypeError(f"design {name!r}: a fabric law with a tension-field regularisation "
                            f"(OrthotropicCurveLaw or IsotropicCurveLaw), got {type(law).__name__}")
        out[name] = replace(design, fabric=replace(design.fabric, law=new))
    return out


def measure(*, quick: bool, jobs: int, postures: list[str], linear_solver: str | None,
            residual_stiffness: float | None = None, wrinkle_smoothing: float | None = None) -> Run:
    """Run the comparison the way ``supportfem compare`` does and collect the figures (the fabric laws
    with another regularisation if ``residual_stiffness`` / ``wrinkle_smoothing`` are given)."""
    from supportfem._version import __version__
    from supportfem.cli import _parser
    from supportfem.cli.options import _settings, _torso_and_designs
    from supportfem.io.tables import read_records
    from supportfem.solver.result import WearingResult
    from supportfem.study import compare_schemes, process_pool

    argv = ["compare", *(["--quick"] if quick else []), "--postures", ",".join(postures)]
    args = _parser().parse_args(argv)
    s = _settings(args)
    torso, designs = _torso_and_designs(args, s["resolution"])
    if residual_stiffness is not None or wrinkle_smoothing is not None:
        designs = with_regularisation(designs, residual_stiffness=residual_stiffness,
                                      wrinkle_smoothing=wrinkle_smoothing)
    options = {} if linear_solver is None else {"linear_solver": linear_solver}
    machine = _machine()
    pool = "serial" if jobs == 1 else process_pool(jobs)
    with tempfile.TemporaryDirectory(prefix="bench-compare-") as out:
        t0 = time.perf_counter()
        try:
            table = compare_schemes(torso, designs, postures, element_size=s["element_size"], friction=args.friction,
                                    executor=pool, out_dir=out, resume=False, save_states=("npz",),
                                    solve_options=options)
        finally:
            if not isinstance(pool, str):
                pool.shutdown()
        total = time.perf_counter() - t0
        records = {rec["key"]: rec for rec in read_records(Path(out) / "results.jsonl")}
        solves, asym = [], {}
        for task in table.tasks:  # in task order; the journal's records (finish order) hold the metrics
            rec = {**task, **records.get(task["key"], {})}
            diag = rec.get("diagnostics") or {}
            its = diag.get("iterations")
            solves.append(Solve(key=rec["key"], scheme=rec["scheme"], posture=rec["posture"], status=rec["status"],
                                iterations=None if its is None else int(its),
                                seconds=float(rec.get("seconds", math.nan)),
                                metrics={m: float(rec.get("metrics", {}).get(m, math.nan)) for m in METRICS}))
            npz = [f for f in rec.get("files", []) if f.endswith(".npz")]
            if rec["posture"] == "standing" and npz:
                asym[rec["key"]] = mirror_asymmetry(WearingResult.load(npz[0]),
                                                    designs[rec["scheme"]].pattern.loop_length)
    means = {row["scheme"]: {m: float(row[m]) for m in METRICS} for row in table.summary()}
    settings = {"quick": quick, "element_size": s["element_size"], "resolution": s["resolution"],
                "postures": postures, "jobs": jobs, "linear_solver": linear_solver or "default"}
    if residual_stiffness is not None:
        settings["residual_stiffness"] = residual_stiffness
    if wrinkle_smoothing is not None:
        settings["wrinkle_smoothing"] = wrinkle_smoothing
    return Run(settings=settings, solves=solves, means=means, asymmetry=asym, total_seconds=total, machine=machine,
               commit=_commit(), version=__version__, measured=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))


# ---------------------------------------------------------------------------------------------- printing
def _ratio(new: float | None, old: float | None) -> float:
    if new is None or old is None or not old:
        return math.nan
    return float(new) / float(old)


def _fmt(v: float | None, spec: str) -> str:
    return "-" if v is None or not math.isfinite(v) else format(v, spec)


def _same(a: float | None, b: float | None) -> bool:
    """Equal to the last bit (two NaN are the same missing value)."""
    if a is None or b is None:
        return a is b
    return a == b or (math.isnan(a) and math.isnan(b))


def metric_changes(run: Run, base: Run) -> dict[str, dict[str, float]]:
    """scheme -> metric -> relative change of the mean against the baseline (NaN if either is missing)."""
    out: dict[str, dict[str, float]] = {}
    for scheme, row in run.means.items():
        ref = base.means.get(scheme, {})
        out[scheme] = {}
        for m in METRICS:
            new, old = row.get(m, math.nan), ref.get(m, math.nan)
            out[scheme][m] = (new - old) / abs(old) if math.isfinite(new) and math.isfinite(old) and old else math.nan
    return out


def report(run: Run, base: Run | None) -> str:
    """The side-by-side text (``base`` None: this run alone)."""
    lines = []
    old = base.by_key() if base is not None else {}
    lines.append(f"{'solve':<34} {'status':>10} {'its':>5} {'base':>5} {'ratio':>6} {'s':>7} {'base':>7} {'ratio':>6}")
    for s in run.solves:
        b = old.get(s.key)
        b_its, b_s = (b.iterations, b.seconds) if b else (None, None)
        lines.append(
            f"{s.posture + '/' + s.scheme:<34} {s.status:>10} {_fmt(s.iterations, 'd'):>5} {_fmt(b_its, 'd'):>5} "
            f"{_fmt(_ratio(s.iterations, b_its), '.2f'):>6} {s.seconds:>7.2f} {_fmt(b_s, '.2f'):>7} "
            f"{_fmt(_ratio(s.seconds, b_s), '.2f'):>6}")
    med, total = run.median_iterations(), run.total_seconds
    if base is not None:
        lines.append(f"median Newton iterations per solve: {med:g} (baseline {base.median_iterations():g}; "
                     f"ratio {_fmt(_ratio(med, base.median_iterations()), '.2f')}; goal <= {GOAL_MEDIAN_ITERATIONS})")
        lines.append(f"total time of the solves: {total:.1f} s (baseline {base.total_seconds:.1f} s; "
                     f"ratio {_fmt(_ratio(total, base.total_seconds), '.2f')})")
        lines.append(f"baseline: {base.measured}, commit {base.commit}, supportfem {base.version}, "
                     f"{base.machine.get('cpus', '?')} cpus, pypardiso {base.machine.get('pypardiso', '?')}")
        changes = metric_changes(run, base)
        lines.append("")
        lines.append("metric means, change against the baseline [%]:")
        lines.append(f"{'scheme':<16}" + "".join(f"{m:>24}" for m in METRICS))
        for scheme, row in changes.items():
            lines.append(f"{scheme:<16}" + "".join(f"{_fmt(100 * row[m], '+.2e'):>24}" for m in METRICS))
        worst = max((abs(v) for row in changes.values() for v in row.values() if math.isfinite(v)), default=math.nan)
        verdict = "holds" if worst <= GOAL_METRIC_CHANGE else "does not hold"
        same = run.means.keys() == base.means.keys() and all(
            _same(run.means[k].get(m), v) for k, row in base.means.items() for m, v in row.items())
        lines.append(f"largest change {_fmt(100 * worst, '.2e')} % (goal <= {100 * GOAL_METRIC_CHANGE:g} %: "
                     f"{verdict}); means {'identical to the last digit' if same else 'not identical'}")
    else:
        lines.append(f"median Newton iterations per solve: {med:g}; total time of the solves: {total:.1f} s")
    if run.asymmetry:
        lines.append("")
        lines.append("mirror asymmetry of the standing solves (positions [m], pressure / peak pressure):")
        for key, row in run.asymmetry.items():
            ref = base.asymmetry.get(key, {}) if base is not None else {}
            lines.append(f"  {key:<32} {_fmt(row['positions_m'], '.1e'):>8} {_fmt(row['pressure'], '.1e'):>8}"
                         + (f"   (baseline {_fmt(ref.get('positions_m'), '.1e')} {_fmt(ref.get('pressure'), '.1e')})"
                            if ref else ""))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="the --quick settings of supportfem compare")
    parser.add_argument("--jobs", type=int, default=1, help="solver processes (default 1: in this process)")
    parser.add_argument("--postures", default="standing,walking,turning,sitting")
    parser.add_argument("--linear-solver", default=None, help="passed to every solve (default: the solver's)")
    parser.add_argument("--baseline", type=Path, default=None, help="baseline JSON (default: see above)")
    parser.add_argument("--write-baseline", action="store_true", help="store this run as the baseline")
    parser.add_argument("--residual-stiffness", type=float, default=None, metavar="K",
                        help="rebuild the fabric laws with this residual stiffness (default: theirs, 1e-3)")
    parser.add_argument("--wrinkle-smoothing", type=float, default=None, metavar="DELTA",
                        help="rebuild the fabric laws with this wrinkle smoothing (default: theirs, 1e-3)")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs must be at least 1. Got {args.jobs}.")
    regularised = args.residual_stiffness is not None or args.wrinkle_smoothing is not None
    if regularised and args.write_baseline:
        parser.error("--write-baseline stores the reference laws' run: not with --residual-stiffness or "
                     "--wrinkle-smoothing")
    path = args.baseline or default_baseline(args.quick)
    base = None
    if not args.write_baseline:
        base = read_baseline(path)
        if base.settings.get("quick") != args.quick:
            parser.error(f"{path} was measured with quick={base.settings.get('quick')}; "
                         f"this run has quick={args.quick}")
    postures = [p.strip() for p in args.postures.split(",") if p.strip()]
    import supportfem

    print(f"supportfem {supportfem.__version__} from {Path(supportfem.__file__).parent}", flush=True)
    run = measure(quick=args.quick, jobs=args.jobs, postures=postures, linear_solver=args.linear_solver,
                  residual_stiffness=args.residual_stiffness, wrinkle_smoothing=args.wrinkle_smoothing)
    print(f"this run: commit {run.commit}, {run.measured}, load average at start {run.machine['loadavg_at_start']}")
    print(report(run, base))
    if args.write_baseline:
        path.write_text(json.dumps(run_to_json(run), indent=1) + "\n", encoding="utf-8")
        print(f"\nwrote the baseline {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
