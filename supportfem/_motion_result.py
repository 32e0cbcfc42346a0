"""What a motion run gives: the per-frame metrics table and :class:`MotionResult`.

:class:`_Table` accumulates the metrics of :func:`~supportfem.metrics.comfort.frame_metrics` frame
by frame, with the support change ``V_t = |F_t − F_{t−1}|`` (eq. 14); :func:`_result` closes the
run into a :class:`MotionResult` with the sequence comfort (eq. 15). :func:`supportfem.motion.solve_motion`
fills them; :mod:`supportfem._motion_io` writes them.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._motion_io import save_motion
from ._typing import FloatArray
from .bodies.triangulated import TriangulatedBody
from .metrics.comfort import ComfortParameters, frame_metrics, sequence_comfort
from .metrics.support import support_target_mask
from .solver.result import WearingResult

__all__ = ["METRIC_COLUMNS", "MotionResult"]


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
        return save_motion(self, Path(directory))


def _scalar(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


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
