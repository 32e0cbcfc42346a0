"""
Fitting a closed form to a tensile curve
========================================

A tensile tester gives points; a simulation wants a smooth, monotone ``N(ε)`` [N/m] it can
differentiate. ``fit_closed_form`` fits a polynomial with non-negative coefficients (monotone and
convex-friendly by construction) or a Fung-type exponential ``(E/b)(e^{bε} − 1)`` to the points of a curve — here the
unloading branch of the last cycle of the wale record in ``tests/data`` — and reports the residuals.
The fitted curve is itself a tensile curve: it goes into any membrane law.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from supportfem.materials import TensileCurve, fit_closed_form

try:
    DATA = Path(__file__).resolve().parents[1] / "tests" / "data"
except NameError:  # executed by sphinx-gallery, which runs the script in examples/ without __file__
    DATA = Path.cwd().resolve().parent / "tests" / "data"


def load_wale() -> TensileCurve:
    """The wale record's unloading branch of its last cycle [N/m] (a 50 mm strip, 100 mm gauge)."""
    return TensileCurve.from_csv(
        DATA / "knit_wale_cycles.csv", force_column="Standard force (N)", extension_column="Extension (mm)",
        gauge_length=0.100, specimen_width=0.050, cycle_column="Cycle", decimal=",", branch="unloading",
    )


def main() -> dict[str, Any]:
    """Fit a cubic and an exponential; return the curve, both fits and their relative RMS residuals."""
    curve = load_wale()
    fits = {"cubic polynomial": fit_closed_form(curve, model="polynomial", degree=3),
            "exponential": fit_closed_form(curve, model="exponential")}
    return {
        "curve": curve,
        "fits": fits,
        "relative_rms": {k: f.relative_rms for k, f in fits.items()},
        "params": {k: dict(f.params) for k, f in fits.items()},
    }


def plot(out: dict[str, Any]) -> Any:
    """The measured points with both fits (top) and the residuals (bottom)."""
    import matplotlib.pyplot as plt

    curve = out["curve"]
    dense = np.linspace(0.0, curve.max_strain, 200)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 5.6), sharex=True, height_ratios=(3, 1.4),
                                      layout="constrained")
    top.plot(100 * curve.strain, curve.force_per_width, "o", color="0.2", ms=4, label="record (unloading)")
    for (name, fit), colour in zip(out["fits"].items(), ("C0", "C3"), strict=True):
        top.plot(100 * dense, fit.curve.force(dense), "-", color=colour,
                 label=f"{name} (rms {100 * fit.relative_rms:.1f} % of max)")
        bottom.plot(100 * curve.strain, fit.residuals, "o-", color=colour, ms=3)
    top.set_ylabel("force per width N [N/m]")
    top.legend()
    top.set_title("Wale record and two closed-form fits")
    bottom.axhline(0.0, color="0.5", lw=0.8)
    bottom.set_xlabel("strain [%]")
    bottom.set_ylabel("fit − record [N/m]")
    return fig


if __name__ == "__main__":
    out = main()
    for name, value in out["relative_rms"].items():
        print(f"{name}: relative rms {100 * value:.2f} %, parameters {out['params'][name]}")
    fig = plot(out)
