"""Benchmark: wear the reference belt designs on the 30-week pregnant torso.

For each scheme × posture × friction coefficient it prints the status, Newton iterations, wall
time, time per iteration and the peak pressure [kPa]; a failure (ConvergenceError) is printed,
not raised. The pattern is sized with :meth:`BeltPattern.for_body` from the convex-hull girth at
the belt height, so the closure really sets the requested pre-stretch.

    python benchmarks/bench_torso_wear.py [--schemes uniform ...] [--postures standing ...]
        [--friction 0.0 0.4] [--element-size 0.01] [--resolution 0.005] [--prestretch 0.15]
"""

from __future__ import annotations

import argparse
import time
import warnings
from dataclasses import replace


def main() -> None:
    import supportfem as sf
    from supportfem.errors import ConvergenceError
    from supportfem.solver.placement import section_hull

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--schemes", nargs="+", default=["uniform", "front_enhanced", "three_zone", "gradient"])
    ap.add_argument("--postures", nargs="+", default=["standing", "sitting", "walking", "turning"])
    ap.add_argument("--friction", nargs="+", type=float, default=[0.0, 0.4])
    ap.add_argument("--element-size", type=float, default=0.01)
    ap.add_argument("--resolution", type=float, default=0.005)
    ap.add_argument("--prestretch", type=float, default=0.15)
    args = ap.parse_args()
    warnings.simplefilter("ignore")

    base = sf.PregnantTorso(gestational_week=30, height=1.63, mass=65, resolution=args.resolution)
    fabric = sf.FABRICS["power_net"]
    print(f"torso: {base.n_triangles} triangles; element size {args.element_size} m")
    print(f"{'scheme':15s} {'posture':9s} {'mu':>4s} {'status':12s} {'iter':>5s} {'time s':>7s} "
          f"{'s/iter':>7s} {'pmax kPa':>8s}")
    for posture in args.postures:
        torso = base if posture == "standing" else base.posed(posture)
        z = sf.Placement().belt_height(torso, sf.BeltPattern())
        hull = section_hull(torso, z)
        girth = float(((hull[1:] - hull[:-1]) ** 2).sum(axis=1).__pow__(0.5).sum())
        pattern = sf.BeltPattern.for_body(girth, prestretch=args.prestretch)
        designs = sf.reference_schemes(fabric, pattern, args.prestretch)
        for scheme in args.schemes:
            design = designs[scheme]
            for mu in args.friction:
                t0 = time.perf_counter()
                try:
                    res = sf.solve_wearing(design.pattern, design.fabric, torso, element_size=args.element_size,
                                           physics=replace(design.physics(torso), friction=mu))
                    status, its, pmax = res.status, res.iterations, float(res.pressure.max()) / 1e3
                except ConvergenceError as exc:
                    status, its, pmax = "FAILED", len(exc.residual_history or []), float("nan")
                dt = time.perf_counter() - t0
                print(f"{scheme:15s} {posture:9s} {mu:4.2f} {status:12s} {its:5d} {dt:7.1f} "
                      f"{dt / max(its, 1):7.2f} {pmax:8.2f}", flush=True)


if __name__ == "__main__":
    main()
