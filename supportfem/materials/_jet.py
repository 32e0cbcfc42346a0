"""Second-order forward-mode differentiation over the three components of ``C``.

A :class:`Jet` carries, for ``n`` quadrature points, a value ``val`` (n,), its gradient ``d``
(n, 3) and Hessian ``h`` (n, 3, 3) with respect to the independent variables
``c = (C11, C22, C12)`` of the symmetric right Cauchy–Green tensor. Membrane laws are written
once as plain arithmetic on jets; stress and the consistent tangent follow exactly, without
hand-derived second derivatives. ``C12`` counts once: ``∂W/∂c3 = 2 ∂W/∂C12`` of the symmetric
tensor derivative: the stress is ``S11 = 2 ∂W/∂c1``, ``S22 = 2 ∂W/∂c2``, ``S12 = ∂W/∂c3``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from .._typing import FloatArray

__all__ = ["Jet", "cauchy_green_jets"]

Scalar = float | FloatArray


class Jet:
    """Value, gradient and Hessian of a scalar field at ``n`` points (see module docstring)."""

    __slots__ = ("d", "h", "val")

    def __init__(self, val: FloatArray, d: FloatArray, h: FloatArray) -> None:
        self.val = val
        self.d = d
        self.h = h

    @staticmethod
    def constant(val: Scalar, n: int) -> Jet:
        v = np.broadcast_to(np.asarray(val, dtype=float), (n,)).copy()
        return Jet(v, np.zeros((n, 3)), np.zeros((n, 3, 3)))

    def __len__(self) -> int:
        return len(self.val)

    def _lift(self, other: Jet | Scalar) -> Jet:
        if isinstance(other, Jet):
            return other
        return Jet.constant(other, len(self.val))

    def __add__(self, other: Jet | Scalar) -> Jet:
        if not isinstance(other, Jet):
            return Jet(self.val + other, self.d, self.h)
        return Jet(self.val + other.val, self.d + other.d, self.h + other.h)

    __radd__ = __add__

    def __neg__(self) -> Jet:
        return Jet(-self.val, -self.d, -self.h)

    def __sub__(self, other: Jet | Scalar) -> Jet:
        # a − b is exactly a + (−b) in floating point: same numbers, one pass instead of two
        if not isinstance(other, Jet):
            return Jet(self.val - other, self.d, self.h)
        return Jet(self.val - other.val, self.d - other.d, self.h - other.h)

    def __rsub__(self, other: Jet | Scalar) -> Jet:
        if not isinstance(other, Jet):
            return Jet(other - self.val, -self.d, -self.h)
        return other - self

    def __mul__(self, other: Jet | Scalar) -> Jet:
        if not isinstance(other, Jet):
            o = np.asarray(other, dtype=float)
            return Jet(self.val * o, self.d * o[..., None], self.h * o[..., None, None])
        # in-place accumulation in the order of ``a·v + b·u + x + xᵀ``: the same numbers, fewer temporaries
        val = self.val * other.val
        d = self.d * other.val[:, None]
        d += other.d * self.val[:, None]
        cross = self.d[:, :, None] * other.d[:, None, :]
        h = self.h * other.val[:, None, None]
        h += other.h * self.val[:, None, None]
        h += cross
        h += cross if other is self else cross.transpose(0, 2, 1)
        return Jet(val, d, h)

    __rmul__ = __mul__

    def __truediv__(self, other: Jet | Scalar) -> Jet:
        if not isinstance(other, Jet):
            inverse: FloatArray = 1.0 / np.asarray(other, dtype=float)
            return self * inverse
        return self * other.reciprocal()

    def __rtruediv__(self, other: Jet | Scalar) -> Jet:
        return self.reciprocal() * other

    def __pow__(self, k: float) -> Jet:
        v = self.val
        return self.apply(v**k, k * v ** (k - 1.0), k * (k - 1.0) * v ** (k - 2.0))

    def apply(self, f: FloatArray, f1: FloatArray, f2: FloatArray) -> Jet:
        """Chain rule for a scalar function with value ``f``, first ``f1`` and second ``f2`` derivative at ``val``."""
        d = f1[:, None] * self.d
        h = f1[:, None, None] * self.h
        h += (f2[:, None] * self.d)[:, :, None] * self.d[:, None, :]
        return Jet(np.asarray(f, dtype=float), d, h)

    def map(self, fun: Callable[[FloatArray], tuple[FloatArray, FloatArray, FloatArray]]) -> Jet:
        """Apply ``fun(val) -> (f, f', f'')``."""
        return self.apply(*fun(self.val))

    def reciprocal(self) -> Jet:
        v = self.val
        return self.apply(1.0 / v, -1.0 / v**2, 2.0 / v**3)

    def log(self) -> Jet:
        v = self.val
        return self.apply(np.log(v), 1.0 / v, -1.0 / v**2)

    def exp(self) -> Jet:
        e = np.exp(self.val)
        return self.apply(e, e, e)

    def sqrt(self) -> Jet:
        s = np.sqrt(self.val)
        return self.apply(s, 0.5 / s, -0.25 / (s * self.val))

    def take(self, index: NDArray[np.int64] | NDArray[np.bool_]) -> Jet:
        """The jet restricted to a subset of points."""
        return Jet(self.val[index], self.d[index], self.h[index])


def cauchy_green_jets(c: FloatArray) -> tuple[Jet, Jet, Jet]:
    """Independent-variable jets for ``c`` (n, 3) = ``(C11, C22, C12)``."""
    n = c.shape[0]
    eye = np.eye(3)
    out = []
    for k in range(3):
        d = np.zeros((n, 3))
        d[:, k] = 1.0
        out.append(Jet(np.array(c[:, k], dtype=float), d, np.zeros((n, 3, 3))))
    del eye
    return out[0], out[1], out[2]
