"""
A belt on the flat pattern: zones and the four reference schemes
================================================================

The default ``BeltPattern`` is a belly band cut for a 30-week torso at 15 % pre-stretch: a wide
front support panel centred at ``u = L/2`` with its lower edge dipping towards the pubic
symphysis, two side-waist sections and a lumbar section. Each of the four reference schemes
(``reference_schemes``) puts a different elastic level ``α(u, v)`` on it — the factor multiplying
the fabric's membrane energy — at the same area-weighted mean level 1, so they differ in where
the elastic "amount" sits, not in how much there is. Every panel shows the level over the pattern,
the zone boundaries (dashed) and the manufacturing complexity ``R`` of the design.
"""

from __future__ import annotations

from typing import Any

import numpy as np

import supportfem as sf
from supportfem.design import manufacturing_complexity


def main(*, element_size: float = 0.01) -> dict[str, Any]:
    """The four designs, their meshed patterns, levels per element, mean levels and complexities."""
    torso = sf.PregnantTorso(30, 1.63, 65.0, resolution=0.01)
    placement = sf.Placement()
    z = placement.belt_height(torso, sf.BeltPattern())
    pattern = sf.BeltPattern.for_body(float(torso.girth_at(z)), prestretch=0.15)
    designs = sf.reference_schemes(sf.FABRICS["power_net"], pattern, 0.15, placement=placement)
    mesh = pattern.mesh(element_size)
    return {
        "pattern": pattern,
        "mesh": mesh,
        "designs": designs,
        "levels": {name: d.element_levels(mesh) for name, d in designs.items()},
        "mean_level": {name: d.mean_level() for name, d in designs.items()},
        "complexity": {name: float(manufacturing_complexity(d)) for name, d in designs.items()},
    }


def plot(out: dict[str, Any]) -> Any:
    """A 4 × 1 figure of the level field of each scheme on the pattern (u, v) [cm]."""
    import matplotlib.pyplot as plt

    mesh, pattern = out["mesh"], out["pattern"]
    uv = 100.0 * np.asarray(mesh.points)
    tri = np.asarray(mesh.triangles)
    top = max(float(np.max(v)) for v in out["levels"].values())
    fig, axes = plt.subplots(4, 1, figsize=(9.0, 8.4), sharex=True, layout="constrained")
    for ax, (name, levels) in zip(axes, out["levels"].items(), strict=True):
        art = ax.tripcolor(uv[:, 0], uv[:, 1], tri, facecolors=levels, cmap="magma", vmin=0.0, vmax=top)
        for u in pattern.zone_boundaries:
            ax.axvline(100.0 * u, color="w", ls="--", lw=0.8)
        ax.set_aspect("equal")
        ax.set_ylabel("v [cm]")
        ax.set_title(f"{name}: mean level {out['mean_level'][name]:.3f}, complexity R = {out['complexity'][name]:.2f}",
                     fontsize=9)
    axes[-1].set_xlabel("u along the loop [cm] (0 = back centre, front centre at L/2)")
    fig.colorbar(art, ax=axes, label="elastic level α", shrink=0.6)
    return fig


if __name__ == "__main__":
    out = main()
    print(f"pattern: loop length {100 * out['pattern'].loop_length:.1f} cm, zones {out['pattern'].zone_names}")
    for name in out["designs"]:
        lv = out["levels"][name]
        print(f"{name}: levels {lv.min():.2f}..{lv.max():.2f}, mean {out['mean_level'][name]:.3f}, "
              f"R = {out['complexity'][name]:.2f}")
    fig = plot(out)
