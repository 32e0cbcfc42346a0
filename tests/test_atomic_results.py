"""Result files are written atomically: a write interrupted midway leaves the previous file whole."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from test_study import fake_solve

from supportfem import PregnantTorso, WearingResult
from supportfem.io import ComparisonTable, write_vtu
from supportfem.study import default_designs


class Interrupted(Exception):
    pass


ROWS = [{"subject": "s", "posture": "standing", "scheme": "uniform", "metric": m, "value": v, "status": "converged",
         "error": ""} for m, v in (("a", 1.0), ("b", 2.0), ("c", 3.0))]


def leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.startswith("."))


def test_an_interrupted_table_save_keeps_the_old_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = ComparisonTable(ROWS[:1]).save(tmp_path / "table.csv")
    before = path.read_bytes()
    calls = {"n": 0}

    def writerow(self: Any, row: Any) -> None:
        calls["n"] += 1
        if calls["n"] > 1:  # the header is written, then the process "dies"
            raise Interrupted
        original(self, row)

    original = csv.DictWriter.writerow
    monkeypatch.setattr(csv.DictWriter, "writerow", writerow)
    with pytest.raises(Interrupted):
        ComparisonTable(ROWS).save(path)
    assert path.read_bytes() == before
    assert leftovers(tmp_path) == []  # the temporary file is removed


def test_an_interrupted_result_or_vtu_save_keeps_the_old_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    torso = PregnantTorso(30.0, 1.63, 65.0, resolution=0.03)
    d = default_designs(torso)["uniform"]
    body = torso.posed("standing")
    result = fake_solve(d.pattern, d.fabric, body, element_size=0.04, **d.physics(body).settings())
    npz = result.save(tmp_path / "state.npz")
    vtu = write_vtu(result.to_meshio(), tmp_path / "state.vtu")
    before = npz.read_bytes(), vtu.read_bytes()

    def half_then_die(file: Any, **arrays: Any) -> None:
        file.write(b"PK\x03\x04 half a zip")
        raise Interrupted

    monkeypatch.setattr(np, "savez_compressed", half_then_die)
    with pytest.raises(Interrupted):
        result.save(npz)

    class HalfMesh:
        def write(self, path: str, file_format: str) -> None:
            Path(path).write_text("<VTKFile half")
            raise Interrupted

    with pytest.raises(Interrupted):
        write_vtu(HalfMesh(), vtu)
    assert (npz.read_bytes(), vtu.read_bytes()) == before
    assert leftovers(tmp_path) == []
    assert WearingResult.load(npz).pressure.shape == result.pressure.shape
