"""The parametric pregnant torso against its growth rules (supportfem.bodies.torso)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from supportfem.bodies import growth
from supportfem.bodies.population import SubjectParameters, sample_population
from supportfem.bodies.torso import PregnantTorso
from supportfem.bodies.triangulated import TriangulatedBody
from supportfem.errors import InvalidInputError

RES = 0.005  # 5 mm test mesh

# week, symphysis-fundal height [cm] (McDonald's rule, eased after 36 weeks), increase of the
# navel girth [cm] (0.8 cm/week from 16 weeks, eased after 34 weeks), worked out by hand
GROWTH_TABLE = [
    (20, 20.0, 3.2),
    (22, 22.0, 4.8),
    (24, 24.0, 6.4),
    (26, 26.0, 8.0),
    (28, 28.0, 9.6),
    (30, 30.0, 11.2),
    (32, 32.0, 12.8),
    (34, 34.0, 14.4),
    (36, 36.0, 15.9),
    (38, 37.75, 17.2),
    (40, 39.0, 18.3),
]


def _front_column(torso: PregnantTorso) -> np.ndarray:
    rows, cols = torso.grid_shape
    return np.arange(rows) * cols + cols // 2


def _polyline_length(points: np.ndarray, closed: bool = False) -> float:
    if closed:
        points = np.vstack([points, points[:1]])
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))


@pytest.mark.parametrize(("week", "sfh_cm", "girth_gain_cm"), GROWTH_TABLE)
def test_torso_reproduces_growth_rules(week: int, sfh_cm: float, girth_gain_cm: float) -> None:
    height, mass = 1.63, 65.0
    torso = PregnantTorso(week, height, mass, resolution=RES)
    cols = torso.grid_shape[1]
    front = _front_column(torso)
    ids = torso.landmark_vertices

    # symphysis-fundal height: tape length over the anterior midline of the mesh. The chords of
    # 5 mm rows under-estimate the arc by < 1e-4 relative; the fundus row may be merged with a
    # neighbouring level row (≤ res/4 away in height), ≤ 1.25 mm of tape at a slope ≤ 1.
    i0, i1 = ids["pubic_symphysis"] // cols, ids["fundus"] // cols
    sfh_mesh = _polyline_length(torso.vertices[front[i0 : i1 + 1]])
    assert sfh_mesh == pytest.approx(sfh_cm / 100.0, abs=0.25 * RES * math.sqrt(2.0) + 1e-4 * sfh_cm / 100.0)
    assert torso.fundal_height == pytest.approx(sfh_cm / 100.0, abs=1e-6)

    # girth at the navel: perimeter of the mesh row through the navel (exactly at navel height);
    # the inscribed polygon of ≥ 160 vertices is short by < 1e-4 relative.
    nonpregnant = growth.nonpregnant_girths(height, growth.pre_pregnancy_mass(mass, week))["navel"]
    row = ids["navel"] // cols
    ring = torso.vertices[row * cols : (row + 1) * cols]
    assert np.allclose(ring[:, 2], torso.navel_height)
    girth = _polyline_length(ring, closed=True)
    assert girth == pytest.approx(nonpregnant + girth_gain_cm / 100.0, rel=2e-4)
    assert torso.girth_at(torso.navel_height) == pytest.approx(nonpregnant + girth_gain_cm / 100.0, rel=1e-6)

    # protrusion: largest forward offset of the anterior midline over the torso without its
    # bulge; sampling the smooth peak at 5 mm rows costs < 0.2 mm.
    rule = growth.abdominal_protrusion(week)
    offsets = [v[1] - torso.baseline_front(v[2]) for v in torso.vertices[front]]
    assert max(offsets) == pytest.approx(rule, abs=2e-4)
    assert torso.protrusion == pytest.approx(rule, rel=1e-12)


def test_landmarks_are_on_the_surface_where_named() -> None:
    torso = PregnantTorso(30, resolution=0.01)
    lm = torso.landmarks
    for name, vid in torso.landmark_vertices.items():
        assert np.array_equal(lm[name], torso.vertices[vid])
    for name in ("navel", "pubic_symphysis", "fundus"):
        assert abs(lm[name][0]) < 1e-12  # anterior midline
        assert lm[name][1] > 0.0
    assert lm["navel"][2] == pytest.approx(0.600 * 1.63)
    assert lm["pubic_symphysis"][2] == pytest.approx(0.500 * 1.63)
    assert lm["fundus"][2] == pytest.approx(torso.fundus_height, abs=0.25 * 0.01)
    for name in ("iliac_crest", "lateral_waist"):
        right, left = lm[f"{name}_right"], lm[f"{name}_left"]
        assert right[0] > 0.1 and left[0] < -0.1
        assert right == pytest.approx(left * np.array([-1.0, 1.0, 1.0]))
    assert lm["lateral_waist_right"][0] < lm["iliac_crest_right"][0]  # the waist is narrower



def test_front_profile_is_deprecated_and_is_the_front_of_the_section() -> None:
    torso = PregnantTorso(30, resolution=0.01)
    z = torso.navel_height
    with pytest.deprecated_call(match="cross_section"):
        front = torso.front_profile(z)
    # the navel is a mesh vertex on the anterior midline: the section's front passes through it
    assert front == pytest.approx(torso.landmarks["navel"][1], abs=1e-12)
    assert front == pytest.approx(float(torso.cross_section(z, 512)[:, 1].max()), abs=1e-9)
    assert 0.0 < front - torso.baseline_front(z) <= torso.protrusion  # the bulge, at most its peak

def test_regions() -> None:
    torso = PregnantTorso(34, resolution=0.008)
    v, n = torso.vertices, torso.vertex_normals
    omega = torso.regions["support_target"]
    assert len(omega) > 50
    assert set(omega) <= set(torso.regions["abdomen"])
    assert np.all(n[omega, 2] <= -math.sin(math.radians(10.0)) + 0.05)
    assert np.all((v[omega, 2] >= torso.symphysis_height - 1e-9) & (v[omega, 2] <= torso.navel_height + 1e-9))
    assert np.all(v[omega, 1] > 0.0)
    lumbar = torso.regions["lumbar"]
    assert np.all(v[lumbar, 1] < 0.0)
    lateral = torso.regions["lateral_waist"]
    assert np.all(np.abs(v[lateral, 0]) > 0.08)
    belt = torso.regions["belt_region"]
    assert set(omega) <= set(belt)


def test_tissue_thickness() -> None:
    torso = PregnantTorso(30, 1.63, 65.0, resolution=0.01)
    t = torso.tissue_thickness
    assert t is not None
    bmi0 = torso.pre_pregnancy_mass / 1.63**2
    front = growth.abdominal_tissue_thickness(30, bmi0)
    navel = torso.landmark_vertices["navel"]
    assert t[navel] == pytest.approx(front)
    side = torso.landmark_vertices["lateral_waist_right"]
    assert t[side] == pytest.approx(0.6 * front, rel=0.02)
    assert 0.008 < front < 0.014  # ≈ 11 mm in late pregnancy


def test_mesh_is_closed_oriented_and_smooth_enough_by_default() -> None:
    torso = PregnantTorso()
    assert isinstance(torso, TriangulatedBody)
    assert torso.is_watertight() and torso.is_oriented()
    assert torso.n_triangles < 180_000
    rows, cols = torso.grid_shape
    grid = torso.vertices[: rows * cols].reshape(rows, cols, 3)
    belt = (grid[:, 0, 2] >= torso.levels["hip_crease"] - 1e-9)
    around = np.linalg.norm(np.roll(grid, -1, axis=1) - grid, axis=2)[belt]
    along = np.linalg.norm(np.diff(grid, axis=0), axis=2)[belt[1:] & belt[:-1]]
    # 4x finer than a 1 cm belt mesh in the contact region
    assert around.max() <= 0.0025 * 1.001
    assert along.max() <= 0.0025 * 1.001


def test_query_on_the_torso() -> None:
    torso = PregnantTorso(30, resolution=0.01)
    navel = torso.landmarks["navel"]
    step = np.array([0.0, 0.01, 0.0])
    q = torso.query(np.array([navel + step, navel - step]))
    assert q.gap[0] == pytest.approx(0.01, abs=1e-3)
    assert q.gap[1] == pytest.approx(-0.01, abs=1e-3)
    assert q.normal[0, 1] > 0.9


def test_cross_section_matches_parametric_girth() -> None:
    torso = PregnantTorso(36, resolution=0.006)
    for z in (0.80, 0.90, 1.00, 1.10):
        sec = torso.cross_section(z, 1024)
        assert _polyline_length(sec, closed=True) == pytest.approx(torso.girth_at(z), rel=5e-4)


def test_growth_monotone_in_week_and_size() -> None:
    a, b = PregnantTorso(24, resolution=0.02), PregnantTorso(36, resolution=0.02)
    assert b.protrusion > a.protrusion
    assert b.girth_at(b.navel_height) > a.girth_at(a.navel_height)
    assert b.fundus_height > a.fundus_height
    assert b.abdominal_load > a.abdominal_load
    light, heavy = PregnantTorso(30, 1.63, 55.0, resolution=0.02), PregnantTorso(30, 1.63, 85.0, resolution=0.02)
    assert heavy.girth_at(0.9) > light.girth_at(0.9)
    tall = PregnantTorso(30, 1.78, 65.0, resolution=0.02)
    assert tall.navel_height == pytest.approx(0.6 * 1.78)


def test_population_subjects_are_closed_and_free_of_self_intersection() -> None:
    # 36 seeded subjects of the published cohort, at rest and in every posture (2.5 cm mesh)
    subjects = sample_population(36, seed=0)
    assert len(subjects) == 36
    assert subjects == sample_population(36, seed=0)
    assert subjects != sample_population(36, seed=1)
    weeks = np.array([s.gestational_week for s in subjects])
    heights = np.array([s.height for s in subjects])
    masses = np.array([s.mass for s in subjects])
    assert weeks.min() >= 24 and weeks.max() <= 34
    assert heights.min() >= 1.55 and heights.max() <= 1.72
    assert masses.min() >= 54 and masses.max() <= 76
    # Latin hypercube: one subject per stratum of every variable
    for values, (lo, hi) in ((weeks, (24, 34)), (heights, (1.55, 1.72)), (masses, (54, 76))):
        strata = np.floor((values - lo) / (hi - lo) * 36).astype(int)
        assert sorted(strata) == list(range(36))
    for s in subjects:
        torso = s.torso(resolution=0.025)
        assert torso.is_watertight() and torso.is_oriented()
        assert torso.self_intersections() == 0
        for posture in ("walking", "turning", "sitting"):
            body = torso.posed(posture)
            assert body.is_watertight() and body.is_oriented()
            assert body.self_intersections() == 0, (s, posture)


def test_subject_parameters() -> None:
    s = SubjectParameters(30.0, 1.6, 60.0, 3)
    assert s.bmi == pytest.approx(60.0 / 1.6**2)
    torso = s.torso(resolution=0.02)
    assert torso.name == "subject 3"
    with pytest.raises(InvalidInputError, match="height"):
        SubjectParameters(30.0, 2.0, 60.0)
    with pytest.raises(InvalidInputError, match="weeks"):
        sample_population(3, weeks=(30, 20))
    with pytest.raises(InvalidInputError, match="method"):
        sample_population(3, method="sobol")
    uniform = sample_population(5, method="uniform", seed=4)
    assert len(uniform) == 5 and [u.index for u in uniform] == list(range(5))


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"gestational_week": 19.0}, "gestational_week"),
        ({"gestational_week": 41.0}, "gestational_week"),
        ({"height": 1.45}, "height"),
        ({"mass": 100.0}, "mass"),
        ({"height": 1.80, "mass": 45.0}, "mass"),  # BMI 13.9
        ({"resolution": 0.0}, "resolution"),
        ({"resolution": "fine"}, "resolution"),
    ],
)
def test_bad_input(kwargs: dict[str, object], name: str) -> None:
    with pytest.raises(InvalidInputError, match=name):
        PregnantTorso(**kwargs)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="'z'"):
        PregnantTorso(resolution=0.02).girth_at(2.0)
