"""Tensile-test records → :class:`TensileCurve`: units, cycles, branches, residual strain, relaxation.

The CSV reader (:mod:`~supportfem.materials.csv_import`) and :meth:`TensileCurve.from_arrays`
both end here: :func:`branch_points` returns the re-gauged points of one branch, and the curve is
built from them.

What happens to a record, in order
----------------------------------
1. **Units.** Forces are converted to N (``force_unit``: N, cN, mN, daN, kN, gf, kgf, lbf),
   extensions to m (``extension_unit``: µm, mm, cm, m, in) and divided by ``gauge_length`` [m],
   or strains are read directly (``strain_unit``: ``"%"`` or ``"fraction"``). Dividing by the
   specimen width [m] gives ``N`` [N/m].
2. **Cycles.** With a ``cycle_column`` the rows are grouped by its value (cycles numbered as in
   the file). Without one, the record is split at strain reversals: a reversal is declared when
   the strain retreats from its running extreme by more than ``reversal_tolerance`` × the strain
   range (default 1 %), so jitter smaller than that never splits a ramp. Cycle *k* (1-based) is
   the *k*-th loading ramp plus the unloading ramp that follows it; ``cycle=None`` picks the
   last one.
3. **Branch.** Inside a cycle the loading branch runs from the last row at the valley strain
   to the first row at the peak strain, the unloading branch from the last row at the peak to
   the first row at the next valley (rows of a dwell at a reversal belong to neither). The
   unloading branch is reversed to increasing strain. Within a branch the strain
   must be strictly monotone and the force monotone (non-decreasing with strain); violations
   are reported with the column, the data row (1-based) and the file line.
4. **Zero-force strain and re-gauging (the residual-strain policy).** A branch of a cycled knit
   does not start at (0, 0): after the first cycle the specimen is slack until it has taken up
   its *permanent deformation* (ISO 20932-1, formerly "unrecovered elongation"), and the
   unloading branch reaches zero force at a residual strain ``ε_r > 0``. supportfem treats the
   conditioned fabric as what a worn garment is: a donned belt has been cycled (stretched over
   the body) and *its natural length is the conditioned one*. The zero-force strain ``ε_r``
   of the selected branch is found (the last row of the slack toe whose force is below
   ``zero_force_tolerance``, default 0.2 % of the branch's peak force; if the branch never
   goes slack, the two lowest points are extrapolated linearly to zero force) and the strain is
   **re-gauged** to the conditioned length ``L_r = L0 (1 + ε_r)``:

       ε' = (ε − ε_r) / (1 + ε_r),

   exactly, not by subtraction. Forces keep their original width. ``ε_r`` is kept as
   :attr:`TensileCurve.residual_strain`. Consequence for the user: the pattern given to the
   solver is the *conditioned* pattern; if the belt is cut from fresh fabric, multiply the cut
   length along that direction by ``1 + residual_strain`` (or compare with the first-cycle
   loading branch, which has ``ε_r = 0``).
5. **Relaxation.** Forces are multiplied by ``1 − relaxation`` (long-wear stress relaxation;
   bandage and garment studies report 10–25 % pressure loss over hours, e.g. a 23.5 % drop in
   resting pressure 4 h after application, Verzwyvelt et al., J. Wound Manag. 24(3), 2023).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._typing import FloatArray, IntArray
from .._validation import check_array, check_choice, check_int, check_positive, check_real, fail
from ..errors import InvalidInputError
from ._curve_points import MAX_STRAIN, Branch, Extrapolation

__all__ = ["FORCE_UNITS", "LENGTH_UNITS", "STRAIN_UNITS", "BranchPoints", "Rows", "branch_points"]


FORCE_UNITS = {"N": 1.0, "mN": 1e-3, "cN": 1e-2, "daN": 10.0, "kN": 1e3, "gf": 9.80665e-3, "kgf": 9.80665,
               "lbf": 4.4482216152605}
LENGTH_UNITS = {"um": 1e-6, "µm": 1e-6, "mm": 1e-3, "cm": 1e-2, "m": 1.0, "in": 0.0254}
STRAIN_UNITS = {"%": 1e-2, "fraction": 1.0}


@dataclass(frozen=True)
class BranchPoints:
    """One branch of a record, re-gauged: what a :class:`~supportfem.materials.curves.TensileCurve` is built from.

    ``strain`` (n,) [-] and ``force_per_width`` (n,) [N/m] start at (0, 0); ``transverse_strain``
    (n,) [-] or ``None``; ``residual_strain`` the zero-force strain removed by re-gauging;
    ``relaxation`` the force loss applied; ``cycle`` the 1-based cycle; ``branch``,
    ``extrapolation`` and ``name`` are passed to the curve.
    """

    strain: FloatArray
    force_per_width: FloatArray
    branch: Branch
    extrapolation: Extrapolation
    name: str
    residual_strain: float
    relaxation: float
    cycle: int
    transverse_strain: FloatArray | None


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


def branch_points(
    force: ArrayLike,
    *,
    specimen_width: float,
    strain: ArrayLike | None = None,
    extension: ArrayLike | None = None,
    gauge_length: float | None = None,
    force_unit: str = "N",
    extension_unit: str = "mm",
    strain_unit: str = "fraction",
    cycle_index: ArrayLike | None = None,
    cycle: int | None = None,
    branch: Branch = "unloading",
    relaxation: float = 0.0,
    extrapolation: Extrapolation = "linear",
    name: str = "",
    zero_force_tolerance: float | None = None,
    reversal_tolerance: float = 0.01,
    transverse_strain: ArrayLike | None = None,
    _rows: Rows | None = None,
) -> BranchPoints:
    """The re-gauged points of one branch of the raw record of a strip test (see the module docstring).

    :meth:`TensileCurve.from_arrays <supportfem.materials.curves.TensileCurve.from_arrays>` and
    :meth:`~supportfem.materials.curves.TensileCurve.from_csv` build the curve from them.

    Parameters
    ----------
    force
        (n,) measured force in ``force_unit``, in recording order.
    specimen_width
        Initial specimen width [m] (e.g. 0.05 for the 50 mm strip of ISO 20932-1).
    strain, extension
        (n,) strain in ``strain_unit`` (default ``"fraction"`` here, ``"%"`` in
        :func:`curve_from_csv`), *or* extension in ``extension_unit`` with ``gauge_length`` [m].
    cycle_index
        Optional (n,) cycle number of every row; without it cycles are split at reversals.
    cycle
        1-based cycle to use (a number of ``cycle_index`` when given); ``None`` = the last.
    branch
        ``"unloading"`` (default: a donned garment reaches its strain by retracting) or
        ``"loading"``.
    relaxation
        Force loss for long wear in [0, 1): forces × (1 − relaxation).
    extrapolation
        ``"linear"`` (warns) or ``"raise"``, passed to the curve.
    zero_force_tolerance
        Force [N] below which the specimen counts as slack; default 0.2 % of the branch peak.
    reversal_tolerance
        Fraction of the strain range a strain must retreat to count as a reversal.
    transverse_strain
        Optional (n,) width strain in ``strain_unit`` (negative = narrowing), kept on the curve
        for :meth:`TensileCurve.poisson_ratio`.
    """
    rows = _rows if _rows is not None else Rows(None, {})
    width = check_positive(specimen_width, "specimen_width")
    if width > 1.0:
        raise fail("specimen_width", "the specimen width in metres (e.g. 0.05 for 50 mm)", specimen_width)
    fu = check_choice(force_unit, "force_unit", tuple(FORCE_UNITS))
    branch = cast(Branch, check_choice(branch, "branch", ("loading", "unloading")))
    relax = check_real(relaxation, "relaxation", low=0.0, high=1.0, high_inclusive=False)
    check_choice(extrapolation, "extrapolation", ("linear", "raise"))
    rev_tol = check_real(reversal_tolerance, "reversal_tolerance", low=0.0, high=0.5, low_inclusive=False)
    f = _finite(check_array(force, "force", ndim=1, finite=False), "force", rows) * FORCE_UNITS[fu]
    eps = _strain(strain, extension, gauge_length, extension_unit, strain_unit, len(f), rows)
    trans = None
    if transverse_strain is not None:
        su = check_choice(strain_unit, "strain_unit", tuple(STRAIN_UNITS))
        tr_raw = check_array(transverse_strain, "transverse_strain", shape=(len(f),), finite=False)
        trans = _finite(tr_raw, "transverse", rows) * STRAIN_UNITS[su]
    if len(f) < 3:
        raise fail("force", "at least 3 data points", f"{len(f)} points")

    if cycle_index is not None:
        cyc = check_array(cycle_index, "cycle_index", shape=(len(f),), finite=False)
        cyc = _finite(cyc, "cycle", rows)
        cycles = _cycles_from_column(eps, cyc)
    else:
        cycles = _cycles_from_reversals(eps, rev_tol)
    labels = [c[0] for c in cycles]
    if cycle is None:
        chosen = cycles[-1]
    else:
        k = check_int(cycle, "cycle", low=1)
        found = [c for c in cycles if c[0] == k]
        if not found:
            raise fail("cycle", f"one of the cycles in the record {labels}", cycle)
        chosen = found[0]
    label, idx = chosen
    seg = _branch_rows(eps, idx, branch)
    if seg is None:
        have = [c[0] for c in cycles if _branch_rows(eps, c[1], branch) is not None]
        hint = f"cycles with a {branch} branch: {have}" if have else f"the record has no {branch} branch at all"
        raise InvalidInputError(
            f"The {branch} branch is not present in cycle {label} of the record ({len(cycles)} cycle(s) found; "
            f"{hint}). Choose another 'cycle' or branch='{'loading' if branch == 'unloading' else 'unloading'}'."
        )
    if branch == "unloading":
        seg = seg[::-1]
    x, y = eps[seg], f[seg]
    _check_strain_monotone(x, seg, branch, rows)
    x0, keep, shifted_first = _zero_force_strain(x, y, zero_force_tolerance, seg, rows)
    _check_force_monotone(y[keep], seg[keep], branch, rows)
    xs = np.concatenate([[x0], x[keep]]) if shifted_first else x[keep]
    ys = np.concatenate([[0.0], y[keep]]) if shifted_first else y[keep]
    ys[0] = 0.0
    e_new = (xs - x0) / (1.0 + x0)
    e_new[0] = 0.0
    n = ys / width * (1.0 - relax)
    if len(e_new) < 3:
        raise InvalidInputError(
            f"The {branch} branch of cycle {label} has only {len(e_new)} usable point(s) after removing the slack "
            "toe; a curve needs at least 3."
        )
    tr_sel = None
    if trans is not None:
        t_seg = trans[seg]
        tk = t_seg[keep]
        tr_sel = np.concatenate([[0.0], tk]) if shifted_first else tk.copy()
        tr_sel[0] = 0.0
    return BranchPoints(
        strain=e_new, force_per_width=n, branch=branch, extrapolation=extrapolation, name=name,
        residual_strain=float(x0), relaxation=relax, cycle=int(label), transverse_strain=tr_sel,
    )


def _finite(a: FloatArray, quantity: str, rows: Rows) -> FloatArray:
    bad = ~np.isfinite(a)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise InvalidInputError(f"Not a number (NaN or empty) in {rows.where(quantity, i)}.")
    return np.asarray(a, dtype=float)


def _strain(
    strain: ArrayLike | None,
    extension: ArrayLike | None,
    gauge_length: float | None,
    extension_unit: str,
    strain_unit: str,
    n: int,
    rows: Rows,
) -> FloatArray:
    if (strain is None) == (extension is None):
        raise fail("strain", "given, or else 'extension' with 'gauge_length' (exactly one of the two)",
                   "both" if strain is not None else "neither")
    if strain is not None:
        su = check_choice(strain_unit, "strain_unit", tuple(STRAIN_UNITS))
        s = check_array(strain, "strain", shape=(n,), finite=False)
        eps = _finite(s, "strain", rows) * STRAIN_UNITS[su]
        hint = ("They look like percentages: pass strain_unit='%'." if su == "fraction" and
                float(np.max(eps)) <= 100.0 * MAX_STRAIN else "Check the strain column and 'strain_unit'.")
        return _plausible(eps, "strain", f"strain_unit={su!r}", hint, rows)
    eu = check_choice(extension_unit, "extension_unit", tuple(LENGTH_UNITS))
    if gauge_length is None:
        raise fail("gauge_length", "the initial gauge length [m] when strains come from extensions", None)
    g = check_positive(gauge_length, "gauge_length")
    assert extension is not None
    ext = check_array(extension, "extension", shape=(n,), finite=False)
    eps = _finite(ext, "extension", rows) * LENGTH_UNITS[eu] / g
    return _plausible(eps, "extension", f"extension_unit={eu!r} and gauge_length={g:g} m",
                      "Check 'extension_unit' and that 'gauge_length' is in metres.", rows)


def _plausible(eps: FloatArray, quantity: str, units: str, hint: str, rows: Rows) -> FloatArray:
    """``eps`` if no strain exceeds :data:`~supportfem.materials.curves.MAX_STRAIN`, else the error with a hint."""
    if len(eps) and float(np.max(eps)) > MAX_STRAIN:
        i = int(np.argmax(eps))
        raise InvalidInputError(
            f"The '{quantity}' parameter must give engineering strains of at most {MAX_STRAIN:g} "
            f"({100 * MAX_STRAIN:.0f} %). Got a strain of {float(eps[i]):g} with {units} at {rows.where(quantity, i)} "
            f"instead. {hint}"
        )
    return eps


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
