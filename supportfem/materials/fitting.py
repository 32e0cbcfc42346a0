"""Closed-form fits of tensile curves (for users who want a few parameters instead of the data).

Two strain-energy families per direction, both monotone and convex-friendly by construction:

``"polynomial"``  ``N(ε) = Σ_{i=1..d} a_i ε^i`` with ``a_i ≥ 0`` (``U = Σ a_i ε^{i+1}/(i+1)``),
                  fitted by bounded linear least squares (``scipy.optimize.lsq_linear``);
``"exponential"`` ``N(ε) = (E / b) (e^{bε} − 1)`` — initial modulus ``E`` [N/m], stiffening
                  rate ``b ≥ 0`` (Fung-type; ``b → 0`` is linear), fitted by bounded
                  nonlinear least squares (``scipy.optimize.least_squares``).

:func:`fit_closed_form` returns a :class:`FitResult` whose :attr:`~FitResult.curve` is a
:class:`ClosedFormCurve` — a :class:`~supportfem.materials.curves.TensileCurve` evaluated from
the formula (exact derivatives, same extrapolation policy beyond the fitted range) — so every
law accepts it. The residual of every data point is reported; a :class:`FitBoundWarning` says
when a parameter ends on its bound (a polynomial term that wants to be negative, a rate ``b``
at 0 or at its upper limit): the model family is then not flexible enough for the data.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import least_squares, lsq_linear

from .._typing import FloatArray
from .._validation import check_array, check_choice, check_int, check_positive, check_real, fail
from ..errors import SupportFemWarning
from ._curve_points import Branch, Extrapolation
from .curves import TensileCurve

__all__ = ["ClosedFormCurve", "FitBoundWarning", "FitResult", "fit_closed_form"]


class FitBoundWarning(SupportFemWarning):
    """A fitted parameter landed on its bound."""


def _exp_terms(b: float, e: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(e^{bε} − 1)/b``, ``((e^{bε} − 1)/b − ε)/b`` and ``e^{bε}``, stable as ``b → 0``."""
    x = b * e
    if b < 1e-6:
        f = e * (1.0 + x / 2.0 + x * x / 6.0 + x**3 / 24.0)
        g = e * e * (0.5 + x / 6.0 + x * x / 24.0 + x**3 / 120.0)
    else:
        f = np.expm1(x) / b
        g = (f - e) / b
    return f, g, np.exp(x)


class ClosedFormCurve(TensileCurve):
    """A tensile curve given by a closed form (see the module docstring).

    Parameters
    ----------
    model
        ``"polynomial"`` or ``"exponential"``.
    params
        ``{"a1": …, "a2": …}`` (N/m per power of strain) or ``{"E": …, "b": …}``.
    max_strain
        End of the validated range [-]: beyond it the extrapolation policy applies (the
        formula itself is used, with an :class:`~supportfem.errors.ExtrapolationWarning`).
    """

    def __init__(
        self,
        model: str,
        params: Mapping[str, float],
        *,
        max_strain: float,
        branch: Branch = "loading",
        extrapolation: Extrapolation = "linear",
        name: str = "",
        n_samples: int = 17,
    ) -> None:
        self.model = check_choice(model, "model", ("polynomial", "exponential"))
        self.params: Mapping[str, float] = MappingProxyType({k: float(v) for k, v in params.items()})
        if model == "polynomial":
            self._coef = np.array([self.params[f"a{i}"] for i in range(1, len(self.params) + 1)])
        else:
            self._e0, self._b = self.params["E"], self.params["b"]
        emax = check_positive(max_strain, "max_strain")
        grid = np.linspace(0.0, emax, n_samples)
        self._emax = emax
        super().__init__(grid, self._formula(grid)[1], branch=branch, extrapolation=extrapolation, name=name)

    def _setup(self) -> None:
        self._eps_end = float(self.strain[-1])
        self._n_end = float(self.force_per_width[-1])

    def _formula(self, e: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        e = np.asarray(e, dtype=float)
        if self.model == "polynomial":
            powers = np.arange(1, len(self._coef) + 1)
            n = sum(a * e**p for a, p in zip(self._coef, powers, strict=True))
            u = sum(a * e ** (p + 1) / (p + 1) for a, p in zip(self._coef, powers, strict=True))
            dn = sum(a * p * e ** (p - 1) for a, p in zip(self._coef, powers, strict=True))
            return (np.asarray(u, dtype=float) * np.ones_like(e), np.asarray(n, dtype=float) * np.ones_like(e),
                    np.asarray(dn, dtype=float) * np.ones_like(e))
        f, g, ex = _exp_terms(self._b, e)
        return self._e0 * g, self._e0 * f, self._e0 * ex

    def _raw(self, e: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        ep = np.maximum(e, 0.0)
        u, n, dn = self._formula(ep)
        neg = e <= 0.0
        return np.where(neg, 0.0, u), np.where(neg, 0.0, n), dn

    def _metadata(self) -> dict[str, Any]:
        meta = super()._metadata()
        meta.pop("residual_strain")
        meta.pop("relaxation")
        meta.pop("cycle")
        meta.pop("transverse_strain")
        return meta

    def scaled(self, factor: float) -> TensileCurve:
        """The closed form with every force multiplied by ``factor`` > 0."""
        f = check_positive(factor, "factor")
        params = {k: (v * f if k != "b" else v) for k, v in self.params.items()}
        return ClosedFormCurve(self.model, params, max_strain=self._emax, **self._metadata())

    def with_relaxation(self, relaxation: float) -> TensileCurve:
        """The closed form with forces × ``(1 − relaxation)``."""
        r = check_real(relaxation, "relaxation", low=0.0, high=1.0, high_inclusive=False)
        return self.scaled(1.0 - r) if r > 0.0 else self

    def __repr__(self) -> str:
        ps = ", ".join(f"{k}={v:.6g}" for k, v in self.params.items())
        return f"ClosedFormCurve({self.model!r}, {ps}, max_strain={self._emax:g})"


@dataclass(frozen=True)
class FitResult:
    """Outcome of :func:`fit_closed_form`.

    Attributes
    ----------
    model
        The model family.
    curve
        The fitted :class:`ClosedFormCurve` (use it as any tensile curve / in any law).
    params
        Parameter values (read-only mapping).
    residuals
        (k,) fitted minus measured force per width at every data point [N/m].
    rms
        Root-mean-square residual [N/m].
    relative_rms
        ``rms`` divided by the largest measured force.
    at_bound
        Names of parameters that ended on a bound (a :class:`FitBoundWarning` was issued).
    """

    model: str
    curve: ClosedFormCurve
    params: Mapping[str, float]
    residuals: FloatArray
    rms: float
    relative_rms: float
    at_bound: tuple[str, ...]


def fit_closed_form(
    curve: TensileCurve,
    *,
    model: str = "polynomial",
    degree: int = 3,
    weights: ArrayLike | None = None,
    max_rate: float = 60.0,
) -> FitResult:
    """Fit a closed-form ``N(ε)`` to the data points of ``curve``.

    Parameters
    ----------
    curve
        The measured curve (its data points are fitted, not its interpolant).
    model
        ``"polynomial"`` (degree ``degree`` ≥ 1, non-negative coefficients) or ``"exponential"``.
    weights
        Optional (k,) non-negative weights of the data points (default 1; e.g. ``1/N`` for
        relative errors).
    max_rate
        Upper bound of the exponential rate ``b``.
    """
    if not isinstance(curve, TensileCurve):
        raise fail("curve", "a TensileCurve", type(curve).__name__)
    model = check_choice(model, "model", ("polynomial", "exponential"))
    e, n = curve.strain, curve.force_per_width
    w = np.ones(len(e)) if weights is None else check_array(weights, "weights", shape=(len(e),))
    if np.any(w < 0.0) or not np.any(w > 0.0):
        raise fail("weights", "non-negative weights, not all zero", weights)
    sw = np.sqrt(w)
    at_bound: list[str] = []
    if model == "polynomial":
        d = check_int(degree, "degree", low=1, high=8)
        a = np.stack([e**p for p in range(1, d + 1)], axis=1)
        col = np.maximum(np.abs(a).max(axis=0), 1e-300)
        sol = lsq_linear(a / col * sw[:, None], n * sw, bounds=(0.0, np.inf), method="bvls")
        coef = sol.x / col
        scale = float(np.max(np.abs(coef))) or 1.0
        coef = np.where(coef <= 1e-12 * scale, 0.0, coef)  # round-off above the bound is the bound
        params = {f"a{i}": float(c) for i, c in enumerate(coef, start=1)}
        at_bound = [k for k, v in params.items() if v == 0.0]
    else:
        b_max = check_positive(max_rate, "max_rate")
        slope0 = float(n[1] / e[1]) if e[1] > 0 else 1.0

        def resid(x: FloatArray) -> FloatArray:
            f, _, _ = _exp_terms(float(x[1]), e)
            return np.asarray((x[0] * f - n) * sw, dtype=float)

        def jac(x: FloatArray) -> FloatArray:
            f, _, ex = _exp_terms(float(x[1]), e)
            b = float(x[1])
            dfdb = (e * ex - f) / b if b >= 1e-6 else e * e * (0.5 + b * e / 3.0 + (b * e) ** 2 / 8.0)
            return np.stack([f * sw, x[0] * dfdb * sw], axis=1)

        best = None
        for b0 in (0.5, 3.0, 10.0):
            sol = least_squares(resid, np.array([slope0, min(b0, 0.5 * b_max)]), jac=jac,
                                bounds=([1e-12 * slope0, 0.0], [np.inf, b_max]), x_scale="jac",
                                xtol=1e-15, ftol=1e-15, gtol=1e-15)
            if best is None or sol.cost < best.cost:
                best = sol
        assert best is not None
        params = {"E": float(best.x[0]), "b": float(best.x[1])}
        if params["b"] <= 1e-9 * b_max:
            at_bound.append("b")
        if params["b"] >= b_max * (1.0 - 1e-9):
            at_bound.append("b")
        if params["E"] <= 1e-9 * slope0:
            at_bound.append("E")
    fitted = ClosedFormCurve(model, params, max_strain=float(e[-1]), branch=curve.branch,
                             extrapolation=curve.extrapolation, name=curve.name)
    res = fitted._raw(e)[1] - n
    rms = float(np.sqrt(np.mean(res**2)))
    if at_bound:
        warnings.warn(
            f"closed-form fit ({model}) of curve{' ' + repr(curve.name) if curve.name else ''}: parameter(s) "
            f"{', '.join(at_bound)} ended on a bound; the model family may not suit the data "
            f"(relative rms residual {rms / float(np.max(n)):.3g})",
            FitBoundWarning,
            stacklevel=2,
        )
    return FitResult(model=model, curve=fitted, params=fitted.params, residuals=res, rms=rms,
                     relative_rms=rms / float(np.max(n)), at_bound=tuple(at_bound))
