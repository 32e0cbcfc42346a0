"""The sequence comfort of eq. 15 as the belt objective: :class:`BeltObjective` with a ``sequence``.

Per body the design is worn through the posture sequence by :func:`supportfem.motion.design_motion`
(frame 0 donned by :func:`~supportfem.solve_wearing`, every later frame solved from the previous
one with the friction state carried), and scored by its ``MotionResult.sequence_comfort``
``C = mean_t C_t − ζ max_t max(0, p_t^max − p_lim)`` (eq. 15; ``C_t`` the frame comfort of eq. 14).
The scores of the bodies are aggregated by the mean or the worst case; ``p_max ≤ p_lim`` over
every frame of every body stays a constraint (``info["max_peak_kPa"]``, the objective's
``outcome_constraints``), beside the soft over-pressure term inside ``C``.

A run that slides (``status == "sliding"``: the belt lost its static equilibrium) is infeasible
without a score; a run that fails (``"failed"``) is a failed evaluation.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike

from .._validation import check_array
from ..metrics.comfort import ComfortParameters
from ._search import Infeasible


class MotionObjective(Protocol):
    """What the motion score reads of a :class:`~supportfem.optimize.BeltObjective`."""

    @property
    def space(self) -> Any: ...
    @property
    def subjects(self) -> Sequence[tuple[float, float, float]]: ...
    @property
    def sequence(self) -> Any: ...
    @property
    def aggregate(self) -> str: ...
    @property
    def element_size(self) -> float: ...
    @property
    def resolution(self) -> float: ...
    @property
    def friction(self) -> float | None: ...
    @property
    def params(self) -> ComfortParameters: ...
    @property
    def motion_solve(self) -> Callable[..., Any] | None: ...
    @property
    def p_lim(self) -> float: ...


def motion_runs(obj: MotionObjective, x: ArrayLike) -> list[Any]:
    """One ``MotionResult`` per body of the design ``x`` (d,) through ``obj.sequence``."""
    from ..bodies.torso import PregnantTorso
    from ..motion import design_motion

    xx = check_array(x, "x", shape=(obj.space.dim,))
    solve = design_motion if obj.motion_solve is None else obj.motion_solve
    kw: dict[str, Any] = {"element_size": obj.element_size, "params": obj.params}
    if obj.friction is not None:
        kw["friction"] = obj.friction
    out = []
    for k, (w, h, m) in enumerate(obj.subjects):
        torso = PregnantTorso(w, h, m, resolution=obj.resolution, name=f"subject{k}")
        out.append(solve(obj.space.design(xx, torso), torso, obj.sequence, **kw))
    return out


def motion_score(obj: MotionObjective, x: ArrayLike) -> tuple[float, dict[str, Any]]:
    """``(C, info)`` of the design ``x`` (d,): the aggregated sequence comfort and, per body, its
    status, sequence comfort, frames solved, support volatility, mean support [N] and peak [kPa]
    over the frames; ``max_peak_kPa`` over everything. Raises :class:`Infeasible` or
    :class:`RuntimeError` as the module docstring says."""
    runs = motion_runs(obj, x)
    peak_key = "peak_pressure_kPa" if obj.params.peak_measure == "peak" else "p99_pressure_kPa"
    info: dict[str, Any] = {}
    peaks: list[float] = []
    for k, res in enumerate(runs):
        tag = f"subject{k}/motion"
        p = np.asarray(res.metrics[peak_key], dtype=float)
        peak = float(np.max(p)) if p.size and np.all(np.isfinite(p)) else float("nan")
        peaks.append(peak)
        info.update({f"{tag}/status": str(res.status), f"{tag}/sequence_comfort": float(res.sequence_comfort),
                     f"{tag}/frames": len(res.times), f"{tag}/volatility": float(res.volatility),
                     f"{tag}/mean_support_N": float(np.mean(res.metrics["support_force_N"])),
                     f"{tag}/peak_kPa": peak})
        if res.status == "failed":
            raise RuntimeError(f"subject{k}: the motion failed after {len(res.times)} frames")
    info["max_peak_kPa"] = float(np.max(peaks)) if np.all(np.isfinite(peaks)) else float("nan")
    scores = [float(r.sequence_comfort) for r in runs]
    value = float(np.mean(scores) if obj.aggregate == "mean" else np.min(scores))
    info["sequence_comfort"] = value
    sliding = [k for k, r in enumerate(runs) if r.status != "completed"]
    if sliding:
        raise Infeasible(f"subject{sliding[0]}: the belt slides during the motion ({runs[sliding[0]].status})",
                         info=info)
    if not info["max_peak_kPa"] <= 1e-3 * obj.p_lim:  # NaN (a peak not reported): not shown to be within
        raise Infeasible(f"peak pressure {info['max_peak_kPa']:.3g} kPa during the motion above p_lim = "
                         f"{1e-3 * obj.p_lim:.3g} kPa", info=info, value=value)
    return value, info
