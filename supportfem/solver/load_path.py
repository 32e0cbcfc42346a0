"""The load path of a wearing solve: contact continuation (held at donning), hold release, end-load ramp.

:func:`run_load_path` solves a :class:`~.steps.LoadStepEnergy` step after step from a start
state: each step fixes a contact factor (the law scaled by it), a fraction of the end loads and a
fraction of the donning hold released; a step that fails is bisected. See
:mod:`~supportfem.solver.problem` for the physics of the steps.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np

from .._typing import BoolArray, FloatArray
from ..errors import ConvergenceError, ExtrapolationWarning
from ..materials.contact_law import NormalContactLaw
from .contact import ContactEvaluation
from .hold import ColumnHold, pattern_columns
from .linsolve import get_linear_solver
from .newton import NewtonOptions, NewtonOutcome, newton
from .options import LoadPath, WearingOptions
from .progress import _Reporter as ProgressReporter
from .result import WearingStatus
from .steps import LoadStepEnergy, at_coulomb_limit, coulomb_fixed_point, mean_drift

__all__ = ["LoadPathRun", "Step", "plan_steps", "run_load_path"]

#: stall iterations of the settle (donned-state) solve before it hands over to the fixed point: a
#: faceted or posed surface can hold Newton above the final tolerance there
SETTLE_STALL = 8


@dataclass(frozen=True)
class Step:
    """One load step: the factor on the contact law, the fraction of the end loads, and the fraction
    of the donning hold released (the band is held while ``release < 0``)."""

    contact: float
    load: float
    release: float


@dataclass
class LoadPathRun:
    """What :func:`run_load_path` did: the final state ``x`` (3n,) [m] and how it got there."""

    x: FloatArray
    status: WearingStatus
    solved: tuple[ContactEvaluation, float]  # the last equilibrium's evaluation and max|r| / force scale
    last_reason: str
    settle_residual: float
    iterations: int
    history: list[float]
    load_steps: int
    reference: FloatArray  # (n, 3) positions the drift is measured from: the donned state once released


def plan_steps(cont: list[float], *, held: bool, friction: float, load_steps: int, has_loads: bool) -> list[Step]:
    """The steps: the contact continuation (held, for a held donning), then the hold released or the
    loads ramped in ``load_steps`` steps. Without friction a hold is let go in one step (the problem is
    path independent)."""
    ramp = [j / load_steps for j in range(1, load_steps + 1)]
    if held:  # closed bands: no end loads
        return [Step(c, 1.0, -1.0) for c in cont] + [Step(1.0, 1.0, r) for r in (ramp if friction > 0 else [1.0])]
    lramp = ramp if has_loads else [1.0]
    return [Step(c, lramp[0], 1.0) for c in cont] + [Step(1.0, r, 1.0) for r in lramp[1:]]


def _bisected(done: Step, step: Step, *, has_loads: bool, holding: bool) -> Step:
    """The step half way (geometrically for the contact factor) from ``done`` to ``step``."""
    if step.contact < 1.0 or done.contact < 1.0:
        mid_c = float(np.sqrt(done.contact * step.contact)) if done.contact > 0 else 0.3 * step.contact
    else:
        mid_c = 1.0
    mid_l = 0.5 * (done.load + step.load) if has_loads else step.load
    mid_r = step.release if holding else 0.5 * (max(done.release, 0.0) + step.release)
    return Step(mid_c, mid_l, mid_r)


def run_load_path(
    problem: LoadStepEnergy, x0: FloatArray, *, cont: list[float], held: bool, continuing: bool,
    free: BoolArray, f_start: FloatArray, f_ext: FloatArray, friction: float, vertical: FloatArray,
    hold_stiffness: float, trust: float, drift_limit: float, load_path: LoadPath, options: WearingOptions,
    report: ProgressReporter,
) -> LoadPathRun:
    """Solve ``problem`` from ``x0`` (n, 3) [m] along the load path; the state of ``problem.contact``
    (its anchors, set by the caller) is updated step by step.

    ``cont``: the contact factors; ``held``: a held donning (closed band, fresh start);
    ``continuing``: a start from a previous equilibrium; ``f_start`` / ``f_ext`` (3n,) [N]: the loads
    at the start and at the end of the ramp.
    """
    mu, o = friction, options
    kernel, nodal, pattern = problem.kernel, problem.contact, problem.kernel.pattern
    base_law: NormalContactLaw = nodal.law
    solve = get_linear_solver(o.linear_solver)
    mass = np.repeat(kernel.node_area, 3)
    newton_options = NewtonOptions(rtol=o.rtol, max_iterations=o.max_iterations,
                                   line_search="residual" if mu > 0 else "energy", trust_step=o.trust_step,
                                   shift_memory=o.shift_memory)
    has_loads = bool(np.any(f_ext != f_start))
    queue = plan_steps(cont, held=held, friction=mu, load_steps=load_path.load_steps, has_loads=has_loads)
    columns = pattern_columns(pattern.points, pattern.triangles) if held else np.zeros(0, dtype=np.int64)
    f_hold = np.zeros(3 * len(x0))
    reference = x0.copy()

    def drift(xf: FloatArray) -> str:
        report.iteration()  # called after every accepted Newton step
        if problem.hold is not None:
            return ""
        return "sliding" if mean_drift(problem.last, xf, reference) > drift_limit else ""

    x = x0.ravel().copy()
    settle_residual = float("nan")
    solved: tuple[ContactEvaluation, float] | None = None
    last_reason = ""
    history: list[float] = []
    iterations = 0
    status: WearingStatus = "converged"
    done = Step(1.0 if continuing else 0.0, 0.0, -1.0 if held else 1.0)
    bisections = 0
    step_index = 0
    # trial states inside the iterations may stretch the fabric beyond its curves; only the
    # final state is checked against the curves' extrapolation policy (below)
    with warnings.catch_warnings(), report.running(total=len(queue)):
        warnings.simplefilter("ignore", ExtrapolationWarning)
        while queue:
            step = queue[0]
            holding = step.release < 0.0
            if holding and problem.hold is None:
                problem.hold = ColumnHold(columns, kernel.node_area, vertical, x0, hold_stiffness)
            if not holding and problem.hold is not None:
                # let go: the hands' forces become dead loads that are ramped down to zero
                _, f_h = problem.hold.forces(x.reshape(-1, 3))
                f_hold = f_h.ravel()
                problem.hold = None
                nodal.reset_anchors(x.reshape(-1, 3))
                reference = x.reshape(-1, 3).copy()
            nodal.friction = 0.0 if holding else mu
            nodal.law = base_law if step.contact == 1.0 else base_law.scaled(step.contact)
            problem.f_ext = f_start + (f_ext - f_start) * step.load + (1.0 - max(step.release, 0.0)) * f_hold
            final = len(queue) == 1
            # the settled (donned) state is friction's reference: solved to the final tolerance,
            # else friction locks its residual imbalance in
            settled = holding and len(queue) > 1 and queue[1].release >= 0.0
            opts = replace(newton_options, accept_rtol=o.accept_rtol) if final else replace(
                newton_options, rtol=max(o.rtol, o.intermediate_rtol))
            if holding:
                opts = replace(opts, line_search="energy")
            elif held:
                # letting go only shifts a settled equilibrium: no taut predictor (see NewtonOptions)
                opts = replace(opts, predictor=False)
            if mu > 0.0 and not holding and np.isfinite(trust):
                opts = replace(opts, max_step=trust)
            if 0.0 < done.contact < step.contact and (step.load, step.release) == (done.load, done.release):
                # a later continuation step only stiffens the contact of an equilibrium: its relaxed
                # elements are where they belong
                opts = replace(opts, predictor=False)
            ctol = o.coulomb_rtol if final else max(o.coulomb_rtol, o.intermediate_rtol)
            out = NewtonOutcome(x, False, 0, [], "")
            if settled:
                # to the final tolerance where the body allows it (a faceted or posed surface can
                # stall Newton above it: then the intermediate tolerance, as for any other step)
                out = newton(problem, x, free=free, mass=mass, solve=solve, stop=drift,
                             options=replace(opts, rtol=o.rtol, stall_iterations=SETTLE_STALL))
                settle_residual = out.history[-1] if out.history else 0.0
                if not out.converged:
                    iterations += out.iterations
                    history.extend(out.history)
                    if out.history and out.history[-1] < out.history[0]:
                        x = out.x  # closer than the start: go on from there
            if not out.converged:
                out = coulomb_fixed_point(problem, x, free, mass, solve, opts, drift, ctol, mu)
                if settled and out.history:
                    settle_residual = out.history[-1]
            iterations += out.iterations
            history.extend(out.history)
            if out.reason == "sliding":
                x = out.x
                status = "sliding"
                break
            if not out.converged:
                if (bisections >= load_path.max_bisections and mu > 0.0 and not holding and problem.last is not None
                        and at_coulomb_limit(problem.last, o.slide_fraction)):
                    # no static equilibrium and (nearly) the whole contact zone at the Coulomb limit
                    x = out.x
                    status = "sliding"
                    break
                if bisections >= load_path.max_bisections:
                    raise ConvergenceError(
                        f"Newton failed in load step {step_index} (contact factor {step.contact:g}, load factor "
                        f"{step.load:g}, hold released {max(step.release, 0.0):g}): {out.reason}; residual "
                        f"{out.history[-1] if out.history else float('nan'):.3e} N.",
                        residual_history=out.history,
                        load_step=step_index,
                        remedy="try more load steps (load_steps, a longer continuation), a smaller contact "
                        "stiffness, a finer element_size, or check that the belt can rest on the body.",
                    )
                bisections += 1
                queue.insert(0, _bisected(done, step, has_loads=has_loads, holding=holding))
                continue
            x = out.x
            _, r_step, _, f_step = problem.evaluate(x, tangent=False, first=False)
            assert problem.last is not None
            # the equilibrium as solved; re-evaluated after the commit below, the smoothed friction
            # law would give the slipping nodes φ(φ(r)) instead of φ(r) of their limit
            solved = (problem.last, float(np.max(np.abs(r_step[free]), initial=0.0)) / f_step)
            last_reason = out.reason
            nodal.commit(x.reshape(-1, 3), problem.last)
            done = step
            queue.pop(0)
            step_index += 1
            report.step({"step": step_index, "contact_factor": step.contact, "load_factor": step.load,
                         "hold_released": max(step.release, 0.0), "iterations": out.iterations,
                         "residual": out.history[-1] if out.history else 0.0}, remaining=len(queue))

    kernel.law.energy_derivatives(kernel.cauchy_green(x.reshape(-1, 3)))  # warns if the final state extrapolates
    if solved is None or status == "sliding":
        _, r_final, _, f_scale = problem.evaluate(x, tangent=False, first=False)
        assert problem.last is not None
        solved = (problem.last, float(np.max(np.abs(r_final[free]), initial=0.0)) / f_scale)
    return LoadPathRun(x=x, status=status, solved=solved, last_reason=last_reason, settle_residual=settle_residual,
                       iterations=iterations, history=history, load_steps=step_index, reference=reference)
