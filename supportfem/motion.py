"""A belt worn through a moving body: :func:`solve_motion` and its :class:`MotionResult`.

The body is a sequence of :class:`~supportfem.bodies.TriangulatedBody` frames sharing one
triangulation (e.g. ``PostureSequence.bodies(torso)``) at increasing ``times`` [s]. Frame 0 is
donned by :func:`~supportfem.solver.wearing.solve_wearing`; every later frame is solved
quasi-statically (or, with ``inertia``, as an implicit time step: :mod:`supportfem.solver.inertia`)
from the previous one with the friction state carried in body-material
coordinates (:mod:`supportfem.solver.motion`). Per frame the metrics of
:func:`~supportfem.metrics.comfort.frame_metrics` are tabulated with the support change
``V_t = |F_t − F_{t−1}|`` (eq. 14), and the sequence comfort (eq. 15) is reported.
"""

from __future__ import annotations

import hashlib
import time as _time
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._typing import FloatArray
from ._validation import check_array, check_positive, check_real, fail
from .bodies.triangulated import TriangulatedBody
from .design.mesh import Band, PatternMesh
from .errors import ConvergenceError
from .journal import Journal
from .materials.contact_law import NormalContactLaw
from .materials.fabric import Fabric
from .metrics.comfort import DEFAULT, ComfortParameters, frame_metrics, sequence_comfort
from .metrics.support import support_target_mask
from .solver.inertia import Inertia
from .solver.motion import MotionOptions, MotionState
from .solver.result import WearingResult
from .solver.wearing import ElasticFieldLike, PatternLike
from .study.settings import describe, digest

__all__ = ["METRIC_COLUMNS", "MotionResult", "design_motion", "solve_motion"]


#: the per-frame table's columns, in order (units in the names; ``status`` is text)
METRIC_COLUMNS = (
    "frame", "time", "phase", "status", "support_force_N", "support_force_total_N", "peak_pressure_kPa",
    "p99_pressure_kPa", "mean_pressure_kPa", "dispersion", "pressure_gradient_kPa_per_m", "slip_mm",
    "slip_increment_mm", "slipping_fraction", "support_change_N", "frame_comfort", "comfort_index",
    "contact_area_m2", "iterations", "bisections",
)


@dataclass(frozen=True)
class MotionResult:
    """The belt through a motion.

    Attributes
    ----------
    times
        (T,) times of the solved frames [s].
    frames
        The T solved states (frame 0 = the donned state of :func:`solve_wearing`).
    metrics
        The per-frame table: ``{column: (T,) values}`` with the columns :data:`METRIC_COLUMNS`
        (``support_change_N`` is ``V_t``, ``frame_comfort`` ``C_t`` of eq. 14, ``comfort_index`` the
        eq.-15 comfort of the frame alone, ``slip_mm`` the mean slip of the contact nodes relative to
        the body since donning, ``slip_increment_mm`` in this frame).
    sequence_comfort
        ``C = mean_t C_t − ζ max_t max(0, p_t^max − p_lim)`` (eq. 15) over the solved frames.
    status
        ``"completed"`` (every frame solved), ``"sliding"`` (the belt lost its static
        equilibrium on the last frame; the frames after it were not solved) or ``"failed"`` (the
        ``partial_result`` of a :class:`~supportfem.errors.ConvergenceError`: the frames before
        the one that could not be solved).
    body_vertices
        (T, n_vertices, 3) body vertices of each solved frame [m]; ``body_triangles`` their triangles.
    phases
        (T,) phase label of each frame ("" without phases).
    donning_seconds, seconds
        Wall time of the donning and of the whole run [s].
    """

    times: FloatArray
    frames: tuple[WearingResult, ...]
    metrics: dict[str, NDArray[Any]]
    sequence_comfort: float
    status: str
    body_vertices: FloatArray
    body_triangles: NDArray[np.int64]
    phases: tuple[str, ...] = ()
    donning_seconds: float = 0.0
    seconds: float = 0.0
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def volatility(self) -> float:
        """Standard deviation / mean of the support force ``F_t`` over the frames (0 without support)."""
        f = np.asarray(self.metrics["support_force_N"], dtype=float)
        mean = float(np.mean(f))
        return float(np.std(f)) / mean if mean > 0.0 else 0.0

    def phase_table(self) -> dict[str, dict[str, float]]:
        """Per phase (in order of appearance): mean, min and max support [N], mean peak pressure
        [kPa], mean frame comfort and the number of frames."""
        out: dict[str, dict[str, float]] = {}
        labels = np.asarray(self.metrics["phase"], dtype=str)
        for name in dict.fromkeys(labels.tolist()):
            m = labels == name
            f = np.asarray(self.metrics["support_force_N"], dtype=float)[m]
            out[name] = {"support_force_N": float(f.mean()), "support_min_N": float(f.min()),
                         "support_max_N": float(f.max()),
                         "peak_pressure_kPa": float(np.mean(np.asarray(self.metrics["peak_pressure_kPa"])[m])),
                         "frame_comfort": float(np.mean(np.asarray(self.metrics["frame_comfort"])[m])),
                         "frames": float(np.count_nonzero(m))}
        return out

    def rows(self) -> list[dict[str, Any]]:
        """The table as one dict per frame."""
        return [{c: _scalar(self.metrics[c][k]) for c in METRIC_COLUMNS} for k in range(len(self.times))]

    def save(self, directory: str | Path) -> list[Path]:
        """Write ``metrics.csv`` (tidy, one row per frame), ``belt.xdmf`` (the belt's time series:
        positions, displacement since donning, pressure, slip, elastic level) and ``body.xdmf``
        (the body's vertices per frame) to ``directory``; returns the paths written."""
        from ._motion_io import save_motion

        return save_motion(self, Path(directory))


def _scalar(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


def _check_times(times: ArrayLike) -> FloatArray:
    t = check_array(times, "times", ndim=1, min_len=1)
    dt = np.diff(t)
    if np.any(~(dt > 0.0)):
        k = int(np.argmax(~(dt > 0.0)))
        raise fail("times", "strictly increasing times (every time step dt > 0)",
                   f"dt = {dt[k]:g} s between frames {k} and {k + 1}")
    return t


def _check_bodies(bodies: Iterable[Any], n: int) -> list[TriangulatedBody]:
    if isinstance(bodies, TriangulatedBody) or not isinstance(bodies, Iterable):
        raise fail("bodies", "a sequence or iterator of TriangulatedBody (one per time)", type(bodies).__name__)
    out = list(bodies)
    if len(out) == 0:
        raise fail("bodies", "a non-empty sequence of TriangulatedBody", "an empty sequence")
    if len(out) != n:
        raise fail("times", f"one time per body ({len(out)} bodies)", f"{n} times")
    first = out[0]
    if not isinstance(first, TriangulatedBody):
        raise fail("bodies[0]", "a TriangulatedBody", type(first).__name__)
    for k, b in enumerate(out):
        if not isinstance(b, TriangulatedBody):
            raise fail(f"bodies[{k}]", "a TriangulatedBody", type(b).__name__)
        if b.triangles.shape != first.triangles.shape or not np.array_equal(b.triangles, first.triangles):
            raise fail(f"bodies[{k}]", f"the triangulation of bodies[0] ({first.n_vertices} vertices, "
                       f"{first.n_triangles} triangles)", f"{b.n_vertices} vertices, {b.n_triangles} triangles")
    return out


def _check_inertia(inertia: Any) -> Inertia | None:
    if isinstance(inertia, Inertia):
        return inertia
    if isinstance(inertia, (bool, np.bool_)):
        return Inertia() if inertia else None
    raise fail("inertia", "True, False or an Inertia", inertia)


def _sha(*arrays: Any) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(np.asarray(a)).tobytes() if not isinstance(a, str) else a.encode())
    return h.hexdigest()[:16]


class _Table:
    """Accumulates the per-frame metrics."""

    def __init__(self, support_mask: Any, body_load: float | None, params: ComfortParameters) -> None:
        self.support_mask, self.body_load, self.params = support_mask, body_load, params
        self.rows: list[dict[str, Any]] = []

    def add(self, result: WearingResult, body: TriangulatedBody, frame: int, t: float, phase: str) -> dict[str, Any]:
        mask = support_target_mask(body, result.body_points) if self.support_mask is None else self.support_mask
        previous = self.rows[-1]["support_force_N"] if self.rows else None
        m = frame_metrics(result, support_mask=mask, body_load=self.body_load, params=self.params)
        v = 0.0 if previous is None else abs(m["support_force_N"] - previous)
        if v > 0.0:
            m = frame_metrics(result, support_mask=mask, body_load=self.body_load, support_change=v,
                              params=self.params)
        inc = np.asarray(np.zeros(len(result.slip)) if result.info.slip_increment is None
                         else result.info.slip_increment)
        touching = np.asarray(result.in_contact, dtype=bool)
        row: dict[str, Any] = {
            "frame": frame, "time": t, "phase": phase, "status": result.status,
            "slip_increment_mm": 1e3 * float(np.mean(inc[touching])) if np.any(touching) else 0.0,
            "slipping_fraction": float(result.info.slipping_fraction or 0.0),
            "iterations": result.iterations, "bisections": int(result.info.bisections or 0),
            "pressure_gradient_kPa_per_m": m["pressure_gradient_kPa_per_m"],
        }
        for key in METRIC_COLUMNS:
            if key not in row:
                row[key] = float(m[key])
        self.rows.append(row)
        return row

    def columns(self) -> dict[str, NDArray[Any]]:
        return {c: np.array([r[c] for r in self.rows]) for c in METRIC_COLUMNS}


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


def _result(frames: list[WearingResult], table: _Table, t: FloatArray, bodies: list[TriangulatedBody],
            labels: tuple[str, ...], status: str, donning_seconds: float, t_start: float,
            level: FloatArray | None) -> MotionResult:
    n = len(frames)
    cols = table.columns()
    key = "peak_pressure_kPa" if table.params.peak_measure == "peak" else "p99_pressure_kPa"
    comfort = sequence_comfort(cols["frame_comfort"], 1e3 * np.asarray(cols[key], dtype=float), params=table.params)
    return MotionResult(
        times=np.array(t[:n]), frames=tuple(frames), metrics=cols, sequence_comfort=comfort, status=status,
        body_vertices=np.array([b.vertices for b in bodies[:n]]), body_triangles=np.array(bodies[0].triangles),
        phases=labels[:n], donning_seconds=donning_seconds, seconds=_time.perf_counter() - t_start,
        info={"element_level": level},
    )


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
