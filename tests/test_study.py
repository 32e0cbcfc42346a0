"""compare_schemes with fast fake solves: table layout, resume, failed rows, executors."""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from supportfem import InvalidInputError, PregnantTorso, WearingResult
from supportfem.design.mesh import PatternMesh
from supportfem.errors import ConvergenceError
from supportfem.io import ComparisonTable, read_records
from supportfem.solver.placement import place_on_body
from supportfem.study import DEFAULT_POSTURES, SerialExecutor, compare_schemes, default_designs, run_task

CALLS: list[str] = []
PRESSURE = 2000.0  # [Pa] of the fake contact


def fake_solve(pattern: Any, fabric: Any, body: Any, *, element_size: float, height: float,
               elastic_field: Any, **_: Any) -> WearingResult:
    """A 'solve' that lays the belt on the body (the solver's start) and presses uniformly with
    PRESSURE times the level of the elastic field at each node: cheap and deterministic."""
    CALLS.append(str(getattr(body, "name", "")))
    mesh: PatternMesh = pattern.mesh(element_size)
    x = place_on_body(mesh, body, height=height)
    q = body.query(x)
    n, m = len(x), len(mesh.triangles)
    level = np.asarray(elastic_field.evaluate(mesh.points), dtype=float)
    area = np.full(n, 1e-4)
    p = PRESSURE * level
    return WearingResult(
        status="converged", iterations=1, pattern_coords=mesh.points, positions=x, triangles=mesh.triangles,
        pressure=p, contact_force=(p * area)[:, None] * q.normal, normals=q.normal, gap=np.zeros(n),
        in_contact=np.ones(n, dtype=bool), current_area=area, reference_area=area, slip=np.zeros(n),
        body_points=q.closest, element_state=np.zeros(m, dtype=np.int64), element_stretch=np.ones((m, 2)),
        element_tension=np.zeros((m, 2)), element_zones=mesh.zones.copy(), zone_names=tuple(mesh.zone_names),
    )


def slow_fake_solve(pattern: Any, fabric: Any, body: Any, **kw: Any) -> WearingResult:
    """:func:`fake_solve` after a pause of ``$SUPPORTFEM_TEST_SLEEP`` seconds (default none; in the
    walking posture ``$SUPPORTFEM_TEST_WALK_SLEEP``, default the same), noting the process id in the
    directory ``$SUPPORTFEM_TEST_PIDS`` (if set): for the kill tests."""
    import os
    import time

    pids = os.environ.get("SUPPORTFEM_TEST_PIDS")
    if pids:
        Path(pids, str(os.getpid())).touch()
    pause = os.environ.get("SUPPORTFEM_TEST_SLEEP", "0")
    if "walking" in str(getattr(body, "name", "")):
        pause = os.environ.get("SUPPORTFEM_TEST_WALK_SLEEP", pause)
    time.sleep(float(pause))
    return fake_solve(pattern, fabric, body, **kw)


def failing_solve(pattern: Any, fabric: Any, body: Any, **kw: Any) -> WearingResult:
    """Fails in the sitting posture, like a solver that does not converge there."""
    if "sitting" in str(getattr(body, "name", "")):
        CALLS.append("fail")
        raise ConvergenceError("Newton failed in load step 2", remedy="more load steps",
                               residual_history=[1.0, 0.5, 0.25], load_step=2)
    result = fake_solve(pattern, fabric, body, **kw)
    if "walking" in str(getattr(body, "name", "")):
        result.status = "sliding"  # a belt with no static state: its metrics must not enter the means
    return result


@pytest.fixture(scope="module")
def torso() -> PregnantTorso:
    return PregnantTorso(30.0, 1.63, 65.0, resolution=0.02)


@pytest.fixture(scope="module")
def designs(torso: PregnantTorso) -> dict[str, Any]:
    return default_designs(torso)


def run(torso: PregnantTorso, designs: dict[str, Any], **kw: Any) -> ComparisonTable:
    kw.setdefault("executor", "serial")
    kw.setdefault("solve", fake_solve)
    return compare_schemes(torso, designs, kw.pop("postures", ("standing", "sitting")), element_size=0.03, **kw)


def two(designs: dict[str, Any]) -> dict[str, Any]:
    return {k: designs[k] for k in ("uniform", "three_zone")}


def test_tidy_table_has_every_case_and_the_exact_fake_pressure(torso: PregnantTorso, designs: dict[str, Any]) -> None:
    CALLS.clear()
    table = run(torso, designs)
    assert len(CALLS) == 8
    assert table.schemes == ["uniform", "front_enhanced", "three_zone", "gradient"]
    assert table.postures == ["standing", "sitting"]
    wide = table.wide()
    assert len(wide) == 8 and all(r["status"] == "converged" for r in wide)
    # uniform level 1 everywhere: the fake pressure is PRESSURE exactly, so no dispersion
    uni = table.value(subject="torso", posture="standing", scheme="uniform", metric="peak_pressure_kPa")
    assert uni == pytest.approx(PRESSURE * 1e-3, rel=1e-12)
    assert table.value(subject="torso", posture="standing", scheme="uniform", metric="dispersion") == \
        pytest.approx(0.0, abs=1e-12)
    # zoned schemes have level steps, so they do disperse
    assert table.value(subject="torso", posture="standing", scheme="three_zone", metric="dispersion") > 0.01
    # positions equal the placement: the belt did not move relative to the skin
    assert table.value(subject="torso", posture="sitting", scheme="gradient", metric="coordination_error_mm") == \
        pytest.approx(0.0, abs=1e-9)
    assert "front_support/peak_pressure_kPa" in table.metrics


def test_summary_averages_over_postures(torso: PregnantTorso, designs: dict[str, Any]) -> None:
    table = run(torso, two(designs))
    summary = {r["scheme"]: r for r in table.summary()}
    for scheme in table.schemes:
        vals = [table.value(subject="torso", posture=p, scheme=scheme, metric="support_force_N")
                for p in ("standing", "sitting")]
        assert summary[scheme]["support_force_N"] == pytest.approx(np.mean(vals), rel=1e-12)
        assert summary[scheme]["n_used"] == 2
    text = table.format_summary()
    assert "three_zone" in text and "peak pressure [kPa]" in text


def test_resume_recomputes_only_the_missing_rows(tmp_path: Path, torso: PregnantTorso,
                                                 designs: dict[str, Any]) -> None:
    CALLS.clear()
    designs = two(designs)
    first = run(torso, designs, out_dir=tmp_path)
    assert len(CALLS) == 4
    log = tmp_path / "results.jsonl"
    lines = log.read_text().splitlines()
    assert len(lines) == 5 and '"supportfem_journal"' in lines[0]  # the settings header, then 4 tasks
    keep = lines[:2] + lines[4:]
    log.write_text("\n".join(keep) + "\n" + lines[4][: len(lines[4]) // 2])  # plus an interrupted write
    CALLS.clear()
    second = run(torso, designs, out_dir=tmp_path)
    assert len(CALLS) == 2
    assert second.rows == first.rows  # same order, same values
    CALLS.clear()
    run(torso, designs, out_dir=tmp_path)
    assert CALLS == []
    run(torso, designs, out_dir=tmp_path, resume=False)
    assert len(CALLS) == 4
    assert len(read_records(log)) == 4


def test_failed_solve_is_a_row_with_its_error(tmp_path: Path, torso: PregnantTorso, designs: dict[str, Any]) -> None:
    CALLS.clear()
    designs = two(designs)
    table = run(torso, designs, solve=failing_solve, out_dir=tmp_path)
    failed = table.failures()
    assert len(failed) == 2 and {r["posture"] for r in failed} == {"sitting"}
    assert all(r["metric"] == "error" and math.isnan(r["value"]) for r in failed)
    assert "ConvergenceError: Newton failed" in failed[0]["error"]
    assert all(r["n_used"] == 1 and r["n_cases"] == 2 for r in table.summary())
    # failed rows count as finished on resume, unless asked to retry them
    CALLS.clear()
    run(torso, designs, solve=failing_solve, out_dir=tmp_path)
    assert CALLS == []
    run(torso, designs, solve=failing_solve, out_dir=tmp_path, retry_failed=True)
    assert CALLS == ["fail"] * 2


def test_any_executor_and_progress(torso: PregnantTorso, designs: dict[str, Any]) -> None:
    events: list[str] = []
    with ThreadPoolExecutor(max_workers=2) as pool:
        threaded = run(torso, two(designs), executor=pool, progress=lambda e, info: events.append(e),
                       postures=("walking",))
    serial = run(torso, two(designs), executor=SerialExecutor(), postures=("walking",))
    assert threaded.rows == serial.rows
    assert events == ["start"] + ["done"] * 2


def test_default_process_pool_runs_picklable_tasks(torso: PregnantTorso, designs: dict[str, Any]) -> None:
    pooled = run(torso, {"uniform": designs["uniform"]}, executor=None, postures=("standing", "turning"))
    serial = run(torso, {"uniform": designs["uniform"]}, postures=("standing", "turning"))
    assert pooled.rows == serial.rows


def test_state_files_are_written(tmp_path: Path, torso: PregnantTorso, designs: dict[str, Any]) -> None:
    run(torso, {"gradient": designs["gradient"]}, postures=("standing",), out_dir=tmp_path,
        save_states=("npz", "vtu"))
    rec = read_records(tmp_path / "results.jsonl")[0]
    assert sorted(Path(f).suffix for f in rec["files"]) == [".npz", ".vtu"]
    back = WearingResult.load(rec["files"][0])
    assert back.pressure.max() == pytest.approx(PRESSURE * back.pressure.max() / PRESSURE)
    assert all(Path(f).stat().st_size > 0 for f in rec["files"])


def test_run_task_never_raises(torso: PregnantTorso, designs: dict[str, Any]) -> None:
    from supportfem.study.executors import StudyTask, _BodySpec

    task = StudyTask("s", "nowhere", "uniform", "no-such-posture", designs["uniform"],
                     _BodySpec("s", (30.0, 1.63, 65.0, 0.02)), {"element_size": 0.03}, fake_solve)
    rec = run_task(task)
    assert rec["status"] == "failed" and "InvalidInputError" in rec["error"]


def test_bad_inputs(torso: PregnantTorso, designs: dict[str, Any]) -> None:
    with pytest.raises(InvalidInputError, match="executor"):
        compare_schemes(torso, designs, ("standing",), executor="cluster", solve=fake_solve)
    with pytest.raises(InvalidInputError, match="element_size"):
        compare_schemes(torso, designs, ("standing",), element_size=-1.0, solve=fake_solve)
    with pytest.raises(InvalidInputError, match="out_dir"):
        compare_schemes(torso, designs, ("standing",), save_states=("vtu",), solve=fake_solve)
    with pytest.raises(InvalidInputError, match="postures"):
        compare_schemes(torso, designs, (), solve=fake_solve)
    with pytest.raises(InvalidInputError, match="body_or_population"):
        compare_schemes("torso", designs, solve=fake_solve)
    assert DEFAULT_POSTURES == ("standing", "walking", "turning", "sitting")


def test_pressure_maps_are_png_files(tmp_path: Path, torso: PregnantTorso, designs: dict[str, Any]) -> None:
    from supportfem.plot import pressure_map_pattern, save_pressure_maps

    d = designs["three_zone"]
    body = torso.posed("standing")
    result = fake_solve(d.pattern, d.fabric, body, element_size=0.03, **d.physics(body).settings())
    paths = save_pressure_maps(result, tmp_path / "three_zone", body_points=body.vertices, title="three zone")
    assert [p.name for p in paths] == ["three_zone_pattern.png", "three_zone_body.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000
    fig = pressure_map_pattern(result, vmax_kpa=5.0)
    bar = fig.axes[-1]
    assert bar.get_ylabel() == "pressure [kPa]" and bar.get_ylim() == pytest.approx((0.0, 5.0))
    # the pattern map spans the whole loop once (the seam column unwrapped, not folded back)
    lo, hi = fig.axes[0].get_xlim()
    assert (lo, hi) == pytest.approx((0.0, 100 * d.pattern.loop_length), abs=1e-9)
    with pytest.raises(InvalidInputError, match="result"):
        pressure_map_pattern("not a result")  # type: ignore[arg-type]


def test_population_gets_designs_sized_per_subject() -> None:
    from supportfem import sample_population

    subjects = sample_population(2, seed=3)
    lengths: dict[str, float] = {}

    def uniform_only(body: Any) -> dict[str, Any]:
        d = default_designs(body)["uniform"]
        lengths[body.name] = d.pattern.loop_length
        return {"uniform": d}

    table = compare_schemes(subjects, uniform_only, ("standing",), element_size=0.03, executor="serial",
                            solve=fake_solve, torso_resolution=0.025, zones=False)
    assert table.subjects == ["subject0", "subject1"]
    assert len(set(lengths.values())) == 2  # each belt is cut for its wearer's girth
    assert not any("/" in m for m in table.metrics)


def test_summary_counts_only_converged_solves_and_says_what_was_left_out(
        torso: PregnantTorso, designs: dict[str, Any]) -> None:
    table = run(torso, two(designs), solve=failing_solve, postures=("standing", "walking", "sitting"))
    statuses = {(r["posture"], r["status"]) for r in table.rows}
    assert statuses == {("standing", "converged"), ("walking", "sliding"), ("sitting", "failed")}
    for row in table.summary():
        assert (row["n_used"], row["n_cases"], row["n_left_out"]) == (1, 3, 2)
        assert row["left_out"] == {"sliding": 1, "failed": 1}
        standing = table.value(subject="torso", posture="standing", scheme=row["scheme"], metric="support_force_N")
        assert row["support_force_N"] == standing  # the sliding solve's numbers are not in the mean
    text = table.format_summary()
    assert "1/3" in text and "4 of 6 solves left out of the means (2 sliding, 2 failed)" in text
    report = table.format_convergence()
    assert report.startswith("2 of 6 solves converged; 4 did not:")
    line = next(x for x in report.splitlines() if "sitting / uniform" in x)
    assert "failed (last residual 2.500e-01 N, load step 2, iterations 3)" in line and "ConvergenceError" in line
    bad = table.convergence()
    assert len(bad) == 4 and {b["status"] for b in bad} == {"sliding", "failed"}
    assert run(torso, two(designs), postures=("standing",)).format_convergence() == "2 of 2 solves converged."


def test_rerun_with_other_settings_is_refused_and_resume_false_gives_the_new_numbers(
        tmp_path: Path, torso: PregnantTorso, designs: dict[str, Any]) -> None:
    from supportfem import JournalMismatchError
    from supportfem.design import BeltDesign

    one = {"three_zone": designs["three_zone"]}
    first = run(torso, one, out_dir=tmp_path, postures=("standing",))
    stiffer = {"three_zone": BeltDesign(**{**vars(designs["three_zone"]), "elastic_field": designs["gradient"]
                                          .elastic_field})}  # same name, another elastic field
    cases: list[tuple[dict[str, Any], str]] = [
        ({"element_size": 0.04}, "element_size: 0.03 in the journal, 0.04 now"),
        ({"friction": 0.2}, "friction: None in the journal, 0.2 now"),
        ({"designs": stiffer}, "designs.three_zone.elastic_field.family: 'zones' in the journal, 'bspline' now"),
        ({"solve_options": {"load_steps": 4}}, "solve_options.load_steps: '<absent>' in the journal, 4 now"),
        ({"postures": ("sitting",)}, "postures.sitting"),
        ({"zones": False}, "zones: True in the journal, False now"),
        ({"solve": failing_solve}, "test_study.failing_solve"),
    ]
    for change, needle in cases:
        CALLS.clear()
        kw: dict[str, Any] = {"out_dir": tmp_path, "postures": ("standing",), **change}
        chosen = kw.pop("designs", one)
        with pytest.raises(JournalMismatchError, match="resume=False") as info:
            if "element_size" in kw:
                compare_schemes(torso, chosen, kw.pop("postures"), executor="serial", solve=fake_solve, **kw)
            else:
                run(torso, chosen, **kw)
        assert any(needle in d for d in info.value.differences), (needle, info.value.differences)
        assert needle.split(":")[0] in str(info.value)
        assert CALLS == []
    again = run(torso, one, out_dir=tmp_path, postures=("standing",))
    assert again.rows == first.rows  # the same settings still resume
    CALLS.clear()
    fresh = run(torso, stiffer, out_dir=tmp_path, postures=("standing",), resume=False)
    assert len(CALLS) == 1
    assert fresh.rows == run(torso, stiffer, postures=("standing",)).rows  # the new numbers ...
    assert fresh.rows != first.rows  # ... never the old ones


def test_an_old_task_log_without_header_is_refused(tmp_path: Path, torso: PregnantTorso,
                                                   designs: dict[str, Any]) -> None:
    from supportfem import JournalMismatchError

    (tmp_path / "results.jsonl").write_text(json.dumps(
        {"key": "torso|standing|uniform", "subject": "torso", "posture": "standing", "scheme": "uniform",
         "status": "converged", "error": "", "metrics": {"support_force_N": 4.708}}) + "\n")
    with pytest.raises(JournalMismatchError, match="without a settings header"):
        run(torso, {"uniform": designs["uniform"]}, out_dir=tmp_path, postures=("standing",))
    table = run(torso, {"uniform": designs["uniform"]}, out_dir=tmp_path, postures=("standing",), resume=False)
    assert table.value(subject="torso", posture="standing", scheme="uniform", metric="support_force_N") != 4.708


def test_population_table_has_mean_and_sd_over_subjects_and_per_subject_rows(tmp_path: Path) -> None:
    from supportfem.study import compare_population

    postures = ("standing", "sitting")
    table = compare_population(2, seed=5, element_size=0.03, torso_resolution=0.025, executor="serial",
                               solve=fake_solve, postures=postures, zones=False, out_dir=tmp_path)
    assert table.subjects == ["subject0", "subject1"]
    assert len(table.wide()) == 2 * 2 * 4
    for row in table.summary(spread=True):
        vals = [table.value(subject=s, posture=p, scheme=row["scheme"], metric="support_force_N")
                for s in table.subjects for p in postures]
        assert row["support_force_N"] == pytest.approx(np.mean(vals), rel=1e-12)
        assert row["support_force_N_sd"] == pytest.approx(np.std(vals, ddof=1), rel=1e-12)
        assert row["n_used"] == 4
    assert "±" in table.format_summary(spread=True)
    saved = ComparisonTable.load(table.save(tmp_path / "comparison.csv"))
    assert saved.subjects == table.subjects  # the per-subject rows are in the tidy CSV
    # another seed is another population: refused in the same directory
    from supportfem import JournalMismatchError

    with pytest.raises(JournalMismatchError, match="bodies"):
        compare_population(2, seed=6, element_size=0.03, torso_resolution=0.025, executor="serial",
                           solve=fake_solve, postures=postures, zones=False, out_dir=tmp_path)


def test_a_fabric_of_the_same_name_with_other_curve_data_is_another_study(tmp_path: Path, torso: PregnantTorso,
                                                                          designs: dict[str, Any]) -> None:
    """The journal sees a fabric's curve data, not only its name; evaluating a curve (which builds
    its interpolation caches) does not change what it sees."""
    from supportfem import Fabric, JournalMismatchError, TensileCurve
    from supportfem.design import BeltDesign

    curves: list[Any] = []

    def design(scale: float) -> dict[str, BeltDesign]:
        curves.append(TensileCurve([0.0, 0.1, 0.2, 0.4], [0.0, 50.0 * scale, 110.0, 260.0]))
        fabric = Fabric.isotropic(curves[-1], name="my knit")
        return {"uniform": BeltDesign(**{**vars(designs["uniform"]), "fabric": fabric})}

    first = design(1.0)
    run(torso, first, out_dir=tmp_path, postures=("standing",))
    curves[0].force(np.linspace(0.0, 0.3, 7))  # builds the curve's lazy caches
    CALLS.clear()
    run(torso, first, out_dir=tmp_path, postures=("standing",))
    assert CALLS == []
    with pytest.raises(JournalMismatchError) as info:
        run(torso, design(1.01), out_dir=tmp_path, postures=("standing",))
    assert any(d.startswith("designs.uniform.fabric_digest") for d in info.value.differences)
    assert not any(d.startswith("designs.uniform.fabric:") for d in info.value.differences)  # same name


SEEN: list[dict[str, Any]] = []


def recording_solve(pattern: Any, fabric: Any, body: Any, **kw: Any) -> WearingResult:
    """:func:`fake_solve` that records the keyword arguments it was given."""
    SEEN.append(dict(kw))
    kw.pop("contact", None)
    return fake_solve(pattern, fabric, body, **kw)


def test_the_callers_solve_options_win_over_the_designs(torso: PregnantTorso, designs: dict[str, Any]) -> None:
    from supportfem import SoftTissueContact

    law = SoftTissueContact(default_thickness=0.02)
    SEEN.clear()
    compare_schemes(torso, {"uniform": designs["uniform"]}, ("standing",), element_size=0.03,
                    executor="serial", solve=recording_solve, solve_options={"contact": law})
    assert len(SEEN) == 1 and SEEN[0]["contact"] == law  # not the design's default tissue
    SEEN.clear()
    compare_schemes(torso, {"uniform": designs["uniform"]}, ("standing",), element_size=0.03,
                    executor="serial", solve=recording_solve)
    assert SEEN[0]["contact"] == torso.tissue


def test_an_interrupted_run_drops_the_queued_solves_of_its_pool() -> None:
    import time
    from concurrent.futures import ProcessPoolExecutor

    from supportfem.study import close_executor

    pool = ProcessPoolExecutor(max_workers=1)
    futures = [pool.submit(time.sleep, 2.0) for _ in range(8)]
    close_executor(pool, pool.shutdown, interrupted=True)
    for _ in range(600):  # the pool's manager thread cancels the queued ones (bounded wait, not a timing test)
        if sum(f.cancelled() for f in futures) >= 5:
            break
        time.sleep(0.05)
    # one solve runs and at most two more are handed to the worker's queue: the other five never start
    assert sum(f.cancelled() for f in futures) >= 5
