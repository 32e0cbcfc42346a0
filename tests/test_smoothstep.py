"""The package's one smooth step: values, derivatives against finite differences, smoothness at the ends."""

from __future__ import annotations

import numpy as np
import pytest

from supportfem._smoothstep import Degree, smoothstep
from supportfem.errors import InvalidInputError


@pytest.mark.parametrize("degree", [3, 5])
def test_values_at_the_ends_and_the_middle(degree: Degree) -> None:
    t = np.array([-1.0, 0.0, 0.5, 1.0, 2.0])
    assert np.array_equal(smoothstep(t, degree=degree), [0.0, 0.0, 0.5, 1.0, 1.0])


@pytest.mark.parametrize("degree", [3, 5])
def test_antisymmetric_about_one_half_and_monotone(degree: Degree) -> None:
    t = np.linspace(0.0, 1.0, 201)
    s = smoothstep(t, degree=degree)
    # round-off of terms up to 15 t⁴ in size: a few 1e-15
    np.testing.assert_allclose(s + s[::-1], 1.0, rtol=0.0, atol=1e-14)
    assert np.all(np.diff(s) > 0.0)


def test_the_polynomials() -> None:
    t = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(smoothstep(t, degree=3), 3 * t**2 - 2 * t**3, rtol=0.0, atol=1e-14)
    np.testing.assert_allclose(smoothstep(t), 10 * t**3 - 15 * t**4 + 6 * t**5, rtol=0.0, atol=1e-14)


@pytest.mark.parametrize("degree", [3, 5])
def test_derivatives_match_central_differences(degree: Degree) -> None:
    t = np.linspace(0.02, 0.98, 49)
    h = 1e-5
    s, s1, s2 = smoothstep(t, degree=degree, derivatives=True)
    assert np.array_equal(s, smoothstep(t, degree=degree))
    sp, s1p, _ = smoothstep(t + h, degree=degree, derivatives=True)
    sm, s1m, _ = smoothstep(t - h, degree=degree, derivatives=True)
    # central differences: error O(h² S‴) ≈ 1e-10 on values of order 1
    np.testing.assert_allclose(s1, (sp - sm) / (2 * h), rtol=0.0, atol=1e-8)
    np.testing.assert_allclose(s2, (s1p - s1m) / (2 * h), rtol=0.0, atol=1e-8)


def test_continuity_at_the_ends() -> None:
    """The quintic is C² (S′ = S″ = 0 on both sides of each end); the cubic only C¹ (S″ jumps)."""
    eps = 1e-7
    for end in (0.0, 1.0):
        t = np.array([end - eps, end + eps])
        _, d1, d2 = smoothstep(t, degree=5, derivatives=True)
        np.testing.assert_allclose(d1, 0.0, atol=1e-12)  # S′ ~ 30 ε²
        np.testing.assert_allclose(d2, 0.0, atol=1e-5)  # S″ ~ 60 ε
        _, c1, c2 = smoothstep(t, degree=3, derivatives=True)
        np.testing.assert_allclose(c1, 0.0, atol=1e-6)  # S′ ~ 6 ε
        assert abs(c2[0] - c2[1]) == pytest.approx(6.0, abs=1e-5)  # S″ jumps by 6 at each end
    # outside (0, 1) the clamped step is constant: both derivatives exactly 0
    _, d1, d2 = smoothstep(np.array([-0.5, 0.0, 1.0, 1.5]), degree=3, derivatives=True)
    assert np.array_equal(d1, np.zeros(4)) and np.array_equal(d2, np.zeros(4))


def test_steepest_slopes() -> None:
    """The cubic's steepest slope is 1.5, the quintic's 1.875, both at t = ½."""
    _, c1, _ = smoothstep(np.array([0.5]), degree=3, derivatives=True)
    _, q1, _ = smoothstep(np.array([0.5]), degree=5, derivatives=True)
    assert c1[0] == pytest.approx(1.5, rel=1e-15)
    assert q1[0] == pytest.approx(1.875, rel=1e-15)


def test_a_bad_degree_is_refused() -> None:
    with pytest.raises(InvalidInputError, match=r"'degree'.*Got 4 instead"):
        smoothstep(0.5, degree=4)  # type: ignore[call-overload]
