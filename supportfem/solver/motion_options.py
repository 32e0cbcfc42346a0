"""Solver settings of the frames of a motion after donning (:class:`MotionOptions`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .._validation import check_choice, check_int, check_positive, check_real

__all__ = ["MotionOptions"]


@dataclass(frozen=True)
class MotionOptions:
    """Solver settings of the frames after donning.

    Attributes
    ----------
    rtol, accept_rtol, max_iterations, coulomb_rtol
        As in :func:`~supportfem.solver.wearing.solve_wearing` (Newton tolerance relative to the
        force scale, the fallback tolerance, iterations per solve, the Coulomb fixed point's
        tolerance on the limits). ``rtol`` is 1e-8 here: the contact residual on a triangulated
        body has a noise floor near 1e-9–1e-8 of the force scale, and below it a frame only spends
        :data:`~supportfem.solver.newton.ACCEPT_STALL` iterations before ``accept_rtol`` takes it.
    max_bisections
        How often the body motion of a frame that fails may be halved.
    trust_radius
        Largest nodal Newton step [m] of the first frictional solve of a frame (``None``: a
        quarter of the element size).
    slide_fraction
        A frame that still fails after all bisections while at least this fraction of the contact
        nodes is at the Coulomb limit is reported as ``"sliding"`` (no static equilibrium).
    slip_tolerance
        Slip [m] of a node in one frame above which it counts as slipping in that frame.
    frame_solver
        How a frame with friction is solved. ``"newton"``: Newton on the Coulomb residual itself
        (the true limits ``μ A p(x)``, residual line search, the trust radius on every step) from
        the carried belt, for at most ``newton_iterations`` iterations (and no more than 4 without
        a new smallest residual); a frame it does not solve goes to the Coulomb fixed point from
        the same start. ``"fixed_point"``: the fixed point of
        frozen-limit energy minimisations of :func:`~supportfem.solver.wearing.solve_wearing`
        (:func:`~.steps.coulomb_fixed_point`) directly. Both end at the same tolerances; the fixed
        point needs one Newton solve per update of the limits, and on the torso after donning ~2/3
        of the contact nodes are at their limit, so it spends ~5 solves on a frame.
        ``"auto"`` (default): ``"newton"``, except that after a frame whose Newton solve failed the
        next ``newton_backoff`` solves go to the fixed point directly (a failed Newton solve costs
        its iterations on top of the fixed point's, as on the first frames after donning and on
        sliding frames).
    newton_iterations
        Iteration budget of the ``"newton"`` frame solve before the fixed point takes over.
    newton_backoff
        Solves that ``"auto"`` gives to the fixed point after a failed Newton solve.
    predictor
        Start of a frame's solve with friction: ``"extrapolated"`` (default) the belt carried by the
        body plus the last solved step's correction to its carried start; ``"carried"`` the belt
        carried by the body alone. Both solve the same equations; where a frame's frictional
        equilibrium is not unique they can end at neighbouring ones.
    """

    rtol: float = 1e-8
    accept_rtol: float = 1e-6
    max_iterations: int = 60
    coulomb_rtol: float = 1e-6
    max_bisections: int = 4
    trust_radius: float | None = None
    slide_fraction: float = 0.9
    slip_tolerance: float = 1e-6
    frame_solver: Literal["auto", "newton", "fixed_point"] = "auto"
    newton_iterations: int = 20
    newton_backoff: int = 2
    predictor: Literal["extrapolated", "carried"] = "extrapolated"

    def __post_init__(self) -> None:
        check_real(self.rtol, "rtol", low=0.0, high=1e-2, low_inclusive=False)
        check_real(self.accept_rtol, "accept_rtol", low=self.rtol, high=1e-2)
        check_int(self.max_iterations, "max_iterations", low=1)
        check_real(self.coulomb_rtol, "coulomb_rtol", low=0.0, high=1e-2, low_inclusive=False)
        check_int(self.max_bisections, "max_bisections", low=0)
        if self.trust_radius is not None:
            check_positive(self.trust_radius, "trust_radius")
        check_real(self.slide_fraction, "slide_fraction", low=0.0, high=1.0, low_inclusive=False)
        check_real(self.slip_tolerance, "slip_tolerance", low=0.0)
        check_choice(self.frame_solver, "frame_solver", ("auto", "newton", "fixed_point"))
        check_int(self.newton_iterations, "newton_iterations", low=1)
        check_int(self.newton_backoff, "newton_backoff", low=0)
        check_choice(self.predictor, "predictor", ("extrapolated", "carried"))
