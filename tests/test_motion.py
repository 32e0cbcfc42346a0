"""The belt through a moving body (solve_motion, MotionState): exact answers of rigid motions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import supportfem as sf
from supportfem.solver.motion import MotionOptions, MotionState, material_coordinates, material_points

CURVE = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
FABRIC = sf.Fabric.isotropic(CURVE, poisson=0.3)
RADIUS = 0.12


def _rz(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _cylinder() -> sf.TriangulatedBody:
    # 36 facets around: a turn by 10° maps the triangulated surface onto itself
    return sf.TriangulatedBody.cylinder(RADIUS, 0.3, 36, 12, bottom=-0.15)


def _band() -> sf.Band:
    return sf.Band(length=2 * np.pi * RADIUS / 1.15, width=0.06)


def _turned(body: sf.TriangulatedBody, degrees: float) -> sf.TriangulatedBody:
    return body.with_vertices(body.vertices @ _rz(np.deg2rad(degrees)).T, check=False)


def _mean_turn(x0: np.ndarray, x1: np.ndarray) -> float:
    """Mean angle [deg] the nodes turned about z (wrapped to (-180, 180])."""
    d = np.arctan2(x1[:, 1], x1[:, 0]) - np.arctan2(x0[:, 1], x0[:, 0])
    return float(np.rad2deg(np.mean(np.angle(np.exp(1j * d)))))


def test_material_coordinates_follow_a_moved_body() -> None:
    """A point keeps its place relative to the moved triangle: exact for a rigid motion."""
    body = _cylinder()
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(50, 3)) * 0.05 + np.array([RADIUS, 0.0, 0.0])
    face, coords = material_coordinates(body, pts)
    np.testing.assert_allclose(material_points(body, face, coords), pts, atol=1e-15)
    rot, shift = _rz(0.7) @ _rx(0.3), np.array([0.1, -0.2, 0.05])
    moved = body.with_vertices(body.vertices @ rot.T + shift, check=False)
    np.testing.assert_allclose(material_points(moved, face, coords), pts @ rot.T + shift, atol=1e-15)


def test_rigid_motion_carries_the_belt() -> None:
    """A body translated and rotated rigidly along a sequence carries the worn belt with it: the
    pressure is that of frame 0 and nothing slips (membrane, contact and friction are objective)."""
    body = sf.TriangulatedBody.ellipsoid(0.13, 0.11, 0.25, 8)
    band = sf.Band(length=0.6, width=0.06)
    bodies, moves = [], []
    for k in range(5):
        rot = _rz(np.deg2rad(3.0 * k)) @ _rx(0.1 * k)
        shift = np.array([0.01, -0.005, 0.02]) * k
        bodies.append(body.with_vertices(body.vertices @ rot.T + shift, check=False))
        moves.append((rot, shift))
    res = sf.solve_motion(band, FABRIC, bodies, times=0.02 * np.arange(5), friction=0.4, element_size=0.02,
                          height=0.05)
    assert res.status == "completed" and len(res.frames) == 5
    p0 = res.frames[0].pressure
    for k, ((rot, shift), frame) in enumerate(zip(moves, res.frames, strict=True)):
        assert frame.status == "converged"
        assert np.max(np.abs(frame.pressure - p0)) <= 1e-6 * np.max(p0), k
        np.testing.assert_allclose(frame.positions, res.frames[0].positions @ rot.T + shift, atol=1e-9)
        if k:
            assert np.max(frame.info.slip_increment) <= 1e-9
            assert np.max(frame.slip - res.frames[0].slip) <= 1e-9


def test_a_turning_cylinder_drags_a_sticking_belt() -> None:
    """A triangulated cylinder turned about its axis by 10° in 20 frames with μ above the slip
    threshold (a band on a cylinder needs no friction at rest) turns the belt by 10° with no slip;
    the surface after 10° coincides with the first, so the pressure is that of frame 0."""
    body = _cylinder()
    bodies = [_turned(body, 0.5 * k) for k in range(21)]
    res = sf.solve_motion(_band(), FABRIC, bodies, times=0.02 * np.arange(21), friction=0.5, element_size=0.02,
                          height=-0.03)
    assert res.status == "completed"
    x0, x1 = res.frames[0].positions, res.frames[-1].positions
    assert _mean_turn(x0, x1) == pytest.approx(10.0, abs=1e-9)
    np.testing.assert_allclose(x1, x0 @ _rz(np.deg2rad(10.0)).T, atol=1e-9)
    assert max(float(np.max(f.info.slip_increment)) for f in res.frames[1:]) <= 1e-9
    p0 = res.frames[0].pressure
    assert np.max(np.abs(res.frames[-1].pressure - p0)) <= 1e-6 * np.max(p0)
    assert np.all(res.metrics["slipping_fraction"] == 0.0)


@pytest.mark.slow
def test_a_frictionless_belt_stays_put_on_a_turning_cylinder() -> None:
    """With μ = 0 nothing drags the belt: it stays where it is while the cylinder turns under it,
    and on the coinciding surface after 10° its pressure is that of frame 0 (to the residual
    facet dependence of the smoothed surface, ~1e-5 of the peak)."""
    body = _cylinder()
    bodies = [_turned(body, 0.5 * k) for k in range(21)]
    res = sf.solve_motion(_band(), FABRIC, bodies, times=0.02 * np.arange(21), friction=0.0, element_size=0.02,
                          height=-0.03)
    assert res.status == "completed"
    assert abs(_mean_turn(res.frames[0].positions, res.frames[-1].positions)) < 0.1
    p0 = res.frames[0].pressure
    assert np.max(np.abs(res.frames[-1].pressure - p0)) <= 1e-4 * np.max(p0)


def test_state_advance_refuses_time_going_back_and_other_meshes() -> None:
    body = _cylinder()
    state, donned = MotionState.don(_band(), FABRIC, body, friction=0.5, element_size=0.02, height=-0.03)
    assert donned.status == "converged"
    with pytest.raises(sf.InvalidInputError, match="'time'"):
        state.advance(body, 0.0)
    other = sf.TriangulatedBody.cylinder(RADIUS, 0.3, 30, 12, bottom=-0.15)
    with pytest.raises(sf.InvalidInputError, match="'body'"):
        state.advance(other, 0.1)


def test_bad_input_is_refused_before_any_solve(monkeypatch: pytest.MonkeyPatch) -> None:
    body = _cylinder()

    def no_solve(*args: object, **kwargs: object) -> None:
        raise AssertionError("a solve was started")

    monkeypatch.setattr(MotionState, "don", no_solve)
    band = _band()
    other = sf.TriangulatedBody.cylinder(RADIUS, 0.3, 30, 12, bottom=-0.15)
    cases = [
        (dict(bodies=[body, other], times=[0.0, 0.1]), r"'bodies\[1\]'.*triangulation"),
        (dict(bodies=[body, body], times=[0.0, 0.0]), r"'times'.*increasing.*dt = 0"),
        (dict(bodies=[body, body], times=[0.1, 0.0]), r"'times'.*increasing"),
        (dict(bodies=[body, body], times=[0.0, 0.1, 0.2]), r"'times'.*one time per body"),
        (dict(bodies=[], times=[0.0]), r"'bodies'.*non-empty"),
        (dict(bodies=iter([]), times=[0.0]), r"'bodies'.*non-empty"),
        (dict(bodies=body, times=[0.0]), r"'bodies'"),
        (dict(bodies=[body], times=[0.0], inertia="newmark"), r"'inertia'"),
        (dict(bodies=[body, body], times=[0.0, 0.1], phases=["a"]), r"'phases'"),
    ]
    for kwargs, message in cases:
        with pytest.raises(sf.InvalidInputError, match=message):
            sf.solve_motion(band, FABRIC, element_size=0.02, **kwargs)  # type: ignore[arg-type]


def test_journal_resumes_at_the_last_finished_frame(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """An interrupted run resumes after its last finished frame and ends where the uninterrupted
    run ends; a run with other settings is refused."""
    body = _cylinder()
    bodies = [_turned(body, 1.0 * k) for k in range(5)]
    times = 0.02 * np.arange(5)
    kw = dict(times=times, friction=0.5, element_size=0.02, height=-0.03)
    whole = sf.solve_motion(_band(), FABRIC, bodies, **kw)  # type: ignore[arg-type]
    path = tmp_path / "run.jsonl"
    calls = []
    original = MotionState.advance

    def failing(self: MotionState, b: sf.TriangulatedBody, t: float) -> sf.WearingResult:
        calls.append(t)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return original(self, b, t)

    monkeypatch.setattr(MotionState, "advance", failing)
    with pytest.raises(KeyboardInterrupt):
        sf.solve_motion(_band(), FABRIC, bodies, journal=path, **kw)  # type: ignore[arg-type]
    monkeypatch.setattr(MotionState, "advance", original)
    resumed_calls = []

    def counting(self: MotionState, b: sf.TriangulatedBody, t: float) -> sf.WearingResult:
        resumed_calls.append(t)
        return original(self, b, t)

    monkeypatch.setattr(MotionState, "advance", counting)
    resumed = sf.solve_motion(_band(), FABRIC, bodies, journal=path, **kw)  # type: ignore[arg-type]
    assert resumed_calls == pytest.approx(list(times[3:]))
    assert len(resumed.frames) == 5
    np.testing.assert_allclose(resumed.frames[-1].positions, whole.frames[-1].positions, atol=1e-12)
    np.testing.assert_allclose(resumed.metrics["support_force_total_N"], whole.metrics["support_force_total_N"],
                               rtol=1e-12, atol=1e-12)
    with pytest.raises(sf.JournalMismatchError):
        sf.solve_motion(_band(), FABRIC, bodies, journal=path, **{**kw, "friction": 0.6})  # type: ignore[arg-type]


def test_save_writes_a_tidy_table_and_time_series(tmp_path: Path) -> None:
    import csv

    import meshio

    body = _cylinder()
    bodies = [_turned(body, 1.0 * k) for k in range(3)]
    res = sf.solve_motion(_band(), FABRIC, bodies, times=[0.0, 0.02, 0.04], friction=0.5, element_size=0.02,
                          height=-0.03, phases=["standing", "turning", "turning"])
    paths = res.save(tmp_path / "out")
    assert [p.name for p in paths] == ["metrics.csv", "belt.xdmf", "body.xdmf"]
    rows = list(csv.DictReader((tmp_path / "out" / "metrics.csv").open()))
    assert len(rows) == 3 and rows[1]["phase"] == "turning"
    assert float(rows[2]["time"]) == pytest.approx(0.04)
    with meshio.xdmf.TimeSeriesReader(str(tmp_path / "out" / "belt.xdmf")) as reader:
        reader.read_points_cells()
        assert reader.num_steps == 3
        t, point_data, _ = reader.read_data(2)
        assert t == pytest.approx(0.04)
        np.testing.assert_allclose(point_data["positions_m"], res.frames[2].positions)
        np.testing.assert_allclose(point_data["pressure_kPa"], res.frames[2].pressure * 1e-3)
    assert set(res.phase_table()) == {"standing", "turning"}
    assert res.volatility >= 0.0


def _elliptic(a: float, b: float) -> sf.TriangulatedBody:
    base = sf.TriangulatedBody.cylinder(1.0, 0.3, 48, 12, bottom=-0.15)
    v = base.vertices.copy()
    v[:, 0] *= a
    v[:, 1] *= b
    return sf.TriangulatedBody(v, base.triangles, check=False)


@pytest.mark.slow
def test_frictionless_motion_is_path_independent() -> None:
    """Without friction the equilibrium has no history: a frame of the motion equals the belt
    donned afresh by solve_wearing on that frame's body (an elliptic cylinder whose section
    changes from frame to frame), to the solver tolerances."""
    bodies = [_elliptic(0.13 + 0.002 * k, 0.10 - 0.002 * k) for k in range(3)]
    band = sf.Band(length=0.62, width=0.05)
    res = sf.solve_motion(band, FABRIC, bodies, times=[0.0, 0.02, 0.04], friction=0.0, element_size=0.02,
                          height=-0.025)
    assert res.status == "completed"
    for k in (1, 2):
        ref = sf.solve_wearing(band, FABRIC, bodies[k], friction=0.0, element_size=0.02, height=-0.025)
        frame = res.frames[k]
        assert ref.status == frame.status == "converged"
        assert np.max(np.abs(frame.pressure - ref.pressure)) <= 1e-6 * np.max(ref.pressure)
        assert np.max(np.abs(frame.positions - ref.positions)) <= 1e-6 * 0.13


def _twisted(phi: float) -> sf.TriangulatedBody:
    """The cylinder's skin turned by ``phi w(θ)``, ``w = (1 + sin θ)/2``: the front (+y) by ``phi``,
    the back not at all; the surface stays the same cylinder, only its material points move."""
    base = _cylinder()
    v = base.vertices.copy()
    th, r = np.arctan2(v[:, 1], v[:, 0]), np.hypot(v[:, 0], v[:, 1])
    th = th + phi * 0.5 * (1.0 + np.sin(th))
    v[:, 0], v[:, 1] = r * np.cos(th), r * np.sin(th)
    return sf.TriangulatedBody(v, base.triangles, check=False)


@pytest.mark.slow
def test_creep_a_belt_dragged_beyond_the_friction_limit_slides_and_says_so() -> None:
    """The skin under a belt on a cylinder is twisted by 1° per frame at the front and not at the
    back. Friction drags the belt until it cannot hold it, then the belt creeps: in the steady state
    (uniform pressure and limit) the friction torques balance when the belt turns at the median
    skin rate, ``φ'/2``, and the mean slip relative to the skin per frame is
    ``R φ' mean|w − 1/2| = R φ' / π`` (0.667 mm). Every frame reports its slip and its slipping
    fraction rather than losing them."""
    n = 11
    bodies = [_twisted(np.deg2rad(1.0 * k)) for k in range(n)]
    res = sf.solve_motion(_band(), FABRIC, bodies, times=0.02 * np.arange(n), friction=0.2, element_size=0.02,
                          height=-0.03)
    assert res.status == "completed"
    assert all(s == "converged" for s in res.metrics["status"])
    inc = np.asarray(res.metrics["slip_increment_mm"])
    assert inc[1] < 0.01 * inc[-1]  # the first degree is (nearly) held by friction
    steady = RADIUS * np.deg2rad(1.0) / np.pi * 1e3
    assert inc[-1] == pytest.approx(steady, rel=0.02)
    assert res.metrics["slipping_fraction"][-1] > 0.9
    turn = _mean_turn(res.frames[-2].positions, res.frames[-1].positions)
    assert turn == pytest.approx(0.5, rel=0.05)
    # the slip since donning adds up the increments
    assert float(res.metrics["slip_mm"][-1]) == pytest.approx(float(np.sum(inc)), rel=1e-9)


def test_a_frame_that_cannot_be_solved_names_frame_and_time(monkeypatch: pytest.MonkeyPatch) -> None:
    """After all bisections a failing frame raises ConvergenceError naming the frame and its time;
    the frames solved before it come with the error."""
    body = _cylinder()
    bodies = [_turned(body, 1.0 * k) for k in range(4)]
    original = MotionState._attempt
    tries: list[float] = []

    def attempt(self: MotionState, target: sf.TriangulatedBody):  # type: ignore[no-untyped-def]
        if self.frame >= 2:
            tries.append(1.0)
            x = self.positions.ravel().copy()
            return "failed", x, 1, [1.0]
        return original(self, target)

    monkeypatch.setattr(MotionState, "_attempt", attempt)
    with pytest.raises(sf.ConvergenceError, match=r"frame 3 \(t = 0\.06 s\)") as info:
        sf.solve_motion(_band(), FABRIC, bodies, times=0.02 * np.arange(4), friction=0.5, element_size=0.02,
                        height=-0.03)
    assert len(tries) == 5  # the frame and its four bisections
    partial = info.value.partial_result  # type: ignore[attr-defined]
    assert len(partial.frames) == 3 and partial.status == "failed"
    assert all(f.status == "converged" for f in partial.frames)


def test_the_motion_journal_key_of_a_design_is_the_same_in_every_process() -> None:
    """The key is built from the data of the band, fabric and field, never from a repr holding a memory address:
    a rerun of ``supportfem motion`` in a new process must find its journal's settings equal."""
    import subprocess
    import sys

    code = ("import supportfem as sf\n"
            "from supportfem.study.settings import digest\n"
            "from supportfem.study import default_designs\n"
            "d = default_designs(sf.PregnantTorso(30, 1.63, 65, resolution=0.02))['gradient']\n"
            "print(digest(d.solver_field), digest(d.fabric), digest(d.pattern))\n")
    runs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
            for _ in range(2)}
    assert len(runs) == 1 and len(runs.pop().split()) == 3


def _cone(tan_beta: float, z_belt: float) -> sf.TriangulatedBody:
    """The cylinder's side tilted into a cone narrowing upward, ``r(z) = R − (z − z_belt) tan β``,
    with the same triangulation (its radius at the belt's height stays ``R``)."""
    base = _cylinder()
    v = base.vertices.copy()
    f = (RADIUS - (v[:, 2] - z_belt) * tan_beta) / RADIUS
    v[:, 0] *= f
    v[:, 1] *= f
    return sf.TriangulatedBody(v, base.triangles, check=False)


def test_creep_a_belt_pushed_up_a_steepening_cone_slides_and_says_so() -> None:
    """A belt in hoop tension on a cone of half-angle β is pushed toward the narrow end: at every node
    the friction must carry ``tan β`` times the normal force, whatever the tension (for a ring,
    ``N cos β − F sin β = T/r`` and ``N sin β + F cos β = 0``). A cylinder steepened frame by frame
    into a cone pulls the belt upward; with μ = 0.2 a static equilibrium exists while ``tan β`` is
    below the smoothed law's stick range ``(1 − δ) μ = 0.19`` and none once ``tan β > μ``. So the
    slide is bracketed: the frames at ``tan β`` = 0.09 and 0.18 converge and the belt creeps (the
    band's edges change radius by ``±(w/2) tan β`` and give way) by far less than the drift that
    counts as sliding, the frame at 0.24 is reported as ``"sliding"`` with the belt moved up, and
    the run ends there with its frames kept."""
    mu, z_belt, max_drift = 0.2, -0.03, 0.005
    tans = [0.0, 0.09, 0.18, 0.24, 0.30]
    bodies = [_cone(t, z_belt) for t in tans]
    res = sf.solve_motion(_band(), FABRIC, bodies, times=0.02 * np.arange(len(tans)), friction=mu,
                          element_size=0.02, height=z_belt, max_drift=max_drift)
    z = np.array([float(np.mean(f.positions[:, 2])) for f in res.frames])
    assert res.frames[0].status == "converged" and abs(z[0] - z_belt) < 1e-6
    held = [k for k, t in enumerate(tans) if t < (1.0 - 0.05) * mu]
    assert held == [0, 1, 2]
    assert all(res.metrics["status"][k] == "converged" for k in held)
    creep = z[held] - z_belt
    assert np.all(creep >= -1e-6) and np.max(creep) < 0.2 * max_drift
    # reported, not lost: the first frame beyond the limit is the last one, marked as sliding, with the
    # belt moved up the cone by more than all the creep before it
    assert res.status == "sliding" and len(res.frames) == 4
    assert res.metrics["status"][-1] == "sliding" and res.frames[-1].status == "sliding"
    assert z[-1] - z[-2] > max(float(np.max(creep)), 1e-4)


def test_the_extrapolated_predictor_ends_where_the_carried_start_does() -> None:
    """A belt creeping steadily round the twisted cylinder (the creep test above, fewer frames): the
    frames started from the carried belt plus the last frame's correction end at the same equilibria
    as those started from the carried belt alone (to the frame tolerance), in fewer Newton iterations."""
    n = 7
    bodies = [_twisted(np.deg2rad(1.0 * k)) for k in range(n)]
    runs = {
        kind: sf.solve_motion(_band(), FABRIC, bodies, times=0.02 * np.arange(n), friction=0.2, element_size=0.02,
                              height=-0.03, options=MotionOptions(predictor=kind))
        for kind in ("extrapolated", "carried")
    }
    new, old = runs["extrapolated"], runs["carried"]
    assert new.status == old.status == "completed"
    for a, b in zip(new.frames, old.frames, strict=True):
        np.testing.assert_allclose(a.positions, b.positions, rtol=0.0, atol=1e-8)
        np.testing.assert_allclose(a.pressure, b.pressure, rtol=0.0, atol=1e-6 * float(np.max(b.pressure)))
    np.testing.assert_allclose(new.metrics["slip_increment_mm"], old.metrics["slip_increment_mm"], rtol=1e-5,
                               atol=1e-7)
    assert sum(new.metrics["iterations"][2:]) < sum(old.metrics["iterations"][2:])
