"""supportfem.optimize.maximize: constrained Latin hypercube + Gaussian process + UCB search."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import LinearConstraint, minimize

from supportfem.errors import InvalidInputError, JournalMismatchError
from supportfem.optimize import Infeasible, chain_constraints, hartmann6, maximize

ROOT = Path(__file__).resolve().parents[1]
D, DELTA = 6, 0.3
TOL = 1e-2  # absolute gap to the constrained maximum 3.283 (0.3 %)


A6, B6 = chain_constraints(D, DELTA)
BOX6 = np.array([[0.0, 1.0]] * D)


def uniform_feasible(n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` independent uniform points of the constrained box, by rejection."""
    out: list[np.ndarray] = []
    while len(out) < n:
        x = rng.random((4096, D))
        out.extend(x[np.all(x @ A6.T <= B6, axis=1)])
    return np.array(out[:n])


@pytest.fixture(scope="module")
def constrained_max() -> float:
    """The constrained Hartmann maximum by a dense multi-start SLSQP (300 feasible starts)."""
    best = -np.inf
    cons = LinearConstraint(A6, -np.inf, B6)
    for x0 in uniform_feasible(300, np.random.default_rng(12345)):
        r = minimize(lambda x: -hartmann6(x), x0, method="SLSQP", bounds=[(0.0, 1.0)] * D, constraints=cons,
                     options={"ftol": 1e-12, "maxiter": 300})
        if np.all(A6 @ r.x <= B6 + 1e-9) and -r.fun > best:
            best = -r.fun
    assert 3.2 < best < 3.32237  # the constraint is active: below the unconstrained 3.32237
    return float(best)


def _search(seed: int) -> float:
    res = maximize(hartmann6, BOX6, A_ub=A6, b_ub=B6, n_initial=20, n_rounds=40, seed=seed)
    assert res.n_evaluations == 60
    return res.fun


def test_hartmann_within_tolerance_in_60_evaluations(constrained_max: float) -> None:
    res = maximize(hartmann6, BOX6, A_ub=A6, b_ub=B6, n_initial=20, n_rounds=40, seed=0)
    assert res.n_evaluations == 60
    assert constrained_max - res.fun < TOL
    assert res.fun <= constrained_max + 1e-9
    assert np.all(np.diff(res.best_per_round) >= 0.0)
    x = np.array([e.x for e in res.history])
    assert np.all(x @ A6.T <= B6 + 1e-9)
    assert res.acquisition_seconds.shape == (40,)


@pytest.mark.slow
def test_hartmann_beats_random_search_on_5_seeds(constrained_max: float) -> None:
    searched = [_search(s) for s in range(5)]
    random = [max(hartmann6(x) for x in uniform_feasible(60, np.random.default_rng(100 + s))) for s in range(5)]
    assert np.mean(searched) > np.mean(random)
    assert max(searched) <= constrained_max + 1e-9


@settings(max_examples=8, deadline=60_000)
@given(d=st.integers(2, 4), m=st.integers(1, 6), seed=st.integers(0, 2**31 - 1))
def test_every_point_feasible_on_random_polytopes(d: int, m: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    lower = rng.uniform(-5.0, 5.0, d)
    upper = lower + rng.uniform(0.1, 10.0, d)
    A = rng.standard_normal((m, d))
    x0 = lower + rng.uniform(0.2, 0.8, d) * (upper - lower)  # an interior point
    b = A @ x0 + rng.uniform(0.01, 1.0, m) * np.linalg.norm(A, axis=1) * np.min(upper - lower)
    c = lower + rng.random(d) * (upper - lower)
    res = maximize(lambda x: -float(np.sum((x - c) ** 2)), np.column_stack([lower, upper]), A_ub=A, b_ub=b,
                   n_initial=5, n_rounds=3, batch_size=2, seed=seed % 1000)
    x = np.array([e.x for e in res.history])
    assert len(x) == 11
    assert np.all(x @ A.T - b <= 1e-9)
    assert np.all(x >= lower - 1e-9) and np.all(x <= upper + 1e-9)


def _quad(x: np.ndarray) -> float:
    return -float(np.sum((x - np.array([0.3, 0.6, 0.5])) ** 2))


def test_executor_path_equals_serial() -> None:
    box, (A, b) = np.array([[0.0, 1.0]] * 3), chain_constraints(3, 0.4)
    kw = {"A_ub": A, "b_ub": b, "n_initial": 6, "n_rounds": 4, "batch_size": 3, "seed": 7}
    serial = maximize(_quad, box, **kw)
    with ThreadPoolExecutor(max_workers=3) as pool:
        pooled = maximize(_quad, box, executor=pool, **kw)
    assert serial.n_evaluations == pooled.n_evaluations == 18
    np.testing.assert_array_equal([e.x for e in serial.history], [e.x for e in pooled.history])
    np.testing.assert_array_equal([e.value for e in serial.history], [e.value for e in pooled.history])
    assert serial.fun == pooled.fun


def test_dask_executor_equals_serial() -> None:
    distributed = pytest.importorskip("distributed")
    box = np.array([[0.0, 1.0]] * 3)
    kw = {"n_initial": 4, "n_rounds": 2, "batch_size": 2, "seed": 3}
    serial = maximize(_quad, box, **kw)
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None) as client:
        pooled = maximize(_quad, box, executor=client.get_executor(), **kw)
    np.testing.assert_array_equal([e.x for e in serial.history], [e.x for e in pooled.history])


def _flaky(x: np.ndarray) -> float:
    if x[0] > 0.8:
        raise RuntimeError("solver diverged")
    if x[1] > 0.85:
        return math.nan
    if x[2] > 0.8:
        raise Infeasible("over the pressure limit", info={"peak": 5.0})
    return _quad(x)


def test_failures_are_recorded_and_never_end_the_run(tmp_path: Path) -> None:
    res = maximize(_flaky, np.array([[0.0, 1.0]] * 3), n_initial=16, n_rounds=6, seed=1, journal=tmp_path / "j.jsonl")
    status = [e.status for e in res.history]
    assert len(status) == 22
    assert {"failed", "infeasible", "ok"} <= set(status)
    for e in res.history:
        if e.status == "failed":
            assert ("RuntimeError: solver diverged" in e.error) or ("non-finite" in e.error)
            assert math.isnan(e.value)
        if e.status == "infeasible":
            assert e.info == {"peak": 5.0} and e.x[2] > 0.8
    assert res.success and res.fun == max(e.value for e in res.history if e.status == "ok")
    lines = (tmp_path / "j.jsonl").read_text().splitlines()[1:]
    assert len(lines) == 22


def test_journal_resumes_without_recomputing(tmp_path: Path) -> None:
    calls: list[int] = []

    def counted(x: np.ndarray) -> float:
        calls.append(1)
        return _quad(x)

    box = np.array([[0.0, 1.0]] * 3)
    kw = {"n_initial": 5, "n_rounds": 3, "seed": 2, "objective_key": "quad"}
    first = maximize(counted, box, journal=tmp_path / "j.jsonl", **kw)
    assert len(calls) == 8
    again = maximize(counted, box, journal=tmp_path / "j.jsonl", **kw)
    assert len(calls) == 8 and again.resumed == 8
    np.testing.assert_array_equal(first.x, again.x)
    with pytest.raises(JournalMismatchError, match="seed"):
        maximize(counted, box, journal=tmp_path / "j.jsonl", **{**kw, "seed": 3})


_KILL_SCRIPT = textwrap.dedent("""
    import sys, time
    import numpy as np
    from supportfem.optimize import maximize

    def slow(x):
        time.sleep(0.15)
        return -float(np.sum((x - np.array([0.2, 0.7, 0.4, 0.5])) ** 2)) + 0.1 * float(np.sin(9 * x[0]))

    A = np.array([[1.0, 1.0, 0.0, 0.0], [0.0, -1.0, 1.0, 0.0]])
    b = np.array([1.2, 0.3])
    res = maximize(slow, np.array([[0.0, 1.0]] * 4), A_ub=A, b_ub=b, n_initial=6, n_rounds=8, batch_size=1,
                   journal=sys.argv[1], objective_key="slow", seed=11)
    np.save(sys.argv[2], np.array([e.x for e in res.history]))
    print(res.resumed)
""")


def test_sigkill_and_resume_equals_uninterrupted(tmp_path: Path) -> None:
    script = tmp_path / "run.py"
    script.write_text(_KILL_SCRIPT)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    journal = tmp_path / "killed.jsonl"
    proc = subprocess.Popen([sys.executable, str(script), str(journal), str(tmp_path / "killed.npy")], env=env)
    k = 0
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.exists():
            k = len(journal.read_text().splitlines()) - 1
            if k >= 9:  # the initial design and some rounds of the search
                break
        time.sleep(0.05)
    assert proc.poll() is None, "the run finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = [json.loads(line) for line in journal.read_text().splitlines()[1:] if line.strip().endswith("}")]
    assert 9 <= len(before) < 14
    out = subprocess.run([sys.executable, str(script), str(journal), str(tmp_path / "resumed.npy")], env=env,
                         capture_output=True, text=True, check=True, timeout=600)
    assert int(out.stdout.split()[-1]) == len(before)  # nothing evaluated was recomputed
    subprocess.run([sys.executable, str(script), str(tmp_path / "clean.jsonl"), str(tmp_path / "clean.npy")],
                   env=env, capture_output=True, check=True, timeout=600)
    np.testing.assert_array_equal(np.load(tmp_path / "resumed.npy"), np.load(tmp_path / "clean.npy"))
    records = [json.loads(line) for line in journal.read_text().splitlines()[1:] if line.strip()]
    keys = [(r["round"], r["index"]) for r in records]
    assert len(keys) == len(set(keys)) == 14


def test_initial_design_is_exactly_n_feasible_and_space_filling() -> None:
    res = maximize(lambda x: 0.0, BOX6, A_ub=A6, b_ub=B6, n_initial=24, n_rounds=0, seed=4)
    x = np.array([e.x for e in res.history])
    assert x.shape == (24, 6) and np.all(x @ A6.T <= B6 + 1e-12)
    # stratified in the feasible set's own marginals: the quantiles (from 20 000 independent uniform
    # feasible points) of the 24 values of every coordinate fill the four quartiles about equally
    ref = np.sort(uniform_feasible(20_000, np.random.default_rng(99)), axis=0)
    for j in range(D):
        q = np.searchsorted(ref[:, j], x[:, j]) / len(ref)
        counts = np.histogram(q, bins=4, range=(0.0, 1.0))[0]
        assert np.all((counts >= 4) & (counts <= 8)), counts


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"bounds": [[0.0, 1.0, 2.0]]}, "bounds"),
    ({"bounds": [[1.0, 0.0]]}, "bounds"),
    ({"A_ub": [[1.0, 1.0]]}, "b_ub"),
    ({"A_ub": [[1.0, 1.0, 1.0]], "b_ub": [1.0]}, "A_ub"),
    ({"A_ub": [[1.0, 0.0]], "b_ub": [-1.0]}, "A_ub"),
    ({"n_initial": 1}, "n_initial"),
    ({"n_rounds": -1}, "n_rounds"),
    ({"xi": -0.5}, "xi"),
    ({"batch_size": 0}, "batch_size"),
    ({"seed": "a"}, "seed"),
    ({"executor": object()}, "executor"),
    ({"journal": "j.jsonl", "seed": None}, "seed"),
    ({"objective": 3}, "objective"),
])
def test_bad_arguments_name_the_parameter(kwargs: dict, name: str) -> None:
    args = {"objective": _quad, "bounds": [[0.0, 1.0], [0.0, 1.0]], "n_initial": 3, "n_rounds": 0, "seed": 0}
    args.update(kwargs)
    with pytest.raises(InvalidInputError, match=f"'{name}'"):
        maximize(args.pop("objective"), args.pop("bounds"), **args)


def test_core_never_imports_the_optimizer_and_missing_sklearn_is_explained() -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    code = ("import sys, supportfem, supportfem.cli, supportfem.study; "
            "assert 'supportfem.optimize' not in sys.modules and 'sklearn' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], env=env, check=True, timeout=120)
    code = textwrap.dedent("""
        import sys
        sys.modules['sklearn'] = None
        from supportfem.errors import MissingDependencyError
        try:
            import supportfem.optimize
        except MissingDependencyError as exc:
            assert 'pip install supportfem[opt]' in str(exc), exc
        else:
            raise SystemExit('no error')
    """)
    subprocess.run([sys.executable, "-c", code], env=env, check=True, timeout=120)


def test_journal_object_and_progress_bar(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from supportfem.journal import Journal
    from supportfem.optimize import search_settings

    box = np.array([[0.0, 1.0]] * 3)
    first = maximize(_quad, box, n_initial=3, n_rounds=1, seed=5, objective_key="q", journal=tmp_path / "a.jsonl",
                     progress=True)
    err = capsys.readouterr()
    assert "optimize" in err.err and err.out == ""
    settings = search_settings(box[:, 0], box[:, 1], np.zeros((0, 3)), np.zeros(0), 3, 1, 1, 2.0, 5, "q")
    j = Journal(tmp_path / "a.jsonl", kind="optimize", settings={"search": settings})
    again = maximize(_quad, box, n_initial=3, n_rounds=1, seed=5, objective_key="q", journal=j)
    assert again.resumed == 4 and again.fun == first.fun
    other = Journal(tmp_path / "b.jsonl", kind="optimize", settings={"search": {**settings, "seed": 6}})
    with pytest.raises(JournalMismatchError):
        maximize(_quad, box, n_initial=3, n_rounds=1, seed=5, objective_key="q", journal=other)
