"""The reference schemes of a belt: how the elastic level is distributed over the pattern.

The elastic field ``α(u, v)`` of a :class:`~supportfem.design.belt_design.BeltDesign` is what
distinguishes the four reference schemes of :func:`reference_schemes`:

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
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from .._validation import check_array, check_int, check_positive, check_real, fail
from ..materials.elastic_field import ElasticField
from ..materials.fabric import Fabric
from .belt_design import BeltDesign
from .limits import ManufacturingLimits, _limits
from .pattern import BeltPattern
from .placement import Placement

__all__ = [
    "SCHEME_NAMES",
    "control_nodes",
    "field_width",
    "front_enhanced_scheme",
    "gradient_scheme",
    "hand_gradient_levels",
    "reference_schemes",
    "three_zone_scheme",
    "uniform_scheme",
]

SCHEME_NAMES: tuple[str, ...] = ("uniform", "front_enhanced", "three_zone", "gradient")


def _check_inputs(fabric: Fabric, pattern: BeltPattern, prestretch: float) -> float:
    if not isinstance(fabric, Fabric):
        raise fail("fabric", "a Fabric", type(fabric).__name__)
    if not isinstance(pattern, BeltPattern):
        raise fail("pattern", "a BeltPattern", type(pattern).__name__)
    return check_real(prestretch, "prestretch", low=0.0, high=1.0)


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
