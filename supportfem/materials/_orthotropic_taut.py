"""The taut energy of the orthotropic curve law: fibre strains, the blended normal energy, the shear energy.

The formulas are derived in :mod:`supportfem.materials.orthotropic` ("Taut energy"); this module
evaluates them, once on jets (:meth:`OrthotropicTaut.__call__`, the reference) and once with the
chain rule spelled out on plain arrays (:meth:`OrthotropicTaut.derivatives`,
:meth:`OrthotropicTaut.line`), which the tension-field relaxation uses.
"""

from __future__ import annotations

import math

import numpy as np

from .._smoothstep import smoothstep
from .._typing import FloatArray
from ._jet import Jet
from ._jetmath import arcsin, atan2
from ._joined import JoinedCurves
from .curves import TensileCurve

__all__ = ["HALF_PI", "OrthotropicTaut"]


HALF_PI = 0.5 * math.pi


class _CurveEnergy:
    """``Û(q) = U(e^q − 1)`` of a tensile curve and ``Ũ(Q) = Û(√Q)`` with derivatives."""

    def __init__(self, curve: TensileCurve) -> None:
        self.curve = curve
        self.modulus = curve.initial_modulus

    def uhat(self, q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        eps = np.expm1(q)
        lam = eps + 1.0
        u, n, dn = self.curve.evaluate(eps, check=False)
        u1 = n * lam
        return u, u1, dn * lam * lam + u1

    def utilde(self, qq: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        q = np.sqrt(np.maximum(qq, 0.0))
        qs = np.maximum(q, 1e-8)
        u, u1, u2 = self.uhat(qs)
        f1 = u1 / (2.0 * qs)
        f2 = (u2 - u1 / qs) / (4.0 * qs * qs)
        if q.size == 0 or not np.fmin.reduce(q, axis=None) < 1e-8:
            return u, f1, f2
        tiny = q < 1e-8
        return (np.where(tiny, 0.5 * self.modulus * qq, u), np.where(tiny, 0.5 * self.modulus, f1),
                np.where(tiny, 0.0, f2))


def _utilde_pair(
    first: _CurveEnergy, second: _CurveEnergy, joined: JoinedCurves, qq1: FloatArray, qq2: FloatArray
) -> tuple[tuple[FloatArray, FloatArray, FloatArray], tuple[FloatArray, FloatArray, FloatArray]]:
    """``(first.utilde(qq1), second.utilde(qq2))`` with one pass of array operations (the same numbers)."""
    n1 = len(qq1)
    qq = np.concatenate([qq1, qq2])
    q = np.sqrt(np.maximum(qq, 0.0))
    qs = np.maximum(q, 1e-8)
    eps = np.expm1(qs)
    lam = eps + 1.0
    u, n, dn = joined.raw([eps[:n1], eps[n1:]])
    u1 = n * lam
    u2 = dn * lam * lam + u1
    f1 = u1 / (2.0 * qs)
    f2 = (u2 - u1 / qs) / (4.0 * qs * qs)
    if q.size and np.fmin.reduce(q, axis=None) < 1e-8:
        tiny = q < 1e-8
        half = np.empty(len(q))
        half[:n1], half[n1:] = 0.5 * first.modulus, 0.5 * second.modulus
        u, f1, f2 = np.where(tiny, half * qq, u), np.where(tiny, half, f1), np.where(tiny, 0.0, f2)
    return (u[:n1], f1[:n1], f2[:n1]), (u[n1:], f1[n1:], f2[n1:])


class _Shear:
    """The shear energy ``Ψ(γ)``: quadratic with modulus ``G`` or from a curve ``τ(γ)``."""

    def __init__(self, modulus: float | None = None, curve: TensileCurve | None = None) -> None:
        self.curve = curve
        self.modulus = curve.initial_modulus if curve is not None else float(modulus or 0.0)

    def psi(self, g: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        if self.curve is None:
            return 0.5 * self.modulus * g * g, self.modulus * g, np.full_like(g, self.modulus)
        a = np.abs(g)
        u, t, dt = self.curve.evaluate(a, check=False)
        return u, np.sign(g) * t, dt


class OrthotropicTaut:
    """The taut (unrelaxed) orthotropic energy as a function of jets of ``c``; see the module docstring."""

    def __init__(
        self,
        wale: TensileCurve,
        course: TensileCurve,
        shear: _Shear,
        nu12: float,
        nu21: float,
        orientation: float,
    ) -> None:
        self.wale = _CurveEnergy(wale)
        self.course = _CurveEnergy(course)
        self.shear = shear
        self.nu12, self.nu21 = nu12, nu21
        e1m, e2m = self.wale.modulus, self.course.modulus
        den = 1.0 - (nu12 * nu21) ** 2
        self.d1 = (e2m + nu21**2 * e1m) / (e1m * den)
        self.d2 = (e1m + nu12**2 * e2m) / (e2m * den)
        ca, sa = math.cos(orientation), math.sin(orientation)
        # material-frame components (C_aa, C_bb, C_ab) as linear maps of (C11, C22, C12)
        self.rot = np.array([
            [ca * ca, sa * sa, 2.0 * ca * sa],
            [sa * sa, ca * ca, -2.0 * ca * sa],
            [-ca * sa, ca * sa, ca * ca - sa * sa],
        ])

    # -- kinematics ---------------------------------------------------------------------
    def material(self, c1: Jet, c2: Jet, c3: Jet) -> tuple[Jet, Jet, Jet]:
        r = self.rot
        return (c1 * r[0, 0] + c2 * r[0, 1] + c3 * r[0, 2], c1 * r[1, 0] + c2 * r[1, 1] + c3 * r[1, 2],
                c1 * r[2, 0] + c2 * r[2, 1] + c3 * r[2, 2])

    def strains(self, c1: Jet, c2: Jet, c3: Jet) -> tuple[Jet, Jet, Jet]:
        """Jets of ``(e1, e2, γ)``."""
        caa, cbb, cab = self.material(c1, c2, c3)
        e1 = caa.log() * 0.5
        e2 = cbb.log() * 0.5
        g = arcsin(cab / (caa * cbb).sqrt())
        return e1, e2, g

    def weight(self, s1: Jet, s2: Jet) -> Jet:
        """``ω(θ)``, θ = atan2(s2, s1); a constant ½ within 1e-12 of the origin."""
        small = s1.val * s1.val + s2.val * s2.val < 1e-24
        x = Jet(np.where(small, 1.0, s1.val), s1.d, s1.h)
        y = Jet(np.where(small, 1.0, s2.val), s2.d, s2.h)
        th = atan2(y, x)
        t = th.val
        rise = (t >= 0.0) & (t <= HALF_PI)
        fall = t < -HALF_PI
        a, a1, a2 = smoothstep(t / HALF_PI, derivatives=True)
        b, b1, b2 = smoothstep((t + math.pi) / HALF_PI, derivatives=True)
        w = np.where(rise, a, np.where(fall, 1.0 - b, np.where(t > HALF_PI, 1.0, 0.0)))
        w1 = np.where(rise, a1, np.where(fall, -b1, 0.0)) / HALF_PI
        w2 = np.where(rise, a2, np.where(fall, -b2, 0.0)) / HALF_PI**2
        jet = th.apply(w, w1, w2)
        jet.val[small] = 0.5
        jet.d[small] = 0.0
        jet.h[small] = 0.0
        return jet

    def normal(self, e1: Jet, e2: Jet) -> Jet:
        s1 = e1 + e2 * self.nu21
        s2 = e2 + e1 * self.nu12
        g1 = (e1 * e1 + s2 * s2 * self.d1).map(self.wale.utilde)
        g2 = (e2 * e2 + s1 * s1 * self.d2).map(self.course.utilde)
        return g1 + self.weight(s1, s2) * (g2 - g1)

    def __call__(self, c1: Jet, c2: Jet, c3: Jet) -> Jet:
        e1, e2, g = self.strains(c1, c2, c3)
        return self.normal(e1, e2) + g.map(self.shear.psi)

    # -- the same energy on plain arrays (fast path of the tension-field solver) -----------
    def _identity_frame(self) -> bool:
        """Whether the material frame is the pattern frame (``orientation`` 0): no rotation needed."""
        ident: bool | None = self.__dict__.get("_identity")
        if ident is None:
            ident = bool(np.array_equal(self.rot, np.eye(3)))
            self._identity = ident
        return ident

    def _joined_curves(self) -> JoinedCurves:
        """The wale and the course curve for joint evaluation (built once, cached)."""
        joined: JoinedCurves | None = self.__dict__.get("_joined")
        if joined is None:
            joined = JoinedCurves((self.wale.curve, self.course.curve))
            self._joined = joined
        return joined

    def _material_derivatives(self, x: FloatArray) -> tuple[FloatArray, list[FloatArray], list[FloatArray]]:
        """Energy, gradient and Hessian in the material components ``(a, b, s) = (C_aa, C_bb, C_ab)`` (n, 3).

        The chain rule of :meth:`__call__` written out: ``W = N(e1, e2) + Ψ(γ)`` with
        ``e1 = ½ ln a``, ``e2 = ½ ln b``, ``γ = arcsin(u)``, ``u = s / √(ab)``. Returns the value,
        ``[W_a, W_b, W_s]`` and ``[H_aa, H_ab, H_bb, H_as, H_bs, H_ss]``.
        """
        a, b, s = x[:, 0], x[:, 1], x[:, 2]
        nu12, nu21, d1, d2 = self.nu12, self.nu21, self.d1, self.d2
        ia, ib = 1.0 / a, 1.0 / b
        # shear angle γ = arcsin(u): u_a = −u/2a, u_aa = 3u/4a², u_ab = u/4ab, u_s = 1/√(ab),
        # u_as = −u_s/2a, u_ss = 0; W_γ-part = Ψ'γ' ∇u, Hessian Ψ'γ' ∇²u + (Ψ''γ'² + Ψ'γ'') ∇u∇uᵀ
        us = 1.0 / np.sqrt(a * b)
        u = s * us
        v = np.minimum(np.maximum(u, -1.0 + 1e-15), 1.0 - 1e-15)
        one = 1.0 - v * v
        r = 1.0 / np.sqrt(one)
        p, p1, p2 = self.shear.psi(np.arcsin(v))
        big_b = p1 * r
        big_a = (p2 * r + p1 * (v / one)) * r
        aub = big_a * u + big_b
        qu = 0.25 * u
        gaa = qu * (aub + (big_b + big_b))
        gab = qu * aub
        gs = (-0.5 * us) * aub
        bu = (-0.5 * big_b) * u
        # normal energy in (e1, e2): N = g1 + ω (g2 − g1), g_i = Ũ_i(Q_i)
        e1 = np.log(a) * 0.5
        e2 = np.log(b) * 0.5
        s1 = e1 + e2 * nu21
        s2 = e2 + e1 * nu12
        (g1, f1, f2), (g2, k1, k2) = _utilde_pair(self.wale, self.course, self._joined_curves(),
                                                  e1 * e1 + s2 * s2 * d1, e2 * e2 + s1 * s1 * d2)
        q11 = (e1 + e1) + (2.0 * d1 * nu12) * s2  # ∇Q1 = (q11, q12), ∇Q2 = (q21, q22)
        q12 = (2.0 * d1) * s2
        q21 = (2.0 * d2) * s1
        q22 = (e2 + e2) + (2.0 * d2 * nu21) * s1
        w, w1, w2, t1, t2, t11, t12, t22 = self._weight_derivatives(s1, s2)
        dd = g2 - g1
        g1a, g1b = f1 * q11, f1 * q12
        da, db = k1 * q21 - g1a, k1 * q22 - g1b
        o1, o2 = w1 * t1, w1 * t2
        n1 = g1a + o1 * dd + w * da
        n2 = g1b + o2 * dd + w * db
        fq1, fq2 = f2 * q11, f2 * q12
        kq1, kq2 = k2 * q21, k2 * q22
        g11 = fq1 * q11 + f1 * (2.0 + 2.0 * d1 * nu12 * nu12)  # ∇²Q1, ∇²Q2 are constant
        g12 = fq1 * q12 + f1 * (2.0 * d1 * nu12)
        g22 = fq2 * q12 + f1 * (2.0 * d1)
        w2t1 = (w2 * dd) * t1
        w1dd = w1 * dd
        wd = w * dd
        n11 = (g11 + w * (kq1 * q21 + k1 * (2.0 * d2) - g11)) + (w2t1 * t1 + w1dd * t11) + 2.0 * (o1 * da)
        n12 = (g12 + w * (kq1 * q22 + k1 * (2.0 * d2 * nu21) - g12)) + (w2t1 * t2 + w1dd * t12) + (o1 * db + o2 * da)
        n22 = ((g22 + w * (kq2 * q22 + k1 * (2.0 + 2.0 * d2 * nu21 * nu21) - g22)) + ((w2 * dd) * t2 * t2 + w1dd * t22)
               + 2.0 * (o2 * db))
        val = g1 + wd + p
        iab = ia * ib
        grad = [(0.5 * n1 + bu) * ia, (0.5 * n2 + bu) * ib, big_b * us]
        hess = [
            (0.25 * n11 - 0.5 * n1 + gaa) * (ia * ia),
            (0.25 * n12 + gab) * iab,
            (0.25 * n22 - 0.5 * n2 + gaa) * (ib * ib),
            gs * ia,
            gs * ib,
            big_a * (us * us),
        ]
        return val, grad, hess

    def _weight_derivatives(self, s1: FloatArray, s2: FloatArray) -> tuple[FloatArray, ...]:
        """``ω``, ``ω'``, ``ω''`` (in θ) as :meth:`weight`, and the gradient and Hessian of
        ``θ = atan2(s2, s1)`` in ``(e1, e2)``: ``(ω, ω', ω'', θ_1, θ_2, θ_11, θ_12, θ_22)``."""
        r2 = s1 * s1 + s2 * s2
        anysmall = r2.size > 0 and bool(np.fmin.reduce(r2, axis=None) < 1e-24)
        if anysmall:  # within 1e-12 of the origin: the constant ½
            small = r2 < 1e-24
            x, y = np.where(small, 1.0, s1), np.where(small, 1.0, s2)
            r2 = x * x + y * y
        else:
            x, y = s1, s2
        ir2 = 1.0 / r2
        ir4 = ir2 * ir2
        tx, ty = -y * ir2, x * ir2
        txx = 2.0 * x * y * ir4
        txy = (y * y - x * x) * ir4
        nu12, nu21 = self.nu12, self.nu21
        t1 = tx + nu12 * ty
        t2 = nu21 * tx + ty
        t11 = (1.0 - nu12 * nu12) * txx + (2.0 * nu12) * txy
        t12 = (nu21 - nu12) * txx + (1.0 + nu12 * nu21) * txy
        t22 = (nu21 * nu21 - 1.0) * txx + (2.0 * nu21) * txy
        t = np.arctan2(y, x)
        fall = t < -HALF_PI
        anyfall = bool(fall.any())
        # one smooth step for the rising (0 ≤ θ ≤ π/2) and the falling (θ < −π/2) branch: elsewhere
        # its argument lies outside (0, 1), where the clamped step is 0 or 1 with zero derivatives
        sv, w1, w2 = smoothstep((np.where(fall, t + math.pi, t) if anyfall else t) / HALF_PI, derivatives=True)
        w1 = w1 / HALF_PI
        w2 = w2 / HALF_PI**2
        if anyfall:  # falling branch: ω = 1 − S
            w = np.where(fall, 1.0 - sv, sv)
            w1 = np.where(fall, -w1, w1)
            w2 = np.where(fall, -w2, w2)
        else:
            w = sv
        if anysmall:
            w = np.where(small, 0.5, w)
            w1 = np.where(small, 0.0, w1)
            w2 = np.where(small, 0.0, w2)
        return w, w1, w2, t1, t2, t11, t12, t22

    def derivatives(self, c: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Value (n,), gradient (n, 3) and Hessian (n, 3, 3) in ``c`` (n, 3) = (C11, C22, C12).

        The numbers of ``self(*cauchy_green_jets(c))`` up to round-off, without the jets'
        overhead (the chain rule on plain arrays).
        """
        n = len(c)
        ident = self._identity_frame()
        val, g, hs = self._material_derivatives(c if ident else c @ self.rot.T)
        haa, hab, hbb, has, hbs, hss = hs
        d = np.empty((n, 3))
        d[:, 0], d[:, 1], d[:, 2] = g
        h = np.empty((n, 3, 3))
        h[:, 0, 0], h[:, 1, 1], h[:, 2, 2] = haa, hbb, hss
        h[:, 0, 1] = h[:, 1, 0] = hab
        h[:, 0, 2] = h[:, 2, 0] = has
        h[:, 1, 2] = h[:, 2, 1] = hbs
        if not ident:
            d = d @ self.rot
            h = self.rot.T @ h @ self.rot
            h = 0.5 * (h + h.transpose(0, 2, 1))  # symmetric to the last bit, as the jets' Hessian
        return val, d, h

    def line(self, c: FloatArray, m: FloatArray, beta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``f(β) = W(c + β m)`` and its first two derivatives in β at ``β`` (n,)."""
        x = c + beta[:, None] * m
        if not self._identity_frame():
            x, m = x @ self.rot.T, m @ self.rot.T
        val, g, hs = self._material_derivatives(x)
        haa, hab, hbb, has, hbs, hss = hs
        ma, mb, ms = m[:, 0], m[:, 1], m[:, 2]
        f1 = g[0] * ma + g[1] * mb + g[2] * ms
        f2 = (haa * ma + 2.0 * (hab * mb + has * ms)) * ma + (hbb * mb + 2.0 * hbs * ms) * mb + hss * ms * ms
        return val, f1, f2

    # -- plain-value diagnostics -------------------------------------------------------
    def measures(self, c: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(q1, q2, ω, |γ|)`` values at ``c`` (n, 3), for the curves' range checks."""
        caa, cbb, cab = (c @ self.rot.T).T
        e1, e2 = 0.5 * np.log(caa), 0.5 * np.log(cbb)
        s1, s2 = e1 + self.nu21 * e2, e2 + self.nu12 * e1
        q1 = np.sqrt(e1 * e1 + self.d1 * s2 * s2)
        q2 = np.sqrt(e2 * e2 + self.d2 * s1 * s1)
        w = self._weight_derivatives(s1, s2)[0]
        g = np.abs(np.arcsin(np.clip(cab / np.sqrt(caa * cbb), -1.0, 1.0)))
        return q1, q2, w, g
