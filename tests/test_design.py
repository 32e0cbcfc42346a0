"""Belt designs and the four reference schemes: fairness, field properties, limits, complexity."""

from __future__ import annotations

import numpy as np
import pytest

from supportfem.design import (
    SCHEME_NAMES,
    BeltDesign,
    BeltPattern,
    ManufacturingLimits,
    Placement,
    area_mean,
    front_enhanced_scheme,
    gradient_scheme,
    hand_gradient_levels,
    manufacturing_complexity,
    reference_schemes,
    three_zone_scheme,
    uniform_scheme,
)
from supportfem.errors import InvalidInputError
from supportfem.materials import Fabric, TensileCurve
from supportfem.materials.elastic_field import ElasticField


@pytest.fixture(scope="module")
def fabric() -> Fabric:
    return Fabric.isotropic(TensileCurve([0.0, 0.1, 0.3], [0.0, 30.0, 120.0]))


@pytest.fixture(scope="module")
def pattern() -> BeltPattern:
    return BeltPattern.for_body(0.95, prestretch=0.12)


def _inside(pattern: BeltPattern, n: int = 4000, seed: int = 0) -> np.ndarray:
    """(n, 2) random points strictly inside the pattern."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(0.0, pattern.loop_length, n)
    t = rng.uniform(0.01, 0.99, n)
    return np.column_stack([u, pattern.lower_edge(u) + t * pattern.width_at(u)])


def _at(pattern: BeltPattern, u: float, t: float = 0.5) -> np.ndarray:
    return np.array([[u, float(pattern.lower_edge(u) + t * pattern.width_at(u))]])


# ---------------------------------------------------------------------- fairness
@pytest.mark.parametrize("mean_level", [1.0, 1.2])
def test_reference_schemes_share_the_mean_level(fabric: Fabric, pattern: BeltPattern, mean_level: float) -> None:
    designs = reference_schemes(fabric, pattern, 0.12, mean_level=mean_level)
    assert tuple(designs) == SCHEME_NAMES
    for name, d in designs.items():
        assert d.name == name and d.pattern is pattern and d.fabric is fabric and d.prestretch == 0.12
        # exact quadrature (the zoned fields jump at quadrature breakpoints; the B-spline is smooth)
        assert d.mean_level() == pytest.approx(mean_level, rel=1e-9)


def test_mean_level_matches_fine_mesh_average(fabric: Fabric, pattern: BeltPattern) -> None:
    # independent check of the quadrature: element-centroid average on a fine mesh
    pm = pattern.mesh(0.004)
    p = pm.mesh.p[:, pm.mesh.t]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = 0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0])
    cent = p.mean(axis=1).T
    for d in reference_schemes(fabric, pattern, 0.12).values():
        mesh_mean = float(np.sum(area * d.elastic_field.evaluate(cent)) / area.sum())
        # midpoint rule on a 4 mm mesh of a field varying over ≥ 3.5 cm: error ≪ 1e-3
        assert mesh_mean == pytest.approx(1.0, abs=2e-3)


def test_uniform_scheme(fabric: Fabric, pattern: BeltPattern) -> None:
    d = uniform_scheme(fabric, pattern, 0.1, mean_level=1.3)
    np.testing.assert_allclose(d.elastic_field.evaluate(_inside(pattern)), 1.3, rtol=1e-14)
    assert manufacturing_complexity(d) == 0.0


def test_front_enhanced_levels(fabric: Fabric, pattern: BeltPattern) -> None:
    k = 1.6
    d = front_enhanced_scheme(fabric, pattern, 0.1, contrast=k)
    c = 0.5 * pattern.loop_length
    front = float(d.elastic_field.evaluate(_at(pattern, c))[0])
    side = float(d.elastic_field.evaluate(_at(pattern, c + 0.5 * (pattern.front_half_length + pattern.side_end)))[0])
    back = float(d.elastic_field.evaluate(_at(pattern, 0.01))[0])
    assert front / side == pytest.approx(k, rel=1e-12)
    assert side == pytest.approx(back, rel=1e-14)
    # exact normalisation: α_rest (A − A_f + k A_f) = A
    a_front = pattern.zone_areas()["front_support"]
    assert side == pytest.approx(pattern.area() / (pattern.area() + (k - 1.0) * a_front), rel=1e-12)


def test_three_zone_levels_and_sharp_boundaries(fabric: Fabric, pattern: BeltPattern) -> None:
    rel = (1.4, 0.7, 1.05)
    d = three_zone_scheme(fabric, pattern, 0.1, levels=rel)
    f = d.elastic_field
    c = 0.5 * pattern.loop_length
    mid_side = c + 0.5 * (pattern.front_half_length + pattern.side_end)
    lv = [float(f.evaluate(_at(pattern, u))[0]) for u in (c, mid_side, 0.02)]
    np.testing.assert_allclose(np.array(lv) / lv[2], np.array(rel) / rel[2], rtol=1e-12)
    eps = 1e-7
    for b, (left, right) in zip(pattern.zone_boundaries, [(2, 1), (1, 0), (0, 1), (1, 2)], strict=True):
        below = float(f.evaluate(_at(pattern, b - eps))[0])
        above = float(f.evaluate(_at(pattern, b + eps))[0])
        assert below == pytest.approx(lv[left], rel=1e-12)
        assert above == pytest.approx(lv[right], rel=1e-12)


def test_zoned_schemes_mirror_symmetric(fabric: Fabric, pattern: BeltPattern) -> None:
    pts = _inside(pattern, 2000, seed=3)
    mirrored = np.column_stack([pattern.loop_length - pts[:, 0], pts[:, 1]])
    for d in reference_schemes(fabric, pattern, 0.1).values():
        f = d.elastic_field
        np.testing.assert_allclose(f.evaluate(pts), f.evaluate(mirrored), rtol=1e-9, atol=1e-12)


# ---------------------------------------------------------------------- gradient and limits
def test_gradient_within_limits(fabric: Fabric, pattern: BeltPattern) -> None:
    lim = ManufacturingLimits()
    d = gradient_scheme(fabric, pattern, 0.1, limits=lim)
    coeffs = np.asarray(d.elastic_field.coefficients, dtype=float)
    assert coeffs.shape == (24, 3)
    assert d.elastic_field.max_jump() <= lim.delta
    # shifting to the mean level keeps the hand design's steps
    hand = d.elastic_field.with_coefficients(hand_gradient_levels(pattern))
    assert d.elastic_field.max_jump() == pytest.approx(hand.max_jump(), rel=1e-12)
    np.testing.assert_allclose(np.diff(coeffs, axis=0), np.diff(hand.coefficients, axis=0), atol=1e-14)
    assert coeffs.min() >= lim.alpha_min and coeffs.max() <= lim.alpha_max
    vals = d.elastic_field.evaluate(_inside(pattern))
    assert vals.min() >= lim.alpha_min and vals.max() <= lim.alpha_max
    # design intent: low front stiffer than the upper front, front stiffer than the sides
    c = 0.5 * pattern.loop_length
    f = d.elastic_field
    low, high = float(f.evaluate(_at(pattern, c, 0.1))[0]), float(f.evaluate(_at(pattern, c, 0.9))[0])
    side = float(f.evaluate(_at(pattern, 0.25 * pattern.loop_length))[0])
    assert low > high > side


def test_gradient_rejects_hand_designs_outside_limits(fabric: Fabric, pattern: BeltPattern) -> None:
    steep = np.ones(12)
    steep[6] = 1.5
    with pytest.raises(InvalidInputError, match="delta"):
        gradient_scheme(fabric, pattern, 0.1, control_levels=steep)
    with pytest.raises(InvalidInputError, match="delta"):
        gradient_scheme(fabric, pattern, 0.1, limits=ManufacturingLimits(delta=0.1))
    with pytest.raises(InvalidInputError, match="bounds"):
        gradient_scheme(fabric, pattern, 0.1, control_levels=np.full(12, 2.5), normalise=False)
    with pytest.raises(InvalidInputError, match="bounds"):
        gradient_scheme(fabric, pattern, 0.1, mean_level=1.9)
    with pytest.raises(InvalidInputError, match="control_levels"):
        gradient_scheme(fabric, pattern, 0.1, control_levels=np.ones(3))


def test_zoned_schemes_check_bounds(fabric: Fabric, pattern: BeltPattern) -> None:
    with pytest.raises(InvalidInputError, match="bounds"):
        front_enhanced_scheme(fabric, pattern, 0.1, contrast=5.0)
    with pytest.raises(InvalidInputError, match="levels"):
        three_zone_scheme(fabric, pattern, 0.1, levels=(1.0, -1.0, 1.0))
    with pytest.raises(InvalidInputError, match="alpha_max"):
        ManufacturingLimits(alpha_min=1.0, alpha_max=0.5)


# ---------------------------------------------------------------------- complexity
def test_manufacturing_complexity_exact_for_zoned(fabric: Fabric, pattern: BeltPattern) -> None:
    lim = ManufacturingLimits()
    tv_ref = 2.0 * (lim.alpha_max - lim.alpha_min)
    fe = front_enhanced_scheme(fabric, pattern, 0.1)
    c = 0.5 * pattern.loop_length
    jump = float(fe.elastic_field.evaluate(_at(pattern, c))[0] - fe.elastic_field.evaluate(_at(pattern, 0.0))[0])
    # two steps around the loop, no variation across the width
    assert manufacturing_complexity(fe) == pytest.approx(0.5 * 2 * jump / tv_ref + 0.5 * 2 / 8, rel=1e-12)
    tz = three_zone_scheme(fabric, pattern, 0.1)
    f = tz.elastic_field
    mid_side = c + 0.5 * (pattern.front_half_length + pattern.side_end)
    fr, sd, lb = (float(f.evaluate(_at(pattern, u))[0]) for u in (c, mid_side, 0.0))
    tv = 2 * (abs(fr - sd) + abs(sd - lb))
    assert manufacturing_complexity(tz) == pytest.approx(0.5 * tv / tv_ref + 0.5 * 4 / 8, rel=1e-12)


def test_manufacturing_complexity_gradient_is_seamless(fabric: Fabric, pattern: BeltPattern) -> None:
    d = gradient_scheme(fabric, pattern, 0.1)
    r = manufacturing_complexity(d)
    only_variation = manufacturing_complexity(d, variation_weight=1.0, seam_weight=0.0)
    assert 0.0 < r < 0.5
    assert r == pytest.approx(0.5 * only_variation, rel=1e-12)  # no seams counted
    with pytest.raises(InvalidInputError, match="seam_weight"):
        manufacturing_complexity(d, variation_weight=0.7, seam_weight=0.7)


# ---------------------------------------------------------------------- design object
def test_design_closure_field_and_physics(fabric: Fabric) -> None:
    pat = BeltPattern.for_body(0.95, prestretch=0.12, closure="hook_and_loop", overlap=0.06, closure_stiffness=2.5)
    d = three_zone_scheme(fabric, pat, 0.12, placement=Placement(clearance=0.03))
    c = 0.5 * pat.loop_length
    pt = _at(pat, c)
    assert d.solver_field.evaluate(pt)[0] == pytest.approx(2.5 * d.elastic_field.evaluate(pt)[0], rel=1e-14)
    side = _at(pat, 0.25 * pat.loop_length)
    assert d.solver_field.evaluate(side)[0] == pytest.approx(d.elastic_field.evaluate(side)[0], rel=1e-14)
    assert d.mean_level() == pytest.approx(1.0, rel=1e-9)  # closure excluded from the mean
    pm = d.mesh(0.02)
    levels = d.element_levels(pm)
    assert levels.shape == (pm.mesh.nelements,) and np.all(levels > 0)
    closure = pm.zone_names.index("closure")
    front_level = float(d.elastic_field.evaluate(pt)[0])
    np.testing.assert_allclose(levels[pm.zones == closure], 2.5 * front_level, rtol=1e-14)
    kw = d.physics({"pubic_symphysis": (0.0, 0.1, 0.8)})
    assert kw.height == pytest.approx(0.8 + 0.03 + 0.5 * pat.front_width, rel=1e-15)
    assert kw.elastic_field is not None
    assert kw.elastic_field.evaluate(pt)[0] == pytest.approx(2.5 * front_level, rel=1e-14)


def test_area_mean_of_uniform_field(pattern: BeltPattern) -> None:
    assert area_mean(pattern, ElasticField.uniform(0.7)) == pytest.approx(0.7, rel=1e-13)


def test_design_validation(fabric: Fabric, pattern: BeltPattern) -> None:
    field = ElasticField.uniform(1.0)
    with pytest.raises(InvalidInputError, match="pattern"):
        BeltDesign("belt", fabric, field, 0.1)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="fabric"):
        BeltDesign(pattern, "cotton", field, 0.1)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="elastic_field"):
        BeltDesign(pattern, fabric, 1.0, 0.1)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="prestretch"):
        BeltDesign(pattern, fabric, field, -0.2)
    with pytest.raises(InvalidInputError, match="prestretch"):
        reference_schemes(fabric, pattern, 2.0)
    with pytest.raises(InvalidInputError, match="limits"):
        uniform_scheme(fabric, pattern, 0.1, limits=(0.5, 2.0))  # type: ignore[arg-type]
