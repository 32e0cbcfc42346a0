"""The performance warning: a large problem on a slow code path, said once per process per reason.

:class:`PerformanceWarning` is a :class:`~supportfem.errors.SupportFemWarning` (so a
:class:`UserWarning`): results are not affected, only the time they take. :func:`warn_once` emits
it at most once per process for each ``reason`` (a short key such as ``"superlu-large"``), whatever
the warning filters say — a study of hundreds of solves reports its slow path once, not per solve.
The library never changes the warning filters; silence it with
``warnings.filterwarnings("ignore", category=PerformanceWarning)``.

:data:`LARGE_PROBLEM_DOFS` is the size from which the default SuperLU path is warned about when
pypardiso (the ``fast`` extra) is not installed: from about 30 000 unknowns (a belt of ~20 000
triangles) on, a SuperLU factorisation of the wrap matrices costs more than twice PARDISO's, and
the gap grows with the mesh (time per Newton iteration ∝ N^1.66 with SuperLU, N^1.26 with PARDISO).
The comparison study's meshes (≈ 3 000 unknowns at 1.5 cm) stay far below it.
"""

from __future__ import annotations

import warnings

from ..errors import PerformanceWarning

__all__ = ["LARGE_PROBLEM_DOFS", "PerformanceWarning", "warn_once"]

#: unknowns from which a SuperLU solve without pypardiso installed is warned about
LARGE_PROBLEM_DOFS = 30_000

_warned: set[str] = set()


def warn_once(reason: str, message: str, *, stacklevel: int = 3) -> bool:
    """Emit ``message`` as a :class:`PerformanceWarning` unless ``reason`` was warned about before.

    Returns whether the warning was emitted. The record of reasons lives for the process.
    """
    if reason in _warned:
        return False
    _warned.add(reason)
    warnings.warn(message, PerformanceWarning, stacklevel=stacklevel)
    return True
