"""The gallery scripts of examples/ run, return the numbers they show, and draw their figures.

Every script in examples/ is a sphinx-gallery example (a module docstring whose first line is the
title, underlined) and an importable module; each is imported here and its numbers checked
against the exact answer or the property the figure shows.
"""

from __future__ import annotations

import ast
import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

pytest.importorskip("matplotlib")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(name: str) -> ModuleType:
    path = EXAMPLES / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"gallery_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _close(*figures: Any) -> None:
    import matplotlib.pyplot as plt

    for fig in figures:
        plt.close(fig)


def _drawn(fig: Any) -> int:
    """Number of artists (lines, collections, images) over all axes of a figure."""
    return sum(len(ax.lines) + len(ax.collections) + len(ax.images) + len(ax.patches) for ax in fig.axes)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.py")), ids=lambda p: p.name)
def test_every_example_is_a_gallery_script(path: Path) -> None:
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8")), clean=False)
    assert doc is not None, f"{path.name} has no module docstring"
    lines = doc.strip("\n").splitlines()
    assert len(lines) >= 3, f"{path.name}: the docstring needs a title, its underline and a text"
    title, underline = lines[0].rstrip(), lines[1].rstrip()
    assert title and set(underline) == {"="} and len(underline) >= len(title), (path.name, title, underline)


def test_gallery_has_at_least_eight_examples() -> None:
    assert len(list(EXAMPLES.glob("*.py"))) >= 8


def test_laplace_cylinder() -> None:
    mod = _load("plot_laplace_cylinder")
    out = mod.main((0.016, 0.008))
    assert out["converged"]
    # O(h²): the chord error Δθ²/24 (measured rate 1.96 over 16, 8, 4 mm)
    assert 1.7 < out["rate"] < 2.3
    assert out["errors"][-1] < 2e-3
    assert np.allclose(out["pressure_kPa"], out["exact_kPa"], rtol=2e-3)
    fig = mod.plot(out)
    assert _drawn(fig) >= 3
    _close(fig)


def test_tensile_fit() -> None:
    mod = _load("plot_tensile_fit")
    out = mod.main()
    curve = out["curve"]
    for fit in out["fits"].values():
        # residuals are fit − record at the data points, and the rms is theirs
        assert np.allclose(fit.residuals, fit.curve.force(curve.strain) - curve.force_per_width, atol=1e-9)
        assert fit.rms == pytest.approx(float(np.sqrt(np.mean(fit.residuals**2))), rel=1e-12)
        assert fit.relative_rms < 0.02
        assert fit.curve.force(np.array([0.0]))[0] == pytest.approx(0.0, abs=1e-12)
    poly = out["params"]["cubic polynomial"]
    assert all(v >= 0.0 for v in poly.values())  # monotone by construction
    fig = mod.plot(out)
    assert _drawn(fig) >= 5
    _close(fig)


def test_contact_laws() -> None:
    mod = _load("plot_contact_laws")
    out = mod.main()
    assert out["round_trip"] < 1e-12  # indentation() is the exact inverse of evaluate()
    d = list(out["at_1kPa_mm"].values())
    assert d == sorted(d)  # a thicker layer sinks further at the same pressure
    for p in out["pressure_kPa"].values():
        assert p[0] == 0.0 and np.all(np.diff(p) > 0.0)
    # the module's documented value: ≈ 1.1 mm at 1 kPa in the default 11 mm layer
    assert out["at_1kPa_mm"][0.011] == pytest.approx(1.1, abs=0.05)
    fig = mod.plot(out)
    assert _drawn(fig) >= 4
    _close(fig)


def test_belt_schemes() -> None:
    mod = _load("plot_belt_schemes")
    out = mod.main(element_size=0.02)
    assert set(out["designs"]) == {"uniform", "front_enhanced", "three_zone", "gradient"}
    for name, mean in out["mean_level"].items():
        assert mean == pytest.approx(1.0, rel=1e-6), name  # the fair-comparison normalisation
    assert np.allclose(out["levels"]["uniform"], 1.0)
    assert out["complexity"]["uniform"] == 0.0
    for name in ("front_enhanced", "three_zone", "gradient"):
        assert np.ptp(out["levels"][name]) > 0.1
    fig = mod.plot(out)
    assert len(fig.axes) == 5
    _close(fig)


def test_pressure_maps() -> None:
    mod = _load("plot_pressure_maps")
    out = mod.main()
    res, m = out["result"], out["metrics"]
    assert res.converged
    assert m["peak_pressure_kPa"] == pytest.approx(float(res.pressure_kpa.max()))
    assert 0.0 < m["support_force_N"] < out["torso"].abdominal_load
    figs = mod.plot(out)
    assert len(figs) == 2 and all(_drawn(f) >= 1 for f in figs)
    # pattern map: the pressure colour scale covers the whole range, 0 to the peak
    mappable = next(c for f in figs[1:] for ax in f.axes for c in ax.collections if c.get_array() is not None)
    low, high = mappable.get_clim()
    assert low <= 0.0 and high >= float(res.pressure_kpa.max()) * (1.0 - 1e-12)


@pytest.mark.slow
def test_four_schemes() -> None:
    mod = _load("plot_four_schemes")
    out = mod.main()
    assert all(r.converged for r in out["results"].values())
    support = {k: v["support_force_N"] for k, v in out["metrics"].items()}
    # zones of a closed loop are in series: zoning moves the support little (docs/comparison.md, quick: 4.1–4.7 N)
    assert max(support.values()) < 1.3 * min(support.values())
    fig = mod.plot(out)
    assert len(fig.axes) >= 7
    _close(fig)


def test_wrap_ellipse_figure() -> None:
    mod = _load("wrap_ellipse")
    out = mod.main(element_size=0.01)
    assert np.allclose(out["pressure_kPa"], out["laplace_kPa"], rtol=5e-3)
    fig = mod.plot(out)
    assert _drawn(fig) == 2
    _close(fig)
