"""The limits a tensile curve's points must respect, and the check that enforces them."""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._typing import FloatArray
from .._validation import fail
from ..errors import InvalidInputError

__all__ = ["MAX_FORCE_PER_WIDTH", "MAX_STRAIN", "MIN_STRAIN_STEP", "Branch", "Extrapolation", "validate_points"]

#: Which branch of a cycled tensile test a curve is taken from
Branch = Literal["loading", "unloading"]

#: What a curve does beyond its last measured strain: continue with its end slope, or raise
Extrapolation = Literal["linear", "raise"]

#: Largest engineering strain [-] a tensile curve may reach (500 %). Elastic knits break at
#: roughly 100–400 % elongation, so a curve beyond it is almost surely in percent (0…50 for
#: 0…50 %); it is refused with that hint instead of being read as a strain of 50.
MAX_STRAIN = 5.0

#: Smallest strain step between data points, relative to the largest strain: testers resolve
#: ~1e-5 strain, and points far closer than this make the interpolant's slopes overflow.
MIN_STRAIN_STEP = 1e-9

#: Largest force per width [N/m] a curve may reach: a steel sheet 1 m thick at yield carries
#: ~1e9 N/m, belt knits ~1e2–1e4 N/m; far larger numbers are a unit mistake (and overflow the
#: interpolant's slopes).
MAX_FORCE_PER_WIDTH = 1e9


def validate_points(eps: FloatArray, force: FloatArray, branch: str) -> None:
    """Refuse curve points (strain (n,) [-], force per width (n,) [N/m]) that are no tensile curve."""
    if len(eps) < 3:
        raise fail("strain", "at least 3 data points", f"{len(eps)} points")
    if len(force) != len(eps):
        raise fail("force_per_width", f"an array of the same length as 'strain' ({len(eps)})", f"length {len(force)}")
    if abs(eps[0]) > 1e-12 or abs(force[0]) > 1e-12 * max(1.0, float(np.max(np.abs(force)))):
        raise fail("strain", "a curve starting at (0, 0)", f"first point ({eps[0]:g}, {force[0]:g})")
    if eps[-1] > MAX_STRAIN:
        expected = f"engineering strains as fractions, at most {MAX_STRAIN:g} ({100 * MAX_STRAIN:.0f} %)"
        raise InvalidInputError(
            f"{fail('strain', expected, f'strains up to {eps[-1]:g}')}"
            " They look like percentages: divide them by 100, or read the record with "
            "TensileCurve.from_arrays(..., strain_unit='%')."
        )
    steps = np.diff(eps)
    if np.any(steps <= 0.0):
        row = int(np.argmax(steps <= 0.0)) + 1
        raise fail("strain", "strictly increasing", f"strain[{row}] = {eps[row]:g} after {eps[row - 1]:g}")
    if np.any(steps < MIN_STRAIN_STEP * eps[-1]):
        row = int(np.argmax(steps < MIN_STRAIN_STEP * eps[-1])) + 1
        raise fail("strain", f"points at least {MIN_STRAIN_STEP:g} x the largest strain apart (closer ones are "
                   "duplicates: drop them)", f"strain[{row}] = {eps[row]:.17g} after {eps[row - 1]:.17g}")
    if np.any(force < 0.0):
        row = int(np.argmax(force < 0.0))
        raise fail("force_per_width", "non-negative", f"force_per_width[{row}] = {force[row]:g}")
    dforce = np.diff(force)
    if np.any(dforce < 0.0):
        row = int(np.argmax(dforce < 0.0)) + 1
        raise fail(
            "force_per_width",
            f"non-decreasing with strain on the {branch} branch",
            f"force_per_width[{row}] = {force[row]:g} after {force[row - 1]:g}",
        )
    if force[-1] <= 0.0:
        raise fail("force_per_width", "a curve with a positive force", "all zeros")
    if force[-1] > MAX_FORCE_PER_WIDTH:
        raise fail("force_per_width", f"forces per width in N/m of at most {MAX_FORCE_PER_WIDTH:g} (belt knits carry "
                   "1e2-1e4 N/m; check the force unit and the specimen width)", f"a largest force of {force[-1]:g}")
