"""``supportfem motion``: reference schemes worn through a posture sequence, frame by frame.

Per scheme it writes ``<out>/<scheme>/metrics.csv``, ``belt.xdmf`` and ``body.xdmf``
(:meth:`~supportfem.motion.MotionResult.save`), a journal ``<out>/<scheme>/journal.jsonl`` (an
interrupted run resumes at its last finished frame), and one figure ``<out>/motion.png`` of the
support force ``F_t`` and the peak pressure over time with the phases shaded.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from ..journal import atomic_write

__all__ = ["SEQUENCES", "add_parser", "run"]

SEQUENCES = ("walking", "turning", "sit_to_stand", "day")


def add_parser(sub: Any) -> None:
    """Register the ``motion`` subcommand on the subparsers ``sub`` of the main parser."""
    from .options import _body_options

    m = sub.add_parser(
        "motion", help="wear reference schemes through a posture sequence (walking, turning, sit_to_stand, day)",
        description="Wear one or more reference schemes on the parametric torso through a posture sequence, "
                    "frame by frame with the friction state carried along; print per-phase support and the "
                    "sequence comfort, and write the tidy CSV, the XDMF time series (ParaView) and a PNG of the "
                    "support force and peak pressure over time to --out. An interrupted run resumes.")
    m.add_argument("--scheme", action="append", default=None, metavar="NAME",
                   help="uniform, front_enhanced, three_zone or gradient; repeat or comma-separate for several "
                        "(default uniform)")
    m.add_argument("--sequence", default="walking", help=f"one of {', '.join(SEQUENCES)} (default walking)")
    m.add_argument("--duration", type=float, default=8.0, metavar="S", help="length of the sequence [s] (default 8)")
    m.add_argument("--dt", type=float, default=0.02, metavar="DT", help="time step [s] (default 0.02)")
    m.add_argument("--out", default="supportfem-motion", metavar="DIR",
                   help="output directory (default ./supportfem-motion)")
    m.add_argument("--inertia", default=None, choices=("newmark", "backward_euler"),
                   help="solve every frame after donning dynamically with this implicit scheme (the fabric's "
                        "areal density, no damping; default: quasi-static). A run keyed otherwise in --out is "
                        "refused: use another --out or --fresh")
    m.add_argument("--fresh", action="store_true", help="start anew instead of resuming from --out")
    m.add_argument("--no-progress", action="store_true", help="no progress bar")
    _body_options(m)


def _sequence(name: str, duration: float, dt: float) -> Any:
    from ..bodies.sequences import PostureSequence, day_sequence

    if name == "day":
        return day_sequence(duration, dt=dt)
    if name == "walking":
        return PostureSequence.walking(duration, dt=dt)
    if name == "turning":
        return PostureSequence.turning(duration, dt=dt)
    return PostureSequence.sit_to_stand(duration, dt=dt)


def _phases(seq: Any) -> list[str]:
    labels = getattr(seq, "phase_labels", None)
    return list(labels()) if callable(labels) else [""] * len(seq)


def _figure(results: dict[str, Any], path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    # a Figure of its own (no pyplot): no global backend or figure registry is touched
    fig = Figure(figsize=(8, 5.5))
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    first = next(iter(results.values()))
    phases = list(first.phases)
    t = first.times
    if any(phases):
        start = 0
        colours = ("#f2f2f2", "#dde8f3")
        for k in range(1, len(phases) + 1):
            if k == len(phases) or phases[k] != phases[start]:
                end = t[min(k, len(t) - 1)]
                for ax in (ax1, ax2):
                    ax.axvspan(t[start], end, color=colours[len({*phases[:start]}) % 2], zorder=0)
                ax1.text(0.5 * (t[start] + end), 1.0, phases[start], transform=ax1.get_xaxis_transform(),
                         ha="center", va="bottom", fontsize=8)
                start = k
    for name, res in results.items():
        ax1.plot(res.times, res.metrics["support_force_N"], label=name)
        ax2.plot(res.times, res.metrics["peak_pressure_kPa"], label=name)
    ax1.set_ylabel("support force $F_t$ [N]")
    ax2.set_ylabel("peak pressure [kPa]")
    ax2.set_xlabel("time [s]")
    ax1.legend(fontsize=8)
    fig.tight_layout()
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=120)


def run(args: argparse.Namespace) -> int:
    """Run ``supportfem motion``; returns the exit code."""
    from ..motion import design_motion
    from .options import _SCHEMES, _BadInput, _settings, _torso_and_designs

    s = _settings(args)
    names = [n.strip() for raw in (args.scheme or ["uniform"]) for n in raw.split(",") if n.strip()]
    if args.sequence not in SEQUENCES:
        raise _BadInput(f"--sequence must be one of {', '.join(SEQUENCES)}. Got {args.sequence!r}.")
    if not args.duration > 0:
        raise _BadInput(f"--duration must be a positive number of seconds. Got {args.duration:g}.")
    if not args.dt > 0:
        raise _BadInput(f"--dt must be a positive number of seconds. Got {args.dt:g}.")
    bad = [n for n in names if n not in _SCHEMES]
    if bad or not names:
        raise _BadInput(f"--scheme must name schemes among {', '.join(_SCHEMES)}. Got {', '.join(names)!r}.")
    t0 = time.perf_counter()
    torso, designs = _torso_and_designs(args, s["resolution"])
    seq = _sequence(args.sequence, args.duration, args.dt)
    out = Path(args.out)
    results: dict[str, Any] = {}
    failed = 0
    for name in names:
        print(f"{name}: {len(seq)} frames of {args.sequence} ({args.duration:g} s, dt {args.dt:g} s) ...",
              file=sys.stderr, flush=True)
        kw: dict[str, Any] = {"element_size": s["element_size"], "progress": not args.no_progress,
                              "journal": out / name / "journal.jsonl", "fresh": args.fresh}
        if args.friction is not None:
            kw["friction"] = args.friction
        if args.inertia is not None:
            from ..solver.inertia import Inertia

            kw["inertia"] = Inertia(scheme=args.inertia)
        res = design_motion(designs[name], torso, seq, **kw)
        res.save(out / name)
        results[name] = res
        failed += res.status != "completed"
    if results:
        try:
            _figure(results, out / "motion.png")
        except ImportError as exc:  # matplotlib is optional
            print(f"note: no figure: {exc}", file=sys.stderr)
    print(f"supportfem motion: {torso!r}; {args.sequence}, {args.duration:g} s at dt {args.dt:g} s; "
          f"element size {s['element_size']:g} m")
    print(f"{'scheme':<15} {'phase':<20} {'mean F_t [N]':>12} {'min':>8} {'max':>8} {'p_max [kPa]':>12}")
    for name, res in results.items():
        for phase, row in res.phase_table().items():
            print(f"{name:<15} {phase or '(all)':<20} {row['support_force_N']:>12.2f} {row['support_min_N']:>8.2f} "
                  f"{row['support_max_N']:>8.2f} {row['peak_pressure_kPa']:>12.3f}")
        print(f"{name:<15} status {res.status}; volatility {100 * res.volatility:.1f} %; sequence comfort "
              f"{res.sequence_comfort:.4f}; median iterations per frame "
              f"{float(_median(res.metrics['iterations'][1:])):.0f}")
    print(f"wrote {out} (metrics.csv, belt.xdmf, body.xdmf per scheme; motion.png); "
          f"total time {time.perf_counter() - t0:.1f} s")
    return 1 if failed else 0


def _median(values: Any) -> float:
    import numpy as np

    return float(np.median(values)) if len(values) else 0.0
