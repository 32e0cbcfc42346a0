"""Newton's method with an adaptive shift and a line search.

Each iteration solves ``(K + c M) Δx = −r`` on the free dofs, where ``M`` is the lumped
(reference-area) mass and ``c ≥ 0`` an adaptive *shift* (Levenberg–Marquardt): it removes the
free modes of a slack ring, of a frictionless band that may rotate about a symmetric body or
of a sliding strap, and it is raised when the factorisation fails or the step is not a
descent direction, lowered after every full step so the quadratic rate returns. Because the
residual ``r`` itself is never shifted, the converged state is the true equilibrium.

Line search: the energy (Armijo) for conservative problems, the residual norm when friction
makes the problem non-conservative; a residual decrease is always accepted, and it is the only
test where the predicted energy change is below the energy's round-off (:data:`ENERGY_NOISE`),
where the energy test is noise. A first iteration whose *predictor* tangent (``first=True``)
gives no descent or no acceptable step is redone with the true tangent before the shift is raised.

Non-finite values: a NaN or an infinity in the energy, the residual, the tangent or the force
scale of the start state or of an accepted iterate stops the solve at once with a
:class:`~supportfem.errors.NonFiniteError` (a :class:`~supportfem.errors.ConvergenceError`) naming
the quantity and the iteration. A *trial* state of the line search that is not finite is
rejected like any other failed trial (the step is halved); if no step is then accepted, the
failure reason names the non-finite quantity. A non-finite Newton step (from the linear solver)
is treated like a failed factorisation (the shift is raised).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np
import scipy.sparse as sp

from .._typing import BoolArray, FloatArray
from ..errors import NonFiniteError
from .linsolve import LinearSolveError, LinearSolver
from .options import ACCEPT_STALL, ENERGY_NOISE, SHIFT_MEMORY, LineSearch, NewtonOptions

__all__ = ["ACCEPT_STALL", "ENERGY_NOISE", "LineSearch", "NewtonOptions", "NewtonOutcome", "NonlinearProblem",
           "newton", "non_finite", "proximal_newton"]

class NonlinearProblem(Protocol):
    """What :func:`newton` needs."""

    def evaluate(
        self, x: FloatArray, *, tangent: bool, first: bool
    ) -> tuple[float, FloatArray, sp.csr_matrix | None, float]:
        """``(energy, residual, tangent, force_scale)`` at flat dofs ``x``."""
        ...


@dataclass
class NewtonOutcome:
    """Result of :func:`newton`."""

    x: FloatArray
    converged: bool
    iterations: int
    history: list[float] = field(default_factory=list)
    reason: str = ""


Evaluation = tuple[float, FloatArray, "sp.csr_matrix | None", float]


def non_finite(energy: float, residual: FloatArray, tangent: sp.csr_matrix | None, scale: float) -> str:
    """The first non-finite quantity of an evaluation, as a phrase (``""`` if all are finite)."""
    if not math.isfinite(energy):
        return f"the energy ({energy})"
    if not bool(np.isfinite(residual).all()):
        i = int(np.argmax(~np.isfinite(residual)))
        return f"the residual (dof {i}, node {i // 3}: {residual[i]})"
    if tangent is not None and not bool(np.isfinite(tangent.data).all()):
        j = int(np.argmax(~np.isfinite(tangent.data)))
        row = int(np.searchsorted(tangent.indptr, j, side="right")) - 1
        return f"the tangent (row {row}, node {row // 3}: {tangent.data[j]})"
    if not math.isfinite(scale):
        return f"the force scale ({scale})"
    return ""


def _quantity(phrase: str) -> str:
    """``"residual"`` from ``"the residual (dof 3, …)"``."""
    return phrase.removeprefix("the ").split(" (")[0]


def _checked(problem: NonlinearProblem, x: FloatArray, *, tangent: bool, first: bool, where: str,
             iteration: int) -> Evaluation:
    """``problem.evaluate`` that raises :class:`NonFiniteError` (naming ``where``) on NaN or inf."""
    try:
        out = problem.evaluate(x, tangent=tangent, first=first)
    except NonFiniteError as exc:
        if exc.iteration >= 0:
            raise
        message = str(exc).split(" Remedy:")[0]
        raise NonFiniteError(f"{message.rstrip('.')} ({where}).", quantity=exc.quantity, iteration=iteration,
                             remedy=exc.remedy) from exc
    what = non_finite(*out)
    if what:
        raise NonFiniteError(
            f"Non-finite value in {what} {where}.", quantity=_quantity(what), iteration=iteration,
            remedy="check the material law, the body and the loads for NaN or inf (a law evaluated outside its "
            "domain, a body queried far from its surface).",
        )
    return out


def _trial(problem: NonlinearProblem, x: FloatArray, *, tangent: bool, iteration: int,
           alpha: float) -> tuple[Evaluation | None, str]:
    """A line-search trial: ``(evaluation, "")``, or ``(None, why)`` if it is not finite."""
    try:
        out = _checked(problem, x, tangent=tangent, first=False, iteration=iteration,
                       where=f"at a trial state (step length {alpha:g}) of Newton iteration {iteration}")
    except NonFiniteError as exc:
        return None, str(exc).split(" Remedy:")[0]
    return out, ""


def newton(
    problem: NonlinearProblem,
    x0: FloatArray,
    *,
    free: BoolArray,
    mass: FloatArray,
    solve: LinearSolver,
    options: NewtonOptions,
    stop: Callable[[FloatArray], str] | None = None,
) -> NewtonOutcome:
    """Solve ``r(x) = 0`` on the ``free`` dofs from ``x0`` (see module docstring).

    ``stop(x)`` is called after every accepted step; a non-empty string ends the iteration
    with that reason (used to detect sliding).
    """
    x = np.array(x0, dtype=float)
    history: list[float] = []
    shift = options.initial_shift
    first = options.predictor
    energy, r, k, scale = _checked(problem, x, tangent=True, first=first, iteration=0,
                                   where="at the start state of the Newton solve")
    size = float(np.max(np.abs(x), initial=0.0))
    best = np.inf
    best_it = 0
    accept = _Acceptable(history)
    all_free = bool(np.all(free))
    full_steps = True  # was the last step a full one (then the next trial evaluates the tangent too)
    failed: list[tuple[int, float]] = []  # (iteration, shift) of shifts that failed (shift_memory)
    for it in range(1, options.max_iterations + 1):
        assert k is not None
        kf = k if all_free else k[free][:, free]
        diag = np.abs(kf.diagonal())
        # roundoff floor: a residual cannot be computed more accurately than ε·|K|·|x|
        floor = 16.0 * np.finfo(float).eps * float(np.max(diag, initial=0.0)) * size
        rn = float(np.max(np.abs(r[free]), initial=0.0))
        history.append(rn)
        if rn <= options.rtol * scale + floor:
            return NewtonOutcome(x, True, it - 1, history, "converged")
        if options.accept_rtol is not None and accept.record(x, rn, it, options.accept_rtol * scale + floor):
            return accept.outcome(it - 1)
        if rn < 0.9 * best:
            best, best_it = rn, it
        elif options.stall_iterations > 0 and it - best_it >= options.stall_iterations:
            return NewtonOutcome(x, False, it - 1, history, "stagnation")
        mf = mass[free]
        base = float(np.mean(diag)) / float(np.mean(mf)) if np.mean(diag) > 0 else 1.0
        accepted = False
        trust: list[tuple[float, float]] = []  # (shift, longest nodal step) tried in this iteration (secant)
        while not accepted:
            c = shift * base
            try:
                dx_free = solve(_shifted(kf, c * mf), -r[free])
                if not bool(np.isfinite(dx_free).all()):
                    raise LinearSolveError("non-finite Newton step")
            except LinearSolveError:
                shift *= 1e3
                if shift > options.max_shift:
                    return accept.finish(x, it, "singular tangent")
                continue
            dx = np.zeros_like(x)
            dx[free] = dx_free
            if options.max_step is not None and shift < options.max_shift:
                longest = float(np.max(np.linalg.norm(dx.reshape(-1, 3), axis=1), initial=0.0))
                if options.trust_step == "secant":
                    retry = _secant_shift(trust, shift, longest, options.max_step)
                    if retry is not None:
                        shift = retry
                        continue
                    if longest > options.max_step:
                        dx *= options.max_step / longest
                elif longest > options.max_step:
                    if options.trust_step == "scale":
                        dx *= options.max_step / longest
                    else:
                        shift = max(shift * 10.0, 1e-8)
                        continue
            slope = float(r @ dx)
            if options.line_search == "energy" and slope >= 0.0 and first:
                first = False
                _, _, k, _ = _checked(problem, x, tangent=True, first=False, iteration=it,
                                      where=f"in the true tangent of Newton iteration {it}")
                assert k is not None
                kf = k if all_free else k[free][:, free]
                continue
            if options.line_search == "energy" and slope >= 0.0:
                failed.append((it, shift))
                shift = max(shift * 100.0, 1e-6)
                if shift > options.max_shift:
                    return accept.finish(x, it, "no descent direction")
                continue
            alpha = 1.0
            r2 = float(np.linalg.norm(r[free]))
            bad_trial = ""
            for _ in range(options.backtracks + 1):
                xt = x + alpha * dx
                # after an accepted full step, expect another: evaluate the tangent with the trial
                # (saves the re-evaluation at the new iterate; wasted only if the step is cut)
                with_k = alpha == 1.0 and full_steps
                trial, why = _trial(problem, xt, tangent=with_k, iteration=it, alpha=alpha)
                if trial is None:
                    bad_trial = why  # rejected like any failed trial: halve the step
                    alpha *= 0.5
                    continue
                e_t, r_t, k_t, scale_t = trial
                bad_trial = ""
                r2_t = float(np.linalg.norm(r_t[free]))
                if options.line_search == "energy":
                    # the energy decides only where its predicted change stands above its round-off;
                    # near convergence (a predicted change of ~1e-20 J on ~1 J) it is noise that accepts
                    # every other step, whatever it does to the residual
                    informative = -alpha * slope > ENERGY_NOISE * max(abs(energy), abs(e_t))
                    ok = (informative and e_t <= energy + 1e-4 * alpha * slope) or r2_t < (1.0 - 1e-4 * alpha) * r2
                else:
                    ok = r2_t < (1.0 - 1e-4 * alpha) * r2
                if ok:
                    accepted = True
                    break
                alpha *= 0.5
            if not accepted:
                if first:
                    # the predictor tangent gave no acceptable step: fall back to the true tangent
                    first = False
                    _, _, k, _ = _checked(problem, x, tangent=True, first=False, iteration=it,
                                          where=f"in the true tangent of Newton iteration {it}")
                    assert k is not None
                    kf = k if all_free else k[free][:, free]
                    continue
                failed.append((it, shift))
                shift = max(shift * 100.0, 1e-6)
                if shift > options.max_shift:
                    why = f"line search failed ({bad_trial})" if bad_trial else "line search failed"
                    return accept.finish(x, it, why)
        x = x + alpha * dx
        if alpha == 1.0:
            kept = shift
            shift = max(shift * 0.1, 1e-14)
            if options.shift_memory:
                recent = [s for i, s in failed if it - i < SHIFT_MEMORY]
                shift = max(shift, min(2.0 * max(recent, default=0.0), kept))
        first = False
        if alpha == 1.0 and k_t is not None:
            energy, r, k, scale = e_t, r_t, k_t, scale_t
        else:
            energy, r, k, scale = _checked(problem, x, tangent=True, first=first, iteration=it,
                                           where=f"at the iterate accepted in Newton iteration {it}")
        full_steps = alpha == 1.0
        if stop is not None:
            why = stop(x)
            if why:
                history.append(float(np.max(np.abs(r[free]), initial=0.0)))
                return NewtonOutcome(x, False, it, history, why)
    history.append(float(np.max(np.abs(r[free]), initial=0.0)))
    return accept.finish(x, options.max_iterations, "maximum iterations")


def _secant_shift(tried: list[tuple[float, float]], shift: float, longest: float, radius: float) -> float | None:
    """The next shift to try so that the longest nodal step is about ``0.9 radius`` (``None``: keep this step).

    A step longer than ``radius`` is re-solved with a ten times larger shift until one is inside; an
    inside step shorter than half the radius after a rejected one is refined by a secant in
    ``(log shift, log length)`` between the largest shift outside and the smallest inside (at most
    four solves in all; a step still outside then is scaled back by the caller).
    """
    tried.append((shift, longest))
    over = [t for t in tried if t[1] > radius]
    under = [t for t in tried if t[1] <= radius]
    if longest <= radius and (not over or longest >= 0.5 * radius or len(tried) > 3):
        return None
    if longest > radius and (not under or len(tried) > 3):
        return None if len(tried) > 3 else max(shift * 10.0, 1e-8)
    s_o, l_o = max(over, key=lambda t: t[0])  # the largest shift still outside
    s_u, l_u = min(under, key=lambda t: t[0])  # the smallest shift inside
    if s_u <= s_o or l_o <= l_u or s_o <= 0.0:
        return None
    slope = (math.log(s_u) - math.log(s_o)) / (math.log(l_u) - math.log(l_o))
    return math.exp(math.log(s_o) + slope * (math.log(0.9 * radius) - math.log(l_o)))


class _Acceptable:
    """The best iterate whose residual is below ``accept_rtol · F`` (see :class:`NewtonOptions`)."""

    def __init__(self, history: list[float]) -> None:
        self.history = history
        self.x: FloatArray | None = None
        self.rn = np.inf
        self.it = 0

    def record(self, x: FloatArray, rn: float, it: int, threshold: float) -> bool:
        """Keep ``x`` if ``rn ≤ threshold`` and it is the best so far; whether to accept now."""
        if rn > threshold:
            return self.x is not None and it - self.it >= ACCEPT_STALL
        if rn < 0.9 * self.rn:
            self.x, self.rn, self.it = x.copy(), rn, it
            return False
        return it - self.it >= ACCEPT_STALL

    def outcome(self, iterations: int) -> NewtonOutcome:
        assert self.x is not None
        self.history.append(self.rn)
        return NewtonOutcome(self.x, True, iterations, self.history, "converged to accept_rtol")

    def finish(self, x: FloatArray, iterations: int, reason: str) -> NewtonOutcome:
        """The accepted iterate if there is one, else the failure ``reason`` at ``x``."""
        if self.x is not None:
            return self.outcome(iterations)
        return NewtonOutcome(x, False, iterations, self.history, reason)


def _shifted(k: sp.csr_matrix, shift: FloatArray) -> sp.csr_matrix:
    """``k + diag(shift)`` with ``k``'s sparsity pattern when it holds the whole diagonal.

    Keeping the pattern lets the linear solvers reuse their ordering / symbolic analysis.
    """
    n = k.shape[0]
    rows = np.repeat(np.arange(n), np.diff(k.indptr))
    pos = np.flatnonzero(k.indices == rows)
    if len(pos) != n:
        return (k + sp.diags(shift)).tocsr()
    out = k.copy()
    out.data[pos] += shift
    return out


class _Proximal:
    """``problem`` plus the proximal term ``(c/2) |x − x_a|²_M`` (a damped pseudo-time step)."""

    def __init__(self, problem: NonlinearProblem, mass: FloatArray) -> None:
        self.problem = problem
        self.mass = mass
        self.c = 0.0
        self.anchor: FloatArray | None = None

    def evaluate(
        self, x: FloatArray, *, tangent: bool, first: bool
    ) -> tuple[float, FloatArray, sp.csr_matrix | None, float]:
        e, r, k, scale = self.problem.evaluate(x, tangent=tangent, first=first)
        assert self.anchor is not None
        d = x - self.anchor
        e = e + 0.5 * self.c * float(np.sum(self.mass * d * d))
        r = r + self.c * self.mass * d
        if k is not None:
            k = (k + sp.diags(self.c * self.mass)).tocsr()
        return e, r, k, scale


def proximal_newton(
    problem: NonlinearProblem,
    x0: FloatArray,
    *,
    free: BoolArray,
    mass: FloatArray,
    solve: LinearSolver,
    options: NewtonOptions,
    stop: Callable[[FloatArray], str] | None = None,
    start: float = 1e-1,
    factor: float = 0.1,
    levels: int = 12,
) -> NewtonOutcome:
    """Proximal-point continuation: the fallback when plain Newton fails on a load step.

    Solves ``r(x) + c M (x − x_a) = 0`` by Newton for a decreasing sequence of relative shifts
    ``c`` (``start``, ``start·factor``, …), re-anchoring ``x_a`` at each solution — a heavily
    damped pseudo-time march that moves the belt gently through stick–slip, wrinkling and contact
    changes — and finishes with an unshifted Newton solve. ``stop`` may end it (sliding).
    """
    prox = _Proximal(problem, mass)
    x = np.array(x0, dtype=float)
    _, _, k, _ = _checked(problem, x, tangent=True, first=True, iteration=0,
                          where="at the start state of the proximal continuation")
    assert k is not None
    diag = np.abs(k.diagonal()[free])
    base = float(np.mean(diag)) / float(np.mean(mass[free])) if np.mean(diag) > 0 else 1.0
    history: list[float] = []
    iterations = 0
    rel = start
    inner = replace(options, rtol=max(options.rtol, 1e-8))
    for _ in range(levels):
        prox.c = rel * base
        prox.anchor = x.copy()
        out = newton(prox, x, free=free, mass=mass, solve=solve, options=inner, stop=stop)
        iterations += out.iterations
        history.extend(out.history)
        if out.reason == "sliding":
            return NewtonOutcome(out.x, False, iterations, history, "sliding")
        if not out.converged:
            rel *= 10.0
            if rel > 1e3:
                return NewtonOutcome(x, False, iterations, history, "proximal continuation failed")
            continue
        x = out.x
        rel *= factor
        if rel < 1e-9:
            break
    out = newton(problem, x, free=free, mass=mass, solve=solve, options=options, stop=stop)
    iterations += out.iterations
    history.extend(out.history)
    return NewtonOutcome(out.x, out.converged, iterations, history, out.reason)
