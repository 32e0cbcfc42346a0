"""Tensile-tester CSV exports → :class:`TensileCurve`.

The reader finds the columns by header name (case-insensitive) or index, skips metadata lines
above the header and a units line below it, detects the delimiter and reads decimal commas;
every message names the column, the data row and the file line. What happens to the record
next (units, cycles, branches, the residual-strain policy, relaxation) is described in
:mod:`~supportfem.materials.tensile_record`.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .._typing import FloatArray, IntArray
from .._validation import fail
from ..errors import InvalidInputError
from .tensile_record import Rows

__all__ = ["read_columns"]


def read_columns(
    path: str | Path,
    *,
    force_column: str | int,
    strain_column: str | int | None = None,
    extension_column: str | int | None = None,
    cycle_column: str | int | None = None,
    transverse_strain_column: str | int | None = None,
    delimiter: str | None = None,
    decimal: str = ".",
) -> tuple[dict[str, FloatArray], Rows]:
    """The numeric columns of a tensile tester's CSV export, and where each row came from.

    Columns are chosen by header name (case-insensitive, surrounding spaces/quotes ignored)
    or by 0-based index. Metadata lines above the header and a units line below it are
    skipped; the delimiter (``,``, ``;`` or tab) is detected unless given; ``decimal=","``
    reads European exports. Returns ``{"force", "strain", "extension", "cycle", "transverse"}``
    (the columns asked for, (n,) values in file units) and the :class:`Rows` that name the file
    line of every value in error messages.
    """
    p = Path(path)
    if not p.is_file():
        raise fail("path", "an existing CSV file", str(path))
    if decimal not in (".", ","):
        raise fail("decimal", "'.' or ','", decimal)
    text = p.read_text(encoding="utf-8-sig", errors="replace")
    lines = text.splitlines()
    delim = delimiter if delimiter is not None else _sniff(lines, decimal)
    table = list(csv.reader(io.StringIO(text), delimiter=delim))
    wanted: dict[str, str | int] = {"force": force_column}
    if strain_column is not None:
        wanted["strain"] = strain_column
    if extension_column is not None:
        wanted["extension"] = extension_column
    if cycle_column is not None:
        wanted["cycle"] = cycle_column
    if transverse_strain_column is not None:
        wanted["transverse"] = transverse_strain_column
    header_row, index, names = _locate_columns(table, wanted, p)
    data, line_no = _read_numbers(table, header_row, index, names, decimal)
    return data, Rows(line_no, names)


def _sniff(lines: Sequence[str], decimal: str) -> str:
    candidates = [";", "\t"] if decimal == "," else [",", ";", "\t"]
    sample = [ln for ln in lines[:200] if ln.strip()]
    best, score = candidates[0], -1
    for c in candidates:
        counts = [ln.count(c) for ln in sample[-50:]]
        s = min(counts) if counts else 0
        if s > score:
            best, score = c, s
    return best


def _norm(s: str) -> str:
    return s.strip().strip('"').strip("'").strip().lower()


def _locate_columns(
    table: list[list[str]], wanted: dict[str, str | int], path: Path
) -> tuple[int, dict[str, int], dict[str, str]]:
    named = {k: v for k, v in wanted.items() if isinstance(v, str)}
    for k, v in wanted.items():
        if not isinstance(v, (str, int)) or isinstance(v, bool):
            raise fail(f"{k}_column", "a column name (str) or a 0-based index (int)", v)
    header_row = -1
    if named:
        for r, row in enumerate(table[:100]):
            cells = [_norm(c) for c in row]
            if all(_norm(v) in cells for v in named.values()):
                header_row = r
                break
        if header_row < 0:
            scores = [sum(_norm(v) in [_norm(c) for c in row] for v in named.values()) for row in table[:100]]
            best = int(np.argmax(scores)) if scores and max(scores) > 0 else next(
                (r for r, row in enumerate(table) if len(row) > 1), 0)
            cells = [_norm(c) for c in table[best]] if table else []
            missing = [v for v in named.values() if _norm(v) not in cells]
            raise InvalidInputError(
                f"Column(s) {missing} not found in {path.name}; its header has columns "
                f"{[c.strip() for c in table[best]] if table else []}."
            )
    index: dict[str, int] = {}
    names: dict[str, str] = {}
    header = table[header_row] if header_row >= 0 else []
    cells = [_norm(c) for c in header]
    for k, v in wanted.items():
        if isinstance(v, str):
            index[k] = cells.index(_norm(v))
            names[k] = v
        else:
            if v < 0:
                raise fail(f"{k}_column", "a non-negative column index", v)
            width = max((len(row) for row in table[header_row + 1 :] if any(c.strip() for c in row)), default=0)
            if v >= width:
                shown = f" ({', '.join(repr(c.strip()) for c in header)})" if header else ""
                raise InvalidInputError(
                    f"The '{k}_column' parameter must be a column of {path.name}. Got column index {v} instead, but "
                    f"the file has {width} column(s) (indices 0 to {width - 1}){shown}; check the delimiter "
                    "(the 'delimiter' parameter) or choose the column by its header name."
                )
            index[k] = int(v)
            names[k] = header[v].strip() if v < len(header) else f"#{v}"
    return header_row, index, names


def _parse(cell: str, decimal: str) -> float:
    s = cell.strip().strip('"')
    if s == "":
        return float("nan")
    if decimal == ",":
        s = s.replace(".", "").replace(",", ".") if s.count(",") == 1 and s.count(".") >= 1 else s.replace(",", ".")
    return float(s)


def _read_numbers(
    table: list[list[str]], header_row: int, index: dict[str, int], names: dict[str, str], decimal: str
) -> tuple[dict[str, FloatArray], IntArray]:
    cols: dict[str, list[float]] = {k: [] for k in index}
    line_no: list[int] = []
    started = False
    for r in range(header_row + 1, len(table)):
        row = table[r]
        if not any(c.strip() for c in row):
            continue
        values: dict[str, float] = {}
        bad: tuple[str, str] | None = None
        for k, c in index.items():
            cell = row[c] if c < len(row) else ""
            try:
                values[k] = _parse(cell, decimal)
            except ValueError:
                bad = (k, cell)
                break
        if bad is not None:
            if not started:
                continue  # a units line or other text between the header and the data
            k, cell = bad
            raise InvalidInputError(
                f"Not a number in column '{names[k]}', data row {len(line_no) + 1} (file line {r + 1}): {cell!r}."
            )
        started = True
        for k, v in values.items():
            cols[k].append(v)
        line_no.append(r + 1)
    if not line_no:
        raise InvalidInputError("The CSV file has no numeric data rows below its header.")
    return {k: np.asarray(v, dtype=float) for k, v in cols.items()}, np.asarray(line_no, dtype=np.int64)

