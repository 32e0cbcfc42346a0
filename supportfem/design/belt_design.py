"""A belt design: a pattern, a fabric, a graded elastic field, a placement and a pre-stretch.

A :class:`BeltDesign` is what a study wears on a body. Its elastic field ``α(u, v)`` (a
dimensionless level multiplying the fabric's membrane energy, see
:class:`supportfem.materials.elastic_field.ElasticField`) is what distinguishes the reference
schemes of :mod:`~supportfem.design.schemes`; :mod:`~supportfem.design.limits` says what can be
manufactured.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._typing import FloatArray
from .._validation import check_real, fail
from ..materials.default_contact import body_tissue
from ..materials.elastic_field import ElasticField
from ..materials.fabric import Fabric
from ..materials.tissue import SoftTissueContact
from .mesh import PatternMesh
from .pattern import BeltPattern
from .placement import Placement
from .wearing import WearingPhysics

__all__ = ["BeltDesign", "area_mean"]





def area_mean(pattern: BeltPattern, elastic_field: Any) -> float:
    """Area-weighted mean ``(1/A) ∫ α dA`` of a field over the pattern (dimensionless).

    Tensor Gauss quadrature (:meth:`BeltPattern.integrate`) split at the pattern's breakpoints,
    which include the zone boundaries where the sharp schemes jump, so it is exact for them.
    """
    return pattern.integrate(lambda p: np.asarray(elastic_field.evaluate(p), dtype=float),
                             pieces=128) / pattern.area()


class _ClosureScaled:
    """``evaluate(uv)`` of a design's field times the closure stiffness inside the closure zone."""

    def __init__(self, pattern: BeltPattern, base: Any) -> None:
        self.pattern = pattern
        self.base = base

    def evaluate(self, uv: FloatArray) -> FloatArray:
        pts = np.asarray(uv, dtype=float)
        level = np.asarray(self.base.evaluate(pts), dtype=float)
        if self.pattern.has_closure_zone:
            closure = self.pattern.zone_names.index("closure")
            inside = self.pattern.zone_ids(pts[:, 0]) == closure
            level = np.where(inside, level * self.pattern.closure_stiffness, level)
        return level


@dataclass(frozen=True)
class BeltDesign:
    """A belt ready to wear: pattern + fabric + elastic field + pre-stretch (+ placement).

    Attributes
    ----------
    pattern
        The flat pattern; its loop length is meant to be ``girth / (1 + prestretch)`` of the body
        it is worn on (:meth:`BeltPattern.for_body`).
    fabric
        The base fabric (level 1).
    elastic_field
        The designed level field ``α(u, v)`` on the pattern.
    prestretch
        Hoop pre-strain the closure sets (dimensionless, ≥ 0), the pattern was sized for.
    name
        Label (the scheme name for the reference schemes).
    placement
        Where the belt sits (:class:`Placement`).
    """

    pattern: BeltPattern
    fabric: Fabric
    elastic_field: ElasticField
    prestretch: float
    name: str = "design"
    placement: Placement = field(default_factory=Placement)

    def __post_init__(self) -> None:
        if not isinstance(self.pattern, BeltPattern):
            raise fail("pattern", "a BeltPattern", type(self.pattern).__name__)
        if not isinstance(self.fabric, Fabric):
            raise fail("fabric", "a Fabric", type(self.fabric).__name__)
        if not callable(getattr(self.elastic_field, "evaluate", None)):
            raise fail("elastic_field", "an ElasticField (with evaluate(uv))", type(self.elastic_field).__name__)
        object.__setattr__(self, "prestretch", check_real(self.prestretch, "prestretch", low=0.0, high=1.0))
        if not isinstance(self.name, str):
            raise fail("name", "a string", self.name)
        if not isinstance(self.placement, Placement):
            raise fail("placement", "a Placement", type(self.placement).__name__)

    def mesh(self, element_size: float) -> PatternMesh:
        """The pattern's triangulation (:meth:`BeltPattern.mesh`)."""
        return self.pattern.mesh(element_size)

    @property
    def solver_field(self) -> _ClosureScaled:
        """The level the solver applies: the designed field, times ``closure_stiffness`` in the closure zone."""
        return _ClosureScaled(self.pattern, self.elastic_field)

    def element_levels(self, pattern_mesh: PatternMesh) -> FloatArray:
        """(n_elements,) solver levels at the element centroids ``(u, v)`` of ``pattern_mesh``."""
        m = pattern_mesh.mesh
        centroids = m.p[:, m.t].mean(axis=1).T
        return self.solver_field.evaluate(centroids)

    def mean_level(self) -> float:
        """Area-weighted mean of the designed field over the pattern (closure factor excluded)."""
        return area_mean(self.pattern, self.elastic_field)

    def belt_height(self, landmarks: Any) -> float:
        """Height [m] of the pattern's ``v = 0`` line on a body (:meth:`Placement.belt_height`)."""
        return self.placement.belt_height(landmarks, self.pattern)

    def physics(self, landmarks: Any, *, tissue: SoftTissueContact | None = None) -> WearingPhysics:
        """How this design is worn on a body: :class:`~supportfem.design.wearing.WearingPhysics` with
        the belt height from the landmarks, the solver's elastic field and the soft-tissue contact law.

        The contact law is ``tissue`` if given, else the body's own (``landmarks.tissue``, what the
        solver uses by default — a :class:`~supportfem.bodies.torso.PregnantTorso` has
        :class:`~supportfem.materials.tissue.SoftTissueContact` with its documented parameters),
        else, for a body that does not say what it is made of, that same default law (a belt is worn
        on a person). Its shear stiffness becomes the friction's stick stiffness.
        """
        if tissue is not None and not isinstance(tissue, SoftTissueContact):
            raise fail("tissue", "a SoftTissueContact", type(tissue).__name__)
        law = tissue if tissue is not None else body_tissue(landmarks)
        if law is None:
            law = SoftTissueContact()
        return WearingPhysics(height=self.belt_height(landmarks), elastic_field=self.solver_field, contact=law)

    def wear_kwargs(self, landmarks: Any, *, tissue: SoftTissueContact | None = None) -> dict[str, Any]:
        """Deprecated: ``solve_wearing(..., physics=design.physics(landmarks))``.

        The ``height``, ``elastic_field`` and ``contact`` of :meth:`physics` as keywords.
        """
        warnings.warn("BeltDesign.wear_kwargs is deprecated: use physics=design.physics(landmarks)",
                      DeprecationWarning, stacklevel=2)
        p = self.physics(landmarks, tissue=tissue)
        return {"height": p.height, "elastic_field": p.elastic_field, "contact": p.contact}
