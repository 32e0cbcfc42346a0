"""Quasi-static against dynamic frames: one reference scheme walking on the parametric torso.

Solves the same sequence twice (or more) with :func:`supportfem.motion.design_motion` — quasi-static
(``inertia=False``) and with each requested :class:`~supportfem.solver.inertia.Inertia` scheme —
and prints, per frame, the support force ``F_t`` [N] and the peak pressure [kPa] of each run and
their differences, then the largest and the mean absolute difference over the frames after
donning (frame 0, the donned state, is the same in every run). Journals in ``--out`` make an
interrupted run resume.

Run: ``python benchmarks/inertia_difference.py [--duration 1] [--scheme uniform] [--inertia newmark,backward_euler]
[--default] [--out DIR]``.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path
from typing import Any

import numpy as np


def compare(duration: float = 1.0, *, scheme: str = "uniform", schemes: tuple[str, ...] = ("newmark",),
            default: bool = False, out: Path | None = None, dt: float = 0.02,
            stiffness_damping: float = 0.0) -> dict[str, Any]:
    """Run the quasi-static and the dynamic motions (``schemes``, each with ``stiffness_damping`` β [s]);
    returns ``{"frames": table rows, "summary": {...}, "seconds": {...}}`` (differences against the
    quasi-static run; a damped run is named ``"<scheme>-b<β>"``)."""
    import supportfem as sf
    from supportfem.bodies.sequences import PostureSequence
    from supportfem.cli.options import _DEFAULT, QUICK
    from supportfem.motion import design_motion
    from supportfem.study import default_designs

    setting = _DEFAULT if default else QUICK
    torso = sf.PregnantTorso(30.0, 1.63, 65.0, resolution=setting["resolution"])
    design = default_designs(torso)[scheme]
    seq = PostureSequence.walking(duration, dt=dt)
    runs: dict[str, Any] = {}
    seconds: dict[str, float] = {}
    schemes = tuple(s if stiffness_damping == 0.0 else f"{s}-b{stiffness_damping:g}" for s in schemes)
    for name in ("quasi-static", *schemes):
        inertia: Any = False if name == "quasi-static" else sf.Inertia(
            scheme=name.split("-b")[0], stiffness_damping=stiffness_damping)  # type: ignore[arg-type]
        journal = None if out is None else out / name / "journal.jsonl"
        t0 = time.perf_counter()
        runs[name] = design_motion(design, torso, seq, element_size=setting["element_size"], inertia=inertia,
                                   journal=journal)
        seconds[name] = time.perf_counter() - t0
    qs = runs["quasi-static"].metrics
    n = min(len(r.times) for r in runs.values())
    rows = []
    for k in range(n):
        row: dict[str, Any] = {"frame": k, "time": float(qs["time"][k])}
        for name, r in runs.items():
            row[f"F_{name}"] = float(r.metrics["support_force_N"][k])
            row[f"p_{name}"] = float(r.metrics["peak_pressure_kPa"][k])
            if name != "quasi-static":
                row[f"KE_{name}"] = float(r.frames[k].info.kinetic_energy or 0.0)
        rows.append(row)
    summary: dict[str, dict[str, Any]] = {}
    for name in schemes:
        d_f = np.array([r[f"F_{name}"] - r["F_quasi-static"] for r in rows[1:]])
        d_p = np.array([r[f"p_{name}"] - r["p_quasi-static"] for r in rows[1:]])
        f_mean = float(np.mean([r["F_quasi-static"] for r in rows[1:]]))
        p_mean = float(np.mean([r["p_quasi-static"] for r in rows[1:]]))
        summary[name] = {"max_abs_dF_N": float(np.max(np.abs(d_f))), "mean_abs_dF_N": float(np.mean(np.abs(d_f))),
                         "max_abs_dp_kPa": float(np.max(np.abs(d_p))), "mean_abs_dp_kPa": float(np.mean(np.abs(d_p))),
                         "mean_F_N": f_mean, "mean_p_kPa": p_mean,
                         "max_kinetic_energy_J": float(max(r[f"KE_{name}"] for r in rows)),
                         "iterations": float(np.median(runs[name].metrics["iterations"][1:])),
                         "status": runs[name].status}
    summary["quasi-static"] = {"iterations": float(np.median(runs["quasi-static"].metrics["iterations"][1:])),
                               "status": runs["quasi-static"].status}
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        with (out / "difference.csv").open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    return {"frames": rows, "summary": summary, "seconds": seconds}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--dt", type=float, default=0.02)
    ap.add_argument("--scheme", default="uniform")
    ap.add_argument("--inertia", default="newmark", help="comma-separated: newmark, backward_euler")
    ap.add_argument("--default", action="store_true", help="the default setting instead of --quick")
    ap.add_argument("--stiffness-damping", type=float, default=0.0, help="Rayleigh β [s] of the dynamic runs")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    schemes = tuple(s.strip() for s in args.inertia.split(",") if s.strip())
    res = compare(args.duration, scheme=args.scheme, schemes=schemes, default=args.default,
                  out=None if args.out is None else Path(args.out), dt=args.dt,
                  stiffness_damping=args.stiffness_damping)
    schemes = tuple(n for n in res["summary"] if n != "quasi-static")
    names = ["quasi-static", *schemes]
    print("frame  time   " + "  ".join(f"{'F_' + n:>16} {'p_' + n:>16}" for n in names))
    for r in res["frames"]:
        print(f"{r['frame']:5d} {r['time']:6.3f} " + "  ".join(f"{r['F_' + n]:16.6f} {r['p_' + n]:16.6f}"
                                                            for n in names)
              + "  KE " + " ".join(f"{r['KE_' + n]:.3e}" for n in schemes))
    for name, s in res["summary"].items():
        print(name, {k: (round(v, 6) if isinstance(v, float) else v) for k, v in s.items()})
    print("seconds", {k: round(v, 1) for k, v in res["seconds"].items()})


if __name__ == "__main__":
    main()
