"""How a belt is worn: the physics of a wearing solve, as a design states it.

:class:`WearingPhysics` collects what the worn state depends on besides the band, the fabric and
the body — friction, where the belt sits, its elastic field, the contact law, the end conditions of
an open band (:class:`EndLoad`, :class:`Clamp`) and how a closed band is put on (:data:`Donning`).
A :class:`~supportfem.design.belt_design.BeltDesign` builds it (:meth:`BeltDesign.physics`);
:class:`~supportfem.solver.problem.WearingProblem` and :func:`~supportfem.solver.wearing.solve_wearing`
take it. It lives in the design layer so that a design can say how it is worn without knowing the
solver.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any, Literal, Protocol

import numpy as np

from .._typing import FloatArray
from .._validation import check_array, check_choice, check_positive, check_real, fail
from ..materials.contact_law import NormalContactLaw

__all__ = ["DONNING_MODES", "Clamp", "Donning", "ElasticFieldLike", "EndCondition", "EndLoad", "WearingPhysics"]

#: how a closed band is put on: held at its placement height while it settles, or free
Donning = Literal["held", "free"]
DONNING_MODES: tuple[Donning, ...] = ("held", "free")

#: the default direction a closed band is held in while donning: the body's long axis, +z
VERTICAL: tuple[float, float, float] = (0.0, 0.0, 1.0)


class ElasticFieldLike(Protocol):
    """A level field ``e(u, v) > 0``: ``evaluate(uv)`` of (k, 2) pattern points [m] returns (k,) levels."""

    def evaluate(self, uv: FloatArray) -> FloatArray: ...


@dataclass(frozen=True)
class EndLoad:
    """A dead load of total ``force`` [N] on an end edge of an open band.

    ``direction`` (3,) is the (normalised) direction of the pull; by default the outward
    tangent of the band at that end in its initial placement.
    """

    force: float
    direction: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        check_real(self.force, "force", low=0.0)
        if self.direction is not None:
            d = check_array(self.direction, "direction", shape=(3,))
            if np.linalg.norm(d) == 0.0:
                raise fail("direction", "a non-zero vector", self.direction)


@dataclass(frozen=True)
class Clamp:
    """An end edge held at its initial position (plus ``displacement`` (3,) [m])."""

    displacement: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        check_array(self.displacement, "displacement", shape=(3,))


EndCondition = EndLoad | Clamp


@dataclass(frozen=True)
class WearingPhysics:
    """The physics of wearing a band on a body (everything but the band, fabric and body themselves).

    Attributes
    ----------
    friction
        Coulomb coefficient μ ≥ 0 between belt and skin (``None``: the fabric's ``skin_friction``).
    height
        Height [m] of the pattern's ``v = 0`` line on the body.
    elastic_field
        Level ``e(u, v) > 0`` scaling the fabric's energy (``evaluate(uv) -> levels``, taken at
        element centroids); ``None`` = 1 everywhere.
    contact
        Normal contact law; ``None``: the body's own soft tissue (``body.tissue``), else a rigid
        penalty ``k = 100 Y / h²`` with a smooth onset over ``10⁻⁴ h``
        (:func:`~supportfem.materials.default_contact.default_contact`).
    tangential_stiffness
        Stick stiffness ``k_t`` [Pa/m] of friction (``None``: the contact law's
        ``shear_stiffness()`` if it has one, else the penalty stiffness ``100 Y / h²``).
    ends
        For open bands: the two conditions at ``u = 0`` and ``u = L`` (:class:`EndLoad` or
        :class:`Clamp`); ``None`` for a closed band.
    donning
        How a closed band is put on: ``"held"`` at its placement height (the mean height of every
        pattern column along ``vertical``) while it settles without friction, then let go with
        friction taking over; ``"free"``: friction acts from the placement on, nothing is held.
    vertical
        (3,) direction the band is held in while donning (normalised by the solver).
    """

    friction: float | None = None
    height: float = 0.0
    elastic_field: ElasticFieldLike | None = None
    contact: NormalContactLaw | None = None
    tangential_stiffness: float | None = None
    ends: tuple[EndCondition, ...] | None = None
    donning: Donning = "held"
    vertical: tuple[float, float, float] = VERTICAL

    def __post_init__(self) -> None:
        if self.friction is not None:
            object.__setattr__(self, "friction", check_real(self.friction, "friction", low=0.0))
        object.__setattr__(self, "height", check_real(self.height, "height"))
        if self.elastic_field is not None and not callable(getattr(self.elastic_field, "evaluate", None)):
            raise fail("elastic_field", "an ElasticField (an object with evaluate(uv))",
                       type(self.elastic_field).__name__)
        if self.contact is not None and not isinstance(self.contact, NormalContactLaw):
            raise fail("contact", "a NormalContactLaw (PenaltyContact, SoftTissueContact, ...)",
                       type(self.contact).__name__)
        if self.tangential_stiffness is not None:
            object.__setattr__(self, "tangential_stiffness",
                               check_positive(self.tangential_stiffness, "tangential_stiffness"))
        ends: object = self.ends
        if ends is not None:
            if isinstance(ends, (str, bytes)) or not isinstance(ends, Sequence):
                raise fail("ends", "two end conditions (EndLoad or Clamp) for an open band", ends)
            for cond in ends:
                if not isinstance(cond, (EndLoad, Clamp)):
                    raise fail("ends", "EndLoad or Clamp instances", type(cond).__name__)
            object.__setattr__(self, "ends", tuple(ends))
        check_choice(self.donning, "donning", DONNING_MODES)
        up = check_array(self.vertical, "vertical", shape=(3,))
        if not np.linalg.norm(up) > 0.0:
            raise fail("vertical", "a non-zero direction", self.vertical)
        object.__setattr__(self, "vertical", (float(up[0]), float(up[1]), float(up[2])))

    def settings(self) -> dict[str, Any]:
        """Every field as ``{name: value}``: the keywords of the same physics for
        :func:`~supportfem.solver.wearing.solve_wearing` (the values themselves, not copies)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}
