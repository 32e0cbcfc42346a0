"""Anderson acceleration of a fixed-point iteration (the Coulomb limits of the frictional solve)."""

from __future__ import annotations

import numpy as np
import pytest

from supportfem.errors import InvalidInputError
from supportfem.solver.anderson import AndersonAcceleration


def _affine_contraction(n: int = 40, rate: float = 0.9) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``G(y) = A y + c`` with spectral radius ``rate`` and its fixed point."""
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    a = q @ np.diag(np.linspace(-rate, rate, n)) @ q.T
    c = rng.uniform(1.0, 2.0, n)
    return a, c, np.linalg.solve(np.eye(n) - a, c)


def _iterations(mixer: AndersonAcceleration, a: np.ndarray, c: np.ndarray, y_star: np.ndarray) -> int:
    y = np.zeros_like(c)
    for k in range(1, 400):
        y = mixer.step(y, a @ y + c)
        if np.max(np.abs(y - y_star)) < 1e-10 * np.max(np.abs(y_star)):
            return k
    return 400


def test_plain_iteration_converges_at_the_contraction_rate() -> None:
    a, c, y_star = _affine_contraction()
    k = _iterations(AndersonAcceleration(depth=0, lower=None), a, c, y_star)
    # 0.9^k · |y*| ≈ 1e-10 |y*|  →  k ≈ ln(1e-10) / ln(0.9) ≈ 219
    assert 200 <= k <= 240


def test_anderson_is_far_faster_on_an_affine_contraction() -> None:
    a, c, y_star = _affine_contraction()
    k_plain = _iterations(AndersonAcceleration(depth=0, lower=None), a, c, y_star)
    k_aa = _iterations(AndersonAcceleration(depth=8, lower=None, restart=10.0), a, c, y_star)
    # measured 54 against 211 (40 eigenvalues spread over [−0.9, 0.9]: a windowed GMRES)
    assert k_aa < k_plain / 3


def test_iterates_are_projected_onto_the_lower_bound() -> None:
    mixer = AndersonAcceleration(depth=2, lower=0.0)
    y = np.array([1.0, 1.0])
    out = mixer.step(y, np.array([-1.0, 0.5]))
    assert np.array_equal(out, [0.0, 0.5])
    out = mixer.step(out, np.array([-3.0, 0.4]))
    assert np.all(out >= 0.0)


def test_history_is_cleared_when_the_residual_grows() -> None:
    mixer = AndersonAcceleration(depth=3, lower=None, restart=1.0)
    mixer.step(np.zeros(2), np.ones(2) * 1e-3)
    out = mixer.step(np.zeros(2), np.ones(2))  # residual 1000× larger: plain step, history reset
    assert mixer.restarts == 1
    assert np.array_equal(out, np.ones(2))


@pytest.mark.parametrize("kw", [{"depth": -1}, {"restart": 0.0}, {"depth": 1.5}])
def test_bad_parameters(kw: dict[str, float]) -> None:
    with pytest.raises(InvalidInputError):
        AndersonAcceleration(**kw)  # type: ignore[arg-type]
