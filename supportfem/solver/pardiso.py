"""MKL PARDISO for the Newton systems, through the optional ``pypardiso`` package's MKL runtime.

``"pardiso"`` (``pip install supportfem[fast]``): the Newton matrix as real symmetric indefinite
(``mtype = -2``, upper triangle, Bunch–Kaufman pivoting with pivot perturbation and iterative
refinement), the symbolic analysis (METIS ordering) done once per sparsity pattern and only the
numerical factorisation and solve (phase 23) per call. The MKL library that pypardiso brings is called
directly through :mod:`ctypes`; :func:`pardiso_available` says whether it can be had without
importing pypardiso.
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
from collections.abc import Iterator
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .._typing import FloatArray, IntArray
from .._validation import check_int, fail
from ..errors import MissingDependencyError
from ._linear import LinearSolveError, PatternCache, check_solution
from ._sparse import as_canonical_csr

__all__ = ["PardisoSolver", "pardiso_available"]


def pardiso_available() -> bool:
    """Whether ``pypardiso`` is installed (found without importing it: its import searches for MKL)."""
    return importlib.util.find_spec("pypardiso") is not None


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
        self._pattern = PatternCache()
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
        self._pattern = PatternCache()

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
        return check_solution(a, b, x)
