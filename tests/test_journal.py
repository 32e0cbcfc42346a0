"""The run journal: resume, refusal of other settings, a record cut by a kill, atomic writes."""

from __future__ import annotations

from pathlib import Path

import pytest

from supportfem import Journal, JournalMismatchError
from supportfem.journal import atomic_write, settings_key


def test_records_survive_reopening_with_the_same_settings(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    j = Journal(path, kind="compare", settings={"week": 30, "fabric": "power_net", "h": 0.015})
    j.append({"key": "a", "value": 1.5})
    j.append({"key": "b", "value": float("nan")})
    again = Journal(path, kind="compare", settings={"h": 0.015, "fabric": "power_net", "week": 30})
    assert again.records() == [{"key": "a", "value": 1.5}, {"key": "b", "value": None}]


def test_other_settings_are_refused_naming_each_difference(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    Journal(path, kind="compare", settings={"week": 30, "fabric": "power_net"}).append({"key": "a"})
    with pytest.raises(JournalMismatchError, match=r"week: 30 in the journal, 32 now") as info:
        Journal(path, kind="compare", settings={"week": 32, "fabric": "power_net"})
    assert info.value.differences == ["week: 30 in the journal, 32 now"]
    assert "fresh" in str(info.value)
    assert isinstance(info.value, ValueError)
    with pytest.raises(JournalMismatchError, match="kind: 'compare' in the journal, 'motion' now"):
        Journal(path, kind="motion", settings={"week": 30, "fabric": "power_net"})
    fresh = Journal(path, kind="compare", settings={"week": 32, "fabric": "power_net"}, fresh=True)
    assert fresh.records() == []


def test_a_line_cut_by_a_kill_is_skipped_and_the_next_record_starts_a_new_line(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    j = Journal(path, kind="motion", settings={"dt": 0.02})
    j.append({"frame": 0})
    with path.open("a", encoding="utf-8") as fh:
        fh.write('{"frame": 1, "support')  # the kill
    assert Journal(path, kind="motion", settings={"dt": 0.02}).records() == [{"frame": 0}]
    j.append({"frame": 1})
    assert j.records() == [{"frame": 0}, {"frame": 1}]


def test_a_file_that_is_no_journal_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "results.jsonl"
    path.write_text('{"key": "old format"}\n', encoding="utf-8")
    with pytest.raises(JournalMismatchError, match="not a supportfem journal"):
        Journal(path, kind="compare", settings={})


def test_the_key_is_canonical_and_the_version_is_part_of_it(tmp_path: Path) -> None:
    assert settings_key({"a": 1, "b": [1.0, 2.0]}) == settings_key({"b": (1.0, 2.0), "a": 1})
    assert settings_key({"a": 1}) != settings_key({"a": 2})
    j = Journal(tmp_path / "j.jsonl", kind="x", settings={})
    assert "supportfem_version" in j.settings


def test_atomic_write_leaves_the_old_file_on_failure(tmp_path: Path) -> None:
    path = tmp_path / "table.csv"
    with atomic_write(path) as fh:
        fh.write("a,b\n1,2\n")
    with pytest.raises(RuntimeError), atomic_write(path) as fh:
        fh.write("half")
        raise RuntimeError("killed")
    assert path.read_text(encoding="utf-8") == "a,b\n1,2\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]


def test_atomic_write_gives_the_permissions_of_a_normally_created_file(tmp_path: Path) -> None:
    plain = tmp_path / "plain.txt"
    plain.write_text("x", encoding="utf-8")
    path = tmp_path / "atomic.txt"
    with atomic_write(path) as fh:
        fh.write("x")
    assert path.stat().st_mode & 0o777 == plain.stat().st_mode & 0o777
    path.chmod(0o640)
    with atomic_write(path) as fh:
        fh.write("y")
    assert path.stat().st_mode & 0o777 == 0o640
