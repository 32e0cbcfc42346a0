"""Pluggable sparse linear solvers for the Newton systems.

A solver is a callable ``solve(A, b) -> x`` (``A`` a square CSR matrix, ``b`` (n,)) raising
:class:`LinearSolveError` when ``A`` is singular or the solve failed (Newton then raises its
shift). :func:`get_linear_solver` returns a *fresh* solver per call; the direct solvers are small
stateful objects that keep what depends only on the sparsity pattern (the fill-reducing ordering,
PARDISO's symbolic analysis) and redo it only when the pattern of ``A`` changes — the Newton
matrices of one wrap share one pattern (the membrane's 3×3 node blocks plus the diagonal).

``"superlu"`` (default, always available): scipy's SuperLU in symmetric mode (the Newton matrix
``K + c M`` is symmetric) with the ``MMD_AT_PLUS_A`` ordering of ``A + Aᵀ``, computed at the first
factorisation of a pattern and reused afterwards (``permc_spec="NATURAL"`` on the pre-permuted
matrix, whose CSC data is gathered from ``A.data`` through a precomputed index map).
From :data:`ND_MIN_DOFS` unknowns on (``ordering="auto"``) it orders instead by
:func:`~supportfem.solver.ordering.nested_dissection_ordering` (computed
from the graph of ``A`` alone, on the 3-dof node graph): on wrap matrices (belt rings) it gives
less fill than MMD from about that size on, and the gap grows with the mesh, while below it MMD's
cheaper ordering wins.
``"pardiso"``: MKL PARDISO through the optional ``pypardiso`` package (``pip install
supportfem[fast]``) as a real symmetric indefinite matrix (``mtype = -2``, upper triangle,
Bunch–Kaufman pivoting with pivot perturbation and iterative refinement), the symbolic analysis
(METIS ordering) done once per pattern. ``"auto"`` takes PARDISO when it is installed.
``"pyamg"``: GMRES preconditioned by pyamg smoothed aggregation, only for experiments — on the
wrap operators (a nearly free sliding mode, relaxed elements with 10⁻³ stiffness, a contact
penalty 100× the membrane stiffness) smoothed aggregation with 3×3 blocks and the translations
as near-nullspace needs hundreds of iterations for 1e-10 (an order of magnitude slower than a
factorisation), so it is not used by ``"auto"``.

Every solve checks its result: a non-finite ``x`` or a relative residual ``|A x − b| / |b|``
above ``1e-8`` (backward-stable factorisations give ~1e-14; PARDISO's perturbed pivots of a
singular matrix do not) raises :class:`LinearSolveError`.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import functools
import glob
import importlib.util
import os
import sys
from collections.abc import Callable, Iterator
from typing import Any, Literal

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from .._typing import FloatArray, IntArray
from .._validation import check_choice, check_int, check_real, fail
from ..errors import MissingDependencyError
from ._sparse import as_canonical_csr
from .ordering import nested_dissection_ordering

__all__ = [
    "LINEAR_SOLVERS",
    "LinearSolveError",
    "PardisoSolver",
    "SuperLUSolver",
    "get_linear_solver",
    "nested_dissection_ordering",
    "pardiso_available",
]

LinearSolver = Callable[[sp.csr_matrix, FloatArray], FloatArray]

LINEAR_SOLVERS = ("auto", "superlu", "pardiso", "pyamg")

#: the name of a linear solver (one of :data:`LINEAR_SOLVERS`)
LinearSolverName = Literal["auto", "superlu", "pardiso", "pyamg"]

#: fill-reducing orderings of :class:`SuperLUSolver`
ORDERINGS = ("auto", "mmd", "nd")

#: the name of a fill-reducing ordering (one of :data:`ORDERINGS`)
Ordering = Literal["auto", "mmd", "nd"]

#: ``ordering="auto"`` takes the nested dissection from this many unknowns on (on the wrap
#: matrices it factorises faster than MMD from about this size on, slower below it)
ND_MIN_DOFS = 20_000

#: relative residual ``|A x − b| / |b|`` above which a solve is reported as failed
RESIDUAL_TOLERANCE = 1e-8


class LinearSolveError(RuntimeError):
    """The linear system was singular or the solver failed (caught by Newton, which shifts)."""


def pardiso_available() -> bool:
    """Whether ``pypardiso`` is installed (found without importing it: its import searches for MKL)."""
    return importlib.util.find_spec("pypardiso") is not None


def _check_solution(a: sp.csr_matrix, b: FloatArray, x: FloatArray) -> FloatArray:
    """``x`` if it is finite and solves ``a x = b`` to :data:`RESIDUAL_TOLERANCE`, else raise."""
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)):
        raise LinearSolveError("non-finite solution")
    bn = float(np.linalg.norm(b))
    rn = float(np.linalg.norm(a @ x - b))
    if rn > RESIDUAL_TOLERANCE * bn:
        raise LinearSolveError(f"inaccurate solution: relative residual {rn / max(bn, 1e-300):.1e}")
    return x


class _PatternCache:
    """The sparsity pattern (indptr, indices) a solver's pattern-dependent state was built for."""

    def __init__(self) -> None:
        self.indptr: NDArray[np.int32] | None = None
        self.indices: NDArray[np.int32] | None = None

    def same(self, a: sp.csr_matrix) -> bool:
        return (
            self.indptr is not None
            and self.indices is not None
            and len(self.indptr) == len(a.indptr)
            and len(self.indices) == len(a.indices)
            and np.array_equal(self.indptr, a.indptr)
            and np.array_equal(self.indices, a.indices)
        )

    def store(self, a: sp.csr_matrix) -> None:
        self.indptr = a.indptr.copy()
        self.indices = a.indices.copy()


class SuperLUSolver:
    """SuperLU (symmetric mode) with the fill-reducing ordering reused while the pattern is unchanged.

    Parameters
    ----------
    diag_pivot_thresh
        SuperLU's threshold for preferring the diagonal pivot (``0.01``: the diagonal unless it
        is 100× smaller than the column's largest entry — no pivoting on the positive definite
        Newton matrices, partial pivoting where the shifted tangent is indefinite).
    ordering
        The fill-reducing ordering: ``"mmd"`` (SuperLU's ``MMD_AT_PLUS_A``), ``"nd"``
        (:func:`~supportfem.solver.ordering.nested_dissection_ordering` of the node graph; less
        fill on large wrap matrices, see the module docstring) or ``"auto"`` (default: ND from
        :data:`ND_MIN_DOFS` unknowns on).

    Notes
    -----
    The first factorisation of a pattern computes the ordering — SuperLU's ``MMD_AT_PLUS_A``
    inside the factorisation, or the nested dissection before it; the column permutation
    (post-ordered by SuperLU) ``p`` is kept with an index map from ``A.data`` to the CSC data of
    ``A[p][:, p]``; later matrices with the same pattern are gathered through the map and
    factorised with ``permc_spec="NATURAL"`` (same fill, no ordering cost, no CSR→CSC
    conversion). The counters ``factorizations`` and ``orderings`` count the calls and the
    orderings computed. Call signature: ``solver(A, b) -> x``.
    """

    def __init__(self, *, diag_pivot_thresh: float = 0.01, ordering: Ordering = "auto") -> None:
        self.diag_pivot_thresh = check_real(diag_pivot_thresh, "diag_pivot_thresh", low=0.0, high=1.0)
        self.ordering = check_choice(ordering, "ordering", ORDERINGS)
        self._pattern = _PatternCache()
        self._perm: IntArray | None = None  # new → old dof
        self._gather: IntArray | None = None  # CSC data of A[p][:, p] = A.data[gather]
        self._csc_indptr: NDArray[np.int32] | None = None
        self._csc_indices: NDArray[np.int32] | None = None
        self.factorizations = 0
        self.orderings = 0

    def _factor(self, a: sp.csc_matrix, permc_spec: str) -> Any:
        try:
            return spla.splu(
                a,
                permc_spec=permc_spec,
                diag_pivot_thresh=self.diag_pivot_thresh,
                options={"SymmetricMode": True},
            )
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise LinearSolveError(str(exc)) from exc

    def _analyse(self, a: sp.csr_matrix) -> Any:
        """Order ``a`` (a new pattern); keep the permutation and the gather map.

        Returns the factorisation when the ordering came with one (MMD), else ``None``.
        """
        lu: Any = None
        ordering = self.ordering
        if ordering == "auto":
            ordering = "nd" if a.shape[0] >= ND_MIN_DOFS else "mmd"
        if ordering == "mmd":
            lu = self._factor(a.tocsc(), "MMD_AT_PLUS_A")
            # SuperLU's Pc moves column j to position perm_c[j]: the reordered matrix is A[p][:, p]
            p = np.argsort(np.asarray(lu.perm_c)).astype(np.int64)
        else:
            p = nested_dissection_ordering(a)
        self.orderings += 1
        template = sp.csr_matrix(
            (np.arange(a.nnz, dtype=float), a.indices, a.indptr), shape=a.shape
        )
        permuted = template[p][:, p].tocsc()
        permuted.sort_indices()
        self._perm = p
        self._gather = np.rint(permuted.data).astype(np.int64)
        self._csc_indptr = permuted.indptr.astype(np.int32)
        self._csc_indices = permuted.indices.astype(np.int32)
        self._pattern.store(a)
        return lu

    def __call__(self, a: sp.csr_matrix, b: FloatArray) -> FloatArray:
        """Solve ``a x = b`` for ``x`` (n,); :class:`LinearSolveError` if singular or inaccurate."""
        a = as_canonical_csr(a)
        b = np.asarray(b, dtype=float)
        self.factorizations += 1
        if not self._pattern.same(a):
            lu = self._analyse(a)
            if lu is not None:
                x = np.asarray(lu.solve(b))
                return _check_solution(a, b, x)
        assert self._perm is not None and self._gather is not None
        ap = sp.csc_matrix((a.data[self._gather], self._csc_indices, self._csc_indptr), shape=a.shape)
        lu = self._factor(ap, "NATURAL")
        p = self._perm
        x = np.empty_like(b)
        x[p] = lu.solve(b[p])
        return _check_solution(a, b, x)


def _mkl_runtime() -> ctypes.CDLL:
    """The MKL runtime library that pypardiso uses.

    Looked up like pypardiso does — ``PYPARDISO_MKL_RT``, the linker's search path, then the
    ``lib`` folder of the environment — but without pypardiso's recursive search of the whole
    environment (which costs seconds per solver); that search is the last resort.
    """
    found: list[str] = []
    for base in (sys.prefix, getattr(sys, "base_prefix", sys.prefix)):
        for pattern in (("lib", "libmkl_rt.so*"), ("lib", "libmkl_rt*.dylib"), ("Library", "bin", "mkl_rt*.dll")):
            found += sorted(glob.glob(os.path.join(base, *pattern)), key=len)
    candidates = [os.environ.get("PYPARDISO_MKL_RT"), *found, ctypes.util.find_library("mkl_rt")]
    for path in candidates:
        if path:
            try:
                return ctypes.CDLL(path)
            except OSError:
                continue
    if not pardiso_available():  # pragma: no cover - depends on the environment
        raise MissingDependencyError("The 'pardiso' linear solver needs pypardiso: pip install supportfem[fast]")
    import pypardiso  # pragma: no cover - unusual MKL layouts

    return pypardiso.PyPardisoSolver().libmkl  # type: ignore[no-any-return]  # pragma: no cover


@functools.cache
def _mkl_pardiso() -> Any:
    """The ``pardiso`` entry point of the MKL runtime (LP64 interface: 32-bit integers)."""
    if not pardiso_available():  # pragma: no cover - depends on the environment
        raise MissingDependencyError("The 'pardiso' linear solver needs pypardiso: pip install supportfem[fast]")
    fun = _mkl_runtime().pardiso
    i32 = ctypes.POINTER(ctypes.c_int32)
    fun.argtypes = [ctypes.POINTER(ctypes.c_int64), i32, i32, i32, i32, i32, ctypes.c_void_p, i32, i32, i32,
                    i32, i32, i32, ctypes.c_void_p, ctypes.c_void_p, i32]
    fun.restype = None
    return fun


def _intel_openmp() -> ctypes.CDLL | None:
    """Intel's OpenMP runtime if it is loaded in this process (MKL's default threading layer)."""
    try:
        lib = ctypes.CDLL("libiomp5.so", mode=getattr(os, "RTLD_NOLOAD", 0))
    except OSError:
        return None
    if not (hasattr(lib, "kmp_set_blocktime") and hasattr(lib, "kmp_get_blocktime")):
        return None  # pragma: no cover - unusual runtimes
    lib.kmp_get_blocktime.restype = ctypes.c_int
    lib.kmp_set_blocktime.argtypes = [ctypes.c_int]
    return lib


@contextlib.contextmanager
def _blocktime(omp: ctypes.CDLL | None, msec: int | None) -> Iterator[None]:
    """Intel OpenMP's blocktime set to ``msec`` inside the block, restored after it."""
    if omp is None or msec is None:
        yield
        return
    old = int(omp.kmp_get_blocktime())
    omp.kmp_set_blocktime(msec)
    try:
        yield
    finally:
        omp.kmp_set_blocktime(old)


class PardisoSolver:
    """MKL PARDISO for the symmetric Newton matrices, the symbolic analysis reused per pattern.

    Parameters
    ----------
    matrix_type
        PARDISO ``mtype``: ``-2`` real symmetric indefinite (default; Bunch–Kaufman pivoting,
        pivot perturbation ``1e-8``), ``2`` symmetric positive definite (fails — and raises
        :class:`LinearSolveError` — on an indefinite matrix) or ``11`` real unsymmetric.
    blocktime
        Milliseconds MKL's OpenMP threads keep spinning after a PARDISO call before they sleep,
        set for the duration of each call only (Intel OpenMP's ``kmp_set_blocktime``; the
        runtime's own setting, 200 ms unless ``KMP_BLOCKTIME`` says otherwise, is restored after
        it). ``0`` (default): the threads sleep at once instead of competing for the cores with
        the single-threaded assembly that follows every solve (the results do not depend on
        it). ``None`` leaves the runtime alone; so does a PARDISO not linked to Intel
        OpenMP.

    Notes
    -----
    For a new pattern the solver runs phase 11 (METIS ordering and symbolic factorisation) and
    keeps the positions of the upper-triangle entries in ``A.data``; every call then runs phase
    23 (numerical factorisation, solve, up to two steps of iterative refinement). Indices are
    passed zero-based (``iparm[34] = 1``) straight from the CSR arrays. PARDISO does not fail on
    a singular matrix (it perturbs tiny pivots): the residual check of every solve catches that.
    The MKL memory is released when the pattern changes and when the solver is deleted.
    """

    def __init__(self, *, matrix_type: int = -2, blocktime: int | None = 0) -> None:
        if matrix_type not in (-2, 2, 11):
            raise fail("matrix_type", "-2, 2 or 11", matrix_type)
        self.matrix_type = int(matrix_type)
        self.blocktime = None if blocktime is None else check_int(blocktime, "blocktime", low=0)
        self._fun = _mkl_pardiso()
        # MKL loads its threading layer at its first parallel call: looked up again until found
        self._omp: ctypes.CDLL | None = None
        self._omp_lookups = 0
        self._pt = np.zeros(64, dtype=np.int64)
        iparm = np.zeros(64, dtype=np.int32)
        iparm[0] = 1  # explicit parameters
        iparm[1] = 2  # METIS nested dissection
        iparm[7] = 2  # iterative refinement steps
        iparm[9] = 13 if self.matrix_type == 11 else 8  # pivot perturbation 1e-13 / 1e-8
        iparm[10] = 1 if self.matrix_type == 11 else 0  # scaling (unsymmetric only)
        iparm[12] = 1 if self.matrix_type == 11 else 0  # weighted matching (unsymmetric only)
        iparm[17] = -1  # report the number of non-zeros in the factors
        iparm[20] = 1  # Bunch–Kaufman pivoting for symmetric indefinite matrices
        iparm[34] = 1  # zero-based indices
        self._iparm = iparm
        self._pattern = _PatternCache()
        self._analysed = False
        self._select: IntArray | None = None  # positions in A.data of the stored entries
        self._indptr: NDArray[np.int32] | None = None
        self._indices: NDArray[np.int32] | None = None
        self.factorizations = 0
        self.analyses = 0

    @property
    def factor_nonzeros(self) -> int:
        """Non-zeros in the factors of the last factorisation."""
        return int(self._iparm[17])

    @property
    def perturbed_pivots(self) -> int:
        """Pivots perturbed in the last factorisation (0 for a regular matrix)."""
        return int(self._iparm[13])

    def _call(self, phase: int, data: FloatArray, b: FloatArray, x: FloatArray) -> int:
        assert self._indptr is not None
        error = ctypes.c_int32(0)
        n = len(self._indptr) - 1
        if self.blocktime is not None and self._omp is None and self._omp_lookups < 3:
            self._omp_lookups += 1
            self._omp = _intel_openmp()
        with _blocktime(self._omp, self.blocktime):
            self._call_mkl(phase, n, data, b, x, error)
        return int(error.value)

    def _call_mkl(self, phase: int, n: int, data: FloatArray, b: FloatArray, x: FloatArray,
                  error: ctypes.c_int32) -> None:
        assert self._indptr is not None and self._indices is not None
        i32 = ctypes.POINTER(ctypes.c_int32)
        self._fun(
            self._pt.ctypes.data_as(ctypes.POINTER(ctypes.c_int64)),
            ctypes.byref(ctypes.c_int32(1)),  # maxfct
            ctypes.byref(ctypes.c_int32(1)),  # mnum
            ctypes.byref(ctypes.c_int32(self.matrix_type)),
            ctypes.byref(ctypes.c_int32(phase)),
            ctypes.byref(ctypes.c_int32(n)),
            data.ctypes.data,
            self._indptr.ctypes.data_as(i32),
            self._indices.ctypes.data_as(i32),
            None,  # perm
            ctypes.byref(ctypes.c_int32(1)),  # nrhs
            self._iparm.ctypes.data_as(i32),
            ctypes.byref(ctypes.c_int32(0)),  # msglvl
            b.ctypes.data,
            x.ctypes.data,
            ctypes.byref(error),
        )

    def release(self) -> None:
        """Free PARDISO's internal memory (phase −1); the next call analyses again."""
        if self._analysed and self._indptr is not None:
            dummy = np.zeros(1)
            self._call(-1, dummy, dummy, dummy)
        self._analysed = False
        self._pattern = _PatternCache()

    def __del__(self) -> None:
        try:
            self.release()
        except Exception:  # pragma: no cover - interpreter shutdown
            pass

    def _analyse(self, a: sp.csr_matrix) -> None:
        self.release()
        if self.matrix_type == 11:
            self._select = np.arange(a.nnz, dtype=np.int64)
            self._indptr = a.indptr.astype(np.int32)
            self._indices = a.indices.astype(np.int32)
        else:
            rows = np.repeat(np.arange(a.shape[0], dtype=np.int64), np.diff(a.indptr))
            upper = a.indices >= rows
            counts = np.bincount(rows[upper], minlength=a.shape[0])
            if np.any(counts == 0):  # a missing diagonal: PARDISO needs every diagonal entry
                raise LinearSolveError("empty row in the upper triangle (missing diagonal entry)")
            self._select = np.flatnonzero(upper).astype(np.int64)
            self._indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
            self._indices = a.indices[upper].astype(np.int32)
        data = np.ascontiguousarray(a.data[self._select])
        dummy = np.zeros(a.shape[0])
        self._analysed = True
        err = self._call(11, data, dummy, dummy.copy())
        self.analyses += 1
        if err != 0:
            self.release()
            raise LinearSolveError(f"PARDISO analysis failed (error {err})")
        self._pattern.store(a)

    def __call__(self, a: sp.csr_matrix, b: FloatArray) -> FloatArray:
        """Solve ``a x = b`` for ``x`` (n,); :class:`LinearSolveError` if singular or inaccurate."""
        a = as_canonical_csr(a)
        b = np.ascontiguousarray(b, dtype=float)
        if not self._pattern.same(a):
            self._analyse(a)
        assert self._select is not None
        data = np.ascontiguousarray(a.data[self._select])
        x = np.zeros_like(b)
        self.factorizations += 1
        err = self._call(23, data, b, x)
        if err != 0:
            raise LinearSolveError(f"PARDISO factorisation failed (error {err})")
        return _check_solution(a, b, x)


def _pyamg(a: sp.csr_matrix, b: FloatArray) -> FloatArray:
    import pyamg

    ml = pyamg.smoothed_aggregation_solver(sp.csr_matrix(a), max_coarse=500)
    m = ml.aspreconditioner()
    x, info = spla.gmres(a, b, M=m, rtol=1e-10, maxiter=200, restart=100)
    if info != 0 or not np.all(np.isfinite(x)):
        raise LinearSolveError(f"pyamg-preconditioned GMRES did not converge (info={info})")
    return np.asarray(x)


def get_linear_solver(name: str) -> LinearSolver:
    """A new solver ``solve(A, b) -> x`` called ``name`` (one of :data:`LINEAR_SOLVERS`).

    Parameters
    ----------
    name
        ``"superlu"``, ``"pardiso"``, ``"auto"`` (PARDISO if installed, else SuperLU) or ``"pyamg"``.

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
    name = check_choice(name, "linear_solver", LINEAR_SOLVERS)
    if name == "auto":
        name = "pardiso" if pardiso_available() else "superlu"
    if name == "pardiso" and not pardiso_available():
        raise MissingDependencyError("The 'pardiso' linear solver needs pypardiso: pip install supportfem[fast]")
    if name == "superlu":
        return SuperLUSolver()
    if name == "pardiso":
        return PardisoSolver()
    return _pyamg
