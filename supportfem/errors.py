"""The exception hierarchy of supportfem.

Every exception the library raises on purpose derives from :class:`SupportFemError`
*and* from the builtin type a caller would expect, so ``except ValueError`` keeps
working for code that does not know supportfem:

===============================  =====================  =========================================
exception                        builtin base           raised when
===============================  =====================  =========================================
:class:`InvalidInputError`       :class:`ValueError`    an argument is out of range / malformed
:class:`JournalMismatchError`    :class:`ValueError`    a journal holds a run with other settings
:class:`UnknownNameError`        :class:`KeyError`      a name is not in a library (lists close names)
:class:`ConvergenceError`        :class:`RuntimeError`  Newton failed; carries the history
:class:`NonFiniteError`          :class:`RuntimeError`  NaN/inf in a solve (a ConvergenceError)
:class:`MeshReadError`           :class:`OSError`       a body scan cannot be read
:class:`MissingDependencyError`  :class:`ImportError`   an optional extra is not installed
===============================  =====================  =========================================

Warnings: :class:`ExtrapolationWarning` (a tensile curve is evaluated beyond its last data
point) and :class:`SupportFemWarning` (base class).
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = [
    "ConvergenceError",
    "ExtrapolationWarning",
    "InvalidInputError",
    "JournalMismatchError",
    "MeshReadError",
    "MissingDependencyError",
    "NonFiniteError",
    "PerformanceWarning",
    "SupportFemError",
    "SupportFemWarning",
    "UnknownNameError",
]


class SupportFemError(Exception):
    """Base class of every exception raised on purpose by supportfem."""


class InvalidInputError(SupportFemError, ValueError):
    """An argument has the wrong type, shape or value.

    The message names the argument, what was expected and what was received.
    """


class JournalMismatchError(InvalidInputError):
    """A run journal (a study's resume log) was written with other settings than the current run's.

    Attributes
    ----------
    differences
        One line per differing setting: ``"name: <journal value> in the journal, <value> now"``.
    """

    def __init__(self, message: str, *, differences: Sequence[str] = ()) -> None:
        self.differences = [str(d) for d in differences]
        super().__init__(message)


class ConvergenceError(SupportFemError, RuntimeError):
    """The nonlinear solver did not converge.

    Attributes
    ----------
    residual_history
        Residual norms [N] of every Newton iteration of the failed load step.
    load_step
        Index of the load step (0-based) that failed.
    remedy
        A suggestion of what to change.
    """

    def __init__(
        self,
        message: str,
        *,
        residual_history: Sequence[float] = (),
        load_step: int = -1,
        remedy: str = "",
    ) -> None:
        self.residual_history = [float(r) for r in residual_history]
        self.load_step = int(load_step)
        self.remedy = remedy
        full = message
        if remedy:
            full = f"{message} Remedy: {remedy}"
        super().__init__(full)


class NonFiniteError(ConvergenceError):
    """A NaN or an infinity appeared in a solve (a :class:`ConvergenceError`).

    Attributes
    ----------
    quantity
        What was not finite, e.g. ``"membrane residual"``, ``"contact force"``, ``"tangent"``,
        ``"energy"``.
    iteration
        The Newton iteration (1-based) at whose start state it appeared, 0 for the start of the
        load step, -1 if unknown.
    """

    def __init__(
        self,
        message: str,
        *,
        quantity: str = "",
        iteration: int = -1,
        residual_history: Sequence[float] = (),
        load_step: int = -1,
        remedy: str = "",
    ) -> None:
        self.quantity = str(quantity)
        self.iteration = int(iteration)
        super().__init__(message, residual_history=residual_history, load_step=load_step, remedy=remedy)


class UnknownNameError(SupportFemError, KeyError):
    """A name (a library fabric, …) is not known; the message lists the close names.

    A :class:`KeyError`, so ``except KeyError`` and ``Mapping.get`` keep working. Unlike a bare
    ``KeyError`` its ``str()`` is the plain message, not its ``repr``.

    Attributes
    ----------
    name
        The name that was asked for.
    close
        Known names close to it (best first), possibly empty.
    """

    def __init__(self, message: str, *, name: str = "", close: Sequence[str] = ()) -> None:
        self.name = name
        self.close = [str(c) for c in close]
        super().__init__(message)

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class MeshReadError(SupportFemError, OSError):
    """A surface mesh file could not be read or is not a usable body surface."""


class MissingDependencyError(SupportFemError, ImportError):
    """An optional dependency (a pip extra) is not installed."""


class SupportFemWarning(UserWarning):
    """Base class of supportfem's warnings."""


class ExtrapolationWarning(SupportFemWarning):
    """A tensile curve was evaluated beyond its measured strain range."""


class PerformanceWarning(SupportFemWarning):
    """A solve runs on a slow code path; installing an extra or choosing an option makes it faster.

    Results are not affected, only the time they take (see :mod:`supportfem.solver.performance`).
    """
