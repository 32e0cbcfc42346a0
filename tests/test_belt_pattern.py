"""The belly-band flat pattern: profile, meshing, zones, placement, validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from supportfem.design import BeltPattern, Placement, pattern_length_for
from supportfem.design.mesh import PatternMesh
from supportfem.errors import InvalidInputError


def _triangle_areas(pm: PatternMesh) -> np.ndarray:
    p = pm.mesh.p[:, pm.mesh.t]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0])  # scikit-fem sorts t, so orientation varies


def _min_angle_deg(pm: PatternMesh) -> float:
    p = pm.mesh.p[:, pm.mesh.t]
    worst = np.inf
    for k in range(3):
        a, b = p[:, (k + 1) % 3] - p[:, k], p[:, (k + 2) % 3] - p[:, k]
        cos = np.sum(a * b, axis=0) / np.linalg.norm(a, axis=0) / np.linalg.norm(b, axis=0)
        worst = min(worst, float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))).min()))
    return worst


def _trapezoid_bound(pat: BeltPattern, h: float) -> float:
    """Bound on |mesh area − exact area|: the edges interpolate the profile linearly between columns
    of spacing ≤ h; the width's second derivative is nonzero only in the four transition windows,
    |W''| ≤ 6|ΔW|/T² (cubic smooth step), so each window contributes ≤ T h²/12 · 6|ΔW|/T²."""
    T = pat.transition_length
    jumps = 2 * (abs(pat.side_width - pat.front_width) + abs(pat.back_width - pat.side_width))
    return jumps * h**2 / (2.0 * T)


# ---------------------------------------------------------------------- profile
def test_width_profile_values() -> None:
    pat = BeltPattern()
    L, c = pat.loop_length, 0.5 * pat.loop_length
    df, ds = pat.front_half_length, pat.side_end
    assert pat.width_at(c) == pytest.approx(pat.front_width, abs=1e-15)
    assert pat.width_at(0.0) == pytest.approx(pat.back_width, abs=1e-15)
    assert pat.width_at(L) == pytest.approx(pat.back_width, abs=1e-15)
    mid_side = c + 0.5 * (df + ds)
    assert pat.width_at(mid_side) == pytest.approx(pat.side_width, abs=1e-15)
    # the smooth step is at half height on the section boundaries
    assert pat.width_at(c + df) == pytest.approx(0.5 * (pat.front_width + pat.side_width), abs=1e-15)
    assert pat.width_at(c - ds) == pytest.approx(0.5 * (pat.side_width + pat.back_width), abs=1e-15)
    # v = 0 is the front-centre mid-height
    assert pat.lower_edge(c) == pytest.approx(-0.5 * pat.front_width, abs=1e-15)
    assert pat.upper_edge(c) == pytest.approx(0.5 * pat.front_width, abs=1e-15)
    u = np.linspace(0.0, L, 401)
    np.testing.assert_allclose(pat.upper_edge(u) - pat.lower_edge(u), pat.width_at(u), atol=1e-15)


def test_profile_mirror_symmetric_and_periodic() -> None:
    pat = BeltPattern(front_width=0.17, dip_angle_deg=30.0)
    L, c = pat.loop_length, 0.5 * pat.loop_length
    x = np.linspace(0.0, c, 257)
    for f in (pat.width_at, pat.lower_edge, pat.upper_edge):
        np.testing.assert_allclose(f(c + x), f(c - x), atol=1e-15)
        np.testing.assert_allclose(f(x + L), f(x), atol=1e-15)
    np.testing.assert_array_equal(pat.zone_ids(c + x[:-1]), pat.zone_ids(c - x[:-1]))


def test_lower_edge_dips_toward_front() -> None:
    pat = BeltPattern(dip_angle_deg=25.0)
    c, T = 0.5 * pat.loop_length, pat.transition_length
    assert pat.dip_drop == pytest.approx(T * math.tan(math.radians(25.0)), rel=1e-15)
    side = float(pat.lower_edge(c + pat.side_end))
    front = float(pat.lower_edge(c))
    assert side - front == pytest.approx(pat.dip_drop, rel=1e-14)
    u = np.linspace(c, pat.loop_length, 500)
    assert np.all(np.diff(pat.lower_edge(u)) >= -1e-15)  # never rises toward the front


def test_zone_at() -> None:
    pat = BeltPattern()
    c = 0.5 * pat.loop_length
    assert pat.zone_at(c) == "front_support"
    assert pat.zone_at(0.0) == "lumbar"
    assert pat.zone_at(c + 0.5 * (pat.front_half_length + pat.side_end)) == "side_waist"
    assert pat.zone_at(c - 0.5 * (pat.front_half_length + pat.side_end)) == "side_waist"
    assert pat.zone_names == ("lumbar", "side_waist", "front_support")
    b = pat.zone_boundaries
    assert np.all(np.diff(b) > 0) and b[0] > 0 and b[-1] < pat.loop_length


def test_area_and_zone_areas_exact() -> None:
    pat = BeltPattern()
    zones = pat.zone_areas()
    assert sum(zones.values()) == pytest.approx(pat.area(), rel=1e-13)
    assert pat.integrate(lambda p: np.ones(len(p))) == pytest.approx(pat.area(), rel=1e-13)
    # first moment: mirror symmetry about L/2 puts the centroid at u = L/2
    assert pat.integrate(lambda p: p[:, 0]) == pytest.approx(0.5 * pat.loop_length * pat.area(), rel=1e-13)
    # front panel: width W_f up to d_f − T/2, then the first half of the cubic step (∫₀^½ S = 3/32)
    df, T = pat.front_half_length, pat.transition_length
    front = 2.0 * (pat.front_width * df + (pat.side_width - pat.front_width) * T * 3.0 / 32.0)
    assert zones["front_support"] == pytest.approx(front, rel=1e-13)


# ---------------------------------------------------------------------- mesh
@pytest.mark.parametrize("h", [0.02, 0.01, 0.005])
def test_mesh_area_and_zone_areas(h: float) -> None:
    pat = BeltPattern()
    pm = pat.mesh(h)
    areas = _triangle_areas(pm)
    assert areas.min() > 0.1 * h**2  # none degenerate
    bound = _trapezoid_bound(pat, h)
    assert abs(areas.sum() - pat.area()) <= bound
    exact = pat.zone_areas()
    for zid, name in enumerate(pm.zone_names):
        assert abs(areas[pm.zones == zid].sum() - exact[name]) <= bound
    assert np.isclose(sum(areas[pm.zones == z].sum() for z in range(len(pm.zone_names))), areas.sum(), rtol=1e-14)


def test_mesh_seam_merged_and_edges() -> None:
    pat = BeltPattern()
    pm = pat.mesh(0.01)
    m = pm.mesh
    u = m.p[0]
    n_cols = len(np.unique(np.round(u, 12)))  # columns incl. both seam copies
    n_rows = m.nvertices // n_cols
    assert n_cols * n_rows == m.nvertices
    assert pm.closed and pm.length == pat.loop_length
    assert pm.n_nodes == m.nvertices - n_rows  # one column of seam nodes merged
    # merged nodes coincide in v and sit at u = 0 / u = L
    pts_all = m.p.T
    for k in np.flatnonzero(np.isclose(u, pat.loop_length)):
        twin = np.flatnonzero(pm.node_map == pm.node_map[k])
        assert len(twin) == 2
        assert np.isclose(pts_all[twin, 1][0], pts_all[twin, 1][1], atol=1e-15)
    # the merged triangulation's boundary is just the lower and upper edges
    tri = pm.triangles
    edges = np.sort(np.vstack([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(edges, axis=0, return_counts=True)
    assert count.max() == 2
    boundary_nodes = np.unique(uniq[count == 1])
    lower, upper = pm.node_sets["lower"], pm.node_sets["upper"]
    assert len(lower) == len(upper) == n_cols - 1
    assert np.array_equal(boundary_nodes, np.union1d(lower, upper))
    pts = pm.points
    np.testing.assert_allclose(pts[lower, 1], pat.lower_edge(pts[lower, 0]), atol=1e-15)
    np.testing.assert_allclose(pts[upper, 1], pat.upper_edge(pts[upper, 0]), atol=1e-15)


def test_dip_angle_measured_on_mesh() -> None:
    dip = 18.0
    pat = BeltPattern(dip_angle_deg=dip)
    pm = pat.mesh(0.008)
    pts = pm.points[pm.node_sets["lower"]]
    c, df, T = 0.5 * pat.loop_length, pat.front_half_length, pat.transition_length
    d = np.abs(pts[:, 0] - c)
    ramp = (d >= df - 0.5 * T) & (d <= df + 0.5 * T)
    assert ramp.sum() >= 10
    for side in (pts[:, 0] > c, pts[:, 0] < c):
        sel = ramp & side
        slope = np.polyfit(d[sel], pts[sel, 1], 1)[0]
        assert math.degrees(math.atan(slope)) == pytest.approx(dip, abs=1e-9)
    flat_front = d < df - 0.5 * T
    np.testing.assert_allclose(pts[flat_front, 1], -0.5 * pat.front_width, atol=1e-15)


def test_mesh_mirror_symmetric() -> None:
    pat = BeltPattern(closure="hook_and_loop", overlap=0.06, length=0.9)
    pm = pat.mesh(0.01)
    L = pm.length
    p = pm.mesh.p
    tri_xy = p[:, pm.mesh.t]  # (2, 3, n_el)
    cent = tri_xy.mean(axis=1).T
    mirrored = np.column_stack([L - cent[:, 0], cent[:, 1]])
    key = np.lexsort(np.round(cent.T, 9)[::-1])
    key_m = np.lexsort(np.round(mirrored.T, 9)[::-1])
    np.testing.assert_allclose(cent[key], mirrored[key_m], atol=1e-12)
    np.testing.assert_array_equal(pm.zones[key], pm.zones[key_m])
    np.testing.assert_allclose(_triangle_areas(pm)[key], _triangle_areas(pm)[key_m], rtol=1e-9)


@pytest.mark.parametrize("dip", [0.0, 20.0, 45.0])
@pytest.mark.parametrize("h", [0.02, 0.01, 0.005])
def test_mesh_min_angle(dip: float, h: float) -> None:
    # P1 membrane elements need angles bounded away from 0; the mapped mesh of the default
    # profile stays above 25° at every resolution (the edge slopes, ≤ 1.5 ΔW/T + tan(dip), are
    # resolution independent).
    pm = BeltPattern(dip_angle_deg=dip).mesh(h)
    assert _min_angle_deg(pm) >= 25.0


def test_mesh_columns_within_element_size() -> None:
    pat = BeltPattern()
    h = 0.012
    pm = pat.mesh(h)
    u = np.unique(np.round(pm.mesh.p[0], 12))
    assert np.diff(u).max() <= h * (1 + 1e-9)
    rows = pm.mesh.nvertices // len(u)
    assert max(pat.front_width, pat.side_width, pat.back_width) / (rows - 1) <= h


# ---------------------------------------------------------------------- closure
def test_hook_and_loop_closure_zone() -> None:
    pat = BeltPattern(length=0.93, closure="hook_and_loop", overlap=0.08)
    assert pat.loop_length == pytest.approx(0.85, rel=1e-15)
    assert pat.zone_names[-1] == "closure"
    assert pat.zone_at(0.5 * pat.loop_length) == "closure"
    # the closure strip lies inside the flat part of the front panel: area = overlap × W_f
    assert pat.zone_areas()["closure"] == pytest.approx(0.08 * pat.front_width, rel=1e-13)
    pm = pat.mesh(0.01)
    closure = pm.zone_names.index("closure")
    assert _triangle_areas(pm)[pm.zones == closure].sum() == pytest.approx(0.08 * pat.front_width, rel=1e-12)
    back = BeltPattern(length=0.93, closure="hook_and_loop", overlap=0.08, closure_position="back")
    assert back.zone_at(0.0) == "closure" and back.zone_at(0.5 * back.loop_length) == "front_support"


def test_for_body_and_pattern_length() -> None:
    assert pattern_length_for(1.0, 0.25) == pytest.approx(0.8, rel=1e-15)
    assert pattern_length_for(0.9, 0.0) == 0.9
    pat = BeltPattern.for_body(0.96, prestretch=0.2)
    assert pat.loop_length == pytest.approx(0.8, rel=1e-15)
    hk = BeltPattern.for_body(0.96, prestretch=0.2, closure="hook_and_loop", overlap=0.05)
    assert hk.loop_length == pytest.approx(0.8, rel=1e-14) and hk.length == pytest.approx(0.85, rel=1e-14)


# ---------------------------------------------------------------------- placement
def test_placement_height() -> None:
    pat = BeltPattern()
    place = Placement(clearance=0.03)
    marks = {"pubic_symphysis": np.array([0.0, 0.12, 0.85]), "navel": np.array([0.0, 0.16, 1.05])}
    z_mid = place.belt_height(marks, pat)
    assert z_mid == pytest.approx(0.85 + 0.03 + 0.5 * pat.front_width, rel=1e-15)
    # the front lower edge then sits `clearance` above the symphysis
    assert z_mid + pat.lower_edge(0.5 * pat.loop_length) == pytest.approx(0.88, rel=1e-15)
    assert place.belt_height(0.85, pat) == pytest.approx(z_mid, rel=1e-15)

    class _Body:
        landmarks = marks

    assert place.belt_height(_Body(), pat) == pytest.approx(z_mid, rel=1e-15)
    with pytest.raises(InvalidInputError, match="landmarks"):
        place.belt_height({"navel": (0.0, 0.0, 1.0)}, pat)
    with pytest.raises(InvalidInputError, match="pattern"):
        place.belt_height(marks, "belt")  # type: ignore[arg-type]


# ---------------------------------------------------------------------- validation
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"length": -1.0}, "length"),
        ({"front_width": 0.0}, "front_width"),
        ({"dip_angle_deg": 60.0}, "dip_angle_deg"),
        ({"front_fraction": 1.2}, "front_fraction"),
        ({"front_fraction": 0.5, "side_fraction": 0.25}, "side_fraction"),
        ({"transition_fraction": 0.25}, "transition_fraction"),
        ({"closure": "zip"}, "closure"),
        ({"overlap": 0.05}, "overlap"),
        ({"closure": "hook_and_loop"}, "overlap"),
        ({"closure": "hook_and_loop", "overlap": 0.5}, "overlap"),
        ({"closure": "hook_and_loop", "overlap": 0.05, "closure_position": "side"}, "closure_position"),
        ({"closure_stiffness": -2.0}, "closure_stiffness"),
    ],
)
def test_pattern_validation(kwargs: dict[str, object], name: str) -> None:
    with pytest.raises(InvalidInputError, match=f"'{name}'"):
        BeltPattern(**kwargs)  # type: ignore[arg-type]


def test_mesh_validation() -> None:
    pat = BeltPattern()
    with pytest.raises(InvalidInputError, match="narrowest"):
        pat.mesh(0.11)
    with pytest.raises(InvalidInputError, match="element_size"):
        pat.mesh(-0.01)
    with pytest.raises(InvalidInputError, match="prestretch"):
        pattern_length_for(1.0, -0.1)
    with pytest.raises(InvalidInputError, match="length"):
        BeltPattern.for_body(1.0, prestretch=0.1, length=0.9)
    with pytest.raises(InvalidInputError, match="clearance"):
        Placement(clearance=float("nan"))
