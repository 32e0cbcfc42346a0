"""The belt as designed: its flat pattern and mesh, design zones, placement, elastic levels, the reference schemes.

* :mod:`~supportfem.design.mesh` — :class:`Band`, :class:`PatternMesh`: the flat belt and its triangle mesh
  (what the solver discretises);
* :mod:`~supportfem.design.pattern` — :class:`BeltPattern` (outline, closure, design zones);
* :mod:`~supportfem.design.placement` — :class:`Placement` (where on the body the belt line sits);
* :mod:`~supportfem.design.belt_design` — :class:`BeltDesign` (pattern + fabric + elastic field +
  placement + pre-stretch);
* :mod:`~supportfem.design.wearing` — :class:`WearingPhysics` (how a belt is worn: friction, height,
  elastic field, contact, end conditions :class:`EndLoad` / :class:`Clamp`, donning);
* :mod:`~supportfem.design.schemes` — the four reference schemes (:func:`reference_schemes`);
* :mod:`~supportfem.design.limits` — :class:`ManufacturingLimits`, :func:`manufacturing_complexity`.

A design depends on materials (the fabric, the elastic field) only; the solver wears it.
"""

from .belt_design import BeltDesign, area_mean
from .limits import ManufacturingLimits, manufacturing_complexity
from .mesh import Band, PatternMesh
from .pattern import BeltPattern, pattern_length_for
from .placement import Placement
from .schemes import (
    SCHEME_NAMES,
    control_nodes,
    field_width,
    front_enhanced_scheme,
    gradient_scheme,
    hand_gradient_levels,
    reference_schemes,
    three_zone_scheme,
    uniform_scheme,
)
from .wearing import Clamp, Donning, EndLoad, WearingPhysics

__all__ = [
    "SCHEME_NAMES",
    "Band",
    "BeltDesign",
    "BeltPattern",
    "Clamp",
    "Donning",
    "EndLoad",
    "ManufacturingLimits",
    "PatternMesh",
    "Placement",
    "WearingPhysics",
    "area_mean",
    "control_nodes",
    "field_width",
    "front_enhanced_scheme",
    "gradient_scheme",
    "hand_gradient_levels",
    "manufacturing_complexity",
    "pattern_length_for",
    "reference_schemes",
    "three_zone_scheme",
    "uniform_scheme",
]
