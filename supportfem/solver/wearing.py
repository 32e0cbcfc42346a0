"""Wear a belt on a body: :func:`solve_wearing`, the one-call form of :class:`~.problem.WearingProblem`.

``solve_wearing(band, fabric, body, physics=..., load_path=..., options=...)`` builds the problem
and solves it; every field of the three records may instead be given as a keyword
(:class:`WearSettings`: ``friction=0.3``, ``rtol=1e-8``, ``load_steps=6``, ...). The physics of the
steps is described in :mod:`~supportfem.solver.problem`.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import fields
from typing import TYPE_CHECKING, Any, TypedDict

from numpy.typing import ArrayLike

from .._validation import check_array, fail
from ..bodies.analytic import Body
from ..design.mesh import Band, PatternMesh
from ..design.wearing import Clamp, Donning, ElasticFieldLike, EndCondition, EndLoad, WearingPhysics
from ..materials.contact_law import NormalContactLaw
from ..materials.fabric import Fabric
from .discrete import PatternLike, element_levels, pattern_mesh
from .linsolve import LinearSolverName
from .options import LoadPath, TrustStep, WearingOptions
from .problem import WearingProblem
from .progress import ProgressCallback
from .result import WearingResult

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = ["Clamp", "Donning", "ElasticFieldLike", "EndLoad", "PatternLike", "WearSettings", "element_levels",
           "pattern_mesh", "solve_wearing", "split_settings"]


class WearSettings(TypedDict, total=False):
    """Keyword shorthand for the fields of :class:`WearingPhysics`, :class:`LoadPath` and
    :class:`WearingOptions` (see those for meaning and units)."""

    friction: float | None
    height: float
    elastic_field: ElasticFieldLike | None
    contact: NormalContactLaw | None
    tangential_stiffness: float | None
    ends: Sequence[EndCondition] | None
    donning: Donning
    vertical: ArrayLike
    continuation: Sequence[float] | None
    load_steps: int
    max_bisections: int
    linear_solver: LinearSolverName
    rtol: float
    accept_rtol: float
    intermediate_rtol: float
    max_iterations: int
    coulomb_rtol: float
    trust_radius: float | None
    max_drift: float | None
    slide_fraction: float
    trust_step: TrustStep
    shift_memory: bool
    initial_state: WearingResult | None  # deprecated: start=
    initial_positions: ArrayLike | None  # deprecated: start=


_RECORDS: tuple[tuple[str, type[Any]], ...] = (
    ("physics", WearingPhysics), ("load_path", LoadPath), ("options", WearingOptions))


def split_settings(
    settings: Mapping[str, Any], *, physics: WearingPhysics | None = None, load_path: LoadPath | None = None,
    options: WearingOptions | None = None,
) -> tuple[WearingPhysics, LoadPath, WearingOptions]:
    """The three records of ``settings`` (:class:`WearSettings` keys) and the records given.

    Raises :class:`InvalidInputError` naming a key that is no field of any record, or one whose
    record is also given as an object.
    """
    given: dict[str, Any] = {"physics": physics, "load_path": load_path, "options": options}
    owner = {f.name: name for name, kind in _RECORDS for f in fields(kind)}
    parts: dict[str, dict[str, Any]] = {name: {} for name, _ in _RECORDS}
    for key, value in settings.items():
        if key not in owner:
            raise fail(key, f"a setting of solve_wearing (one of {sorted(owner)})", f"{key}={value!r}")
        record = owner[key]
        if given[record] is not None:
            raise fail(key, f"given once: in '{record}' or as a keyword, not both", f"{key}={value!r}")
        parts[record][key] = value
    out = []
    for name, kind in _RECORDS:
        obj = given[name]
        if obj is not None and not isinstance(obj, kind):
            raise fail(name, f"a {kind.__name__} or None", type(obj).__name__)
        out.append(obj if obj is not None else kind(**parts[name]))
    return out[0], out[1], out[2]


def solve_wearing(
    band: Band | PatternMesh | PatternLike,
    fabric: Fabric,
    body: Body,
    *,
    physics: WearingPhysics | None = None,
    element_size: float = 0.01,
    load_path: LoadPath | None = None,
    options: WearingOptions | None = None,
    start: WearingResult | ArrayLike | None = None,
    progress: bool | ProgressCallback | None = None,
    **settings: Unpack[WearSettings],
) -> WearingResult:
    """Wear ``band`` made of ``fabric`` on ``body`` and return the static equilibrium.

    Parameters
    ----------
    band
        A :class:`~supportfem.design.mesh.Band`, a belt pattern with ``mesh(element_size)``,
        or an already meshed :class:`PatternMesh`.
    fabric
        The fabric (membrane law).
    body
        The body surface; its ``tissue`` (if it has one) is the default contact law.
    physics, load_path, options
        :class:`~supportfem.design.wearing.WearingPhysics` (friction, height, elastic field,
        contact, ends, donning), :class:`~.options.LoadPath` (continuation, load steps,
        bisections) and :class:`~.options.WearingOptions` (linear solver, tolerances, trust
        radius, sliding criteria); ``None``: built from ``settings``, else the defaults.
    element_size
        Target element size [m] of the pattern mesh (ignored for a ready :class:`PatternMesh`).
    start
        Where to start: ``None`` (the automatic placement), a previous :class:`WearingResult` on
        the same pattern (its positions, friction anchors and end loads; loads ramped from its
        loads to ``ends``, no contact continuation, no hold) or (n, 3) positions [m].
    progress
        ``True``: a progress bar (tqdm, on stderr) of the load steps; a callable is called as
        ``progress("load step", info)`` after every load step; ``None`` / ``False``: silent.
    **settings
        Any field of the three records by name (:class:`WearSettings`), for a record not given
        as an object. ``initial_state=`` / ``initial_positions=`` are the deprecated names of ``start``.

    Returns
    -------
    WearingResult

    Raises
    ------
    InvalidInputError
        For invalid arguments (an unknown setting, a setting given twice).
    ConvergenceError
        When a load step fails after all bisections (with residual history and a remedy).
    """
    loose: dict[str, Any] = dict(settings)
    old = {k: loose.pop(k) for k in ("initial_state", "initial_positions") if k in loose}
    old = {k: v for k, v in old.items() if v is not None}
    for key in old:
        warnings.warn(f"solve_wearing({key}=...) is deprecated: use start=", DeprecationWarning, stacklevel=2)
    if len(old) + (start is not None) > 1:
        raise fail("start", "one start (start, initial_state or initial_positions), not several", sorted(old))
    phys, path, opts = split_settings(loose, physics=physics, load_path=load_path, options=options)
    problem = WearingProblem(band, fabric, body, physics=phys, element_size=element_size, load_path=path,
                             options=opts)
    n = problem.n_nodes
    if "initial_state" in old:
        state = old["initial_state"]
        if not isinstance(state, WearingResult) or state.positions.shape != (n, 3):
            raise fail("initial_state", f"a WearingResult on the same pattern ({n} nodes)", type(state).__name__)
        start = state
    elif "initial_positions" in old:
        start = check_array(old["initial_positions"], "initial_positions", shape=(n, 3))
    return problem.solve(start=start, progress=progress)
