"""Pluggable sparse linear solvers for the Newton systems: the names, the default and the factory.

A solver is a callable ``solve(A, b) -> x`` (``A`` a square CSR matrix, ``b`` (n,)) raising
:class:`LinearSolveError` when ``A`` is singular or the solve failed (Newton then raises its
shift); every direct solve checks its residual (:mod:`supportfem.solver._linear`).
:func:`get_linear_solver` returns a *fresh* solver per call; the direct solvers are small
stateful objects that keep what depends only on the sparsity pattern (the fill-reducing ordering,
PARDISO's symbolic analysis) and redo it only when the pattern of ``A`` changes — the Newton
matrices of one wrap share one pattern (the membrane's 3×3 node blocks plus the diagonal).

* ``"superlu"`` (always available): :class:`~supportfem.solver.superlu.SuperLUSolver`.
* ``"pardiso"``: :class:`~supportfem.solver.pardiso.PardisoSolver`, MKL PARDISO through the
  optional ``pypardiso`` package (``pip install supportfem[fast]``).
* ``"auto"`` (:data:`DEFAULT_LINEAR_SOLVER`): PARDISO when pypardiso is installed, else SuperLU —
  exactly the ``"superlu"`` solver, so a default install gives the same numbers either way.
* ``"pyamg"``: GMRES preconditioned by pyamg smoothed aggregation, only for experiments — on the
  wrap operators (a nearly free sliding mode, relaxed elements with 10⁻³ stiffness, a contact
  penalty 100× the membrane stiffness) smoothed aggregation with 3×3 blocks and the translations
  as near-nullspace needs hundreds of iterations for 1e-10 (an order of magnitude slower than a
  factorisation), so it is not used by ``"auto"``.

A large problem on SuperLU while pypardiso is not installed emits one
:class:`~supportfem.solver.performance.PerformanceWarning` per process.
"""

from __future__ import annotations

from typing import Final, Literal

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .._typing import FloatArray
from .._validation import check_choice
from ..errors import MissingDependencyError
from ._linear import RESIDUAL_TOLERANCE, LinearSolveError, LinearSolver
from .ordering import nested_dissection_ordering
from .pardiso import PardisoSolver, pardiso_available
from .performance import LARGE_PROBLEM_DOFS, PerformanceWarning
from .superlu import ND_MIN_DOFS, ORDERINGS, Ordering, SuperLUSolver

__all__ = [
    "DEFAULT_LINEAR_SOLVER",
    "LARGE_PROBLEM_DOFS",
    "LINEAR_SOLVERS",
    "ND_MIN_DOFS",
    "ORDERINGS",
    "RESIDUAL_TOLERANCE",
    "LinearSolveError",
    "LinearSolver",
    "LinearSolverName",
    "Ordering",
    "PardisoSolver",
    "PerformanceWarning",
    "SuperLUSolver",
    "get_linear_solver",
    "nested_dissection_ordering",
    "pardiso_available",
    "resolve_linear_solver",
]

#: the name of a linear solver (one of :data:`LINEAR_SOLVERS`)
LinearSolverName = Literal["auto", "superlu", "pardiso", "pyamg"]

LINEAR_SOLVERS: tuple[LinearSolverName, ...] = ("auto", "superlu", "pardiso", "pyamg")

#: The solver a solve uses unless told otherwise: ``"auto"`` — PARDISO where the ``fast`` extra is
#: installed (2× faster than SuperLU at 20k belt triangles, 4.4× at 80k), and on a default install
#: exactly the ``"superlu"`` solver (the same object, the same numbers).
DEFAULT_LINEAR_SOLVER: Final[LinearSolverName] = "auto"


def _pyamg(a: sp.csr_matrix, b: FloatArray) -> FloatArray:
    import pyamg

    ml = pyamg.smoothed_aggregation_solver(sp.csr_matrix(a), max_coarse=500)
    m = ml.aspreconditioner()
    x, info = spla.gmres(a, b, M=m, rtol=1e-10, maxiter=200, restart=100)
    if info != 0 or not np.all(np.isfinite(x)):
        raise LinearSolveError(f"pyamg-preconditioned GMRES did not converge (info={info})")
    return np.asarray(x)


def resolve_linear_solver(name: str) -> Literal["superlu", "pardiso", "pyamg"]:
    """The solver ``name`` stands for here: ``"auto"`` → ``"pardiso"`` if pypardiso is installed, else ``"superlu"``.

    Raises
    ------
    InvalidInputError
        For an unknown name.
    """
    checked = check_choice(name, "linear_solver", LINEAR_SOLVERS)
    if checked == "auto":
        return "pardiso" if pardiso_available() else "superlu"
    return checked  # type: ignore[return-value]


def get_linear_solver(name: LinearSolverName) -> LinearSolver:
    """A new solver ``solve(A, b) -> x`` called ``name`` (one of :data:`LINEAR_SOLVERS`).

    Parameters
    ----------
    name
        ``"superlu"``, ``"pardiso"``, ``"auto"`` (PARDISO if installed, else SuperLU) or ``"pyamg"``
        (a :data:`LinearSolverName`; a plain ``str`` — a name read back from a saved result — is
        accepted and checked at run time).

    Returns
    -------
    LinearSolver
        A fresh (stateful, for the direct solvers) callable; use one per sequence of systems
        that share a sparsity pattern, e.g. one per wrap.

    Raises
    ------
    InvalidInputError
        For an unknown name.
    MissingDependencyError
        For ``"pardiso"`` without pypardiso.
    """
    which = resolve_linear_solver(name)
    if which == "pardiso" and not pardiso_available():
        raise MissingDependencyError("The 'pardiso' linear solver needs pypardiso: pip install supportfem[fast]")
    if which == "superlu":
        return SuperLUSolver()
    if which == "pardiso":
        return PardisoSolver()
    return _pyamg
