"""Executors and the picklable tasks of a study (used by :mod:`supportfem.study`).

A :class:`StudyTask` carries everything one solve needs (the design, a body recipe, the solve
function and options); :func:`run_task` solves it in whatever process the executor chose and
returns a JSON-able record, never raising for a failed solve. Torsos are rebuilt from their
recipe in each worker and cached there (one at a time), so tasks stay small to pickle.

:func:`process_pool` is the local pool of a study: its workers end when the process that
started them dies (``prctl(PR_SET_PDEATHSIG)`` on Linux, and on every platform a thread that
watches the parent process id), so a killed study leaves no solver running on.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._validation import check_choice, fail
from ..bodies.analytic import Body
from ..bodies.posture import PostureState
from ..bodies.torso import PregnantTorso
from ..design.belt_design import BeltDesign
from ..io.tables import write_vtu
from ..metrics.comfort import DEFAULT, ComfortParameters
from ..metrics.support import support_target_mask

__all__ = ["SerialExecutor", "StudyTask", "dask_executor", "make_runner", "process_pool", "run_task",
       ]

SolveFunction = Callable[..., Any]

# ---------------------------------------------------------------------------------------------- executors
class SerialExecutor(Executor):
    """An executor that runs each task at once in the calling process (for tests and debugging).

    :func:`~supportfem.study.compare_schemes` does not submit to it: given this executor (or
    ``"serial"``) it runs the tasks one after the other itself and journals each as it finishes.
    """

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        fut: Future[Any] = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:
            fut.set_exception(exc)
        return fut


# ---------------------------------------------------------------------------------------------- tasks
@dataclass(frozen=True)
class _BodySpec:
    """How a worker gets the body: a torso recipe (rebuilt and cached per process) or the body itself."""

    label: str
    torso: tuple[float, float, float, float] | None = None  # week, height, mass, resolution
    body: Body | None = None

    def build(self) -> Body:
        if self.torso is None:
            assert self.body is not None
            return self.body
        cached = _TORSO_CACHE.get(self.torso)
        if cached is None:
            w, h, m, res = self.torso
            cached = PregnantTorso(w, h, m, resolution=res, name=self.label)
            _TORSO_CACHE.clear()  # one torso per worker at a time is enough (tasks come grouped)
            _TORSO_CACHE[self.torso] = cached
        return cached


_TORSO_CACHE: dict[tuple[float, float, float, float], PregnantTorso] = {}


@dataclass(frozen=True)
class StudyTask:
    """One independent solve of a study (picklable: sent to the executor's workers).

    Attributes
    ----------
    subject, posture, scheme
        Labels of the task (the table's first three columns).
    posture_state
        The posture (name or :class:`PostureState`); ``None`` = the body as given.
    design
        The belt design.
    body
        The body recipe.
    solve_options
        Keyword arguments for the solve function (``element_size``, ``friction``, ...).
    solve
        The solve function, ``solve(pattern, fabric, body, **kwargs) -> WearingResult``.
    out_dir, save_states
        Where to write ``"npz"`` and/or ``"vtu"`` files of the solved state (``None``: nowhere).
    params
        Comfort parameters of the metrics.
    zones
        Also report the per-zone metrics (``"<zone>/<metric>"`` rows).
    """

    subject: str
    posture: str
    scheme: str
    posture_state: str | PostureState | None
    design: BeltDesign
    body: _BodySpec
    solve_options: dict[str, Any]
    solve: SolveFunction
    out_dir: str | None = None
    save_states: tuple[str, ...] = ()
    params: ComfortParameters = DEFAULT
    zones: bool = True

    @property
    def key(self) -> str:
        """``"subject|posture|scheme"``: the identity of the task in the resume log."""
        return f"{self.subject}|{self.posture}|{self.scheme}"

    @property
    def file_stem(self) -> str:
        """File-name stem of this task's state files (:func:`state_file_stem`)."""
        return state_file_stem(self.subject, self.posture, self.scheme)


def state_file_stem(subject: str, posture: str, scheme: str) -> str:
    """``"<subject>_<posture>_<scheme>"`` with every character but letters, digits, ``-``, ``_`` and
    ``.`` replaced by ``-``: the stem of a study task's state files (``.npz``, ``.vtu``)."""
    raw = f"{subject}_{posture}_{scheme}"
    return "".join(c if c.isalnum() or c in "-_." else "-" for c in raw)


def _metrics(task: StudyTask, result: Any, body: Body, x0: Any) -> dict[str, float]:
    from ..design.limits import manufacturing_complexity
    from ..metrics import frame_metrics, zone_metrics

    mask = support_target_mask(body, result.body_points)
    load = getattr(body, "abdominal_load", None)
    if load is None and task.body.torso is not None:
        load = task.body.build().abdominal_load  # type: ignore[attr-defined]
    disp = None if x0 is None else np.asarray(result.positions) - np.asarray(x0)
    complexity = manufacturing_complexity(task.design)
    out = frame_metrics(result, support_mask=mask, body_load=load, displacement_belt=disp,
                        complexity=complexity, params=task.params)
    out["manufacturing_complexity"] = complexity
    out["iterations"] = float(result.iterations)
    if task.zones:
        for zone, values in zone_metrics(result, support_mask=mask, displacement_belt=disp).items():
            out.update({f"{zone}/{k}": v for k, v in values.items()})
    return {k: float(v) for k, v in out.items()}


def _initial_positions(task: StudyTask, worn: Body, kw: Mapping[str, Any]) -> Any:
    """(n, 3) positions the solve started from (the automatic placement unless given) [m]."""
    start = kw.get("start")
    if kw.get("initial_positions") is not None or (start is not None and not hasattr(start, "positions")):
        return np.asarray(kw["initial_positions"] if start is None else start, dtype=float)
    if "element_size" not in kw or kw.get("initial_state") is not None or start is not None:
        return None
    from ..solver.placement import place_on_body

    return place_on_body(task.design.mesh(float(kw["element_size"])), worn, height=float(kw["height"]))


def diagnostics(outcome: Any) -> dict[str, Any]:
    """How a solve ended, for the convergence report: from a result or a raised exception.

    Keys: ``last_residual_N`` (the last Newton residual norm [N], ``None`` if unknown),
    ``iterations`` (Newton iterations: all of a result, those of the failed load step of a
    :class:`~supportfem.errors.ConvergenceError`), ``load_step`` (0-based index of the load step
    the solve failed or ended in — for a result the number of load steps it completed, so for a
    ``"sliding"`` result the step in which the belt slid) and, for a result, ``final_residual``
    and ``final_step`` of its ``info``; for an error, its ``remedy``.
    """
    from ..errors import ConvergenceError

    def last(history: Any) -> float | None:
        values = list(history or [])
        return float(values[-1]) if values else None

    if isinstance(outcome, BaseException):
        if isinstance(outcome, ConvergenceError):
            return {"last_residual_N": last(outcome.residual_history), "load_step": outcome.load_step,
                    "iterations": len(outcome.residual_history), "remedy": outcome.remedy}
        return {"last_residual_N": None, "load_step": None, "iterations": None}
    info = getattr(outcome, "info", None)
    final = getattr(info, "final_residual", None)
    return {"last_residual_N": last(getattr(outcome, "residual_history", None)),
            "load_step": int(getattr(outcome, "load_steps", 0)),
            "iterations": int(getattr(outcome, "iterations", 0)),
            "final_residual": None if final is None else float(final),
            "final_step": getattr(info, "final_step", None)}


def run_task(task: StudyTask) -> dict[str, Any]:
    """Solve one task and return its record (never raises for a failed solve).

    Returns
    -------
    dict
        ``key``, ``subject``, ``posture``, ``scheme``, ``status`` (the result's status or
        ``"failed"``), ``error`` (``"ExceptionType: message"`` or ``""``), ``metrics``
        ({name: value}, empty when failed), ``diagnostics`` (:func:`diagnostics`), ``seconds``
        (wall time) and ``files`` (written paths).
    """
    t0 = time.perf_counter()
    rec: dict[str, Any] = {"key": task.key, "subject": task.subject, "posture": task.posture,
                           "scheme": task.scheme, "status": "failed", "error": "", "metrics": {},
                           "diagnostics": {}, "files": []}
    try:
        body = task.body.build()
        if task.posture_state is not None:
            posed = getattr(body, "posed", None)
            if posed is None:
                raise fail("postures", "None for a body that cannot be posed", task.posture)
            worn = posed(task.posture_state)
        else:
            worn = body
        # the design says how it is worn; the caller's solve options (e.g. another contact law) win
        physics = task.design.physics(worn)
        kw = {"height": physics.height, "elastic_field": physics.elastic_field, "contact": physics.contact,
              **task.solve_options}
        result = task.solve(task.design.pattern, task.design.fabric, worn, **kw)
        rec["diagnostics"] = diagnostics(result)
        x0 = result.donned_positions if result.donned_positions is not None else _initial_positions(task, worn, kw)
        if x0 is not None and np.shape(x0) != np.shape(result.positions):
            x0 = None
        rec["metrics"] = _metrics(task, result, worn, x0)
        rec["status"] = str(result.status)
        if task.out_dir is not None:
            stem = Path(task.out_dir) / task.file_stem
            if "npz" in task.save_states:
                rec["files"].append(str(result.save(stem.with_suffix(".npz"))))
            if "vtu" in task.save_states:
                rec["files"].append(str(write_vtu(result.to_meshio(), stem.with_suffix(".vtu"))))
    except Exception as exc:
        rec["status"] = "failed"
        rec["metrics"] = {}
        rec["error"] = f"{type(exc).__name__}: {exc}"
        rec["diagnostics"] = diagnostics(exc)
    rec["seconds"] = time.perf_counter() - t0
    return rec



# ---------------------------------------------------------------------------------------------- local pool
_PR_SET_PDEATHSIG = 1
_WATCH_PERIOD = 0.25  # [s] how often a worker looks whether its parent is still there


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(_WATCH_PERIOD)
    os._exit(1)  # the process that started this worker is gone: nobody will read the result


def _die_with_parent(parent: int) -> None:
    """Worker initializer: end this process when its parent process ``parent`` (the pid the pool was made in) ends."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the watcher thread does it
            pass
    if os.getppid() != parent:  # the parent died before this worker got here
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), name="supportfem-parent-watch", daemon=True).start()


def process_pool(max_workers: int) -> ProcessPoolExecutor:
    """A local :class:`ProcessPoolExecutor` whose workers end with the process that made it."""
    return ProcessPoolExecutor(max_workers=max_workers, initializer=_die_with_parent, initargs=(os.getpid(),))


def dask_executor(address: str, *, timeout: float = 30.0) -> tuple[Executor, Callable[[], None]]:
    """A :class:`concurrent.futures.Executor` on the dask.distributed scheduler at ``address``.

    Returns ``(executor, close)``: ``client.get_executor()`` of a new ``distributed.Client`` and
    the client's ``close``. The study, and so its journal, stays in this process; the workers
    need supportfem installed. Needs the ``distributed`` extra.

    Raises
    ------
    MissingDependencyError
        dask.distributed is not installed.
    InvalidInputError
        No scheduler answers at ``address`` within ``timeout`` seconds.
    """
    from ..errors import MissingDependencyError

    if not isinstance(address, str) or not address:
        raise fail("scheduler", "the address of a dask scheduler (e.g. 'tcp://10.0.0.5:8786')", address)
    try:
        import distributed
    except ImportError as exc:
        raise MissingDependencyError(
            "Running on a cluster needs dask.distributed: pip install 'supportfem[distributed]'.") from exc
    client_type: Any = distributed.Client
    try:
        client: Any = client_type(address, timeout=timeout)
    except (OSError, ValueError, TypeError) as exc:
        raise fail("scheduler", "the address of a running dask scheduler",
                   f"{address!r} ({type(exc).__name__}: {exc})") from exc
    executor: Executor = client.get_executor()
    close: Callable[[], None] = client.close
    return executor, close


@dataclass
class _Runner:
    executor: Executor
    own: bool = False
    futures: dict[Future[Any], StudyTask] = field(default_factory=dict)

    @property
    def serial(self) -> bool:
        """Run the tasks in this process, one after the other."""
        return isinstance(self.executor, SerialExecutor)


def make_runner(executor: Any, n_tasks: int) -> _Runner:
    if executor is None:
        workers = max(1, min(n_tasks, os.cpu_count() or 1))
        return _Runner(process_pool(workers), own=True)
    if isinstance(executor, str):
        check_choice(executor, "executor", ("serial",))
        return _Runner(SerialExecutor(), own=True)
    if not callable(getattr(executor, "submit", None)):
        raise fail("executor", "None, 'serial' or an object with submit() (a concurrent.futures.Executor)",
                   type(executor).__name__)
    return _Runner(executor)


def close_executor(executor: Any, closer: Any, *, interrupted: bool) -> None:
    """Close the executor of a run. Interrupted (Ctrl-C, an error), a local process pool drops its
    queued solves and is not waited for: what finished is in the journal, a rerun resumes."""
    from concurrent.futures import ProcessPoolExecutor

    if interrupted and isinstance(executor, ProcessPoolExecutor):
        executor.shutdown(wait=False, cancel_futures=True)
    elif closer is not None:
        closer()
