"""The graded elastic level field and the two-fabric law."""

from __future__ import annotations

import numpy as np
import pytest

from supportfem import InvalidInputError
from supportfem.design import Band
from supportfem.materials import ElasticField, GradedFabricLaw, IsotropicCurveLaw, TensileCurve

L, W = 1.0, 0.12
RNG = np.random.default_rng(11)
UV = np.stack([RNG.uniform(0.0, L, 500), RNG.uniform(-W / 2, W / 2, 500)], axis=1)


def test_uniform_and_partition_of_unity() -> None:
    assert np.all(ElasticField.uniform(1.0).evaluate(UV) == 1.0)
    for f in (ElasticField.bspline(np.ones((8, 4)), length=L, width=W),
              ElasticField.bspline(np.ones(5), length=L, width=W, periodic=False, degree=2),
              ElasticField.radial(np.ones((6, 3)), length=L, width=W),
              ElasticField.radial(np.ones(4), length=L, width=W, periodic=False)):
        np.testing.assert_allclose(f.evaluate(UV), 1.0, rtol=0, atol=1e-14)


def test_zones_levels_jumps_and_roughness() -> None:
    z = ElasticField.zones([0.25, 0.5, 0.75], [1.0, 2.0, 2.0, 1.5], length=L)
    e = z.evaluate(np.array([[0.1, 0.0], [0.25, 0.0], [0.6, 0.01], [0.9, 0.0], [1.1, 0.0], [-0.05, 0.0]]))
    np.testing.assert_allclose(e, [1.0, 2.0, 2.0, 1.5, 1.0, 1.5])  # periodic: u wraps at the seam
    assert z.max_jump() == pytest.approx(1.0)
    # cyclic second differences α[i-1] - 2α[i] + α[i+1] of (1, 2, 2, 1.5): 1.5, -1, -0.5, 0
    assert z.roughness() == pytest.approx(1.5**2 + 1.0 + 0.5**2 + 0.0)
    open_z = ElasticField.zones([0.5], [1.0, 3.0], length=L, periodic=False)
    assert open_z.max_jump() == 2.0 and open_z.roughness() == 0.0


def test_bspline_is_smooth_periodic_and_bounded_by_its_coefficients() -> None:
    a = RNG.uniform(0.5, 2.0, (8, 3))
    f = ElasticField.bspline(a, length=L, width=W)
    e = f.evaluate(UV)
    assert a.min() <= e.min() and e.max() <= a.max()
    seam = f.evaluate(np.array([[0.0, 0.01], [L - 1e-12, 0.01]]))
    assert seam[0] == pytest.approx(seam[1], rel=1e-9)
    # C² across the seam for cubic splines: second difference of samples straddling u = 0
    h = 1e-4
    u = np.array([-h, 0.0, h])
    vals = f.evaluate(np.stack([u, np.zeros(3)], axis=1))
    inner = f.evaluate(np.stack([u + 0.5, np.zeros(3)], axis=1))
    assert abs(vals[0] - 2 * vals[1] + vals[2]) / h**2 < 10 * max(1.0, abs(inner[0] - 2 * inner[1] + inner[2]) / h**2)
    # clamped across the width: edge values are the edge control values at a knot-free point
    f1 = ElasticField.bspline(np.array([[1.0, 2.0, 3.0]] * 6), length=L, width=W)
    np.testing.assert_allclose(f1.evaluate(np.array([[0.3, -W / 2], [0.3, W / 2]])), [1.0, 3.0])


def test_coefficients_max_jump_roughness_matrix_and_with_coefficients() -> None:
    a = np.array([[1.0, 1.2], [1.5, 1.1], [1.0, 1.0], [2.0, 1.0]])
    f = ElasticField.radial(a, length=L, width=W)
    np.testing.assert_array_equal(f.coefficients, a)
    assert f.max_jump() == pytest.approx(1.0)  # between (3, 0) and (0, 0) across the seam, and (2,0)-(3,0)
    r = f.roughness_matrix()
    assert f.roughness() == pytest.approx(a.ravel() @ r @ a.ravel())
    assert np.allclose(r @ np.ones(8), 0.0)  # constants are not rough
    g = f.with_coefficients(a * 2)
    np.testing.assert_allclose(g.evaluate(UV), 2 * f.evaluate(UV), rtol=1e-13)
    with pytest.raises(InvalidInputError, match=r"shape \(4, 2\)"):
        f.with_coefficients(np.ones(8))


def test_non_positive_levels_are_refused_with_their_location() -> None:
    with pytest.raises(InvalidInputError, match=r"levels\[1\] = -1"):
        ElasticField.zones([0.5], [1.0, -1.0], length=L)
    f = ElasticField.bspline(np.array([1.0, 1.0, -2.0, 1.0, 1.0, 1.0]), length=L, width=W)
    with pytest.raises(InvalidInputError, match=r"e = .* at \(u, v\) = \(0\.3"):
        f.evaluate(np.array([[0.1, 0.0], [1 / 3 - 0.0333, 0.0]]))
    with pytest.raises(InvalidInputError, match="half width"):
        f.evaluate(np.array([[0.1, 0.2]]))
    with pytest.raises(InvalidInputError, match="'breaks_u'"):
        ElasticField.zones([0.5, 0.4], [1.0, 1.0, 1.0], length=L)
    with pytest.raises(InvalidInputError, match="'level'"):
        ElasticField.uniform(0.0)


def test_element_levels_on_a_band_mesh() -> None:
    pm = Band(L, W).mesh(0.02)
    z = ElasticField.zones([0.5], [2.0, 1.0], length=L)
    lev = z.element_levels(pm)
    cent = pm.mesh.p[:, pm.mesh.t].mean(axis=1)
    assert lev.shape == (pm.mesh.nelements,)
    np.testing.assert_array_equal(lev, np.where(cent[0] < 0.5, 2.0, 1.0))


def test_graded_law_interpolates_two_fabrics() -> None:
    eps = np.linspace(0.0, 0.6, 13)
    a = IsotropicCurveLaw(TensileCurve(eps, 400 * eps), poisson=0.3)
    b = IsotropicCurveLaw(TensileCurve(eps, 900 * eps + 500 * eps**2), poisson=0.3)
    g = GradedFabricLaw(a, b)
    c = np.array([[1.2, 1.0, 0.05], [1.1, 0.9, 0.0], [1.3, 1.1, -0.1]])
    phi = np.array([0.0, 0.5, 1.0])
    w, _, _ = g.energy_derivatives(c, phi)
    wa, wb = a.energy_derivatives(c)[0], b.energy_derivatives(c)[0]
    np.testing.assert_allclose(w, (1 - phi) * wa + phi * wb)
    np.testing.assert_allclose(g.energy_derivatives(c)[0], wa)
    assert g.reference_modulus == b.reference_modulus
    with pytest.raises(InvalidInputError, match="'weight'"):
        g.energy_derivatives(c, np.array([0.0, 2.0, 0.0]))
