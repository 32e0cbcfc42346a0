"""The search on a constrained problem: a limit only the evaluation reveals (``p_max ≤ p_lim``) and a
failing corner, as in the belt search. The score and the limited outcome are modelled separately."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import LinearConstraint, NonlinearConstraint, minimize

from supportfem.errors import InvalidInputError
from supportfem.optimize import (
    BELT_STANDIN_LIMIT,
    Infeasible,
    belt_standin,
    belt_standin_constraints,
    maximize,
)

A7, B7 = belt_standin_constraints()
BOX7 = np.array([[0.0, 1.0]] * 7)
LIMITS = {"p_max": BELT_STANDIN_LIMIT}
N0, NR = 12, 24  # 36 evaluations
GAP = 0.03  # stated tolerance: 2 % of the constrained maximum 1.5926


def _score(x: np.ndarray) -> float:
    return belt_standin(x)[0]


def _peak(x: np.ndarray) -> float:
    return belt_standin(x)[1]["p_max"]


def _evaluates(x: np.ndarray) -> bool:
    return not (x[6] > 0.85 and x[5] > 0.7)


@pytest.fixture(scope="module")
def limited_max() -> float:
    """The maximum subject to p_max ≤ p_lim and the step limits, by multi-start SLSQP (2 × 16 starts): the
    points that evaluate are {x5 ≤ 0.7} ∪ {x6 ≤ 0.85}, so the maximum is the larger of the two maxima."""
    best = -np.inf
    cons = [LinearConstraint(A7, -np.inf, B7), NonlinearConstraint(_peak, -np.inf, BELT_STANDIN_LIMIT)]
    for k, top in ((5, 0.7), (6, 0.85)):
        bounds = [(0.0, 1.0)] * 7
        bounds[k] = (0.0, top)
        for x0 in np.random.default_rng(1).random((16, 7)):
            x0[k] *= top
            r = minimize(lambda x: -_score(x), x0, method="SLSQP", bounds=bounds, constraints=cons,
                         options={"ftol": 1e-12, "maxiter": 200})
            x = np.clip(r.x, 0.0, [top if i == k else 1.0 for i in range(7)])
            if np.all(A7 @ x <= B7 + 1e-9) and _peak(x) <= BELT_STANDIN_LIMIT + 1e-9:
                best = max(best, _score(x))
    box = np.random.default_rng(2).random((4000, 7))
    assert best < max(_score(x) for x in box if _evaluates(x) and np.all(A7 @ x <= B7))  # the limit is active
    return float(best)


def _best(seed: int, strategy: str) -> float:
    res = maximize(belt_standin, BOX7, A_ub=A7, b_ub=B7, n_initial=N0, n_rounds=NR, seed=seed,
                   constraints=LIMITS, strategy=strategy)  # type: ignore[arg-type]
    assert res.n_evaluations == N0 + NR
    for e in res.history:
        if e.status == "ok":
            assert e.constraints[0] <= BELT_STANDIN_LIMIT and _evaluates(e.x)
    return res.fun


def test_constrained_search_reaches_the_limited_optimum(limited_max: float) -> None:
    found = _best(0, "surrogate")
    assert limited_max - GAP < found <= limited_max + 1e-9
    assert found > _best(0, "random")


@pytest.mark.slow
def test_constrained_search_beats_random_search_on_5_seeds(limited_max: float) -> None:
    searched = [_best(s, "surrogate") for s in range(5)]
    random = [_best(s, "random") for s in range(5)]
    assert np.mean(searched) > np.mean(random)
    assert limited_max - np.mean(searched) < GAP


def _raising(x: np.ndarray) -> tuple[float, dict[str, float]]:
    """The stand-in as an objective that checks its limit itself (as the belt objective does)."""
    q, info = belt_standin(x)
    if info["p_max"] > BELT_STANDIN_LIMIT:
        raise Infeasible("over p_lim", info=info, value=q)
    return q, info


def test_infeasible_points_keep_their_score_and_outcome(tmp_path: Path) -> None:
    res = maximize(_raising, BOX7, A_ub=A7, b_ub=B7, n_initial=12, n_rounds=2, seed=4, constraints=LIMITS,
                   journal=tmp_path / "j.jsonl")
    by_status = {s: [e for e in res.history if e.status == s] for s in ("ok", "infeasible", "failed")}
    assert by_status["ok"] and by_status["infeasible"]
    for e in by_status["infeasible"]:
        assert math.isnan(e.value) and e.score == pytest.approx(_score(e.x))
        assert e.constraints[0] == pytest.approx(_peak(e.x))
        assert e.constraints[0] > BELT_STANDIN_LIMIT
    for e in by_status["failed"]:
        assert math.isnan(e.value) and math.isnan(e.score) and math.isnan(e.constraints[0]) and "slides" in e.error
    for e in by_status["ok"]:
        assert e.score == e.value
    assert res.fun == max(e.value for e in by_status["ok"])
    recs = [json.loads(line) for line in (tmp_path / "j.jsonl").read_text().splitlines()]
    assert recs[0]["settings"]["search"]["constraints"] == LIMITS
    over = [r for r in recs[1:] if r["status"] == "infeasible"]
    assert all(r["value"] is None and r["infeasible_value"] is not None for r in over)
    again = maximize(_raising, BOX7, A_ub=A7, b_ub=B7, n_initial=12, n_rounds=2, seed=4, constraints=LIMITS,
                     journal=tmp_path / "j.jsonl")
    assert again.resumed == 14
    np.testing.assert_array_equal([e.constraints for e in again.history], [e.constraints for e in res.history])


def test_a_returned_point_over_the_limit_is_infeasible() -> None:
    res = maximize(belt_standin, BOX7, A_ub=A7, b_ub=B7, n_initial=16, n_rounds=0, seed=0,
                   constraints={"p_max": 0.3})
    over = [e for e in res.history if e.status == "infeasible"]
    assert over and all("'p_max'" in e.error and e.constraints[0] > 0.3 and math.isnan(e.value) for e in over)
    assert all(e.score == pytest.approx(_score(e.x)) for e in over)
    assert all(e.constraints[0] <= 0.3 for e in res.history if e.status == "ok")


def test_objective_outcome_constraints_are_the_default() -> None:
    class Limited:
        def __init__(self) -> None:
            self.outcome_constraints = {"p_max": 0.3}

        def __call__(self, x: np.ndarray) -> tuple[float, dict[str, float]]:
            return belt_standin(x)

    a = maximize(Limited(), BOX7, A_ub=A7, b_ub=B7, n_initial=8, n_rounds=0, seed=0)
    b = maximize(belt_standin, BOX7, A_ub=A7, b_ub=B7, n_initial=8, n_rounds=0, seed=0, constraints={"p_max": 0.3})
    assert [e.status for e in a.history] == [e.status for e in b.history]


@pytest.mark.parametrize("bad", [["p_max"], {"p_max": "high"}, {3: 1.0}])
def test_bad_constraints_name_the_parameter(bad: object) -> None:
    with pytest.raises(InvalidInputError, match="constraints"):
        maximize(belt_standin, BOX7, n_initial=3, n_rounds=0, seed=0, constraints=bad)  # type: ignore[arg-type]


def test_acquisition_gradient_equals_finite_differences() -> None:
    from supportfem.optimize._surrogate import Acquisition, Feasibility, fit_gp

    rng = np.random.default_rng(0)
    z = rng.random((14, 3))
    y = np.sin(3 * z[:, 0]) + z[:, 1] ** 2
    c = z[:, 2] + 0.5 * z[:, 0]
    acq = Acquisition(fit_gp(z, (y - y.mean()) / y.std(), rng), 2.0, -1.5,
                      (Feasibility(fit_gp(z, (c - c.mean()) / c.std(), rng), 0.3),
                       Feasibility(fit_gp(z, np.where(z[:, 1] > 0.7, 1.0, -1.0), rng), 0.0)))
    for z0 in rng.random((5, 3)):
        f, g = acq.negative(z0)
        assert f == pytest.approx(-acq.values(z0[None, :])[0], rel=1e-10)
        h = 1e-6
        fd = [(acq.negative(z0 + h * e)[0] - acq.negative(z0 - h * e)[0]) / (2 * h) for e in np.eye(3)]
        np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-7)
