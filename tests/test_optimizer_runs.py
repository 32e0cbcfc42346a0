"""``benchmarks/optimizer_runs.py``: the per-round best of a journal equals the search's own, and the
summary and convergence figure are written from a journal alone (no solves)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from supportfem.optimize import BeltDesignSpace, Infeasible, maximize

ROOT = Path(__file__).resolve().parents[1]
SPACE = BeltDesignSpace()


@pytest.fixture(scope="module")
def runs() -> ModuleType:
    spec = importlib.util.spec_from_file_location("optimizer_runs", ROOT / "benchmarks" / "optimizer_runs.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["optimizer_runs"] = module
    spec.loader.exec_module(module)
    return module


def _belt_like(x: np.ndarray) -> tuple[float, dict[str, Any]]:
    """A cheap score on the belt space with the info keys of BeltObjective; over a 'limit' above 0.25."""
    z = (x - SPACE.bounds()[:, 0]) / np.ptp(SPACE.bounds(), axis=1)
    q = -float(np.sum((z - 0.4) ** 2))
    info = {f"subject0/{p}/design_score": q for p in ("standing", "walking", "turning", "sitting")}
    info["max_peak_kPa"] = float(z[8])
    if z[8] > 0.75:
        raise Infeasible("over", info=info, value=q)
    return q, info


def test_summary_and_figure_from_a_journal(runs: ModuleType, tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    A, b = SPACE.constraints()
    res = maximize(_belt_like, SPACE.bounds(), A_ub=A, b_ub=b, n_initial=6, n_rounds=3, seed=2,
                   journal=tmp_path / "gp" / "journal.jsonl")
    summary = runs.summarise(tmp_path / "gp", SPACE.names)
    np.testing.assert_array_equal(summary["rounds"], res.best_per_round)
    assert summary["strategy"] == "surrogate" and summary["seed"] == 2
    out = capsys.readouterr().out
    assert "9 of 9 evaluations" in out and f"Q {res.fun:.3f}" in out
    ref = tmp_path / "ref.json"
    ref.write_text(json.dumps([{"scheme": s, "posture": p, "design_score": -0.5, "support_force_N": 4.0,
                                "peak_pressure_kPa": 3.0, "pressure_fluctuation_kPa": 0.6,
                                "coordination_error_mm": 5.0, "manufacturing_complexity": 0.1}
                               for s in ("uniform", "front_enhanced", "three_zone", "gradient")
                               for p in ("standing", "walking")]))
    runs.print_references(runs.references(ref))  # read back, not solved
    assert "uniform: Q mean -0.500" in capsys.readouterr().out
    runs.plot([summary], tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 10_000


def test_an_unfinished_initial_design_has_no_round(runs: ModuleType) -> None:
    ev = [{"round": 0, "index": i, "status": "ok", "value": float(i)} for i in range(3)]
    assert runs.best_per_round(ev, 5) == []
    assert runs.best_per_round(ev, 3) == [2.0]
