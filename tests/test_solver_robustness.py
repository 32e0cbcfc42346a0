"""Robustness devices of the membrane–contact solver (law cache, warm-started queries, predictor fallback).

Each test checks an exact property: the cached kernel evaluation equals a fresh one bit for bit,
a warm-started closest-point query equals a cold one, and Newton whose predictor tangent is
useless still reaches the exact root.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

import supportfem as sf
from supportfem.solver.contact import NodalContact
from supportfem.solver.kernel import MembraneKernel
from supportfem.solver.linsolve import get_linear_solver
from supportfem.solver.newton import NewtonOptions, newton

Eval = tuple[float, np.ndarray, sp.csr_matrix | None, float]

CURVE = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
FABRIC = sf.Fabric.isotropic(CURVE, poisson=0.3)


def _stretched_band() -> tuple[MembraneKernel, np.ndarray]:
    pm = sf.Band(0.2, 0.04, closed=False).mesh(0.01)
    kernel = MembraneKernel(pm, FABRIC.law)
    rng = np.random.default_rng(0)
    x = np.c_[1.1 * pm.points, np.zeros(pm.n_nodes)] + 1e-4 * rng.standard_normal((pm.n_nodes, 3))
    return kernel, x


def test_kernel_cache_is_exact() -> None:
    """A repeated evaluation (served by the law cache) equals a fresh kernel's, bit for bit."""
    kernel, x = _stretched_band()
    first = kernel.evaluate(x, tangent=False)
    again = kernel.evaluate(x, tangent=True)
    fresh = MembraneKernel(kernel.pattern, FABRIC.law).evaluate(x, tangent=True)
    assert again.energy == fresh.energy == first.energy
    np.testing.assert_array_equal(again.residual, fresh.residual)
    assert again.tangent is not None and fresh.tangent is not None
    assert abs(again.tangent - fresh.tangent).max() == 0.0


def test_kernel_cache_follows_new_positions_and_law() -> None:
    """The cache never serves a stale answer: new positions or a new law are re-evaluated."""
    kernel, x = _stretched_band()
    e1 = kernel.evaluate(x, tangent=False).energy
    y = x.copy()
    y[:, 0] *= 1.05
    e2 = kernel.evaluate(y, tangent=False).energy
    assert e2 > e1 > 0.0  # more stretch, more energy
    kernel.law = sf.Fabric.isotropic(sf.TensileCurve([0.0, 0.25, 0.5], [0.0, 130.0, 260.0]), poisson=0.3).law
    e3 = kernel.evaluate(y, tangent=False).energy
    assert e3 == MembraneKernel(kernel.pattern, kernel.law).evaluate(y, tangent=False).energy
    assert e3 != e2


def test_warm_started_contact_query_is_exact() -> None:
    """NodalContact on a triangulated body reuses the last faces; the answer equals a cold query."""
    body = sf.TriangulatedBody.cylinder(0.1, 0.3, 48, 6, bottom=-0.15)
    rng = np.random.default_rng(1)
    th = rng.uniform(0.0, 2.0 * np.pi, 200)
    pts = np.c_[0.1 * np.cos(th), 0.1 * np.sin(th), rng.uniform(-0.05, 0.05, 200)]
    contact = NodalContact(body, sf.PenaltyContact(1e6), np.full(200, 1e-4), friction=0.0, tangential_stiffness=1e6)
    contact.evaluate(pts, tangent=False)
    assert contact.last_faces is not None
    moved = pts * 1.002 + np.array([0.0, 0.0, 0.003])
    warm = contact.evaluate(moved, tangent=False).query
    cold = body.query(moved)
    np.testing.assert_allclose(warm.gap, cold.gap, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(warm.normal, cold.normal, rtol=0.0, atol=1e-12)


class _BadPredictor:
    """``E = Σ (x⁴/4 − x)``, root ``x = 1``; the predictor tangent (``first=True``) has the wrong sign."""

    def evaluate(self, x: np.ndarray, *, tangent: bool, first: bool) -> Eval:
        e = float(np.sum(0.25 * x**4 - x))
        r = x**3 - 1.0
        k = None
        if tangent:
            d = -np.ones_like(x) if first else 3.0 * x**2
            k = sp.diags(d).tocsr()
        return e, r, k, 1.0


def test_newton_falls_back_from_a_useless_predictor() -> None:
    """Energy and residual line searches both reach the exact root despite the predictor."""
    x0 = np.full(4, 2.0)
    for ls in ("energy", "residual"):
        out = newton(_BadPredictor(), x0, free=np.ones(4, dtype=bool), mass=np.ones(4),
                     solve=get_linear_solver("superlu"), options=NewtonOptions(rtol=1e-12, line_search=ls))
        assert out.converged, (ls, out.reason)
        np.testing.assert_allclose(out.x, 1.0, rtol=0.0, atol=1e-10)


def test_newton_stagnation_exit_is_optional() -> None:
    """With ``stall_iterations`` set, a problem whose residual cannot decrease ends as "stagnation"."""

    class Flat:
        def evaluate(self, x: np.ndarray, *, tangent: bool, first: bool) -> Eval:
            # a constant force along a direction of zero energy change: no step helps
            return 0.0, np.ones_like(x), sp.identity(len(x), format="csr") if tangent else None, 1.0

    out = newton(Flat(), np.zeros(3), free=np.ones(3, dtype=bool), mass=np.ones(3), solve=get_linear_solver("superlu"),
                 options=NewtonOptions(line_search="residual", stall_iterations=3, max_shift=1e-3))
    assert not out.converged
    assert out.reason in ("stagnation", "line search failed")


class _NoisyEnergy:
    """``E = Σ (x⁴/4 − x) + 10³`` returned with a round-off-sized drift (every call 1e-14 lower)
    and a tangent 0.3× the true one, so a full Newton step overshoots the root ``x = 1`` 3.3-fold."""

    def __init__(self) -> None:
        self.calls = 0

    def evaluate(self, x: np.ndarray, *, tangent: bool, first: bool) -> Eval:
        self.calls += 1
        e = float(np.sum(0.25 * x**4 - x)) + 1e3 - 1e-14 * self.calls
        r = x**3 - 1.0
        k = sp.diags(0.9 * x**2).tocsr() if tangent else None
        return e, r, k, 1.0


def test_energy_line_search_ignores_energy_round_off() -> None:
    """Near the root the predicted energy change (~1e-20) is far below the energy's round-off
    (~1e-13 on 10³): the step must then be judged by the residual, else the noisy energy accepts
    the overshooting steps and the residual stalls near 1e-7 (what happened before the fix)."""
    out = newton(_NoisyEnergy(), np.full(3, 2.0), free=np.ones(3, dtype=bool), mass=np.ones(3),
                 solve=get_linear_solver("superlu"), options=NewtonOptions(rtol=1e-12, max_iterations=200))
    assert out.converged, (out.reason, out.history[-5:])
    np.testing.assert_allclose(out.x, 1.0, rtol=0.0, atol=1e-12)


class _NoiseFloor:
    """``r = x³ − 1`` plus a deterministic pseudo-random error of 1e-9 per evaluation: no
    iterate can get below ~1e-9, whatever the tolerance asks."""

    def __init__(self) -> None:
        self.rng = np.random.default_rng(3)

    def evaluate(self, x: np.ndarray, *, tangent: bool, first: bool) -> Eval:
        r = x**3 - 1.0 + 1e-9 * self.rng.uniform(-1.0, 1.0, x.shape)
        k = sp.diags(3.0 * x**2).tocsr() if tangent else None
        return float(np.sum(0.25 * x**4 - x)), r, k, 1.0


def test_newton_accepts_the_best_iterate_above_a_noise_floor() -> None:
    """Below ``accept_rtol`` a stalled iteration returns its best iterate as converged; without it
    the same problem fails at the iteration limit."""
    kw = {"free": np.ones(3, dtype=bool), "mass": np.ones(3), "solve": get_linear_solver("superlu")}
    out = newton(_NoiseFloor(), np.full(3, 2.0), options=NewtonOptions(rtol=1e-13, accept_rtol=1e-6), **kw)
    assert out.converged and out.reason == "converged to accept_rtol"
    np.testing.assert_allclose(out.x, 1.0, rtol=0.0, atol=3.4e-7)  # |r| ≤ 1e-6 with r′ = 3: |x − 1| ≤ 3.4e-7
    assert out.history[-1] <= 1e-6
    strict = newton(_NoiseFloor(), np.full(3, 2.0), options=NewtonOptions(rtol=1e-13), **kw)
    assert not strict.converged and strict.reason == "maximum iterations"


class _Springs:
    """Two nodes on springs to ``a``: ``E = ½ k Σ |x − a|²`` (a quadratic: one Newton step from anywhere)."""

    def __init__(self) -> None:
        self.a = np.array([0.30, -0.10, 0.05, -0.20, 0.40, 0.10])
        self.points: list[np.ndarray] = []

    def evaluate(self, x: np.ndarray, *, tangent: bool, first: bool) -> Eval:
        self.points.append(x.copy())
        d = x - self.a
        return 0.5 * 50.0 * float(d @ d), 50.0 * d, 50.0 * sp.identity(6, format="csr") if tangent else None, 1.0


def test_trust_radius_bounds_every_nodal_step() -> None:
    """With ``max_step`` no evaluated point moves any node further than the radius from the iterate
    it was tried from, and Newton still ends at the exact minimum; without it one full step of
    0.46 m (node 2) solves the quadratic."""
    kw = {"free": np.ones(6, dtype=bool), "mass": np.ones(6), "solve": get_linear_solver("superlu")}
    free_run = _Springs()
    out = newton(free_run, np.zeros(6), options=NewtonOptions(rtol=1e-12), **kw)
    assert out.converged and out.iterations <= 2  # the initial shift (1e-8) leaves a 1e-8 remainder
    bounded = _Springs()
    out = newton(bounded, np.zeros(6), options=NewtonOptions(rtol=1e-12, max_step=0.05, max_iterations=200), **kw)
    assert out.converged, out.reason
    np.testing.assert_allclose(out.x, bounded.a, rtol=0.0, atol=1e-12)
    assert out.iterations >= 10  # 0.46 m in steps of at most 0.05 m
    pts = bounded.points
    for j in range(1, len(pts)):
        nearest = min(float(np.max(np.linalg.norm((pts[j] - p).reshape(-1, 3), axis=1))) for p in pts[:j])
        assert nearest <= 0.05 * (1.0 + 1e-12)


def test_scaled_trust_step_moves_the_longest_node_by_the_radius() -> None:
    """With ``trust_step="scale"`` a step longer than ``max_step`` keeps its Newton direction and is
    cut to the radius: on the quadratic the farthest node (0.458 m from its minimum) walks straight
    to it in steps of exactly 0.05 m, ⌈0.458 / 0.05⌉ = 10 iterations, and the end is the exact minimum."""
    kw = {"free": np.ones(6, dtype=bool), "mass": np.ones(6), "solve": get_linear_solver("superlu")}
    run = _Springs()
    opts = NewtonOptions(rtol=1e-12, max_step=0.05, max_iterations=200, trust_step="scale")
    out = newton(run, np.zeros(6), options=opts, **kw)
    assert out.converged, out.reason
    np.testing.assert_allclose(out.x, run.a, rtol=0.0, atol=1e-12)
    far = float(np.linalg.norm(run.a[3:]))
    assert out.iterations in (math.ceil(far / 0.05), math.ceil(far / 0.05) + 1)  # +1: the 1e-8 shift's remainder
    first = run.points[1] - run.points[0]
    np.testing.assert_allclose(np.linalg.norm(first[3:]), 0.05, rtol=1e-12)
    np.testing.assert_allclose(first / np.linalg.norm(first), run.a / np.linalg.norm(run.a), atol=1e-9)


def test_secant_trust_step_and_shift_memory_keep_the_radius_and_the_minimum() -> None:
    """``trust_step="secant"`` (with and without ``shift_memory``): no evaluated point moves a node further
    than the radius from the iterate it was tried from, and Newton still ends at the exact minimum."""
    kw = {"free": np.ones(6, dtype=bool), "mass": np.ones(6), "solve": get_linear_solver("superlu")}
    for memory in (False, True):
        run = _Springs()
        opts = NewtonOptions(rtol=1e-12, max_step=0.05, max_iterations=200, trust_step="secant", shift_memory=memory)
        out = newton(run, np.zeros(6), options=opts, **kw)
        assert out.converged, out.reason
        np.testing.assert_allclose(out.x, run.a, rtol=0.0, atol=1e-12)
        pts = run.points
        for j in range(1, len(pts)):
            nearest = min(float(np.max(np.linalg.norm((pts[j] - p).reshape(-1, 3), axis=1))) for p in pts[:j])
            assert nearest <= 0.05 * (1.0 + 1e-12)
