"""
The body side: rigid penalty and soft tissue
============================================

Two normal contact laws map the signed gap ``g`` (negative = the belt presses in) to a pressure.
``PenaltyContact`` is a stiff, C¹ penalty standing for a rigid body (the verification bodies);
``SoftTissueContact`` is an exponentially stiffening skin + fat layer of thickness ``t`` (per
vertex on the pregnant torso, 11 mm by default), the default for a body that knows its tissue.
The figure shows pressure against indentation ``δ = −g`` for three tissue thicknesses, with the
pressure band of a worn belt (1–4 kPa) shaded, and checks the closed-form inverse
``indentation(p)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

import supportfem as sf


def main(thicknesses: tuple[float, ...] = (0.005, 0.011, 0.020)) -> dict[str, Any]:
    """Pressure [kPa] against indentation [mm] for each thickness [m]; the inverse's round-trip error.

    Returns ``indentation_mm`` (k,), ``pressure_kPa`` {thickness: (k,)}, ``at_1kPa_mm``
    {thickness: indentation at 1 kPa}, ``round_trip`` (max |δ(p(δ)) − δ| [m] over the curves) and
    a penalty law's curve at 1/1000 of the indentations (``penalty_kPa``, 1e8 Pa/m).
    """
    tissue = sf.SoftTissueContact()
    delta = np.linspace(0.0, 0.006, 121)
    out: dict[str, Any] = {"indentation_mm": 1e3 * delta, "pressure_kPa": {}, "at_1kPa_mm": {}}
    worst = 0.0
    for t in thicknesses:
        _, p, _ = tissue.evaluate(-delta, np.full(delta.shape, t))
        out["pressure_kPa"][t] = 1e-3 * p
        out["at_1kPa_mm"][t] = 1e3 * float(tissue.indentation(np.array([1000.0]), np.array([t]))[0])
        back = tissue.indentation(p[1:], np.full(len(p) - 1, t))
        worst = max(worst, float(np.max(np.abs(back - delta[1:]))))
    out["round_trip"] = worst
    # a rigid penalty of 1e8 Pa/m (the order of the solver's default for a 1 cm belt, 100 Y/h²)
    penalty = sf.PenaltyContact(stiffness=1e8, onset=1e-6)
    out["penalty_kPa"] = 1e-3 * penalty.evaluate(-delta * 1e-3)[1]
    return out


def plot(out: dict[str, Any]) -> Any:
    """Pressure–indentation curves of the tissue law (the penalty is a wall on this scale)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    ax.axhspan(1.0, 4.0, color="0.9", label="pressure of a worn belt (1–4 kPa)")
    for (t, p), colour in zip(out["pressure_kPa"].items(), ("C0", "C1", "C2"), strict=False):
        ax.plot(out["indentation_mm"], p, color=colour, lw=2,
                label=f"soft tissue, t = {1e3 * t:.0f} mm (δ = {out['at_1kPa_mm'][t]:.2f} mm at 1 kPa)")
    ax.plot(1e-3 * out["indentation_mm"], out["penalty_kPa"], color="k", lw=2, label="rigid penalty (δ in µm)")
    ax.set_xlim(0.0, out["indentation_mm"][-1])
    ax.set_ylim(0.0, 8.0)
    ax.set_xlabel("indentation δ = −g [mm]")
    ax.set_ylabel("contact pressure [kPa]")
    ax.set_title("Normal contact laws")
    ax.legend(fontsize=8, loc="upper left")
    return fig


if __name__ == "__main__":
    out = main()
    for t, d in out["at_1kPa_mm"].items():
        print(f"tissue {1e3 * t:.0f} mm: {d:.2f} mm indentation at 1 kPa")
    print(f"inverse round trip: {out['round_trip']:.1e} m")
    fig = plot(out)
