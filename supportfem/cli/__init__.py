"""The ``supportfem`` command: ``supportfem compare`` (the main job), ``wear``, ``motion``, ``optimize``,
``report``, ``explore``, ``--version``.

The subcommands other than ``compare`` and ``wear`` live beside this module: :mod:`.options` (the options
the subcommands share), :mod:`.motion`, :mod:`.optimize` (the ``opt`` add-on, imported only when called)
and :mod:`.display` (``report`` and ``explore``, the ``report`` extra).

Exit codes: 0 success, 2 bad input (with a message naming the option), 1 failed solves or an
unexpected error. Progress goes to stderr, tables to stdout.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError, MissingDependencyError
from ..study.executors import close_executor
from .options import (
    _POSTURES,
    _SCHEMES,
    QUICK,
    _BadInput,
    _body_options,
    _check_fabric,
    _settings,
    _torso_and_designs,
)

__all__ = ["QUICK", "main"]

def _parser() -> argparse.ArgumentParser:
    from .._version import __version__

    top = argparse.ArgumentParser(
        prog="supportfem",
        description="Maternity support belts as compression-free membranes in frictional contact with a pregnant "
                    "body: pressure, lift and comfort.")
    top.add_argument("--version", action="version", version=f"supportfem {__version__}")
    sub = top.add_subparsers(dest="command", metavar="COMMAND")
    c = sub.add_parser(
        "compare", help="compare the four reference belt schemes on a pregnant torso in four postures",
        description="Wear the four reference schemes (uniform, front_enhanced, three_zone, gradient) on the "
                    "parametric pregnant torso in four static postures (standing, walking stance, turning, "
                    "sitting); print the comparison table averaged over postures, and write the tidy CSV, "
                    "pressure maps (PNG, on the flat pattern and on the body) and VTU files (ParaView) of every "
                    "solved state to --out. An interrupted run resumes where it stopped.")
    c.add_argument("--out", default="supportfem-compare", metavar="DIR",
                   help="output directory (default ./supportfem-compare)")
    c.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="parallel solver processes (default: one per core; 1 = run in this process)")
    c.add_argument("--postures", default=",".join(_POSTURES),
                   help="comma-separated postures (default standing,walking,turning,sitting)")
    c.add_argument("--fresh", action="store_true",
                   help="recompute everything instead of resuming from --out (needed to reuse an --out written "
                        "with other settings)")
    c.add_argument("--no-plots", action="store_true", help="skip the pressure maps")
    c.add_argument("--population", type=int, default=None, metavar="N",
                   help="compare over N subjects sampled over the published cohort's ranges (24-34 weeks, "
                        "1.55-1.72 m, 54-76 kg) instead of one torso (--week/--height/--mass are then not used): "
                        "table of mean ± SD, per-subject rows in the CSV, a convergence report; no maps or state "
                        "files")
    c.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the --population sample (default 0)")
    c.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the solves on a dask.distributed cluster (e.g. tcp://10.0.0.5:8786; needs the "
                        "'distributed' extra); the resume journal stays on this machine")
    c.add_argument("--shared-scale", action="store_true",
                   help="one pressure colour scale (0 to the overall peak) for all maps instead of one per map")
    _body_options(c)
    w = sub.add_parser("wear", help="wear one design in one posture and print its pressure range",
                       description="Solve one reference scheme on the torso in one posture; print the pressure range "
                                   "and the main metrics; optionally write the state (.npz or .vtu).")
    w.add_argument("--scheme", default="uniform", help=f"one of {', '.join(_SCHEMES)} (default uniform)")
    w.add_argument("--posture", default="standing", help=f"one of {', '.join(_POSTURES)} (default standing)")
    w.add_argument("--save", default=None, metavar="FILE", help="write the solved state to FILE (.npz or .vtu)")
    w.add_argument("--no-progress", action="store_true",
                   help="no progress bar of the load steps on stderr (default: shown when stderr is a terminal)")
    _body_options(w)
    from .motion import add_parser as _add_motion

    _add_motion(sub)
    from .display import register as _register_display

    _register_display(sub)
    _register_optimize(sub)
    return top


def _register_optimize(sub: Any) -> None:
    """``supportfem optimize`` (the opt extra); registered only when scikit-learn is importable."""
    import importlib.util

    if importlib.util.find_spec("sklearn") is not None:
        from .optimize import add_parser

        add_parser(sub)


def _progress(t0: float) -> Any:
    def report(event: str, info: dict[str, Any]) -> None:
        if event == "start":
            msg = f"{info['total']} solves: {info['skipped']} already done in the output directory, " \
                  f"{info['running']} to run"
        else:
            what = info["status"] if info["status"] != "failed" else "FAILED (" + info["error"][:120] + ")"
            msg = f"[{info['finished']}/{info['total']}] {info['scheme']} / {info['posture']}: {what} " \
                  f"in {info.get('seconds', 0.0):.1f} s"
        print(f"[{time.perf_counter() - t0:7.1f} s] {msg}", file=sys.stderr, flush=True)
    return report


def _posture_table(table: Any) -> str:
    keys = ("support_force_N", "peak_pressure_kPa", "dispersion", "coordination_error_mm", "comfort_index")
    lines = [f"{'posture':<10} {'scheme':<15} {'status':<10} " + " ".join(f"{k:>22}" for k in keys)]
    for row in table.wide():
        cells = " ".join(f"{row.get(k, float('nan')):>22.4g}" for k in keys)
        lines.append(f"{row['posture']:<10} {row['scheme']:<15} {row['status']:<10} {cells}")
    return "\n".join(lines)


def _plots(table_dir: Path, records: list[dict[str, Any]], torso: Any, args: argparse.Namespace) -> int:
    from ..materials.library import FABRICS
    from ..plot import save_pressure_maps
    from ..solver.result import WearingResult
    from ..trajectories import tension_trajectories

    states = [(r, f) for r in records for f in r.get("files", []) if f.endswith(".npz") and Path(f).exists()]
    if not states:
        return 0
    results = [(r, WearingResult.load(f)) for r, f in states]
    vmax = None
    if args.shared_scale:
        vmax = max((float(res.pressure_kpa.max()) for _, res in results), default=1.0) or 1.0
    maps = table_dir / "maps"
    maps.mkdir(exist_ok=True)
    bodies: dict[str, Any] = {}
    n = 0
    for rec, res in results:
        if rec["posture"] not in bodies:
            bodies[rec["posture"]] = torso.posed(rec["posture"])
        title = (f"{rec['scheme']} / {rec['posture']} — torso week {args.week:g}, {args.height:g} m, {args.mass:g} kg; "
                 f"{args.fabric}, pre-stretch {args.prestretch:g}")
        lines = tension_trajectories(res, FABRICS[args.fabric], n_lines=3)
        save_pressure_maps(res, maps / Path(rec["files"][0]).stem, body=bodies[rec["posture"]], title=title,
                           vmax_kpa=vmax, trajectories=lines)
        n += 2
    return n


def _executor(args: argparse.Namespace) -> tuple[Any, Any]:
    """(executor for compare_schemes, function closing it afterwards or None)."""
    if args.scheduler is not None:
        if args.jobs is not None:
            raise _BadInput(f"--jobs and --scheduler exclude each other (the cluster has its workers). "
                            f"Got --jobs {args.jobs}.")
        from ..study.compare import dask_executor

        return dask_executor(args.scheduler)
    if args.jobs == 1:
        return "serial", None
    if args.jobs is not None:
        from ..study.compare import process_pool

        pool = process_pool(args.jobs)
        return pool, pool.shutdown
    return None, None


def _compare(args: argparse.Namespace) -> int:
    from ..io.tables import read_records, write_vtu
    from ..journal import atomic_write
    from ..study.compare import compare_population, compare_schemes

    s = _settings(args)
    postures = [p.strip() for p in args.postures.split(",") if p.strip()]
    bad = [p for p in postures if p not in _POSTURES]
    if bad or not postures:
        raise _BadInput(f"--postures must be a comma-separated list of {', '.join(_POSTURES)}. Got {args.postures!r}.")
    if args.jobs is not None and args.jobs < 1:
        raise _BadInput(f"--jobs must be at least 1. Got {args.jobs}.")
    if args.population is not None and args.population < 1:
        raise _BadInput(f"--population must be at least 1. Got {args.population}.")
    if args.seed < 0:
        raise _BadInput(f"--seed must be a non-negative integer. Got {args.seed}.")
    t0 = time.perf_counter()
    population = args.population is not None
    if population:
        _check_fabric(args)
    else:
        torso, designs = _torso_and_designs(args, s["resolution"])
    out = Path(args.out)
    executor, closer = _executor(args)
    common: dict[str, Any] = {"element_size": s["element_size"], "friction": args.friction, "executor": executor,
                              "out_dir": out, "resume": not args.fresh, "progress": _progress(t0)}
    interrupted = True
    try:
        if population:
            table = compare_population(args.population, seed=args.seed, fabric=args.fabric,
                                       prestretch=args.prestretch, postures=postures,
                                       torso_resolution=s["resolution"], **common)
        else:
            table = compare_schemes(torso, designs, postures, save_states=("npz", "vtu"), **common)
        interrupted = False
    finally:
        close_executor(executor, closer, interrupted=interrupted)
    csv_path = table.save(out / "comparison.csv")
    report = table.format_convergence()
    with atomic_write(out / "convergence.txt") as fh:
        fh.write(report + "\n")
    n_maps = 0
    if not population:
        for p in postures:
            body = torso.posed(p)
            import meshio

            write_vtu(meshio.Mesh(body.vertices, [("triangle", body.triangles)]), out / f"body_{p}.vtu")
        if not args.no_plots:
            try:
                n_maps = _plots(out, read_records(out / "results.jsonl"), torso, args)
            except MissingDependencyError as exc:
                print(f"note: no pressure maps: {exc}", file=sys.stderr)
    if population:
        print(f"supportfem compare: population of {args.population} (seed {args.seed}; 24-34 weeks, 1.55-1.72 m, "
              f"54-76 kg), torso resolution {s['resolution']:g} m; element size {s['element_size']:g} m; "
              f"fabric {args.fabric}; pre-stretch {args.prestretch:g}")
        print()
        print(f"Comparison (mean ± SD over {len(table.subjects)} subjects x {len(table.postures)} postures):")
        print(table.format_summary(spread=True))
    else:
        print(f"supportfem compare: {torso!r}; element size {s['element_size']:g} m; fabric {args.fabric}; "
              f"pre-stretch {args.prestretch:g}")
        print()
        print("Comparison (mean over postures):")
        print(table.format_summary())
        print()
        print(_posture_table(table))
    print()
    print("Convergence: " + report)
    print()
    if population:
        print(f"wrote {csv_path} (per-subject rows) and {out / 'convergence.txt'}")
    else:
        print(f"wrote {csv_path}, {n_maps} pressure maps in {out / 'maps'}, VTU files in {out}")
    print(f"total time {time.perf_counter() - t0:.1f} s")
    failed = table.failures()
    for row in failed:
        print(f"FAILED {row['subject']} / {row['scheme']} / {row['posture']}: {row['error']}", file=sys.stderr)
    return 1 if failed else 0


def _wear(args: argparse.Namespace) -> int:
    from ..metrics import frame_metrics, support_target_mask
    from ..solver.wearing import solve_wearing

    s = _settings(args)
    if args.scheme not in _SCHEMES:
        raise _BadInput(f"--scheme must be one of {', '.join(_SCHEMES)}. Got {args.scheme!r}.")
    if args.posture not in _POSTURES:
        raise _BadInput(f"--posture must be one of {', '.join(_POSTURES)}. Got {args.posture!r}.")
    if args.save is not None and Path(args.save).suffix not in (".npz", ".vtu"):
        raise _BadInput(f"--save must name a .npz or .vtu file. Got {args.save!r}.")
    t0 = time.perf_counter()
    torso, designs = _torso_and_designs(args, s["resolution"])
    design = designs[args.scheme]
    body = torso.posed(args.posture)
    print(f"solving {args.scheme} on {torso!r}, {args.posture} ...", file=sys.stderr, flush=True)
    kw: dict[str, Any] = {"element_size": s["element_size"], **design.physics(body).settings()}
    if args.friction is not None:
        kw["friction"] = args.friction
    show = not args.no_progress and sys.stderr.isatty()
    result = solve_wearing(design.pattern, design.fabric, body, progress=show, **kw)
    m = frame_metrics(result, support_mask=support_target_mask(body, result.body_points),
                      body_load=torso.abdominal_load)
    p = result.pressure_kpa[result.in_contact]
    lo, hi = (float(p.min()), float(p.max())) if p.size else (0.0, 0.0)
    print(f"{args.scheme} / {args.posture}: status {result.status}, {result.iterations} Newton iterations, "
          f"{time.perf_counter() - t0:.1f} s")
    print(f"contact pressure {lo:.3g} .. {hi:.3g} kPa ({hi * 1e3 / 133.322387415:.3g} mmHg peak); "
          f"mean {m['mean_pressure_kPa']:.3g} kPa; support force {m['support_force_N']:.3g} N; "
          f"comfort index {m['comfort_index']:.3g}")
    if args.save is not None:
        if args.save.endswith(".npz"):
            result.save(args.save)
        else:
            from ..io.tables import write_vtu

            write_vtu(result.to_meshio(), args.save)
        print(f"wrote {args.save}")
    return 0 if result.converged or result.status == "no contact" else 1


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (the console script exits with it)."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help / --version exit 0, bad usage exits 2
        return int(exc.code) if isinstance(exc.code, int) else 2
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        if args.command == "motion":
            from .motion import run as _motion

            return _motion(args)
        if getattr(args, "run", None) is not None:
            return int(args.run(args))
        if args.command == "optimize":
            from .optimize import BadOption, run

            try:
                return run(args)
            except BadOption as exc:
                raise _BadInput(str(exc)) from exc
        return _compare(args) if args.command == "compare" else _wear(args)
    except (_BadInput, InvalidInputError) as exc:
        print(f"supportfem {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted; rerun the same command to resume", file=sys.stderr)
        return 1
    except Exception as exc:
        print(f"supportfem {args.command}: failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1

