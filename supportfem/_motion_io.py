"""Files of a motion run: the tidy CSV, the XDMF time series and the resumable per-frame states."""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from ._typing import FloatArray, IntArray
from .journal import Journal, atomic_write
from .solver.result import WearingResult

if TYPE_CHECKING:
    from .bodies.triangulated import TriangulatedBody
    from .solver.motion import MotionState

__all__ = ["StateStore", "save_motion"]


class _SavedMotion(Protocol):
    """What the writers read of a :class:`~supportfem.motion.MotionResult`."""

    @property
    def times(self) -> FloatArray: ...
    @property
    def frames(self) -> tuple[WearingResult, ...]: ...
    @property
    def body_vertices(self) -> FloatArray: ...
    @property
    def body_triangles(self) -> IntArray: ...
    @property
    def info(self) -> dict[str, Any]: ...
    def rows(self) -> list[dict[str, Any]]: ...


class StateStore:
    """The journal of a motion run and its per-frame files in ``<journal>.states/``.

    A frame is finished once its record is in the journal; its result (``frame_KKKKK.npz``) and
    solver state (``state_KKKKK.npz``) are written (atomically) before that record.
    """

    def __init__(self, journal: Journal) -> None:
        self.journal = journal
        self.directory = journal.path.with_name(journal.path.name + ".states")
        self.directory.mkdir(parents=True, exist_ok=True)

    def _path(self, kind: str, k: int) -> Path:
        return self.directory / f"{kind}_{k:05d}.npz"

    def has_frames(self) -> bool:
        return any("frame" in r for r in self.journal.records())

    def finished(self) -> list[int]:
        """The frames whose record is in the journal, in order, up to the first gap."""
        done = sorted({int(r["frame"]) for r in self.journal.records() if "frame" in r})
        out = []
        for i, k in enumerate(done):
            if k != i or not self._path("frame", k).exists() or not self._path("state", k).exists():
                break
            out.append(k)
        return out

    def write_frame(self, k: int, state: MotionState, result: WearingResult, row: dict[str, Any]) -> None:
        for kind, arrays in (("frame", None), ("state", state.snapshot())):
            path = self._path(kind, k)
            with atomic_write(path, "wb") as fh:
                if arrays is None:
                    tmp = path.with_name(path.stem + ".part.npz")
                    result.save(tmp)
                    fh.write(tmp.read_bytes())
                    os.remove(tmp)
                else:
                    np.savez_compressed(fh, allow_pickle=False, **arrays)
        self.journal.append({"frame": k, **{c: v for c, v in row.items() if not isinstance(v, np.ndarray)}})

    def resume(self, state: MotionState, bodies: list[TriangulatedBody], donned: WearingResult
               ) -> tuple[list[WearingResult], int]:
        """Frames already solved (frame 0 = ``donned``) and the index of the next frame; ``state`` is
        restored to the last finished frame."""
        done = self.finished()
        if len(done) <= 1:
            return [donned], 1
        frames = [donned] + [WearingResult.load(self._path("frame", k)) for k in done[1:]]
        last = done[-1]
        with np.load(self._path("state", last)) as data:
            snap = {key: np.array(data[key]) for key in data.files}
        state.restore(snap, bodies[last])
        return frames, last + 1


def _write_csv(result: _SavedMotion, path: Path) -> None:
    rows = result.rows()  # one dict per frame, keyed by the table's columns in order
    with atomic_write(path) as fh:
        w = csv.writer(fh)
        w.writerow(list(rows[0]) if rows else [])
        for row in rows:
            w.writerow([f"{v:.10g}" if isinstance(v, float) else v for v in row.values()])


def _series(path: Path, points: Any, cells: Any, times: Any, data: list[dict[str, Any]],
            cell_data: list[dict[str, Any]] | None = None) -> None:
    import meshio

    tmp = path.with_name(path.stem + ".part" + path.suffix)
    with meshio.xdmf.TimeSeriesWriter(str(tmp), data_format="XML") as writer:
        writer.write_points_cells(points, [("triangle", cells)])
        for k, t in enumerate(times):
            writer.write_data(float(t), point_data=data[k], cell_data=None if cell_data is None else cell_data[k])
    os.replace(tmp, path)


def save_motion(result: _SavedMotion, directory: Path) -> list[Path]:
    """Write the files of :meth:`~supportfem.motion.MotionResult.save` (see there)."""
    directory.mkdir(parents=True, exist_ok=True)
    csv_path = directory / "metrics.csv"
    _write_csv(result, csv_path)
    first = result.frames[0]
    ref = first.donned_positions if first.donned_positions is not None else first.positions
    level = result.info.get("element_level")
    belt = [
        {"positions_m": fr.positions, "displacement_m": fr.positions - ref, "pressure_kPa": fr.pressure * 1e-3,
         "slip_mm": fr.slip * 1e3, "in_contact": fr.in_contact.astype(float)}
        for fr in result.frames
    ]
    cells = [{"elastic_level": [np.asarray(level if level is not None else np.ones(len(fr.triangles)))],
              "state": [fr.element_state.astype(float)]} for fr in result.frames]
    belt_path = directory / "belt.xdmf"
    _series(belt_path, ref, first.triangles, result.times, belt, cells)
    v0 = result.body_vertices[0]
    body = [{"positions_m": v, "displacement_m": v - v0} for v in result.body_vertices]
    body_path = directory / "body.xdmf"
    _series(body_path, v0, result.body_triangles, result.times, body)
    return [csv_path, belt_path, body_path]
