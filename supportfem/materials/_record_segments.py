"""The segmentation of a tensile-test record: cycles, branches, monotonicity and the zero-force strain.

These are the steps 2–4 of :mod:`supportfem.materials.tensile_record`, which applies them; every
refusal names the data row (and file line) through :class:`Rows`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._typing import FloatArray, IntArray
from .._validation import check_real
from ..errors import InvalidInputError

__all__ = [
    "Rows",
    "_branch_rows",
    "_check_force_monotone",
    "_check_strain_monotone",
    "_cycles_from_column",
    "_cycles_from_reversals",
    "_last_equal",
    "_zero_force_strain",
]


class Rows:
    """Maps positions in the data arrays back to data rows and file lines for messages."""

    def __init__(self, lines: IntArray | None, column_names: dict[str, str]) -> None:
        self.lines = lines
        self.names = column_names

    def where(self, quantity: str, i: int) -> str:
        if quantity == "strain" and "strain" not in self.names and "extension" in self.names:
            quantity = "extension"
        col = self.names.get(quantity, quantity)
        if self.lines is None:
            return f"'{col}' at index {i}"
        return f"column '{col}', data row {i + 1} (file line {int(self.lines[i])})"


def _cycles_from_column(eps: FloatArray, cyc: FloatArray) -> list[tuple[int, IntArray]]:
    out: list[tuple[int, IntArray]] = []
    seen: list[float] = []
    for value in cyc:
        if value not in seen:
            seen.append(float(value))
    for value in seen:
        idx = np.flatnonzero(cyc == value)
        out.append((round(value), idx))
    return out


def _cycles_from_reversals(eps: FloatArray, rev_tol: float) -> list[tuple[int, IntArray]]:
    """Split into cycles (loading ramp + following unloading ramp) at strain reversals."""
    span = float(np.max(eps) - np.min(eps))
    tol = rev_tol * span
    turns = [0]
    going_up = True
    ext_i = 0
    for i in range(1, len(eps)):
        if going_up:
            if eps[i] > eps[ext_i]:
                ext_i = i
            elif eps[i] < eps[ext_i] - tol:
                turns.append(_last_equal(eps, ext_i))
                going_up, ext_i = False, i
        else:
            if eps[i] < eps[ext_i]:
                ext_i = i
            elif eps[i] > eps[ext_i] + tol:
                turns.append(_last_equal(eps, ext_i))
                going_up, ext_i = True, i
    turns.append(len(eps) - 1)
    # turns alternate peak / valley; a cycle spans valley → peak → valley
    cycles: list[tuple[int, IntArray]] = []
    k = 0
    while k < len(turns) - 1:
        start = turns[k]
        stop = turns[k + 2] if k + 2 < len(turns) else turns[-1]
        cycles.append((len(cycles) + 1, np.arange(start, stop + 1)))
        k += 2
    return cycles


def _last_equal(eps: FloatArray, i: int) -> int:
    """Index of the first row of the plateau at ``eps[i]`` (so dwell rows stay in the ramp)."""
    j = i
    while j > 0 and eps[j - 1] == eps[i]:
        j -= 1
    return j


def _branch_rows(eps: FloatArray, idx: IntArray, branch: str) -> IntArray | None:
    """Rows of the loading (to the first peak row) or unloading (from the last peak row) branch."""
    e = eps[idx]
    peak = float(np.max(e))
    at_peak = np.flatnonzero(e == peak)
    if branch == "loading":  # from the last row at the valley to the first row at the peak
        head = e[: at_peak[0] + 1]
        start = int(np.flatnonzero(head == head.min())[-1])
        seg = idx[start: at_peak[0] + 1]
    else:  # from the last row at the peak to the first row at the valley
        tail = e[at_peak[-1]:]
        stop = int(np.flatnonzero(tail == tail.min())[0])
        seg = idx[at_peak[-1]: at_peak[-1] + stop + 1]
    if len(seg) < 2:
        return None
    return np.asarray(seg, dtype=np.int64)


def _check_strain_monotone(x: FloatArray, seg: IntArray, branch: str, rows: Rows) -> None:
    dx = np.diff(x)
    if np.any(dx <= 0.0):
        j = int(np.argmax(dx <= 0.0)) + 1
        word = "increasing" if branch == "loading" else "decreasing"
        raise InvalidInputError(
            f"Non-monotone strain on the {branch} branch: the strain must be strictly {word}, but at "
            f"{rows.where('strain', int(seg[j]))} it is {x[j]:g} next to {x[j - 1]:g} at "
            f"{rows.where('strain', int(seg[j - 1]))}."
        )


def _check_force_monotone(y: FloatArray, seg: IntArray, branch: str, rows: Rows) -> None:
    """Forces of the kept points (slack toe removed, first point set to zero) must not fall."""
    y = y.copy()
    y[0] = 0.0
    dy = np.diff(y)
    if np.any(dy < 0.0):
        j = int(np.argmax(dy < 0.0)) + 1
        what = "Force decreasing on the loading branch" if branch == "loading" else (
            "Force increasing while unloading")
        raise InvalidInputError(
            f"{what} at {rows.where('force', int(seg[j]))}: {y[j]:g} N against {y[j - 1]:g} N at the neighbouring "
            "lower strain "
            "(a curve must be monotone; smooth or decimate noisy data first)."
        )


def _zero_force_strain(
    x: FloatArray, y: FloatArray, tol: float | None, seg: IntArray, rows: Rows
) -> tuple[float, NDArray[np.bool_], bool]:
    """``(ε_r, kept points, whether a synthetic zero-force point is prepended)``."""
    peak = float(np.max(y))
    if peak <= 0.0:
        raise InvalidInputError(f"The branch has no positive force ({rows.where('force', int(seg[0]))} onwards).")
    thr = 0.002 * peak if tol is None else check_real(tol, "zero_force_tolerance", low=0.0)
    slack = np.flatnonzero(y <= thr)
    keep = np.ones(len(x), dtype=bool)
    if len(slack):
        last = int(slack[-1])  # the toe ends at the last slack row; noise inside it is dropped
        if np.any(y[:last] > 0.1 * peak):
            raise InvalidInputError(
                f"The force drops to zero inside the branch at {rows.where('force', int(seg[last]))} after "
                "reaching more than 10 % of its peak; the record is not a single ramp."
            )
        keep[:last] = False
        return float(x[last]), keep, False
    if y[1] <= y[0]:
        raise InvalidInputError(
            f"Cannot find the zero-force strain: the force does not rise between {rows.where('force', int(seg[0]))} "
            "and the next row."
        )
    x0 = float(x[0] - y[0] * (x[1] - x[0]) / (y[1] - y[0]))
    if x0 <= -0.5:
        raise InvalidInputError(
            f"The branch starts at a large force ({y[0]:g} N at {rows.where('force', int(seg[0]))}); its zero-force "
            f"strain extrapolates to {x0:g}. Record the test from zero force."
        )
    return x0, keep, True
