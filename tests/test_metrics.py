"""Tests of supportfem.metrics against hand-computed and closed-form answers."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from supportfem.bodies import Cone, Cylinder
from supportfem.errors import InvalidInputError
from supportfem.metrics import (
    BANDS,
    ComfortParameters,
    band_area_fractions,
    contact_area,
    coordination_error,
    design_score,
    frame_comfort,
    frame_metrics,
    indentation_displacement,
    lumped_areas,
    mean_pressure,
    mean_pressure_gradient,
    mean_slip,
    node_zone_weights,
    peak_pressure,
    pressure_comfort_band,
    pressure_dispersion,
    pressure_fluctuation,
    pressure_quantile,
    resolve_support_mask,
    result_support_force,
    sequence_comfort,
    sequence_metrics,
    skin_positions,
    support_changes,
    support_efficiency,
    support_force,
    support_force_consistency,
    support_force_from_nodal_forces,
    zone_metrics,
)
from supportfem.solver.result import WearingResult

# -- fixtures --------------------------------------------------------------------------------


def grid(nx: int, ny: int) -> tuple[np.ndarray, np.ndarray]:
    """Structured (nx+1)(ny+1) node grid on the unit square; 2 triangles per cell, k = j*(nx+1)+i."""
    i, j = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1))
    uv = np.stack([i.ravel() / nx, j.ravel() / ny], axis=1)
    tris = []
    for jj in range(ny):
        for ii in range(nx):
            a = jj * (nx + 1) + ii
            b, c, d = a + 1, a + nx + 2, a + nx + 1
            tris += [(a, b, c), (a, c, d)]
    return uv, np.array(tris, dtype=np.int64)


def flat_patch(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A 0.2 m x 0.1 m patch in z = 0 with randomly perturbed interior nodes (irregular triangles)."""
    uv, tri = grid(8, 5)
    rng = np.random.default_rng(seed)
    interior = (uv[:, 0] > 0) & (uv[:, 0] < 1) & (uv[:, 1] > 0) & (uv[:, 1] < 1)
    uv = uv.copy()
    uv[interior] += rng.uniform(-0.03, 0.03, size=(int(interior.sum()), 2))
    x = np.zeros((len(uv), 3))
    x[:, 0] = 0.2 * uv[:, 0]
    x[:, 1] = 0.1 * uv[:, 1]
    return x, tri


def rotation(axis: tuple[float, float, float], angle: float) -> np.ndarray:
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx


def cone_patch(body: Cone, theta0: float, theta1: float, n_theta: int, n_z: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes on the cone surface z in [0, height], theta in [theta0, theta1]."""
    uv, tri = grid(n_theta, n_z)
    theta = theta0 + (theta1 - theta0) * uv[:, 0]
    z = body.height * uv[:, 1]
    r = np.asarray(body.radius_at(z))
    return np.stack([r * np.cos(theta), r * np.sin(theta), z], axis=1), tri


def make_result(
    positions: np.ndarray,
    triangles: np.ndarray,
    pressure: np.ndarray,
    normals: np.ndarray,
    *,
    in_contact: np.ndarray | None = None,
    friction: np.ndarray | None = None,
    slip: np.ndarray | None = None,
    gap: np.ndarray | None = None,
    zones: np.ndarray | None = None,
    zone_names: tuple[str, ...] = ("band",),
    info: dict[str, Any] | None = None,
) -> WearingResult:
    """A WearingResult whose pressure is consistent with its nodal normal forces (p a = f·n)."""
    n, m = len(positions), len(triangles)
    area = lumped_areas(positions, triangles)
    force = (pressure * area)[:, None] * normals
    if friction is not None:
        force = force + friction
    return WearingResult(
        status="converged",
        iterations=1,
        pattern_coords=positions[:, :2].copy(),
        positions=positions,
        triangles=triangles,
        pressure=pressure,
        contact_force=force,
        normals=normals,
        gap=np.zeros(n) if gap is None else gap,
        in_contact=pressure > 0 if in_contact is None else in_contact,
        current_area=area,
        reference_area=area.copy(),
        slip=np.zeros(n) if slip is None else slip,
        body_points=positions.copy(),
        element_state=np.zeros(m, dtype=np.int64),
        element_stretch=np.ones((m, 2)),
        element_tension=np.zeros((m, 2)),
        element_zones=np.zeros(m, dtype=np.int64) if zones is None else zones,
        zone_names=zone_names,
        info={} if info is None else info,
    )


# -- pressure statistics ----------------------------------------------------------------------


def test_uniform_pressure_has_no_fluctuation_dispersion_or_gradient() -> None:
    x, tri = flat_patch()
    a = lumped_areas(x, tri)
    p = np.full(len(x), 2000.0)
    assert contact_area(a) == pytest.approx(0.2 * 0.1, rel=1e-13)  # lumped areas partition the patch
    assert mean_pressure(p, a) == pytest.approx(2000.0, rel=1e-14)
    assert pressure_fluctuation(p, a) <= 1e-12 * 2000.0
    assert pressure_dispersion(p, a) <= 1e-12
    assert mean_pressure_gradient(x, tri, p) == 0.0


@pytest.mark.parametrize("b, c", [(3.0e4, 0.0), (-1.5e4, 2.0e4)])
def test_linear_ramp_gradient_is_exact_on_irregular_flat_patch(b: float, c: float) -> None:
    x, tri = flat_patch(seed=3)
    p = 1000.0 + b * x[:, 0] + c * x[:, 1]
    assert mean_pressure_gradient(x, tri, p) == pytest.approx(math.hypot(b, c), rel=1e-12)


def test_linear_ramp_gradient_on_tilted_plane() -> None:
    x, tri = flat_patch(seed=5)
    rot = rotation((1.0, 2.0, 0.5), 0.7)
    y = x @ rot.T + np.array([0.1, -0.3, 1.2])
    s = rot @ np.array([0.6, 0.8, 0.0])  # unit vector in the tilted plane
    p = 500.0 + 2.5e4 * (y @ s)
    assert mean_pressure_gradient(y, tri, p) == pytest.approx(2.5e4, rel=1e-12)
    # a gradient with an out-of-plane part: only its projection on the plane is seen
    g = np.array([1.0e4, -2.0e4, 3.0e4])
    normal = rot @ np.array([0.0, 0.0, 1.0])
    expected = np.linalg.norm(g - (g @ normal) * normal)
    assert mean_pressure_gradient(y, tri, 800.0 + y @ g) == pytest.approx(expected, rel=1e-12)


def test_gradient_uses_only_triangles_fully_in_contact() -> None:
    x, tri = flat_patch()
    p = 1000.0 + 2.0e4 * x[:, 0]
    mask = np.ones(len(x), dtype=bool)
    corner = int(np.argmin(np.linalg.norm(x, axis=1)))
    mask[corner] = False
    p_bad = p.copy()
    p_bad[corner] = 1e9  # must not leak into G: its triangles are not in contact
    assert mean_pressure_gradient(x, tri, p_bad, mask=mask) == pytest.approx(2.0e4, rel=1e-12)
    assert mean_pressure_gradient(x, tri, p, mask=np.zeros(len(x), dtype=bool)) == 0.0


def test_weighted_statistics_by_hand() -> None:
    p = np.array([1000.0, 2000.0, 3000.0, 4000.0, 9000.0])
    a = np.array([0.5, 0.3, 0.15, 0.05, 7.0])
    mask = np.array([True, True, True, True, False])
    mean = (500 + 600 + 450 + 200) / 1.0
    assert mean_pressure(p, a, mask=mask) == pytest.approx(mean, rel=1e-14)
    var = 0.5 * (1000 - mean) ** 2 + 0.3 * (2000 - mean) ** 2 + 0.15 * (3000 - mean) ** 2 + 0.05 * (4000 - mean) ** 2
    assert pressure_fluctuation(p, a, mask=mask) == pytest.approx(math.sqrt(var), rel=1e-14)
    assert pressure_dispersion(p, a, mask=mask) == pytest.approx(math.sqrt(var) / mean, rel=1e-14)
    assert peak_pressure(p, mask=mask) == 4000.0
    # cumulative area fractions 0.5, 0.8, 0.95, 1.0
    assert pressure_quantile(p, a, mask=mask, q=0.99) == 4000.0
    assert pressure_quantile(p, a, mask=mask, q=0.95) == 3000.0
    assert pressure_quantile(p, a, mask=mask, q=0.8) == 2000.0  # exact tie
    assert pressure_quantile(p, a, mask=mask, q=0.81) == 3000.0
    assert pressure_quantile(p, a, mask=mask, q=0.3) == 1000.0
    assert pressure_quantile(p, a, mask=mask, q=1.0) == 4000.0


def test_empty_contact_gives_zeros_not_nan() -> None:
    p = np.array([1.0, 2.0, 3.0])
    a = np.ones(3)
    none = np.zeros(3, dtype=bool)
    values = [
        contact_area(a, mask=none),
        mean_pressure(p, a, mask=none),
        peak_pressure(p, mask=none),
        pressure_quantile(p, a, mask=none),
        pressure_fluctuation(p, a, mask=none),
        pressure_dispersion(p, a, mask=none),
        mean_slip(p, mask=none),
        coordination_error(np.ones((3, 3)), np.zeros((3, 3)), mask=none),
    ]
    assert values == [0.0] * len(values)


# -- support force ------------------------------------------------------------------------------


@pytest.mark.parametrize("n_theta", [8, 16, 32])
def test_support_force_of_uniform_pressure_on_cone_patch(n_theta: int) -> None:
    body = Cone(radius_bottom=0.15, radius_top=0.17, height=0.10)  # widens upward: the belly underside
    t0, t1 = 0.25 * math.pi, 0.75 * math.pi
    x, tri = cone_patch(body, t0, t1, n_theta, 6)
    normals = body.query(x).normal
    a = lumped_areas(x, tri)
    p = 1500.0
    f = support_force(np.full(len(x), p), a, normals)
    sb = math.sin(body.half_angle)
    assert sb < 0.0 and f > 0.0  # outward normal points down, the belt lifts
    rb, rt, h = body.radius_bottom, body.radius_top, body.height
    dth = (t1 - t0) / n_theta
    # the flat facets between two generators are planar trapezoids: exact discrete area
    area_discrete = n_theta * math.sin(dth / 2) * (rb + rt) * math.hypot(math.cos(dth / 2) * (rt - rb), h)
    assert f == pytest.approx(-p * sb * area_discrete, rel=1e-12)
    # analytic ∫ p (−n)·z dA = −p sin β (θ1 − θ0) (rb + rt)/2 · slant length
    exact = -p * sb * (t1 - t0) * 0.5 * (rb + rt) * math.hypot(rt - rb, h)
    assert f <= exact
    assert (exact - f) / exact <= 1.0 - math.sin(dth) / dth  # chord error bound, O(Δθ²/6)


def test_support_force_on_cylinder_is_pure_squeeze_vertically_and_exact_sideways() -> None:
    body = Cylinder(radius=0.16)
    n_theta, height, p = 24, 0.12, 2000.0
    uv, tri = grid(n_theta, 4)
    theta = -0.5 * math.pi + math.pi * uv[:, 0]
    x = np.stack([0.16 * np.cos(theta), 0.16 * np.sin(theta), height * uv[:, 1]], axis=1)
    normals = body.query(x).normal
    a = lumped_areas(x, tri)
    pressure = np.full(len(x), p)
    assert abs(support_force(pressure, a, normals)) <= 1e-15 * p * a.sum()
    # along +x over the half cylinder facing +x: −2 p R H analytically; the lumped-area sum is
    # the trapezoid rule on flat facets, 2 R H sin(Δθ/2) cot(Δθ/2) = 2 R H cos(Δθ/2) exactly
    f = support_force(pressure, a, normals, lift_direction=(2.0, 0.0, 0.0))
    dth = math.pi / n_theta
    assert f == pytest.approx(-2 * p * 0.16 * height * math.cos(dth / 2), rel=1e-12)
    assert abs(f / (-2 * p * 0.16 * height) - 1.0) <= dth**2 / 8


def test_support_force_matches_summed_nodal_normal_forces() -> None:
    body = Cone(radius_bottom=0.15, radius_top=0.18, height=0.10)
    x, tri = cone_patch(body, 0.2, 2.9, 20, 7)
    normals = body.query(x).normal
    rng = np.random.default_rng(1)
    p = rng.uniform(0.0, 4000.0, len(x))
    # friction: a tangential force at every node (projected off the normal)
    t = rng.normal(size=(len(x), 3))
    t -= np.einsum("ij,ij->i", t, normals)[:, None] * normals
    t *= 0.05
    mask = x[:, 2] < 0.06
    res = make_result(x, tri, p, normals, friction=t)
    f_area = result_support_force(res, support_mask=mask)
    f_nodal = support_force_from_nodal_forces(res.contact_force, res.normals, mask=mask)
    assert abs(f_area - f_nodal) <= 1e-9
    assert support_force_consistency(res, support_mask=mask) <= 1e-9
    # the total (with friction) lift differs by exactly the friction's lift −Σ t·z
    f_total = support_force_from_nodal_forces(res.contact_force, res.normals, mask=mask, component="total")
    assert f_total - f_area == pytest.approx(-t[mask, 2].sum(), abs=1e-12)
    assert support_efficiency(f_area, 60.0) == pytest.approx(f_area / 60.0, rel=1e-15)


def test_support_mask_from_result_info() -> None:
    x, tri = flat_patch()
    n = len(x)
    normals = np.tile([0.0, 0.0, -1.0], (n, 1))
    closest = np.arange(n) % 4
    info = {
        "node_regions": {"left": [0, 1, 2]},
        "body_regions": {"lower_abdomen": [1, 3]},
        "closest_body_vertex": closest.tolist(),
    }
    res = make_result(x, tri, np.full(n, 1000.0), normals, info=info)
    left = resolve_support_mask(res, "left")
    assert left.sum() == 3 and left[:3].all()
    lower = resolve_support_mask(res, "lower_abdomen")
    np.testing.assert_array_equal(lower, (closest == 1) | (closest == 3))
    assert result_support_force(res, support_mask="lower_abdomen") == pytest.approx(
        1000.0 * res.current_area[lower].sum(), rel=1e-14
    )
    with pytest.raises(InvalidInputError, match="support_mask"):
        resolve_support_mask(res, "nowhere")


# -- kinematics --------------------------------------------------------------------------------


def test_coordination_error_slip_and_indentation_by_hand() -> None:
    ub = np.array([[3e-3, 4e-3, 0.0], [0.0, 0.0, 1e-3], [5.0, 5.0, 5.0]])
    us = np.zeros((3, 3))
    mask = np.array([True, True, False])
    assert coordination_error(ub, us, mask=mask) == pytest.approx(0.5 * (5e-3 + 1e-3), rel=1e-14)
    assert mean_slip(np.array([1e-3, -3e-3, 7.0]), mask=mask) == pytest.approx(2e-3, rel=1e-14)
    normals = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    gap = np.array([-2e-3, 1e-3, 0.0])
    np.testing.assert_array_equal(indentation_displacement(normals, gap), [[0, 0, -2e-3], [0, 0, 0], [0, 0, 0]])
    y = np.ones((3, 3))
    np.testing.assert_allclose(skin_positions(y, normals, gap), [[1, 1, 1 - 2e-3], [1, 1, 1], [1, 1, 1]], rtol=1e-15)


# -- comfort and score ---------------------------------------------------------------------------


def test_frame_and_sequence_comfort_by_hand() -> None:
    prm = ComfortParameters()
    # F = F_ref, G = G_ref, D = 0, V = 2 V_ref
    c = frame_comfort(12.0, 1.0e4, 0.0, 4.0, params=prm)
    assert c == pytest.approx(0.4 + 0.3 / math.e + 0.15 + 0.15 / math.e**2, rel=1e-15)
    # F = 18 N (|F − F_ref|/F_ref = 0.5), G = 5 kPa/m, D = 5 mm, V = 0
    c2 = frame_comfort(18.0, 5.0e3, 5e-3, params=prm)
    assert c2 == pytest.approx(0.4 * math.exp(-0.5) + 0.3 * math.exp(-0.5) + 0.15 / math.e + 0.15, rel=1e-15)
    # sequence: mean − ζ (4.3 kPa − 3.3 kPa) with ζ = 0.2 / kPa
    seq = sequence_comfort([c, c2], [2.0e3, 4.3e3], params=prm)
    assert seq == pytest.approx(0.5 * (c + c2) - 0.2, rel=1e-13)
    np.testing.assert_array_equal(support_changes([10.0, 12.5, 11.0]), [0.0, 2.5, 1.5])
    # Q = λ1 Γ/Γ_ref − λ2 Π/Π_ref − λ3 Δ/Δ_ref − λ4 R/R_ref = 1·0.3/0.2 − 0.5·1 − 0.25·0.5 − 0.25·2
    q = design_score(0.3, 500.0, 1e-3, 2.0, params=prm)
    assert q == pytest.approx(1.5 - 0.5 - 0.125 - 0.5, rel=1e-14)


def test_comfort_bands() -> None:
    assert [pressure_comfort_band(v) for v in (0.0, 1.3, 1.31, 3.3, 3.31, 4.7, 4.71)] == [
        "comfortable", "comfortable", "acceptable", "acceptable", "critical", "critical", "discomfort",
    ]
    p = np.array([1000.0, 2000.0, 4000.0, 6000.0])
    a = np.array([1.0, 2.0, 3.0, 4.0])
    fr = band_area_fractions(p, a)
    assert tuple(fr) == BANDS
    assert [fr[b] for b in BANDS] == pytest.approx([0.1, 0.2, 0.3, 0.4], rel=1e-15)
    assert set(band_area_fractions(p, a, mask=np.zeros(4, dtype=bool)).values()) == {0.0}


def _loaded_cone_result() -> tuple[WearingResult, np.ndarray]:
    body = Cone(radius_bottom=0.15, radius_top=0.17, height=0.10)
    x, tri = cone_patch(body, 0.3, 2.8, 12, 5)
    normals = body.query(x).normal
    p = 1000.0 + 3.0e4 * x[:, 2]  # 1 kPa at the bottom edge to 4 kPa at the top
    in_contact = np.ones(len(x), dtype=bool)
    in_contact[-1] = False
    p[-1] = 0.0
    slip = np.full(len(x), 2e-3)
    zones = (x[tri].mean(axis=1)[:, 0] > 0).astype(np.int64)
    res = make_result(
        x, tri, p, normals, in_contact=in_contact, slip=slip, gap=np.full(len(x), -1e-3),
        zones=zones, zone_names=("left", "right"),
    )
    return res, x[:, 2] < 0.05


def test_frame_metrics_agrees_with_the_formulas() -> None:
    res, omega = _loaded_cone_result()
    prm = ComfortParameters()
    out = frame_metrics(res, support_mask=omega, body_load=50.0, complexity=0.5, params=prm)
    assert all(math.isfinite(v) for v in out.values())
    c = res.in_contact
    f_sup = support_force(res.pressure, res.current_area, res.normals, mask=omega)
    assert out["support_force_N"] == f_sup and f_sup > 0.0
    assert out["support_efficiency"] == pytest.approx(f_sup / 50.0, rel=1e-15)
    assert out["peak_pressure_kPa"] == pytest.approx(1e-3 * res.pressure[c].max(), rel=1e-15)
    assert out["contact_area_m2"] == pytest.approx(res.current_area[c].sum(), rel=1e-15)
    assert out["slip_mm"] == pytest.approx(2.0, rel=1e-14)
    assert out["coordination_evaluated"] == 0.0 and out["coordination_error_mm"] == 0.0
    g = 1e3 * out["pressure_gradient_kPa_per_m"]
    c_t = frame_comfort(f_sup, g, 2e-3, 0.0, params=prm)
    assert out["frame_comfort"] == pytest.approx(c_t, rel=1e-15)
    over = res.pressure[c].max() - 3.3e3
    assert over > 0.0
    assert out["comfort_index"] == pytest.approx(c_t - 2e-4 * over, rel=1e-14)
    pi = pressure_fluctuation(res.pressure, res.current_area, mask=c)
    assert out["design_score"] == pytest.approx(
        f_sup / 50.0 / 0.2 - 0.5 * pi / 500.0 - 0.25 * 0.0 - 0.25 * 0.5, rel=1e-13
    )
    # belt displacement given, body displacement defaults to the tissue indentation (1 mm along −n)
    ub = np.zeros((len(res.pressure), 3))
    out2 = frame_metrics(res, support_mask=omega, displacement_belt=ub, params=prm)
    assert out2["coordination_evaluated"] == 1.0
    assert out2["coordination_error_mm"] == pytest.approx(1.0, rel=1e-12)


def test_frame_metrics_without_contact_is_finite() -> None:
    x, tri = flat_patch()
    n = len(x)
    res = make_result(x, tri, np.zeros(n), np.tile([0.0, 0.0, -1.0], (n, 1)))
    out = frame_metrics(res, support_mask=None)
    assert all(math.isfinite(v) for v in out.values())
    assert out["contact_area_m2"] == 0.0 and out["dispersion"] == 0.0 and out["support_force_N"] == 0.0
    assert out["comfort_index"] == pytest.approx(0.4 / math.e + 0.3 + 0.15 + 0.15, rel=1e-15)


def test_zone_metrics_partition_the_belt() -> None:
    res, omega = _loaded_cone_result()
    zm = zone_metrics(res, support_mask=omega)
    assert set(zm) == {"left", "right"}
    total = frame_metrics(res, support_mask=omega)
    assert sum(z["support_force_N"] for z in zm.values()) == pytest.approx(total["support_force_N"], rel=1e-13)
    assert sum(z["contact_area_m2"] for z in zm.values()) == pytest.approx(total["contact_area_m2"], rel=1e-13)
    w = node_zone_weights(res.positions, res.triangles, res.element_zones, 2)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, rtol=1e-14)
    # a ramp on a flat two-zone patch has the same gradient in each zone
    x, tri = flat_patch()
    zones = (x[tri].mean(axis=1)[:, 0] > 0.1).astype(np.int64)
    p = 1000.0 + 2.0e4 * x[:, 0]
    flat = make_result(x, tri, p, np.tile([0.0, 0.0, -1.0], (len(x), 1)), zones=zones, zone_names=("a", "b"))
    for z in zone_metrics(flat).values():
        assert z["pressure_gradient_kPa_per_m"] == pytest.approx(20.0, rel=1e-12)


def test_sequence_metrics_uses_support_change() -> None:
    x, tri = flat_patch()
    n = len(x)
    normals = np.tile([0.0, 0.0, -1.0], (n, 1))
    frames = [make_result(x, tri, np.full(n, p), normals) for p in (500.0, 600.0)]
    prm = ComfortParameters()
    out = sequence_metrics(frames, support_mask=None, params=prm)
    f = [0.02 * 500.0, 0.02 * 600.0]  # uniform pressure on 0.02 m², normal straight down
    c = [frame_comfort(f[0], 0.0, 0.0, 0.0, params=prm), frame_comfort(f[1], 0.0, 0.0, f[1] - f[0], params=prm)]
    assert out["max_support_change_N"] == pytest.approx(2.0, rel=1e-12)
    assert out["comfort_index"] == pytest.approx(0.5 * (c[0] + c[1]), rel=1e-12)


# -- validation ---------------------------------------------------------------------------------


def test_parameter_validation() -> None:
    with pytest.raises(InvalidInputError, match=r"'weights'.*summing to 1"):
        ComfortParameters(weights=(0.5, 0.3, 0.1, 0.2))
    with pytest.raises(InvalidInputError, match="'weights'"):
        ComfortParameters(weights=(1.2, -0.2, 0.0, 0.0))
    with pytest.raises(InvalidInputError, match="'gradient_reference'"):
        ComfortParameters(gradient_reference=-1.0)
    with pytest.raises(InvalidInputError, match="'support_reference'"):
        ComfortParameters(support_reference=0.0)
    with pytest.raises(InvalidInputError, match="'overpressure_weight'"):
        ComfortParameters(overpressure_weight=-1.0)
    with pytest.raises(InvalidInputError, match="'critical_pressure'"):
        ComfortParameters(critical_pressure=5.0e3)
    with pytest.raises(InvalidInputError, match="'peak_measure'"):
        ComfortParameters(peak_measure="max")
    with pytest.raises(InvalidInputError, match="'p_kpa'"):
        pressure_comfort_band(-1.0)
    with pytest.raises(InvalidInputError, match="'slip'"):
        frame_comfort(10.0, 0.0, -1e-3)


def test_array_validation() -> None:
    x, tri = flat_patch()
    n = len(x)
    p, a = np.ones(n), np.ones(n)
    nrm = np.tile([0.0, 0.0, 1.0], (n, 1))
    with pytest.raises(InvalidInputError, match=r"'areas'.*shape"):
        mean_pressure(p, a[:-1])
    with pytest.raises(InvalidInputError, match=r"'areas'.*non-negative"):
        mean_pressure(p, -a)
    with pytest.raises(InvalidInputError, match="'normals'"):
        support_force(p, a, nrm[:, :2])
    with pytest.raises(InvalidInputError, match="'mask'"):
        support_force(p, a, nrm, mask=np.ones(n))  # not boolean
    with pytest.raises(InvalidInputError, match="'mask'"):
        peak_pressure(p, mask=np.ones(n + 1, dtype=bool))
    with pytest.raises(InvalidInputError, match="'lift_direction'"):
        support_force(p, a, nrm, lift_direction=(0.0, 0.0, 0.0))
    with pytest.raises(InvalidInputError, match="'triangles'"):
        mean_pressure_gradient(x, tri + n, p)
    with pytest.raises(InvalidInputError, match="'pressure'"):
        mean_pressure_gradient(x, tri, p[:-2])
    with pytest.raises(InvalidInputError, match="'q'"):
        pressure_quantile(p, a, q=0.0)
    with pytest.raises(InvalidInputError, match="'displacement_body'"):
        coordination_error(np.zeros((n, 3)), np.zeros((n - 1, 3)))
    with pytest.raises(InvalidInputError, match="'component'"):
        support_force_from_nodal_forces(nrm, nrm, component="tangent")
    with pytest.raises(InvalidInputError, match="'body_load'"):
        support_efficiency(1.0, 0.0)
    with pytest.raises(InvalidInputError, match="'peak_pressures'"):
        sequence_comfort([0.5, 0.6], [1.0])
    with pytest.raises(InvalidInputError, match="'pressure'"):
        mean_pressure(np.array([1.0, np.nan]), np.ones(2))


def test_overpressure_can_use_the_robust_peak() -> None:
    res, omega = _loaded_cone_result()
    prm = ComfortParameters(peak_measure="p99")
    out = frame_metrics(res, support_mask=omega, params=prm)
    over = max(1e3 * out["p99_pressure_kPa"] - 3.3e3, 0.0)
    assert out["overpressure_kPa"] == pytest.approx(1e-3 * over, rel=1e-14)
    assert out["comfort_index"] == pytest.approx(out["frame_comfort"] - 2e-4 * over, rel=1e-14)
