"""Crash safety of a study: SIGKILL a running ``compare_schemes`` and resume it.

A study runs in a subprocess with a fake solver that pauses, so that it can be killed with some
tasks done and others running. The rerun must give every task exactly once, lose none, and equal
an uninterrupted run; the process pool's workers must end with their killed parent.
"""

from __future__ import annotations

import collections
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import pytest
from test_study import slow_fake_solve

from supportfem import PregnantTorso, WearingResult
from supportfem.io import read_records
from supportfem.study import compare_schemes, default_designs

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX signals")

POSTURES = ("standing", "walking")
TESTS = Path(__file__).parent


def study(out: Path, executor: Any, **kw: Any) -> Any:
    torso = PregnantTorso(30.0, 1.63, 65.0, resolution=0.02)
    return compare_schemes(torso, default_designs(torso), POSTURES, element_size=0.03, executor=executor,
                           out_dir=out, solve=slow_fake_solve, zones=False, **kw)


SCRIPT = """
import sys
sys.path.insert(0, {tests!r})
from pathlib import Path
from test_study_crash import study
study(Path({out!r}), {executor!r}, save_states=("npz",))
"""


def start(out: Path, executor: str | None, sleep: float, pids: Path, walk_sleep: float | None = None
          ) -> subprocess.Popen[bytes]:
    env = {**os.environ, "SUPPORTFEM_TEST_SLEEP": str(sleep), "SUPPORTFEM_TEST_PIDS": str(pids),
           "SUPPORTFEM_TEST_WALK_SLEEP": str(sleep if walk_sleep is None else walk_sleep)}
    code = textwrap.dedent(SCRIPT.format(tests=str(TESTS), out=str(out), executor=executor))
    return subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)


def wait_for_records(proc: subprocess.Popen[bytes], log: Path, n: int, limit: float = 90.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        if log.exists() and len(read_records(log)) >= n:
            return
        if proc.poll() is not None:
            raise AssertionError(f"the study ended before {n} tasks: {proc.stderr.read().decode()[-2000:]}"
                                 if proc.stderr else "the study ended early")
        time.sleep(0.05)
    proc.kill()
    raise AssertionError(f"fewer than {n} tasks journaled after {limit} s")


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, dead but not yet reaped, counts as ended)."""
    stat = Path(f"/proc/{pid}/stat")
    if stat.parent.parent.exists() and Path("/proc/self").exists():
        try:
            return stat.read_text().rsplit(")", 1)[1].split()[0] != "Z"
        except (FileNotFoundError, ProcessLookupError):
            return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def cut_last_record(log: Path) -> str:
    """Replace the journal's last complete record by its first half (a write cut by a kill); returns its key."""
    lines = log.read_text(encoding="utf-8").splitlines()
    last = lines[-1]
    log.write_text("\n".join(lines[:-1]) + "\n" + last[: len(last) // 2], encoding="utf-8")
    return str(read_records_line(last)["key"])


def read_records_line(line: str) -> dict[str, Any]:
    import json

    rec = json.loads(line)
    assert isinstance(rec, dict)
    return rec


def check_resumed(out: Path, reference: Any, killed_with: int) -> None:
    log = out / "results.jsonl"
    table = study(out, "serial")
    keys = [r["key"] for r in read_records(log)]
    counts = collections.Counter(keys)
    expected = {f"torso|{p}|{s}" for s in ("uniform", "front_enhanced", "three_zone", "gradient") for p in POSTURES}
    assert set(counts) == expected  # none lost
    assert max(counts.values()) == 1  # none duplicated
    assert killed_with < len(expected)
    assert table.rows == reference.rows  # equal to the uninterrupted run
    for rec in read_records(log):
        for f in rec.get("files", []):
            WearingResult.load(f)  # every state file listed is complete


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Any:
    return study(tmp_path_factory.mktemp("reference"), "serial")


def test_serial_study_killed_and_resumed(tmp_path: Path, reference: Any) -> None:
    out, pids = tmp_path / "run", tmp_path / "pids"
    pids.mkdir()
    proc = start(out, "serial", 0.3, pids)
    wait_for_records(proc, out / "results.jsonl", 3)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    done = len(read_records(out / "results.jsonl"))
    assert done >= 3  # the serial path journals each task as it finishes
    cut = cut_last_record(out / "results.jsonl")
    assert cut not in {r["key"] for r in read_records(out / "results.jsonl")}  # the cut line is not read
    check_resumed(out, reference, done)


def test_pool_workers_end_with_their_killed_parent(tmp_path: Path, reference: Any) -> None:
    out, pids = tmp_path / "run", tmp_path / "pids"
    pids.mkdir()
    # walking tasks pause 60 s: a worker left running would still be busy when the wait below ends
    proc = start(out, None, 0.2, pids, walk_sleep=60.0)
    wait_for_records(proc, out / "results.jsonl", 2)
    workers = [int(p.name) for p in pids.iterdir() if int(p.name) != proc.pid]
    assert workers and any(alive(w) for w in workers)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    t0 = time.monotonic()
    while any(alive(w) for w in workers) and time.monotonic() - t0 < 20.0:
        time.sleep(0.05)
    left = [w for w in workers if alive(w)]
    print(f"{len(workers)} worker(s) gone {time.monotonic() - t0:.2f} s after the parent's SIGKILL")
    for w in left:  # do not leave them running if the test fails
        os.kill(w, signal.SIGKILL)
    assert left == []
    check_resumed(out, reference, len(read_records(out / "results.jsonl")))
