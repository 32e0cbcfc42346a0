"""The main job: wear competing belt designs on bodies in postures and compare them.

:func:`compare_schemes` builds one task per subject × posture × scheme, runs the independent
solves through a :class:`concurrent.futures.Executor` (default: a local process pool), turns each
solved state into the metrics of :func:`supportfem.metrics.frame_metrics` and
:func:`supportfem.metrics.zone_metrics`, and returns a tidy
:class:`~supportfem.io.ComparisonTable`. A failed solve becomes a row with its error and its
diagnostics; with ``out_dir`` every finished task is appended to the journal
``out_dir/results.jsonl`` (:class:`~supportfem.journal.Journal`) as soon as it is done, and a
rerun with ``resume=True`` only computes the tasks missing from it. The journal is keyed by
everything that determines a result (the bodies, designs, postures, element size, friction,
comfort parameters, solve function and options, package version): a rerun with other settings
is refused with :class:`~supportfem.errors.JournalMismatchError` naming what differs, so a
journal never mixes two studies. :func:`compare_population` runs the study over a sampled
population of subjects.

Metric conventions of the study (per task):

* ``Ω_s`` (support target) = belt nodes whose nearest body vertex is in the body's
  ``support_target`` region (every node for a body without that region);
* ``W_b`` = the torso's ``abdominal_load`` (``ComfortParameters.abdominal_load`` for other bodies);
* the belt displacement since donning is ``positions − donned_positions`` (the settled state
  when the wearer lets go, :attr:`WearingResult.donned_positions`; the placement the solver
  starts from, :func:`supportfem.solver.placement.place_on_body`, for results without it), the body surface moves
  by the tissue indentation only (a static body), so the coordination error is the belt–skin
  relative displacement;
* ``R`` for the design score = :func:`supportfem.design.manufacturing_complexity`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._validation import check_choice, check_positive, check_real, fail
from ..bodies.analytic import Body
from ..bodies.population import SubjectParameters
from ..bodies.posture import PostureState
from ..bodies.torso import PregnantTorso
from ..design.belt_design import BeltDesign
from ..design.pattern import BeltPattern
from ..design.placement import Placement
from ..design.schemes import reference_schemes
from ..io.tables import ComparisonTable, records_to_rows
from ..journal import Journal
from ..materials.fabric import Fabric
from ..metrics.comfort import DEFAULT, ComfortParameters
from ..metrics.support import support_target_mask
from .executors import (
    SerialExecutor,
    StudyTask,
    _BodySpec,
    dask_executor,
    diagnostics,
    make_runner,
    process_pool,
    run_task,
    state_file_stem,
)
from .settings import TORSO_FIELDS, open_study_journal, study_settings

__all__ = [
    "DEFAULT_POSTURES",
    "SerialExecutor",
    "StudyTask",
    "compare_population",
    "compare_schemes",
    "dask_executor",
    "default_designs",
    "process_pool",
    "run_task",
    "state_file_stem",
    "support_target_mask",
]

DEFAULT_POSTURES: tuple[str, ...] = ("standing", "walking", "turning", "sitting")
"""The four static postures of the published comparison (walking = the stance phase)."""

ProgressCallback = Callable[[str, dict[str, Any]], None]
SolveFunction = Callable[..., Any]
_LOG = "results.jsonl"


# ---------------------------------------------------------------------------------------------- designs
def default_designs(
    torso: Body, *, fabric: Fabric | str = "power_net", prestretch: float = 0.15,
    pattern: BeltPattern | None = None, placement: Placement | None = None,
) -> dict[str, BeltDesign]:
    """The four reference schemes sized for ``torso``.

    The pattern (default :class:`BeltPattern` proportions) is cut to
    :meth:`BeltPattern.for_body` of the girth at the belt line (the height of the pattern's
    ``v = 0`` line given by ``placement``), so the closure sets ``prestretch`` there. ``fabric``
    is a :class:`Fabric` or a name of :data:`supportfem.FABRICS`. Needs a body with ``landmarks``
    and ``girth_at(z)`` (a :class:`PregnantTorso`).
    """
    from ..materials.library import library_fabric

    fab = library_fabric(fabric) if isinstance(fabric, str) else fabric
    e = check_real(prestretch, "prestretch", low=0.0, high=1.0)
    if not callable(getattr(torso, "girth_at", None)):
        raise fail("torso", "a PregnantTorso (with landmarks and girth_at)", type(torso).__name__)
    place = placement or Placement()
    base = pattern or BeltPattern()
    z = place.belt_height(torso, base)
    fields_ = {k: getattr(base, k) for k in base.__dataclass_fields__ if k != "length"}
    sized = BeltPattern.for_body(float(torso.girth_at(z)), prestretch=e, **fields_)  # type: ignore[attr-defined]
    return reference_schemes(fab, sized, e, placement=place)


# ---------------------------------------------------------------------------------------------- inputs
def _subjects(body_or_population: Any, resolution: float) -> list[_BodySpec]:
    items = body_or_population if isinstance(body_or_population, (list, tuple)) else [body_or_population]
    if not items:
        raise fail("body_or_population", "a body, a SubjectParameters or a non-empty sequence of them", items)
    specs: list[_BodySpec] = []
    for k, item in enumerate(items):
        if isinstance(item, SubjectParameters):
            specs.append(_BodySpec(f"subject{item.index}",
                                   (item.gestational_week, item.height, item.mass, resolution)))
        elif isinstance(item, PregnantTorso):
            label = "torso" if len(items) == 1 else f"subject{k}"
            specs.append(_BodySpec(label, (item.gestational_week, item.height, item.mass, item.resolution)))
        elif isinstance(item, Body):
            specs.append(_BodySpec(getattr(item, "name", None) or f"body{k}", None, item))
        else:
            raise fail("body_or_population", "a Body, a SubjectParameters or a sequence of them", type(item).__name__)
    labels = [s.label for s in specs]
    if len(set(labels)) != len(labels):
        specs = [_BodySpec(f"{s.label}#{k}", s.torso, s.body) for k, s in enumerate(specs)]
    return specs


def _postures(postures: Any) -> list[tuple[str, str | PostureState | None]]:
    if postures is None:
        return [("as given", None)]
    if isinstance(postures, Mapping):
        items = list(postures.items())
    elif isinstance(postures, (str, PostureState)):
        items = [(postures if isinstance(postures, str) else "posture0", postures)]
    else:
        items = [(p if isinstance(p, str) else f"posture{k}", p) for k, p in enumerate(postures)]
    if not items:
        raise fail("postures", "at least one posture", postures)
    for label, p in items:
        if not isinstance(p, (str, PostureState)):
            raise fail("postures", "posture names or PostureState objects", type(p).__name__)
        if not isinstance(label, str):
            raise fail("postures", "string labels", label)
    return [(str(label), p) for label, p in items]


def _designs(designs: Any, body: Body) -> dict[str, BeltDesign]:
    if designs is None:
        return default_designs(body)
    if callable(designs) and not isinstance(designs, Mapping):
        designs = designs(body)
    if isinstance(designs, BeltDesign):
        designs = [designs]
    out = dict(designs) if isinstance(designs, Mapping) else {d.name: d for d in designs}
    if not out or not all(isinstance(d, BeltDesign) for d in out.values()):
        raise fail("designs", "a mapping name -> BeltDesign, a sequence of BeltDesign or a callable(body)", designs)
    return {str(k): v for k, v in out.items()}


# ---------------------------------------------------------------------------------------------- the study
def compare_schemes(
    body_or_population: Any,
    designs: Any = None,
    postures: Any = DEFAULT_POSTURES,
    *,
    element_size: float = 0.015,
    friction: float | None = None,
    executor: Executor | str | None = None,
    out_dir: str | Path | None = None,
    resume: bool = True,
    retry_failed: bool = False,
    save_states: Sequence[str] = (),
    progress: ProgressCallback | None = None,
    params: ComfortParameters = DEFAULT,
    zones: bool = True,
    torso_resolution: float = 0.005,
    solve: SolveFunction | None = None,
    solve_options: Mapping[str, Any] | None = None,
) -> ComparisonTable:
    """Wear every design on every subject in every posture and tabulate the metrics.

    Parameters
    ----------
    body_or_population
        A body (a :class:`PregnantTorso` or any :class:`Body`), a :class:`SubjectParameters`, or a
        sequence of them (e.g. :func:`~supportfem.bodies.sample_population`).
    designs
        ``{name: BeltDesign}``, a sequence of designs (named by ``.name``), a callable
        ``designs(body) -> {name: BeltDesign}`` (called per subject), or ``None``: the four reference
        schemes sized per subject (:func:`default_designs`).
    postures
        Posture names / :class:`PostureState` objects, a mapping ``label -> posture``, or ``None``
        (the body as given; required for bodies without ``posed``). Default :data:`DEFAULT_POSTURES`.
    element_size
        Belt element size [m]. The default 1.5 cm (with ``torso_resolution`` 5 mm) is the coarsest
        setting whose metrics lie within 2.5 % of those at 1.25 cm / 2.5 mm on the 30-week torso
        (``docs/comparison.md``, "Mesh convergence").
    friction
        Belt–skin Coulomb coefficient (default: the fabric's).
    executor
        Where the solves run: ``None`` = a local process pool (:func:`process_pool`: its workers
        end with this process) with one worker per core (at most one per task), ``"serial"`` (or
        a :class:`SerialExecutor`) = in this process, one task after the other, or any object with
        ``submit(fn, *args)`` returning a :class:`concurrent.futures.Future` (a thread/process pool,
        a dask ``Client.get_executor()``, ...). A caller's executor is not shut down.
    out_dir
        Directory of the journal ``results.jsonl`` (each task appended as it finishes, under a
        header with the study's settings) and of state files.
    resume
        Skip tasks already in ``out_dir/results.jsonl`` (else the journal is started anew). A
        journal written with other settings (or by an earlier supportfem without a settings
        header) is refused with :class:`~supportfem.errors.JournalMismatchError` naming what
        differs: rerun with ``resume=False`` or another ``out_dir``.
    retry_failed
        With ``resume``, also redo the tasks logged as failed.
    save_states
        ``"npz"`` (:meth:`WearingResult.save`) and/or ``"vtu"`` (ParaView, via meshio) files of
        every solved state in ``out_dir``.
    progress
        Called as ``progress(event, info)`` with ``event`` in ``"start"`` (info: ``total``,
        ``skipped``, ``running``), ``"done"`` (info: the task record plus ``finished``, ``total``).
    params
        Comfort parameters of the metrics.
    zones
        Also tabulate the per-zone metrics.
    torso_resolution
        Resolution [m] of torsos built from :class:`SubjectParameters`; a body passed as an object
        (e.g. a :class:`PregnantTorso`) keeps its own resolution.
    solve
        The solve function (default :func:`supportfem.solve_wearing`); a module-level function for
        process pools.
    solve_options
        Further keyword arguments of the solve function.

    Returns
    -------
    ComparisonTable
        Rows of every task (resumed ones included), in task order, each with its status; the task
        records (with their diagnostics) in ``.tasks`` for :meth:`ComparisonTable.convergence`.

    Raises
    ------
    JournalMismatchError
        ``out_dir/results.jsonl`` holds a study with other settings (see ``resume``).
    """
    h = check_positive(element_size, "element_size")
    mu = None if friction is None else check_real(friction, "friction", low=0.0)
    res = check_real(torso_resolution, "torso_resolution", low=0.001, high=0.05)
    states = tuple(check_choice(s, "save_states", ("npz", "vtu")) for s in save_states)
    if states and out_dir is None:
        raise fail("out_dir", "a directory when save_states is given", None)
    if solve is None:
        from ..solver.wearing import solve_wearing

        solve = solve_wearing
    extra = dict(solve_options or {})
    opts: dict[str, Any] = {"element_size": h, **({} if mu is None else {"friction": mu}), **extra}
    subjects = _subjects(body_or_population, res)
    posture_list = _postures(postures)
    tasks: list[StudyTask] = []
    designs_used: dict[str, dict[str, BeltDesign]] = {}
    for spec in subjects:
        body = spec.build()
        designs_used[spec.label] = _designs(designs, body)
        for scheme, design in designs_used[spec.label].items():
            for label, p in posture_list:
                tasks.append(StudyTask(spec.label, label, scheme, p, design, spec, opts, solve,
                                       None if out_dir is None else str(out_dir), states, params, zones))
    # subject-major, then posture: a worker reuses its torso
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise fail("designs", "unique scheme names and posture labels", keys)

    journal: Journal | None = None
    done: dict[str, dict[str, Any]] = {}
    if out_dir is not None:
        settings = study_settings(
            bodies={s.label: s.body if s.torso is None else dict(zip(TORSO_FIELDS, s.torso, strict=True))
                    for s in subjects},
            designs=designs_used, postures=posture_list, element_size=h, friction=mu, params=params,
            zones=zones, solve=solve, solve_options=extra)
        journal = open_study_journal(Path(out_dir) / _LOG, settings, fresh=not resume)
        for rec in journal.records():
            if rec.get("key") in keys and (rec.get("status") != "failed" or not retry_failed):
                done[rec["key"]] = rec
    todo = [t for t in tasks if t.key not in done]
    if progress is not None:
        progress("start", {"total": len(tasks), "skipped": len(done), "running": len(todo)})

    def finish(t: StudyTask, rec: dict[str, Any]) -> None:
        done[t.key] = rec
        if journal is not None:
            journal.append(rec)
        if progress is not None:
            progress("done", {**rec, "finished": len(done), "total": len(tasks)})

    if todo:
        runner = make_runner(executor, len(todo))
        if runner.serial:
            for t in todo:  # one at a time, each journaled as soon as it is done
                finish(t, run_task(t))
        else:
            try:
                for t in todo:
                    runner.futures[runner.executor.submit(run_task, t)] = t
                for fut in as_completed(runner.futures):
                    t = runner.futures[fut]
                    try:
                        rec = fut.result()
                    except Exception as exc:  # the executor lost the task (e.g. a worker was killed)
                        rec = {"key": t.key, "subject": t.subject, "posture": t.posture, "scheme": t.scheme,
                               "status": "failed", "error": f"{type(exc).__name__}: {exc}", "metrics": {},
                               "diagnostics": diagnostics(exc)}
                    finish(t, rec)
            except BaseException:
                # interrupted (e.g. Ctrl-C): drop the queued tasks, do not wait for the running ones;
                # every finished task is already in the journal, so a rerun resumes from there
                if runner.own:
                    runner.executor.shutdown(wait=False, cancel_futures=True)
                raise
            if runner.own:
                runner.executor.shutdown(wait=True)
    return ComparisonTable(records_to_rows(done[k] for k in keys), tasks=[done[k] for k in keys])


def compare_population(
    n: int,
    *,
    seed: int = 0,
    fabric: Fabric | str = "power_net",
    prestretch: float = 0.15,
    designs: Any = None,
    postures: Any = DEFAULT_POSTURES,
    weeks: tuple[float, float] = (24.0, 34.0),
    heights: tuple[float, float] = (1.55, 1.72),
    masses: tuple[float, float] = (54.0, 76.0),
    **kwargs: Any,
) -> ComparisonTable:
    """The study over ``n`` subjects of :func:`~supportfem.bodies.sample_population`.

    The default ranges are those of the published cohort (24–34 weeks, 1.55–1.72 m,
    54–76 kg; 36 subjects and four postures there, 144 posture instances per scheme). Each
    subject wears the four reference schemes cut for her girth (:func:`default_designs` with
    ``fabric`` and ``prestretch``) unless ``designs`` is given (as in :func:`compare_schemes`).
    ``kwargs`` go to :func:`compare_schemes` (``element_size``, ``torso_resolution``,
    ``executor``, ``out_dir``, ...).

    Returns
    -------
    ComparisonTable
        One block of rows per subject (``subject0`` …); ``summary(spread=True)`` gives the mean ±
        standard deviation of each metric over the subjects' converged solves,
        :meth:`~ComparisonTable.format_convergence` the failures with their diagnostics.
    """
    from ..bodies.population import sample_population

    subjects = sample_population(n, weeks=weeks, heights=heights, masses=masses, seed=seed)
    e = check_real(prestretch, "prestretch", low=0.0, high=1.0)
    if designs is None:
        designs = _ReferenceDesigns(fabric, e)
    return compare_schemes(subjects, designs, postures, **kwargs)


@dataclass(frozen=True)
class _ReferenceDesigns:
    """``designs(body)``: the reference schemes cut for each subject."""

    fabric: Fabric | str
    prestretch: float

    def __call__(self, body: Body) -> dict[str, BeltDesign]:
        return default_designs(body, fabric=self.fabric, prestretch=self.prestretch)
