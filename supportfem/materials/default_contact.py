"""The contact law a body gets when the caller names none: its own tissue, else a rigid penalty.

A body says what it is made of through an optional ``tissue`` attribute: a normal contact law
of its soft layer (a :class:`~supportfem.bodies.triangulated.TriangulatedBody` with a
``tissue_thickness`` — the :class:`~supportfem.bodies.torso.PregnantTorso`, its posed bodies, a
scan read with a thickness — has :class:`~supportfem.materials.tissue.SoftTissueContact`), or
``None`` / no such attribute for a rigid body (the analytic verification bodies
:class:`~supportfem.bodies.analytic.Cylinder`, :class:`~supportfem.bodies.analytic.EllipticCylinder`,
:class:`~supportfem.bodies.analytic.Cone`, a triangulated body without tissue). A rigid body gets
the penalty law ``k = 100 Y / h²`` with a smooth onset over ``10⁻⁴ h`` (``Y`` the fabric's
reference modulus [N/m], ``h`` the element size [m]).
"""

from __future__ import annotations

from typing import Any

from .._validation import check_positive, fail
from .contact_law import NormalContactLaw, PenaltyContact

__all__ = ["PENALTY_FACTOR", "PENALTY_ONSET", "body_tissue", "default_contact", "penalty_stiffness"]

#: the rigid penalty ``k = PENALTY_FACTOR · Y / h²``: a belt of tension ``~Y`` on a radius ``R`` presses
#: ``p ~ Y / R`` and sinks ``p / k ~ h² / (PENALTY_FACTOR · R)`` into the body (below 0.1 mm at the
#: study's element sizes; the reported pressure does not depend on ``k``), with well-conditioned tangents
PENALTY_FACTOR = 100.0
#: width of the penalty's smooth (C¹) onset, in ``h``: far below any gap the solution resolves
PENALTY_ONSET = 1e-4


def penalty_stiffness(reference_modulus: float, element_size: float) -> float:
    """Stiffness ``k = 100 Y / h²`` [Pa/m] of the rigid-body penalty (``Y`` [N/m], ``h`` [m])."""
    return PENALTY_FACTOR * check_positive(reference_modulus, "reference_modulus") / check_positive(
        element_size, "element_size") ** 2


def body_tissue(body: Any) -> NormalContactLaw | None:
    """The contact law of the body's soft tissue (its ``tissue`` attribute), or ``None`` for a rigid body."""
    law = getattr(body, "tissue", None)
    if law is None:
        return None
    if not (callable(getattr(law, "evaluate", None)) and callable(getattr(law, "scaled", None))):
        raise fail("body", "a body whose 'tissue' is a contact law (with evaluate and scaled) or None",
                   type(law).__name__)
    out: NormalContactLaw = law
    return out


def default_contact(body: Any, *, element_size: float, reference_modulus: float) -> NormalContactLaw:
    """The contact law :func:`~supportfem.solver.wearing.solve_wearing` uses when given none.

    Parameters
    ----------
    body
        The body; its ``tissue`` law if it has one (see the module docstring).
    element_size
        Belt element size ``h`` [m].
    reference_modulus
        The fabric's reference modulus ``Y`` [N/m].

    Returns
    -------
    NormalContactLaw
        ``body.tissue``, or :class:`~supportfem.materials.contact_law.PenaltyContact` with
        ``k = 100 Y / h²`` and ``onset = 10⁻⁴ h`` for a rigid body.
    """
    law = body_tissue(body)
    if law is not None:
        return law
    h = check_positive(element_size, "element_size")
    return PenaltyContact(penalty_stiffness(reference_modulus, h), onset=PENALTY_ONSET * h)
