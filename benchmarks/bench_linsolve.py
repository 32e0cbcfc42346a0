"""Benchmark: does analysing the fixed sparsity pattern once per solve pay for SuperLU?

Records the Newton matrices of real solves (a comparison solve, uniform belt standing on the
30-week torso, at the ``--quick`` and the default element size; and a frictionless wrap of
``--wrap-triangles`` triangles on the elliptic section), then factorises and solves each recorded
system with

* ``reused``: :class:`~supportfem.solver.superlu.SuperLUSolver` as the solves use it — the
  fill-reducing ordering computed at the first matrix of the pattern, later matrices gathered
  into the permuted CSC layout and factorised with ``permc_spec="NATURAL"``;
* ``reused MMD`` / ``reused ND``: the same with the ordering forced to MMD or to the nested
  dissection (``reused`` takes ND from :data:`~supportfem.solver.superlu.ND_MIN_DOFS` unknowns on);
* ``fresh MMD``: ``scipy.sparse.linalg.splu`` with the same ordering (``MMD_AT_PLUS_A``,
  symmetric mode) recomputed at every matrix;
* ``COLAMD``: ``splu``'s default (``COLAMD``, no symmetric mode) at every matrix.

It prints the CPU time of each per matrix (the fastest of ``--repeat`` passes), the ratios to
``reused`` in the same run, and the largest difference of the solutions from ``reused``'s
(relative to their norm). With ``--solve`` it also runs the comparison solve itself with the
fresh-MMD solver in place of the reused one and prints both solves' iterations, CPU seconds and
the largest difference of the final positions. Timings on a shared machine vary: the ratios
within one run are the figures to compare.

    python benchmarks/bench_linsolve.py [--wrap-triangles 20000] [--solve] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

Systems = list[tuple[sp.csr_matrix, np.ndarray]]


def _recording(store: Systems) -> Callable[[str], Any]:
    from supportfem.solver import linsolve

    original = linsolve.get_linear_solver

    def get(name: str) -> Any:
        solve = original(name)

        def recorded(a: sp.csr_matrix, b: np.ndarray) -> np.ndarray:
            store.append((sp.csr_matrix(a, copy=True), np.array(b, dtype=float)))
            return solve(a, b)  # type: ignore[no-any-return]
        return recorded
    return get


def _comparison_solve(element_size: float, resolution: float, get_solver: Callable[[str], Any] | None) -> Any:
    import supportfem as sf
    import supportfem.solver.load_path as load_path
    from supportfem.study import default_designs

    torso = sf.PregnantTorso(gestational_week=30, height=1.63, mass=65, resolution=resolution)
    design = default_designs(torso)["uniform"]
    body = torso.posed("standing")
    saved = load_path.get_linear_solver
    if get_solver is not None:
        load_path.get_linear_solver = get_solver  # type: ignore[assignment]
    try:
        t0 = time.process_time()
        res = sf.solve_wearing(design.pattern, design.fabric, body, element_size=element_size,
                               physics=design.physics(body))
        return res, time.process_time() - t0
    finally:
        load_path.get_linear_solver = saved


def _wrap(n_triangles: int, get_solver: Callable[[str], Any]) -> None:
    import supportfem as sf
    import supportfem.solver.load_path as load_path

    a, b = 0.17, 0.13
    length = sf.bodies.ellipse_perimeter(a, b) / 1.2
    width = 0.10
    h = float(np.sqrt(2 * length * width / n_triangles))
    curve = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
    saved = load_path.get_linear_solver
    load_path.get_linear_solver = get_solver  # type: ignore[assignment]
    try:
        sf.solve_wearing(sf.Band(length=length, width=width), sf.Fabric.isotropic(curve, poisson=0.3),
                         sf.EllipticCylinder(a=a, b=b), friction=0.0, element_size=h, linear_solver="superlu")
    finally:
        load_path.get_linear_solver = saved


class FreshMMD:
    """``splu`` with ``MMD_AT_PLUS_A`` recomputed for every matrix (no reuse), as SuperLUSolver factorises."""

    def __init__(self, permc_spec: str = "MMD_AT_PLUS_A", symmetric: bool = True) -> None:
        self.permc_spec = permc_spec
        self.symmetric = symmetric

    def __call__(self, a: sp.csr_matrix, b: np.ndarray) -> np.ndarray:
        from supportfem.solver.linsolve import LinearSolveError

        opts = {"SymmetricMode": True} if self.symmetric else {}
        try:
            lu = spla.splu(a.tocsc(), permc_spec=self.permc_spec, diag_pivot_thresh=0.01 if self.symmetric else 1.0,
                           options=opts)
        except RuntimeError as exc:
            raise LinearSolveError(str(exc)) from exc
        return np.asarray(lu.solve(b))


def _time_all(systems: Systems, make: Callable[[], Any], repeat: int) -> tuple[float, list[np.ndarray]]:
    best = np.inf
    xs: list[np.ndarray] = []
    for _ in range(repeat):
        solve = make()  # a fresh solver: the reused one orders at its first matrix
        t0 = time.process_time()  # CPU time of this process: less inflated by a shared machine than wall time
        out = [solve(a, b) for a, b in systems]
        best = min(best, time.process_time() - t0)
        xs = out
    return best / len(systems), xs


def _table(label: str, systems: Systems, repeat: int) -> None:
    from supportfem.solver.superlu import SuperLUSolver

    patterns = len({(a.indptr.tobytes(), a.indices.tobytes()) for a, _ in systems})
    n = systems[0][0].shape[0]
    print(f"\n{label}: {len(systems)} systems of {n} unknowns ({systems[0][0].nnz} non-zeros), {patterns} pattern(s)")
    t_ref, x_ref = _time_all(systems, SuperLUSolver, repeat)
    print(f"  {'reused':<10} {1e3 * t_ref:8.2f} ms CPU per system  ratio 1.00  (ordering 'auto')")
    variants: list[tuple[str, Callable[[], Any]]] = [
        ("reused MMD", lambda: SuperLUSolver(ordering="mmd")), ("reused ND", lambda: SuperLUSolver(ordering="nd")),
        ("fresh MMD", FreshMMD), ("COLAMD", lambda: FreshMMD("COLAMD", symmetric=False))]
    for name, make in variants:
        t, xs = _time_all(systems, make, repeat)
        diff = max(float(np.linalg.norm(x - y) / max(float(np.linalg.norm(y)), 1e-300))
                   for x, y in zip(xs, x_ref, strict=True))
        print(f"  {name:<10} {1e3 * t:8.2f} ms CPU per system  ratio {t / t_ref:4.2f}  "
              f"max |x - x_reused| / |x| {diff:.1e}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--wrap-triangles", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=5, help="timing repeats per system set (the fastest counts)")
    parser.add_argument("--solve", action="store_true", help="also the whole solve with fresh MMD orderings")
    args = parser.parse_args()
    for label, h, res in (("comparison solve --quick (2.5 cm)", 0.025, 0.01),
                          ("comparison solve default (1.5 cm)", 0.015, 0.005)):
        systems: Systems = []
        _comparison_solve(h, res, _recording(systems))
        _table(f"{label}, uniform/standing", systems, args.repeat)
        if args.solve:
            from supportfem.solver.superlu import SuperLUSolver

            ref, t_ref = _comparison_solve(h, res, lambda name: SuperLUSolver())
            new, t_new = _comparison_solve(h, res, lambda name: FreshMMD())
            dx = float(np.max(np.abs(new.positions - ref.positions)))
            print(f"  whole solve (CPU): reused {ref.iterations} its {t_ref:.2f} s; fresh MMD {new.iterations} its "
                  f"{t_new:.2f} s (ratio {t_new / t_ref:.2f}); max |Δx| {dx:.1e} m")
    if args.wrap_triangles > 0:
        systems = []
        _wrap(args.wrap_triangles, _recording(systems))
        _table(f"frictionless wrap, {args.wrap_triangles} triangles", systems, 2)


if __name__ == "__main__":
    main()
