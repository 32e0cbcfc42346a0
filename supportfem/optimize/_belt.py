"""The belt design space and its objective: named variables → :class:`~supportfem.design.BeltDesign` → Q.

**Variables** (each optional: ``None`` fixes it at the base value):

* ``alpha[i,j]`` — the elastic control levels of a periodic cubic B-spline field on an
  ``(n_u, n_v)`` grid (``i`` along the loop from the back centre, ``j`` across the width from the
  bottom), bounded by ``[α_min, α_max]`` of the :class:`~supportfem.design.ManufacturingLimits`,
  with the step limit of eq. 9, ``|α_{i+1,j} − α_{i,j}| ≤ δ`` (wrapping at the seam) and
  ``|α_{i,j+1} − α_{i,j}| ≤ δ``, as rows of ``A_ub x ≤ b_ub`` — exactly the neighbour steps that
  :meth:`ElasticField.max_jump` measures and :func:`~supportfem.design.gradient_scheme` checks;
* ``prestretch`` — the closure's hoop pre-strain;
* ``front_width``, ``side_width``, ``back_width`` [m], ``dip_angle_deg`` [°] — the pattern;
* ``clearance`` [m] — the placement height: the front lower edge above the pubic symphysis.

**Independent variables.** The loop length is ``L = G_ref / (1 + prestretch)`` with a *fixed
reference girth* ``G_ref`` per body: the girth at the belt line of the *base* pattern and
placement (the line :func:`supportfem.study.default_designs` sizes the reference schemes at).
Moving the belt or widening its front changes where it sits, not how long it is cut; the
reference schemes are untouched (at the base values ``L`` equals theirs).

**Objective** (eq. 8): per solve the study's ``design_score``
``Q = λ1 Γ/Γ_ref − λ2 Π/Π_ref − λ3 Δ/Δ_ref − λ4 R/R_ref`` (:func:`supportfem.metrics.design_score`;
defaults ``λ = (1, 0.5, 0.25, 0.25)``, ``Γ_ref = 0.2``, ``Π_ref = 500 Pa``, ``Δ_ref = 2 mm``,
``R_ref = 1``, ``R`` = :func:`~supportfem.design.manufacturing_complexity`; see
:class:`~supportfem.metrics.ComfortParameters`), aggregated over the postures and bodies by the
mean or the worst case. A design whose peak pressure exceeds ``p_lim`` in any solve raises
:class:`Infeasible` with its score (``value``) and peak (``info["max_peak_kPa"]``): the search
models the score and the peak separately (:attr:`BeltObjective.outcome_constraints`), so a design
over the limit teaches it where the limit lies instead of posing as a bad score. A design that
slides or loses contact raises :class:`Infeasible` without a score; a solve that fails raises (a
failed evaluation).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from .._validation import check_array, check_choice, check_int, check_positive, check_real, fail
from ..design import BeltDesign, BeltPattern, ManufacturingLimits, Placement, gradient_scheme, uniform_scheme
from ..metrics.comfort import DEFAULT, ComfortParameters
from ..study.settings import digest
from ._search import Infeasible

__all__ = ["BeltDesignSpace", "BeltObjective"]

Range = tuple[float, float] | None
_SCALARS = ("prestretch", "front_width", "side_width", "back_width", "dip_angle_deg", "clearance")


def _range(value: Any, name: str) -> Range:
    if value is None:
        return None
    r = check_array(value, name, shape=(2,))
    if not r[0] < r[1]:
        raise fail(name, "None or a (low, high) range with low < high", value)
    return float(r[0]), float(r[1])


@dataclass(frozen=True)
class BeltDesignSpace:
    """Named design variables of a belt (see the module docstring).

    Parameters
    ----------
    fabric
        Base fabric name (:data:`supportfem.FABRICS`).
    levels
        ``(n_u, n_v)`` control grid of the elastic field (``n_u ≥ 4``, ``n_v ≥ 1``), or ``None`` for
        the uniform level 1.
    limits
        Level bounds and step limit of eq. 9.
    prestretch, front_width, side_width, back_width, dip_angle_deg, clearance
        ``(low, high)`` ranges of the scalar variables, or ``None`` to fix them at the base values.
        Defaults: pre-stretch 0.08–0.30, front width 0.12–0.20 m, dip 0–25°, clearance 0–0.05 m;
        side and back widths fixed.
    base_pattern, base_prestretch, base_placement
        The base design (fixed variables take its values; its belt line sets ``G_ref``).
    """

    fabric: str = "power_net"
    levels: tuple[int, int] | None = (4, 2)
    limits: ManufacturingLimits = field(default_factory=ManufacturingLimits)
    prestretch: Range = (0.08, 0.30)
    front_width: Range = (0.12, 0.20)
    side_width: Range = None
    back_width: Range = None
    dip_angle_deg: Range = (0.0, 25.0)
    clearance: Range = (0.0, 0.05)
    base_pattern: BeltPattern = field(default_factory=BeltPattern)
    base_prestretch: float = 0.15
    base_placement: Placement = field(default_factory=Placement)

    def __post_init__(self) -> None:
        from ..materials.library import FABRICS

        check_choice(self.fabric, "fabric", tuple(FABRICS))
        if self.levels is not None:
            lv = check_array(self.levels, "levels", shape=(2,), dtype=int)
            object.__setattr__(self, "levels", (check_int(int(lv[0]), "levels", low=4), check_int(int(lv[1]),
                                                                                                   "levels", low=1)))
        if not isinstance(self.limits, ManufacturingLimits):
            raise fail("limits", "a ManufacturingLimits", type(self.limits).__name__)
        for name in _SCALARS:
            object.__setattr__(self, name, _range(getattr(self, name), name))
        if not isinstance(self.base_pattern, BeltPattern):
            raise fail("base_pattern", "a BeltPattern", type(self.base_pattern).__name__)
        if not isinstance(self.base_placement, Placement):
            raise fail("base_placement", "a Placement", type(self.base_placement).__name__)
        object.__setattr__(self, "base_prestretch", check_real(self.base_prestretch, "base_prestretch", low=0.0,
                                                               high=1.0))
        if not self.names:
            raise fail("levels", "at least one design variable (levels or a scalar range)", None)

    # ------------------------------------------------------------------ variables
    @property
    def names(self) -> tuple[str, ...]:
        """Variable names in the order of ``x``."""
        out: list[str] = []
        if self.levels is not None:
            out += [f"alpha[{i},{j}]" for i in range(self.levels[0]) for j in range(self.levels[1])]
        return tuple(out + [n for n in _SCALARS if getattr(self, n) is not None])

    @property
    def dim(self) -> int:
        """Number of variables."""
        return len(self.names)

    def bounds(self) -> FloatArray:
        """(d, 2) ``(low, high)`` of every variable."""
        rows: list[tuple[float, float]] = []
        if self.levels is not None:
            rows += [(self.limits.alpha_min, self.limits.alpha_max)] * (self.levels[0] * self.levels[1])
        rows += [r for n in _SCALARS if (r := getattr(self, n)) is not None]
        return np.array(rows, dtype=float)

    def constraints(self) -> tuple[FloatArray, FloatArray]:
        """``(A_ub, b_ub)`` of the step limit of eq. 9: (m, d), (m,); empty without levels or with one level."""
        d = self.dim
        rows: list[FloatArray] = []
        if self.levels is not None:
            nu, nv = self.levels
            pairs = [(i * nv + j, ((i + 1) % nu) * nv + j) for i in range(nu) for j in range(nv)]
            pairs += [(i * nv + j, i * nv + j + 1) for i in range(nu) for j in range(nv - 1)]
            for a, b in pairs:
                r = np.zeros(d)
                r[a], r[b] = -1.0, 1.0
                rows += [r, -r]
        if not rows:
            return np.zeros((0, d)), np.zeros(0)
        return np.array(rows), np.full(len(rows), self.limits.delta)

    def base_x(self) -> FloatArray:
        """(d,) the base design: levels 1 (clipped to the bounds) and the base pattern's values."""
        vals: list[float] = []
        if self.levels is not None:
            one = min(max(1.0, self.limits.alpha_min), self.limits.alpha_max)
            vals += [one] * (self.levels[0] * self.levels[1])
        vals += [self._base(n) for n in _SCALARS if getattr(self, n) is not None]
        return np.asarray(np.clip(np.array(vals, dtype=float), self.bounds()[:, 0], self.bounds()[:, 1]), dtype=float)

    def _base(self, name: str) -> float:
        if name == "prestretch":
            return self.base_prestretch
        if name == "clearance":
            return self.base_placement.clearance
        return float(getattr(self.base_pattern, name))

    def values(self, x: ArrayLike) -> dict[str, float]:
        """``{name: value}`` of ``x`` (d,) plus the fixed scalars at their base values."""
        xx = check_array(x, "x", shape=(self.dim,))
        out = dict(zip(self.names, (float(v) for v in xx), strict=True))
        for n in _SCALARS:
            out.setdefault(n, self._base(n))
        return out

    # ------------------------------------------------------------------ designs
    def reference_girth(self, body: Any) -> float:
        """``G_ref`` [m]: the body's girth at the base design's belt line."""
        if not callable(getattr(body, "girth_at", None)):
            raise fail("body", "a PregnantTorso (with landmarks and girth_at)", type(body).__name__)
        z = self.base_placement.belt_height(body, self.base_pattern)
        return float(body.girth_at(z))

    def design(self, x: ArrayLike, body: Any, *, name: str = "optimized") -> BeltDesign:
        """The :class:`BeltDesign` of ``x`` (d,) sized for ``body`` (loop length from ``G_ref``)."""
        from ..materials.library import library_fabric

        v = self.values(x)
        e = v["prestretch"]
        loop = self.reference_girth(body) / (1.0 + e)
        pattern = self.base_pattern.with_(length=loop + self.base_pattern.overlap, front_width=v["front_width"],
                                          side_width=v["side_width"], back_width=v["back_width"],
                                          dip_angle_deg=v["dip_angle_deg"])
        place = Placement(clearance=v["clearance"], landmark=self.base_placement.landmark)
        fab = library_fabric(self.fabric)
        if self.levels is None:
            d = uniform_scheme(fab, pattern, e, limits=self.limits, placement=place)
        else:
            a = np.array([v[f"alpha[{i},{j}]"] for i in range(self.levels[0]) for j in range(self.levels[1])])
            d = gradient_scheme(fab, pattern, e, control_levels=a.reshape(self.levels), normalise=False,
                                limits=self.limits, placement=place)
        return BeltDesign(d.pattern, d.fabric, d.elastic_field, d.prestretch, name, d.placement)

    def describe(self) -> dict[str, Any]:
        """JSON-able description (part of a search journal's key)."""
        return {"fabric": self.fabric, "levels": None if self.levels is None else list(self.levels),
                "limits": [self.limits.alpha_min, self.limits.alpha_max, self.limits.delta],
                **{n: None if getattr(self, n) is None else list(getattr(self, n)) for n in _SCALARS},
                "base_pattern": {k: getattr(self.base_pattern, k) for k in self.base_pattern.__dataclass_fields__},
                "base_prestretch": self.base_prestretch,
                "base_placement": [self.base_placement.clearance, self.base_placement.landmark]}


@dataclass(frozen=True)
class BeltObjective:
    """``Q(x)`` of a design over postures and bodies (see the module docstring); picklable.

    Parameters
    ----------
    space
        The design space.
    subjects
        ``(gestational_week, height [m], mass [kg])`` of every body (parametric torsos); several = a
        population-robust design.
    postures
        Posture names of :data:`supportfem.study.DEFAULT_POSTURES`.
    aggregate
        ``"mean"`` or ``"worst"`` (the minimum) of Q over every body × posture.
    element_size, resolution
        Belt element size and torso resolution [m] (default the quick setting, 2.5 cm / 1 cm).
    friction
        Belt–skin friction coefficient (default the fabric's).
    params
        Comfort parameters (weights and references of Q, ``p_lim``, the peak measure).
    pressure_limit
        ``p_lim`` [Pa] of the constraint ``p_max ≤ p_lim`` (default ``params.pressure_limit``).
    solve
        The solve function (default :func:`supportfem.solve_wearing`).
    sequence
        A :class:`~supportfem.PostureSequence`: score a design by the sequence comfort of eq. 15
        through it (:mod:`._belt_motion`; ``postures`` is then not used), with ``p_max ≤ p_lim`` over
        every frame still the constraint. ``None`` (default): ``Q`` over ``postures``.
    motion_solve
        The motion function ``(design, torso, sequence, **kw) -> MotionResult`` (default
        :func:`supportfem.motion.design_motion`).
    executor
        Where the solves of *one* evaluation run (every body × posture is a task of
        :func:`~supportfem.study.compare_schemes`): ``None`` (default) one after the other in this
        process; a :class:`concurrent.futures.Executor` (e.g. :func:`supportfem.study.process_pool`)
        in parallel, so a search that evaluates one design per round still uses several cores. The
        result does not depend on it (the tasks are the same solves), so it is not part of
        :attr:`journal_key`; it is dropped when the objective is pickled (an objective sent to a
        worker of :func:`maximize`'s own executor solves serially there). Not shut down here.
    """

    space: BeltDesignSpace
    subjects: tuple[tuple[float, float, float], ...] = ((30.0, 1.63, 65.0),)
    postures: tuple[str, ...] = ("standing",)
    aggregate: Literal["mean", "worst"] = "mean"
    element_size: float = 0.025
    resolution: float = 0.01
    friction: float | None = None
    params: ComfortParameters = DEFAULT
    pressure_limit: float | None = None
    solve: Callable[..., Any] | None = None
    sequence: Any = None
    motion_solve: Callable[..., Any] | None = None
    executor: Executor | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        from ..study import DEFAULT_POSTURES

        if not isinstance(self.space, BeltDesignSpace):
            raise fail("space", "a BeltDesignSpace", type(self.space).__name__)
        subj = tuple(tuple(float(v) for v in check_array(s, "subjects", shape=(3,))) for s in self.subjects)
        if not subj:
            raise fail("subjects", "at least one (week, height, mass)", self.subjects)
        object.__setattr__(self, "subjects", subj)
        if isinstance(self.postures, str) or not self.postures:  # type: ignore[unreachable]
            raise fail("postures", "a non-empty sequence of posture names", self.postures)
        object.__setattr__(self, "postures", tuple(check_choice(p, "postures", DEFAULT_POSTURES)
                                                   for p in self.postures))
        check_choice(self.aggregate, "aggregate", ("mean", "worst"))
        check_positive(self.element_size, "element_size")
        check_real(self.resolution, "resolution", low=0.001, high=0.05)
        if self.friction is not None:
            check_real(self.friction, "friction", low=0.0)
        if not isinstance(self.params, ComfortParameters):
            raise fail("params", "a ComfortParameters", type(self.params).__name__)
        if self.pressure_limit is not None:
            check_positive(self.pressure_limit, "pressure_limit")
        if self.sequence is not None:
            from ..bodies.sequences import PostureSequence

            if not isinstance(self.sequence, PostureSequence):
                raise fail("sequence", "None or a PostureSequence", type(self.sequence).__name__)
        if self.motion_solve is not None and not callable(self.motion_solve):
            raise fail("motion_solve", "None or a callable (design, torso, sequence, **kw) -> MotionResult",
                       type(self.motion_solve).__name__)
        if self.executor is not None and not callable(getattr(self.executor, "submit", None)):
            raise fail("executor", "None or a concurrent.futures.Executor (with submit())",
                       type(self.executor).__name__)

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["executor"] = None  # a pool does not travel to a worker
        return state

    @property
    def p_lim(self) -> float:
        """``p_lim`` [Pa]."""
        return self.params.pressure_limit if self.pressure_limit is None else float(self.pressure_limit)

    @property
    def outcome_constraints(self) -> dict[str, float]:
        """``{"max_peak_kPa": p_lim [kPa]}``: the limit :func:`maximize` models as its own surrogate
        (the peak over every solve is reported in ``info`` also for a design over the limit)."""
        return {"max_peak_kPa": 1e-3 * self.p_lim}

    @property
    def journal_key(self) -> dict[str, Any]:
        """What identifies this objective in a search journal."""
        return {"belt_objective": 2, "space": self.space.describe(), "subjects": [list(s) for s in self.subjects],
                "postures": list(self.postures), "aggregate": self.aggregate, "element_size": self.element_size,
                "resolution": self.resolution, "friction": self.friction, "p_lim": self.p_lim,
                "params": repr(self.params),
                "solve": None if self.solve is None else f"{self.solve.__module__}.{self.solve.__qualname__}",
                **({} if self.sequence is None else {"sequence": digest(self.sequence), "motion_solve": _name(
                    self.motion_solve)})}

    def solves(self, x: ArrayLike) -> list[dict[str, Any]]:
        """One row per body × posture (:meth:`ComparisonTable.wide`) of the design ``x`` (d,)."""
        from ..bodies.population import SubjectParameters
        from ..study import compare_schemes

        xx = check_array(x, "x", shape=(self.space.dim,))
        subjects = [SubjectParameters(w, h, m, index=k) for k, (w, h, m) in enumerate(self.subjects)]

        def designs(body: Any) -> dict[str, BeltDesign]:
            return {"optimized": self.space.design(xx, body)}

        table = compare_schemes(subjects, designs, list(self.postures), element_size=self.element_size,
                                friction=self.friction, executor="serial" if self.executor is None else self.executor,
                                params=self.params, zones=False,
                                torso_resolution=self.resolution, solve=self.solve)
        return table.wide()

    def __call__(self, x: ArrayLike) -> tuple[float, dict[str, Any]]:
        if self.sequence is not None:
            from ._belt_motion import motion_score

            return motion_score(self, x)
        rows = self.solves(x)
        failed = [r for r in rows if r["status"] == "failed"]
        if failed:
            raise RuntimeError(f"{failed[0]['subject']}/{failed[0]['posture']}: {failed[0]['error']}")
        peak_key = "peak_pressure_kPa" if self.params.peak_measure == "peak" else "p99_pressure_kPa"
        info = _summary(rows, peak_key)
        q = [float(r["design_score"]) for r in rows]
        value = float(np.mean(q) if self.aggregate == "mean" else np.min(q))
        info["Q"] = value
        bad = [r for r in rows if r["status"] != "converged"]
        if bad:
            raise Infeasible(f"{bad[0]['posture']}: the belt does not hold ({bad[0]['status']})", info=info)
        if not info["max_peak_kPa"] <= 1e-3 * self.p_lim:  # NaN (a peak not reported): not shown to be within
            raise Infeasible(f"peak pressure {info['max_peak_kPa']:.3g} kPa above p_lim = {1e-3 * self.p_lim:.3g} kPa",
                             info=info, value=value)
        return value, info


def _name(f: Callable[..., Any] | None) -> str | None:
    return None if f is None else f"{f.__module__}.{f.__qualname__}"


_REPORTED = ("design_score", "support_force_N", "support_efficiency", "peak_pressure_kPa", "mean_pressure_kPa",
             "pressure_fluctuation_kPa", "coordination_error_mm", "comfort_index", "manufacturing_complexity",
             "iterations")


def _summary(rows: Sequence[Mapping[str, Any]], peak_key: str) -> dict[str, Any]:
    info: dict[str, Any] = {}
    for r in rows:
        tag = f"{r['subject']}/{r['posture']}"
        info[f"{tag}/status"] = r["status"]
        for k in _REPORTED:
            if k in r:
                info[f"{tag}/{k}"] = float(r[k])
    peaks = [float(r.get(peak_key, np.nan)) for r in rows]
    info["max_peak_kPa"] = float(np.max(peaks)) if np.all(np.isfinite(peaks)) else float("nan")
    info["mean_support_N"] = float(np.mean([float(r.get("support_force_N", np.nan)) for r in rows]))
    return info
