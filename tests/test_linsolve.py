"""The sparse linear solvers: accuracy, failure on singular systems, pattern-reusing state."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from supportfem.errors import InvalidInputError
from supportfem.solver.linsolve import (
    LinearSolveError,
    PardisoSolver,
    SuperLUSolver,
    get_linear_solver,
    pardiso_available,
)

DIRECT = ["superlu", "auto"] + (["pardiso"] if pardiso_available() else [])
needs_pardiso = pytest.mark.skipif(not pardiso_available(), reason="pypardiso not installed")


def _laplacian_2d(k: int) -> sp.csr_matrix:
    """5-point Laplacian on a k×k grid with Dirichlet boundaries (SPD, condition ~ k²)."""
    t = sp.diags([-np.ones(k - 1), 2.0 * np.ones(k), -np.ones(k - 1)], [-1, 0, 1])
    return sp.csr_matrix(sp.kronsum(t, t))


def _block_spd(n_nodes: int, seed: int) -> sp.csr_matrix:
    """A random SPD matrix with 3×3 node blocks on a ring of nodes (like a closed band's tangent)."""
    rng = np.random.default_rng(seed)
    rows, cols, vals = [], [], []
    for i in range(n_nodes):
        for j in (i, (i + 1) % n_nodes, (i + 7) % n_nodes):
            blk = rng.standard_normal((3, 3))
            for a in range(3):
                for b in range(3):
                    rows.append(3 * i + a)
                    cols.append(3 * j + b)
                    vals.append(blk[a, b])
    m = sp.csr_matrix((vals, (rows, cols)), shape=(3 * n_nodes, 3 * n_nodes))
    m = m @ m.T  # symmetric positive semi-definite
    return sp.csr_matrix(m + sp.identity(3 * n_nodes))


def _rel_residual(a: sp.csr_matrix, x: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a @ x - b) / np.linalg.norm(b))


@pytest.mark.parametrize("name", DIRECT)
def test_solves_spd_laplacian(name: str) -> None:
    a = _laplacian_2d(30)
    x_true = np.sin(np.arange(a.shape[0]) * 0.37)
    b = a @ x_true
    x = get_linear_solver(name)(a, b)
    assert np.linalg.norm(x - x_true) / np.linalg.norm(x_true) < 1e-10
    assert _rel_residual(a, x, b) < 1e-12


@pytest.mark.parametrize("name", DIRECT)
def test_solves_block_matrix_like_scipy(name: str) -> None:
    a = _block_spd(200, seed=1)
    b = np.cos(np.arange(a.shape[0]))
    ref = spla.spsolve(a.tocsc(), b)
    x = get_linear_solver(name)(a, b)
    assert np.linalg.norm(x - ref) / np.linalg.norm(ref) < 1e-10


def test_pyamg_solves_laplacian() -> None:
    a = _laplacian_2d(40)
    b = np.ones(a.shape[0])
    x = get_linear_solver("pyamg")(a, b)
    assert _rel_residual(a, x, b) < 1e-8


def _singular() -> tuple[sp.csr_matrix, np.ndarray]:
    """A rank-deficient symmetric matrix (a 2×2 all-ones block) and a right-hand side outside its range."""
    n = 10
    a = sp.lil_matrix((n, n))
    for i in range(n):
        a[i, i] = 2.0
    a[3, 3] = a[4, 4] = a[3, 4] = a[4, 3] = 1.0
    b = np.zeros(n)
    b[3] = 1.0  # (1, 0) is not in the range of [[1, 1], [1, 1]]
    return sp.csr_matrix(a), b


@pytest.mark.parametrize("name", DIRECT)
def test_singular_matrix_raises(name: str) -> None:
    a, b = _singular()
    with pytest.raises(LinearSolveError):
        get_linear_solver(name)(a, b)


@pytest.mark.parametrize("name", DIRECT)
def test_zero_diagonal_singular_raises(name: str) -> None:
    # an explicitly stored zero on the diagonal
    a = sp.csr_matrix((np.array([1.0, 0.0, 1.0]), np.arange(3), np.arange(4)), shape=(3, 3))
    with pytest.raises(LinearSolveError):
        get_linear_solver(name)(a, np.ones(3))


def test_solver_recovers_after_failure() -> None:
    """A failed (singular) factorisation leaves the solver usable: Newton raises the shift and retries."""
    a, b = _singular()
    solve = get_linear_solver("superlu")
    with pytest.raises(LinearSolveError):
        solve(a, b)
    shifted = sp.csr_matrix(a + 1e-3 * sp.identity(a.shape[0]))
    shifted.sort_indices()
    x = solve(shifted, b)
    assert _rel_residual(shifted, x, b) < 1e-12


@pytest.mark.parametrize("cls", [SuperLUSolver, pytest.param(PardisoSolver, marks=needs_pardiso)])
def test_stateful_solver_reuses_pattern_and_follows_values(cls: type) -> None:
    base = _block_spd(150, seed=2)
    rng = np.random.default_rng(3)
    solve = cls()
    for it in range(4):
        # same pattern, new values (as along Newton iterations: K + c M with changing K and c)
        a = base.copy()
        a.data = a.data * (1.0 + 0.1 * it)
        a = sp.csr_matrix(a + (10.0 ** (-it)) * sp.identity(a.shape[0]))
        b = rng.standard_normal(a.shape[0])
        x = solve(a, b)
        ref = spla.spsolve(a.tocsc(), b)
        assert np.linalg.norm(x - ref) / np.linalg.norm(ref) < 1e-10
        # the same system again gives the same answer (to round-off: the first factorisation of a
        # pattern also computes the ordering, the later ones reuse it)
        assert np.linalg.norm(solve(a, b) - x) / np.linalg.norm(x) < 1e-12
    counts = (solve.orderings if cls is SuperLUSolver else solve.analyses)
    assert counts == 1  # one ordering / symbolic analysis for the whole sequence
    # a new pattern is analysed afresh and solved correctly
    other = _laplacian_2d(20)
    b = np.ones(other.shape[0])
    assert _rel_residual(other, solve(other, b), b) < 1e-12
    assert (solve.orderings if cls is SuperLUSolver else solve.analyses) == 2


@pytest.mark.parametrize("name", DIRECT)
def test_accepts_non_canonical_csr(name: str) -> None:
    a = _laplacian_2d(12).tocoo()
    # duplicate entries (summed) and unsorted column indices
    rows = np.concatenate([a.row, a.row[:5]])
    cols = np.concatenate([a.col, a.col[:5]])
    vals = np.concatenate([a.data, np.zeros(5)])
    order = np.random.default_rng(4).permutation(len(rows))
    dup = sp.csr_matrix((vals[order], (rows[order], cols[order])), shape=a.shape)
    dup.has_canonical_format = False
    b = np.arange(a.shape[0], dtype=float)
    x = get_linear_solver(name)(dup, b)
    assert _rel_residual(a.tocsr(), x, b) < 1e-12


def test_fresh_solver_per_call_and_bad_name() -> None:
    assert get_linear_solver("superlu") is not get_linear_solver("superlu")
    with pytest.raises(InvalidInputError):
        get_linear_solver("magic")


@needs_pardiso
def test_pardiso_matrix_types() -> None:
    a = _laplacian_2d(25)
    b = np.ones(a.shape[0])
    for mtype in (-2, 2, 11):
        x = PardisoSolver(matrix_type=mtype)(a, b)
        assert _rel_residual(a, x, b) < 1e-12
    with pytest.raises(InvalidInputError, match="matrix_type"):
        PardisoSolver(matrix_type=13)
