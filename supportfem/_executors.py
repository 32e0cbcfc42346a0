"""Executors and the picklable tasks of a study (used by :mod:`supportfem.study`).

A :class:`StudyTask` carries everything one solve needs (the design, a body recipe, the solve
function and options); :func:`run_task` solves it in whatever process the executor chose and
returns a JSON-able record, never raising for a failed solve. Torsos are rebuilt from their
recipe in each worker and cached there (one at a time), so tasks stay small to pickle.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._validation import check_choice, fail
from .design import BeltDesign
from .geometry.bodies import Body
from .geometry.posture import PostureState
from .geometry.torso import PregnantTorso
from .metrics.comfort import DEFAULT, ComfortParameters
from .metrics.support import support_target_mask

__all__ = ["SerialExecutor", "StudyTask", "make_runner", "run_task", "support_target_mask"]

SolveFunction = Callable[..., Any]

# ---------------------------------------------------------------------------------------------- executors
class SerialExecutor(Executor):
    """An executor that runs each task at once in the calling process (for tests and debugging)."""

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
        """File-name stem of this task's state files."""
        raw = f"{self.subject}_{self.posture}_{self.scheme}"
        return "".join(c if c.isalnum() or c in "-_." else "-" for c in raw)


def _metrics(task: StudyTask, result: Any, body: Body, x0: Any) -> dict[str, float]:
    from .design import manufacturing_complexity
    from .metrics import frame_metrics, zone_metrics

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
    if kw.get("initial_positions") is not None:
        return np.asarray(kw["initial_positions"], dtype=float)
    if "element_size" not in kw or kw.get("initial_state") is not None:
        return None
    from .solver.placement import place_on_body

    return place_on_body(task.design.mesh(float(kw["element_size"])), worn, height=float(kw["height"]))


def run_task(task: StudyTask) -> dict[str, Any]:
    """Solve one task and return its record (never raises for a failed solve).

    Returns
    -------
    dict
        ``key``, ``subject``, ``posture``, ``scheme``, ``status`` (the result's status or
        ``"failed"``), ``error`` (``"ExceptionType: message"`` or ``""``), ``metrics``
        ({name: value}, empty when failed), ``seconds`` (wall time) and ``files`` (written paths).
    """
    t0 = time.perf_counter()
    rec: dict[str, Any] = {"key": task.key, "subject": task.subject, "posture": task.posture,
                           "scheme": task.scheme, "status": "failed", "error": "", "metrics": {}, "files": []}
    try:
        body = task.body.build()
        if task.posture_state is not None:
            posed = getattr(body, "posed", None)
            if posed is None:
                raise fail("postures", "None for a body that cannot be posed", task.posture)
            worn = posed(task.posture_state)
        else:
            worn = body
        kw = dict(task.solve_options)
        kw.update(task.design.wear_kwargs(worn))
        result = task.solve(task.design.pattern, task.design.fabric, worn, **kw)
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
                result.to_meshio().write(str(stem.with_suffix(".vtu")))
                rec["files"].append(str(stem.with_suffix(".vtu")))
    except Exception as exc:
        rec["status"] = "failed"
        rec["metrics"] = {}
        rec["error"] = f"{type(exc).__name__}: {exc}"
    rec["seconds"] = time.perf_counter() - t0
    return rec



@dataclass
class _Runner:
    executor: Executor
    own: bool = False
    futures: dict[Future[Any], StudyTask] = field(default_factory=dict)


def make_runner(executor: Any, n_tasks: int) -> _Runner:
    if executor is None:
        workers = max(1, min(n_tasks, os.cpu_count() or 1))
        return _Runner(ProcessPoolExecutor(max_workers=workers), own=True)
    if isinstance(executor, str):
        check_choice(executor, "executor", ("serial",))
        return _Runner(SerialExecutor(), own=True)
    if not callable(getattr(executor, "submit", None)):
        raise fail("executor", "None, 'serial' or an object with submit() (a concurrent.futures.Executor)",
                   type(executor).__name__)
    return _Runner(executor)


