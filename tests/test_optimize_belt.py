"""The belt design space, its objective and the individual pre-stretch fit (supportfem.optimize)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from supportfem.bodies.torso import PregnantTorso
from supportfem.cli import main
from supportfem.design import ManufacturingLimits
from supportfem.errors import InvalidInputError
from supportfem.optimize import (
    BeltDesignSpace,
    BeltObjective,
    Infeasible,
    fit_belt_prestretch,
    fit_prestretch,
    maximize,
)
from supportfem.study import default_designs


@pytest.fixture(scope="module")
def torso() -> PregnantTorso:
    return PregnantTorso(30, 1.63, 65, resolution=0.01)


def test_names_bounds_and_the_step_limit_as_linear_constraints() -> None:
    space = BeltDesignSpace(levels=(5, 3), limits=ManufacturingLimits(0.6, 1.8, 0.15))
    assert space.names[:3] == ("alpha[0,0]", "alpha[0,1]", "alpha[0,2]")
    assert space.names[15:] == ("prestretch", "front_width", "dip_angle_deg", "clearance")
    b = space.bounds()
    assert b.shape == (19, 2) and np.all(b[:15] == [0.6, 1.8])
    A, ub = space.constraints()
    # 5·3 periodic neighbours along u + 5·2 across v, each as two rows
    assert A.shape == (2 * (15 + 10), 19) and np.all(ub == 0.15)
    assert np.all(A[:, 15:] == 0.0)


def test_constraints_equal_the_field_step_check(torso: PregnantTorso) -> None:
    """A_ub x <= b_ub holds exactly when gradient_scheme's max_jump check accepts the levels."""
    space = BeltDesignSpace(levels=(4, 2))
    A, ub = space.constraints()
    rng = np.random.default_rng(0)
    x0 = space.base_x()
    for _ in range(30):
        x = x0.copy()
        x[:8] = rng.uniform(0.6, 1.6, 8)
        feasible = bool(np.all(A @ x <= ub + 1e-12))
        if feasible:
            d = space.design(x, torso)
            assert d.elastic_field.max_jump() <= space.limits.delta + 1e-12
        else:
            with pytest.raises(InvalidInputError, match="control_levels"):
                space.design(x, torso)
    x = x0.copy()
    x[:8] = [1.0, 1.2, 1.2, 1.4, 1.4, 1.2, 1.2, 1.0]  # steps of exactly delta = 0.2: on the boundary
    assert np.all(A @ x <= ub + 1e-12)
    assert space.design(x, torso).elastic_field.max_jump() == pytest.approx(0.2, abs=1e-15)


def test_base_design_is_the_uniform_reference_scheme(torso: PregnantTorso) -> None:
    space = BeltDesignSpace()
    d = space.design(space.base_x(), torso)
    ref = default_designs(torso)["uniform"]
    assert d.pattern == ref.pattern and d.placement == ref.placement and d.prestretch == ref.prestretch
    uv = np.column_stack([np.linspace(0, d.pattern.loop_length, 50), np.zeros(50)])
    np.testing.assert_allclose(d.elastic_field.evaluate(uv), 1.0, atol=1e-12)


def test_loop_length_independent_of_placement_and_widths(torso: PregnantTorso) -> None:
    space = BeltDesignSpace()
    names = space.names
    x = space.base_x()
    base = space.design(x, torso)
    for name, value in (("clearance", 0.05), ("front_width", 0.19), ("dip_angle_deg", 0.0)):
        y = x.copy()
        y[names.index(name)] = value
        d = space.design(y, torso)
        assert d.pattern.loop_length == base.pattern.loop_length
        assert d.prestretch == base.prestretch
    y = x.copy()
    y[names.index("prestretch")] = 0.25
    d = space.design(y, torso)
    assert d.pattern.loop_length == pytest.approx(space.reference_girth(torso) / 1.25, rel=1e-15)
    # the placement really moves the belt
    y = x.copy()
    y[names.index("clearance")] = 0.05
    assert space.design(y, torso).belt_height(torso) == pytest.approx(base.belt_height(torso) + 0.03, abs=1e-12)


def test_uniform_space_without_levels(torso: PregnantTorso) -> None:
    space = BeltDesignSpace(levels=None, front_width=None, dip_angle_deg=None, clearance=None)
    assert space.names == ("prestretch",)
    A, _ = space.constraints()
    assert A.shape == (0, 1)
    assert space.design([0.2], torso).prestretch == 0.2


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"levels": (3, 2)}, "levels"),
    ({"prestretch": (0.3, 0.1)}, "prestretch"),
    ({"fabric": "wool"}, "fabric"),
    ({"limits": 1.0}, "limits"),
])
def test_space_rejects_bad_arguments(kwargs: dict, name: str) -> None:
    with pytest.raises(InvalidInputError, match=f"'{name}'"):
        BeltDesignSpace(**kwargs)


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"postures": ("lying",)}, "postures"),
    ({"postures": "standing"}, "postures"),
    ({"aggregate": "median"}, "aggregate"),
    ({"subjects": ((30.0, 1.63),)}, "subjects"),
    ({"pressure_limit": -1.0}, "pressure_limit"),
])
def test_objective_rejects_bad_arguments(kwargs: dict, name: str) -> None:
    with pytest.raises(InvalidInputError, match=f"'{name}'"):
        BeltObjective(BeltDesignSpace(), **kwargs)


# ------------------------------------------------------------------------------------------- the fit
def _linear(e: float) -> tuple[float, float]:
    """Support 50 ε N and peak 20 ε kPa: exact roots."""
    return 50.0 * e, 20.0 * e


def test_fit_finds_the_exact_root_of_a_monotone_response() -> None:
    r = fit_prestretch(_linear, target_support=8.0, pressure_limit_kpa=3.3, bracket=(0.02, 0.4), xtol=1e-10)
    assert r.status == "fitted" and r.fitted
    assert r.prestretch == pytest.approx(0.16, abs=1e-9)
    assert r.support_N == pytest.approx(8.0, abs=1e-7) and r.peak_kPa == pytest.approx(3.2, abs=1e-7)


def test_fit_says_when_no_setting_reaches_the_target() -> None:
    r = fit_prestretch(_linear, target_support=30.0, pressure_limit_kpa=3.3, bracket=(0.02, 0.4))
    assert r.status == "unreachable" and np.isnan(r.prestretch) and "No pre-stretch" in r.message
    assert r.support_N == pytest.approx(20.0)
    r = fit_prestretch(_linear, target_support=10.0, pressure_limit_kpa=3.3, bracket=(0.02, 0.4), xtol=1e-10)
    assert r.status == "over_pressure" and r.prestretch == pytest.approx(0.2, abs=1e-9)
    assert r.peak_kPa == pytest.approx(4.0, abs=1e-7) and "p_lim" in r.message


def test_fit_rejects_bad_arguments() -> None:
    with pytest.raises(InvalidInputError, match="'bracket'"):
        fit_prestretch(_linear, target_support=1.0, pressure_limit_kpa=3.3, bracket=(0.3, 0.1))
    with pytest.raises(InvalidInputError, match="'target_support'"):
        fit_prestretch(_linear, target_support=-1.0, pressure_limit_kpa=3.3)


# ------------------------------------------------------------------------------------------- failures
def _broken_solve(*args: object, **kwargs: object) -> object:
    raise RuntimeError("the solver blew up")


def test_failed_solve_is_a_failed_evaluation_not_the_end_of_the_run(tmp_path: Path) -> None:
    space = BeltDesignSpace(levels=None, front_width=None, dip_angle_deg=None)
    obj = BeltObjective(space, solve=_broken_solve)
    res = maximize(obj, space.bounds(), n_initial=2, n_rounds=1, seed=0, journal=tmp_path / "j.jsonl")
    assert [e.status for e in res.history] == ["failed"] * 3
    assert all("the solver blew up" in e.error for e in res.history)
    assert not res.success and np.isnan(res.fun)
    rec = [json.loads(x) for x in (tmp_path / "j.jsonl").read_text().splitlines()]
    assert rec[0]["settings"]["search"]["objective"]["solve"].endswith("_broken_solve")
    assert len(rec) == 4


def test_postures_in_parallel_equal_serial() -> None:
    """The objective's executor runs the posture solves of one design in parallel: same Q and info."""
    import pickle
    from concurrent.futures import ThreadPoolExecutor

    from test_study import fake_solve

    space = BeltDesignSpace(levels=None, front_width=None, dip_angle_deg=None, clearance=None)
    postures = ("standing", "walking", "sitting")
    serial = BeltObjective(space, postures=postures, resolution=0.03, solve=fake_solve, pressure_limit=1e9)
    with ThreadPoolExecutor(max_workers=3) as pool:
        pooled = BeltObjective(space, postures=postures, resolution=0.03, solve=fake_solve, pressure_limit=1e9,
                               executor=pool)
        assert pooled(np.array([0.2])) == serial(np.array([0.2]))
        assert pooled.journal_key == serial.journal_key
        assert pickle.loads(pickle.dumps(pooled)).executor is None
    with pytest.raises(InvalidInputError, match="'executor'"):
        BeltObjective(space, executor=4)  # type: ignore[arg-type]


def test_cli_optimize_rejects_bad_options(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["optimize", "--budget", "24"]) == 2
    assert "--budget" in capsys.readouterr().err
    assert main(["optimize", "--postures", "lying"]) == 2
    assert main(["optimize", "--jobs", "0"]) == 2
    assert main(["optimize", "--batch", "0"]) == 2


# ------------------------------------------------------------------------------------------- real solves
@pytest.mark.slow
def test_objective_on_the_torso_and_the_pressure_limit(torso: PregnantTorso) -> None:
    space = BeltDesignSpace(levels=None, front_width=None, dip_angle_deg=None, clearance=None)
    q, info = BeltObjective(space)(np.array([0.15]))
    assert info["subject0/standing/status"] == "converged"
    assert q == pytest.approx(info["subject0/standing/design_score"])
    with pytest.raises(Infeasible, match="p_lim"):
        BeltObjective(space, pressure_limit=1000.0)(np.array([0.15]))


@pytest.mark.slow
def test_belt_prestretch_fit_reaches_the_target() -> None:
    space = BeltDesignSpace(levels=None, front_width=None, dip_angle_deg=None, clearance=None)
    r = fit_belt_prestretch(space, [0.15], target_support=6.0, pressure_limit_kpa=5.0, xtol=1e-3)
    assert r.status == "fitted" and abs(r.support_N - 6.0) < 0.3
    assert 0.1 < r.prestretch < 0.3
