"""The study on dask.distributed: a LocalCluster of two worker processes gives the serial table."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from test_study import CALLS, fake_solve

from supportfem import PregnantTorso
from supportfem.io import read_records
from supportfem.study import compare_schemes, default_designs

distributed = pytest.importorskip("distributed", reason="dask.distributed (the 'distributed' extra) not installed")


@pytest.fixture(scope="module")
def cluster() -> Iterator[Any]:
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as local:
        yield local


def test_local_cluster_gives_the_serial_table_and_the_client_keeps_the_journal(tmp_path: Path, cluster: Any
                                                                              ) -> None:
    torso = PregnantTorso(30.0, 1.63, 65.0, resolution=0.02)
    designs = {k: v for k, v in default_designs(torso).items() if k in ("uniform", "gradient")}
    postures = ("standing", "sitting")
    serial = compare_schemes(torso, designs, postures, element_size=0.03, executor="serial", solve=fake_solve)
    with distributed.Client(cluster) as client:
        executor = client.get_executor()
        CALLS.clear()
        table = compare_schemes(torso, designs, postures, element_size=0.03, executor=executor,
                                solve=fake_solve, out_dir=tmp_path)
        assert CALLS == []  # every solve ran on the cluster's workers, none here
        workers = client.run(lambda: __import__("os").getpid())
    assert len(workers) == 2
    assert table.rows == serial.rows
    # the journal is written by the client, one record per task; a rerun resumes from it
    assert len(read_records(tmp_path / "results.jsonl")) == 4
    again = compare_schemes(torso, designs, postures, element_size=0.03, executor="serial", solve=fake_solve,
                            out_dir=tmp_path)
    assert CALLS == [] and again.rows == serial.rows


def test_scheduler_option_runs_the_cli_on_the_cluster(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                      capsys: pytest.CaptureFixture[str], cluster: Any) -> None:
    import supportfem.solver.wearing as wearing
    from supportfem.cli import main
    from supportfem.io import ComparisonTable

    monkeypatch.setattr(wearing, "solve_wearing", fake_solve)  # sent to the workers by reference
    argv = ["compare", "--resolution", "0.02", "--element-size", "0.03", "--postures", "standing", "--no-plots"]
    assert main([*argv, "--jobs", "1", "--out", str(tmp_path / "serial")]) == 0
    CALLS.clear()
    assert main([*argv, "--scheduler", cluster.scheduler_address, "--out", str(tmp_path / "dask")]) == 0
    assert CALLS == []
    capsys.readouterr()
    assert ComparisonTable.load(tmp_path / "dask" / "comparison.csv").rows == \
        ComparisonTable.load(tmp_path / "serial" / "comparison.csv").rows
    assert main([*argv, "--scheduler", cluster.scheduler_address, "--jobs", "2", "--out", str(tmp_path)]) == 2
    assert "--scheduler" in capsys.readouterr().err


def test_a_bad_scheduler_address_is_an_input_error() -> None:
    from supportfem import InvalidInputError
    from supportfem.study import dask_executor

    with pytest.raises(InvalidInputError, match="'scheduler' parameter"):
        dask_executor("tcp://127.0.0.1:1", timeout=1.0)
