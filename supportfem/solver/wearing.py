"""Wear a belt on a body: the static membrane–contact equilibrium.

:func:`solve_wearing` meshes the flat pattern, lays it on the body (:mod:`.placement`) and
finds the equilibrium of the compression-free membrane in frictional contact with the body
by Newton's method (:mod:`.newton`) over a sequence of load steps:

1. **donning** (closed bands, ``donning="held"``): the band is held at its placement height
   — the mean height of every pattern column along ``vertical``, by a stiff penalty whose force
   is a uniform traction over the column (:class:`_Hold`) — and settles around the body without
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
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any, Protocol

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from .._validation import check_array, check_int, check_positive, check_real, fail
from ..errors import ConvergenceError, ExtrapolationWarning
from ..geometry.bodies import Body
from ..geometry.pattern import Band, PatternMesh
from ..materials.contact_law import NormalContactLaw, PenaltyContact
from ..materials.fabric import Fabric
from .anderson import AndersonAcceleration
from .contact import ContactEvaluation, NodalContact
from .kernel import MembraneKernel
from .linsolve import LinearSolver, get_linear_solver
from .newton import NewtonOptions, NewtonOutcome, newton, proximal_newton
from .placement import place_on_body
from .result import WearingResult

__all__ = ["Clamp", "EndLoad", "solve_wearing"]

FloatArray = NDArray[np.float64]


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


ProgressCallback = Callable[[str, dict[str, Any]], None]


class _Hold:
    """The wearer's hands at donning: the mean height of every pattern column held at its placement.

    Column ``c`` (the nodes ``J_c`` of one pattern coordinate ``u``) has the area-weighted mean
    height ``s_c = Σ_{j∈J_c} w_j (x_j − a_j)·d`` with ``w_j = A_j / Σ_{J_c} A``, held by the energy
    ``½ Σ_c K_c s_c²`` with ``K_c = k_h Σ_{J_c} A`` (``k_h`` [Pa/m] per unit area). The holding force
    ``f_j = −K_c s_c w_j d`` is a *uniform traction* over the column, so the hold is a smooth load,
    as a hand spread over the band is: holding one node per column instead is a line load along
    the band's midline, whose contact pressure is a ridge that grows under refinement and that
    friction locks in when the band is let go (on a cone: peak 568 → 791 → 839 Pa at 10 / 5 /
    2.5 mm elements against 416 → 412 → 412 Pa with this hold; on the torso at 1 cm every peak of
    the comparison sat on it, 4.0–5.7 kPa over 1.0–1.7 kPa at the neighbouring nodes). Only the
    column's mean is held: the band is free to slide around the body, to contract across its
    width and to tilt.

    The tangent ``Σ_c K_c (w_c ⊗ d)(w_c ⊗ d)ᵀ`` is constant (the hold is linear in ``x``): it couples
    the nodes of a column densely and is added to the membrane tangent as one sparse matrix.
    """

    def __init__(self, columns: NDArray[np.int64], area: FloatArray, direction: FloatArray, x0: FloatArray,
                 stiffness: float) -> None:
        ncol = int(columns.max()) + 1
        col_area = np.bincount(columns, weights=area, minlength=ncol)
        self.columns = columns
        self.w = area / col_area[columns]
        self.d = direction
        self.k = stiffness * col_area  # (ncol,) K_c [N/m]
        self.anchor = np.bincount(columns, weights=self.w * (x0 @ direction), minlength=ncol)
        n = len(columns)
        order = np.argsort(columns, kind="stable")
        starts = np.searchsorted(columns[order], np.arange(ncol + 1))
        rows, cols, vals = [], [], []
        dd = np.outer(direction, direction)
        for c in range(ncol):
            nodes = order[starts[c]:starts[c + 1]]
            g = self.w[nodes]
            block = self.k[c] * np.einsum("i,j,ab->iajb", g, g, dd).reshape(3 * len(nodes), 3 * len(nodes))
            dofs = (3 * nodes[:, None] + np.arange(3)[None, :]).ravel()
            rows.append(np.repeat(dofs, len(dofs)))
            cols.append(np.tile(dofs, len(dofs)))
            vals.append(block.ravel())
        self.matrix = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                                    shape=(3 * n, 3 * n))

    def mean_offsets(self, x: FloatArray) -> FloatArray:
        """(ncol,) ``s_c`` [m]: each column's mean height along ``d`` above its placement."""
        mean = np.bincount(self.columns, weights=self.w * (x @ self.d), minlength=len(self.k))
        return np.asarray(mean - self.anchor, dtype=np.float64)

    def forces(self, x: FloatArray) -> tuple[float, FloatArray]:
        """Energy [J] and (n_nodes, 3) forces [N] of the hold on the band at positions ``x``."""
        s = self.mean_offsets(x)
        f = -(self.k[self.columns] * s[self.columns] * self.w)[:, None] * self.d[None, :]
        return 0.5 * float(np.sum(self.k * s * s)), f


class _Problem:
    """Membrane + contact (+ donning hold) − external work, as a :class:`~.newton.NonlinearProblem`."""

    def __init__(self, kernel: MembraneKernel, contact: NodalContact, f_ext: FloatArray, floor: float) -> None:
        self.kernel = kernel
        self.contact = contact
        self.f_ext = f_ext
        self.floor = floor
        self.hold: _Hold | None = None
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
        k = None
        if tangent:
            assert m.tangent is not None and c.tangent_blocks is not None
            k = m.tangent  # fresh from the kernel: the node blocks go into its data in place
            self.kernel.add_node_blocks(k, c.tangent_blocks)
            if self.hold is not None:
                k = (k + self.hold.matrix).tocsr()
        scale = max(float(np.max(m.force_scale)), float(np.max(np.abs(self.f_ext))), self.floor)
        return energy, r, k, scale


def pattern_columns(points: FloatArray, triangles: NDArray[np.int64]) -> NDArray[np.int64]:
    """(n,) column index of every node of a pattern mesh, numbered along ``u`` from 0.

    Columns are the distinct ``u`` of a structured (mapped) pattern mesh, else bins of the median
    edge length along ``u``. ``points`` (n, 2) pattern coordinates [m], ``triangles`` (m, 3).
    """
    u = points[:, 0]
    col = np.unique(np.round(u, 9), return_inverse=True)[1].ravel()
    if col.max() + 1 > 0.5 * len(u):  # unstructured: bin by the typical edge length
        e = points[triangles[:, [1, 2, 0]]] - points[triangles]
        h = float(np.median(np.linalg.norm(e, axis=2)))
        col = np.floor((u - u.min()) / h).astype(np.int64)
        col = np.unique(col, return_inverse=True)[1].ravel()  # no empty bins
    return np.asarray(col, dtype=np.int64)


def _newton_or_proximal(
    problem: _Problem, x: FloatArray, free: NDArray[np.bool_], mass: FloatArray, solve: LinearSolver,
    opts: NewtonOptions, stop: Callable[[FloatArray], str],
) -> NewtonOutcome:
    out = newton(problem, x, free=free, mass=mass, solve=solve, options=opts, stop=stop)
    if out.converged or out.reason == "sliding":
        return out
    prox = proximal_newton(problem, x, free=free, mass=mass, solve=solve, options=opts, stop=stop)
    return NewtonOutcome(prox.x, prox.converged, out.iterations + prox.iterations, out.history + prox.history,
                         prox.reason)


def _coulomb_fixed_point(
    problem: _Problem, x: FloatArray, free: NDArray[np.bool_], mass: FloatArray, solve: LinearSolver,
    opts: NewtonOptions, stop: Callable[[FloatArray], str], tol: float, mu: float, max_outer: int = 30,
    anderson: int = 0,
) -> NewtonOutcome:
    """One load step; with friction, Coulomb's law as a fixed point of frozen-limit problems.

    With the Coulomb limits ``L_i = μ A_i p_i`` frozen at their values at the start, friction
    has a potential (a regularised Tresca problem): the step is an energy minimisation, solved
    by Newton with the energy line search and a symmetric tangent. The limits are then updated
    to the new normal forces and the step re-solved from there, until the largest change of a
    limit is below ``tol`` times the largest limit — the state then satisfies Coulomb's law to
    that accuracy. (Plain Newton on the non-associated Coulomb residual stalled at 1e-5 relative
    on the torso with most of the contact zone slipping.) If the fixed point fails or reports
    sliding, the step is retried from its start by Newton on the Coulomb residual itself (residual
    line search), which then decides.

    ``anderson`` > 0 extrapolates the limits from that many previous updates
    (:class:`~.anderson.AndersonAcceleration`). It is off: with the column hold the last release
    step of the belt on the torso leaves ~2/3 of the contact nodes at the Coulomb limit, and the
    extrapolated limits (no state has them) led the inexact inner solves to asymmetric stationary
    states of the symmetric uniform/standing problem (2.7 mm off mirror symmetry, with negative
    curvature of the frozen-limit energy there) that Newton could only stall at and accept; the
    plain fixed point converges to the symmetric state there at the same cost (``--quick``
    comparison: 2306 against 2276 Newton iterations over the 16 solves). It is no cure at 1.5 cm
    elements, where one of the four standing solves still ends asymmetric with either setting.
    """
    contact = problem.contact
    if contact.friction <= 0.0:
        return _newton_or_proximal(problem, x, free, mass, solve, opts, stop)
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
            inner = max(opts.rtol, min(1e-2 * change * lmax / scale, 1e-3)) if change > tol else opts.rtol
            eopts = replace(opts, line_search="energy", rtol=inner)
            if iterations > 0:  # re-solves from an equilibrium with updated limits
                eopts = replace(eopts, predictor=False)
            out = _newton_or_proximal(problem, x, free, mass, solve, eopts, stop)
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
        plain = _newton_or_proximal(problem, x_start, free, mass, solve, opts, stop)
        return NewtonOutcome(plain.x, plain.converged, iterations + plain.iterations, history + plain.history,
                             plain.reason)
    return NewtonOutcome(out.x, out.converged, iterations, history, out.reason)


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
    donning: str = "held",
    vertical: ArrayLike = (0.0, 0.0, 1.0),
    load_steps: int = 4,
    max_drift: float | None = None,
    max_bisections: int = 4,
    slide_fraction: float = 0.9,
    linear_solver: str = "superlu",
    rtol: float = 1e-10,
    accept_rtol: float = 1e-6,
    intermediate_rtol: float = 1e-5,
    max_iterations: int = 60,
    coulomb_rtol: float = 1e-6,
    progress: ProgressCallback | None = None,
) -> WearingResult:
    """Wear ``band`` made of ``fabric`` on ``body`` and return the static equilibrium.

    Parameters
    ----------
    band
        A :class:`~supportfem.geometry.pattern.Band`, a belt pattern with ``mesh(element_size)``,
        or an already meshed :class:`PatternMesh`.
    fabric
        The fabric (membrane law).
    body
        The body surface.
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
        Normal contact law; default :class:`PenaltyContact` with ``k = 100 Y / h²`` and a smooth
        onset over ``10⁻⁴ h``.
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
        Where the last load step cannot get below ``rtol`` — the contact force on a triangulated
        body carries a noise floor of ~1e-8–1e-7 N from its closest-point searches, near the
        ``rtol`` of a torso solve (~4e-10 N) — its best state with a residual below
        ``accept_rtol`` times the force scale is accepted once Newton stops improving on it
        (see :class:`~supportfem.solver.newton.NewtonOptions`); ``info["final_residual"]``
        records the relative residual reached. At ``1e-6`` an imbalance of ~4e-6 N per node
        moves a nodal contact force of ~0.1 N by ~4e-5 relative. ``accept_rtol = rtol`` turns
        the fallback off.
    intermediate_rtol
        Looser tolerance of the load steps before the last (they only lead the way).
    max_iterations
        Newton iterations per load step.
    coulomb_rtol
        With friction, each load step solves frozen-limit (Tresca) problems until the Coulomb
        limits ``μ A p`` change by less than this fraction of the largest limit.
    progress
        Called as ``progress(event, info)`` after every load step.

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
    if continuation is None:
        law_for_defaults = PenaltyContact if contact is None else contact
        continuation = tuple(getattr(law_for_defaults, "continuation", (1e-2, 1e-1, 1.0)))
    cont = [check_positive(c, "continuation") for c in continuation]
    if donning not in ("held", "free"):
        raise fail("donning", "'held' or 'free'", donning)
    up = check_array(vertical, "vertical", shape=(3,))
    if not np.linalg.norm(up) > 0.0:
        raise fail("vertical", "a non-zero direction", vertical)
    up = up / np.linalg.norm(up)
    if not cont or abs(cont[-1] - 1.0) > 1e-12:
        raise fail("continuation", "a sequence of positive factors ending with 1", continuation)
    if isinstance(band, PatternMesh):
        pattern = band
    elif hasattr(band, "mesh"):
        pattern = band.mesh(h)
        if not isinstance(pattern, PatternMesh):
            raise fail("band", "an object whose mesh(element_size) returns a PatternMesh", type(pattern).__name__)
    else:
        raise fail("band", "a Band, a belt pattern or a PatternMesh", type(band).__name__)
    solve = get_linear_solver(linear_solver)

    level = None
    if elastic_field is not None:
        m = pattern.mesh
        centroids = m.p[:, m.t].mean(axis=1).T
        level = np.asarray(elastic_field.evaluate(centroids), dtype=float)
        if level.shape != (m.nelements,) or not np.all(np.isfinite(level)) or np.any(level <= 0.0):
            bad = int(np.argmin(level)) if level.shape == (m.nelements,) else -1
            raise fail("elastic_field", "a field with finite levels > 0 on every element",
                       f"level {level.ravel()[bad]:g}")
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
    k_pen = 100.0 * modulus / h**2
    base_law: NormalContactLaw = PenaltyContact(k_pen, onset=1e-4 * h) if contact is None else contact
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
    problem = _Problem(kernel, nodal, np.zeros(3 * n), floor)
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
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        while queue:
            step = queue[0]
            holding = step.release < 0.0
            if holding and problem.hold is None:
                problem.hold = _Hold(columns, kernel.node_area, up, x0, k_pen)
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
                out = _coulomb_fixed_point(problem, x, free, mass, solve, opts, drift, ctol, mu)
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
            if progress is not None:
                progress("load step", {"step": step_index, "contact_factor": step.contact, "load_factor": step.load,
                                       "hold_released": max(step.release, 0.0), "iterations": out.iterations,
                                       "residual": out.history[-1] if out.history else 0.0})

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
        zone_names=tuple(pattern.zone_names),
        residual_history=history,
        load_steps=step_index,
        info={"friction": mu, "element_size": h, "height": z0, "penalty_stiffness": k_pen,
              "tangential_stiffness": kt, "linear_solver": linear_solver, "drift_limit": drift_limit,
              "donning": "held" if held else "free",
              # max |r| [N] of the settled (donned) state, friction's reference (NaN unless held)
              "settle_residual": settle_residual,
              # max |r| of the returned state relative to the force scale, with Coulomb's law itself
              # (≤ rtol + round-off, or accept_rtol; with friction also ≤ coulomb_rtol of the limits)
              "final_residual": final_residual,
              # how the last load step ended: "converged" or "converged to accept_rtol"
              "final_step": last_reason if status == "converged" else status},
    )
