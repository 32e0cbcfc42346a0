"""Benchmark: wrap a pre-stretched band on the elliptic section (a = 0.17 m, b = 0.13 m).

Prints, for ~5k, 20k and 80k triangles and each available linear solver: the time of the full wrap
from scratch (wall clock, and the CPU time of the process — all threads — which a loaded machine
inflates much less), Newton iterations, time per iteration split into membrane assembly / contact / linear
solve, peak resident memory, and the ratio of each solver's wrap time to SuperLU's in the same run.
Each case runs in its own subprocess so the memory figure is its own.

    python benchmarks/bench_wrap.py [--sizes 5000 20000 80000] [--solvers superlu pardiso] [--repeat 3]

``--repeat R`` runs every case R times and reports the run with the median wall time (the machine
may be shared: medians, and ratios within one run, are the figures to compare). The last lines fit
``time per iteration ∝ N^p`` for each solver.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time

import numpy as np


def run_case(n_triangles: int, solver: str) -> dict[str, float]:
    import supportfem as sf
    from supportfem.solver import contact as contact_mod
    from supportfem.solver import kernel as kernel_mod
    from supportfem.solver import linsolve

    timers = {"assembly": 0.0, "contact": 0.0, "solve": 0.0}

    def timed(name: str, fun):  # type: ignore[no-untyped-def]
        def wrapper(*args, **kwargs):  # type: ignore[no-untyped-def]
            t = time.perf_counter()
            try:
                return fun(*args, **kwargs)
            finally:
                timers[name] += time.perf_counter() - t
        return wrapper

    kernel_mod.MembraneKernel.evaluate = timed("assembly", kernel_mod.MembraneKernel.evaluate)  # type: ignore[method-assign]
    contact_mod.NodalContact.evaluate = timed("contact", contact_mod.NodalContact.evaluate)  # type: ignore[method-assign]
    original = linsolve.get_linear_solver

    def get_timed(name: str):  # type: ignore[no-untyped-def]
        return timed("solve", original(name))

    import supportfem.solver.wearing as wearing

    wearing.get_linear_solver = get_timed  # type: ignore[assignment]

    a, b = 0.17, 0.13
    length = sf.bodies.ellipse_perimeter(a, b) / 1.2
    width = 0.10
    h = float(np.sqrt(2 * length * width / n_triangles))
    curve = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
    fabric = sf.Fabric.isotropic(curve, poisson=0.3)
    t0 = time.perf_counter()
    c0 = time.process_time()
    res = sf.solve_wearing(sf.Band(length=length, width=width), fabric, sf.EllipticCylinder(a=a, b=b),
                           friction=0.0, element_size=h, linear_solver=solver)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    its = max(res.iterations, 1)
    tension = float(fabric.law.uniaxial_tension(1.2))
    err = float(np.max(np.abs(res.pressure / (tension * sf.EllipticCylinder(a=a, b=b).curvature(res.body_points)) - 1)))
    return {
        "triangles": float(len(res.triangles)), "dofs": float(3 * len(res.positions)), "wall_s": wall, "cpu_s": cpu,
        "iterations": float(res.iterations), "assembly_per_it_s": timers["assembly"] / its,
        "contact_per_it_s": timers["contact"] / its, "solve_per_it_s": timers["solve"] / its,
        "peak_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "converged": float(res.converged), "laplace_error": err,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[5000, 20000, 80000])
    parser.add_argument("--solvers", nargs="+", default=None)
    parser.add_argument("--repeat", type=int, default=1, help="runs per case; the median-wall run is reported")
    parser.add_argument("--case", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        print(json.dumps(run_case(int(args.case[0]), args.case[1])))
        return
    from supportfem.solver.linsolve import pardiso_available

    solvers = args.solvers or (["superlu", "pardiso"] if pardiso_available() else ["superlu"])
    rows = []
    for n in args.sizes:
        for s in solvers:
            runs = []
            for _ in range(max(args.repeat, 1)):
                out = subprocess.run([sys.executable, __file__, "--case", str(n), s], capture_output=True, text=True)
                if out.returncode != 0:
                    print(f"{n} {s}: failed: {out.stderr.strip().splitlines()[-1] if out.stderr else ''}")
                    break
                runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
            if runs:
                runs.sort(key=lambda r: r["wall_s"])
                rows.append((n, s, runs[(len(runs) - 1) // 2]))
    print(f"{'target':>7} {'solver':>8} {'tri':>7} {'dofs':>7} {'wall s':>7} {'cpu s':>7} {'its':>4} {'asm/it':>7} "
          f"{'cont/it':>7} {'lin/it':>7} {'MB':>6} {'vs SLU':>6} {'err':>8}")
    base = {n: r["wall_s"] for n, s, r in rows if s == "superlu"}
    for n, s, r in rows:
        ratio = r["wall_s"] / base[n] if n in base else float("nan")
        print(f"{n:>7} {s:>8} {r['triangles']:>7.0f} {r['dofs']:>7.0f} {r['wall_s']:>7.2f} {r['cpu_s']:>7.2f} "
              f"{r['iterations']:>4.0f} "
              f"{r['assembly_per_it_s']:>7.3f} {r['contact_per_it_s']:>7.3f} {r['solve_per_it_s']:>7.3f} "
              f"{r['peak_rss_MB']:>6.0f} {ratio:>6.2f} {r['laplace_error']:>8.1e}")
    for solver in solvers:
        per_it = {n: (r["wall_s"] / max(r["iterations"], 1.0), r["triangles"]) for n, s, r in rows if s == solver}
        split = {n: (r["assembly_per_it_s"] + r["contact_per_it_s"] + r["solve_per_it_s"], r["triangles"])
                 for n, s, r in rows if s == solver}
        if len(per_it) >= 2:
            xs = np.log([v[1] for v in per_it.values()])
            p_wall = np.polyfit(xs, np.log([v[0] for v in per_it.values()]), 1)[0]
            p_split = np.polyfit(xs, np.log([v[0] for v in split.values()]), 1)[0]
            print(f"time per iteration grows as N^{p_split:.2f} (assembly + contact + linear solve), "
                  f"wall per iteration as N^{p_wall:.2f} ({solver})")


if __name__ == "__main__":
    main()
