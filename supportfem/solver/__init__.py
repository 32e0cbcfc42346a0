"""Assembly, contact and Newton solvers for worn belts.

:class:`WearingProblem` is a worn belt set up once (physics, load path, options) and solved, moved
to a new body and solved again; :func:`solve_wearing` is its one-call form; :class:`MotionState`
carries a solved problem through the frames of a moving body. The physics record and the end
conditions (:class:`~supportfem.design.WearingPhysics`, :class:`~supportfem.design.EndLoad`,
:class:`~supportfem.design.Clamp`, ``Donning``) belong to :mod:`supportfem.design` and are importable
from here as well.
"""

from ..design.wearing import Clamp as Clamp
from ..design.wearing import Donning as Donning
from ..design.wearing import EndLoad as EndLoad
from ..design.wearing import WearingPhysics as WearingPhysics
from ..materials.default_contact import default_contact
from .contact import NodalContact
from .inertia import Inertia
from .kernel import MembraneKernel
from .linsolve import LINEAR_SOLVERS, get_linear_solver, pardiso_available
from .motion import MotionOptions, MotionState
from .newton import NewtonOptions, NewtonOutcome, newton
from .options import LoadPath, WearingOptions
from .placement import place_on_body, section_hull
from .problem import WearingProblem
from .result import SolveInfo, WearingResult, WearingStatus
from .wearing import WearSettings, solve_wearing

__all__ = [
    "LINEAR_SOLVERS",
    "Inertia",
    "LoadPath",
    "MembraneKernel",
    "MotionOptions",
    "MotionState",
    "NewtonOptions",
    "NewtonOutcome",
    "NodalContact",
    "SolveInfo",
    "WearSettings",
    "WearingOptions",
    "WearingProblem",
    "WearingResult",
    "WearingStatus",
    "default_contact",
    "get_linear_solver",
    "newton",
    "pardiso_available",
    "place_on_body",
    "section_hull",
    "solve_wearing",
]
