"""Progress of a solve: a caller's callback, an opt-in tqdm bar, or nothing.

:func:`progress_reporter` turns the ``progress`` argument of
:func:`~supportfem.solver.wearing.solve_wearing` into a reporter the solve tells about every
accepted Newton step (:meth:`_Reporter.iteration`) and every converged load step
(:meth:`_Reporter.step`). ``progress=True`` draws a tqdm bar on stderr — the load steps done out
of those planned (a bisected step adds one), with the Newton iterations so far and the last
step's residual; a callable gets ``progress("load step", info)`` after every load step;
``None`` / ``False`` reports nothing (the library prints nothing unless asked).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from .._validation import fail
from ..errors import MissingDependencyError

__all__ = ["ProgressCallback", "progress_reporter"]

ProgressCallback = Callable[[str, dict[str, Any]], None]


class _Reporter:
    """Where a solve's progress goes (see the module docstring)."""

    def __init__(self, callback: ProgressCallback | None, bar: bool, description: str) -> None:
        self.callback = callback
        self.want_bar = bar
        self.description = description
        self.bar: Any = None
        self.iterations = 0  # Newton iterations of the finished load steps
        self.live = 0  # accepted Newton steps of the load step in progress
        self.residual = float("nan")
        self._shown = 0.0

    @contextmanager
    def running(self, *, total: int) -> Iterator[_Reporter]:
        """The span of the solve's load steps (``total`` planned); the bar, if any, lives inside it."""
        if self.want_bar:
            try:
                from tqdm import tqdm  # type: ignore[import-untyped]
            except ImportError as exc:  # pragma: no cover - tqdm is a runtime dependency
                raise MissingDependencyError(
                    "progress=True needs tqdm: pip install tqdm (a dependency of supportfem)") from exc
            import os
            import shutil
            import sys

            try:  # a terminal that reports a zero size (some ptys) would hide tqdm's bar
                cols, rows = os.get_terminal_size(sys.stderr.fileno())
            except (AttributeError, OSError, ValueError):
                cols = rows = 0
            fallback = shutil.get_terminal_size()
            size: dict[str, Any] = ({"dynamic_ncols": True} if cols > 0 and rows > 0
                                    else {"ncols": fallback.columns, "nrows": fallback.lines})
            self.bar = tqdm(total=total, desc=self.description, unit="step", file=sys.stderr, leave=True, **size)
        try:
            yield self
        finally:
            if self.bar is not None:
                self.bar.close()
                self.bar = None

    def _postfix(self) -> str:
        text = f"Newton {self.iterations + self.live}"
        if self.residual == self.residual:  # not NaN
            text += f", |r| {self.residual:.2e} N"
        return text

    def iteration(self) -> None:
        """One accepted Newton step."""
        if self.bar is None:
            return
        self.live += 1
        now = time.monotonic()
        if now - self._shown >= float(self.bar.mininterval):
            self._shown = now
            self.bar.set_postfix_str(self._postfix(), refresh=True)

    def step(self, info: dict[str, Any], *, remaining: int) -> None:
        """A converged load step (``info`` as the callback gets it; ``remaining`` steps still queued)."""
        if self.callback is not None:
            self.callback("load step", info)
        if self.bar is None:
            return
        self.iterations += int(info.get("iterations", 0))
        self.live = 0
        self.residual = float(info.get("residual", float("nan")))
        self.bar.total = self.bar.n + 1 + remaining
        self.bar.set_postfix_str(self._postfix(), refresh=False)
        self._shown = time.monotonic()
        self.bar.update(1)


def progress_reporter(progress: object, *, description: str = "solve_wearing") -> _Reporter:
    """The reporter for a ``progress`` argument: ``True`` (tqdm bar on stderr), a callable, ``None``/``False``."""
    if progress is None or progress is False:
        return _Reporter(None, False, description)
    if progress is True:
        return _Reporter(None, True, description)
    if callable(progress):
        return _Reporter(progress, False, description)
    raise fail("progress", "True (a progress bar), False/None (silent) or a callable progress(event, info)",
               type(progress).__name__)
