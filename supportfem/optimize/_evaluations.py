"""The records of a search: :class:`Evaluation`, :class:`Infeasible`, and how an objective's outcome
becomes a journal record (:class:`_Call` in the worker, :func:`_apply_constraints` in the parent,
:func:`_evaluation` back from the journal)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._typing import FloatArray
from ..errors import SupportFemError

__all__ = ["Evaluation", "Infeasible"]

Status = Literal["ok", "failed", "infeasible"]


class Infeasible(SupportFemError):
    """Raised by an objective for a point that violates a constraint only the evaluation can check
    (e.g. ``p_max > p_lim``, or a belt that slides). ``info`` (a mapping) is journalled with the
    evaluation; ``value``, the objective there when it is known, is journalled as its score (the
    search's score model uses it: a constraint does not change the score)."""

    def __init__(self, message: str, *, info: Mapping[str, Any] | None = None, value: float | None = None) -> None:
        self.info = dict(info or {})
        self.value = None if value is None or not math.isfinite(float(value)) else float(value)
        super().__init__(message)


@dataclass(frozen=True)
class Evaluation:
    """One evaluated point of a search.

    Attributes
    ----------
    x
        (d,) the point.
    value
        The objective there (NaN unless ``status == "ok"``).
    status
        ``"ok"``, ``"failed"`` (an exception or a non-finite value) or ``"infeasible"``.
    seconds
        Wall time of the evaluation [s].
    round
        0 for the initial design, else the round of the search that proposed it.
    index
        Position within its round.
    error
        ``"ExceptionType: message"`` of a failed or infeasible evaluation, else ``""``.
    info
        What the objective reported beside its value (e.g. the belt's metrics).
    constraints
        (m,) the outcomes of the search's ``constraints`` (in their order; NaN where not reported).
    score
        The objective's value wherever it is known: ``value`` for ``"ok"``, the value an
        ``"infeasible"`` point reported (NaN if none), NaN for ``"failed"``. The score model is
        fitted to it; the best point is the best ``value``.
    """

    x: FloatArray
    value: float
    status: Status
    seconds: float
    round: int
    index: int
    error: str = ""
    info: Mapping[str, Any] = field(default_factory=dict)
    constraints: FloatArray = field(default_factory=lambda: np.zeros(0))
    score: float = math.nan


@dataclass(frozen=True)
class _Call:
    """Picklable wrapper: evaluates the objective, never raises."""

    objective: Callable[[FloatArray], Any]

    def __call__(self, x: FloatArray) -> dict[str, Any]:
        t0 = time.perf_counter()
        out: dict[str, Any] = {"value": None, "status": "failed", "error": "", "info": {}}
        try:
            raw = self.objective(np.array(x, dtype=float))
            if isinstance(raw, tuple) and len(raw) == 2 and isinstance(raw[1], Mapping):
                raw, info = raw
                out["info"] = dict(info)
            value = float(raw)
            if math.isfinite(value):
                out.update(value=value, status="ok")
            else:
                out["error"] = f"non-finite objective value {value!r}"
        except Infeasible as exc:
            out.update(status="infeasible", error=f"Infeasible: {exc}", info=exc.info, infeasible_value=exc.value)
        except Exception as exc:
            out["error"] = f"{type(exc).__name__}: {exc}"
        out["seconds"] = time.perf_counter() - t0
        return out


def _evaluation(rec: Mapping[str, Any]) -> Evaluation:
    ok = rec["status"] == "ok" and rec.get("value") is not None
    status: Status = "ok" if ok else ("infeasible" if rec["status"] == "infeasible" else "failed")
    value = float(rec["value"]) if ok else math.nan
    other = rec.get("infeasible_value") if status == "infeasible" else None
    return Evaluation(np.asarray(rec["x"], dtype=float), value, status,
                      float(rec.get("seconds") or 0.0), int(rec["round"]), int(rec["index"]),
                      str(rec.get("error", "")), dict(rec.get("info") or {}),
                      np.array([math.nan if v is None else float(v) for v in rec.get("constraints") or []]),
                      value if ok else (math.nan if other is None else float(other)))


def _outcome(info: Mapping[str, Any], key: str) -> float:
    v = info.get(key)
    try:
        return float(v) if v is not None else math.nan
    except (TypeError, ValueError):
        return math.nan


def _apply_constraints(out: dict[str, Any], limits: Mapping[str, float]) -> dict[str, Any]:
    """``out`` of :class:`_Call` with the outcomes of ``limits`` and, for an ``"ok"`` point over one
    of them (or not reporting it), status ``"infeasible"``."""
    if not limits:
        return out
    info = out.get("info") or {}
    vals = [_outcome(info, k) for k in limits]
    out = {**out, "constraints": [v if math.isfinite(v) else None for v in vals]}
    if out["status"] == "ok":
        for (k, lim), v in zip(limits.items(), vals, strict=True):
            if not v <= lim:  # NaN: not shown to be within
                out.update(status="infeasible", error=f"Infeasible: outcome {k!r} = {v:.6g} above its limit {lim:.6g}",
                           value=None, infeasible_value=out["value"])
                break
    return out
