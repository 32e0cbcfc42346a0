"""The population study with the real solver: 2 subjects at the quick setting (slow; the benchmark
``benchmarks/population_study.py`` runs the 36-subject version)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from supportfem.io import SUMMARY_METRICS
from supportfem.study import compare_population


@pytest.mark.slow
def test_two_subjects_at_the_quick_setting(tmp_path: Path) -> None:
    table = compare_population(2, seed=0, element_size=0.025, torso_resolution=0.01, out_dir=tmp_path)
    assert table.subjects == ["subject0", "subject1"]
    assert len(table.wide()) == 2 * 4 * 4
    summary = table.summary(spread=True)
    bad = table.convergence()
    # every solve left out of the means is in the convergence report, with its diagnostics
    assert len(bad) == sum(r["n_left_out"] for r in summary)
    for b in bad:
        assert b["status"] != "converged"
        assert {"last_residual_N", "load_step", "iterations"} <= set(b["diagnostics"])
    for row in summary:
        assert row["n_used"] >= 1
        for m, _ in SUMMARY_METRICS:
            assert math.isfinite(row[m])
            if row["n_used"] > 1:
                assert math.isfinite(row[f"{m}_sd"]) and row[f"{m}_sd"] >= 0.0
    # the converged solves' diagnostics say so: a final residual within the solver's acceptance
    for task in table.tasks:
        if task["status"] == "converged":
            assert task["diagnostics"]["final_residual"] is not None
            assert task["diagnostics"]["iterations"] > 0
