"""The HTML study report: section builders on a small study directory (compare, motion, optimize files)."""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import supportfem as sf

pytest.importorskip("plotly")
from supportfem.report import write_report

R = 0.15
FABRIC = sf.FABRICS["power_net"]


class _Front:
    """Level 1.4 on the front half of the loop (u in [L/4, 3L/4]), 0.8 elsewhere."""

    def __init__(self, length: float) -> None:
        self.length = length

    def evaluate(self, uv: np.ndarray) -> np.ndarray:
        u = np.asarray(uv)[:, 0]
        return np.where(np.abs(u - 0.5 * self.length) < 0.25 * self.length, 1.4, 0.8)


def _cylinder_vtu(path: Path) -> None:
    import meshio

    t = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
    z = np.linspace(-0.15, 0.15, 9)
    v = np.array([[R * np.cos(a), R * np.sin(a), h] for h in z for a in t])
    tri = [[j * 40 + i, j * 40 + (i + 1) % 40, (j + 1) * 40 + (i + 1) % 40] for j in range(8) for i in range(40)]
    tri += [[j * 40 + i, (j + 1) * 40 + (i + 1) % 40, (j + 1) * 40 + i] for j in range(8) for i in range(40)]
    meshio.Mesh(v, [("triangle", np.array(tri))]).write(str(path))


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, sf.WearingResult]]:
    """A compare-like directory: two 'schemes' on a cylinder, the table, the body; a motion CSV; an optimizer log."""
    d = tmp_path_factory.mktemp("study")
    length = 2 * np.pi * R / 1.12
    results = {
        "uniform": sf.solve_wearing(sf.Band(length=length, width=0.08), FABRIC, sf.Cylinder(radius=R),
                                    element_size=0.025),
        "front_enhanced": sf.solve_wearing(sf.Band(length=length, width=0.08), FABRIC, sf.Cylinder(radius=R),
                                           element_size=0.025, elastic_field=_Front(length)),
    }
    rows = []
    for scheme, res in results.items():
        assert res.converged
        res.save(d / f"torso_standing_{scheme}.npz")
        for metric, value in (("peak_pressure_kPa", float(res.pressure_kpa.max())),
                              ("support_force_N", float(np.sum(res.contact_force[:, 2])))):
            rows.append({"subject": "torso", "posture": "standing", "scheme": scheme, "metric": metric,
                         "value": value, "status": res.status, "error": ""})
    sf.io.ComparisonTable(rows).save(d / "comparison.csv")
    _cylinder_vtu(d / "body_standing.vtu")
    with (d / "motion_frames.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["frame", "time_s", "support_force_N", "peak_pressure_kPa"])
        for k in range(6):
            w.writerow([k, 0.2 * k, 4.0 + np.sin(k), 2.0 + 0.1 * k])
    with (d / "optimize.jsonl").open("w") as fh:
        fh.write(json.dumps({"supportfem_journal": 1, "kind": "optimize", "settings": {"fabric": "power_net"},
                             "key": "x"}) + "\n")
        for k in range(8):
            fh.write(json.dumps({"round": k // 3, "score": -1.0 / (k + 1), "alpha_front": 1.0 + 0.05 * k}) + "\n")
    return d, results


def test_report_is_one_self_contained_file(study: tuple[Path, dict[str, sf.WearingResult]]) -> None:
    d, results = study
    path = write_report(d)
    assert path == d / "report.html"
    text = path.read_text(encoding="utf-8")
    # plotly.js embedded exactly once, no script loaded from the network
    assert text.count("plotly.js v") >= 1
    assert len(re.findall(r"<script[^>]+src=", text)) == 0
    assert text.count("Plotly.newPlot(") >= 4
    assert text.count('window.PlotlyConfig') == 1
    # the sections the directory's files call for, and the settings read from the journal header
    for heading in ("Comparison of the schemes", "The schemes on the body", "Flat pattern: standing",
                    "Motion: motion_frames.csv", "Optimization: optimize.jsonl"):
        assert heading in text
    assert "power_net" in text
    # the summary table holds the peak pressure of each scheme (4 significant digits)
    for res in results.values():
        assert f"{float(res.pressure_kpa.max()):.4g}" in text
    # the 3-D view: Mesh3d of the body and the belts, hover in kPa, trajectories from the journal's fabric
    assert '"type":"mesh3d"' in text and "kPa" in text and "major tension" in text
    # the optimizer's best score
    assert f"{-1.0 / 8:.4g}" in text


def test_report_without_fabric_says_so_and_bad_input(study: tuple[Path, dict[str, sf.WearingResult]],
                                                    tmp_path: Path) -> None:
    d, _ = study
    only = tmp_path / "cmp"
    only.mkdir()
    for f in d.glob("torso_*.npz"):
        (only / f.name).write_bytes(f.read_bytes())
    (only / "comparison.csv").write_bytes((d / "comparison.csv").read_bytes())
    text = write_report(only, tmp_path / "r.html").read_text(encoding="utf-8")
    assert "no tension trajectories" in text and "major tension" not in text
    with pytest.raises(sf.InvalidInputError, match="'study_dir'"):
        write_report(tmp_path / "missing")
    with pytest.raises(sf.InvalidInputError, match="'study_dir'"):
        write_report(tmp_path / "cmp" / "..")  # a directory, but without study files


def test_cli_report(study: tuple[Path, dict[str, sf.WearingResult]], tmp_path: Path,
                    capsys: pytest.CaptureFixture[str]) -> None:
    from supportfem.cli import main

    d, _ = study
    out = tmp_path / "cli.html"
    assert main(["report", str(d), "--out", str(out), "--fabric", "power_net", "--trajectories", "2"]) == 0
    assert out.exists() and "MB" in capsys.readouterr().out
    assert main(["report", str(tmp_path / "nothing")]) == 2


def test_core_never_imports_the_display_layer() -> None:
    code = ("import sys, supportfem, supportfem.plot, supportfem.study, supportfem.trajectories; "
            "bad = [m for m in sys.modules if m.startswith(('plotly', 'dash', 'supportfem.report'))]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_report_of_a_motion_directory_as_the_motion_command_writes_it(tmp_path: Path) -> None:
    from supportfem.motion import METRIC_COLUMNS

    d = tmp_path / "walk"
    for scheme, force in (("uniform", 4.8), ("gradient", 4.1)):
        (d / scheme).mkdir(parents=True)
        with (d / scheme / "metrics.csv").open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(METRIC_COLUMNS))
            w.writeheader()
            for k in range(4):
                w.writerow({c: 0 for c in METRIC_COLUMNS} | {"frame": k, "time": 0.02 * k, "status": "converged",
                                                             "support_force_N": force + 0.1 * k,
                                                             "peak_pressure_kPa": 2.9})
    html = write_report(d).read_text(encoding="utf-8")
    assert "Motion: uniform/metrics.csv" in html and "Motion: gradient/metrics.csv" in html
    assert "uniform (4 frames)" in html


def test_report_of_an_optimizer_directory_as_the_optimize_command_writes_it(tmp_path: Path) -> None:
    pytest.importorskip("sklearn")
    from supportfem.cli.optimize import write_csv
    from supportfem.optimize import Evaluation

    history = [Evaluation(x=np.array([0.1 * k, 0.2]), value=float("nan") if k == 1 else 0.3 + 0.1 * k,
                          status="infeasible" if k == 1 else "ok", seconds=1.0, round=k // 2, index=k % 2,
                          error="", info={"Q": 0.3 + 0.1 * k, "max_peak_kPa": 3.0})
               for k in range(5)]
    d = tmp_path / "opt"
    d.mkdir()
    path = write_csv(d / "evaluations.csv", ("prestretch", "dip_angle_deg"), history)
    with path.open(encoding="utf-8") as fh:
        header = next(csv.reader(fh))
    assert len(header) == len(set(header)) and "max_peak_kPa" in header  # no column twice
    html = write_report(d).read_text(encoding="utf-8")
    assert "Optimization: evaluations.csv" in html and "score by round (5 evaluations)" in html
