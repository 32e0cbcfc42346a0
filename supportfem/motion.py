"""A belt worn through a moving body: :func:`solve_motion` and its :class:`MotionResult`.

The body is a sequence of :class:`~supportfem.bodies.TriangulatedBody` frames sharing one
triangulation (e.g. ``PostureSequence.bodies(torso)``) at increasing ``times`` [s]. Frame 0 is
donned by :func:`~supportfem.solver.wearing.solve_wearing`; every later frame is solved
quasi-statically (or, with ``inertia``, as an implicit time step: :mod:`supportfem.solver.inertia`)
from the previous one with the friction state carried in body-material
coordinates (:mod:`supportfem.solver.motion`). Per frame the metrics of
:func:`~supportfem.metrics.comfort.frame_metrics` are tabulated with the support change
``V_t = |F_t − F_{t−1}|`` (eq. 14), and the sequence comfort (eq. 15) is reported.

The result and its table are :mod:`supportfem._motion_result` (:class:`MotionResult` and
:data:`METRIC_COLUMNS` are importable from here), the input checks :mod:`supportfem._motion_checks`,
the files :mod:`supportfem._motion_io`.
"""

from __future__ import annotations

import time as _time
from collections.abc import Iterable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._motion_checks import _check_bodies, _check_inertia, _check_times, _sha
from ._motion_result import METRIC_COLUMNS, MotionResult, _result, _Table
from ._validation import check_positive, check_real, fail
from .bodies.triangulated import TriangulatedBody
from .design.mesh import Band, PatternMesh
from .errors import ConvergenceError
from .journal import Journal
from .materials.contact_law import NormalContactLaw
from .materials.fabric import Fabric
from .metrics.comfort import DEFAULT, ComfortParameters
from .solver.inertia import Inertia
from .solver.motion import MotionOptions, MotionState
from .solver.result import WearingResult
from .solver.wearing import ElasticFieldLike, PatternLike
from .study.settings import describe, digest

__all__ = ["METRIC_COLUMNS", "MotionResult", "design_motion", "solve_motion"]


def solve_motion(
    band: Band | PatternMesh | PatternLike,
    fabric: Fabric,
    bodies: Iterable[TriangulatedBody],
    *,
    times: ArrayLike,
    friction: float | None = None,
    element_size: float = 0.01,
    height: float = 0.0,
    elastic_field: ElasticFieldLike | None = None,
    contact: NormalContactLaw | None = None,
    inertia: bool | Inertia = False,
    phases: Sequence[str] | None = None,
    support_mask: ArrayLike | None = None,
    body_load: float | None = None,
    params: ComfortParameters = DEFAULT,
    options: MotionOptions | None = None,
    progress: bool = False,
    journal: str | Path | None = None,
    fresh: bool = False,
    **wear_options: Any,
) -> MotionResult:
    """Wear ``band`` on the moving body ``bodies`` at ``times`` and return every frame.

    Parameters
    ----------
    band, fabric, friction, element_size, height, elastic_field, contact
        As in :func:`~supportfem.solver.wearing.solve_wearing` (``wear_options``: its other
        keywords, for the donning of frame 0).
    bodies
        A sequence or iterator of :class:`TriangulatedBody` sharing one triangulation, one per time
        (e.g. ``PostureSequence.bodies(torso)``); read in full and checked before any solve.
    times
        (T,) strictly increasing times of the bodies [s].
    inertia
        ``False``: quasi-static frames (M = C = 0 in eq. 2). ``True`` (the default
        :class:`~supportfem.solver.inertia.Inertia`: Newmark average acceleration, the fabric's
        areal density, no damping) or an :class:`~supportfem.solver.inertia.Inertia`: every frame
        after donning is an implicit time step of eq. 2, starting at rest from the donned state.
    phases
        (T,) phase label of each frame (e.g. ``DaySequence.phase_labels()``), or ``None``.
    support_mask
        (n_belt_nodes,) mask of ``Ω_s``; default: the nodes over the body's ``support_target``
        region in each frame (every node for a body without it).
    body_load, params
        ``W_b`` [N] and the comfort parameters of the metrics.
    options
        :class:`~supportfem.solver.motion.MotionOptions` of the frames after donning.
    progress
        A tqdm progress bar on stderr (frame k/T, ETA).
    journal
        Path of a run journal (JSON lines; the per-frame states go to ``<journal>.states/``):
        a run with the same settings resumes after its last finished frame; other settings raise
        :class:`~supportfem.errors.JournalMismatchError` unless ``fresh=True``.

    Returns
    -------
    MotionResult

    Raises
    ------
    InvalidInputError
        For bad input (bodies of different triangulations, times not increasing or of the wrong
        length, an empty sequence), before any solve.
    ConvergenceError
        When a frame cannot be solved (naming the frame and time); the frames before it are in
        the journal, and ``error.partial_result`` holds them as a :class:`MotionResult`.
    """
    t_start = _time.perf_counter()
    dynamics = _check_inertia(inertia)
    t = _check_times(times)
    body_list = _check_bodies(bodies, len(t))
    labels = tuple("" for _ in t) if phases is None else tuple(str(p) for p in phases)
    if len(labels) != len(t):
        raise fail("phases", f"one label per frame ({len(t)})", f"{len(labels)} labels")
    if not isinstance(params, ComfortParameters):
        raise fail("params", "ComfortParameters", type(params).__name__)
    load = None if body_load is None else check_positive(body_load, "body_load")
    mask = None if support_mask is None else np.asarray(support_mask, dtype=bool)
    h = check_positive(element_size, "element_size")
    check_real(height, "height")
    table = _Table(mask, load, params)
    store = None
    if journal is not None:
        from ._motion_io import StateStore

        settings = {
            "times": _sha(t), "bodies": _sha(*[b.vertices for b in body_list], body_list[0].triangles),
            # digests of the objects' data (a repr may hold a memory address or round the data)
            "band": digest(band), "fabric": digest(fabric), "friction": friction, "element_size": h,
            "height": float(height), "elastic_field": digest(elastic_field), "contact": describe(contact),
            "options": asdict(options) if options is not None else None,
            "wear_options": {k: digest(v) for k, v in sorted(wear_options.items())},
            "support_mask": None if mask is None else _sha(mask), "body_load": load, "params": describe(params),
        }
        if dynamics is not None:  # (absent for a quasi-static run: its journals keep their key)
            settings["inertia"] = asdict(dynamics)
        store = StateStore(Journal(journal, kind="motion", settings=settings, fresh=fresh))

    t0 = _time.perf_counter()
    state, donned = MotionState.don(band, fabric, body_list[0], friction=friction, element_size=h, height=height,
                                    elastic_field=elastic_field, contact=contact, time=float(t[0]),
                                    options=options, inertia=dynamics, **wear_options)
    donning_seconds = _time.perf_counter() - t0
    frames: list[WearingResult] = [donned]
    level = np.asarray(state.kernel.level)
    start = 1
    if store is not None:
        frames, start = store.resume(state, body_list, donned)
        for k, fr in enumerate(frames):
            table.add(fr, body_list[k], k, float(t[k]), labels[k])
        if start == 1 and not store.has_frames():
            store.write_frame(0, state, donned, table.rows[-1])
    else:
        table.add(donned, body_list[0], 0, float(t[0]), labels[0])
    status = "completed"
    if frames[-1].status == "sliding":  # a resumed run that had lost its static equilibrium stays ended
        status = "sliding"
        start = len(t)
    bar = None
    if progress:
        from tqdm import tqdm  # type: ignore[import-untyped]

        bar = tqdm(total=len(t), initial=start, desc="motion", unit="frame", file=None, leave=True)
    try:
        for k in range(start, len(t)):
            body = body_list[k]
            try:
                fr = state.advance(body, float(t[k]))
            except ConvergenceError as exc:
                exc.partial_result = _result(frames, table, t, body_list, labels, "failed",  # type: ignore[attr-defined]
                                             donning_seconds, t_start, level)
                raise
            frames.append(fr)
            row = table.add(fr, body, k, float(t[k]), labels[k])
            if store is not None:
                store.write_frame(k, state, fr, row)
            body_list[k - 1] = _light(body_list[k - 1])
            if bar is not None:
                bar.update(1)
                bar.set_postfix(F=f"{row['support_force_N']:.1f} N", it=row["iterations"])
            if fr.status == "sliding":
                status = "sliding"
                break
    finally:
        if bar is not None:
            bar.close()
    return _result(frames, table, t, body_list, labels, status, donning_seconds, t_start, level)


def _light(body: TriangulatedBody) -> TriangulatedBody:
    """Drop the cached search structures of a body that is no longer solved on."""
    body._cache.clear()
    return body


def design_motion(design: Any, torso: Any, sequence: Any, **kwargs: Any) -> MotionResult:
    """:func:`solve_motion` of a :class:`~supportfem.design.BeltDesign` on a
    :class:`~supportfem.bodies.PregnantTorso` through a
    :class:`~supportfem.bodies.PostureSequence`.

    The bodies are ``sequence.bodies(torso)`` at ``sequence.times``; the belt height, elastic field
    and soft-tissue contact come from ``design.physics`` on the first posed body, the body load
    from ``torso.abdominal_load``, the phases from ``sequence.phase_labels()`` where the sequence
    has them. ``kwargs`` go to :func:`solve_motion` (``element_size``, ``friction``, ``journal``, ...).
    """
    from .bodies.sequences import PostureSequence
    from .bodies.torso import PregnantTorso
    from .design import BeltDesign

    if not isinstance(design, BeltDesign):
        raise fail("design", "a BeltDesign", type(design).__name__)
    if not isinstance(torso, PregnantTorso):
        raise fail("torso", "a PregnantTorso", type(torso).__name__)
    if not isinstance(sequence, PostureSequence):
        raise fail("sequence", "a PostureSequence", type(sequence).__name__)
    bodies = list(sequence.bodies(torso))
    worn = design.physics(bodies[0])
    kw: dict[str, Any] = {"height": worn.height, "elastic_field": worn.elastic_field, "contact": worn.contact,
                          "body_load": torso.abdominal_load}
    labels = getattr(sequence, "phase_labels", None)
    if callable(labels):
        kw["phases"] = labels()
    kw.update(kwargs)
    return solve_motion(design.pattern, design.fabric, bodies, times=sequence.times, **kw)
