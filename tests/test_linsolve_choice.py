"""The choice of the linear solver: the names, ``"auto"`` and the default, the slow-path warning.

* ``get_linear_solver`` refuses an unknown name (naming ``linear_solver``) and a non-string;
* without pypardiso, ``"auto"`` (the default :data:`DEFAULT_LINEAR_SOLVER`) is the SuperLU solver:
  the same class, and bit for bit the same solution as ``"superlu"`` over a sequence of systems
  of one pattern (what a Newton solve does);
* a large system on SuperLU without pypardiso warns once per process (one
  :class:`PerformanceWarning` for two large solves, whatever the warning filters), a small one
  never, and neither does a large one when pypardiso is installed.
"""

from __future__ import annotations

import typing
import warnings

import numpy as np
import pytest
import scipy.sparse as sp

import supportfem.solver.performance as performance
import supportfem.solver.superlu as superlu
from supportfem.errors import InvalidInputError, SupportFemWarning
from supportfem.solver.linsolve import (
    DEFAULT_LINEAR_SOLVER,
    LARGE_PROBLEM_DOFS,
    LINEAR_SOLVERS,
    LinearSolverName,
    PerformanceWarning,
    SuperLUSolver,
    get_linear_solver,
    resolve_linear_solver,
)


@pytest.fixture
def no_pardiso(monkeypatch: pytest.MonkeyPatch) -> None:
    """As on a default install (CI): pypardiso not found; the warn-once record fresh."""
    import supportfem.solver.linsolve as linsolve

    monkeypatch.setattr(linsolve, "pardiso_available", lambda: False)
    monkeypatch.setattr(superlu, "pardiso_available", lambda: False)
    monkeypatch.setattr(performance, "_warned", set())


def _tridiagonal(n: int, shift: float = 0.0) -> sp.csr_matrix:
    """An SPD 1-D Laplacian plus ``2 + shift`` on the diagonal (n, n), cheap to factorise at any n."""
    main = (4.0 + shift) * np.ones(n)
    off = -np.ones(n - 1)
    return sp.csr_matrix(sp.diags([off, main, off], [-1, 0, 1]))


def test_names_are_the_literal() -> None:
    assert set(typing.get_args(LinearSolverName)) == set(LINEAR_SOLVERS)
    assert DEFAULT_LINEAR_SOLVER == "auto"
    assert DEFAULT_LINEAR_SOLVER in LINEAR_SOLVERS


@pytest.mark.parametrize("bad", ["magic", "SuperLU", "", 3, None])
def test_bad_name_is_refused_naming_the_argument(bad: object) -> None:
    with pytest.raises(InvalidInputError, match="linear_solver"):
        get_linear_solver(bad)  # type: ignore[call-overload]


def test_auto_is_superlu_bit_for_bit_without_pardiso(no_pardiso: None) -> None:
    assert resolve_linear_solver("auto") == "superlu"
    auto, plain = get_linear_solver("auto"), get_linear_solver("superlu")
    assert type(auto) is SuperLUSolver and type(plain) is SuperLUSolver
    rng = np.random.default_rng(3)
    for k in range(3):  # one pattern, new values: the reused ordering on the second and third
        a = _tridiagonal(300, shift=0.1 * k + rng.random())
        b = rng.standard_normal(300)
        x_auto, x_plain = auto(a, b), plain(a, b)
        assert np.array_equal(x_auto, x_plain)
        assert np.linalg.norm(a @ x_auto - b) < 1e-12 * np.linalg.norm(b)


def test_large_superlu_solve_warns_once(no_pardiso: None) -> None:
    n = LARGE_PROBLEM_DOFS
    a = _tridiagonal(n)
    b = np.ones(n)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        get_linear_solver("auto")(a, b)
        get_linear_solver("superlu")(_tridiagonal(n + 3), np.ones(n + 3))  # a second large problem
    slow = [w for w in seen if issubclass(w.category, PerformanceWarning)]
    assert len(slow) == 1
    assert issubclass(PerformanceWarning, SupportFemWarning) and issubclass(PerformanceWarning, UserWarning)
    message = str(slow[0].message)
    assert "fast" in message and f"{n} unknowns" in message
    assert slow[0].filename == __file__  # attributed to the caller of the solver


def test_small_solve_never_warns(no_pardiso: None) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in ("auto", "superlu"):
            solve = get_linear_solver(name)  # type: ignore[call-overload]
            solve(_tridiagonal(LARGE_PROBLEM_DOFS - 1), np.ones(LARGE_PROBLEM_DOFS - 1))


def test_no_warning_when_pardiso_is_installed(monkeypatch: pytest.MonkeyPatch) -> None:
    """Who picks SuperLU while PARDISO is there chose it: nothing to tell."""
    monkeypatch.setattr(superlu, "pardiso_available", lambda: True)
    monkeypatch.setattr(performance, "_warned", set())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        SuperLUSolver()(_tridiagonal(LARGE_PROBLEM_DOFS), np.ones(LARGE_PROBLEM_DOFS))
