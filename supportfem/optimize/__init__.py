"""Surrogate search of belt designs (the ``opt`` extra: ``pip install supportfem[opt]``).

* :func:`maximize` — a constrained Latin-hypercube / Gaussian-process / UCB search of any
  function over a box with linear inequalities, batched on any executor, journalled and resumable.

Importing this package needs scikit-learn; without it, :class:`~supportfem.errors.MissingDependencyError`.
The core package never imports it.
"""

from __future__ import annotations

from ..errors import MissingDependencyError

try:
    import sklearn  # noqa: F401
except ImportError as exc:  # pragma: no cover - exercised by a test that hides sklearn
    raise MissingDependencyError(
        "supportfem.optimize needs scikit-learn (the 'opt' extra): pip install supportfem[opt]"
    ) from exc

from ._benchmarks import chain_constraints, hartmann6
from ._search import Evaluation, Infeasible, OptimizeResult, maximize, search_settings

__all__ = ["Evaluation", "Infeasible", "OptimizeResult", "chain_constraints", "hartmann6", "maximize",
           "search_settings"]
