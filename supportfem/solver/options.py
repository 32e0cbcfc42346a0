"""The load path and the solver options of a wearing solve, and the constants behind their defaults.

:class:`LoadPath` says how the loads are applied (contact continuation, load steps, bisections);
:class:`WearingOptions` how each step is solved and judged (linear solver, Newton tolerances,
the trust radius, when a belt counts as sliding). Both are frozen and validated on construction.
The scales the solver derives from the element size ``h`` [m] and the fabric's reference modulus
``Y`` [N/m] are named here too.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._validation import check_choice, check_int, check_positive, check_real, fail
from .linsolve import DEFAULT_LINEAR_SOLVER, LINEAR_SOLVERS, LinearSolverName

__all__ = [
    "ACCEPT_RTOL",
    "ACCEPT_STALL",
    "BACKTRACKS",
    "COULOMB_RTOL",
    "DEFAULT_CONTINUATION",
    "DRIFT_MIN",
    "DRIFT_WIDTH_FRACTION",
    "ENERGY_NOISE",
    "FORCE_FLOOR",
    "INITIAL_SHIFT",
    "INTERMEDIATE_RTOL",
    "LINEAR_SOLVER",
    "LOAD_STEPS",
    "MAX_BISECTIONS",
    "MAX_ITERATIONS",
    "MAX_SHIFT",
    "PREDICTOR_DEPTH",
    "RTOL",
    "SHIFT_MEMORY",
    "SHIFT_MEMORY_ON",
    "SLIDE_FRACTION",
    "TRUST_RADIUS",
    "TRUST_STEP",
    "TRUST_STEPS",
    "LineSearch",
    "LoadPath",
    "NewtonOptions",
    "TrustStep",
    "WearingOptions",
]

# ---- load path ------------------------------------------------------------------------------
#: contact-law factors of the first steps when the law names none: a stiff penalty applied at once
#: to a band lying on the surface with no pressure yet fails, two decades of stiffening do not
DEFAULT_CONTINUATION: tuple[float, ...] = (1e-2, 1e-1, 1.0)
#: steps the end loads are ramped in and the donning hold is released in: enough for friction
#: to take over the hold's share gradually, few enough to keep a solve a handful of Newton solves
LOAD_STEPS = 4
#: halvings of a failing load step before it is given up (a step of 1/16 of the ramp)
MAX_BISECTIONS = 4

# ---- Newton and the Coulomb fixed point --------------------------------------------------------
#: final tolerance on max|r| relative to the force scale: equilibrium near round-off of the forces
RTOL = 1e-10
#: fallback tolerance once the residual stalls above RTOL (the noise floor of contact on a faceted
#: body is ~1e-9–1e-8 of the force scale); a result accepted at it says so in its final_step
ACCEPT_RTOL = 1e-6
#: tolerance of the intermediate load steps: their states are only starts of the next step
INTERMEDIATE_RTOL = 1e-5
#: Newton iterations per load step (per solve of the fixed point)
MAX_ITERATIONS = 60
#: relative change of the Coulomb limits μ A p below which the frozen-limit fixed point has converged
COULOMB_RTOL = 1e-6
#: a direct sparse solver (robust for the indefinite shifted tangents of slack and sliding belts):
#: PARDISO where pypardiso is installed (the ``fast`` extra), else SuperLU — see
#: :data:`~supportfem.solver.linsolve.DEFAULT_LINEAR_SOLVER`
LINEAR_SOLVER: LinearSolverName = DEFAULT_LINEAR_SOLVER
#: trust radius of a frictional Newton step as a fraction of h: a step along a nearly free sliding
#: mode is kept within the element it starts in
TRUST_RADIUS = 0.25

#: the first Newton shift relative to mean diag K / mean M: small enough not to slow a well-posed
#: solve, large enough to make the tangent of a slack ring (free rigid modes) factorisable
INITIAL_SHIFT = 1e-8
#: relative shift beyond which Newton gives up: the step is then a gradient step of negligible length
MAX_SHIFT = 1e4
#: step halvings of the line search before the shift is raised (a step of 1/256 is no Newton step)
BACKTRACKS = 8
#: the merit function of the line search: the energy (Armijo) or the residual norm
LineSearch = Literal["energy", "residual"]
#: how a Newton step longer than the trust radius is handled (see :class:`NewtonOptions`)
TrustStep = Literal["shift", "scale", "secant"]
#: the choices of :data:`TrustStep`
TRUST_STEPS: tuple[TrustStep, ...] = ("shift", "scale", "secant")
#: iterations a shift that failed (no descent, no acceptable step) bounds the lowering of the shift
SHIFT_MEMORY = 3
#: the trust-step handling of the wearing load steps (:class:`WearingOptions`): the ×10 shift rule.
#: ``"secant"`` (a step of ~0.9 of the radius) takes fewer iterations on most sliding belts but can end
#: a mirror-symmetric wear in an asymmetric equilibrium (CHANGELOG)
TRUST_STEP: TrustStep = "shift"
#: whether the wearing load steps remember the shift that failed (:class:`WearingOptions`)
SHIFT_MEMORY_ON = False


#: relative round-off of a problem energy (a sum of many terms): below ``ENERGY_NOISE · |E|`` a
#: predicted energy change is not tested, the line search then asks for a smaller residual
ENERGY_NOISE = 64.0 * float(np.finfo(float).eps)

#: iterations without a new minimum after which a residual below ``accept_rtol`` is accepted
ACCEPT_STALL = 8

# ---- outcome criteria --------------------------------------------------------------------------
#: mean tangential drift, as a fraction of the band's width, beyond which the belt is "sliding"
DRIFT_WIDTH_FRACTION = 0.5
#: smallest drift limit [m]: a narrow strap is not called sliding for a drift of less than 2 cm
DRIFT_MIN = 0.02
#: fraction of the contact nodes at the Coulomb limit for which a step that cannot be solved is
#: reported as sliding (no static equilibrium) instead of a failure
SLIDE_FRACTION = 0.9

# ---- scales derived from h and Y ---------------------------------------------------------------
#: depth of the stick predictor of the contact, in h: a node this close to the surface is
#: predicted to touch in the first iteration of a step
PREDICTOR_DEPTH = 1e-3
#: floor of the force scale, in Y h [N]: the convergence test of a state with no force yet
#: (a band laid on the body) is relative to a force far below any fabric force
FORCE_FLOOR = 1e-9


@dataclass(frozen=True)
class NewtonOptions:
    """Tolerances and limits of :func:`newton`.

    Attributes
    ----------
    rtol
        Converged when ``max|r_free| ≤ rtol · F`` with ``F`` the problem's force scale [N].
    max_iterations
        Per call (one load step).
    line_search
        ``"energy"`` or ``"residual"``.
    initial_shift
        Relative shift ``c / (mean diag K / mean M)`` at the first iteration.
    max_shift
        Give up beyond this relative shift.
    backtracks
        Step halvings of the line search before the shift is raised instead.
    stall_iterations
        If > 0, give up ("stagnation") when the residual has not reached a new minimum for this
        many iterations (0 = off: by default a stalling solve runs to ``max_iterations``).
    predictor
        Whether the first iteration uses the problem's *predictor* tangent (``first=True``). Right
        for a load step that starts from a slack or unloaded state; wrong for a step that only
        tightens or slightly changes an equilibrium, whose relaxed elements are already where they
        belong (the taut predictor then flips them all taut and Newton spends iterations finding
        the wrinkled set again).
    accept_rtol
        If set (≥ ``rtol``): once the residual is below ``accept_rtol · F``, an iteration that then
        fails — no new minimum for :data:`ACCEPT_STALL` iterations, the iteration limit, a failed
        line search — returns the best iterate below it as converged (reason
        ``"converged to accept_rtol"``) instead of failing. For residuals that have a noise floor
        above ``rtol · F`` (contact on a triangulated body).
    max_step
        If set: a trust radius [m] on the nodal step. A Newton step that would move a node (three
        consecutive dofs) further than this is re-solved with a ten times larger shift — a
        Levenberg–Marquardt trust region in the mass metric — until it does not, or the shift
        reaches ``max_shift``. For problems with nearly free modes far from the solution (a belt
        sliding along the body), whose plain Newton steps run along those modes for many element
        sizes.
    trust_step
        How a step longer than ``max_step`` is handled: ``"shift"`` re-solves it with a ten times
        larger shift (above); ``"scale"`` scales the step back so that its longest nodal move is
        ``max_step`` (same direction, no re-solve, the shift kept); ``"secant"`` looks for the shift
        whose step is about ``0.9 max_step`` long (×10 until inside, then a secant in log shift – log
        length, at most four solves; a step still outside is scaled back).
    shift_memory
        If true, the shift is not lowered after a full step below twice the largest shift that gave
        no descent direction or no acceptable step in the last :data:`SHIFT_MEMORY` iterations (a
        memory of the last working shift; ``False``: lowered ×0.1 after every full step).
    """

    rtol: float = RTOL
    max_iterations: int = MAX_ITERATIONS
    line_search: LineSearch = "energy"
    initial_shift: float = INITIAL_SHIFT
    max_shift: float = MAX_SHIFT
    backtracks: int = BACKTRACKS
    stall_iterations: int = 0
    predictor: bool = True
    accept_rtol: float | None = None
    max_step: float | None = None
    trust_step: TrustStep = "shift"
    shift_memory: bool = False


@dataclass(frozen=True)
class LoadPath:
    """How the loads of a wearing solve are applied.

    Attributes
    ----------
    continuation
        Factors the contact law is scaled by in the first load steps (positive, the last 1);
        ``None``: the law's own ``continuation`` if it has one (the penalty: ``(1e-2, 1e-1, 1)``;
        the soft tissue needs none: ``(1,)``), else :data:`DEFAULT_CONTINUATION`.
    load_steps
        Steps the end loads are ramped in, and the donning hold released in.
    max_bisections
        How often a failing load step may be halved.
    """

    continuation: tuple[float, ...] | None = None
    load_steps: int = LOAD_STEPS
    max_bisections: int = MAX_BISECTIONS

    def __post_init__(self) -> None:
        if self.continuation is not None:
            c: object = self.continuation
            if isinstance(c, (str, bytes)) or not isinstance(c, (Sequence, np.ndarray)):
                raise fail("continuation", "a sequence of positive factors ending with 1", c)
            factors = tuple(check_positive(f, "continuation") for f in c)
            if not factors or abs(factors[-1] - 1.0) > 1e-12:
                raise fail("continuation", "a sequence of positive factors ending with 1", c)
            object.__setattr__(self, "continuation", factors)
        object.__setattr__(self, "load_steps", check_int(self.load_steps, "load_steps", low=1))
        object.__setattr__(self, "max_bisections", check_int(self.max_bisections, "max_bisections", low=0))


@dataclass(frozen=True)
class WearingOptions:
    """How each load step of a wearing solve is solved and its outcome judged.

    Attributes
    ----------
    linear_solver
        Sparse solver of the Newton systems (:data:`~supportfem.solver.linsolve.LINEAR_SOLVERS`).
    rtol
        Newton tolerance of the final load step on ``max|r_free|`` relative to the force scale.
    accept_rtol
        Fallback tolerance (≥ ``rtol``) of the final step when Newton stalls above ``rtol``.
    intermediate_rtol
        Tolerance of the intermediate load steps (and of the Coulomb limits there).
    max_iterations
        Newton iterations per solve.
    coulomb_rtol
        With friction: the Coulomb limits are iterated until they change by less than this
        (relative to the largest limit).
    trust_radius
        With friction: largest nodal Newton step [m] of the first solve of a frictional load
        step (``None``: :data:`TRUST_RADIUS` times the element size; ``inf``: unlimited).
    max_drift
        Mean tangential displacement [m] of the contact nodes beyond which the belt is reported
        as ``"sliding"`` (``None``: :data:`DRIFT_WIDTH_FRACTION` of the band's width, at least
        :data:`DRIFT_MIN`).
    slide_fraction
        With friction, a load step that still fails after all bisections while at least this
        fraction of the contact nodes is at the Coulomb limit ends the solve as ``"sliding"``. That
        says no equilibrium was found, not that none exists: a belt at the friction limit can have
        one that more bisections (:class:`LoadPath`) reach.
    trust_step, shift_memory
        How the Newton solves of the load steps handle a step longer than the trust radius and
        lower their shift (:class:`NewtonOptions`). The default is the plain ×10 / ×0.1 shift rule;
        ``trust_step="secant", shift_memory=True`` chooses the shift by a secant so that the step is
        about 0.9 of the radius and lets a shift that failed bound the lowering for
        :data:`SHIFT_MEMORY` iterations: fewer Newton iterations on most sliding belts, but on a
        mirror-symmetric body it can end in an asymmetric equilibrium.
    """

    linear_solver: LinearSolverName = LINEAR_SOLVER
    rtol: float = RTOL
    accept_rtol: float = ACCEPT_RTOL
    intermediate_rtol: float = INTERMEDIATE_RTOL
    max_iterations: int = MAX_ITERATIONS
    coulomb_rtol: float = COULOMB_RTOL
    trust_radius: float | None = None
    max_drift: float | None = None
    slide_fraction: float = SLIDE_FRACTION
    trust_step: TrustStep = TRUST_STEP
    shift_memory: bool = SHIFT_MEMORY_ON

    def __post_init__(self) -> None:
        check_choice(self.linear_solver, "linear_solver", LINEAR_SOLVERS)
        check_choice(self.trust_step, "trust_step", TRUST_STEPS)
        if not isinstance(self.shift_memory, (bool, np.bool_)):
            raise fail("shift_memory", "True or False", self.shift_memory)
        object.__setattr__(self, "shift_memory", bool(self.shift_memory))
        rtol = check_real(self.rtol, "rtol", low=0.0, high=1e-2, low_inclusive=False)
        object.__setattr__(self, "rtol", rtol)
        object.__setattr__(self, "accept_rtol", check_real(self.accept_rtol, "accept_rtol", low=rtol, high=1e-2))
        object.__setattr__(self, "intermediate_rtol", check_real(
            self.intermediate_rtol, "intermediate_rtol", low=0.0, high=1e-2, low_inclusive=False))
        object.__setattr__(self, "max_iterations", check_int(self.max_iterations, "max_iterations", low=1))
        object.__setattr__(self, "coulomb_rtol", check_real(
            self.coulomb_rtol, "coulomb_rtol", low=0.0, high=1e-2, low_inclusive=False))
        t = self.trust_radius
        if t is not None and not (isinstance(t, (int, float, np.floating)) and t == float("inf")):
            object.__setattr__(self, "trust_radius", check_positive(t, "trust_radius"))
        if self.max_drift is not None:
            object.__setattr__(self, "max_drift", check_positive(self.max_drift, "max_drift"))
        object.__setattr__(self, "slide_fraction", check_real(self.slide_fraction, "slide_fraction", low=0.0,
                                                              high=1.0))

    def trust(self, element_size: float) -> float:
        """The trust radius [m] for element size ``element_size`` [m] (``inf``: unlimited)."""
        return TRUST_RADIUS * element_size if self.trust_radius is None else float(self.trust_radius)

    def drift_limit(self, width: float) -> float:
        """The drift [m] beyond which a band of ``width`` [m] is sliding."""
        return max(DRIFT_WIDTH_FRACTION * width, DRIFT_MIN) if self.max_drift is None else float(self.max_drift)
