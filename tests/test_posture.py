"""Skeleton, skinning, postures and posture sequences (supportfem.bodies.posture)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from supportfem.bodies.posture import JOINT_RANGES, PostureState, gait_state, posture_state
from supportfem.bodies.sequences import PostureSequence
from supportfem.bodies.skeleton import Skeleton, posed_vertices
from supportfem.bodies.torso import PregnantTorso
from supportfem.bodies.triangulated import TriangulatedBody
from supportfem.errors import InvalidInputError

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def torso() -> PregnantTorso:
    return PregnantTorso(32, 1.63, 66.0, resolution=0.012)


def _top_ring(body: TriangulatedBody, rest: PregnantTorso) -> np.ndarray:
    rows, cols = rest.grid_shape
    return np.asarray(body.vertices[(rows - 1) * cols : rows * cols])


# ---------------------------------------------------------------------- the state


def test_state_arithmetic_and_interpolation() -> None:
    a = PostureState.from_degrees(trunk_rotation=30.0, pelvic_tilt=-10.0)
    b = PostureState.from_degrees(trunk_rotation=10.0, hip_flexion_left=40.0)
    assert (a + b).trunk_rotation == pytest.approx(40.0 * DEG)
    assert (a - b).hip_flexion_left == pytest.approx(-40.0 * DEG)
    assert (2.0 * a).pelvic_tilt == pytest.approx(-20.0 * DEG)
    assert (a * 0.5) == 0.5 * a
    assert (-a).trunk_rotation == pytest.approx(-30.0 * DEG)
    mid = a.interpolate(b, 0.25)
    assert np.allclose(mid.as_array(), 0.75 * a.as_array() + 0.25 * b.as_array())
    assert a.interpolate(b, 0.0) == a and a.interpolate(b, 1.0) == b
    assert PostureState.from_array(a.as_array()) == a
    assert a.degrees()["trunk_rotation"] == pytest.approx(30.0)
    assert len(PostureState.field_names()) == len(JOINT_RANGES) == 8
    with pytest.raises(InvalidInputError, match="'t'"):
        a.interpolate(b, 1.5)
    with pytest.raises(InvalidInputError, match="trunk_flexion"):
        PostureState(trunk_flexion=float("nan"))
    with pytest.raises(InvalidInputError, match="angles"):
        PostureState.from_degrees(knee=3.0)


def test_ranges() -> None:
    assert PostureState().out_of_range() == {}
    too_far = PostureState.from_degrees(trunk_rotation=60.0)
    assert set(too_far.out_of_range()) == {"trunk_rotation"}
    with pytest.raises(InvalidInputError, match=r"trunk_rotation.*\[-45, 45\] degrees.*Got 60"):
        too_far.check_range()
    for name in ("standing", "walking", "turning", "sitting"):
        assert posture_state(name).out_of_range() == {}
    for phase in np.linspace(0.0, 1.0, 13):
        assert gait_state(phase).out_of_range() == {}


def test_named_postures() -> None:
    assert posture_state("standing") == PostureState()
    sit = posture_state("sitting")
    # trunk upright, thighs horizontal: pelvis back 20°, trunk +20°, hips +70°
    assert sit.pelvic_tilt + sit.trunk_flexion == pytest.approx(0.0)
    assert -sit.pelvic_tilt + sit.hip_flexion_right == pytest.approx(90.0 * DEG)
    assert posture_state("turning", angle=40.0).trunk_rotation == pytest.approx(40.0 * DEG)
    walk = posture_state("walking", phase=0.0)
    assert walk.pelvic_rotation == pytest.approx(4.0 * DEG)
    # thorax counter-rotates: -3° in space at right initial contact
    assert walk.pelvic_rotation + walk.trunk_rotation == pytest.approx(-3.0 * DEG)
    assert walk.hip_flexion_right == pytest.approx(30.0 * DEG)
    assert walk.hip_flexion_left == pytest.approx(-10.0 * DEG)
    assert gait_state(0.5).hip_flexion_right == pytest.approx(-10.0 * DEG)
    assert np.allclose(gait_state(0.3).as_array(), gait_state(1.3).as_array())
    with pytest.raises(InvalidInputError, match="name"):
        posture_state("running")
    with pytest.raises(InvalidInputError, match="phase"):
        posture_state("sitting", phase=0.3)


# ---------------------------------------------------------------------- skinning


def test_skeleton_weights_are_smooth_and_bounded(torso: PregnantTorso) -> None:
    skel = torso.skeleton
    z = np.linspace(torso.vertices[:, 2].min(), torso.vertices[:, 2].max(), 2001)
    pts = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
    w = skel.weights(pts)
    for key in ("lumbar", "thorax"):
        assert np.all(np.diff(w[key]) >= -1e-15)
        assert w[key][0] == 0.0 and w[key][-1] == 1.0
    hip = w["hip_left"] + w["hip_right"]
    assert np.all(np.diff(hip) <= 1e-15) and hip[0] == 1.0 and hip[-1] == 0.0
    # C¹: the largest step of the weights is bounded by the slope of the smoothstep
    zone = skel.lumbar_zone[1] - skel.lumbar_zone[0]
    assert np.max(np.abs(np.diff(w["lumbar"]))) <= 1.875 * (z[1] - z[0]) / zone + 1e-12
    # the thighs do not move the trunk, the trunk does not move the thighs
    assert np.all(hip[z >= torso.symphysis_height] == 0.0)
    assert np.all(w["lumbar"][z <= torso.symphysis_height] == 0.0)
    with pytest.raises(InvalidInputError, match="lumbar_zone"):
        Skeleton((0, 0, 0), (0, 0, 1), (0, 0, 1), (0, 0, 1), (1.0, 0.5), (0.0, 1.0), (0.0, 1.0), 0.1)


def test_standing_is_the_rest_pose(torso: PregnantTorso) -> None:
    body = torso.posed("standing")
    assert np.array_equal(body.vertices, torso.vertices)
    assert isinstance(body, TriangulatedBody)


def test_posed_body_keeps_ids_landmarks_and_regions(torso: PregnantTorso) -> None:
    body = torso.posed("sitting")
    assert body.n_vertices == torso.n_vertices
    assert np.array_equal(body.triangles, torso.triangles)
    for name, vid in torso.landmark_vertices.items():
        assert np.allclose(body.landmarks[name], body.vertices[vid], atol=1e-12)
    for name, ids in torso.regions.items():
        assert np.array_equal(body.regions[name], ids)
    assert body.tissue_thickness is not None and torso.tissue_thickness is not None
    assert np.array_equal(body.tissue_thickness, torso.tissue_thickness)
    explicit = posed_vertices(torso, posture_state("sitting"))
    assert np.array_equal(explicit, body.vertices)


def test_twist_is_rigid_per_slice_and_conserves_volume(torso: PregnantTorso) -> None:
    body = torso.posed(PostureState.from_degrees(trunk_rotation=30.0))
    assert body.volume() == pytest.approx(torso.volume(), rel=1e-10)
    # the top of the torso turns by the full trunk rotation, the lower cap does not move
    ring0, ring1 = _top_ring(torso, torso), _top_ring(body, torso)
    d0, d1 = ring0[1] - ring0[len(ring0) // 2], ring1[1] - ring1[len(ring1) // 2]
    angle = math.atan2(d0[0] * d1[1] - d0[1] * d1[0], d0[0] * d1[0] + d0[1] * d1[1])
    assert angle == pytest.approx(30.0 * DEG, abs=1e-9)
    bottom = torso.vertices[:, 2] <= torso.vertices[:, 2].min() + 1e-12
    assert np.allclose(body.vertices[bottom], torso.vertices[bottom])
    # each horizontal slice (a grid row) turns rigidly: its edges keep their lengths (up to the
    # µm the volume correction gives back for the twisted facets between rows)
    rows, cols = torso.grid_shape
    twist = PostureState.from_degrees(trunk_rotation=30.0)
    plain = posed_vertices(torso, twist, bulge_weights=np.zeros(len(body.vertices)))
    for i in range(0, rows, 7):
        sl = slice(i * cols, (i + 1) * cols)
        e0 = np.linalg.norm(np.diff(torso.vertices[sl], axis=0), axis=1)
        assert np.allclose(np.linalg.norm(np.diff(plain[sl], axis=0), axis=1), e0, rtol=1e-13, atol=0.0)
        assert np.allclose(np.linalg.norm(np.diff(body.vertices[sl], axis=0), axis=1), e0, rtol=1e-3, atol=0.0)


@pytest.mark.parametrize("flexion", [-10.0, 15.0, 25.0])
def test_trunk_bending_keeps_the_volume(torso: PregnantTorso, flexion: float) -> None:
    state = PostureState.from_degrees(trunk_flexion=flexion, trunk_lateral_bend=5.0, pelvic_tilt=-8.0)
    body = torso.posed(state)
    assert body.volume() == pytest.approx(torso.volume(), rel=1e-10)
    # without the abdominal correction the flexion would lose volume
    plain = posed_vertices(torso, state, bulge_weights=np.zeros(torso.n_vertices))
    assert torso.with_vertices(plain, check=False).volume() != pytest.approx(torso.volume(), rel=1e-4)


def test_sitting_shortens_the_abdomen_bulges_it_and_raises_the_thighs(torso: PregnantTorso) -> None:
    body = torso.posed("sitting")
    rest, sat = torso.landmarks, body.landmarks
    # shorter from symphysis to fundus
    assert np.linalg.norm(sat["fundus"] - sat["pubic_symphysis"]) < 0.9 * np.linalg.norm(
        rest["fundus"] - rest["pubic_symphysis"]
    )
    # the navel moves forward relative to the (upright) chest
    c0, c1 = _top_ring(torso, torso).mean(axis=0), _top_ring(body, torso).mean(axis=0)
    assert (sat["navel"] - c1)[1] > (rest["navel"] - c0)[1] + 0.01
    # the chest stays upright: the top cap keeps its normal
    tri_top = torso.triangles[np.all(torso.vertices[torso.triangles][:, :, 2] >= c0[2] - 1e-12, axis=1)]
    normal_top = np.cross(*(body.vertices[tri_top[0, 1:]] - body.vertices[tri_top[0, 0]]))
    assert normal_top[2] / np.linalg.norm(normal_top) == pytest.approx(1.0, abs=1e-9)
    # the lower cap (the thighs) turns to face forward: thighs horizontal
    low = torso.vertices[:, 2] <= torso.vertices[:, 2].min() + 1e-12
    tri_low = torso.triangles[np.all(low[torso.triangles], axis=1)][0]
    n_low = np.cross(*(body.vertices[tri_low[1:]] - body.vertices[tri_low[0]]))
    n_low /= np.linalg.norm(n_low)
    assert n_low[1] == pytest.approx(1.0, abs=1e-6)  # the bottom (−z) has turned to +y


def test_no_self_intersection_over_the_documented_ranges() -> None:
    torso = PregnantTorso(40, 1.55, 88.0, resolution=0.015)  # the largest belly of the ranges
    states = [posture_state(n) for n in ("walking", "turning", "sitting")]
    for key, (lo, hi) in JOINT_RANGES.items():
        states += [PostureState(**{key: lo}), PostureState(**{key: hi})]
    names = PostureState.field_names()
    states.append(PostureState.from_array([JOINT_RANGES[k][1] for k in names]))
    states.append(PostureState.from_array([JOINT_RANGES[k][0] for k in names]))
    states.append(posture_state("sitting") + PostureState.from_degrees(trunk_rotation=45.0, trunk_flexion=5.0))
    states += [gait_state(p) for p in (0.25, 0.5, 0.75)]
    belt = torso.regions["belt_region"]
    for state in states:
        body = torso.posed(state)
        assert body.is_watertight() and body.is_oriented()
        assert body.self_intersections(belt) == 0, state
        assert body.self_intersections() == 0, state


def test_posed_rejects_out_of_range_and_bad_postures(torso: PregnantTorso) -> None:
    with pytest.raises(InvalidInputError, match="hip_flexion_left"):
        torso.posed(PostureState.from_degrees(hip_flexion_left=95.0))
    torso.posed(PostureState.from_degrees(hip_flexion_left=80.0), check_range=False)
    with pytest.raises(InvalidInputError, match="posture"):
        torso.posed(3)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="skeleton"):
        posed_vertices(TriangulatedBody.ellipsoid(0.1, 0.1, 0.2, 2), PostureState())


# ---------------------------------------------------------------------- sequences


def test_sequence_interpolation_and_smoothing() -> None:
    a, b = PostureState(), PostureState.from_degrees(trunk_rotation=20.0)
    seq = PostureSequence([(1.0, a), (2.0, b)], dt=0.1, duration=3.0, smoothing=0.5)
    assert len(seq) == 31 and seq.times[-1] == pytest.approx(3.0)
    raw = seq.raw_angles[:, PostureState.field_names().index("trunk_rotation")]
    expected = np.clip(seq.times - 1.0, 0.0, 1.0) * 20.0 * DEG  # held before / after
    assert np.allclose(raw, expected)
    smooth = [raw[0]]
    for value in raw[1:]:
        smooth.append(0.5 * value + 0.5 * smooth[-1])
    got = [s.trunk_rotation for s in seq.states()]
    assert np.allclose(got, smooth, rtol=0, atol=1e-15)
    unsmoothed = PostureSequence([(1.0, a), (2.0, b)], dt=0.1, duration=3.0, smoothing=1.0)
    assert np.allclose(unsmoothed.angles, unsmoothed.raw_angles)
    assert seq.state_at(30).trunk_rotation == pytest.approx(got[-1])


def test_sequence_defaults_and_presets() -> None:
    walk = PostureSequence.walking()
    assert len(walk) == 401 and walk.dt == 0.02
    stride = round(1.15 / 0.02 * 2)  # two strides later (2.3 s = 115 steps)
    k0 = 150
    assert np.allclose(walk.angles[k0], walk.angles[k0 + stride], atol=2.0 * DEG)
    rot = walk.angles[:, PostureState.field_names().index("pelvic_rotation")]
    assert rot.max() == pytest.approx(4.0 * DEG, rel=0.1)
    sit = PostureSequence.sit_to_stand()
    assert sit.states()[0] == posture_state("sitting")
    assert np.allclose(sit.states()[-1].as_array(), 0.0, atol=1e-12)
    turn = PostureSequence.turning(angle=30.0)
    assert np.max(np.abs(turn.angles[:, 5])) == pytest.approx(30.0 * DEG, rel=0.05)
    for state in walk.states() + sit.states() + turn.states():
        assert state.out_of_range() == {}


def test_sequence_bodies_and_trajectories(torso: PregnantTorso) -> None:
    seq = PostureSequence([(0.0, "standing"), (0.1, "sitting")], dt=0.05, duration=0.2, smoothing=1.0)
    bodies = list(seq.bodies(torso))
    assert len(bodies) == 5
    assert np.array_equal(bodies[0].vertices, torso.vertices)
    ids = np.array([torso.landmark_vertices["navel"], torso.landmark_vertices["fundus"]])
    traj = seq.vertex_trajectories(torso, vertices=ids)
    assert traj.shape == (5, 2, 3)
    for k, body in enumerate(bodies):
        assert np.allclose(traj[k], body.vertices[ids])
    full = seq.vertex_trajectories(torso)
    assert full.shape == (5, torso.n_vertices, 3)
    with pytest.raises(InvalidInputError, match="vertices"):
        seq.vertex_trajectories(torso, vertices=[torso.n_vertices])


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"keyframes": []}, "keyframes"),
        ({"keyframes": [(1.0, "sitting"), (1.0, "standing")]}, "keyframes"),
        ({"keyframes": [(0.0, "lying")]}, "name"),
        ({"keyframes": [(0.0, "standing")], "smoothing": 0.0}, "smoothing"),
        ({"keyframes": [(0.0, "standing")], "dt": -0.1}, "dt"),
        ({"keyframes": [(-1.0, "standing")]}, "time"),
    ],
)
def test_sequence_bad_input(kwargs: dict[str, object], name: str) -> None:
    with pytest.raises(InvalidInputError, match=name):
        PostureSequence(**kwargs)  # type: ignore[arg-type]


def test_skeleton_from_levels_poses_any_body() -> None:
    body = TriangulatedBody.cylinder(0.15, 0.5, 48, 40, bottom=0.7)
    levels = {
        "bottom": 0.70,
        "hip_crease": 0.78,
        "symphysis": 0.81,
        "lumbosacral": 0.91,
        "navel": 0.98,
        "thoracolumbar": 1.07,
        "top": 1.20,
    }
    skel = Skeleton.from_levels(levels, back_y=-0.15, front_y=0.15)
    assert skel.lumbar == (0.0, -0.15 + 0.07, 0.91)
    seq = PostureSequence([(0.0, "standing"), (0.1, "turning")], dt=0.1, duration=0.1, smoothing=1.0)
    first, last = list(seq.bodies(body, skeleton=skel))
    assert np.array_equal(first.vertices, body.vertices)
    top = body.vertices[:, 2] >= 1.2 - 1e-12
    ring0, ring1 = body.vertices[top], last.vertices[top]
    # the top ring turns 30° rigidly about the spine (the vertical through the joint pivots)
    assert np.allclose(np.hypot(ring1[:, 0], ring1[:, 1] + 0.08), np.hypot(ring0[:, 0], ring0[:, 1] + 0.08))
    angle = np.arctan2(ring1[:, 1] + 0.08, ring1[:, 0]) - np.arctan2(ring0[:, 1] + 0.08, ring0[:, 0])
    assert np.allclose(np.mod(angle + np.pi, 2 * np.pi) - np.pi, 30.0 * DEG)
    with pytest.raises(InvalidInputError, match="levels"):
        Skeleton.from_levels({"bottom": 0.7}, back_y=-0.1, front_y=0.1)
    with pytest.raises(InvalidInputError, match="levels"):
        Skeleton.from_levels({**levels, "navel": 1.5}, back_y=-0.1, front_y=0.1)


@pytest.mark.slow
def test_default_resolution_postures_do_not_self_intersect() -> None:
    torso = PregnantTorso()
    for name in ("walking", "turning", "sitting"):
        body = torso.posed(name)
        assert body.self_intersections(torso.regions["belt_region"]) == 0, name


@pytest.mark.slow
def test_every_corner_of_the_range_box_is_free_of_self_intersection() -> None:
    torso = PregnantTorso(40, 1.50, 95.0, resolution=0.01)
    names = PostureState.field_names()
    for corner in itertools.product((0, 1), repeat=len(names)):
        values = [JOINT_RANGES[k][c] for k, c in zip(names, corner, strict=True)]
        body = torso.posed(PostureState.from_array(values))
        assert body.self_intersections(torso.regions["belt_region"]) == 0, corner
