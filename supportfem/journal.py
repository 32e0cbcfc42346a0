"""Run journals that resume, and result files that are never half-written.

A long study (a comparison, a motion, an optimization) appends each finished unit of work — a
task, a frame, an evaluation — to a JSON-lines journal as soon as it is done, so that an
interrupted run loses nothing and a rerun redoes only what is missing. A journal is *keyed by the
settings that determine its results*: its first line is a header with those settings, and
opening it with other settings raises :class:`~supportfem.errors.JournalMismatchError` naming
what differs (a journal never mixes runs with different settings).

File format (UTF-8, one JSON object per line)::

    {"supportfem_journal": 1, "kind": "compare", "settings": {...}, "key": "<sha256 of the settings>"}
    {...record...}
    {...record...}

Every append is flushed and ``fsync``-ed. A last line cut short by a kill is not valid JSON: it
is skipped when the journal is read (the work it recorded is redone) and the next append starts
on a fresh line. NaN and ±inf are written as ``null``.

:func:`atomic_write` writes any result file through a temporary file in the same directory and
an atomic rename, so a kill leaves either the old file or the new one, never a partial one.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any, Literal

from ._validation import fail
from ._version import __version__
from .errors import JournalMismatchError

__all__ = ["Journal", "atomic_write", "read_journal_records", "settings_key"]

_FORMAT = 1


def _clean(value: Any) -> Any:
    """``value`` with non-finite floats as ``None``, tuples as lists and numpy scalars as Python numbers."""
    if isinstance(value, Mapping):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        return _clean(value.tolist())  # numpy arrays and scalars
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def settings_key(settings: Mapping[str, Any]) -> str:
    """The SHA-256 of the settings as canonical JSON (sorted keys, non-finite floats as ``null``)."""
    text = json.dumps(_clean(settings), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _differences(old: Mapping[str, Any], new: Mapping[str, Any], prefix: str = "") -> list[str]:
    out: list[str] = []
    for name in sorted(set(old) | set(new)):
        a, b = old.get(name, "<absent>"), new.get(name, "<absent>")
        if isinstance(a, Mapping) and isinstance(b, Mapping):
            out += _differences(a, b, f"{prefix}{name}.")
        elif a != b:
            out.append(f"{prefix}{name}: {a!r} in the journal, {b!r} now")
    return out


def _umask() -> int:
    """The process's umask, read without changing it (Linux: /proc/self/status), else the usual 0o022."""
    with contextlib.suppress(OSError, ValueError):
        for line in Path("/proc/self/status").read_text(encoding="ascii").splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    return 0o022


def _file_mode(target: Path) -> int:
    """Permission bits for a file written to ``target``: those of the file it replaces, else 0o666 & ~umask."""
    try:
        return target.stat().st_mode & 0o7777
    except FileNotFoundError:
        return 0o666 & ~_umask()


@contextlib.contextmanager
def atomic_write(path: str | Path, mode: Literal["w", "wb"] = "w") -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path`` for writing; on success it replaces ``path`` atomically.

    The new file gets the permissions of the file it replaces, or those of a newly created file
    (``0o666`` less the process's umask). On an exception the temporary file is removed and ``path``
    is left as it was.
    """
    if mode not in ("w", "wb"):
        raise fail("mode", "'w' or 'wb'", mode)
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        fh: IO[Any] = os.fdopen(fd, "w", encoding="utf-8", newline="") if mode == "w" else os.fdopen(fd, "wb")
        with fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _file_mode(target))
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def read_journal_records(path: str | Path) -> list[dict[str, Any]]:
    """The records of the journal file at ``path`` without checking its settings (for reading a run
    that is not resumed): a missing file gives ``[]``; the header and a line cut by a kill are skipped."""
    p = Path(path)
    if not p.exists():
        return []
    out: list[dict[str, Any]] = []
    with p.open(encoding="utf-8") as fh:
        for line in fh:
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(rec, dict) and "supportfem_journal" not in rec:
                out.append(rec)
    return out


class Journal:
    """An append-only JSON-lines journal of one run, keyed by the run's settings.

    Parameters
    ----------
    path
        The journal file. Its directory is created if missing.
    kind
        What the run is (``"compare"``, ``"motion"``, ``"optimize"``, ...): part of the key.
    settings
        Everything that determines the results (JSON-serialisable: numbers, strings, lists,
        mappings). The package version is added as ``supportfem_version``. A journal opened with
        other settings than its header's is refused.
    fresh
        Start the journal anew (an existing file is replaced) instead of resuming it.

    Raises
    ------
    JournalMismatchError
        When ``path`` holds a journal of another kind or with other settings (the message lists
        every difference and suggests ``fresh=True`` or another path).
    """

    def __init__(self, path: str | Path, *, kind: str, settings: Mapping[str, Any], fresh: bool = False) -> None:
        if not isinstance(kind, str) or not kind:
            raise fail("kind", "a non-empty string", kind)
        if not isinstance(settings, Mapping):
            raise fail("settings", "a mapping of the run's settings", type(settings).__name__)
        self.path = Path(path)
        self.kind = kind
        self.settings: dict[str, Any] = {"supportfem_version": __version__, **_clean(settings)}
        self.key = settings_key({"kind": kind, "settings": self.settings})
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if fresh and self.path.exists():
            self.path.unlink()
        header = self._read_header()
        if header is None:
            self._start()
        elif header.get("key") != self.key:
            stored = header.get("settings")
            old: Mapping[str, Any] = stored if isinstance(stored, Mapping) else {}
            diffs = _differences({"kind": header.get("kind"), **old}, {"kind": kind, **self.settings})
            raise JournalMismatchError(
                f"The journal {self.path} was written by a run with other settings "
                f"({'; '.join(diffs) or 'an unreadable header'}). Start it anew (fresh=True, --fresh) "
                "or use another output directory.",
                differences=diffs,
            )

    def _read_header(self) -> dict[str, Any] | None:
        if not self.path.exists() or self.path.stat().st_size == 0:
            return None
        with self.path.open(encoding="utf-8") as fh:
            first = fh.readline()
        try:
            header = json.loads(first)
        except json.JSONDecodeError:
            header = None
        if not isinstance(header, dict) or header.get("supportfem_journal") != _FORMAT:
            if first.endswith("\n") or self.path.stat().st_size > len(first.encode("utf-8")):
                raise JournalMismatchError(
                    f"{self.path} is not a supportfem journal (its first line is no journal header). "
                    "Start it anew (fresh=True, --fresh) or use another output directory.",
                    differences=["header"],
                )
            return None  # a header cut by a kill before anything else was written
        return header

    def _start(self) -> None:
        header = {"supportfem_journal": _FORMAT, "kind": self.kind, "settings": self.settings, "key": self.key}
        with atomic_write(self.path) as fh:
            fh.write(json.dumps(header, sort_keys=True) + "\n")

    def records(self) -> list[dict[str, Any]]:
        """Every complete record after the header, in order (a line cut by a kill is skipped)."""
        return read_journal_records(self.path)

    def append(self, record: Mapping[str, Any]) -> None:
        """Append ``record`` as one line, flushed and fsync-ed before returning."""
        line = json.dumps(_clean(dict(record)))
        with self.path.open("rb+") as raw:
            raw.seek(0, os.SEEK_END)
            if raw.tell() > 0:
                raw.seek(-1, os.SEEK_END)
                if raw.read(1) != b"\n":
                    raw.write(b"\n")  # close the line a kill left open: that record is lost, not merged
            raw.write((line + "\n").encode("utf-8"))
            raw.flush()
            os.fsync(raw.fileno())

    def __repr__(self) -> str:
        return f"Journal({str(self.path)!r}, kind={self.kind!r}, key={self.key[:12]}…)"
