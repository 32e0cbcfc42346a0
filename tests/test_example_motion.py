"""The motion gallery example: the support force follows the lean of a rigidly moving trunk."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np


def _load():  # type: ignore[no-untyped-def]
    path = Path(__file__).resolve().parents[1] / "examples" / "plot_motion_support.py"
    spec = importlib.util.spec_from_file_location("plot_motion_support", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_motion_example_support_follows_the_lean() -> None:
    out = _load().main()
    assert out["status"] == "completed"
    assert out["max_relative_difference"] < 1e-6
    lo, hi = out["peak_pressure_kPa"]
    assert hi - lo <= 1e-6 * hi  # the pressure itself does not change
    f = np.asarray(out["support_force_N"])
    assert np.ptp(f) > 0.01 * np.max(np.abs(f))  # while the support does
