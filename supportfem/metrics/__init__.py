"""Comfort and support metrics of a solved belt state.

Pure functions of explicit arrays (SI units) plus thin wrappers that read a
:class:`~supportfem.solver.result.WearingResult`:

* :mod:`~supportfem.metrics.pressure` — contact area, mean / peak / percentile pressure,
  fluctuation, dispersion, mean surface pressure gradient;
* :mod:`~supportfem.metrics.support` — effective support (lift) force and its nodal-force
  consistency check, support efficiency, coordination error, slip, the support-target mask
  of a body (:func:`support_target_mask`);
* :mod:`~supportfem.metrics.comfort` — :class:`ComfortParameters`, frame and sequence comfort,
  design score, comfort bands, and the reports :func:`frame_metrics`, :func:`zone_metrics`,
  :func:`sequence_metrics`.

The formulas, units and default parameters are tabulated in ``docs/metrics.md``.
"""

from ._surface import lumped_areas, node_zone_weights
from .comfort import (
    BANDS,
    ComfortParameters,
    band_area_fractions,
    design_score,
    frame_comfort,
    frame_metrics,
    pressure_comfort_band,
    sequence_comfort,
    sequence_metrics,
    support_changes,
    zone_metrics,
)
from .pressure import (
    MMHG,
    contact_area,
    mean_pressure,
    mean_pressure_gradient,
    peak_pressure,
    pressure_dispersion,
    pressure_fluctuation,
    pressure_quantile,
    pressure_statistics,
    pressure_summary,
)
from .support import (
    coordination_error,
    indentation_displacement,
    mask_from_body_region,
    mean_slip,
    resolve_support_mask,
    result_support_force,
    skin_positions,
    support_efficiency,
    support_force,
    support_force_consistency,
    support_force_from_nodal_forces,
    support_target_mask,
)

__all__ = [
    "BANDS",
    "MMHG",
    "ComfortParameters",
    "band_area_fractions",
    "contact_area",
    "coordination_error",
    "design_score",
    "frame_comfort",
    "frame_metrics",
    "indentation_displacement",
    "lumped_areas",
    "mask_from_body_region",
    "mean_pressure",
    "mean_pressure_gradient",
    "mean_slip",
    "node_zone_weights",
    "peak_pressure",
    "pressure_comfort_band",
    "pressure_dispersion",
    "pressure_fluctuation",
    "pressure_quantile",
    "pressure_statistics",
    "pressure_summary",
    "resolve_support_mask",
    "result_support_force",
    "sequence_comfort",
    "sequence_metrics",
    "skin_positions",
    "support_changes",
    "support_efficiency",
    "support_force",
    "support_force_consistency",
    "support_force_from_nodal_forces",
    "support_target_mask",
    "zone_metrics",
]
