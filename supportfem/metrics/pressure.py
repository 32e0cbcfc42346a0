"""Pressure statistics over the contact area: peak, percentile, mean, fluctuation, gradient.

All core functions take explicit arrays in SI units and return SI values (Pa, m², Pa/m);
:func:`pressure_summary` reads a :class:`~supportfem.solver.result.WearingResult` and reports
in kPa. Area weighting uses the nodal (lumped) areas ``a_i`` [m²]: a nodal pressure ``p_i``
stands for the pressure on the patch of area ``a_i`` around node ``i``, so every mean below
is a discrete surface integral ``∫ f dA ≈ Σ_i f_i a_i`` divided by ``A = Σ_i a_i``.

Conventions for an empty contact set (no node in ``mask`` or ``A = 0``): contact area, mean,
peak, percentile, fluctuation, dispersion and gradient are all ``0.0``; nothing returns NaN.

References
----------
The fluctuation (area-weighted RMS deviation) and the dispersion coefficient Π / p̄ are the
coefficient-of-variation measures of pressure uniformity used for garment pressure maps; the
mean-gradient measure integrates the surface gradient of the P1 interpolant (any FE text,
e.g. Dziuk & Elliott, "Finite element methods for surface PDEs", Acta Numerica 22, 2013).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from .._validation import check_real
from ..solver.result import WearingResult
from ._surface import as_mask, as_nodal, as_positions, as_triangles, triangle_areas, triangle_gradients

__all__ = [
    "contact_area",
    "mean_pressure",
    "mean_pressure_gradient",
    "peak_pressure",
    "pressure_dispersion",
    "pressure_fluctuation",
    "pressure_quantile",
    "pressure_statistics",
    "pressure_summary",
]


MMHG = 133.322387415
"""One millimetre of mercury [Pa]."""


def _weighted(
    pressure: ArrayLike, areas: ArrayLike, mask: ArrayLike | None
) -> tuple[FloatArray, FloatArray]:
    """Validated ``(p, a)`` restricted to ``mask``."""
    p = as_nodal(pressure, "pressure", None)
    a = as_nodal(areas, "areas", p.shape[0], nonnegative=True)
    m = as_mask(mask, "mask", p.shape[0])
    return p[m], a[m]


def contact_area(areas: ArrayLike, *, mask: ArrayLike | None = None) -> float:
    """Contact area ``A = Σ_{i ∈ mask} a_i`` [m²].

    Parameters
    ----------
    areas
        (n,) nodal areas of the worn belt [m²].
    mask
        (n,) boolean contact mask; ``None`` takes every node.
    """
    a = as_nodal(areas, "areas", None, nonnegative=True)
    return float(a[as_mask(mask, "mask", a.shape[0])].sum())


def mean_pressure(pressure: ArrayLike, areas: ArrayLike, *, mask: ArrayLike | None = None) -> float:
    """Area-weighted mean pressure ``p̄ = Σ p_i a_i / Σ a_i`` over ``mask`` [Pa].

    ``p̄ A`` is the total normal contact force. Parameters: ``pressure`` (n,) [Pa], ``areas``
    (n,) [m²], ``mask`` (n,) bool (``None``: every node). ``0.0`` when the area is zero.
    """
    p, a = _weighted(pressure, areas, mask)
    total = float(a.sum())
    return float(np.dot(p, a) / total) if total > 0.0 else 0.0


def peak_pressure(pressure: ArrayLike, *, mask: ArrayLike | None = None) -> float:
    """Peak pressure ``max_{i ∈ mask} p_i`` [Pa]; ``0.0`` for an empty mask.

    A nodal maximum, hence mesh dependent at stress concentrations (belt edges); see
    :func:`pressure_quantile` for the robust variant.
    """
    p = as_nodal(pressure, "pressure", None)
    sel = p[as_mask(mask, "mask", p.shape[0])]
    return float(sel.max()) if sel.size else 0.0


def pressure_quantile(
    pressure: ArrayLike, areas: ArrayLike, *, mask: ArrayLike | None = None, q: float = 0.99
) -> float:
    """Area-weighted ``q``-quantile of the pressure [Pa] (the robust peak for ``q = 0.99``).

    The smallest nodal pressure ``p*`` such that the area carrying ``p ≤ p*`` is at least
    ``q`` of the contact area: ``p* = min{p_k : Σ_{p_i ≤ p_k} a_i ≥ q A}`` (the inverse of the
    area-weighted empirical distribution; no interpolation, so the value is always a nodal
    pressure). Unlike the nodal maximum it ignores the worst 1 % of the area, which makes it
    insensitive to single-node spikes at free edges. ``0.0`` when the area is zero.

    Parameters
    ----------
    pressure, areas
        (n,) nodal pressures [Pa] and areas [m²].
    mask
        (n,) boolean contact mask; ``None`` takes every node.
    q
        Quantile in ``(0, 1]``; ``q = 1`` gives the peak over nodes of positive area.
    """
    qq = check_real(q, "q", low=0.0, high=1.0, low_inclusive=False)
    p, a = _weighted(pressure, areas, mask)
    keep = a > 0.0
    p, a = p[keep], a[keep]
    if not p.size:
        return 0.0
    order = np.argsort(p, kind="stable")
    cum = np.cumsum(a[order])
    # relative slack so that an exact tie cum == q A is not lost to rounding
    k = int(np.searchsorted(cum, qq * cum[-1] * (1.0 - 1e-12), side="left"))
    return float(p[order][min(k, p.size - 1)])


def pressure_fluctuation(pressure: ArrayLike, areas: ArrayLike, *, mask: ArrayLike | None = None) -> float:
    """Pressure fluctuation ``Π = sqrt(Σ a_i (p_i − p̄)² / A)`` over ``mask`` [Pa].

    The area-weighted standard deviation of the contact pressure (``p̄`` the area-weighted
    mean, ``A`` the contact area). ``0.0`` for uniform pressure and for zero area.
    """
    p, a = _weighted(pressure, areas, mask)
    total = float(a.sum())
    if total <= 0.0:
        return 0.0
    mean = float(np.dot(p, a) / total)
    return math.sqrt(max(float(np.dot(a, (p - mean) ** 2)) / total, 0.0))


def pressure_dispersion(pressure: ArrayLike, areas: ArrayLike, *, mask: ArrayLike | None = None) -> float:
    """Pressure dispersion coefficient ``Π / p̄`` (dimensionless; area-weighted coefficient of variation).

    Defined as ``0.0`` when ``p̄ = 0`` (no contact, or no load).
    """
    mean = mean_pressure(pressure, areas, mask=mask)
    if mean == 0.0:
        return 0.0
    return pressure_fluctuation(pressure, areas, mask=mask) / abs(mean)


def mean_pressure_gradient(
    positions: ArrayLike,
    triangles: ArrayLike,
    pressure: ArrayLike,
    *,
    mask: ArrayLike | None = None,
) -> float:
    """Mean surface pressure gradient ``G = (1/A_c) Σ_T |T| |∇_s p|_T`` [Pa/m].

    ``∇_s p`` is the surface gradient of the P1 interpolant of the nodal pressure on the worn
    (flat) triangles: constant per triangle and lying in its plane (see
    :func:`supportfem.metrics._surface.triangle_gradients`). The sum runs over the contact
    triangles — those whose three nodes are all in ``mask`` — and ``A_c = Σ_T |T|`` is their
    area, so for a linear field ``p = a + g·x`` on a flat patch ``G = |P g|`` exactly (``P`` the
    projector on the patch plane). ``0.0`` when no triangle is fully in contact.

    Parameters
    ----------
    positions
        (n, 3) worn node positions [m].
    triangles
        (m, 3) node indices.
    pressure
        (n,) nodal pressure [Pa].
    mask
        (n,) boolean contact mask; ``None`` takes every node.
    """
    x = as_positions(positions)
    n = x.shape[0]
    tri = as_triangles(triangles, n)
    p = as_nodal(pressure, "pressure", n)
    m = as_mask(mask, "mask", n)
    tri = tri[np.all(m[tri], axis=1)]
    if not tri.size:
        return 0.0
    areas = triangle_areas(x, tri)
    total = float(areas.sum())
    if total <= 0.0:
        return 0.0
    grad = np.linalg.norm(triangle_gradients(x, tri, p), axis=1)
    return float(np.dot(areas, grad) / total)


def pressure_statistics(
    positions: ArrayLike,
    triangles: ArrayLike,
    pressure: ArrayLike,
    areas: ArrayLike,
    *,
    mask: ArrayLike | None = None,
    q: float = 0.99,
) -> dict[str, float]:
    """All pressure metrics over ``mask`` in report units (kPa, m², kPa/m).

    Parameters are those of the individual functions: ``positions`` (n, 3) [m], ``triangles``
    (m, 3), ``pressure`` (n,) [Pa], ``areas`` (n,) [m²], ``mask`` (n,) bool contact mask, ``q``
    the quantile of the robust peak. Keys: ``contact_area_m2``, ``mean_pressure_kPa``,
    ``peak_pressure_kPa``, ``p99_pressure_kPa`` (the area-weighted ``q``-quantile, whatever
    ``q``), ``peak_pressure_mmHg``, ``pressure_fluctuation_kPa``, ``dispersion``,
    ``pressure_gradient_kPa_per_m``.
    """
    peak = peak_pressure(pressure, mask=mask)
    return {
        "contact_area_m2": contact_area(areas, mask=mask),
        "mean_pressure_kPa": 1e-3 * mean_pressure(pressure, areas, mask=mask),
        "peak_pressure_kPa": 1e-3 * peak,
        "p99_pressure_kPa": 1e-3 * pressure_quantile(pressure, areas, mask=mask, q=q),
        "peak_pressure_mmHg": peak / MMHG,
        "pressure_fluctuation_kPa": 1e-3 * pressure_fluctuation(pressure, areas, mask=mask),
        "dispersion": pressure_dispersion(pressure, areas, mask=mask),
        "pressure_gradient_kPa_per_m": 1e-3 * mean_pressure_gradient(positions, triangles, pressure, mask=mask),
    }


def pressure_summary(
    result: WearingResult, *, mask: ArrayLike | None = None, q: float = 0.99
) -> dict[str, float]:
    """:func:`pressure_statistics` of a solved state over its contact nodes.

    ``mask`` (n,) bool further restricts the statistics: it is intersected with
    ``result.in_contact`` (default: the contact nodes). Areas are ``result.current_area``.
    """
    contact = np.asarray(result.in_contact, dtype=bool)
    m = contact if mask is None else as_mask(mask, "mask", len(result.pressure)) & contact
    return pressure_statistics(result.positions, result.triangles, result.pressure, result.current_area, mask=m, q=q)
