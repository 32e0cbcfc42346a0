"""``benchmarks/bench_compare.py``'s baseline file: written and read back, refused when malformed,
and the changes against it computed from the stored means (no timings are asserted)."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_compare", ROOT / "benchmarks" / "bench_compare.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_compare"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def _run(bench: ModuleType, force: float, seconds: float = 2.0) -> object:
    metrics = {m: float(k + 1) for k, m in enumerate(bench.METRICS)}
    solves = [
        bench.Solve("torso|standing|uniform", "uniform", "standing", "converged", 12, seconds,
                    {**metrics, "support_force_N": force}),
        bench.Solve("torso|sitting|uniform", "uniform", "sitting", "failed", None, 1.0,
                    dict.fromkeys(bench.METRICS, math.nan)),
    ]
    means = {"uniform": {**metrics, "support_force_N": force}}
    return bench.Run(settings={"quick": True, "element_size": 0.025}, solves=solves, means=means,
                     asymmetry={"torso|standing|uniform": {"positions_m": 1e-10, "pressure": math.nan}},
                     total_seconds=seconds + 1.0, machine={"cpus": 2}, commit="abc", version="0.2", measured="now")


def test_baseline_round_trip(bench: ModuleType, tmp_path: Path) -> None:
    run = _run(bench, 4.0)
    path = tmp_path / "base.json"
    path.write_text(json.dumps(bench.run_to_json(run)), encoding="utf-8")
    back = bench.read_baseline(path)
    assert back.settings == run.settings and back.commit == "abc" and back.machine == {"cpus": 2}
    assert [s.key for s in back.solves] == [s.key for s in run.solves]
    first, failed = back.solves
    assert first.iterations == 12 and first.seconds == 2.0 and first.metrics == run.solves[0].metrics
    assert failed.iterations is None and all(math.isnan(v) for v in failed.metrics.values())  # NaN as null
    assert back.means == run.means
    assert back.asymmetry["torso|standing|uniform"]["positions_m"] == 1e-10
    assert math.isnan(back.asymmetry["torso|standing|uniform"]["pressure"])
    assert back.median_iterations() == 12.0


def test_changes_against_the_baseline(bench: ModuleType) -> None:
    base, run = _run(bench, 4.0), _run(bench, 4.2, seconds=1.0)
    changes = bench.metric_changes(run, base)
    assert changes["uniform"]["support_force_N"] == pytest.approx(0.05, rel=1e-12)
    assert changes["uniform"]["dispersion"] == 0.0
    text = bench.report(run, base)
    assert "does not hold" in text  # 5 % > the 1 % goal
    assert "not identical" in text
    assert "identical to the last digit" in bench.report(base, base)


@pytest.mark.parametrize(("edit", "match"), [
    (lambda d: d.update(format="other/1"), "format"),
    (lambda d: d.pop("solves"), "missing 'solves'"),
    (lambda d: d.update(solves=[]), "no solves"),
    (lambda d: d["solves"][0].pop("metrics"), r"solves\[0\]: missing 'metrics'"),
    (lambda d: d["solves"][0].update(seconds="fast"), r"solves\[0\]: 'seconds'"),
    (lambda d: d.update(means=[1, 2]), "'means'"),
])
def test_malformed_baseline_is_refused(bench: ModuleType, tmp_path: Path, edit: object, match: str) -> None:
    data = bench.run_to_json(_run(bench, 4.0))
    edit(data)  # type: ignore[operator]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(bench.BaselineError, match=match):
        bench.read_baseline(path)


def test_unreadable_baseline_is_refused(bench: ModuleType, tmp_path: Path) -> None:
    with pytest.raises(bench.BaselineError, match="cannot read"):
        bench.read_baseline(tmp_path / "missing.json")
    (tmp_path / "text.json").write_text("not json", encoding="utf-8")
    with pytest.raises(bench.BaselineError, match="not JSON"):
        bench.read_baseline(tmp_path / "text.json")


def test_committed_baselines_parse(bench: ModuleType) -> None:
    """Every stored baseline reads back: 16 solves of the four schemes in four postures, five metrics each."""
    paths = sorted((ROOT / "benchmarks").glob("baseline_compare_*.json"))
    assert paths
    for path in paths:
        run = bench.read_baseline(path)
        assert len(run.solves) == 16 and len({s.key for s in run.solves}) == 16
        assert {s.scheme for s in run.solves} == set(run.means) and len(run.means) == 4
        assert all(set(s.metrics) == set(bench.METRICS) for s in run.solves)
        assert run.commit and run.machine.get("cpus")


def test_regularisation_rebuilds_only_the_tension_field_parameters(bench: ModuleType) -> None:
    import numpy as np

    import supportfem as sf
    from supportfem.study.compare import default_designs

    designs = default_designs(sf.PregnantTorso(30.0, 1.63, 65.0, resolution=0.02))
    out = bench.with_regularisation(designs, residual_stiffness=1e-2)
    assert out.keys() == designs.keys()
    c = np.array([[1.21, 0.35, 0.0], [1.1, 1.05, 0.02], [0.9, 0.95, 0.0]])  # wrinkled, taut, slack
    for name, design in designs.items():
        old, new = design.fabric.law, out[name].fabric.law
        assert (new.residual_stiffness, new.wrinkle_smoothing) == (1e-2, old.wrinkle_smoothing)
        assert out[name].fabric.name == design.fabric.name and out[name].pattern is design.pattern
        w_old, w_new = old.energy_derivatives(c)[0], new.energy_derivatives(c)[0]
        assert w_new[1] == w_old[1]  # a taut state: the same energy
        assert w_new[0] > w_old[0]  # a wrinkled one keeps more of its compression energy
    same = bench.with_regularisation(designs)
    assert all(same[n].fabric.law.residual_stiffness == designs[n].fabric.law.residual_stiffness for n in designs)
