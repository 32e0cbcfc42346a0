"""The plain-array fast paths of the orthotropic law equal the reference (jet / scipy) paths.

``OrthotropicTaut.derivatives`` / ``.line`` (the chain rule written out), the batched
tension-field solver that uses them, and the tensile curves' table evaluation must give the
numbers of the generic code they replace: the jets of ``OrthotropicTaut.__call__``, the
relaxation of a taut energy given as a plain jet function, and scipy's ``PPoly``.
"""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest

from supportfem.materials import OrthotropicCurveLaw, TensileCurve
from supportfem.materials._jet import Jet, cauchy_green_jets
from supportfem.materials._joined import JoinedCurves
from supportfem.materials._tension_field import relax

EPS = np.linspace(0.0, 0.8, 17)
WALE = TensileCurve(EPS, 1200 * EPS * (1 + 0.5 * EPS + 1.0 * EPS**2), name="wale")
COURSE = TensileCurve(EPS, 500 * EPS * (1 + 0.3 * EPS + 2.0 * EPS**2), name="course")
GAMMA = np.linspace(0.0, 0.6, 13)
SHEAR = TensileCurve(GAMMA, 60 * GAMMA * (1 + GAMMA), name="shear")


def _laws() -> list[OrthotropicCurveLaw]:
    e1, e2 = WALE.initial_modulus, COURSE.initial_modulus
    return [
        OrthotropicCurveLaw(WALE, COURSE, shear=80.0, poisson=(0.5, 0.5 * e2 / e1)),
        OrthotropicCurveLaw(WALE, COURSE, shear=80.0, poisson=(0.5, 0.2), orientation=0.7),
        OrthotropicCurveLaw(WALE, COURSE, shear=SHEAR, poisson=(0.45, 0.3), orientation=-0.3),
    ]


def _states(n: int, seed: int) -> np.ndarray:
    """Cauchy–Green tensors (C11, C22, C12) from taut, wrinkled and slack deformations, plus edge cases."""
    rng = np.random.default_rng(seed)
    f = np.eye(2) + 0.25 * rng.standard_normal((n, 2, 2))
    f[np.linalg.det(f) < 0.3] = np.eye(2)
    c = np.einsum("nki,nkj->nij", f, f)
    extra = np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 1e-14], [1.0 + 1e-13, 1.0 - 1e-13, 0.0], [1.1, 0.9, 0.0],
                      [0.9, 1.1, 0.0], [0.8, 0.8, 0.0], [1.3, 0.7, 0.2], [1.9, 1.0, 0.1]])
    return np.concatenate([np.stack([c[:, 0, 0], c[:, 1, 1], c[:, 0, 1]], axis=1), extra])


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


@pytest.mark.parametrize("k", range(3))
def test_fast_taut_energy_equals_the_jets(k: int) -> None:
    taut = _laws()[k].taut
    c = _states(400, k)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        jet = taut(*cauchy_green_jets(c))
        val, d, h = taut.derivatives(c)
        rng = np.random.default_rng(10 + k)
        m = rng.standard_normal(c.shape)
        beta = 0.01 * rng.random(len(c))
        comps = [Jet(c[:, j] + beta * m[:, j], m[:, j:j + 1].copy(), np.zeros((len(c), 1, 1))) for j in range(3)]
        line_jet = taut(*comps)
        lv, l1, l2 = taut.line(c, m, beta)
    assert _rel(val, jet.val) < 1e-13
    assert _rel(d, jet.d) < 1e-13
    assert _rel(h, jet.h) < 1e-13
    assert np.array_equal(h, h.transpose(0, 2, 1))
    assert _rel(lv, line_jet.val) < 1e-13
    assert _rel(l1, line_jet.d[:, 0]) < 1e-13
    assert _rel(l2, line_jet.h[:, 0, 0]) < 1e-13


@pytest.mark.parametrize("k", range(3))
def test_fast_relaxation_equals_the_jet_relaxation(k: int) -> None:
    """``relax`` on the taut object (fast path) and on the same energy as a bare jet function."""
    law = _laws()[k]
    c = _states(300, 20 + k)

    def jets_only(c1: Jet, c2: Jet, c3: Jet) -> Jet:
        return law.taut(c1, c2, c3)

    kw = {"modulus": law.reference_modulus, "residual": law.residual_stiffness, "smoothing": law.wrinkle_smoothing}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fast = relax(law.taut, c, **kw)
        ref = relax(jets_only, c, **kw)
    assert np.array_equal(fast.state, ref.state)
    assert np.sum(fast.state == 1) > 20  # wrinkled points are exercised
    assert _rel(fast.w, ref.w) < 1e-12
    assert _rel(fast.dw, ref.dw) < 1e-12
    # the tangent's Schur complement carries σ/β: round-off is amplified where β is small (~1e-12 seen at β ~ 5e-4)
    assert _rel(fast.ddw, ref.ddw) < 1e-10
    wr = fast.state == 1
    np.testing.assert_allclose(fast.beta[wr], ref.beta[wr], rtol=1e-9, atol=1e-13)


@pytest.mark.parametrize("n", [300, 5000])  # bisection and bucket interval search
def test_curve_tables_equal_scipy_ppoly(n: int) -> None:
    rng = np.random.default_rng(n)
    grids = [EPS, np.concatenate([[0.0], np.sort(rng.random(30)) * 0.7]), np.array([0.0, 1e-3, 0.5, 0.51, 2.0])]
    for x in grids:
        force = np.cumsum(rng.random(len(x)))
        force[0] = 0.0
        cv = TensileCurve(x, force)
        e = np.concatenate([rng.random(n) * 1.2 * x[-1] - 0.05, x, np.nextafter(x, 3.0), np.nextafter(x, -1.0)])
        inside = np.clip(e, 0.0, x[-1])
        u, nn, dn = cv._raw(e)
        inner = (e > 0.0) & (e <= x[-1])
        for got, pp in ((u, cv._ipchip), (nn, cv._pchip), (dn, cv._dpchip)):
            assert np.array_equal(got[inner], pp(inside)[inner])
        assert np.all(u[e <= 0.0] == 0.0) and np.all(nn[e <= 0.0] == 0.0)
        beyond = e > x[-1]
        d = e[beyond] - x[-1]
        np.testing.assert_array_equal(dn[beyond], cv._slope_end)
        np.testing.assert_allclose(nn[beyond], cv._n_end + cv._slope_end * d, rtol=1e-15)


def test_joined_curves_equal_separate_evaluation() -> None:
    rng = np.random.default_rng(5)
    a, b = rng.random(700) * 1.1 - 0.05, rng.random(300) * 0.9
    joined = JoinedCurves((WALE, COURSE)).raw([a, b])
    sep = [np.concatenate([p, q]) for p, q in zip(WALE._raw(a), COURSE._raw(b), strict=True)]
    for got, want in zip(joined, sep, strict=True):
        assert np.array_equal(got, want)


def test_cached_tables_survive_pickling_and_old_pickles() -> None:
    law = _laws()[2]
    c = _states(50, 3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        w0 = law.energy_derivatives(c)[0]
        clone = pickle.loads(pickle.dumps(law))
        # an object pickled before the caches existed has none of them
        for obj in (clone.taut, clone.wale, clone.course, clone.shear):
            for key in ("_joined", "_identity", "_pp_pieces"):
                obj.__dict__.pop(key, None)
        w1 = clone.energy_derivatives(c)[0]
    assert np.array_equal(w0, w1)
