"""One reference scheme worn through a walking sequence on the parametric torso, frame by frame.

Prints the number of frames, the Newton iterations per frame after donning (median, max), the
seconds per frame and the donning time separately, the support force range and the
machine's load average (the timings are only comparable between runs at the same load). The issue's
targets: 400 frames (8 s at 0.02 s) at the quick setting in ≤ 3 min on 2 cores, ≤ 10 min at the
default setting, a median of ≤ 4 Newton iterations per frame after donning.

Run: ``python benchmarks/bench_motion.py [--duration 8] [--scheme uniform] [--sequence walking] [--default]
[--rtol 1e-8] [--frame-solver auto|newton|fixed_point] [--predictor extrapolated|carried]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time

import numpy as np


def main() -> None:
    import supportfem as sf
    from supportfem.bodies.sequences import PostureSequence, day_sequence
    from supportfem.cli.options import _DEFAULT, QUICK
    from supportfem.motion import design_motion
    from supportfem.solver.motion import MotionOptions
    from supportfem.study import default_designs

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=8.0)
    ap.add_argument("--dt", type=float, default=0.02)
    ap.add_argument("--scheme", default="uniform")
    ap.add_argument("--sequence", default="walking", choices=("walking", "turning", "sit_to_stand", "day"))
    ap.add_argument("--default", action="store_true", help="the default setting instead of --quick")
    ap.add_argument("--rtol", type=float, default=MotionOptions.rtol, help="Newton tolerance of the frames")
    # (also runs against an older supportfem without ``frame_solver``, for a baseline in the same session)
    solvers = {f.name for f in dataclasses.fields(MotionOptions)} >= {"frame_solver"}
    ap.add_argument("--frame-solver", default=getattr(MotionOptions, "frame_solver", "fixed_point"),
                    choices=("auto", "newton", "fixed_point") if solvers else ("fixed_point",))
    predictors = {f.name for f in dataclasses.fields(MotionOptions)} >= {"predictor"}
    ap.add_argument("--predictor", default=getattr(MotionOptions, "predictor", "carried"),
                    choices=("extrapolated", "carried") if predictors else ("carried",))
    args = ap.parse_args()
    extra: dict[str, str] = {"frame_solver": args.frame_solver} if solvers else {}
    if predictors:
        extra["predictor"] = args.predictor
    options = MotionOptions(rtol=args.rtol, accept_rtol=max(args.rtol, MotionOptions.accept_rtol), **extra)
    setting = _DEFAULT if args.default else QUICK
    torso = sf.PregnantTorso(30.0, 1.63, 65.0, resolution=setting["resolution"])
    design = default_designs(torso)[args.scheme]
    if args.sequence == "day":
        seq = day_sequence(args.duration, dt=args.dt)
    else:
        seq = getattr(PostureSequence, args.sequence)(args.duration, dt=args.dt)
    load0 = os.getloadavg()[0]
    t0, c0 = time.perf_counter(), time.process_time()
    res = design_motion(design, torso, seq, element_size=setting["element_size"], options=options)
    total, cpu = time.perf_counter() - t0, time.process_time() - c0
    its = np.asarray(res.metrics["iterations"][1:], dtype=float)
    frames = len(res.frames) - 1
    per_frame = (total - res.donning_seconds) / max(frames, 1)
    f = np.asarray(res.metrics["support_force_N"], dtype=float)
    print(f"{args.scheme} / {args.sequence}, {args.duration:g} s at dt {args.dt:g} s, "
          f"{'default' if args.default else 'quick'} setting (element {setting['element_size']} m, torso "
          f"{setting['resolution']} m), frame solver {args.frame_solver}, predictor {args.predictor}, "
          f"rtol {options.rtol:g}: "
          f"status {res.status}")
    print(f"frames after donning      {frames}")
    print(f"iterations per frame      median {np.median(its):.0f}, max {its.max():.0f}, mean {its.mean():.1f}")
    print(f"seconds per frame         {per_frame:.2f} (wall, after donning, posing and metrics included)")
    print(f"donning                   {res.donning_seconds:.1f} s ({int(res.metrics['iterations'][0])} iterations)")
    print(f"total                     {total:.1f} s wall, {cpu:.1f} s CPU")
    print(f"support force F_t         {f.min():.2f} .. {f.max():.2f} N, volatility {100 * res.volatility:.1f} %")
    print(f"load average              {load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the end (2 cores)")


if __name__ == "__main__":
    main()
