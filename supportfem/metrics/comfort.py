"""Comfort index, design score, comfort bands, and the per-frame / per-zone metric reports.

Formulas (all inputs SI; see ``docs/metrics.md`` for the table of defaults and rationale):

* frame comfort ``C_t = β1 e^{−|F_sup − F_ref|/F_ref} + β2 e^{−G/G_ref} + β3 e^{−D/D_ref} + β4 e^{−V/V_ref}``
  with ``Σβ = 1``, ``D`` the mean slip and ``V`` the change of support force from the previous
  frame (``0`` for a single static state); ``0 < C_t ≤ 1``;
* sequence comfort ``C = mean_t C_t − ζ max_t max(0, p_t^max − p_lim)``;
* design score ``Q = λ1 Γ/Γ_ref − λ2 Π/Π_ref − λ3 Δ/Δ_ref − λ4 R/R_ref``: each term is
  normalised by a reference value so that it is ``1`` at the reference.

With no contact at all, ``F_sup = G = D = 0`` and the formula gives
``C_t = β1/e + β2 + β3 + β4 e^{−V/V_ref}``: the support term is what penalises a belt that
does not touch the body. The parameters of every formula are a :class:`ComfortParameters`
(:mod:`supportfem.metrics.comfort_parameters`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_array, check_positive, check_real, fail
from ..solver.result import WearingResult
from ._surface import as_mask, as_nodal, as_vectors, node_zone_weights
from .comfort_parameters import BANDS, ComfortParameters
from .comfort_parameters import DEFAULT as DEFAULT
from .pressure import pressure_statistics, pressure_summary
from .support import (
    UP,
    coordination_error,
    indentation_displacement,
    mean_slip,
    resolve_support_mask,
    result_support_force,
    support_force,
    support_force_from_nodal_forces,
)

__all__ = [
    "BANDS",
    "ComfortParameters",
    "band_area_fractions",
    "design_score",
    "frame_comfort",
    "frame_metrics",
    "pressure_comfort_band",
    "sequence_comfort",
    "sequence_metrics",
    "support_changes",
    "zone_metrics",
]



# -- formulas ------------------------------------------------------------------------------
def frame_comfort(
    support_force: float,
    pressure_gradient: float,
    slip: float,
    support_change: float = 0.0,
    *,
    params: ComfortParameters = DEFAULT,
) -> float:
    """Frame comfort ``C_t`` (dimensionless, in ``(0, 1]``; module docstring for the formula).

    Parameters
    ----------
    support_force
        ``F_sup`` [N].
    pressure_gradient
        ``G`` ≥ 0 [Pa/m].
    slip
        ``D`` ≥ 0 [m].
    support_change
        ``V`` ≥ 0 [N]; 0 for a single static state.
    """
    f = check_real(support_force, "support_force")
    g = check_real(pressure_gradient, "pressure_gradient", low=0.0)
    d = check_real(slip, "slip", low=0.0)
    v = check_real(support_change, "support_change", low=0.0)
    b1, b2, b3, b4 = params.weights
    f_ref = params.support_reference
    return (
        b1 * math.exp(-abs(f - f_ref) / f_ref)
        + b2 * math.exp(-g / params.gradient_reference)
        + b3 * math.exp(-d / params.slip_reference)
        + b4 * math.exp(-v / params.support_change_reference)
    )


def support_changes(support_forces: ArrayLike) -> NDArray[np.float64]:
    """(T,) change of support between frames ``V_t = |F_t − F_{t−1}|``, ``V_0 = 0`` [N]."""
    f = as_nodal(support_forces, "support_forces", None)
    out = np.zeros(f.shape[0])
    out[1:] = np.abs(np.diff(f))
    return out


def sequence_comfort(
    frame_comforts: ArrayLike, peak_pressures: ArrayLike, *, params: ComfortParameters = DEFAULT
) -> float:
    """Sequence comfort ``C = mean_t C_t − ζ max_t max(0, p_t^max − p_lim)``.

    ``frame_comforts`` (T,) the ``C_t``; ``peak_pressures`` (T,) ``p_t^max`` [Pa]; T ≥ 1.
    """
    c = np.asarray(check_array(frame_comforts, "frame_comforts", ndim=1, min_len=1), dtype=float)
    p = as_nodal(peak_pressures, "peak_pressures", c.shape[0])
    over = float(np.max(np.maximum(p - params.pressure_limit, 0.0)))
    return float(np.mean(c)) - params.overpressure_weight * over


def design_score(
    support_efficiency: float,
    pressure_fluctuation: float,
    coordination_error: float,
    complexity: float = 0.0,
    *,
    params: ComfortParameters = DEFAULT,
) -> float:
    """Design score ``Q = λ1 Γ/Γ_ref − λ2 Π/Π_ref − λ3 Δ/Δ_ref − λ4 R/R_ref`` (larger is better).

    Parameters
    ----------
    support_efficiency
        ``Γ = F_sup / W_b``.
    pressure_fluctuation
        ``Π`` ≥ 0 [Pa].
    coordination_error
        ``Δ`` ≥ 0 [m].
    complexity
        ``R`` ≥ 0, the manufacturing-complexity penalty (e.g. the roughness of the elastic field).
    """
    gam = check_real(support_efficiency, "support_efficiency")
    pi = check_real(pressure_fluctuation, "pressure_fluctuation", low=0.0)
    delta = check_real(coordination_error, "coordination_error", low=0.0)
    r = check_real(complexity, "complexity", low=0.0)
    l1, l2, l3, l4 = params.score_weights
    return (
        l1 * gam / params.efficiency_reference
        - l2 * pi / params.fluctuation_reference
        - l3 * delta / params.coordination_reference
        - l4 * r / params.complexity_reference
    )


def pressure_comfort_band(p_kpa: float, *, params: ComfortParameters = DEFAULT) -> str:
    """Comfort band of a pressure ``p_kpa`` [kPa] ≥ 0: one of :data:`BANDS`.

    ``"comfortable"`` for ``p ≤ 1.3``, ``"acceptable"`` for ``1.3 < p ≤ 3.3``, ``"critical"``
    for ``3.3 < p ≤ 4.7``, ``"discomfort"`` above (default thresholds, in kPa).
    """
    p = 1e3 * check_real(p_kpa, "p_kpa", low=0.0)
    if p <= params.comfortable_pressure:
        return BANDS[0]
    if p <= params.critical_pressure:
        return BANDS[1]
    if p <= params.discomfort_pressure:
        return BANDS[2]
    return BANDS[3]


def band_area_fractions(
    pressure: ArrayLike, areas: ArrayLike, *, mask: ArrayLike | None = None, params: ComfortParameters = DEFAULT
) -> dict[str, float]:
    """Fraction of the contact area in each comfort band (keys :data:`BANDS`; all 0 without contact).

    ``pressure`` (n,) [Pa], ``areas`` (n,) [m²], ``mask`` (n,) bool contact mask.
    """
    p = as_nodal(pressure, "pressure", None)
    a = as_nodal(areas, "areas", p.shape[0], nonnegative=True)
    m = as_mask(mask, "mask", p.shape[0])
    p, a = p[m], a[m]
    total = float(a.sum())
    edges = (params.comfortable_pressure, params.critical_pressure, params.discomfort_pressure)
    band = np.searchsorted(np.asarray(edges), p, side="left")  # p ≤ edge → lower band
    return {name: (float(a[band == k].sum()) / total if total > 0.0 else 0.0) for k, name in enumerate(BANDS)}


# -- reports on solved states --------------------------------------------------------------
def _coordination(
    result: WearingResult, contact: NDArray[np.bool_], u_belt: ArrayLike | None, u_body: ArrayLike | None
) -> tuple[float, float]:
    """(Δ [m], evaluated flag): Δ is 0 and the flag 0 when no belt displacement is given."""
    if u_belt is None:
        if u_body is not None:
            raise fail("displacement_belt", "given whenever displacement_body is", None)
        return 0.0, 0.0
    n = len(result.pressure)
    ub = as_vectors(u_belt, "displacement_belt", n)
    if u_body is None:
        us = indentation_displacement(result.normals, result.gap)
    else:
        us = as_vectors(u_body, "displacement_body", n)
    return coordination_error(ub, us, mask=contact), 1.0


def frame_metrics(
    result: WearingResult,
    *,
    support_mask: ArrayLike | str | None,
    lift_direction: ArrayLike = UP,
    body_load: float | None = None,
    displacement_belt: ArrayLike | None = None,
    displacement_body: ArrayLike | None = None,
    support_change: float = 0.0,
    complexity: float = 0.0,
    params: ComfortParameters = DEFAULT,
) -> dict[str, float]:
    """Every metric of one solved state as a flat dict (units in the keys).

    Parameters
    ----------
    result
        The solved state; statistics run over ``result.in_contact`` with ``current_area``.
    support_mask
        ``Ω_s``: (n,) boolean mask, a region name in ``result.info``, or ``None`` (all nodes).
    lift_direction
        (3,) lift direction ``d``, default ``+z``.
    body_load
        ``W_b`` [N]; default ``params.abdominal_load``.
    displacement_belt, displacement_body
        (n, 3) displacements since donning [m] (:func:`~supportfem.metrics.support.coordination_error`).
        Without ``displacement_belt`` the coordination error is reported as 0 with
        ``coordination_evaluated = 0``; without ``displacement_body`` the body surface moves by
        the tissue indentation only (a static body).
    support_change
        ``V`` [N] from the previous frame; 0 for a single static state.
    complexity
        ``R`` for the design score.

    Returns
    -------
    dict
        ``support_force_N``, ``support_force_total_N`` (normal + friction, from the nodal
        forces), ``body_load_N``, ``support_efficiency``, the keys of
        :func:`~supportfem.metrics.pressure.pressure_statistics`, ``area_fraction_<band>``,
        ``slip_mm``, ``coordination_error_mm``, ``coordination_evaluated``, ``support_change_N``,
        ``frame_comfort``, ``overpressure_kPa``, ``comfort_index`` (the sequence comfort of this
        single frame) and ``design_score``. No value is NaN, also without contact.
    """
    w_b = params.abdominal_load if body_load is None else check_positive(body_load, "body_load")
    omega = resolve_support_mask(result, support_mask)
    contact = np.asarray(result.in_contact, dtype=bool)
    f_sup = support_force(
        result.pressure, result.current_area, result.normals, mask=omega, lift_direction=lift_direction
    )
    f_tot = support_force_from_nodal_forces(
        result.contact_force, result.normals, mask=omega, lift_direction=lift_direction, component="total"
    )
    out: dict[str, float] = {
        "support_force_N": f_sup,
        "support_force_total_N": f_tot,
        "body_load_N": w_b,
        "support_efficiency": f_sup / w_b,
    }
    out.update(pressure_summary(result))
    fractions = band_area_fractions(result.pressure, result.current_area, mask=contact, params=params)
    out.update({f"area_fraction_{k}": v for k, v in fractions.items()})
    slip = mean_slip(result.slip, mask=contact)
    delta, evaluated = _coordination(result, contact, displacement_belt, displacement_body)
    v = check_real(support_change, "support_change", low=0.0)
    grad = 1e3 * out["pressure_gradient_kPa_per_m"]
    c_t = frame_comfort(f_sup, grad, slip, v, params=params)
    p_max = 1e3 * out["peak_pressure_kPa" if params.peak_measure == "peak" else "p99_pressure_kPa"]
    out.update(
        {
            "slip_mm": 1e3 * slip,
            "coordination_error_mm": 1e3 * delta,
            "coordination_evaluated": evaluated,
            "support_change_N": v,
            "frame_comfort": c_t,
            "overpressure_kPa": 1e-3 * max(p_max - params.pressure_limit, 0.0),
            "comfort_index": sequence_comfort([c_t], [p_max], params=params),
            "design_score": design_score(
                f_sup / w_b, 1e3 * out["pressure_fluctuation_kPa"], delta, complexity, params=params
            ),
        }
    )
    return out


def sequence_metrics(
    results: Sequence[WearingResult],
    *,
    support_mask: ArrayLike | str | None,
    lift_direction: ArrayLike = UP,
    body_load: float | None = None,
    params: ComfortParameters = DEFAULT,
) -> dict[str, float]:
    """Sequence comfort over frames (e.g. postures or a gait cycle) of the same belt.

    ``V_t = |F_sup,t − F_sup,t−1|`` enters each frame comfort. Keys: ``comfort_index`` (``C``),
    ``mean_frame_comfort``, ``min_frame_comfort``, ``max_overpressure_kPa``,
    ``max_support_change_N``, ``mean_support_force_N``, ``frames``.
    """
    if len(results) < 1:
        raise fail("results", "a non-empty sequence of WearingResult", results)
    forces = [result_support_force(r, support_mask=support_mask, lift_direction=lift_direction) for r in results]
    changes = support_changes(forces)
    frames = [
        frame_metrics(
            r, support_mask=support_mask, lift_direction=lift_direction, body_load=body_load,
            support_change=float(v), params=params,
        )
        for r, v in zip(results, changes, strict=True)
    ]
    c_t = [f["frame_comfort"] for f in frames]
    key = "peak_pressure_kPa" if params.peak_measure == "peak" else "p99_pressure_kPa"
    peaks = [1e3 * f[key] for f in frames]
    return {
        "comfort_index": sequence_comfort(c_t, peaks, params=params),
        "mean_frame_comfort": float(np.mean(c_t)),
        "min_frame_comfort": float(np.min(c_t)),
        "max_overpressure_kPa": max(f["overpressure_kPa"] for f in frames),
        "max_support_change_N": float(changes.max()),
        "mean_support_force_N": float(np.mean(forces)),
        "frames": float(len(results)),
    }


def zone_metrics(
    result: WearingResult,
    *,
    support_mask: ArrayLike | str | None = None,
    lift_direction: ArrayLike = UP,
    displacement_belt: ArrayLike | None = None,
    displacement_body: ArrayLike | None = None,
) -> dict[str, dict[str, float]]:
    """Metrics per zone: ``{zone_name: {metric: value}}``.

    A node belongs to every zone of its incident triangles and its nodal area is split between
    them in proportion to the incident triangle areas
    (:func:`~supportfem.metrics._surface.node_zone_weights`), so contact areas and support
    forces of the zones add up to the belt totals. Per zone: the keys of
    :func:`~supportfem.metrics.pressure.pressure_statistics` (gradient over the zone's contact
    triangles, peak over its contact nodes), ``support_force_N`` (``Ω_s`` ∩ zone, default all
    nodes), ``slip_mm`` and ``coordination_error_mm`` (0 without ``displacement_belt``).
    """
    names = tuple(result.zone_names)
    zones = np.asarray(result.element_zones, dtype=np.int64)
    if zones.shape != (len(result.triangles),) or (zones.size and (zones.min() < 0 or zones.max() >= len(names))):
        raise fail("result.element_zones", f"(m,) zone ids in [0, {len(names)})", f"shape {zones.shape}")
    weights = node_zone_weights(result.positions, result.triangles, zones, len(names))
    omega = resolve_support_mask(result, support_mask)
    contact = np.asarray(result.in_contact, dtype=bool)
    out: dict[str, dict[str, float]] = {}
    for z, name in enumerate(names):
        in_zone = weights[:, z] > 0.0
        mask = contact & in_zone
        areas = result.current_area * weights[:, z]
        tri = result.triangles[zones == z]
        stats = pressure_statistics(result.positions, tri, result.pressure, areas, mask=mask)
        stats["support_force_N"] = support_force(
            result.pressure, areas, result.normals, mask=omega & in_zone, lift_direction=lift_direction
        )
        stats["slip_mm"] = 1e3 * mean_slip(result.slip, mask=mask)
        stats["coordination_error_mm"] = 1e3 * _coordination(result, mask, displacement_belt, displacement_body)[0]
        out[name] = stats
    return out
