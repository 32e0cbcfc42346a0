"""The strip tensile test simulated at the level of a membrane law.

A long strip pulled along the reference direction ``a`` (angle ``angle`` from the pattern's
``u`` axis) with free edges carries a uniaxial stress: the second Piola–Kirchhoff stress is
``S = S_aa a⊗a``. In the frame ``(a, a⊥)`` the stretch ``λ`` fixes ``C_aa = λ²``; the width
``C_⊥⊥`` and — for an off-axis pull of an anisotropic fabric — the in-plane shear ``C_a⊥``
are free and solved from ``S_⊥⊥ = S_a⊥ = 0`` by Newton's method on the law's own consistent
tangent. The nominal force per reference width is ``N = λ S_aa`` (the tester's ``F / b0``)
and the Cauchy tension per current width ``T = N λ / J``, ``J = √det C``.

This is the "round trip" of the verification suite: a law built from a curve must give back
the curve's data points.
"""

from __future__ import annotations

import inspect
import math
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray, IntArray
from .._validation import check_array, check_real, fail
from ..errors import ConvergenceError, ExtrapolationWarning
from .membrane import MembraneLaw

__all__ = ["StripTest", "frame_matrix", "simulate_strip_test"]


@dataclass(frozen=True)
class StripTest:
    """Result of :func:`simulate_strip_test` for ``k`` strains.

    Attributes
    ----------
    strain
        (k,) imposed engineering strains ``λ − 1`` along the strip.
    force_per_width
        (k,) nominal force per reference width ``N`` [N/m].
    transverse_stretch
        (k,) width stretch ``√C_⊥⊥`` [-].
    shear
        (k,) ``C_a⊥`` [-] (zero for a pull along a material axis).
    tension
        (k,) Cauchy tension per current width ``T`` [N/m].
    state
        (k,) law state at the solution (0 taut, 1 wrinkled, 2 slack).
    iterations
        Newton iterations used.
    """

    strain: FloatArray
    force_per_width: FloatArray
    transverse_stretch: FloatArray
    shear: FloatArray
    tension: FloatArray
    state: IntArray
    iterations: int


def frame_matrix(angle: float) -> FloatArray:
    """(3, 3) map ``c = T c̃`` from frame components ``(C_aa, C_⊥⊥, C_a⊥)`` to ``(C11, C22, C12)``."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([
        [c * c, s * s, -2.0 * c * s],
        [s * s, c * c, 2.0 * c * s],
        [c * s, -c * s, c * c - s * s],
    ])


def simulate_strip_test(
    law: MembraneLaw,
    strain: ArrayLike,
    *,
    angle: float = 0.0,
    tol: float = 1e-12,
    max_iter: int = 40,
    stages: int = 4,
) -> StripTest:
    """Simulate free-edge strip tests of ``law`` at the engineering strains ``strain`` (k,).

    The width and shear are found by minimising the energy over ``(ln √C_⊥⊥, γ)`` with
    ``C_a⊥ = λ √C_⊥⊥ sin γ`` (always positive definite), by Newton's method with an Armijo line
    search on the energy and absolute-value eigenvalues of the 2×2 Hessian (a descent
    direction even where the law is not convex), vectorised over all strains and continued
    in ``stages`` equal load fractions.

    Parameters
    ----------
    law
        Any :class:`~supportfem.materials.membrane.MembraneLaw`.
    strain
        (k,) strains ``λ − 1`` ≥ 0 along the strip.
    angle
        Direction of the strip [rad] from the pattern's ``u`` axis (for an
        :class:`~supportfem.materials.orthotropic.OrthotropicCurveLaw` with orientation α,
        ``angle = α`` is a wale test, ``α + π/2`` a course test, ``α + π/4`` a bias test).
    tol
        Convergence: ``|S_⊥⊥|, |S_a⊥| ≤ tol × (|S_aa| + reference_modulus)``.
    """
    if not isinstance(law, MembraneLaw):
        raise fail("law", "a MembraneLaw", type(law).__name__)
    eps = check_array(strain, "strain", ndim=1)
    if np.any(eps < 0.0):
        raise fail("strain", "non-negative strains", f"{float(eps.min()):g}")
    phi = check_real(angle, "angle")
    t = frame_matrix(phi)
    k = len(eps)
    y = np.zeros((k, 2))  # (m, g): C_⊥⊥ = e^{2m}, C_a⊥ = λ e^m sin g
    scale = float(law.reference_modulus)
    quiet = "check_range" in inspect.signature(law.energy_derivatives).parameters

    def frame_c(lam: FloatArray, yy: FloatArray) -> FloatArray:
        em = np.exp(yy[:, 0])
        return np.stack([lam * lam, em * em, lam * em * np.sin(yy[:, 1])], axis=1)

    def evaluate(lam: FloatArray, yy: FloatArray, final: bool = False
                 ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``W``, ``∂W/∂c̃`` (n, 3), and gradient (n, 2) / Hessian (n, 2, 2) in ``y``."""
        ct = frame_c(lam, yy)
        if final:
            w, d, h = law.energy_derivatives(ct @ t.T)
        elif quiet:
            w, d, h = law.energy_derivatives(ct @ t.T, check_range=False)  # type: ignore[call-arg]
        else:  # trial states may overshoot the curve's range; only the solution is checked
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ExtrapolationWarning)
                w, d, h = law.energy_derivatives(ct @ t.T)
        g = d @ t
        hh = np.einsum("ki,nkl,lj->nij", t, h, t)[:, 1:, 1:]
        em, sg, cg = np.exp(yy[:, 0]), np.sin(yy[:, 1]), np.cos(yy[:, 1])
        jac = np.zeros((len(yy), 2, 2))
        jac[:, 0, 0] = 2.0 * em * em
        jac[:, 1, 0] = lam * em * sg
        jac[:, 1, 1] = lam * em * cg
        grad = np.einsum("nki,nk->ni", jac, g[:, 1:])
        hess = np.einsum("nki,nkl,nlj->nij", jac, hh, jac)
        hess[:, 0, 0] += g[:, 1] * 4.0 * em * em + g[:, 2] * lam * em * sg
        hess[:, 0, 1] += g[:, 2] * lam * em * cg
        hess[:, 1, 0] += g[:, 2] * lam * em * cg
        hess[:, 1, 1] -= g[:, 2] * lam * em * sg
        return w, g, grad, hess

    total = 0
    for stage in range(1, stages + 1):
        lam = 1.0 + eps * stage / stages
        for _ in range(max_iter):
            w, g, grad, hess = evaluate(lam, y)
            size = np.abs(g[:, 1:]).max(axis=1)
            lim = tol * (np.abs(g[:, 0]) + scale)
            todo = size > lim
            if not np.any(todo):
                break
            total += 1
            ev, vec = np.linalg.eigh(hess)
            floor = 1e-12 * (np.abs(ev).max(axis=1, keepdims=True) + 1e-300)
            ev = np.maximum(np.abs(ev), floor)
            step = -np.einsum("nij,nj->ni", vec, np.einsum("nji,nj->ni", vec, grad) / ev)
            big = np.linalg.norm(step, axis=1)
            step *= np.minimum(1.0, 0.25 / np.maximum(big, 1e-300))[:, None]  # trust radius in (ln μ, γ)
            slope = np.einsum("ni,ni->n", grad, step)
            fac = np.ones(k)
            for _ls in range(30):
                w2, g2, _, _ = evaluate(lam, y + fac[:, None] * step)
                size2 = np.abs(g2[:, 1:]).max(axis=1)
                ok = (w2 <= w + 1e-4 * fac * slope + 1e-15 * np.abs(w)) | (size2 <= lim) | ~todo
                if np.all(ok):
                    break
                fac = np.where(ok, fac, 0.5 * fac)
            y = y + (fac * todo)[:, None] * step
        else:
            raise ConvergenceError(
                f"strip test did not converge in {max_iter} iterations (load stage {stage} of {stages})",
                remedy="check the law at these strains (e.g. extrapolation far beyond the curve) or raise 'stages'",
            )
    lam = 1.0 + eps
    _, g, _, _ = evaluate(lam, y, final=True)
    ct = frame_c(lam, y)
    n = lam * 2.0 * g[:, 0]
    jdet = np.sqrt(lam * lam * ct[:, 1] - ct[:, 2] ** 2)
    state = np.asarray(law.state(ct @ t.T), dtype=np.int64)
    return StripTest(
        strain=eps, force_per_width=n, transverse_stretch=np.sqrt(ct[:, 1]), shear=ct[:, 2],
        tension=n * lam / jdet, state=state, iterations=total,
    )
