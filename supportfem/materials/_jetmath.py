"""Elementary functions on :class:`~supportfem.materials._jet.Jet` beyond its own methods.

The jets here may carry any number of independent variables (``d`` (n, k), ``h`` (n, k, k));
the constructors below build them from values.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray
from ._jet import Jet

__all__ = ["arcsin", "atan2", "constant_like", "cos", "sin", "variables"]


def variables(values: list[FloatArray]) -> list[Jet]:
    """Independent-variable jets, one per array in ``values`` (each (n,))."""
    k = len(values)
    n = len(values[0])
    out = []
    for i, v in enumerate(values):
        d = np.zeros((n, k))
        d[:, i] = 1.0
        out.append(Jet(np.array(v, dtype=float), d, np.zeros((n, k, k))))
    return out


def constant_like(value: float | FloatArray, like: Jet) -> Jet:
    """A constant jet with the shape of ``like``."""
    n = len(like.val)
    return Jet(np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy(), np.zeros_like(like.d),
               np.zeros_like(like.h))


def sin(x: Jet) -> Jet:
    s, c = np.sin(x.val), np.cos(x.val)
    return x.apply(s, c, -s)


def cos(x: Jet) -> Jet:
    s, c = np.sin(x.val), np.cos(x.val)
    return x.apply(c, -s, -c)


def arcsin(x: Jet) -> Jet:
    v = np.clip(x.val, -1.0 + 1e-15, 1.0 - 1e-15)
    one = 1.0 - v * v
    r = 1.0 / np.sqrt(one)
    return x.apply(np.arcsin(v), r, v * r / one)


def atan2(y: Jet, x: Jet) -> Jet:
    """``atan2(y, x)`` in (−π, π]; the caller keeps ``(x, y)`` away from the origin."""
    r2 = x.val * x.val + y.val * y.val
    tx, ty = -y.val / r2, x.val / r2
    txx = 2.0 * x.val * y.val / (r2 * r2)
    tyy = -txx
    txy = (y.val * y.val - x.val * x.val) / (r2 * r2)
    d = tx[:, None] * x.d + ty[:, None] * y.d
    dxdx = x.d[:, :, None] * x.d[:, None, :]
    dydy = y.d[:, :, None] * y.d[:, None, :]
    dxdy = x.d[:, :, None] * y.d[:, None, :]
    h = (tx[:, None, None] * x.h + ty[:, None, None] * y.h + txx[:, None, None] * dxdx
         + tyy[:, None, None] * dydy + txy[:, None, None] * (dxdy + dxdy.transpose(0, 2, 1)))
    return Jet(np.arctan2(y.val, x.val), d, h)
