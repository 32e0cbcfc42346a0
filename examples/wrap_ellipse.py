"""
A band on an elliptic section: Laplace's law p = T κ
====================================================

A pre-stretched elastic band is wrapped around an elliptic torso section (semi-axes 17 and 13 cm,
20 % pre-stretch) and the contact pressure is compared with the exact answer. The frictionless
band carries a uniform tension ``T``, so Laplace's law gives the exact answer
``p(θ) = T κ(θ)``: the pressure follows the curvature of the section, highest at the flanks
(``κ = a / b²``) and lowest at the front and back (``κ = b / a²``), ``p_max / p_min = (a / b)³``.

The figure shows the nodal pressures of the finite-element band against ``T κ(θ)`` round the
section. Run it as a script (``python examples/wrap_ellipse.py``) or import ``main`` (the numbers)
and ``plot`` (the figure).
"""

from __future__ import annotations

from typing import Any

import numpy as np

import supportfem as sf


def main(*, a: float = 0.17, b: float = 0.13, prestretch: float = 0.2, element_size: float = 0.006) -> dict[str, Any]:
    """Solve the wrap; return pressures [kPa] and their Laplace predictions.

    The scalars are floats; ``theta`` (n,) [rad] is the polar angle of every belt node's contact
    point, ``pressure_kPa`` and ``laplace_kPa`` (n,) the computed and the exact pressures there.
    """
    curve = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
    fabric = sf.Fabric.isotropic(curve, poisson=0.3)
    body = sf.EllipticCylinder(a=a, b=b)
    girth = sf.bodies.ellipse_perimeter(a, b)
    band = sf.Band(length=girth / (1.0 + prestretch), width=0.10)
    res = sf.solve_wearing(band, fabric, body, friction=0.0, element_size=element_size)
    tension = float(fabric.law.uniaxial_tension(1.0 + prestretch))  # type: ignore[attr-defined]
    return {
        "status_converged": float(res.converged),
        "iterations": float(res.iterations),
        "p_min_kPa": float(res.pressure.min()) * 1e-3,
        "p_max_kPa": float(res.pressure.max()) * 1e-3,
        "laplace_min_kPa": tension * b / a**2 * 1e-3,
        "laplace_max_kPa": tension * a / b**2 * 1e-3,
        "p_max_mmHg": float(res.pressure_mmhg.max()),
        "max_relative_error": float(np.max(np.abs(res.pressure / (tension * body.curvature(res.body_points)) - 1.0))),
        "theta": np.arctan2(res.body_points[:, 1], res.body_points[:, 0]),
        "pressure_kPa": res.pressure * 1e-3,
        "laplace_kPa": tension * body.curvature(res.body_points) * 1e-3,
    }


def plot(out: dict[str, Any]) -> Any:
    """Figure of the nodal pressures [kPa] against Laplace's ``T κ(θ)`` round the section."""
    import matplotlib.pyplot as plt

    order = np.argsort(out["theta"])
    fig, ax = plt.subplots(figsize=(7.0, 3.6), layout="constrained")
    ax.plot(np.degrees(out["theta"][order]), out["laplace_kPa"][order], "-", color="0.3", lw=2.0,
            label="Laplace: p = T κ(θ)")
    ax.plot(np.degrees(out["theta"]), out["pressure_kPa"], ".", ms=3, color="C3", label="finite-element band (nodes)")
    ax.set_xlabel("polar angle θ round the section [°] (0 = flank, 90 = front)")
    ax.set_ylabel("contact pressure [kPa]")
    ax.set_title(f"Band on an ellipse: worst nodal error {100 * out['max_relative_error']:.2f} %")
    ax.legend(loc="upper center")
    return fig


if __name__ == "__main__":
    out = main()
    print(f"band on an elliptic section (a = 0.17 m, b = 0.13 m), 20 % pre-stretch: "
          f"{'converged' if out['status_converged'] else 'NOT converged'} in {out['iterations']:.0f} Newton iterations")
    print(f"contact pressure {out['p_min_kPa']:.3f} – {out['p_max_kPa']:.3f} kPa "
          f"(Laplace: {out['laplace_min_kPa']:.3f} – {out['laplace_max_kPa']:.3f} kPa; "
          f"max {out['p_max_mmHg']:.1f} mmHg; worst nodal error {100 * out['max_relative_error']:.2f} %)")
    try:
        fig = plot(out)
    except ImportError:  # matplotlib (the plot extra) is optional for this script
        pass
