"""A fabric: a membrane law plus the physical data a garment simulation needs."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .._validation import check_real, fail
from .curves import TensileCurve
from .membrane import IsotropicCurveLaw, MembraneLaw
from .orthotropic import OrthotropicCurveLaw

__all__ = ["Fabric"]


@dataclass(frozen=True)
class Fabric:
    """A knitted or woven fabric as the solver sees it.

    Attributes
    ----------
    law
        The membrane law (energy per reference area of ``C``).
    name
        Label.
    areal_density
        Mass per reference area [kg/m²] (for dynamics, :class:`~supportfem.solver.inertia.Inertia`;
        ~0.1–0.4 for belt knits; the default 0.2 is about a power net, 0.19 kg/m² in
        :mod:`supportfem.materials.library`).
    thickness
        Uncompressed thickness [m] (for reporting; the membrane has no bending stiffness).
    skin_friction
        Coulomb friction coefficient against dry skin (default solves take it when
        ``friction`` is not given).
    source
        Where the numbers come from.
    """

    law: MembraneLaw
    name: str = "fabric"
    areal_density: float = 0.2
    thickness: float = 1.0e-3
    skin_friction: float = 0.4
    source: str = ""
    curves: dict[str, TensileCurve] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.law, MembraneLaw):
            raise fail("law", "a MembraneLaw (energy_derivatives, state, reference_modulus)", type(self.law).__name__)
        check_real(self.areal_density, "areal_density", low=0.0, low_inclusive=False)
        check_real(self.thickness, "thickness", low=0.0, low_inclusive=False)
        check_real(self.skin_friction, "skin_friction", low=0.0)

    @classmethod
    def isotropic(
        cls,
        curve: TensileCurve,
        *,
        poisson: float = 0.3,
        residual_stiffness: float = 1e-3,
        name: str = "isotropic fabric",
        areal_density: float = 0.2,
        thickness: float = 1.0e-3,
        skin_friction: float = 0.4,
        source: str = "",
    ) -> Fabric:
        """An isotropic, compression-free fabric whose uniaxial response is ``curve``.

        See :class:`~supportfem.materials.membrane.IsotropicCurveLaw` for the law; ``poisson``
        is the Poisson ratio of logarithmic strains (natural width ``λ2 = λ1^−ν``).
        """
        law = IsotropicCurveLaw(curve, poisson=poisson, residual_stiffness=residual_stiffness)
        return cls(
            law=law, name=name, areal_density=areal_density, thickness=thickness,
            skin_friction=skin_friction, source=source, curves={"uniaxial": curve},
        )

    @classmethod
    def orthotropic(
        cls,
        wale: TensileCurve,
        course: TensileCurve,
        *,
        shear: TensileCurve | float | None = None,
        poisson: float | tuple[float, float] | None = None,
        areal_density: float = 0.2,
        thickness: float = 1.0e-3,
        orientation: float = 0.0,
        skin_friction: float = 0.4,
        residual_stiffness: float = 1e-3,
        wrinkle_smoothing: float = 1e-3,
        name: str = "orthotropic fabric",
        source: str = "",
    ) -> Fabric:
        """An orthotropic, compression-free knit whose wale and course strip tests are the curves.

        See :class:`~supportfem.materials.orthotropic.OrthotropicCurveLaw` for the law.

        Parameters
        ----------
        wale, course
            Uniaxial curves ``N(ε)`` [N/m] along the wale and along the course (use the same
            branch for both; the unloading branch is the one for worn pressure).
        shear
            A bias (45°) strip-test curve (:class:`TensileCurve`, reproduced exactly by the
            law's own bias test), a shear modulus ``G`` [N/m], or ``None`` for the isotropic
            estimate ``G = √(E_w E_c) / (2 (1 + ν̄))`` (knits are often softer in shear: give
            a value if known).
        poisson
            Log-strain Poisson ratios: a pair ``(ν_wc, ν_cw)`` (pull the wale / the course,
            the other direction contracts as ``λ⊥ = λ^−ν``); a single ``ν_wc`` with ``ν_cw``
            from reciprocity ``ν_cw = ν_wc E_c / E_w`` (the choice that keeps the law linear
            orthotropic at small strain); or ``None``: fitted to the curves' measured
            transverse strains where present (:meth:`TensileCurve.poisson_ratio`), else
            ``ν_wc = 0.3`` and reciprocity.
        areal_density, thickness, skin_friction
            As for :class:`Fabric` [kg/m², m, -].
        orientation
            Angle [rad] of the wale from the band's length direction ``u`` (default 0: the
            wale runs around the body).
        residual_stiffness, wrinkle_smoothing
            See :class:`~supportfem.materials.orthotropic.OrthotropicCurveLaw`.
        """
        for label, cv in (("wale", wale), ("course", course)):
            if not isinstance(cv, TensileCurve):
                raise fail(label, "a TensileCurve", type(cv).__name__)
        e_w, e_c = wale.initial_modulus, course.initial_modulus
        pair = _poisson_pair(poisson, wale, course, e_w, e_c)
        options = {"poisson": pair, "orientation": orientation, "residual_stiffness": residual_stiffness,
                   "wrinkle_smoothing": wrinkle_smoothing}
        curves = {"wale": wale, "course": course}
        law: OrthotropicCurveLaw
        if isinstance(shear, TensileCurve):
            law = OrthotropicCurveLaw.from_bias(wale, course, shear, **options)  # type: ignore[arg-type]
            curves["bias"] = shear
        else:
            if shear is None:
                nu_bar = max(0.0, 0.5 * (pair[0] + pair[1]))
                g = math.sqrt(e_w * e_c) / (2.0 * (1.0 + nu_bar))
            else:
                g = check_real(shear, "shear", low=0.0, low_inclusive=False)
            law = OrthotropicCurveLaw(wale, course, shear=g, **options)  # type: ignore[arg-type]
        return cls(
            law=law, name=name, areal_density=areal_density, thickness=thickness,
            skin_friction=skin_friction, source=source, curves=curves,
        )


def _poisson_pair(
    poisson: float | tuple[float, float] | None, wale: TensileCurve, course: TensileCurve, e_w: float, e_c: float
) -> tuple[float, float]:
    if poisson is None:
        nu_wc = wale.poisson_ratio()
        nu_cw = course.poisson_ratio()
        if nu_wc is None and nu_cw is None:
            nu_wc = 0.3
        if nu_wc is None:
            assert nu_cw is not None
            nu_wc = nu_cw * e_w / e_c
        if nu_cw is None:
            nu_cw = nu_wc * e_c / e_w
        return float(nu_wc), float(nu_cw)
    if isinstance(poisson, tuple):
        if len(poisson) != 2:
            raise fail("poisson", "a float or a pair (nu_wc, nu_cw)", poisson)
        return (check_real(poisson[0], "poisson[0]"), check_real(poisson[1], "poisson[1]"))
    nu = check_real(poisson, "poisson")
    return nu, nu * e_c / e_w
