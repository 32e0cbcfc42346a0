"""The report's optional dependencies, imported on first use (``pip install supportfem[report]``)."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

from ..errors import MissingDependencyError

__all__ = ["dash", "plotly"]


def plotly() -> Any:
    """``plotly`` with its ``graph_objects``, ``subplots`` and ``offline`` modules, or a MissingDependencyError."""
    try:
        import plotly as pl  # type: ignore[import-untyped]
        import plotly.graph_objects as go  # type: ignore[import-untyped]
        import plotly.offline as off  # type: ignore[import-untyped]
        import plotly.subplots as sp  # type: ignore[import-untyped]
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            "The HTML report needs plotly, which is not installed. Install it with: pip install supportfem[report]"
        ) from exc
    return SimpleNamespace(version=pl.__version__, graph_objects=go, subplots=sp, offline=off)


def dash() -> Any:
    """The ``dash`` module, or a MissingDependencyError naming the extra."""
    try:
        import dash as d
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            "The design explorer needs dash, which is not installed. Install it with: pip install supportfem[report]"
        ) from exc
    return d
