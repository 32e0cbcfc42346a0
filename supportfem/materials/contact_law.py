"""Normal contact laws: pressure as a function of the signed gap.

A law gives, per unit *reference* area of the belt, the contact energy ``φ(g)`` [J/m²], the
pressure ``p = −φ'(g)`` [Pa] (≥ 0, acting along the body's outward normal) and its derivative
``dp/dg`` [Pa/m], for gaps ``g`` [m] (negative = the belt sinks into the body). The solver
reports pressure per *current* area (nodal force / current lumped area), not these values.

:class:`PenaltyContact` is a stiff linear penalty standing for a rigid body; the soft-tissue
law in :mod:`supportfem.materials.tissue` implements the same protocol.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from .._typing import FloatArray
from .._validation import check_positive

__all__ = ["NormalContactLaw", "PenaltyContact"]


@runtime_checkable
class NormalContactLaw(Protocol):
    """Pressure–gap law of the body surface.

    A law may also define ``continuation``, the factors :func:`supportfem.solve_wearing` scales
    it by in the first load steps when the caller gives none (default ``(1e-2, 1e-1, 1)``).
    """

    def evaluate(
        self, gap: FloatArray, thickness: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(φ, p, dp/dg)`` for gaps (n,) [m]; ``thickness`` (n,) [m] of tissue where relevant."""
        ...

    def scaled(self, factor: float) -> NormalContactLaw:
        """The law stiffened by ``factor`` (continuation of the first wrap uses 1e-2 → 1)."""
        ...


@dataclass(frozen=True)
class PenaltyContact:
    """Penalty law with stiffness ``k`` [Pa/m] and a smooth onset over ``onset`` = ``g₀`` [m].

    ``p = k g²/(2 g₀)`` for ``−g₀ ≤ g ≤ 0``, ``p = k (−g − g₀/2)`` for ``g < −g₀``, ``p = 0`` for
    ``g > 0``: C¹ in the gap, so Newton does not stall on nodes at the edge of the contact zone
    (a belt leaving the body tangentially). ``onset = 0`` is the plain ``p = k ⟨−g⟩``.
    A rigid body is the limit ``k → ∞``; the reported pressure (nodal force / current area) does
    not depend on ``k``, only the small penetration does. The default in
    :func:`supportfem.solve_wearing` is ``k = 100 Y / h²`` and ``g₀ = 10⁻⁴ h`` (``Y`` the fabric's
    initial modulus, ``h`` the element size): the penalty's nodal stiffness ~100× the membrane's,
    penetrations of micrometres for belt pressures.
    """

    stiffness: float
    onset: float = 0.0

    #: contact continuation of the first wrap: the band is laid on the body with no pressure yet,
    #: and a penalty 100× the membrane stiffness is too stiff a start for Newton, so the wrap is
    #: solved at 1e-2, 1e-1 and 1 times the stiffness, each from the previous solution
    continuation: ClassVar[tuple[float, ...]] = (1e-2, 1e-1, 1.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", check_positive(self.stiffness, "stiffness"))
        from .._validation import check_real

        object.__setattr__(self, "onset", check_real(self.onset, "onset", low=0.0))

    def evaluate(
        self, gap: FloatArray, thickness: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        g = np.asarray(gap, dtype=float)
        k, g0 = self.stiffness, self.onset
        pen = np.maximum(-g, 0.0)
        if g0 <= 0.0:
            return 0.5 * k * pen * pen, k * pen, np.where(g <= 0.0, -k, 0.0)
        quad = pen <= g0
        p = np.where(quad, 0.5 * k * pen * pen / g0, k * (pen - 0.5 * g0))
        phi = np.where(quad, k * pen**3 / (6.0 * g0), k * (0.5 * pen * pen - 0.5 * g0 * pen + g0 * g0 / 6.0))
        dp = np.where(quad, -k * pen / g0, -k)
        return phi, p, np.where(g <= 0.0, dp, 0.0)

    def scaled(self, factor: float) -> PenaltyContact:
        return PenaltyContact(self.stiffness * check_positive(factor, "factor"), self.onset)
