"""A worn belt carried from frame to frame of a moving body, with its friction history.

:class:`MotionState` is the solver state of a belt worn on a :class:`TriangulatedBody` whose
vertices move through a sequence while its triangles stay the same (a posture sequence): the
membrane kernel, the frictional contact and the belt positions. It is built once from a donned
state — a solved :class:`~.problem.WearingProblem` (:meth:`MotionState.don` builds and solves it) — and
:meth:`MotionState.advance` solves every later frame from the previous one, quasi-statically
(no inertia) or, with an :class:`~.inertia.Inertia`, as one implicit time step whose inertial and
damping forces enter the same energy minimisation as an incremental potential (a step of a
bisected frame is a time step of its own length):

* **friction anchors in body-material coordinates.** The stick anchor ``ξ_i`` of every node is
  kept as the face of the body triangulation it lies over and its coordinates ``(s, t, w)`` in
  that face's frame, ``ξ = a + s (b − a) + t (c − a) + w n`` (:func:`material_coordinates`); at
  the next frame it is the same combination of the moved face (:func:`material_points`). A trunk
  that twists therefore drags a sticking belt along, and a belt that creeps shows it as slip
  relative to the skin. The stick state is never reset between frames.
* **predictor**: with friction the belt nodes are carried by the body the same way (a sticking
  belt needs no iteration), plus the correction the last solved step made to its own carried
  start, ``x_k⁰ = M_k(x_{k−1}) + (x_{k−1} − M_{k−1}(x_{k−2}))`` (``M`` the carrying by material
  coordinates; ``MotionOptions.predictor="extrapolated"``): a belt that slides or relaxes
  steadily over the frames starts where that motion takes it. Without friction the nodes start
  where they were. The predictor changes the start of a frame's Newton solve, not the equations;
  where most of the contact is at the Coulomb limit the frame's equilibrium need not be unique, and
  the start can then decide between neighbouring ones (docs/motion.md, "Speed").
* **one frictional load step** per frame: :func:`~.steps.coulomb_fixed_point` (frozen-limit
  energy minimisations until Coulomb's law holds to ``coulomb_rtol``). A frame that fails is
  retried with the body motion halved (the vertices interpolated linearly between the two
  frames), up to ``max_bisections`` times.
* **commit**: a node whose trial ratio ``r = k_t A |s| / (μ A p)`` (the stick spring's force over
  the Coulomb limit) rose above ``max(1, r_prev)`` in the frame slips: its anchor is moved along
  ``s`` so that the ratio is back at that bound, and the distance moved is its slip in the frame.
  Every other anchor stays. A state re-solved without motion is thus unchanged (a rigid motion
  carries the belt with zero slip), while a node dragged beyond the Coulomb limit slips by what
  exceeds it.

The donned state's anchors are first made consistent with its own friction forces: the commit
of a :class:`~.problem.WearingProblem` solve places a slipping node's anchor where the *sharp* return mapping would
(ratio ``φ(r)``), so re-solving that state with the smoothed law would move it; here the anchor is
put back at ratio ``r = φ⁻¹(|f|/L)``, which reproduces its friction force ``f`` exactly.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .._typing import FloatArray
from .._validation import check_positive, check_real, fail
from ..bodies.triangulated import TriangulatedBody
from ..design.mesh import Band, PatternMesh
from ..errors import ConvergenceError
from ..materials.fabric import Fabric
from .anchors import inverse_saturation, material_coordinates, material_points
from .contact import ContactEvaluation, NodalContact, stick_trial
from .discrete import PatternLike, pattern_mesh, same_triangulation
from .inertia import Inertia, InertialStep, kinetic_energy
from .kernel import MembraneKernel
from .linsolve import get_linear_solver
from .motion_options import MotionOptions
from .newton import NewtonOptions, NewtonOutcome, newton
from .options import PREDICTOR_DEPTH, TRUST_RADIUS
from .problem import WearingProblem, worn_result
from .result import SolveInfo, WearingResult, WearingStatus
from .steps import LoadStepEnergy, at_coulomb_limit, coulomb_fixed_point, mean_drift
from .wearing import WearSettings, split_settings

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = ["MotionOptions", "MotionState", "material_coordinates", "material_points"]



class MotionState:
    """The state of a worn belt between two frames of a moving body (see the module docstring).

    Build it with :meth:`don` (or from a solved :class:`~.problem.WearingProblem` on a
    :class:`TriangulatedBody`); :meth:`advance` solves the next frame and returns its
    :class:`~supportfem.solver.result.WearingResult`. Attributes: ``problem`` (the donned problem),
    ``body`` (the current body), ``time`` [s], ``positions`` (n, 3) [m], ``slip_total`` (n,) [m]
    since donning, ``frame`` (the index of the current frame, 0 = donned).
    """

    def __init__(self, problem: WearingProblem, *, time: float = 0.0, options: MotionOptions | None = None,
                 inertia: Inertia | None = None) -> None:
        if not isinstance(problem, WearingProblem) or problem.result is None:
            raise fail("problem", "a solved WearingProblem", type(problem).__name__)
        donned = problem.result
        self.options = MotionOptions() if options is None else options
        if inertia is not None and not isinstance(inertia, Inertia):
            raise fail("inertia", "an Inertia or None", type(inertia).__name__)
        self.inertia = inertia
        self.problem = problem
        self.mu = problem.friction
        self.h = problem.element_size
        self.pattern = pattern = problem.pattern
        self.fabric = fabric = problem.fabric
        self.kernel = MembraneKernel(pattern, fabric.law, problem.kernel.level)
        n = self.kernel.n_nodes
        body = problem.body
        if not isinstance(body, TriangulatedBody):
            raise fail("problem", "a problem on a TriangulatedBody", type(body).__name__)
        self.contact = NodalContact(body, problem.law,
                                    self.kernel.node_area, friction=self.mu,
                                    tangential_stiffness=problem.tangential_stiffness,
                                    predictor_depth=PREDICTOR_DEPTH * self.h)
        f_ext = np.zeros(3 * n) if problem.external_force is None else problem.external_force.ravel().copy()
        self.energy = LoadStepEnergy(self.kernel, self.contact, f_ext, problem.floor)
        self.mass = np.repeat(self.kernel.node_area, 3)
        self.free = np.ones(3 * n, dtype=bool)
        self.solve = get_linear_solver(problem.options.linear_solver)
        self.drift_limit = problem.drift_limit
        self.body: TriangulatedBody = body
        self.time = float(time)
        self.frame = 0
        self.positions = np.array(donned.positions, dtype=float)
        self.slip_total = np.array(donned.slip, dtype=float)
        self.iterations = 0
        # dynamics (inertia): lumped masses ρ A_i [kg] and the (n, 3) velocity and acceleration
        rho = 0.0 if inertia is None else inertia.density(fabric.areal_density)
        self.inertial_mass = rho * self.mass
        self.velocity = np.zeros((n, 3))
        self.acceleration = np.zeros((n, 3))
        #: solves left that ``frame_solver="auto"`` gives to the fixed point directly
        self._newton_skip = 0
        #: (n, 3) [m] the last solved step's correction to its carried start (the extrapolated predictor)
        self._correction: FloatArray | None = None
        # consistent anchors of the donned state (module docstring) and their ratios
        ev = self.contact.evaluate(self.positions, tangent=False)
        anchor = self.positions.copy() if problem.friction_anchors is None else np.array(problem.friction_anchors)
        s, ratio, touching = stick_trial(self.contact, self.positions, anchor, ev, self.mu)
        full = inverse_saturation(ratio, self.contact.smoothing)
        scale = np.where(ratio > 0.0, full / np.where(ratio > 0.0, ratio, 1.0), 1.0)
        anchor = np.where(touching[:, None], self.positions - s * scale[:, None], self.positions)
        self.ratio = np.where(touching, full, 0.0)
        self._store(anchor)

    # ------------------------------------------------------------------ construction
    @classmethod
    def don(
        cls,
        band: Band | PatternMesh | PatternLike,
        fabric: Fabric,
        body: TriangulatedBody,
        *,
        element_size: float = 0.01,
        time: float = 0.0,
        options: MotionOptions | None = None,
        inertia: Inertia | None = None,
        **settings: Unpack[WearSettings],
    ) -> tuple[MotionState, WearingResult]:
        """Don the belt on ``body`` (a :class:`~.problem.WearingProblem` solved from the placement) and
        return ``(state, donned result)``.

        ``settings`` are those of :func:`~.wearing.solve_wearing` except ``initial_state``,
        ``initial_positions``, ``tangential_stiffness`` and ``ends``; the donned result is the one
        ``solve_wearing`` returns for them. ``options``: the frames' settings (default: the
        settings' ``rtol``, ``accept_rtol``, ``max_iterations``, ``coulomb_rtol``, ``max_bisections``,
        ``trust_radius`` and ``slide_fraction``, else :class:`MotionOptions`' defaults).
        ``inertia``: the frames after donning are dynamic (:class:`~.inertia.Inertia`, starting at
        rest from the donned state), else quasi-static.
        """
        if not isinstance(body, TriangulatedBody):
            raise fail("body", "a TriangulatedBody (a moving body shares one triangulation)", type(body).__name__)
        if not isinstance(fabric, Fabric):
            raise fail("fabric", "a supportfem Fabric", type(fabric).__name__)
        loose: dict[str, Any] = dict(settings)
        for key in ("initial_state", "initial_positions", "tangential_stiffness", "ends"):
            if loose.get(key) is not None:
                raise fail(key, "None for a motion (closed bands on the body's own stick stiffness)",
                           type(loose[key]).__name__)
            loose.pop(key, None)
        h = check_positive(element_size, "element_size")
        pattern = pattern_mesh(band, h)
        if not pattern.closed:
            raise fail("band", "a closed band (a motion has no end conditions)", type(pattern).__name__)
        physics, load_path, wear = split_settings(loose)
        problem = WearingProblem(pattern, fabric, body, physics=physics, element_size=h, load_path=load_path,
                                 options=wear)
        donned = problem.solve()
        if options is None:
            keys = ("rtol", "accept_rtol", "max_iterations", "coulomb_rtol", "max_bisections", "trust_radius",
                    "slide_fraction")
            options = MotionOptions(**{k: loose[k] for k in keys if loose.get(k) is not None})
        return cls(problem, time=time, options=options, inertia=inertia), donned

    # ------------------------------------------------------------------ friction bookkeeping
    def _store(self, anchor: FloatArray) -> None:
        """Keep anchors and positions in material coordinates of the current body."""
        self.anchor = anchor
        self._anchor_mc = material_coordinates(self.body, anchor)
        self._x_mc = material_coordinates(self.body, self.positions, hint=self._anchor_mc[0])

    def snapshot(self) -> dict[str, FloatArray]:
        """The state between frames as arrays (positions, anchors, ratios, slip, time, frame, iterations;
        with inertia also velocity and acceleration)."""
        out = {"positions": self.positions.copy(), "anchor": np.array(self.anchor), "ratio": self.ratio.copy(),
               "slip_total": self.slip_total.copy(), "time": np.array(self.time),
               "frame": np.array(float(self.frame)), "iterations": np.array(float(self.iterations))}
        if self.inertia is not None:
            out["velocity"] = self.velocity.copy()
            out["acceleration"] = self.acceleration.copy()
        if self._correction is not None:
            out["correction"] = self._correction.copy()
        out["newton_skip"] = np.array(float(self._newton_skip))
        return out

    def restore(self, snapshot: dict[str, Any], body: TriangulatedBody) -> None:
        """Continue from a :meth:`snapshot` taken on ``body`` (same pattern and triangulation)."""
        body = same_triangulation(body, self.body, "body")
        n = len(self.positions)
        positions = np.asarray(snapshot["positions"], dtype=float)
        if positions.shape != (n, 3):
            raise fail("snapshot", f"a state of this belt ({n} nodes)", positions.shape)
        self.body = body
        self.contact.body = body
        self.positions = positions.copy()
        self.ratio = np.asarray(snapshot["ratio"], dtype=float).copy()
        self.slip_total = np.asarray(snapshot["slip_total"], dtype=float).copy()
        self.time = float(snapshot["time"])
        self.frame = int(snapshot["frame"])
        self.iterations = int(snapshot["iterations"])
        if self.inertia is not None:
            if "velocity" not in snapshot or "acceleration" not in snapshot:
                raise fail("snapshot", "a state of a dynamic run (with velocity and acceleration)",
                           sorted(snapshot))
            self.velocity = np.asarray(snapshot["velocity"], dtype=float).reshape(n, 3).copy()
            self.acceleration = np.asarray(snapshot["acceleration"], dtype=float).reshape(n, 3).copy()
        # (snapshots of earlier versions hold neither: the next frame starts from the carried belt)
        self._newton_skip = int(snapshot.get("newton_skip", 0))
        corr = snapshot.get("correction")
        self._correction = None if corr is None else np.asarray(corr, dtype=float).reshape(n, 3).copy()
        self._store(np.asarray(snapshot["anchor"], dtype=float).copy())

    def mechanical_energy(self) -> tuple[float, float]:
        """``(kinetic, potential)`` [J] of the current state: ``½ vᵀ M v`` and membrane + contact −
        external work (the quasi-static problem's energy, with the current anchors)."""
        step, self.energy.inertia = self.energy.inertia, None
        try:
            energy = self.energy.evaluate(self.positions.ravel(), tangent=False, first=False)[0]
        finally:
            self.energy.inertia = step
        return kinetic_energy(self.inertial_mass, self.velocity.ravel()), energy

    def _inertial_step(self, dt: float) -> InertialStep | None:
        """The incremental potential of a step of ``dt`` [s] from the committed state (``None``: quasi-static)."""
        if self.inertia is None:
            return None
        x = self.positions.ravel()
        k = self.kernel.evaluate(self.positions, tangent=True).tangent if self.inertia.stiffness_damping > 0 \
            else None
        return self.inertia.step(mass=self.inertial_mass, stiffness=k, x=x, v=self.velocity.ravel(),
                                 a=self.acceleration.ravel(), dt=dt)

    @property
    def friction_anchors(self) -> FloatArray:
        """(n, 3) stick anchors [m] on the current body."""
        return np.array(self.anchor)

    # ------------------------------------------------------------------ stepping
    def _opts(self) -> NewtonOptions:
        o = self.options
        trust = TRUST_RADIUS * self.h if o.trust_radius is None else o.trust_radius
        return NewtonOptions(rtol=o.rtol, max_iterations=o.max_iterations, accept_rtol=o.accept_rtol,
                             line_search="residual" if self.mu > 0 else "energy", predictor=False,
                             max_step=trust if self.mu > 0 and np.isfinite(trust) else None)

    def _attempt(self, target: TriangulatedBody) -> tuple[str, FloatArray, int, list[float]]:
        """Solve the belt on ``target`` from the committed state; ``(outcome, x, iterations, history)``
        with outcome ``"converged"``, ``"sliding"`` or ``"failed"`` (state not committed)."""
        anchor = material_points(target, *self._anchor_mc)
        carried = material_points(target, *self._x_mc)
        start = carried if self.mu > 0.0 else self.positions
        if self.mu > 0.0 and self._correction is not None and self.options.predictor == "extrapolated":
            start = carried + self._correction
        self.contact.body = target
        self.contact.anchor = anchor
        self.contact.friction = self.mu

        def drift(xf: FloatArray) -> str:
            return "sliding" if mean_drift(self.energy.last, xf, carried) > self.drift_limit else ""

        out = self._solve_frame(start.ravel().copy(), drift)
        if out.converged:
            self._correction = out.x.reshape(-1, 3) - carried
            return "converged", out.x, out.iterations, out.history
        self._correction = None
        if out.reason == "sliding":
            return "sliding", out.x, out.iterations, out.history
        ev = self.energy.last
        if self.mu > 0.0 and ev is not None and at_coulomb_limit(ev, self.options.slide_fraction):
            return "sliding", out.x, out.iterations, out.history
        return "failed", out.x, out.iterations, out.history

    def _solve_frame(self, x0: FloatArray, drift: Callable[[FloatArray], str]) -> NewtonOutcome:
        """One frictional load step from ``x0`` (see ``MotionOptions.frame_solver``)."""
        o, opts = self.options, self._opts()
        use_newton = o.frame_solver == "newton" or (o.frame_solver == "auto" and self._newton_skip == 0)
        if o.frame_solver == "auto" and self._newton_skip > 0:
            self._newton_skip -= 1
        if self.mu > 0.0 and use_newton:
            first = newton(self.energy, x0, free=self.free, mass=self.mass, solve=self.solve,
                           options=replace(opts, max_iterations=o.newton_iterations, stall_iterations=4), stop=drift)
            if first.converged or first.reason == "sliding":
                return first
            self._newton_skip = o.newton_backoff
            fp = coulomb_fixed_point(self.energy, x0, self.free, self.mass, self.solve, opts, drift, o.coulomb_rtol,
                                     self.mu)
            return NewtonOutcome(fp.x, fp.converged, first.iterations + fp.iterations, first.history + fp.history,
                                 fp.reason)
        return coulomb_fixed_point(self.energy, x0, self.free, self.mass, self.solve, opts, drift, o.coulomb_rtol,
                                   self.mu)

    def _commit(self, target: TriangulatedBody, x: FloatArray) -> tuple[ContactEvaluation, FloatArray]:
        """Accept ``x`` on ``target``: slip the nodes beyond their bound; returns the evaluation and
        the slip (n,) [m] of this step."""
        xs = x.reshape(-1, 3)
        self.energy.evaluate(x, tangent=False, first=False)
        ev = self.energy.last
        assert ev is not None and self.contact.anchor is not None
        anchor = self.contact.anchor
        s, ratio, touching = stick_trial(self.contact, xs, anchor, ev, self.mu)
        bound = np.maximum(1.0, self.ratio)
        slips = touching & (ratio > bound)
        new = anchor.copy()
        shrink = np.where(slips, bound / np.where(slips, ratio, 1.0), 1.0)
        new[slips] = xs[slips] - s[slips] * shrink[slips, None]
        new[~touching] = xs[~touching]
        slip = np.where(touching, np.linalg.norm(new - anchor, axis=1), 0.0)
        self.ratio = np.where(touching, np.minimum(ratio, bound), 0.0) if self.mu > 0 else np.zeros_like(ratio)
        self.slip_total = self.slip_total + slip
        self.body = target
        self.positions = xs.copy()
        self._store(new if self.mu > 0 else xs.copy())
        return ev, slip

    def advance(self, body: TriangulatedBody, time: float) -> WearingResult:
        """Solve the belt on the next frame ``body`` at ``time`` [s] (> the current time).

        Returns the frame's :class:`WearingResult`; its ``info`` adds ``time``, ``frame``,
        ``bisections``, ``slip_increment`` (n floats [m], the slip relative to the body in this frame) and
        ``slipping_fraction`` (of the contact nodes that slipped more than ``slip_tolerance``).
        Status ``"sliding"`` when the belt has no static equilibrium on the body (the state is
        then left where the solve stopped). Raises :class:`ConvergenceError` naming the frame and
        time when the frame cannot be solved after all bisections (the state is unchanged).
        """
        target = same_triangulation(body, self.body, "body")
        t = check_real(time, "time")
        if not t > self.time:
            raise fail("time", f"a time after the current one ({self.time:g} s)", time)
        v0 = self.body.vertices
        dv = target.vertices - v0
        done, queue, bisections = 0.0, [1.0], 0
        iterations, history = 0, []
        slip = np.zeros(len(self.positions))
        status: WearingStatus = "converged"
        ev: ContactEvaluation | None = None
        previous = self.body
        while queue:
            s = queue[0]
            sub = target if s == 1.0 else previous.with_vertices(v0 + s * dv, check=False)
            self.energy.inertia = step = self._inertial_step((s - done) * (t - self.time))
            outcome, x, its, hist = self._attempt(sub)
            iterations += its
            history.extend(hist)
            if outcome == "converged":
                ev, step_slip = self._commit(sub, x)
                if step is not None:
                    v, a = step.kinematics(x)
                    self.velocity, self.acceleration = v.reshape(-1, 3), a.reshape(-1, 3)
                slip += step_slip
                done = s
                queue.pop(0)
                continue
            self.contact.body = self.body
            if outcome == "sliding" or bisections >= self.options.max_bisections:
                if outcome == "sliding":
                    status = "sliding"
                    self.body = sub
                    self.positions = x.reshape(-1, 3).copy()
                    self.contact.body = sub
                    self.energy.evaluate(x, tangent=False, first=False)
                    ev = self.energy.last
                    break
                raise ConvergenceError(
                    f"The belt could not be solved at frame {self.frame + 1} (t = {t:g} s): Newton failed "
                    f"{bisections} times with the body motion bisected down to {s - done:.3g} of the frame; "
                    f"residual {hist[-1] if hist else float('nan'):.3e} N.",
                    residual_history=hist, load_step=self.frame + 1,
                    remedy="use a finer time step (smaller dt), a finer element_size, or check that the "
                    "body does not move through the belt.")
            bisections += 1
            queue.insert(0, 0.5 * (done + s))
        self.energy.inertia = None
        self.time = t
        self.frame += 1
        self.iterations += iterations
        assert ev is not None
        touching = ev.normal_force > 0.0
        n_touch = max(int(np.count_nonzero(touching)), 1)
        frac = float(np.count_nonzero(touching & (slip > self.options.slip_tolerance))) / n_touch
        extra = {"time": t, "frame": self.frame, "bisections": bisections, "slip_increment": slip.tolist(),
                 "slipping_fraction": frac}
        if self.inertia is not None:
            extra["kinetic_energy"] = kinetic_energy(self.inertial_mass, self.velocity.ravel())
        return self._result(ev, status, iterations, history, extra)

    def _result(self, ev: ContactEvaluation, status: WearingStatus, iterations: int, history: Sequence[float],
                extra: dict[str, Any]) -> WearingResult:
        if status == "converged" and not np.any(ev.normal_force > 0.0):
            status = "no contact"
        info = SolveInfo(friction=self.mu, element_size=self.h, drift_limit=self.drift_limit, **extra)
        return worn_result(self.kernel, self.pattern, self.positions, ev, status=status, iterations=iterations,
                           history=list(history), load_steps=1, slip=self.slip_total.copy(),
                           external_force=self.energy.f_ext.reshape(-1, 3).copy(),
                           friction_anchors=self.friction_anchors, info=info)
