"""Belt designs: a pattern, a fabric, a graded elastic field and a pre-stretch; the four reference schemes.

A :class:`BeltDesign` is what a study wears on a body. Its elastic field ``α(u, v)`` (a
dimensionless level multiplying the fabric's membrane energy, see
:class:`supportfem.materials.elastic_field.ElasticField`) is what distinguishes the four
reference schemes of :func:`reference_schemes`:

==================== ===========================================================================
``"uniform"``        one level everywhere (:func:`uniform_scheme`)
``"front_enhanced"`` a stiffer front support panel, the rest uniform (:func:`front_enhanced_scheme`)
``"three_zone"``     piecewise-constant front / sides / lumbar with sharp boundaries
                     (:func:`three_zone_scheme`)
``"gradient"``       a smooth cubic B-spline field over a control grid, within the manufacturability
                     limits (:func:`gradient_scheme`)
==================== ===========================================================================

**Fair comparison.** Every scheme is normalised to the same area-weighted mean level
``ᾱ = (1/A) ∫ α dA`` over the pattern (default 1), so the schemes differ in how the elastic
"amount" is distributed, not in how much of it there is. The closure zone of a hook-and-loop
belt multiplies every scheme alike and is left out of the mean.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from .._validation import check_array, check_int, check_positive, check_real, fail
from ..materials.default_contact import body_tissue
from ..materials.elastic_field import ElasticField
from ..materials.fabric import Fabric
from ..materials.tissue import SoftTissueContact
from .mesh import PatternMesh
from .pattern import BeltPattern, Placement

__all__ = [
    "SCHEME_NAMES",
    "BeltDesign",
    "ManufacturingLimits",
    "area_mean",
    "control_nodes",
    "field_width",
    "front_enhanced_scheme",
    "gradient_scheme",
    "hand_gradient_levels",
    "manufacturing_complexity",
    "reference_schemes",
    "three_zone_scheme",
    "uniform_scheme",
]


SCHEME_NAMES: tuple[str, ...] = ("uniform", "front_enhanced", "three_zone", "gradient")


# ---------------------------------------------------------------------------------------------- limits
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


# ---------------------------------------------------------------------------------------------- design
def area_mean(pattern: BeltPattern, elastic_field: Any) -> float:
    """Area-weighted mean ``(1/A) ∫ α dA`` of a field over the pattern (dimensionless).

    Tensor Gauss quadrature (:meth:`BeltPattern.integrate`) split at the pattern's breakpoints,
    which include the zone boundaries where the sharp schemes jump, so it is exact for them.
    """
    return pattern.integrate(lambda p: np.asarray(elastic_field.evaluate(p), dtype=float),
                             pieces=128) / pattern.area()


class _ClosureScaled:
    """``evaluate(uv)`` of a design's field times the closure stiffness inside the closure zone."""

    def __init__(self, pattern: BeltPattern, base: Any) -> None:
        self.pattern = pattern
        self.base = base

    def evaluate(self, uv: FloatArray) -> FloatArray:
        pts = np.asarray(uv, dtype=float)
        level = np.asarray(self.base.evaluate(pts), dtype=float)
        if self.pattern.has_closure_zone:
            closure = self.pattern.zone_names.index("closure")
            inside = self.pattern.zone_ids(pts[:, 0]) == closure
            level = np.where(inside, level * self.pattern.closure_stiffness, level)
        return level


@dataclass(frozen=True)
class BeltDesign:
    """A belt ready to wear: pattern + fabric + elastic field + pre-stretch (+ placement).

    Attributes
    ----------
    pattern
        The flat pattern; its loop length is meant to be ``girth / (1 + prestretch)`` of the body
        it is worn on (:meth:`BeltPattern.for_body`).
    fabric
        The base fabric (level 1).
    elastic_field
        The designed level field ``α(u, v)`` on the pattern.
    prestretch
        Hoop pre-strain the closure sets (dimensionless, ≥ 0), the pattern was sized for.
    name
        Label (the scheme name for the reference schemes).
    placement
        Where the belt sits (:class:`Placement`).
    """

    pattern: BeltPattern
    fabric: Fabric
    elastic_field: ElasticField
    prestretch: float
    name: str = "design"
    placement: Placement = field(default_factory=Placement)

    def __post_init__(self) -> None:
        if not isinstance(self.pattern, BeltPattern):
            raise fail("pattern", "a BeltPattern", type(self.pattern).__name__)
        if not isinstance(self.fabric, Fabric):
            raise fail("fabric", "a Fabric", type(self.fabric).__name__)
        if not callable(getattr(self.elastic_field, "evaluate", None)):
            raise fail("elastic_field", "an ElasticField (with evaluate(uv))", type(self.elastic_field).__name__)
        object.__setattr__(self, "prestretch", check_real(self.prestretch, "prestretch", low=0.0, high=1.0))
        if not isinstance(self.name, str):
            raise fail("name", "a string", self.name)
        if not isinstance(self.placement, Placement):
            raise fail("placement", "a Placement", type(self.placement).__name__)

    def mesh(self, element_size: float) -> PatternMesh:
        """The pattern's triangulation (:meth:`BeltPattern.mesh`)."""
        return self.pattern.mesh(element_size)

    @property
    def solver_field(self) -> _ClosureScaled:
        """The level the solver applies: the designed field, times ``closure_stiffness`` in the closure zone."""
        return _ClosureScaled(self.pattern, self.elastic_field)

    def element_levels(self, pattern_mesh: PatternMesh) -> FloatArray:
        """(n_elements,) solver levels at the element centroids ``(u, v)`` of ``pattern_mesh``."""
        m = pattern_mesh.mesh
        centroids = m.p[:, m.t].mean(axis=1).T
        return self.solver_field.evaluate(centroids)

    def mean_level(self) -> float:
        """Area-weighted mean of the designed field over the pattern (closure factor excluded)."""
        return area_mean(self.pattern, self.elastic_field)

    def belt_height(self, landmarks: Any) -> float:
        """Height [m] of the pattern's ``v = 0`` line on a body (:meth:`Placement.belt_height`)."""
        return self.placement.belt_height(landmarks, self.pattern)

    def wear_kwargs(self, landmarks: Any, *, tissue: SoftTissueContact | None = None) -> dict[str, Any]:
        """Keyword arguments for ``solve_wearing(design.pattern, design.fabric, body, **kwargs)``.

        The belt height from the landmarks, the elastic field, and the soft-tissue law as the contact
        law: ``tissue`` if given, else the body's own (``landmarks.tissue``, what
        :func:`~supportfem.solve_wearing` uses by default — a
        :class:`~supportfem.bodies.torso.PregnantTorso` has
        :class:`~supportfem.materials.tissue.SoftTissueContact` with its documented parameters),
        else, for a body that does not say what it is made of, that same default law (a belt is worn
        on a person). Its shear stiffness becomes the friction's stick stiffness.
        """
        if tissue is not None and not isinstance(tissue, SoftTissueContact):
            raise fail("tissue", "a SoftTissueContact", type(tissue).__name__)
        law = tissue if tissue is not None else body_tissue(landmarks)
        if law is None:
            law = SoftTissueContact()
        return {"height": self.belt_height(landmarks), "elastic_field": self.solver_field, "contact": law}


# ---------------------------------------------------------------------------------------------- schemes
def _check_inputs(fabric: Fabric, pattern: BeltPattern, prestretch: float) -> float:
    if not isinstance(fabric, Fabric):
        raise fail("fabric", "a Fabric", type(fabric).__name__)
    if not isinstance(pattern, BeltPattern):
        raise fail("pattern", "a BeltPattern", type(pattern).__name__)
    return check_real(prestretch, "prestretch", low=0.0, high=1.0)


def _limits(limits: ManufacturingLimits | None) -> ManufacturingLimits:
    if limits is None:
        return ManufacturingLimits()
    if not isinstance(limits, ManufacturingLimits):
        raise fail("limits", "a ManufacturingLimits", type(limits).__name__)
    return limits


def _zone_field(pattern: BeltPattern, lumbar: float, side: float, front: float) -> ElasticField:
    """Piecewise-constant field with sharp steps at the pattern's section boundaries."""
    breaks = pattern.zone_boundaries  # lumbar|side, side|front, front|side, side|lumbar
    return ElasticField.zones(breaks, [lumbar, side, front, side, lumbar], length=pattern.loop_length,
                              periodic=True)


def _normalised_zone_levels(pattern: BeltPattern, relative: Mapping[str, float], mean_level: float) -> dict[str, float]:
    """Scale relative section levels so the area mean equals ``mean_level``."""
    areas = pattern.zone_areas()
    sections = ("lumbar", "side_waist", "front_support")
    # the closure strip lies inside the front panel or the lumbar section: count it there
    if "closure" in areas:
        host = "front_support" if pattern.closure_position == "front" else "lumbar"
        areas[host] += areas.pop("closure")
    raw = sum(relative[s] * areas[s] for s in sections) / pattern.area()
    return {s: relative[s] * mean_level / raw for s in sections}


def uniform_scheme(
    fabric: Fabric, pattern: BeltPattern, prestretch: float, *, mean_level: float = 1.0,
    limits: ManufacturingLimits | None = None, placement: Placement | None = None,
) -> BeltDesign:
    """One level ``mean_level`` everywhere: the plain belly band."""
    e = _check_inputs(fabric, pattern, prestretch)
    lim = _limits(limits)
    level = check_positive(mean_level, "mean_level")
    lim.check_levels([level], "mean_level")
    return BeltDesign(pattern, fabric, ElasticField.uniform(level), e, "uniform", placement or Placement())


def front_enhanced_scheme(
    fabric: Fabric, pattern: BeltPattern, prestretch: float, *, contrast: float = 1.5, mean_level: float = 1.0,
    limits: ManufacturingLimits | None = None, placement: Placement | None = None,
) -> BeltDesign:
    """A front support panel ``contrast`` times stiffer than the (uniform) sides and back.

    The common practice of a reinforced front panel: more lift under the bump at the price of
    sharp level steps at the panel edges. Levels are scaled to the area mean ``mean_level``.
    """
    e = _check_inputs(fabric, pattern, prestretch)
    lim = _limits(limits)
    k = check_positive(contrast, "contrast")
    lv = _normalised_zone_levels(pattern, {"lumbar": 1.0, "side_waist": 1.0, "front_support": k},
                                 check_positive(mean_level, "mean_level"))
    lim.check_levels(list(lv.values()), "contrast")
    f = _zone_field(pattern, lv["lumbar"], lv["side_waist"], lv["front_support"])
    return BeltDesign(pattern, fabric, f, e, "front_enhanced", placement or Placement())


def three_zone_scheme(
    fabric: Fabric, pattern: BeltPattern, prestretch: float, *,
    levels: tuple[float, float, float] = (1.35, 0.8, 1.0), mean_level: float = 1.0,
    limits: ManufacturingLimits | None = None, placement: Placement | None = None,
) -> BeltDesign:
    """Piecewise-constant front / sides / lumbar levels with sharp boundaries.

    ``levels`` = relative (front, side, lumbar) levels, scaled to the area mean ``mean_level``.
    Defaults: a stiff front for lift, soft side-waist sections so the band does not dig in over
    the iliac crests and waist, a moderate lumbar section for back support.
    """
    e = _check_inputs(fabric, pattern, prestretch)
    lim = _limits(limits)
    rel = check_array(levels, "levels", shape=(3,))
    if np.any(rel <= 0.0):
        raise fail("levels", "three positive relative levels (front, side, lumbar)", levels)
    lv = _normalised_zone_levels(
        pattern, {"front_support": float(rel[0]), "side_waist": float(rel[1]), "lumbar": float(rel[2])},
        check_positive(mean_level, "mean_level"))
    lim.check_levels(list(lv.values()), "levels")
    f = _zone_field(pattern, lv["lumbar"], lv["side_waist"], lv["front_support"])
    return BeltDesign(pattern, fabric, f, e, "three_zone", placement or Placement())


def field_width(pattern: BeltPattern) -> float:
    """Width [m] of the v-range ``|v| ≤ width/2`` a B-spline field needs to cover the whole pattern."""
    u = np.linspace(0.0, pattern.loop_length, 1025)
    return float(2.0 * max(np.abs(pattern.lower_edge(u)).max(), np.abs(pattern.upper_edge(u)).max()))


def _bspline_field(pattern: BeltPattern, coeffs: ArrayLike) -> ElasticField:
    return ElasticField.bspline(coeffs, length=pattern.loop_length, width=field_width(pattern), degree=3,
                                periodic=True)


def control_nodes(pattern: BeltPattern, n_u: int, n_v: int) -> tuple[FloatArray, FloatArray]:
    """Positions ``(u_i, v_j)`` [m] of the gradient field's control values: (n_u,), (n_v,).

    ``u_i`` is the centre of the i-th periodic B-spline along the loop (its basis-weighted circular
    mean), ``v_j`` where the j-th B-spline across the band peaks (the bottom and top of the field's
    v-range for the first and last). Read from the field's own basis, so they follow its knot
    convention.
    """
    nu = check_int(n_u, "n_u", low=4)
    nv = check_int(n_v, "n_v", low=1)
    L, w = pattern.loop_length, field_width(pattern)
    probe = _bspline_field(pattern, np.ones((nu, nv)))
    uu = np.linspace(0.0, L, 8 * nu * 16, endpoint=False)
    bu = probe.basis(np.column_stack([uu, np.zeros_like(uu)])).reshape(len(uu), nu, nv)[:, :, 0]
    phase = np.exp(2j * np.pi * uu / L) @ bu
    u_nodes = np.mod(np.angle(phase) * L / (2.0 * np.pi), L)
    if nv == 1:
        return u_nodes, np.zeros(1)
    vv = np.linspace(-0.5 * w, 0.5 * w, 2001)
    bv = probe.basis(np.column_stack([np.zeros_like(vv), vv])).reshape(len(vv), nu, nv).sum(axis=1)
    return u_nodes, vv[np.argmax(bv, axis=0)]


def hand_gradient_levels(
    pattern: BeltPattern, *, n_u: int = 24, n_v: int = 3, front_gain: float = 0.45, side_relief: float = 0.25,
    lift_gain: float = 0.3,
) -> FloatArray:
    """The documented hand design of the gradient scheme, (n_u, n_v) control levels before normalisation.

    Control value ``(i, j)`` sits at :func:`control_nodes` ``(u_i, v_j)``; ``t_j = (v_j + w/2)/w`` is
    its height fraction in the field's v-range ``w`` (0 at the bottom of the front panel, 1 at the
    top of the pattern). With ``g = (1 − cos(2π u/L))/2`` (0 at the back, 1 at the front) and
    ``s = sin²(2π u/L)`` (1 at the sides):

    ``α = 1 + front_gain·g² − side_relief·s + lift_gain·g²·(1/2 − t)``

    Intent: the front is stiffer than average (``front_gain``) and most of all low under the bump
    (``lift_gain``: the lower rows carry the lift, the upper rows are softer so the band does not
    press the top of the bump); the level falls off smoothly through the side-waist sections
    (``side_relief``) to spread the hoop pressure and avoid the sharp pressure steps of zoned
    belts; the lumbar section keeps the base level. Nothing here is fitted to published results.
    """
    fg = check_real(front_gain, "front_gain")
    sr = check_real(side_relief, "side_relief")
    lg = check_real(lift_gain, "lift_gain")
    u, v = control_nodes(pattern, n_u, n_v)
    w = field_width(pattern)
    theta = 2.0 * np.pi * u / pattern.loop_length
    g = 0.5 * (1.0 - np.cos(theta))
    s = np.sin(theta) ** 2
    t = (v + 0.5 * w) / w
    alpha = 1.0 + fg * g[:, None] ** 2 - sr * s[:, None] + lg * g[:, None] ** 2 * (0.5 - t[None, :])
    return np.asarray(alpha if n_v > 1 else alpha[:, 0], dtype=float)


def gradient_scheme(
    fabric: Fabric, pattern: BeltPattern, prestretch: float, *, control_levels: ArrayLike | None = None,
    mean_level: float = 1.0, normalise: bool = True, limits: ManufacturingLimits | None = None,
    placement: Placement | None = None,
) -> BeltDesign:
    """A smooth graded field: a periodic cubic B-spline over a control grid, within the limits.

    Parameters
    ----------
    control_levels
        (n_u,) or (n_u, n_v) control levels (u periodic along the loop, v from the bottom to the
        top of the field's v-range :func:`field_width`); default :func:`hand_gradient_levels`.
    mean_level
        Target area mean. With ``normalise`` the control levels are *shifted* (not scaled) to it:
        the B-splines are a partition of unity, so a shift moves the field by the same constant
        and leaves the steps between neighbours, which the manufacturability limit bounds, unchanged.
    limits
        Manufacturing limits; the (shifted) control levels must satisfy ``α_min ≤ α ≤ α_max`` and
        ``|α_{i+1} − α_i| ≤ δ`` (else :class:`~supportfem.errors.InvalidInputError`). The field stays
        within the range of its control levels, so it satisfies the bounds too.
    """
    e = _check_inputs(fabric, pattern, prestretch)
    lim = _limits(limits)
    if control_levels is None:
        coeffs = hand_gradient_levels(pattern)
    else:
        coeffs = check_array(control_levels, "control_levels")
        if coeffs.ndim not in (1, 2) or coeffs.shape[0] < 4:
            raise fail("control_levels", "an (n_u,) or (n_u, n_v) array with n_u ≥ 4", f"shape {coeffs.shape}")
    if normalise:
        target = check_positive(mean_level, "mean_level")
        coeffs = coeffs + (target - _coefficient_mean(pattern, coeffs))
    lim.check_levels(coeffs, "control_levels")
    f = _bspline_field(pattern, coeffs)
    lim.check_steps(f, "control_levels")
    return BeltDesign(pattern, fabric, f, e, "gradient", placement or Placement())


def _coefficient_mean(pattern: BeltPattern, coeffs: FloatArray) -> float:
    """Area mean of the B-spline field with these coefficients, by linearity (no positivity check)."""
    probe = _bspline_field(pattern, np.ones_like(coeffs))
    weights = pattern.integrate(lambda p: probe.basis(p) @ coeffs.ravel(), pieces=128)
    return weights / pattern.area()


def reference_schemes(
    fabric: Fabric, pattern: BeltPattern, prestretch: float, *, mean_level: float = 1.0,
    limits: ManufacturingLimits | None = None, placement: Placement | None = None,
) -> dict[str, BeltDesign]:
    """The four reference designs, keyed by :data:`SCHEME_NAMES`, all at the same mean level."""
    kw: dict[str, Any] = {"mean_level": mean_level, "limits": limits, "placement": placement}
    return {
        "uniform": uniform_scheme(fabric, pattern, prestretch, **kw),
        "front_enhanced": front_enhanced_scheme(fabric, pattern, prestretch, **kw),
        "three_zone": three_zone_scheme(fabric, pattern, prestretch, **kw),
        "gradient": gradient_scheme(fabric, pattern, prestretch, **kw),
    }


# ---------------------------------------------------------------------------------------------- complexity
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
