"""Surrogate search of belt designs (the ``opt`` extra: ``pip install supportfem[opt]``).

* :func:`maximize` — a constrained Latin-hypercube / Gaussian-process / UCB search of any
  function over a box with linear inequalities, batched on any executor, journalled and resumable.
* :class:`BeltDesignSpace` — named belt variables → :class:`~supportfem.design.BeltDesign`, with the
  eq. 9 limits as ``A_ub x ≤ b_ub``; :class:`BeltObjective` — the design score Q over postures and
  bodies with ``p_max ≤ p_lim``.
* :func:`fit_belt_prestretch` / :func:`fit_prestretch` — the closure setting that gives one body a
  target support within ``p_lim`` (a root find), or a clear answer why no setting does.

Importing this package needs scikit-learn; without it, :class:`~supportfem.errors.MissingDependencyError`.
The core package never imports it.
"""

from __future__ import annotations

import importlib.util

from ..errors import MissingDependencyError


def _have_sklearn() -> bool:
    try:
        return importlib.util.find_spec("sklearn") is not None
    except (ImportError, ValueError):  # a module hidden as sys.modules["sklearn"] = None
        return False


if not _have_sklearn():
    raise MissingDependencyError(
        "supportfem.optimize needs scikit-learn (the 'opt' extra): pip install supportfem[opt]")

from ._belt import BeltDesignSpace, BeltObjective  # noqa: E402
from ._benchmarks import (  # noqa: E402
    BELT_STANDIN_LIMIT,
    belt_standin,
    belt_standin_constraints,
    chain_constraints,
    hartmann6,
)
from ._fit import FitResult, fit_belt_prestretch, fit_prestretch  # noqa: E402
from ._search import Evaluation, Infeasible, OptimizeResult, maximize, search_settings  # noqa: E402

__all__ = ["BELT_STANDIN_LIMIT", "BeltDesignSpace", "BeltObjective", "Evaluation", "FitResult", "Infeasible",
           "OptimizeResult", "belt_standin", "belt_standin_constraints", "chain_constraints", "fit_belt_prestretch",
           "fit_prestretch", "hartmann6", "maximize", "search_settings"]
