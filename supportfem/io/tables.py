"""Result tables of a study: the tidy :class:`ComparisonTable`, its CSV / JSON files and the task log.

A study (:func:`supportfem.study.compare_schemes`) produces one **row per subject × posture ×
scheme × metric** (the "tidy" layout), with the columns of :data:`COLUMNS`:

============  ======================================================================
``subject``   label of the body / population member
``posture``   posture label (``"standing"``, ``"walking"``, ...)
``scheme``    design name (``"uniform"``, ``"front_enhanced"``, ...)
``metric``    metric name, units in the name (``peak_pressure_kPa``, ``support_force_N``, ...)
``value``     the value (float; NaN for a failed solve)
``status``    the solve's status: ``"converged"``, ``"no contact"``, ``"sliding"`` or ``"failed"``
``error``     the error message of a failed solve (``""`` otherwise)
============  ======================================================================

A failed solve is a single row with ``metric = "error"``, ``value = NaN`` and ``status = "failed"``.
The task log ``results.jsonl`` is a :class:`~supportfem.journal.Journal` with one record per finished
task, appended as tasks finish, from which an interrupted study resumes; :func:`read_records` reads it.
"""

from __future__ import annotations

import csv
import json
import math
import os
import threading
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .._validation import fail
from ..errors import InvalidInputError
from ..journal import atomic_write, read_journal_records

__all__ = ["COLUMNS", "SUMMARY_METRICS", "ComparisonTable", "read_records", "records_to_rows"]

COLUMNS: tuple[str, ...] = ("subject", "posture", "scheme", "metric", "value", "status", "error")
"""Columns of the tidy table, in file order."""

SUMMARY_METRICS: tuple[tuple[str, str], ...] = (
    ("support_force_N", "support force [N]"),
    ("peak_pressure_kPa", "peak pressure [kPa]"),
    ("dispersion", "dispersion"),
    ("coordination_error_mm", "coord. error [mm]"),
    ("comfort_index", "comfort index"),
)
"""``(metric, heading)`` of the published comparison, in its order."""

USABLE_STATUSES: tuple[str, ...] = ("converged", "no contact")
"""Statuses whose metrics enter :meth:`ComparisonTable.summary` (a sliding belt has no static state)."""

Row = dict[str, Any]


def _clean_row(row: Mapping[str, Any], where: str) -> Row:
    missing = [c for c in COLUMNS if c not in row]
    if missing:
        raise fail(where, f"a row with the columns {list(COLUMNS)}", f"a row missing {missing}")
    out: Row = {c: str(row[c]) if c != "value" else row[c] for c in COLUMNS}
    raw = row["value"]
    try:
        out["value"] = float("nan") if raw is None or raw == "" else float(raw)
    except (TypeError, ValueError) as exc:
        raise fail(where, "a numeric 'value'", raw) from exc
    return out


class ComparisonTable:
    """A tidy table of study results (see the module docstring for the columns).

    Parameters
    ----------
    rows
        Mappings with the keys of :data:`COLUMNS`.
    tasks
        The task records the rows came from (``subject``, ``posture``, ``scheme``, ``status``,
        ``error``, ``diagnostics``, ``seconds``; without ``metrics``), for
        :meth:`convergence`; not written by :meth:`save`.
    """

    def __init__(self, rows: Iterable[Mapping[str, Any]] = (), *, tasks: Iterable[Mapping[str, Any]] = ()) -> None:
        self.rows: list[Row] = [_clean_row(r, "rows") for r in rows]
        self.tasks: list[Row] = [{k: v for k, v in t.items() if k != "metrics"} for t in tasks]

    def __len__(self) -> int:
        return len(self.rows)

    def __repr__(self) -> str:
        return (f"ComparisonTable({len(self.rows)} rows; schemes {self.schemes}, postures {self.postures}, "
                f"{len(self.subjects)} subject(s))")

    @staticmethod
    def _unique(values: Iterable[str]) -> list[str]:
        return list(dict.fromkeys(values))

    @property
    def schemes(self) -> list[str]:
        """Scheme names in order of appearance."""
        return self._unique(r["scheme"] for r in self.rows)

    @property
    def postures(self) -> list[str]:
        """Posture labels in order of appearance."""
        return self._unique(r["posture"] for r in self.rows)

    @property
    def subjects(self) -> list[str]:
        """Subject labels in order of appearance."""
        return self._unique(r["subject"] for r in self.rows)

    @property
    def metrics(self) -> list[str]:
        """Metric names in order of appearance (``"error"`` included if a solve failed)."""
        return self._unique(r["metric"] for r in self.rows)

    def failures(self) -> list[Row]:
        """The rows of failed solves (``status == "failed"``)."""
        return [r for r in self.rows if r["status"] == "failed"]

    def value(self, *, subject: str, posture: str, scheme: str, metric: str) -> float:
        """The value of one cell; raises :class:`InvalidInputError` if there is none."""
        for r in self.rows:
            if (r["subject"], r["posture"], r["scheme"], r["metric"]) == (subject, posture, scheme, metric):
                return float(r["value"])
        raise fail("metric", "a (subject, posture, scheme, metric) present in the table",
                   (subject, posture, scheme, metric))

    # ------------------------------------------------------------------ reshaping
    def wide(self) -> list[Row]:
        """One dict per subject × posture × scheme: ``subject``, ``posture``, ``scheme``, ``status``,
        ``error`` and one key per metric (NaN where a metric is missing)."""
        metrics = [m for m in self.metrics if m != "error"]
        cases: dict[tuple[str, str, str], Row] = {}
        for r in self.rows:
            key = (r["subject"], r["posture"], r["scheme"])
            case = cases.setdefault(key, {"subject": key[0], "posture": key[1], "scheme": key[2],
                                          "status": r["status"], "error": r["error"],
                                          **{m: float("nan") for m in metrics}})
            if r["metric"] != "error":
                case[r["metric"]] = float(r["value"])
        return list(cases.values())

    def summary(self, metrics: Sequence[str] | None = None, *, spread: bool = False) -> list[Row]:
        """Per scheme, each metric averaged over postures and subjects (the published comparison).

        Only solves whose status is in :data:`USABLE_STATUSES` (a converged static state, with or
        without contact) enter the means; the others (failed solves, sliding belts) are counted
        as left out. Each dict has ``scheme``, one key per metric (NaN if no usable solve),
        ``n_used``, ``n_cases``, ``n_left_out`` (``n_cases - n_used``) and ``left_out``
        ({status: count} of the left-out solves). With ``spread``, also ``"<metric>_sd"``: the
        sample standard deviation (``ddof = 1``; NaN below two values) over the same solves.
        ``metrics`` default: those of :data:`SUMMARY_METRICS`.
        """
        names = [m for m, _ in SUMMARY_METRICS] if metrics is None else list(metrics)
        out: list[Row] = []
        wide = self.wide()
        for scheme in self.schemes:
            cases = [c for c in wide if c["scheme"] == scheme]
            used = [c for c in cases if c["status"] in USABLE_STATUSES]
            row: Row = {"scheme": scheme}
            for m in names:
                vals = [float(c.get(m, float("nan"))) for c in used]
                vals = [v for v in vals if math.isfinite(v)]
                mean = sum(vals) / len(vals) if vals else float("nan")
                row[m] = mean
                if spread:
                    row[f"{m}_sd"] = (math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1))
                                      if len(vals) > 1 else float("nan"))
            left: dict[str, int] = {}
            for c in cases:
                if c["status"] not in USABLE_STATUSES:
                    left[c["status"]] = left.get(c["status"], 0) + 1
            row["n_used"] = len(used)
            row["n_cases"] = len(cases)
            row["n_left_out"] = len(cases) - len(used)
            row["left_out"] = left
            out.append(row)
        return out

    def format_summary(self, *, spread: bool = False) -> str:
        """:meth:`summary` as a fixed-width text table (for printing by an application).

        The ``solved`` column gives the solves in the means out of all; a closing line says how
        many solves were left out of the means and why (their statuses). With ``spread`` each
        cell is ``mean ± standard deviation``.
        """
        heads = ["scheme"] + [h for _, h in SUMMARY_METRICS] + ["solved"]
        lines = []
        summary = self.summary(spread=spread)

        def cell(row: Row, m: str) -> str:
            if not math.isfinite(row[m]):
                return "-"
            if spread:
                sd = row[f"{m}_sd"]
                return f"{row[m]:.3g} ± {sd:.2g}" if math.isfinite(sd) else f"{row[m]:.3g} ± -"
            return f"{row[m]:.3g}"

        for row in summary:
            cells = [row["scheme"]] + [cell(row, m) for m, _ in SUMMARY_METRICS]
            lines.append([*cells, f"{row['n_used']}/{row['n_cases']}"])
        widths = [max(len(h), *(len(r[k]) for r in lines)) if lines else len(h) for k, h in enumerate(heads)]
        fmt = "  ".join(f"{{:<{w}}}" if k == 0 else f"{{:>{w}}}" for k, w in enumerate(widths))
        text = [fmt.format(*heads), fmt.format(*("-" * w for w in widths))] + [fmt.format(*r) for r in lines]
        left = sum(r["n_left_out"] for r in summary)
        total = sum(r["n_cases"] for r in summary)
        if left:
            why: dict[str, int] = {}
            for r in summary:
                for status, k in r["left_out"].items():
                    why[status] = why.get(status, 0) + k
            reasons = ", ".join(f"{k} {status}" for status, k in why.items())
            text.append(f"{left} of {total} solves left out of the means ({reasons}); only converged solves count.")
        else:
            text.append(f"all {total} solves converged and are in the means.")
        return "\n".join(text)

    def convergence(self) -> list[Row]:
        """The solves that did not reach a usable state, with their diagnostics.

        One dict per such task (status not in :data:`USABLE_STATUSES`): ``subject``, ``posture``,
        ``scheme``, ``status``, ``error`` and, when the table was made by
        :func:`~supportfem.study.compare_schemes`, the task's ``diagnostics``
        (``last_residual_N``, ``load_step``, ``iterations``, ...; see
        :func:`supportfem.study.executors.diagnostics`). Empty when every solve converged.
        """
        diag = {(t["subject"], t["posture"], t["scheme"]): t.get("diagnostics") or {} for t in self.tasks}
        out: list[Row] = []
        for c in self.wide():
            if c["status"] in USABLE_STATUSES:
                continue
            key = (c["subject"], c["posture"], c["scheme"])
            out.append({"subject": key[0], "posture": key[1], "scheme": key[2], "status": c["status"],
                        "error": c["error"], "diagnostics": dict(diag.get(key, {}))})
        return out

    def format_convergence(self) -> str:
        """:meth:`convergence` as text: a count line, then one line per failure with its diagnostics."""
        cases = self.wide()
        bad = self.convergence()
        head = f"{len(cases) - len(bad)} of {len(cases)} solves converged"
        if not bad:
            return head + "."
        lines = [head + f"; {len(bad)} did not:"]
        for b in bad:
            d = b["diagnostics"]
            parts = []
            for name, label in (("last_residual_N", "last residual"), ("load_step", "load step"),
                                ("iterations", "iterations")):
                v = d.get(name)
                parts.append(f"{label} {v:.3e} N" if name == "last_residual_N" and v is not None
                             else f"{label} {'?' if v is None else v}")
            err = f" — {b['error']}" if b["error"] else ""
            lines.append(f"  {b['subject']} / {b['posture']} / {b['scheme']}: {b['status']} "
                         f"({', '.join(parts)}){err}")
        return "\n".join(lines)

    # ------------------------------------------------------------------ files
    def save(self, path: str | Path) -> Path:
        """Write the tidy rows to ``.csv`` or ``.json`` (by suffix) atomically; returns the path.

        The file is written to a temporary file beside ``path`` and renamed over it, so an
        interrupted save leaves the previous file, never a partial one.
        """
        p = Path(path)
        if p.suffix.lower() == ".csv":
            with atomic_write(p) as fh:
                writer = csv.DictWriter(fh, fieldnames=list(COLUMNS))
                writer.writeheader()
                for r in self.rows:
                    writer.writerow({**r, "value": repr(float(r["value"]))})
        elif p.suffix.lower() == ".json":
            rows = [{**r, "value": None if not math.isfinite(r["value"]) else r["value"]} for r in self.rows]
            with atomic_write(p) as fh:
                fh.write(json.dumps({"columns": list(COLUMNS), "rows": rows}, indent=1))
        else:
            raise fail("path", "a file name ending in .csv or .json", str(path))
        return p

    @classmethod
    def load(cls, path: str | Path) -> ComparisonTable:
        """Read a table written by :meth:`save` (``.csv`` or ``.json``)."""
        p = Path(path)
        if p.suffix.lower() not in (".csv", ".json"):
            raise fail("path", "a file name ending in .csv or .json", str(path))
        try:
            with p.open(encoding="utf-8", newline="") as fh:
                text = fh.read()
        except OSError as exc:
            raise InvalidInputError(f"The 'path' parameter must name a readable table file. Got {str(p)!r}: {exc}") \
                from exc
        if p.suffix.lower() == ".csv":
            import io as _io

            return cls(csv.DictReader(_io.StringIO(text, newline="")))
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise fail("path", "a JSON table written by ComparisonTable.save", f"{str(p)!r} ({exc})") from exc
        if not isinstance(data, dict) or not isinstance(data.get("rows"), list):
            raise fail("path", "a JSON object with a 'rows' list", str(p))
        return cls(data["rows"])


# ---------------------------------------------------------------------------------------------- task log
def read_records(path: str | Path) -> list[dict[str, Any]]:
    """The task records of a study's ``results.jsonl`` (:class:`~supportfem.journal.Journal`), without
    checking its settings: a missing file gives ``[]``; the header and a line cut by a kill are skipped."""
    return [rec for rec in read_journal_records(path) if "key" in rec]


def records_to_rows(records: Iterable[Mapping[str, Any]]) -> list[Row]:
    """Tidy rows of task records (``subject``, ``posture``, ``scheme``, ``status``, ``error``,
    ``metrics``: {name: value}); a failed record gives one ``"error"`` row."""
    rows: list[Row] = []
    for rec in records:
        base = {"subject": rec["subject"], "posture": rec["posture"], "scheme": rec["scheme"],
                "status": rec["status"], "error": rec.get("error", "")}
        metrics: Mapping[str, Any] = rec.get("metrics") or {}
        if rec["status"] == "failed" or not metrics:
            rows.append({**base, "metric": "error", "value": float("nan")})
            continue
        for name, value in metrics.items():
            rows.append({**base, "metric": name, "value": float("nan") if value is None else float(value)})
    return rows


def write_vtu(mesh: Any, path: str | Path) -> Path:
    """Write a ``meshio.Mesh`` to ``path`` (VTU) atomically: a temporary file beside it, then a rename.

    A kill during the write leaves the previous file (or none), never a partial one.
    """
    target = Path(path)
    tmp = target.with_name(f".{target.stem}.{os.getpid()}.{threading.get_ident()}.tmp.vtu")
    try:
        mesh.write(str(tmp), file_format="vtu")
        with tmp.open("rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target
