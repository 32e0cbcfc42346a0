"""Shear response identified from a bias (45°) strip test.

A strip cut at the bias angle ``φ`` (45° between wale and course) and pulled with free edges
is in uniaxial stress ``S = S_aa a⊗a`` along ``a = (cos φ, sin φ)`` (material frame). With
the wale/course energy ``W_N`` known from the two fibre-direction curves and the shear energy
``Ψ(γ)`` unknown, every bias data point ``(ε_k, N_k)`` gives three equations

    S_⊥⊥ = 0,   S_a⊥ = 0,   λ_k S_aa = N_k,    λ_k = 1 + ε_k,

in three unknowns: the free width ``C_⊥⊥``, the free shear ``C_a⊥`` and the shear stress
``τ_k = Ψ'(γ_k)`` (the stress depends on Ψ only through ``Ψ'`` at the current ``γ``). They are
solved by Newton's method point after point (continuation in ε). The pairs ``(γ_k, τ_k)``
become a monotone PCHIP curve ``τ(γ)`` (a :class:`TensileCurve` with γ as "strain"); since
PCHIP interpolates its nodes, the law's own bias test passes through every data point.
A bias curve that would need a negative or decreasing shear stress is rejected: it is softer
than the wale and course curves allow (check the data, or give a shear modulus instead).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidInputError
from ._jet import cauchy_green_jets
from .curves import TensileCurve
from .strip_test import frame_matrix

if TYPE_CHECKING:
    from ._orthotropic_taut import OrthotropicTaut

__all__ = ["shear_curve_from_bias"]


def shear_curve_from_bias(taut: OrthotropicTaut, bias: TensileCurve, *, angle: float = math.pi / 4) -> TensileCurve:
    """``τ(γ)`` [N/m vs rad] such that the bias strip test of ``taut`` + Ψ reproduces ``bias``.

    ``taut`` is an :class:`~supportfem.materials._orthotropic_taut.OrthotropicTaut` with orientation 0
    (its own shear term is ignored: only ``strains`` and ``normal`` are used).
    """
    t = frame_matrix(angle)
    nu = max(0.0, 0.5 * (taut.nu12 + taut.nu21))
    scale = max(taut.wale.modulus, taut.course.modulus)
    gammas, taus = [0.0], [0.0]
    y = np.array([1.0, 0.0, 0.0])  # (C_⊥⊥, C_a⊥, τ)
    for eps, force in zip(bias.strain[1:], bias.force_per_width[1:], strict=True):
        lam = 1.0 + float(eps)
        y[0] = min(y[0], lam ** (-2.0 * nu)) if len(gammas) == 1 else y[0]
        for _ in range(80):
            ct = np.array([[lam * lam, y[0], y[1]]])
            c1, c2, c3 = cauchy_green_jets(ct @ t.T)
            e1, e2, g = taut.strains(c1, c2, c3)
            wn = taut.normal(e1, e2)
            d = (wn.d[0] + y[2] * g.d[0]) @ t
            h = t.T @ (wn.h[0] + y[2] * g.h[0]) @ t
            dg = g.d[0] @ t
            res = np.array([d[1], d[2], lam * 2.0 * d[0] - force])
            jac = np.array([
                [h[1, 1], h[1, 2], dg[1]],
                [h[2, 1], h[2, 2], dg[2]],
                [lam * 2.0 * h[0, 1], lam * 2.0 * h[0, 2], lam * 2.0 * dg[0]],
            ])
            if np.max(np.abs(res)) <= 1e-13 * (abs(force) + scale):
                break
            step = np.linalg.solve(jac, -res)
            fac = 1.0
            while fac > 1e-6 and (y[0] + fac * step[0] <= 0.0
                                  or lam * lam * (y[0] + fac * step[0]) - (y[1] + fac * step[1]) ** 2 <= 0.0):
                fac *= 0.5
            y = y + fac * step
        else:
            raise InvalidInputError(
                f"The bias curve could not be matched at strain {float(eps):g} (no free-strip state reproduces "
                f"{float(force):g} N/m with the wale and course curves); give a shear modulus instead."
            )
        gam = float(g.val[0])
        if y[2] < taus[-1] or gam <= gammas[-1]:
            raise InvalidInputError(
                f"The bias curve needs a {'negative' if y[2] < 0 else 'decreasing'} shear stress at strain "
                f"{float(eps):g} (τ = {y[2]:g} N/m at γ = {gam:g} rad after τ = {taus[-1]:g} N/m): it is softer "
                "than the wale and course curves allow. Check the bias data or give a shear modulus instead."
            )
        gammas.append(gam)
        taus.append(float(y[2]))
    return TensileCurve(np.array(gammas), np.array(taus), name="shear (from bias test)",
                        extrapolation=bias.extrapolation)
