"""A fabric interpolated between two laws, for two-fabric grading of a pattern.

Single-fabric grading needs no law of its own: the solver scales the energy of every element
by its level, ``e_element · W`` (see :class:`~supportfem.materials.elastic_field.ElasticField`).
For a pattern that blends two *different* fabrics (say a tricot band with power-net panels),
:class:`GradedFabricLaw` gives ``W = (1 − φ) W_a + φ W_b`` with a per-point weight
``φ ∈ [0, 1]`` passed to :meth:`GradedFabricLaw.energy_derivatives`. Both laws are relaxed
separately (the mixture of relaxed energies, as for two bonded plies that wrinkle together).
Without weights it is law ``a`` and satisfies the :class:`~supportfem.materials.membrane.MembraneLaw`
protocol.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray, IntArray
from .._validation import check_array, fail
from .membrane import MembraneLaw

__all__ = ["GradedFabricLaw"]


class GradedFabricLaw:
    """``W = (1 − φ) W_a + φ W_b`` per point; ``φ`` (n,) in [0, 1] (0: fabric ``a``)."""

    def __init__(self, law_a: MembraneLaw, law_b: MembraneLaw) -> None:
        for label, law in (("law_a", law_a), ("law_b", law_b)):
            if not isinstance(law, MembraneLaw):
                raise fail(label, "a MembraneLaw", type(law).__name__)
        self.law_a, self.law_b = law_a, law_b

    @property
    def reference_modulus(self) -> float:
        return max(float(self.law_a.reference_modulus), float(self.law_b.reference_modulus))

    def _phi(self, weight: ArrayLike | None, n: int) -> FloatArray:
        if weight is None:
            return np.zeros(n)
        phi = check_array(weight, "weight", shape=(n,))
        if np.any((phi < 0.0) | (phi > 1.0)):
            raise fail("weight", "weights in [0, 1]", f"range [{phi.min():g}, {phi.max():g}]")
        return phi

    def energy_derivatives(
        self, c: FloatArray, weight: ArrayLike | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``W`` (n,), ``∂W/∂c`` (n, 3), ``∂²W/∂c²`` (n, 3, 3) at ``c`` (n, 3) with weights ``φ`` (n,)."""
        c = np.asarray(c, dtype=float)
        phi = self._phi(weight, len(c))
        wa, da, ha = self.law_a.energy_derivatives(c)
        if not np.any(phi > 0.0):
            return wa, da, ha
        wb, db, hb = self.law_b.energy_derivatives(c)
        return ((1.0 - phi) * wa + phi * wb, (1.0 - phi)[:, None] * da + phi[:, None] * db,
                (1.0 - phi)[:, None, None] * ha + phi[:, None, None] * hb)

    def state(self, c: FloatArray, weight: ArrayLike | None = None) -> IntArray:
        """The state of the dominant fabric (``a`` where ``φ < ½``)."""
        c = np.asarray(c, dtype=float)
        phi = self._phi(weight, len(c))
        sa = np.asarray(self.law_a.state(c), dtype=np.int64)
        if not np.any(phi >= 0.5):
            return sa
        return np.where(phi >= 0.5, np.asarray(self.law_b.state(c), dtype=np.int64), sa)
