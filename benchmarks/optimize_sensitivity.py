"""One-at-a-time sensitivity of the belt design variables (docs/optimize.md, the tornado plot).

From the base design (the uniform reference scheme: levels 1, pre-stretch 0.15, the default
pattern and placement), every variable is moved alone to a low and a high value — a scalar to
its bounds, an elastic level by ±δ (the largest single-level change the step limit of eq. 9
allows) — and Q, the support and the peak pressure are printed. Each evaluation is one quick
solve per posture. Usage: ``python benchmarks/optimize_sensitivity.py [OUT_DIR] [posture ...]``;
``SENSITIVITY_VARIABLES=name,name`` restricts the variables moved.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from supportfem.optimize import BeltDesignSpace, BeltObjective


def main(out: str = "sensitivity", postures: tuple[str, ...] = ("standing",),
         variables: tuple[str, ...] | None = None) -> list[dict[str, float | str]]:
    space = BeltDesignSpace()
    obj = BeltObjective(space, postures=postures)
    x0 = space.base_x()
    lo, hi = space.bounds().T
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)

    def run(x: np.ndarray) -> dict[str, float | str]:
        t0 = time.perf_counter()
        rows = obj.solves(x)
        q = float(np.mean([r["design_score"] for r in rows]))
        return {"Q": q, "support_N": float(np.mean([r["support_force_N"] for r in rows])),
                "peak_kPa": float(max(r["peak_pressure_kPa"] for r in rows)),
                "status": ",".join(str(r["status"]) for r in rows), "seconds": time.perf_counter() - t0}

    base = run(x0)
    print(f"base: {base}", flush=True)
    table: list[dict[str, float | str]] = [{"variable": "base", "low": float("nan"), "high": float("nan"), **{
        f"{k}_low": v for k, v in base.items()}, **{f"{k}_high": v for k, v in base.items()}}]
    for k, name in enumerate(space.names):
        if variables is not None and name not in variables:
            continue
        step = space.limits.delta
        a, b = (x0[k] - step, x0[k] + step) if name.startswith("alpha") else (lo[k], hi[k])
        row: dict[str, float | str] = {"variable": name, "low": float(a), "high": float(b)}
        for tag, v in (("low", a), ("high", b)):
            x = x0.copy()
            x[k] = v
            res = run(x)
            row.update({f"{key}_{tag}": val for key, val in res.items()})
        table.append(row)
        print(json.dumps(row), flush=True)
        (d / "sensitivity.json").write_text(json.dumps(table, indent=1))
    return table


if __name__ == "__main__":
    import os

    chosen = os.environ.get("SENSITIVITY_VARIABLES")
    main(sys.argv[1] if len(sys.argv) > 1 else "sensitivity", tuple(sys.argv[2:]) or ("standing",),
         tuple(chosen.split(",")) if chosen else None)
