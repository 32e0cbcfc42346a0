"""Individual fit: the closure setting (pre-stretch) of a design that gives one body a target support.

The support force and the peak pressure both grow with the pre-stretch (on the 30-week torso,
standing, quick setting: 0.10 → 0.30 gives 2.4 → 15 N and 1.9 → 7.3 kPa), so the smallest
pre-stretch reaching the target support is a scalar root, ``F_sup(ε) = F_target``
(:func:`scipy.optimize.brentq` on the bracket), and it is also the setting with the lowest
peak among those that reach the target: if its peak exceeds ``p_lim`` no setting does both.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from .._validation import check_array, check_choice, check_positive, check_real, fail
from ._belt import BeltDesignSpace, BeltObjective

__all__ = ["FitResult", "fit_belt_prestretch", "fit_prestretch"]

FitStatus = Literal["fitted", "unreachable", "over_pressure"]


@dataclass(frozen=True)
class FitResult:
    """The outcome of :func:`fit_prestretch`.

    Attributes
    ----------
    status
        ``"fitted"`` (``prestretch`` reaches the target within ``p_lim``), ``"unreachable"`` (even
        the largest pre-stretch of the bracket gives less support) or ``"over_pressure"`` (the
        smallest pre-stretch reaching the target already exceeds ``p_lim``).
    prestretch
        The fitted pre-strain (NaN when unreachable; the pre-stretch that reaches the target for
        ``"over_pressure"``).
    support_N, peak_kPa
        Support force [N] and peak pressure [kPa] at ``prestretch`` (at the bracket's top when unreachable).
    message
        A sentence explaining the answer.
    evaluations
        ``(prestretch, support_N, peak_kPa)`` of every solve, in order.
    """

    status: FitStatus
    prestretch: float
    support_N: float
    peak_kPa: float
    message: str
    evaluations: tuple[tuple[float, float, float], ...]

    @property
    def fitted(self) -> bool:
        """Whether a setting was found."""
        return self.status == "fitted"


def fit_prestretch(
    response: Callable[[float], tuple[float, float]], *, target_support: float, pressure_limit_kpa: float,
    bracket: tuple[float, float] = (0.02, 0.40), xtol: float = 1e-4,
) -> FitResult:
    """The smallest pre-stretch in ``bracket`` whose support reaches ``target_support`` [N] (see the module).

    Parameters
    ----------
    response
        ``response(prestretch) -> (support_N, peak_kPa)``, increasing in the pre-stretch.
    target_support
        Target support force [N] (> 0).
    pressure_limit_kpa
        ``p_lim`` [kPa].
    bracket
        ``(low, high)`` pre-stretch range searched.
    xtol
        Absolute tolerance of the root in pre-strain.
    """
    if not callable(response):
        raise fail("response", "a callable response(prestretch) -> (support_N, peak_kPa)", type(response).__name__)
    target = check_positive(target_support, "target_support")
    plim = check_positive(pressure_limit_kpa, "pressure_limit_kpa")
    br = check_array(bracket, "bracket", shape=(2,))
    lo = check_real(float(br[0]), "bracket", low=0.0, high=1.0)
    hi = check_real(float(br[1]), "bracket", low=0.0, high=1.0)
    if not lo < hi:
        raise fail("bracket", "(low, high) with low < high in [0, 1]", bracket)
    tol = check_positive(xtol, "xtol")
    seen: dict[float, tuple[float, float]] = {}

    def at(e: float) -> tuple[float, float]:
        if e not in seen:
            s, p = response(float(e))
            seen[e] = (float(s), float(p))
        return seen[e]

    def done(status: FitStatus, e: float, s: float, p: float, msg: str) -> FitResult:
        return FitResult(status, e, s, p, msg, tuple((k, *v) for k, v in seen.items()))

    s_lo, _ = at(lo)
    if s_lo >= target:
        root = lo
    else:
        s_hi, p_hi = at(hi)
        if s_hi < target:
            return done("unreachable", float("nan"), s_hi, p_hi,
                        f"No pre-stretch up to {hi:g} reaches {target:g} N: the largest gives {s_hi:.3g} N "
                        f"(peak {p_hi:.3g} kPa). A stiffer design, a wider front or a lower placement is needed.")
        root = float(brentq(lambda e: at(e)[0] - target, lo, hi, xtol=tol))
    s, p = at(root)
    if p > plim:
        return done("over_pressure", root, s, p,
                    f"The support reaches {target:g} N at pre-stretch {root:.4g}, but the peak pressure there is "
                    f"{p:.3g} kPa > p_lim = {plim:.3g} kPa, and it only grows with the pre-stretch: no setting "
                    "reaches the target within the pressure limit.")
    return done("fitted", root, s, p, f"Pre-stretch {root:.4g} gives {s:.3g} N with a peak of {p:.3g} kPa "
                f"(p_lim {plim:.3g} kPa).")


def fit_belt_prestretch(
    space: BeltDesignSpace, x: ArrayLike, *, target_support: float, subject: tuple[float, float, float] = (
        30.0, 1.63, 65.0), posture: str = "standing", pressure_limit_kpa: float | None = None,
    bracket: tuple[float, float] = (0.02, 0.40), xtol: float = 1e-3, element_size: float = 0.025,
    resolution: float = 0.01, solve: Callable[..., Any] | None = None,
) -> FitResult:
    """:func:`fit_prestretch` of the design ``x`` of ``space`` on one parametric torso in one posture.

    The pre-stretch replaces ``x``'s ``"prestretch"`` entry (or the space's base pre-stretch when it
    is fixed); the loop length follows it at the body's reference girth (:class:`BeltDesignSpace`).
    ``pressure_limit_kpa`` defaults to the comfort parameters' ``p_lim`` (3.3 kPa).
    """
    if not isinstance(space, BeltDesignSpace):
        raise fail("space", "a BeltDesignSpace", type(space).__name__)
    xx = check_array(x, "x", shape=(space.dim,))
    from ..study import DEFAULT_POSTURES

    check_choice(posture, "posture", DEFAULT_POSTURES)
    base = BeltObjective(space, subjects=(subject,), postures=(posture,), element_size=element_size,
                         resolution=resolution, solve=solve)
    plim = 1e-3 * base.p_lim if pressure_limit_kpa is None else pressure_limit_kpa

    def response(e: float) -> tuple[float, float]:
        if "prestretch" in space.names:
            xe = np.array(xx, dtype=float)
            xe[space.names.index("prestretch")] = e
            rows = base.solves(xe)
        else:
            obj = dataclasses.replace(base, space=dataclasses.replace(space, base_prestretch=e))
            rows = obj.solves(xx)
        r = rows[0]
        if r["status"] == "failed":
            raise RuntimeError(f"the solve at pre-stretch {e:.4g} failed: {r['error']}")
        return float(r["support_force_N"]), float(r["peak_pressure_kPa"])

    return fit_prestretch(response, target_support=target_support, pressure_limit_kpa=plim, bracket=bracket,
                          xtol=xtol)
