"""The package's one smooth step: ``S(t)`` clamped to [0, 1], with ``S′`` and ``S″`` on request.

``S`` rises from 0 at ``t ≤ 0`` to 1 at ``t ≥ 1``; ``t`` is dimensionless (the caller scales its
variable, and divides the derivatives by the scale: ``d/dx S((x − a)/w) = S′/w``, ``S″/w²``).

Two degrees, because two kinds of caller need different smoothness:

* ``degree=5`` (the default), the quintic ``S = 10t³ − 15t⁴ + 6t⁵``: ``S′`` and ``S″`` vanish at
  both ends, so the clamped step is C². Every step inside an energy the Newton solver
  differentiates twice needs this (the wrinkling blend of the membrane laws, the taut-branch
  weight of the orthotropic law): with a C¹ step the Hessian would jump where the step begins or
  ends. The skinning weights of :mod:`~supportfem.bodies.skeleton` use it too, so a posed surface
  has continuous curvature and the contact normals computed on it stay continuous.
* ``degree=3``, the cubic ``S = 3t² − 2t³``: C¹ (``S′`` vanishes at the ends, ``S″`` jumps from
  ±6 to 0). The flat belt pattern's width and edge transitions use it
  (:class:`~supportfem.design.pattern.BeltPattern`): a cut fabric edge only needs a continuous
  tangent, nothing differentiates the pattern outline twice, and the cubic has the gentler
  steepest slope for a given transition length (1.5 against the quintic's 1.875), so the edge
  turns less sharply. Every belt's geometry, and so every result, is defined with it.

Both are antisymmetric about ``t = ½`` (``S(½) = ½``, ``S(1 − t) = 1 − S(t)``).
"""

from __future__ import annotations

from typing import Literal, overload

import numpy as np
from numpy.typing import ArrayLike

from ._typing import FloatArray

__all__ = ["Degree", "smoothstep"]

Degree = Literal[3, 5]
"""The polynomial degree of the step: 3 (C¹ cubic) or 5 (C² quintic)."""

_DEGREES: frozenset[int] = frozenset((3, 5))


@overload
def smoothstep(t: ArrayLike, *, degree: Degree = 5, derivatives: Literal[False] = False) -> FloatArray: ...


@overload
def smoothstep(
    t: ArrayLike, *, degree: Degree = 5, derivatives: Literal[True]
) -> tuple[FloatArray, FloatArray, FloatArray]: ...


def smoothstep(
    t: ArrayLike, *, degree: Degree = 5, derivatives: bool = False
) -> FloatArray | tuple[FloatArray, FloatArray, FloatArray]:
    """The clamped smooth step ``S(t)`` (array of the shape of ``t``, dimensionless).

    Parameters
    ----------
    t
        Where to evaluate (any shape, dimensionless); values outside [0, 1] give 0 or 1.
    degree
        ``5``: quintic ``10t³ − 15t⁴ + 6t⁵`` (C²); ``3``: cubic ``3t² − 2t³`` (C¹). See the module
        docstring for which caller needs which.
    derivatives
        ``False``: ``S`` only. ``True``: ``(S, S′, S″)`` with the derivatives w.r.t. ``t``, zero
        outside the open interval (0, 1) (where the clamped step is constant).
    """
    if degree not in _DEGREES:
        from .errors import InvalidInputError

        raise InvalidInputError(f"The 'degree' parameter of smoothstep must be 3 or 5. Got {degree!r} instead.")
    x = np.asarray(t, dtype=float)
    tc = np.clip(x, 0.0, 1.0)
    if degree == 5:
        s = tc**3 * (10.0 - 15.0 * tc + 6.0 * tc * tc)
    else:
        s = tc * tc * (3.0 - 2.0 * tc)
    value: FloatArray = np.asarray(s, dtype=float)
    if not derivatives:
        return value
    one_t = 1.0 - tc
    if degree == 5:
        s1 = 30.0 * tc**2 * one_t**2
        s2 = 60.0 * tc * one_t * (1.0 - 2.0 * tc)
    else:
        s1 = 6.0 * tc * one_t
        s2 = 6.0 - 12.0 * tc
    inside = (x > 0.0) & (x < 1.0)
    d1: FloatArray = np.where(inside, s1, 0.0)
    d2: FloatArray = np.where(inside, s2, 0.0)
    return value, d1, d2
