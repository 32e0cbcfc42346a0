"""One load step of a worn belt: the nonlinear problem and its frictional solve.

:class:`LoadStepEnergy` is membrane + contact (+ the donning hold) − external work as a
:class:`~supportfem.solver.newton.NonlinearProblem`; :func:`coulomb_fixed_point` solves a load step
with Coulomb friction as a fixed point of frozen-limit (Tresca) energy minimisations, and
:func:`newton_or_proximal` is Newton with the proximal continuation as its fallback.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .._typing import FloatArray
from ..errors import NonFiniteError
from .anderson import AndersonAcceleration
from .contact import ContactEvaluation, NodalContact
from .hold import ColumnHold
from .inertia import InertialStep
from .kernel import MembraneKernel
from .linsolve import LinearSolver
from .newton import NewtonOptions, NewtonOutcome, newton, proximal_newton

#: updates of the Coulomb limits after which the frozen-limit fixed point gives up (then Newton on the
#: Coulomb residual decides)
COULOMB_MAX_UPDATES = 30
#: inner Newton tolerance while the limits still move: this fraction of the last relative change of the
#: limits (in units of the force scale) — no solve much tighter than the limits it is solved for ...
INNER_FRACTION = 1e-2
#: ... and never looser than this (the inner solves must stay near the equilibrium path)
INNER_RTOL_MAX = 1e-3

__all__ = ["COULOMB_MAX_UPDATES", "LoadStepEnergy", "at_coulomb_limit", "coulomb_fixed_point", "mean_drift",
           "newton_or_proximal"]



class LoadStepEnergy:
    """Membrane + contact (+ donning hold) − external work, as a :class:`~.newton.NonlinearProblem`.

    ``inertia``, when set, adds the incremental potential of an implicit time step
    (:class:`~.inertia.InertialStep`: inertial and damping forces and their constant tangent).
    """

    def __init__(self, kernel: MembraneKernel, contact: NodalContact, f_ext: FloatArray, floor: float) -> None:
        self.kernel = kernel
        self.contact = contact
        self.f_ext = f_ext
        self.floor = floor
        self.hold: ColumnHold | None = None
        self.inertia: InertialStep | None = None
        self.last: ContactEvaluation | None = None

    def evaluate(
        self, x: FloatArray, *, tangent: bool, first: bool
    ) -> tuple[float, FloatArray, sp.csr_matrix | None, float]:
        xs = x.reshape(-1, 3)
        m = self.kernel.evaluate(xs, tangent=tangent, predictor=first)
        c = self.contact.evaluate(xs, tangent=tangent, stick_predictor=first)
        self.last = c
        energy = m.energy + c.energy - float(self.f_ext @ x)
        r = m.residual + c.residual - self.f_ext
        if self.hold is not None:
            e_h, f_h = self.hold.forces(xs)
            energy += e_h
            r = r - f_h.ravel()
        if self.inertia is not None:
            e_i, f_i = self.inertia.forces(x)
            energy += e_i
            r = r + f_i
        k = None
        if tangent:
            assert m.tangent is not None and c.tangent_blocks is not None
            k = m.tangent  # fresh from the kernel: the node blocks go into its data in place
            self.kernel.add_node_blocks(k, c.tangent_blocks)
            if self.hold is not None:
                k = (k + self.hold.matrix).tocsr()
            if self.inertia is not None:
                k = self.inertia.add_tangent(k)
        scale = max(float(np.max(m.force_scale)), float(np.max(np.abs(self.f_ext))), self.floor)
        if not (np.isfinite(energy) and np.isfinite(scale) and bool(np.isfinite(r).all())
                and (k is None or bool(np.isfinite(k.data).all()))):
            raise _which_part(m.energy, m.residual, m.tangent, c, self.f_ext)
        return energy, r, k, scale


def _first_bad(a: FloatArray) -> int:
    return int(np.argmax(~np.isfinite(a)))


def _which_part(
    m_energy: float, m_residual: FloatArray, m_tangent: sp.csr_matrix | None, c: ContactEvaluation,
    f_ext: FloatArray,
) -> NonFiniteError:
    """The error naming the first non-finite part of a :class:`LoadStepEnergy` evaluation."""
    what, quantity = "the donning hold's forces", "hold force"
    if not np.isfinite(m_energy):
        what, quantity = f"the membrane energy ({m_energy})", "membrane energy"
    elif not np.all(np.isfinite(m_residual)):
        i = _first_bad(m_residual)
        what, quantity = f"the membrane residual (node {i // 3}: {m_residual[i]})", "membrane residual"
    elif not np.all(np.isfinite(c.normal_force)):
        i = _first_bad(c.normal_force)
        what, quantity = f"the contact force (normal force of node {i}: {c.normal_force[i]})", "contact force"
    elif not np.all(np.isfinite(c.friction_force)):
        i = _first_bad(c.friction_force.ravel()) // 3
        what, quantity = f"the contact force (friction force of node {i})", "contact force"
    elif not np.all(np.isfinite(c.residual)):
        i = _first_bad(c.residual)
        what, quantity = f"the contact force (residual of node {i // 3}: {c.residual[i]})", "contact force"
    elif not np.isfinite(c.energy):
        what, quantity = f"the contact energy ({c.energy})", "contact energy"
    elif not np.all(np.isfinite(f_ext)):
        what, quantity = "the external loads", "external load"
    elif c.tangent_blocks is not None and not np.all(np.isfinite(c.tangent_blocks)):
        bad_node = ~np.all(np.isfinite(c.tangent_blocks.reshape(len(c.tangent_blocks), -1)), axis=1)
        what, quantity = f"the contact tangent (node {int(np.argmax(bad_node))})", "contact tangent"
    elif m_tangent is not None and not np.all(np.isfinite(m_tangent.data)):
        # (the kernel's matrix, holding the contact blocks too: those were finite)
        what, quantity = "the membrane tangent", "membrane tangent"
    return NonFiniteError(
        f"Non-finite value in {what}.", quantity=quantity,
        remedy="check the material law (a curve or law returning NaN), the body (a query returning NaN far "
        "from its surface) and the loads.",
    )


def newton_or_proximal(
    problem: LoadStepEnergy, x: FloatArray, free: NDArray[np.bool_], mass: FloatArray, solve: LinearSolver,
    opts: NewtonOptions, stop: Callable[[FloatArray], str],
) -> NewtonOutcome:
    """:func:`~.newton.newton` from ``x``; if it fails (other than by sliding), the proximal-point
    continuation :func:`~.newton.proximal_newton` from ``x`` instead, with both iteration counts."""
    out = newton(problem, x, free=free, mass=mass, solve=solve, options=opts, stop=stop)
    if out.converged or out.reason == "sliding":
        return out
    prox = proximal_newton(problem, x, free=free, mass=mass, solve=solve, options=opts, stop=stop)
    return NewtonOutcome(prox.x, prox.converged, out.iterations + prox.iterations, out.history + prox.history,
                         prox.reason)


def coulomb_fixed_point(
    problem: LoadStepEnergy, x: FloatArray, free: NDArray[np.bool_], mass: FloatArray, solve: LinearSolver,
    opts: NewtonOptions, stop: Callable[[FloatArray], str], tol: float, mu: float, max_outer: int = COULOMB_MAX_UPDATES,
    anderson: int = 0,
) -> NewtonOutcome:
    """One load step; with friction, Coulomb's law as a fixed point of frozen-limit problems.

    With the Coulomb limits ``L_i = μ A_i p_i`` frozen at their values at the start, friction
    has a potential (a regularised Tresca problem): the step is an energy minimisation, solved
    by Newton with the energy line search and a symmetric tangent. The limits are then updated
    to the new normal forces and the step re-solved from there, until the largest change of a
    limit is below ``tol`` times the largest limit — the state then satisfies Coulomb's law to
    that accuracy. If the fixed point fails or reports sliding, the step is retried from its
    start by Newton on the Coulomb residual itself (residual line search), which then decides.

    ``anderson`` > 0 extrapolates the limits from that many previous updates
    (:class:`~.anderson.AndersonAcceleration`); the default 0 is the plain fixed point.
    """
    contact = problem.contact
    if contact.friction <= 0.0:
        return newton_or_proximal(problem, x, free, mass, solve, opts, stop)
    x_start = x
    _, _, _, scale = problem.evaluate(x, tangent=False, first=False)
    assert problem.last is not None
    contact.frozen_limit = mu * problem.last.normal_force
    iterations, history = 0, []
    out = NewtonOutcome(x, False, 0, [], "no iteration")
    change = 1.0
    mixer = AndersonAcceleration(depth=anderson)
    try:
        for _ in range(max_outer):
            # inexact inner solves while the limits still move; the last one to the full tolerance
            lmax = float(np.max(contact.frozen_limit))
            inner = max(opts.rtol, min(INNER_FRACTION * change * lmax / scale, INNER_RTOL_MAX)) if change > tol \
                else opts.rtol
            eopts = replace(opts, line_search="energy", rtol=inner)
            if iterations > 0:
                # re-solves from an equilibrium with updated limits: no predictor, and no trust radius
                # (it guards the first solve's path from the last step's equilibrium; on re-solves that
                # must still slide the belt it only slows them)
                eopts = replace(eopts, predictor=False, max_step=None)
            out = newton_or_proximal(problem, x, free, mass, solve, eopts, stop)
            iterations += out.iterations
            history.extend(out.history)
            if not out.converged:
                break
            x = out.x
            if change <= tol:  # limits settled and the equilibrium solved tightly
                break
            _, _, _, scale = problem.evaluate(x, tangent=False, first=False)
            new = mu * problem.last.normal_force
            change = float(np.max(np.abs(new - contact.frozen_limit))) / max(float(np.max(new)), 1e-300)
            # the last solve (change ≤ tol) takes the limits of its own start, not an extrapolation
            contact.frozen_limit = mixer.step(contact.frozen_limit, new) if change > tol else new
        else:
            out = NewtonOutcome(x, False, 0, [], "Coulomb fixed point did not converge")
    finally:
        contact.frozen_limit = None
    if not out.converged:
        # fall back to Newton on the Coulomb residual itself (residual line search) from the start;
        # also when the frozen limits said "sliding": limits frozen at the last state lag behind a
        # growing load (a capstan strap pulled harder presses harder), so only this decides
        plain = newton_or_proximal(problem, x_start, free, mass, solve, opts, stop)
        return NewtonOutcome(plain.x, plain.converged, iterations + plain.iterations, history + plain.history,
                             plain.reason)
    return NewtonOutcome(out.x, out.converged, iterations, history, out.reason)


def mean_drift(ev: ContactEvaluation | None, x: FloatArray, reference: FloatArray) -> float:
    """Norm [m] of the mean tangential displacement of the touching nodes of ``ev`` from
    ``reference`` (n, 3) at flat positions ``x`` (0 without contact)."""
    if ev is None:
        return 0.0
    touching = ev.normal_force > 0.0
    if not np.any(touching):
        return 0.0
    d = x.reshape(-1, 3)[touching] - reference[touching]
    nrm = ev.query.normal[touching]
    t = d - np.einsum("ij,ij->i", d, nrm)[:, None] * nrm
    return float(np.linalg.norm(t.mean(axis=0)))


def at_coulomb_limit(ev: ContactEvaluation, fraction: float) -> bool:
    """Whether at least ``fraction`` of the touching nodes of ``ev`` slip (are at the Coulomb limit)."""
    touching = ev.normal_force > 0.0
    slipping = touching & ~ev.stick
    return bool(np.any(touching) and np.count_nonzero(slipping) >= fraction * np.count_nonzero(touching))
