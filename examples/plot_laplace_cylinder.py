"""
A band on a cylinder: Laplace's law and second-order convergence
================================================================

A closed elastic band, cut 20 % shorter than the girth of a 15 cm-radius cylinder, is put on
without friction. It carries a uniform hoop tension ``T`` (Cauchy, per current width), so membrane
equilibrium gives the contact pressure exactly: ``p = T / R``. The discrete band is a polygon whose
chords are shorter than the arcs by ``Δθ²/24``, which lowers the worn stretch a little: the error
falls as ``h²``. The left panel shows the pressure at every node against ``T/R``; the right panel
the worst nodal error against the element size, with the fitted slope.
"""

from __future__ import annotations

from typing import Any

import numpy as np

import supportfem as sf

RADIUS = 0.15  # m
CURVE = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
FABRIC = sf.Fabric.isotropic(CURVE, poisson=0.3)


def main(element_sizes: tuple[float, ...] = (0.016, 0.008, 0.004), *, prestretch: float = 0.2) -> dict[str, Any]:
    """Solve the band at every element size [m]; return the errors, the fitted rate and the finest state.

    Returns ``exact_kPa`` (T/R), ``errors`` (max nodal |p/(T/R) − 1| per size), ``rate`` (the
    fitted exponent), ``converged`` (every solve), and ``angle`` (n,) [rad], ``pressure_kPa`` (n,)
    of the finest solve.
    """
    tension = float(FABRIC.law.uniaxial_tension(1.0 + prestretch))  # type: ignore[attr-defined]
    exact = tension / RADIUS
    errors, converged, finest = [], [], None
    for h in element_sizes:
        band = sf.Band(length=2 * np.pi * RADIUS / (1.0 + prestretch), width=0.10)
        res = sf.solve_wearing(band, FABRIC, sf.Cylinder(radius=RADIUS), friction=0.0, element_size=h, height=0.0)
        errors.append(float(np.max(np.abs(res.pressure / exact - 1.0))))
        converged.append(res.converged)
        finest = res
    assert finest is not None
    rate = float(np.polyfit(np.log(element_sizes), np.log(errors), 1)[0]) if len(element_sizes) > 1 else float("nan")
    return {
        "exact_kPa": exact * 1e-3,
        "element_sizes": list(element_sizes),
        "errors": errors,
        "rate": rate,
        "converged": all(converged),
        "angle": np.arctan2(finest.positions[:, 1], finest.positions[:, 0]),
        "pressure_kPa": finest.pressure * 1e-3,
    }


def plot(out: dict[str, Any]) -> Any:
    """Two panels: nodal pressure round the band, and the error against the element size."""
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(9.0, 3.6), layout="constrained")
    left.axhline(out["exact_kPa"], color="0.3", lw=2, label="Laplace: T/R")
    left.plot(np.degrees(out["angle"]), out["pressure_kPa"], ".", ms=3, color="C3",
              label=f"nodes, h = {1e3 * out['element_sizes'][-1]:.0f} mm")
    left.set_ylim(0.98 * out["exact_kPa"], 1.02 * out["exact_kPa"])
    left.set_xlabel("angle round the cylinder [°]")
    left.set_ylabel("contact pressure [kPa]")
    left.legend()
    h = 1e3 * np.asarray(out["element_sizes"])
    right.loglog(h, out["errors"], "o-", color="C0", label=f"max nodal error (slope {out['rate']:.2f})")
    right.loglog(h, out["errors"][0] * (h / h[0]) ** 2, "--", color="0.5", label="h²")
    right.set_xlabel("element size h [mm]")
    right.set_ylabel("max |p / (T/R) − 1|")
    right.legend()
    fig.suptitle("A band on a cylinder against Laplace's law")
    return fig


if __name__ == "__main__":
    out = main()
    for h, e in zip(out["element_sizes"], out["errors"], strict=True):
        print(f"h = {1e3 * h:4.1f} mm: max |p/(T/R) - 1| = {e:.2e}")
    print(f"fitted rate h^{out['rate']:.2f}; T/R = {out['exact_kPa']:.3f} kPa")
    fig = plot(out)
