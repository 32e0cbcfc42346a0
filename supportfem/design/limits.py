"""Manufacturing limits of a graded belt and the complexity of a design (the ``R`` of the design score)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from .._validation import check_int, check_positive, check_real, fail
from ..materials.elastic_field import ElasticField
from .belt_design import BeltDesign
from .pattern import BeltPattern

__all__ = ["ManufacturingLimits", "manufacturing_complexity"]


@dataclass(frozen=True)
class ManufacturingLimits:
    """What a graded knit can be made with.

    Parameters
    ----------
    alpha_min, alpha_max
        Bounds of the elastic level (dimensionless; 1 = the base fabric). Defaults 0.5 and 2.0:
        a knit between half and twice the base stiffness (2 = a double layer).
    delta
        Largest level step between neighbouring control nodes of a gradient field
        ``|α_{i+1} − α_i| ≤ δ`` (default 0.2; with the gradient scheme's 24 nodes around an 85 cm
        loop, at most 0.2 per 3.5 cm). The defaults are modelling choices, not measured machine limits.
    """

    alpha_min: float = 0.5
    alpha_max: float = 2.0
    delta: float = 0.2

    def __post_init__(self) -> None:
        lo = check_positive(self.alpha_min, "alpha_min")
        hi = check_real(self.alpha_max, "alpha_max", low=lo, low_inclusive=False)
        object.__setattr__(self, "alpha_min", lo)
        object.__setattr__(self, "alpha_max", hi)
        object.__setattr__(self, "delta", check_positive(self.delta, "delta"))

    def check_levels(self, levels: ArrayLike, name: str) -> None:
        """Raise unless every level is within ``[alpha_min, alpha_max]``."""
        a = np.asarray(levels, dtype=float)
        if a.size == 0 or not np.all(np.isfinite(a)):
            raise fail(name, "a non-empty array of finite levels", f"{a.size} levels" if a.size == 0 else "NaN or inf")
        if a.min() < self.alpha_min - 1e-12 or a.max() > self.alpha_max + 1e-12:
            raise fail(name, f"levels within the manufacturing bounds [{self.alpha_min:g}, {self.alpha_max:g}]",
                       f"levels in [{a.min():.4g}, {a.max():.4g}]")

    def check_steps(self, elastic_field: ElasticField, name: str) -> None:
        """Raise unless neighbouring control values differ by at most ``delta``
        (:meth:`ElasticField.max_jump`: along u, wrapping at the seam, and across v)."""
        step = float(elastic_field.max_jump())
        if step > self.delta + 1e-12:
            raise fail(name, f"a field whose neighbouring control levels differ by at most delta = {self.delta:g}",
                       f"a step of {step:.4g}")


def _limits(limits: ManufacturingLimits | None) -> ManufacturingLimits:
    if limits is None:
        return ManufacturingLimits()
    if not isinstance(limits, ManufacturingLimits):
        raise fail("limits", "a ManufacturingLimits", type(limits).__name__)
    return limits


def _row_samples(pattern: BeltPattern, u: FloatArray, t: float) -> FloatArray:
    return np.column_stack([u, pattern.lower_edge(u) + t * pattern.width_at(u)])


def _count_jumps(design: BeltDesign, t: float, n: int, tol: float) -> int:
    """Sharp steps around the loop on the row at height fraction ``t``: grid intervals whose level
    change survives 30 bisections (a smooth gradient's change shrinks with the interval)."""
    pat, f = design.pattern, design.elastic_field
    L = pat.loop_length
    u = np.linspace(0.0, L, n + 1)
    a = np.asarray(f.evaluate(_row_samples(pat, u, t)), dtype=float)
    lo, hi = u[:-1].copy(), u[1:].copy()
    cand = np.abs(np.diff(a)) > tol
    lo, hi = lo[cand], hi[cand]
    for _ in range(30):
        if len(lo) == 0:
            break
        mid = 0.5 * (lo + hi)
        al = np.asarray(f.evaluate(_row_samples(pat, lo, t)), dtype=float)
        am = np.asarray(f.evaluate(_row_samples(pat, mid, t)), dtype=float)
        left = np.abs(am - al) >= 0.5 * np.abs(
            np.asarray(f.evaluate(_row_samples(pat, hi, t)), dtype=float) - al)
        lo, hi = np.where(left, lo, mid), np.where(left, mid, hi)
    if len(lo) == 0:
        return 0
    step = np.abs(np.asarray(f.evaluate(_row_samples(pat, hi, t)), dtype=float)
                  - np.asarray(f.evaluate(_row_samples(pat, lo, t)), dtype=float))
    return int(np.count_nonzero(step > 0.5 * tol))


def manufacturing_complexity(
    design: BeltDesign, *, variation_weight: float = 0.5, seam_weight: float = 0.5, seams_ref: int = 8,
    limits: ManufacturingLimits | None = None, n_samples: int = 1024,
) -> float:
    """Normalised manufacturing complexity ``R̃ ∈ [0, 1]`` of a design's elastic field.

    ``R̃ = w_var · min(1, TV / TV_ref) + w_seam · min(1, N_seam / N_ref)``, where

    * ``TV`` is the total variation of the level ``α`` around the loop (``Σ |α(u_{k+1}) − α(u_k)|``
      on ``n_samples`` points), averaged over three rows at 1/6, 1/2 and 5/6 of the band width,
      plus the mean total variation across the width (from lower to upper edge, 32 columns):
      how much the knitting machine has to change its setting; ``TV_ref = 2 (α_max − α_min)``,
      one swing from the lowest to the highest manufacturable level and back;
    * ``N_seam`` is the number of sharp level steps (> 1 % of the mean level) met going around
      the loop on the middle row: each needs a seam, a bonded joint or a change of fabric;
      ``N_ref`` = ``seams_ref`` (default 8, a belt sewn of eight panels).

    The uniform band scores 0; a smooth gradient pays only its variation; zoned designs pay
    their steps twice, as variation and as seams. The closure zone is common to all designs and
    not counted.
    """
    if not isinstance(design, BeltDesign):
        raise fail("design", "a BeltDesign", type(design).__name__)
    wv = check_real(variation_weight, "variation_weight", low=0.0)
    ws = check_real(seam_weight, "seam_weight", low=0.0)
    if wv + ws <= 0.0 or abs(wv + ws - 1.0) > 1e-12:
        raise fail("seam_weight", "weights with variation_weight + seam_weight = 1", (wv, ws))
    nref = check_int(seams_ref, "seams_ref", low=1)
    n = check_int(n_samples, "n_samples", low=64)
    lim = _limits(limits)
    pat, f = design.pattern, design.elastic_field
    L = pat.loop_length
    u = np.linspace(0.0, L, n + 1)
    tv_u = np.mean([np.abs(np.diff(np.asarray(f.evaluate(_row_samples(pat, u, t)), dtype=float))).sum()
                    for t in (1 / 6, 1 / 2, 5 / 6)])
    uc = (np.arange(32) + 0.5) * L / 32
    tv_v = 0.0
    for ui in uc:
        col = np.column_stack([np.full(65, ui), pat.lower_edge(ui) + np.linspace(0.0, 1.0, 65) * pat.width_at(ui)])
        tv_v += float(np.abs(np.diff(np.asarray(f.evaluate(col), dtype=float))).sum()) / len(uc)
    tv = float(tv_u) + tv_v
    tol = 0.01 * abs(design.mean_level())
    seams = _count_jumps(design, 0.5, n, tol)
    tv_ref = 2.0 * (lim.alpha_max - lim.alpha_min)
    return float(wv * min(1.0, tv / tv_ref) + ws * min(1.0, seams / nref))
