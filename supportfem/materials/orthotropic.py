"""Orthotropic, compression-free large-strain membrane law built from wale and course curves.

Taut energy
-----------
In the material frame (wale ``a``, course ``b``; the wale at angle ``orientation`` from the
pattern's ``u`` axis) take the fibre log strains and the shear angle

    e1 = ½ ln C_aa,   e2 = ½ ln C_bb,   γ = arcsin(C_ab / √(C_aa C_bb))

(``γ`` is the change of the angle between wale and course, the trellising angle). With the
wale/course log-strain Poisson ratios ``ν12`` (pull the wale, the course contracts as
``e2 = −ν12 e1``) and ``ν21``, write ``s1 = e1 + ν21 e2`` and ``s2 = e2 + ν12 e1``; the wale
strip test is the line ``s2 = 0``, the course strip test the line ``s1 = 0``, and the taut
region (both fibre stresses ≥ 0 at γ = 0) the wedge ``s1, s2 ≥ 0``. Two equivalent strains

    q1² = e1² + D1 s2²,      q2² = e2² + D2 s1²

equal the pulled fibre's strain on their own strip line *and are stationary across it*
(``∂q1/∂e2 = 0`` on ``s2 = 0``). The normal energy blends the two curve energies
``Û_i(q) = U_i(e^q − 1)`` (``U_i = ∫N_i dε``) with a weight that depends only on the
direction ``θ = atan2(s2, s1)`` of the strain in the wedge:

    W_N = (1 − ω(θ)) Û1(q1) + ω(θ) Û2(q2),    ω = S(θ / (π/2)),

``S`` the quintic smooth step (``S' = S'' = 0`` at both ends; ω returns to 0 smoothly through
the doubly compressed quadrant so ``W_N`` is C² away from the origin). On the wale line
``ω = ω' = 0``, hence ``W = Û1(e1)``, ``∂W/∂e2 = 0`` (free width) and the nominal force
``∂W/∂λ = N1(λ − 1)`` *exactly*; likewise along the course. Generalising the isotropic law of
:mod:`~supportfem.materials.membrane` (which is the case ν12 = ν21, D = 1/(1 − ν²)), the
constants

    D1 = (E2 + ν21² E1) / (E1 (1 − ν12² ν21²)),   D2 = (E1 + ν12² E2) / (E2 (1 − ν12² ν21²))

make both branches share the Hessian of linear orthotropic elasticity at zero strain when the
Poisson ratios are reciprocal (``ν21 E1 = ν12 E2``, Maxwell–Betti); then ``Û2(q2) − Û1(q1) =
O(|e|³)`` and the blend is C² at the origin too, i.e. the small-strain law *is* linear
orthotropic elasticity. Non-reciprocal pairs are accepted (knits are reported with apparent
Poisson ratios that are not); the uniaxial round trips stay exact but the zero-strain tangent
then depends on the strain direction. The shear energy ``Ψ(γ)`` is added: ``½ G γ²`` for a
modulus ``G`` [N/m], or a curve ``Ψ'(γ) = τ(γ)`` identified from a bias (45°) strip test so
that the simulated bias test reproduces its data points exactly (:mod:`~supportfem.materials._bias`).

Relaxation and residual stiffness: :mod:`~supportfem.materials._tension_field` (the wrinkle
direction of an anisotropic membrane is solved for, not taken from the principal strains).
The taut energy (:mod:`~supportfem.materials._orthotropic_taut`) is written once on jets
(:meth:`OrthotropicTaut.__call__`, the reference) and once with its chain rule spelled out on
plain arrays (:meth:`OrthotropicTaut.derivatives`, :meth:`OrthotropicTaut.line`), which the
relaxation uses: the same numbers up to round-off, several times faster on the few hundred points
of a belt (tests/test_relax_speed_equivalence.py).

Limits: the free width follows ``λ⊥ = λ^−ν`` with a constant log-strain Poisson ratio per
direction (a strain-dependent contraction is not represented); the shear energy does not
depend on the fibre strains (no tension–shear coupling); as for the isotropic law, large
Poisson ratios (ν ≳ 0.7) make the taut energy lose convexity in strongly biaxial states
(≳ 30 % both ways), which belts rarely reach.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray, IntArray
from .._validation import check_real, fail
from ._bias import shear_curve_from_bias
from ._orthotropic_taut import OrthotropicTaut, _Shear
from ._tension_field import Relaxed, classify, relax
from .curves import TensileCurve

__all__ = ["OrthotropicCurveLaw"]


class OrthotropicCurveLaw:
    """Orthotropic, compression-free membrane law reproducing a wale and a course curve exactly.

    See the module docstring for the energy and :mod:`~supportfem.materials._tension_field`
    for the relaxation. Satisfies :class:`~supportfem.materials.membrane.MembraneLaw`.

    Parameters
    ----------
    wale, course
        Uniaxial curves ``N(ε)`` [N/m] along the wale and along the course.
    shear
        The shear modulus ``G`` [N/m] (``Ψ = ½Gγ²``), or a ready shear curve ``τ(γ)``
        (:class:`TensileCurve` with γ [rad] as "strain" and τ [N/m] as "force"; build one from a
        bias test with :meth:`from_bias`).
    poisson
        ``(ν12, ν21)``: log-strain Poisson ratios of the wale test (course contraction) and of
        the course test; each in (−1, 2) with ``|ν12 ν21| < 1``.
    orientation
        Angle [rad] of the wale from the pattern's ``u`` axis (0: wale runs around the body).
    residual_stiffness
        ``k`` in [0, 0.1], default 1e-3: relative stiffness kept in compressed directions.
    wrinkle_smoothing
        Strain width ``δ``, 0 (off) or in [1e-8, 0.05], default 1e-3, of the C² transition between the taut
        and the relaxed energy (see :mod:`~supportfem.materials._tension_field`); the fabric
        carries a compression of order ``δ Y`` before it wrinkles. Strip tests stay exact.
    """

    def __init__(
        self,
        wale: TensileCurve,
        course: TensileCurve,
        *,
        shear: float | TensileCurve,
        poisson: tuple[float, float],
        orientation: float = 0.0,
        residual_stiffness: float = 1e-3,
        wrinkle_smoothing: float = 1e-3,
    ) -> None:
        for label, cv in (("wale", wale), ("course", course)):
            if not isinstance(cv, TensileCurve):
                raise fail(label, "a TensileCurve", type(cv).__name__)
        if isinstance(shear, TensileCurve):
            sh = _Shear(curve=shear)
        else:
            sh = _Shear(modulus=check_real(shear, "shear", low=0.0, low_inclusive=False))
        if not (isinstance(poisson, tuple) and len(poisson) == 2):
            raise fail("poisson", "a pair (nu12, nu21)", poisson)
        nu12 = check_real(poisson[0], "poisson[0]", low=-1.0, high=2.0, low_inclusive=False, high_inclusive=False)
        nu21 = check_real(poisson[1], "poisson[1]", low=-1.0, high=2.0, low_inclusive=False, high_inclusive=False)
        if abs(nu12 * nu21) >= 1.0:
            raise fail("poisson", "a pair with |nu12 * nu21| < 1 (positive-definite stiffness)", poisson)
        self.orientation = check_real(orientation, "orientation")
        self.residual_stiffness = check_real(residual_stiffness, "residual_stiffness", low=0.0, high=0.1)
        self.wrinkle_smoothing = check_real(wrinkle_smoothing, "wrinkle_smoothing", low=0.0, high=0.05)
        if 0.0 < self.wrinkle_smoothing < 1e-8:  # its energy scale E δ²/2 would underflow to 0
            raise fail("wrinkle_smoothing", "0 (off) or a strain width in [1e-8, 0.05]", wrinkle_smoothing)
        self.wale, self.course = wale, course
        self.shear = shear
        self.poisson = (nu12, nu21)
        self.taut = OrthotropicTaut(wale, course, sh, nu12, nu21, self.orientation)
        self._modulus = max(wale.initial_modulus, course.initial_modulus)

    @classmethod
    def from_bias(
        cls,
        wale: TensileCurve,
        course: TensileCurve,
        bias: TensileCurve,
        *,
        poisson: tuple[float, float],
        orientation: float = 0.0,
        residual_stiffness: float = 1e-3,
        wrinkle_smoothing: float = 1e-3,
    ) -> OrthotropicCurveLaw:
        """The law whose 45° (bias) strip test reproduces ``bias`` at its data points."""
        probe = cls(wale, course, shear=1.0, poisson=poisson, orientation=0.0, residual_stiffness=0.0)
        tau = shear_curve_from_bias(probe.taut, bias)
        return cls(wale, course, shear=tau, poisson=poisson, orientation=orientation,
                   residual_stiffness=residual_stiffness, wrinkle_smoothing=wrinkle_smoothing)

    # -- MembraneLaw ---------------------------------------------------------------------
    @property
    def reference_modulus(self) -> float:
        """The larger initial modulus of the two curves [N/m]."""
        return self._modulus

    @property
    def reciprocal(self) -> bool:
        """Whether ``ν21 E1 = ν12 E2`` (within 1 %), i.e. the law is C² at zero strain."""
        e1, e2 = self.wale.initial_modulus, self.course.initial_modulus
        nu12, nu21 = self.poisson
        return abs(nu21 * e1 - nu12 * e2) <= 0.01 * max(abs(nu21 * e1), abs(nu12 * e2), 1e-300)

    def _relax(self, c: FloatArray) -> Relaxed:
        return relax(self.taut, c, modulus=self._modulus, residual=self.residual_stiffness,
                     smoothing=self.wrinkle_smoothing)

    def relaxed(self, c: FloatArray) -> Relaxed:
        """The full relaxation record: state, wrinkling strain β and wrinkle angle ψ, the taut
        state ``c'`` carrying the energy (:class:`~supportfem.materials._tension_field.Relaxed`)."""
        c = np.asarray(c, dtype=float)
        out = self._relax(c)
        self._check_ranges(out.c_eff, out.state)
        return out

    def energy_derivatives(
        self, c: FloatArray, *, check_range: bool = True
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``W`` (n,), ``∂W/∂c`` (n, 3), ``∂²W/∂c²`` (n, 3, 3) at ``c`` (n, 3) = (C11, C22, C12).

        ``check_range=False`` skips the curves' extrapolation policy (for trial states inside
        an iteration; check the converged state once with the default).
        """
        c = np.asarray(c, dtype=float)
        out = self._relax(c)
        if check_range:
            self._check_ranges(out.c_eff, out.state)
        return out.w, out.dw, out.ddw

    def state(self, c: FloatArray) -> IntArray:
        """(n,) TAUT (0), WRINKLED (1) or SLACK (2)."""
        c = np.asarray(c, dtype=float)
        return classify(self.taut.derivatives(c)[1], c)  # the evaluation ``relax`` classifies with

    def taut_energy(self, c: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The unrelaxed energy and derivatives (diagnostics; carries compression)."""
        return self.taut.derivatives(np.asarray(c, dtype=float))

    def _check_ranges(self, c_eff: FloatArray, state: IntArray) -> None:
        rows = state != 2
        if not np.any(rows):
            return
        q1, q2, w, g = self.taut.measures(c_eff[rows])
        self.wale.check_range(np.expm1(q1[w < 1.0 - 1e-9]), stacklevel=4)
        self.course.check_range(np.expm1(q2[w > 1e-9]), stacklevel=4)
        if isinstance(self.shear, TensileCurve):
            self.shear.check_range(g, stacklevel=4)

    # -- strip-test shortcuts ----------------------------------------------------------------
    def natural_width_stretch(self, stretch: float | FloatArray, *, axis: str = "wale") -> FloatArray:
        """Free transverse stretch ``λ^−ν`` of a strip pulled along ``axis`` ("wale" or "course")."""
        nu = self.poisson[0] if _axis(axis) == "wale" else self.poisson[1]
        width_stretch: FloatArray = np.asarray(stretch, dtype=float) ** (-nu)
        return width_stretch

    def uniaxial_tension(self, stretch: float | FloatArray, *, axis: str = "wale") -> FloatArray:
        """Cauchy tension per *current* width ``T = N(λ − 1) / λ_⊥`` [N/m] of a free strip along ``axis``.

        With the wale around the body (``orientation = 0``) a band on a cylinder of radius
        ``R`` presses with ``p = T / R`` (Laplace).
        """
        lam = np.asarray(stretch, dtype=float)
        curve = self.wale if _axis(axis) == "wale" else self.course
        return np.asarray(curve.force(lam - 1.0) / self.natural_width_stretch(lam, axis=axis))

    def __repr__(self) -> str:
        g = "curve" if isinstance(self.shear, TensileCurve) else f"{float(self.shear):g} N/m"
        return (f"OrthotropicCurveLaw(E_wale={self.wale.initial_modulus:g}, E_course={self.course.initial_modulus:g}, "
                f"shear={g}, poisson={self.poisson}, orientation={self.orientation:g})")


def _axis(axis: str) -> str:
    if axis not in ("wale", "course"):
        raise fail("axis", "'wale' or 'course'", axis)
    return axis
