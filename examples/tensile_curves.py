"""
Tensile curves: from tensile-tester records to an orthotropic fabric, and back
==============================================================================

Loads the (synthetic) cyclic strip-test records of ``tests/data`` — wale, course and bias —
takes the unloading branch of the last cycle (the branch a worn belt follows), builds an
orthotropic compression-free fabric with ``Fabric.orthotropic``, simulates the three strip
tests with the law itself and plots the measured points against the simulated curves. It
also reports the Laplace pressure the fabric and the library's power net give on a 100 cm
girth.

Run ``python examples/tensile_curves.py [output_dir]``; ``main()`` returns the numbers and the
figure (also written as ``tensile_curves.png`` into ``output_dir``, default a temporary directory).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from supportfem.materials import FABRICS, Fabric, OrthotropicCurveLaw, TensileCurve, simulate_strip_test

try:
    DATA = Path(__file__).resolve().parents[1] / "tests" / "data"
except NameError:  # executed by sphinx-gallery, which runs the script in examples/ without __file__
    DATA = Path.cwd().resolve().parent / "tests" / "data"
GIRTH = 1.0  # m


def load_records(branch: str = "unloading") -> dict[str, TensileCurve]:
    """Wale, course and bias curves [N/m] of the chosen branch (last cycle)."""
    wale = TensileCurve.from_csv(
        DATA / "knit_wale_cycles.csv", force_column="Standard force (N)", extension_column="Extension (mm)",
        gauge_length=0.100, specimen_width=0.050, cycle_column="Cycle", decimal=",", branch=branch,
    )
    course = TensileCurve.from_csv(
        DATA / "knit_course_cycles.csv", strain_column="Strain [%]", force_column="Force [cN]", force_unit="cN",
        specimen_width=0.050, branch=branch,
    )
    bias = TensileCurve.from_csv(
        DATA / "knit_bias.csv", strain_column="strain_pct", force_column="force_N", specimen_width=0.050,
        branch=branch,
    )
    return {"wale": wale, "course": course, "bias": bias}


def main(output_dir: str | Path | None = None) -> dict[str, Any]:
    """Build the fabric, simulate the strip tests, plot; return errors and pressures."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curves = load_records("unloading")
    fabric = Fabric.orthotropic(curves["wale"], curves["course"], shear=curves["bias"], poisson=0.45,
                                name="record knit", source="tests/data (synthetic records)")
    law = fabric.law
    assert isinstance(law, OrthotropicCurveLaw)
    angles = {"wale": 0.0, "course": np.pi / 2, "bias": np.pi / 4}
    errors: dict[str, float] = {}
    out = Path(output_dir) if output_dir is not None else Path(tempfile.mkdtemp(prefix="supportfem_"))
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for (key, curve), colour in zip(curves.items(), ("C0", "C1", "C2"), strict=True):
        at_data = simulate_strip_test(law, curve.strain, angle=angles[key])
        errors[key] = float(np.max(np.abs(at_data.force_per_width[1:] / curve.force_per_width[1:] - 1.0)))
        dense = np.linspace(0.0, curve.max_strain, 60)
        sim = simulate_strip_test(law, dense, angle=angles[key])
        ax.plot(100 * curve.strain, curve.force_per_width * 0.05, "o", color=colour, ms=4,
                label=f"{key}: record (unloading, cycle {curve.cycle})")
        ax.plot(100 * dense, sim.force_per_width * 0.05, "-", color=colour, lw=1.2, label=f"{key}: simulated strip")
    ax.set_xlabel("strain [%] (re-gauged to the conditioned length)")
    ax.set_ylabel("force per 50 mm strip [N]")
    ax.set_title("Strip tests: records vs the orthotropic law")
    ax.legend(fontsize=7)
    fig.tight_layout()
    png = out / "tensile_curves.png"
    fig.savefig(png, dpi=120)

    radius = GIRTH / (2 * np.pi)
    pre = np.array([0.15, 0.30])
    net = FABRICS["power_net"].law
    assert isinstance(net, OrthotropicCurveLaw)
    return {
        "round_trip_error": errors,
        "max_round_trip_error": max(errors.values()),
        "residual_strain": {k: c.residual_strain for k, c in curves.items()},
        "record_pressure_kpa": (law.uniaxial_tension(1.0 + pre) / radius / 1000.0).tolist(),
        "power_net_pressure_kpa": (net.uniaxial_tension(1.0 + pre) / radius / 1000.0).tolist(),
        "png": str(png),
        "figure": fig,
    }


if __name__ == "__main__":
    result = main(sys.argv[1] if len(sys.argv) > 1 else None)
    for name, value in result.items():
        if name != "figure":
            print(f"{name}: {value}")
