"""The parameters of the comfort index and the design score, and the names of the comfort bands.

:class:`ComfortParameters` holds every weight, reference value and pressure limit of the formulas
in :mod:`supportfem.metrics.comfort` (which re-exports it); :data:`DEFAULT` is the default set.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from .._validation import check_array, check_choice, check_positive, check_real, fail

__all__ = ["BANDS", "DEFAULT", "ComfortParameters", "PeakMeasure"]

#: which pressure the comfort index takes as the peak: the maximum or the 99th percentile
PeakMeasure = Literal["peak", "p99"]

BANDS = ("comfortable", "acceptable", "critical", "discomfort")
"""Names of the pressure comfort bands, from low to high pressure."""


def _four(value: Sequence[float], name: str) -> tuple[float, float, float, float]:
    arr = check_array(value, name, shape=(4,))
    if float(arr.min()) < 0.0:
        raise fail(name, "four non-negative weights", tuple(value))
    return (float(arr[0]), float(arr[1]), float(arr[2]), float(arr[3]))


@dataclass(frozen=True)
class ComfortParameters:
    """Reference values, weights and thresholds of the comfort metrics (SI units).

    The defaults are modelling choices, documented with their rationale in ``docs/metrics.md``.

    Attributes
    ----------
    weights
        ``(β1, β2, β3, β4)`` of the frame comfort (support, gradient, slip, support change);
        non-negative, summing to 1. Default ``(0.4, 0.3, 0.15, 0.15)``: support is the purpose
        of the belt, pressure uniformity next, the kinematic terms last.
    support_reference
        ``F_ref`` [N], the support force the belt should provide. Default 12 N = 20 % of
        :attr:`abdominal_load` (modelling choice).
    gradient_reference
        ``G_ref`` [Pa/m]. Default 1e4 Pa/m = 10 kPa/m, a 1 kPa pressure change over 10 cm.
    slip_reference
        ``D_ref`` [m]. Default 5 mm of belt–skin slip.
    support_change_reference
        ``V_ref`` [N]. Default 2 N change of support between frames.
    pressure_limit
        ``p_lim`` [Pa] above which the sequence comfort is penalised. Default 3.3 kPa (the
        onset of the critical band).
    overpressure_weight
        ``ζ`` [1/Pa]. Default 2e-4 /Pa = 0.2 per kPa above ``p_lim``.
    peak_measure
        Which ``p_t^max`` enters the penalty: ``"peak"`` (nodal maximum) or ``"p99"`` (the
        area-weighted 99th percentile, mesh-robust).
    abdominal_load
        Default body load ``W_b`` [N] of the support efficiency. 60 N ≈ the weight of the term
        uterus and its contents (≈ 6 kg: fetus ≈ 3.4, placenta ≈ 0.65, amniotic fluid ≈ 0.8,
        uterus ≈ 1 kg).
    score_weights
        ``(λ1, λ2, λ3, λ4)`` of the design score, non-negative. Default ``(1, 0.5, 0.25, 0.25)``.
    efficiency_reference
        ``Γ_ref``; default 0.2 (= ``F_ref / W_b``).
    fluctuation_reference
        ``Π_ref`` [Pa]; default 500 Pa.
    coordination_reference
        ``Δ_ref`` [m]; default 2 mm.
    complexity_reference
        ``R_ref`` (units of the complexity penalty); default 1.
    comfortable_pressure, critical_pressure, discomfort_pressure
        Band thresholds [Pa], strictly increasing. Defaults 1.3 kPa (comfortable for daily
        wear), 3.3 kPa (above: critical), 4.7 kPa (≈ 35 mmHg, waistband discomfort onset).
    """

    weights: tuple[float, float, float, float] = (0.4, 0.3, 0.15, 0.15)
    support_reference: float = 12.0
    gradient_reference: float = 1.0e4
    slip_reference: float = 5.0e-3
    support_change_reference: float = 2.0
    pressure_limit: float = 3.3e3
    overpressure_weight: float = 2.0e-4
    peak_measure: PeakMeasure = "peak"
    abdominal_load: float = 60.0
    score_weights: tuple[float, float, float, float] = (1.0, 0.5, 0.25, 0.25)
    efficiency_reference: float = 0.2
    fluctuation_reference: float = 500.0
    coordination_reference: float = 2.0e-3
    complexity_reference: float = 1.0
    comfortable_pressure: float = 1.3e3
    critical_pressure: float = 3.3e3
    discomfort_pressure: float = 4.7e3

    def __post_init__(self) -> None:
        w = _four(self.weights, "weights")
        if abs(sum(w) - 1.0) > 1e-9:
            raise fail("weights", "four non-negative weights summing to 1", self.weights)
        object.__setattr__(self, "weights", w)
        object.__setattr__(self, "score_weights", _four(self.score_weights, "score_weights"))
        for name in (
            "support_reference",
            "gradient_reference",
            "slip_reference",
            "support_change_reference",
            "pressure_limit",
            "abdominal_load",
            "efficiency_reference",
            "fluctuation_reference",
            "coordination_reference",
            "complexity_reference",
            "comfortable_pressure",
            "critical_pressure",
            "discomfort_pressure",
        ):
            object.__setattr__(self, name, check_positive(getattr(self, name), name))
        object.__setattr__(
            self, "overpressure_weight", check_real(self.overpressure_weight, "overpressure_weight", low=0.0)
        )
        check_choice(self.peak_measure, "peak_measure", ("peak", "p99"))
        if not self.comfortable_pressure < self.critical_pressure < self.discomfort_pressure:
            raise fail(
                "critical_pressure",
                "between comfortable_pressure and discomfort_pressure",
                (self.comfortable_pressure, self.critical_pressure, self.discomfort_pressure),
            )


DEFAULT = ComfortParameters()
