"""A worn belt as an object: set up once, solved along a load path, moved to a new body, solved again.

:class:`WearingProblem` is built from the band, the fabric, the body and three frozen records —
the physics (:class:`~supportfem.design.wearing.WearingPhysics`), the load path
(:class:`~.options.LoadPath`) and the solver options (:class:`~.options.WearingOptions`). Building
it validates them, meshes the pattern and sets up the membrane kernel, the nodal contact and the
boundary conditions. :meth:`WearingProblem.solve` finds the static equilibrium by Newton's method
(:mod:`.newton`) over a sequence of load steps:

1. **donning** (closed bands, ``donning="held"``): the band is held at its placement height
   — the mean height of every pattern column along ``vertical``, by a stiff penalty whose force
   is a uniform traction over the column (:class:`~.hold.ColumnHold`) — and settles around the
   body without friction, with the contact law stiffened through the load path's
   ``continuation``;
2. **letting go**: friction is switched on with the settled state as its reference and the
   holding forces are ramped to zero in ``load_steps`` steps; what friction cannot hold slides;
3. for open bands with end loads, the loads are ramped in ``load_steps`` steps.

With friction each step is solved as a fixed point of frozen-limit problems
(:func:`~.steps.coulomb_fixed_point`). A failing step is bisected (up to ``max_bisections``
times) before :class:`ConvergenceError` is raised. Friction anchors are updated after each
converged step.

The problem keeps its state — positions, friction anchors, external force — after a solve. A
later :meth:`~WearingProblem.solve` (after :meth:`~WearingProblem.move_to` a new body state, or
from a given ``start``) continues from it: one frictional step with the anchors kept, no contact
continuation and no donning hold.
"""

from __future__ import annotations

from typing import TypeVar, cast

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from .._validation import check_array, check_positive, fail
from ..bodies.analytic import Body
from ..design.mesh import Band, PatternMesh
from ..design.wearing import WearingPhysics
from ..materials.contact_law import NormalContactLaw
from ..materials.default_contact import default_contact, penalty_stiffness
from ..materials.fabric import Fabric
from .contact import ContactEvaluation, NodalContact
from .discrete import PatternLike, check_ends, element_levels, end_conditions, pattern_mesh
from .kernel import MembraneKernel
from .linsolve import resolve_linear_solver
from .load_path import run_load_path
from .options import DEFAULT_CONTINUATION, FORCE_FLOOR, PREDICTOR_DEPTH, LoadPath, WearingOptions
from .placement import place_on_body
from .progress import ProgressCallback, progress_reporter
from .result import FinalStep, SolveInfo, WearingResult, WearingStatus
from .steps import LoadStepEnergy

__all__ = ["WearingProblem", "worn_result"]

_T = TypeVar("_T")


class WearingProblem:
    """A band of ``fabric`` worn on ``body``: the problem, set up once, and its current state.

    Parameters
    ----------
    band
        A :class:`~supportfem.design.mesh.Band`, a belt pattern with ``mesh(element_size)``,
        or an already meshed :class:`PatternMesh`.
    fabric
        The fabric (membrane law).
    body
        The body surface (its ``tissue``, if it has one, is the default contact law).
    physics
        Friction, height, elastic field, contact, ends, donning (:class:`WearingPhysics`; default: all defaults).
    element_size
        Target element size [m] of the pattern mesh (ignored for a ready :class:`PatternMesh`).
    load_path
        Continuation, load steps, bisections (:class:`LoadPath`).
    options
        Linear solver, tolerances, trust radius, sliding criteria (:class:`WearingOptions`).

    Attributes
    ----------
    pattern, kernel, contact
        The meshed pattern, the membrane kernel and the nodal contact.
    friction, element_size, tangential_stiffness, penalty_stiffness, drift_limit
        μ, ``h`` [m], ``k_t`` [Pa/m], ``100 Y / h²`` [Pa/m], the drift [m] beyond which the belt slides.
    positions, friction_anchors, external_force
        (n, 3) state after the last solve [m, m, N], ``None`` before the first.
    result
        The last :class:`WearingResult`, or ``None``.
    """

    def __init__(
        self,
        band: Band | PatternMesh | PatternLike,
        fabric: Fabric,
        body: Body,
        *,
        physics: WearingPhysics | None = None,
        element_size: float = 0.01,
        load_path: LoadPath | None = None,
        options: WearingOptions | None = None,
    ) -> None:
        if not isinstance(fabric, Fabric):
            raise fail("fabric", "a supportfem Fabric", type(fabric).__name__)
        self.body = _check_body(body)
        self.physics = _check_type(physics, WearingPhysics, "physics")
        self.load_path = _check_type(load_path, LoadPath, "load_path")
        self.options = _check_type(options, WearingOptions, "options")
        self.fabric = fabric
        p = self.physics
        self.friction = fabric.skin_friction if p.friction is None else float(p.friction)
        h = self.element_size = check_positive(element_size, "element_size")
        modulus = float(fabric.law.reference_modulus)
        law = default_contact(body, element_size=h, reference_modulus=modulus) if p.contact is None else p.contact
        if not isinstance(law, NormalContactLaw):
            raise fail("contact", "a NormalContactLaw (PenaltyContact, SoftTissueContact, ...)", type(law).__name__)
        self.law = law
        if self.load_path.continuation is None:  # the law's own (validated like a LoadPath's)
            self.continuation = cast(tuple[float, ...], LoadPath(
                continuation=tuple(getattr(law, "continuation", DEFAULT_CONTINUATION))).continuation)
        else:
            self.continuation = self.load_path.continuation
        up = np.asarray(p.vertical, dtype=float)
        self.vertical = up / np.linalg.norm(up)
        self.pattern = pattern_mesh(band, h)
        check_ends(self.pattern, p.ends)
        self.kernel = MembraneKernel(self.pattern, fabric.law, element_levels(self.pattern, p.elastic_field))
        self.penalty_stiffness = penalty_stiffness(modulus, h)  # the rigid default's, the hold's, the stick fallback's
        if p.tangential_stiffness is not None:
            self.tangential_stiffness = float(p.tangential_stiffness)
        elif callable(shear := getattr(law, "shear_stiffness", None)):
            self.tangential_stiffness = float(shear())  # a soft body: the stick stiffness of its layer in shear
        else:
            self.tangential_stiffness = self.penalty_stiffness
        self.drift_limit = self.options.drift_limit(float(np.ptp(self.pattern.points[:, 1])))
        self.trust = self.options.trust(h)
        self.floor = FORCE_FLOOR * modulus * h
        self.contact = self._new_contact()
        self.positions: FloatArray | None = None
        self.friction_anchors: FloatArray | None = None
        self.external_force: FloatArray | None = None
        self.result: WearingResult | None = None

    @property
    def n_nodes(self) -> int:
        """Number of belt nodes."""
        return int(self.kernel.n_nodes)

    def _new_contact(self) -> NodalContact:
        return NodalContact(self.body, self.law, self.kernel.node_area, friction=self.friction,
                            tangential_stiffness=self.tangential_stiffness,
                            predictor_depth=PREDICTOR_DEPTH * self.element_size)

    def energy(self, f_ext: FloatArray | None = None) -> LoadStepEnergy:
        """A load step's energy (:class:`~.steps.LoadStepEnergy`) of this problem with a fresh contact."""
        n = self.n_nodes
        return LoadStepEnergy(self.kernel, self._new_contact(), np.zeros(3 * n) if f_ext is None else f_ext,
                              self.floor)

    def move_to(self, body: Body) -> WearingProblem:
        """Put the belt, in its current state, on ``body`` (a new body state, e.g. the next frame of a
        posture sequence); the next :meth:`solve` continues from there. Returns ``self``."""
        self.body = _check_body(body)
        self.contact.body = self.body
        return self

    def solve(
        self, *, start: WearingResult | ArrayLike | None = None,
        progress: bool | ProgressCallback | None = None,
    ) -> WearingResult:
        """Solve for the static equilibrium and keep it as the state; returns the :class:`WearingResult`.

        ``start``: ``None`` — from the current state if the problem was solved before, else from
        the placement on the body along the whole load path; a :class:`WearingResult` on the same
        pattern — from its positions, friction anchors and end loads (the loads are ramped from its
        loads to the physics' ``ends``, no contact continuation, no hold); (n, 3) positions [m] —
        the load path from there. ``progress``: ``True`` for a tqdm bar on stderr, a callable
        ``progress("load step", info)``, or ``None`` (silent).

        Raises :class:`InvalidInputError` for a bad ``start`` and :class:`ConvergenceError` when a
        load step fails after all bisections (with residual history and a remedy).
        """
        n = self.n_nodes
        report = progress_reporter(progress)
        anchors: FloatArray | None = None
        f_start = np.zeros(3 * n)
        cont = list(self.continuation)
        if start is None and self.result is not None:
            start = self.result
        if isinstance(start, WearingResult):
            if start.positions.shape != (n, 3):
                raise fail("start", f"a WearingResult on the same pattern ({n} nodes)", start.positions.shape)
            x0 = np.array(start.positions, dtype=float)
            anchors = None if start.friction_anchors is None else np.array(start.friction_anchors, dtype=float)
            if start.external_force is not None:
                f_start = np.asarray(start.external_force, dtype=float).ravel().copy()
            cont = [1.0]
            continuing = True
        elif start is not None:
            x0 = check_array(start, "start", shape=(n, 3))
            continuing = False
        else:
            x0 = place_on_body(self.pattern, self.body, height=self.physics.height)
            continuing = False
        free, f_ext = end_conditions(self.pattern, x0, self.physics.ends)
        if self.result is not None:  # a solved problem: a fresh contact state on the current body
            self.contact = self._new_contact()
        nodal = self.contact
        nodal.reset_anchors(x0)
        if anchors is not None:
            nodal.anchor = anchors
        held = self.physics.donning == "held" and not continuing and self.pattern.closed
        energy = LoadStepEnergy(self.kernel, nodal, np.zeros(3 * n), self.floor)
        run = run_load_path(energy, x0, cont=cont, held=held, continuing=continuing, free=free, f_start=f_start,
                            f_ext=f_ext, friction=self.friction, vertical=self.vertical,
                            hold_stiffness=self.penalty_stiffness, trust=self.trust, drift_limit=self.drift_limit,
                            load_path=self.load_path, options=self.options, report=report)
        status: WearingStatus = run.status
        ev, final_residual = run.solved
        if status == "converged" and not np.any(ev.normal_force > 0.0):
            status = "no contact"
        final_step = cast(FinalStep, run.last_reason if status == "converged" else status)
        info = SolveInfo(
            friction=self.friction, element_size=self.element_size, height=self.physics.height,
            penalty_stiffness=self.penalty_stiffness, tangential_stiffness=self.tangential_stiffness,
            contact_law=type(self.law).__name__, linear_solver=resolve_linear_solver(self.options.linear_solver),
            drift_limit=self.drift_limit, donning="held" if held else "free",
            settle_residual=run.settle_residual, final_residual=final_residual, final_step=final_step)
        xs = run.x.reshape(-1, 3)
        regions_at = getattr(self.body, "regions_at", None)  # the body's named regions under each node
        result = worn_result(
            self.kernel, self.pattern, xs, ev, status=status, iterations=run.iterations, history=run.history,
            load_steps=run.load_steps, slip=nodal.slip_total.copy(),
            external_force=energy.f_ext.reshape(-1, 3).copy(),
            friction_anchors=None if nodal.anchor is None else nodal.anchor.copy(), info=info)
        result.donned_positions = run.reference.copy()
        result.element_level = self.kernel.level.copy()
        result.node_regions = dict(regions_at(ev.query.closest)) if callable(regions_at) else {}
        self.positions = xs.copy()
        self.friction_anchors = None if nodal.anchor is None else nodal.anchor.copy()
        self.external_force = energy.f_ext.reshape(-1, 3).copy()
        self.result = result
        return result


def worn_result(
    kernel: MembraneKernel, pattern: PatternMesh, xs: FloatArray, ev: ContactEvaluation, *, status: WearingStatus,
    iterations: int, history: list[float], load_steps: int, slip: FloatArray, external_force: FloatArray,
    friction_anchors: FloatArray | None, info: SolveInfo,
) -> WearingResult:
    """The :class:`WearingResult` of the state ``xs`` (n, 3) [m] with its contact evaluation ``ev``."""
    cur_area = kernel.current_node_area(xs)
    pressure = np.where(cur_area > 0, ev.normal_force / cur_area, 0.0)
    lam, tension, state = kernel.principal_response(xs)
    return WearingResult(
        status=status, iterations=iterations, pattern_coords=pattern.points, positions=xs.copy(),
        triangles=pattern.triangles, pressure=pressure,
        contact_force=ev.normal_force[:, None] * ev.query.normal + ev.friction_force,
        normals=ev.query.normal.copy(), gap=ev.query.gap.copy(), in_contact=ev.normal_force > 0.0,
        current_area=cur_area, reference_area=kernel.node_area.copy(), slip=slip,
        body_points=ev.query.closest.copy(), element_state=state, element_stretch=lam, element_tension=tension,
        element_zones=pattern.zones.copy(), external_force=external_force, friction_anchors=friction_anchors,
        zone_names=tuple(pattern.zone_names), residual_history=history,
        load_steps=load_steps, info=info,
    )


def _check_body(body: Body) -> Body:
    if not isinstance(body, Body):
        raise fail("body", "a body with query(points) and cross_section(height)", type(body).__name__)
    return body


def _check_type(value: _T | None, kind: type[_T], name: str) -> _T:
    if value is None:
        return kind()
    if not isinstance(value, kind):
        raise fail(name, f"a {kind.__name__} or None", type(value).__name__)
    return value
