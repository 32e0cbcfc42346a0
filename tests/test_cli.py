"""The supportfem command line: help, version, exit codes, and compare / wear end-to-end.

The end-to-end runs here swap the solver for the fast fake of ``test_study`` (in-process, one
job); the real coarse run is ``test_compare_quick_real_solver`` (slow).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_study import CALLS, fake_solve

import supportfem.solver.wearing as wearing
from supportfem import __version__
from supportfem.cli import main
from supportfem.io import ComparisonTable


def test_help_explains_every_option(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--help"]) == 0
    out = capsys.readouterr().out
    for opt in ("--out", "--quick", "--jobs", "--element-size", "--friction", "--week", "--height", "--mass",
                "--fabric", "--prestretch", "--resolution", "--postures", "--fresh", "--no-plots", "--population",
                "--seed", "--scheduler"):
        assert opt in out
    assert main(["--help"]) == 0
    assert "compare" in capsys.readouterr().out
    assert main(["wear", "--help"]) == 0
    assert "--scheme" in capsys.readouterr().out


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--version"]) == 0
    assert __version__ in capsys.readouterr().out


def test_console_script_runs() -> None:
    proc = subprocess.run([sys.executable, "-m", "supportfem.cli", "--version"], capture_output=True, text=True,
                          check=False)
    assert proc.returncode == 0 and __version__ in proc.stdout


@pytest.mark.parametrize("argv, needle", [
    (["compare", "--week", "50"], "gestational_week"),
    (["compare", "--element-size", "-1"], "--element-size"),
    (["compare", "--postures", "dancing"], "--postures"),
    (["compare", "--jobs", "0"], "--jobs"),
    (["compare", "--population", "0"], "--population"),
    (["compare", "--seed", "-1"], "--seed"),
    (["compare", "--fabric", "silk"], "--fabric"),
    (["wear", "--scheme", "corset"], "--scheme"),
    (["compare", "--mass", "heavy"], "invalid float"),
    ([], "COMMAND"),
])
def test_bad_input_exits_2_with_a_message(argv: list[str], needle: str, capsys: pytest.CaptureFixture[str],
                                          tmp_path: Path) -> None:
    assert main([*argv, "--out", str(tmp_path)] if argv and argv[0] == "compare" else argv) == 2
    assert needle in capsys.readouterr().err


def test_compare_end_to_end_with_a_fake_solver(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(wearing, "solve_wearing", fake_solve)
    out = tmp_path / "run"
    code = main(["compare", "--quick", "--resolution", "0.02", "--element-size", "0.03", "--jobs", "1",
                 "--postures", "sitting", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    for scheme in ("uniform", "front_enhanced", "three_zone", "gradient"):
        assert scheme in captured.out
    assert "[4/4]" in captured.err  # the progress display
    table = ComparisonTable.load(out / "comparison.csv")
    assert len(table.wide()) == 4
    pngs = sorted((out / "maps").glob("*.png"))
    assert len(pngs) == 8 and all(p.stat().st_size > 10_000 for p in pngs)
    assert len(list(out.glob("torso_*.vtu"))) == 4 and (out / "body_sitting.vtu").stat().st_size > 0
    # a second run resumes: nothing is solved again
    CALLS.clear()
    assert main(["compare", "--quick", "--resolution", "0.02", "--element-size", "0.03", "--jobs", "1",
                 "--postures", "sitting", "--out", str(out), "--no-plots"]) == 0
    assert "0 to run" in capsys.readouterr().err
    assert CALLS == []
    assert (out / "convergence.txt").read_text().startswith("4 of 4 solves converged")


def _support(out: Path) -> dict[str, float]:
    table = ComparisonTable.load(out / "comparison.csv")
    return {r["scheme"]: r["support_force_N"] for r in table.wide()}


@pytest.mark.parametrize("change, needle", [
    (["--week", "32"], "torso_gestational_week: 30.0 in the journal, 32.0 now"),
    (["--prestretch", "0.2"], "prestretch: 0.15 in the journal, 0.2 now"),
    (["--element-size", "0.045"], "element_size: 0.03 in the journal, 0.045 now"),
    (["--fabric", "spacer_fabric"], "fabric: 'power_net' in the journal, 'spacer_fabric' now"),
    (["--friction", "0.5"], "friction: None in the journal, 0.5 now"),
])
def test_compare_into_an_out_of_other_settings_is_refused(change: list[str], needle: str, tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    """The rerun with a changed setting is refused (exit 2, naming the setting, suggesting --fresh);
    with --fresh it gives the new numbers, those of a run into an empty directory."""
    monkeypatch.setattr(wearing, "solve_wearing", fake_solve)
    base = ["compare", "--resolution", "0.02", "--element-size", "0.03", "--jobs", "1", "--postures", "standing",
            "--no-plots"]
    out = tmp_path / "run"
    assert main([*base, "--out", str(out)]) == 0
    first = _support(out)
    journal_before = (out / "results.jsonl").read_bytes()
    capsys.readouterr()
    CALLS.clear()
    changed = [*base, *change]  # argparse: the last occurrence of an option wins
    assert main([*changed, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "error:" in err and needle in err and "--fresh" in err and "--out" in err
    assert CALLS == []  # nothing was solved, nothing overwritten
    assert (out / "results.jsonl").read_bytes() == journal_before
    assert _support(out) == first
    assert main([*changed, "--out", str(out), "--fresh"]) == 0
    assert len(CALLS) == 4
    assert main([*changed, "--out", str(tmp_path / "clean")]) == 0
    assert _support(out) == _support(tmp_path / "clean")
    if change[0] in ("--week", "--prestretch", "--element-size"):  # these move the fake's support force
        assert _support(out) != first


def test_compare_refuses_an_old_task_log(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(wearing, "solve_wearing", fake_solve)
    out = tmp_path / "old"
    out.mkdir()
    (out / "results.jsonl").write_text('{"key": "torso|standing|uniform", "subject": "torso", "posture": '
                                       '"standing", "scheme": "uniform", "status": "converged", "error": "", '
                                       '"metrics": {"support_force_N": 4.708}}\n')
    argv = ["compare", "--resolution", "0.02", "--element-size", "0.03", "--jobs", "1", "--postures", "standing",
            "--no-plots", "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "earlier supportfem without a settings header" in err and "--fresh" in err
    assert main([*argv, "--fresh"]) == 0
    assert 4.708 not in _support(out).values()


def test_compare_population_with_a_fake_solver(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(wearing, "solve_wearing", fake_solve)
    out = tmp_path / "pop"
    argv = ["compare", "--population", "2", "--seed", "3", "--resolution", "0.025", "--element-size", "0.03",
            "--jobs", "1", "--postures", "standing", "--out", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "mean ± SD over 2 subjects" in text and "±" in text and "8 of 8 solves converged" in text
    table = ComparisonTable.load(out / "comparison.csv")
    assert table.subjects == ["subject0", "subject1"] and len(table.wide()) == 8
    assert (out / "convergence.txt").read_text() == "8 of 8 solves converged.\n"
    assert not (out / "maps").exists()
    assert main([*argv[:4], "4", *argv[5:]]) == 2  # another seed into the same --out: refused
    assert "--fresh" in capsys.readouterr().err


def test_wear_prints_the_pressure_range(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(wearing, "solve_wearing", fake_solve)
    state = tmp_path / "state.vtu"
    assert main(["wear", "--resolution", "0.02", "--element-size", "0.03", "--scheme", "three_zone",
                 "--posture", "turning", "--save", str(state)]) == 0
    out = capsys.readouterr().out
    assert "contact pressure" in out and "kPa" in out
    assert state.stat().st_size > 0


@pytest.mark.slow
def test_compare_quick_real_solver(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["compare", "--quick", "--out", str(tmp_path)])
    table = ComparisonTable.load(tmp_path / "comparison.csv")
    assert table.schemes == ["uniform", "front_enhanced", "three_zone", "gradient"]
    assert code in (0, 1)  # 1: some solve failed (it is a row with its error, not a crash)
    summary = table.summary()
    # measured: 16/16 and 15/16 static states in two runs (front_enhanced / sitting once failed
    # after its bisections); every scheme must have a mean over at least three postures
    assert all(r["n_used"] >= 3 for r in summary)
    for row in summary:
        assert all(np.isfinite(v) for k, v in row.items() if isinstance(v, float))
    assert len(list((tmp_path / "maps").glob("*.png"))) >= 16
    assert len(list(tmp_path.glob("*.vtu"))) >= 16
