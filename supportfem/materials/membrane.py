"""Compression-free large-strain membrane laws.

A membrane law is a strain energy ``W(C)`` per unit *reference* area [J/m² = N/m] of the
2×2 right Cauchy–Green tensor ``C = FᵀF`` (``F`` the 3×2 deformation gradient of the flat
pattern). The solver only needs :meth:`MembraneLaw.energy_derivatives`, a pure vectorised
function returning ``W``, ``∂W/∂c`` and ``∂²W/∂c²`` with ``c = (C11, C22, C12)``; the second
Piola–Kirchhoff stress is ``S = 2 ∂W/∂C`` [N/m].

Fabric buckles instead of carrying compression. Every law here is *relaxed* in the sense of
tension-field theory (Pipkin 1986; Steigmann 1990): each point is **taut** (both principal
stresses ≥ 0), **wrinkled** (uniaxial tension along the major principal direction, the minor
direction free to buckle) or **slack** (no stress). The relaxed energy is C¹, so Newton's
method sees a continuous residual. A small residual stiffness (default 1e-3 of the initial
modulus) acts only on the compressed, relaxed directions so the tangent never becomes
singular; it vanishes in taut states and along the natural uniaxial width, so the uniaxial
response is exactly the input curve.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from .._smoothstep import smoothstep
from .._typing import FloatArray, IntArray
from .._validation import check_real, fail
from ._jet import Jet, cauchy_green_jets
from ._tension_field import SLACK, TAUT, WRINKLED
from .curves import TensileCurve

__all__ = [
    "SLACK",
    "TAUT",
    "WRINKLED",
    "IsotropicCurveLaw",
    "MembraneLaw",
    "principal_log_strains",
]



_BLOCK = 4096  # points per block of IsotropicCurveLaw.energy_derivatives


@runtime_checkable
class MembraneLaw(Protocol):
    """What the solver needs from a membrane constitutive law."""

    @property
    def reference_modulus(self) -> float:
        """A representative membrane stiffness [N/m] (sets penalty and tolerance scales)."""
        ...

    def energy_derivatives(self, c: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``W`` (n,), ``∂W/∂c`` (n, 3) and ``∂²W/∂c²`` (n, 3, 3) at ``c`` (n, 3) = (C11, C22, C12)."""
        ...

    def state(self, c: FloatArray) -> IntArray:
        """(n,) :data:`TAUT`, :data:`WRINKLED` or :data:`SLACK` at ``c`` (n, 3)."""
        ...


def _artanh_sq(y: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``g(y) = artanh(√y)²`` with first and second derivatives, series-safe near y = 0."""
    y = np.clip(y, 0.0, 1.0 - 1e-15)
    small = y < 1e-4
    y_big = np.where(small, 0.5, y)
    s = np.sqrt(y_big)
    a = np.arctanh(s)
    g = a * a
    g1 = a / (s * (1.0 - y_big))
    # g'' from d/dy[a / (s (1 - y))]
    g2 = (1.0 / (1.0 - y_big) ** 2 / (2.0 * y_big)) - a * (1.0 - 3.0 * y_big) / (2.0 * s**3 * (1.0 - y_big) ** 2)
    # series: g = y + 2/3 y² + 23/45 y³ + 44/105 y⁴
    gs = y + (2.0 / 3.0) * y**2 + (23.0 / 45.0) * y**3 + (44.0 / 105.0) * y**4
    g1s = 1.0 + (4.0 / 3.0) * y + (23.0 / 15.0) * y**2 + (176.0 / 105.0) * y**3
    g2s = 4.0 / 3.0 + (46.0 / 15.0) * y + (176.0 / 35.0) * y**2
    return np.where(small, gs, g), np.where(small, g1s, g1), np.where(small, g2s, g2)


def _artanh(s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    s = np.clip(s, 0.0, 1.0 - 1e-15)
    one = 1.0 - s * s
    return np.arctanh(s), 1.0 / one, 2.0 * s / one**2


def _wrinkle_blend(rho: FloatArray, width: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Quintic smooth step ``β = S(1 + ρ/δ)`` (``δ = width``) and its derivatives w.r.t. ``ρ``.

    ``β`` rises from 0 at ``ρ = −δ`` to 1 at ``ρ = 0``; C², so the blended energy keeps a
    continuous Hessian.
    """
    b, b1, b2 = smoothstep(1.0 + rho / width, derivatives=True)
    return b, b1 / width, b2 / width**2


def _sigma_y(c: FloatArray) -> tuple[Jet, Jet]:
    """Jets of ``σ = ½ ln det C`` and ``y = 1 − 4 det C / (tr C)²`` at ``c`` (n, 3).

    The laws evaluate them on the subset of points of each branch (every jet operation is
    pointwise, so this equals evaluating on all points and taking the subset).
    """
    c1, c2, c3 = cauchy_green_jets(c)
    det = c1 * c2 - c3 * c3
    tr = c1 + c2
    return 0.5 * det.log(), 1.0 - 4.0 * det / (tr * tr)


def _principal_log_strain_jets(c: FloatArray) -> tuple[Jet, Jet]:
    """Jets of the principal log strains ``h1 = ½ ln μ1 ≥ h2 = ½ ln μ2`` at ``c`` (n, 3), closed form.

    ``μ1,2 = m ± r`` are the eigenvalues of ``C`` with ``m = (C11 + C22)/2``, ``q = (C11 − C22)/2``,
    ``r = √(q² + C12²)`` (``μ2 = det C / μ1`` to avoid cancellation); the eigenvalues must be distinct
    (``r > 0``). Equal to ``(σ ± artanh √y)/2`` of :func:`_sigma_y` to round-off, with fewer
    operations than that form built from jets.
    """
    a, b, e = c[:, 0], c[:, 1], c[:, 2]
    n = len(c)
    q = 0.5 * (a - b)
    r = np.sqrt(q * q + e * e)
    mu1 = 0.5 * (a + b) + r
    mu2 = (a * b - e * e) / mu1
    # gradient and Hessian of r with respect to (C11, C22, C12)
    dr = np.empty((n, 3))
    dr[:, 0] = 0.5 * q / r
    dr[:, 1] = -dr[:, 0]
    dr[:, 2] = e / r
    r3 = r * r * r
    t = 0.25 * e * e / r3
    u = 0.5 * q * e / r3
    hr = np.empty((n, 3, 3))
    hr[:, 0, 0] = t
    hr[:, 1, 1] = t
    hr[:, 0, 1] = -t
    hr[:, 1, 0] = -t
    hr[:, 0, 2] = -u
    hr[:, 2, 0] = -u
    hr[:, 1, 2] = u
    hr[:, 2, 1] = u
    hr[:, 2, 2] = q * q / r3
    dm = np.array([0.5, 0.5, 0.0])
    out = []
    for sign, mu in ((1.0, mu1), (-1.0, mu2)):
        dmu = dm + sign * dr
        inv = 0.5 / mu
        d = dmu * inv[:, None]
        # ∇²(½ ln μ) = ∇²μ / (2μ) − ∇μ ∇μᵀ / (2μ²)
        h = hr * (sign * inv)[:, None, None]
        h -= (d * (1.0 / mu)[:, None])[:, :, None] * dmu[:, None, :]
        out.append(Jet(0.5 * np.log(mu), d, h))
    return out[0], out[1]


def principal_log_strains(c: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Principal logarithmic strains ``h1 ≥ h2`` (each (n,)) of ``C`` given as ``c`` (n, 3)."""
    tr = c[:, 0] + c[:, 1]
    det = c[:, 0] * c[:, 1] - c[:, 2] ** 2
    sigma = 0.5 * np.log(det)
    y = np.clip(1.0 - 4.0 * det / tr**2, 0.0, 1.0 - 1e-15)
    delta = np.arctanh(np.sqrt(y))
    return 0.5 * (sigma + delta), 0.5 * (sigma - delta)


class IsotropicCurveLaw:
    """Isotropic, compression-free membrane law that reproduces a uniaxial curve exactly.

    With principal logarithmic strains ``h1 ≥ h2`` and the equivalent strain

        q² = (h1² + h2² + 2ν h1 h2) / (1 − ν²)

    the taut energy is ``W = U(e^q − 1)``, ``U(ε) = ∫₀^ε N`` the energy of the tensile curve.
    In a uniaxial test the free width settles at ``h2 = −ν h1`` (natural width
    ``λ2 = λ1^−ν``: ``ν`` is a Poisson ratio of logarithmic strains), where ``q = h1`` and the
    nominal force per reference width is exactly ``∂W/∂λ1 = N(λ1 − 1)``.
    Relaxation: taut while ``h2 + ν h1 ≥ 0``; wrinkled (``W = U(λ1 − 1)``) when the minor
    direction is compressed below its natural width and ``h1 > 0``; slack when ``h1 ≤ 0``.

    Parameters
    ----------
    curve
        The uniaxial curve ``N(ε)`` [N/m].
    poisson
        ``ν`` in (−1, 1).
    residual_stiffness
        Relative stiffness of the relaxed (buckled) directions, default 1e-3.
    wrinkle_smoothing
        Width ``δ`` of a C² transition on the wrinkled side of the taut/wrinkled boundary, in the
        relative transverse compression ``ρ = (h2 + ν h1) / h1``: for ``−δ < ρ < 0`` the energy
        blends from the taut to the relaxed one with a quintic smoothstep ``β``,
        ``W = W_w + β (W_t − W_w)``. On the boundary itself
        energy and stress are unchanged (the uniaxial curve stays exact) but the tangent becomes
        continuous, which restores Newton's quadratic rate for belts whose free edges sit exactly on
        the boundary. It lets the fabric carry a transverse compression of at most ``~δ`` times its
        tension before it wrinkles (the zone shrinks to nothing as the stretch vanishes, so the
        energy stays C¹ at the slack boundary); ``0`` (default) gives the sharp relaxed energy.
        The blend is not convex (a C² blend back to the relaxed energy cannot be) and costs Newton
        iterations on the verification wraps, so it is off by default.
    """

    def __init__(
        self,
        curve: TensileCurve,
        *,
        poisson: float,
        residual_stiffness: float = 1e-3,
        wrinkle_smoothing: float = 0.0,
    ) -> None:
        if not isinstance(curve, TensileCurve):  # runtime guard for untyped callers
            raise fail("curve", "a TensileCurve", type(curve).__name__)
        self.curve = curve
        self.poisson = check_real(poisson, "poisson", low=-1.0, high=1.0, low_inclusive=False, high_inclusive=False)
        self.residual_stiffness = check_real(residual_stiffness, "residual_stiffness", low=0.0, high=0.1)
        self.wrinkle_smoothing = check_real(wrinkle_smoothing, "wrinkle_smoothing", low=0.0, high=0.05)
        if 0.0 < self.wrinkle_smoothing < 1e-8:  # its energy scale E δ²/2 would underflow to 0
            raise fail("wrinkle_smoothing", "0 (off) or a strain width in [1e-8, 0.05]", wrinkle_smoothing)
        self._modulus = curve.initial_modulus

    @property
    def reference_modulus(self) -> float:
        return self._modulus

    # -- the uniaxial energy as a function of the log strain ----------------------------
    def _uhat(self, q: FloatArray, seen: list[float] | None = None) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``Û(q) = U(e^q − 1)`` and its q-derivatives; the largest strain is appended to ``seen``.

        With ``seen`` given the range check of the curve is left to the caller (one check, one
        warning per law evaluation instead of one per branch and block).
        """
        lam = np.exp(q)
        eps = lam - 1.0
        u, n, dn = self.curve.evaluate(eps, check=seen is None)  # one interpolation pass for all three
        if seen is not None and eps.size:
            seen.append(float(np.max(eps)))
        return u, n * lam, dn * lam * lam + n * lam

    def _utilde(
        self, qq: FloatArray, seen: list[float] | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``Ũ(Q) = Û(√Q)`` and its Q-derivatives."""
        q = np.sqrt(np.maximum(qq, 0.0))
        qs = np.maximum(q, 1e-8)
        u, u1, u2 = self._uhat(qs, seen)
        f1 = u1 / (2.0 * qs)
        f2 = (u2 - u1 / qs) / (4.0 * qs * qs)
        tiny = q < 1e-8
        f1 = np.where(tiny, 0.5 * self._modulus, f1)
        f2 = np.where(tiny, 0.0, f2)
        u = np.where(tiny, 0.5 * self._modulus * qq, u)
        return u, f1, f2

    def state(self, c: FloatArray) -> IntArray:
        h1, h2 = principal_log_strains(np.asarray(c, dtype=float))
        nu = self.poisson
        out = np.full(len(h1), SLACK, dtype=np.int64)
        out[h1 > 0.0] = WRINKLED
        out[h2 + nu * h1 >= 0.0] = TAUT
        return out

    def energy_derivatives(self, c: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``W`` (n,), ``∂W/∂c`` (n, 3) and ``∂²W/∂c²`` (n, 3, 3) at ``c`` (n, 3) = (C11, C22, C12).

        Evaluated in blocks of ``_BLOCK`` points (the law is pointwise, so the numbers do not
        depend on the blocking; the jets' (n, 3, 3) temporaries then stay in cache), with one range
        check of the tensile curve at the end.
        """
        c = np.asarray(c, dtype=float)
        n = len(c)
        seen: list[float] = []
        if n <= _BLOCK:
            out = self._energy_derivatives_block(c, seen)
        else:
            w = np.empty(n)
            dw = np.empty((n, 3))
            ddw = np.empty((n, 3, 3))
            for lo in range(0, n, _BLOCK):
                hi = min(lo + _BLOCK, n)
                w[lo:hi], dw[lo:hi], ddw[lo:hi] = self._energy_derivatives_block(c[lo:hi], seen)
            out = (w, dw, ddw)
        if seen:
            self.curve.check_range(np.array([max(seen)]), stacklevel=3)
        return out

    def _energy_derivatives_block(
        self, c: FloatArray, seen: list[float]
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        n = len(c)
        nu = self.poisson
        h1v, h2v = principal_log_strains(c)
        s1v, s2v = h1v + nu * h2v, h2v + nu * h1v
        st = self.state(c)

        w = np.zeros(n)
        dw = np.zeros((n, 3))
        ddw = np.zeros((n, 3, 3))

        def put(mask: NDArray[np.bool_], jet: Jet) -> None:
            w[mask] += jet.val
            dw[mask] += jet.d
            ddw[mask] += jet.h

        taut = st == TAUT
        if np.any(taut):
            s_t, y_t = _sigma_y(c[taut])
            g = y_t.map(_artanh_sq)
            qq = s_t * s_t * (0.5 / (1.0 - nu)) + g * (0.5 / (1.0 + nu))
            put(taut, qq.map(lambda v: self._utilde(v, seen)))
        # the wrinkled energy and the one-sided residual need the principal strains separately
        yv = 1.0 - 4.0 * (c[:, 0] * c[:, 1] - c[:, 2] ** 2) / (c[:, 0] + c[:, 1]) ** 2
        distinct = yv > 1e-13  # principal strains separable without cancellation
        split = distinct & ((st == WRINKLED) | ((s2v < 0.0) & (s1v >= 0.0)))
        if np.any(split):
            c_split = c[split]
            h1, h2 = _principal_log_strain_jets(c_split)
            wr = st[split] == WRINKLED
            if np.any(wr):
                idx = np.flatnonzero(split)[wr]
                mask = np.zeros(n, dtype=bool)
                mask[idx] = True
                h1w = h1.take(wr)
                ww = h1w.map(lambda v: self._uhat(v, seen))
                dlt = self.wrinkle_smoothing
                if dlt > 0.0:
                    # relative transverse compression ρ = s2 / h1 ∈ (−δ, 0): blend towards the taut energy
                    rho = ((h2 + h1 * nu) * h1.reciprocal()).take(wr)
                    near = rho.val > -dlt
                    if np.any(near):
                        sw, yw = _sigma_y(c_split[wr][near])
                        g = yw.map(_artanh_sq)
                        qq = sw * sw * (0.5 / (1.0 - nu)) + g * (0.5 / (1.0 + nu))
                        wt = qq.map(lambda v: self._utilde(v, seen))
                        beta = rho.take(near).map(lambda v: _wrinkle_blend(v, dlt))
                        wn = ww.take(near)
                        blended = wn + beta * (wt - wn)
                        for arr, val in ((ww.val, blended.val), (ww.d, blended.d), (ww.h, blended.h)):
                            arr[near] = val
                put(mask, ww)
            one_sided = (s2v[split] < 0.0) & (s1v[split] >= 0.0)
            if np.any(one_sided) and self.residual_stiffness > 0.0:
                idx = np.flatnonzero(split)[one_sided]
                mask = np.zeros(n, dtype=bool)
                mask[idx] = True
                s2 = (h2 + h1 * nu).take(one_sided)
                put(mask, s2 * s2 * self._residual_factor)
        both = ((s1v < 0.0) & (s2v < 0.0)) | (~distinct & (s2v < 0.0))
        if np.any(both) and self.residual_stiffness > 0.0:
            s_b, y_b = _sigma_y(c[both])
            g = y_b.map(_artanh_sq)
            sum_sq = (s_b * s_b + g) * (0.5 * (1.0 + nu * nu)) + (s_b * s_b - g) * nu
            put(both, sum_sq * self._residual_factor)
        return w, dw, ddw

    @property
    def _residual_factor(self) -> float:
        return self.residual_stiffness * self._modulus / (2.0 * (1.0 - self.poisson**2))

    def natural_width_stretch(self, stretch: float | FloatArray) -> FloatArray:
        """Free transverse stretch ``λ2 = λ1^−ν`` in a uniaxial test at stretch ``λ1``."""
        width_stretch: FloatArray = np.asarray(stretch, dtype=float) ** (-self.poisson)
        return width_stretch

    def uniaxial_tension(self, stretch: float | FloatArray) -> FloatArray:
        """Cauchy tension per *current* width ``T = N(λ1 − 1) / λ2`` [N/m] of a free uniaxial strip."""
        lam = np.asarray(stretch, dtype=float)
        return np.asarray(self.curve.force(lam - 1.0) / self.natural_width_stretch(lam))

    def __repr__(self) -> str:
        return f"IsotropicCurveLaw(curve={self.curve!r}, poisson={self.poisson:g})"
