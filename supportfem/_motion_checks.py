"""The checks of :func:`supportfem.motion.solve_motion`'s inputs, and the digests that key its journal.

Every check runs before any solve and raises :class:`~supportfem.errors.InvalidInputError`
naming the argument.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._typing import FloatArray
from ._validation import check_array, fail
from .bodies.triangulated import TriangulatedBody
from .solver.inertia import Inertia

__all__: list[str] = []


def _check_times(times: ArrayLike) -> FloatArray:
    t = check_array(times, "times", ndim=1, min_len=1)
    dt = np.diff(t)
    if np.any(~(dt > 0.0)):
        k = int(np.argmax(~(dt > 0.0)))
        raise fail("times", "strictly increasing times (every time step dt > 0)",
                   f"dt = {dt[k]:g} s between frames {k} and {k + 1}")
    return t


def _check_bodies(bodies: Iterable[Any], n: int) -> list[TriangulatedBody]:
    if isinstance(bodies, TriangulatedBody) or not isinstance(bodies, Iterable):
        raise fail("bodies", "a sequence or iterator of TriangulatedBody (one per time)", type(bodies).__name__)
    out = list(bodies)
    if len(out) == 0:
        raise fail("bodies", "a non-empty sequence of TriangulatedBody", "an empty sequence")
    if len(out) != n:
        raise fail("times", f"one time per body ({len(out)} bodies)", f"{n} times")
    first = out[0]
    if not isinstance(first, TriangulatedBody):
        raise fail("bodies[0]", "a TriangulatedBody", type(first).__name__)
    for k, b in enumerate(out):
        if not isinstance(b, TriangulatedBody):
            raise fail(f"bodies[{k}]", "a TriangulatedBody", type(b).__name__)
        if b.triangles.shape != first.triangles.shape or not np.array_equal(b.triangles, first.triangles):
            raise fail(f"bodies[{k}]", f"the triangulation of bodies[0] ({first.n_vertices} vertices, "
                       f"{first.n_triangles} triangles)", f"{b.n_vertices} vertices, {b.n_triangles} triangles")
    return out


def _check_inertia(inertia: Any) -> Inertia | None:
    if isinstance(inertia, Inertia):
        return inertia
    if isinstance(inertia, (bool, np.bool_)):
        return Inertia() if inertia else None
    raise fail("inertia", "True, False or an Inertia", inertia)


def _sha(*arrays: Any) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(np.asarray(a)).tobytes() if not isinstance(a, str) else a.encode())
    return h.hexdigest()[:16]
