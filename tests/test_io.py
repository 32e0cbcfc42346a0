"""ComparisonTable: tidy / wide layout, CSV and JSON round trips, the task log."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from supportfem import InvalidInputError, Journal
from supportfem.io import COLUMNS, ComparisonTable, read_records, records_to_rows

RECORDS = [
    {"key": "a|standing|uniform", "subject": "a", "posture": "standing", "scheme": "uniform", "status": "converged",
     "error": "", "metrics": {"support_force_N": 10.0, "peak_pressure_kPa": 3.0, "dispersion": 0.25,
                              "coordination_error_mm": 1.5, "comfort_index": 0.7}},
    {"key": "a|sitting|uniform", "subject": "a", "posture": "sitting", "scheme": "uniform", "status": "converged",
     "error": "", "metrics": {"support_force_N": 14.0, "peak_pressure_kPa": 5.0, "dispersion": 0.35,
                              "coordination_error_mm": 2.5, "comfort_index": 0.5}},
    {"key": "a|standing|gradient", "subject": "a", "posture": "standing", "scheme": "gradient", "status": "sliding",
     "error": "", "metrics": {"support_force_N": 1.0, "peak_pressure_kPa": 1.0, "dispersion": 0.1,
                              "coordination_error_mm": 0.1, "comfort_index": 0.9}},
    {"key": "a|sitting|gradient", "subject": "a", "posture": "sitting", "scheme": "gradient", "status": "failed",
     "error": "ConvergenceError: no, \"quoted\"\nsecond line", "metrics": {}},
]


@pytest.fixture
def table() -> ComparisonTable:
    return ComparisonTable(records_to_rows(RECORDS))


def test_tidy_rows_and_wide(table: ComparisonTable) -> None:
    assert len(table) == 5 + 5 + 5 + 1
    assert all(set(r) == set(COLUMNS) for r in table.rows)
    wide = table.wide()
    assert [(r["posture"], r["scheme"], r["status"]) for r in wide] == [
        ("standing", "uniform", "converged"), ("sitting", "uniform", "converged"),
        ("standing", "gradient", "sliding"), ("sitting", "gradient", "failed")]
    assert math.isnan(wide[3]["support_force_N"]) and wide[3]["error"].startswith("ConvergenceError")


def test_summary_means_over_usable_solves_only(table: ComparisonTable) -> None:
    s = {r["scheme"]: r for r in table.summary()}
    assert s["uniform"]["support_force_N"] == 12.0
    assert s["uniform"]["comfort_index"] == pytest.approx(0.6, rel=1e-15)
    assert (s["uniform"]["n_used"], s["uniform"]["n_cases"]) == (2, 2)
    # sliding (no static state) and failed solves are left out: nothing usable remains
    assert math.isnan(s["gradient"]["peak_pressure_kPa"]) and s["gradient"]["n_used"] == 0
    assert "0/2" in table.format_summary()


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_round_trip(tmp_path: Path, table: ComparisonTable, suffix: str) -> None:
    path = table.save(tmp_path / f"t{suffix}")
    back = ComparisonTable.load(path)
    assert len(back) == len(table)
    for a, b in zip(table.rows, back.rows, strict=True):
        assert {k: v for k, v in a.items() if k != "value"} == {k: v for k, v in b.items() if k != "value"}
        assert (math.isnan(a["value"]) and math.isnan(b["value"])) or a["value"] == b["value"]
    assert back.summary()[0] == table.summary()[0]


def test_csv_keeps_full_precision(tmp_path: Path) -> None:
    rows = [{"subject": "s", "posture": "p", "scheme": "x", "metric": "m", "value": 0.1 + 0.2, "status": "converged",
             "error": ""}]
    back = ComparisonTable.load(ComparisonTable(rows).save(tmp_path / "x.csv"))
    assert back.rows[0]["value"] == 0.1 + 0.2


def test_bad_files(tmp_path: Path, table: ComparisonTable) -> None:
    with pytest.raises(InvalidInputError, match="path"):
        table.save(tmp_path / "t.xlsx")
    with pytest.raises(InvalidInputError, match="path"):
        ComparisonTable.load(tmp_path / "missing.csv")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(InvalidInputError, match="path"):
        ComparisonTable.load(tmp_path / "bad.json")
    with pytest.raises(InvalidInputError, match="rows"):
        ComparisonTable([{"subject": "s"}])


def test_task_log_appends_and_survives_a_torn_line(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    assert read_records(log) == []
    journal = Journal(log, kind="compare", settings={})
    journal.append(RECORDS[0])
    with log.open("a") as fh:
        fh.write(json.dumps(RECORDS[1])[:20])  # a write cut short by an interruption
    journal.append({**RECORDS[2], "metrics": {"x": float("nan")}})
    recs = read_records(log)
    assert [r["key"] for r in recs] == [RECORDS[0]["key"], RECORDS[2]["key"]]
    assert recs[1]["metrics"]["x"] is None
    assert math.isnan(records_to_rows(recs[1:])[0]["value"])
