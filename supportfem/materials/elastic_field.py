"""A spatially graded elastic level over the flat pattern: ``e(u, v) = Σ_k α_k ψ_k(u, v) > 0``.

The solver multiplies the fabric's energy by ``e`` element by element (``e_element · W``):
level 1 is the base fabric, 2 a fabric twice as stiff in every direction (e.g. a double
layer), 0.5 half as stiff. ``u`` runs along the band (``0 ≤ u < length``, periodic for a closed
loop), ``v`` across it (``|v| ≤ width / 2``).

Basis families
--------------
``uniform``   one coefficient, ``ψ = 1``.
``zones``     piecewise constant along ``u``: ``breaks_u`` (m,) split ``[0, length)`` into m+1
              zones with levels ``α`` (m+1,); for a closed loop the last and the first zone
              meet at the seam (give them equal levels to make one zone straddle the seam).
``bspline``   tensor-product B-splines of degree ``p`` on ``n_u × n_v`` control values: along
              ``u`` uniform *periodic* B-splines (closed loop; knot spacing ``length / n_u``,
              basis ``i`` centred on the node ``u_i = i·length/n_u``) or clamped ones (open
              band), across ``v`` clamped B-splines of degree
              ``min(p, n_v − 1)``. Non-negative and a partition of unity: ``min α ≤ e ≤ max α``.
``radial``    Shepard-normalised Gaussians ``ψ_k = φ_k / Σ_j φ_j``,
              ``φ_k = exp(−(Δu/ρ_u)² − (Δv/ρ_v)²)`` on a grid of nodes (``Δu`` periodic for a
              loop, summed over the neighbouring images); also a partition of unity.

Manufacturability measures (for the optimizer)
----------------------------------------------
:meth:`ElasticField.max_jump` ``= max |α_{i+1} − α_i|`` over neighbouring control values (along
``u``, wrapping at the seam for a loop, and across ``v``); :meth:`ElasticField.roughness`
``= Σ (α_{i+1,j} − 2α_{i,j} + α_{i−1,j})² + Σ (α_{i,j+1} − 2α_{i,j} + α_{i,j−1})²``, the sum of
squared second differences along ``u`` (cyclic for a loop, interior nodes otherwise) and
across ``v`` (interior nodes); it is the quadratic form ``αᵀ R α`` of
:meth:`ElasticField.roughness_matrix`. Both are in level units (dimensionless).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import BSpline

from .._typing import FloatArray
from .._validation import check_array, check_int, check_positive, fail
from ..errors import InvalidInputError

__all__ = ["ElasticField"]


class _MeshLike(Protocol):
    p: NDArray[Any]
    t: NDArray[Any]


class _PatternLike(Protocol):
    @property
    def mesh(self) -> _MeshLike: ...


def _clamped_knots(n: int, k: int, a: float, b: float) -> FloatArray:
    inner = np.linspace(a, b, n - k + 1)[1:-1]
    return np.concatenate([np.full(k + 1, a), inner, np.full(k + 1, b)])


def _design(x: FloatArray, t: FloatArray, k: int) -> FloatArray:
    return np.asarray(BSpline.design_matrix(x, t, k).toarray(), dtype=float)


#: Largest |level| of a field (1 = the base fabric): beyond it roughness and jumps overflow, and no
#: knit is a million times stiffer than another.
MAX_LEVEL = 1e6


def _check_magnitude(a: FloatArray, name: str) -> None:
    if a.size and float(np.max(np.abs(a))) > MAX_LEVEL:
        i = int(np.argmax(np.abs(a).ravel()))
        raise fail(name, f"levels of magnitude at most {MAX_LEVEL:g} (1 = the base fabric)",
                   f"{name}[{i}] = {a.ravel()[i]:g}")


class ElasticField:
    """The level field ``e(u, v)``; build it with :meth:`uniform`, :meth:`zones`, :meth:`bspline`
    or :meth:`radial` (see the module docstring). Immutable: :meth:`with_coefficients` returns a
    new field.
    """

    def __init__(
        self,
        family: str,
        alpha: FloatArray,
        *,
        length: float,
        width: float,
        periodic: bool,
        degree: int = 3,
        breaks_u: FloatArray | None = None,
        radius: tuple[float, float] = (np.inf, np.inf),
    ) -> None:
        self.family = family
        self._shape = alpha.shape
        self._alpha = np.array(alpha, dtype=float).reshape(alpha.shape[0], -1)
        self._alpha.setflags(write=False)
        self.length = length
        self.width = width
        self.periodic = periodic
        self.degree = degree
        self.breaks_u = breaks_u
        self.radius = radius

    # -- constructors ---------------------------------------------------------------------
    @classmethod
    def uniform(cls, level: float = 1.0) -> ElasticField:
        """The same level everywhere (1 = the base fabric)."""
        lv = check_positive(level, "level")
        _check_magnitude(np.array([lv]), "level")
        return cls("uniform", np.array([lv]), length=np.inf, width=np.inf, periodic=False)

    @classmethod
    def zones(
        cls, breaks_u: ArrayLike, levels: ArrayLike, *, length: float, periodic: bool = True
    ) -> ElasticField:
        """Piecewise-constant levels between the ``breaks_u`` (m,) [m]; ``levels`` (m+1,) > 0."""
        length_ = check_positive(length, "length")
        br = check_array(breaks_u, "breaks_u", ndim=1)
        lv = check_array(levels, "levels", ndim=1)
        _check_magnitude(lv, "levels")
        if len(lv) != len(br) + 1:
            raise fail("levels", f"{len(br) + 1} values (one more than 'breaks_u')", f"{len(lv)} values")
        if np.any(np.diff(br) <= 0.0) or (len(br) and (br[0] <= 0.0 or br[-1] >= length_)):
            raise fail("breaks_u", f"strictly increasing values inside (0, {length_:g})", br.tolist())
        if np.any(lv <= 0.0):
            i = int(np.argmax(lv <= 0.0))
            raise fail("levels", "levels > 0 (1 = the base fabric)", f"levels[{i}] = {lv[i]:g}")
        if not isinstance(periodic, bool):
            raise fail("periodic", "a bool", periodic)
        return cls("zones", lv, length=length_, width=np.inf, periodic=periodic, breaks_u=br)

    @classmethod
    def bspline(
        cls,
        alpha: ArrayLike,
        *,
        length: float,
        width: float,
        degree: int = 3,
        periodic: bool = True,
    ) -> ElasticField:
        """Tensor B-splines with control values ``alpha`` (n_u, n_v) or (n_u,) (constant across)."""
        a = cls._check_alpha(alpha)
        p = check_int(degree, "degree", low=1, high=5)
        if not periodic and a.shape[0] < 2:
            raise fail("alpha", "at least 2 control values along u for an open band", f"shape {a.shape}")
        return cls("bspline", a, length=check_positive(length, "length"), width=check_positive(width, "width"),
                   periodic=_bool(periodic), degree=p)

    @classmethod
    def radial(
        cls,
        alpha: ArrayLike,
        *,
        length: float,
        width: float,
        radius: float | tuple[float, float] | None = None,
        periodic: bool = True,
    ) -> ElasticField:
        """Normalised Gaussian RBFs on a grid of ``alpha`` (n_u, n_v) or (n_u,) nodes.

        Nodes along ``u`` at ``i·length/n_u`` (loop) or spread over ``[0, length]`` (open band),
        across ``v`` over ``[−width/2, width/2]``. ``radius`` ``ρ`` [m] (or ``(ρ_u, ρ_v)``)
        defaults to the node spacing.
        """
        a = cls._check_alpha(alpha)
        length_, width_ = check_positive(length, "length"), check_positive(width, "width")
        per = _bool(periodic)
        nu, nv = a.shape[0], (a.shape[1] if a.ndim == 2 else 1)
        du = length_ / nu if per else length_ / max(nu - 1, 1)
        dv = width_ / (nv - 1) if nv > 1 else np.inf
        if radius is None:
            rad = (du, dv)
        elif isinstance(radius, tuple):
            rad = (check_positive(radius[0], "radius[0]"), check_positive(radius[1], "radius[1]"))
        else:
            r = check_positive(radius, "radius")
            rad = (r, r if nv > 1 else np.inf)
        return cls("radial", a, length=length_, width=width_, periodic=per, radius=rad)

    @staticmethod
    def _check_alpha(alpha: ArrayLike) -> FloatArray:
        a = check_array(alpha, "alpha")
        if a.ndim not in (1, 2) or a.shape[0] < 1 or (a.ndim == 2 and a.shape[1] < 1):
            raise fail("alpha", "an array of shape (n_u,) or (n_u, n_v)", f"shape {a.shape}")
        _check_magnitude(a, "alpha")
        return a

    # -- coefficients -----------------------------------------------------------------------
    @property
    def coefficients(self) -> FloatArray:
        """The coefficients ``α`` in their construction shape (read-only)."""
        return self._alpha.reshape(self._shape)

    @property
    def n_coefficients(self) -> int:
        """Number ``N`` of coefficients ``α`` (the columns of :meth:`basis`; :meth:`roughness_matrix` is (N, N))."""
        return int(self._alpha.size)

    def with_coefficients(self, alpha: ArrayLike) -> ElasticField:
        """The same basis with new coefficients (same shape), e.g. an optimizer's iterate."""
        a = check_array(alpha, "alpha")
        if a.shape != self._shape:
            raise fail("alpha", f"an array of shape {self._shape}", f"shape {a.shape}")
        _check_magnitude(a, "alpha")
        if self.family in ("uniform", "zones") and np.any(a <= 0.0):
            i = int(np.argmax(a.ravel() <= 0.0))
            raise fail("alpha", "levels > 0", f"alpha[{i}] = {a.ravel()[i]:g}")
        return ElasticField(self.family, a, length=self.length, width=self.width, periodic=self.periodic,
                            degree=self.degree, breaks_u=self.breaks_u, radius=self.radius)

    # -- evaluation -------------------------------------------------------------------------
    def _u(self, u: FloatArray) -> FloatArray:
        if self.periodic:
            return np.mod(u, self.length)
        tol = 1e-9 * self.length
        if np.any((u < -tol) | (u > self.length + tol)):
            i = int(np.argmax((u < -tol) | (u > self.length + tol)))
            raise fail("uv", f"points with 0 ≤ u ≤ {self.length:g} (open band)", f"u = {u[i]:g} at row {i}")
        return np.clip(u, 0.0, self.length)

    def _v(self, v: FloatArray) -> FloatArray:
        half = 0.5 * self.width
        tol = 1e-9 * self.width
        if np.any(np.abs(v) > half + tol):
            i = int(np.argmax(np.abs(v) > half + tol))
            raise fail("uv", f"points with |v| ≤ {half:g} (the band's half width)", f"v = {v[i]:g} at row {i}")
        return np.clip(v, -half, half)

    def basis(self, uv: ArrayLike) -> FloatArray:
        """(n, n_coefficients) values ``ψ_k(u, v)`` (coefficients flattened in C order)."""
        pts = check_array(uv, "uv", shape=(None, 2))
        n = len(pts)
        if self.family == "uniform":
            return np.ones((n, 1))
        u = self._u(pts[:, 0])
        if self.family == "zones":
            assert self.breaks_u is not None
            idx = np.searchsorted(self.breaks_u, u, side="right")
            out = np.zeros((n, self._alpha.shape[0]))
            out[np.arange(n), idx] = 1.0
            return out
        v = self._v(pts[:, 1])
        nu, nv = self._alpha.shape
        if self.family == "bspline":
            bu = self._bspline_u(u, nu)
            kv = min(self.degree, nv - 1)
            bv = np.ones((n, 1)) if nv == 1 else _design(v, _clamped_knots(nv, kv, -0.5 * self.width,
                                                                           0.5 * self.width), kv)
            return (bu[:, :, None] * bv[:, None, :]).reshape(n, -1)
        return self._radial(u, v, nu, nv)

    def _bspline_u(self, u: FloatArray, nu: int) -> FloatArray:
        p = self.degree
        if not self.periodic:
            k = min(p, nu - 1)
            return _design(u, _clamped_knots(nu, k, 0.0, self.length), k)
        h = self.length / nu
        t = np.asarray((np.arange(nu + 2 * p + 1) - 0.5 * (p + 1)) * h, dtype=float)  # basis j centred on j·h
        x0 = t[p]
        x = x0 + np.mod(u - x0, self.length)
        x = np.clip(x, x0, t[nu + p] - 1e-15 * self.length)
        full = _design(x, t, p)
        out = np.zeros((len(u), nu))
        for j in range(full.shape[1]):
            out[:, j % nu] += full[:, j]
        return out

    def _radial(self, u: FloatArray, v: FloatArray, nu: int, nv: int) -> FloatArray:
        ru, rv = self.radius
        if self.periodic:
            cu = np.arange(nu) * self.length / nu
        else:
            cu = np.linspace(0.0, self.length, nu) if nu > 1 else np.array([0.5 * self.length])
        cv = np.linspace(-0.5 * self.width, 0.5 * self.width, nv) if nv > 1 else np.array([0.0])
        du = u[:, None] - cu[None, :]
        if self.periodic:
            du = np.mod(du + 0.5 * self.length, self.length) - 0.5 * self.length
            phi_u = sum(np.exp(-(((du + s * self.length) / ru) ** 2)) for s in (-1.0, 0.0, 1.0))
        else:
            phi_u = np.exp(-((du / ru) ** 2))
        phi_v = np.exp(-(((v[:, None] - cv[None, :]) / rv) ** 2)) if nv > 1 else np.ones((len(v), 1))
        phi = (np.asarray(phi_u)[:, :, None] * phi_v[:, None, :]).reshape(len(u), -1)
        return np.asarray(phi / np.sum(phi, axis=1, keepdims=True), dtype=float)

    def evaluate(self, uv: ArrayLike) -> FloatArray:
        """Levels ``e`` (n,) at pattern points ``uv`` (n, 2) [m]; raises where ``e ≤ 0``."""
        pts = check_array(uv, "uv", shape=(None, 2))
        e = self.basis(pts) @ self._alpha.ravel()
        bad = ~np.isfinite(e) | (e <= 0.0)
        if np.any(bad):
            i = int(np.argmax(bad))
            raise InvalidInputError(
                f"The elastic field must be > 0 everywhere on the pattern (1 = base fabric), but e = {e[i]:g} at "
                f"(u, v) = ({pts[i, 0]:g}, {pts[i, 1]:g}) m. Raise the coefficients there."
            )
        return np.asarray(e, dtype=float)

    def element_levels(self, pattern: _PatternLike) -> FloatArray:
        """(m,) levels at the centroids of a :class:`~supportfem.design.mesh.PatternMesh`'s triangles."""
        p = np.asarray(pattern.mesh.p, dtype=float)
        t = np.asarray(pattern.mesh.t)
        return self.evaluate(p[:, t].mean(axis=1).T)

    # -- manufacturability -------------------------------------------------------------------
    def _second_difference(self) -> FloatArray:
        """(k, n_coefficients) operator whose rows are the second differences of the module docstring."""
        if self.family == "uniform":
            return np.zeros((0, 1))
        nu, nv = self._alpha.shape
        index = np.arange(nu * nv).reshape(nu, nv)
        rows: list[FloatArray] = []
        centres_u = range(nu) if (self.periodic and nu >= 3) else range(1, nu - 1)
        for i in centres_u:
            for j in range(nv):
                r = np.zeros(nu * nv)
                r[index[(i - 1) % nu, j]] += 1.0
                r[index[i, j]] -= 2.0
                r[index[(i + 1) % nu, j]] += 1.0
                rows.append(r)
        for i in range(nu):
            for j in range(1, nv - 1):
                r = np.zeros(nu * nv)
                r[index[i, j - 1]] += 1.0
                r[index[i, j]] -= 2.0
                r[index[i, j + 1]] += 1.0
                rows.append(r)
        return np.array(rows) if rows else np.zeros((0, nu * nv))

    def roughness_matrix(self) -> FloatArray:
        """(N, N) symmetric ``R`` with :meth:`roughness` ``= αᵀ R α`` (α flattened in C order)."""
        d = self._second_difference()
        return np.asarray(d.T @ d, dtype=float)

    def roughness(self) -> float:
        """Sum of squared second differences of the control values (see the module docstring)."""
        d = self._second_difference()
        return float(np.sum((d @ self._alpha.ravel()) ** 2))

    def max_jump(self) -> float:
        """``max |α_{i+1} − α_i|`` over neighbouring control values (wrapping along u for a loop)."""
        a = self._alpha
        jumps = [0.0]
        if a.shape[0] > 1:
            jumps.append(float(np.max(np.abs(np.diff(a, axis=0)))))
            if self.periodic:
                jumps.append(float(np.max(np.abs(a[0] - a[-1]))))
        if a.shape[1] > 1:
            jumps.append(float(np.max(np.abs(np.diff(a, axis=1)))))
        return max(jumps)

    def __repr__(self) -> str:
        return (f"ElasticField({self.family!r}, coefficients shape {self._shape}, "
                f"range [{float(self._alpha.min()):g}, {float(self._alpha.max()):g}])")


def _bool(value: Any) -> bool:
    if not isinstance(value, bool):
        raise fail("periodic", "a bool", value)
    return value
