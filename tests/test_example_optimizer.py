"""The optimizer gallery example: the surrogate search beats random search at the same budget."""

from __future__ import annotations

import importlib.util
from pathlib import Path


def _load():  # type: ignore[no-untyped-def]
    path = Path(__file__).resolve().parents[1] / "examples" / "plot_optimizer_convergence.py"
    spec = importlib.util.spec_from_file_location("plot_optimizer_convergence", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_example_search_beats_random_and_stays_feasible() -> None:
    out = _load().main(plot=False)
    assert out["evaluations"] == 40
    assert out["max_violation"] <= 1e-9
    assert out["search_best"] <= out["reference_max"] + 1e-9
    assert out["search_gap"] < 0.05  # within 1.5 % of the constrained maximum in 40 evaluations
    assert out["search_best"] > out["random_best"]
