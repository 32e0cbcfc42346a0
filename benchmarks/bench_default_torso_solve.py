"""Time the obvious first program on the torso (issue 13, item 3), with the default contact.

A power_net band 14 cm wide cut for 15 % pre-stretch, worn with nothing but ``element_size`` and
``height`` on the standing 30-week torso: the torso is soft (``torso.tissue``), so the solve
presses the belt into :class:`~supportfem.materials.tissue.SoftTissueContact`. Prints the solve
time, Newton iterations and status for each torso resolution given (default: 2.5 mm, the torso's
default). Timings depend on the machine's load: compare runs made in the same session.

    python benchmarks/bench_default_torso_solve.py [--resolution 0.0025 0.005] [--element-size 0.015]
"""

from __future__ import annotations

import argparse
import os
import time

import supportfem as sf


def run(resolution: float, element_size: float) -> dict[str, float | str]:
    """One timed solve; returns the build and solve wall times and the solve's CPU time (all threads) [s],
    iterations and status."""
    t0 = time.perf_counter()
    torso = sf.PregnantTorso(30, 1.63, 65, resolution=resolution)
    body = torso.posed("standing")
    width = 0.14
    z = torso.symphysis_height + sf.Placement().clearance + 0.5 * width
    band = sf.Band(length=torso.girth_at(z) / 1.15, width=width)
    t1, c1 = time.perf_counter(), time.process_time()
    res = sf.solve_wearing(band, sf.FABRICS["power_net"], body, element_size=element_size, height=z)
    t2, c2 = time.perf_counter(), time.process_time()
    return {"build_s": t1 - t0, "solve_s": t2 - t1, "solve_cpu_s": c2 - c1, "iterations": res.iterations,
            "status": res.status,
            "final_step": str(res.info.final_step), "contact_law": str(res.info.contact_law),
            "peak_kPa": float(res.pressure_kpa.max())}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolution", type=float, nargs="+", default=[0.0025])
    ap.add_argument("--element-size", type=float, default=0.015)
    args = ap.parse_args()
    for r in args.resolution:
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
        out = run(r, args.element_size)
        print(f"torso {r * 1e3:g} mm, belt {args.element_size * 1e2:g} cm (load average {load:.1f}): "
              f"build {out['build_s']:.1f} s, solve {out['solve_s']:.1f} s (CPU {out['solve_cpu_s']:.1f} s), "
              f"{out['iterations']} Newton iterations, "
              f"{out['status']} ({out['final_step']}), {out['contact_law']}, peak {out['peak_kPa']:.3g} kPa")


if __name__ == "__main__":
    main()
