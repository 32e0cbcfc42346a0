"""A nonlinear normal contact law for skin + subcutaneous tissue.

The body surface is not rigid: under the belt the skin and subcutaneous fat (thickness ``t``,
per vertex on a :class:`~supportfem.bodies.torso.PregnantTorso`) are compressed by the
*indentation* ``δ = −g`` (``g`` the signed gap). :class:`SoftTissueContact` is a local
(Winkler-type) layer law, stiffening exponentially with the compressive strain ``δ/t``::

    p(δ) = 0                                              δ ≤ 0
    p(δ) = k₀ δ² / (2 δ₀)                                 0 < δ < δ₀          (C¹ onset)
    p(δ) = p₀ + (E/β) (exp(β (δ − δ₀)/t) − 1)             δ₀ ≤ δ ≤ δ₀ + c t
    p(δ) = p₁ + k₁ (δ − δ₀ − c t)                         beyond (finite stiffness)

with the initial stiffness ``k₀ = E/t`` [Pa/m], the onset ``δ₀ = ε₀ t``, ``p₀ = k₀ δ₀ / 2``,
and ``p₁, k₁`` the pressure and stiffness at the cap strain ``c``. Pressure and stiffness are
continuous everywhere (the onset is C¹ at ``δ = 0``), the stiffness grows from ``k₀`` to
``k₀ e^{βc}`` and then stays finite, so Newton never meets a kink or an overflow. The energy
``φ(δ) = ∫₀^δ p`` [J/m²] is exact in closed form, and so is the inverse
:meth:`SoftTissueContact.indentation`.

Parameters (**low trust**: in-vivo data on the pregnant abdomen are scarce)
--------------------------------------------------------------------------
* ``modulus`` ``E`` = 10 kPa: effective indentation modulus of skin + fat over a soft base.
  Manual indentation of lower-limb soft tissue gives effective moduli of 10–90 kPa, the soft
  sites at the low end (Zheng & Mak, IEEE Trans Rehabil Eng 1999;7:257–267); in-vivo
  macro-indentation of the abdomen to 30 mm (Remus et al., Front Bioeng Biotechnol
  2024;12:1384062) finds the relaxed abdomen soft and strongly nonlinear; skin alone is
  ≈ 5–10 kPa in vivo (Pailler-Mattei et al., Med Eng Phys 2008;30:599–606).
* ``stiffening`` ``β`` = 3: the tangent modulus rises ≈ 2.5× at 30 % compression, in the range
  of the strain-dependent moduli of those indentation studies.
* ``onset_strain`` ``ε₀`` = 0.02 and ``cap_strain`` ``c`` = 1.
* ``default_thickness`` = 11 mm, the mean abdominal skin + subcutaneous fat thickness in the
  second half of pregnancy (Hwang, Korean J Women Health Nurs 2021;27(4), 142 women).

With these values a belt pressing 1 kPa (7.5 mmHg) sinks ≈ 1.1 mm into an 11 mm layer.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from .._validation import check_array, check_positive, check_real, fail

__all__ = ["SoftTissueContact"]


_MIN_THICKNESS = 1e-4


@dataclass(frozen=True)
class SoftTissueContact:
    """Exponentially stiffening soft-tissue layer (see the module docstring).

    Parameters
    ----------
    modulus
        Effective indentation modulus ``E`` [Pa] (initial stiffness ``E / t``).
    stiffening
        Exponential stiffening coefficient ``β`` (dimensionless, ≥ 0; 0 = linear layer).
    onset_strain
        Strain ``ε₀ = δ₀ / t`` of the quadratic onset, in (0, 0.5].
    cap_strain
        Strain beyond the onset after which the stiffness stops growing, > 0.
    default_thickness
        Tissue thickness [m] used where :meth:`evaluate` gets none.

    Thicknesses below 0.1 mm are treated as 0.1 mm.
    """

    modulus: float = 10.0e3
    stiffening: float = 3.0
    onset_strain: float = 0.02
    cap_strain: float = 1.0
    default_thickness: float = 0.011

    #: no contact continuation: the layer is soft compared with the membrane (its stiffness
    #: ~1e6 Pa/m against the penalty's ~1e9), so the first wrap converges at full stiffness and a
    #: ramp would only add load steps.
    continuation: ClassVar[tuple[float, ...]] = (1.0,)

    def __post_init__(self) -> None:
        object.__setattr__(self, "modulus", check_positive(self.modulus, "modulus"))
        object.__setattr__(self, "stiffening", check_real(self.stiffening, "stiffening", low=0.0, high=50.0))
        object.__setattr__(
            self, "onset_strain", check_real(self.onset_strain, "onset_strain", low=0.0, high=0.5, low_inclusive=False)
        )
        object.__setattr__(self, "cap_strain", check_positive(self.cap_strain, "cap_strain"))
        object.__setattr__(self, "default_thickness", check_positive(self.default_thickness, "default_thickness"))

    # ------------------------------------------------------------------ helpers
    def _thickness(self, thickness: ArrayLike | None, n: int) -> FloatArray:
        if thickness is None:
            return np.full(n, self.default_thickness)
        t = check_array(thickness, "thickness", ndim=1)
        if len(t) != n:
            raise fail("thickness", f"an array of {n} thicknesses (one per gap)", f"shape {t.shape}")
        if np.any(t < 0.0):
            raise fail("thickness", "non-negative thicknesses [m]", f"minimum {t.min():g}")
        out: FloatArray = np.maximum(t, _MIN_THICKNESS)
        return out

    def _exp_part(self, s: FloatArray, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(E/β)(e^{βs/t} − 1)`` and its s-integral, with the β → 0 limit."""
        beta, e = self.stiffening, self.modulus
        if beta < 1e-8:
            return e * s / t, 0.5 * e * s * s / t
        ex = np.expm1(beta * s / t)
        return e / beta * ex, e / beta * (t / beta * ex - s)

    def _constants(self, t: FloatArray) -> dict[str, FloatArray]:
        k0 = self.modulus / t
        d0 = self.onset_strain * t
        s1 = self.cap_strain * t
        p0 = 0.5 * k0 * d0
        phi0 = k0 * d0 * d0 / 6.0
        pe1, ie1 = self._exp_part(s1, t)
        return {
            "k0": k0,
            "d0": d0,
            "s1": s1,
            "p0": p0,
            "phi0": phi0,
            "p1": p0 + pe1,
            "phi1": phi0 + p0 * s1 + ie1,
            "k1": k0 * np.exp(self.stiffening * self.cap_strain),
        }

    # ------------------------------------------------------------------ the law
    def evaluate(
        self, gap: FloatArray, thickness: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(φ [J/m²], p [Pa] ≥ 0, dp/dg [Pa/m] ≤ 0)`` for gaps (n,) [m] and thicknesses (n,) [m]."""
        g = check_array(gap, "gap", ndim=1)
        t = self._thickness(thickness, len(g))
        c = self._constants(t)
        d = -g
        phi = np.zeros_like(d)
        p = np.zeros_like(d)
        k = np.zeros_like(d)
        onset = (d > 0.0) & (d < c["d0"])
        if np.any(onset):
            dd, k0, d0 = d[onset], c["k0"][onset], c["d0"][onset]
            p[onset] = 0.5 * k0 * dd * dd / d0
            phi[onset] = k0 * dd**3 / (6.0 * d0)
            k[onset] = k0 * dd / d0
        mid = (d >= c["d0"]) & (d <= c["d0"] + c["s1"])
        if np.any(mid):
            s, tm = d[mid] - c["d0"][mid], t[mid]
            pe, ie = self._exp_part(s, tm)
            p[mid] = c["p0"][mid] + pe
            phi[mid] = c["phi0"][mid] + c["p0"][mid] * s + ie
            k[mid] = c["k0"][mid] * np.exp(self.stiffening * s / tm)
        far = d > c["d0"] + c["s1"]
        if np.any(far):
            r = d[far] - c["d0"][far] - c["s1"][far]
            p[far] = c["p1"][far] + c["k1"][far] * r
            phi[far] = c["phi1"][far] + c["p1"][far] * r + 0.5 * c["k1"][far] * r * r
            k[far] = c["k1"][far]
        return phi, p, -k

    def indentation(self, pressure: ArrayLike, thickness: ArrayLike | None = None) -> FloatArray:
        """Indentation ``δ`` [m] (≥ 0) at which the layer carries ``pressure`` [Pa] (the exact inverse).

        ``pressure`` and ``thickness`` broadcast; non-positive pressures give 0.
        """
        p_in = check_array(pressure, "pressure")
        t_in = np.asarray(self.default_thickness) if thickness is None else check_array(thickness, "thickness")
        if np.any(t_in < 0.0):
            raise fail("thickness", "non-negative thicknesses [m]", f"minimum {np.min(t_in):g}")
        p_b, t_b = np.broadcast_arrays(p_in, np.maximum(t_in, _MIN_THICKNESS))
        out_shape = p_b.shape
        pr, tt = p_b.ravel().astype(float), t_b.ravel().astype(float)
        c = self._constants(tt)
        d = np.zeros_like(pr)
        onset = (pr > 0.0) & (pr < c["p0"])
        d[onset] = np.sqrt(2.0 * c["d0"][onset] * pr[onset] / c["k0"][onset])
        mid = (pr >= c["p0"]) & (pr <= c["p1"])
        if np.any(mid):
            excess = pr[mid] - c["p0"][mid]
            if self.stiffening < 1e-8:
                s = excess * tt[mid] / self.modulus
            else:
                s = tt[mid] / self.stiffening * np.log1p(self.stiffening * excess / self.modulus)
            d[mid] = c["d0"][mid] + s
        far = pr > c["p1"]
        d[far] = c["d0"][far] + c["s1"][far] + (pr[far] - c["p1"][far]) / c["k1"][far]
        return d.reshape(out_shape)

    def stiffness(self, thickness: float | None = None) -> float:
        """Initial stiffness ``E / t`` [Pa/m] (after the onset)."""
        t = self.default_thickness if thickness is None else check_positive(thickness, "thickness")
        return self.modulus / max(t, _MIN_THICKNESS)

    def shear_stiffness(self, thickness: float | None = None) -> float:
        """Tangential stiffness ``G / t`` [Pa/m] of the layer in simple shear, ``G = E / 3``.

        The skin moves with the belt until friction gives way: the layer of thickness ``t`` is
        sheared, and for a nearly incompressible tissue the shear modulus is a third of the
        (small-strain) Young's modulus. It is the stick stiffness ``k_t`` of the friction law on
        this body (:func:`supportfem.solve_wearing` uses it when this law is the contact law):
        a belt pulling 0.4 kPa tangentially shears the default layer by ≈ 1.3 mm before it slips
        — the order of the skin's pre-sliding displacement (low trust, like the modulus).
        """
        t = self.default_thickness if thickness is None else check_positive(thickness, "thickness")
        return self.modulus / (3.0 * max(t, _MIN_THICKNESS))

    def scaled(self, factor: float) -> SoftTissueContact:
        """The law with every pressure multiplied by ``factor`` (the modulus scaled)."""
        f = check_positive(factor, "factor")
        return SoftTissueContact(
            modulus=self.modulus * f,
            stiffening=self.stiffening,
            onset_strain=self.onset_strain,
            cap_strain=self.cap_strain,
            default_thickness=self.default_thickness,
        )
