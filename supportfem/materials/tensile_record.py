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
from numpy.typing import ArrayLike

from .._typing import FloatArray
from .._validation import check_array, check_choice, check_int, check_positive, check_real, fail
from ..errors import InvalidInputError
from ._curve_points import MAX_STRAIN, Branch, Extrapolation
from ._record_segments import (
    Rows,
    _branch_rows,
    _check_force_monotone,
    _check_strain_monotone,
    _cycles_from_column,
    _cycles_from_reversals,
    _zero_force_strain,
)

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
