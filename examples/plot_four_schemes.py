"""
The four reference schemes side by side (quick setting)
=======================================================

The four reference schemes — uniform, front-enhanced, three-zone and gradient, all at the same mean
elastic level — worn on the 30-week torso standing at the quick setting (2.5 cm belt elements,
1 cm torso mesh). Top: the contact pressure on the flat pattern of each, on one shared colour
scale, with the design's elastic level as white contours and its zone boundaries dashed; bottom:
support force, peak pressure and the comfort index. The zones of a closed loop
are in series and carry the same hoop force, so zoning along the loop moves the pressure about
but changes the support little (docs/comparison.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np

import supportfem as sf
from supportfem.study import default_designs, support_target_mask


def main(*, element_size: float = 0.025, resolution: float = 0.01, posture: str = "standing",
         schemes: tuple[str, ...] = ("uniform", "front_enhanced", "three_zone", "gradient")) -> dict[str, Any]:
    """Solve every scheme; return the results and a metrics row per scheme."""
    torso = sf.PregnantTorso(30, 1.63, 65.0, resolution=resolution)
    designs = default_designs(torso)
    body = torso.posed(posture)
    results, metrics = {}, {}
    for name in schemes:
        d = designs[name]
        res = sf.solve_wearing(d.pattern, d.fabric, body, element_size=element_size, physics=d.physics(body))
        results[name] = res
        metrics[name] = sf.frame_metrics(res, support_mask=support_target_mask(body, res.body_points),
                                         body_load=torso.abdominal_load)
    return {"results": results, "metrics": metrics, "posture": posture, "designs": {k: designs[k] for k in schemes}}


def plot(out: dict[str, Any]) -> Any:
    """Pressure on each pattern (shared scale) and bars of support, peak pressure and comfort."""
    import matplotlib.pyplot as plt

    results, metrics = out["results"], out["metrics"]
    names = list(results)
    vmax = max(float(r.pressure_kpa.max()) for r in results.values())
    fig = plt.figure(figsize=(10.0, 2.0 * len(names) + 3.0), layout="constrained")
    grid = fig.add_gridspec(len(names) + 1, 3, height_ratios=[1.0] * len(names) + [1.6])
    art = None
    for row, name in enumerate(names):
        ax = fig.add_subplot(grid[row, :])
        res = results[name]
        uv = 100.0 * np.asarray(res.pattern_coords)
        art = ax.tripcolor(uv[:, 0], uv[:, 1], np.asarray(res.triangles), res.pressure_kpa, shading="gouraud",
                           cmap="viridis", vmin=0.0, vmax=vmax)
        # the elastic level α(u, v) of the design as white contours, its zone boundaries dashed
        design = out["designs"][name]
        level = design.elastic_field.evaluate(np.asarray(res.pattern_coords))
        if np.ptp(level) > 1e-9:
            ax.tricontour(uv[:, 0], uv[:, 1], np.asarray(res.triangles), level, levels=6, colors="w",
                          linewidths=0.7)
        for u in design.pattern.zone_boundaries:
            ax.axvline(100.0 * u, color="w", ls="--", lw=0.6, alpha=0.6)
        ax.set_xlim(float(uv[:, 0].min()), float(uv[:, 0].max()))
        ax.set_aspect("equal")
        ax.set_ylabel("v [cm]")
        ax.set_title(f"{name} ({res.status}): peak {metrics[name]['peak_pressure_kPa']:.2f} kPa, "
                     f"level α {level.min():.2f}–{level.max():.2f} (white contours)", fontsize=9)
    assert art is not None
    fig.colorbar(art, ax=fig.axes, label="pressure [kPa]", shrink=0.5)
    for col, (key, label) in enumerate((("support_force_N", "support force [N]"),
                                        ("peak_pressure_kPa", "peak pressure [kPa]"),
                                        ("comfort_index", "comfort index"))):
        ax = fig.add_subplot(grid[-1, col])
        ax.bar(range(len(names)), [metrics[n][key] for n in names], color=[f"C{i}" for i in range(len(names))])
        ax.set_xticks(range(len(names)), [n.replace("_", "\n") for n in names], fontsize=8)
        ax.set_title(label, fontsize=9)
    fig.suptitle(f"Four schemes on the 30-week torso, {out['posture']} (quick setting)")
    return fig


if __name__ == "__main__":
    out = main()
    for name, m in out["metrics"].items():
        print(f"{name:15s} {out['results'][name].status:10s} support {m['support_force_N']:6.2f} N, "
              f"peak {m['peak_pressure_kPa']:5.2f} kPa, comfort {m['comfort_index']:.3f}")
    fig = plot(out)
