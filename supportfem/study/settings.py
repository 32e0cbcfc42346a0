"""The settings a study's journal is keyed by (used by :mod:`supportfem.study`).

:func:`describe` turns the inputs of a study — bodies, designs, postures, comfort parameters,
solve options — into plain JSON data: numbers, strings and lists as they are, dataclasses and
supportfem objects as their fields, arrays with more than a few entries as their shape and a
SHA-256 of their bytes, functions as ``module.qualname``. Two inputs that give different results
get different descriptions; :func:`study_settings` assembles them into the mapping a
:class:`~supportfem.journal.Journal` header holds, and :func:`open_study_journal` opens the
study's journal with it, so a rerun with other settings (or into a header-less task log of an
earlier supportfem) is refused with a list of what differs.

Attributes of supportfem objects that start with ``_`` and hold other objects are lazily built
caches (interpolants, lookup tables) and are left out; private numbers and arrays (e.g. an
elastic field's coefficients) are data and are kept.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import JournalMismatchError
from ..journal import Journal, settings_key

__all__ = ["TORSO_FIELDS", "describe", "digest", "open_study_journal", "study_settings"]

_SMALL_ARRAY = 8
_MANY_BODIES = 4


def _array(a: np.ndarray[Any, Any]) -> Any:
    if a.size <= _SMALL_ARRAY and a.dtype.kind in "biufcUS":
        return a.tolist()
    data = np.ascontiguousarray(a)
    h = hashlib.sha256(str((a.dtype.str, a.shape)).encode())
    h.update(data.tobytes() if data.dtype.kind != "O" else repr(data.tolist()).encode())
    return {"array": list(a.shape), "dtype": a.dtype.str, "sha256": h.hexdigest()[:16]}


def _plain(value: Any) -> bool:
    if isinstance(value, (bool, int, float, str, np.ndarray, np.generic)) or value is None:
        return True
    return isinstance(value, (tuple, list)) and all(_plain(v) for v in value)


def describe(value: Any, _depth: int = 0) -> Any:
    """Plain JSON data describing ``value`` (see the module docstring)."""
    if _depth > 12:
        return {"type": type(value).__qualname__}
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, np.ndarray):
        return _array(value)
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {str(k): describe(v, _depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [describe(v, _depth + 1) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out: dict[str, Any] = {"type": type(value).__qualname__}
        for f in dataclasses.fields(value):
            out[f.name] = describe(getattr(value, f.name), _depth + 1)
        return out
    if callable(value) and hasattr(value, "__qualname__"):
        return f"{getattr(value, '__module__', '?')}.{value.__qualname__}"
    module = type(value).__module__ or ""
    attrs = getattr(value, "__dict__", None)
    if module.split(".")[0] == "supportfem" and isinstance(attrs, dict):
        out = {"type": type(value).__qualname__}
        for k, v in attrs.items():
            if k.startswith("_") and not _plain(v):
                continue  # a lazily built cache
            out[k] = describe(v, _depth + 1)
        return out
    return {"type": f"{module}.{type(value).__qualname__}"}


def digest(value: Any) -> str:
    """A short SHA-256 of :func:`describe` of ``value`` (16 hex digits)."""
    return settings_key({"value": describe(value)})[:16]


def design_summary(design: Any) -> dict[str, Any]:
    """What a journal shows of a :class:`~supportfem.design.BeltDesign`: readable fields and digests."""
    pattern = describe(design.pattern)
    field_ = design.elastic_field
    return {
        "fabric": str(getattr(design.fabric, "name", "?")),
        "fabric_digest": digest(design.fabric),  # the law and every tensile curve's data
        "prestretch": float(design.prestretch),
        "pattern": {k: v for k, v in pattern.items() if k != "type"} if isinstance(pattern, dict) else pattern,
        "elastic_field": {"family": str(getattr(field_, "family", type(field_).__name__)), "digest": digest(field_)},
        "placement": describe(design.placement),
        "digest": digest(design),
    }


def _merge(values: Sequence[Any]) -> Any:
    """One value for several subjects: the common value, a mapping merged key by key, or a digest."""
    first = values[0]
    if all(v == first for v in values[1:]):
        return first
    if all(isinstance(v, dict) for v in values) and all(v.keys() == first.keys() for v in values):
        return {k: _merge([v[k] for v in values]) for k in first}
    return {"varies by subject": settings_key({"values": list(values)})[:16]}


def study_settings(
    *,
    bodies: Mapping[str, Any],
    designs: Mapping[str, Mapping[str, Any]],
    postures: Sequence[tuple[str, Any]],
    element_size: float,
    friction: float | None,
    params: Any,
    zones: bool,
    solve: Any,
    solve_options: Mapping[str, Any],
) -> dict[str, Any]:
    """The settings of a study, for its journal header.

    Parameters
    ----------
    bodies
        ``{subject label: body description}`` (a torso recipe or :func:`describe` of a body).
    designs
        ``{subject label: {scheme: BeltDesign}}``.
    postures
        ``(label, posture name or PostureState or None)`` pairs.
    element_size, friction, params, zones, solve, solve_options
        As given to :func:`~supportfem.study.compare_schemes`.
    """
    described = {label: describe(b) for label, b in bodies.items()}
    if len(described) > _MANY_BODIES:
        body_part: Any = {"count": len(described), "subjects": _merge(list(described.values())),
                          "digest": settings_key({"bodies": described})[:16]}
    else:
        body_part = described
    per_subject = [{scheme: design_summary(d) for scheme, d in ds.items()} for ds in designs.values()]
    return {
        "bodies": body_part,
        "designs": _merge(per_subject),
        "postures": {label: describe(p) for label, p in postures},
        "element_size": float(element_size),
        "friction": None if friction is None else float(friction),
        "comfort_params": describe(params),
        "zones": bool(zones),
        "solve": describe(solve),
        "solve_options": describe(dict(solve_options)),
    }


TORSO_FIELDS: tuple[str, ...] = ("torso_gestational_week", "torso_height", "torso_mass", "torso_resolution")


def open_study_journal(path: Path, settings: dict[str, Any], *, fresh: bool) -> Journal:
    """The study's journal at ``path``; refuses one of other settings or of the old header-less format."""
    if not fresh and path.exists() and path.stat().st_size > 0:
        with path.open(encoding="utf-8") as fh:
            first = fh.readline()
        try:
            head = json.loads(first)
        except json.JSONDecodeError:
            head = None
        if isinstance(head, dict) and "supportfem_journal" not in head and "key" in head:
            raise JournalMismatchError(
                f"{path} is a task log of an earlier supportfem without a settings header, so it cannot show "
                "which settings its results belong to. Rerun with resume=False (the command line's --fresh) to "
                "start it anew, or use another out_dir (--out).", differences=["header"])
    try:
        return Journal(path, kind="compare", settings=settings, fresh=fresh)
    except JournalMismatchError as exc:
        diffs = sorted(exc.differences, key=lambda d: "digest" in d.split(":")[0])  # readable ones first
        shown = "; ".join(diffs[:8]) + (f"; and {len(diffs) - 8} more" if len(diffs) > 8 else "")
        raise JournalMismatchError(
            f"{path} holds a study run with other settings ({shown}). Its results do not belong to this run: "
            "rerun with resume=False (the command line's --fresh) to start it anew, or use another out_dir (--out).",
            differences=diffs) from exc
