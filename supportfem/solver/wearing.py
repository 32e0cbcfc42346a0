"""Wear a belt on a body: the static membrane–contact equilibrium.

:func:`solve_wearing` meshes the flat pattern, lays it on the body (:mod:`.placement`) and
finds the equilibrium of the compression-free membrane in frictional contact with the body
by Newton's method (:mod:`.newton`) over a sequence of load steps:

1. **donning** (closed bands, ``donning="held"``): the band is held at its placement height
   — the mean height of every pattern column along ``vertical``, by a stiff penalty whose force
   is a uniform traction over the column (:class:`~.hold.ColumnHold`) — and settles around the body without
   friction, with the contact law stiffened through
   ``continuation`` (a stiff penalty at once fails for a band laid on the surface with no
   pressure yet; the soft-tissue law needs no continuation);
2. **letting go**: friction is switched on with the settled state as its reference and the
   holding forces are ramped to zero in ``load_steps`` steps; what friction cannot hold slides;
3. for open bands with end loads, the loads are ramped in ``load_steps`` steps.

With friction each step is solved as a fixed point of *frozen-limit* problems: with the
Coulomb limits ``μ A p`` frozen, friction has a potential, the step is an energy minimisation
(energy line search, symmetric tangent), and the limits are updated until they change by less
than ``coulomb_rtol`` — Coulomb's law then holds to that accuracy. A failing step is bisected
(up to ``max_bisections`` times) before :class:`ConvergenceError` is raised. Friction anchors
are updated after each converged step. The outcome is a
:class:`~supportfem.solver.result.WearingResult` whose ``status`` is ``"converged"``,
``"no contact"`` (an equilibrium that never touches the body) or ``"sliding"`` (the belt
slid along the body by more than ``max_drift`` — there is no static equilibrium).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._typing import FloatArray
from .._validation import check_array, check_int, check_positive, check_real, fail
from ..bodies.analytic import Body
from ..design.mesh import Band, PatternMesh
from ..errors import ConvergenceError, ExtrapolationWarning
from ..materials.contact_law import NormalContactLaw
from ..materials.default_contact import default_contact, penalty_stiffness
from ..materials.fabric import Fabric
from .contact import ContactEvaluation, NodalContact
from .hold import ColumnHold, pattern_columns
from .kernel import MembraneKernel
from .linsolve import LinearSolverName, get_linear_solver
from .newton import NewtonOptions, NewtonOutcome, newton
from .placement import place_on_body
from .progress import ProgressCallback, progress_reporter
from .result import WearingResult
from .steps import WearingProblem, coulomb_fixed_point

__all__ = ["Clamp", "EndLoad", "solve_wearing"]

#: how a closed band is put on: held at its placement height while it settles, or free
Donning = Literal["held", "free"]


@dataclass(frozen=True)
class EndLoad:
    """A dead load of total ``force`` [N] on an end edge of an open band.

    ``direction`` (3,) is the (normalised) direction of the pull; by default the outward
    tangent of the band at that end in its initial placement.
    """

    force: float
    direction: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        check_real(self.force, "force", low=0.0)
        if self.direction is not None:
            d = check_array(self.direction, "direction", shape=(3,))
            if np.linalg.norm(d) == 0.0:
                raise fail("direction", "a non-zero vector", self.direction)


@dataclass(frozen=True)
class Clamp:
    """An end edge held at its initial position (plus ``displacement`` (3,) [m])."""

    displacement: tuple[float, float, float] = (0.0, 0.0, 0.0)


EndCondition = EndLoad | Clamp


class PatternLike(Protocol):
    def mesh(self, element_size: float) -> PatternMesh: ...


class ElasticFieldLike(Protocol):
    def evaluate(self, uv: FloatArray) -> FloatArray: ...


@dataclass(frozen=True)
class _Step:
    contact: float  # factor on the contact law
    load: float  # fraction of the end loads applied
    release: float  # fraction of the donning hold released (held while < 0)


def _end_tangent(x0: FloatArray, pattern: PatternMesh, nodes: NDArray[np.int64], outward_sign: float) -> FloatArray:
    uv = pattern.points
    u_end = float(np.mean(uv[nodes, 0]))
    h = np.max(np.diff(np.unique(np.round(uv[:, 0], 12))))
    near = np.flatnonzero(np.abs(uv[:, 0] - (u_end - outward_sign * h)) < 0.5 * h)
    d = np.mean(x0[nodes], axis=0) - np.mean(x0[near], axis=0)
    return np.asarray(d / np.linalg.norm(d))


def pattern_mesh(band: Band | PatternMesh | PatternLike, element_size: float) -> PatternMesh:
    """The meshed pattern of ``band``: a :class:`PatternMesh` as it is, else ``band.mesh(element_size)``."""
    if isinstance(band, PatternMesh):
        return band
    if not hasattr(band, "mesh"):
        raise fail("band", "a Band, a belt pattern or a PatternMesh", type(band).__name__)
    pattern = band.mesh(element_size)
    if not isinstance(pattern, PatternMesh):
        raise fail("band", "an object whose mesh(element_size) returns a PatternMesh", type(pattern).__name__)
    return pattern


def element_levels(pattern: PatternMesh, elastic_field: ElasticFieldLike | None) -> FloatArray | None:
    """(n_elements,) levels of ``elastic_field`` at the element centroids, or ``None`` without a field.

    Raises :class:`InvalidInputError` for a field without ``evaluate`` or with a level that is not
    finite and positive on every element.
    """
    if elastic_field is None:
        return None
    if not callable(getattr(elastic_field, "evaluate", None)):
        raise fail("elastic_field", "an ElasticField (an object with evaluate(uv))", type(elastic_field).__name__)
    m = pattern.mesh
    centroids = m.p[:, m.t].mean(axis=1).T
    level = np.asarray(elastic_field.evaluate(centroids), dtype=float)
    if level.shape != (m.nelements,) or not np.all(np.isfinite(level)) or np.any(level <= 0.0):
        bad = int(np.argmin(level)) if level.shape == (m.nelements,) else -1
        raise fail("elastic_field", "a field with finite levels > 0 on every element", f"level {level.ravel()[bad]:g}")
    return level


def solve_wearing(
    band: Band | PatternMesh | PatternLike,
    fabric: Fabric,
    body: Body,
    *,
    friction: float | None = None,
    element_size: float = 0.01,
    height: float = 0.0,
    elastic_field: ElasticFieldLike | None = None,
    contact: NormalContactLaw | None = None,
    tangential_stiffness: float | None = None,
    ends: Sequence[EndCondition] | None = None,
    initial_positions: ArrayLike | None = None,
    initial_state: WearingResult | None = None,
    continuation: Sequence[float] | None = None,
    donning: Donning = "held",
    vertical: ArrayLike = (0.0, 0.0, 1.0),
    load_steps: int = 4,
    max_drift: float | None = None,
    max_bisections: int = 4,
    slide_fraction: float = 0.9,
    linear_solver: LinearSolverName = "superlu",
    rtol: float = 1e-10,
    accept_rtol: float = 1e-6,
    intermediate_rtol: float = 1e-5,
    max_iterations: int = 60,
    coulomb_rtol: float = 1e-6,
    trust_radius: float | None = None,
    progress: bool | ProgressCallback | None = None,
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
    friction
        Coulomb coefficient μ ≥ 0 between belt and skin (default: ``fabric.skin_friction``).
    element_size
        Target element size [m] of the pattern mesh (ignored for a ready :class:`PatternMesh`).
    height
        Height [m] of the pattern's ``v = 0`` line on the body.
    elastic_field
        Level ``e(u, v) > 0`` scaling the fabric's energy (``evaluate(uv) -> levels``), at element
        centroids; ``None`` = 1 everywhere.
    contact
        Normal contact law; default: the body's own soft tissue (``body.tissue``: a
        :class:`~supportfem.bodies.torso.PregnantTorso`, its posed bodies and any
        :class:`~supportfem.bodies.triangulated.TriangulatedBody` with a ``tissue_thickness`` have
        :class:`~supportfem.materials.tissue.SoftTissueContact`), else — a rigid body, such as the
        analytic verification bodies — :class:`~supportfem.materials.contact_law.PenaltyContact`
        with ``k = 100 Y / h²`` and a smooth onset over ``10⁻⁴ h``
        (:func:`~supportfem.materials.default_contact.default_contact`).
    tangential_stiffness
        Stick stiffness ``k_t`` [Pa/m] (default: the contact law's ``shear_stiffness()`` if it has
        one — the soft-tissue law does — else the penalty stiffness ``100 Y / h²``).
    ends
        For open bands: the conditions at ``u = 0`` and ``u = L`` (:class:`EndLoad` or :class:`Clamp`).
    initial_positions
        (n_nodes, 3) starting positions [m] instead of the automatic placement.
    initial_state
        A previous result on the same pattern to continue from: its positions, friction anchors and
        end loads are the start, the loads are ramped from its loads to ``ends`` and no contact
        continuation is done (a loading path, e.g. hang equal weights, then increase one).
    continuation
        Factors the contact law is scaled by in the first load steps (last must be 1); default:
        the law's own ``continuation`` if it has one (the penalty: ``(1e-2, 1e-1, 1)``; the soft
        tissue needs none: ``(1,)``), else ``(1e-2, 1e-1, 1)``.
    donning
        How a closed band is put on. ``"held"`` (default): the wearer holds the band at its
        placement height while it settles around the body — the mean height of every pattern
        column along ``vertical`` is held by a stiff penalty (a uniform traction over the column,
        no line or point load) and friction is off — then lets go:
        friction is switched on with the settled state as its reference, and the holding forces
        are ramped down to zero in ``load_steps`` steps, so friction takes over the share of the
        load it can (a band it cannot hold is reported as ``"sliding"``). ``"free"``: friction acts
        from the placement on and nothing is held. Open bands and ``initial_state`` runs are never
        held.
    vertical
        (3,) direction the band is held in while donning (default ``+z``).
    load_steps
        Number of steps the end loads are ramped in, and the donning hold released in.
    max_drift
        Mean tangential displacement [m] of the contact nodes beyond which the belt is reported
        as ``"sliding"`` (default: half the band's width, at least 2 cm).
    max_bisections
        How often a failing load step may be halved.
    slide_fraction
        With friction, a load step that still fails after all bisections while at least this
        fraction of the contact nodes is at the Coulomb limit is reported as ``"sliding"`` (the
        friction capacity is exhausted: there is no static equilibrium) instead of raising.
    linear_solver
        ``"superlu"`` (default), ``"pardiso"``, ``"auto"`` or ``"pyamg"``.
    rtol
        Newton tolerance on the residual relative to the force scale (final load step).
    accept_rtol
        Where the last load step cannot get below ``rtol`` (a residual with a noise floor above
        it), its best state with a residual below ``accept_rtol`` times the force scale is
        accepted once Newton stops improving on it (see
        :class:`~supportfem.solver.newton.NewtonOptions`); ``info["final_step"]`` then says
        ``"converged to accept_rtol"`` and ``info["final_residual"]`` records the relative
        residual reached. At ``1e-6`` an imbalance of ~4e-6 N per node moves a nodal
        contact force of ~0.1 N by ~4e-5 relative. ``accept_rtol = rtol`` turns the fallback off.
    intermediate_rtol
        Looser tolerance of the load steps before the last (they only lead the way).
    max_iterations
        Newton iterations per load step.
    coulomb_rtol
        With friction, each load step solves frozen-limit (Tresca) problems until the Coulomb
        limits ``μ A p`` change by less than this fraction of the largest limit.
    trust_radius
        With friction, the largest distance [m] a Newton step may move a node in the first solve of
        each load step (default: a quarter of ``element_size``; ``inf`` = no limit); longer steps
        are re-solved with a larger shift (:attr:`~supportfem.solver.newton.NewtonOptions.max_step`).
        When the band is let go it slides along the body with most of its contact zone at the
        Coulomb limit, a nearly free mode; unlimited Newton steps can run along it for many element
        sizes, where the round-off asymmetry of a symmetric torso and belt grows and the solve may end
        at a second, asymmetric equilibrium. A quarter element keeps the standing solves of the
        comparison mirror-symmetric (docs/comparison.md). The re-solves of the Coulomb fixed point
        are not limited: there the radius would only slow a belt that must still slide.
    progress
        ``True``: a progress bar (tqdm, on stderr) of the load steps with the Newton iterations so
        far. A callable is called as ``progress("load step", info)`` after every load step.
        ``None`` / ``False`` (default): silent.

    Returns
    -------
    WearingResult

    Raises
    ------
    InvalidInputError
        For invalid arguments.
    ConvergenceError
        When a load step fails after all bisections (with residual history and a remedy).
    """
    if not isinstance(fabric, Fabric):
        raise fail("fabric", "a supportfem Fabric", type(fabric).__name__)
    if not isinstance(body, Body):
        raise fail("body", "a body with query(points) and cross_section(height)", type(body).__name__)
    mu = fabric.skin_friction if friction is None else check_real(friction, "friction", low=0.0)
    h = check_positive(element_size, "element_size")
    z0 = check_real(height, "height")
    load_steps = check_int(load_steps, "load_steps", low=1)
    max_bisections = check_int(max_bisections, "max_bisections", low=0)
    max_iterations = check_int(max_iterations, "max_iterations", low=1)
    rtol = check_real(rtol, "rtol", low=0.0, high=1e-2, low_inclusive=False)
    accept_rtol = check_real(accept_rtol, "accept_rtol", low=rtol, high=1e-2)
    coulomb_rtol = check_real(coulomb_rtol, "coulomb_rtol", low=0.0, high=1e-2, low_inclusive=False)
    intermediate_rtol = check_real(intermediate_rtol, "intermediate_rtol", low=0.0, high=1e-2, low_inclusive=False)
    slide_fraction = check_real(slide_fraction, "slide_fraction", low=0.0, high=1.0)
    if trust_radius is None:
        trust = 0.25 * h
    elif isinstance(trust_radius, (int, float, np.floating)) and trust_radius == float("inf"):
        trust = float("inf")
    else:
        trust = check_positive(trust_radius, "trust_radius")
    if contact is None:
        contact = default_contact(body, element_size=h, reference_modulus=float(fabric.law.reference_modulus))
    if continuation is None:
        continuation = tuple(getattr(contact, "continuation", (1e-2, 1e-1, 1.0)))
    if isinstance(continuation, (str, bytes)) or not hasattr(continuation, "__iter__"):
        raise fail("continuation", "a sequence of positive factors ending with 1", continuation)
    cont = [check_positive(c, "continuation") for c in continuation]
    if donning not in ("held", "free"):
        raise fail("donning", "'held' or 'free'", donning)
    up = check_array(vertical, "vertical", shape=(3,))
    if not np.linalg.norm(up) > 0.0:
        raise fail("vertical", "a non-zero direction", vertical)
    up = up / np.linalg.norm(up)
    if not cont or abs(cont[-1] - 1.0) > 1e-12:
        raise fail("continuation", "a sequence of positive factors ending with 1", continuation)
    pattern = pattern_mesh(band, h)
    solve = get_linear_solver(linear_solver)
    report = progress_reporter(progress)

    if contact is not None and not isinstance(contact, NormalContactLaw):
        raise fail("contact", "a NormalContactLaw (PenaltyContact, SoftTissueContact, ...)", type(contact).__name__)
    level = element_levels(pattern, elastic_field)
    kernel = MembraneKernel(pattern, fabric.law, level)
    n = kernel.n_nodes

    # ---- placement -------------------------------------------------------------------
    if initial_state is not None:
        if not isinstance(initial_state, WearingResult) or initial_state.positions.shape != (n, 3):
            raise fail("initial_state", f"a WearingResult on the same pattern ({n} nodes)",
                       type(initial_state).__name__)
        x0 = np.array(initial_state.positions, dtype=float)
        cont = [1.0]
    elif initial_positions is not None:
        x0 = check_array(initial_positions, "initial_positions", shape=(n, 3))
    else:
        x0 = place_on_body(pattern, body, height=z0)
    width = float(np.ptp(pattern.points[:, 1]))
    drift_limit = max(0.5 * width, 0.02) if max_drift is None else check_positive(max_drift, "max_drift")

    # ---- boundary conditions -----------------------------------------------------------
    free = np.ones(3 * n, dtype=bool)
    f_ext = np.zeros(3 * n)
    if pattern.closed:
        if ends is not None:
            raise fail("ends", "None for a closed band", ends)
    else:
        if ends is None or len(ends) != 2:
            raise fail("ends", "two end conditions (EndLoad or Clamp) for an open band", ends)
        for which, cond, sign in (("start", ends[0], -1.0), ("end", ends[1], 1.0)):
            nodes = pattern.node_sets[which]
            if isinstance(cond, Clamp):
                disp = check_array(cond.displacement, "displacement", shape=(3,))
                x0[nodes] += disp
                for k in range(3):
                    free[3 * nodes + k] = False
            elif isinstance(cond, EndLoad):
                d = (
                    _end_tangent(x0, pattern, nodes, sign)
                    if cond.direction is None
                    else np.asarray(cond.direction, float) / np.linalg.norm(cond.direction)
                )
                # distribute the force over the end edge by lumped edge length
                v = pattern.points[nodes, 1]
                order = np.argsort(v)
                vs = v[order]
                wts = np.zeros(len(nodes))
                seg = np.diff(vs)
                wts[order[:-1]] += 0.5 * seg
                wts[order[1:]] += 0.5 * seg
                wts /= wts.sum()
                for k in range(3):
                    f_ext[3 * nodes + k] += cond.force * d[k] * wts
            else:
                raise fail("ends", "EndLoad or Clamp instances", type(cond).__name__)

    # ---- contact -------------------------------------------------------------------------
    modulus = float(fabric.law.reference_modulus)
    k_pen = penalty_stiffness(modulus, h)  # of the rigid default, the donning hold and the stick fallback
    base_law: NormalContactLaw = contact
    if tangential_stiffness is not None:
        kt = check_positive(tangential_stiffness, "tangential_stiffness")
    elif callable(shear := getattr(contact, "shear_stiffness", None)):
        kt = float(shear())  # a soft body: the stick stiffness of its layer in shear
    else:
        kt = k_pen
    nodal = NodalContact(
        body, base_law, kernel.node_area, friction=mu, tangential_stiffness=kt, predictor_depth=1e-3 * h
    )
    nodal.reset_anchors(x0)
    f_start = np.zeros(3 * n)
    if initial_state is not None:
        if initial_state.friction_anchors is not None:
            nodal.anchor = np.array(initial_state.friction_anchors, dtype=float)
        if initial_state.external_force is not None:
            f_start = np.asarray(initial_state.external_force, dtype=float).ravel().copy()
    floor = 1e-9 * modulus * h
    problem = WearingProblem(kernel, nodal, np.zeros(3 * n), floor)
    mass = np.repeat(kernel.node_area, 3)
    options = NewtonOptions(
        rtol=rtol, max_iterations=max_iterations, line_search="residual" if mu > 0 else "energy"
    )

    # ---- steps: contact continuation (held at donning), hold release, end-load ramp --------
    held = donning == "held" and initial_state is None and pattern.closed
    has_loads = bool(np.any(f_ext != f_start))
    ramp = [j / load_steps for j in range(1, load_steps + 1)]
    steps: list[_Step] = []
    if held:  # closed bands: no end loads
        # without friction the problem is path independent: the hold is let go in one step
        steps += [_Step(c, 1.0, -1.0) for c in cont] + [_Step(1.0, 1.0, r) for r in (ramp if mu > 0 else [1.0])]
    else:
        lramp = ramp if has_loads else [1.0]
        steps += [_Step(c, lramp[0], 1.0) for c in cont] + [_Step(1.0, r, 1.0) for r in lramp[1:]]

    columns = pattern_columns(pattern.points, pattern.triangles) if held else np.zeros(0, dtype=np.int64)
    f_hold = np.zeros(3 * n)
    reference = x0.copy()  # positions the drift is measured from (the donned state once released)

    def drift(xf: FloatArray) -> str:
        report.iteration()  # called after every accepted Newton step
        ev = problem.last
        if ev is None or problem.hold is not None:
            return ""
        touching = ev.normal_force > 0.0
        if not np.any(touching):
            return ""
        d = xf.reshape(-1, 3)[touching] - reference[touching]
        nrm = ev.query.normal[touching]
        t = d - np.einsum("ij,ij->i", d, nrm)[:, None] * nrm
        mean_t = float(np.linalg.norm(t.mean(axis=0)))
        return "sliding" if mean_t > drift_limit else ""

    x = x0.ravel().copy()
    settle_residual = float("nan")
    solved: tuple[ContactEvaluation, float] | None = None  # last converged step: (evaluation, max|r| / F)
    last_reason = ""
    history: list[float] = []
    iterations = 0
    status = "converged"
    done = _Step(1.0 if initial_state is not None else 0.0, 0.0, -1.0 if held else 1.0)
    queue = list(steps)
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
                problem.hold = ColumnHold(columns, kernel.node_area, up, x0, k_pen)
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
            # else friction locks its residual imbalance in (mirror asymmetry 2e-6 at 1e-5)
            settled = holding and len(queue) > 1 and queue[1].release >= 0.0
            opts = replace(options, accept_rtol=accept_rtol) if final else replace(
                options, rtol=max(rtol, intermediate_rtol))
            if holding:
                opts = replace(opts, line_search="energy")
            elif held:
                # letting go only shifts a settled equilibrium: no taut predictor (see NewtonOptions)
                opts = replace(opts, predictor=False)
            if mu > 0.0 and not holding and np.isfinite(trust):
                opts = replace(opts, max_step=trust)
            if 0.0 < done.contact < step.contact and (step.load, step.release) == (done.load, done.release):
                # a later continuation step only stiffens the contact of an equilibrium: its relaxed
                # elements are where they belong (ellipse wrap: 16 → 13 iterations at 5k triangles,
                # 14 → 12 at 20k)
                opts = replace(opts, predictor=False)
            ctol = coulomb_rtol if final else max(coulomb_rtol, intermediate_rtol)
            out = NewtonOutcome(x, False, 0, [], "")
            if settled:
                # to the final tolerance where the body allows it (a faceted or posed surface can
                # stall Newton above it: then the intermediate tolerance, as for any other step)
                out = newton(problem, x, free=free, mass=mass, solve=solve, stop=drift,
                             options=replace(opts, rtol=rtol, stall_iterations=8))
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
                if bisections >= max_bisections and mu > 0.0 and not holding and problem.last is not None:
                    ev_f = problem.last
                    touching = ev_f.normal_force > 0.0
                    slipping = touching & ~ev_f.stick
                    if np.any(touching) and np.count_nonzero(slipping) >= slide_fraction * np.count_nonzero(touching):
                        # no static equilibrium and (nearly) the whole contact zone at the Coulomb limit
                        x = out.x
                        status = "sliding"
                        break
                if bisections >= max_bisections:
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
                if step.contact < 1.0 or done.contact < 1.0:
                    mid_c = float(np.sqrt(done.contact * step.contact)) if done.contact > 0 else 0.3 * step.contact
                else:
                    mid_c = 1.0
                mid_l = 0.5 * (done.load + step.load) if has_loads else step.load
                if holding:
                    mid_r = step.release
                else:
                    mid_r = 0.5 * (max(done.release, 0.0) + step.release)
                queue.insert(0, _Step(mid_c, mid_l, mid_r))
                continue
            x = out.x
            _, r_step, _, f_step = problem.evaluate(x, tangent=False, first=False)
            assert problem.last is not None
            # the equilibrium as solved; re-evaluated after the commit below, the smoothed friction
            # law would give the slipping nodes φ(φ(r)) instead of φ(r) of their limit (~3e-4 of the
            # force scale on the torso)
            solved = (problem.last, float(np.max(np.abs(r_step[free]), initial=0.0)) / f_step)
            last_reason = out.reason
            nodal.commit(x.reshape(-1, 3), problem.last)
            done = step
            queue.pop(0)
            step_index += 1
            report.step({"step": step_index, "contact_factor": step.contact, "load_factor": step.load,
                         "hold_released": max(step.release, 0.0), "iterations": out.iterations,
                         "residual": out.history[-1] if out.history else 0.0}, remaining=len(queue))

    xs = x.reshape(-1, 3)
    fabric.law.energy_derivatives(kernel.cauchy_green(xs))  # warns if the final state extrapolates
    if solved is None or status == "sliding":
        _, r_final, _, f_scale = problem.evaluate(x, tangent=False, first=False)
        assert problem.last is not None
        solved = (problem.last, float(np.max(np.abs(r_final[free]), initial=0.0)) / f_scale)
    ev, final_residual = solved
    cur_area = kernel.current_node_area(xs)
    pressure = np.where(cur_area > 0, ev.normal_force / cur_area, 0.0)
    if status == "converged" and not np.any(ev.normal_force > 0.0):
        status = "no contact"
    lam, tension, state = kernel.principal_response(xs)
    contact_force = ev.normal_force[:, None] * ev.query.normal + ev.friction_force
    regions_at = getattr(body, "regions_at", None)  # the body's named regions under each node
    return WearingResult(
        status=status,
        iterations=iterations,
        pattern_coords=pattern.points,
        positions=xs.copy(),
        triangles=pattern.triangles,
        pressure=pressure,
        contact_force=contact_force,
        normals=ev.query.normal.copy(),
        gap=ev.query.gap.copy(),
        in_contact=ev.normal_force > 0.0,
        current_area=cur_area,
        reference_area=kernel.node_area.copy(),
        slip=nodal.slip_total.copy(),
        body_points=ev.query.closest.copy(),
        element_state=state,
        element_stretch=lam,
        element_tension=tension,
        element_zones=pattern.zones.copy(),
        external_force=problem.f_ext.reshape(-1, 3).copy(),
        friction_anchors=None if nodal.anchor is None else nodal.anchor.copy(),
        donned_positions=reference.copy(),
        element_level=kernel.level.copy(),
        zone_names=tuple(pattern.zone_names),
        residual_history=history,
        load_steps=step_index,
        node_regions=dict(regions_at(ev.query.closest)) if callable(regions_at) else {},
        info={"friction": mu, "element_size": h, "height": z0, "penalty_stiffness": k_pen,
              "tangential_stiffness": kt, "contact_law": type(base_law).__name__,
              "linear_solver": linear_solver, "drift_limit": drift_limit,
              "donning": "held" if held else "free",
              # max |r| [N] of the settled (donned) state, friction's reference (NaN unless held)
              "settle_residual": settle_residual,
              # max |r| of the returned state relative to the force scale, with Coulomb's law itself
              # (≤ rtol + round-off, or accept_rtol; with friction also ≤ coulomb_rtol of the limits)
              "final_residual": final_residual,
              # how the last load step ended: "converged" or "converged to accept_rtol"
              "final_step": last_reason if status == "converged" else status},
    )
