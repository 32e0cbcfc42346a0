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
    nested_dissection_ordering,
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


@needs_pardiso
def test_pardiso_blocktime_is_set_per_call_and_restored() -> None:
    """The OpenMP blocktime is the solver's only inside its calls: the process keeps its own
    setting, and the results do not depend on it (to round-off)."""
    from supportfem.solver.pardiso import _intel_openmp

    a = _laplacian_2d(30)
    b = np.ones(a.shape[0])
    quiet, spinning = PardisoSolver(), PardisoSolver(blocktime=None)
    x0 = quiet(a, b)
    omp = _intel_openmp()
    if omp is None:  # pragma: no cover - a PARDISO without Intel OpenMP: nothing to restore
        pytest.skip("MKL does not use Intel OpenMP here")
    before = int(omp.kmp_get_blocktime())
    seen: list[int] = []
    orig = quiet._call_mkl

    def spy(*args: object) -> None:
        seen.append(int(omp.kmp_get_blocktime()))
        orig(*args)  # type: ignore[arg-type]

    quiet._call_mkl = spy  # type: ignore[method-assign]
    x1 = quiet(a, b)
    assert seen == [0] and int(omp.kmp_get_blocktime()) == before
    np.testing.assert_allclose(x1, x0, rtol=0.0, atol=1e-12 * np.abs(x0).max())
    np.testing.assert_allclose(spinning(a, b), x0, rtol=0.0, atol=1e-12 * np.abs(x0).max())
    with pytest.raises(InvalidInputError, match="blocktime"):
        PardisoSolver(blocktime=-1)


def _ring_strip(width: int, length: int) -> sp.csr_matrix:
    """SPD 3×3-block matrix on a triangulated strip closed into a ring (the pattern of a belt's tangent)."""
    node = np.arange(width * length).reshape(length, width)
    right = np.roll(node, -1, axis=0)  # periodic along the ring
    edges = np.concatenate(
        [
            np.stack([node[:, :-1].ravel(), node[:, 1:].ravel()], axis=1),  # across
            np.stack([node.ravel(), right.ravel()], axis=1),  # along
            np.stack([node[:, :-1].ravel(), right[:, 1:].ravel()], axis=1),  # diagonals
        ]
    )
    n = width * length
    adj = sp.csr_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    adj = adj + adj.T
    lap = sp.diags(np.asarray(adj.sum(axis=1)).ravel()) - adj + 0.01 * sp.identity(n)
    blk = np.array([[2.0, 0.3, 0.1], [0.3, 1.5, 0.2], [0.1, 0.2, 1.0]])
    return sp.csr_matrix(sp.kron(lap, blk))


@pytest.mark.parametrize(
    "a",
    [
        _block_spd(60, seed=5),
        _laplacian_2d(13),
        _ring_strip(6, 40),
        sp.csr_matrix(sp.block_diag([_laplacian_2d(5), sp.identity(4), _laplacian_2d(6)])),
        sp.identity(1, format="csr"),
        sp.csr_matrix((0, 0)),
    ],
    ids=["blocks", "laplacian", "ring", "disconnected", "one", "empty"],
)
def test_nested_dissection_is_a_permutation(a: sp.csr_matrix) -> None:
    p = nested_dissection_ordering(a)
    assert p.dtype == np.int64
    assert np.array_equal(np.sort(p), np.arange(a.shape[0]))


def test_nested_dissection_keeps_node_blocks_together() -> None:
    p = nested_dissection_ordering(_ring_strip(5, 30))
    blocks = p.reshape(-1, 3)
    assert np.all(blocks[:, 0] % 3 == 0)
    assert np.array_equal(blocks - blocks[:, :1], np.tile(np.arange(3), (len(blocks), 1)))


def test_nested_dissection_on_random_graphs() -> None:
    rng = np.random.default_rng(6)
    for _ in range(20):
        n = int(rng.integers(1, 120))
        m = sp.random(n, n, density=float(rng.uniform(0.0, 0.08)), random_state=int(rng.integers(1 << 30)))
        a = sp.csr_matrix(m + m.T + sp.identity(n))
        assert np.array_equal(np.sort(nested_dissection_ordering(a)), np.arange(n))


@pytest.mark.parametrize(
    "a", [_block_spd(200, seed=1), _ring_strip(8, 60), _laplacian_2d(25)], ids=["blocks", "ring", "laplacian"]
)
def test_nd_solve_equals_mmd_solve(a: sp.csr_matrix) -> None:
    b = np.cos(np.arange(a.shape[0]))
    x_mmd = SuperLUSolver(ordering="mmd")(a, b)
    x_nd = SuperLUSolver(ordering="nd")(a, b)
    assert np.linalg.norm(x_nd - x_mmd) / np.linalg.norm(x_mmd) < 1e-10
    assert _rel_residual(a, x_nd, b) < 1e-12


def test_nd_fill_on_a_ring_strip_is_not_worse_than_mmd() -> None:
    a = _ring_strip(12, 160).tocsc()
    fill = {}
    for name in ("mmd", "nd"):
        if name == "mmd":
            lu = spla.splu(a, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
        else:
            p = nested_dissection_ordering(a.tocsr())
            lu = spla.splu(a[p][:, p].tocsc(), permc_spec="NATURAL", options={"SymmetricMode": True})
        fill[name] = lu.L.nnz + lu.U.nnz
    assert fill["nd"] <= 1.05 * fill["mmd"]


def test_nd_solver_reuses_pattern_and_fails_on_singular() -> None:
    base = _ring_strip(6, 50)
    solve = SuperLUSolver(ordering="nd")
    rng = np.random.default_rng(7)
    for it in range(3):
        a = sp.csr_matrix(base * (1.0 + 0.2 * it) + (10.0 ** (-it)) * sp.identity(base.shape[0]))
        b = rng.standard_normal(a.shape[0])
        x = solve(a, b)
        ref = spla.spsolve(a.tocsc(), b)
        assert np.linalg.norm(x - ref) / np.linalg.norm(ref) < 1e-10
    assert solve.orderings == 1 and solve.factorizations == 3
    other = _laplacian_2d(20)
    ones = np.ones(other.shape[0])
    assert _rel_residual(other, solve(other, ones), ones) < 1e-12
    assert solve.orderings == 2
    a, b = _singular()
    with pytest.raises(LinearSolveError):
        solve(a, b)
    with pytest.raises(InvalidInputError, match="ordering"):
        SuperLUSolver(ordering="amd")


def test_auto_ordering_takes_nested_dissection_for_large_systems(monkeypatch: pytest.MonkeyPatch) -> None:
    import supportfem.solver.superlu as superlu

    a = _ring_strip(8, 60)
    b = np.cos(np.arange(a.shape[0]))
    small = SuperLUSolver()
    small(a, b)
    assert small.ordering == "auto" and not np.array_equal(small._perm, nested_dissection_ordering(a))
    monkeypatch.setattr(superlu, "ND_MIN_DOFS", a.shape[0])
    large = SuperLUSolver()
    x = large(a, b)
    assert np.array_equal(large._perm, nested_dissection_ordering(a))
    assert _rel_residual(a, x, b) < 1e-12
