"""One-at-a-time sensitivity of every belt design variable and its tornado plot (docs/optimize.md).

From the base design (the uniform reference scheme: levels 1, pre-stretch 0.15, the default pattern
and placement) every variable of the default :class:`~supportfem.optimize.BeltDesignSpace` — the
eight elastic levels ``alpha[i,j]`` (4 along the loop from the back centre × 2 across the width from
the bottom), the pre-stretch, the front width, the dip and the placement (clearance) — plus the side
and back widths (fixed in the default space; here ±2 cm around the base) is moved alone to a low
and a high value, the others at the base: a scalar to its bounds; an elastic level by ±δ, the
largest single-level move the step limit of eq. 9 allows with its neighbours at 1 (its bounds
α_min, α_max are not reachable alone). Printed per move: Q, the support, the peak pressure, the
status and the wall time; one quick solve per posture.

Usage: ``python benchmarks/optimize_sensitivity.py [OUT_DIR] [posture ...]`` (default
``sensitivity standing``). ``OUT_DIR/sensitivity.json`` is rewritten after every variable and read
back on a rerun (the variables already there are not solved again); ``--plot PNG`` only draws the
tornado of an existing ``OUT_DIR/sensitivity.json``; ``SENSITIVITY_VARIABLES=name,name`` restricts
the variables moved.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from supportfem.optimize import BeltDesignSpace, BeltObjective

WIDTH_STEP = 0.02  # [m] the side/back width move (fixed variables of the default space)


def space() -> BeltDesignSpace:
    """The default space with the side and back widths free (±2 cm around the base pattern's)."""
    base = BeltDesignSpace()
    sw, bw = base.base_pattern.side_width, base.base_pattern.back_width
    return BeltDesignSpace(side_width=(sw - WIDTH_STEP, sw + WIDTH_STEP), back_width=(bw - WIDTH_STEP, bw + WIDTH_STEP))


def main(out: str = "sensitivity", postures: tuple[str, ...] = ("standing",),
         variables: tuple[str, ...] | None = None) -> list[dict[str, Any]]:
    """Run (or resume) the sensitivity; returns the table (one row per variable, the base first)."""
    sp = space()
    obj = BeltObjective(sp, postures=postures)
    x0 = sp.base_x()
    lo, hi = sp.bounds().T
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    path = d / "sensitivity.json"
    table: list[dict[str, Any]] = json.loads(path.read_text()) if path.exists() else []
    if table and table[0].get("postures") != list(postures):
        raise SystemExit(f"{path} holds postures {table[0].get('postures')}, not {list(postures)}")
    have = {r["variable"] for r in table}

    def run(x: np.ndarray) -> dict[str, Any]:
        t0 = time.perf_counter()
        rows = obj.solves(x)
        ok = [r for r in rows if r["status"] != "failed"]
        if not ok:
            return {"Q": math.nan, "support_N": math.nan, "peak_kPa": math.nan, "status": "failed",
                    "seconds": time.perf_counter() - t0}
        return {"Q": float(np.mean([r["design_score"] for r in ok])),
                "support_N": float(np.mean([r["support_force_N"] for r in ok])),
                "peak_kPa": float(max(r["peak_pressure_kPa"] for r in ok)),
                "status": ",".join(str(r["status"]) for r in rows), "seconds": time.perf_counter() - t0}

    def save() -> None:
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(table, indent=1))
        os.replace(tmp, path)

    if "base" not in have:
        base = run(x0)
        table.insert(0, {"variable": "base", "postures": list(postures), "value": None, **base})
        print(f"base: {json.dumps(table[0])}", flush=True)
        save()
    for k, name in enumerate(sp.names):
        if name in have or (variables is not None and name not in variables):
            continue
        step = sp.limits.delta
        a, b = (x0[k] - step, x0[k] + step) if name.startswith("alpha") else (lo[k], hi[k])
        row: dict[str, Any] = {"variable": name, "base": float(x0[k]), "low": float(a), "high": float(b)}
        for tag, v in (("low", a), ("high", b)):
            x = x0.copy()
            x[k] = v
            row.update({f"{key}_{tag}": val for key, val in run(x).items()})
        table.append(row)
        print(json.dumps(row), flush=True)
        save()
    return table


_LABELS = {"prestretch": "pre-stretch", "front_width": "front width", "side_width": "side width",
           "back_width": "back width", "dip_angle_deg": "dip angle", "clearance": "placement (clearance)"}
_SITES = ("back", "side", "front", "side'")  # control point i along the loop from the back centre


def label(name: str) -> str:
    """Readable name of a variable (``alpha[2,1]`` → ``level front, top``)."""
    if name.startswith("alpha["):
        i, j = (int(v) for v in name[6:-1].split(","))
        return f"level {_SITES[i % 4]} {'bottom' if j == 0 else 'top'}"
    return _LABELS.get(name, name)


def tornado(table: list[dict[str, Any]], png: str | Path) -> Path:
    """Draw ΔQ and Δsupport of every move (sorted by the largest |ΔQ|) to ``png``; returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = table[0]
    rows = sorted(table[1:], key=lambda r: max(abs(r["Q_low"] - base["Q"]), abs(r["Q_high"] - base["Q"])))
    y = np.arange(len(rows))
    fig, axes = plt.subplots(1, 2, figsize=(11, 0.42 * len(rows) + 1.6), sharey=True)
    for ax, key, unit in ((axes[0], "Q", "ΔQ"), (axes[1], "support_N", "Δ support [N]")):
        lo = np.array([r[f"{key}_low"] - base[key] for r in rows])
        hi = np.array([r[f"{key}_high"] - base[key] for r in rows])
        ax.barh(y, lo, color="#4c72b0", label="low value")
        ax.barh(y, hi, color="#dd8452", alpha=0.85, label="high value")
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel(f"{unit} from the base ({base[key]:.3g})")
        ax.grid(axis="x", alpha=0.3)
    over = [r for r in rows if r["peak_kPa_low"] > 3.3 or r["peak_kPa_high"] > 3.3]
    axes[0].set_yticks(y, [f"{label(r['variable'])} ({_fmt(r['low'])} / {_fmt(r['high'])})" for r in rows])
    axes[0].legend(loc="lower right", fontsize=8)
    fig.suptitle(f"One-at-a-time sensitivity, {', '.join(base['postures'])}, quick setting "
                 f"({len(over)} moves exceed p_lim = 3.3 kPa at one end)", fontsize=10)
    fig.tight_layout()
    out = Path(png)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _fmt(v: float) -> str:
    return f"{v:.3g}"


def markdown(table: list[dict[str, Any]]) -> str:
    """The table as markdown, sorted by the largest |ΔQ|."""
    base = table[0]
    rows = sorted(table[1:], key=lambda r: -max(abs(r["Q_low"] - base["Q"]), abs(r["Q_high"] - base["Q"])))
    out = ["| variable | low / high | Q low / high (ΔQ) | support low / high [N] | peak low / high [kPa] |",
           "|---|---|---|---|---|",
           f"| base | | {base['Q']:.3f} | {base['support_N']:.2f} | {base['peak_kPa']:.2f} |"]
    for r in rows:
        dq = max(r["Q_low"] - base["Q"], r["Q_high"] - base["Q"], key=abs)
        out.append(f"| {label(r['variable'])} (`{r['variable']}`) | {_fmt(r['low'])} / {_fmt(r['high'])} | "
                   f"{r['Q_low']:.3f} / {r['Q_high']:.3f} ({dq:+.3f}) | {r['support_N_low']:.2f} / "
                   f"{r['support_N_high']:.2f} | {r['peak_kPa_low']:.2f} / {r['peak_kPa_high']:.2f} |")
    return "\n".join(out)


if __name__ == "__main__":
    args = sys.argv[1:]
    if args and args[0] == "--plot":
        src = Path(args[2] if len(args) > 2 else "sensitivity") / "sensitivity.json"
        t = json.loads(src.read_text())
        print(tornado(t, args[1]))
        print(markdown(t))
    else:
        chosen = os.environ.get("SENSITIVITY_VARIABLES")
        t = main(args[0] if args else "sensitivity", tuple(args[1:]) or ("standing",),
                 tuple(chosen.split(",")) if chosen else None)
        print(markdown(t))
