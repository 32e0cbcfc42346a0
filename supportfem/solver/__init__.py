"""Assembly, contact and Newton solvers for worn belts."""

from ..materials.default_contact import default_contact
from .contact import NodalContact
from .inertia import Inertia
from .kernel import MembraneKernel
from .linsolve import LINEAR_SOLVERS, get_linear_solver, pardiso_available
from .motion import MotionOptions, MotionState
from .newton import NewtonOptions, NewtonOutcome, newton
from .placement import place_on_body, section_hull
from .result import WearingResult
from .wearing import Clamp, EndLoad, solve_wearing

__all__ = [
    "LINEAR_SOLVERS",
    "Clamp",
    "EndLoad",
    "Inertia",
    "MembraneKernel",
    "MotionOptions",
    "MotionState",
    "NewtonOptions",
    "NewtonOutcome",
    "NodalContact",
    "WearingResult",
    "default_contact",
    "get_linear_solver",
    "newton",
    "pardiso_available",
    "place_on_body",
    "section_hull",
    "solve_wearing",
]
