"""The torso gallery example renders and reports the growth-rule numbers."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

from supportfem.bodies import growth

pytest.importorskip("matplotlib")

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "torso_gallery.py"


def _load() -> ModuleType:
    spec = importlib.util.spec_from_file_location("torso_gallery", EXAMPLE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["torso_gallery"] = module
    spec.loader.exec_module(module)
    return module


def test_gallery(tmp_path: Path) -> None:
    numbers = _load().main(tmp_path, resolution=0.015)
    assert set(numbers["weeks"]) == {24, 30, 36}
    for week, values in numbers["weeks"].items():
        nonpregnant = growth.nonpregnant_girths(1.63, growth.pre_pregnancy_mass(65.0, week))["navel"]
        # the mesh section at the navel (1.5 cm mesh: the polygon is short by < 0.1 %)
        assert values["girth_navel"] == pytest.approx(nonpregnant + growth.navel_girth_increase(week), rel=2e-3)
        assert values["fundal_height"] == pytest.approx(growth.fundal_height(week), abs=1e-6)
        assert values["protrusion"] == pytest.approx(growth.abdominal_protrusion(week), rel=1e-9)
        assert values["navel_height"] == pytest.approx(0.6 * 1.63)
        assert values["abdominal_load"] == pytest.approx(growth.abdominal_load(week))
    weeks = numbers["weeks"]
    assert weeks[24]["girth_navel"] < weeks[30]["girth_navel"] < weeks[36]["girth_navel"]
    assert weeks[24]["fundus_height"] < weeks[30]["fundus_height"] < weeks[36]["fundus_height"]
    postures = numbers["postures"]
    assert set(postures) == {"standing", "walking", "turning", "sitting"}
    assert all(p["self_intersections"] == 0 for p in postures.values())
    # sitting: the abdomen shortens and moves ahead of the chest
    assert postures["sitting"]["symphysis_fundus"] < 0.9 * postures["standing"]["symphysis_fundus"]
    assert postures["sitting"]["navel_ahead_of_chest"] > postures["standing"]["navel_ahead_of_chest"]
    assert len(numbers["files"]) == 2
    for name in numbers["files"]:
        path = Path(name)
        assert path.exists() and path.stat().st_size > 10_000
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
