"""
A pressure map on the body and on the flat pattern
==================================================

The uniform reference belt (power net, 15 % pre-stretch) worn on the 30-week torso standing, at
the quick setting (2.5 cm belt elements, 1 cm torso mesh; soft-tissue contact, the fabric's
friction). ``supportfem.plot`` draws the contact pressure on the worn belt over the body and on
the flat pattern ``(u, v)``, where a designer reads it. The support force is the lift of eq. (5)
over the body's support-target region, against the abdominal load ``W_b``.
"""

from __future__ import annotations

from typing import Any

import supportfem as sf
from supportfem.study import default_designs, support_target_mask


def main(*, element_size: float = 0.025, resolution: float = 0.01, scheme: str = "uniform",
         posture: str = "standing") -> dict[str, Any]:
    """Solve one design on the posed torso; return the result, the body and its frame metrics."""
    torso = sf.PregnantTorso(30, 1.63, 65.0, resolution=resolution)
    design = default_designs(torso)[scheme]
    body = torso.posed(posture)
    result = sf.solve_wearing(design.pattern, design.fabric, body, element_size=element_size,
                              physics=design.physics(body))
    metrics = sf.frame_metrics(result, support_mask=support_target_mask(body, result.body_points),
                               body_load=torso.abdominal_load)
    return {"result": result, "body": body, "torso": torso, "metrics": metrics, "scheme": scheme,
            "posture": posture}


def plot(out: dict[str, Any]) -> list[Any]:
    """The body map and the pattern map (two matplotlib figures, one colour scale each)."""
    from supportfem.plot import pressure_map_body, pressure_map_pattern

    res, m = out["result"], out["metrics"]
    title = (f"{out['scheme']}, {out['posture']}, week {out['torso'].gestational_week:g}: "
             f"peak {m['peak_pressure_kPa']:.2f} kPa, "
             f"support {m['support_force_N']:.1f} N")
    return [pressure_map_body(res, body_points=out["body"].vertices, title=title),
            pressure_map_pattern(res, title=title)]


if __name__ == "__main__":
    out = main()
    res, m = out["result"], out["metrics"]
    print(f"status {res.status} in {res.iterations} Newton iterations; peak {m['peak_pressure_kPa']:.2f} kPa, "
          f"mean {m['mean_pressure_kPa']:.2f} kPa, support {m['support_force_N']:.2f} N, "
          f"comfort index {m['comfort_index']:.3f}")
    figures = plot(out)
