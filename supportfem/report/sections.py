"""Section builders of the study report: each detects its study's files in a directory and renders them.

A builder is a function ``build(study_dir, context) -> list[Section]`` that returns ``[]`` when
the directory holds none of its files. :data:`SECTION_BUILDERS` lists them in report order:

* ``compare`` — ``comparison.csv`` (:meth:`ComparisonTable.save`) with the saved states
  ``<subject>_<posture>_<scheme>.npz`` and the posed bodies ``body_<posture>.vtu`` written by
  ``supportfem compare``: summary tables, the schemes side by side in 3-D on the body on one
  pressure scale, the flat patterns with zones, elastic level and tension trajectories;
* ``motion`` — any ``*.csv`` (in the directory, or ``<scheme>/metrics.csv`` as ``supportfem motion``
  writes them) with a time column (``time`` or ``time_s``), ``support_force_N``
  and ``peak_pressure_kPa`` (one row per frame; a ``scheme`` column gives one line per scheme):
  support and peak over time;
* ``optimize`` — any ``*.csv`` or ``*.jsonl`` whose rows have ``round`` and a score (``score``, ``Q`` or
  ``value``): every
  evaluation's score by round with the best so far, and the best evaluations.
"""

from __future__ import annotations

import csv
import html
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..io.tables import SUMMARY_METRICS, ComparisonTable
from ..journal import read_journal_records
from ..solver.result import WearingResult
from ..study.compare import state_file_stem

__all__ = ["SECTION_BUILDERS", "ReportContext", "Section", "build_compare", "build_motion", "build_optimize",
           "html_table"]


@dataclass(frozen=True)
class Section:
    """One part of the report: a heading and its HTML parts (text, tables, plotly figures)."""

    title: str
    parts: tuple[Any, ...]  # str (HTML) or plotly figures
    anchor: str = ""


@dataclass
class ReportContext:
    """What the builders share: the fabric for trajectories and the study's recorded settings."""

    fabric: Any = None
    n_trajectories: int = 3
    settings: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


Builder = Callable[[Path, ReportContext], list[Section]]


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "–" if not math.isfinite(v) else f"{v:.4g}"
    return html.escape(str(v))


def html_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[tuple[str, str]], *, css: str = "") -> str:
    """An HTML table of ``rows`` with ``columns`` = ``[(key, heading), ...]`` (numbers to 4 digits)."""
    head = "".join(f"<th>{html.escape(h)}</th>" for _, h in columns)
    body = "".join("<tr>" + "".join(f"<td>{_fmt(r.get(k, ''))}</td>" for k, _ in columns) + "</tr>" for r in rows)
    return f'<table class="{css}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def journal_settings(study_dir: Path) -> dict[str, Any]:
    """The settings in the header of the first run journal (``*.jsonl``) of the directory, or ``{}``."""
    for path in sorted(study_dir.glob("*.jsonl")):
        try:
            with path.open(encoding="utf-8") as fh:
                first = json.loads(fh.readline() or "{}")
        except (OSError, json.JSONDecodeError):
            continue
        if isinstance(first, dict) and "supportfem_journal" in first and isinstance(first.get("settings"), dict):
            return {"kind": first.get("kind", ""), **first["settings"]}
    return {}


def _find(settings: Mapping[str, Any], key: str) -> Any:
    if key in settings:
        return settings[key]
    for v in settings.values():
        if isinstance(v, Mapping):
            found = _find(v, key)
            if found is not None:
                return found
    return None


def _fabric(context: ReportContext) -> Any:
    from ..materials.library import FABRICS

    fab = context.fabric if context.fabric is not None else _find(context.settings, "fabric")
    if isinstance(fab, str):
        return FABRICS[fab] if fab in FABRICS else None
    return fab


# ---------------------------------------------------------------------------------------------- compare
def _read_body(path: Path) -> Any:
    import meshio

    mesh = meshio.read(str(path))
    tri = next(c.data for c in mesh.cells if c.type == "triangle")

    class _Surface:
        vertices = np.asarray(mesh.points, dtype=float)
        triangles = np.asarray(tri, dtype=np.int64)

    return _Surface()


def build_compare(study_dir: Path, context: ReportContext) -> list[Section]:
    """The comparison of schemes: tables, 3-D views and flat patterns of every saved state."""
    from ..trajectories import tension_trajectories
    from .figures import body_figure, pattern_figure

    csv_path = study_dir / "comparison.csv"
    if not csv_path.exists():
        return []
    table = ComparisonTable.load(csv_path)
    heads = [(m, h) for m, h in SUMMARY_METRICS]
    summary = html_table(table.summary(), [("scheme", "scheme"), *heads, ("n_used", "solved"), ("n_cases", "of")],
                         css="summary")
    per = html_table(table.wide(), [("posture", "posture"), ("scheme", "scheme"), ("status", "status"), *heads],
                     css="postures")
    sections = [Section("Comparison of the schemes", (
        "<p>Means over the postures of the solved states (the published comparison's metrics).</p>", summary,
        "<h3>Per posture</h3>", per), "summary")]
    states: dict[str, dict[str, WearingResult]] = {}
    for row in table.wide():
        if row["status"] == "failed":
            continue
        npz = study_dir / f"{state_file_stem(row['subject'], row['posture'], row['scheme'])}.npz"
        if npz.exists():
            states.setdefault(row["posture"], {})[row["scheme"]] = WearingResult.load(npz)
    if not states:
        context.notes.append("No saved states (*.npz) in the directory: the 3-D views and pattern maps are left out.")
        return sections
    top = max(float(r.pressure_kpa.max()) for by in states.values() for r in by.values()) or 1.0
    fabric = _fabric(context)
    if fabric is None:
        context.notes.append("The fabric is not recorded in the directory: no tension trajectories "
                             "(give it with --fabric / write_report(fabric=...)).")
    lines: dict[str, dict[str, Any]] = {}
    if fabric is not None:
        lines = {p: {k: tension_trajectories(r, fabric, n_lines=context.n_trajectories) for k, r in by.items()}
                 for p, by in states.items()}
    bodies = {p: _read_body(study_dir / f"body_{p}.vtu") for p in states if (study_dir / f"body_{p}.vtu").exists()}
    fig3 = body_figure(states, bodies, cmax=top, trajectories=lines or None,
                       title="contact pressure on the body — pick the posture; drag to rotate, scroll to zoom, "
                             "hover for kPa")
    text = (f"<p>The schemes side by side on one pressure scale, 0 to {top:.2f} kPa (the peak of the study). "
            + ("Red lines on the body and white lines on the pattern are the force transfer trajectories "
               "(field lines of the major membrane tension, hover for N/m). " if lines else "")
            + "</p>")
    sections.append(Section("The schemes on the body", (text, fig3), "body"))
    for posture, by_scheme in states.items():
        figp = pattern_figure(by_scheme, cmax=top, trajectories=lines.get(posture),
                              title=f"{posture}: the flat pattern — pressure, elastic level α, zones"
                                    + (", tension trajectories (white)" if lines else ""))
        sections.append(Section(f"Flat pattern: {posture}", (figp,), f"pattern-{posture}"))
    return sections


# ---------------------------------------------------------------------------------------------- csv helpers
def _read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    try:
        with path.open(encoding="utf-8", newline="") as fh:
            reader = csv.DictReader(fh)
            rows = list(reader)
            return list(reader.fieldnames or []), rows
    except (OSError, csv.Error, UnicodeDecodeError):
        return [], []


def _num(v: Any) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


# ---------------------------------------------------------------------------------------------- motion
def build_motion(study_dir: Path, context: ReportContext) -> list[Section]:
    """Support force and peak pressure over the frames of a motion (per-frame CSV files)."""
    from .figures import series_figure

    out = []
    # ``supportfem motion --out DIR`` writes DIR/<scheme>/metrics.csv; a user's own CSVs may sit in DIR
    for path in sorted([*study_dir.glob("*.csv"), *study_dir.glob("*/metrics.csv")]):
        cols, rows = _read_csv(path)
        tcol = next((c for c in ("time", "time_s") if c in cols), None)
        if tcol is None or "support_force_N" not in cols or "peak_pressure_kPa" not in cols or not rows:
            continue
        groups: dict[str, list[dict[str, str]]] = {}
        for r in rows:
            default = path.parent.name if path.parent != study_dir else path.stem
            groups.setdefault(r.get("scheme", "") or default, []).append(r)
        parts: list[Any] = []
        for name, rs in groups.items():
            t = [_num(r[tcol]) for r in rs]
            series = {k: [_num(r[k]) for r in rs] for k in ("support_force_N", "peak_pressure_kPa")}
            parts.append(series_figure(t, series, title=f"{name}: support and peak pressure over the motion",
                                       xlabel="time [s]", ylabel={"support_force_N": "support force [N]",
                                                                  "peak_pressure_kPa": "peak pressure [kPa]"}))
            stats = [{"quantity": label, "min": float(np.nanmin(series[k])), "max": float(np.nanmax(series[k])),
                      "mean": float(np.nanmean(series[k]))}
                     for k, label in (("support_force_N", "support force [N]"),
                                      ("peak_pressure_kPa", "peak pressure [kPa]"))]
            parts.append(html_table(stats, [("quantity", f"{name} ({len(rs)} frames)"), ("min", "min"),
                                            ("max", "max"), ("mean", "mean")], css="summary"))
        where = path.relative_to(study_dir)
        out.append(Section(f"Motion: {where}", tuple(parts), "motion-" + "-".join(where.with_suffix("").parts)))
    return out


# ---------------------------------------------------------------------------------------------- optimize
def _evaluations(path: Path) -> list[dict[str, Any]]:
    if path.suffix == ".csv":
        _, rows = _read_csv(path)
        return [dict(r) for r in rows]
    try:
        return read_journal_records(path)
    except (OSError, UnicodeDecodeError):
        return []


_SCORE_KEYS = ("score", "Q", "value")
"""Names of the score column of an optimizer's evaluation table or journal, in order of preference."""


def build_optimize(study_dir: Path, context: ReportContext) -> list[Section]:
    """The optimizer's convergence: every evaluation's score by round, the best so far, the best designs."""
    go = None
    out: list[Section] = []
    # the evaluation table first (``supportfem optimize`` writes evaluations.csv with a ``Q`` column and
    # journal.jsonl with ``value``); a journal is shown only where no table of the same run was found
    for path in [*sorted(study_dir.glob("*.csv")), *sorted(study_dir.glob("*.jsonl"))]:
        if path.suffix == ".jsonl" and out:
            continue
        evaluations = _evaluations(path)
        key = next((k for k in _SCORE_KEYS if evaluations and all(k in r for r in evaluations)), None)
        recs = [{**r, "score": r[key]} for r in evaluations if "round" in r] if key is not None else []
        if not recs:
            continue
        if go is None:
            from ._deps import plotly

            go = plotly().graph_objects
        rounds = np.array([_num(r["round"]) for r in recs])
        score = np.array([_num(r["score"]) for r in recs])
        order = np.argsort(rounds, kind="stable")
        best = np.fmax.accumulate(score[order])
        fig = go.Figure([
            go.Scatter(x=rounds, y=score, mode="markers", name="evaluation", marker={"size": 7, "opacity": 0.6}),
            go.Scatter(x=rounds[order], y=best, mode="lines", name="best so far", line={"width": 3}),
        ])
        fig.update_layout(title={"text": f"{path.name}: score by round ({len(recs)} evaluations)"},
                          xaxis_title="round", yaxis_title="score (higher is better)", height=420)
        top = sorted(recs, key=lambda r: -_num(r["score"]) if np.isfinite(_num(r["score"])) else np.inf)[:5]
        keys = [k for k in top[0] if not isinstance(top[0][k], (dict, list))][:8]
        out.append(Section(f"Optimization: {path.name}", (
            fig, "<h3>Best evaluations</h3>", html_table(top, [(k, k) for k in keys], css="summary")),
            f"optimize-{path.stem}"))
    return out


SECTION_BUILDERS: tuple[tuple[str, Builder], ...] = (
    ("compare", build_compare),
    ("motion", build_motion),
    ("optimize", build_optimize),
)
"""``(kind, builder)`` in report order."""
