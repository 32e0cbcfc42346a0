"""Tension-field relaxation of an arbitrary (anisotropic) membrane energy, with its exact tangent.

Theory
------
Let ``W(C)`` be the *taut* energy of a membrane (smooth, defined for every positive-definite
``C``). A membrane that cannot carry compression relaxes by fine wrinkles; the energy it stores
at an average deformation ``C`` is the relaxed energy (Pipkin 1986, IMA J. Appl. Math. 36:85;
Steigmann 1990, Proc. R. Soc. A 429:141)

    W_rel(C) = min over wrinkling strains  W(C + β w⊗w),   β ≥ 0, |w| = 1,

because wrinkles can only *add* length in the wrinkled direction ``w`` (reference frame) and
leave the fibres along the tension direction ``t ⟂ w`` as they are. With ``w = (cos ψ, sin ψ)``
and ``c = (C11, C22, C12)``, the update is ``c' = c + β m(ψ)``, ``m = (cos²ψ, sin²ψ, cos ψ sin ψ)``.
Stationarity in ``β`` and ``ψ`` gives the classical conditions of Roddeman et al. (1987, J. Appl.
Mech. 54:884) written on the second Piola–Kirchhoff stress ``S' = S(C')``:

    R1 = ∂W/∂c · m   = ½ wᵀ S' w  = 0      (no stress across the wrinkles),
    R2 = ∂W/∂c · m'  = wᵀ S' t    = 0      (no shear on them),

so ``S' = σ t⊗t`` is uniaxial — the state of a free strip pulled along ``t``. For an
*anisotropic* ``W`` the tension direction is not a principal direction of ``C`` (nor of
``S(C)``); it is found here by Newton's method on ``(R1, R2)`` in ``(β, ψ)`` (the reduced form
``R2 = f_ψ / β`` stays regular as ``β → 0``) with a backtracking line search. Two starts are
tried — the minor principal direction of the taut stress ``S(C)`` (right near the taut
boundary) and of ``C`` (right near slackness), each with ``β`` from a bracketed 1-D solve of
``R1 = 0`` (the one-parameter family ``β ↦ W(C + β w⊗w)``) — and the one with the lower reduced
energy ``g(ψ) = min_β W`` is kept. A converged point must be a local minimum (the reduced
Hessian ``X`` below positive definite); points that fail are restarted from the best angle of
a 36-point scan of ``g(ψ)``. This is the approach of Roddeman et al. and of Jarasjarungkiat,
Wüchner & Bletzinger (2008, CMAME 197:4157) for orthotropic membranes, written on the exact
Hessian of ``W``; the verification suite checks the result against a brute-force scan.

Evaluation: the taut energy is a function of :class:`~supportfem.materials._jet.Jet` s; one that
also has the plain-array methods ``derivatives(c) -> (W, ∂W/∂c, ∂²W/∂c²)`` and
``line(c, m, β) -> (f, f_β, f_ββ)`` of ``f(β) = W(c + β m)`` (the orthotropic law's
:class:`~supportfem.materials._orthotropic_taut.OrthotropicTaut`) is evaluated through them instead,
without the jets' per-operation overhead. Every point iterates on its own: both starts are
solved in one batch, the working arrays shrink to the points still iterating, and the energy
at the accepted Newton point is kept for the minimum test and the tangent (no re-evaluation).

States (mixed criterion): **taut** when ``S(C)`` is positive semi-definite (``W_rel = W``);
**slack** when ``C ≤ I`` (no direction stretched, ``W_rel = 0``); **wrinkled** otherwise.

Consistent tangent: by the envelope theorem ``∂W_rel/∂c = ∂W/∂c (c')``. Differentiating the
stationarity conditions (implicit function theorem) gives the Schur complement

    ∂²W_rel/∂c² = H − B X⁻¹ Bᵀ,   B = [H m, H m'],
    X = [[mᵀHm, mᵀHm'], [m'ᵀHm, m'ᵀHm' + (∂W/∂c · m'')/β]],

all at ``c'`` (``H = ∂²W/∂c²``, ``m'' = d²m/dψ²``; the second column of ``B`` and row of ``X``
are scaled by ``1/β`` so the formula is regular at the taut boundary, where the ψ-coupling
vanishes).

Residual stiffness and smoothing: with the excess ``Δ = W(C) − W_rel(C) ≥ 0`` (zero in taut
states and, by the envelope theorem, zero *with its gradient* on the taut boundary ``β = 0`` —
in particular in every free uniaxial strip test) the law returned is

    W_law = W_rel + g(Δ),   g(Δ) = k Δ + (1 − k) 2 Δ0 (√(1 + Δ/Δ0) − 1),   Δ0 = ½ Y δ²,

``Y`` the reference modulus. ``g(0) = 0`` and ``∇Δ = 0`` on the boundary keep the round trip
to the tensile curves exact; ``g'(0) = 1`` makes the tangent *continuous* across the
taut/wrinkled boundary (C² energy: Newton keeps its quadratic rate where free edges sit on
the boundary) and regularises the kink of the relaxed energy at zero strain; for ``Δ ≫ Δ0``
``g → k Δ``: compressed directions keep the relative residual stiffness ``k``. ``√Δ g'(Δ)`` is
non-decreasing, so ``g(Δ(β))`` stays convex in the wrinkling strain (no spurious bump): the
fabric carries a compression of order ``δ Y`` before it wrinkles, the smoothing width ``δ``
being a strain. ``k = δ = 0`` gives the sharp relaxed energy.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .._typing import FloatArray, IntArray
from ..errors import SupportFemWarning
from ._wrinkle import TautEnergy, _eval, _m, _principal_minor_angle, wrinkle_directions

__all__ = ["SLACK", "TAUT", "WRINKLED", "Relaxed", "relax", "wrinkle_directions"]

#: The membrane state of a point (``MembraneLaw.state``, ``WearingResult.element_state``): both principal
#: tensions positive, one (a wrinkled, uniaxial state), none.
TAUT, WRINKLED, SLACK = 0, 1, 2


@dataclass
class Relaxed:
    """Result of :func:`relax` for ``n`` points.

    ``w`` (n,), ``dw`` (n, 3), ``ddw`` (n, 3, 3): relaxed energy and derivatives in
    ``c = (C11, C22, C12)``; ``state`` (n,); ``c_eff`` (n, 3) the taut state carrying the
    energy (``c'`` when wrinkled, ``c`` otherwise); ``beta`` (n,) the wrinkling strain and
    ``psi`` (n,) the wrinkle direction angle in the reference frame (NaN unless wrinkled).
    """

    w: FloatArray
    dw: FloatArray
    ddw: FloatArray
    state: IntArray
    c_eff: FloatArray
    beta: FloatArray
    psi: FloatArray


def classify(dw: FloatArray, c: FloatArray) -> IntArray:
    """States from the taut stress ``∂W/∂c`` (n, 3) and ``c`` (n, 3)."""
    s11, s22, s12 = 2.0 * dw[:, 0], 2.0 * dw[:, 1], dw[:, 2]
    smin = 0.5 * (s11 + s22) - np.hypot(0.5 * (s11 - s22), s12)
    cmax = 0.5 * (c[:, 0] + c[:, 1]) + np.hypot(0.5 * (c[:, 0] - c[:, 1]), c[:, 2])
    scale = np.abs(s11) + np.abs(s22) + np.abs(s12)
    state = np.full(len(c), WRINKLED, dtype=np.int64)
    state[cmax <= 1.0] = SLACK
    state[smin >= -1e-13 * scale] = TAUT
    return state


def relax(
    taut: TautEnergy,
    c: FloatArray,
    *,
    modulus: float,
    residual: float,
    smoothing: float = 0.0,
) -> Relaxed:
    """Relaxed energy, stress and tangent of ``taut`` at ``c`` (n, 3); see the module docstring.

    ``residual`` is ``k``, ``smoothing`` the strain ``δ``. The wrinkle solve starts from the
    minor principal direction of the taut stress ``S(C)``.
    """
    c = np.asarray(c, dtype=float)
    n = len(c)
    jet = _eval(taut, c)
    state = classify(jet.d, c)
    w, dw, ddw = jet.val.copy(), jet.d.copy(), jet.h.copy()
    c_eff = c.copy()
    beta = np.full(n, np.nan)
    psi = np.full(n, np.nan)
    slack = np.flatnonzero(state == SLACK)  # index arrays: boolean indexing of (n, 3, 3) arrays is slow
    w[slack] = 0.0
    dw[slack] = 0.0
    ddw[slack] = 0.0
    c_eff[slack] = np.nan

    wr = np.flatnonzero(state == WRINKLED)
    if len(wr):
        cw = c[wr]
        b, p, jw, ok = wrinkle_directions(taut, cw, _principal_minor_angle(jet.d[wr] * [2.0, 2.0, 1.0]),
                                          modulus=modulus, taut_at_c=(jet.val[wr], jet.d[wr], jet.h[wr]))
        if not np.all(ok):
            warnings.warn(
                f"tension-field relaxation: the wrinkle direction did not converge at {int(np.sum(~ok))} point(s)",
                SupportFemWarning,
                stacklevel=4,
            )
        m, m1, m2 = _m(p)
        h = jw.h
        hm = np.einsum("nij,nj->ni", h, m)
        hm1 = np.einsum("nij,nj->ni", h, m1)
        x11 = np.einsum("ni,ni->n", m, hm)
        x12 = np.einsum("ni,ni->n", m, hm1)
        sigma = np.einsum("ni,ni->n", jw.d, m2)
        tiny = b <= 1e-14
        x22 = np.einsum("ni,ni->n", m1, hm1) + np.where(tiny, 0.0, sigma / np.where(tiny, 1.0, b))
        det = x11 * x22 - x12 * x12
        # H − B X⁻¹ Bᵀ; where β ≈ 0 only the β column acts (X22 → ∞)
        inv11 = np.where(tiny, 1.0 / x11, x22 / np.where(tiny, 1.0, det))
        inv12 = np.where(tiny, 0.0, -x12 / np.where(tiny, 1.0, det))
        inv22 = np.where(tiny, 0.0, x11 / np.where(tiny, 1.0, det))
        corr = (inv11[:, None, None] * hm[:, :, None] * hm[:, None, :]
                + inv12[:, None, None] * (hm[:, :, None] * hm1[:, None, :] + hm1[:, :, None] * hm[:, None, :])
                + inv22[:, None, None] * hm1[:, :, None] * hm1[:, None, :])
        w[wr] = jw.val
        dw[wr] = jw.d
        ddw[wr] = h - corr
        c_eff[wr] = cw + b[:, None] * m
        beta[wr] = b
        psi[wr] = np.mod(p, np.pi)
    relaxed = np.flatnonzero(state != TAUT)
    if len(relaxed) and (residual > 0.0 or smoothing > 0.0):
        k = residual
        ex = jet.val[relaxed] - w[relaxed]
        dex = jet.d[relaxed] - dw[relaxed]
        hex_ = jet.h[relaxed] - ddw[relaxed]
        if smoothing > 0.0:
            d0 = 0.5 * modulus * smoothing * smoothing
            x = np.maximum(ex / d0, -0.5)
            root = np.sqrt(1.0 + x)
            g = k * ex + (1.0 - k) * 2.0 * d0 * (root - 1.0)
            g1 = k + (1.0 - k) / root
            g2 = -(1.0 - k) / (2.0 * d0 * root**3)
        else:
            g, g1, g2 = k * ex, np.full(len(ex), k), np.zeros(len(ex))
        w[relaxed] += g
        dw[relaxed] += g1[:, None] * dex
        ddw[relaxed] += g1[:, None, None] * hex_ + g2[:, None, None] * dex[:, :, None] * dex[:, None, :]
    return Relaxed(w, dw, ddw, state, c_eff, beta, psi)
